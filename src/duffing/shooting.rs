//! Periodic steady state by shooting-Newton on the drive period, with Floquet stability.
//!
//! The Poincaré (period) map `P(z)` integrates the chain over one drive period `T = 2π/ω`
//! with the fixed-step 5th-order Dormand–Prince scheme. Its Jacobian, the monodromy matrix
//! `M`, comes from the variational equations integrated alongside the orbit; each tangent
//! column costs `O(n)` per stage because the chain's Jacobian is block-tridiagonal
//! (see [`DuffingChain::var_rhs`]). Newton solves `P(z) − z = 0` with a damped step and a
//! bounded number of iterations, reusing the last monodromy (chord steps) while the residual
//! falls fast and refreshing it otherwise.
//!
//! Step counts come from error estimates: the state step from a step-doubling estimate of the
//! periodic state's error (`‖(I − M)⁻¹(P_{2N}(z*) − z*)‖`, 5th order), the variational step
//! from comparing monodromies computed with `N` and `2N` steps.
//!
//! If Newton fails, the chain is integrated forward period by period ("until periodic"): the
//! response is accepted as periodic when the period-to-period change of the state falls below
//! `1e-7·max(‖z‖∞, 1e-6)` and Newton then converges from there; otherwise it is flagged as not
//! periodic (quasi-periodic, chaotic or subharmonic) and no amplitude is reported (NaN).

// Index loops mirror the equations (several arrays indexed together).
#![allow(clippy::needless_range_loop)]

use super::integrate::{Dopri, fixed_dopri};
use super::model::DuffingChain;
use crate::analysis::Cancel;
use nalgebra::{DMatrix, DVector};
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Options for the periodic-state solver.
#[derive(Debug, Clone)]
pub struct ShootingOptions {
    /// Newton converges when `‖P(z) − z‖∞ ≤ newton_tol·max(‖z‖∞, 1e-3)`.
    pub newton_tol: f64,
    /// Maximum Newton iterations per attempt.
    pub max_newton: usize,
    /// Target error of the periodic state from the state discretisation (relative to `‖z‖∞`).
    pub state_tol: f64,
    /// Target error of the monodromy matrix entries (absolute; multipliers are O(1)).
    pub var_tol: f64,
    /// Maximum number of drive periods integrated by the fallback before flagging non-periodic.
    pub max_transient_periods: usize,
    /// Minimum number of state steps (and Fourier samples) per period.
    pub min_steps: usize,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        ShootingOptions {
            newton_tol: 1e-11,
            max_newton: 40,
            state_tol: 1e-7,
            var_tol: 3e-5,
            max_transient_periods: 3000,
            min_steps: 64,
        }
    }
}

/// A periodic steady state (or the flagged failure to find one).
#[derive(Debug, Clone)]
pub struct PeriodicOrbit {
    /// Drive frequency ω (dimensionless).
    pub omega: f64,
    /// State at `t = 0 (mod T)`: positions then velocities.
    pub state: Vec<f64>,
    /// Peak amplitude of the drive-frequency harmonic of each `x_i` (NaN if not periodic).
    pub amplitudes: Vec<f64>,
    /// Cosine phase (radians, relative to `t = 0`, the drive's time origin) of that harmonic.
    pub phases: Vec<f64>,
    /// Floquet multipliers (eigenvalues of the monodromy matrix).
    pub multipliers: Vec<Complex64>,
    /// Largest multiplier modulus.
    pub floquet_max: f64,
    /// All multipliers inside the unit circle.
    pub stable: bool,
    /// A period-T orbit was found (false: quasi-periodic/chaotic/subharmonic, or no convergence).
    pub periodic: bool,
    /// Newton iterations used (all attempts).
    pub iterations: usize,
    /// Final `‖P(z) − z‖∞`.
    pub residual: f64,
}

/// Floquet multipliers: eigenvalues of the monodromy matrix
/// ([`crate::linalg::eigenvalues`], bounded iterations). If they cannot be
/// computed (a non-finite entry, no convergence) the multipliers are NaN, which marks the
/// orbit as not stable.
pub fn floquet_multipliers(m: &DMatrix<f64>) -> Vec<Complex64> {
    match crate::linalg::eigenvalues(m) {
        Ok(ev) => ev.iter().map(|c| Complex64::new(c.re, c.im)).collect(),
        Err(_) => vec![Complex64::new(f64::NAN, f64::NAN); m.nrows()],
    }
}

