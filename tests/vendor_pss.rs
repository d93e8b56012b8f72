//! Periodic steady state of the vendor-model Duffing pair
//! (`netlists/duffing_pair_vendor.cir`: TI TL082 and ADI AD633 macromodels,
//! read from `$RESONA_VENDOR_MODELS`, default `../shared/vendor-models`).
//!
//! The macromodels hold diodes, JFETs and BJTs, whose states carry junction
//! voltages (limiting references) next to their charges, and capacitors from
//! 3 fF to 96 nF; the netlist sets ABSTOL = 1e-6 A because the AD633's
//! negative-zero network carries branch currents of tens of kA.

use resona::analysis::{PssOptions, System, TransientOptions, periodic_steady_state, transient};
use resona::elaborate::ElaborateOptions;
use resona::fourier::fourier_coefficients;
use resona::load::load_netlist_with;
use std::f64::consts::PI;

mod common;
use common::{root, vendor_dir};

/// ω·RC = 0.8, below the first resonance (no fold there): the shooting
/// solution (200 fixed steps per period, from the operating point) against
/// 150 periods of plain integration with the same fixed steps and the same
/// inner tolerances, A1 and A2 (drive-frequency amplitudes of v1, v2) to
/// 1e-5 relative. The start-up transient decays like exp(−d t'/2) with
/// d = 0.1, t' = ω·RC·t: after 149 periods of 2π/0.8 that is e^−58, so both
/// runs solve the same discrete orbit and differ only by the inner Newton
/// tolerances (RELTOL 1e-6): the measured difference is ≈ 1e-6.
#[test]
fn vendor_pair_pss_matches_long_transient() {
    let mut eo = ElaborateOptions::default();
    eo.param_overrides.insert("wn".into(), 0.8);
    let el = load_netlist_with(
        &root().join("netlists/duffing_pair_vendor.cir"),
        &[vendor_dir()],
        &eo,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let period = el.params["t"];
    let (v1, v2) = (
        el.circuit.node("v1").unwrap(),
        el.circuit.node("v2").unwrap(),
    );
    let steps = 200;
    let mut sys = System::new(el.circuit, el.options.clone()).unwrap();
    let mut po = PssOptions::new(period);
    po.steps = steps;
    let orbit = periodic_steady_state(&mut sys, &po, None).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        orbit.periodic,
        "{} after {} periods",
        orbit.method, orbit.periods
    );
    // Shooting itself converged (30 Newton iterations allowed: its
    // difference products make it converge linearly here), not the
    // period-by-period fallback.
    assert_eq!(
        orbit.method, "matrix-free shooting",
        "{} periods",
        orbit.periods
    );
    let omega = 2.0 * PI / period;
    let amp = |t: &[f64], y: &[f64], from: f64| {
        fourier_coefficients(t, y, omega, from, 1, 1).unwrap()[1].amplitude
    };
    let (t, y1) = orbit.waveform(|x| x[v1]);
    let (_, y2) = orbit.waveform(|x| x[v2]);
    let pss = [amp(&t, &y1, 0.0), amp(&t, &y2, 0.0)];

    // The same discretisation, integrated from the operating point.
    sys.options.trtol = 1e12;
    sys.options.reltol = 1e-6;
    sys.options.vntol = 1e-9;
    sys.options.abstol = 1e-8;
    let h = period / steps as f64;
    let periods = 150.0;
    let tr = TransientOptions {
        tstep: h,
        tstop: periods * period,
        tstart: 0.0,
        tmax: Some(h),
        uic: false,
        ic: Vec::new(),
    };
    let (mut tt, mut a, mut b) = (Vec::new(), Vec::new(), Vec::new());
    transient(&mut sys, &tr, &mut |time, x| {
        if time >= (periods - 2.0) * period {
            tt.push(time);
            a.push(x[v1]);
            b.push(x[v2]);
        }
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let from = (periods - 1.0) * period * (1.0 - 1e-12);
    let tran = [amp(&tt, &a, from), amp(&tt, &b, from)];
    eprintln!(
        "PSS A1 = {:.7} V, A2 = {:.7} V ({}, {} periods); transient {:.7} V, {:.7} V",
        pss[0], pss[1], orbit.method, orbit.periods, tran[0], tran[1]
    );
    for i in 0..2 {
        assert!(
            (pss[i] / tran[i] - 1.0).abs() < 1e-5,
            "A{}: PSS {} vs transient {}",
            i + 1,
            pss[i],
            tran[i]
        );
    }
}
