//! Floquet multipliers of a periodic orbit from its variational equation.
//!
//! Near an orbit x(t) of the circuit's equations f(x, t) + dq(x)/dt = 0 a
//! small perturbation obeys d/dt(C(t)·δx) + G(t)·δx = 0, with G = ∂f/∂x and
//! C = ∂q/∂x at the orbit ([`System::evaluate_split`]). Discretised on the
//! orbit's own time points with the transient's rules (backward Euler for
//! the first step and the step after a source corner, then the trapezoidal
//! rule or Gear with the transient's order ramp), this is the derivative of
//! the period map that shooting solves, taken exactly instead of by
//! differences of perturbed periods. (After a Newton failure the transient
//! retries the step by backward Euler and ramps the order up again; the
//! map takes those steps by the formulas of an uninterrupted ramp: an O(h²)
//! difference over the step and, under Gear, up to MAXORD − 2 more steps
//! at a lower order.) Its
//! dominant eigenvalues, over the node charges δq = C(0)·δx, are the
//! multipliers.
//!
//! The step matrices G + c·C are factored once per orbit (on one pivot
//! sequence) and kept, so each operator product costs one forward and back
//! substitution per step; above a memory budget they are rebuilt on every
//! product instead. No perturbation size is chosen, so the estimate cannot
//! fail the way a difference does when a perturbation sized for 96 nF
//! integrator capacitors is more than a femtofarad junction takes.

use super::SimOptions;
use super::System;
use super::krylov::{norm, orthogonalise, start_vector};
use super::tran::{next_order, step_integration};
use crate::devices::{Integration, MAX_ORDER};
use crate::error::SimError;
use crate::linalg::eigenvalues;
use crate::mna::{LinearSolver, MatrixPattern, RefactorLu};
use nalgebra::{Complex, DMatrix};

/// Arnoldi steps of the dominant-multiplier estimate before its first
/// convergence check.
const FLOQUET_ARNOLDI_STEPS: usize = 12;

/// Arnoldi steps between two convergence checks of the estimate.
const ARNOLDI_CHECK: usize = 6;

/// Largest number of Arnoldi steps of the estimate.
const FLOQUET_MAX_ARNOLDI_STEPS: usize = 60;

/// Largest memory, bytes, for the kept step factorisations and Jacobians
/// (per solve in flight: a two-direction sweep holds two); above it every
/// operator product rebuilds them.
const KEPT_STEPS_BUDGET: usize = 256 << 20;

/// The integration formulas of the steps ending at `times[1..]`, as the
/// transient takes them: backward Euler at the start and after a corner,
/// then the method's order ramp. One step's linearised equation is
/// (G_j + c0·C_j)·δx_j = −Σ c_i·C_{j−i}·δx_{j−i} (+ the trapezoidal rule's
/// −G_{j−1}·δx_{j−1}, from cb = −1).
fn step_rules(times: &[f64], corners: &[f64], options: &SimOptions) -> Vec<Integration> {
    let mut rules = Vec::with_capacity(times.len().saturating_sub(1));
    let mut order = 1;
    let mut restart = 0;
    for j in 1..times.len() {
        let h = times[j] - times[j - 1];
        let tol = 1e-9 * h.abs();
        let after_corner = j > 1 && corners.iter().any(|c| (c - times[j - 1]).abs() <= tol);
        if after_corner {
            order = 1;
            restart = j - 1;
        } else if j > 1 {
            order = next_order(order, j - restart, options.max_order());
        }
        // The accepted times the formula may read, newest first.
        let lo = restart.max(j.saturating_sub(MAX_ORDER));
        let mut past = [0.0; MAX_ORDER];
        for (p, &t) in past.iter_mut().zip(times[lo..j].iter().rev()) {
            *p = t;
        }
        rules.push(step_integration(
            options.method,
            order,
            times[j],
            &past[..j - lo],
        ));
    }
    rules
}

/// G and C at one point of the orbit, on the system's pattern.
struct PointJacobians {
    g: Vec<f64>,
    c: Vec<f64>,
}

