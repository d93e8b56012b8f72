//! `resona mc` end to end: analytic RC and divider results, reproducibility, sharding,
//! resume after a kill, regression bounds and exit codes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = crate::common::resona();
    c.env("RAYON_NUM_THREADS", "2");
    c
}

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/mc")
        .join(name)
        .display()
        .to_string()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-mc-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::remove_file(&p).ok();
    let mut j = p.as_os_str().to_owned();
    j.push(".partial");
    std::fs::remove_file(PathBuf::from(j)).ok();
    p
}

fn run(args: &[&str]) -> Output {
    let o = bin().args(args).output().unwrap();
    if !o.status.success() {
        eprintln!("stderr: {}", String::from_utf8_lossy(&o.stderr));
    }
    o
}

/// Header and rows of a CSV file.
fn table(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(p).unwrap();
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

fn col(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name} in {h:?}"))
}

fn num(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("'{s}' is not a number"))
}

const TAU: &str = "tau=when(v(out), 0.6321205588, rise)";

fn rc_campaign(out: &Path, extra: &[&str]) -> Output {
    let rc = data("mc_rc.cir");
    let o = out.display().to_string();
    let mut args = vec![
        "mc",
        &rc,
        "--runs",
        "120",
        "--seed",
        "5",
        "--tol",
        "R=1%,C=5%",
        "-o",
        &o,
        "-q",
    ];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["run", "--measure", TAU]);
    run(&args)
}

/// tau = R C of each sample (the 63.2 % crossing of the step response) against the row's
/// own R and C, and the spread of tau against the propagation of uniform ±1 % and ±5 %:
/// mean R C, σ² = (RC)² (σr² + σc² + σr² σc²) with σr = 1 %/√3, σc = 5 %/√3.
#[test]
fn rc_time_constant_follows_the_sampled_values() {
    let out = tmp("rc.csv");
    assert!(rc_campaign(&out, &[]).status.success());
    let (h, rows) = table(&out);
    assert_eq!(h, ["sample", "r1", "c1", "tau", "error"]);
    assert_eq!(rows.len(), 120);
    let (ir, ic, it) = (col(&h, "r1"), col(&h, "c1"), col(&h, "tau"));
    let mut taus = Vec::new();
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k.to_string());
        let (rv, cv, tau) = (num(&r[ir]), num(&r[ic]), num(&r[it]));
        assert!((990.0..=1010.0).contains(&rv) && (0.95e-6..=1.05e-6).contains(&cv));
        // The transient's crossing time: error control plus linear interpolation between
        // steps of at most 2 µs keep it within 0.1 % of R C.
        assert!(
            (tau / (rv * cv) - 1.0).abs() < 1e-3,
            "sample {k}: tau {tau}, RC {}",
            rv * cv
        );
        taus.push(tau);
    }
    let n = taus.len() as f64;
    let mean = taus.iter().sum::<f64>() / n;
    let std = (taus.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let (sr, sc) = (0.01 / 3f64.sqrt(), 0.05 / 3f64.sqrt());
    let sigma = 1e-3 * (sr * sr + sc * sc + sr * sr * sc * sc).sqrt();
    // 5 σ/√n on the mean; the sample σ of 120 near-uniform values within ±25 %.
    assert!((mean - 1e-3).abs() < 5.0 * sigma / n.sqrt(), "mean {mean}");
    assert!((std / sigma - 1.0).abs() < 0.25, "std {std}, want {sigma}");
}

/// The frequency response: the amplitude at ω = 1000 rad/s of each sample against
/// 1/√(1 + (ω R C)²) with the row's R and C.
#[test]
fn rc_amplitude_at_a_frequency() {
    let out = tmp("rc_fresp.csv");
    let o = out.display().to_string();
    let args = [
        "mc",
        &data("mc_rc_sin.cir"),
        "--runs",
        "6",
        "--seed",
        "2",
        "--tol",
        "R=1%,C=5%",
        "-o",
        &o,
        "-q",
        "fresp",
        "--source",
        "V1",
        "--omega",
        "900:1100:3",
        "--steps",
        "200",
        "--measure",
        "a=amp(v(out), 1000)",
    ];
    assert!(run(&args).status.success());
    let (h, rows) = table(&out);
    assert_eq!(rows.len(), 6);
    for r in &rows {
        let (rv, cv, a) = (
            num(&r[col(&h, "r1")]),
            num(&r[col(&h, "c1")]),
            num(&r[col(&h, "a")]),
        );
        let want = 1.0 / (1.0 + (1000.0 * rv * cv).powi(2)).sqrt();
        // 200 trapezoidal steps per period: phase error (ωh)²/12 ≈ 1e-4.
        assert!((a / want - 1.0).abs() < 1e-3, "amp {a}, want {want}");
    }
}

