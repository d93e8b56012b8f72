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

/// Parameter values reach the circuit and its time scale; an unknown name and a fired cancel
/// are errors, not a silently different answer.
#[test]
fn compare_takes_parameters_and_a_cancel() {
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists/duffing_pair.cir");
    let model = DuffingChain::new(2, 0.1, 1.0, 1.0, 1.0, 0.1);
    let mut s = setup_for(&deck, model, vec![1.2]);
    s.direction = SweepDirection::Up;
    s.steps = 200;
    let plain = compare(&s).expect("comparison");
    // R·C = 10k · 1e-7 = 1e-3 s instead of 9.64e-4 s; in ω·RC the circuit is the same.
    s.params = vec![("c".into(), 1e-7)];
    let scaled = compare(&s).expect("comparison");
    assert!((scaled.rc - 1e-3).abs() < 1e-15, "RC = {}", scaled.rc);
    let (a, b) = (&plain.points[0], &scaled.points[0]);
    // Op-amp gain 1e6 and the same steps per period: equal to ~1e-6 relative.
    assert!(
        (a.q_circuit[0] / b.q_circuit[0] - 1.0).abs() < 1e-5,
        "{a:?} {b:?}"
    );
    // Twice the drive: the circuit's A1 changes (F is the SIN amplitude).
    s.params = vec![("f".into(), 0.2)];
    let driven = compare(&s).expect("comparison");
    assert!((driven.points[0].q_circuit[0] / a.q_circuit[0] - 1.0).abs() > 0.1);
    s.params = vec![("nosuch".into(), 1.0)];
    let e = compare(&s).expect_err("unknown parameter").to_string();
    assert!(
        e.contains("duffing_pair.cir") && e.contains("'nosuch'"),
        "{e}"
    );
    s.params.clear();
    s.cancel.cancel();
    let e = compare(&s).expect_err("cancelled");
    assert!(
        matches!(e, resona::error::SimError::Interrupted { .. }),
        "{e}"
    );
}
