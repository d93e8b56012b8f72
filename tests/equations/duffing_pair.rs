//! The paper's two-oscillator circuit (netlists/duffing_pair.cir) against an
//! independent integration of its equations (paper Eq. 12):
//!   x1'' + d x1' + (w0² + δ) x1 + β x1³ − δ x2 = f sin(ω t')
//!   x2'' + d x2' + (w0² + δ) x2 + β x2³ − δ x1 = 0,   t' = t/(RC).

use resona::analysis::{System, TransientOptions, transient};
use resona::elaborate::AnalysisRequest;
use resona::load::load_netlist;
use std::path::Path;

const D: f64 = 0.1;
const W0SQ_PLUS_DELTA: f64 = 2.0;
const BETA: f64 = 1.0;
const DELTA: f64 = 1.0;
const F: f64 = 0.1;
const WN: f64 = 1.08;

fn rhs(t: f64, s: &[f64; 4]) -> [f64; 4] {
    let [x1, v1, x2, v2] = *s;
    [
        v1,
        F * (WN * t).sin() - D * v1 - W0SQ_PLUS_DELTA * x1 - BETA * x1.powi(3) + DELTA * x2,
        v2,
        -D * v2 - W0SQ_PLUS_DELTA * x2 - BETA * x2.powi(3) + DELTA * x1,
    ]
}

/// Classical RK4 with a fixed step: global error O(h⁴); at h = T/4000 it is
/// far below 1e-8 of the amplitude over 50 periods, so it serves as the
/// reference.
fn integrate(t_end: f64, h: f64) -> Vec<[f64; 4]> {
    let steps = (t_end / h).ceil() as usize;
    let mut s = [0.0; 4];
    let mut out = Vec::with_capacity(steps + 1);
    out.push(s);
    for k in 0..steps {
        let t = k as f64 * h;
        let add = |a: &[f64; 4], b: &[f64; 4], c: f64| -> [f64; 4] {
            std::array::from_fn(|i| a[i] + c * b[i])
        };
        let k1 = rhs(t, &s);
        let k2 = rhs(t + h / 2.0, &add(&s, &k1, h / 2.0));
        let k3 = rhs(t + h / 2.0, &add(&s, &k2, h / 2.0));
        let k4 = rhs(t + h, &add(&s, &k3, h));
        s = std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        out.push(s);
    }
    out
}

/// Cubic Hermite interpolation of (x, x') samples on a uniform grid.
fn hermite(traj: &[[f64; 4]], h: f64, t: f64, xi: usize) -> f64 {
    let k = ((t / h).floor() as usize).min(traj.len() - 2);
    let s = (t - k as f64 * h) / h;
    let (y0, d0) = (traj[k][xi], traj[k][xi + 1] * h);
    let (y1, d1) = (traj[k + 1][xi], traj[k + 1][xi + 1] * h);
    let h00 = 2.0 * s.powi(3) - 3.0 * s * s + 1.0;
    let h10 = s.powi(3) - 2.0 * s * s + s;
    let h01 = -2.0 * s.powi(3) + 3.0 * s * s;
    let h11 = s.powi(3) - s * s;
    h00 * y0 + h10 * d0 + h01 * y1 + h11 * d1
}

/// Over 50 drive periods at ω = 1.08/RC the circuit's V1 and V2, rescaled by
/// t' = t/RC, match the equations to ≤ 1e-3 of the peak amplitude (the
/// issue's bound). Measured contributions: the op-amps' finite gain of 1e6
/// (≈ 4e-4; ≈ 2e-4 remains with a gain of 1e9) and the trapezoidal phase error
/// at the netlist's TMAX = T/1000 (≈ 2e-4); both are amplified by the nearby
/// resonance.
#[test]
fn pair_matches_equations_over_50_periods() {
    let el = load_netlist(Path::new("netlists/duffing_pair.cir"), &[]).unwrap();
    let rc = el.params["r"] * el.params["c"];
    assert!((rc - 9.64e-4).abs() < 1e-12);
    let period = el.params["t"];
    let tran = match &el.analyses[..] {
        [AnalysisRequest::Tran(t)] => t.clone(),
        other => panic!("expected one .tran, got {other:?}"),
    };
    let circuit = el.circuit;
    let (i1, i2) = (circuit.node("v1").unwrap(), circuit.node("v2").unwrap());
    let mut sys = System::new(circuit, el.options).unwrap();
    let opts = TransientOptions {
        tstop: 50.0 * period,
        ..tran
    };
    let mut samples = Vec::new();
    transient(&mut sys, &opts, &mut |t, x| {
        samples.push((t, x[i1], x[i2]));
        Ok(())
    })
    .unwrap();

    let t_end = 50.0 * period / rc;
    let h = (2.0 * std::f64::consts::PI / WN) / 4000.0;
    let traj = integrate(t_end + h, h);
    let peak = traj
        .iter()
        .map(|s| s[0].abs().max(s[2].abs()))
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for &(t, v1, v2) in &samples {
        let tp = t / rc;
        worst = worst.max((v1 - hermite(&traj, h, tp, 0)).abs());
        worst = worst.max((v2 - hermite(&traj, h, tp, 2)).abs());
    }
    let rel = worst / peak;
    eprintln!(
        "peak {peak:.4} V, worst deviation {worst:.3e} V, relative {rel:.3e}, {} points",
        samples.len()
    );
    assert!(
        peak > 0.1,
        "the oscillation should be large at ω = 1.08 (peak {peak})"
    );
    assert!(rel <= 1e-3, "relative deviation {rel:.3e} exceeds 1e-3");
}

