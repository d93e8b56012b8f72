//! The expression language of B sources and element values against tests/decks/expr: the
//! ngspice-39 goldens where ngspice runs the deck, the closed forms stated in each deck, and
//! LTspice's meaning where ngspice 39 lacks the function or operator. Each tolerance is
//! stated, with its reason, where it is used.

use crate::common;

use resona::run::{AnalysisResult, CsvOutput, RunOptions, run_deck};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::PathBuf;

fn deck(case: &str) -> PathBuf {
    common::root().join(format!("tests/decks/expr/{case}.cir"))
}

/// Runs `case` and returns its CSV (.dc or .tran) as columns by lowercase name.
fn run_csv(case: &str) -> HashMap<String, Vec<f64>> {
    let dir = std::env::temp_dir().join(format!("resona-expr-{}-{case}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("out.csv");
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        ..RunOptions::default()
    };
    run_deck(&deck(case), opts, &mut ()).unwrap_or_else(|e| panic!("{case}: {e}"));
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let header: Vec<String> = r
        .headers()
        .unwrap()
        .iter()
        .map(|h| h.to_lowercase())
        .collect();
    let mut cols: HashMap<String, Vec<f64>> = HashMap::new();
    for rec in r.records() {
        for (h, v) in header.iter().zip(rec.unwrap().iter()) {
            cols.entry(h.clone()).or_default().push(v.parse().unwrap());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    cols
}

/// Runs `case`'s `.op` and returns its values by lowercase vector name.
fn run_op(case: &str) -> HashMap<String, f64> {
    let report = run_deck(&deck(case), RunOptions::default(), &mut ())
        .unwrap_or_else(|e| panic!("{case}: {e}"));
    let AnalysisResult::Op(op) = &report.results[0] else {
        panic!("{case}: not an operating point");
    };
    op.values.iter().cloned().collect()
}

/// A `pr` golden: lines `name = value`.
fn golden_op(case: &str) -> Vec<(String, f64)> {
    let text = std::fs::read_to_string(deck(case).with_extension("txt")).unwrap();
    (text.lines())
        .filter_map(|l| l.split_once('='))
        .map(|(n, v)| (n.trim().to_lowercase(), v.trim().parse().unwrap()))
        .collect()
}

/// A `wr` golden as columns by lowercase name.
fn golden_table(case: &str) -> HashMap<String, Vec<f64>> {
    let (h, rows) = common::read_table(&deck(case).with_extension("txt"));
    (h.iter().enumerate())
        .map(|(k, n)| (n.to_lowercase(), rows.iter().map(|r| r[k]).collect()))
        .collect()
}

/// Linear interpolation of (t, y) at `at`.
fn interp(t: &[f64], y: &[f64], at: f64) -> f64 {
    let k = t.partition_point(|&x| x < at).clamp(1, t.len() - 1);
    let (t0, t1) = (t[k - 1], t[k]);
    if t1 == t0 {
        return y[k];
    }
    y[k - 1] + (y[k] - y[k - 1]) * (at - t0) / (t1 - t0)
}

/// Every B-source function of ngspice over x = −2.01 … 2.01 against ngspice's `.dc`: equal
/// to 1e-12 relative (the deck's reltol = 1e-12 and abstol = 1e-18 make each output f(x) to
/// round-off in both simulators). The one deliberate difference: for a negative base, ngspice
/// 39 computes x^3, x**3 and pow(x, 3) as |x|^3; Resona computes x³ (as LTspice, PSpice and
/// arithmetic), which is checked against x³ itself, and agrees with ngspice for x ≥ 0.
#[test]
fn bfunc_dc_matches_ngspice() {
    let ours = run_csv("bfunc_dc");
    let gold = golden_table("bfunc_dc");
    let x = &gold["v-sweep"];
    assert_eq!(ours["v-sweep"].len(), x.len());
    for (a, b) in ours["v-sweep"].iter().zip(x) {
        assert!((a - b).abs() < 1e-12, "sweep points differ: {a} vs {b}");
    }
    let mut checked = 0;
    for k in 1..=28 {
        let name = format!("v(o{k:02})");
        let (got, want) = (&ours[&name], &gold[&name]);
        for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
            let want = if matches!(k, 25..=27) && x[i] < 0.0 {
                x[i].powi(3)
            } else {
                w
            };
            let tol = 1e-12 * want.abs().max(1.0);
            assert!(
                (g - want).abs() <= tol,
                "{name} at x = {}: {g} vs {want}",
                x[i]
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 28 * x.len());
}

/// ngspice's conventions at the functions' edges (.op): u(0) = 0.5, u2(0) = 0, nint's ties to
/// even, pwl's linear extension beyond its end points, eq0/ge0/le0 at 0, pwr of a negative
/// base: equal to ngspice's 16 digits to 1e-12.
#[test]
fn bfunc_edges_match_ngspice() {
    let ours = run_op("bfunc_edges");
    let gold = golden_op("bfunc_edges");
    assert_eq!(gold.len(), 12);
    for (name, want) in gold {
        let got = ours[&name];
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{name}: {got} vs {want}"
        );
    }
}

/// LTspice's Boolean `~ & |` (true above 0.5) with a = 1 V, b = 0 V: o1 = ~a = 0,
/// o2 = a & b = 0, o3 = a | b = 1, o4 = ~b = 1, exactly (ngspice 39 has no such operators:
/// tests/decks/expr/logic_ops.out).
#[test]
fn ltspice_logic_operators() {
    let v = run_op("logic_ops");
    for (name, want) in [
        ("v(o1)", 0.0),
        ("v(o2)", 0.0),
        ("v(o3)", 1.0),
        ("v(o4)", 1.0),
    ] {
        assert_eq!(v[name], want, "{name}");
    }
}

/// The functions ngspice 39 lacks (atan2, table, hypot, int, idt), with LTspice's meaning, at
/// x = 0.5, y = −1: the closed forms to 1e-12; idt over an operating point is 0.
#[test]
fn ltspice_functions_closed_forms() {
    let v = run_op("ltspice_functions");
    let want = [
        ("v(o1)", (-1.0f64).atan2(0.5)),
        ("v(o2)", 5.0),
        ("v(o3)", 0.2),
        ("v(o4)", 0.5f64.hypot(-1.0)),
        ("v(o5)", -1.0),
        ("v(o6)", 0.0),
    ];
    for (name, w) in want {
        assert!((v[name] - w).abs() <= 1e-12, "{name}: {} vs {w}", v[name]);
    }
}

/// `ddt` and `time` in a transient. Resona's ddt(g) is the derivative the integration formula
/// gives for the state g (as for a capacitor's charge), so its error is the formula's
/// truncation error; ngspice 39's is the backward difference of the two previous points,
/// late by about 1.5 steps. Checked against the closed forms:
/// - o1 = ddt(sin(2π·1k·t)) within 0.2 % of its peak 2π·1k (the step is ≤ 2 µs, ω·h ≤ 0.013,
///   and a second-order formula's relative error is about (ω·h)²/12 ≈ 1.4e-5; the bound leaves
///   room for the first steps, which are first order), and closer than ngspice's own o1;
/// - o2 = time exactly; o3 = 0.5·(1 − e^(−t/0.2 ms)) to 1e-12;
/// - o4 = ddt of the RC node, e^(−t/τ)/τ with τ = 0.1 ms, within 1 % of its peak 1e4 V/s
///   after the 1 ns edge has passed (t ≥ 20 µs).
#[test]
fn ddt_and_time_in_a_transient() {
    let c = run_csv("ddt_time");
    let gold = golden_table("ddt_time");
    let t = &c["time"];
    let w = 2.0 * PI * 1e3;
    let mut err_ours: f64 = 0.0;
    for (k, &tk) in t.iter().enumerate() {
        assert_eq!(c["v(o2)"][k], tk, "time at step {k}");
        let o3 = 0.5 * (1.0 - (-tk / 0.2e-3).exp());
        assert!((c["v(o3)"][k] - o3).abs() <= 1e-12, "o3 at {tk}");
        if tk > 10e-6 {
            err_ours = err_ours.max((c["v(o1)"][k] - w * (w * tk).cos()).abs());
        }
        if tk >= 20e-6 {
            let want = (-tk / 1e-4).exp() / 1e-4;
            assert!(
                (c["v(o4)"][k] - want).abs() <= 0.01 * 1e4,
                "o4 at {tk}: {} vs {want}",
                c["v(o4)"][k]
            );
        }
    }
    let mut err_ngspice: f64 = 0.0;
    for (k, &tk) in gold["time"].iter().enumerate() {
        if tk > 10e-6 {
            err_ngspice = err_ngspice.max((gold["v(o1)"][k] - w * (w * tk).cos()).abs());
        }
    }
    assert!(err_ours <= 2e-3 * w, "ddt error {err_ours} of peak {w}");
    assert!(
        err_ours < err_ngspice,
        "ddt error {err_ours} not below ngspice's {err_ngspice}"
    );
}

/// R and C values that are expressions of node voltages become nonlinear elements, as in
/// ngspice: v(b) of the nonlinear divider equal to ngspice's to 1e-12 (an operating point
/// solved to round-off in both), and the charging of C(v) = 1 µF·(1 + 0.5 v) within
/// 1e-5·|v| + 1 µV of ngspice's at its time points. The relative part: both integrate with
/// reltol = 1e-6. The absolute part: Resona's first step, across the 1 ns ramp of the 1 mA
/// source, is backward Euler, which puts i·h/2 = 0.5 pC too much on C (0.5 µV, measured
/// against a fine RK4 solution), and that charge stays; the same holds for a linear capacitor.
#[test]
fn nonlinear_r_and_c_match_ngspice() {
    let c = run_csv("nonlinear_rc");
    let gold = golden_table("nonlinear_rc");
    for &vb in &c["v(b)"] {
        assert!((vb - gold["v(b)"][0]).abs() <= 1e-12, "v(b) = {vb}");
    }
    let mut worst: f64 = 0.0;
    for (k, &tk) in gold["time"].iter().enumerate() {
        if tk < 10e-6 {
            continue;
        }
        let ours = interp(&c["time"], &c["v(c)"], tk);
        let want = gold["v(c)"][k];
        worst = worst.max((ours - want).abs() / (1e-5 * want.abs() + 1e-6));
    }
    assert!(
        worst <= 1.0,
        "v(c) differs from ngspice by {worst} of the bound"
    );
}

/// Subcircuit parameters: defaults, instance overrides given as numbers, `{…}` and `'…'`
/// expressions of global parameters, nested overrides, and the micro sign (U+00B5) as a
/// prefix: equal to ngspice's values to 1e-12 relative.
#[test]
fn subcircuit_parameters_match_ngspice() {
    let ours = run_op("params");
    let gold = golden_op("params");
    assert_eq!(gold.len(), 5);
    for (name, want) in gold {
        let got = ours[&name];
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{name}: {got} vs {want}"
        );
    }
}

/// A `.func`-free deck whose expression calls `ddt` in a parameter is an error naming it.
#[test]
fn ddt_in_a_parameter_is_an_error() {
    let dir = std::env::temp_dir().join(format!("resona-expr-{}-ddt-param", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bad.cir");
    std::fs::write(&p, "t\nV1 a 0 1\nR1 a 0 {ddt(2)}\n.op\n.end\n").unwrap();
    let e = run_deck(&p, RunOptions::default(), &mut ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ddt") && e.contains("r1") && e.contains(":3:"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `temper` at a fixed temperature (`.temp 50`): in a B source and in a resistor's value,
/// 1k·(1 + 0.004·(50 − 27)) carrying 1 mA, to 1e-12.
#[test]
fn temper_at_a_fixed_temperature() {
    let dir = std::env::temp_dir().join(format!("resona-expr-{}-temper", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("temper.cir");
    std::fs::write(
        &p,
        "t\nB1 o1 0 V=temper\nIT 0 t DC 1m\nRT t 0 R={1k*(1 + 0.004*(temper - 27))}\nRO o1 0 1k\n.temp 50\n.op\n.end\n",
    )
    .unwrap();
    let report = run_deck(&p, RunOptions::default(), &mut ()).unwrap();
    let AnalysisResult::Op(op) = &report.results[0] else {
        panic!("not an operating point");
    };
    let v: HashMap<String, f64> = op.values.iter().cloned().collect();
    assert!(
        (v["v(o1)"] - 50.0).abs() <= 1e-12,
        "temper = {}",
        v["v(o1)"]
    );
    assert!(
        (v["v(t)"] - (1.0 + 0.004 * 23.0)).abs() <= 1e-12,
        "v(t) = {}",
        v["v(t)"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `temper` over a `.dc TEMP` sweep (−40 … 125 °C), in a B source and in a resistor's value
/// (the deck is elaborated at each temperature): ngspice's o1 = T and v(t) = 1 + 0.004·(T − 27)
/// to 1e-12 (both are the closed form to round-off).
#[test]
fn temper_over_a_temperature_sweep_matches_ngspice() {
    let ours = run_csv("temper");
    let gold = golden_table("temper");
    assert_eq!(ours["temp-sweep"].len(), gold["temp-sweep"].len());
    for name in ["temp-sweep", "v(o1)", "v(t)"] {
        for (a, b) in ours[name].iter().zip(&gold[name]) {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                "{name}: {a} vs {b}"
            );
        }
    }
}

/// A nonlinear R or C (a value of node voltages) applies `m=` only: its other instance
/// parameters, its model and `ic=` are warnings naming the element, not dropped in silence.
#[test]
fn nonlinear_passive_parameters_are_warned() {
    let dir = std::env::temp_dir().join(format!("resona-expr-{}-nlwarn", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("deck.cir");
    std::fs::write(
        &p,
        "t\nV1 a 0 2\nR1 a b R='1k*(1 + v(a,b)^2)' tc1=0.01\nR2 b 0 1k\nC1 b 0 C='1n*(1 + v(b))' ic=1\n.op\n.end\n",
    )
    .unwrap();
    let out = common::resona().arg("run").arg(&p).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("deck.cir:3") && err.contains("resistor 'r1': parameter 'tc1' ignored"),
        "{err}"
    );
    assert!(
        err.contains("deck.cir:5") && err.contains("capacitor 'c1': parameter 'ic' ignored"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
