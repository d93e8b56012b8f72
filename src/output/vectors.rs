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