/// Largest modulus (NaN if any multiplier is NaN).
fn max_modulus(mu: &[Complex64]) -> f64 {
    mu.iter().fold(0.0, |a: f64, c| {
        let r = c.norm();
        if r.is_nan() || a.is_nan() {
            f64::NAN
        } else {
            a.max(r)
        }
    })
}

/// Inverse of a square matrix by LU with partial pivoting (faer); `None` when a pivot is
/// exactly zero or the result is not finite (a singular or numerically singular matrix).
fn inverse(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    use faer::linalg::solvers::DenseSolveCore;
    let k = a.nrows();
    let fa = faer::Mat::<f64>::from_fn(k, a.ncols(), |i, j| a[(i, j)]);
    let lu = fa.partial_piv_lu();
    if (0..k).any(|i| lu.U()[(i, i)] == 0.0) {
        return None;
    }
    let inv = lu.inverse();
    let out = DMatrix::<f64>::from_fn(k, k, |i, j| inv[(i, j)]);
    out.iter().all(|x| x.is_finite()).then_some(out)
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, &x| a.max(x.abs()))
}

/// Shooting solver with cached step sizes and Jacobian, for use along a sweep.
pub struct Shooter<'a> {
    model: &'a DuffingChain,
    /// Options.
    pub opts: ShootingOptions,
    h_state: Option<f64>,
    h_var: Option<f64>,
    /// Approximate inverse of `M − I` (from the last monodromy, improved by Broyden updates).
    jac: Option<DMatrix<f64>>,
    /// The last monodromy computed and its ω.
    last_m: Option<(f64, DMatrix<f64>)>,
    rk_state: Dopri,
    rk_var: Dopri,
    calib_omega: f64,
    /// Number of period maps (state only) evaluated.
    pub maps: usize,
    /// Number of monodromy matrices evaluated.
    pub monodromies: usize,
    /// Checked at every Newton iteration and every period of the transient fallback: once it
    /// fires, [`Shooter::solve`] gives up at once (a non-periodic orbit).
    cancel: Cancel,
}

impl<'a> Shooter<'a> {
    /// A solver for `model` with the given options.
    pub fn new(model: &'a DuffingChain, opts: ShootingOptions) -> Self {
        let m = model.dim();
        Shooter {
            model,
            opts,
            h_state: None,
            h_var: None,
            jac: None,
            last_m: None,
            rk_state: Dopri::new(m),
            rk_var: Dopri::new(m + m * m),
            calib_omega: f64::NAN,
            maps: 0,
            monodromies: 0,
            cancel: Cancel::new(),
        }
    }

    /// Stops the solver when `cancel` fires (see [`Shooter::solve`]).
    pub fn set_cancel(&mut self, cancel: Cancel) {
        self.cancel = cancel;
    }

    fn steps_for(&self, period: f64, h: f64) -> usize {
        ((period / h).ceil() as usize).max(self.opts.min_steps)
    }

    /// Initial step guess: resolve the fastest linear mode and the drive.
    fn initial_h(&self, omega: f64) -> f64 {
        let md = self.model;
        let lam = (md.w0sq.abs() + 4.0 * md.delta.abs())
            .sqrt()
            .max(omega)
            .max(1e-3);
        0.1 / lam
    }

    /// One period map with `steps` steps.
    fn map_n(&mut self, omega: f64, z: &[f64], steps: usize) -> Vec<f64> {
        self.maps += 1;
        let md = self.model;
        let period = 2.0 * PI / omega;
        let h = period / steps as f64;
        let mut y = z.to_vec();
        let mut f = |t: f64, y: &[f64], dy: &mut [f64]| md.rhs(t, omega, y, dy);
        fixed_dopri(&mut self.rk_state, &mut f, &mut y, 0.0, h, steps, |_, _| {});
        y
    }

    fn map(&mut self, omega: f64, z: &[f64]) -> Vec<f64> {
        let h = self.h_state.unwrap_or_else(|| self.initial_h(omega));
        let steps = self.steps_for(2.0 * PI / omega, h);
        self.map_n(omega, z, steps)
    }

