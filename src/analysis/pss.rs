//! Periodic steady state of a circuit driven at a known period.
//!
//! The period map takes the device state at t = 0 (capacitor charges,
//! inductor fluxes) through one drive period with fixed steps (h = T/N: the
//! map is then smooth in its argument) to the state at t = T. Shooting-Newton
//! solves P(q) = q with the monodromy matrix ∂P/∂q from finite differences;
//! its eigenvalues are the Floquet multipliers, and the orbit is stable when
//! they all lie inside the unit circle. When Newton does not converge the
//! analysis falls back to integrating period after period until every
//! charge repeats to within tol of its own oscillation amplitude; if that fails too the response is flagged as
//! not periodic (quasi-periodic or chaotic), never reported as a periodic
//! amplitude.

use super::System;
use super::tran::{TransientOptions, TransientStart, transient_from};
use crate::error::SimError;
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
    /// Shooting-Newton iteration limit (default 12).
    pub max_newton: usize,
    /// Largest state dimension solved by shooting; larger circuits go
    /// straight to period-by-period integration (default 400).
    pub max_shooting_states: usize,
    /// Period limit of the fallback integration (default 3000).
    pub max_periods: usize,
}

impl PssOptions {
    /// Defaults for drive period `period` (s).
    pub fn new(period: f64) -> Self {
        PssOptions {
            period,
            steps: 1000,
            tol: 1e-9,
            max_newton: 12,
            max_shooting_states: 400,
            max_periods: 3000,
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
    /// Floquet multipliers (empty when the orbit came from the fallback).
    pub floquet: Vec<Complex<f64>>,
    /// Largest |multiplier| (NaN when not computed).
    pub max_multiplier: f64,
    /// A converged periodic orbit.
    pub periodic: bool,
    /// Periodic and attracting (all |μ| < 1, or reached by plain integration).
    pub stable: bool,
    /// Shooting-Newton iterations used.
    pub newton_iterations: usize,
    /// Drive periods integrated in total.
    pub periods: usize,
    /// "shooting" or "integration".
    pub method: &'static str,
    /// Final periodicity residual: max over charges of |q(T) − q(0)| / amplitude.
    pub residual: f64,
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

/// Finds the periodic steady state starting from `guess` = (x, state) or,
/// without a guess, from the DC operating point.
pub fn periodic_steady_state(
    sys: &mut System,
    o: &PssOptions,
    guess: Option<(&[f64], &[f64])>,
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
    sys.options.abstol = saved.abstol.min(1e-14);
    let r = solve(sys, o, guess);
    sys.options = saved;
    r
}

fn solve(
    sys: &mut System,
    o: &PssOptions,
    guess: Option<(&[f64], &[f64])>,
) -> Result<PeriodicOrbit, SimError> {
    let (mut x0, mut s0) = match guess {
        Some((x, s)) => (x.to_vec(), s.to_vec()),
        None => {
            let op = super::operating_point(sys, None)?;
            let s = sys.state_from(&op.x);
            (op.x, s)
        }
    };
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
    for k in (1..s0.len()).step_by(2) {
        s0[k] = 0.0;
    }

    // Shooting-Newton.
    let mut newton_iterations = 0;
    if m > 0 && m <= o.max_shooting_states {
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
            let jac = monodromy(sys, o, &x0, &s0, &base.state_end, &charges, qmax(&s0))?;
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
            // Damped update: halve the step while the residual grows.
            let mut lambda = 1.0;
            let mut accepted = false;
            for _ in 0..6 {
                let mut sn = s0.clone();
                for (i, &k) in charges.iter().enumerate() {
                    sn[k] += lambda * delta[i];
                }
                let pr = one_period(sys, o, &base.x_end, &sn, true)?;
                periods += 1;
                let rn = residual(&pr.state_end, &sn);
                if rn < res || rn <= o.tol {
                    x0 = base.x_end.clone();
                    s0 = sn;
                    base = pr;
                    res = rn;
                    accepted = true;
                    break;
                }
                lambda *= 0.5;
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
                    monodromy(sys, o, &x0, &s0, &base.state_end, &charges, qmax(&s0))?
                }
            };
            let floquet: Vec<Complex<f64>> = phi.complex_eigenvalues().iter().copied().collect();
            let max_mu = floquet.iter().map(|z| z.norm()).fold(0.0, f64::max);
            return Ok(PeriodicOrbit {
                x0: base.x_end.clone(),
                state0: s0,
                times: base.times,
                samples: base.samples,
                floquet,
                max_multiplier: max_mu,
                periodic: true,
                stable: max_mu < 1.0,
                newton_iterations,
                periods,
                method: "shooting",
                residual: res,
            });
        }
    }

    // Fallback: integrate period by period until periodic.
    let mut last = one_period(sys, o, &x0, &s0, true)?;
    periods += 1;
    let mut res = residual(&last.state_end, &s0);
    let mut n = 1;
    while res > o.tol && n < o.max_periods {
        x0 = last.x_end.clone();
        s0 = last.state_end.clone();
        last = one_period(sys, o, &x0, &s0, true)?;
        periods += 1;
        n += 1;
        res = residual(&last.state_end, &s0);
    }
    let periodic = res <= o.tol;
    Ok(PeriodicOrbit {
        x0: last.x_end.clone(),
        state0: s0,
        times: last.times,
        samples: last.samples,
        floquet: Vec::new(),
        max_multiplier: f64::NAN,
        periodic,
        stable: periodic,
        newton_iterations,
        periods,
        method: "integration",
        residual: res,
    })
}
