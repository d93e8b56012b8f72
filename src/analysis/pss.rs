//! Periodic steady state of a circuit driven at a known period.
//!
//! The period map takes the device state at t = 0 (capacitor charges,
//! inductor fluxes) through one drive period with fixed steps (h = T/N: the
//! map is then smooth in its argument) to the state at t = T. Shooting-Newton
//! solves P(q) = q, each Newton step solving (I − M)Δq = P(q) − q with M the
//! monodromy matrix ∂P/∂q. Its eigenvalues are the Floquet multipliers, and
//! the orbit is stable when they all lie inside the unit circle.
//!
//! Two ways to solve the Newton equation, chosen by the number m of charges:
//!
//! - **dense** (m ≤ [`PssOptions::dense_shooting_states`]): M column by column
//!   from forward differences, one period per charge; every multiplier is
//!   reported.
//! - **matrix-free** (larger m, Telichevesky–Kundert–White style): restarted
//!   GMRES on (I − M)Δq = r, where each product M·v is one period integrated
//!   from the perturbed state q + εv (a directional finite difference). A
//!   Newton step then costs as many periods as GMRES iterations — a few tens
//!   for a lightly damped chain of hundreds of charges — instead of m. The
//!   directional difference is used rather than the exact sensitivity
//!   recursion through the stored step Jacobians because the device layer
//!   exposes the states only through the stamp, not their partial derivatives
//!   with respect to the history; the difference reuses the transient engine
//!   unchanged and is exact for linear charges. GMRES is right-preconditioned
//!   by a dense secant model B ≈ I − M kept from one solve to the next in the
//!   caller's [`PssCache`]: after each solve B is corrected to be exact on the Krylov
//!   directions just explored, so along a frequency sweep (where M changes
//!   little between neighbouring points) later solves need a few iterations
//!   instead of tens. The model only affects the iteration count: GMRES
//!   always applies the true I − M. The Floquet multipliers reported are the
//!   Ritz values of an Arnoldi run (12 to 60 steps, until the largest
//!   settles) on the linearised period map at the
//!   converged orbit (its exact derivative, one LU solve per step and
//!   product, no period integrated: `floquet.rs`): estimates of the dominant
//!   multipliers, not all m.
//!
//! When Newton does not converge the
//! analysis falls back to integrating period after period until every
//! charge repeats to within tol of its own oscillation amplitude; if that fails too the response is flagged as
//! not periodic (quasi-periodic or chaotic), never reported as a periodic
//! amplitude.

use super::System;
use super::floquet::linearised_multipliers;
use super::hb::{HbOptions, HbSolution, HbWorkspace, Spectrum, harmonic_balance_in};
use super::krylov::gmres;
use super::options::SimOptions;
use super::tran::{TransientOptions, TransientStart, transient_from};
use crate::error::SimError;
use crate::linalg::eigenvalues;
use nalgebra::{Complex, DMatrix, DVector};

/// Settings of a periodic-steady-state solve.
#[derive(Clone, Debug, PartialEq)]
pub struct PssOptions {
    /// The drive period T, s.
    pub period: f64,
    /// Fixed time steps per period (trapezoidal; default 1000).
    pub steps: usize,
    /// Periodicity tolerance: |q(T) − q(0)| ≤ tol·(amplitude of q) for every
    /// charge (default 1e-9).
    pub tol: f64,
    /// Shooting-Newton iteration limit (default 30: matrix-free Newton on
    /// stiff macromodels converges linearly, its products being differences).
    pub max_newton: usize,
    /// Largest state dimension solved by shooting (dense or matrix-free);
    /// larger circuits go straight to period-by-period integration (default
    /// 1 000 000).
    pub max_shooting_states: usize,
    /// Largest number of charges for which the monodromy matrix is formed
    /// densely (one period per charge); above it Newton's equation is solved
    /// matrix-free by GMRES (default 16).
    pub dense_shooting_states: usize,
    /// GMRES restart length of the matrix-free method (default 100); at most
    /// 3 restarts per Newton step.
    pub gmres_restart: usize,
    /// Period limit of the fallback integration (default 3000).
    pub max_periods: usize,
    /// Solve by harmonic balance instead of shooting (default `None`:
    /// shooting).
    pub harmonic_balance: Option<HbSettings>,
    /// Where shooting on `steps` uniform steps does not converge, try again
    /// on steps placed by truncation-error control (default false): one
    /// period is integrated from the start with the netlist's RELTOL and
    /// TRTOL, the largest step T/`steps`, and its time points are kept for
    /// every period of that solve, so the period map stays a fixed
    /// discretisation; a fast event (a macromodel stage switching within a
    /// fraction of a step) gets the short steps it needs. The fallback
    /// integration then chooses each period's steps by error control. False:
    /// `steps` uniform steps only, fallback on them too.
    pub error_controlled_grid: bool,
    /// The step ends in force (empty: uniform).
    grid: Vec<f64>,
}

/// Harmonic-balance settings of a periodic-steady-state solve
/// ([`PssOptions::harmonic_balance`], method in [`super::harmonic_balance`]).
///
/// The orbit is found in the frequency domain; its stability comes from the
/// time domain: the dominant Floquet multipliers of the trapezoidal period
/// map with `stability_steps` fixed steps, linearised about the orbit sampled
/// at those steps (estimated as the matrix-free shooting estimates them). When
/// harmonic balance does not converge (past the end of a resonance branch,
/// say) the solve falls back to shooting or integration from the time-domain
/// guess and restarts harmonic balance from that orbit.
#[derive(Clone, Debug, PartialEq)]
pub struct HbSettings {
    /// Harmonics K to start from (default 8); a guess with more keeps its own.
    pub harmonics: usize,
    /// Largest K (default 64).
    pub max_harmonics: usize,
    /// K is doubled while the solution's truncation (the largest magnitude
    /// of harmonic K relative to the largest AC amplitude, node voltages)
    /// exceeds this (default 1e-8).
    pub truncation: f64,
    /// Fixed steps per period of the linearised period map of the Floquet
    /// estimate (default 200); 0 skips it (`floquet_max` NaN, `stable` then
    /// only means periodic).
    pub stability_steps: usize,
}

