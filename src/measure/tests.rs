//! The engine on analytic waveforms. Each tolerance is the error bound of linear
//! interpolation on the grid used (|error| ≤ h²·max|y''|/8 for a value; divided by the
//! slope for a crossing) unless stated otherwise.

use super::*;
use crate::output::{Plot, PlotKind};
use rustfft::num_complex::Complex64;
use std::f64::consts::{LN_2, PI};

fn measures(lines: &str) -> Vec<Measure> {
    let d =
        crate::netlist::parse_str(&format!("t\n{lines}\n"), "t.cir", &Default::default()).unwrap();
    d.body
        .directives
        .iter()
        .filter_map(|d| match d {
            crate::netlist::Directive::Meas(m) => Some(m.clone()),
            _ => None,
        })
        .collect()
}

fn run(lines: &str, plot: &Plot) -> Vec<MeasResult> {
    let tau = |n: &str| (n == "tau").then_some(TAU);
    measure_plot(&measures(lines), plot, &tau)
}

fn value(r: &[MeasResult], name: &str) -> f64 {
    let m = r.iter().find(|m| m.name == name).unwrap();
    match &m.outcome {
        Ok(v) => v.value(),
        Err(e) => panic!("{name} failed: {e}"),
    }
}

fn failure<'a>(r: &'a [MeasResult], name: &str) -> &'a str {
    match &r.iter().find(|m| m.name == name).unwrap().outcome {
        Ok(v) => panic!("{name} did not fail: {v:?}"),
        Err(e) => e,
    }
}

const TAU: f64 = 1e-3;
const F: f64 = 1e3;

/// An RC step `v(out) = 1 − exp(−t/τ)` and a sine `v(s) = 0.5 + sin(2π·1k·t)` on a
/// non-uniform grid over 0 .. 5 ms: steps growing from 0.05 µs to 0.15 µs.
fn tran() -> (Plot, f64) {
    let mut t = vec![0.0];
    let mut h_max: f64 = 0.0;
    let mut i = 0u64;
    while *t.last().unwrap() < 5e-3 {
        let h = 5e-8 * (2.0 + (i as f64 * 0.37).sin());
        h_max = h_max.max(h);
        t.push((t.last().unwrap() + h).min(5e-3));
        i += 1;
    }
    let out: Vec<f64> = t.iter().map(|&x| 1.0 - (-x / TAU).exp()).collect();
    let s: Vec<f64> = t.iter().map(|&x| 0.5 + (2.0 * PI * F * x).sin()).collect();
    let mut p = Plot::new("t", PlotKind::Tran, "time")
        .with_real("v(out)", "voltage", out)
        .with_real("v(s)", "voltage", s);
    p.scale = t;
    (p, h_max)
}

#[test]
fn rc_step_rise_time_half_time_find_and_deriv() {
    let (p, h) = tran();
    let r = run(
        ".meas tran trise TRIG v(out) VAL=0.1 RISE=1 TARG v(out) VAL=0.9 RISE=1
.meas tran thalf WHEN v(out)=0.5
.meas tran v_at_tau FIND v(out) AT=1m
.meas tran v_at_tau2 FIND v(out) AT=tau
.meas tran slope DERIV v(out) AT=1m
.meas tran slope_half DERIV v(out) WHEN v(out)=0.5",
        &p,
    );
    // Crossing error ≤ h²·|y''|/(8|y'|) = h²/(8τ) = 2.8e-12 s at h = 0.15 µs.
    let tol = h * h / (8.0 * TAU);
    assert!((value(&r, "trise") - TAU * 9f64.ln()).abs() < 2.0 * tol);
    assert!((value(&r, "thalf") - TAU * LN_2).abs() < tol);
    let Ok(Measured::Interval { trig, targ, .. }) = r[0].outcome else {
        panic!()
    };
    assert!((trig - TAU * (1.0f64 / 0.9).ln()).abs() < tol);
    assert!((targ - TAU * 10f64.ln()).abs() < tol);
    // Value error ≤ h²·max|y''|/8 = h²/(8τ²).
    let vtol = h * h / (8.0 * TAU * TAU);
    let e1 = 1.0 - (-1.0f64).exp();
    assert!((value(&r, "v_at_tau") - e1).abs() < vtol);
    assert_eq!(value(&r, "v_at_tau2"), value(&r, "v_at_tau"));
    // The three-point parabola's derivative error ≤ h²·max|y'''|/3 = h²/(3τ³) (relative
    // to y' = e⁻¹/τ: 2e-8).
    let d = value(&r, "slope");
    assert!(
        (d - (-1.0f64).exp() / TAU).abs() < h * h / (3.0 * TAU.powi(3)),
        "{d}"
    );
    // At v = 0.5, y' = 0.5/τ.
    let d = value(&r, "slope_half");
    assert!(
        (d - 0.5 / TAU).abs() < h * h / (3.0 * TAU.powi(3)) + 1e-6,
        "{d}"
    );
}

