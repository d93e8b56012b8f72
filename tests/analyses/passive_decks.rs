//! Passive devices as users write them, against the ngspice-39 goldens of tests/decks/temp
//! (`tc_resistor`, `tc_comma`) and tests/decks/passive (`r_model`, `cl_model`,
//! `pspice_forms`, `value_first`): temperature coefficients, `.model` cards for R, C, L with
//! geometry, instance `temp=`/`dtemp=`/`m=`; LTspice's `Rser`/`Rpar`/`Cpar` against their
//! equivalent circuits; and the warnings and errors for parameters Resona does not model.

use crate::common;

use resona::run::{AnalysisResult, CsvOutput, RunOptions, run_deck};
use std::path::{Path, PathBuf};

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("resona-passive-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The operating point of `deck` (its first analysis) as (name, value) pairs.
fn op_values(deck: &Path) -> Vec<(String, f64)> {
    let report = run_deck(deck, RunOptions::default(), &mut ())
        .unwrap_or_else(|e| panic!("{}: {e}", deck.display()));
    let AnalysisResult::Op(op) = &report.results[0] else {
        panic!("not an operating point: {:?}", report.results[0]);
    };
    op.values.clone()
}

/// Compares the operating point of `feature/case.cir` with its `pr` golden (`name = value`
/// lines): |Resona − ngspice| ≤ `tol` for every line.
fn compare_op(feature: &str, case: &str, tol: f64) {
    let dir = common::root().join("tests/decks").join(feature);
    let deck = dir.join(format!("{case}.cir"));
    let values = op_values(&deck);
    let text = std::fs::read_to_string(dir.join(format!("{case}.txt"))).unwrap();
    let mut checked = 0;
    for line in text.lines() {
        let Some((name, v)) = line.split_once('=') else {
            continue;
        };
        let (name, want): (String, f64) =
            (name.trim().to_ascii_lowercase(), v.trim().parse().unwrap());
        let got = values.iter().find(|(n, _)| *n == name).map(|(_, v)| *v);
        let got = got.unwrap_or_else(|| panic!("{case}: no {name} in {values:?}"));
        assert!(
            (got - want).abs() <= tol,
            "{case}: {name} = {got}, ngspice {want}"
        );
        checked += 1;
    }
    assert!(checked >= 1, "{case}: empty golden");
}

/// Runs `deck` with its `.print` line (if any) replaced by `.print ac VECTORS` and returns
/// the CSV header and its one row.
fn ac_row(deck: &Path, vectors: &[String], tag: &str) -> (Vec<String>, Vec<f64>) {
    let dir = scratch(tag);
    let text = std::fs::read_to_string(deck).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let lower = line.to_ascii_lowercase();
        if lower.starts_with(".print") {
            continue;
        }
        if lower.trim() == ".end" {
            out.push_str(&format!(".print ac {}\n", vectors.join(" ")));
        }
        out.push_str(line);
        out.push('\n');
    }
    let netlist = dir.join(deck.file_name().unwrap());
    std::fs::write(&netlist, out).unwrap();
    let csv = dir.join("out.csv");
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        ..RunOptions::default()
    };
    run_deck(&netlist, opts, &mut ()).unwrap_or_else(|e| panic!("{}: {e}", deck.display()));
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows: Vec<Vec<f64>> = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(rows.len(), 1, "one frequency");
    (header, rows[0].clone())
}

