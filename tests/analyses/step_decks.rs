//! Multi-run decks against the references of tests/decks/step, tests/decks/dc/resistor_sweep
//! and tests/decks/temp/temp_list (equivalent single ngspice-39 runs, made by
//! tests/decks/regenerate.sh): `.step` of a parameter (linear and per decade), of the
//! temperature, of a source, of a model parameter, nested `.step`, a `.temp` list, `.dc` of a
//! resistor and of a parameter; how a failed step is reported; `--param` on `run`, `fresp` and
//! `mc`. Tolerances are those of tests/decks/README.md, restated (with why) at each case.

use crate::common;

use resona::run::{CsvOutput, RunOptions, run_deck};
use std::path::{Path, PathBuf};

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("resona-step-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn deck(rel: &str) -> PathBuf {
    common::root().join("tests/decks").join(rel)
}

/// A CSV Resona wrote: header and rows (empty cells as NaN).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|rec| {
            (rec.unwrap().iter())
                .map(|v| {
                    if v.is_empty() {
                        f64::NAN
                    } else {
                        v.parse().unwrap()
                    }
                })
                .collect()
        })
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    (header.iter())
        .position(|h| h.eq_ignore_ascii_case(name))
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// Runs `netlist` with its CSV (and `.meas` CSV) in a scratch folder: (CSV, meas CSV).
fn run(netlist: &Path, tag: &str) -> (PathBuf, PathBuf) {
    let dir = scratch(tag);
    let (csv, meas) = (dir.join("out.csv"), dir.join("out.meas.csv"));
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        meas_csv: Some(meas.clone()),
        ..RunOptions::default()
    };
    let report = run_deck(netlist, opts, &mut ()).unwrap_or_else(|e| panic!("{tag}: {e}"));
    assert!(
        !report.steps.is_empty() || tag.starts_with("dc"),
        "{tag}: runs reported"
    );
    (csv, meas)
}

/// Compares Resona's rows with the reference's, matched by their step values (the columns
/// `keys`, relative 1e-12: both are the decks' values), on the columns `vectors` within
/// `tol(reference)`.
fn compare(
    got: &(Vec<String>, Vec<Vec<f64>>),
    want: &(Vec<String>, Vec<Vec<f64>>),
    keys: &[&str],
    vectors: &[&str],
    tol: impl Fn(f64) -> f64,
) {
    let (gh, grows) = got;
    let (wh, wrows) = want;
    assert_eq!(grows.len(), wrows.len(), "one row per run: {gh:?}");
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
    for w in wrows {
        let g = (grows.iter())
            .find(|g| keys.iter().all(|k| same(g[col(gh, k)], w[col(wh, k)])))
            .unwrap_or_else(|| panic!("no run at {keys:?} = {w:?}"));
        for v in vectors {
            let (a, b) = (g[col(gh, v)], w[col(wh, v)]);
            assert!((a - b).abs() <= tol(b), "{v} at {w:?}: {a} vs {b}");
        }
    }
}