#[test]
fn rise_fall_cross_last_td_and_windows_on_a_sine() {
    let (p, h) = tran();
    // sin(2π f t) = 0.5 at t = (1/12 + k) ms rising, (5/12 + k) ms falling.
    let ms = 1e-3;
    let r = run(
        ".meas tran t_rise2 WHEN v(s)=1 RISE=2
.meas tran t_fall3 WHEN v(s)=1 FALL=3
.meas tran t_fall_last WHEN v(s)=1 FALL=LAST
.meas tran t_rise_last WHEN v(s)=1 RISE=LAST
.meas tran t_cross3 WHEN v(s)=1 CROSS=3
.meas tran t_cross_last WHEN v(s)=1 CROSS=LAST
.meas tran t_first WHEN v(s)=1
.meas tran t_td WHEN v(s)=0.5 RISE=1 TD=2.1m
.meas tran t_from WHEN v(s)=1 FALL=1 FROM=1.5m TO=3m
.meas tran t_to WHEN v(s)=1 RISE=LAST TO=3.2m
.meas tran t_neg TRIG v(s) VAL=0.5 RISE=1 TD=0.5m TARG v(out) VAL=0.5 RISE=1
.meas tran t_at TRIG AT=1m TARG v(s) VAL=1 RISE=2",
        &p,
    );
    // Crossing error ≤ h²·|y''|/(8|y'|) with |y''| ≤ (2πf)², |y'| = 2πf·cos(π/6).
    let w = 2.0 * PI * F;
    let tol = h * h * w * w / (8.0 * w * (PI / 6.0).cos());
    let near = |name: &str, want: f64| {
        let v = value(&r, name);
        assert!((v - want).abs() < tol, "{name}: {v:e} vs {want:e}");
    };
    near("t_rise2", (1.0 / 12.0 + 1.0) * ms);
    near("t_fall3", (5.0 / 12.0 + 2.0) * ms);
    near("t_fall_last", (5.0 / 12.0 + 4.0) * ms);
    near("t_rise_last", (1.0 / 12.0 + 4.0) * ms);
    // Crossings in order: 1/12 r, 5/12 f, 13/12 r, ...
    near("t_cross3", (1.0 / 12.0 + 1.0) * ms);
    near("t_cross_last", (5.0 / 12.0 + 4.0) * ms);
    near("t_first", ms / 12.0);
    // The first rising zero of the sine after 2.1 ms is at 3 ms (slope 2πf: tighter).
    near("t_td", 3.0 * ms);
    near("t_from", (5.0 / 12.0 + 2.0) * ms);
    near("t_to", (1.0 / 12.0 + 3.0) * ms);
    // TRIG at the sine's rising 0.5 after 0.5 ms (1 ms), TARG at τ ln 2: negative.
    let v = value(&r, "t_neg");
    assert!((v - (TAU * LN_2 - ms)).abs() < 2.0 * tol, "{v}");
    near("t_at", (1.0 / 12.0) * ms);
}

