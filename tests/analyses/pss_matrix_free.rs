//! Matrix-free (Newton–GMRES) shooting: the same orbit as the dense method on
//! the Duffing pair, and the orbit a long transient settles on for a chain of
//! ten cells.

use resona::analysis::{
    PeriodicOrbit, PssOptions, System, TransientOptions, periodic_steady_state, transient,
};
use resona::fourier::fourier_coefficients;
use resona::generate::{ChainSpec, chain_netlist};
use resona::load::load_str;
use std::f64::consts::PI;

use crate::common;
use common::duffing_pair_at;

fn amplitude(orbit: &PeriodicOrbit, node: usize, omega: f64) -> f64 {
    let (t, y) = orbit.waveform(|x| x[node]);
    fourier_coefficients(&t, &y, omega, 0.0, 1, 1).unwrap()[1].amplitude
}

/// The pair (β = 1) at ω = 1.3/RC, 400 steps per period: GMRES shooting
/// (forced by `dense_shooting_states = 0`) against the dense monodromy.
/// Both converge to periodicity tol = 1e-9 relative to each charge's
/// amplitude, so the charges at t = 0 agree to a few 1e-9 of the amplitude
/// (bound 1e-7: the orbit is contracting with |μ| ≈ 0.75, so an error ε in
/// periodicity moves the orbit by ≲ ε/(1 − |μ|) = 4ε) and V1's amplitude to
/// 1e-7 relative. The matrix-free multipliers are the Ritz values of the
/// linearised period map at the converged orbit, with as many Arnoldi steps
/// as charges: all of them. They are checked against the forward-difference
/// monodromy at that same orbit (a dense solve started on it), whose
/// differences are good to about 1e-6: measured agreement 1e-9 on the
/// largest modulus, bound 1e-5; both must call the orbit stable.
#[test]
fn gmres_shooting_matches_dense_on_the_pair() {
    let el = duffing_pair_at(1.3);
    let period = el.params["t"];
    let v1 = el.circuit.node("v1").unwrap();
    let mut sys = System::new(el.circuit, el.options.clone()).unwrap();
    let mut po = PssOptions::new(period);
    po.steps = 400;
    let dense = periodic_steady_state(&mut sys, &po, None).unwrap();
    po.dense_shooting_states = 0;
    let free = periodic_steady_state(&mut sys, &po, None).unwrap();
    assert_eq!(dense.method, "shooting");
    assert_eq!(free.method, "matrix-free shooting");
    assert!(free.periodic && free.stable, "{free:?}");
    let omega = 2.0 * PI / period;
    let (ad, af) = (amplitude(&dense, v1, omega), amplitude(&free, v1, omega));
    eprintln!(
        "dense {ad:.10} ({} periods, μmax {:.6}), GMRES {af:.10} ({} periods, μmax {:.6})",
        dense.periods, dense.max_multiplier, free.periods, free.max_multiplier
    );
    assert!((af / ad - 1.0).abs() < 1e-7, "{af} vs {ad}");
    let qmax = dense
        .state0
        .iter()
        .step_by(2)
        .fold(0.0f64, |a, q| a.max(q.abs()));
    for (k, (a, b)) in dense.state0.iter().zip(&free.state0).enumerate().step_by(2) {
        assert!((a - b).abs() <= 1e-7 * qmax, "charge {k}: {a} vs {b}");
    }
    assert_eq!(free.floquet.len(), dense.floquet.len());
    assert!(dense.stable);
    po.dense_shooting_states = 16;
    let at_orbit = periodic_steady_state(&mut sys, &po, Some((&free.x0, &free.state0))).unwrap();
    assert_eq!(
        (at_orbit.method.as_str(), at_orbit.newton_iterations),
        ("shooting", 0)
    );
    eprintln!(
        "largest |μ|: linearised {:.9}, differences at the orbit {:.9}",
        free.max_multiplier, at_orbit.max_multiplier
    );
    assert!((free.max_multiplier - at_orbit.max_multiplier).abs() < 1e-5);
}

