//! Accuracy of the adaptive integrator and of the shooting periodic state.

#![allow(clippy::needless_range_loop)]
use resona::duffing::{DuffingChain, ShootingOptions, periodic_orbit, simulate};
use resona::fourier::fourier_coefficients;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Starting on the exact periodic orbit of the linear pair, `simulate` must stay on it for 50
/// periods: relative error ≤ 1e-8 (rtol = 1e-10, local errors accumulate linearly over ~4000
/// steps and are damped by d).
#[test]
fn simulate_tracks_exact_linear_orbit() {
    let (d, f, omega) = (0.1, 0.1, 1.3);
    let model = DuffingChain::new(2, d, 1.0, 0.0, 1.0, f);
    let z = Complex64::new(2.0 - omega * omega, omega * d);
    let den = z * z - 1.0;
    let x = [f * z / den, Complex64::new(f, 0.0) / den];
    let at = |t: f64| -> [f64; 4] {
        let e = Complex64::from_polar(1.0, omega * t);
        let iw = Complex64::new(0.0, omega);
        [
            (x[0] * e).re,
            (x[1] * e).re,
            (iw * x[0] * e).re,
            (iw * x[1] * e).re,
        ]
    };
    let t_end = 50.0 * 2.0 * PI / omega;
    let tr = simulate(&model, omega, &at(0.0), t_end, 0.05, 1e-10);
    let scale = x[0].norm().max(x[1].norm());
    let mut worst: f64 = 0.0;
    for (t, s) in tr.t.iter().zip(&tr.states) {
        let e = at(*t);
        for k in 0..2 {
            worst = worst.max((s[k] - e[k]).abs() / scale);
        }
    }
    eprintln!("simulate: {} steps, max relative error {worst:e}", tr.steps);
    assert!(worst < 1e-8);
}

/// The shooting periodic state of the nonlinear pair (β = 1, ω = 1.2, not near a fold) agrees
/// with a plain integration from rest over 320 periods to 1e-5: the transient decays like
/// e^{−dt/2} (all linear Floquet multipliers have modulus e^{−dT/2}), i.e. by e^{−84} here.
#[test]
fn shooting_matches_long_integration() {
    let omega = 1.2;
    let model = DuffingChain::new(2, 0.1, 1.0, 1.0, 1.0, 0.1);
    let o = periodic_orbit(&model, omega, &[0.0; 4], &ShootingOptions::default());
    assert!(o.periodic && o.stable);
    let period = 2.0 * PI / omega;
    let periods = 320.0;
    let tr = simulate(
        &model,
        omega,
        &[0.0; 4],
        periods * period,
        period / 200.0,
        1e-10,
    );
    let last = tr.states.last().unwrap();
    let scale = o.state.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    for k in 0..4 {
        assert!(
            (last[k] - o.state[k]).abs() < 1e-5 * scale,
            "state {k}: {} vs {}",
            last[k],
            o.state[k]
        );
    }
    for i in 0..2 {
        let h = fourier_coefficients(
            &tr.t,
            &tr.x(i),
            omega,
            (periods - 1.0) * period - 1e-9,
            1,
            1,
        )
        .unwrap();
        let rel = (h[1].amplitude - o.amplitudes[i]).abs() / o.amplitudes[i];
        eprintln!(
            "x{}: long run {} vs shooting {} (rel {rel:e})",
            i + 1,
            h[1].amplitude,
            o.amplitudes[i]
        );
        assert!(rel < 1e-5);
    }
}
