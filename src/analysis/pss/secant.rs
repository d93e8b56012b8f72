//! The secant preconditioner of matrix-free shooting and its products.

use super::period::one_period;
use super::{PssOptions, System};
use crate::error::SimError;
use nalgebra::DMatrix;

/// Sweeps per singular value allowed the SVD of the secant update.
const SVD_SWEEPS: usize = 30;

/// A dense approximation B of I − M in weighted charges, exact on every
/// direction the last Krylov space explored (a multi-secant update), used
/// as a right preconditioner of the next GMRES solve. Only the speed of
/// GMRES depends on it: the operator GMRES solves with is always the true
/// I − M, so a stale model (another frequency, even another circuit of the
/// same size) costs iterations, never accuracy.
#[derive(Debug)]
pub(super) struct SecantModel {
    /// The charge weights B is expressed in.
    pub(super) weights: Vec<f64>,
    /// The m×m model of I − M.
    pub(super) b: DMatrix<f64>,
    /// Secant updates applied since it was the identity.
    pub(super) updates: usize,
}

impl SecantModel {
    pub(super) fn identity(m: usize) -> Self {
        SecantModel {
            weights: vec![1.0; m],
            b: DMatrix::identity(m, m),
            updates: 0,
        }
    }

    /// Re-expresses B in new weights: B' = D'⁻¹ D B D⁻¹ D'.
    pub(super) fn rescale(&mut self, w: &[f64]) {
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
    pub(super) fn update(&mut self, pairs: &[(Vec<f64>, Vec<f64>)]) {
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
pub(super) fn charge_weights(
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
pub(super) fn one_minus_monodromy_times(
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
