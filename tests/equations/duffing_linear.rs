//! Linear limit (β = 0) of the pair: the ODE periodic state against the exact phasor solution,
//! and the paper's Eq. 9 / Eq. 10 against the same exact solution.
//!
//! For β = 0 the exact steady state is `x = Re(X e^{iωt})` with
//! `X = (K − ω² + iωd)⁻¹ (f, 0)`, i.e. `X1 = f z/(z² − δ²)`, `X2 = f δ/(z² − δ²)`,
//! `z = ω0² + δ − ω² + iωd`. Eq. 9 (the slowly-varying-amplitude result) turns out to be
//! *identical* to `|X1|, |X2|`: all neglected terms contain `ȧ, ḃ`, which vanish in steady
//! state, and `|z² − δ²|² = u₊² + δ⁴ − 2δ²u₋` algebraically. Eq. 10 is *not* exact: it is the
//! minimum of `u₊ = |z|²`, while `|X1|² = f² u₊/|z² − δ²|²` also varies through the
//! denominator.

#![allow(clippy::needless_range_loop)]

use resona::duffing::hb::{HbParams, antiresonance_eq10, linear_amplitudes};
use resona::duffing::{DuffingChain, ShootingOptions, periodic_orbit};
use resona::response::golden_min;
use rustfft::num_complex::Complex64;

const D: f64 = 0.1;
const F: f64 = 0.1;

fn phasor(omega: f64) -> (Complex64, Complex64) {
    let z = Complex64::new(1.0 + 1.0 - omega * omega, omega * D);
    let den = z * z - 1.0;
    (F * z / den, Complex64::new(F, 0.0) / den)
}

fn params() -> HbParams {
    HbParams {
        d: D,
        w0sq: 1.0,
        beta: 0.0,
        delta: 1.0,
        f: F,
    }
}

/// Tolerance 1e-6 (relative): the shooting state is converged to 1e-11 and its step is chosen
/// for a 1e-8 relative state error; the Fourier extraction of the fundamental on ≥ 96 samples
/// per period has a relative error below (2π/96)⁴/720 ≈ 3e-8.
#[test]
fn ode_matches_exact_phasor() {
    let model = DuffingChain::new(2, D, 1.0, 0.0, 1.0, F);
    for omega in [0.6, 1.0, 1.2, 1.4, 2f64.sqrt(), 1.7, 2.3] {
        let o = periodic_orbit(&model, omega, &[0.0; 4], &ShootingOptions::default());
        assert!(o.periodic && o.stable);
        let (x1, x2) = phasor(omega);
        for (i, x) in [x1, x2].iter().enumerate() {
            let rel = (o.amplitudes[i] - x.norm()).abs() / x.norm();
            assert!(
                rel < 1e-6,
                "ω={omega} x{}: {} vs {} ({rel:e})",
                i + 1,
                o.amplitudes[i],
                x.norm()
            );
            let mut dp = o.phases[i] - x.arg();
            dp = (dp + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            assert!(dp.abs() < 1e-6, "ω={omega} x{} phase error {dp}", i + 1);
        }
        // Floquet multipliers of the damped linear pair all have modulus e^{−dT/2}.
        let t = 2.0 * std::f64::consts::PI / omega;
        assert!((o.floquet_max - (-D * t / 2.0).exp()).abs() < 1e-5);
    }
}

/// Eq. 9 equals the exact phasor amplitude to rounding (1e-12 relative).
#[test]
fn eq9_is_exact_for_linear_pair() {
    let p = params();
    let mut worst: f64 = 0.0;
    for k in 0..=400 {
        let omega = 0.3 + 2.5 * k as f64 / 400.0;
        let (a1, a2) = linear_amplitudes(&p, omega);
        let (x1, x2) = phasor(omega);
        worst = worst.max(((a1 - x1.norm()) / x1.norm()).abs());
        worst = worst.max(((a2 - x2.norm()) / x2.norm()).abs());
        // The general HB solver agrees too (single solution for β = 0).
        if k % 40 == 0 {
            let s = p.solve(omega);
            assert_eq!(s.len(), 1);
            assert!(((s[0].a1 - x1.norm()) / x1.norm()).abs() < 1e-9);
        }
    }
    eprintln!("max relative |Eq.9 − phasor| = {worst:e}");
    assert!(worst < 1e-12);
}

/// Anti-resonance of oscillator 1: exact minimum of |X1(ω)| vs Eq. 10, and the ODE at it.
#[test]
fn antiresonance_vs_eq10() {
    let p = params();
    let (w_exact, a_min) = golden_min(&|w| phasor(w).0.norm(), 1.3, 1.5, 1e-12);
    let w10 = antiresonance_eq10(&p);
    eprintln!(
        "anti-resonance: exact ω = {w_exact:.9} (Q1 = {:.7}), Eq.10 ω = {w10:.9}, difference {:.3e}",
        a_min / F,
        w10 - w_exact
    );
    // The difference is a genuine O(d²) effect, not rounding: here ~1e-3.
    assert!((w10 - w_exact).abs() > 1e-5 && (w10 - w_exact).abs() < 5e-3);
    let model = DuffingChain::new(2, D, 1.0, 0.0, 1.0, F);
    let o = periodic_orbit(&model, w_exact, &[0.0; 4], &ShootingOptions::default());
    assert!(((o.amplitudes[0] - a_min) / a_min).abs() < 1e-6);
}
