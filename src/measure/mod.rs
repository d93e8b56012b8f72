//! The measurement engine: `.meas`/`.measure` and `resona mc --measure` are evaluated
//! here, by the same code, on a [`Plot`] (a scale and named vectors, real or complex).
//!
//! A measurement is a [`MeasKind`] (the `.meas` grammar's representation, see
//! `docs/netlist.md`; `mc --measure` parses into it too). [`measure`] evaluates one
//! against a plot; [`measure_plot`] evaluates a deck's measurements for one analysis,
//! each at most once, in deck order, a name used by another being evaluated first
//! (so `PARAM='f_hi-f_lo'` may follow or precede the measures it uses; a cycle is a
//! failure). A measurement that cannot be evaluated is a failure with its reason; it
//! never panics.
//!
//! Conventions (abscissa = the plot's scale: s, Hz or the swept value):
//! - between samples a waveform is the straight line through them (SPICE);
//! - a **crossing** of `signal = level` (the level a value or another signal) is a change
//!   of side between samples (see `wave::crossings`; touching the level is not one,
//!   leaving it after starting on it is, as in ngspice);
//!   `RISE/FALL/CROSS=N` picks the N-th rising / falling / any, `=LAST` the last, none
//!   given the first of either; only crossings in the window `[max(FROM, TD), TO]`
//!   count;
//! - **statistics** over `[max(FROM, TD), TO]` (default: the whole scale), the ends
//!   interpolated: `AVG` = ∫y/width, `RMS` = √(∫y²/width), `INTEG` = ∫y (trapezoidal:
//!   exact for the polyline), `MIN`/`MAX` and their abscissae, `PP` = max − min;
//! - `DERIV` is the derivative of the parabola through the three samples nearest to
//!   the point (second order);
//! - a window or point outside the data is a failure, not a clipped result.

pub mod four;
pub mod report;
pub(crate) mod signal;
mod wave;

use crate::expr::{Env, EvalError, Expr};
pub use crate::netlist::{
    Crossing, CrossingCount, MeasAnalysis, MeasKind, MeasPoint, MeasStat, MeasWindow, Measure,
};
use crate::output::{Plot, PlotKind};
use signal::{Names, eval_real, uses_vectors};
use std::cell::RefCell;
use wave::{Edge, Order};

/// The value of a measurement and what ngspice prints beside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measured {
    /// `TRIG ... TARG ...`: `targ − trig`.
    Interval {
        /// targ − trig (abscissa units).
        value: f64,
        /// Abscissa of the trigger.
        trig: f64,
        /// Abscissa of the target.
        targ: f64,
    },
    /// `WHEN ...`: the abscissa.
    When {
        /// Where the condition is met.
        at: f64,
    },
    /// `FIND ... WHEN|AT`: the value there.
    Find {
        /// The value found.
        value: f64,
        /// Where.
        at: f64,
    },
    /// `DERIV ... WHEN|AT`: the derivative there (per abscissa unit).
    Deriv {
        /// d(expr)/d(abscissa).
        value: f64,
        /// Where.
        at: f64,
    },
    /// A statistic over `[from, to]`.
    Stat {
        /// Which.
        stat: MeasStat,
        /// Its value (for `MIN_AT`, `MAX_AT` and the local-extremum abscissae: the
        /// abscissa).
        value: f64,
        /// Start of the window.
        from: f64,
        /// End of the window.
        to: f64,
        /// For MIN/MAX (and their `_AT` forms, local extrema): the abscissa of the
        /// extremum; `with` is then its value.
        at: Option<f64>,
        /// For MIN_AT/MAX_AT: the extremum's value.
        with: Option<f64>,
    },
    /// `PARAM`: the expression's value.
    Param {
        /// The value.
        value: f64,
    },
}

impl Measured {
    /// The measurement's result: what a `PARAM` or a CSV sees.
    pub fn value(&self) -> f64 {
        match *self {
            Measured::Interval { value, .. }
            | Measured::Find { value, .. }
            | Measured::Deriv { value, .. }
            | Measured::Stat { value, .. }
            | Measured::Param { value } => value,
            Measured::When { at } => at,
        }
    }
}

/// One measurement's outcome, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasResult {
    /// The measurement's name (lower case).
    pub name: String,
    /// The value, or why there is none.
    pub outcome: Result<Measured, String>,
}

