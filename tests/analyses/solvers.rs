//! The two sparse LU back ends (`.options solver=refactor`, the default, and
//! `solver=faer`) give the same answers.
//!
//! Both solve every Newton system to round-off (iterative refinement), so
//! the Newton iterates — and the accepted time steps — coincide up to
//! round-off amplified through the run: we require 1e-9 V on node voltages
//! of order 1 V (a flipped convergence or step decision would show as a
//! difference of order reltol·V = 1e-4 V and fail). Step sizes come from
//! truncation-error estimates, so time points may differ in the last bits:
//! 1e-7 relative (measured 1e-9 a few steps in).

use resona::analysis::{SolverKind, System, TransientOptions, operating_point, transient};
use resona::load::load_netlist;

use crate::common;
use common::root;

/// Operating point (all unknowns) and samples of v(v1), v(v2) over `periods`
/// drive periods at TMAX = T/100, with the given solver.
fn run(netlist: &str, solver: SolverKind, periods: f64) -> (Vec<f64>, Vec<(f64, f64, f64)>) {
    let el = load_netlist(
        &root().join("netlists").join(netlist),
        &[Some(root().join("netlists")), common::vendor_models()]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut options = el.options.clone();
    options.solver = solver;
    let c = el.circuit;
    let (i1, i2) = (c.node("v1").unwrap(), c.node("v2").unwrap());
    let mut sys = System::new(c, options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    let t = std::f64::consts::TAU * 10e3 * 96.4e-9 / 1.08;
    let mut opts = TransientOptions::new(t / 100.0, periods * t);
    opts.tmax = Some(t / 100.0);
    let mut w = Vec::new();
    transient(&mut sys, &opts, &mut |t, x| {
        w.push((t, x[i1], x[i2]));
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    (op.x, w)
}

fn assert_same(netlist: &str, periods: f64) {
    let (op_a, wa) = run(netlist, SolverKind::Refactor, periods);
    let (op_b, wb) = run(netlist, SolverKind::Faer, periods);
    for (k, (a, b)) in op_a.iter().zip(&op_b).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * (1.0 + a.abs()),
            "{netlist}: operating point unknown {k}: refactor {a} vs faer {b}"
        );
    }
    assert_eq!(wa.len(), wb.len(), "{netlist}: different step sequences");
    for (a, b) in wa.iter().zip(&wb) {
        assert!(
            (a.0 - b.0).abs() <= 1e-7 * a.0.abs()
                && (a.1 - b.1).abs() <= 1e-9
                && (a.2 - b.2).abs() <= 1e-9,
            "{netlist}: at t = {} (faer {}): refactor ({}, {}) vs faer ({}, {})",
            a.0,
            b.0,
            a.1,
            a.2,
            b.1,
            b.2
        );
    }
}

#[test]
fn ideal_pair_same_with_both_solvers() {
    assert_same("duffing_pair.cir", 5.0);
}

#[test]
fn vendor_pair_same_with_both_solvers() {
    needs_vendor_models!();
    assert_same("duffing_pair_vendor.cir", 1.0);
}
