//! Transient analysis: trapezoidal or Gear (BDF, orders 1–6) integration
//! with variable steps controlled by the local truncation error, breakpoints
//! at source corners, step rejection, TMAX and UIC.
//!
//! The truncation error of every capacitor-node voltage and inductor current is
//! estimated from the divided difference of order p + 1 over the new point and
//! the p + 1 accepted points before it (p = order of the step): LTE ≈
//! C·h^(p+1)·x^(p+1), with C = 1/2 for backward Euler, 1/12 for trapezoidal
//! and β_p/(p+1) for Gear order p (2/9 at p = 2). A step is accepted when
//! LTE ≤ trtol·(reltol·|x| + tol) for each of them (tol = vntol for
//! voltages, abstol for currents); the next step is chosen from the same
//! estimate.
//!
//! The trapezoidal rule maps a fast mode λ with λ·h ≫ 1 to a sign-alternating
//! one whose amplitude changes by (1 + λh/2)/(1 − λh/2) ≈ −(1 + 4/(λh)) per
//! step: it grows when λ > 0 (the AD633 macromodel's common-mode loop has
//! such a mode, λ ≈ +8.8e8 /s) and barely decays when λ < 0. Once that
//! ringing limits the step, each smaller step makes it grow faster and the
//! step collapses. Unless `.options method=` is given, an error-controlled
//! trapezoidal run that sees it (alternating third differences on the
//! step-limiting unknown while the step falls fourfold) switches to Gear-2
//! (which damps such modes
//! by ≈ 1/(λh) per step) for [`GEAR_WINDOW_STEPS`] steps, then back; the
//! switches are reported in [`TransientResult::switches`].

use super::{Method, OperatingPoint};
use super::{NewtonParams, System, Tolerances, operating_point_with};
use crate::devices::{AnalysisMode, EdgeKind, Integration, MAX_ORDER};
use crate::error::SimError;
use crate::mna::UnknownKind;

/// The settings of one transient run (`.tran TSTEP TSTOP [TSTART [TMAX]] [UIC]`).
#[derive(Clone, Debug, PartialEq)]
pub struct TransientOptions {
    /// Printing increment, s; also bounds the first step.
    pub tstep: f64,
    /// Final time, s.
    pub tstop: f64,
    /// Output starts here, s (the simulation always starts at 0).
    pub tstart: f64,
    /// Maximum step, s; default min(TSTEP, (TSTOP − TSTART)/50).
    pub tmax: Option<f64>,
    /// Skip the operating point; start from initial conditions.
    pub uic: bool,
    /// Node initial conditions (`.ic`), as (unknown index, volts).
    pub ic: Vec<(usize, f64)>,
    /// Prescribed step ends, s, increasing, in (0, TSTOP] (empty: steps
    /// chosen by truncation error). When given, every step ends on the next
    /// of them and no step is rejected for its truncation error; a Newton
    /// failure still cuts a step, which then resumes towards the same point.
    pub grid: Vec<f64>,
}

impl TransientOptions {
    /// `.tran tstep tstop` with everything else default.
    pub fn new(tstep: f64, tstop: f64) -> Self {
        TransientOptions {
            tstep,
            tstop,
            tstart: 0.0,
            tmax: None,
            uic: false,
            ic: Vec::new(),
            grid: Vec::new(),
        }
    }
    /// The maximum step in force, s.
    pub fn max_step(&self) -> f64 {
        self.tmax
            .unwrap_or_else(|| self.tstep.min((self.tstop - self.tstart) / 50.0))
            .min(self.tstop)
    }
}

/// What a transient run produced besides the waveforms it streamed.
#[derive(Clone, Debug, PartialEq)]
pub struct TransientResult {
    /// The operating point it started from (None with UIC).
    pub op: Option<OperatingPoint>,
    /// The solution at TSTOP.
    pub final_x: Vec<f64>,
    /// Accepted time points (including t = 0).
    pub points: usize,
    /// Automatic switches from the trapezoidal rule to Gear-2 and back, in
    /// time order (empty when none was needed or the method was given).
    pub switches: Vec<MethodSwitch>,
}