/// The analysis a plot of `kind` answers, for `.meas` selection.
pub fn analysis_of(kind: PlotKind) -> Option<MeasAnalysis> {
    match kind {
        PlotKind::Tran => Some(MeasAnalysis::Tran),
        PlotKind::Ac => Some(MeasAnalysis::Ac),
        PlotKind::Dc => Some(MeasAnalysis::Dc),
        PlotKind::Op | PlotKind::Other => None,
    }
}

/// True when `m` applies to a plot of `kind`: its analysis word names it, or it has
/// none (LTspice: every analysis).
pub fn applies(m: &Measure, kind: PlotKind) -> bool {
    match m.analysis {
        None => analysis_of(kind).is_some(),
        Some(a) => analysis_of(kind) == Some(a),
    }
}

/// Evaluates one measurement on `plot`. `scalar` supplies the names that are not
/// vectors: parameters and other measurements' results (`Some(Err)` for one that
/// failed).
pub fn measure(
    kind: &MeasKind,
    plot: &Plot,
    scalar: &dyn Fn(&str) -> Option<Result<f64, String>>,
) -> Result<Measured, String> {
    struct F<'a>(&'a dyn Fn(&str) -> Option<Result<f64, String>>);
    impl Names for F<'_> {
        fn scalar(&self, name: &str) -> Option<Result<f64, String>> {
            (self.0)(name)
        }
    }
    evaluate(kind, plot, &F(scalar))
}

/// Evaluates the measurements of `measures` that apply to `plot` (see [`applies`]),
/// in order. `params` gives the deck's `.param` values (and whatever else the caller
/// wants visible, e.g. results of an earlier analysis); measurement names shadow them.
pub fn measure_plot(
    measures: &[Measure],
    plot: &Plot,
    params: &dyn Fn(&str) -> Option<f64>,
) -> Vec<MeasResult> {
    let chosen: Vec<&Measure> = measures.iter().filter(|m| applies(m, plot.kind)).collect();
    let r = Resolver {
        measures: &chosen,
        plot,
        params,
        state: RefCell::new(vec![State::Pending; chosen.len()]),
    };
    (0..chosen.len())
        .map(|i| {
            let first = chosen[..i].iter().find(|m| m.name == chosen[i].name);
            let outcome = match first {
                Some(f) => Err(format!(
                    "the name '{}' is already taken by the measurement at {}",
                    f.name, f.loc
                )),
                None => r.result(i),
            };
            MeasResult {
                name: chosen[i].name.clone(),
                outcome,
            }
        })
        .collect()
}

#[derive(Clone)]
enum State {
    Pending,
    Busy,
    Done(Result<Measured, String>),
}

struct Resolver<'a> {
    measures: &'a [&'a Measure],
    plot: &'a Plot,
    params: &'a dyn Fn(&str) -> Option<f64>,
    state: RefCell<Vec<State>>,
}

impl Resolver<'_> {
    fn result(&self, i: usize) -> Result<Measured, String> {
        let st = self.state.borrow()[i].clone();
        match st {
            State::Done(r) => r,
            State::Busy => Err(format!("'{}' depends on itself", self.measures[i].name)),
            State::Pending => {
                self.state.borrow_mut()[i] = State::Busy;
                let r = evaluate(&self.measures[i].kind, self.plot, self);
                self.state.borrow_mut()[i] = State::Done(r.clone());
                r
            }
        }
    }
}

impl Names for Resolver<'_> {
    fn scalar(&self, name: &str) -> Option<Result<f64, String>> {
        match self.measures.iter().position(|m| m.name == name) {
            Some(i) => Some(match self.result(i) {
                Ok(m) => Ok(m.value()),
                Err(_) if matches!(self.state.borrow()[i], State::Busy) => {
                    Err(format!("'{name}' depends on itself"))
                }
                // A cycle through `name` is this measurement's cycle too.
                Err(why) if why.contains("depends on itself") => Err(why),
                Err(_) => Err(format!("it uses '{name}', which failed")),
            }),
            None => (self.params)(name).map(Ok),
        }
    }
}

