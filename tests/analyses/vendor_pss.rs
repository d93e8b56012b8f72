//! Periodic steady state of the vendor-model Duffing pair
//! (`netlists/duffing_pair_vendor.cir`: TI TL082 and ADI AD633 macromodels,
//! read from `$RESONA_VENDOR_MODELS`, default `../shared/vendor-models`).
//!
//! The macromodels hold diodes, JFETs and BJTs, whose states carry junction
//! voltages (limiting references) next to their charges, and capacitors from
//! 3 fF to 96 nF; the netlist sets ABSTOL = 1e-6 A because the AD633's
//! negative-zero network carries branch currents of tens of kA.

use nalgebra::{DMatrix, DVector};
use resona::analysis::{
    PeriodicOrbit, PssOptions, System, TransientOptions, periodic_steady_state, transient,
};
use resona::elaborate::ElaborateOptions;
use resona::fourier::fourier_coefficients;
use resona::generate::{ChainModel, ChainSpec, chain_netlist};
use resona::load::{load_netlist_with, load_str};
use std::f64::consts::PI;

use crate::common;
use common::{read_table, root, vendor_dir};

/// ω·RC = 0.8, below the first resonance (no fold there): the shooting
/// solution (200 fixed steps per period, from the operating point) against
/// 150 periods of plain integration with the same fixed steps and the same
/// inner tolerances, A1 and A2 (drive-frequency amplitudes of v1, v2) to
/// 1e-5 relative. The start-up transient decays like exp(−d t'/2) with
/// d = 0.1, t' = ω·RC·t: after 149 periods of 2π/0.8 that is e^−58, so both
/// runs solve the same discrete orbit and differ only by the inner Newton
/// tolerances (RELTOL 1e-6): the measured difference is ≈ 1e-6. The
/// largest Floquet multiplier of the shooting orbit against the rate at which
/// that transient approaches it.
#[test]
fn vendor_pair_pss_matches_long_transient() {
    needs_vendor_models!();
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
        grid: Vec::new(),
    };
    // The four slow coordinates (each cell's two integrator outputs) once
    // per period, for the decay towards the orbit.
    let slow = ["v1", "x1.u", "v2", "x2.u"].map(|name| {
        sys.circuit()
            .node(name)
            .unwrap_or_else(|| panic!("no node {name}"))
    });
    let mut at_period: Vec<[f64; 4]> = Vec::new();
    let (mut tt, mut a, mut b) = (Vec::new(), Vec::new(), Vec::new());
    transient(&mut sys, &tr, &mut |time, x| {
        // The first step at or after each t = kT: after the start-up
        // steps the grid is uniform, so these lie at a fixed phase.
        if time >= at_period.len() as f64 * period * (1.0 - 1e-12) {
            at_period.push(slow.map(|i| x[i]));
        }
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
    // The dominant multipliers as the transient shows them: the deviations
    // e_k from the settled state once per period, k = 16…34, obey
    // e_{k+1} = A·e_k for the 4×4 matrix A of the two slow complex pairs
    // (the macromodels' own poles have died out by then); A by least squares.
    // The linearised period map must give the same largest modulus. Earlier
    // windows are still nonlinear (k = 4…20: 0.67956); this one has
    // deviations from 2e-4 to 2e-7 V and agrees to 1e-6 (measured
    // 0.677299 against 0.677300); bound 1e-5. The ideal cell's linear
    // estimate exp(−π·d/(ω·RC)) = 0.675 is close, as it should be.
    // (Period 140: the last sample, at t = 150 T exactly, is off the grid.)
    let last = at_period[140];
    let dev: Vec<DVector<f64>> = at_period
        .iter()
        .map(|z| DVector::from_fn(4, |i, _| z[i] - last[i]))
        .collect();
    let (k1, k2) = (16, 34);
    let e0 = DMatrix::from_columns(&dev[k1..k2]);
    let e1 = DMatrix::from_columns(&dev[k1 + 1..k2 + 1]);
    let gram = &e0 * e0.transpose();
    let fit = &e1 * e0.transpose() * gram.try_inverse().expect("deviations span 4 dimensions");
    let decay = fit
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    eprintln!(
        "largest multiplier: linearised period {:.6}, transient decay {decay:.6} ({} estimates)",
        orbit.max_multiplier,
        orbit.floquet.len()
    );
    assert!(
        (orbit.max_multiplier - decay).abs() < 1e-5,
        "{} vs {decay}",
        orbit.max_multiplier
    );
    assert!(orbit.stable);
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

/// The vendor-model n = 10 chain (d = 0.05) at ω·RC = 1.04, between its two
/// lowest resonances, from the operating point with T/200 as the largest
/// step. With 200 uniform steps this point has no periodic orbit to find:
/// the discrete map keeps moving (by up to 7e-3 V per period at a fixed
/// phase, for 400 periods; so with 400 steps and with Gear-2), and the sweep
/// reported it not periodic after 3,000 periods. Error-controlled
/// transients, Resona's and ngspice's, settle instead: they shorten four
/// steps near 0.30 T. Shooting on the uniform grid fails, and on the
/// error-controlled grid it converges (216 periods in all); the
/// amplitudes of V1 and V10 against the last of 300 periods of ngspice's
/// transient at TMAX = T/200 (RELTOL 1e-4,
/// tests/data/ngspice/chain10_vendor_w104.tran.txt): both trapezoidal at
/// about T/200, so they differ by the discretisation error, measured
/// −0.003 % and −0.034 %; bound 0.5 %. The orbit must be stable: ngspice's
/// transient approaches it by ≈ 0.86 per period (periods 10–90), and the
/// equations' multiplier at this point is 0.860; bound 0.80 … 0.92.
#[test]
fn vendor_chain_orbit_on_the_error_controlled_grid_matches_ngspice() {
    needs_vendor_models!();
    let orbit = vendor_chain_point(1.04, "chain10_vendor_w104.tran.txt", 5e-3);
    assert_eq!(orbit.method, "matrix-free shooting");
    assert!(orbit.stable, "|μ|max = {}", orbit.max_multiplier);
    assert!(
        orbit.max_multiplier > 0.80 && orbit.max_multiplier < 0.92,
        "|μ|max = {}",
        orbit.max_multiplier
    );
}

/// The same chain at ω·RC = 1.10, at its largest response (Q1 ≈ 4.06): here
/// shooting converges on neither the uniform nor the error-controlled grid,
/// and
/// period-by-period integration on that fixed grid did not repeat in 3,000
/// periods, while error-controlled transients settle (Resona's `run`: the
/// state at a fixed phase repeats to 1e-11 V by period 190). The
/// fallback therefore integrates with error-controlled steps period by
/// period (307 periods in all from the operating point, 82 of them the
/// uniform grid's failed shooting). Against the last
/// of 300 periods of ngspice's transient at TMAX = T/200
/// (tests/data/ngspice/chain10_vendor_w110.tran.txt): measured −0.011 %
/// (V1) and −0.019 % (V10); bound 0.5 %, as at ω·RC = 1.04.
#[test]
fn vendor_chain_orbit_by_error_controlled_integration_matches_ngspice() {
    needs_vendor_models!();
    let orbit = vendor_chain_point(1.10, "chain10_vendor_w110.tran.txt", 5e-3);
    assert_eq!(orbit.method, "integration");
    assert!(orbit.stable);
}

/// The periodic orbit of the vendor-model n = 10 chain at `wn` = ω·RC (200
/// steps at most per period, from the operating point), its V1 and V10
/// amplitudes checked against the last period of ngspice's transient in
/// tests/data/ngspice/`golden` to `bound` relative.
fn vendor_chain_point(wn: f64, golden: &str, bound: f64) -> PeriodicOrbit {
    let spec = ChainSpec {
        n: 10,
        d: 0.05,
        omega: wn,
        periods: 0,
        model: ChainModel::Vendor,
        ..ChainSpec::default()
    };
    let text = chain_netlist(&spec).unwrap();
    let el =
        load_str(&text, "chain10_vendor.cir", &[vendor_dir()]).unwrap_or_else(|e| panic!("{e}"));
    let period = el.params["t"];
    let nodes = [
        el.circuit.node("v1").unwrap(),
        el.circuit.node("v10").unwrap(),
    ];
    let mut sys = System::new(el.circuit, el.options.clone()).unwrap();
    let mut po = PssOptions::new(period);
    po.steps = 200;
    po.error_controlled_grid = true;
    let orbit = periodic_steady_state(&mut sys, &po, None).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        orbit.periodic,
        "{} after {} periods",
        orbit.method, orbit.periods
    );
    let omega = 2.0 * PI / period;
    let (names, rows) = read_table(&root().join("tests/data/ngspice").join(golden));
    assert_eq!(names[..3], ["time", "v(v1)", "v(v10)"]);
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    for (k, &node) in nodes.iter().enumerate() {
        let (ot, oy) = orbit.waveform(|x| x[node]);
        let ours = fourier_coefficients(&ot, &oy, omega, 0.0, 1, 1).unwrap()[1].amplitude;
        let y: Vec<f64> = rows.iter().map(|r| r[1 + k]).collect();
        let from = t[t.len() - 1] - period;
        let theirs = fourier_coefficients(&t, &y, omega, from, 1, 1).unwrap()[1].amplitude;
        eprintln!(
            "ω·RC = {wn}: A({}) = {ours:.6} V, ngspice {theirs:.6} V ({:+.3} %), {}, {} periods, |μ|max {:.4}",
            names[1 + k],
            100.0 * (ours / theirs - 1.0),
            orbit.method,
            orbit.periods,
            orbit.max_multiplier
        );
        assert!((ours / theirs - 1.0).abs() < bound, "{ours} vs {theirs}");
    }
    orbit
}
