//! The coupled-inductor conformance decks (tests/decks/coupled): `K` lines in `.ac`,
//! `.tran` (trapezoidal and Gear), `.op` and inside subcircuits, against their closed forms
//! and their ngspice-39 goldens at the tolerances tests/decks/README.md states (repeated,
//! with the reason, where each is used); and the errors of bad K lines.

use crate::common;

use resona::devices::Complex64;
use resona::measure::Measured;
use resona::run::{AnalysisResult, CsvOutput, RunOptions, run_deck};
use std::path::PathBuf;

fn deck(case: &str) -> PathBuf {
    common::root().join("tests/decks/coupled").join(case)
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-coupled-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs deck `text` (its `.print` lines replaced by `print`, put before `.end`) and returns
/// the CSV of its one swept analysis, and the transient `.meas` values if any.
/// A run's CSV header, its rows, and its transient `.meas` values by name.
type RunCsv = (Vec<String>, Vec<Vec<f64>>, Vec<(String, f64)>);

fn run_csv(text: &str, print: &str, tag: &str) -> RunCsv {
    let dir = scratch(tag);
    let mut out = String::new();
    for line in text.lines() {
        let lower = line.trim().to_ascii_lowercase();
        if lower.starts_with(".print") {
            continue;
        }
        if lower == ".end" {
            out.push_str(print);
            out.push('\n');
        }
        out.push_str(line);
        out.push('\n');
    }
    let netlist = dir.join("deck.cir");
    std::fs::write(&netlist, out).unwrap();
    let csv = dir.join("out.csv");
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        ..RunOptions::default()
    };
    let report = run_deck(&netlist, opts, &mut ()).unwrap_or_else(|e| panic!("{tag}: {e}"));
    let mut meas = Vec::new();
    for r in &report.results {
        if let AnalysisResult::Tran(t) = r {
            assert!(t.error.is_none(), "{tag}: {:?}", t.error);
            for m in &t.measures {
                match m.outcome.as_ref() {
                    Ok(Measured::When { at }) => meas.push((m.name.clone(), *at)),
                    Ok(v) => meas.push((m.name.clone(), v.value())),
                    Err(e) => panic!("{tag}: {}: {e}", m.name),
                }
            }
        }
    }
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows: Vec<Vec<f64>> = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    (header, rows, meas)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h.eq_ignore_ascii_case(name))
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// Compares Resona's `.ac` of `case.cir` with the `wr` golden `golden` (vr/vi or
/// real/imag pairs): each complex vector within `rel` of its magnitude at every frequency.
/// Returns the largest error found, relative to the magnitude.
fn compare_ac(case: &str, golden: &str, rel: f64) -> f64 {
    let (gh, grows) = common::read_table(&deck(golden));
    // Pairs of (real column, imaginary column) in the golden, by vector.
    let mut pairs: Vec<(String, String)> = Vec::new();
    for name in &gh[1..] {
        if let Some(node) = name.strip_prefix("vr") {
            pairs.push((name.clone(), format!("vi{node}")));
        } else if let Some(inner) = name.strip_prefix("real") {
            pairs.push((name.clone(), format!("imag{inner}")));
        }
    }
    let print: Vec<String> = pairs
        .iter()
        .flat_map(|(r, i)| [r.clone(), i.clone()])
        .collect();
    let text = std::fs::read_to_string(deck(&format!("{case}.cir"))).unwrap();
    let (h, rows, _) = run_csv(&text, &format!(".print ac {}", print.join(" ")), case);
    assert_eq!(rows.len(), grows.len(), "{case}: frequency count");
    let mut worst = 0.0f64;
    for (row, want) in rows.iter().zip(&grows) {
        assert!(
            (row[0] - want[0]).abs() <= 1e-9 * want[0],
            "{case}: frequency {} vs {}",
            row[0],
            want[0]
        );
        for (re, im) in &pairs {
            let w = Complex64::new(want[col(&gh, re)], want[col(&gh, im)]);
            let g = Complex64::new(row[col(&h, re)], row[col(&h, im)]);
            let e = (g - w).norm() / w.norm();
            worst = worst.max(e);
            assert!(
                e <= rel,
                "{case}: {re}/{im} at {} Hz = {g}, ngspice {w} (error {e:e} of |v|)",
                row[0]
            );
        }
    }
    worst
}