/// The scalar value of `e` (a number, parameter or measurement): `AT=`, `VAL=`, `TD=`,
/// `FROM=`, `TO=` and `PARAM=` take these. `what` names the clause in messages.
fn scalar(e: &Expr, names: &dyn Names, what: &str) -> Result<f64, String> {
    struct E<'a> {
        names: &'a dyn Names,
        failed: RefCell<Option<String>>,
    }
    impl Env for E<'_> {
        fn param(&self, name: &str) -> Option<f64> {
            match self.names.scalar(name)? {
                Ok(v) => Some(v),
                Err(why) => {
                    self.failed.borrow_mut().get_or_insert(why);
                    None
                }
            }
        }
    }
    let env = E {
        names,
        failed: RefCell::new(None),
    };
    match e.eval(&env) {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("{what}{e} is {v}")),
        Err(err) => Err(match (env.failed.into_inner(), err) {
            (Some(why), _) => why,
            (None, EvalError::UndefinedParam(n)) => {
                format!("{what}{e}: '{n}' is neither a measurement nor a parameter")
            }
            (None, EvalError::UnknownVoltage(_) | EvalError::UnknownCurrent(_)) => {
                format!("{what}{e}: takes numbers, parameters and measurements, not vectors")
            }
            (None, err) => format!("{what}{e}: {err}"),
        }),
    }
}

fn optional(e: &Option<Expr>, names: &dyn Names, what: &str) -> Result<Option<f64>, String> {
    e.as_ref().map(|e| scalar(e, names, what)).transpose()
}

/// The scale's direction, or a failure naming the point that breaks it.
fn scale_order(plot: &Plot) -> Result<Order, String> {
    if plot.scale.is_empty() {
        return Err(format!("the {} has no points", plot.name.to_lowercase()));
    }
    wave::order(&plot.scale).map_err(|i| {
        format!(
            "the scale {} is not monotonic at point {i} ({} = {:e}); measure each sweep of a nested or stepped analysis on its own",
            plot.scale_name, plot.scale_name, plot.scale[i]
        )
    })
}

/// `[lo, hi]` of a window given by optional ends, `td` delaying the start.
fn bounds(
    plot: &Plot,
    from: Option<f64>,
    to: Option<f64>,
    td: Option<f64>,
) -> Result<(f64, f64), String> {
    let (s0, s1) = wave::span(&plot.scale).expect("a non-empty scale");
    let (mut lo, mut hi) = (from.unwrap_or(s0), to.unwrap_or(s1));
    if lo > hi {
        if plot.kind == PlotKind::Dc {
            // ngspice: a DC window is the range between the two values.
            std::mem::swap(&mut lo, &mut hi);
        } else {
            return Err(format!("FROM={lo:e} is after TO={hi:e}"));
        }
    }
    if let Some(td) = td {
        lo = lo.max(td);
    }
    if lo < s0 || hi > s1 || lo > hi {
        return Err(format!(
            "the window {lo:e} .. {hi:e} is not inside the {} ({} = {s0:e} .. {s1:e})",
            plot.name.to_lowercase(),
            plot.scale_name
        ));
    }
    Ok((lo, hi))
}

/// The abscissa of a point: `AT=x` or a crossing.
fn point(p: &MeasPoint, plot: &Plot, names: &dyn Names) -> Result<f64, String> {
    match p {
        MeasPoint::At(e) => {
            let x = scalar(e, names, "AT=")?;
            let (s0, s1) = wave::span(&plot.scale).ok_or("the plot has no points")?;
            if x < s0 || x > s1 {
                return Err(format!(
                    "AT={x:e} is outside the {} ({} = {s0:e} .. {s1:e})",
                    plot.name.to_lowercase(),
                    plot.scale_name
                ));
            }
            Ok(x)
        }
        MeasPoint::Cross {
            signal,
            level,
            td,
            crossing,
            from,
            to,
        } => {
            let order = scale_order(plot)?;
            let td = optional(td, names, "TD=")?;
            let from = optional(from, names, "FROM=")?;
            let to = optional(to, names, "TO=")?;
            let (lo, hi) = bounds(plot, from, to, td)?;
            let s = eval_real(signal, plot, names)?;
            let l = eval_real(level, plot, names)?;
            let d: Vec<f64> = s.iter().zip(&l).map(|(a, b)| a - b).collect();
            let (x, dd) = wave::window(&plot.scale, &d, order, lo, hi)
                .ok_or_else(|| format!("the window {lo:e} .. {hi:e} is outside the data"))?;
            let all = wave::crossings(&x, &dd);
            let pick = |edge: Option<Edge>, count: CrossingCount| {
                let mut it = all.iter().filter(|c| edge.is_none_or(|e| c.edge == e));
                match count {
                    CrossingCount::Nth(n) => it.nth((n as usize).checked_sub(1)?),
                    CrossingCount::Last => it.next_back(),
                }
            };
            let (edge, count) = match crossing {
                None => (None, CrossingCount::Nth(1)),
                Some(Crossing::Rise(c)) => (Some(Edge::Rise), *c),
                Some(Crossing::Fall(c)) => (Some(Edge::Fall), *c),
                Some(Crossing::Cross(c)) => (None, *c),
            };
            if let Some(c) = pick(edge, count) {
                return Ok(c.x);
            }
            let what = match edge {
                Some(Edge::Rise) => "rising ",
                Some(Edge::Fall) => "falling ",
                None => "",
            };
            let n = all
                .iter()
                .filter(|c| edge.is_none_or(|e| c.edge == e))
                .count();
            let which = match count {
                CrossingCount::Nth(k) => format!("crossing {k}"),
                CrossingCount::Last => "a last crossing".to_string(),
            };
            let range = {
                let (mn, mx) = s
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                        (a.min(v), b.max(v))
                    });
                format!("; {signal} spans {mn:e} .. {mx:e}")
            };
            Err(format!(
                "no {which}: {signal} crosses {level} {n} time(s) {what}in {} = {lo:e} .. {hi:e}{}",
                plot.scale_name,
                if n == 0 { range } else { String::new() }
            ))
        }
    }
}

