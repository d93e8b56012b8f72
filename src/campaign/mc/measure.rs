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

use crate::response::{ExtremumKind, find_extrema};

/// Which crossings `when` counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Edge {
    /// Upward through the level.
    Rise,
    /// Downward.
    Fall,
    /// Either.
    Cross,
}

/// What a measure computes.
#[derive(Debug, Clone, PartialEq)]
pub enum MeasureKind {
    /// Largest value in a window.
    Max(Window),
    /// Smallest value in a window.
    Min(Window),
    /// Max − min in a window.
    Pp(Window),
    /// Root mean square over a window.
    Rms(Window),
    /// Time average over a window.
    Avg(Window),
    /// Value at a time, s.
    At(f64),
    /// Time of the `count`-th crossing of `level`.
    When {
        /// The level (V or A).
        level: f64,
        /// Which crossings count.
        edge: Edge,
        /// 1-based.
        count: usize,
    },
    /// K-th resonance frequency (1-based).
    ResFreq(usize),
    /// K-th resonance amplitude.
    ResAmp(usize),
    /// K-th anti-resonance frequency.
    AntiResFreq(usize),
    /// K-th anti-resonance amplitude.
    AntiResAmp(usize),
    /// Amplitude at a frequency (rad/s, or Hz with `--hz`).
    AmpAt(f64),
}

/// A time window; `None` ends are the ends of the output.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Window {
    /// Start, s.
    pub from: Option<f64>,
    /// End, s.
    pub to: Option<f64>,
}

/// A named measure of one output vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Measure {
    /// Its name (a CSV column).
    pub name: String,
    /// The output vector, as written (`v(out)`).
    pub vector: String,
    /// What it computes.
    pub kind: MeasureKind,
}

