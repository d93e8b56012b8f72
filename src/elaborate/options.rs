//! `.options` and `.temp`: the netlist's settings applied to the simulator
//! defaults.

use super::closest_name;
use super::scope::Scope;
use crate::analysis::{Method, SimOptions, SolverKind};
use crate::devices::MAX_ORDER;
use crate::netlist::{Directive, NetlistError, OptionValue, Warning};

/// Option names Resona accepts and ignores (they tune other simulators).
pub(super) const IGNORED_OPTIONS: &[&str] = &[
    "acct",
    "noacct",
    "list",
    "nolist",
    "node",
    "nonode",
    "opts",
    "nopage",
    "numdgt",
    "ingold",
    "post",
    "probe",
    "pivrel",
    "pivtol",
    "keepopinfo",
    "savecurrents",
    "noinit",
    "brief",
    "warn",
    "maxwarns",
    "interp",
    "rshunt",
    "cshunt",
    "defad",
    "defas",
    "defl",
    "defw",
    "limpts",
    "lvlcod",
    "lvltim",
    "itl3",
    "itl5",
    "itl6",
    "xmu",
    "autostop",
    "ngbehavior",
    "gminsteps",
    "srcsteps",
    "klu",
    "sparse",
];

pub(super) fn apply_options(
    directives: &[Directive],
    scope: &Scope,
    o: &mut SimOptions,
    warnings: &mut Vec<Warning>,
) -> Result<(), NetlistError> {
    for d in directives {
        match d {
            Directive::Temp { value, loc, .. } => o.temp = scope.eval(value, loc)?,
            Directive::Options { items, loc } => {
                for (k, v) in items {
                    let num = |v: &OptionValue| -> Result<f64, NetlistError> {
                        match v {
                            OptionValue::Number(e) => scope.eval(e, loc),
                            OptionValue::Word(w) => Err(NetlistError::new(
                                loc.clone(),
                                format!("option '{k}' needs a number, got '{w}'"),
                            )),
                            OptionValue::Flag => Err(NetlistError::new(
                                loc.clone(),
                                format!("option '{k}' needs a value"),
                            )),
                        }
                    };
                    let pos = |x: f64| -> Result<f64, NetlistError> {
                        if x > 0.0 && x.is_finite() {
                            Ok(x)
                        } else {
                            Err(NetlistError::new(
                                loc.clone(),
                                format!("option '{k}' must be positive, got {x}"),
                            ))
                        }
                    };
                    match k.as_str() {
                        "reltol" => o.reltol = pos(num(v)?)?,
                        "abstol" => o.abstol = pos(num(v)?)?,
                        "vntol" => o.vntol = pos(num(v)?)?,
                        "chgtol" => o.chgtol = pos(num(v)?)?,
                        "trtol" => o.trtol = pos(num(v)?)?,
                        "gmin" => o.gmin = num(v)?.max(0.0),
                        "itl1" => o.itl1 = pos(num(v)?)? as usize,
                        "itl2" => o.itl2 = pos(num(v)?)? as usize,
                        "itl4" => o.itl4 = pos(num(v)?)? as usize,
                        "temp" => o.temp = num(v)?,
                        "tnom" => o.tnom = num(v)?,
                        "maxmem" => o.max_memory = pos(num(v)?)?.min(u64::MAX as f64) as u64,
                        "maxpoints" => o.max_points = pos(num(v)?)?.min(usize::MAX as f64) as usize,
                        "currentcheck" => o.current_check = num(v)? != 0.0,
                        "seed" => {
                            let x = num(v)?;
                            if x.fract() != 0.0 || !(0.0..=u64::MAX as f64).contains(&x) {
                                return Err(NetlistError::new(
                                    loc.clone(),
                                    format!(
                                        "option 'seed' must be a non-negative integer, got {x}"
                                    ),
                                ));
                            }
                            o.seed = x as u64;
                        }
                        // Read with the `.four` lines (measures_and_fours).
                        "fourperiods" => {}
                        "maxord" => {
                            let x = num(v)?;
                            if x.fract() != 0.0 || !(1.0..=MAX_ORDER as f64).contains(&x) {
                                return Err(NetlistError::new(
                                    loc.clone(),
                                    format!(
                                        "option 'maxord' must be an integer from 1 to {MAX_ORDER}, got {x}"
                                    ),
                                ));
                            }
                            o.maxord = x as usize;
                        }
                        "method" => {
                            let w = match v {
                                OptionValue::Word(w) => w.as_str(),
                                _ => "",
                            };
                            // An explicit method is followed exactly: no
                            // automatic switch away from it.
                            o.auto_switch = false;
                            o.method = match w {
                                "trap" | "trapezoidal" => Method::Trapezoidal,
                                "gear" => Method::Gear,
                                other => {
                                    return Err(NetlistError::new(
                                        loc.clone(),
                                        format!(
                                            "unknown integration method '{other}' (use trap or gear)"
                                        ),
                                    ));
                                }
                            };
                        }
                        "newton" => {
                            let w = match v {
                                OptionValue::Word(w) => w.as_str(),
                                _ => "",
                            };
                            o.modified_newton = match w {
                                "modified" => true,
                                "full" => false,
                                other => {
                                    return Err(NetlistError::new(
                                        loc.clone(),
                                        format!(
                                            "unknown newton mode '{other}' (use modified or full)"
                                        ),
                                    ));
                                }
                            };
                        }
                        "solver" => {
                            let w = match v {
                                OptionValue::Word(w) => w.as_str(),
                                _ => "",
                            };
                            o.solver = match w {
                                "refactor" => SolverKind::Refactor,
                                "faer" => SolverKind::Faer,
                                other => {
                                    return Err(NetlistError::new(
                                        loc.clone(),
                                        format!("unknown solver '{other}' (use refactor or faer)"),
                                    ));
                                }
                            };
                        }
                        other if IGNORED_OPTIONS.contains(&other) => warnings.push(Warning {
                            loc: loc.clone(),
                            message: format!("option '{other}' has no effect in Resona; ignored"),
                        }),
                        other => {
                            let known = [
                                "reltol",
                                "abstol",
                                "vntol",
                                "chgtol",
                                "trtol",
                                "gmin",
                                "itl1",
                                "itl2",
                                "itl4",
                                "temp",
                                "tnom",
                                "method",
                                "maxord",
                                "maxmem",
                                "maxpoints",
                                "solver",
                                "newton",
                                "currentcheck",
                                "fourperiods",
                            ];
                            let e =
                                NetlistError::new(loc.clone(), format!("unknown option '{other}'"));
                            return Err(match closest_name(other, known.into_iter()) {
                                Some(s) => e.with_hint(format!("did you mean '{s}'?")),
                                None => e.with_hint(format!(
                                    "options Resona uses: {}; see docs/netlist.md for those it ignores",
                                    known.join(" ")
                                )),
                            });
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}