/// `--sample K` reproduces row K of the full run character for character; the same seed
/// gives the same file; shards are disjoint and merge to the full file.
#[test]
fn sample_rerun_shards_and_same_seed() {
    let full = tmp("full.csv");
    assert!(rc_campaign(&full, &[]).status.success());
    let text = std::fs::read_to_string(&full).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let again = tmp("again.csv");
    assert!(rc_campaign(&again, &[]).status.success());
    assert_eq!(text, std::fs::read_to_string(&again).unwrap());
    for k in [0usize, 37, 119] {
        let one = tmp(&format!("one{k}.csv"));
        assert!(
            rc_campaign(&one, &["--sample", &k.to_string()])
                .status
                .success()
        );
        let t = std::fs::read_to_string(&one).unwrap();
        let l: Vec<&str> = t.lines().collect();
        assert_eq!(l.len(), 2);
        assert_eq!((l[0], l[1]), (lines[0], lines[k + 1]), "sample {k}");
    }
    let mut merged: Vec<(usize, String)> = Vec::new();
    for i in 1..=3 {
        let part = tmp(&format!("part{i}.csv"));
        assert!(
            rc_campaign(&part, &["--shard", &format!("{i}/3")])
                .status
                .success()
        );
        let t = std::fs::read_to_string(&part).unwrap();
        let mut l = t.lines();
        assert_eq!(l.next(), Some(lines[0]));
        for row in l {
            let u: usize = row.split(',').next().unwrap().parse().unwrap();
            assert_eq!(u % 3, i - 1, "shard {i} computed sample {u}");
            merged.push((u, row.to_string()));
        }
    }
    merged.sort();
    assert_eq!(merged.len(), 120);
    let rows: Vec<&str> = merged.iter().map(|(_, r)| r.as_str()).collect();
    assert_eq!(rows, lines[1..]);
}