/// The linearised period map over node charges, v = δq(0) ↦ δq(T).
struct VariationalPeriod<'a> {
    times: &'a [f64],
    samples: &'a [Vec<f64>],
    rules: Vec<Integration>,
    pattern: MatrixPattern,
    /// Jacobians at samples 1..=N and the factorised step matrices of steps
    /// 1..=N, when within [`KEPT_STEPS_BUDGET`].
    kept: Option<(Vec<PointJacobians>, Vec<RefactorLu>)>,
    /// The factorisation reused step after step otherwise.
    lu: RefactorLu,
    values: Vec<f64>,
}

fn singular_step(time: f64) -> SimError {
    SimError::Singular {
        time: Some(time),
        detail: "Floquet multipliers: the linearised step matrix is singular".into(),
    }
}

/// G and C at the orbit point (`x`, `t`).
fn point_jacobians(sys: &mut System, x: &[f64], t: f64) -> Result<PointJacobians, SimError> {
    let mut state = sys.state_from(x);
    let mut e = sys.new_split_evaluation();
    sys.evaluate_split(x, t, &mut state, &mut e)
        .map_err(|f| SimError::NonFinite {
            time: Some(t),
            detail: format!("Floquet multipliers: {}", sys.describe_failure(&f)),
        })?;
    Ok(PointJacobians { g: e.g, c: e.c })
}

/// Factors G + c0·C (assembled in `values`) into `lu`.
fn factor_step(
    values: &mut [f64],
    c0: f64,
    at: &PointJacobians,
    lu: &mut RefactorLu,
    time: f64,
) -> Result<(), SimError> {
    for ((v, g), c) in values.iter_mut().zip(&at.g).zip(&at.c) {
        *v = g + c0 * c;
    }
    lu.factor(values).map_err(|_| singular_step(time))
}

impl<'a> VariationalPeriod<'a> {
    fn new(sys: &mut System, times: &'a [f64], samples: &'a [Vec<f64>]) -> Result<Self, SimError> {
        let mut corners = Vec::new();
        sys.breakpoints(times[0], times[times.len() - 1], &mut corners);
        let rules = step_rules(times, &corners, &sys.options);
        let pattern = sys.pattern().clone();
        let mut lu = RefactorLu::new(&pattern).map_err(|e| SimError::Singular {
            time: None,
            detail: format!("Floquet multipliers: {e}"),
        })?;
        let mut values = pattern.new_values();
        // The first step's factorisation chooses the pivots every later one
        // reuses, and tells how much memory keeping them all takes.
        let steps = rules.len();
        let c0 = |j: usize| rules[j - 1].c0;
        let first = point_jacobians(sys, &samples[1], times[1])?;
        factor_step(&mut values, c0(1), &first, &mut lu, times[1])?;
        // G and C, the factorisation's L·U, its copy of A's values and
        // structure, and its work vectors.
        let per_step = 32 * (pattern.nnz() + 1) + 16 * lu.factor_nnz() + 96 * sys.size();
        let mut kept = None;
        if per_step.saturating_mul(steps) <= KEPT_STEPS_BUDGET {
            let mut jacs = Vec::with_capacity(steps);
            let mut lus = Vec::with_capacity(steps);
            jacs.push(first);
            lus.push(lu.clone());
            for j in 2..=steps {
                let jac = point_jacobians(sys, &samples[j], times[j])?;
                factor_step(&mut values, c0(j), &jac, &mut lu, times[j])?;
                jacs.push(jac);
                lus.push(lu.clone());
            }
            kept = Some((jacs, lus));
        }
        Ok(VariationalPeriod {
            times,
            samples,
            rules,
            pattern,
            kept,
            lu,
            values,
        })
    }