impl Default for HbSettings {
    fn default() -> Self {
        HbSettings {
            harmonics: 8,
            max_harmonics: 64,
            truncation: 1e-8,
            stability_steps: 200,
        }
    }
}

impl PssOptions {
    /// Defaults for drive period `period` (s).
    pub fn new(period: f64) -> Self {
        PssOptions {
            period,
            steps: 1000,
            tol: 1e-9,
            max_newton: 30,
            max_shooting_states: 1_000_000,
            dense_shooting_states: 16,
            gmres_restart: 100,
            max_periods: 3000,
            harmonic_balance: None,
            error_controlled_grid: false,
            grid: Vec::new(),
        }
    }
}

/// A periodic orbit (or the last period of a non-periodic response).
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicOrbit {
    /// Solution at t = 0 (= t = T), index 0 = ground.
    pub x0: Vec<f64>,
    /// Device state at t = 0.
    pub state0: Vec<f64>,
    /// Time points of the recorded period, s, from 0 to T.
    pub times: Vec<f64>,
    /// Solutions at those time points.
    pub samples: Vec<Vec<f64>>,
    /// Floquet multipliers: all of them with the dense method, the dominant
    /// ones resolved by the Krylov space with the matrix-free method and
    /// after the fallback integration (the linearised map over its last
    /// period), none for an orbit that is not periodic.
    pub floquet: Vec<Complex<f64>>,
    /// Largest |multiplier| (NaN when not computed).
    pub max_multiplier: f64,
    /// Why the multipliers are unknown when an estimate was attempted and
    /// failed (a singular linearised step, an eigenvalue iteration that did
    /// not converge): one line each, empty otherwise.
    pub warnings: Vec<String>,
    /// A converged periodic orbit.
    pub periodic: bool,
    /// Periodic and attracting (all |μ| < 1, or reached by plain integration).
    pub stable: bool,
    /// Shooting-Newton iterations used.
    pub newton_iterations: usize,
    /// Drive periods integrated in total.
    pub periods: usize,
    /// "shooting" (dense monodromy), "matrix-free shooting" (GMRES),
    /// "integration" or "harmonic balance".
    pub method: &'static str,
    /// Final periodicity residual: max over charges of |q(T) − q(0)| /
    /// amplitude (harmonic balance: its last Newton update relative to the
    /// amplitude).
    pub residual: f64,
    /// The orbit's Fourier coefficients, when it was found by harmonic
    /// balance (or is to seed it: the fallback's orbit projected).
    pub spectrum: Option<Spectrum>,
}

impl PeriodicOrbit {
    /// Values of `f(x)` over the recorded period, with their times.
    pub fn waveform(&self, f: impl Fn(&[f64]) -> f64) -> (Vec<f64>, Vec<f64>) {
        (
            self.times.clone(),
            self.samples.iter().map(|x| f(x)).collect(),
        )
    }
}

struct PeriodResult {
    x_end: Vec<f64>,
    state_end: Vec<f64>,
    times: Vec<f64>,
    samples: Vec<Vec<f64>>,
}

/// Integrates one period from (x, state).
/// The outcome of [`damped_step`]: the accepted (start charges, period,
/// residual), if any, and the periods integrated to find it.
struct DampedStep {
    accepted: Option<(Vec<f64>, PeriodResult, f64)>,
    periods: usize,
}

/// Damped Newton update of the charges: tries `s0 + λ·delta` (delta per
/// entry of `charges`) for λ = 1, ½, … (6 tries), each started from the
/// end of `base`, and accepts the first whose periodicity residual is below
/// `res` or meets the tolerance.
#[allow(clippy::too_many_arguments)]
fn damped_step(
    sys: &mut System,
    o: &PssOptions,
    base: &PeriodResult,
    s0: &[f64],
    charges: &[usize],
    delta: &[f64],
    res: f64,
    residual: &dyn Fn(&[f64], &[f64]) -> f64,
) -> Result<DampedStep, SimError> {
    let mut lambda = 1.0;
    for tries in 1..=6 {
        let mut sn = s0.to_vec();
        for (i, &k) in charges.iter().enumerate() {
            sn[k] += lambda * delta[i];
        }
        // A trial state the integration cannot follow (Newton fails at
        // some time point) is rejected like one that raises the residual.
        let pr = match one_period(sys, o, &base.x_end, &sn, true) {
            Ok(pr) => pr,
            Err(e) if integration_failed(&e) => {
                lambda *= 0.5;
                continue;
            }
            Err(e) => return Err(e),
        };
        let rn = residual(&pr.state_end, &sn);
        if rn < res || rn <= o.tol {
            return Ok(DampedStep {
                accepted: Some((sn, pr, rn)),
                periods: tries,
            });
        }
        lambda *= 0.5;
    }
    Ok(DampedStep {
        accepted: None,
        periods: 6,
    })
}

