//! Krylov-subspace kernels shared by the periodic-steady-state methods:
//! restarted GMRES on an operator given as a closure, and Gram–Schmidt helpers.

use crate::error::SimError;
use nalgebra::DMatrix;

/// A fixed start vector for Arnoldi runs (deterministic, exciting every
/// component): unit norm, entries of alternating sign and varying size.
pub(super) fn start_vector(m: usize) -> Vec<f64> {
    let mut v: Vec<f64> = (0..m)
        .map(|i| {
            let s = if i % 2 == 0 { 1.0 } else { -1.0 };
            s * (1.0 + 0.5 * ((i as f64) * 0.7548776662).fract())
        })
        .collect();
    let n = norm(&v);
    v.iter_mut().for_each(|z| *z /= n);
    v
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub(super) fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// The Linear operator of a Krylov method: v ↦ A·v.
pub(super) type Operator<'a> = dyn FnMut(&[f64]) -> Result<Vec<f64>, SimError> + 'a;

/// Orthogonalises `w` against `basis` (modified Gram–Schmidt, two passes),
/// returning the projections.
pub(super) fn orthogonalise(w: &mut [f64], basis: &[Vec<f64>]) -> Vec<f64> {
    let mut h = vec![0.0; basis.len()];
    for _ in 0..2 {
        for (i, b) in basis.iter().enumerate() {
            let c = dot(w, b);
            h[i] += c;
            for (x, y) in w.iter_mut().zip(b) {
                *x -= c * y;
            }
        }
    }
    h
}

/// What one GMRES solve produced.
pub(super) struct GmresOutcome {
    /// The approximate solution.
    pub(super) x: Vec<f64>,
    /// Operator applications used.
    pub(super) matvecs: usize,
    /// ‖b − A·x‖/‖b‖ reached (from the GMRES recurrence).
    pub(super) rel_residual: f64,
}

/// Restarted GMRES for A·x = b from x = 0 (Arnoldi with two-pass modified
/// Gram–Schmidt, Givens rotations): stops when ‖b − A·x‖ ≤ rtol·‖b‖, on
/// breakdown (exact solution in the Krylov space), or after `max_matvec`
/// applications, returning the best iterate in every case.
pub(super) fn gmres(
    apply: &mut Operator,
    b: &[f64],
    rtol: f64,
    restart: usize,
    max_matvec: usize,
) -> Result<GmresOutcome, SimError> {
    let n = b.len();
    let bnorm = norm(b);
    let mut x = vec![0.0; n];
    let mut matvecs = 0;
    if bnorm == 0.0 || n == 0 {
        return Ok(GmresOutcome {
            x,
            matvecs,
            rel_residual: 0.0,
        });
    }
    let mut r = b.to_vec();
    let mut beta = bnorm;
    let kmax = restart.clamp(1, n);
    let mut rel_residual = 1.0;
    loop {
        let mut basis: Vec<Vec<f64>> = vec![r.iter().map(|z| z / beta).collect()];
        let mut h = DMatrix::<f64>::zeros(kmax + 1, kmax);
        // The triangular factor after the rotations, and the rotated βe1.
        let mut rr = DMatrix::<f64>::zeros(kmax, kmax);
        let (mut cs, mut sn) = (vec![0.0; kmax], vec![0.0; kmax]);
        let mut g = vec![0.0; kmax + 1];
        g[0] = beta;
        let mut k = 0;
        let mut breakdown = false;
        let mut res = beta;
        while k < kmax && matvecs < max_matvec {
            let mut w = apply(&basis[k])?;
            matvecs += 1;
            let proj = orthogonalise(&mut w, &basis);
            let hn = norm(&w);
            let mut col = vec![0.0; k + 2];
            for (i, c) in proj.iter().enumerate() {
                h[(i, k)] = *c;
                col[i] = *c;
            }
            h[(k + 1, k)] = hn;
            col[k + 1] = hn;
            for i in 0..k {
                let t = cs[i] * col[i] + sn[i] * col[i + 1];
                col[i + 1] = -sn[i] * col[i] + cs[i] * col[i + 1];
                col[i] = t;
            }
            let d = col[k].hypot(col[k + 1]);
            if d == 0.0 {
                cs[k] = 1.0;
                sn[k] = 0.0;
            } else {
                cs[k] = col[k] / d;
                sn[k] = col[k + 1] / d;
            }
            col[k] = d;
            for i in 0..=k {
                rr[(i, k)] = col[i];
            }
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            res = g[k + 1].abs();
            k += 1;
            let scale = proj.iter().map(|c| c.abs()).fold(hn, f64::max).max(1e-300);
            if hn <= 1e-14 * scale {
                breakdown = true;
                break;
            }
            w.iter_mut().for_each(|z| *z /= hn);
            basis.push(w);
            if res <= rtol * bnorm {
                break;
            }
        }
        if k == 0 {
            break;
        }
        rel_residual = res / bnorm;
        // y from the triangular system; skip directions with a zero pivot.
        let mut y = vec![0.0; k];
        for i in (0..k).rev() {
            let mut s = g[i];
            for j in i + 1..k {
                s -= rr[(i, j)] * y[j];
            }
            y[i] = if rr[(i, i)] != 0.0 {
                s / rr[(i, i)]
            } else {
                0.0
            };
        }
        for (j, yj) in y.iter().enumerate() {
            for (xi, vi) in x.iter_mut().zip(&basis[j]) {
                *xi += yj * vi;
            }
        }
        if breakdown || res <= rtol * bnorm || matvecs >= max_matvec {
            break;
        }
        // Residual for the restart from the Arnoldi relation:
        // r = V_{k+1}(βe1 − H̄y).
        let mut coef = vec![0.0; k + 1];
        coef[0] = beta;
        for i in 0..=k {
            for j in 0..k {
                coef[i] -= h[(i, j)] * y[j];
            }
        }
        r = vec![0.0; n];
        for (i, c) in coef.iter().enumerate() {
            for (ri, vi) in r.iter_mut().zip(&basis[i]) {
                *ri += c * vi;
            }
        }
        beta = norm(&r);
        if beta == 0.0 {
            break;
        }
    }
    Ok(GmresOutcome {
        x,
        matvecs,
        rel_residual,
    })
}
