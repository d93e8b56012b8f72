//! β = 20 (paper Fig. 5): up and down sweeps differ on exactly two ω intervals; HB has three
//! solutions inside them.
//!
//! Measured (Δω = 0.005): intervals [1.285, 1.585] and [1.905, 2.030] (paper: ≈ [1.28, 1.58]
//! and [1.9, 2.04]). In the second interval the up sweep's upper branch loses stability through
//! a complex pair of Floquet multipliers at ω ≈ 1.955 and the response is not periodic
//! (amplitude-modulated) up to ω ≈ 2.03, where it drops to the lower branch; HB agrees: there
//! its upper solution is an unstable focus (complex slow-flow eigenvalues with positive real
//! part), so in that part two of the three HB solutions are unstable.

#![allow(clippy::needless_range_loop)]
use resona::duffing::hb::HbParams;
use resona::duffing::{DuffingChain, SweepDirection, sweep};
use resona::response::hysteresis_intervals;

#[test]
fn two_hysteresis_intervals() {
    let model = DuffingChain::new(2, 0.1, 1.0, 20.0, 1.0, 0.1);
    let omegas: Vec<f64> = (0..=300).map(|k| 1.0 + 1.5 * k as f64 / 300.0).collect();
    let pts = sweep(&model, &omegas, SweepDirection::Both);
    let curve = |d: SweepDirection| -> Vec<(f64, f64)> {
        pts.iter()
            .filter(|p| p.sweep == d)
            .map(|p| (p.omega, p.q[0]))
            .collect()
    };
    let (up, down) = (curve(SweepDirection::Up), curve(SweepDirection::Down));
    // Tolerance 1e-3 relative: both sweeps are converged to ~1e-8, so any larger difference
    // is a different branch.
    let iv = hysteresis_intervals(&up, &down, 1e-3);
    eprintln!("hysteresis intervals: {iv:?}");
    assert_eq!(iv.len(), 2);
    // Within a few grid steps (0.005) of the paper's values.
    assert!((iv[0].0 - 1.28).abs() < 0.02 && (iv[0].1 - 1.58).abs() < 0.02);
    assert!((iv[1].0 - 1.90).abs() < 0.02 && (iv[1].1 - 2.04).abs() < 0.02);
    // Non-periodic points exist only on the up sweep inside the second interval.
    for p in &pts {
        if !p.periodic {
            assert_eq!(p.sweep, SweepDirection::Up);
            assert!(p.omega >= iv[1].0 && p.omega <= iv[1].1, "ω={}", p.omega);
            assert!(p.q[0].is_nan());
        }
    }
    // HB: three solutions inside both intervals, the middle one unstable; in the first interval
    // exactly one is unstable.
    let hb = HbParams {
        d: 0.1,
        w0sq: 1.0,
        beta: 20.0,
        delta: 1.0,
        f: 0.1,
    };
    for (k, &(a, b)) in iv.iter().enumerate() {
        for j in 1..10 {
            let w = a + (b - a) * j as f64 / 10.0;
            let s = hb.solve(w);
            assert_eq!(s.len(), 3, "ω={w}");
            assert!(!s[1].stable, "middle branch at ω={w}");
            let unstable = s.iter().filter(|x| !x.stable).count();
            if k == 0 {
                assert_eq!(unstable, 1, "ω={w}");
            }
        }
    }
}
