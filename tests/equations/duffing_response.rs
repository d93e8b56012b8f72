//! Frequency-response post-processing on synthetic curves with known extrema and jumps.

#![allow(clippy::needless_range_loop)]
use resona::response::{
    ExtremumKind, find_extrema, find_extrema_refined, find_jumps, hysteresis_intervals,
};

fn lorentz2(w: f64) -> f64 {
    1.0 / ((w - 1.0).powi(2) + 0.01) + 0.5 / ((w - 2.0).powi(2) + 0.02)
}

/// Parabolic refinement: error O(h³)-ish for smooth peaks; with h = 0.01 the peak positions
/// are within 1e-3 of the golden-section optimum, which itself is found to 1e-8.
#[test]
fn extrema_refined_beyond_grid() {
    let w: Vec<f64> = (0..=300).map(|k| 0.5 + k as f64 * 0.01).collect();
    let a: Vec<f64> = w.iter().map(|&x| lorentz2(x)).collect();
    let ex = find_extrema(&w, &a);
    let kinds: Vec<_> = ex.iter().map(|e| e.kind).collect();
    assert_eq!(
        kinds,
        vec![ExtremumKind::Max, ExtremumKind::Min, ExtremumKind::Max]
    );
    let exr = find_extrema_refined(&w, &a, &lorentz2, 1e-10);
    for (p, r) in ex.iter().zip(&exr) {
        assert!((p.omega - r.omega).abs() < 1e-3);
        // Golden-section result is a true stationary point.
        let h = 1e-5;
        let der = (lorentz2(r.omega + h) - lorentz2(r.omega - h)) / (2.0 * h);
        assert!(der.abs() < 1e-3 * r.value.abs().max(1.0), "{r:?} {der}");
    }
}

#[test]
fn jumps_and_hysteresis() {
    // Up branch: rises then drops at 1.5; down branch: low until 1.3 where it jumps up.
    let w: Vec<f64> = (0..=100).map(|k| 1.0 + k as f64 * 0.01).collect();
    let up: Vec<f64> = w
        .iter()
        .map(|&x| {
            if x <= 1.5 {
                1.0 + 2.0 * (x - 1.0)
            } else {
                0.3 - 0.1 * (x - 1.5)
            }
        })
        .collect();
    let down: Vec<f64> = w
        .iter()
        .map(|&x| {
            if x < 1.3 {
                1.0 + 2.0 * (x - 1.0)
            } else {
                0.3 - 0.1 * (x - 1.5)
            }
        })
        .collect();
    let j = find_jumps(&w, &up);
    assert_eq!(j.len(), 1);
    assert!((j[0].omega_from - 1.5).abs() < 1e-9);
    // No extremum is reported next to the jump.
    assert!(find_extrema(&w, &up).is_empty());
    let pu: Vec<(f64, f64)> = w.iter().copied().zip(up.iter().copied()).collect();
    let pd: Vec<(f64, f64)> = w.iter().copied().zip(down.iter().copied()).collect();
    let iv = hysteresis_intervals(&pu, &pd, 1e-3);
    assert_eq!(iv.len(), 1);
    assert!(
        (iv[0].0 - 1.3).abs() < 1e-9 && (iv[0].1 - 1.5).abs() < 1e-9,
        "{iv:?}"
    );
    // NaN in one sweep counts as a difference; NaN breaks extrema.
    let mut pu2 = pu.clone();
    pu2[90].1 = f64::NAN;
    assert_eq!(hysteresis_intervals(&pu2, &pd, 1e-3).len(), 2);
}