/// Compares a one-frequency `.ac` `wr` golden column by column: each vr/vi pair within
/// `rel` of the magnitude of its complex value.
fn compare_ac(feature: &str, case: &str, rel: f64) {
    let dir = common::root().join("tests/decks").join(feature);
    let (gh, grows) = common::read_table(&dir.join(format!("{case}.txt")));
    let names: Vec<String> = gh[1..].to_vec();
    let (h, row) = ac_row(&dir.join(format!("{case}.cir")), &names, case);
    let want = &grows[0];
    for (k, name) in gh.iter().enumerate().skip(1) {
        let j = (h.iter())
            .position(|x| x.eq_ignore_ascii_case(name))
            .unwrap_or_else(|| panic!("{case}: no column {name} in {h:?}"));
        // The partner part of the same vector gives the magnitude.
        let node = &name[name.find('(').unwrap()..];
        let mag = gh
            .iter()
            .enumerate()
            .filter(|(_, g)| g.ends_with(node))
            .map(|(i, _)| want[i] * want[i])
            .sum::<f64>()
            .sqrt();
        assert!(
            (row[j] - want[k]).abs() <= rel * mag,
            "{case}: {name} = {}, ngspice {} (|v| = {mag})",
            row[j],
            want[k]
        );
    }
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

// ---- goldens -------------------------------------------------------------------------------

/// `.temp 91`: tc1/tc2 keywords, `TC = a, b`, `TC=a`, negative TC1. The golden is 1168.96,
/// 1168.96, 1128, 936 Ω × 1 mA. 1e-12 V: a linear solve of 1 V-scale nodes (ngspice's own
/// 16 digits show 1e-16 round-off).
#[test]
fn tc_resistor_matches_ngspice() {
    compare_op("temp", "tc_resistor", 1e-12);
}

/// PSpice's `TC=2e-3,1e-5` without spaces: ngspice 39 rejects it (the golden .out), PSpice
/// reads tc1 = 2e-3, tc2 = 1e-5: v(1) = 1.16896 V (closed form), to 1e-12 V as above.
#[test]
fn tc_without_spaces_is_the_pspice_pair() {
    let golden = common::root().join("tests/decks/temp/tc_comma.out");
    let out = std::fs::read_to_string(golden).unwrap();
    assert!(out.contains("unknown parameter (1e-5)"), "{out}");
    let deck = common::root().join("tests/decks/temp/tc_comma.cir");
    let v = op_values(&deck);
    let v1 = v.iter().find(|(n, _)| n == "v(1)").unwrap().1;
    assert!((v1 - 1.16896).abs() < 1e-12, "v(1) = {v1}");
}

/// Resistor model cards (TC1/TC2, RSH NARROW SHORT with L= W=, R= default), instance M=,
/// temp=, dtemp= at `.temp 50`. 1e-12 V, as tc_resistor.
#[test]
fn r_model_matches_ngspice() {
    compare_op("passive", "r_model", 1e-12);
}

/// Capacitor and inductor cards (TC1/TC2, CJ/CJSW geometry, CAP=, IND=), instance tc1,
/// dtemp, temp, m, in a one-point `.ac`. 1e-12 of |v|: the values are exact products and
/// the 1 GΩ resistors are in both simulators; the solve is 2×2 per element.
#[test]
fn cl_model_matches_ngspice() {
    compare_ac("passive", "cl_model", 1e-12);
}

/// PSpice multiplier forms read with ngspice's meaning on ngspice's model types (R, C, L):
/// R= is the default resistance (R1 = 1k), C= and L= are not parameters (1 nF, 1 mH) and
/// are warned about. 1e-12 relative, as cl_model.
#[test]
fn pspice_forms_on_ngspice_types_match_ngspice() {
    compare_ac("passive", "pspice_forms", 1e-12);
    let deck = std::fs::read_to_string(common::root().join("tests/decks/passive/pspice_forms.cir"))
        .unwrap();
    let (code, err) = cli(&deck, "pspice-warn");
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("model 'cmul': parameter 'c' ignored"), "{err}");
    assert!(err.contains("model 'lmul': parameter 'l' ignored"), "{err}");
    assert!(
        err.contains("deck.cir:10"),
        "the warning names the .model line: {err}"
    );
}

/// On PSpice's own types (RES, CAP, IND) R=, C=, L= multiply the instance value:
/// 2 × 1k, 2 × 1n, 3 × 1m (closed forms, 1e-12 relative).
#[test]
fn pspice_types_multiply() {
    let dir = scratch("pspice-types");
    let deck = dir.join("deck.cir");
    std::fs::write(
        &deck,
        "pspice types\n.model RMUL RES(R=2)\n.model CMUL CAP(C=2)\n.model LMUL IND(L=3)\n\
         I1 0 r1 AC 1m\nR1 r1 0 RMUL 1k\nI2 0 c1 AC 1\nC1 c1 0 CMUL 1n\nR2 c1 0 1g\n\
         I3 0 l1 AC 1\nL1 l1 0 LMUL 1m\n.ac lin 1 1k 1k\n.end\n",
    )
    .unwrap();
    let (h, row) = ac_row(
        &deck,
        &["vr(r1)".into(), "vi(c1)".into(), "vi(l1)".into()],
        "pt",
    );
    let _ = std::fs::remove_dir_all(&dir);
    let col = |n: &str| row[h.iter().position(|x| x == n).unwrap()];
    let w = 2.0 * std::f64::consts::PI * 1e3;
    assert!((col("vr(r1)") - 2.0).abs() < 1e-12);
    // 1 A into 2 nF ∥ 1 GΩ: v = 1/(G + jωC), Im v = −ωC/(G² + (ωC)²).
    let (g, c) = (1e-9, 2e-9);
    let want = -w * c / (g * g + (w * c) * (w * c));
    assert!((col("vi(c1)") - want).abs() < 1e-12 * want.abs());
    assert!((col("vi(l1)") - w * 3e-3).abs() < 1e-12 * w * 3e-3);
}

