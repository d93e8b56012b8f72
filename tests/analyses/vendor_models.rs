//! The vendors' TL082 and AD633 macromodels, unmodified, against golden data
//! from ngspice 39 (tests/data/ngspice/: each netlist, the command that ran
//! it in regenerate.sh, and its output). ngspice is not needed to run these.
//!
//! The vendor files are read from `$RESONA_VENDOR_MODELS`, default
//! `../shared/vendor-models` from the crate root; without them the tests that
//! need them are skipped, saying why, unless `RESONA_REQUIRE_VENDOR_MODELS=1`.
//!
//! Tolerances: operating-point node voltages to 1e-6 relative (plus 2 nV
//! absolute for nodes at 0 V: both runs use reltol = 1e-6, vntol = 1e-9, so
//! each simulator's own answer is only that accurate); waveforms to 1e-3 of
//! the waveform's peak (both runs use reltol = 1e-6 and a step far below the
//! signal's time scale, so what remains is the two step controls' different
//! time points and interpolation between them). The AD633 squarer runs
//! twice: trapezoidal at reltol = 1e-4 (ad633_squarer) and Gear-2 at
//! reltol = 1e-6, vntol = 1e-9 (ad633_squarer_tight).

use resona::analysis::{System, operating_point, transient};
use resona::circuit::Circuit;
use resona::elaborate::{AnalysisRequest, ElaborateOptions, Elaborated};
use resona::load::{load_netlist, load_netlist_with};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::common;
use common::{read_table, vendor_dir};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ngspice")
        .join(name)
}

fn load_case(name: &str) -> Elaborated {
    load_netlist(&data(&format!("{name}.cir")), &[vendor_dir()]).unwrap_or_else(|e| panic!("{e}"))
}

/// ngspice `print all` output: `name = value` lines.
fn read_op(path: &Path) -> Vec<(String, f64)> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter_map(|l| {
            let (k, v) = l.split_once(" = ")?;
            Some((k.trim().to_string(), v.trim().parse().ok()?))
        })
        .collect()
}

/// Every node voltage ngspice printed, against Resona's operating point.
fn compare_op(c: &Circuit, x: &[f64], golden: &[(String, f64)]) -> usize {
    let mut n = 0;
    let mut worst = (0.0, String::new());
    for (name, v) in golden {
        if name.contains('#') || name.contains('$') {
            continue; // branch currents
        }
        let i = c
            .node(name)
            .unwrap_or_else(|| panic!("ngspice node '{name}' not in Resona's circuit"));
        let err = (x[i] - v).abs();
        let tol = 1e-6 * v.abs() + 2e-9;
        assert!(
            err <= tol,
            "v({name}): Resona {:.12e}, ngspice {v:.12e}, error {err:.3e} > {tol:.3e}",
            x[i]
        );
        if err / tol > worst.0 {
            worst = (err / tol, name.clone());
        }
        n += 1;
    }
    eprintln!(
        "{n} node voltages agree; worst at {} ({:.2} of the tolerance)",
        worst.1, worst.0
    );
    n
}

/// Runs the deck's transient, recording the unknowns `ids`.
fn run_tran(el: Elaborated, ids: &[&str]) -> (Circuit, Vec<(f64, Vec<f64>)>) {
    let tran = el
        .analyses
        .iter()
        .find_map(|a| match a {
            AnalysisRequest::Tran(t) => Some(t.clone()),
            _ => None,
        })
        .expect("a .tran");
    let idx: Vec<usize> = ids.iter().map(|n| el.circuit.node(n).unwrap()).collect();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let mut out = Vec::new();
    transient(&mut sys, &tran, &mut |t, x| {
        out.push((t, idx.iter().map(|&i| x[i]).collect()));
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "{} accepted / {} rejected steps, {} Newton iterations",
        sys.stats.accepted_steps, sys.stats.rejected_steps, sys.stats.newton_iterations
    );
    (sys.into_circuit(), out)
}

/// Linear interpolation of column `k` of `s` at `t`.
fn interp(s: &[(f64, Vec<f64>)], k: usize, t: f64) -> f64 {
    let j = s.partition_point(|p| p.0 < t).clamp(1, s.len() - 1);
    let ((t0, a), (t1, b)) = (&s[j - 1], &s[j]);
    a[k] + (b[k] - a[k]) * (t - t0) / (t1 - t0)
}

/// Max deviation of Resona's column `k` from ngspice's column `col`, relative
/// to the ngspice waveform's peak.
fn compare_wave(resona: &[(f64, Vec<f64>)], k: usize, rows: &[Vec<f64>], col: usize) -> f64 {
    let peak = rows.iter().map(|r| r[col].abs()).fold(0.0, f64::max);
    let worst = rows
        .iter()
        .map(|r| (interp(resona, k, r[0]) - r[col]).abs())
        .fold(0.0, f64::max);
    worst / peak
}

#[test]
fn tl082_operating_point_matches_ngspice() {
    needs_vendor_models!();
    let el = load_case("tl082_inverting");
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "TL082 operating point by {} in {} iterations",
        op.method, op.iterations
    );
    let n = compare_op(
        sys.circuit(),
        &op.x,
        &read_op(&data("tl082_inverting.op.txt")),
    );
    assert!(n >= 15);
}

