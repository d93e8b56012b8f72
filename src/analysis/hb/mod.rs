//! Harmonic balance: the periodic steady state of a circuit driven at a
//! known period, solved in the frequency domain.
//!
//! Each unknown is a truncated Fourier series
//! x(t) = a₀ + Σₖ₌₁ᴷ (aₖ·cos kωt + bₖ·sin kωt), ω = 2π/T, with peak
//! coefficients. The circuit's equations F(x) = f(x, t) + dq(x)/dt are
//! evaluated at S = 3K + 1 equally spaced instants of the period (the
//! devices evaluated in the time domain as in a transient step,
//! [`System::evaluate_split`]) and projected onto harmonics 0…K; the time
//! derivative is exact in the frequency domain (a factor kω). That gives
//! n(2K + 1) real equations in as many coefficients, solved by Newton's
//! method. Each Newton equation is solved by restarted GMRES with the exact
//! Jacobian product (G(t) and C(t) at the instants), right-preconditioned by
//! the block-diagonal matrix of the time-averaged Jacobians, Ḡ + jkωC̄ for
//! harmonic k: one sparse LU per harmonic and Newton step, each on a
//! pattern analysed once per [`HbWorkspace`].
//!
//! For a smooth circuit the error falls geometrically with K; a solution's
//! `truncation` (the largest magnitude of harmonic K relative to the largest
//! AC amplitude) measures how far K is from enough. With 3K + 1 instants,
//! products of two truncated series (quadratic nonlinearities) do not alias
//! into harmonics 0…K; higher products alias by the size of the truncated
//! harmonics. Every independent source must repeat with the period T (DC,
//! or a SIN at the drive frequency or a harmonic of it): harmonic balance
//! finds the response to a periodic drive only.

mod driver;
mod spectrum;

pub use driver::HbSettings;
pub(in crate::analysis) use driver::solve_hb;
pub use spectrum::Spectrum;

use super::krylov::gmres;
use super::system::SplitEvaluation;
use super::{System, Tolerances};
use crate::error::SimError;
use crate::mna::{
    LinearSolver, MatrixPattern, PatternBuilder, SolverKind, UnknownKind, new_solver,
};
use std::f64::consts::PI;

/// Settings of a harmonic-balance solve.
#[derive(Clone, Debug, PartialEq)]
pub struct HbOptions {
    /// The drive period T, s.
    pub period: f64,
    /// Harmonics K kept above DC.
    pub harmonics: usize,
    /// Newton tolerance: the last update of every coefficient at most `tol`
    /// times the amplitude of its unknown (floored at 1e-6 of the largest
    /// amplitude of the same kind, voltage or current). Default 1e-9.
    pub tol: f64,
    /// Newton iteration limit (default 50).
    pub max_newton: usize,
    /// GMRES restart length (default 60; at most 8 cycles per Newton step).
    pub gmres_restart: usize,
    /// Tolerances of the operating point a solve without a guess starts
    /// from (default `None`: the netlist's).
    pub tolerances: Option<Tolerances>,
}

impl HbOptions {
    /// Defaults for drive period `period` (s) and `harmonics` harmonics.
    pub fn new(period: f64, harmonics: usize) -> Self {
        HbOptions {
            period,
            harmonics,
            tol: 1e-9,
            max_newton: 50,
            gmres_restart: 60,
            tolerances: None,
        }
    }
}

/// A harmonic-balance solution.
#[derive(Clone, Debug, PartialEq)]
pub struct HbSolution {
    /// The coefficients found.
    pub spectrum: Spectrum,
    /// Whether Newton's method met the tolerance.
    pub converged: bool,
    /// Newton iterations used.
    pub newton_iterations: usize,
    /// GMRES operator applications, over all Newton iterations.
    pub linear_iterations: usize,
    /// The last Newton update relative to its tolerance (≤ 1 when converged).
    pub update: f64,
    /// [`Spectrum::truncation`] over the node voltages.
    pub truncation: f64,
}