#[test]
fn statistics_over_windows() {
    let (p, h) = tran();
    let r = run(
        ".meas tran s_avg AVG v(s) FROM=1m TO=3m
.meas tran s_rms RMS v(s) FROM=1m TO=3m
.meas tran s_min MIN v(s) FROM=1m TO=3m
.meas tran s_max MAX v(s) FROM=1m TO=3m
.meas tran s_pp PP v(s) FROM=1m TO=3m
.meas tran s_integ INTEG v(s) FROM=0 TO=0.25m
.meas tran s_max_at MAX_AT v(s) FROM=1m TO=2m
.meas tran s_min_at MIN_AT v(s) FROM=1m TO=2m
.meas tran o_avg AVG v(out)
.meas tran o_td AVG v(out) TD=4m
.meas tran o_integ INTEG v(out) FROM=0 TO=2m",
        &p,
    );
    let w = 2.0 * PI * F;
    // The trapezoidal rule's error on a window: ≤ width·h²·max|y''|/12.
    let trap = |width: f64, ypp: f64| width * h * h * ypp / 12.0;
    assert!((value(&r, "s_avg") - 0.5).abs() < trap(2e-3, w * w) / 2e-3);
    // RMS of 0.5 + sin: √(0.25 + 0.5); (y²)'' ≤ 2(w² + 1.5 w²).
    assert!((value(&r, "s_rms") - 0.75f64.sqrt()).abs() < trap(2e-3, 5.0 * w * w) / 2e-3);
    // Sampled extrema miss the peak by ≤ (h/2)²·w²/2.
    let ext = (h / 2.0).powi(2) * w * w / 2.0;
    assert!((value(&r, "s_min") + 0.5).abs() <= ext);
    assert!((value(&r, "s_max") - 1.5).abs() <= ext);
    assert!((value(&r, "s_pp") - 2.0).abs() <= 2.0 * ext);
    // ∫₀^{T/4} (0.5 + sin wt) dt = T/8 + 1/w.
    let integ = 0.25e-3 * 0.5 + 1.0 / w;
    assert!((value(&r, "s_integ") - integ).abs() < trap(0.25e-3, w * w));
    // Peak at 1.25 ms, trough at 1.75 ms; the abscissa of the sampled extremum is within
    // half a step.
    assert!((value(&r, "s_max_at") - 1.25e-3).abs() <= h);
    assert!((value(&r, "s_min_at") - 1.75e-3).abs() <= h);
    let Ok(Measured::Stat { with: Some(v), .. }) =
        r.iter().find(|m| m.name == "s_max_at").unwrap().outcome
    else {
        panic!()
    };
    assert!((v - 1.5).abs() <= ext);
    // Over 0 .. 5 ms: 1 − (τ/T)(1 − e^{−T/τ}).
    let t5 = 5e-3;
    let want = 1.0 - TAU / t5 * (1.0 - (-t5 / TAU).exp());
    assert!((value(&r, "o_avg") - want).abs() < trap(t5, 1.0 / (TAU * TAU)) / t5);
    // TD=4m starts the window at 4 ms: the mean over 4 .. 5 ms.
    let want = 1.0 - TAU / 1e-3 * ((-4.0f64).exp() - (-5.0f64).exp());
    assert!((value(&r, "o_td") - want).abs() < trap(1e-3, 1.0 / (TAU * TAU)) / 1e-3);
    let Ok(Measured::Stat { from, to, .. }) = r.iter().find(|m| m.name == "o_td").unwrap().outcome
    else {
        panic!()
    };
    assert_eq!((from, to), (4e-3, 5e-3));
    let want = 2e-3 - TAU * (1.0 - (-2.0f64).exp());
    assert!((value(&r, "o_integ") - want).abs() < trap(2e-3, 1.0 / (TAU * TAU)));
}