    /// Monodromy matrix at `z` with `steps` steps (state integrated alongside).
    fn monodromy_n(&mut self, omega: f64, z: &[f64], steps: usize) -> DMatrix<f64> {
        self.monodromies += 1;
        let md = self.model;
        let m = md.dim();
        let n = md.n;
        let period = 2.0 * PI / omega;
        let h = period / steps as f64;
        let mut y = vec![0.0; m + m * m];
        y[..m].copy_from_slice(z);
        for c in 0..m {
            y[m + c * m + c] = 1.0;
        }
        // Φ is stored row-major after the state so the variational right-hand side works on
        // contiguous rows (see `var_rhs_rows`).
        let mut f = |t: f64, y: &[f64], dy: &mut [f64]| {
            let (ys, yp) = y.split_at(m);
            let (dys, dyp) = dy.split_at_mut(m);
            md.rhs(t, omega, ys, dys);
            md.var_rhs_rows(&ys[..n], yp, dyp, m);
        };
        fixed_dopri(&mut self.rk_var, &mut f, &mut y, 0.0, h, steps, |_, _| {});
        DMatrix::from_row_slice(m, m, &y[m..])
    }

    fn monodromy(&mut self, omega: f64, z: &[f64]) -> DMatrix<f64> {
        let period = 2.0 * PI / omega;
        let h = match self.h_var {
            Some(h) => h,
            None => {
                // Calibrate the variational step: compare N and 2N, 5th-order scaling.
                let mut h = self.initial_h(omega) * 2.0;
                let mut out = None;
                for _ in 0..6 {
                    let nv = ((period / h).ceil() as usize).max(8);
                    let m1 = self.monodromy_n(omega, z, nv);
                    let m2 = self.monodromy_n(omega, z, 2 * nv);
                    let err = (&m1 - &m2).amax() * 32.0 / 31.0;
                    let hn = period / nv as f64;
                    let fac = (self.opts.var_tol / err.max(1e-300)).powf(0.2) * 0.9;
                    if err <= self.opts.var_tol {
                        out = Some((hn * fac.min(1.5), m2));
                        break;
                    }
                    h = hn * fac.clamp(0.2, 0.9);
                }
                let (hv, mm) = match out {
                    Some(o) => o,
                    None => {
                        let nv = ((period / h).ceil() as usize).max(8);
                        (h, self.monodromy_n(omega, z, nv))
                    }
                };
                self.h_var = Some(hv);
                return mm;
            }
        };
        let steps = ((period / h).ceil() as usize).max(8);
        self.monodromy_n(omega, z, steps)
    }

    fn refresh_jac(&mut self, omega: f64, z: &[f64]) -> DMatrix<f64> {
        let mm = self.monodromy(omega, z);
        let m = mm.nrows();
        let a = &mm - DMatrix::<f64>::identity(m, m);
        self.jac = inverse(&a);
        self.last_m = Some((omega, mm.clone()));
        mm
    }

