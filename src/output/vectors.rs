//! Output vectors: `v(node)`, `v(a,b)`, `i(element)`, resolved to unknowns.

use crate::circuit::Circuit;
use crate::mna::UnknownKind;

/// One output column: a node voltage, a voltage difference or a branch current.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputVector {
    /// Lower-case SPICE name, e.g. `v(x1.v)`, `v(a,b)`, `i(vdrv)`.
    pub name: String,
    /// Unknown whose value is taken (0 = ground).
    pub plus: usize,
    /// Unknown subtracted (0 = none/ground).
    pub minus: usize,
    /// Voltage (V) or current (A).
    pub kind: UnknownKind,
}

impl OutputVector {
    /// The vector's value in solution `x`.
    #[inline]
    pub fn value(&self, x: &[f64]) -> f64 {
        x[self.plus] - x[self.minus]
    }
}

/// Resolves vector names (`v(a)`, `v(a,b)`, `i(v1)`, a bare node name, or
/// `all`) against a circuit. An empty list means every node voltage. Unknown
/// names are an error naming them.
pub fn resolve_vectors(circuit: &Circuit, names: &[String]) -> Result<Vec<OutputVector>, String> {
    let mut out = Vec::new();
    let all_nodes = |out: &mut Vec<OutputVector>| {
        for (i, u) in circuit.unknowns().iter().enumerate() {
            if u.kind == UnknownKind::Voltage {
                out.push(OutputVector {
                    name: format!("v({})", u.name),
                    plus: i + 1,
                    minus: 0,
                    kind: UnknownKind::Voltage,
                });
            }
        }
    };
    if names.is_empty() {
        all_nodes(&mut out);
        return Ok(out);
    }
    for raw in names {
        let name = raw.trim().to_ascii_lowercase();
        if name == "all" {
            all_nodes(&mut out);
            continue;
        }
        let node = |n: &str| -> Result<usize, String> {
            let n = n.trim();
            circuit.node(n).ok_or_else(|| {
                let hint = crate::circuit::closest_name(n, circuit.node_names())
                    .map(|s| format!(" (did you mean '{s}'?)"))
                    .unwrap_or_default();
                format!("unknown node '{n}' in output vector '{raw}'{hint}")
            })
        };
        if let Some(inner) = name.strip_prefix("v(").and_then(|s| s.strip_suffix(')')) {
            let mut parts = inner.splitn(2, ',');
            let a = node(parts.next().unwrap_or(""))?;
            let b = match parts.next() {
                Some(b) => node(b)?,
                None => 0,
            };
            let label = if b == 0 && !inner.contains(',') {
                format!("v({})", inner.trim())
            } else {
                format!(
                    "v({})",
                    inner
                        .split(',')
                        .map(str::trim)
                        .collect::<Vec<_>>()
                        .join(",")
                )
            };
            out.push(OutputVector {
                name: label,
                plus: a,
                minus: b,
                kind: UnknownKind::Voltage,
            });
        } else if let Some(inner) = name.strip_prefix("i(").and_then(|s| s.strip_suffix(')')) {
            let e = inner.trim();
            let k = circuit
                .branch(e)
                .ok_or_else(|| format!("'{raw}': element '{e}' has no branch current (only V, E, H, L and voltage-form B elements have one)"))?;
            out.push(OutputVector {
                name: format!("i({e})"),
                plus: k,
                minus: 0,
                kind: UnknownKind::Current,
            });
        } else {
            let a = node(&name)?;
            out.push(OutputVector {
                name: format!("v({name})"),
                plus: a,
                minus: 0,
                kind: UnknownKind::Voltage,
            });
        }
    }
    Ok(out)
}

/// Which real number of a complex (`.ac`) value a column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AcPart {
    /// Magnitude |z| (`vm`, `im`, `mag()`).
    Magnitude,
    /// Phase arg z, radians, in (−π, π] (`vp`, `ip`, `ph()`; ngspice's default unit).
    Phase,
    /// 20·log10 |z|, dB (`vdb`, `idb`, `db()`).
    Db,
    /// Real part (`vr`, `ir`, `real()`).
    Real,
    /// Imaginary part (`vi`, `ii`, `imag()`).
    Imag,
}

