//! The watchdog (`--unit-timeout`): a frequency point of `resona fresp` or a
//! unit of `resona mc` still running after its time limit fails alone — its
//! row kept with the error, the other rows normal, the output written — and
//! the exit code is 1. No time is measured: the slow units would take hours
//! (mc) or tens of seconds (fresp), the others milliseconds, so a limit of
//! two seconds separates them on any machine.

use std::path::{Path, PathBuf};
use std::process::Output;

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/watchdog")
        .join(name)
        .display()
        .to_string()
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("watchdog-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn resona(args: &[&str]) -> Output {
    crate::common::resona()
        .args(args)
        .output()
        .expect("resona runs")
}

fn csv_rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// The fresp sweep of `tests/data/watchdog/watchdog_clock.cir` over ω = 1, 1001, 2001,
/// 3001 rad/s (both directions, 100 steps per period): the point at 1 rad/s
/// runs past its 2 s.
fn fresp_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "fresp",
        &data("watchdog_clock.cir"),
        "--source",
        "VDRV",
        "--probe",
        "v(out)",
        "--steps",
        "100",
        "-q",
        "-o",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    a.push(out.display().to_string());
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

#[test]
fn a_fresp_point_past_its_limit_fails_alone_and_the_sweep_goes_on() {
    let dir = scratch("fresp");
    let out = dir.join("fresp.csv");
    let args = fresp_args(&out, &["--omega", "1:3001:4", "--unit-timeout", "2"]);
    let o = crate::common::resona().args(&args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("fresp: 2 point(s) failed (their rows hold the error)"),
        "{err}"
    );
    // The output is written (and its journal removed), every row kept.
    assert!(!dir.join("fresp.csv.partial").exists());
    let (header, rows) = csv_rows(&out);
    assert_eq!(header.last().map(String::as_str), Some("error"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (a, periodic, error) = (col("A(v(out))"), col("periodic"), col("error"));
    assert_eq!(rows.len(), 8);
    let sweeps: Vec<(&str, f64)> = rows
        .iter()
        .map(|r| (r[0].as_str(), r[1].parse().unwrap()))
        .collect();
    assert_eq!(
        sweeps,
        [
            ("up", 1.0),
            ("up", 1001.0),
            ("up", 2001.0),
            ("up", 3001.0),
            ("down", 3001.0),
            ("down", 2001.0),
            ("down", 1001.0),
            ("down", 1.0)
        ]
    );
    for r in &rows {
        let omega: f64 = r[1].parse().unwrap();
        if omega == 1.0 {
            assert_eq!(
                r[error],
                "timeout: the point exceeded --unit-timeout of 2 s at ω = 1.000000e0 rad/s"
            );
            assert_eq!((r[a].as_str(), r[periodic].as_str()), ("NaN", "false"));
        } else {
            // Normal: periodic, no error, the RC low-pass's amplitude
            // 1/√(1 + (ωRC)²) with RC = 1 ms. Tolerance 1e-3: trapezoidal
            // steps of T/100 change the response by O((2π/100)²/12) ≈ 3e-4.
            assert_eq!((r[error].as_str(), r[periodic].as_str()), ("", "true"));
            let want = 1.0 / (1.0 + (omega * 1e-3).powi(2)).sqrt();
            let got: f64 = r[a].parse().unwrap();
            assert!(
                (got / want - 1.0).abs() < 1e-3,
                "ω = {omega}: {got} vs {want}"
            );
        }
    }
    // The point after the timed-out one starts from the last good state —
    // here the sweep's start, the operating point — so its row is that of a
    // sweep of its frequency alone, field for field.
    let alone = dir.join("alone.csv");
    let o = crate::common::resona()
        .args(fresp_args(
            &alone,
            &[
                "--omega",
                &format!("{0}:{0}:1", rows[1][1]),
                "--direction",
                "up",
            ],
        ))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, alone_rows) = csv_rows(&alone);
    assert_eq!(alone_rows, [rows[1].clone()]);
}

#[test]
fn an_mc_unit_past_its_limit_fails_alone() {
    let dir = scratch("mc");
    let out = dir.join("wc.csv");
    let o = resona(&[
        "mc",
        &data("watchdog_corner.cir"),
        "--worst-case",
        "--unit-timeout",
        "2",
        "-q",
        "-o",
        &out.display().to_string(),
        "run",
        "--measure",
        "v=max(v(out))",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("corner 3: timeout: the unit exceeded --unit-timeout of 2 s"),
        "{err}"
    );
    let (header, rows) = csv_rows(&out);
    assert_eq!(header, ["corner", "v", "error"]);
    assert_eq!(rows.len(), 4);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k.to_string());
        if k == 3 {
            assert_eq!(
                r[1..],
                ["", "timeout: the unit exceeded --unit-timeout of 2 s"]
            );
        } else {
            // The RC step response at t = RC: 1 − 1/e; tolerance 1e-4 for
            // the trapezoidal steps of RC/100.
            let v: f64 = r[1].parse().unwrap();
            assert!((v - (1.0 - (-1.0f64).exp())).abs() < 1e-4, "{r:?}");
            assert_eq!(r[2], "");
        }
    }
}

#[test]
fn unit_timeout_values() {
    for bad in ["0", "-1", "soon", "nan"] {
        let o = resona(&[
            "mc",
            &data("watchdog_corner.cir"),
            "--worst-case",
            &format!("--unit-timeout={bad}"),
            "run",
            "--measure",
            "v=max(v(out))",
        ]);
        assert_eq!(o.status.code(), Some(2), "--unit-timeout {bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("expected a number of seconds > 0, or none"),
            "{err}"
        );
    }
}