    /// Damped quasi-Newton on `P(z) − z`: the inverse Jacobian `(M − I)⁻¹` from the last
    /// monodromy, improved by Broyden's ("good") rank-one updates of the inverse after each
    /// step; a fresh monodromy is computed only when a step fails to reduce the residual
    /// enough. Returns the converged state or `None`.
    fn newton(&mut self, omega: f64, guess: &[f64], iters: &mut usize) -> Option<(Vec<f64>, f64)> {
        let mut z = guess.to_vec();
        let pz = self.map(omega, &z);
        let mut r: Vec<f64> = pz.iter().zip(&z).map(|(a, b)| a - b).collect();
        let mut nr = inf_norm(&r);
        if !nr.is_finite() {
            return None;
        }
        let mut fresh = false;
        let mut slow = 0;
        for _ in 0..self.opts.max_newton {
            if self.cancel.is_cancelled() {
                return None;
            }
            let tol = self.opts.newton_tol * inf_norm(&z).max(1e-3);
            if nr <= tol {
                return Some((z, nr));
            }
            *iters += 1;
            if self.jac.is_none() {
                self.refresh_jac(omega, &z);
                fresh = true;
                self.jac.as_ref()?;
            }
            let mut accepted = None;
            let mut alpha = 1.0;
            let rv = DVector::from_column_slice(&r);
            let mut dz = self.jac.as_ref().unwrap() * &rv;
            for _ in 0..12 {
                let zt: Vec<f64> = z
                    .iter()
                    .zip(dz.iter())
                    .map(|(a, b)| a - alpha * b)
                    .collect();
                let pt = self.map(omega, &zt);
                let rt: Vec<f64> = pt.iter().zip(&zt).map(|(a, b)| a - b).collect();
                let nrt = inf_norm(&rt);
                // An approximate Jacobian only needs steady progress; a fresh one must give a
                // real decrease (Armijo-like on the max norm).
                let need = if fresh { 1.0 - 0.25 * alpha } else { 0.9 };
                if nrt.is_finite() && nrt <= need * nr {
                    accepted = Some((zt, rt, nrt));
                    break;
                }
                if !fresh {
                    self.refresh_jac(omega, &z);
                    fresh = true;
                    alpha = 1.0;
                    dz = self.jac.as_ref()? * &rv;
                } else {
                    alpha *= 0.5;
                }
            }
            let (zt, rt, nrt) = accepted?;
            // Broyden update of the inverse: H += (s − H y) sᵀH / (sᵀ H y).
            let sv = DVector::from_iterator(z.len(), zt.iter().zip(&z).map(|(a, b)| a - b));
            let yv = DVector::from_iterator(r.len(), rt.iter().zip(&r).map(|(a, b)| a - b));
            if let Some(h) = self.jac.as_mut() {
                let hy = &*h * &yv;
                let den = sv.dot(&hy);
                if den.abs() > 1e-300 {
                    let sth = h.tr_mul(&sv); // Hᵀ s = (sᵀ H)ᵀ
                    let u = (&sv - &hy) / den;
                    h.ger(1.0, &u, &sth, 1.0);
                }
            }
            let ratio = nrt / nr;
            z = zt;
            r = rt;
            nr = nrt;
            fresh = false;
            slow = if ratio > 0.5 { slow + 1 } else { 0 };
            if slow >= 3 {
                self.jac = None;
                slow = 0;
            }
        }
        let tol = self.opts.newton_tol * inf_norm(&z).max(1e-3);
        (nr <= tol).then_some((z, nr))
    }

    /// Step-doubling estimate of the periodic state's discretisation error; adapts `h_state`.
    /// Returns true if the current step was accurate enough.
    fn calibrate_state(&mut self, omega: f64, z: &[f64]) -> bool {
        let period = 2.0 * PI / omega;
        let h = self.h_state.unwrap_or_else(|| self.initial_h(omega));
        let steps = self.steps_for(period, h);
        let p2 = self.map_n(omega, z, 2 * steps);
        let e: Vec<f64> = p2.iter().zip(z).map(|(a, b)| a - b).collect();
        let Some(h) = self.jac.as_ref() else {
            return true;
        };
        let dz = h * DVector::from_column_slice(&e);
        let est = dz.amax() * 32.0 / 31.0;
        let tol = self.opts.state_tol * inf_norm(z).max(1e-6);
        let hn = period / steps as f64;
        let fac = (tol / est.max(1e-300)).powf(0.2) * 0.9;
        self.calib_omega = omega;
        if est <= tol {
            self.h_state = Some(hn * fac.min(1.3));
            true
        } else {
            self.h_state = Some(hn * fac.clamp(0.1, 0.9));
            false
        }
    }

    /// Integrate forward period by period until the Poincaré map settles, then polish with
    /// Newton. `None` if the response never becomes periodic within the period budget.
    fn settle(&mut self, omega: f64, start: &[f64], iters: &mut usize) -> Option<(Vec<f64>, f64)> {
        let mut z = start.to_vec();
        let mut k = 0;
        while k < self.opts.max_transient_periods {
            if self.cancel.is_cancelled() {
                return None;
            }
            let zn = self.map(omega, &z);
            if !inf_norm(&zn).is_finite() {
                return None;
            }
            let diff: f64 = zn
                .iter()
                .zip(&z)
                .fold(0.0, |a, (p, q)| a.max((p - q).abs()));
            z = zn;
            k += 1;
            if diff <= 1e-7 * inf_norm(&z).max(1e-6) || (k % 100 == 0 && diff < 1e-3) {
                self.jac = None;
                if let Some(res) = self.newton(omega, &z, iters) {
                    return Some(res);
                }
            }
        }
        None
    }

