//! Floquet multipliers of a found orbit.

use super::{System, integration_failed};
use crate::analysis::floquet::linearised_multipliers;
use crate::error::SimError;
use nalgebra::Complex;

/// The largest |μ| of a set of multipliers; NaN when any is not finite
/// (`f64::max` alone would skip a NaN and report a smaller modulus).
pub(in crate::analysis) fn largest_modulus(mu: &[Complex<f64>]) -> f64 {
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
pub(in crate::analysis) fn dominant_multipliers(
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
pub(super) fn unknown_multipliers(e: &SimError) -> String {
    format!("Floquet multipliers unknown (floquet_max = NaN): {e}")
}