fn one_period(
    sys: &mut System,
    o: &PssOptions,
    x: &[f64],
    state: &[f64],
    record: bool,
) -> Result<PeriodResult, SimError> {
    let h = o.period / o.steps as f64;
    let tr = TransientOptions {
        tstep: h,
        tstop: o.period,
        tstart: 0.0,
        tmax: Some(h),
        uic: false,
        ic: Vec::new(),
        grid: o.grid.clone(),
    };
    let start = TransientStart::State {
        x: x.to_vec(),
        state: state.to_vec(),
    };
    let mut times = Vec::new();
    let mut samples = Vec::new();
    let res = transient_from(sys, &tr, &start, &mut |t, xx| {
        if record {
            times.push(t);
            samples.push(xx.to_vec());
        }
        Ok(())
    })?;
    // The t = 0 sample is the start guess, not a solution; on a periodic orbit
    // the solution at t = 0 is the one at t = T.
    if let Some(first) = samples.first_mut() {
        first.copy_from_slice(&res.final_x);
    }
    Ok(PeriodResult {
        x_end: res.final_x,
        state_end: sys.accepted_state().to_vec(),
        times,
        samples,
    })
}

/// The monodromy matrix ∂q(T)/∂q(0) over the charges by forward
/// differences: one period per charge, perturbed by 1e-6 of its value (at
/// least 1e-9 of the largest charge `scale`).
fn monodromy(
    sys: &mut System,
    o: &PssOptions,
    x0: &[f64],
    s0: &[f64],
    base_end: &[f64],
    charges: &[usize],
    scale: f64,
) -> Result<DMatrix<f64>, SimError> {
    let m = charges.len();
    let mut phi = DMatrix::<f64>::zeros(m, m);
    for (j, &kj) in charges.iter().enumerate() {
        let eps = 1e-6 * s0[kj].abs().max(scale * 1e-3);
        let mut sp = s0.to_vec();
        sp[kj] += eps;
        let pr = one_period(sys, o, x0, &sp, false)?;
        for (i, &ki) in charges.iter().enumerate() {
            phi[(i, j)] = (pr.state_end[ki] - base_end[ki]) / eps;
        }
    }
    Ok(phi)
}

/// The largest |μ| of a set of multipliers; NaN when any is not finite
/// (`f64::max` alone would skip a NaN and report a smaller modulus).
fn largest_modulus(mu: &[Complex<f64>]) -> f64 {
    if mu.iter().any(|z| !z.norm().is_finite()) {
        return f64::NAN;
    }
    mu.iter().map(|z| z.norm()).fold(0.0, f64::max)
}

/// The dominant Floquet multipliers of the orbit recorded at `times` with
/// solutions `samples` ([`linearised_multipliers`]), from at most 60 Arnoldi
/// steps and no more than `charges`; `Err(why)` when the linearised period
/// cannot be solved (a singular step matrix, an evaluation that is not
/// finite) or the Ritz values cannot be computed (an eigenvalue iteration
/// that does not converge within its bound): the multipliers are then
/// unknown, the orbit is still periodic.
fn dominant_multipliers(
    sys: &mut System,
    times: &[f64],
    samples: &[Vec<f64>],
    charges: usize,
) -> Result<Result<Vec<Complex<f64>>, String>, SimError> {
    match linearised_multipliers(sys, times, samples, charges) {
        Ok(mu) => Ok(Ok(mu)),
        Err(e) if integration_failed(&e) || matches!(e, SimError::Eigen { .. }) => {
            Ok(Err(unknown_multipliers(&e)))
        }
        Err(e) => Err(e),
    }
}

/// The warning for multipliers left unknown by `e`.
fn unknown_multipliers(e: &SimError) -> String {
    format!("Floquet multipliers unknown (floquet_max = NaN): {e}")
}

/// A period that could not be integrated from a trial or perturbed state:
/// Newton failed at a time point, or the solution left the finite numbers.
/// Shooting treats it as a rejected trial, not as the end of the analysis.
fn integration_failed(e: &SimError) -> bool {
    matches!(
        e,
        SimError::TimestepTooSmall { .. } | SimError::NonFinite { .. } | SimError::Singular { .. }
    )
}

/// The current tolerance of the inner Newton iterations: 1e-14 A for the
/// default ABSTOL (1e-12), and 1/100 of a netlist's larger ABSTOL. A netlist
/// raises ABSTOL when its currents cannot be resolved more finely: in the
/// AD633 macromodel, branch currents of tens of kA (its negative-zero
/// network) share nodes with currents of nA, and round-off then leaves
/// Newton updates near 1e-10 A, so a fixed 1e-14 A never converges.
fn pss_abstol(netlist_abstol: f64) -> f64 {
    netlist_abstol.min((1e-2 * netlist_abstol).max(1e-14))
}

/// Finds the periodic steady state starting from `guess` = (x, state) or,
/// without a guess, from the DC operating point.
pub fn periodic_steady_state(
    sys: &mut System,
    o: &PssOptions,
    guess: Option<(&[f64], &[f64])>,
) -> Result<PeriodicOrbit, SimError> {
    periodic_steady_state_from(sys, o, guess, None)
}

/// [`periodic_steady_state`] with, for harmonic balance, the Fourier
/// coefficients of a neighbouring orbit as its start (`spectrum`, used
/// before the time-domain `guess`).
pub fn periodic_steady_state_from(
    sys: &mut System,
    o: &PssOptions,
    guess: Option<(&[f64], &[f64])>,
    spectrum: Option<&Spectrum>,
) -> Result<PeriodicOrbit, SimError> {
    periodic_steady_state_cached(sys, o, guess, spectrum, &mut PssCache::default())
}