    /// Periodic steady state at `omega`, starting from `guess` (positions then velocities).
    ///
    /// With `follow_attractor`, an orbit found by Newton that is unstable is rejected in favour
    /// of the attractor reached by integrating forward from `guess` (what a physical sweep does);
    /// without it, unstable periodic orbits are returned as such (`stable = false`). Once the
    /// solver's [`Cancel`] has fired it returns promptly with `periodic = false`.
    pub fn solve(&mut self, omega: f64, guess: &[f64], follow_attractor: bool) -> PeriodicOrbit {
        let mut iters = 0;
        self.transport_jacobian(omega, guess);
        let mut found = self.newton(omega, guess, &mut iters);
        if found.is_none() {
            self.jac = None;
            found = self.settle(omega, guess, &mut iters);
        }
        // Step-size control from the error estimate (first point, then every 10% change in ω).
        if let Some((z, _)) = found.as_ref() {
            let need = self.h_state.is_none()
                || !self.calib_omega.is_finite()
                || (omega / self.calib_omega - 1.0).abs() > 0.1;
            if need {
                let z0 = z.clone();
                if self.jac.is_none() {
                    self.refresh_jac(omega, &z0);
                }
                for _ in 0..4 {
                    if self.calibrate_state(omega, &found.as_ref().unwrap().0) {
                        break;
                    }
                    found = self.newton(omega, &z0, &mut iters).or(found);
                }
            }
        }
        let Some((z, res)) = found else {
            return self.not_periodic(omega, guess, iters);
        };
        // Monodromy at the converged orbit: Floquet multipliers, and (transported) the
        // starting Jacobian at the next ω; its inverse is formed only when needed.
        let mm = self.monodromy(omega, &z);
        self.jac = None;
        self.last_m = Some((omega, mm.clone()));
        let multipliers = floquet_multipliers(&mm);
        let floquet_max = max_modulus(&multipliers);
        let stable = floquet_max < 1.0;
        if !stable && follow_attractor {
            // Sweep semantics: the state left on an unstable orbit would drift away; follow it.
            self.jac = None;
            let pert: Vec<f64> = guess.to_vec();
            if let Some((z2, res2)) = self.settle(omega, &pert, &mut iters) {
                let mm2 = self.refresh_jac(omega, &z2);
                let mult2 = floquet_multipliers(&mm2);
                let fm2 = max_modulus(&mult2);
                if fm2 < 1.0 {
                    return self.finish(omega, z2, mult2, fm2, iters, res2);
                }
            }
            let mut o = self.not_periodic(omega, &z, iters);
            o.multipliers = multipliers;
            o.floquet_max = floquet_max;
            return o;
        }
        self.finish(omega, z, multipliers, floquet_max, iters, res)
    }

    fn finish(
        &mut self,
        omega: f64,
        z: Vec<f64>,
        multipliers: Vec<Complex64>,
        floquet_max: f64,
        iterations: usize,
        residual: f64,
    ) -> PeriodicOrbit {
        let (amplitudes, phases) = self.harmonic1(omega, &z);
        PeriodicOrbit {
            omega,
            state: z,
            amplitudes,
            phases,
            multipliers,
            floquet_max,
            stable: floquet_max < 1.0,
            periodic: true,
            iterations,
            residual,
        }
    }

    fn not_periodic(&self, omega: f64, z: &[f64], iterations: usize) -> PeriodicOrbit {
        let n = self.model.n;
        PeriodicOrbit {
            omega,
            state: z.to_vec(),
            amplitudes: vec![f64::NAN; n],
            phases: vec![f64::NAN; n],
            multipliers: Vec::new(),
            floquet_max: f64::NAN,
            stable: false,
            periodic: false,
            iterations,
            residual: f64::NAN,
        }
    }

