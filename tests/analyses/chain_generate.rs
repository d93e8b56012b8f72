//! `resona gen chain` with real op-amp and multiplier models.
//!
//! - The generated n = 2 chains are the shipped pair netlists
//!   (`netlists/duffing_pair_tl082.cir`, `duffing_pair_vendor.cir`): same
//!   operating point and the same short transient, to round-off.
//! - The n = 10 vendor-model chain's operating point against ngspice 39
//!   (tests/data/ngspice/chain10_vendor.cir, made by regenerate.sh there):
//!   every node voltage to 1e-6 relative, plus 2 nV for nodes at 0 V (both
//!   runs use reltol = 1e-6 and vntol = 1e-9, so each answer is only that
//!   accurate).
//! - The vendor pair at TMAX = T/400 at ω·RC = 1.75 and 2.1 (where ngspice 39
//!   stops with "timestep too small") completes, with the drive-frequency
//!   amplitude of V1 consistent with the T/100 run.
//! - With default options the vendor pair at ω·RC = 1.75 and 2.1 completes
//!   100 periods at T/400 and T/1000 (automatic switch to Gear-2 where the
//!   trapezoidal rule's ringing collapses the step) and agrees with Gear-4;
//!   `.options method=trap` still stops there; on the ideal pair the
//!   default is the trapezoidal rule, point for point.

use resona::analysis::{
    MAX_SWITCHES, MethodSwitch, System, TransientOptions, operating_point, transient,
};
use resona::elaborate::Elaborated;
use resona::error::SimError;
use resona::fourier::fourier_amplitude;
use resona::generate::{ChainModel, ChainSpec, chain_netlist};
use resona::load::{load_netlist, load_str};
use std::path::PathBuf;

use crate::common;
use common::{root, vendor_dir};

/// The shipped netlists' folder, and the vendor models' when they are
/// there (the tests that need them check first).
fn includes() -> Vec<PathBuf> {
    let mut dirs = vec![root().join("netlists")];
    dirs.extend(common::vendor_models());
    dirs
}

fn generated(spec: &ChainSpec) -> Elaborated {
    let text = chain_netlist(spec).unwrap();
    load_str(&text, "generated.cir", &includes()).unwrap_or_else(|e| panic!("{e}"))
}

fn shipped(name: &str) -> Elaborated {
    load_netlist(&root().join("netlists").join(name), &includes()).unwrap_or_else(|e| panic!("{e}"))
}

/// Operating point and a 3-period transient (TMAX = T/100) of `el`:
/// (node names with voltages at the operating point, v1 and v2 samples).
type Run = (Vec<(String, f64)>, Vec<(f64, f64, f64)>);

