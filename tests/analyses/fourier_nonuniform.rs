//! Fourier coefficients on random non-uniform grids.
//!
//! Tolerance: the coefficients come from exact integration of a not-a-knot cubic spline, whose
//! interpolation error is `O(h⁴)`; for a harmonic of amplitude `A_k` the coefficient error is
//! about `A_k·(kωh)⁴/720` on uniform grids (the spline's Fourier attenuation factor), with a
//! larger constant on irregular grids. The test signal has harmonics 1, 2, 3, 5 (amplitudes 1,
//! 0.25, 0.1, 0.01) plus DC, on grids whose steps vary randomly by up to ×5. Measured worst
//! errors (amplitude, and phase × amplitude): 7.4e-7 at 100 points per period, 1.2e-7 at 150,
//! 4.4e-8 at 200, 2.6e-9 at 400 — the ×16 drop per halving of h confirms the fourth order, and
//! 1e-6 holds from 100 points per period up.

#![allow(clippy::needless_range_loop)]

use resona::fourier::{FourierError, fourier_amplitude, fourier_coefficients, spectrum, thd};
use std::f64::consts::PI;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
    }
}

/// (k, amplitude, phase)
const TONES: [(usize, f64, f64); 4] = [
    (1, 1.0, 0.4),
    (2, 0.25, -1.1),
    (3, 0.1, 2.5),
    (5, 0.01, 0.3),
];
const DC: f64 = 0.3;

fn signal(omega: f64, t: f64) -> f64 {
    DC + TONES
        .iter()
        .map(|&(k, a, p)| a * (k as f64 * omega * t + p).cos())
        .sum::<f64>()
}

/// Random grid on [t0, t1]: steps `base·r`, r uniform in [1, 5], so neighbouring steps may
/// differ by a factor of up to 5; mean `points_per_period` points per period.
fn grid(rng: &mut Lcg, t0: f64, t1: f64, period: f64, points_per_period: f64) -> Vec<f64> {
    let base = period / points_per_period / 3.0;
    let mut t = vec![t0];
    while *t.last().unwrap() < t1 {
        let r = 1.0 + 4.0 * rng.next();
        t.push(t.last().unwrap() + base * r);
    }
    t
}

fn check(points_per_period: f64, seed: u64, omega: f64, t_start: f64, periods: usize) -> f64 {
    let mut rng = Lcg(seed);
    let period = 2.0 * PI / omega;
    let t = grid(
        &mut rng,
        0.0,
        t_start + (periods as f64 + 0.7) * period,
        period,
        points_per_period,
    );
    let y: Vec<f64> = t.iter().map(|&ti| signal(omega, ti)).collect();
    let h = fourier_coefficients(&t, &y, omega, t_start, periods, 6).unwrap();
    let mut worst: f64 = 0.0;
    worst = worst.max((h[0].amplitude - DC).abs());
    for k in 1..=6 {
        let (a, p) = TONES
            .iter()
            .find(|x| x.0 == k)
            .map(|x| (x.1, x.2))
            .unwrap_or((0.0, 0.0));
        worst = worst.max((h[k].amplitude - a).abs());
        if a > 0.0 {
            // Phase error scaled by amplitude: a phase error dφ displaces the component by A·dφ.
            let mut dp = (h[k].phase - p).rem_euclid(2.0 * PI);
            if dp > PI {
                dp -= 2.0 * PI;
            }
            worst = worst.max((dp * a).abs());
            assert!(dp.abs() < 1e-6 / a.min(1.0) * 10.0, "k={k} phase err {dp}");
        }
        let amp = fourier_amplitude(&t, &y, omega, t_start, periods, k).unwrap();
        assert!((amp - h[k].amplitude).abs() < 1e-13);
    }
    worst
}