#[test]
fn a_signal_crossing_another_signal() {
    let (p, h) = tran();
    // v(out) meets the falling sine first where 1 − e^{−t/τ} = 0.5 + sin(wt), t ≈ 1.0224 ms
    // (ngspice: 1.02240e-03); solved here by bisection on the analytic difference.
    let w = 2.0 * PI * F;
    let f = |t: f64| (1.0 - (-t / TAU).exp()) - (0.5 + (w * t).sin());
    let (mut a, mut b) = (0.9e-3, 1.2e-3);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if f(a) * f(m) <= 0.0 { b = m } else { a = m }
    }
    let r = run(".meas tran t_meet WHEN v(out)=v(s) FALL=1", &p);
    // The difference's curvature ≤ w² + 1/τ², slope ≈ w at the meeting.
    let tol = h * h * (w * w + 1.0 / (TAU * TAU)) / (8.0 * w * 0.5);
    assert!((value(&r, "t_meet") - 0.5 * (a + b)).abs() < tol);
    // Before it, the difference v(out) − v(s) rises through 0 once, between 0.5 ms and
    // 0.9 ms (the sine falling below v(out)): that is RISE=1, and FALL=1 is the later one.
    assert!(f(0.5e-3) < 0.0 && f(0.9e-3) > 0.0);
    let r = run(".meas tran t_up WHEN v(out)=v(s) RISE=1", &p);
    let t_up = value(&r, "t_up");
    assert!(
        t_up > 0.5e-3 && t_up < 0.9e-3 && f(t_up).abs() < 1e-6,
        "{t_up}"
    );
}

#[test]
fn param_chains_in_any_order_and_their_failures() {
    let (p, _) = tran();
    let r = run(
        ".meas tran tau_x2 PARAM='tau_est*2'
.meas tran trise TRIG v(out) VAL=0.1 RISE=1 TARG v(out) VAL=0.9 RISE=1
.meas tran tau_est PARAM='trise/ln(9)'
.meas tran ratio PARAM='tau_est/tau'
.meas tran never WHEN v(out)=2
.meas tran from_never PARAM='never*2'
.meas tran from_from PARAM='from_never+1'
.meas tran loop_a PARAM='loop_b+1'
.meas tran loop_b PARAM='loop_a+1'
.meas tran vec PARAM='v(out)*2'
.meas tran undefined PARAM='nothing*2'
.meas tran at_meas FIND v(out) AT=tau_est",
        &p,
    );
    let te = value(&r, "tau_est");
    assert!((te - TAU).abs() < 1e-12);
    assert_eq!(value(&r, "tau_x2"), 2.0 * te);
    assert_eq!(value(&r, "ratio"), te / TAU);
    assert!((value(&r, "at_meas") - (1.0 - (-1.0f64).exp())).abs() < 1e-9);
    assert!(
        failure(&r, "never").contains("crosses 2.0 0 time(s)"),
        "{}",
        failure(&r, "never")
    );
    assert_eq!(failure(&r, "from_never"), "it uses 'never', which failed");
    assert_eq!(
        failure(&r, "from_from"),
        "it uses 'from_never', which failed"
    );
    assert!(
        failure(&r, "loop_a").contains("depends on itself"),
        "{}",
        failure(&r, "loop_a")
    );
    assert!(failure(&r, "loop_b").contains("depends on itself"));
    assert!(
        failure(&r, "vec").contains("uses vectors"),
        "{}",
        failure(&r, "vec")
    );
    assert!(
        failure(&r, "undefined").contains("'nothing' is neither a measurement nor a parameter"),
        "{}",
        failure(&r, "undefined")
    );
    // Results come back in deck order, one per measurement.
    let names: Vec<&str> = r.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names[..3], ["tau_x2", "trise", "tau_est"]);
}

