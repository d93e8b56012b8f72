//! Chain of n oscillators (paper Fig. 9): d = 0.05, ω0² = 1, β = 1, δ = 1, f = 0.1.
//! Oscillator 1 shows n resonances and n − 1 anti-resonances for n = 2..=9; from n = 10 on the
//! count fails (measured: n = 10 gives 9 maxima and 8 minima, n = 11: 9/8, n = 12: 10/9).
//!
//! Why: the linear free-end chain has modes `ω_k² = ω0² + 4δ sin²(kπ/2n)`, `k = 0..n−1`, with
//! shapes `cos(kπ(i − ½)/n)`. The top mode's weight at the driven end cell is
//! `cos²((n−1)π/2n) = sin²(π/2n)` (0.024 for n = 10) and its distance to the next mode,
//! `ω_{n−1} − ω_{n−2}` (0.019 for n = 10, shrinking like 1/n²), falls below the resonance
//! width ≈ d = 0.05. The last peak then merges into the flank of its neighbour and the paired
//! anti-resonance disappears with it; the resonances near ω0 survive longer because the
//! hardening nonlinearity (large amplitudes there) pushes them apart.

#![allow(clippy::needless_range_loop)]
use resona::duffing::{DuffingChain, SweepDirection, sweep};
use resona::response::{ExtremumKind, find_extrema, find_jumps};

/// Numbers of resonances and anti-resonances of Q1 on an up sweep over [0.5, 2.6]
/// (Δω = 0.0025). A downward jump in the up sweep is the fold at the top of a bent resonance
/// peak and counts as that resonance, unless a maximum precedes it with no minimum in between
/// (then the branch already peaked and the fold is on its falling side).
fn counts(n: usize) -> (usize, usize) {
    let model = DuffingChain::new(n, 0.05, 1.0, 1.0, 1.0, 0.1);
    let omegas: Vec<f64> = (0..=840).map(|k| 0.5 + 2.1 * k as f64 / 840.0).collect();
    let pts = sweep(&model, &omegas, SweepDirection::Up);
    assert!(pts.iter().all(|p| p.periodic), "n={n}: non-periodic points");
    let w: Vec<f64> = pts.iter().map(|p| p.omega).collect();
    let q: Vec<f64> = pts.iter().map(|p| p.q[0]).collect();
    let ex = find_extrema(&w, &q);
    let mut maxw: Vec<f64> = ex
        .iter()
        .filter(|e| e.kind == ExtremumKind::Max)
        .map(|e| e.omega)
        .collect();
    let minw: Vec<f64> = ex
        .iter()
        .filter(|e| e.kind == ExtremumKind::Min)
        .map(|e| e.omega)
        .collect();
    for j in find_jumps(&w, &q) {
        let last_max = maxw
            .iter()
            .copied()
            .filter(|&m| m <= j.omega_from)
            .fold(f64::NAN, f64::max);
        let last_min = minw
            .iter()
            .copied()
            .filter(|&m| m <= j.omega_from)
            .fold(f64::NAN, f64::max);
        let peaked = last_max.is_finite() && (last_min.is_nan() || last_min <= last_max);
        if j.to < j.from && !peaked {
            maxw.push(j.omega_from);
        }
    }
    let nmin = minw.len();
    eprintln!("n={n}: {} resonances, {nmin} anti-resonances", maxw.len());
    (maxw.len(), nmin)
}

#[test]
fn n_resonances_and_n_minus_1_antiresonances() {
    for n in 2..=9 {
        assert_eq!(counts(n), (n, n - 1), "n = {n}");
    }
    let (r, a) = counts(10);
    assert!(r < 10 && a < 9, "n = 10 unexpectedly resolves all peaks");
}