/// The value of `e` at abscissa `x`.
fn value_at(e: &Expr, x: f64, plot: &Plot, names: &dyn Names) -> Result<f64, String> {
    let order = scale_order(plot)?;
    let y = eval_real(e, plot, names)?;
    wave::interpolate(&plot.scale, &y, order, x).ok_or_else(|| {
        format!(
            "{} = {x:e} is outside the {}",
            plot.scale_name,
            plot.name.to_lowercase()
        )
    })
}

fn finite(m: Measured, what: &str) -> Result<Measured, String> {
    let v = m.value();
    if v.is_finite() {
        Ok(m)
    } else {
        Err(format!("{what} is {v}"))
    }
}

fn evaluate(kind: &MeasKind, plot: &Plot, names: &dyn Names) -> Result<Measured, String> {
    match kind {
        MeasKind::TrigTarg { trig, targ } => {
            let tr = point(trig, plot, names).map_err(|e| format!("TRIG: {e}"))?;
            let ta = point(targ, plot, names).map_err(|e| format!("TARG: {e}"))?;
            finite(
                Measured::Interval {
                    value: ta - tr,
                    trig: tr,
                    targ: ta,
                },
                "the interval",
            )
        }
        MeasKind::When(p) => Ok(Measured::When {
            at: point(p, plot, names)?,
        }),
        MeasKind::Find { expr, at } => {
            let x = point(at, plot, names)?;
            let value = value_at(expr, x, plot, names)?;
            finite(Measured::Find { value, at: x }, &format!("{expr}"))
        }
        MeasKind::Deriv { expr, at } => {
            let x = point(at, plot, names)?;
            let order = scale_order(plot)?;
            let y = eval_real(expr, plot, names)?;
            let value = wave::derivative(&plot.scale, &y, order, x).ok_or_else(|| {
                format!(
                    "no derivative of {expr} at {} = {x:e} (too few distinct points)",
                    plot.scale_name
                )
            })?;
            finite(Measured::Deriv { value, at: x }, "the derivative")
        }
        MeasKind::Param(e) => {
            if uses_vectors(e, plot, names) {
                return Err(format!(
                    "PARAM='{e}' uses vectors; PARAM takes measurements and parameters (use FIND, AVG, ... for vectors)"
                ));
            }
            Ok(Measured::Param {
                value: scalar(e, names, "PARAM=")?,
            })
        }
        MeasKind::Stat { stat, expr, window } => stat_of(*stat, expr, window, plot, names),
    }
}