/// The failing measures of ngspice's own golden (tests/decks/meas/failing.cir) fail
/// here too, each with its reason.
#[test]
fn failures_name_their_reason() {
    let (p, _) = tran();
    let r = run(
        ".meas tran good1 WHEN v(out)=0.5
.meas tran rise9 WHEN v(s)=0.5 RISE=9
.meas tran late FIND v(out) AT=6m
.meas tran no_targ TRIG v(out) VAL=0.1 RISE=1 TARG v(out) VAL=1.5 RISE=1
.meas tran outside AVG v(out) FROM=1m TO=6m
.meas tran backwards AVG v(out) FROM=3m TO=1m
.meas tran nowidth RMS v(out) FROM=1m TO=1m
.meas tran novec MAX v(nope)
.meas tran good1 MAX v(s)",
        &p,
    );
    assert!((value(&r, "good1") - TAU * LN_2).abs() < 1e-9);
    let f = failure(&r, "rise9");
    assert!(
        f.contains("no crossing 9") && f.contains("5 time(s) rising"),
        "{f}"
    );
    assert!(
        failure(&r, "late").contains("AT=6e-3 is outside"),
        "{}",
        failure(&r, "late")
    );
    assert!(failure(&r, "no_targ").starts_with("TARG: no crossing 1"));
    assert!(
        failure(&r, "no_targ").contains("spans 0e0 .. 9.932"),
        "{}",
        failure(&r, "no_targ")
    );
    assert!(failure(&r, "outside").contains("not inside"));
    assert!(failure(&r, "backwards").contains("is after TO"));
    assert!(failure(&r, "nowidth").contains("no width"));
    assert!(failure(&r, "novec").contains("no vector v(nope)"));
    // The second good1 is a duplicate name.
    assert!(failure(&r[8..], "good1").contains("already taken"));
}

#[test]
fn measurements_apply_to_their_analysis() {
    let (p, _) = tran();
    let r = run(
        ".meas ac a_only MAX vdb(out)
.meas dc d_only MAX v(out)
.meas any MAX v(out)
.meas tran t_only MAX v(out)",
        &p,
    );
    let names: Vec<&str> = r.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["any", "t_only"]);
}

/// A series RLC band-pass (the golden deck tests/decks/meas/ac.cir): f0 = 1 kHz, Q = 2π,
/// v(out) = R/(R + jωL + 1/(jωC)) on 3001 linear points 500 .. 2000 Hz.
#[test]
fn ac_measurements_on_complex_data() {
    let (l, c, rr) = (10e-3, 2.533029591058444e-6, 10.0);
    let f: Vec<f64> = (0..3001).map(|i| 500.0 + i as f64 * 0.5).collect();
    let h: Vec<Complex64> = f
        .iter()
        .map(|&f| {
            let w = 2.0 * PI * f;
            let z = Complex64::new(rr, w * l - 1.0 / (w * c));
            Complex64::new(rr, 0.0) / z
        })
        .collect();
    let mut p = Plot::new("t", PlotKind::Ac, "frequency").with_complex("v(out)", "voltage", h);
    p.scale = f;
    let r = measure_plot(
        &measures(
            ".meas ac pk MAX vdb(out)
.meas ac f_pk WHEN vp(out)=0
.meas ac f_lo WHEN vdb(out)=-3.010299956639812 RISE=1
.meas ac f_hi WHEN vdb(out)=-3.010299956639812 FALL=1
.meas ac bw PARAM='f_hi-f_lo'
.meas ac m_45 FIND vm(out) WHEN vp(out)=-0.7853981633974483
.meas ac re_2k FIND v(out) AT=2k
.meas ac im_2k FIND vi(out) AT=2k",
        ),
        &p,
        &|_| None,
    );
    let f0 = 1.0 / (2.0 * PI * (l * c).sqrt());
    let q = 2.0 * PI * f0 * l / rr;
    let lo = f0 * ((1.0 + 1.0 / (4.0 * q * q)).sqrt() - 1.0 / (2.0 * q));
    let hi = f0 * ((1.0 + 1.0 / (4.0 * q * q)).sqrt() + 1.0 / (2.0 * q));
    // The resonance is a grid point: |H| = 1, 0 dB to rounding.
    assert!(value(&r, "pk").abs() < 1e-12);
    // Phase crosses 0 at f0 = 1 kHz (a grid point to 1e-12 Hz).
    assert!((value(&r, "f_pk") - f0).abs() < 1e-6);
    // The -3 dB edges by linear interpolation on the 0.5 Hz grid: the dB curve's
    // curvature there (≈ 1e-3 dB/Hz², slope ≈ 0.05 dB/Hz) bounds the error by
    // 0.5²·1e-3/(8·0.05) ≈ 6e-4 Hz.
    assert!(
        (value(&r, "f_lo") - lo).abs() < 6e-4,
        "{} {lo}",
        value(&r, "f_lo")
    );
    assert!((value(&r, "f_hi") - hi).abs() < 6e-4);
    assert!((value(&r, "bw") - rr / (2.0 * PI * l)).abs() < 1.2e-3);
    // |H| = cos 45° where the phase is −45° (at the upper edge).
    assert!((value(&r, "m_45") - 0.5f64.sqrt()).abs() < 1e-5);
    let h2k = {
        let w = 2.0 * PI * 2000.0;
        Complex64::new(rr, 0.0) / Complex64::new(rr, w * l - 1.0 / (w * c))
    };
    assert!((value(&r, "re_2k") - h2k.re).abs() < 1e-12);
    assert!((value(&r, "im_2k") - h2k.im).abs() < 1e-12);
}