    /// δq(T) for δq(0) = `v` (length n, unknown i at index i − 1).
    fn apply(&mut self, sys: &mut System, v: &[f64]) -> Result<Vec<f64>, SimError> {
        let n = self.pattern.size();
        // δq = C·δx at the last MAX_ORDER points (newest first), and G·δx
        // at the last one.
        let mut qs = vec![vec![0.0; n + 1]; MAX_ORDER];
        qs[0][1..].copy_from_slice(v);
        let mut g1 = vec![0.0; n + 1];
        let mut dx = vec![0.0; n + 1];
        for j in 1..=self.rules.len() {
            let rule = self.rules[j - 1];
            let c0 = rule.c0;
            for i in 1..=n {
                let mut r = 0.0;
                for (cj, q) in rule.c[..rule.steps].iter().zip(&qs) {
                    r -= cj * q[i];
                }
                // q'(j−1) = −G·δx(j−1) along the linearised equation.
                dx[i] = r + rule.cb * g1[i];
            }
            let t = self.times[j];
            let fresh;
            let at = match &mut self.kept {
                Some((jacs, lus)) => {
                    lus[j - 1].solve(&mut dx).map_err(|_| singular_step(t))?;
                    &jacs[j - 1]
                }
                None => {
                    fresh = point_jacobians(sys, &self.samples[j], t)?;
                    factor_step(&mut self.values, c0, &fresh, &mut self.lu, t)?;
                    self.lu.solve(&mut dx).map_err(|_| singular_step(t))?;
                    &fresh
                }
            };
            qs.rotate_right(1);
            qs[0].iter_mut().for_each(|z| *z = 0.0);
            self.pattern.multiply_add(&at.c, &dx, &mut qs[0], 1.0);
            g1.iter_mut().for_each(|z| *z = 0.0);
            self.pattern.multiply_add(&at.g, &dx, &mut g1, 1.0);
        }
        if qs[0].iter().any(|z| !z.is_finite()) {
            return Err(SimError::NonFinite {
                time: self.times.last().copied(),
                detail: "Floquet multipliers: the linearised period left the finite numbers".into(),
            });
        }
        Ok(qs[0][1..].to_vec())
    }

    /// C at t = T (= t = 0).
    fn final_charge_jacobian(&self, sys: &mut System) -> Result<Vec<f64>, SimError> {
        let last = self.rules.len();
        match &self.kept {
            Some((jacs, _)) => Ok(jacs[last - 1].c.clone()),
            None => Ok(point_jacobians(sys, &self.samples[last], self.times[last])?.c),
        }
    }
}

/// The dominant Floquet multipliers of the periodic orbit recorded at
/// `times` (from t = 0 to t = T, the last point being the first again) with
/// solutions `samples`: the Ritz values of an Arnoldi run on the linearised
/// period map, at most [`FLOQUET_MAX_ARNOLDI_STEPS`] steps and no more than
/// `max_steps`.
///
/// The run stops at the first checkpoint (every [`ARNOLDI_CHECK`] steps from
/// [`FLOQUET_ARNOLDI_STEPS`] on) where the largest Ritz modulus ρ has
/// settled: within 1e-3·ρ of the last checkpoint, or within 2e-2 and both
/// below 0.95 (clearly stable, where an estimate only has to say so). The
/// operator is far from normal on macromodels, and a few Ritz values can lie
/// outside its spectrum: on the vendor-model n = 10 chain at ω·RC = 1.04,
/// 12 steps give 1.04 for a true 0.863, which 30 steps resolve.
pub(super) fn linearised_multipliers(
    sys: &mut System,
    times: &[f64],
    samples: &[Vec<f64>],
    max_steps: usize,
) -> Result<Vec<Complex<f64>>, SimError> {
    let n = sys.size();
    let max_steps = max_steps.min(FLOQUET_MAX_ARNOLDI_STEPS).min(n);
    if times.len() < 2 || times.len() != samples.len() || max_steps == 0 {
        return Ok(Vec::new());
    }
    let mut vp = VariationalPeriod::new(sys, times, samples)?;
    // Start in the charge space: C(0) times a vector exciting every unknown.
    let s = start_vector(n);
    let mut x = vec![0.0; n + 1];
    x[1..].copy_from_slice(&s);
    let mut q = vec![0.0; n + 1];
    let c0 = vp.final_charge_jacobian(sys)?;
    vp.pattern.multiply_add(&c0, &x, &mut q, 1.0);
    let mut v = q[1..].to_vec();
    let nv = norm(&v);
    if nv == 0.0 {
        return Ok(Vec::new());
    }
    v.iter_mut().for_each(|z| *z /= nv);
    let mut basis = vec![v];
    let mut h = DMatrix::<f64>::zeros(max_steps + 1, max_steps);
    let mut last_rho: Option<f64> = None;
    for j in 0..max_steps {
        sys.check_cancel()?;
        let mut w = vp.apply(sys, &basis[j])?;
        let proj = orthogonalise(&mut w, &basis);
        for (i, c) in proj.iter().enumerate() {
            h[(i, j)] = *c;
        }
        let hn = norm(&w);
        h[(j + 1, j)] = hn;
        let k = j + 1;
        let breakdown = hn <= 1e-14 * proj.iter().map(|c| c.abs()).fold(0.0, f64::max).max(1e-300);
        let checkpoint =
            k >= FLOQUET_ARNOLDI_STEPS && (k - FLOQUET_ARNOLDI_STEPS).is_multiple_of(ARNOLDI_CHECK);
        if breakdown || checkpoint || k == max_steps {
            let hk = h.view((0, 0), (k, k)).into_owned();
            // A Hessenberg matrix whose QR iteration does not converge
            // within its bound leaves the multipliers unknown.
            let ritz = eigenvalues(&hk).map_err(|e| SimError::Eigen {
                what: format!("the {k}-step Arnoldi Hessenberg matrix of the Floquet estimate"),
                source: e,
            })?;
            let rho = ritz.iter().map(|z| z.norm()).fold(0.0, f64::max);
            let settled = last_rho.is_some_and(|r0| {
                let d = (rho - r0).abs();
                d <= 1e-3 * rho || (d <= 2e-2 && rho.max(r0) < 0.95)
            });
            if breakdown || settled || k == max_steps || !rho.is_finite() {
                return Ok(ritz);
            }
            last_rho = Some(rho);
        }
        w.iter_mut().for_each(|z| *z /= hn);
        basis.push(w);
    }
    unreachable!("the last step returns")
}