fn stat_of(
    stat: MeasStat,
    expr: &Expr,
    w: &MeasWindow,
    plot: &Plot,
    names: &dyn Names,
) -> Result<Measured, String> {
    let order = scale_order(plot)?;
    let mut from = optional(&w.from, names, "FROM=")?;
    let mut to = optional(&w.to, names, "TO=")?;
    if let Some(p) = &w.trig {
        from = Some(point(p, plot, names).map_err(|e| format!("TRIG: {e}"))?);
    }
    if let Some(p) = &w.targ {
        to = Some(point(p, plot, names).map_err(|e| format!("TARG: {e}"))?);
    }
    let td = optional(&w.td, names, "TD=")?;
    let (lo, hi) = bounds(plot, from, to, td)?;
    let y = eval_real(expr, plot, names)?;
    let whole = from.is_none() && to.is_none() && td.is_none();
    let (x, yy) = wave::window(&plot.scale, &y, order, lo, hi)
        .ok_or_else(|| format!("the window {lo:e} .. {hi:e} is outside the data"))?;
    let width = hi - lo;
    let mk = |value: f64, at: Option<f64>, with: Option<f64>| {
        finite(
            Measured::Stat {
                stat,
                value,
                from: lo,
                to: hi,
                at,
                with,
            },
            &format!("{stat:?} of {expr}").to_uppercase(),
        )
    };
    // The extremum (last of equal values, as ngspice); NaN samples are skipped.
    let extremum = |max: bool| -> Result<(f64, f64), String> {
        let mut best: Option<(f64, f64)> = None;
        for (&xi, &v) in x.iter().zip(&yy) {
            if v.is_nan() {
                continue;
            }
            if best.is_none_or(|(_, b)| if max { v >= b } else { v <= b }) {
                best = Some((xi, v));
            }
        }
        best.ok_or_else(|| format!("{expr} has no finite value in the window"))
    };
    let need_width = || {
        if width > 0.0 {
            Ok(())
        } else {
            Err(format!("the window {lo:e} .. {hi:e} has no width"))
        }
    };
    match stat {
        MeasStat::Avg => {
            need_width()?;
            mk(wave::integral(&x, &yy) / width, None, None)
        }
        MeasStat::Rms => {
            need_width()?;
            let sq: Vec<f64> = yy.iter().map(|v| v * v).collect();
            mk((wave::integral(&x, &sq) / width).sqrt(), None, None)
        }
        MeasStat::Integ => mk(wave::integral(&x, &yy), None, None),
        MeasStat::Max | MeasStat::Min => {
            let (at, v) = extremum(stat == MeasStat::Max)?;
            mk(v, Some(at), None)
        }
        MeasStat::MaxAt | MeasStat::MinAt => {
            let (at, v) = extremum(stat == MeasStat::MaxAt)?;
            mk(at, Some(at), Some(v))
        }
        MeasStat::Pp => {
            let (_, mx) = extremum(true)?;
            let (_, mn) = extremum(false)?;
            mk(mx - mn, None, None)
        }
        MeasStat::LocalMax(k)
        | MeasStat::LocalMaxAt(k)
        | MeasStat::LocalMin(k)
        | MeasStat::LocalMinAt(k) => {
            // On the samples themselves (no interpolated ends) when there is no window.
            let (sx, sy) = if whole {
                (plot.scale.clone(), y.clone())
            } else {
                (x.clone(), yy.clone())
            };
            let (sx, sy) = if order == Order::Descending {
                (
                    sx.into_iter().rev().collect(),
                    sy.into_iter().rev().collect(),
                )
            } else {
                (sx, sy)
            };
            if sx.windows(2).any(|p| p[1] <= p[0]) {
                return Err(format!(
                    "local extrema need a strictly increasing {}",
                    plot.scale_name
                ));
            }
            let max = matches!(stat, MeasStat::LocalMax(_) | MeasStat::LocalMaxAt(_));
            let want = if max {
                crate::response::ExtremumKind::Max
            } else {
                crate::response::ExtremumKind::Min
            };
            let found: Vec<_> = crate::response::find_extrema(&sx, &sy)
                .into_iter()
                .filter(|e| e.kind == want)
                .collect();
            let Some(e) = (k as usize).checked_sub(1).and_then(|i| found.get(i)) else {
                return Err(format!(
                    "{expr} has {} local {} in {} = {lo:e} .. {hi:e}, not {k}",
                    found.len(),
                    if max { "maxima" } else { "minima" },
                    plot.scale_name
                ));
            };
            match stat {
                MeasStat::LocalMax(_) | MeasStat::LocalMin(_) => mk(e.value, Some(e.omega), None),
                _ => mk(e.omega, Some(e.omega), Some(e.value)),
            }
        }
    }
}

#[cfg(test)]
mod tests;