/// The same pair under `.options method=gear maxord=4`: every period the
/// transient ramps from backward Euler to BDF4, and the linearised period
/// map must follow the same formulas. Its largest multiplier is checked
/// against the forward-difference monodromy of the transient's own period
/// map at the converged orbit, as above: measured 2e-6 (the differences'
/// own accuracy), bound 1e-5; a linearisation that stopped its ramp at
/// BDF3 was measured 1.8e-5 off.
#[test]
fn linearised_map_follows_the_gear_order_ramp() {
    let el = duffing_pair_at(1.3);
    let period = el.params["t"];
    let mut opts = el.options.clone();
    opts.method = resona::analysis::Method::Gear;
    opts.maxord = 4;
    let mut sys = System::new(el.circuit, opts).unwrap();
    let mut po = PssOptions::new(period);
    po.steps = 400;
    po.dense_shooting_states = 0;
    let free = periodic_steady_state(&mut sys, &po, None).unwrap();
    assert_eq!(free.method, "matrix-free shooting");
    assert!(free.periodic && free.stable, "{free:?}");
    po.dense_shooting_states = 16;
    let at_orbit = periodic_steady_state(&mut sys, &po, Some((&free.x0, &free.state0))).unwrap();
    assert_eq!(at_orbit.method, "shooting");
    eprintln!(
        "gear 4: largest |μ| linearised {:.9}, differences at the orbit {:.9}",
        free.max_multiplier, at_orbit.max_multiplier
    );
    assert!((free.max_multiplier - at_orbit.max_multiplier).abs() < 1e-5);
}

/// A chain of ten cells (d = 0.2, β = 1, δ = 1, f = 0.1, ω·RC = 1.08, 20
/// charges: above the dense limit, so the matrix-free method is chosen by
/// size) against 150 periods of plain integration with the same fixed steps
/// (T/400). d = 0.2 rather than the paper's 0.05 keeps the transient short:
/// the multipliers have modulus ≈ 0.77, so after 150 periods the start-up is
/// below 1e-16 relative.
///
/// The period map starts every period with one backward-Euler step (the
/// transient engine's start) while the long transient is trapezoidal
/// throughout, so the two orbits differ by O(h²): measured 2e-6 (V1) and
/// 2.2e-5 (V10) at T/200, 6e-7 and 5e-6 at T/400 (a factor ≈ 4 per halving
/// of h). At T/400 the bound is 1e-5 relative. The matrix-free orbit itself
/// is checked against the dense method on the same map to 1e-7.
#[test]
fn gmres_shooting_matches_long_transient_on_a_chain() {
    let spec = ChainSpec {
        n: 10,
        d: 0.2,
        periods: 0,
        ..ChainSpec::default()
    };
    let text = chain_netlist(&spec).unwrap();
    let el = load_str(&text, "chain10.cir", &[]).unwrap();
    let period = el.params["t"];
    let v1 = el.circuit.node("v1").unwrap();
    let v10 = el.circuit.node("v10").unwrap();
    let steps = 400;
    let mut sys = System::new(el.circuit, el.options.clone()).unwrap();
    let mut po = PssOptions::new(period);
    po.steps = steps;
    let orbit = periodic_steady_state(&mut sys, &po, None).unwrap();
    assert_eq!(orbit.method, "matrix-free shooting");
    assert!(orbit.periodic && orbit.stable, "{orbit:?}");
    // The multipliers of cells damped at d = 0.2 have modulus near
    // exp(−d·T'/2) = 0.56 (T' = 2π/1.08); all inside the unit circle.
    assert!(
        orbit.max_multiplier > 0.3 && orbit.max_multiplier < 1.0,
        "{}",
        orbit.max_multiplier
    );
    let omega = 2.0 * PI / period;
    let (p1, p10) = (amplitude(&orbit, v1, omega), amplitude(&orbit, v10, omega));
    let mut pd = po.clone();
    pd.dense_shooting_states = 1000;
    let dense = periodic_steady_state(&mut sys, &pd, None).unwrap();
    assert_eq!(
        dense.method,
        "shooting",
        "{} Newton, {} periods, residual {}, floquet {}",
        dense.newton_iterations,
        dense.periods,
        dense.residual,
        dense.floquet.len()
    );
    let (d1, d10) = (amplitude(&dense, v1, omega), amplitude(&dense, v10, omega));
    eprintln!(
        "dense V1 {d1:.9} V10 {d10:.9e} ({} periods, μmax {:.4})",
        dense.periods, dense.max_multiplier
    );
    assert!((p1 / d1 - 1.0).abs() < 1e-7, "V1 {p1} vs dense {d1}");
    // The Ritz values of the linearised period, for 20 multipliers of nearly
    // equal modulus (ten identical cells): the largest is not resolved
    // exactly, and the estimate stops once it settles within 2e-2 well
    // inside the unit circle (18 steps). Measured 0.5673 against the dense
    // 0.5590; bound 2e-2, the stopping rule's, and both inside the circle.
    assert!(
        (orbit.max_multiplier - dense.max_multiplier).abs() < 2e-2,
        "{} vs {}",
        orbit.max_multiplier,
        dense.max_multiplier
    );
    assert!((p10 / d10 - 1.0).abs() < 1e-7, "V10 {p10} vs dense {d10}");

    sys.options.trtol = 1e12;
    sys.options.reltol = 1e-6;
    sys.options.vntol = 1e-9;
    sys.options.abstol = 1e-14;
    let h = period / steps as f64;
    let tr = TransientOptions {
        tstep: h,
        tstop: 150.0 * period,
        tstart: 0.0,
        tmax: Some(h),
        uic: false,
        ic: Vec::new(),
        grid: Vec::new(),
    };
    let (mut tt, mut y1, mut y10) = (Vec::new(), Vec::new(), Vec::new());
    transient(&mut sys, &tr, &mut |time, x| {
        if time >= 148.0 * period {
            tt.push(time);
            y1.push(x[v1]);
            y10.push(x[v10]);
        }
        Ok(())
    })
    .unwrap();
    let t0 = 149.0 * period * (1.0 - 1e-12);
    let a1 = fourier_coefficients(&tt, &y1, omega, t0, 1, 1).unwrap()[1].amplitude;
    let a10 = fourier_coefficients(&tt, &y10, omega, t0, 1, 1).unwrap()[1].amplitude;
    eprintln!(
        "PSS V1 {p1:.9} V10 {p10:.9e} ({} Newton, {} periods, μmax {:.4}, {} Ritz values); transient V1 {a1:.9} V10 {a10:.9e}",
        orbit.newton_iterations,
        orbit.periods,
        orbit.max_multiplier,
        orbit.floquet.len()
    );
    assert!((p1 / a1 - 1.0).abs() < 1e-5, "V1 {p1} vs {a1}");
    assert!((p10 / a10 - 1.0).abs() < 1e-5, "V10 {p10} vs {a10}");
}