#[cfg(test)]
mod tests {
    use super::linearised_multipliers;
    use crate::analysis::{Method, System};
    use crate::load::load_str;
    use nalgebra::Complex;

    fn system(text: &str) -> System {
        let el = load_str(text, "floquet.cir", &[]).unwrap();
        System::new(el.circuit, el.options.clone()).unwrap()
    }

    /// A uniform grid of `steps` steps over `period`, with zero solutions
    /// (the circuits below are linear: their Jacobians do not depend on x).
    fn grid(sys: &System, period: f64, steps: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
        let times = (0..=steps)
            .map(|j| period * j as f64 / steps as f64)
            .collect();
        (times, vec![vec![0.0; sys.size() + 1]; steps + 1])
    }

    /// A driven RC low-pass (τ = 1 ms, T = 1 ms, 50 steps): one charge, so
    /// the period map is the scalar recurrence of q' = −q/τ under the
    /// transient's rules — one backward-Euler step, then 49 trapezoidal or
    /// Gear-2 steps — which the sparse linearisation must reproduce to
    /// round-off.
    #[test]
    fn rc_multiplier_is_the_scalar_recurrence() {
        let deck = "rc\nV1 in 0 SIN(0 1 1k)\nR1 in out 1k\nC1 out 0 1u\n.end\n";
        let (period, steps, tau) = (1e-3, 50, 1e-3);
        let h = period / steps as f64;
        let lambda = -1.0 / tau;
        // BE start.
        let q1 = 1.0 / (1.0 - h * lambda);
        let trap =
            q1 * ((1.0 + 0.5 * h * lambda) / (1.0 - 0.5 * h * lambda)).powi(steps as i32 - 1);
        let (mut a, mut b) = (1.0, q1);
        for _ in 2..=steps {
            let c = (2.0 * b - 0.5 * a) / (1.5 - h * lambda);
            (a, b) = (b, c);
        }
        let gear = b;
        for (method, expected) in [(Method::Trapezoidal, trap), (Method::Gear, gear)] {
            let mut sys = system(deck);
            sys.options.method = method;
            let (times, samples) = grid(&sys, period, steps);
            let mu = linearised_multipliers(&mut sys, &times, &samples, 4).unwrap();
            let top = mu.iter().map(|z| z.norm()).fold(0.0, f64::max);
            assert!(
                (top - expected).abs() < 1e-12,
                "{method:?}: {top} vs {expected}"
            );
        }
    }

