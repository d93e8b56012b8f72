//! The ideal-op-amp pair circuit against the coupled Duffing equations (paper Fig. 1, β = 1).
//!
//! The circuit departs from the equations only by the op-amps' finite gain (1e6) and the
//! trapezoidal step (200 steps per period here): both are small, so away from the fold at the
//! first resonance the two responses agree to about 1e-3 (measured: see `docs/paper.md`).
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
        // Grid spacing 0.05: a parabola through three points locates an extremum to ~0.02
        // (the first resonance is a fold, where the grid maximum is the last point before
        // the jump).
        for (m, h) in max.iter().zip(hb) {
            assert!((m - h).abs() < 0.03, "maximum at {m}, HB {h}");
        }
        assert!((min[0] - hb_min).abs() < 0.02, "minimum at {}", min[0]);
    }
    for (a, b) in ec.iter().zip(&eo) {
        assert!((a.omega - b.omega).abs() < 2e-3, "{a:?} vs {b:?}");
    }
}
