//! Shooting-Newton on one step grid: dense monodromy or matrix-free GMRES,
//! then period-by-period integration where Newton does not converge.

use super::period::{PeriodResult, controlled_period, one_period};
use super::secant::{SecantModel, charge_weights, one_minus_monodromy_times};
use super::stability::{dominant_multipliers, largest_modulus, unknown_multipliers};
use super::{PeriodicOrbit, PssCache, PssMethod, PssOptions, System, integration_failed};
use crate::analysis::krylov::gmres;
use crate::analysis::options::Tolerances;
use crate::error::SimError;
use crate::linalg::eigenvalues;
use nalgebra::{DMatrix, DVector};

/// What [`solve_on_grid`] does when shooting does not converge.
#[derive(Clone, Copy)]
pub(super) enum Fallback {
    /// Nothing: the result is marked not periodic (method "shooting").
    Skip,
    /// Integrates period by period on the same grid.
    Uniform,
    /// Integrates period by period with steps chosen by truncation-error
    /// control under the netlist's options: a fixed grid can miss an orbit
    /// that the error-controlled transient settles on.
    Controlled(Tolerances),
}

/// [`super::solve_shooting`] on the step grid of `o`, from (`x0`, `s0`).
/// [`super::solve_shooting`] on the step grid of `o`, from (`x0`, `s0`).
pub(super) fn solve_on_grid(
    sys: &mut System,
    o: &PssOptions,
    mut x0: Vec<f64>,
    mut s0: Vec<f64>,
    fallback: Fallback,
    cache: &mut PssCache,
) -> Result<PeriodicOrbit, SimError> {
    let pc = Periodicity::new(&s0, o.period);
    let m = pc.charges.len();
    let mut count = Count::default();
    // The odd slots of a charge pair (its time derivative) need no reset: the
    // first step of every period is backward Euler, which does not read them.
    // Not every odd slot is a derivative (a junction's limiting reference,
    // which zeroing would move away from the operating point).
    let shot = if m > o.dense_shooting_states && m <= o.max_shooting_states {
        matrix_free_shooting(sys, o, &mut x0, &mut s0, &pc, cache, &mut count)?
    } else if m > 0 && m <= o.max_shooting_states {
        dense_shooting(sys, o, &mut x0, &mut s0, &pc, &mut count)?
    } else {
        None
    };
    match shot {
        Some(orbit) => Ok(orbit),
        None => integrate_until_periodic(sys, o, x0, s0, &pc, fallback, count),
    }
}

/// The charges of a state vector (its even slots) and the periodicity
/// residual measured on them.
pub(super) struct Periodicity {
    /// Indices of the charges in the state vector.
    pub(super) charges: Vec<usize>,
    /// The drive's angular frequency 2π/T, rad/s.
    omega: f64,
}

impl Periodicity {
    fn new(state: &[f64], period: f64) -> Self {
        Periodicity {
            charges: (0..state.len()).step_by(2).collect(),
            omega: 2.0 * std::f64::consts::PI / period,
        }
    }

    /// Scale of charge `k`: its oscillation amplitude estimated from the
    /// charge and its derivative at the period's end, √(q² + (q'/ω)²).
    pub(super) fn amplitude(&self, s: &[f64], k: usize) -> f64 {
        s[k].hypot(s[k + 1] / self.omega)
    }

    /// max over charges of |end − start| / amplitude, the amplitude floored
    /// at 1e-9 of the largest one.
    pub(super) fn residual(&self, end: &[f64], start: &[f64]) -> f64 {
        let big = self
            .charges
            .iter()
            .map(|&k| self.amplitude(end, k))
            .fold(0.0, f64::max)
            .max(1e-30);
        self.charges
            .iter()
            .map(|&k| (end[k] - start[k]).abs() / self.amplitude(end, k).max(1e-9 * big))
            .fold(0.0, f64::max)
    }

    /// The largest |charge|.
    fn qmax(&self, s: &[f64]) -> f64 {
        self.charges
            .iter()
            .map(|&k| s[k].abs())
            .fold(0.0, f64::max)
            .max(1e-30)
    }
}

/// Shooting-Newton iterations and drive periods integrated so far.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Count {
    newton_iterations: usize,
    periods: usize,
}

