//! Netlist-driven circuits against closed forms. Each netlist is in
//! tests/data/analytic/ with its expected behaviour written in its comments.

use resona::analysis::{Method, System, TransientOptions, operating_point, transient};
use resona::elaborate::{AnalysisRequest, Elaborated};
use resona::load::load_netlist;
use std::path::Path;

fn load(name: &str) -> Elaborated {
    load_netlist(&Path::new("tests/data/analytic").join(name), &[]).unwrap()
}

fn tran_of(el: &Elaborated) -> TransientOptions {
    el.analyses
        .iter()
        .find_map(|a| match a {
            AnalysisRequest::Tran(t) => Some(t.clone()),
            _ => None,
        })
        .expect("a .tran")
}

/// Runs the netlist's transient and returns (t, v(node)) samples.
fn run(
    el: Elaborated,
    node: &str,
    tweak: impl FnOnce(&mut resona::analysis::SimOptions, &mut TransientOptions),
) -> Vec<(f64, f64)> {
    let mut tran = tran_of(&el);
    let mut opts = el.options.clone();
    tweak(&mut opts, &mut tran);
    let i = el.circuit.node(node).unwrap();
    let mut sys = System::new(el.circuit, opts).unwrap();
    let mut out = Vec::new();
    transient(&mut sys, &tran, &mut |t, x| {
        out.push((t, x[i]));
        Ok(())
    })
    .unwrap();
    out
}

/// RC step: v = 1 − exp(−(t − t_r/2)/RC) after the 1 ns ramp. With reltol =
/// 1e-5 the local errors stay below ~1e-5 V; bound 5e-5 V.
#[test]
fn rc_step_matches_exponential() {
    let s = run(load("rc_step.cir"), "out", |_, _| {});
    let worst = s
        .iter()
        .filter(|(t, _)| *t > 1e-7)
        .map(|&(t, v)| (v - (1.0 - (-(t - 0.5e-9) / 1e-3).exp())).abs())
        .fold(0.0, f64::max);
    assert!(worst < 5e-5, "worst error {worst:e}");
}

/// RLC ringing: the zero crossings give the damped frequency ωd and successive
/// peaks the decay exp(−α t). Both to 1e-3 relative (reltol = 1e-6 keeps the
/// trapezoidal phase error far below that over 4 ms).
#[test]
fn rlc_ringing_frequency_and_decay() {
    let (r, l, c): (f64, f64, f64) = (1.0, 1e-3, 1e-6);
    let alpha = r / (2.0 * l);
    let wd = (1.0 / (l * c) - alpha * alpha).sqrt();
    let s = run(load("rlc_ring.cir"), "a", |_, _| {});
    // Zero crossings (linear interpolation) → period.
    let mut zeros = Vec::new();
    for w in s.windows(2) {
        let ((t0, v0), (t1, v1)) = (w[0], w[1]);
        if v0 > 0.0 && v1 <= 0.0 {
            zeros.push(t0 + (t1 - t0) * v0 / (v0 - v1));
        }
    }
    assert!(zeros.len() >= 10, "{} crossings", zeros.len());
    let period = (zeros[zeros.len() - 1] - zeros[0]) / (zeros.len() - 1) as f64;
    let wd_meas = 2.0 * std::f64::consts::PI / period;
    assert!((wd_meas / wd - 1.0).abs() < 1e-3, "ωd {wd_meas} vs {wd}");
    // Envelope: v(t)·exp(αt) keeps the amplitude of the bracket term, whose
    // peak is sqrt(1 + (α/ωd)²); check the decay between early and late maxima.
    let max_in = |a: f64, b: f64| {
        s.iter()
            .filter(|(t, _)| *t >= a && *t <= b)
            .map(|&(_, v)| v)
            .fold(f64::MIN, f64::max)
    };
    let p = 2.0 * std::f64::consts::PI / wd;
    let (m1, m2) = (max_in(0.5 * p, 1.5 * p), max_in(15.5 * p, 16.5 * p));
    let alpha_meas = (m1 / m2).ln() / (15.0 * p);
    assert!(
        (alpha_meas / alpha - 1.0).abs() < 1e-3,
        "α {alpha_meas} vs {alpha}"
    );
}

/// F, H, E, G sources: the operating point follows from Ohm's law exactly
/// (linear circuit, one LU solve: agreement to 1e-12 relative).
#[test]
fn controlled_sources_operating_point() {
    let el = load("controlled.cir");
    let c = &el.circuit;
    let ids: Vec<usize> = ["3", "4", "5", "6"]
        .iter()
        .map(|n| c.node(n).unwrap())
        .collect();
    let ks = c.branch("vsense").unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap();
    let want = [1.0, 0.5, 1.5, -2.0];
    for (i, w) in ids.iter().zip(want) {
        assert!(
            (op.x[*i] - w).abs() < 1e-12 * w.abs().max(1.0),
            "node {i}: {} vs {w}",
            op.x[*i]
        );
    }
    assert!((op.x[ks] - 1e-3).abs() < 1e-15);
}

