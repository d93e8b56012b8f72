//! Resistors, capacitors and inductors as users write them: the value from the instance,
//! the `.model` card's default or its geometry (`RSH`, `CJ`/`CJSW` with `L=`/`W=`), the
//! temperature coefficients (`TC1`, `TC2`, PSpice's `TCE`) at the instance temperature
//! (`temp=`, `dtemp=`, `.temp`, `TNOM`), `scale=` and `m=`, and LTspice's parasitic
//! `Rser`, `Rpar`, `Cpar` as separate elements on hidden internal nodes.
//!
//! Everything is computed here, once, at elaboration: the devices are built with the
//! value at the circuit temperature. Parameters Resona does not model are warnings (or
//! errors where ignoring them would change the answer materially).

use super::devices::{model_card, warn_unmodelled};
use super::flatten::FlatElement;
use super::tolerance;
use crate::analysis::SimOptions;
use crate::circuit::CircuitBuilder;
use crate::devices::semiconductor::ModelParams;
use crate::devices::{Capacitor, Device, Inductor, Resistor};
use crate::expr::Expr;
use crate::netlist::{ElementKind, ModelDef, NetlistError, Warning};

/// Vacuum permittivity, F/m (the value ngspice uses for a capacitor's `DI`/`THICK`).
const EPS0: f64 = 8.854214871e-12;
/// Relative permittivity of SiO2, the dielectric when `THICK` is given without `DI`.
const EPS_SIO2_REL: f64 = 3.9;

/// Default width and length of a resistor without `W=`/`L=` (ngspice's `DEFW`, `L`), m.
const R_DEFAULT_SIZE: f64 = 10e-6;
/// Default width of a capacitor without `W=` (ngspice's `DEFW`), m; the default length
/// (`DEFL`) is 0.
const C_DEFAULT_WIDTH: f64 = 10e-6;

/// The polynomial temperature factor 1 + TC1·ΔT + TC2·ΔT² (ΔT = T − TNOM in K; TC1 in
/// 1/K, TC2 in 1/K²), as SPICE applies it to R, C and L.
pub(super) fn temperature_factor(tc1: f64, tc2: f64, dt: f64) -> f64 {
    1.0 + tc1 * dt + tc2 * dt * dt
}

/// PSpice's exponential temperature factor 1.01^(TCE·ΔT) (TCE in %/K), used instead of
/// the polynomial when a `RES` model gives `TCE`.
pub(super) fn exponential_temperature_factor(tce: f64, dt: f64) -> f64 {
    1.01f64.powf(tce * dt)
}

/// A resistor drawn from sheet resistance `rsh` (Ω/square) with length `l` and width `w`
/// (m): RSH·(L − 2·SHORT)/(W − 2·NARROW), ngspice 39's formula (SHORT and NARROW are
/// taken off each end and each side).
pub(super) fn sheet_resistance(rsh: f64, l: f64, w: f64, short: f64, narrow: f64) -> f64 {
    rsh * (l - 2.0 * short) / (w - 2.0 * narrow)
}

/// A capacitor drawn from area capacitance `cj` (F/m²) and sidewall capacitance `cjsw`
/// (F/m) with length `l` and width `w` (m): CJ·(L − SHORT)(W − NARROW) + 2·CJSW·((L −
/// SHORT) + (W − NARROW)), ngspice 39's formula (one SHORT/NARROW, unlike the resistor's).
pub(super) fn plate_capacitance(
    cj: f64,
    cjsw: f64,
    l: f64,
    w: f64,
    short: f64,
    narrow: f64,
) -> f64 {
    let (le, we) = (l - short, w - narrow);
    cj * le * we + 2.0 * cjsw * (le + we)
}

/// Parameters of R, C, L (instance or model card) that only feed noise analysis or
/// ratings, never the solution: a warning names them.
const INFORMATIVE: &[&str] = &[
    "noisy", "kf", "af", "lf", "wf", "ef", "bv_max", "ipk", "irms", "vdc", "mfg", "type",
];