/// What consecutive periodic-steady-state solves of one caller carry from one to the
/// next (a frequency sweep keeps one per direction, so that each solve starts from the
/// model its neighbour left): the secant preconditioner of matrix-free shooting and the
/// harmonic-balance workspace. A solve from rest (no guess) drops the secant model, so it
/// gives what a fresh cache would.
#[derive(Debug, Default)]
pub struct PssCache {
    secant: Option<SecantModel>,
    hb: HbWorkspace,
}

/// [`periodic_steady_state_from`] with the state kept between solves in `cache`.
pub fn periodic_steady_state_cached(
    sys: &mut System,
    o: &PssOptions,
    guess: Option<(&[f64], &[f64])>,
    spectrum: Option<&Spectrum>,
    cache: &mut PssCache,
) -> Result<PeriodicOrbit, SimError> {
    if !(o.period > 0.0 && o.period.is_finite()) || o.steps < 10 {
        return Err(SimError::Analysis(format!(
            "periodic steady state needs a positive period and at least 10 steps (got T = {}, {} steps)",
            o.period, o.steps
        )));
    }
    // Fixed steps: no truncation-error control; tight inner Newton so the
    // period map is smooth enough for finite differences.
    let saved = sys.options.clone();
    sys.options.trtol = 1e12;
    sys.options.reltol = saved.reltol.min(1e-6);
    sys.options.vntol = saved.vntol.min(1e-9);
    sys.options.abstol = pss_abstol(saved.abstol);
    let r = match &o.harmonic_balance {
        None => solve(sys, o, guess, &saved, cache),
        Some(h) => solve_hb(sys, o, h, guess, spectrum, &saved, cache),
    };
    sys.options = saved;
    r
}

/// The step ends of one period integrated from (`x`, `state`) under the
/// netlist's truncation-error control (`netlist`: its tolerances), the
/// largest step T/steps; empty (uniform steps) when that period cannot be
/// integrated.
fn error_controlled_grid(
    sys: &mut System,
    o: &PssOptions,
    x: &[f64],
    state: &[f64],
    netlist: &SimOptions,
) -> Result<Vec<f64>, SimError> {
    match controlled_period(sys, o, x, state, netlist) {
        Ok(pr) => Ok(pr.times[1..].to_vec()),
        Err(e) if integration_failed(&e) => Ok(Vec::new()),
        Err(e) => Err(e),
    }
}

/// One period from (`x`, `state`) with the steps chosen by the netlist's
/// truncation-error control (its RELTOL and TRTOL; the inner Newton
/// tolerances of the solve), the largest step T/steps.
fn controlled_period(
    sys: &mut System,
    o: &PssOptions,
    x: &[f64],
    state: &[f64],
    netlist: &SimOptions,
) -> Result<PeriodResult, SimError> {
    let inner = sys.options.clone();
    sys.options.trtol = netlist.trtol;
    sys.options.reltol = netlist.reltol;
    let free = PssOptions {
        grid: Vec::new(),
        ..o.clone()
    };
    let r = one_period(sys, &free, x, state, true);
    sys.options = inner;
    r
}

fn solve(
    sys: &mut System,
    o: &PssOptions,
    guess: Option<(&[f64], &[f64])>,
    netlist: &SimOptions,
    cache: &mut PssCache,
) -> Result<PeriodicOrbit, SimError> {
    // A point's result depends only on its inputs (guess, period, cache), not
    // on the solver's pivot history, and a start from rest begins a new
    // continuation: no secant model carried from an earlier one.
    sys.forget_pivots();
    if guess.is_none() {
        cache.secant = None;
    }
    let (mut x0, mut s0) = match guess {
        Some((x, s)) => (x.to_vec(), s.to_vec()),
        None => {
            let op = super::operating_point(sys, None)?;
            let s = sys.state_from(&op.x);
            (op.x, s)
        }
    };
    if !o.error_controlled_grid {
        return solve_on_grid(sys, o, x0, s0, Fallback::Uniform, cache);
    }
    // Shooting on the uniform grid first: where it converges (smooth
    // circuits, and the jumps of a resonance, which a grid made from the
    // other branch's orbit can miss) nothing else is done.
    let uniform = solve_on_grid(sys, o, x0.clone(), s0.clone(), Fallback::Skip, cache)?;
    if uniform.periodic {
        return Ok(uniform);
    }
    // Then the error-controlled grid from the start, and again from the orbit
    // found on it, until the orbit's own grid is the one it was found on (a
    // fast event's phase depends on the orbit).
    let mut grid = error_controlled_grid(sys, o, &x0, &s0, netlist)?;
    let mut periods = uniform.periods + 1;
    let h = o.period / o.steps as f64;
    for round in 1..=GRID_ROUNDS {
        let og = PssOptions {
            grid: std::mem::take(&mut grid),
            ..o.clone()
        };
        let mut orbit = solve_on_grid(sys, &og, x0, s0, Fallback::Controlled(netlist), cache)?;
        periods += orbit.periods;
        orbit.periods = periods;
        if !orbit.periodic || orbit.method == "integration" || round == GRID_ROUNDS {
            return Ok(orbit);
        }
        let again = error_controlled_grid(sys, o, &orbit.x0, &orbit.state0, netlist)?;
        periods += 1;
        orbit.periods = periods;
        let same = again.len() == og.grid.len()
            && again
                .iter()
                .zip(&og.grid)
                .all(|(a, b)| (a - b).abs() <= 1e-2 * h);
        if same {
            return Ok(orbit);
        }
        grid = again;
        x0 = orbit.x0;
        s0 = orbit.state0;
    }
    unreachable!("the last round returns")
}

/// Shooting rounds on error-controlled grids at most (each from the orbit
/// of the last).
const GRID_ROUNDS: usize = 3;