#[test]
fn tl082_inverting_amplifier_transient_matches_ngspice() {
    needs_vendor_models!();
    let (_, w) = run_tran(load_case("tl082_inverting"), &["in", "out"]);
    let (names, rows) = read_table(&data("tl082_inverting.tran.txt"));
    assert_eq!(names, ["time", "v(in)", "v(out)"]);
    let rel = compare_wave(&w, 1, &rows, 2);
    eprintln!("TL082 v(out): worst deviation {rel:.2e} of the peak");
    assert!(rel <= 1e-3, "v(out) deviates by {rel:.2e} of its peak");
    // It is an inverting amplifier with gain −10.
    let t = 2.25e-3;
    assert!((interp(&w, 1, t) / interp(&w, 0, t) + 10.0).abs() < 0.01);
}

#[test]
fn ad633_squarer_operating_point_matches_ngspice() {
    needs_vendor_models!();
    let el = load_case("ad633_squarer");
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "AD633 operating point by {} in {} iterations",
        op.method, op.iterations
    );
    let n = compare_op(
        sys.circuit(),
        &op.x,
        &read_op(&data("ad633_squarer.op.txt")),
    );
    assert!(n >= 40);
}

#[test]
fn ad633_squarer_transient_matches_ngspice() {
    needs_vendor_models!();
    let (_, w) = run_tran(load_case("ad633_squarer"), &["in", "w"]);
    let (names, rows) = read_table(&data("ad633_squarer.tran.txt"));
    assert_eq!(names, ["time", "v(in)", "v(w)"]);
    let rel = compare_wave(&w, 1, &rows, 2);
    eprintln!("AD633 v(w): worst deviation {rel:.2e} of the peak");
    assert!(rel <= 1e-3, "v(w) deviates by {rel:.2e} of its peak");
}

/// The squarer at reltol = 1e-6, vntol = 1e-9 with Gear-2 in both simulators
/// (tests/data/ngspice/ad633_squarer_tight.cir explains why not the
/// trapezoidal rule: the model's common-mode network has a right-half-plane
/// pole whose trapezoidal ripple collapses Resona's step at this vntol).
#[test]
fn ad633_squarer_at_reltol_1e6_matches_ngspice() {
    needs_vendor_models!();
    let el = load_case("ad633_squarer_tight");
    assert_eq!((el.options.reltol, el.options.vntol), (1e-6, 1e-9));
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    let n = compare_op(
        sys.circuit(),
        &op.x,
        &read_op(&data("ad633_squarer_tight.op.txt")),
    );
    assert!(n >= 40);
    let (_, w) = run_tran(load_case("ad633_squarer_tight"), &["in", "w"]);
    let (names, rows) = read_table(&data("ad633_squarer_tight.tran.txt"));
    assert_eq!(names, ["time", "v(in)", "v(w)"]);
    let rel = compare_wave(&w, 1, &rows, 2);
    eprintln!("AD633 v(w) at reltol 1e-6: worst deviation {rel:.2e} of the peak");
    assert!(rel <= 1e-3, "v(w) deviates by {rel:.2e} of its peak");
}