/// `.step param R 1k 10k 1k` with `.meas tran`: t50 and v1m per run against the reference,
/// 1e-5 relative (the printed 6–7 digits of ngspice's `.meas`); the closed forms t50 = RC ln 2
/// and v1m = 1 − e^(−1ms/RC) within 1e-4 (samples at TMAX = 0.2 µs; the 1 ns edge). The runs
/// are in step order, the transient CSV holds every run's rows behind the `r` column, and the
/// raw file one plot per run.
#[test]
fn step_param_linear_measures() {
    let dir = scratch("lin-raw");
    let (csv, meas, raw) = (dir.join("o.csv"), dir.join("o.meas.csv"), dir.join("o.raw"));
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        meas_csv: Some(meas.clone()),
        raw: Some((raw.clone(), resona::output::RawFormat::Ascii)),
        ..RunOptions::default()
    };
    let report = run_deck(&deck("step/param_lin.cir"), opts, &mut ()).unwrap();
    assert_eq!(report.steps.len(), 10);
    let got = read_csv(&meas);
    assert_eq!(got.0, ["r", "t50", "v1m"]);
    let r: Vec<f64> = got.1.iter().map(|row| row[0]).collect();
    assert_eq!(r, (1..=10).map(|k| k as f64 * 1e3).collect::<Vec<_>>());
    let want = common::read_table(&deck("step/param_lin.txt"));
    compare(&got, &want, &["r"], &["t50", "v1m"], |b| 1e-5 * b.abs());
    for row in &got.1 {
        let tau = row[0] * 100e-9;
        assert!((row[1] / (tau * 2f64.ln()) - 1.0).abs() < 1e-4, "{row:?}");
        assert!(
            (row[2] - (1.0 - (-1e-3 / tau).exp())).abs() < 1e-4,
            "{row:?}"
        );
    }
    let (h, rows) = read_csv(&csv);
    assert_eq!(&h[..2], ["r", "time"]);
    let firsts: Vec<f64> = (rows.windows(2))
        .filter(|w| w[0][0] != w[1][0])
        .map(|w| w[1][0])
        .collect();
    assert_eq!(
        firsts.len(),
        9,
        "the runs' rows one after another, in order"
    );
    let text = std::fs::read_to_string(&raw).unwrap();
    assert_eq!(
        text.matches("Plotname:").count(),
        10,
        "one raw plot per run"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `.step dec param f 1 1k 10` (31 runs) with `{}` expressions of f in `.tran` and `.meas`:
/// pp against the reference, 2e-5 relative (peak-to-peak of samples at 1000 per period:
/// the two simulators' time points differ).
#[test]
fn step_param_decade_measures() {
    let (_, meas) = run(&deck("step/param_dec.cir"), "dec");
    let got = read_csv(&meas);
    assert_eq!(got.1.len(), 31);
    let want = common::read_table(&deck("step/param_dec.txt"));
    compare(&got, &want, &["f"], &["pp"], |b| 2e-5 * b.abs());
    // Closed form 2/√(1 + (f/100)²), within the same 2e-5 plus the 12.6-τ settling (3e-6).
    for row in &got.1 {
        let want = 2.0 / (1.0 + (row[0] / 100.0).powi(2)).sqrt();
        assert!((row[1] / want - 1.0).abs() < 3e-5, "{row:?} vs {want}");
    }
}

/// `.step temp -40 125 55` with `.op`: the diode's v(a) against the reference, 1e-9 V
/// (reltol 1e-9 × 1 V: Newton's convergence test in both simulators).
#[test]
fn step_temp_diode() {
    let (csv, _) = run(&deck("step/temp.cir"), "temp");
    let got = read_csv(&csv);
    assert_eq!(&got.0[..1], ["temp"]);
    let want = common::read_table(&deck("step/temp.txt"));
    compare(&got, &want, &["temp"], &["v(a)"], |_| 1e-9);
}

/// The TC1 resistor of step/temp.cir: v(r) = 1 + 3e-3 (T − 27), 1e-12 (linear).
#[test]
fn step_temp_tc_resistor() {
    let (csv, _) = run(&deck("step/temp.cir"), "temp-tc");
    let got = read_csv(&csv);
    let want = common::read_table(&deck("step/temp.txt"));
    compare(&got, &want, &["temp"], &["v(r)"], |_| 1e-12);
}

/// `.step V1 0 5 1` with `.op`: v(a) 1e-9 V (Newton's test), i(v1) = (v(a) − V1)/1k so
/// 1e-12 A.
#[test]
fn step_source_diode() {
    let (csv, _) = run(&deck("step/source.cir"), "source");
    let got = read_csv(&csv);
    let want = common::read_table(&deck("step/source.txt"));
    compare(&got, &want, &["v1"], &["v(a)"], |_| 1e-9);
    compare(&got, &want, &["v1"], &["i(v1)"], |_| 1e-12);
}

/// `.step D DMOD(N) list 1 1.5 2`: v(a) against the reference (1e-9 V, Newton's test) and
/// N Vt ln(1 + 1m/IS) with ngspice's Vt(27 °C) = 25.864917 mV (1e-9 V plus gmin's 1e-12 S
/// leak, 6.5e-13 V·N).
#[test]
fn step_model_parameter() {
    let (csv, _) = run(&deck("step/model_param.cir"), "model");
    let mut got = read_csv(&csv);
    assert_eq!(got.0[0], "DMOD(N)");
    got.0[0] = "N".into();
    let want = common::read_table(&deck("step/model_param.txt"));
    compare(&got, &want, &["N"], &["v(a)"], |_| 1e-9);
    for row in &got.1 {
        let v = row[0] * 25.864917e-3 * (1.0 + 1e-3 / 1e-14f64).ln();
        assert!((row[1] - v).abs() < 2e-9, "{row:?} vs {v}");
    }
}

/// `.step param R list 1k 2k 5k` × `.step oct param C 1n 4n 2` (15 runs) with `.ac` and
/// `.meas ac`: f3db per run (the meas CSV) against the reference, 1e-5 relative (its 6
/// printed digits), and 1/(2πRC) within 1e-5 (WHEN interpolates linearly between the
/// 1000-per-decade points, 0.23 % apart, of a smooth curve). The same crossing taken from
/// the stepped AC CSV by the test itself agrees with the measure to 1e-12.
#[test]
fn step_nested_ac() {
    let dir = scratch("nested");
    let (csv, meas) = (dir.join("o.csv"), dir.join("o.meas.csv"));
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        meas_csv: Some(meas.clone()),
        ..RunOptions::default()
    };
    let report = run_deck(&deck("step/nested.cir"), opts, &mut ()).unwrap();
    assert_eq!(report.steps.len(), 15);
    let (h, rows) = read_csv(&csv);
    assert_eq!(&h[..3], ["r", "c", "frequency"]);
    // The first .step varies fastest.
    let order: Vec<(f64, f64)> = report
        .steps
        .iter()
        .map(|s| (s.values[0].1, s.values[1].1))
        .collect();
    assert_eq!(
        &order[..4],
        &[
            (1e3, 1e-9),
            (2e3, 1e-9),
            (5e3, 1e-9),
            (1e3, 2f64.sqrt() * 1e-9)
        ]
    );
    let (kr, kc, kf, km) = (0, 1, 2, col(&h, "vm(out)"));
    let level = -3.010299956639812;
    let mut found = Vec::new();
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if a[kr] != b[kr] || a[kc] != b[kc] {
            continue;
        }
        let (da, db) = (20.0 * a[km].log10(), 20.0 * b[km].log10());
        if da >= level && db < level {
            let f = a[kf] + (level - da) * (b[kf] - a[kf]) / (db - da);
            found.push(vec![a[kr], a[kc], f]);
        }
    }
    let got = read_csv(&meas);
    assert_eq!(got.0, ["r", "c", "f3db"]);
    let want = common::read_table(&deck("step/nested.txt"));
    compare(&got, &want, &["r", "c"], &["f3db"], |b| 1e-5 * b.abs());
    for row in &got.1 {
        let f0 = 1.0 / (2.0 * std::f64::consts::PI * row[0] * row[1]);
        assert!((row[2] / f0 - 1.0).abs() < 1e-5, "{row:?} vs {f0}");
    }
    let mine = (got.0.clone(), found);
    compare(&mine, &got, &["r", "c"], &["f3db"], |b| 1e-12 * b.abs());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A `.temp 0 25 50` list runs every temperature (not the first only): the diode's v(2)