/// C and L with the value before the model name (ngspice 39 rejects it, the golden .out):
/// Resona reads 1 nF and 1 mH at 27 °C (the model's TC1 has ΔT = 0), 1e-12 relative.
#[test]
fn value_before_model_on_c_and_l() {
    let dir = common::root().join("tests/decks/passive");
    let out = std::fs::read_to_string(dir.join("value_first.out")).unwrap();
    assert!(out.contains("unknown parameter (cmod)"), "{out}");
    let (h, row) = ac_row(
        &dir.join("value_first.cir"),
        &["vi(c1)".into(), "vi(l1)".into()],
        "vf",
    );
    let col = |n: &str| row[h.iter().position(|x| x == n).unwrap()];
    let w = 2.0 * std::f64::consts::PI * 1e3;
    let (g, c) = (1e-9, 1e-9);
    let want = -w * c / (g * g + (w * c) * (w * c));
    assert!((col("vi(c1)") - want).abs() < 1e-12 * want.abs());
    assert!((col("vi(l1)") - w * 1e-3).abs() < 1e-12 * w * 1e-3);
}

/// `.options temp= tnom=` and a model's TNOM set ΔT: R = 1k (1 + 1e-2 ΔT) with ΔT = 77 − 52
/// = 25 (options) and 77 − 27 = 50 (the model's TNOM wins over the option); PSpice's TCE on
/// a RES card: 1k · 1.01^(2·25); `scale=2` doubles. 1e-12 V (closed forms, 1 V scale).
#[test]
fn options_temp_and_tnom() {
    let dir = scratch("tnom");
    let deck = dir.join("deck.cir");
    std::fs::write(
        &deck,
        "tnom\n.options temp=77 tnom=52\n.model RT R(TC1=1e-2 TNOM=27)\n.model RE RES(TCE=2)\n\
         I1 0 1 1m\nR1 1 0 1k tc1=1e-2\nI2 0 2 1m\nR2 2 0 RT 1k\nI3 0 3 1m\nR3 3 0 RE 1k\n\
         I4 0 4 1m\nR4 4 0 1k scale=2\n.op\n.end\n",
    )
    .unwrap();
    let v = op_values(&deck);
    let _ = std::fs::remove_dir_all(&dir);
    let get = |n: &str| v.iter().find(|(k, _)| k == n).unwrap().1;
    assert!((get("v(1)") - 1.25).abs() < 1e-12, "{v:?}");
    assert!((get("v(2)") - 1.5).abs() < 1e-12, "{v:?}");
    assert!((get("v(3)") - 1.01f64.powi(50)).abs() < 1e-12, "{v:?}");
    assert!((get("v(4)") - 2.0).abs() < 1e-12, "{v:?}");
}

/// A `.dc TEMP` sweep runs when the TC element has a fixed `temp=` (its value does not
/// follow the sweep), and its value is the one at that temperature: 1k (1 + 1e-3·23) at
/// every point, 1e-12 V.
#[test]
fn dc_temp_sweep_with_fixed_instance_temperature() {
    let dir = scratch("dctemp");
    let deck = dir.join("deck.cir");
    let csv = dir.join("out.csv");
    std::fs::write(
        &deck,
        "dc temp\nI1 0 1 1m\nR1 1 0 1k tc1=1e-3 temp=50\n.dc TEMP 0 50 25\n.end\n",
    )
    .unwrap();
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        ..RunOptions::default()
    };
    run_deck(&deck, opts, &mut ()).unwrap_or_else(|e| panic!("{e}"));
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    let k = header.iter().position(|h| h == "v(1)").unwrap();
    let rows: Vec<Vec<f64>> = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(rows.len(), 3);
    for row in rows {
        assert!((row[k] - 1.023).abs() < 1e-12, "{row:?}");
    }
}

/// A `.dc TEMP` sweep over a TC resistor that follows the circuit temperature elaborates the
/// deck at each temperature: 1 mA through 1k·(1 + 1e-3·(T − 27)) at T = 0, 10, … 50, 1e-12 V.
#[test]
fn dc_temp_sweep_follows_temperature_coefficients() {
    let dir = scratch("dctemp-follow");
    let deck = dir.join("deck.cir");
    let csv = dir.join("out.csv");
    std::fs::write(
        &deck,
        "dc temp\nI1 0 1 1m\nR1 1 0 1k tc1=1e-3\n.dc TEMP 0 50 10\n.end\n",
    )
    .unwrap();
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        ..RunOptions::default()
    };
    run_deck(&deck, opts, &mut ()).unwrap_or_else(|e| panic!("{e}"));
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let rows: Vec<Vec<f64>> = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(rows.len(), 6);
    for row in rows {
        let want = 1.0 + 1e-3 * (row[0] - 27.0);
        assert!((row[1] - want).abs() < 1e-12, "{row:?} vs {want}");
    }
}

