//! Independent-source values: the DC value and the transient waveform
//! (`PULSE`, `SIN`, `EXP`, `PWL`, ...) of V and I sources.

use super::flatten::FlatElement;
use crate::devices::{NoiseKey, RandomKind, Waveform};
use crate::expr::Expr;
use crate::netlist::{NetlistError, SourceSpec, TransientSource};

/// The most samples a TRNOISE or TRRANDOM source may place before TSTOP
/// (each is a breakpoint).
const MAX_NOISE_SAMPLES: f64 = 1e7;

/// The random stream of source `name` under `seed`: it depends on both alone.
fn noise_key(seed: u64, name: &str) -> NoiseKey {
    let mut k = [0u8; 32];
    k[..8].copy_from_slice(&seed.to_le_bytes());
    k[8..16].copy_from_slice(&super::tolerance::fnv1a(name, 0xcbf2_9ce4_8422_2325).to_le_bytes());
    k[16..24].copy_from_slice(&super::tolerance::fnv1a(name, 0x6c62_272e_07bb_0142).to_le_bytes());
    k[24..].copy_from_slice(b"srcnoise");
    NoiseKey(k)
}

/// Evaluates a source's DC value and transient waveform (ngspice defaults:
/// PULSE TR/TF default to TSTEP, PW/PER to TSTOP; SFFM FC and FS to 1/TSTOP).
/// `seed` (`.options seed`) fixes the values of TRNOISE and TRRANDOM.
pub(super) fn source_values(
    fe: &FlatElement,
    s: &SourceSpec,
    tstep: f64,
    tstop: f64,
    seed: u64,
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
        Some(TransientSource::Am(v)) => {
            let a = args(v, 7, "AM")?;
            if a.len() < 4 {
                return Err(fe.err(format!("AM of '{}' needs at least VA VO MF FC", fe.name)));
            }
            let g = |k: usize| a.get(k).copied().unwrap_or(0.0);
            Some(Waveform::Am {
                va: a[0],
                vo: a[1],
                mf: a[2],
                fc: a[3],
                td: g(4),
                phases: g(6),
            })
        }
        Some(TransientSource::Sffm(v)) => {
            let a = args(v, 7, "SFFM")?;
            if a.len() < 2 {
                return Err(fe.err(format!("SFFM of '{}' needs at least VO VA", fe.name)));
            }
            let g = |k: usize| a.get(k).copied().unwrap_or(0.0);
            // ngspice: FC and FS default to 1/TSTOP (a zero counts as not given).
            let freq = |k: usize, what: &str| match a.get(k) {
                Some(&f) if f != 0.0 => Ok(f),
                _ if tstop > 0.0 => Ok(1.0 / tstop),
                _ => Err(fe.err(format!(
                    "SFFM of '{}' has no {what} and there is no .tran to default it from",
                    fe.name
                ))),
            };
            Some(Waveform::Sffm {
                vo: a[0],
                va: a[1],
                fc: freq(2, "FC")?,
                mdi: g(3),
                fs: freq(4, "FS")?,
                phasec: g(5),
                phases: g(6),
            })
        }
        Some(TransientSource::Trnoise(v)) => {
            let a = args(v, 7, "TRNOISE")?;
            let g = |k: usize| a.get(k).copied().unwrap_or(0.0);
            let (na, nt) = (g(0), g(1));
            if g(2) != 0.0 && g(3) != 0.0 {
                return Err(fe.err(format!(
                    "TRNOISE of '{}': 1/f noise (NALPHA = {}, NAMP = {}) is not supported; only white noise (NALPHA = NAMP = 0)",
                    fe.name,
                    g(2),
                    g(3)
                )));
            }
            if g(4) != 0.0 {
                return Err(fe.err(format!(
                    "TRNOISE of '{}': random telegraph noise (RTSAM = {}) is not supported; only white noise (RTSAM = 0)",
                    fe.name,
                    g(4)
                )));
            }
            if na < 0.0 || !na.is_finite() || nt < 0.0 || !nt.is_finite() {
                return Err(fe.err(format!(
                    "TRNOISE of '{}' needs NA ≥ 0 and NT ≥ 0, got NA = {na}, NT = {nt}",
                    fe.name
                )));
            }
            if na != 0.0 && nt == 0.0 {
                return Err(fe.err(format!(
                    "TRNOISE of '{}' has NA = {na} but no sample interval NT",
                    fe.name
                )));
            }
            if na != 0.0 && tstop / nt > MAX_NOISE_SAMPLES {
                return Err(fe.err(format!(
                    "TRNOISE of '{}' would take {:.3e} samples (TSTOP/NT) , more than {MAX_NOISE_SAMPLES:e}",
                    fe.name,
                    tstop / nt
                )));
            }
            Some(Waveform::Trnoise {
                na,
                nt,
                offset: dc,
                key: noise_key(seed, &fe.name),
            })
        }
        Some(TransientSource::Trrandom(v)) => {
            let a = args(v, 5, "TRRANDOM")?;
            let g = |k: usize, d: f64| a.get(k).copied().unwrap_or(d);
            let kind = match g(0, 0.0) {
                1.0 => RandomKind::Uniform,
                2.0 => RandomKind::Gauss,
                3.0 => RandomKind::Exponential,
                4.0 => RandomKind::Poisson,
                x => {
                    return Err(fe.err(format!(
                        "TRRANDOM of '{}' has TYPE {x}: 1 (uniform), 2 (Gaussian), 3 (exponential) or 4 (Poisson)",
                        fe.name
                    )));
                }
            };
            let (ts, td, param1, param2) = (g(1, 0.0), g(2, 0.0), g(3, 1.0), g(4, 0.0));
            if !(ts > 0.0 && ts.is_finite() && td >= 0.0 && td.is_finite()) {
                return Err(fe.err(format!(
                    "TRRANDOM of '{}' needs TS > 0 and TD ≥ 0, got TS = {ts}, TD = {td}",
                    fe.name
                )));
            }
            if matches!(kind, RandomKind::Exponential | RandomKind::Poisson)
                && !(param1 > 0.0 && param1.is_finite())
            {
                return Err(fe.err(format!(
                    "TRRANDOM of '{}': the mean PARAM1 of an exponential or Poisson distribution must be positive, got {param1}",
                    fe.name
                )));
            }
            if (tstop - td) / ts > MAX_NOISE_SAMPLES {
                return Err(fe.err(format!(
                    "TRRANDOM of '{}' would take {:.3e} values ((TSTOP − TD)/TS), more than {MAX_NOISE_SAMPLES:e}",
                    fe.name,
                    (tstop - td) / ts
                )));
            }
            Some(Waveform::Trrandom {
                kind,
                ts,
                td,
                param1,
                param2,
                offset: dc,
                key: noise_key(seed, &fe.name),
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
