//! Measures: scalar quantities taken from each Monte Carlo sample's simulation.
//!
//! Syntax `NAME=FUNC(VECTOR, ARGS…)`; `NAME` is a letter followed by letters, digits or `_`;
//! `VECTOR` is an output vector (`v(out)`, `v(a,b)`, `i(v1)`); numbers take SPICE suffixes.
//!
//! Transient (`run`), times in s, `FROM`/`TO` optional (default: the whole output window):
//! - `max(V[, FROM, TO])`, `min(…)`, `pp(…)` (max − min) over the accepted time points;
//! - `rms(V[, FROM, TO])`, `avg(V[, FROM, TO])`: trapezoidal time averages;
//! - `at(V, T)`: the value at time T (linear interpolation);
//! - `when(V, LEVEL[, rise|fall|cross[, N]])`: the time of the N-th (default 1st) crossing of
//!   LEVEL, rising, falling or either (default `cross`), linearly interpolated.
//!
//! Frequency response (`fresp`), frequencies in rad/s (Hz with `--hz`), amplitudes in V (A)
//! peak; extrema are refined beyond the grid by a parabola through the neighbours:
//! - `res(V, K)`, `resamp(V, K)`: frequency and amplitude of the K-th resonance (local maximum,
//!   1-based, counted from low frequency);
//! - `antires(V, K)`, `antiresamp(V, K)`: the same for anti-resonances (local minima);
//! - `amp(V, W)`: the amplitude at frequency W (linear interpolation on the grid).
//!
//! A measure that does not exist for a sample (no second resonance, a crossing that never
//! happens, a time outside the run) is `None`: an empty CSV cell.
//!
//! Each measure parses into the representation of `.meas` ([`MeasKind`]) and is evaluated
//! by the engine of [`crate::measure`], the same code as a deck's `.meas` lines: `max` is
//! `MAX`, `at` is `FIND ... AT=`, `when` is `WHEN ... RISE|FALL|CROSS=N`, `amp` is
//! `FIND ... AT=` on the amplitude curve, `res`/`antires` (and their amplitudes) the
//! engine's local extrema.

use crate::expr::Expr;
use crate::measure::{Crossing, CrossingCount, MeasKind, MeasPoint, MeasStat, MeasWindow};
use crate::output::{Plot, PlotKind};

/// A named measure of one output vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Measure {
    /// Its name (a CSV column).
    pub name: String,
    /// The output vector, as written (`v(out)`).
    pub vector: String,
    /// What it computes, in the representation of `.meas`; its signal is `vector`.
    pub kind: MeasKind,
    /// True for a frequency-response measure (`res`, `amp`, ...).
    pub fresp: bool,
}

impl Measure {
    /// True for measures of a frequency response, false for transient ones.
    pub fn is_fresp(&self) -> bool {
        self.fresp
    }
}

/// Splits at top-level commas (not inside parentheses); `None` if the parentheses do not
/// balance.
fn split_args(s: &str) -> Option<Vec<String>> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut cur = String::new();
    for c in s.chars() {
        match c {
            '(' => {
                depth += 1;
                cur.push(c)
            }
            ')' => {
                depth -= 1;
                if depth < 0 {
                    return None;
                }
                cur.push(c)
            }
            ',' if depth == 0 => out.push(std::mem::take(&mut cur).trim().to_string()),
            _ => cur.push(c),
        }
    }
    out.push(cur.trim().to_string());
    (depth == 0).then_some(out)
}