/// ngspice's `.dc VX -10 10 2.5` against Resona operating points with the
/// deck's parameter `vx` set to each value.
#[test]
fn ad633_dc_transfer_matches_ngspice() {
    needs_vendor_models!();
    let (names, rows) = read_table(&data("ad633_dc.txt"));
    assert_eq!(names[1..], ["v(w)", "v(xm.62)", "v(xm.40)"]);
    for r in &rows {
        let eo = ElaborateOptions {
            param_overrides: HashMap::from([("vx".to_string(), r[0])]),
        };
        let el = load_netlist_with(&data("ad633_dc.cir"), &[vendor_dir()], &eo).unwrap();
        let mut sys = System::new(el.circuit, el.options).unwrap();
        let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("vx = {}: {e}", r[0]));
        let golden: Vec<(String, f64)> = ["w", "xm.62", "xm.40"]
            .iter()
            .zip(&r[1..])
            .map(|(n, v)| (n.to_string(), *v))
            .collect();
        compare_op(sys.circuit(), &op.x, &golden);
    }
    assert_eq!(rows.len(), 9);
}

// ---------------------------------------------------------------------------
// The paper's pair with the vendor models.

const WN: f64 = 1.08;

/// Amplitude of the component at angular frequency `w` of the samples
/// (t, v) over [t0, t1] (an integer number of periods), by a DFT evaluated
/// with the trapezoidal rule on the (non-uniform) sample times.
fn amplitude(s: &[(f64, f64)], w: f64, t0: f64, t1: f64) -> f64 {
    let (mut c, mut d) = (0.0, 0.0);
    let pts: Vec<(f64, f64)> = s
        .iter()
        .copied()
        .filter(|p| p.0 >= t0 && p.0 <= t1)
        .collect();
    for p in pts.windows(2) {
        let ((ta, va), (tb, vb)) = (p[0], p[1]);
        let h = tb - ta;
        c += 0.5 * h * (va * (w * ta).cos() + vb * (w * tb).cos());
        d += 0.5 * h * (va * (w * ta).sin() + vb * (w * tb).sin());
    }
    let span = pts.last().unwrap().0 - pts[0].0;
    2.0 / span * (c * c + d * d).sqrt()
}

/// The ideal circuit's equations (paper Eq. 12), RK4 at h = T/4000 (see
/// tests/equations/duffing_pair.rs), from rest: x1 over [0, t_end] in t' = t/RC.
fn ideal_x1(t_end: f64, h: f64) -> Vec<(f64, f64)> {
    let rhs = |t: f64, s: [f64; 4]| -> [f64; 4] {
        let [x1, v1, x2, v2] = s;
        [
            v1,
            0.1 * (WN * t).sin() - 0.1 * v1 - 2.0 * x1 - x1.powi(3) + x2,
            v2,
            -0.1 * v2 - 2.0 * x2 - x2.powi(3) + x1,
        ]
    };
    let add =
        |a: [f64; 4], b: [f64; 4], c: f64| -> [f64; 4] { std::array::from_fn(|i| a[i] + c * b[i]) };
    let steps = (t_end / h).round() as usize;
    let mut s = [0.0; 4];
    let mut out = vec![(0.0, 0.0)];
    for k in 0..steps {
        let t = k as f64 * h;
        let k1 = rhs(t, s);
        let k2 = rhs(t + h / 2.0, add(s, k1, h / 2.0));
        let k3 = rhs(t + h / 2.0, add(s, k2, h / 2.0));
        let k4 = rhs(t + h, add(s, k3, h));
        s = std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        out.push(((k + 1) as f64 * h, s[0]));
    }
    out
}

