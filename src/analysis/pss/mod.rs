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

mod period;
mod secant;
mod shooting;
mod stability;

use super::System;
use super::hb::{HbSettings, HbWorkspace, Spectrum, solve_hb};
use super::options::Tolerances;
use crate::error::SimError;
use nalgebra::Complex;
use period::error_controlled_grid;
use secant::SecantModel;
use shooting::{Fallback, solve_on_grid};
pub(in crate::analysis) use stability::{dominant_multipliers, largest_modulus};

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
    /// The tolerances of the inner Newton iterations and the step control in
    /// force (`None`: the netlist's).
    tolerances: Option<Tolerances>,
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
            tolerances: None,
        }
    }
}

/// How a periodic steady state was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PssMethod {
    /// Shooting-Newton with the dense monodromy matrix.
    Shooting,
    /// Shooting-Newton with GMRES on monodromy products.
    MatrixFreeShooting,
    /// Period-by-period integration (Newton did not converge).
    Integration,
    /// Harmonic balance.
    HarmonicBalance,
}

impl PssMethod {
    /// The method's name: "shooting", "matrix-free shooting", "integration"
    /// or "harmonic balance".
    pub fn as_str(self) -> &'static str {
        match self {
            PssMethod::Shooting => "shooting",
            PssMethod::MatrixFreeShooting => "matrix-free shooting",
            PssMethod::Integration => "integration",
            PssMethod::HarmonicBalance => "harmonic balance",
        }
    }
}

impl std::fmt::Display for PssMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PartialEq<&str> for PssMethod {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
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
    /// How the orbit was found.
    pub method: PssMethod,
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

/// A period that could not be integrated from a trial or perturbed state:
/// Newton failed at a time point, or the solution left the finite numbers.
/// Shooting treats it as a rejected trial, not as the end of the analysis.
pub(in crate::analysis) fn integration_failed(e: &SimError) -> bool {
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
    pub(in crate::analysis) hb: HbWorkspace,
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
    let netlist = sys.options.tolerances();
    let inner = Tolerances {
        trtol: 1e12,
        reltol: netlist.reltol.min(1e-6),
        vntol: netlist.vntol.min(1e-9),
        abstol: pss_abstol(netlist.abstol),
    };
    let o = PssOptions {
        tolerances: Some(inner),
        ..o.clone()
    };
    match &o.harmonic_balance {
        None => solve_shooting(sys, &o, guess, netlist, cache),
        Some(h) => solve_hb(sys, &o, h, guess, spectrum, netlist, cache),
    }
}

impl PssOptions {
    /// The inner tolerances in force (the netlist's when none are set).
    pub(in crate::analysis) fn inner_tolerances(&self, sys: &System) -> Tolerances {
        self.tolerances.unwrap_or_else(|| sys.options.tolerances())
    }
}

pub(in crate::analysis) fn solve_shooting(
    sys: &mut System,
    o: &PssOptions,
    guess: Option<(&[f64], &[f64])>,
    netlist: Tolerances,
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
            let op = super::operating_point_with(sys, None, o.inner_tolerances(sys))?;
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
        if !orbit.periodic || orbit.method == PssMethod::Integration || round == GRID_ROUNDS {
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