/// One column of an `.ac` CSV: a part of a complex output vector.
#[derive(Clone, Debug, PartialEq)]
pub struct AcVector {
    /// The column's name, e.g. `vm(out)`, `vdb(a,b)`, `ip(v1)`, `mag(i(v1))`.
    pub name: String,
    /// The complex vector (its `name` is the plain `v(..)`/`i(..)` form).
    pub vector: OutputVector,
    /// Which part.
    pub part: AcPart,
}

impl AcVector {
    /// The column's value in the phasor solution `x` (index 0 = ground).
    pub fn value(&self, x: &[crate::devices::Complex64]) -> f64 {
        let z = x[self.vector.plus] - x[self.vector.minus];
        match self.part {
            AcPart::Magnitude => z.norm(),
            AcPart::Phase => z.im.atan2(z.re),
            AcPart::Db => 20.0 * z.norm().log10(),
            AcPart::Real => z.re,
            AcPart::Imag => z.im,
        }
    }
}

/// Prefixed forms `vm(..)`, `ip(..)` … and the part each names.
const AC_PREFIXES: &[(&str, AcPart)] = &[
    ("vm", AcPart::Magnitude),
    ("vp", AcPart::Phase),
    ("vdb", AcPart::Db),
    ("vr", AcPart::Real),
    ("vi", AcPart::Imag),
    ("im", AcPart::Magnitude),
    ("ip", AcPart::Phase),
    ("idb", AcPart::Db),
    ("ir", AcPart::Real),
    ("ii", AcPart::Imag),
];

/// Function forms `mag(v(..))` … and the part each names.
const AC_FUNCTIONS: &[(&str, AcPart)] = &[
    ("mag", AcPart::Magnitude),
    ("ph", AcPart::Phase),
    ("db", AcPart::Db),
    ("real", AcPart::Real),
    ("imag", AcPart::Imag),
];

/// The part and the plain vector of an `.ac`-only name (`vm(out)` → magnitude
/// of `v(out)`, `db(i(v1))` → dB of `i(v1)`); `None` for plain names.
fn ac_form(name: &str) -> Option<(AcPart, String)> {
    let (head, rest) = name.split_once('(')?;
    let inner = rest.strip_suffix(')')?;
    let head = head.trim();
    if let Some((_, part)) = AC_FUNCTIONS.iter().find(|(f, _)| *f == head) {
        return Some((*part, inner.trim().to_string()));
    }
    let (_, part) = AC_PREFIXES.iter().find(|(p, _)| *p == head)?;
    Some((*part, format!("{}({inner})", &head[..1])))
}

/// Whether `name` asks for a part of a complex vector (`vm(..)`, `vdb(..)`,
/// `mag(..)`, …), which only `.ac` has.
pub fn is_ac_only(name: &str) -> bool {
    ac_form(&name.trim().to_ascii_lowercase()).is_some()
}