/// Linear limit (β → 0: R3 = 1e15 Ω gives β = 1e-11): the steady-state
/// amplitudes of V1 and V2 from a 60-period transient (Fourier over the last 5
/// periods) match the paper's Eq. (9), which is exact for the linear pair:
///   A1 = (f² u₊ / (u₊² + δ⁴ − 2δ² u₋))^½,  A2 = δ A1 / √u₊,
///   u± = (ω0² − ω² + δ)² ± d²ω².
/// The start-up transient decays as exp(−d t'/2) (below 1e-6 after 60
/// periods at these ω); measured agreement is ≈ 3e-5; the tolerance 5e-4 covers the
/// op-amps' finite gain and
/// the trapezoidal rule's frequency warping at TMAX = T/1000.
#[test]
fn linear_pair_steady_state_matches_eq9() {
    use resona::elaborate::{ElaborateOptions, elaborate_with};
    use resona::fourier::fourier_amplitude;
    for wn in [0.8, 1.3, 2.0] {
        let deck = resona::netlist::parse_file(
            Path::new("netlists/duffing_pair.cir"),
            &Default::default(),
        )
        .unwrap();
        let mut eo = ElaborateOptions::default();
        eo.param_overrides.insert("r3".into(), 1e15);
        eo.param_overrides.insert("wn".into(), wn);
        let el = elaborate_with(&deck, &eo).unwrap();
        let rc = el.params["r"] * el.params["c"];
        let period = el.params["t"];
        let tran = match &el.analyses[..] {
            [AnalysisRequest::Tran(t)] => t.clone(),
            _ => unreachable!(),
        };
        let c = el.circuit;
        let (i1, i2) = (c.node("v1").unwrap(), c.node("v2").unwrap());
        let mut sys = System::new(c, el.options).unwrap();
        let (mut t, mut y1, mut y2) = (Vec::new(), Vec::new(), Vec::new());
        let opts = TransientOptions {
            tstop: 60.0 * period,
            ..tran
        };
        transient(&mut sys, &opts, &mut |tt, x| {
            t.push(tt);
            y1.push(x[i1]);
            y2.push(x[i2]);
            Ok(())
        })
        .unwrap();
        let omega = 2.0 * std::f64::consts::PI / period;
        let a1 = fourier_amplitude(&t, &y1, omega, 55.0 * period, 5, 1).unwrap();
        let a2 = fourier_amplitude(&t, &y2, omega, 55.0 * period, 5, 1).unwrap();
        let (w, d, delta, f) = (omega * rc, 0.1, 1.0, 0.1);
        let up = (1.0 - w * w + delta).powi(2) + d * d * w * w;
        let um = (1.0 - w * w + delta).powi(2) - d * d * w * w;
        let e1 = (f * f * up / (up * up + delta.powi(4) - 2.0 * delta * delta * um)).sqrt();
        let e2 = delta * e1 / up.sqrt();
        eprintln!("ω = {w:.3}: A1 {a1:.6} vs {e1:.6}, A2 {a2:.6} vs {e2:.6}");
        assert!((a1 / e1 - 1.0).abs() < 5e-4, "A1 at ω = {w}: {a1} vs {e1}");
        assert!((a2 / e2 - 1.0).abs() < 5e-4, "A2 at ω = {w}: {a2} vs {e2}");
    }
}