/// Builds the device of R, C or L element `fe` (plus its LTspice parasitics, added to `b`
/// directly).
pub(super) fn build_passive(
    fe: &FlatElement,
    b: &mut CircuitBuilder,
    options: &SimOptions,
    warnings: &mut Vec<Warning>,
) -> Result<Box<dyn Device>, NetlistError> {
    let p = passive_value(fe, options, warnings)?;
    let name = fe.name.clone();
    let n0 = fe.node(b, 0);
    let n1 = fe.node(b, 1);
    let hidden = |what: &str| format!("{name}#{what}");
    // Rpar and Cpar span the element's terminals.
    if let Some(r) = p.rpar {
        b.add_boxed(Box::new(Resistor::new(hidden("rpar"), n0, n1, r)));
    }
    if let Some(c) = p.cpar {
        b.add_boxed(Box::new(Capacitor::new(hidden("cpar"), n0, n1, c, None)));
    }
    Ok(match p.letter {
        'r' => Box::new(Resistor::new(name, n0, n1, p.value)),
        'c' => {
            // Rser from n+ to an internal node, the capacitor from there to n-.
            let top = match p.rser {
                Some(r) => {
                    let mid = b.node(&hidden("rser"));
                    b.add_boxed(Box::new(Resistor::new(hidden("rser"), n0, mid, r)));
                    mid
                }
                None => n0,
            };
            Box::new(Capacitor::new(name, top, n1, p.value, p.ic))
        }
        _ => {
            // The inductor from n+ to an internal node, Rser from there to n-.
            let k = b.branch_of(&name).expect("branch allocated");
            let bottom = match p.rser {
                Some(r) => {
                    let mid = b.node(&hidden("rser"));
                    b.add_boxed(Box::new(Resistor::new(hidden("rser"), mid, n1, r)));
                    mid
                }
                None => n1,
            };
            Box::new(Inductor::new(name, n0, bottom, k, p.value, p.ic))
        }
    })
}

/// What an R, C or L element is built with.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct PassiveValue {
    /// `r`, `c` or `l`.
    pub letter: char,
    /// Ω, F or H at the element's temperature, `scale` and `m` applied.
    pub value: f64,
    /// Initial voltage (C, V) or current (L, A).
    pub ic: Option<f64>,
    /// LTspice's series resistance, Ω (C, L).
    pub rser: Option<f64>,
    /// LTspice's parallel resistance, Ω (C, L).
    pub rpar: Option<f64>,
    /// LTspice's parallel capacitance, F (C, L).
    pub cpar: Option<f64>,
}

/// The parts of an R, C or L element.
struct Parts<'e> {
    letter: char,
    value: Option<&'e Expr>,
    model: Option<&'e str>,
    ic: Option<&'e Expr>,
    params: &'e [(String, Expr)],
}

fn parts<'e>(fe: &'e FlatElement) -> Parts<'e> {
    match &fe.element.kind {
        ElementKind::Resistor {
            value,
            model,
            params,
            ..
        } => Parts {
            letter: 'r',
            value: value.as_ref(),
            model: model.as_deref(),
            ic: None,
            params,
        },
        ElementKind::Capacitor {
            value,
            model,
            ic,
            params,
            ..
        } => Parts {
            letter: 'c',
            value: Some(value),
            model: model.as_deref(),
            ic: ic.as_ref(),
            params,
        },
        ElementKind::Inductor {
            value,
            model,
            ic,
            params,
            ..
        } => Parts {
            letter: 'l',
            value: Some(value),
            model: model.as_deref(),
            ic: ic.as_ref(),
            params,
        },
        _ => unreachable!("only R, C and L are passive"),
    }
}

/// Model types of each letter: ngspice's (`r`, `c`, `l`) and PSpice's (`res`, `cap`, `ind`).
fn model_kinds(letter: char) -> &'static [&'static str] {
    match letter {
        'r' => &["r", "res"],
        'c' => &["c", "cap"],
        _ => &["l", "ind"],
    }
}

/// The value expression and the model card of `fe`. A lone bare word naming a visible model
/// of the right type is the model (`R3 a b RSHM L=10u W=1u`), not a parameter.
fn value_and_model<'a, 'e>(
    fe: &'e FlatElement<'a>,
    p: &Parts<'e>,
) -> Result<(Option<&'e Expr>, Option<&'a ModelDef>), NetlistError> {
    let kinds = model_kinds(p.letter);
    let (value, name) = match (p.value, p.model) {
        (Some(Expr::Ident(n)), None)
            if fe
                .models
                .iter()
                .any(|m| &m.name == n && kinds.contains(&m.kind.as_str())) =>
        {
            (None, Some(n.as_str()))
        }
        (v, m) => (v, m),
    };
    let model = match name {
        Some(n) => Some(model_card(fe, n, kinds)?),
        None => None,
    };
    Ok((value, model))
}