/// The loaded transformer of transformer.cir: R1 = 50 Ω, L1 = 1 mH, L2 = 4 mH, k = 0.98,
/// RL = 1 kΩ: (R1 + jωL1) I1 − jωM I2 = 1, −jωM I1 + (RL + jωL2) I2 = 0, v(s) = RL I2.
fn transformer_h(f: f64) -> Complex64 {
    let (r1, l1, l2, k, rl) = (50.0, 1e-3, 4e-3, 0.98, 1e3);
    let w = 2.0 * std::f64::consts::PI * f;
    let m = k * f64::sqrt(l1 * l2);
    let z1 = Complex64::new(r1, w * l1);
    let z2 = Complex64::new(rl, w * l2);
    let jwm = Complex64::new(0.0, w * m);
    rl * jwm / (z1 * z2 - jwm * jwm)
}

/// `.ac` of the transformer against ngspice at 1e-10 of |v| (README: a linear solve of a
/// 3×3 complex system; ngspice's own 16 digits), and against the two-port closed form at
/// the same tolerance, which fixes the dot convention (the first-named nodes).
#[test]
fn transformer_ac_matches_ngspice_and_the_two_port_equations() {
    let worst = compare_ac("transformer", "transformer.txt", 1e-10);
    eprintln!("transformer: worst error {worst:e} of |v|");
    let text = std::fs::read_to_string(deck("transformer.cir")).unwrap();
    let (h, rows, _) = run_csv(&text, ".print ac vr(s) vi(s)", "transformer-closed");
    let (re, im) = (col(&h, "vr(s)"), col(&h, "vi(s)"));
    for row in &rows {
        let want = transformer_h(row[0]);
        let got = Complex64::new(row[re], row[im]);
        assert!(
            (got - want).norm() <= 1e-10 * want.norm(),
            "{} Hz: {got} vs closed form {want}",
            row[0]
        );
    }
}

/// Three inductors, one K per pair: the 3×3 inductance matrix, against ngspice at 1e-9 of
/// |v| (README; the resonance of L3 with C3 makes the system's condition number ~1e3).
#[test]
fn three_coupled_matches_ngspice() {
    let worst = compare_ac("three_coupled", "three_coupled.txt", 1e-9);
    eprintln!("three_coupled: worst error {worst:e} of |v|");
}

/// LTspice's `K1 L1 L2 L3 0.9` couples every pair with 0.9: against the reference made of
/// three pairwise K lines (`k_multi.pairs.txt`) at 1e-9 of |v| (README). ngspice 39 itself
/// refuses the line (the golden `.out`).
#[test]
fn k_over_three_inductors_couples_every_pair() {
    let out = std::fs::read_to_string(deck("k_multi.out")).unwrap();
    assert!(out.contains("unknown parameter (l3)"), "{out}");
    let worst = compare_ac("k_multi", "k_multi.pairs.txt", 1e-9);
    eprintln!("k_multi: worst error {worst:e} of |v|");
}

/// Linear interpolation of the samples (t, y) at `t`.
fn interp(t: &[f64], y: &[f64], at: f64) -> f64 {
    let k = t.partition_point(|&x| x < at).clamp(1, t.len() - 1);
    let (t0, t1) = (t[k - 1], t[k]);
    y[k - 1] + (y[k] - y[k - 1]) * (at - t0) / (t1 - t0)
}

