//! Periodic steady state by shooting, against a phasor solution and against
//! a long transient.

use resona::analysis::{PssOptions, System, TransientOptions, periodic_steady_state, transient};
use resona::fourier::fourier_coefficients;
use resona::load::load_netlist;
use std::f64::consts::PI;
use std::path::Path;

use crate::common;
use common::duffing_pair_at;

/// Driven series RLC: amplitude and phase of v(c) against the phasor
/// solution. Trapezoidal steps of T/1000 shift the resonance by a relative
/// (ωh)²/12 ≈ 3e-6, which moves |H| by ≈ 1e-5 this close to resonance;
/// tolerance 1e-4 (amplitude) and 1e-4 rad (phase).
#[test]
fn pss_of_driven_rlc_matches_phasor() {
    let el = load_netlist(Path::new("tests/data/analytic/rlc_driven.cir"), &[]).unwrap();
    let c = el.circuit.node("c").unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let f = 1.2e3;
    let orbit = periodic_steady_state(&mut sys, &PssOptions::new(1.0 / f), None).unwrap();
    assert!(orbit.periodic && orbit.stable, "{orbit:?}");
    assert_eq!(orbit.method, "shooting");
    let (t, y) = orbit.waveform(|x| x[c]);
    let w = 2.0 * PI * f;
    let h = &fourier_coefficients(&t, &y, w, 0.0, 1, 1).unwrap()[1];
    let (r, l, cap) = (20.0, 10e-3, 2.2e-6);
    // H = 1 / (1 − ω²LC + jωRC)
    let (re, im) = (1.0 - w * w * l * cap, w * r * cap);
    let mag = 1.0 / re.hypot(im);
    let arg = -im.atan2(re);
    // v = |H| sin(ωt + arg) = |H| cos(ωt + arg − π/2)
    let want_phase = arg - PI / 2.0;
    eprintln!(
        "|H| {} vs {mag}, phase {} vs {want_phase}, μ {:?}",
        h.amplitude, h.phase, orbit.floquet
    );
    assert!((h.amplitude / mag - 1.0).abs() < 1e-4);
    let dphi = (h.phase - want_phase + PI).rem_euclid(2.0 * PI) - PI;
    assert!(dphi.abs() < 1e-4, "phase error {dphi}");
    // A damped linear circuit: every multiplier inside the unit circle.
    assert!(orbit.max_multiplier < 1.0);
}

/// The Duffing pair (β = 1) at ω = 1.3/RC, away from the folds: shooting
/// against 300 periods of plain integration with the same fixed steps
/// (T/400), V1's drive-frequency amplitude to 1e-5 relative. After 300
/// periods the start-up transient (decay exp(−d t'/2)) is below 1e-12.
#[test]
fn pss_of_duffing_pair_matches_long_transient() {
    let el = duffing_pair_at(1.3);
    let period = el.params["t"];
    let v1 = el.circuit.node("v1").unwrap();
    let steps = 400;
    let mut sys = System::new(el.circuit, el.options.clone()).unwrap();
    let mut po = PssOptions::new(period);
    po.steps = steps;
    let orbit = periodic_steady_state(&mut sys, &po, None).unwrap();
    assert!(orbit.periodic && orbit.stable);
    let omega = 2.0 * PI / period;
    let (t, y) = orbit.waveform(|x| x[v1]);
    let a_pss = fourier_coefficients(&t, &y, omega, 0.0, 1, 1).unwrap()[1].amplitude;

    // The same discretisation, integrated for 300 periods.
    let mut sys = sys;
    sys.options.trtol = 1e12;
    sys.options.reltol = 1e-6;
    sys.options.vntol = 1e-9;
    let h = period / steps as f64;
    let tr = TransientOptions {
        tstep: h,
        tstop: 300.0 * period,
        tstart: 0.0,
        tmax: Some(h),
        uic: false,
        ic: Vec::new(),
        grid: Vec::new(),
    };
    let (mut tt, mut yy) = (Vec::new(), Vec::new());
    transient(&mut sys, &tr, &mut |time, x| {
        if time >= 298.0 * period {
            tt.push(time);
            yy.push(x[v1]);
        }
        Ok(())
    })
    .unwrap();
    let a_tran = fourier_coefficients(&tt, &yy, omega, 299.0 * period * (1.0 - 1e-12), 1, 1)
        .unwrap()[1]
        .amplitude;
    eprintln!(
        "PSS {a_pss:.9} ({} Newton, {} periods), transient {a_tran:.9}, μmax {:.4}",
        orbit.newton_iterations, orbit.periods, orbit.max_multiplier
    );
    assert!((a_pss / a_tran - 1.0).abs() < 1e-5, "{a_pss} vs {a_tran}");
}

/// A PSS whose shooting gives up at once (no Newton iteration allowed)
/// settles by plain integration; its multipliers then come from the
/// linearised period map over the last period. The RC low-pass (τ = T =
/// 1 ms, steps of at most T/50) has one charge and one multiplier, which
/// dense shooting's forward-difference monodromy of the same transient
/// gives to its difference error (1e-6), and which is exp(−T/τ) = e⁻¹ up
/// to the damping of the backward-Euler steps (each h/τ ≤ 0.02 long, off
/// by (h/τ)²/2 ≤ 2e-4; at most a few per period: 1e-3).
#[test]
fn fallback_integration_reports_its_multipliers() {
    let deck = "rc\nV1 in 0 SIN(0 1 1k)\nR1 in out 1k\nC1 out 0 1u\n.end\n";
    let el = resona::load::load_str(deck, "rc.cir", &[]).unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let mut o = PssOptions::new(1e-3);
    o.steps = 50;
    o.max_newton = 0;
    let orbit = periodic_steady_state(&mut sys, &o, None).unwrap();
    assert!(orbit.periodic && orbit.stable, "{orbit:?}");
    assert_eq!(orbit.method, "integration");
    assert!(orbit.warnings.is_empty(), "{:?}", orbit.warnings);
    assert_eq!(orbit.floquet.len(), 1);
    let mu = orbit.max_multiplier;
    assert!((mu / (-1.0f64).exp() - 1.0).abs() < 1e-3, "{mu}");
    o.max_newton = 30;
    let shot = periodic_steady_state(&mut sys, &o, None).unwrap();
    assert_eq!(shot.method, "shooting");
    assert!(
        (shot.max_multiplier - mu).abs() < 1e-6,
        "{} vs {mu}",
        shot.max_multiplier
    );
}