/// One automatic switch of a trapezoidal transient to Gear-2 and back.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodSwitch {
    /// Time of the last trapezoidal point, s; Gear-2 steps follow it.
    pub at: f64,
    /// The unknown whose sign-alternating differences limited the step, as
    /// a vector name (`v(x1.xm1.16)`, `i(vdd)`).
    pub unknown: String,
    /// Time at which the trapezoidal rule resumed, s; `None` when the run
    /// kept Gear-2 to TSTOP (after [`MAX_SWITCHES`] switches).
    pub back_at: Option<f64>,
}

impl MethodSwitch {
    /// One line for a run summary: `switched to Gear-2 at t = … s (…), back
    /// to trapezoidal at t = … s`.
    pub fn describe(&self) -> String {
        let back = match self.back_at {
            Some(b) => format!("back to trapezoidal at t = {b:.6e} s"),
            None => format!("kept to TSTOP (limit of {MAX_SWITCHES} switches reached)"),
        };
        format!(
            "switched to Gear-2 at t = {:.6e} s (growing trapezoidal ringing at {} shrinking the step), {back}",
            self.at, self.unknown
        )
    }
}

/// Accepted Gear-2 steps after an automatic switch (the first one backward
/// Euler) before the trapezoidal rule resumes. The mode that forced the
/// switch is damped by ≈ 1/(λh) per step, to round-off within a few.
pub const GEAR_WINDOW_STEPS: usize = 20;

/// Automatic switches per run; after the last one the run keeps Gear-2.
pub const MAX_SWITCHES: usize = 50;

/// Consecutive accepted trapezoidal steps that must show the ringing
/// before a switch: each shrinks the step, and the third differences of its
/// step-limiting unknown over the last `MAX_ORDER + 1` points alternate in
/// sign.
const RINGING_CONFIRM: usize = 3;

/// The factor by which the step must have shrunk since the ringing began
/// before a switch: a ringing that limits the step but does not collapse
/// it (the trapezoidal rule's undamped, non-growing ringing of an
/// algebraic loop at tight tolerances) is left alone.
const COLLAPSE_FACTOR: f64 = 4.0;

/// Where the automatic switch stands.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// The method of the options.
    Given,
    /// Gear-2 after a switch, with this many steps left in the window.
    Window(usize),
    /// Gear-2 to TSTOP (the switch limit was reached).
    GearToEnd,
}

/// Whether the third differences of unknown `i` over the accepted points
/// `hist` (newest first) alternate in sign at every step: the pattern of a
/// component (−1)^k·a, whose third difference ±8a is what the trapezoidal
/// rule's error estimate reads, over a smooth part whose third difference
/// keeps its sign.
fn alternates(hist: &[Vec<f64>], i: usize) -> bool {
    let third = |w: &[Vec<f64>]| w[0][i] - 3.0 * w[1][i] + 3.0 * w[2][i] - w[3][i];
    let d: Vec<f64> = hist.windows(4).map(third).collect();
    d.len() >= 2 && d.windows(2).all(|p| p[0] * p[1] < 0.0)
}

/// Receives each accepted time point: time (s) and the solution vector.
pub type TransientSink<'a> = dyn FnMut(f64, &[f64]) -> Result<(), SimError> + 'a;

/// Divided-difference truncation-error constant times (p+1)! for order `p`:
/// C·(p+1)! with C = 1/2 for backward Euler, 1/12 for the trapezoidal rule
/// and β_p/(p+1) for BDF-p (β_p = 1/(1 + 1/2 + … + 1/p); 2/9 for p = 2).
fn lte_factor(method: Method, order: usize) -> f64 {
    match (order, method) {
        (1, _) => 0.5 * 2.0,
        (_, Method::Trapezoidal) => 6.0 / 12.0,
        (p, Method::Gear) => {
            let harmonic: f64 = (1..=p).map(|j| 1.0 / j as f64).sum();
            (1..=p).map(|j| j as f64).product::<f64>() / harmonic
        }
    }
}