/// What [`solve_on_grid`] does when shooting does not converge.
#[derive(Clone, Copy)]
enum Fallback<'a> {
    /// Nothing: the result is marked not periodic (method "shooting").
    Skip,
    /// Integrates period by period on the same grid.
    Uniform,
    /// Integrates period by period with steps chosen by truncation-error
    /// control under the netlist's options: a fixed grid can miss an orbit
    /// that the error-controlled transient settles on.
    Controlled(&'a SimOptions),
}

/// [`solve`] on the step grid of `o`, from (`x0`, `s0`).
fn solve_on_grid(
    sys: &mut System,
    o: &PssOptions,
    mut x0: Vec<f64>,
    mut s0: Vec<f64>,
    fallback: Fallback,
    cache: &mut PssCache,
) -> Result<PeriodicOrbit, SimError> {
    let charges: Vec<usize> = (0..s0.len()).step_by(2).collect();
    let m = charges.len();
    let mut periods = 0usize;
    // Scale of each charge: its oscillation amplitude estimated from the
    // charge and its derivative at the period's end, √(q² + (q'/ω)²), with a
    // floor of 1e-9 of the largest one.
    let w = 2.0 * std::f64::consts::PI / o.period;
    let amplitude = |s: &[f64], k: usize| s[k].hypot(s[k + 1] / w);
    let residual = |end: &[f64], start: &[f64]| {
        let big = charges
            .iter()
            .map(|&k| amplitude(end, k))
            .fold(0.0, f64::max)
            .max(1e-30);
        charges
            .iter()
            .map(|&k| (end[k] - start[k]).abs() / amplitude(end, k).max(1e-9 * big))
            .fold(0.0, f64::max)
    };
    let qmax = |s: &[f64]| {
        charges
            .iter()
            .map(|&k| s[k].abs())
            .fold(0.0, f64::max)
            .max(1e-30)
    };
    // The odd slots of a charge pair (its time derivative) need no reset: the
    // first step of every period is backward Euler, which does not read them.
    // Not every odd slot is a derivative (a junction's limiting reference,
    // which zeroing would move away from the operating point).

    // Shooting-Newton.
    let mut newton_iterations = 0;
    if m > o.dense_shooting_states && m <= o.max_shooting_states {
        // Matrix-free: Newton–GMRES in charges weighted by their amplitudes
        // (the weights of the periodicity residual), so that the 2-norm GMRES
        // minimises matches the residual tested; right-preconditioned by the
        // secant model of I − M the cache holds (from earlier solves).
        let mut model = cache
            .secant
            .take()
            .filter(|s| s.weights.len() == m)
            .unwrap_or_else(|| SecantModel::identity(m));
        let mut base = one_period(sys, o, &x0, &s0, true)?;
        periods += 1;
        let mut res = residual(&base.state_end, &s0);
        let mut failed = false;
        for _ in 0..o.max_newton {
            if res <= o.tol {
                break;
            }
            newton_iterations += 1;
            let weights = charge_weights(&base.state_end, &charges, &amplitude);
            model.rescale(&weights);
            if !model.b.iter().all(|x| x.is_finite()) {
                model = SecantModel::identity(m);
                model.weights.copy_from_slice(&weights);
            }
            let b: Vec<f64> = charges
                .iter()
                .zip(&weights)
                .map(|(&k, w)| (base.state_end[k] - s0[k]) / w)
                .collect();
            // Inexact Newton: ask GMRES for a reduction that would bring the
            // residual to half the tolerance if the map were linear.
            let rtol = (0.5 * o.tol / res).clamp(1e-8, 1e-2);
            let restart = o.gmres_restart.clamp(1, m);
            let lu = model.b.clone().lu();
            // A singular or non-finite model falls back to no preconditioning.
            let precondition = |v: &[f64]| -> Vec<f64> {
                lu.solve(&DVector::from_column_slice(v))
                    .map(|z| z.as_slice().to_vec())
                    .filter(|z| z.iter().all(|x| x.is_finite()))
                    .unwrap_or_else(|| v.to_vec())
            };
            let mut pairs: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
            let sol = {
                let (x_ref, s_ref, end_ref) = (&x0, &s0, &base.state_end);
                let mut apply = |v: &[f64]| -> Result<Vec<f64>, SimError> {
                    let z = precondition(v);
                    let y = one_minus_monodromy_times(
                        sys, o, x_ref, s_ref, end_ref, &charges, &weights, &z,
                    )?;
                    pairs.push((z, y.clone()));
                    Ok(y)
                };
                gmres(&mut apply, &b, rtol, restart, 3 * restart)
            };
            let sol = match sol {
                Ok(sol) => sol,
                Err(e) if integration_failed(&e) => {
                    // A perturbed period could not be integrated: give up
                    // Newton and integrate period by period from the last
                    // accepted iterate.
                    periods += pairs.len() + 1;
                    failed = true;
                    break;
                }
                Err(e) => return Err(e),
            };
            periods += sol.matvecs;
            if sol.rel_residual > rtol.max(1e-3) {
                // The model did not help (or was stale): start afresh next time.
                failed = true;
            }
            model.update(&pairs);
            let dz = precondition(&sol.x);
            let delta: Vec<f64> = dz.iter().zip(&weights).map(|(y, w)| y * w).collect();
            let step = damped_step(sys, o, &base, &s0, &charges, &delta, res, &residual)?;
            periods += step.periods;
            let accepted = step.accepted.is_some();
            if let Some((sn, pr, rn)) = step.accepted {
                x0 = base.x_end.clone();
                s0 = sn;
                base = pr;
                res = rn;
            }
            if !accepted {
                failed = true;
                break;
            }
        }
        let mut floquet = Vec::new();
        let mut have_floquet = false;
        let mut warnings = Vec::new();
        if res <= o.tol {
            // The dominant multipliers: a short Arnoldi run on the
            // linearised period map at the converged orbit.
            match dominant_multipliers(sys, &base.times, &base.samples, m)? {
                Ok(f) => {
                    floquet = f;
                    have_floquet = true;
                }
                Err(w) => warnings.push(w),
            }
        }
        if failed {
            model = SecantModel::identity(m);
        }
        cache.secant = Some(model);
        if res <= o.tol {
            let max_mu = if have_floquet {
                largest_modulus(&floquet)
            } else {
                f64::NAN
            };
            return Ok(PeriodicOrbit {
                x0: base.x_end.clone(),
                state0: s0,
                times: base.times,
                samples: base.samples,
                floquet,
                max_multiplier: max_mu,
                warnings,
                periodic: true,
                stable: max_mu.is_nan() || max_mu < 1.0,
                newton_iterations,
                periods,
                method: "matrix-free shooting",
                residual: res,
                spectrum: None,
            });
        }
    } else if m > 0 && m <= o.max_shooting_states {
        let mut base = one_period(sys, o, &x0, &s0, true)?;
        periods += 1;
        let mut res = residual(&base.state_end, &s0);
        // The monodromy matrix of the last Newton step (its eigenvalues are
        // the Floquet multipliers reported).
        let mut phi: Option<DMatrix<f64>> = None;
        for _ in 0..o.max_newton {
            if res <= o.tol {
                break;
            }
            newton_iterations += 1;
            let jac = match monodromy(
                sys,
                o,
                &x0,
                &s0,
                &base.state_end,
                &charges,
                qmax(&s0).max(qmax(&base.state_end)),
            ) {
                Ok(jac) => jac,
                Err(e) if integration_failed(&e) => break,
                Err(e) => return Err(e),
            };
            periods += m;
            let mut a = jac.clone();
            for i in 0..m {
                a[(i, i)] -= 1.0;
            }
            phi = Some(jac);
            let r = DVector::from_iterator(m, charges.iter().map(|&k| base.state_end[k] - s0[k]));
            let Some(delta) = a.lu().solve(&(-r)) else {
                break;
            };
            let delta: Vec<f64> = delta.iter().copied().collect();
            // Damped update: halve the step while the residual grows.
            let step = damped_step(sys, o, &base, &s0, &charges, &delta, res, &residual)?;
            periods += step.periods;
            let accepted = step.accepted.is_some();
            if let Some((sn, pr, rn)) = step.accepted {
                x0 = base.x_end.clone();
                s0 = sn;
                base = pr;
                res = rn;
            }
            if !accepted {
                break;
            }
        }
        if res <= o.tol {
            let phi = match phi {
                Some(p) => p,
                None => {
                    // Periodic from the start (the guess was the orbit): one
                    // Jacobian for the multipliers.
                    periods += m;
                    monodromy(
                        sys,
                        o,
                        &x0,
                        &s0,
                        &base.state_end,
                        &charges,
                        qmax(&s0).max(qmax(&base.state_end)),
                    )?
                }
            };
            let m = phi.nrows();
            let (floquet, warnings) = match eigenvalues(&phi) {
                Ok(f) => (f, Vec::new()),
                Err(e) => (
                    Vec::new(),
                    vec![unknown_multipliers(&SimError::Eigen {
                        what: format!("the {m} × {m} monodromy matrix"),
                        source: e,
                    })],
                ),
            };
            let max_mu = if floquet.is_empty() {
                f64::NAN
            } else {
                largest_modulus(&floquet)
            };
            return Ok(PeriodicOrbit {
                x0: base.x_end.clone(),
                state0: s0,
                times: base.times,
                samples: base.samples,
                floquet,
                max_multiplier: max_mu,
                warnings,
                periodic: true,
                stable: max_mu.is_nan() || max_mu < 1.0,
                newton_iterations,
                periods,
                method: "shooting",
                residual: res,
                spectrum: None,
            });
        }
    }

    // Fallback: integrate period by period until periodic.
    if let Fallback::Skip = fallback {
        return Ok(PeriodicOrbit {
            x0,
            state0: s0,
            times: Vec::new(),
            samples: Vec::new(),
            floquet: Vec::new(),
            max_multiplier: f64::NAN,
            warnings: Vec::new(),
            periodic: false,
            stable: false,
            newton_iterations,
            periods,
            method: "shooting",
            residual: f64::NAN,
            spectrum: None,
        });
    }
    let period = |sys: &mut System, x: &[f64], s: &[f64]| match fallback {
        Fallback::Controlled(netlist) => controlled_period(sys, o, x, s, netlist),
        _ => one_period(sys, o, x, s, true),
    };
    let mut last = period(sys, &x0, &s0)?;
    periods += 1;
    let mut res = residual(&last.state_end, &s0);
    let mut n = 1;
    while res > o.tol && n < o.max_periods {
        sys.check_cancel()?;
        x0 = last.x_end.clone();
        s0 = last.state_end.clone();
        last = period(sys, &x0, &s0)?;
        periods += 1;
        n += 1;
        res = residual(&last.state_end, &s0);
    }
    let periodic = res <= o.tol;
    // The orbit integration settled on: its dominant multipliers from the
    // linearised period map over its last period (no period integrated).
    let (mut floquet, mut max_mu, mut warnings) = (Vec::new(), f64::NAN, Vec::new());
    if periodic && m > 0 {
        match dominant_multipliers(sys, &last.times, &last.samples, m)? {
            Ok(f) => {
                max_mu = largest_modulus(&f);
                floquet = f;
            }
            Err(w) => warnings.push(w),
        }
    }
    Ok(PeriodicOrbit {
        x0: last.x_end.clone(),
        state0: s0,
        times: last.times,
        samples: last.samples,
        floquet,
        max_multiplier: max_mu,
        warnings,
        periodic,
        // Reached by integration: attracting, whatever the estimate says.
        stable: periodic,
        newton_iterations,
        periods,
        method: "integration",
        residual: res,
        spectrum: None,
    })
}

