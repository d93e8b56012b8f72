//! Harmonic balance as a periodic-steady-state method: adaptive K, the
//! time-domain fallback at a jump, and the orbit's stability.

use super::{HbOptions, HbSolution, HbWorkspace, Spectrum, harmonic_balance_in};
use crate::analysis::System;
use crate::analysis::options::Tolerances;
use crate::analysis::pss::{
    PeriodicOrbit, PssCache, PssMethod, PssOptions, dominant_multipliers, integration_failed,
    largest_modulus, solve_shooting,
};
use crate::error::SimError;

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
        ho.tolerances = Some(o.inner_tolerances(sys));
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
pub(in crate::analysis) fn solve_hb(
    sys: &mut System,
    o: &PssOptions,
    h: &HbSettings,
    guess: Option<(&[f64], &[f64])>,
    spectrum: Option<&Spectrum>,
    netlist: Tolerances,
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
            let orbit = solve_shooting(sys, o, guess, netlist, cache)?;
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
        method: PssMethod::HarmonicBalance,
        residual: sol.update * o.tol,
        spectrum: Some(sol.spectrum),
    })
}