/// The time grid, the preconditioner's factorisations and the scratch of a
/// harmonic-balance solve, kept in an [`HbWorkspace`] between solves of the
/// same circuit pattern and harmonic count (a frequency sweep).
struct Workspace {
    /// The pattern's columns and rows, to recognise the circuit.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    harmonics: usize,
    /// cos and sin of 2πks/S, at `[s·(K + 1) + k]`.
    cos: Vec<f64>,
    sin: Vec<f64>,
    samples: usize,
    /// The DC block's LU (pattern of the circuit).
    dc_lu: Box<dyn LinearSolver>,
    /// Per value of the circuit's pattern, its four value indices in the
    /// 2n × 2n pattern of a harmonic's real block [[Ḡ, kωC̄], [−kωC̄, Ḡ]].
    block_index: Vec<[usize; 4]>,
    block_lu: Vec<Box<dyn LinearSolver>>,
    /// The kind of LU built (`.options solver=`).
    solver: SolverKind,
    block_values: Vec<f64>,
    /// Time-averaged Jacobians.
    g_mean: Vec<f64>,
    c_mean: Vec<f64>,
    /// Per equation: 1 / (largest |Ḡ| + ω|C̄| in its row). Node equations
    /// (A) and branch equations (V, with op-amp gains of 1e6) differ by many
    /// orders of magnitude; GMRES and the step control work on the scaled
    /// residual, where every equation counts.
    row_scale: Vec<f64>,
    /// Per instant: the split evaluation and the device state.
    evals: Vec<SplitEvaluation>,
    states: Vec<Vec<f64>>,
}

/// Storage reused by the harmonic-balance solves of a caller (the LU patterns and
/// factors of the preconditioner, kept while the circuit's pattern and K stay the same).
/// Only allocations are saved: every solve forgets the pivots it finds there, so its
/// result depends on its inputs alone.
#[derive(Default)]
pub struct HbWorkspace(Option<Workspace>);

impl std::fmt::Debug for HbWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HbWorkspace")
            .field("harmonics", &self.0.as_ref().map(|w| w.harmonics))
            .finish()
    }
}

impl Workspace {
    fn fits(&self, p: &MatrixPattern, harmonics: usize, solver: SolverKind) -> bool {
        self.harmonics == harmonics
            && self.solver == solver
            && self.col_ptr == p.col_ptr()
            && self.row_idx == p.row_idx()
    }

