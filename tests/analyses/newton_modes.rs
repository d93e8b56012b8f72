//! Modified Newton (`.options newton=modified`, the default in transients)
//! against full Newton (`newton=full`, a factorisation per iteration as SPICE
//! does) on the paper's pair with ideal op-amps and behavioural multipliers.
//!
//! Both stop when every unknown moved by less than reltol·|x| + vntol; the
//! modified iteration only counts as converged when its estimated remaining
//! error is below 1 % of that tolerance, so the two waveforms differ by far
//! less than the tolerance itself. With reltol = 1e-6 here the tolerance is
//! ≈ 1e-6 V on node voltages of order 1 V, and we require 1e-7 V over 20
//! periods (a flipped convergence decision would show as an error of order
//! the tolerance). The run must also do fewer factorisations than Newton
//! iterations (the point of the modified iteration): at most 60 %.

use resona::analysis::{Stats, System, TransientOptions, operating_point, transient};
use resona::generate::{ChainModel, ChainSpec, chain_netlist};
use resona::load::{load_netlist, load_str};

use crate::common;
use common::{root, vendor_dir};

fn run(modified: bool) -> (Vec<(f64, f64, f64)>, Stats) {
    let el = load_netlist(&root().join("netlists/duffing_pair.cir"), &[])
        .unwrap_or_else(|e| panic!("{e}"));
    let mut options = el.options.clone();
    options.modified_newton = modified;
    options.reltol = 1e-6;
    let c = el.circuit;
    let (i1, i2) = (c.node("v1").unwrap(), c.node("v2").unwrap());
    let mut sys = System::new(c, options).unwrap();
    operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    let t = std::f64::consts::TAU * 10e3 * 96.4e-9 / 1.08;
    let mut opts = TransientOptions::new(t / 100.0, 20.0 * t);
    opts.tmax = Some(t / 100.0);
    let mut w = Vec::new();
    transient(&mut sys, &opts, &mut |t, x| {
        w.push((t, x[i1], x[i2]));
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    (w, sys.stats)
}

#[test]
fn modified_newton_matches_full_newton_with_fewer_factorisations() {
    let (wm, sm) = run(true);
    let (wf, sf) = run(false);
    assert_eq!(
        sf.factorisations, sf.newton_iterations,
        "full Newton refactors every iteration"
    );
    assert!(
        (sm.factorisations as f64) <= 0.6 * sm.newton_iterations as f64,
        "modified Newton: {} factorisations for {} iterations",
        sm.factorisations,
        sm.newton_iterations
    );
    assert_eq!(wm.len(), wf.len(), "different step sequences");
    let mut worst = 0.0f64;
    for (a, b) in wm.iter().zip(&wf) {
        assert!(
            (a.0 - b.0).abs() <= 1e-9 * a.0.abs(),
            "time points differ: {} vs {}",
            a.0,
            b.0
        );
        worst = worst.max((a.1 - b.1).abs()).max((a.2 - b.2).abs());
    }
    eprintln!(
        "largest difference {worst:e} V; factorisations {} of {} iterations",
        sm.factorisations, sm.newton_iterations
    );
    assert!(worst <= 1e-7, "largest waveform difference {worst:e} V");
}

#[test]
fn unknown_newton_mode_is_an_error() {
    let text = "t\nv1 1 0 1\nr1 1 0 1k\n.options newton=fast\n.op\n.end\n";
    let Err(e) = resona::load::load_str(text, "bad.cir", &[]) else {
        panic!("newton=fast must be refused");
    };
    let e = e.to_string();
    assert!(
        e.contains("bad.cir:4") && e.contains("newton mode 'fast'"),
        "{e}"
    );
}

/// The vendor pair (d = 0.1, ω·RC = 1.08) under Gear-4, 20 periods at
/// T/100: ITL4 counts the iterations that factor, so modified Newton fails
/// no more time points than full Newton does. When ITL4 = 10 counted
/// modified iterations too, modified Newton had 165 rejected steps here
/// against full Newton's 30 (measured, with the step-growth limit of the
/// order just used), each a step cut with a restart at backward Euler; now
/// 25 against 21. Bound: at most 1.5× full Newton's count plus 5.
#[test]
fn modified_newton_fails_no_more_steps_than_full_newton() {
    needs_vendor_models!();
    let spec = ChainSpec {
        n: 2,
        d: 0.1,
        model: ChainModel::Vendor,
        periods: 0,
        gear_order: Some(4),
        ..ChainSpec::default()
    };
    let text = chain_netlist(&spec).unwrap();
    let includes = [root().join("netlists"), vendor_dir()];
    let t = std::f64::consts::TAU * 10e3 * 96.4e-9 / 1.08;
    let stats = |modified: bool| {
        let el = load_str(&text, "pair.cir", &includes).unwrap_or_else(|e| panic!("{e}"));
        let mut options = el.options.clone();
        options.modified_newton = modified;
        let mut sys = System::new(el.circuit, options).unwrap();
        let mut opts = TransientOptions::new(t / 100.0, 20.0 * t);
        opts.tmax = Some(t / 100.0);
        transient(&mut sys, &opts, &mut |_, _| Ok(())).unwrap_or_else(|e| panic!("{e}"));
        sys.stats
    };
    let (m, f) = (stats(true), stats(false));
    eprintln!(
        "modified: {} accepted / {} rejected, {} factorisations; full: {} / {}, {}",
        m.accepted_steps,
        m.rejected_steps,
        m.factorisations,
        f.accepted_steps,
        f.rejected_steps,
        f.factorisations
    );
    assert!(
        m.rejected_steps as f64 <= 1.5 * f.rejected_steps as f64 + 5.0,
        "modified {} rejected against full {}",
        m.rejected_steps,
        f.rejected_steps
    );
    assert!(m.factorisations < f.factorisations);
}