/// Resolves the columns of an `.ac` CSV. `vm vp vdb vr vi` of `(node)` or
/// `(a,b)`, `im ip idb ir ii` of `(element)` and `mag ph db real imag` of a
/// vector are one column each; a plain `v(..)`, `i(..)` or node name, `all`,
/// and an empty list (every node voltage) give two columns each, magnitude
/// and phase (`vm(out),vp(out)`).
pub fn resolve_ac_vectors(circuit: &Circuit, names: &[String]) -> Result<Vec<AcVector>, String> {
    let both = |out: &mut Vec<AcVector>, v: OutputVector| {
        let (m, p) = if v.kind == UnknownKind::Voltage {
            ("vm", "vp")
        } else {
            ("im", "ip")
        };
        let inner = &v.name[1..];
        out.push(AcVector {
            name: format!("{m}{inner}"),
            vector: v.clone(),
            part: AcPart::Magnitude,
        });
        out.push(AcVector {
            name: format!("{p}{inner}"),
            vector: v,
            part: AcPart::Phase,
        });
    };
    let mut out = Vec::new();
    if names.is_empty() {
        for v in resolve_vectors(circuit, &[])? {
            both(&mut out, v);
        }
        return Ok(out);
    }
    for raw in names {
        let name = raw.trim().to_ascii_lowercase();
        match ac_form(&name) {
            Some((part, plain)) => {
                let mut vs = resolve_vectors(circuit, std::slice::from_ref(&plain))
                    .map_err(|e| e.replace(&format!("'{plain}'"), &format!("'{raw}'")))?;
                if vs.len() != 1 {
                    return Err(format!(
                        "'{raw}': a function of one vector, but '{plain}' names {} (write one per vector)",
                        vs.len()
                    ));
                }
                let vector = vs.remove(0);
                let head = name.split_once('(').map(|(h, _)| h.trim()).unwrap_or("");
                let name = if AC_FUNCTIONS.iter().any(|(f, _)| *f == head) {
                    format!("{head}({})", vector.name)
                } else {
                    format!("{head}{}", &vector.name[1..])
                };
                out.push(AcVector { name, vector, part });
            }
            None => {
                for v in resolve_vectors(circuit, std::slice::from_ref(&name))? {
                    both(&mut out, v);
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::devices::Complex64;

    #[test]
    fn a_function_of_all_is_refused_not_cut_to_the_first_node() {
        use crate::circuit::CircuitBuilder;
        use crate::devices::Resistor;
        let mut b = CircuitBuilder::new("two nodes");
        let (a, c) = (b.node("a"), b.node("c"));
        b.add(Resistor::new("r1", a, c, 1e3));
        b.add(Resistor::new("r2", c, 0, 1e3));
        let circuit = b.finish();
        let all = resolve_ac_vectors(&circuit, &["all".to_string()]).unwrap();
        assert_eq!(all.len(), 4, "vm and vp of each node");
        let e = resolve_ac_vectors(&circuit, &["mag(all)".to_string()]).unwrap_err();
        assert!(e.contains("mag(all)") && e.contains("names 2"), "{e}");
        let one = resolve_ac_vectors(&circuit, &["mag(v(c))".to_string()]).unwrap();
        assert_eq!(one.len(), 1);
    }

    #[test]
    fn ac_forms_are_recognised() {
        assert_eq!(
            ac_form("vm(out)"),
            Some((AcPart::Magnitude, "v(out)".into()))
        );
        assert_eq!(ac_form("vdb(a,b)"), Some((AcPart::Db, "v(a,b)".into())));
        assert_eq!(ac_form("ip(v1)"), Some((AcPart::Phase, "i(v1)".into())));
        assert_eq!(
            ac_form("mag(i(v1))"),
            Some((AcPart::Magnitude, "i(v1)".into()))
        );
        assert_eq!(ac_form("v(out)"), None);
        assert_eq!(ac_form("i(v1)"), None);
        assert_eq!(ac_form("out"), None);
        assert!(is_ac_only("VM(out)") && !is_ac_only("v(vm)"));
    }

    #[test]
    fn parts_of_a_phasor() {
        let x = [Complex64::new(0.0, 0.0), Complex64::new(-1.0, 1.0)];
        let v = |part| AcVector {
            name: String::new(),
            vector: OutputVector {
                name: "v(a)".into(),
                plus: 1,
                minus: 0,
                kind: UnknownKind::Voltage,
            },
            part,
        };
        assert!((v(AcPart::Magnitude).value(&x) - 2f64.sqrt()).abs() < 1e-15);
        assert!((v(AcPart::Phase).value(&x) - 0.75 * std::f64::consts::PI).abs() < 1e-15);
        assert!((v(AcPart::Db).value(&x) - 10.0 * 2f64.log10()).abs() < 1e-14);
        assert_eq!(
            (v(AcPart::Real).value(&x), v(AcPart::Imag).value(&x)),
            (-1.0, 1.0)
        );
    }
}