/// against the three-run reference, 1e-9 V (Newton's test).
#[test]
fn temp_list_runs_each_temperature() {
    let (csv, _) = run(&deck("temp/temp_list.cir"), "templist");
    let got = read_csv(&csv);
    assert_eq!(got.1.len(), 3);
    let want = common::read_table(&deck("temp/temp_list.temps.txt"));
    compare(&got, &want, &["temp"], &["v(2)"], |_| 1e-9);
}

/// The TC1 resistor of temp/temp_list.cir: v(1) = 1 + 2e-3 (T − 27), 1e-12.
#[test]
fn temp_list_tc_resistor() {
    let (csv, _) = run(&deck("temp/temp_list.cir"), "templist-tc");
    let got = read_csv(&csv);
    let want = common::read_table(&deck("temp/temp_list.temps.txt"));
    compare(&got, &want, &["temp"], &["v(1)"], |_| 1e-12);
}

/// ngspice's `.dc R1 1k 10k 1k`: the scale column is `res-sweep` and v(2) matches the
/// golden within 1e-13 V (a linear divider: round-off only).
#[test]
fn dc_resistor_sweep_matches_ngspice() {
    let (csv, _) = run(&deck("dc/resistor_sweep.cir"), "dc-res");
    let (h, rows) = read_csv(&csv);
    let (wh, want) = common::read_table(&deck("dc/resistor_sweep.txt"));
    assert_eq!(h, ["res-sweep", "v(2)"]);
    assert_eq!(wh[0], "res-sweep");
    assert_eq!(rows.len(), want.len());
    for (g, w) in rows.iter().zip(&want) {
        assert!((g[0] - w[0]).abs() < 1e-9, "{g:?} vs {w:?}");
        assert!((g[1] - w[1]).abs() < 1e-13, "{g:?} vs {w:?}");
    }
}