    /// Drive-frequency harmonic of each position over one period of the orbit through `z`.
    ///
    /// The orbit is sampled at the `N` uniform step points of one period and the first
    /// harmonic taken by the discrete Fourier sum (the trapezoidal rule on a periodic
    /// function): it is exact for harmonics below `N − 1`, and the response's harmonics decay
    /// geometrically, so the aliasing error with `N ≥ 64` is far below the integration error.
    fn harmonic1(&mut self, omega: f64, z: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let period = 2.0 * PI / omega;
        let h = self.h_state.unwrap_or_else(|| self.initial_h(omega));
        let steps = self.steps_for(period, h);
        let n = self.model.n;
        let mut ca = vec![0.0; n];
        let mut sb = vec![0.0; n];
        let md = self.model;
        self.maps += 1;
        let mut y = z.to_vec();
        let mut f = |t: f64, y: &[f64], dy: &mut [f64]| md.rhs(t, omega, y, dy);
        let dtheta = 2.0 * PI / steps as f64;
        fixed_dopri(
            &mut self.rk_state,
            &mut f,
            &mut y,
            0.0,
            period / steps as f64,
            steps,
            |j, y| {
                // Sample j = steps is sample 0 again (periodic orbit): skip it.
                if j < steps {
                    let (s, c) = (j as f64 * dtheta).sin_cos();
                    for i in 0..n {
                        ca[i] += y[i] * c;
                        sb[i] += y[i] * s;
                    }
                }
            },
        );
        let scale = 2.0 / steps as f64;
        let mut amps = Vec::with_capacity(n);
        let mut phases = Vec::with_capacity(n);
        for i in 0..n {
            let a = scale * ca[i];
            let b = scale * sb[i];
            amps.push(a.hypot(b));
            phases.push((-b).atan2(a));
        }
        (amps, phases)
    }

    /// Carry the last monodromy to a new ω: the period changes by `ΔT`, so
    /// `M(T + ΔT) ≈ exp(ΔT·J(z)) M(T)` with `J` the chain Jacobian at the orbit's `t = 0` state
    /// (second-order Taylor series of the exponential, applied with the sparse `J`). This
    /// removes the dominant change of `M` (the phase advance of the fast modes) so the
    /// quasi-Newton iteration starts with a good inverse Jacobian.
    fn transport_jacobian(&mut self, omega: f64, z: &[f64]) {
        let Some((w_old, m_old)) = self.last_m.as_ref() else {
            return;
        };
        if *w_old == omega {
            if self.jac.is_none() {
                let m = m_old.nrows();
                self.jac = inverse(&(m_old - DMatrix::<f64>::identity(m, m)));
            }
            return;
        }
        let dt = 2.0 * PI / omega - 2.0 * PI / w_old;
        let md = self.model;
        let m = md.dim();
        let x = &z[..md.n];
        let mut j1 = DMatrix::<f64>::zeros(m, m);
        let mut j2 = DMatrix::<f64>::zeros(m, m);
        for c in 0..m {
            md.var_rhs(
                x,
                m_old.column(c).as_slice(),
                j1.column_mut(c).as_mut_slice(),
            );
        }
        for c in 0..m {
            md.var_rhs(x, j1.column(c).as_slice(), j2.column_mut(c).as_mut_slice());
        }
        let pred = m_old + j1 * dt + j2 * (0.5 * dt * dt);
        let a = &pred - DMatrix::<f64>::identity(m, m);
        if let Some(h) = inverse(&a) {
            self.jac = Some(h);
        }
        self.last_m = Some((omega, pred));
    }

    /// Monodromy matrix (Jacobian of the period map) at state `z`, with the calibrated
    /// variational step (calibrating it on first use).
    pub fn monodromy_at(&mut self, omega: f64, z: &[f64]) -> DMatrix<f64> {
        self.monodromy(omega, z)
    }

    /// Number of variational steps per period the solver would use at `omega` (None before
    /// calibration).
    pub fn var_steps(&self, omega: f64) -> Option<usize> {
        self.h_var
            .map(|h| ((2.0 * PI / omega / h).ceil() as usize).max(8))
    }

    /// Number of state steps per period at `omega`.
    pub fn state_steps(&self, omega: f64) -> usize {
        let h = self.h_state.unwrap_or_else(|| self.initial_h(omega));
        self.steps_for(2.0 * PI / omega, h)
    }

    /// Forget the cached Jacobian (e.g. before jumping to an unrelated starting state).
    pub fn reset_jacobian(&mut self) {
        self.jac = None;
        self.last_m = None;
    }
}

/// Periodic steady state of `model` at drive frequency `omega` from the initial guess `guess`
/// (positions then velocities, length `2n`); unstable orbits are returned as found.
pub fn periodic_orbit(
    model: &DuffingChain,
    omega: f64,
    guess: &[f64],
    opts: &ShootingOptions,
) -> PeriodicOrbit {
    Shooter::new(model, opts.clone()).solve(omega, guess, false)
}
