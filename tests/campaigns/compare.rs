//! The ideal-op-amp pair circuit against the coupled Duffing equations (paper Fig. 1, β = 1).
//!
//! The circuit departs from the equations only by the op-amps' finite gain (1e6) and the
//! trapezoidal step. Measured on this grid (release, `resona compare`): the largest relative
//! deviation of Q1/Q2 is 1.85e-3/2.06e-3 at 200 steps per period, 1.6e-4/1.5e-4 at 1000 and
//! 9.7e-5/7.9e-5 at 4000 — the step error falls like h² down to a ~1e-4 floor. The test runs
//! 200 steps (debug speed) and allows 3e-3.
//! At the fold the two land on different sides of the jump at neighbouring grid points, so
//! the points next to a jump are excluded.

use resona::compare::{compare, extrema, max_deviation, near_jumps, setup_for};
use resona::duffing::{DuffingChain, SweepDirection};
use resona::fresp::Direction;
use resona::response::ExtremumKind;
use std::path::Path;

#[test]
fn pair_circuit_matches_equations() {
    let omegas: Vec<f64> = (0..23).map(|k| 0.9 + 1.1 * k as f64 / 22.0).collect();
    let mut s = setup_for(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists/duffing_pair.cir"),
        DuffingChain::new(2, 0.1, 1.0, 1.0, 1.0, 0.1),
        omegas,
    );
    s.direction = SweepDirection::Up;
    s.steps = 200;
    let c = compare(&s).expect("comparison");
    assert!((c.rc - 9.64e-4).abs() < 1e-12, "RC = {}", c.rc);
    let pts = c.sweep(Direction::Up);
    assert_eq!(pts.len(), 23);
    for i in 0..2 {
        let skip = near_jumps(&pts, i);
        let (dev, w) = max_deviation(&pts, i, &skip).expect("comparable points");
        assert!(dev < 3e-3, "Q{}: deviation {dev:.3e} at ω·RC = {w}", i + 1);
    }
    // Q1: two resonances and one anti-resonance, where harmonic balance puts them.
    let (ec, eo) = extrema(&pts, 0);
    let hb = [1.0736, 1.7530];
    let hb_min = 1.4151;
    for ex in [&ec, &eo] {
        let max: Vec<f64> = ex
            .iter()
            .filter(|e| e.kind == ExtremumKind::Max)
            .map(|e| e.omega)
            .collect();
        let min: Vec<f64> = ex
            .iter()
            .filter(|e| e.kind == ExtremumKind::Min)
            .map(|e| e.omega)
            .collect();
        assert_eq!(max.len(), 2, "maxima {max:?}");
        assert_eq!(min.len(), 1, "minima {min:?}");
        // Grid spacing 0.05. The first resonance is a fold: the grid maximum is the last point
        // before the jump (1.05) and the parabola through it and its neighbours lands at 1.038,
        // so the true peak (HB 1.0736) is only located to one grid spacing. The smooth second
        // resonance and the anti-resonance are located to ~0.005.
        let tol = [0.05, 0.01];
        for ((m, h), t) in max.iter().zip(hb).zip(tol) {
            assert!((m - h).abs() < t, "maximum at {m}, HB {h}");
        }
        assert!((min[0] - hb_min).abs() < 0.01, "minimum at {}", min[0]);
    }
    for (a, b) in ec.iter().zip(&eo) {
        assert!((a.omega - b.omega).abs() < 2e-3, "{a:?} vs {b:?}");
    }
}
