//! Independent-source values: the DC value and the transient waveform
//! (`PULSE`, `SIN`, `EXP`, `PWL`, ...) of V and I sources.

use super::flatten::FlatElement;
use crate::devices::Waveform;
use crate::expr::Expr;
use crate::netlist::{NetlistError, SourceSpec, TransientSource};

/// Evaluates a source's DC value and transient waveform (ngspice defaults:
/// PULSE TR/TF default to TSTEP, PW/PER to TSTOP).
pub(super) fn source_values(
    fe: &FlatElement,
    s: &SourceSpec,
    tstep: f64,
    tstop: f64,
) -> Result<(f64, Option<Waveform>), NetlistError> {
    let dc = match &s.dc {
        Some(e) => fe.eval(e)?,
        None => 0.0,
    };
    let args = |v: &Vec<Expr>, max: usize, what: &str| -> Result<Vec<f64>, NetlistError> {
        if v.len() > max {
            return Err(fe.err(format!(
                "{what} takes at most {max} values, got {}",
                v.len()
            )));
        }
        v.iter().map(|e| fe.eval(e)).collect()
    };
    let w = match &s.transient {
        None => None,
        Some(TransientSource::Sin(v)) => {
            let a = args(v, 6, "SIN")?;
            if a.len() < 2 {
                return Err(fe.err(format!("SIN of '{}' needs at least VO VA", fe.name)));
            }
            let g = |k: usize| a.get(k).copied().unwrap_or(0.0);
            // ngspice: FREQ defaults to 1/TSTOP.
            let freq = match a.get(2) {
                Some(&f) => f,
                None if tstop > 0.0 => 1.0 / tstop,
                None => {
                    return Err(fe.err(format!(
                        "SIN of '{}' has no FREQ and there is no .tran to default it from",
                        fe.name
                    )));
                }
            };
            Some(Waveform::Sin {
                vo: g(0),
                va: g(1),
                freq,
                td: g(3),
                theta: g(4),
                phase: g(5),
            })
        }
        Some(TransientSource::Pulse(v)) => {
            let a = args(v, 8, "PULSE")?;
            if a.len() < 2 {
                return Err(fe.err(format!("PULSE of '{}' needs at least V1 V2", fe.name)));
            }
            let g = |k: usize, d: f64| {
                a.get(k)
                    .copied()
                    .filter(|x| *x != 0.0 || k < 3)
                    .unwrap_or(d)
            };
            let tr = g(3, tstep);
            let tf = g(4, tstep);
            let pw = g(5, tstop);
            let per = g(6, tstop.max(tr + tf + pw));
            let np = a.get(7).map(|x| *x as usize).unwrap_or(0);
            Some(Waveform::Pulse {
                v1: a[0],
                v2: a[1],
                td: g(2, 0.0),
                tr: if tr > 0.0 {
                    tr
                } else {
                    tstop.max(1e-12) * 1e-6
                },
                tf: if tf > 0.0 {
                    tf
                } else {
                    tstop.max(1e-12) * 1e-6
                },
                pw,
                per,
                np,
            })
        }
        Some(TransientSource::Pwl { points, options }) => {
            let mut pts = Vec::with_capacity(points.len());
            for (t, v) in points {
                let (t, v) = (fe.eval(t)?, fe.eval(v)?);
                if let Some(&(tp, _)) = pts.last()
                    && t < tp
                {
                    return Err(fe.err(format!(
                        "PWL times of '{}' must not decrease ({t} after {tp})",
                        fe.name
                    )));
                }
                pts.push((t, v));
            }
            if pts.is_empty() {
                return Err(fe.err(format!("PWL of '{}' has no points", fe.name)));
            }
            let mut r = None;
            let mut td = 0.0;
            for (k, e) in options {
                match k.as_str() {
                    "r" => r = Some(fe.eval(e)?),
                    "td" => td = fe.eval(e)?,
                    other => return Err(fe.err(format!("unknown PWL option '{other}'"))),
                }
            }
            Some(Waveform::Pwl { points: pts, r, td })
        }
        Some(TransientSource::Exp(v)) => {
            let a = args(v, 6, "EXP")?;
            if a.len() < 2 {
                return Err(fe.err(format!("EXP of '{}' needs at least V1 V2", fe.name)));
            }
            let g = |k: usize, d: f64| a.get(k).copied().unwrap_or(d);
            let td1 = g(2, 0.0);
            let tau1 = g(3, tstep);
            Some(Waveform::Exp {
                v1: a[0],
                v2: a[1],
                td1,
                tau1: if tau1 > 0.0 { tau1 } else { 1e-12 },
                td2: g(4, td1 + tstep),
                tau2: {
                    let t = g(5, tstep);
                    if t > 0.0 { t } else { 1e-12 }
                },
            })
        }
    };
    Ok((dc, w))
}

/// A source's `AC mag [phase]`: magnitude (V or A), phase (degrees); (0, 0) without `AC`.
pub(super) fn ac_value(fe: &FlatElement, s: &SourceSpec) -> Result<(f64, f64), NetlistError> {
    match &s.ac {
        Some((mag, phase)) => Ok((
            fe.eval(mag)?,
            phase
                .as_ref()
                .map(|p| fe.eval(p))
                .transpose()?
                .unwrap_or(0.0),
        )),
        None => Ok((0.0, 0.0)),
    }
}