/// Harmonic balance at `k` harmonics from `start`, doubling K (up to
/// `h.max_harmonics`) while the truncation exceeds `h.truncation`; `None`
/// when Newton does not converge or an iterate cannot be evaluated.
fn harmonic_balance_adaptive(
    sys: &mut System,
    o: &PssOptions,
    h: &HbSettings,
    k: usize,
    start: Option<&Spectrum>,
    newton_iterations: &mut usize,
    workspace: &mut HbWorkspace,
) -> Result<Option<HbSolution>, SimError> {
    let mut k = k.max(1);
    let mut guess = start.cloned();
    loop {
        let mut ho = HbOptions::new(o.period, k);
        ho.tol = o.tol;
        let sol = match harmonic_balance_in(sys, &ho, guess.as_ref(), workspace) {
            Ok(sol) => sol,
            Err(e) if integration_failed(&e) => return Ok(None),
            Err(e) => return Err(e),
        };
        *newton_iterations += sol.newton_iterations;
        if !sol.converged {
            return Ok(None);
        }
        if sol.truncation <= h.truncation || k >= h.max_harmonics {
            return Ok(Some(sol));
        }
        k = (2 * k).min(h.max_harmonics);
        guess = Some(sol.spectrum);
    }
}

/// The orbit's first `k` harmonics (from its recorded period).
fn spectrum_of(orbit: &PeriodicOrbit, k: usize) -> Spectrum {
    let m = orbit.samples.len().saturating_sub(1).max(1);
    Spectrum::from_samples(&orbit.samples[..m], k)
}