/// Largest ratio of one step to the one before at order `p`: 2 up to
/// order 2, and for Gear orders 3–6 ratios inside the bounds within which
/// variable-step BDF-p stays zero-stable when the steps grow steadily
/// (about 1.62, 1.28, 1.13 and 1.04 for p = 3 … 6).
fn step_growth_limit(order: usize) -> f64 {
    match order {
        0..=2 => 2.0,
        3 => 1.5,
        4 => 1.2,
        5 => 1.1,
        _ => 1.03,
    }
}

/// The integration order of the step after one at `order` was accepted,
/// with `points` accepted points in the history since the last restart,
/// and at most `max_order`: order 2 from the second step (as SPICE), then
/// one order more per step while the history holds the p + 1 points the
/// truncation-error estimate of order p reads.
pub(crate) fn next_order(order: usize, points: usize, max_order: usize) -> usize {
    if order < 2 {
        2.min(max_order)
    } else {
        (order + 1).min(max_order).min(points - 1).max(2)
    }
}

/// The integration formula of a step at `order` ending at `t_new` (s), with
/// the accepted times `past` (s, newest first; at least `order` of them).
pub(crate) fn step_integration(
    method: Method,
    order: usize,
    t_new: f64,
    past: &[f64],
) -> Integration {
    let h = t_new - past[0];
    match (order, method) {
        (1, _) => Integration::backward_euler(h),
        (_, Method::Trapezoidal) => Integration::trapezoidal(h),
        (p, Method::Gear) => Integration::bdf(t_new, &past[..p]),
    }
}

/// Where a transient starts.
#[derive(Clone, Debug, PartialEq)]
pub enum TransientStart {
    /// From the DC operating point, or from initial conditions with UIC.
    Default,
    /// From a given device state (charges and their derivatives, as the
    /// system's state vector) with `x` as the first guess of the solution.
    State {
        /// Guess of the solution at t = 0 (length n + 1).
        x: Vec<f64>,
        /// The device state vector at t = 0.
        state: Vec<f64>,
    },
}

/// Runs a transient analysis, calling `sink(t, x)` at t = 0 (if TSTART = 0)
/// and at every accepted time point with t ≥ TSTART. If the run fails, every
/// point already passed to `sink` stays valid.
pub fn transient(
    sys: &mut System,
    opts: &TransientOptions,
    sink: &mut TransientSink,
) -> Result<TransientResult, SimError> {
    transient_from(sys, opts, &TransientStart::Default, sink)
}

/// [`transient`] from a chosen start.
pub fn transient_from(
    sys: &mut System,
    opts: &TransientOptions,
    start: &TransientStart,
    sink: &mut TransientSink,
) -> Result<TransientResult, SimError> {
    let tol = sys.options.tolerances();
    transient_with(sys, opts, start, tol, sink)
}