/// Parses `NAME=FUNC(VECTOR, ARGS…)` (see the module documentation).
pub fn parse_measure(text: &str) -> Result<Measure, String> {
    let bad = |why: &str| format!("bad measure '{text}': {why}");
    let (name, rhs) = text
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=FUNC(VECTOR, …), e.g. f1=res(v(v1),1)"))?;
    let name = name.trim().to_ascii_lowercase();
    let ok_name = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ok_name {
        return Err(bad(
            "the name must start with a letter and hold only letters, digits and _",
        ));
    }
    let rhs = rhs.trim().to_ascii_lowercase();
    let open = rhs
        .find('(')
        .ok_or_else(|| bad("expected FUNC(VECTOR, …)"))?;
    if !rhs.ends_with(')') {
        return Err(bad("missing ')' at the end"));
    }
    let func = rhs[..open].trim().to_string();
    let args =
        split_args(&rhs[open + 1..rhs.len() - 1]).ok_or_else(|| bad("unbalanced parentheses"))?;
    if args.iter().any(|a| a.is_empty()) {
        return Err(bad("empty argument"));
    }
    let vector = args[0].clone();
    let num = |i: usize, what: &str| -> Result<f64, String> {
        let a = args
            .get(i)
            .ok_or_else(|| bad(&format!("{func} needs {what}")))?;
        crate::netlist::parse_number(a)
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("'{a}' is not a number ({what})")))
    };
    let count = |i: usize, what: &str| -> Result<usize, String> {
        let v = num(i, what)?;
        if v >= 1.0 && v.fract() == 0.0 && v <= 1e6 {
            Ok(v as usize)
        } else {
            Err(bad(&format!("{what} must be a whole number ≥ 1, got {v}")))
        }
    };
    let nargs = |lo: usize, hi: usize| -> Result<(), String> {
        if args.len() < lo || args.len() > hi {
            Err(bad(&format!(
                "{func} takes {} argument(s), got {}",
                if lo == hi {
                    lo.to_string()
                } else {
                    format!("{lo} to {hi}")
                },
                args.len()
            )))
        } else {
            Ok(())
        }
    };
    let signal = Expr::Ident(vector.clone());
    let number = |v: f64| Some(Expr::Number(v));
    let window = || -> Result<MeasWindow, String> {
        match args.len() {
            1 => Ok(MeasWindow::default()),
            3 => {
                let (from, to) = (num(1, "FROM")?, num(2, "TO")?);
                if to <= from {
                    return Err(bad("the window needs FROM < TO"));
                }
                Ok(MeasWindow {
                    from: number(from),
                    to: number(to),
                    ..MeasWindow::default()
                })
            }
            _ => Err(bad(&format!(
                "{func} takes a vector and optionally FROM, TO (got {} arguments)",
                args.len()
            ))),
        }
    };
    let stat = |stat: MeasStat, window: MeasWindow| MeasKind::Stat {
        stat,
        expr: signal.clone(),
        window,
    };
    let kind = match func.as_str() {
        "max" => stat(MeasStat::Max, window()?),
        "min" => stat(MeasStat::Min, window()?),
        "pp" => stat(MeasStat::Pp, window()?),
        "rms" => stat(MeasStat::Rms, window()?),
        "avg" => stat(MeasStat::Avg, window()?),
        "at" => {
            nargs(2, 2)?;
            MeasKind::Find {
                expr: signal.clone(),
                at: MeasPoint::At(Expr::Number(num(1, "a time T")?)),
            }
        }
        "when" => {
            nargs(2, 4)?;
            let level = num(1, "a LEVEL")?;
            let n = if args.len() == 4 {
                count(3, "the crossing number N")?
            } else {
                1
            };
            let n = CrossingCount::Nth(n as u32);
            let crossing = match args.get(2).map(String::as_str) {
                None | Some("cross") => Crossing::Cross(n),
                Some("rise") => Crossing::Rise(n),
                Some("fall") => Crossing::Fall(n),
                Some(o) => return Err(bad(&format!("'{o}': expected rise, fall or cross"))),
            };
            MeasKind::When(MeasPoint::Cross {
                signal: signal.clone(),
                level: Expr::Number(level),
                td: None,
                crossing: Some(crossing),
                from: None,
                to: None,
            })
        }
        "res" | "resamp" | "antires" | "antiresamp" => {
            nargs(2, 2)?;
            let k = count(1, "the index K")? as u32;
            let s = match func.as_str() {
                "res" => MeasStat::LocalMaxAt(k),
                "resamp" => MeasStat::LocalMax(k),
                "antires" => MeasStat::LocalMinAt(k),
                _ => MeasStat::LocalMin(k),
            };
            stat(s, MeasWindow::default())
        }
        "amp" => {
            nargs(2, 2)?;
            let w = num(1, "a frequency")?;
            if w <= 0.0 {
                return Err(bad("the frequency must be positive"));
            }
            MeasKind::Find {
                expr: signal.clone(),
                at: MeasPoint::At(Expr::Number(w)),
            }
        }
        _ => {
            return Err(bad(&format!(
                "unknown function '{func}' (transient: max, min, pp, rms, avg, at, when; \
                 frequency response: res, resamp, antires, antiresamp, amp)"
            )));
        }
    };
    let fresp = matches!(
        func.as_str(),
        "res" | "resamp" | "antires" | "antiresamp" | "amp"
    );
    Ok(Measure {
        name,
        vector,
        kind,
        fresp,
    })
}

/// The signal a measure of this module measures (its vector, by name).
fn signal_name(kind: &MeasKind) -> &str {
    let e = match kind {
        MeasKind::Stat { expr, .. } | MeasKind::Find { expr, .. } => expr,
        MeasKind::When(MeasPoint::Cross { signal, .. }) => signal,
        _ => return "",
    };
    match e {
        Expr::Ident(n) => n,
        _ => "",
    }
}

fn evaluate(kind: &MeasKind, plot: Plot, scale: &[f64], y: &[f64]) -> Option<f64> {
    let mut plot = plot.with_real(signal_name(kind), "", y.to_vec());
    plot.scale = scale.to_vec();
    crate::measure::measure(kind, &plot, &|_| None)
        .ok()
        .map(|m| m.value())
        .filter(|v| v.is_finite())
}

/// Evaluates a transient measure on a waveform `y(t)` (`t` non-decreasing, s).
pub fn eval_transient(kind: &MeasKind, t: &[f64], y: &[f64]) -> Option<f64> {
    evaluate(kind, Plot::new("", PlotKind::Tran, "time"), t, y)
}