/// A run killed part-way (kill -9) and resumed gives the uninterrupted run's file, and the
/// resumed run computes only the missing samples.
#[test]
fn resume_after_kill() {
    let rc = data("mc_rc_slow.cir");
    let full = tmp("resume_full.csv");
    let part = tmp("resume_part.csv");
    let args = |o: &Path| -> Vec<String> {
        [
            "mc",
            &rc,
            "--runs",
            "150",
            "--seed",
            "9",
            "--tol",
            "R=1%,C=5%",
            "-q",
            "-o",
            &o.display().to_string(),
            "run",
            "--measure",
            TAU,
            "--measure",
            "m=max(v(out))",
        ]
        .map(String::from)
        .to_vec()
    };
    let journal = PathBuf::from(format!("{}.partial", part.display()));
    let mut child = bin().args(args(&part)).spawn().unwrap();
    // Wait until some samples are journalled, then kill.
    let mut lines = 0;
    for _ in 0..2000 {
        std::thread::sleep(std::time::Duration::from_millis(5));
        lines = std::fs::read_to_string(&journal)
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if lines > 12 {
            break;
        }
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(lines > 12, "the journal never filled");
    if part.exists() {
        // The run finished before the kill: nothing to resume (slow machines are fine).
        eprintln!("run finished before it was killed");
    } else {
        let done = std::fs::read_to_string(&journal).unwrap().lines().count() - 2;
        assert!(done < 150, "killed after {done} samples");
        let mut a = args(&part);
        a.insert(2, "--resume".into());
        let o = bin().args(&a[..]).output();
        let o = o.unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(!journal.exists(), "the journal is removed at the end");
    }
    assert!(
        run(&args(&full).iter().map(String::as_str).collect::<Vec<_>>())
            .status
            .success()
    );
    assert_eq!(
        std::fs::read_to_string(&full).unwrap(),
        std::fs::read_to_string(&part).unwrap()
    );
}

/// Corners of a 10 V divider with 1 % resistors: v(out) spans 10·0.99/(0.99 + 1.01) = 4.95 V
/// to 5.05 V, hand-computed; all four corners are evaluated.
#[test]
fn divider_worst_case_corners() {
    let out = tmp("wc.csv");
    let o = out.display().to_string();
    let args = [
        "mc",
        &data("mc_divider.cir"),
        "--worst-case",
        "--tol",
        "R=1%",
        "-o",
        &o,
        "-q",
        "run",
        "--measure",
        "v=at(v(out), 0.5m)",
    ];
    assert!(run(&args).status.success());
    let (h, rows) = table(&out);
    assert_eq!(h, ["corner", "r1", "r2", "v", "error"]);
    assert_eq!(rows.len(), 4);
    let v: Vec<f64> = rows.iter().map(|r| num(&r[3])).collect();
    let max = v.iter().copied().fold(f64::MIN, f64::max);
    let min = v.iter().copied().fold(f64::MAX, f64::min);
    // The operating point is solved to Newton precision (≪ 1e-6 V).
    assert!((max - 10.0 * 1.01 / 2.0).abs() < 1e-6, "max {max}");
    assert!((min - 10.0 * 0.99 / 2.0).abs() < 1e-6, "min {min}");
    let imax = v.iter().position(|&x| x == max).unwrap();
    assert!(
        (num(&rows[imax][1]) - 990.0).abs() < 1e-9 && (num(&rows[imax][2]) - 1010.0).abs() < 1e-9
    );
}

/// Twelve toleranced resistors (more than the exhaustive limit): the sensitivity-guided
/// corners reach the hand-computed extremes 10·6.06/12 and 10·5.94/12.
#[test]
fn ladder_sensitivity_guided_worst_case() {
    let out = tmp("wc12.csv");
    let o = out.display().to_string();
    let args = [
        "mc",
        &data("mc_ladder.cir"),
        "--worst-case",
        "--tol",
        "R=1%",
        "-o",
        &o,
        "-q",
        "run",
        "--measure",
        "v=at(v(out), 0.5m)",
    ];
    assert!(run(&args).status.success());
    let (_, rows) = table(&out);
    // nominal + 12 one-at-a-time + 2 predicted corners.
    assert_eq!(rows.len(), 15);
    let v: Vec<f64> = rows.iter().map(|r| num(&r[13])).collect();
    assert!((v[0] - 5.0).abs() < 1e-6);
    assert!(
        (v[13] - 10.0 * 6.06 / 12.0).abs() < 1e-6,
        "max corner {}",
        v[13]
    );
    assert!(
        (v[14] - 10.0 * 5.94 / 12.0).abs() < 1e-6,
        "min corner {}",
        v[14]
    );
}

/// `--assert`: a bound every sample meets exits 0; a violated one exits 3 and lists the
/// offending samples; a measure that cannot be computed is an empty cell and a warning.
#[test]
fn assert_exit_codes_and_missing_measures() {
    let pass = tmp("pass.csv");
    let o = rc_campaign(&pass, &["--assert", "tau in [0.9m, 1.1m]"]);
    assert_eq!(o.status.code(), Some(0));
    let fail = tmp("fail.csv");
    let o = rc_campaign(&fail, &["--assert", "tau in [0.99m, 1.01m]"]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("ASSERTION FAILED: tau in [0.00099, 0.00101]"),
        "{err}"
    );
    assert!(err.contains("sample "), "{err}");
    // The CSV is still written.
    assert_eq!(table(&fail).1.len(), 120);
    let miss = tmp("miss.csv");
    let m = miss.display().to_string();
    let o = run(&[
        "mc",
        &data("mc_rc.cir"),
        "--runs",
        "3",
        "--tol",
        "R=1%",
        "-o",
        &m,
        "run",
        "--measure",
        "never=when(v(out), 5, rise)",
        "--measure",
        "top=max(v(out))",
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("'never' could not be computed"));
    let (h, rows) = table(&miss);
    assert!(
        rows.iter()
            .all(|r| r[col(&h, "never")].is_empty() && !r[col(&h, "top")].is_empty())
    );
    // A mistake in the command line (an --assert naming no measure): exit 2.
    let o = rc_campaign(&tmp("bad.csv"), &["--assert", "nope in [1, 2]"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Samples whose elaboration fails (a square root of a negative value) keep their row with
/// the error; the others are computed, and the exit code is 1.
#[test]
fn failed_samples_are_recorded_and_the_campaign_goes_on() {
    let out = tmp("failed.csv");
    let o = out.display().to_string();
    let r = run(&[
        "mc",
        &data("mc_fail.cir"),
        "--runs",
        "12",
        "--seed",
        "4",
        "-o",
        &o,
        "-q",
        "run",
        "--measure",
        "top=max(v(out))",
    ]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("failed"));
    let (h, rows) = table(&out);
    assert_eq!(rows.len(), 12);
    let e = col(&h, "error");
    let failed = rows.iter().filter(|r| !r[e].is_empty()).count();
    // unif(1, 2) is negative with probability 1/4; the seed is fixed, so which samples fail
    // is too (here some, not all).
    assert!(failed > 0 && failed < 12, "{failed} of 12 failed");
    for r in rows.iter().filter(|r| r[e].is_empty()) {
        assert!(!r[col(&h, "top")].is_empty());
    }
}

/// Histograms: one file per measure, PNG and SVG.
#[test]
fn histogram_plots() {
    let png = tmp("hist.png");
    let out = tmp("hist.csv");
    let r = rc_campaign(&out, &["--plot", &png.display().to_string()]);
    assert!(r.status.success());
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 5000);
    let svg = tmp("hist.svg");
    let rc = data("mc_rc.cir");
    let s = svg.display().to_string();
    let r = run(&[
        "mc",
        &rc,
        "--runs",
        "30",
        "--tol",
        "R=1%,C=5%",
        "--plot",
        &s,
        "-q",
        "run",
        "--measure",
        TAU,
        "--measure",
        "top=max(v(out))",
    ]);
    assert!(r.status.success());
    for name in ["hist_tau.svg", "hist_top.svg"] {
        let t = std::fs::read_to_string(svg.with_file_name(name)).unwrap();
        assert!(t.starts_with("<svg"), "{name}");
    }
}