/// The matrix-free Floquet estimate at a practically linear point: the
/// 10-cell chain (d = 0.05) driven at ω·RC = 2.3, far above its band, has
/// V1 ≈ 0.037 V, so the cubic terms are negligible and every multiplier of
/// the damped linear chain has modulus exp(−πd/ω) = 0.9340. Bound 0.01: the
/// op-amps' finite gain (1e6) and T/200 steps move it by far less; an
/// estimate in amplitude-weighted charges gave 1.05 here (wrongly unstable).
#[test]
fn matrix_free_floquet_estimate_at_a_linear_point() {
    let spec = ChainSpec {
        n: 10,
        d: 0.05,
        omega: 2.3,
        periods: 0,
        ..ChainSpec::default()
    };
    let text = chain_netlist(&spec).unwrap();
    let el = load_str(&text, "chain10.cir", &[]).unwrap();
    let period = el.params["t"];
    let mut sys = System::new(el.circuit, el.options.clone()).unwrap();
    let mut po = PssOptions::new(period);
    po.steps = 200;
    let orbit = periodic_steady_state(&mut sys, &po, None).unwrap();
    assert_eq!(orbit.method, "matrix-free shooting");
    let want = (-PI * 0.05 / 2.3f64).exp();
    assert!(
        (orbit.max_multiplier - want).abs() < 0.01,
        "|mu|max = {} vs exp(-pi d/w) = {want}",
        orbit.max_multiplier
    );
    assert!(orbit.periodic && orbit.stable);
}
