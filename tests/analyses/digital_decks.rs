//! PSpice's analog gate forms of E and G sources (tests/decks/digital): `AND(n)`,
//! `NAND(n)`, `OR(n)`, `NOR(n)` with a table, against the ngspice-39 golden and the closed
//! forms of tests/decks/README.md; and the errors of the forms Resona does not read.

use crate::common;

use resona::run::{AnalysisResult, CsvOutput, RunOptions, run_deck};
use std::path::PathBuf;

fn deck(case: &str) -> PathBuf {
    common::root().join("tests/decks/digital").join(case)
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-digital-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `.dc VA -1 2 0.05` of gates_e.cir (the deck's five gates) against ngspice at 1e-9 V
/// (README; the outputs are piecewise-linear functions of exact source values, so both
/// simulators give them to round-off: measured 0).
#[test]
fn gates_e_match_ngspice() {
    let (gh, grows) = common::read_table(&deck("gates_e.txt"));
    let dir = scratch("gates-e");
    let text = std::fs::read_to_string(deck("gates_e.cir"))
        .unwrap()
        .replace(".end", ".print dc v(o1) v(o2) v(o3) v(o4) v(o5)\n.end");
    let netlist = dir.join("deck.cir");
    std::fs::write(&netlist, text).unwrap();
    let csv = dir.join("out.csv");
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        ..RunOptions::default()
    };
    run_deck(&netlist, opts, &mut ()).unwrap();
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows: Vec<Vec<f64>> = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(rows.len(), grows.len(), "sweep points");
    let mut worst = 0.0f64;
    for (row, want) in rows.iter().zip(&grows) {
        assert!((row[0] - want[0]).abs() < 1e-12);
        for (k, name) in gh.iter().enumerate().skip(1) {
            let j = header.iter().position(|h| h == name).unwrap();
            let e = (row[j] - want[k]).abs();
            worst = worst.max(e);
            assert!(
                e <= 1e-9,
                "{name} at VA = {}: {} vs ngspice {}",
                row[0],
                row[j],
                want[k]
            );
        }
    }
    eprintln!("gates_e: worst {worst:e} V");
}

/// The operating point of a deck: v(o).
fn v_o(case: &str) -> f64 {
    let report = run_deck(&deck(case), RunOptions::default(), &mut ()).unwrap();
    let AnalysisResult::Op(op) = &report.results[0] else {
        panic!("{:?}", report.results[0]);
    };
    op.values.iter().find(|(n, _)| n == "v(o)").unwrap().1
}

/// `G1 0 o AND(2) a 0 b 0 (0,0) (1,1m)` into 1k at a = 0.8, b = 0.3: the current is
/// table(min) = table(0.3) = 0.3 mA, so v(o) = 0.3 V (1e-12: a linear solve). The deck's
/// comment and the README say 1.5 V, which is 1k·table(0.3) with the E decks' (1,5) end
/// point, not this deck's (1,1m). ngspice 39 refuses the G form (the golden .out).
#[test]
fn gate_g_is_a_current_table() {
    let out = std::fs::read_to_string(deck("gates_g.out")).unwrap();
    assert!(out.contains("Bad real value"), "{out}");
    let v = v_o("gates_g.cir");
    assert!((v - 0.3).abs() < 1e-12, "v(o) = {v}");
}

/// A three-point table (ngspice 39 takes two points only, the golden .out): min(0.8, 0.6)
/// = 0.6 between (0.4,1) and (0.8,3) gives 2 V (1e-12).
#[test]
fn gate_tables_take_any_number_of_points() {
    let out = std::fs::read_to_string(deck("gates_table.out")).unwrap();
    assert!(out.contains("not the same size"), "{out}");
    let v = v_o("gates_table.cir");
    assert!((v - 2.0).abs() < 1e-12, "v(o) = {v}");
}

/// Gate forms Resona does not read, or gates written wrong: a non-zero exit naming the
/// file, line and form, never the old "unexpected ')'".
#[test]
fn unsupported_or_malformed_gates_are_errors_naming_the_form() {
    let head = "gates\nVA a 0 DC 0.8\nVB b 0 DC 0.3\nR1 o 0 1k\n";
    let cases: [(&str, &str, &[&str]); 5] = [
        (
            "xor",
            "E1 o 0 XOR(2) a 0 b 0 (0,0) (1,5)",
            &["deck.cir:5", "XOR(n) is not supported"],
        ),
        (
            "xnor",
            "G1 0 o XNOR(2) a 0 b 0 (0,0) (1,1m)",
            &["deck.cir:5", "XNOR(n) is not supported"],
        ),
        (
            "no_table",
            "E1 o 0 AND(2) a 0 b 0",
            &["deck.cir:5", "AND(2) needs a table"],
        ),
        (
            "one_point",
            "E1 o 0 OR(2) a 0 b 0 (0,0)",
            &["deck.cir:5", "OR(2) needs a table"],
        ),
        (
            "bad_count",
            "E1 o 0 NAND(x) a 0 b 0 (0,0) (1,5)",
            &["deck.cir:5", "bad NAND input count 'x'"],
        ),
    ];
    for (tag, line, wants) in cases {
        let dir = scratch(tag);
        let netlist = dir.join("deck.cir");
        std::fs::write(&netlist, format!("{head}{line}\n.op\n.end\n")).unwrap();
        let out = common::resona().arg("run").arg(&netlist).output().unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{tag} ran: {err}");
        for w in wants {
            assert!(err.contains(w), "{tag}: no '{w}' in {err}");
        }
        assert!(!err.contains("unexpected ')'"), "{tag}: {err}");
    }
}