    /// The same RC low-pass under Gear with `.options maxord=4`: the order
    /// ramps as in the transient — backward Euler, BDF2 twice, BDF3, then
    /// BDF4 — each step the textbook constant-step formula
    /// Σ α_i·q(n−i) = h·λ·q(n), recurred here independently.
    #[test]
    fn rc_multiplier_follows_the_gear_order_ramp() {
        let deck = "rc\nV1 in 0 SIN(0 1 1k)\nR1 in out 1k\nC1 out 0 1u\n.options method=gear maxord=4\n.end\n";
        let (period, steps, tau) = (1e-3, 50, 1e-3);
        let z = period / steps as f64 * (-1.0 / tau);
        let alpha: [&[f64]; 4] = [
            &[1.0, -1.0],
            &[1.5, -2.0, 0.5],
            &[11.0 / 6.0, -3.0, 1.5, -1.0 / 3.0],
            &[25.0 / 12.0, -4.0, 3.0, -4.0 / 3.0, 0.25],
        ];
        let mut q = vec![1.0];
        for n in 1..=steps {
            let order = match n {
                1 => 1,
                2 | 3 => 2,
                4 => 3,
                _ => 4,
            };
            let a = alpha[order - 1];
            let rhs: f64 = (1..=order).map(|i| -a[i] * q[n - i]).sum();
            q.push(rhs / (a[0] - z));
        }
        let expected = q[steps];
        let mut sys = system(deck);
        assert_eq!(sys.options.max_order(), 4);
        let (times, samples) = grid(&sys, period, steps);
        let mu = linearised_multipliers(&mut sys, &times, &samples, 4).unwrap();
        let top = mu.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!((top - expected).abs() < 1e-12, "{top} vs {expected}");
    }

    /// A driven series RLC (ω0 = 1e4 rad/s, ζ = 0.05) with the drive period
    /// 2π/ω0 in 100 steps: the map's eigenvalues are R_BE(hλ)·R_TR(hλ)⁹⁹ for
    /// the two poles λ (the algebraic unknowns map to zero), to round-off.
    #[test]
    fn rlc_multipliers_are_the_poles_through_the_rules() {
        let deck = "rlc\nV1 in 0 SIN(0 1 1591.55)\nR1 in a 10\nL1 a b 10m\nC1 b 0 1u\n.end\n";
        let mut sys = system(deck);
        let period = 2.0 * std::f64::consts::PI / 1e4;
        let steps = 100;
        let h = period / steps as f64;
        let (r, l, c) = (10.0, 10e-3, 1e-6);
        let disc = Complex::new(r * r / (4.0 * l * l) - 1.0 / (l * c), 0.0).sqrt();
        let expected: Vec<Complex<f64>> = [1.0, -1.0]
            .iter()
            .map(|s| {
                let lam = Complex::new(-r / (2.0 * l), 0.0) + disc * *s;
                let z = lam * h;
                let be = Complex::new(1.0, 0.0) / (Complex::new(1.0, 0.0) - z);
                let tr = (Complex::new(1.0, 0.0) + z * 0.5) / (Complex::new(1.0, 0.0) - z * 0.5);
                be * tr.powu(steps as u32 - 1)
            })
            .collect();
        let (times, samples) = grid(&sys, period, steps);
        let mu = linearised_multipliers(&mut sys, &times, &samples, 2).unwrap();
        assert_eq!(mu.len(), 2, "{mu:?}");
        for e in &expected {
            let near = mu
                .iter()
                .map(|m| (m - e).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(near < 1e-10 * e.norm().max(1e-3), "{e} not in {mu:?}");
        }
        // Sanity: the pair's modulus is near exp(−ζ·ω0·T) = exp(−0.1π), the
        // backward-Euler start damping it by (1 + (ω0·h)²)^(−1/2) ≈ 0.998
        // more (and the trapezoidal steps by nothing).
        let ratio = expected[0].norm() / (-0.1 * std::f64::consts::PI).exp();
        assert!((ratio - 0.998).abs() < 1e-3, "{ratio}");
    }
}