/// A `.dc` sweep running downwards (V1 from 2 V to 0 V): points, windows and
/// crossings by value, rises along the sweep's own order.
#[test]
fn dc_sweep_downwards() {
    let x: Vec<f64> = (0..=200).map(|i| 2.0 - i as f64 * 0.01).collect();
    let y: Vec<f64> = x.iter().map(|v| v * v).collect();
    let mut p = Plot::new("t", PlotKind::Dc, "v-sweep").with_real("v(d)", "voltage", y);
    p.scale = x;
    let r = measure_plot(
        &measures(
            ".meas dc at1 FIND v(d) AT=1.005
.meas dc fall1 WHEN v(d)=1 FALL=1
.meas dc rise1 WHEN v(d)=1 RISE=1
.meas dc avg AVG v(d) FROM=2 TO=0
.meas dc integ INTEG v(d) FROM=0 TO=1
.meas dc mx MAX v(d) FROM=0.5 TO=1.5
.meas dc slope DERIV v(d) AT=1.5",
        ),
        &p,
        &|_| None,
    );
    // Linear interpolation of x² on 0.01 steps: ≤ 0.01²·2/8 = 2.5e-5.
    assert!((value(&r, "at1") - 1.005f64.powi(2)).abs() < 2.5e-5 + 1e-15);
    // Along the sweep (2 → 0) x² falls through 1 at x = 1.
    assert!((value(&r, "fall1") - 1.0).abs() < 1e-12);
    assert!(failure(&r, "rise1").contains("0 time(s) rising"));
    // The mean of x² over [0, 2] is 4/3; trapezoidal error = h²/6 · (b−a)·2/12·... exact
    // for the polyline: Σ h(y₀+y₁)/2 = 4/3 + h²/3 · 2/2.
    assert!((value(&r, "avg") - (4.0 / 3.0 + 0.01f64.powi(2) / 6.0)).abs() < 1e-12);
    assert!((value(&r, "integ") - (1.0 / 3.0 + 0.01f64.powi(2) / 6.0)).abs() < 1e-12);
    assert!((value(&r, "mx") - 2.25).abs() < 1e-12);
    assert!((value(&r, "slope") - 3.0).abs() < 1e-9);
}