    fn new(sys: &System, harmonics: usize) -> Result<Self, SimError> {
        let p = sys.pattern();
        let n = p.size();
        let analyse = |e: crate::mna::SolverError| {
            SimError::Circuit(format!(
                "cannot analyse the harmonic-balance preconditioner: {e}"
            ))
        };
        let solver = sys.options.solver;
        let samples = 3 * harmonics + 1;
        let mut cos = vec![0.0; samples * (harmonics + 1)];
        let mut sin = vec![0.0; samples * (harmonics + 1)];
        for s in 0..samples {
            for k in 0..=harmonics {
                let th = 2.0 * PI * (k * s) as f64 / samples as f64;
                cos[s * (harmonics + 1) + k] = th.cos();
                sin[s * (harmonics + 1) + k] = th.sin();
            }
        }
        let mut pb = PatternBuilder::new(2 * n);
        let (cp, ri) = (p.col_ptr(), p.row_idx());
        let mut slots = Vec::with_capacity(p.nnz());
        for c in 0..n {
            for &r in &ri[cp[c]..cp[c + 1]] {
                let (r, c) = (r + 1, c + 1);
                slots.push([
                    pb.entry(r, c),
                    pb.entry(r + n, c + n),
                    pb.entry(r, c + n),
                    pb.entry(r + n, c),
                ]);
            }
        }
        let block_pattern = pb.finish();
        let block_index = slots
            .iter()
            .map(|s| s.map(|slot| block_pattern.value_index(slot)))
            .collect();
        let block_lu = (0..harmonics)
            .map(|_| new_solver(solver, &block_pattern).map_err(analyse))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Workspace {
            col_ptr: cp.to_vec(),
            row_idx: ri.to_vec(),
            harmonics,
            cos,
            sin,
            samples,
            dc_lu: new_solver(solver, p).map_err(analyse)?,
            solver,
            block_values: block_pattern.new_values(),
            block_index,
            block_lu,
            g_mean: p.new_values(),
            c_mean: p.new_values(),
            row_scale: vec![1.0; n],
            evals: (0..samples).map(|_| sys.new_split_evaluation()).collect(),
            states: vec![vec![0.0; sys.state_len()]; samples],
        })
    }

    /// x at instant `s` from flat coefficients `z` (n per block) into `out`.
    fn synthesize(&self, z: &[f64], n: usize, s: usize, out: &mut [f64]) {
        let kk = self.harmonics + 1;
        out[0] = 0.0;
        out[1..=n].copy_from_slice(&z[..n]);
        for k in 1..=self.harmonics {
            let (c, sn) = (self.cos[s * kk + k], self.sin[s * kk + k]);
            let a = &z[(2 * k - 1) * n..2 * k * n];
            let b = &z[2 * k * n..(2 * k + 1) * n];
            for i in 0..n {
                out[i + 1] += c * a[i] + sn * b[i];
            }
        }
    }

    /// Adds the projection of `y` (instant `s`, length n + 1) onto
    /// harmonics 0…K into `acc` (flat).
    fn project_add(&self, y: &[f64], n: usize, s: usize, acc: &mut [f64]) {
        let kk = self.harmonics + 1;
        let w = 1.0 / self.samples as f64;
        for i in 0..n {
            acc[i] += w * y[i + 1];
        }
        for k in 1..=self.harmonics {
            let (c, sn) = (
                2.0 * w * self.cos[s * kk + k],
                2.0 * w * self.sin[s * kk + k],
            );
            let (lo, hi) = acc[(2 * k - 1) * n..(2 * k + 1) * n].split_at_mut(n);
            for i in 0..n {
                lo[i] += c * y[i + 1];
                hi[i] += sn * y[i + 1];
            }
        }
    }

    /// acc += D·q for the flat charge projection `q`: the time derivative,
    /// aₖ ← kω·bₖ, bₖ ← −kω·aₖ.
    fn add_derivative(&self, q: &[f64], n: usize, omega: f64, acc: &mut [f64]) {
        for k in 1..=self.harmonics {
            let kw = k as f64 * omega;
            for i in 0..n {
                acc[(2 * k - 1) * n + i] += kw * q[2 * k * n + i];
                acc[2 * k * n + i] -= kw * q[(2 * k - 1) * n + i];
            }
        }
    }

    /// Factors the block-diagonal preconditioner from the time-averaged
    /// Jacobians of the last evaluation.
    fn factor_preconditioner(&mut self, omega: f64) -> Result<(), SimError> {
        let s = self.samples as f64;
        self.g_mean.iter_mut().for_each(|v| *v = 0.0);
        self.c_mean.iter_mut().for_each(|v| *v = 0.0);
        for e in &self.evals {
            for (m, v) in self.g_mean.iter_mut().zip(&e.g) {
                *m += v / s;
            }
            for (m, v) in self.c_mean.iter_mut().zip(&e.c) {
                *m += v / s;
            }
        }
        let n = self.row_scale.len();
        let mut row_max = vec![0.0f64; n];
        for c in 0..n {
            for v in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[v];
                row_max[r] = row_max[r].max(self.g_mean[v].abs() + omega * self.c_mean[v].abs());
            }
        }
        for (d, m) in self.row_scale.iter_mut().zip(&row_max) {
            *d = if *m > 0.0 && m.is_finite() {
                1.0 / m
            } else {
                1.0
            };
        }
        let singular = |what: String| SimError::Singular {
            time: None,
            detail: format!("harmonic balance: the time-averaged Jacobian of {what} is singular"),
        };
        self.dc_lu
            .factor(&self.g_mean)
            .map_err(|_| singular("DC".into()))?;
        for k in 1..=self.harmonics {
            let kw = k as f64 * omega;
            self.block_values.iter_mut().for_each(|v| *v = 0.0);
            for (v, idx) in self.block_index.iter().enumerate() {
                let (g, c) = (self.g_mean[v], self.c_mean[v]);
                self.block_values[idx[0]] = g;
                self.block_values[idx[1]] = g;
                self.block_values[idx[2]] = kw * c;
                self.block_values[idx[3]] = -kw * c;
            }
            self.block_lu[k - 1]
                .factor(&self.block_values)
                .map_err(|_| singular(format!("harmonic {k}")))?;
        }
        Ok(())
    }

    /// ‖D·r‖₂ with D the row scaling repeated over the harmonic blocks.
    fn scaled_norm(&self, r: &[f64]) -> f64 {
        let n = self.row_scale.len();
        r.iter()
            .enumerate()
            .map(|(j, v)| (v * self.row_scale[j % n]).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// v ← D·v.
    fn scale_rows(&self, v: &mut [f64]) {
        let n = self.row_scale.len();
        for (j, x) in v.iter_mut().enumerate() {
            *x *= self.row_scale[j % n];
        }
    }

    /// z = P⁻¹·v (flat, n per block).
    fn precondition(&mut self, v: &[f64], n: usize) -> Result<Vec<f64>, SimError> {
        let mut z = vec![0.0; v.len()];
        let fail = |_| SimError::Singular {
            time: None,
            detail: "harmonic balance: preconditioner solve failed".into(),
        };
        let mut rhs = vec![0.0; 2 * n + 1];
        rhs[1..=n].copy_from_slice(&v[..n]);
        self.dc_lu.solve_unrefined(&mut rhs[..=n]).map_err(fail)?;
        z[..n].copy_from_slice(&rhs[1..=n]);
        for k in 1..=self.harmonics {
            let (a, b) = ((2 * k - 1) * n, 2 * k * n);
            rhs[1..=n].copy_from_slice(&v[a..a + n]);
            rhs[n + 1..=2 * n].copy_from_slice(&v[b..b + n]);
            self.block_lu[k - 1]
                .solve_unrefined(&mut rhs)
                .map_err(fail)?;
            z[a..a + n].copy_from_slice(&rhs[1..=n]);
            z[b..b + n].copy_from_slice(&rhs[n + 1..=2 * n]);
        }
        Ok(z)
    }
}

/// Evaluates the harmonic-balance residual at `x` (flat) into `r`; the
/// per-instant Jacobians stay in the workspace. Returns whether a device
/// limited its junction voltages.
fn evaluate(
    sys: &mut System,
    ws: &mut Workspace,
    x: &[f64],
    period: f64,
    r: &mut [f64],
) -> Result<bool, SimError> {
    let n = sys.size();
    let omega = 2.0 * PI / period;
    let mut xs = vec![0.0; n + 1];
    let mut q = vec![0.0; r.len()];
    r.iter_mut().for_each(|v| *v = 0.0);
    let mut limited = false;
    for s in 0..ws.samples {
        ws.synthesize(x, n, s, &mut xs);
        let t = period * s as f64 / ws.samples as f64;
        let (state, eval) = (&mut ws.states[s], &mut ws.evals[s]);
        limited |= sys
            .evaluate_split(&xs, t, state, eval)
            .map_err(|f| SimError::NonFinite {
                time: Some(t),
                detail: format!("harmonic balance: {}", sys.describe_failure(&f)),
            })?;
        let e = &ws.evals[s];
        ws.project_add(&e.f, n, s, r);
        ws.project_add(&e.q, n, s, &mut q);
    }
    ws.add_derivative(&q, n, omega, r);
    Ok(limited)
}

/// J·z for the Jacobian at the last evaluation (flat vectors).
fn jacobian_times(sys: &System, ws: &Workspace, z: &[f64], omega: f64) -> Vec<f64> {
    let n = sys.size();
    let p = sys.pattern();
    let mut out = vec![0.0; z.len()];
    let mut q = vec![0.0; z.len()];
    let mut zs = vec![0.0; n + 1];
    let mut u = vec![0.0; n + 1];
    let mut w = vec![0.0; n + 1];
    for s in 0..ws.samples {
        ws.synthesize(z, n, s, &mut zs);
        u.iter_mut().for_each(|v| *v = 0.0);
        w.iter_mut().for_each(|v| *v = 0.0);
        p.multiply_add(&ws.evals[s].g, &zs, &mut u, 1.0);
        p.multiply_add(&ws.evals[s].c, &zs, &mut w, 1.0);
        ws.project_add(&u, n, s, &mut out);
        ws.project_add(&w, n, s, &mut q);
    }
    ws.add_derivative(&q, n, omega, &mut out);
    out
}

/// A Newton step no larger than this many tolerances that cannot lower the
/// residual (or lowers it by less than half) is taken as convergence to
/// round-off.
const STAGNATION_RATIO: f64 = 100.0;

/// Round-off level of a coefficient, relative to the largest amplitude of
/// its kind: 64 ε.
const ROUNDOFF: f64 = 64.0 * f64::EPSILON;

/// The largest update ratio |Δ|/(tol·scale) over all coefficients, with the
/// scale of each unknown its largest coefficient magnitude, floored at 1e-6
/// of the largest among unknowns of its kind, and the tolerance floored at
/// [`ROUNDOFF`] of that largest one.
fn update_ratio(sys: &System, x: &[f64], dx: &[f64], nc: usize, tol: f64) -> f64 {
    let n = sys.size();
    let mut scale = vec![0.0f64; n];
    for c in 0..nc {
        for i in 0..n {
            scale[i] = scale[i].max(x[c * n + i].abs());
        }
    }
    let kind_max = |want: UnknownKind| {
        (0..n)
            .filter(|&i| sys.kind(i + 1) == want)
            .map(|i| scale[i])
            .fold(0.0f64, f64::max)
    };
    let (vmax, imax) = (
        kind_max(UnknownKind::Voltage),
        kind_max(UnknownKind::Current),
    );
    let mut worst = 0.0f64;
    for i in 0..n {
        let floor = if sys.kind(i + 1) == UnknownKind::Voltage {
            vmax
        } else {
            imax
        };
        // Below round-off of the largest amplitudes no update is resolved.
        let s = (tol * scale[i].max(1e-6 * floor))
            .max(ROUNDOFF * floor)
            .max(1e-300);
        for c in 0..nc {
            worst = worst.max(dx[c * n + i].abs() / s);
        }
    }
    worst
}

/// Solves for the periodic steady state by harmonic balance, starting from
/// `guess` (re-sized to `o.harmonics`) or, without one, from the DC
/// operating point. A solve that does not converge returns its last
/// iterate with `converged = false`; device evaluations that fail (NaN,
/// singular preconditioner) are errors.
pub fn harmonic_balance(
    sys: &mut System,
    o: &HbOptions,
    guess: Option<&Spectrum>,
) -> Result<HbSolution, SimError> {
    harmonic_balance_in(sys, o, guess, &mut HbWorkspace::default())
}

/// [`harmonic_balance`] reusing the storage in `workspace` (left there for the next solve).
pub fn harmonic_balance_in(
    sys: &mut System,
    o: &HbOptions,
    guess: Option<&Spectrum>,
    workspace: &mut HbWorkspace,
) -> Result<HbSolution, SimError> {
    if !(o.period > 0.0 && o.period.is_finite()) || o.harmonics == 0 {
        return Err(SimError::Analysis(format!(
            "harmonic balance needs a positive period and at least 1 harmonic (got T = {}, K = {})",
            o.period, o.harmonics
        )));
    }
    let n = sys.size();
    let k = o.harmonics;
    let mut x = match guess {
        Some(g) if g.unknowns() == n => g.with_harmonics(k),
        Some(g) => {
            return Err(SimError::Analysis(format!(
                "harmonic-balance guess has {} unknowns, the circuit {n}",
                g.unknowns()
            )));
        }
        None => {
            let tol = o.tolerances.unwrap_or_else(|| sys.options.tolerances());
            let op = super::operating_point_with(sys, None, tol)?;
            Spectrum::constant(&op.x, k)
        }
    }
    .coef;
    let cached = workspace
        .0
        .take()
        .filter(|w| w.fits(sys.pattern(), k, sys.options.solver));
    let mut ws = match cached {
        Some(w) => w,
        None => Workspace::new(sys, k)?,
    };
    // The result depends on the inputs only, not on pivots kept from an
    // earlier solve in the same workspace.
    ws.dc_lu.forget_pivots();
    ws.block_lu.iter_mut().for_each(|l| l.forget_pivots());
    let result = newton(sys, o, &mut ws, &mut x);
    workspace.0 = Some(ws);
    let (converged, newton_iterations, linear_iterations, update) = result?;
    let spectrum = Spectrum {
        harmonics: k,
        n,
        coef: x,
    };
    let voltage = |i: usize| sys.kind(i) == UnknownKind::Voltage;
    let truncation = spectrum.truncation(Some(&voltage));
    Ok(HbSolution {
        spectrum,
        converged,
        newton_iterations,
        linear_iterations,
        update,
        truncation,
    })
}

/// Newton's method on the coefficients `x` (flat): (converged, Newton
/// iterations, GMRES products, last update ratio).
fn newton(
    sys: &mut System,
    o: &HbOptions,
    ws: &mut Workspace,
    x: &mut Vec<f64>,
) -> Result<(bool, usize, usize, f64), SimError> {
    let n = sys.size();
    let nc = 2 * o.harmonics + 1;
    let omega = 2.0 * PI / o.period;
    // Each instant's device state starts at its own voltages, so that no
    // junction is limited on the first evaluation.
    let mut xs = vec![0.0; n + 1];
    for s in 0..ws.samples {
        ws.synthesize(x, n, s, &mut xs);
        ws.states[s] = sys.state_from(&xs);
    }
    let mut r = vec![0.0; x.len()];
    let mut limited = evaluate(sys, ws, x, o.period, &mut r)?;
    let mut rnorm_prev = f64::NAN;
    let mut linear = 0;
    let mut update = f64::INFINITY;
    for it in 1..=o.max_newton {
        sys.check_cancel()?;
        ws.factor_preconditioner(omega)?;
        let rnorm = ws.scaled_norm(&r);
        // Inexact Newton (Eisenstat–Walker): solve loosely while the
        // residual falls slowly, tightly once it converges quadratically.
        let eta = if rnorm_prev.is_finite() && rnorm_prev > 0.0 {
            (0.9 * (rnorm / rnorm_prev).powi(2)).clamp(1e-6, 1e-3)
        } else {
            1e-3
        };
        let mut b: Vec<f64> = r.iter().map(|v| -v).collect();
        ws.scale_rows(&mut b);
        let restart = o.gmres_restart.clamp(1, b.len());
        let sol = {
            let sys_ref: &System = sys;
            let ws_ref = &mut *ws;
            let mut apply = |v: &[f64]| -> Result<Vec<f64>, SimError> {
                let z = ws_ref.precondition(v, n)?;
                let mut y = jacobian_times(sys_ref, ws_ref, &z, omega);
                ws_ref.scale_rows(&mut y);
                Ok(y)
            };
            gmres(&mut apply, &b, eta, restart, 8 * restart)?
        };
        linear += sol.matvecs;
        let dx = ws.precondition(&sol.x, n)?;
        update = update_ratio(sys, x, &dx, nc, o.tol);
        // A full step within the tolerance ends the iteration; otherwise
        // halve the step while the residual grows.
        let mut lambda = 1.0;
        let mut trial = vec![0.0; x.len()];
        let mut r_trial = vec![0.0; x.len()];
        let mut accepted = false;
        let mut stalled = false;
        for _ in 0..12 {
            for ((t, xi), d) in trial.iter_mut().zip(x.iter()).zip(&dx) {
                *t = xi + lambda * d;
            }
            // A trial the devices cannot evaluate (an exponential overflowing
            // far from the solution) is rejected like one that raises the
            // residual.
            let lim = match evaluate(sys, ws, &trial, o.period, &mut r_trial) {
                Ok(l) => l,
                Err(SimError::NonFinite { .. }) => {
                    lambda *= 0.5;
                    continue;
                }
                Err(e) => return Err(e),
            };
            let rn = ws.scaled_norm(&r_trial);
            if rn.is_finite() && (rn < rnorm || update <= 1.0) {
                // A full small step that hardly lowers the residual has
                // reached its round-off floor.
                stalled = lambda == 1.0 && update <= STAGNATION_RATIO && rn > 0.5 * rnorm;
                std::mem::swap(x, &mut trial);
                std::mem::swap(&mut r, &mut r_trial);
                rnorm_prev = rnorm;
                limited = lim;
                accepted = true;
                break;
            }
            lambda *= 0.5;
        }
        if !accepted {
            // No step lowers the residual: converged to round-off if the
            // step asked for was near the tolerance anyway.
            return Ok((update <= STAGNATION_RATIO && !limited, it, linear, update));
        }
        if lambda == 1.0 && (update <= 1.0 || stalled) && !limited {
            return Ok((true, it, linear, update));
        }
    }
    Ok((false, o.max_newton, linear, update))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The preconditioner's LUs are the kind `.options solver=` names, and a
    /// workspace built for one kind is not reused under the other.
    #[test]
    fn workspace_builds_the_lu_the_options_name() {
        for (word, kind) in [
            ("faer", SolverKind::Faer),
            ("refactor", SolverKind::Refactor),
        ] {
            let deck = format!(
                "rc\nV1 in 0 SIN(0 1 1k)\nR1 in out 1k\nC1 out 0 1u\n.options solver={word}\n.end\n"
            );
            let el = crate::load::load_str(&deck, "hb.cir", &[]).unwrap();
            let sys = System::new(el.circuit, el.options.clone()).unwrap();
            let ws = Workspace::new(&sys, 4).unwrap();
            assert_eq!(ws.solver, kind);
            assert!(ws.fits(sys.pattern(), 4, kind));
            let other = match kind {
                SolverKind::Faer => SolverKind::Refactor,
                SolverKind::Refactor => SolverKind::Faer,
            };
            assert!(!ws.fits(sys.pattern(), 4, other));
        }
    }

    #[test]
    fn samples_and_coefficients_round_trip() {
        // x1 = 1 + 2 cos θ − 0.5 sin 3θ, x2 = 0.25 sin θ: sampled at 16
        // instants and projected back, every coefficient to round-off.
        let k = 4;
        let mut spec = Spectrum::constant(&[0.0, 1.0, 0.0], k);
        spec.coef[2] = 2.0; // a1 of x1 (block 1, unknown 1)
        spec.coef[2 * 2 + 1] = 0.25; // b1 of x2
        spec.coef[6 * 2] = -0.5; // b3 of x1
        let samples: Vec<Vec<f64>> = (0..16)
            .map(|s| {
                let mut out = vec![0.0; 3];
                spec.value_at(2.0 * PI * s as f64 / 16.0, &mut out);
                out
            })
            .collect();
        assert!((samples[0][1] - 3.0).abs() < 1e-15);
        let back = Spectrum::from_samples(&samples, k);
        for (a, b) in back.coef.iter().zip(&spec.coef) {
            assert!((a - b).abs() < 1e-14, "{a} vs {b}");
        }
        let (a3, b3) = back.harmonic(1, 3);
        assert!(a3.abs() < 1e-14 && (b3 + 0.5).abs() < 1e-14);
        assert!((spec.truncation(None) - 0.0).abs() < 1e-15);
        let wider = spec.with_harmonics(2);
        assert_eq!(wider.harmonic(1, 1), (2.0, 0.0));
        assert_eq!(wider.harmonic(1, 3), (0.0, 0.0));
        assert!((wider.truncation(None) - 0.0).abs() < 1e-15);
    }
}