// ---- LTspice parasitics --------------------------------------------------------------------

/// `L1 a b 1m Rser=10 Rpar=1k Cpar=1n` and `C1 a b 1u Rser=5 Rpar=1meg` give the same
/// solution as the explicit equivalent circuits (AC at 3 frequencies and the DC point):
/// 1e-12 of |v|, both sides are the same linear system up to element order.
#[test]
fn ltspice_parasitics_are_the_equivalent_circuit() {
    let dir = scratch("parasitics");
    let short = dir.join("short.cir");
    let long = dir.join("long.cir");
    std::fs::write(
        &short,
        "ltspice parasitics\nI1 0 a DC 1m AC 1\nL1 a 0 1m Rser=10 Rpar=1k Cpar=1n\n\
         I2 0 c DC 1m AC 1\nC1 c 0 1u Rser=5 Rpar=1meg\n.ac dec 1 100 10k\n.end\n",
    )
    .unwrap();
    std::fs::write(
        &long,
        "explicit\nI1 0 a DC 1m AC 1\nL1 a m 1m\nRs m 0 10\nRp a 0 1k\nCp a 0 1n\n\
         I2 0 c DC 1m AC 1\nRs2 c n 5\nC1 n 0 1u\nRp2 c 0 1meg\n.ac dec 1 100 10k\n.end\n",
    )
    .unwrap();
    let vectors: Vec<String> = ["vr(a)", "vi(a)", "vr(c)", "vi(c)"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let run = |p: &Path| {
        let csv = dir.join("out.csv");
        let text = std::fs::read_to_string(p).unwrap().replace(
            ".end\n",
            &format!(".print ac {}\n.end\n", vectors.join(" ")),
        );
        std::fs::write(p, text).unwrap();
        let opts = RunOptions {
            csv: CsvOutput::File(csv.clone()),
            ..RunOptions::default()
        };
        run_deck(p, opts, &mut ()).unwrap_or_else(|e| panic!("{e}"));
        let mut r = csv::Reader::from_path(&csv).unwrap();
        r.records()
            .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
            .collect::<Vec<Vec<f64>>>()
    };
    let (a, b) = (run(&short), run(&long));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(a.len(), 3);
    for (ra, rb) in a.iter().zip(&b) {
        for k in [1, 3] {
            let mag = (rb[k] * rb[k] + rb[k + 1] * rb[k + 1]).sqrt();
            for j in [k, k + 1] {
                assert!((ra[j] - rb[j]).abs() <= 1e-12 * mag, "{ra:?} vs {rb:?}");
            }
        }
    }
}

// ---- parameters not modelled ---------------------------------------------------------------

/// An instance or model parameter Resona does not model is a warning naming file:line, the
/// element (or model) and the parameter; the run still exits 0.
#[test]
fn unmodelled_parameters_are_warnings() {
    let (code, err) = cli(
        "warn\n.model RN R(TC1=0 KF=1e-12 FOO=3 BAZ=1)\nI1 0 1 1m\nR1 1 0 1k noisy=0\n\
         R2 1 0 RN 1k\nB1 2 0 V={v(1)} foo=1\nR3 2 0 1k\n.op\n.end\n",
        "warn",
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("deck.cir:4") && err.contains("resistor 'r1': parameter 'noisy' ignored"),
        "{err}"
    );
    assert!(
        err.contains("deck.cir:2")
            && err.contains("model 'rn': parameter 'kf' ignored (it affects noise")
            && err.contains("model 'rn': parameters 'foo', 'baz' ignored (unknown parameter)"),
        "{err}"
    );
    assert!(
        err.contains("deck.cir:6") && err.contains("B source 'b1': parameter 'foo' ignored"),
        "{err}"
    );
}

/// Parameters that would change the answer and are not modelled are errors naming the
/// element and the parameter, exit status 1: a separate AC resistance, LTspice's Lser, an
/// inductor's turns, a three-value TC and an undefined model.
#[test]
fn material_unmodelled_parameters_are_errors() {
    for (deck, want) in [
        (
            "e\nI1 0 1 1m\nR1 1 0 1k ac=2k\n.op\n.end\n",
            "resistor 'r1': parameter 'ac' is not modelled",
        ),
        (
            "e\nI1 0 1 1m\nR9 1 0 1k\nC1 1 0 1u Lser=1n\n.op\n.end\n",
            "capacitor 'c1': parameter 'lser' is not modelled",
        ),
        (
            "e\nI1 0 1 1m\nR9 1 0 1k\nL1 1 0 1m nt=10\n.op\n.end\n",
            "inductor 'l1': parameter 'nt' is not modelled",
        ),
        (
            "e\nI1 0 1 1m\nR1 1 0 1k TC=1,2,3\n.op\n.end\n",
            "'tc' takes one or two values",
        ),
        (
            "e\nI1 0 1 1m\nR1 1 0 NOSUCH 1k\n.op\n.end\n",
            "model 'nosuch' of 'r1' is not defined",
        ),
    ] {
        let (code, err) = cli(deck, "err");
        assert_eq!(code, 1, "{deck}: {err}");
        assert!(err.contains(want), "{deck}: {err}");
        assert!(err.contains("deck.cir:"), "{deck}: names the line: {err}");
    }
}

/// `TC = a b` (blank-separated, as ngspice and PSpice accept) is tc1 = a, tc2 = b:
/// 1k (1 + 0.128 + 0.04096) at 91 °C, 1e-12 V.
#[test]
fn tc_blank_pair() {
    let dir = scratch("tcpair");
    let deck = dir.join("deck.cir");
    std::fs::write(
        &deck,
        "tc pair\n.temp 91\nI1 0 1 1m\nR1 1 0 1k TC = 2e-3 1e-5\n.op\n.end\n",
    )
    .unwrap();
    let v = op_values(&deck);
    let _ = std::fs::remove_dir_all(&dir);
    let v1 = v.iter().find(|(k, _)| k == "v(1)").unwrap().1;
    assert!((v1 - 1.16896).abs() < 1e-12, "{v:?}");
}

/// LTspice's `V1 a 0 1 Rser=100` into 100 Ω: the divider gives v(a) = 0.5 V and
/// i(V1) = −5 mA (current into the + terminal), 1e-12 (a linear solve of 1 V scale).
#[test]
fn voltage_source_rser_is_a_series_resistor() {
    let dir = scratch("vrser");
    let deck = dir.join("deck.cir");
    std::fs::write(&deck, "v rser\nV1 a 0 1 Rser=100\nR1 a 0 100\n.op\n.end\n").unwrap();
    let v = op_values(&deck);
    let _ = std::fs::remove_dir_all(&dir);
    let get = |n: &str| {
        v.iter()
            .find(|(k, _)| k == n)
            .unwrap_or_else(|| panic!("{n}: {v:?}"))
            .1
    };
    assert!((get("v(a)") - 0.5).abs() < 1e-12, "{v:?}");
    assert!((get("i(v1)") + 5e-3).abs() < 1e-12, "{v:?}");
    let (code, err) = cli(
        "i rser\nI1 a 0 1m Rser=100\nR1 a 0 100\n.op\n.end\n",
        "irser",
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("unexpected parameter 'rser='"), "{err}");
}

/// A capacitor card with DI and THICK: CJ = DI·ε0/THICK (ε0 = 8.854214871e-12 F/m, ngspice's
/// value), C = CJ·L·W for L = W = 10 µm; THICK alone uses SiO2's 3.9 (the same here).
/// Im v of 1 A into C ∥ 1 GΩ, 1e-12 relative (closed form).
#[test]
fn capacitor_dielectric_geometry() {
    let dir = scratch("cdi");
    let deck = dir.join("deck.cir");
    std::fs::write(
        &deck,
        "c di\n.model CT C(DI=3.9 THICK=1e-8)\n.model CS C(THICK=1e-8)\n\
         I1 0 a AC 1\nC1 a 0 CT L=10u W=10u\nR1 a 0 1g\n\
         I2 0 b AC 1\nC2 b 0 CS L=10u W=10u\nR2 b 0 1g\n.ac lin 1 1k 1k\n.end\n",
    )
    .unwrap();
    let (h, row) = ac_row(&deck, &["vi(a)".into(), "vi(b)".into()], "cdi-run");
    let _ = std::fs::remove_dir_all(&dir);
    let c = 3.9 * 8.854214871e-12 / 1e-8 * 1e-10;
    let w = 2.0 * std::f64::consts::PI * 1e3;
    let g = 1e-9;
    let want = -w * c / (g * g + (w * c) * (w * c));
    for n in ["vi(a)", "vi(b)"] {
        let got = row[h.iter().position(|x| x == n).unwrap()];
        assert!(
            (got - want).abs() < 1e-12 * want.abs(),
            "{n}: {got} vs {want}"
        );
    }
}