/// Evaluates a frequency-response measure on `amp(ω)` (`omega` strictly increasing, in the
/// unit the measure's frequencies use; NaN amplitudes where there is no periodic response).
pub fn eval_fresp(kind: &MeasKind, omega: &[f64], amp: &[f64]) -> Option<f64> {
    evaluate(kind, Plot::new("", PlotKind::Other, "omega"), omega, amp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_into_the_meas_representation_and_rejects() {
        let m = parse_measure("F1 = res(v(v1), 2)").unwrap();
        assert_eq!(
            (m.name.as_str(), m.vector.as_str(), m.fresp),
            ("f1", "v(v1)", true)
        );
        assert!(matches!(
            &m.kind,
            MeasKind::Stat { stat: MeasStat::LocalMaxAt(2), expr: Expr::Ident(v), .. } if v == "v(v1)"
        ));
        let m = parse_measure("t=when(v(a,b), 0.5, fall, 3)").unwrap();
        assert_eq!((m.vector.as_str(), m.fresp), ("v(a,b)", false));
        assert!(matches!(
            &m.kind,
            MeasKind::When(MeasPoint::Cross {
                level: Expr::Number(l),
                crossing: Some(Crossing::Fall(CrossingCount::Nth(3))),
                td: None,
                ..
            }) if *l == 0.5
        ));
        let m = parse_measure("r=rms(v(out), 1m, 2m)").unwrap();
        assert!(matches!(
            &m.kind,
            MeasKind::Stat { stat: MeasStat::Rms, window: MeasWindow { from: Some(Expr::Number(a)), to: Some(Expr::Number(b)), .. }, .. }
                if *a == 1e-3 && *b == 2e-3
        ));
        for bad in [
            "f1",
            "1f=max(v(a))",
            "f=foo(v(a))",
            "f=res(v(a))",
            "f=res(v(a), 0)",
            "f=rms(v(a), 2m, 1m)",
            "f=when(v(a), 1, up)",
            "f=max(v(a)",
            "f=amp(v(a), -3)",
        ] {
            assert!(parse_measure(bad).is_err(), "{bad}");
        }
    }

    /// A sine of amplitude 2 over 3 whole periods: max, min, pp, rms = 2/√2, avg = 0,
    /// at(T/4) = 2, the 2nd rising crossing of 0 at one period (t = 0 starts on 0 and
    /// rises: the first, as ngspice counts it) (dense sampling, so the tolerances are those of linear interpolation on
    /// 3000 points).
    #[test]
    fn transient_measures_of_a_sine() {
        let n = 3001;
        let t: Vec<f64> = (0..n).map(|i| 3.0 * i as f64 / (n - 1) as f64).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&x| 2.0 * (2.0 * std::f64::consts::PI * x).sin())
            .collect();
        let e = |s: &str| eval_transient(&parse_measure(s).unwrap().kind, &t, &y);
        assert!((e("m=max(v(a))").unwrap() - 2.0).abs() < 1e-4);
        assert!((e("m=pp(v(a))").unwrap() - 4.0).abs() < 1e-4);
        assert!((e("m=rms(v(a))").unwrap() - 2f64.sqrt()).abs() < 1e-5);
        assert!(e("m=avg(v(a))").unwrap().abs() < 1e-9);
        assert!((e("m=at(v(a), 0.25)").unwrap() - 2.0).abs() < 1e-4);
        assert!((e("m=when(v(a), 0, rise, 2)").unwrap() - 1.0).abs() < 1e-9);
        assert!(e("m=when(v(a), 0, rise, 1)").unwrap().abs() < 1e-12);
        assert_eq!(e("m=when(v(a), 3)"), None);
        assert_eq!(e("m=at(v(a), 4)"), None);
        assert_eq!(e("m=max(v(a), 1, 4)"), None);
    }

    /// Resonances of a curve with two peaks (at 2 and 6) and a dip between (at 4),
    /// sampled exactly on them: the parabola refinement returns the grid points.
    #[test]
    fn frequency_response_measures() {
        let w: Vec<f64> = (0..=16).map(|i| i as f64 * 0.5).collect();
        let a: Vec<f64> = w
            .iter()
            .map(|&x| 2.0 + (std::f64::consts::PI * x / 4.0).sin())
            .collect();
        let e = |s: &str| eval_fresp(&parse_measure(s).unwrap().kind, &w, &a);
        assert!((e("f=res(v(a), 1)").unwrap() - 2.0).abs() < 1e-2);
        assert!((e("f=resamp(v(a), 1)").unwrap() - 3.0).abs() < 1e-2);
        assert!((e("f=antires(v(a), 1)").unwrap() - 6.0).abs() < 1e-2);
        assert!((e("f=antiresamp(v(a), 1)").unwrap() - 1.0).abs() < 1e-2);
        assert_eq!(e("f=res(v(a), 3)"), None);
        assert_eq!(e("f=amp(v(a), 1.25)"), Some(0.5 * (a[2] + a[3])));
        assert_eq!(e("f=amp(v(a), 9)"), None);
    }
}