/// Evaluates `params` into a read-tracking table.
fn evaluated(fe: &FlatElement, params: &[(String, Expr)]) -> Result<ModelParams, NetlistError> {
    let values = params
        .iter()
        .map(|(k, e)| Ok((k.clone(), fe.eval(e)?)))
        .collect::<Result<Vec<_>, NetlistError>>()?;
    Ok(ModelParams::new(values))
}

/// The value of R, C or L element `fe` at its temperature, with its parasitics.
pub(super) fn passive_value(
    fe: &FlatElement,
    options: &SimOptions,
    warnings: &mut Vec<Warning>,
) -> Result<PassiveValue, NetlistError> {
    let p = parts(fe);
    let letter = p.letter;
    let (value, model) = value_and_model(fe, &p)?;
    let mut inst = evaluated(fe, p.params)?;
    let mut md = match model {
        Some(m) => evaluated(fe, &m.params)?,
        None => ModelParams::default(),
    };
    let pspice_type = model.is_some_and(|m| matches!(m.kind.as_str(), "res" | "cap" | "ind"));
    // Read by the tolerance code (PSpice's DEV/LOT and, on RES/CAP/IND, the multiplier).
    md.ignore(&[
        "dev",
        "dev/uniform",
        "dev/gauss",
        "lot",
        "lot/uniform",
        "lot/gauss",
    ]);
    let what = match letter {
        'r' => "resistor",
        'c' => "capacitor",
        _ => "inductor",
    };
    let name = &fe.name;
    let own_value = value.is_some();
    let base = match value {
        Some(v) => {
            // The instance value wins over the card's default and geometry (as ngspice).
            md.ignore(match letter {
                'r' => &[
                    "rsh", "short", "dlr", "narrow", "dw", "defw", "w", "l", "defl", "r", "res",
                ],
                'c' => &[
                    "cap", "cj", "cox", "cjsw", "capsw", "del", "di", "thick", "defw", "w", "defl",
                    "l", "narrow", "short",
                ],
                _ => &["ind"],
            });
            let ignored = inst.ignore(&["l", "w"]);
            if !ignored.is_empty() {
                warn_unmodelled(
                    warnings,
                    fe.loc(),
                    &format!("{what} '{name}'"),
                    &ignored,
                    "the instance value takes precedence over the geometry",
                );
            }
            fe.eval(v)?
        }
        None => match letter {
            'r' => {
                let rsh = md.or(&["rsh"], 0.0);
                let short = md.or(&["short", "dlr"], 0.0);
                let narrow = md.or(&["narrow", "dw"], 0.0);
                let defw = md.or(&["defw", "w"], R_DEFAULT_SIZE);
                let defl = md.or(&["l", "defl"], R_DEFAULT_SIZE);
                let default = md.get(&["r", "res"]);
                let w = inst.or(&["w"], defw);
                let l = inst.or(&["l"], defl);
                if rsh * l * w > 0.0 {
                    sheet_resistance(rsh, l, w, short, narrow)
                } else if let Some(r) = default {
                    r
                } else {
                    return Err(fe
                        .err(format!("resistor '{name}' has no value"))
                        .with_hint(
                            "give a value ('r1 a b 10k'), R= on its model, or RSH on its model with L= and W=",
                        ));
                }
            }
            'c' => {
                let cap = md.get(&["cap"]);
                let cj = md.get(&["cj", "cox"]);
                let di = md.get(&["di"]);
                let thick = md.get(&["thick"]);
                let cjsw = md.or(&["cjsw", "capsw"], 0.0);
                let del = md.or(&["del"], 0.0);
                let narrow = md.or(&["narrow"], 2.0 * del);
                let short = md.or(&["short"], 2.0 * del);
                let defw = md.or(&["defw", "w"], C_DEFAULT_WIDTH);
                let defl = md.or(&["defl", "l"], 0.0);
                let w = inst.or(&["w"], defw);
                let l = inst.or(&["l"], defl);
                let cj = match (cj, thick) {
                    (Some(cj), _) => cj,
                    (None, Some(t)) if t > 0.0 => match di {
                        Some(d) => d * EPS0 / t,
                        None => EPS_SIO2_REL * EPS0 / t,
                    },
                    _ => 0.0,
                };
                match cap {
                    // The card's CAP wins over its geometry (as ngspice).
                    Some(c) => {
                        inst.ignore(&["l", "w"]);
                        c
                    }
                    None => {
                        let c = plate_capacitance(cj, cjsw, l, w, short, narrow);
                        if c.is_nan() || c <= 0.0 {
                            return Err(fe
                                .err(format!(
                                    "capacitor '{name}' has no value (its geometry gives {c} F)"
                                ))
                                .with_hint(
                                    "give a value ('c1 a b 1n'), CAP= on its model, or CJ/CJSW on its model with L= and W=",
                                ));
                        }
                        c
                    }
                }
            }
            _ => match md.get(&["ind"]) {
                Some(l) => l,
                None => {
                    return Err(fe
                        .err(format!("inductor '{name}' has no value"))
                        .with_hint("give a value ('l1 a b 1m') or IND= on its model"));
                }
            },
        },
    };
    // PSpice's RES/CAP/IND multiplier (R=, C=, L=) and the tolerances.
    if pspice_type {
        md.ignore(&[match letter {
            'r' => "r",
            'c' => "c",
            _ => "l",
        }]);
    }
    let base = tolerance::passive(fe, base, model, own_value)?;

    // Temperature.
    let inst_temp = inst.get(&["temp"]);
    let dtemp = inst.get(&["dtemp"]);
    let temp = match (inst_temp, dtemp) {
        (Some(t), Some(_)) => {
            warn_unmodelled(
                warnings,
                fe.loc(),
                &format!("{what} '{name}'"),
                &["dtemp".to_string()],
                "temp= is given; as in ngspice, the instance temperature wins",
            );
            t
        }
        (Some(t), None) => t,
        (None, d) => options.temp + d.unwrap_or(0.0),
    };
    let tnom = md.or(&["tnom"], options.tnom);
    let dt = temp - tnom;
    let (i1, i2) = (inst.get(&["tc1"]), inst.get(&["tc2"]));
    let (m1, m2) = (md.get(&["tc1", "tc1r"]), md.get(&["tc2", "tc2r"]));
    let tce = md.get(&["tce"]);
    let tc1 = i1.or(m1).unwrap_or(0.0);
    let tc2 = i2.or(m2).unwrap_or(0.0);
    let factor = match tce {
        Some(tce) if i1.is_none() && i2.is_none() => exponential_temperature_factor(tce, dt),
        _ => temperature_factor(tc1, tc2, dt),
    };
    if !(factor > 0.0 && factor.is_finite()) {
        return Err(fe
            .err(format!(
                "{what} '{name}': its temperature factor at {temp} °C is {factor} (TC1 = {tc1}, TC2 = {tc2}, TNOM = {tnom} °C)"
            ))
            .with_hint("the value must stay positive: check the temperature coefficients"));
    }
    let scale = inst.or(&["scale"], 1.0);
    let m = inst.or(&["m"], 1.0);
    if !(m > 0.0 && m.is_finite() && scale > 0.0 && scale.is_finite()) {
        return Err(fe.err(format!(
            "{what} '{name}': m = {m} and scale = {scale} must be positive"
        )));
    }
    let value = match letter {
        'c' => base * factor * scale * m,
        _ => base * factor * scale / m,
    };
    if value == 0.0 && letter != 'c' {
        let quantity = if letter == 'r' {
            "resistance"
        } else {
            "inductance"
        };
        return Err(fe
            .err(format!("{quantity} of '{name}' must not be zero"))
            .with_hint(
                "for a short circuit use a 0 V voltage source, or a small value such as 1u",
            ));
    }
    if !value.is_finite() {
        return Err(fe.err(format!("{what} '{name}' has the value {value}")));
    }
    let ic = p.ic.map(|e| fe.eval(e)).transpose()?;

    // LTspice's parasitics (C and L).
    let mut parasitic = |key: &str, unit: &str| -> Result<Option<f64>, NetlistError> {
        if letter == 'r' {
            return Ok(None);
        }
        match inst.get(&[key]) {
            None => Ok(None),
            Some(0.0) => Ok(None),
            Some(v) if v > 0.0 && v.is_finite() => Ok(Some(v)),
            Some(v) => Err(fe.err(format!(
                "{what} '{name}': {key} = {v} {unit} must be positive (or 0: none)"
            ))),
        }
    };
    let rser = parasitic("rser", "Ω")?;
    let rpar = parasitic("rpar", "Ω")?;
    let cpar = parasitic("cpar", "F")?;

    // What is left was not read.
    let unread = inst.unused();
    let material: &[&str] = match letter {
        // A separate AC resistance changes the .ac answer.
        'r' => &["ac", "rser", "rpar", "cpar"],
        // LTspice's series inductance and shunt resistance of the parasitics.
        'c' => &["lser", "rlshunt"],
        // Turns with a model's core geometry give the inductance.
        _ => &["nt", "rlshunt"],
    };
    if let Some(k) = unread.iter().find(|k| material.contains(&k.as_str())) {
        return Err(fe
            .err(format!(
                "{what} '{name}': parameter '{k}' is not modelled by Resona and would change the result"
            ))
            .with_hint(match k.as_str() {
                "ac" => "Resona has one resistance for every analysis; remove ac= or use the AC value",
                "lser" => "model the series inductance as a separate inductor",
                "nt" => "give the inductance as a value or IND= on the model",
                "rser" | "rpar" | "cpar" => {
                    "Rser/Rpar/Cpar are LTspice parasitics of capacitors and inductors; add a separate element"
                }
                _ => "model it with separate elements",
            }));
    }
    let (info, unknown): (Vec<String>, Vec<String>) = unread
        .into_iter()
        .partition(|k| INFORMATIVE.contains(&k.as_str()));
    let owner = format!("{what} '{name}'");
    if !info.is_empty() {
        warn_unmodelled(
            warnings,
            fe.loc(),
            &owner,
            &info,
            "it affects noise or ratings only",
        );
    }
    if !unknown.is_empty() {
        warn_unmodelled(warnings, fe.loc(), &owner, &unknown, "unknown parameter");
    }
    if let Some(m) = model {
        let owner = format!("model '{}'", m.name);
        let (info, rest): (Vec<String>, Vec<String>) = md
            .unused()
            .into_iter()
            .partition(|k| INFORMATIVE.contains(&k.as_str()));
        let (multiplier, unknown): (Vec<String>, Vec<String>) = rest
            .into_iter()
            .partition(|k| matches!(k.as_str(), "c" | "l") && !pspice_type);
        warn_unmodelled(
            warnings,
            &m.loc,
            &owner,
            &info,
            "it affects noise or ratings only",
        );
        warn_unmodelled(
            warnings,
            &m.loc,
            &owner,
            &multiplier,
            "C= and L= are not parameters of ngspice's C and L models, whose defaults are CAP= and IND=; PSpice's CAP and IND types multiply by them",
        );
        warn_unmodelled(warnings, &m.loc, &owner, &unknown, "unknown parameter");
    }
    Ok(PassiveValue {
        letter,
        value,
        ic,
        rser,
        rpar,
        cpar,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temperature_factor_is_the_spice_polynomial() {
        // ngspice at .temp 91, TNOM 27: 1 + 2e-3·64 + 1e-5·64² = 1.16896.
        assert!((temperature_factor(2e-3, 1e-5, 64.0) - 1.16896).abs() < 1e-15);
        assert_eq!(temperature_factor(2e-3, 1e-5, 0.0), 1.0);
        assert!((temperature_factor(-1e-3, 0.0, 64.0) - 0.936).abs() < 1e-15);
        // TCE = 1 %/K over 10 K: 1.01^10.
        assert!((exponential_temperature_factor(1.0, 10.0) - 1.01f64.powi(10)).abs() < 1e-14);
    }

    #[test]
    fn geometry_follows_ngspice_39() {
        // RSH 100, L 10u, W 1u, SHORT 0.2u, NARROW 0.1u: 100·9.6/0.8 = 1200 Ω.
        let r = sheet_resistance(100.0, 10e-6, 1e-6, 0.2e-6, 0.1e-6);
        assert!((r - 1200.0).abs() < 1e-9, "{r}");
        // CJ 1e-4, CJSW 1e-10, L 100u, W 50u, SHORT 0.2u, NARROW 0.1u: 0.527942 pF.
        let c = plate_capacitance(1e-4, 1e-10, 100e-6, 50e-6, 0.2e-6, 0.1e-6);
        assert!((c - 0.527942e-12).abs() < 1e-24, "{c}");
        // No corrections: area and perimeter terms alone.
        assert_eq!(plate_capacitance(1.0, 0.0, 2.0, 3.0, 0.0, 0.0), 6.0);
        assert_eq!(plate_capacitance(0.0, 1.0, 2.0, 3.0, 0.0, 0.0), 10.0);
    }
}