/// A nested subcircuit with parameter overrides: the hierarchical names exist
/// and the output is the hand-computed 0.2667 V (exact to 1e-12).
#[test]
fn subcircuit_with_parameters() {
    let el = load("subckt_params.cir");
    let c = &el.circuit;
    assert!(c.node("xa.mid").is_some(), "internal node xa.mid");
    assert!(
        c.devices().iter().any(|d| d.name() == "xa.x1.r1"),
        "element xa.x1.r1"
    );
    let b = c.node("b").unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap();
    let mid = 2.0 * 750.0 / 3750.0;
    let want = mid * 2.0 / 3.0;
    assert!((op.x[b] - want).abs() < 1e-12, "{} vs {want}", op.x[b]);
}

/// (ln h, ln max error) of the LC oscillator `lc_order.cir` against cos(ω0·t)
/// at TMAX = h for four halvings of h from `h0`, truncation-error control
/// switched off with a huge trtol; `tweak` sets the method.
fn lc_errors(
    h0: f64,
    tweak: impl Fn(&mut resona::analysis::SimOptions, &mut TransientOptions),
) -> Vec<(f64, f64)> {
    (0..4)
        .map(|k| {
            let h = h0 / 2f64.powi(k);
            let s = run(load("lc_order.cir"), "a", |o, t| {
                o.trtol = 1e12;
                t.tmax = Some(h);
                tweak(o, t);
            });
            let err = s
                .iter()
                .map(|&(t, v)| (v - (1e4 * t).cos()).abs())
                .fold(0.0, f64::max);
            (h.ln(), err.ln())
        })
        .collect()
}

/// Least-squares slope of the points (x, y).
fn fitted_slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>()
}

/// Global error of trapezoidal and Gear-2 on an undamped LC oscillator at fixed
/// steps (TMAX = h, truncation-error control switched off with a huge trtol):
/// the fitted slope of log(error) against log(h) over four halvings is 2 ± 0.15.
#[test]
fn integrators_are_second_order() {
    for method in [Method::Trapezoidal, Method::Gear] {
        let pts = lc_errors(2e-6, |o, _| o.method = method);
        let slope = fitted_slope(&pts);
        eprintln!(
            "{method:?}: slope {slope:.3}, errors {:?}",
            pts.iter().map(|p| p.1.exp()).collect::<Vec<_>>()
        );
        assert!((slope - 2.0).abs() < 0.15, "{method:?}: slope {slope}");
    }
}

/// Global error of Gear at `.options maxord=3` … `6` on the same LC
/// oscillator, TMAX = h from 16 µs down to 2 µs (ω0·h = 0.16 … 0.02), the
/// truncation-error control off: the fitted slope of log(error) against
/// log(h) is the order, ± 0.15, for orders 3–5. Order 6 reaches its
/// asymptotic rate only at the smallest steps (local slopes measured 5.28,
/// 5.74, 5.88; the last error is 7e-11 V, near round-off), so there the
/// last halving's slope is checked, ± 0.15. The first step is shrunk to
/// 0.1 ps so that the backward-Euler start (local error ½(ω0·h0)²) stays
/// below the errors measured.
#[test]
fn gear_reaches_its_maximum_order() {
    for order in 3usize..=6 {
        let pts = lc_errors(16e-6, |o, t| {
            o.method = Method::Gear;
            o.maxord = order;
            t.tstep = 1e-9;
        });
        let fitted = fitted_slope(&pts);
        let last = fitted_slope(&pts[2..]);
        eprintln!(
            "gear maxord {order}: fitted slope {fitted:.3}, last {last:.3}, errors {:?}",
            pts.iter().map(|p| p.1.exp()).collect::<Vec<_>>()
        );
        let slope = if order < 6 { fitted } else { last };
        assert!(
            (slope - order as f64).abs() < 0.15,
            "maxord {order}: slope {slope}"
        );
    }
}

/// `.ic` without UIC holds the node during the operating point (SPICE
/// semantics), then releases it: v = 0.5 + 1.5·exp(−t/τ), τ = 0.5 ms, to 1e-4 V.
#[test]
fn initial_condition_held_during_operating_point() {
    let s = run(load("ic_hold.cir"), "out", |_, _| {});
    assert!((s[0].1 - 2.0).abs() < 1e-6, "t = 0: {}", s[0].1);
    let worst = s
        .iter()
        .map(|&(t, v)| (v - (0.5 + 1.5 * (-t / 5e-4).exp())).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "worst {worst:e}");
}