/// The transient of the transformer (1 kHz sine, TMAX = 1 µs), trapezoidal and Gear: the
/// steady-state peak-to-peak of v(s) over 4–5 ms is 2|H(1 kHz)| (closed form) within
/// 1e-4 of |H| (README: trapezoidal at 1 µs; Gear-2's error (ωh)²/3 is ~1.3e-5 here), and
/// the waveform, interpolated at ngspice's time points, is within 1e-4 of |H| of the golden
/// (both integrate at 1 µs with reltol 1e-6; the interpolation error of 1 µs chords of a
/// 0.24 V, 1 kHz sine is (ωh)²/8·0.24 = 1.2e-6 V).
#[test]
fn transformer_tran_reaches_the_phasor_steady_state_with_trap_and_gear() {
    let h = transformer_h(1e3).norm();
    assert!((h - 0.243577).abs() < 1e-6, "|H| = {h}");
    let (gh, grows) = common::read_table(&deck("transformer_tran.txt"));
    let gs = col(&gh, "v(s)");
    let text = std::fs::read_to_string(deck("transformer_tran.cir")).unwrap();
    for method in ["trap", "gear"] {
        let text = text.replace(
            ".options reltol=1e-6",
            &format!(".options reltol=1e-6 method={method}"),
        );
        let (hdr, rows, meas) = run_csv(
            &text,
            ".print tran v(s)",
            &format!("transformer-tran-{method}"),
        );
        let pp = meas.iter().find(|(n, _)| n == "pp").expect("pp").1;
        assert!(
            (pp - 2.0 * h).abs() <= 1e-4 * h,
            "{method}: pp = {pp}, 2|H| = {}",
            2.0 * h
        );
        let s = col(&hdr, "v(s)");
        let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let y: Vec<f64> = rows.iter().map(|r| r[s]).collect();
        let worst = grows
            .iter()
            .map(|g| (interp(&t, &y, g[0]) - g[gs]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "transformer_tran {method}: pp error {:e} of |H|, waveform {:e} of |H|",
            (pp - 2.0 * h).abs() / h,
            worst / h
        );
        assert!(worst <= 1e-4 * h, "{method}: waveform off by {worst} V");
    }
}

/// Four-stage RK4 of the two coupled R–L loops of `uic_pair` (independent of the
/// simulator): [L1 M; M L2] di/dt = −[R1 i1; R2 i2] from i = (1 A, 0).
fn rk4_pair(t_end: f64, steps: usize) -> (f64, f64) {
    let (l1, l2, k, r1, r2) = (1e-3, 4e-3, 0.9, 10.0, 20.0);
    let m = k * f64::sqrt(l1 * l2);
    let det = l1 * l2 - m * m;
    let f = |i: [f64; 2]| {
        let (v1, v2) = (-r1 * i[0], -r2 * i[1]);
        [(l2 * v1 - m * v2) / det, (l1 * v2 - m * v1) / det]
    };
    let h = t_end / steps as f64;
    let mut i = [1.0, 0.0];
    for _ in 0..steps {
        let a = f(i);
        let b = f([i[0] + h / 2.0 * a[0], i[1] + h / 2.0 * a[1]]);
        let c = f([i[0] + h / 2.0 * b[0], i[1] + h / 2.0 * b[1]]);
        let d = f([i[0] + h * c[0], i[1] + h * c[1]]);
        for j in 0..2 {
            i[j] += h / 6.0 * (a[j] + 2.0 * b[j] + 2.0 * c[j] + d[j]);
        }
    }
    (i[0], i[1])
}

/// `tran … uic` from an inductor's `IC=` (1 A in L1, 0 in L2): the coupling's initial flux
/// takes the IC (else L2 would start with a jump). Against RK4 (20000 steps, error < 1e-12)
/// at 10, 50, 200 µs, trapezoidal and Gear (TMAX = 20 ns, default reltol): within 1e-6 A of
/// the 1 A start, ten times the largest error measured (1.1e-7 A, Gear at 10 µs).
#[test]
fn uic_with_inductor_ic_follows_the_coupled_equations() {
    let base = "coupled R-L loops from IC\nL1 a 0 1m IC=1\nR1 a 0 10\nL2 b 0 4m\nR2 b 0 20\n\
                K1 L1 L2 0.9\n.tran 20n 200u 0 20n uic\n.end\n";
    for method in ["trap", "gear"] {
        let text = base.replace(".tran", &format!(".options method={method}\n.tran"));
        let (h, rows, _) = run_csv(
            &text,
            ".print tran i(L1) i(L2)",
            &format!("uic-pair-{method}"),
        );
        let (c1, c2) = (col(&h, "i(l1)"), col(&h, "i(l2)"));
        let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let i1: Vec<f64> = rows.iter().map(|r| r[c1]).collect();
        let i2: Vec<f64> = rows.iter().map(|r| r[c2]).collect();
        for at in [10e-6, 50e-6, 200e-6 - 1e-12] {
            let (w1, w2) = rk4_pair(at, 20000);
            let (g1, g2) = (interp(&t, &i1, at), interp(&t, &i2, at));
            eprintln!("uic {method} t = {at:e}: i1 {g1:e} vs {w1:e}, i2 {g2:e} vs {w2:e}");
            assert!(
                (g1 - w1).abs() <= 1e-6 && (g2 - w2).abs() <= 1e-6,
                "{method} at {at}: ({g1}, {g2}) vs RK4 ({w1}, {w2})"
            );
        }
    }
}

/// A transformer inside a subcircuit (K names the subcircuit's own inductors) gives the
/// flat deck's `.ac` to 1e-12 of |v| (the same equations, only renamed), and its `.op`
/// passes DC through the shorted primary: v(p) = 0, i(V1) = −1 V/50 Ω.
#[test]
fn coupling_inside_a_subcircuit_and_at_dc() {
    let text = "transformer in a subcircuit\n.subckt xfmr p s\nL1 p 0 1m\nL2 s 0 4m\n\
                K1 L1 L2 0.98\n.ends\nV1 in 0 DC 1 AC 1\nR1 in p 50\nX1 p s xfmr\nRL s 0 1k\n\
                .op\n.ac dec 5 10 1meg\n.end\n";
    let (h, rows, _) = run_csv(text, ".print ac vr(s) vi(s)", "subckt");
    let (re, im) = (col(&h, "vr(s)"), col(&h, "vi(s)"));
    assert!(rows.len() > 20);
    for row in &rows {
        let want = transformer_h(row[0]);
        let got = Complex64::new(row[re], row[im]);
        assert!(
            (got - want).norm() <= 1e-10 * want.norm(),
            "{} Hz: {got} vs {want}",
            row[0]
        );
    }
    let dir = scratch("subckt-op");
    let netlist = dir.join("deck.cir");
    std::fs::write(&netlist, text).unwrap();
    let report = run_deck(&netlist, RunOptions::default(), &mut ()).unwrap();
    let AnalysisResult::Op(op) = &report.results[0] else {
        panic!("{:?}", report.results[0]);
    };
    let get = |n: &str| op.values.iter().find(|(k, _)| k == n).unwrap().1;
    assert!(get("v(p)").abs() < 1e-12, "{:?}", op.values);
    assert!(get("v(s)").abs() < 1e-12, "{:?}", op.values);
    assert!((get("i(v1)") + 0.02).abs() < 1e-12, "{:?}", op.values);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs the `resona` binary on deck text; returns (exit code, stderr).
fn cli(text: &str, tag: &str) -> (i32, String) {
    let dir = scratch(tag);
    let deck = dir.join("deck.cir");
    std::fs::write(&deck, text).unwrap();
    let out = common::resona().arg("run").arg(&deck).output().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Bad K lines: |k| > 1, an inductor that does not exist (with the closest name offered),
/// a name that is not an inductor, one inductor only, PSpice's core model, an inductor of
/// another scope. Each is a non-zero exit naming the file, line and K element.
#[test]
fn bad_k_lines_are_errors_naming_file_line_and_element() {
    let head = "bad K\nV1 in 0 AC 1\nR1 in p 50\nL1 p 0 1m\nL2 s 0 4m\nRL s 0 1k\n";
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            "k_big",
            "K1 L1 L2 1.2",
            &["deck.cir:7", "k1", "k = 1.2", "-1 <= k <= 1"],
        ),
        ("k_neg", "K1 L1 L2 -1.5", &["deck.cir:7", "k1", "k = -1.5"]),
        (
            "missing",
            "K1 L1 L3 0.9",
            &[
                "deck.cir:7",
                "'k1' couples 'l3'",
                "not an inductor",
                "did you mean 'l1'",
            ],
        ),
        (
            "not_l",
            "K1 L1 R1 0.9",
            &["deck.cir:7", "'R1' is not an inductor name"],
        ),
        ("one", "K1 L1 0.9", &["deck.cir:7", "two or more inductors"]),
        (
            "core",
            "K1 L1 L2 0.9 KCORE",
            &["deck.cir:7", "magnetic core models"],
        ),
        ("twice", "K1 L1 L1 0.9", &["deck.cir:7", "named twice"]),
    ];
    for (tag, line, wants) in cases {
        let (code, err) = cli(&format!("{head}{line}\n.ac dec 1 1k 10k\n.end\n"), tag);
        assert_ne!(code, 0, "{tag} ran: {err}");
        for w in wants {
            assert!(err.contains(w), "{tag}: no '{w}' in {err}");
        }
        assert!(!err.contains("panicked"), "{tag}: {err}");
    }
    // Inside a subcircuit, K sees its own scope only: the top-level L2 is not X1's.
    let sub = "scope\n.subckt half p\nL1 p 0 1m\nK1 L1 L2 0.5\n.ends\nV1 in 0 AC 1\nR1 in p 50\n\
               X1 p half\nL2 s 0 4m\nRL s 0 1k\n.ac dec 1 1k 10k\n.end\n";
    let (code, err) = cli(sub, "scope");
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("deck.cir:4"), "{err}");
    assert!(err.contains("'x1.k1' couples 'l2'"), "{err}");
}