/// Matrix-free shooting: Newton–GMRES in charges weighted by their
/// amplitudes (the weights of the periodicity residual), so that the 2-norm
/// GMRES minimises matches the residual tested; right-preconditioned by the
/// secant model of I − M the cache holds (from earlier solves). `None` when
/// Newton does not converge; (`x0`, `s0`) are then its last accepted iterate.
fn matrix_free_shooting(
    sys: &mut System,
    o: &PssOptions,
    x0: &mut Vec<f64>,
    s0: &mut Vec<f64>,
    pc: &Periodicity,
    cache: &mut PssCache,
    count: &mut Count,
) -> Result<Option<PeriodicOrbit>, SimError> {
    let m = pc.charges.len();

    let mut model = cache
        .secant
        .take()
        .filter(|s| s.weights.len() == m)
        .unwrap_or_else(|| SecantModel::identity(m));
    let mut base = one_period(sys, o, x0, s0, true)?;
    count.periods += 1;
    let mut res = pc.residual(&base.state_end, s0);
    let mut failed = false;
    for _ in 0..o.max_newton {
        if res <= o.tol {
            break;
        }
        count.newton_iterations += 1;
        let weights = charge_weights(&base.state_end, &pc.charges, &|s: &[f64], k| {
            pc.amplitude(s, k)
        });
        model.rescale(&weights);
        if !model.b.iter().all(|x| x.is_finite()) {
            model = SecantModel::identity(m);
            model.weights.copy_from_slice(&weights);
        }
        let b: Vec<f64> = pc
            .charges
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
                    sys,
                    o,
                    x_ref,
                    s_ref,
                    end_ref,
                    &pc.charges,
                    &weights,
                    &z,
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
                count.periods += pairs.len() + 1;
                failed = true;
                break;
            }
            Err(e) => return Err(e),
        };
        count.periods += sol.matvecs;
        if sol.rel_residual > rtol.max(1e-3) {
            // The model did not help (or was stale): start afresh next time.
            failed = true;
        }
        model.update(&pairs);
        let dz = precondition(&sol.x);
        let delta: Vec<f64> = dz.iter().zip(&weights).map(|(y, w)| y * w).collect();
        let step = damped_step(
            sys,
            o,
            &base,
            s0,
            &pc.charges,
            &delta,
            res,
            &|e: &[f64], s: &[f64]| pc.residual(e, s),
        )?;
        count.periods += step.periods;
        let accepted = step.accepted.is_some();
        if let Some((sn, pr, rn)) = step.accepted {
            *x0 = base.x_end.clone();
            *s0 = sn;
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
        return Ok(Some(PeriodicOrbit {
            x0: base.x_end.clone(),
            state0: std::mem::take(s0),
            times: base.times,
            samples: base.samples,
            floquet,
            max_multiplier: max_mu,
            warnings,
            periodic: true,
            stable: max_mu.is_nan() || max_mu < 1.0,
            newton_iterations: count.newton_iterations,
            periods: count.periods,
            method: PssMethod::MatrixFreeShooting,
            residual: res,
            spectrum: None,
        }));
    }
    Ok(None)
}

/// Dense shooting: the monodromy matrix column by column from forward
/// differences; every multiplier is reported. `None` when Newton does not
/// converge; (`x0`, `s0`) are then its last accepted iterate.
fn dense_shooting(
    sys: &mut System,
    o: &PssOptions,
    x0: &mut Vec<f64>,
    s0: &mut Vec<f64>,
    pc: &Periodicity,
    count: &mut Count,
) -> Result<Option<PeriodicOrbit>, SimError> {
    let m = pc.charges.len();
    let mut base = one_period(sys, o, x0, s0, true)?;
    count.periods += 1;
    let mut res = pc.residual(&base.state_end, s0);
    // The monodromy matrix of the last Newton step (its eigenvalues are
    // the Floquet multipliers reported).
    let mut phi: Option<DMatrix<f64>> = None;
    for _ in 0..o.max_newton {
        if res <= o.tol {
            break;
        }
        count.newton_iterations += 1;
        let jac = match monodromy(
            sys,
            o,
            x0,
            s0,
            &base.state_end,
            &pc.charges,
            pc.qmax(s0).max(pc.qmax(&base.state_end)),
        ) {
            Ok(jac) => jac,
            Err(e) if integration_failed(&e) => break,
            Err(e) => return Err(e),
        };
        count.periods += m;
        let mut a = jac.clone();
        for i in 0..m {
            a[(i, i)] -= 1.0;
        }
        phi = Some(jac);
        let r = DVector::from_iterator(m, pc.charges.iter().map(|&k| base.state_end[k] - s0[k]));
        let Some(delta) = a.lu().solve(&(-r)) else {
            break;
        };
        let delta: Vec<f64> = delta.iter().copied().collect();
        // Damped update: halve the step while the residual grows.
        let step = damped_step(
            sys,
            o,
            &base,
            s0,
            &pc.charges,
            &delta,
            res,
            &|e: &[f64], s: &[f64]| pc.residual(e, s),
        )?;
        count.periods += step.periods;
        let accepted = step.accepted.is_some();
        if let Some((sn, pr, rn)) = step.accepted {
            *x0 = base.x_end.clone();
            *s0 = sn;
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
                count.periods += m;
                monodromy(
                    sys,
                    o,
                    x0,
                    s0,
                    &base.state_end,
                    &pc.charges,
                    pc.qmax(s0).max(pc.qmax(&base.state_end)),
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
        return Ok(Some(PeriodicOrbit {
            x0: base.x_end.clone(),
            state0: std::mem::take(s0),
            times: base.times,
            samples: base.samples,
            floquet,
            max_multiplier: max_mu,
            warnings,
            periodic: true,
            stable: max_mu.is_nan() || max_mu < 1.0,
            newton_iterations: count.newton_iterations,
            periods: count.periods,
            method: PssMethod::Shooting,
            residual: res,
            spectrum: None,
        }));
    }
    Ok(None)
}

/// Integrates period by period from (`x0`, `s0`) until periodic, as
/// `fallback` says (marked not periodic at once under [`Fallback::Skip`]).
fn integrate_until_periodic(
    sys: &mut System,
    o: &PssOptions,
    mut x0: Vec<f64>,
    mut s0: Vec<f64>,
    pc: &Periodicity,
    fallback: Fallback,
    count: Count,
) -> Result<PeriodicOrbit, SimError> {
    let m = pc.charges.len();
    let Count {
        newton_iterations,
        mut periods,
    } = count;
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
            method: PssMethod::Shooting,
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
    let mut res = pc.residual(&last.state_end, &s0);
    let mut n = 1;
    while res > o.tol && n < o.max_periods {
        sys.check_cancel()?;
        x0 = last.x_end.clone();
        s0 = last.state_end.clone();
        last = period(sys, &x0, &s0)?;
        periods += 1;
        n += 1;
        res = pc.residual(&last.state_end, &s0);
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
        method: PssMethod::Integration,
        residual: res,
        spectrum: None,
    })
}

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
