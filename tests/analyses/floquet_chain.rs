//! The Floquet estimate of the ideal 60-cell Duffing chain at ω·RC = 1.28
//! under harmonic balance, the point of a frequency sweep where the estimate
//! once did not return: it now returns a multiplier (or, were the eigenvalue
//! iteration not to converge, NaN with a warning naming the frequency).

use resona::analysis::{HbSettings, System};
use resona::fresp::{Direction, SweepOptions, sweep_direction};
use resona::generate::{ChainSpec, chain_netlist};
use resona::load::load_str;
use resona::output::resolve_vectors;

/// One HB point from rest at ω = 1.28/RC (RC = 10 kΩ · 96.4 nF). Every
/// cell's linearisation has the trace −1/(R1·C) = −d/RC (the leak across
/// its first integrator; the cubic stiffness is off the diagonal), so the
/// multipliers' geometric mean modulus is exp(−d·T/(2RC)) = 0.8845 for
/// d = 0.05; the dominant one is estimated within 1e-2 of it (measured
/// 0.8829: the moduli spread little, the cells being weakly nonlinear
/// here) and below 1 (the orbit attracts: shooting from rest reaches it by
/// integration).
#[test]
fn chain60_point_at_omega_rc_1_28_returns_an_estimate() {
    let spec = ChainSpec {
        n: 60,
        d: 0.05,
        ..ChainSpec::default()
    };
    let text = chain_netlist(&spec).unwrap();
    let el = load_str(&text, "chain60.cir", &[]).unwrap();
    let probes = resolve_vectors(&el.circuit, &["v(v1)".to_string()]).unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let rc = spec.r * spec.c;
    let omega = 1.28 / rc;
    let o = SweepOptions {
        source: "vdrv".into(),
        omegas: vec![omega],
        steps: 1000,
        error_controlled_steps: false,
        tol: 1e-9,
        harmonic_balance: Some(HbSettings::default()),
    };
    let pts = sweep_direction(&mut sys, &probes, &o, Direction::Up, &mut |_| Ok(())).unwrap();
    let p = &pts[0];
    assert!(p.periodic, "{p:?}");
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    let t = 2.0 * std::f64::consts::PI / omega;
    let mean = (-spec.d * t / (2.0 * rc)).exp();
    assert!((mean - 0.8845).abs() < 1e-4, "{mean}");
    let mu = p.max_multiplier;
    assert!(mu < 1.0 && (mu - mean).abs() < 1e-2, "{mu} vs {mean}");
}