/// The times of `m` equal steps over `period` (s, 0 to T) and the values of
/// the `n` unknowns the spectrum gives there (index 0 = ground).
fn sampled_period(
    spectrum: &Spectrum,
    period: f64,
    m: usize,
    n: usize,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let times = (0..=m).map(|j| period * j as f64 / m as f64).collect();
    let samples = (0..=m)
        .map(|j| {
            let mut x = vec![0.0; n + 1];
            spectrum.value_at(2.0 * std::f64::consts::PI * j as f64 / m as f64, &mut x);
            x
        })
        .collect();
    (times, samples)
}

/// Periodic steady state by harmonic balance (see [`HbSettings`]).
fn solve_hb(
    sys: &mut System,
    o: &PssOptions,
    h: &HbSettings,
    guess: Option<(&[f64], &[f64])>,
    spectrum: Option<&Spectrum>,
    netlist: &SimOptions,
    cache: &mut PssCache,
) -> Result<PeriodicOrbit, SimError> {
    sys.forget_pivots();
    let k0 = spectrum
        .map_or(h.harmonics, |s| s.harmonics().max(h.harmonics))
        .min(h.max_harmonics.max(h.harmonics));
    let mut newton_iterations = 0;
    let mut periods = 0;
    let first = harmonic_balance_adaptive(
        sys,
        o,
        h,
        k0,
        spectrum,
        &mut newton_iterations,
        &mut cache.hb,
    )?;
    let sol = match first {
        Some(sol) => sol,
        None => {
            // No orbit near the start (a jump): find one in the time domain
            // and restart harmonic balance from it.
            let orbit = solve(sys, o, guess, netlist, cache)?;
            periods += orbit.periods;
            newton_iterations += orbit.newton_iterations;
            let seed = spectrum_of(&orbit, k0);
            let again = if orbit.periodic {
                harmonic_balance_adaptive(
                    sys,
                    o,
                    h,
                    k0,
                    Some(&seed),
                    &mut newton_iterations,
                    &mut cache.hb,
                )?
            } else {
                None
            };
            match again {
                Some(sol) => sol,
                None => {
                    return Ok(PeriodicOrbit {
                        periods,
                        newton_iterations,
                        spectrum: Some(seed),
                        ..orbit
                    });
                }
            }
        }
    };
    let k = sol.spectrum.harmonics();
    // One period sampled finely enough that the trapezoidal Fourier sums of
    // the waveform give its coefficients exactly.
    let n = sys.size();
    let (times, samples) = sampled_period(&sol.spectrum, o.period, (8 * k).max(64), n);
    let x0 = samples[0].clone();
    let s0 = sys.state_from(&x0);
    let mut floquet = Vec::new();
    let mut max_mu = f64::NAN;
    let mut warnings = Vec::new();
    if h.stability_steps >= 10 {
        let (st, ss) = sampled_period(&sol.spectrum, o.period, h.stability_steps, n);
        match dominant_multipliers(sys, &st, &ss, s0.len() / 2)? {
            Ok(f) => {
                max_mu = largest_modulus(&f);
                floquet = f;
            }
            Err(w) => warnings.push(w),
        }
    }
    Ok(PeriodicOrbit {
        x0,
        state0: s0,
        times,
        samples,
        floquet,
        max_multiplier: max_mu,
        warnings,
        periodic: true,
        stable: max_mu.is_nan() || max_mu < 1.0,
        newton_iterations,
        periods,
        method: "harmonic balance",
        residual: sol.update * o.tol,
        spectrum: Some(sol.spectrum),
    })
}