/// `.dc PARAM RB 1k 4k 1k` nested in a source sweep: v(out) = V1 RB/(1k + RB) at every point
/// (1e-12: linear), the scale column named after the inner sweep.
#[test]
fn dc_param_sweep_elaborates_each_point() {
    let dir = scratch("dc-param");
    let netlist = dir.join("d.cir");
    std::fs::write(
        &netlist,
        "divider\n.param RB=1k\nV1 in 0 10\nR1 in out 1k\nR2 out 0 {RB}\n\
         .dc param RB 1k 4k 1k V1 5 10 5\n.print dc v(out)\n.end\n",
    )
    .unwrap();
    let (csv, _) = run(&netlist, "dc-param-run");
    let (h, rows) = read_csv(&csv);
    assert_eq!(h, ["rb", "v(out)"]);
    assert_eq!(rows.len(), 8);
    for (k, row) in rows.iter().enumerate() {
        let v1 = if k < 4 { 5.0 } else { 10.0 };
        let want = v1 * row[0] / (1e3 + row[0]);
        assert!((row[1] - want).abs() < 1e-12, "{row:?} vs {want}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A failed step (a model parameter the diode refuses) is named by its step value, the other
/// runs keep their rows, and the command exits non-zero.
#[test]
fn a_failed_step_is_named_and_the_others_kept() {
    let dir = scratch("fail");
    let out = dir.join("o.csv");
    let st = common::resona()
        .arg("run")
        .arg(common::root().join("tests/data/step/step_fail.cir"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("1 of 3 steps failed"), "{err}");
    assert!(err.contains("step DMOD(IS)=-1e0"), "{err}");
    let (_, rows) = read_csv(&out);
    let is: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(is, [1e-14, 1e-12]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Unknown names on a `.step` line are errors naming them, before anything runs.
#[test]
fn step_of_unknown_names_is_an_error() {
    let dir = scratch("unknown");
    for (line, want) in [
        (".step param RX list 1 2", "no top-level .param 'rx'"),
        (".step V9 0 1 1", "'v9'"),
        (
            ".step D NOPE(N) list 1 2",
            "no top-level .model named 'nope'",
        ),
    ] {
        let netlist = dir.join("u.cir");
        std::fs::write(
            &netlist,
            format!("u\n.param RB=1k\nV1 a 0 1\nR1 a 0 {{RB}}\n{line}\n.op\n.end\n"),
        )
        .unwrap();
        let e = run_deck(&netlist, RunOptions::default(), &mut ()).unwrap_err();
        assert!(e.to_string().contains(want), "{line}: {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn data(name: &str) -> String {
    common::root()
        .join("tests/data/step")
        .join(name)
        .display()
        .to_string()
}

/// `--param RB=3k` on `run`: the divider's v(out) = 10·3k/4k = 7.5 V at every time point
/// (1e-12: linear); an unknown name is a usage error (exit 2) naming it.
#[test]
fn param_flag_on_run() {
    let dir = scratch("flag-run");
    let out = dir.join("o.csv");
    let st = common::resona()
        .args([
            "run",
            &data("divider_param.cir"),
            "--param",
            "RB=3k",
            "-q",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let (h, rows) = read_csv(&out);
    let k = col(&h, "v(out)");
    assert!(!rows.is_empty());
    for r in &rows {
        assert!((r[k] - 7.5).abs() < 1e-12, "{r:?}");
    }
    let st = common::resona()
        .args(["run", &data("divider_param.cir"), "--param", "RX=3k", "-q"])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("no top-level .param 'rx'"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--param RV=2k` on `fresp`: |v(out)| = 1/√(1 + (ωRC)²) at ω = 1000 and 2000 rad/s with
/// RC = 2 ms, 1e-4 relative (steps of T/1000: (ωh)²/12 ≈ 3e-6); an unknown name is an error.
#[test]
fn param_flag_on_fresp() {
    let dir = scratch("flag-fresp");
    let out = dir.join("f.csv");
    let args = [
        "fresp",
        &data("rc_sin_param.cir"),
        "--source",
        "V1",
        "--omega",
        "1000:2000:2",
        "--probe",
        "v(out)",
        "--direction",
        "up",
        "-q",
    ];
    let st = common::resona()
        .args(args)
        .args(["--param", "RV=2k", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let mut r = csv::Reader::from_path(&out).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 2);
    for row in &rows {
        let w: f64 = row[1].parse().unwrap();
        let a: f64 = row[3].parse().unwrap();
        let want = 1.0 / (1.0 + (w * 2e-3).powi(2)).sqrt();
        assert!((a / want - 1.0).abs() < 1e-4, "ω = {w}: {a} vs {want}");
    }
    let st = common::resona()
        .args(args)
        .args(["--param", "NOPE=1"])
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("no top-level .param 'nope'"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--param RB=3k` on `mc --worst-case --tol R=1%`: the corners of 10·RB/(R1 + RB) with both
/// resistors ±1 % are 10·3030/4020 and 10·2970/3980 (hand-computed; Newton precision ≪ 1e-6
/// V); an unknown name is an error.
#[test]
fn param_flag_on_mc() {
    let dir = scratch("flag-mc");
    let out = dir.join("m.csv");
    let st = common::resona()
        .env("RAYON_NUM_THREADS", "2")
        .args(["mc", &data("divider_param.cir"), "--param", "RB=3k"])
        .args(["--worst-case", "--tol", "R=1%", "-q", "-o"])
        .arg(&out)
        .args(["run", "--measure", "v=at(v(out), 0.5m)"])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let (h, rows) = read_csv(&out);
    let k = col(&h, "v");
    let v: Vec<f64> = rows.iter().map(|r| r[k]).collect();
    let max = v.iter().copied().fold(f64::MIN, f64::max);
    let min = v.iter().copied().fold(f64::MAX, f64::min);
    assert!((max - 10.0 * 3030.0 / 4020.0).abs() < 1e-6, "max {max}");
    assert!((min - 10.0 * 2970.0 / 3980.0).abs() < 1e-6, "min {min}");
    let st = common::resona()
        .args(["mc", &data("divider_param.cir"), "--param", "RBX=3k"])
        .args(["--worst-case", "--tol", "R=1%", "-q", "run"])
        .args(["--measure", "v=at(v(out), 0.5m)"])
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("no top-level .param 'rbx'"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `.four` of a `.step` deck: `NAME.four.csv` holds every run's rows behind the step column,
/// in step order, and each run's rows are exactly (text for text) the rows of the single
/// run with that value given by `--param` (the same computation, not only a close one).
#[test]
fn four_csv_of_a_step_deck_has_each_run_behind_its_step_values() {
    let dir = scratch("four");
    let (netlist, single_deck) = (dir.join("four.cir"), dir.join("single.cir"));
    let text = "sine through a diode clipper, stepped amplitude\n.param A=1\nV1 in 0 SIN(0 {A} 1k)\n\
         R1 in out 1k\nD1 out 0 DX\n.model DX D(IS=1e-14)\n.tran 5u 2m 0 5u\n\
         .step param A list 0.3 2\n.four 1k v(out)\n.end\n";
    std::fs::write(&netlist, text).unwrap();
    std::fs::write(&single_deck, text.replace(".step param A list 0.3 2\n", "")).unwrap();
    let four = dir.join("out.four.csv");
    let opts = RunOptions {
        four_csv: Some(four.clone()),
        ..RunOptions::default()
    };
    run_deck(&netlist, opts, &mut ()).unwrap();
    let text = std::fs::read_to_string(&four).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        format!("a,{}", resona::measure::four::CSV_HEADER)
    );
    let rows: Vec<&str> = lines.collect();
    for a in ["0.3", "2"] {
        let single = dir.join(format!("single{a}.four.csv"));
        let opts = RunOptions {
            four_csv: Some(single.clone()),
            params: vec![("a".into(), a.parse().unwrap())],
            ..RunOptions::default()
        };
        run_deck(&single_deck, opts, &mut ()).unwrap();
        let want: Vec<String> = (std::fs::read_to_string(&single).unwrap().lines())
            .skip(1)
            .map(|l| format!("{},{l}", resona::output::format_number(a.parse().unwrap())))
            .collect();
        assert_eq!(want.len(), 10, "harmonics 0..=9 of v(out)");
        let got: Vec<&str> = (rows.iter().copied())
            .filter(|r| {
                r.starts_with(&format!(
                    "{},",
                    resona::output::format_number(a.parse().unwrap())
                ))
            })
            .collect();
        assert_eq!(got, want, "A = {a}");
    }
    // Step order: the first run's rows first.
    assert!(rows[0].starts_with("3e-1,"), "{}", rows[0]);
    assert_eq!(rows.len(), 20);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The warnings of a `.step` deck's runs: one every run gives (here the stepped JFET model
/// parameter KF, accepted but not modelled, which only the runs' decks have) is reported
/// exactly once, not once per run and not lost.
#[test]
fn a_warning_every_run_gives_is_reported_once() {
    #[derive(Default)]
    struct Seen(Vec<String>);
    impl resona::run::RunObserver for Seen {
        fn warning(&mut self, w: &resona::run::RunWarning) {
            self.0.push(w.to_string());
        }
    }
    let dir = scratch("warn");
    let netlist = dir.join("j.cir");
    std::fs::write(
        &netlist,
        "jfet\nVD d 0 5\nVG g 0 -0.5\nJ1 d g 0 JM\n.model JM NJF(VTO=-2 BETA=1m)\n\
         .step NJF JM(KF) list 1e-16 2e-16 3e-16\n.op\n.end\n",
    )
    .unwrap();
    let mut seen = Seen::default();
    run_deck(&netlist, RunOptions::default(), &mut seen).unwrap();
    let kf: Vec<&String> = seen.0.iter().filter(|w| w.contains("'kf'")).collect();
    assert_eq!(kf.len(), 1, "{:?}", seen.0);
    assert!(
        kf[0].contains("ignored (accepted but not modelled by Resona)")
            && !kf[0].contains("in step"),
        "{}",
        kf[0]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--plot` on a `.step` deck draws one trace per run, the legend naming each run by its
/// step value; no raw part is left behind when no raw file was asked for.
#[test]
fn plot_of_a_step_deck_has_one_trace_per_run() {
    let dir = scratch("plot");
    let svg = dir.join("steps.svg");
    let st = common::resona()
        .arg("run")
        .arg(deck("step/param_lin.cir"))
        .arg("-o")
        .arg(dir.join("o.csv"))
        .arg("--plot")
        .arg(&svg)
        .arg("-q")
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    for r in ["1e3", "2e3", "1e4"] {
        assert!(text.contains(&format!("r={r}: v(")), "no trace of r={r}");
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".part") || n.ends_with(".raw"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