impl Measure {
    /// True for measures of a frequency response, false for transient ones.
    pub fn is_fresp(&self) -> bool {
        matches!(
            self.kind,
            MeasureKind::ResFreq(_)
                | MeasureKind::ResAmp(_)
                | MeasureKind::AntiResFreq(_)
                | MeasureKind::AntiResAmp(_)
                | MeasureKind::AmpAt(_)
        )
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
    let window = || -> Result<Window, String> {
        match args.len() {
            1 => Ok(Window::default()),
            3 => {
                let (from, to) = (num(1, "FROM")?, num(2, "TO")?);
                if to <= from {
                    return Err(bad("the window needs FROM < TO"));
                }
                Ok(Window {
                    from: Some(from),
                    to: Some(to),
                })
            }
            _ => Err(bad(&format!(
                "{func} takes a vector and optionally FROM, TO (got {} arguments)",
                args.len()
            ))),
        }
    };
    let kind = match func.as_str() {
        "max" => MeasureKind::Max(window()?),
        "min" => MeasureKind::Min(window()?),
        "pp" => MeasureKind::Pp(window()?),
        "rms" => MeasureKind::Rms(window()?),
        "avg" => MeasureKind::Avg(window()?),
        "at" => {
            nargs(2, 2)?;
            MeasureKind::At(num(1, "a time T")?)
        }
        "when" => {
            nargs(2, 4)?;
            let level = num(1, "a LEVEL")?;
            let edge = match args.get(2).map(String::as_str) {
                None | Some("cross") => Edge::Cross,
                Some("rise") => Edge::Rise,
                Some("fall") => Edge::Fall,
                Some(o) => return Err(bad(&format!("'{o}': expected rise, fall or cross"))),
            };
            let count = if args.len() == 4 {
                count(3, "the crossing number N")?
            } else {
                1
            };
            MeasureKind::When { level, edge, count }
        }
        "res" | "resamp" | "antires" | "antiresamp" => {
            nargs(2, 2)?;
            let k = count(1, "the index K")?;
            match func.as_str() {
                "res" => MeasureKind::ResFreq(k),
                "resamp" => MeasureKind::ResAmp(k),
                "antires" => MeasureKind::AntiResFreq(k),
                _ => MeasureKind::AntiResAmp(k),
            }
        }
        "amp" => {
            nargs(2, 2)?;
            let w = num(1, "a frequency")?;
            if w <= 0.0 {
                return Err(bad("the frequency must be positive"));
            }
            MeasureKind::AmpAt(w)
        }
        _ => {
            return Err(bad(&format!(
                "unknown function '{func}' (transient: max, min, pp, rms, avg, at, when; \
                 frequency response: res, resamp, antires, antiresamp, amp)"
            )));
        }
    };
    Ok(Measure { name, vector, kind })
}

/// Linear interpolation of `(t, y)` at `x` (None outside `[t₀, t_last]`).
fn interpolate(t: &[f64], y: &[f64], x: f64) -> Option<f64> {
    if t.is_empty() || x < t[0] || x > t[t.len() - 1] || !x.is_finite() {
        return None;
    }
    let i = t.partition_point(|&v| v < x);
    if i < t.len() && t[i] == x {
        return Some(y[i]);
    }
    let (t0, t1, y0, y1) = (t[i - 1], t[i], y[i - 1], y[i]);
    if t1 == t0 {
        return Some(y1);
    }
    Some(y0 + (y1 - y0) * (x - t0) / (t1 - t0))
}

/// The samples inside `w` with the interpolated values at its ends.
fn windowed(t: &[f64], y: &[f64], w: &Window) -> Option<(Vec<f64>, Vec<f64>)> {
    if t.is_empty() {
        return None;
    }
    let from = w.from.unwrap_or(t[0]);
    let to = w.to.unwrap_or(t[t.len() - 1]);
    let ya = interpolate(t, y, from)?;
    let yb = interpolate(t, y, to)?;
    let mut tt = vec![from];
    let mut yy = vec![ya];
    for (&ti, &yi) in t.iter().zip(y) {
        if ti > from && ti < to {
            tt.push(ti);
            yy.push(yi);
        }
    }
    if to > from {
        tt.push(to);
        yy.push(yb);
    }
    Some((tt, yy))
}

/// Evaluates a transient measure on a waveform `y(t)` (`t` non-decreasing, s).
pub fn eval_transient(kind: &MeasureKind, t: &[f64], y: &[f64]) -> Option<f64> {
    let fold = |w: &Window, f: &dyn Fn(f64, f64) -> f64| -> Option<f64> {
        let (_, yy) = windowed(t, y, w)?;
        yy.into_iter().reduce(f)
    };
    let integral = |w: &Window, g: &dyn Fn(f64) -> f64| -> Option<f64> {
        let (tt, yy) = windowed(t, y, w)?;
        let span = tt[tt.len() - 1] - tt[0];
        if span <= 0.0 {
            return None;
        }
        let s: f64 = tt
            .windows(2)
            .zip(yy.windows(2))
            .map(|(a, b)| 0.5 * (a[1] - a[0]) * (g(b[0]) + g(b[1])))
            .sum();
        Some(s / span)
    };
    let v = match kind {
        MeasureKind::Max(w) => fold(w, &f64::max)?,
        MeasureKind::Min(w) => fold(w, &f64::min)?,
        MeasureKind::Pp(w) => fold(w, &f64::max)? - fold(w, &f64::min)?,
        MeasureKind::Rms(w) => integral(w, &|v| v * v)?.sqrt(),
        MeasureKind::Avg(w) => integral(w, &|v| v)?,
        MeasureKind::At(x) => interpolate(t, y, *x)?,
        MeasureKind::When { level, edge, count } => {
            let mut seen = 0;
            let mut found = None;
            for i in 1..t.len() {
                let (a, b) = (y[i - 1] - level, y[i] - level);
                let rising = a < 0.0 && b >= 0.0;
                let falling = a > 0.0 && b <= 0.0;
                let hit = match edge {
                    Edge::Rise => rising,
                    Edge::Fall => falling,
                    Edge::Cross => rising || falling,
                };
                if hit {
                    seen += 1;
                    if seen == *count {
                        found = Some(t[i - 1] + (t[i] - t[i - 1]) * a / (a - b));
                        break;
                    }
                }
            }
            found?
        }
        _ => return None,
    };
    v.is_finite().then_some(v)
}

/// Evaluates a frequency-response measure on `amp(ω)` (`omega` strictly increasing, in the
/// unit the measure's frequencies use; NaN amplitudes where there is no periodic response).
pub fn eval_fresp(kind: &MeasureKind, omega: &[f64], amp: &[f64]) -> Option<f64> {
    let nth = |want: ExtremumKind, k: usize| {
        find_extrema(omega, amp)
            .into_iter()
            .filter(|e| e.kind == want)
            .nth(k - 1)
    };
    let v = match kind {
        MeasureKind::ResFreq(k) => nth(ExtremumKind::Max, *k)?.omega,
        MeasureKind::ResAmp(k) => nth(ExtremumKind::Max, *k)?.value,
        MeasureKind::AntiResFreq(k) => nth(ExtremumKind::Min, *k)?.omega,
        MeasureKind::AntiResAmp(k) => nth(ExtremumKind::Min, *k)?.value,
        MeasureKind::AmpAt(w) => interpolate(omega, amp, *w)?,
        _ => return None,
    };
    v.is_finite().then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        let m = parse_measure("F1 = res(v(v1), 2)").unwrap();
        assert_eq!(
            (m.name.as_str(), m.vector.as_str(), &m.kind),
            ("f1", "v(v1)", &MeasureKind::ResFreq(2))
        );
        let m = parse_measure("t=when(v(a,b), 0.5, fall, 3)").unwrap();
        assert_eq!(m.vector, "v(a,b)");
        assert_eq!(
            m.kind,
            MeasureKind::When {
                level: 0.5,
                edge: Edge::Fall,
                count: 3
            }
        );
        let m = parse_measure("r=rms(v(out), 1m, 2m)").unwrap();
        assert_eq!(
            m.kind,
            MeasureKind::Rms(Window {
                from: Some(1e-3),
                to: Some(2e-3)
            })
        );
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
    /// at(T/4) = 2, the 2nd rising crossing of 0 at two periods (t = 0 starts at 0, not below) (dense sampling, so the
    /// tolerances are those of linear interpolation on 3000 points).
    #[test]
    fn transient_measures_of_a_sine() {
        let n = 3001;
        let t: Vec<f64> = (0..n).map(|i| 3.0 * i as f64 / (n - 1) as f64).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&x| 2.0 * (2.0 * std::f64::consts::PI * x).sin())
            .collect();
        let e = |k: MeasureKind| eval_transient(&k, &t, &y).unwrap();
        let w = Window::default();
        assert!((e(MeasureKind::Max(w)) - 2.0).abs() < 1e-4);
        assert!((e(MeasureKind::Pp(w)) - 4.0).abs() < 1e-4);
        assert!((e(MeasureKind::Rms(w)) - 2f64.sqrt()).abs() < 1e-5);
        assert!(e(MeasureKind::Avg(w)).abs() < 1e-9);
        assert!((e(MeasureKind::At(0.25)) - 2.0).abs() < 1e-4);
        let when = MeasureKind::When {
            level: 0.0,
            edge: Edge::Rise,
            count: 2,
        };
        assert!((e(when) - 2.0).abs() < 1e-9);
        let never = MeasureKind::When {
            level: 3.0,
            edge: Edge::Cross,
            count: 1,
        };
        assert_eq!(eval_transient(&never, &t, &y), None);
        assert_eq!(eval_transient(&MeasureKind::At(4.0), &t, &y), None);
    }
}