#[test]
fn multitone_nonuniform_grids() {
    for (ppp, seed) in [(100.0, 1), (150.0, 7), (200.0, 2), (400.0, 3)] {
        for &omega in &[1.0, 2.0 * PI * 1e3] {
            let period = 2.0 * PI / omega;
            // Window starting mid-data, at a non-sample time, over 1 and 3 periods.
            for (t_start, periods) in [(0.37 * period, 1), (1.234 * period, 3)] {
                let err = check(ppp, seed, omega, t_start, periods);
                eprintln!("ppp={ppp} omega={omega} periods={periods}: worst error {err:.2e}");
                assert!(err < 1e-6, "ppp={ppp} omega={omega}: error {err}");
            }
        }
    }
}

#[test]
fn phase_refers_to_absolute_time_origin() {
    // A pure cosine with phase 0 at t = 0: any window start must give phase 0.
    let omega = 3.0;
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.005).collect();
    let y: Vec<f64> = t.iter().map(|&ti| 2.0 * (omega * ti).cos()).collect();
    for t0 in [0.0, 0.8, 2.1] {
        let h = fourier_coefficients(&t, &y, omega, t0, 2, 1).unwrap();
        assert!((h[1].amplitude - 2.0).abs() < 1e-7);
        assert!(h[1].phase.abs() < 1e-7, "phase {}", h[1].phase);
        assert!(h[0].amplitude.abs() < 1e-7);
    }
}

#[test]
fn spectrum_and_thd() {
    let omega = 2.0;
    let period = 2.0 * PI / omega;
    let mut rng = Lcg(11);
    let t = grid(&mut rng, 0.0, 5.0 * period, period, 300.0);
    let y: Vec<f64> = t.iter().map(|&ti| signal(omega, ti)).collect();
    let s = spectrum(&t, &y, omega, 0.5 * period, 4, 64).unwrap();
    // Harmonic k falls on bin 4k.
    assert!((s[0].amplitude - DC).abs() < 1e-5);
    for &(k, a, p) in &TONES {
        let b = s[4 * k];
        assert!((b.omega - k as f64 * omega).abs() < 1e-12);
        assert!(
            (b.amplitude - a).abs() < 1e-5,
            "k={k}: {} vs {a}",
            b.amplitude
        );
        assert!((b.phase - p).abs() < 1e-3, "k={k}: {} vs {p}", b.phase);
    }
    // Off-harmonic bins are empty.
    assert!(s[5].amplitude < 1e-5);
    let h = fourier_coefficients(&t, &y, omega, 0.5 * period, 4, 8).unwrap();
    let want = (0.25f64.powi(2) + 0.1f64.powi(2) + 0.01f64.powi(2)).sqrt() / 1.0;
    assert!((thd(&h) - want).abs() < 1e-6);
}

#[test]
fn errors() {
    let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
    let y: Vec<f64> = t.iter().map(|&x| x.sin()).collect();
    // Window beyond the data.
    assert!(matches!(
        fourier_coefficients(&t, &y, 1.0, 5.0, 1, 3),
        Err(FourierError::WindowOutside { .. })
    ));
    assert!(matches!(
        fourier_coefficients(&t, &y, 1.0, -0.1, 1, 3),
        Err(FourierError::WindowOutside { .. })
    ));
    // Too few points.
    assert!(matches!(
        fourier_coefficients(&t[..3], &y[..3], 100.0, 0.0, 1, 3),
        Err(FourierError::TooFewPoints(3))
    ));
    // Non-monotonic time.
    let mut t2 = t.clone();
    t2[50] = t2[48];
    assert!(matches!(
        fourier_coefficients(&t2, &y, 1.0, 0.0, 1, 3),
        Err(FourierError::NonMonotonic(50))
    ));
    // NaN.
    let mut y2 = y.clone();
    y2[10] = f64::NAN;
    assert!(matches!(
        fourier_coefficients(&t, &y2, 1.0, 0.0, 1, 3),
        Err(FourierError::NonFinite(10))
    ));
    // Length mismatch, bad omega, zero periods.
    assert!(matches!(
        fourier_coefficients(&t, &y[..50], 1.0, 0.0, 1, 3),
        Err(FourierError::LengthMismatch(100, 50))
    ));
    assert!(fourier_coefficients(&t, &y, 0.0, 0.0, 1, 3).is_err());
    assert!(fourier_coefficients(&t, &y, 1.0, 0.0, 0, 3).is_err());
}