/// [`transient_from`] to the tolerances `tol` (Newton at every time point and
/// at the operating point, and the truncation-error control) instead of the
/// netlist's.
pub fn transient_with(
    sys: &mut System,
    opts: &TransientOptions,
    start: &TransientStart,
    tol: Tolerances,
    sink: &mut TransientSink,
) -> Result<TransientResult, SimError> {
    if !(opts.tstop > 0.0 && opts.tstop.is_finite()) {
        return Err(SimError::Analysis(format!(
            "TSTOP must be positive and finite, got {}",
            opts.tstop
        )));
    }
    if !(opts.tstep > 0.0 && opts.tstep.is_finite()) {
        return Err(SimError::Analysis(format!(
            "TSTEP must be positive and finite, got {}",
            opts.tstep
        )));
    }
    if !(0.0..opts.tstop).contains(&opts.tstart) {
        return Err(SimError::Analysis(format!(
            "TSTART must lie in [0, TSTOP), got {} with TSTOP = {}",
            opts.tstart, opts.tstop
        )));
    }
    let hmax = opts.max_step();
    if hmax.is_nan() || hmax <= 0.0 {
        return Err(SimError::Analysis(format!(
            "TMAX must be positive, got {hmax}"
        )));
    }
    let hmin = (hmax * 1e-11).max(opts.tstop * 1e-15);
    let n = sys.size();
    if sys.options.max_points > 0 {
        let est = (opts.tstop / hmax).ceil();
        if est > sys.options.max_points as f64 {
            return Err(SimError::Analysis(format!(
                "the run needs at least {est:.0} time points (TSTOP/TMAX), more than the limit of {}",
                sys.options.max_points
            )));
        }
    }

    // Initial point.
    let (op, x0) = if let TransientStart::State { x, state } = start {
        if x.len() != n + 1 || state.len() != sys.accepted_state().len() {
            return Err(SimError::Analysis(
                "transient start state has the wrong size".into(),
            ));
        }
        sys.accepted_state_mut().copy_from_slice(state);
        sys.duplicate_accepted_state();
        (None, x.clone())
    } else if opts.uic {
        // Start from the .ic node voltages; a grounded capacitor's IC= also
        // sets its node when no .ic names it, so the t = 0 point is consistent.
        let mut x = vec![0.0; n + 1];
        let mut set = vec![false; n + 1];
        for &(i, v) in &opts.ic {
            x[i] = v;
            set[i] = true;
        }
        for d in sys.circuit().devices() {
            match d.initial_voltage() {
                Some((a, 0, v)) if a != 0 && !set[a] => {
                    x[a] = v;
                    set[a] = true;
                }
                Some((0, b, v)) if b != 0 && !set[b] => {
                    x[b] = -v;
                    set[b] = true;
                }
                _ => {}
            }
        }
        sys.set_initial_state(&x);
        (None, x)
    } else {
        // .ic without UIC holds the named nodes during the operating point;
        // the transient then starts from that solution.
        sys.set_forced_voltages(opts.ic.clone());
        let op = operating_point_with(sys, None, tol);
        sys.set_forced_voltages(Vec::new());
        let op = op?;
        let x = op.x.clone();
        (Some(op), x)
    };
    // The pivot sequence chosen for the operating point's matrices (junctions
    // at their initial guesses, no capacitances) is a poor one for the
    // transient's: choose it afresh at the first step.
    sys.forget_pivots();
    let method = sys.options.method;
    let auto_switch =
        sys.options.auto_switch && method == Method::Trapezoidal && opts.grid.is_empty();
    let mut phase = Phase::Given;
    let mut switches: Vec<MethodSwitch> = Vec::new();
    let mut ringing_steps = 0usize;
    let mut ringing_onset_h = 0.0f64;
    let Tolerances {
        reltol,
        vntol,
        abstol,
        trtol,
    } = tol;
    let atol: Vec<f64> = (0..=n)
        .map(|i| {
            if i > 0 && sys.kind(i) == UnknownKind::Current {
                abstol
            } else {
                vntol
            }
        })
        .collect();

    // Truncation error is controlled on the voltages of nodes with a
    // capacitor and on inductor currents: the circuit's states. Algebraic
    // unknowns (source branch currents, nodes without capacitance) follow
    // them and would only hold the step down through their absolute
    // tolerances, or through round-off where they are fast but unimportant.
    let mut lte_mask = vec![false; n + 1];
    {
        let mut edges = Vec::new();
        for d in sys.circuit().devices() {
            edges.clear();
            d.edges(&mut edges);
            for e in &edges {
                match e.kind {
                    EdgeKind::Capacitive => {
                        lte_mask[e.a] = true;
                        lte_mask[e.b] = true;
                    }
                    EdgeKind::Inductive => {
                        if let Some(k) = d.branch() {
                            lte_mask[k] = true;
                        }
                    }
                    _ => {}
                }
            }
        }
        lte_mask[0] = false;
    }

    // Breakpoints: source corners and TSTOP.
    let mut bps = Vec::new();
    sys.breakpoints(0.0, opts.tstop, &mut bps);
    bps.push(opts.tstop);
    bps.retain(|t| t.is_finite());
    bps.sort_by(|a, b| a.total_cmp(b));
    bps.dedup_by(|a, b| (*a - *b).abs() <= hmin);
    let mut next_bp = 0;

    // History of accepted points, newest first: times and solutions (the
    // truncation error at order p reads p + 1 of them).
    const DEPTH: usize = MAX_ORDER + 1;
    let max_order = sys.options.max_order();
    let mut hist_t: Vec<f64> = Vec::with_capacity(DEPTH);
    let mut hist_x: Vec<Vec<f64>> = Vec::with_capacity(DEPTH);
    hist_t.push(0.0);
    hist_x.push(x0.clone());
    let mut spare: Vec<Vec<f64>> = Vec::new();

    let mut points = 0usize;
    if opts.tstart <= 0.0 {
        sink(0.0, &x0)?;
    }
    points += 1;
    sys.stats.accepted_steps += 1;

    let mut t = 0.0;
    let mut h = (opts.tstep.min(opts.tstop / 100.0) / 10.0).min(hmax);
    let mut order = 1usize; // first step (and the step after a breakpoint) is backward Euler
    let mut x = x0;
    let mut dd = [0.0f64; DEPTH + 1];
    let mut weights = [0.0f64; DEPTH];
    let mut tt = [0.0f64; DEPTH + 1];
    let max_iter = sys.options.itl4.max(3);

    let mut next_grid = 0;
    let mut cut = false;
    while t < opts.tstop - hmin {
        if !opts.grid.is_empty() {
            while next_grid < opts.grid.len() && opts.grid[next_grid] <= t + hmin {
                next_grid += 1;
            }
            let g = opts.grid.get(next_grid).copied().unwrap_or(opts.tstop);
            h = if cut { h.min(g - t) } else { g - t };
        }
        while next_bp < bps.len() && bps[next_bp] <= t + hmin {
            next_bp += 1;
        }
        let bp = bps.get(next_bp).copied().unwrap_or(opts.tstop);
        let mut hit_bp = false;
        if t + h >= bp - hmin {
            h = bp - t;
            hit_bp = true;
        } else if t + 1.5 * h > bp {
            h = 0.5 * (bp - t);
        }
        let step_method = if phase == Phase::Given {
            method
        } else {
            Method::Gear
        };
        let integration = step_integration(step_method, order, t + h, &hist_t);
        // Predictor: extrapolation through the last p + 1 accepted points
        // (error O(h^(p+1)), as order p needs), or fewer right after the
        // start or a corner.
        let npred = (order + 1).min(hist_x.len());
        if npred >= 2 {
            let tn = t + h;
            for j in 0..npred {
                let (mut num, mut den) = (1.0, 1.0);
                for m in 0..npred {
                    if m != j {
                        num *= tn - hist_t[m];
                        den *= hist_t[j] - hist_t[m];
                    }
                }
                weights[j] = num / den;
            }
            let xp = &hist_x[0];
            for i in 1..=n {
                let mut v = weights[0] * xp[i];
                for j in 1..npred {
                    v += weights[j] * hist_x[j][i];
                }
                x[i] = v;
            }
        } else {
            x.copy_from_slice(&hist_x[0]);
        }
        let params = NewtonParams {
            mode: AnalysisMode::Transient,
            time: t + h,
            integration,
            source_factor: 1.0,
            gshunt: 0.0,
            max_iter,
            init_junctions: false,
            modified: sys.options.modified_newton,
            tolerances: tol,
        };
        if let Err(f) = sys.newton(&mut x, &params) {
            if f == super::NewtonFailure::Interrupted {
                return Err(sys.interruption());
            }
            sys.stats.rejected_steps += 1;
            if matches!(f, super::NewtonFailure::NonFinite { .. }) && h <= hmin * 8.0 {
                return Err(SimError::NonFinite {
                    time: Some(t + h),
                    detail: sys.describe_failure(&f),
                });
            }
            h /= 8.0;
            cut = true;
            order = 1;
            if h < hmin {
                return Err(match f {
                    super::NewtonFailure::Singular { .. } => SimError::Singular {
                        time: Some(t),
                        detail: sys.describe_failure(&f),
                    },
                    _ => SimError::TimestepTooSmall {
                        time: t,
                        detail: sys.describe_failure(&f),
                    },
                });
            }
            continue;
        }

        // Truncation error from divided differences.
        let p = order;
        // The growth limit of the order the next step may take (one more
        // while the order ramps up).
        let growth = step_growth_limit((p + 1).min(max_order).max(p));
        let mut h_new = h * growth;
        // The unknown that limits the next step (0: none).
        let mut limiting = 0usize;
        if hist_x.len() > p && opts.grid.is_empty() {
            let npts = p + 2;
            tt[0] = t + h;
            tt[1..npts].copy_from_slice(&hist_t[..(npts - 1)]);
            let factor = lte_factor(step_method, p) * h.powi(p as i32 + 1);
            let mut worst = f64::INFINITY;
            for i in 1..=n {
                if !lte_mask[i] {
                    continue;
                }
                dd[0] = x[i];
                for k in 1..npts {
                    dd[k] = hist_x[k - 1][i];
                }
                for level in 1..npts {
                    for k in 0..npts - level {
                        dd[k] = (dd[k] - dd[k + 1]) / (tt[k] - tt[k + level]);
                    }
                }
                let lte = factor * dd[0].abs();
                let tol = trtol * (reltol * x[i].abs().max(hist_x[0][i].abs()) + atol[i]);
                if lte > 0.0 {
                    let r = tol / lte;
                    if r < worst {
                        worst = r;
                        limiting = i;
                    }
                }
            }
            if worst.is_finite() {
                // A safety factor of 0.9 on the estimate, then the order's
                // growth limit on the result.
                h_new = (h * worst.powf(1.0 / (p as f64 + 1.0)).clamp(0.125, 2.0) * 0.9)
                    .min(h * growth);
            }
            if worst < 1.0 && h > hmin * 1.01 {
                // Reject: the error is too large for this step.
                sys.stats.rejected_steps += 1;
                h = h_new.max(hmin);
                continue;
            }
        }

        // Devices' own step limits (a switch approaching its threshold).
        if opts.grid.is_empty() {
            let h_dev = sys.device_max_step(h);
            if h_dev < 0.9 * h && h > hmin * 1.01 {
                sys.stats.rejected_steps += 1;
                h = h_dev.max(hmin);
                continue;
            }
            h_new = h_new.min(h_dev);
        }

        // Accept.
        cut = false;
        t += h;
        sys.accept_state();
        sys.stats.accepted_steps += 1;
        if t >= opts.tstart {
            sink(t, &x)?;
        }
        points += 1;
        let mut newest = spare.pop().unwrap_or_else(|| vec![0.0; n + 1]);
        newest.copy_from_slice(&x);
        hist_t.insert(0, t);
        hist_x.insert(0, newest);
        if hist_x.len() > DEPTH {
            hist_t.pop();
            if let Some(v) = hist_x.pop() {
                spare.push(v);
            }
        }
        // The automatic switch: to Gear-2 when the trapezoidal rule's ringing
        // has limited and shrunk the step for RINGING_CONFIRM steps or more,
        // by COLLAPSE_FACTOR since it began; back after GEAR_WINDOW_STEPS.
        let mut switched = false;
        if auto_switch {
            match phase {
                Phase::Given => {
                    let ringing = p == 2
                        && limiting > 0
                        && h_new < h
                        && hist_x.len() == DEPTH
                        && alternates(&hist_x, limiting);
                    if !ringing {
                        ringing_steps = 0;
                    } else {
                        if ringing_steps == 0 {
                            ringing_onset_h = h;
                        }
                        ringing_steps += 1;
                    }
                    if ringing_steps >= RINGING_CONFIRM && h * COLLAPSE_FACTOR <= ringing_onset_h {
                        ringing_steps = 0;
                        switched = true;
                        phase = if switches.len() + 1 < MAX_SWITCHES {
                            Phase::Window(GEAR_WINDOW_STEPS)
                        } else {
                            Phase::GearToEnd
                        };
                        switches.push(MethodSwitch {
                            at: t,
                            unknown: sys.circuit().unknowns()[limiting - 1].vector_name(),
                            back_at: None,
                        });
                    }
                }
                Phase::Window(left) if left > 1 => phase = Phase::Window(left - 1),
                Phase::Window(_) => {
                    phase = Phase::Given;
                    if let Some(s) = switches.last_mut() {
                        s.back_at = Some(t);
                    }
                }
                Phase::GearToEnd => {}
            }
        }
        if hit_bp || switched {
            // Restart at order 1 after a corner or a switch to Gear-2, with
            // history from here only (the ringing points are not read again).
            order = 1;
            hist_t.truncate(1);
            while hist_x.len() > 1 {
                if let Some(v) = hist_x.pop() {
                    spare.push(v);
                }
            }
            if hit_bp {
                let gap = bps.get(next_bp + 1).map(|b| b - t).unwrap_or(hmax);
                h = h_new.min(hmax).min(0.1 * gap).max(hmin * 10.0);
            } else {
                h = h_new.min(hmax);
            }
        } else {
            order = next_order(order, hist_x.len(), max_order);
            h = h_new.min(hmax);
        }
    }
    Ok(TransientResult {
        op,
        final_x: x,
        points,
        switches,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seven points newest first: a smooth ramp-and-curve plus `a`·(−1)^k.
    fn points(a: f64) -> Vec<Vec<f64>> {
        (0..7)
            .map(|k| {
                let t = -(k as f64) * 1e-3;
                vec![0.0, 1.0 + 2.0 * t + 30.0 * t * t * t + a * (-1f64).powi(k)]
            })
            .collect()
    }

    #[test]
    fn ringing_shows_in_alternating_third_differences() {
        // Smooth part: third difference 6·30·(1e-3)³ = 1.8e-7 of one sign.
        assert!(!alternates(&points(0.0), 1));
        // A ringing part of 1e-7 gives ±8e-7, which dominates it.
        assert!(alternates(&points(1e-7), 1));
        // A small one (third difference 8e-10) does not.
        assert!(!alternates(&points(1e-10), 1));
        // Too few points to tell.
        assert!(!alternates(&points(1e-7)[..4], 1));
    }

    #[test]
    fn a_switch_is_described_with_both_times() {
        let mut s = MethodSwitch {
            at: 0.25,
            unknown: "v(x1.xm1.16)".into(),
            back_at: Some(0.2501),
        };
        assert_eq!(
            s.describe(),
            "switched to Gear-2 at t = 2.500000e-1 s (growing trapezoidal ringing at v(x1.xm1.16) shrinking the step), back to trapezoidal at t = 2.501000e-1 s"
        );
        s.back_at = None;
        assert!(
            s.describe()
                .ends_with("kept to TSTOP (limit of 50 switches reached)")
        );
    }
}