/// Sweeps per singular value allowed the SVD of the secant update.
const SVD_SWEEPS: usize = 30;

/// A dense approximation B of I − M in weighted charges, exact on every
/// direction the last Krylov space explored (a multi-secant update), used
/// as a right preconditioner of the next GMRES solve. Only the speed of
/// GMRES depends on it: the operator GMRES solves with is always the true
/// I − M, so a stale model (another frequency, even another circuit of the
/// same size) costs iterations, never accuracy.
#[derive(Debug)]
struct SecantModel {
    /// The charge weights B is expressed in.
    weights: Vec<f64>,
    /// The m×m model of I − M.
    b: DMatrix<f64>,
    /// Secant updates applied since it was the identity.
    updates: usize,
}

impl SecantModel {
    fn identity(m: usize) -> Self {
        SecantModel {
            weights: vec![1.0; m],
            b: DMatrix::identity(m, m),
            updates: 0,
        }
    }

    /// Re-expresses B in new weights: B' = D'⁻¹ D B D⁻¹ D'.
    fn rescale(&mut self, w: &[f64]) {
        let m = w.len();
        for i in 0..m {
            let ri = self.weights[i] / w[i];
            for j in 0..m {
                let rj = w[j] / self.weights[j];
                self.b[(i, j)] *= ri * rj;
            }
        }
        self.weights.copy_from_slice(w);
    }

    /// B ← B + (Y − B·Z)·Z⁺ for the pairs (z, y = (I − M)·z): afterwards
    /// B·z = y on their span.
    fn update(&mut self, pairs: &[(Vec<f64>, Vec<f64>)]) {
        if pairs.is_empty() {
            return;
        }
        let m = self.b.nrows();
        let k = pairs.len();
        let z = DMatrix::from_fn(m, k, |i, j| pairs[j].0[i]);
        let y = DMatrix::from_fn(m, k, |i, j| pairs[j].1[i]);
        // A bounded SVD: one that does not converge leaves the model as it
        // is (only GMRES's iteration count depends on it).
        let Some(svd) = z
            .clone()
            .try_svd(true, true, f64::EPSILON, SVD_SWEEPS * k.max(10))
        else {
            return;
        };
        let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
        let Ok(zp) = svd.pseudo_inverse(1e-10 * smax) else {
            return;
        };
        let corr = (y - &self.b * &z) * zp;
        if corr.iter().all(|v| v.is_finite()) {
            self.b += corr;
            self.updates += 1;
        }
    }
}

/// The weight of each charge in the periodicity residual: its oscillation
/// amplitude, at least 1e-9 of the largest one.
fn charge_weights(
    end: &[f64],
    charges: &[usize],
    amplitude: &dyn Fn(&[f64], usize) -> f64,
) -> Vec<f64> {
    let big = charges
        .iter()
        .map(|&k| amplitude(end, k))
        .fold(0.0, f64::max)
        .max(1e-30);
    charges
        .iter()
        .map(|&k| amplitude(end, k).max(1e-9 * big))
        .collect()
}

/// (I − M)·v in weighted charges (charge i = weights\[i\]·v\[i\]), with M·v
/// from one period integrated from the perturbed state: a directional
/// forward difference, the largest charge perturbation 1e-6 of the largest
/// weight.
#[allow(clippy::too_many_arguments)]
fn one_minus_monodromy_times(
    sys: &mut System,
    o: &PssOptions,
    x0: &[f64],
    s0: &[f64],
    base_end: &[f64],
    charges: &[usize],
    weights: &[f64],
    v: &[f64],
) -> Result<Vec<f64>, SimError> {
    let wmax = weights.iter().copied().fold(0.0, f64::max);
    let dmax = v
        .iter()
        .zip(weights)
        .map(|(a, w)| (a * w).abs())
        .fold(0.0, f64::max);
    if dmax == 0.0 {
        return Ok(vec![0.0; v.len()]);
    }
    let eps = 1e-6 * wmax / dmax;
    let mut sp = s0.to_vec();
    for (i, &k) in charges.iter().enumerate() {
        sp[k] += eps * weights[i] * v[i];
    }
    let pr = one_period(sys, o, x0, &sp, false)?;
    Ok(charges
        .iter()
        .enumerate()
        .map(|(i, &k)| v[i] - (pr.state_end[k] - base_end[k]) / (eps * weights[i]))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::{largest_modulus, pss_abstol};
    use nalgebra::Complex;

    #[test]
    fn largest_modulus_does_not_skip_nan() {
        let mu = [Complex::new(0.6, 0.8), Complex::new(-0.5, 0.0)];
        assert!((largest_modulus(&mu) - 1.0).abs() < 1e-15);
        let bad = [Complex::new(0.5, 0.0), Complex::new(f64::NAN, 0.0)];
        assert!(largest_modulus(&bad).is_nan());
        assert_eq!(largest_modulus(&[]), 0.0);
    }

    #[test]
    fn inner_current_tolerance_follows_the_netlist() {
        // The default ABSTOL (1e-12 A) is tightened to 1e-14 A as before; a
        // tighter netlist value is kept; a looser one (the vendor pair's
        // 1e-6 A) is tightened by 100 only, to 1e-8 A, above the ≈ 1e-10 A
        // round-off floor of the AD633 macromodel's currents.
        let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;
        assert!(close(pss_abstol(1e-12), 1e-14));
        assert!(close(pss_abstol(1e-15), 1e-15));
        assert!(close(pss_abstol(1e-6), 1e-8));
    }
}