fn run(el: Elaborated, period: f64) -> Run {
    let c = el.circuit;
    let names: Vec<(String, usize)> = c
        .node_names()
        .map(|n| (n.to_string(), c.node(n).unwrap()))
        .collect();
    let (i1, i2) = (c.node("v1").unwrap(), c.node("v2").unwrap());
    let mut sys = System::new(c, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    let volts = names.iter().map(|(n, i)| (n.clone(), op.x[*i])).collect();
    let mut opts = TransientOptions::new(period / 100.0, 3.0 * period);
    opts.tmax = Some(period / 100.0);
    let mut w = Vec::new();
    transient(&mut sys, &opts, &mut |t, x| {
        w.push((t, x[i1], x[i2]));
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    (volts, w)
}

const RC: f64 = 10e3 * 96.4e-9;

fn period(wn: f64) -> f64 {
    std::f64::consts::TAU * RC / wn
}

fn assert_same(a: &Run, b: &Run, what: &str) {
    // Same circuit, same element order: the numbers agree to round-off
    // (1e-9 V allows for the last bits of parameter arithmetic such as
    // R/0.1 against 100k).
    assert_eq!(a.0.len(), b.0.len(), "{what}: node count");
    let bmap: std::collections::HashMap<_, _> = b.0.iter().cloned().collect();
    for (n, v) in &a.0 {
        let w = bmap
            .get(n)
            .unwrap_or_else(|| panic!("{what}: node {n} missing"));
        assert!(
            (v - w).abs() <= 1e-9 * (1.0 + v.abs()),
            "{what}: v({n}) {v} vs {w}"
        );
    }
    assert_eq!(a.1.len(), b.1.len(), "{what}: time points");
    for (p, q) in a.1.iter().zip(&b.1) {
        assert!(
            (p.0 - q.0).abs() <= 1e-15 && (p.1 - q.1).abs() <= 1e-9 && (p.2 - q.2).abs() <= 1e-9,
            "{what}: at t = {} generated ({}, {}) vs shipped ({}, {})",
            p.0,
            p.1,
            p.2,
            q.1,
            q.2
        );
    }
}

#[test]
fn generated_behavioural_pair_is_the_shipped_pair() {
    let spec = ChainSpec {
        n: 2,
        model: ChainModel::Behavioral,
        periods: 0,
        ..ChainSpec::default()
    };
    let t = period(1.08);
    let a = run(generated(&spec), t);
    let b = run(shipped("duffing_pair_tl082.cir"), t);
    assert_same(&a, &b, "behavioural pair");
}

#[test]
fn generated_vendor_pair_is_the_shipped_pair() {
    needs_vendor_models!();
    let spec = ChainSpec {
        n: 2,
        model: ChainModel::Vendor,
        periods: 0,
        ..ChainSpec::default()
    };
    let t = period(1.08);
    let a = run(generated(&spec), t);
    let b = run(shipped("duffing_pair_vendor.cir"), t);
    assert_same(&a, &b, "vendor pair");
}

#[test]
fn chain10_vendor_operating_point_matches_ngspice() {
    needs_vendor_models!();
    let dir = root().join("tests/data/ngspice");
    let el = load_netlist(&dir.join("chain10_vendor.cir"), &[vendor_dir()])
        .unwrap_or_else(|e| panic!("{e}"));
    let golden: Vec<(String, f64)> = std::fs::read_to_string(dir.join("chain10_vendor.op.txt"))
        .unwrap()
        .lines()
        .filter_map(|l| {
            let (k, v) = l.split_once(" = ")?;
            Some((k.trim().to_string(), v.trim().parse().ok()?))
        })
        .collect();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    let mut n = 0;
    for (name, v) in &golden {
        if name.contains('#') || name.contains('$') {
            continue; // branch currents
        }
        let i = sys
            .circuit()
            .node(name)
            .unwrap_or_else(|| panic!("ngspice node '{name}' not in Resona's circuit"));
        let err = (op.x[i] - v).abs();
        let tol = 1e-6 * v.abs() + 2e-9;
        assert!(
            err <= tol,
            "v({name}): Resona {:.12e}, ngspice {v:.12e}, error {err:.3e} > {tol:.3e}",
            op.x[i]
        );
        n += 1;
    }
    assert!(n > 1000, "only {n} node voltages compared");
}

/// V1 of the vendor pair at ω·RC = `wn`: 12 periods from the operating point
/// at TMAX = T/`steps`; amplitude at ω over the last 4.
fn vendor_pair_amplitude(wn: f64, steps: usize) -> f64 {
    vendor_pair_amplitude_with(wn, 0.1, steps, None, 12, 4)
}

/// [`vendor_pair_amplitude`] with damping `d` and the generator's
/// integration option, over `periods` periods, A1 over the last `window`.
fn vendor_pair_amplitude_with(
    wn: f64,
    d: f64,
    steps: usize,
    gear_order: Option<usize>,
    periods: usize,
    window: usize,
) -> f64 {
    let spec = ChainSpec {
        n: 2,
        d,
        model: ChainModel::Vendor,
        omega: wn,
        periods: 0,
        gear_order,
        ..ChainSpec::default()
    };
    let text = chain_netlist(&spec).unwrap();
    if let Some(k) = gear_order {
        assert!(text.contains(&format!("\n.options method=gear maxord={k}\n")));
    }
    let el = generated(&spec);
    assert_eq!(el.options.max_order(), gear_order.unwrap_or(2));
    let i1 = el.circuit.node("v1").unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let t = period(wn);
    let mut opts = TransientOptions::new(t / steps as f64, periods as f64 * t);
    opts.tmax = Some(t / steps as f64);
    let (mut ts, mut vs) = (Vec::new(), Vec::new());
    transient(&mut sys, &opts, &mut |tt, x| {
        ts.push(tt);
        vs.push(x[i1]);
        Ok(())
    })
    .unwrap_or_else(|e| panic!("ω·RC = {wn}, T/{steps}: {e}"));
    let w = std::f64::consts::TAU / t;
    fourier_amplitude(&ts, &vs, w, (periods - window) as f64 * t, window, 1).unwrap()
}

#[test]
fn vendor_pair_at_t_over_400_completes_where_ngspice_stops() {
    needs_vendor_models!();
    for wn in [1.75, 2.1] {
        let fine = vendor_pair_amplitude(wn, 400);
        let coarse = vendor_pair_amplitude(wn, 100);
        let rel = (fine - coarse).abs() / fine;
        eprintln!("ω·RC = {wn}: A1 = {fine:.6} V at T/400, {coarse:.6} V at T/100 ({rel:.2e})");
        // Both runs start from the same operating point and follow the same
        // transient; trapezoidal phase error at T/100 is (ωh)²/12 ≈ 3e-4 per
        // radian, which moves the amplitude off resonance by well under 1 %.
        assert!(fine > 0.0 && rel < 0.01, "ω·RC = {wn}: {fine} vs {coarse}");
    }
}

/// `resona gen chain --method gear --maxord 4` on the vendor pair of the
/// benchmark (d = 0.05, ω·RC = 1.08): 200 periods from the operating point,
/// A1 over the last 10. Gear-4 at TMAX = T/100 against the trapezoidal rule
/// extrapolated to h → 0 from T/200 and T/400 (Richardson, error h²). The
/// trapezoidal rule at T/100 is 1.4e-3 off that limit (measured); Gear-4 at
/// T/100 must be within 1e-4 (measured 1.3e-5, its h⁴ error: Gear-4 at
/// T/400 is 2e-7 from the limit) and at least 10× closer than the
/// trapezoidal rule.
#[test]
fn gear4_at_t_over_100_is_closer_than_the_trapezoidal_rule() {
    needs_vendor_models!();
    let wn = 1.08;
    let a = |steps, gear| vendor_pair_amplitude_with(wn, 0.05, steps, gear, 200, 10);
    let limit = (4.0 * a(400, None) - a(200, None)) / 3.0;
    let (trap, gear) = (a(100, None), a(100, Some(4)));
    let (e_trap, e_gear) = ((trap / limit - 1.0).abs(), (gear / limit - 1.0).abs());
    eprintln!(
        "A1: limit {limit:.7}, trapezoidal T/100 {trap:.7} ({e_trap:.2e}), Gear-4 T/100 {gear:.7} ({e_gear:.2e})"
    );
    assert!(e_gear < 1e-4, "Gear-4 {e_gear:.2e} from the limit");
    assert!(
        e_trap > 10.0 * e_gear,
        "trap {e_trap:.2e}, Gear-4 {e_gear:.2e}"
    );
}

/// Gear-4 on the vendor pair (d = 0.1) over 200 periods at TMAX = T/400 and
/// ω·RC = 1.75 and 2.1, where the trapezoidal rule alone (`.options
/// method=trap`) stops after 0.2–0.3 s (a fast mode of the AD633
/// macromodel that the trapezoidal rule lets grow; docs/analyses.md,
/// automatic switch): completes, with A1 within 1e-4 of the T/100
/// run (measured 2.2e-5 and 1.7e-5).
#[test]
fn gear4_vendor_pair_completes_200_periods_at_t_over_400() {
    needs_vendor_models!();
    for wn in [1.75, 2.1] {
        let fine = vendor_pair_amplitude_with(wn, 0.1, 400, Some(4), 200, 10);
        let coarse = vendor_pair_amplitude_with(wn, 0.1, 100, Some(4), 200, 10);
        let rel = (fine / coarse - 1.0).abs();
        eprintln!("ω·RC = {wn}: Gear-4 A1 {fine:.7} at T/400, {coarse:.7} at T/100 ({rel:.1e})");
        assert!(rel < 1e-4, "ω·RC = {wn}: {fine} vs {coarse}");
    }
}

/// The vendor pair (d = 0.1) at ω·RC = `wn` with `extra` appended to its
/// netlist (an `.options` line or nothing): `periods` periods from the
/// operating point at TMAX = T/`steps`. Returns A1 over the last 10 periods
/// and the run's automatic method switches, or the run's error.
fn vendor_pair_run(
    wn: f64,
    steps: usize,
    periods: usize,
    extra: &str,
) -> Result<(f64, Vec<MethodSwitch>), SimError> {
    let spec = ChainSpec {
        n: 2,
        d: 0.1,
        model: ChainModel::Vendor,
        omega: wn,
        periods: 0,
        ..ChainSpec::default()
    };
    let text = chain_netlist(&spec).unwrap();
    let text = format!(
        "{}\n{extra}\n.end\n",
        text.trim_end().trim_end_matches(".end")
    );
    let el = load_str(&text, "pair.cir", &includes()).unwrap_or_else(|e| panic!("{e}"));
    let i1 = el.circuit.node("v1").unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let t = period(wn);
    let mut opts = TransientOptions::new(t / steps as f64, periods as f64 * t);
    opts.tmax = Some(t / steps as f64);
    let (mut ts, mut vs) = (Vec::new(), Vec::new());
    let r = transient(&mut sys, &opts, &mut |tt, x| {
        ts.push(tt);
        vs.push(x[i1]);
        Ok(())
    })?;
    let w = std::f64::consts::TAU / t;
    let a1 = fourier_amplitude(&ts, &vs, w, (periods - 10) as f64 * t, 10, 1).unwrap();
    Ok((a1, r.switches))
}

/// With default options the vendor pair at ω·RC = 1.75 and 2.1 completes
/// 100 periods at TMAX = T/`steps`, switching to Gear-2 where the
/// trapezoidal rule's ringing of the AD633 common-mode loop collapses the
/// step, and its A1 agrees with Gear-4 at T/100 within 1e-3 relative (the
/// trapezoidal error at T/400 is ≈ 1e-4; Gear-4 at T/100 is within 2.2e-5 of
/// Gear-4 at T/1000, examples/bench_integration.rs). `.options method=trap`
/// is followed exactly: it stops with "timestep too small", as the
/// trapezoidal rule did before the automatic switch.
fn default_options_complete_the_vendor_pair(steps: usize) {
    for wn in [1.75, 2.1] {
        let (a1, switches) = vendor_pair_run(wn, steps, 100, "")
            .unwrap_or_else(|e| panic!("ω·RC = {wn}, T/{steps}, default options: {e}"));
        let (gear4, none) = vendor_pair_run(wn, 100, 100, ".options method=gear maxord=4").unwrap();
        assert!(none.is_empty(), "Gear-4 given explicitly must not switch");
        let rel = (a1 / gear4 - 1.0).abs();
        eprintln!(
            "ω·RC = {wn}, T/{steps}: A1 {a1:.7} (Gear-4 T/100 {gear4:.7}, {rel:.1e}), {} switches",
            switches.len()
        );
        for s in &switches {
            eprintln!("  {}", s.describe());
        }
        assert!(
            rel < 1e-3,
            "ω·RC = {wn}, T/{steps}: A1 {a1} vs Gear-4 {gear4}"
        );
        assert!(
            !switches.is_empty() && switches.len() < MAX_SWITCHES,
            "ω·RC = {wn}, T/{steps}: {} switches",
            switches.len()
        );
        for s in &switches {
            // The ringing unknown is inside a multiplier (`x1.xm1.…`).
            assert!(s.unknown.contains(".xm"), "switch at {}", s.unknown);
            assert!(s.back_at.is_some_and(|b| b > s.at), "{}", s.describe());
        }
        match vendor_pair_run(wn, steps, 100, ".options method=trap") {
            Err(SimError::TimestepTooSmall { .. }) => {}
            other => panic!("ω·RC = {wn}, T/{steps}, method=trap: {other:?}"),
        }
    }
}

#[test]
fn default_options_complete_the_vendor_pair_at_t_over_400() {
    needs_vendor_models!();
    default_options_complete_the_vendor_pair(400);
}

#[test]
#[ignore = "about a minute in release: 100 periods at T/1000, twice"]
fn default_options_complete_the_vendor_pair_at_t_over_1000() {
    needs_vendor_models!();
    default_options_complete_the_vendor_pair(1000);
}

/// On the ideal pair (no fast modes) the automatic switch never fires, so
/// the default options give exactly the trapezoidal rule's waveform, point
/// for point.
#[test]
fn default_options_are_the_trapezoidal_rule_on_the_ideal_pair() {
    let run = |extra: &str| {
        let text = std::fs::read_to_string(root().join("netlists/duffing_pair.cir")).unwrap();
        let text = format!(
            "{}\n{extra}\n.end\n",
            text.trim_end().trim_end_matches(".end")
        );
        let el = load_str(&text, "pair.cir", &includes()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(el.options.auto_switch, extra.is_empty());
        let i1 = el.circuit.node("v1").unwrap();
        let mut sys = System::new(el.circuit, el.options).unwrap();
        let t = period(1.08);
        let mut opts = TransientOptions::new(t / 100.0, 20.0 * t);
        opts.tmax = Some(t / 100.0);
        let mut w = Vec::new();
        let r = transient(&mut sys, &opts, &mut |tt, x| {
            w.push((tt, x[i1]));
            Ok(())
        })
        .unwrap();
        (w, r.switches)
    };
    let (auto, switches) = run("");
    let (trap, _) = run(".options method=trap");
    assert!(switches.is_empty(), "{switches:?}");
    assert!(auto.len() > 2000);
    assert_eq!(auto, trap);
}