/// netlists/duffing_pair_vendor.cir: the amplitude of V1 at the drive
/// frequency over the last 10 of 100 periods, against ngspice on the same
/// netlist (0.5 %) and against the ideal circuit.
///
/// Measured: Resona 0.45306 V, ngspice 0.45279 V (+0.06 %), ideal circuit
/// 0.46326 V (−2.2 %).
/// The ideal-circuit bound is 3 %, not 1 %, for a physical
/// reason measured on ngspice's own run: its amplitude is 0.45279 V against
/// the ideal 0.46327 V (−2.26 %), the AD633 model's 5 mV offsets amplified
/// ×10 by the Z divider (tests/data/ngspice/duffing_pair_vendor.tran.txt).
#[test]
fn vendor_pair_amplitude_matches_ngspice_and_ideal() {
    needs_vendor_models!();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let netlist = root.join("netlists/duffing_pair_vendor.cir");
    // The golden netlist is this netlist plus ngspice's .control block.
    let golden_net = std::fs::read_to_string(data("duffing_pair_vendor.cir")).unwrap();
    let ours = std::fs::read_to_string(&netlist).unwrap();
    let start = golden_net.find(".control").unwrap();
    let end = golden_net.find(".endc\n").unwrap() + ".endc\n".len();
    assert_eq!(
        format!("{}{}", &golden_net[..start], &golden_net[end..]),
        ours
    );

    let el = load_netlist(&netlist, &[vendor_dir()]).unwrap_or_else(|e| panic!("{e}"));
    let (rc, period) = (el.params["r"] * el.params["c"], el.params["t"]);
    let w = 2.0 * std::f64::consts::PI / period;
    let started = std::time::Instant::now();
    let (_, s) = run_tran(el, &["v1"]);
    eprintln!(
        "vendor pair transient: {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let v1: Vec<(f64, f64)> = s.iter().map(|(t, v)| (*t, v[0])).collect();
    let (t0, t1) = (90.0 * period, 100.0 * period);
    let a_resona = amplitude(&v1, w, t0, t1);

    let (names, rows) = read_table(&data("duffing_pair_vendor.tran.txt"));
    assert_eq!(names[..2], ["time", "v(v1)"]);
    let ng: Vec<(f64, f64)> = rows.iter().map(|r| (r[0], r[1])).collect();
    let a_ngspice = amplitude(&ng, w, t0, t1);

    let hp = 2.0 * std::f64::consts::PI / WN / 4000.0;
    let ideal = ideal_x1(100.0 * period / rc, hp);
    let a_ideal = amplitude(&ideal, WN, 90.0 * period / rc, 100.0 * period / rc);

    let (d_ng, d_ideal) = (a_resona / a_ngspice - 1.0, a_resona / a_ideal - 1.0);
    eprintln!(
        "amplitude of V1 at w = 1.08/RC: Resona {a_resona:.6} V, ngspice {a_ngspice:.6} V ({:+.3} %), ideal {a_ideal:.6} V ({:+.3} %)",
        100.0 * d_ng,
        100.0 * d_ideal
    );
    assert!(
        d_ng.abs() <= 5e-3,
        "Resona vs ngspice: {:+.3} %",
        100.0 * d_ng
    );
    assert!(
        d_ideal.abs() <= 3e-2,
        "Resona vs the ideal circuit: {:+.3} %",
        100.0 * d_ideal
    );
}

/// netlists/duffing_pair_tl082.cir (Resona's behavioural TL082-like and
/// AD633-like models): the amplitude of V1 at ω = 1.08/RC over the last 10
/// of 100 periods is within 1 % of the ideal circuit's (measured: +0.81 %,
/// mostly the trapezoidal phase error at TMAX = T/100 on the resonance flank,
/// plus the finite A0 and GBW).
#[test]
fn behavioural_pair_amplitude_matches_ideal() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let el = load_netlist(&root.join("netlists/duffing_pair_tl082.cir"), &[])
        .unwrap_or_else(|e| panic!("{e}"));
    let (rc, period) = (el.params["r"] * el.params["c"], el.params["t"]);
    let w = 2.0 * std::f64::consts::PI / period;
    let (_, s) = run_tran(el, &["v1"]);
    let v1: Vec<(f64, f64)> = s.iter().map(|(t, v)| (*t, v[0])).collect();
    let a = amplitude(&v1, w, 90.0 * period, 100.0 * period);
    let hp = 2.0 * std::f64::consts::PI / WN / 4000.0;
    let ideal = ideal_x1(100.0 * period / rc, hp);
    let a_ideal = amplitude(&ideal, WN, 90.0 * period / rc, 100.0 * period / rc);
    let d = a / a_ideal - 1.0;
    eprintln!(
        "behavioural pair: {a:.6} V, ideal {a_ideal:.6} V ({:+.3} %)",
        100.0 * d
    );
    assert!(
        d.abs() <= 1e-2,
        "behavioural pair vs ideal: {:+.3} %",
        100.0 * d
    );
}
