//! Resource limits: runs that would hold absurd amounts of data in memory are
//! refused before they start, with the estimate and the way out; normal runs
//! are not; the raw file is streamed to disk.

use std::path::{Path, PathBuf};
use std::process::Output;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-limits-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn resona(args: &[&str], paths: &[&Path]) -> Output {
    crate::common::resona()
        .args(args)
        .args(paths)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `.tran 1f 1`: TMAX = TSTEP = 1 fs, so at least 1e15 + 1 time points of
/// every node (2 here) and time: 1e15 × 3 × 8 B = 21.3 PiB for the plot.
#[test]
fn plot_of_a_femtosecond_transient_is_refused_up_front() {
    let dir = scratch("fs");
    let net = dir.join("fs.cir");
    std::fs::write(
        &net,
        "t\nv1 a 0 sin(0 1 1k)\nr1 a b 1k\nc1 b 0 1u\n.tran 1f 1\n.end\n",
    )
    .unwrap();
    let (csv, png) = (dir.join("fs.csv"), dir.join("fs.png"));
    let o = crate::common::resona()
        .arg("run")
        .arg(&net)
        .arg("-o")
        .arg(&csv)
        .arg("--plot")
        .arg(&png)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(
        err.contains(&format!(
            "{}: --plot would keep at least 1.000e15 time points × (2 vectors + time) × 8 B = 21.3 PiB in memory ((TSTOP − TSTART)/TMAX with TSTOP = 1e0 s, TMAX = 1e-15 s), more than the limit of 2.0 GiB",
            net.display()
        )),
        "{err}"
    );
    assert!(err.contains(".options maxmem / --max-memory"), "{err}");
    // Refused before the transient started: no output file, no progress.
    assert!(!csv.exists() && !png.exists());
    std::fs::remove_dir_all(&dir).ok();
}

const PULSE: &str = "t\nv1 a 0 pulse(0 1 0 1n 1n 50u 100u)\nr1 a b 1k\nc1 b 0 10n\n.tran 1u 1m\n";

#[test]
fn normal_runs_pass_and_the_raw_file_matches_the_csv() {
    let dir = scratch("ok");
    let net = dir.join("p.cir");
    std::fs::write(&net, format!("{PULSE}.end\n")).unwrap();
    let (csv, raw, svg) = (dir.join("p.csv"), dir.join("p.raw"), dir.join("p.svg"));
    let o = resona(&["run"], &[&net]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = crate::common::resona()
        .arg("run")
        .arg(&net)
        .arg("-o")
        .arg(&csv)
        .arg("-r")
        .arg(&raw)
        .arg("--raw-ascii")
        .arg("--plot")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // The streamed raw file: the header's point count and every value agree
    // with the CSV (raw values have 16 significant digits: relative 1e-15).
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let text = std::fs::read_to_string(&raw).unwrap();
    assert!(
        text.contains(&format!("\nNo. Points: {}\n", rows.len())),
        "{text:.300}"
    );
    let values: Vec<f64> = text
        .split("Values:\n")
        .nth(1)
        .unwrap()
        .lines()
        .map(|l| l.split('\t').next_back().unwrap().trim().parse().unwrap())
        .collect();
    let flat: Vec<f64> = rows.concat();
    assert_eq!(values.len(), flat.len());
    for (a, b) in values.iter().zip(&flat) {
        assert!((a - b).abs() <= 1e-15 * b.abs(), "{a} vs {b}");
    }
    assert!(!dir.join("p.raw.values.tmp").exists() && !dir.join("p.raw.tmp").exists());
    assert!(svg.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn memory_and_point_limits_from_options_and_flags() {
    let dir = scratch("opts");
    let svg = dir.join("p.svg");
    // At least 1001 points × 3 × 8 B = 24 024 B: refused below that.
    let net = dir.join("small.cir");
    std::fs::write(&net, format!("{PULSE}.options maxmem=20000\n.end\n")).unwrap();
    let o = resona(&["run", "-o", "/dev/null", "--plot"], &[&svg, &net]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("= 23.5 KiB in memory") && stderr(&o).contains("limit of 19.5 KiB"),
        "{}",
        stderr(&o)
    );
    // --max-memory overrides the option.
    let o = resona(
        &["run", "-o", "/dev/null", "--max-memory", "1meg", "--plot"],
        &[&svg, &net],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // Above the estimate but below the 1316 points the pulse edges take
    // (31 584 B): stopped during the run, naming the time point.
    let o = resona(
        &["run", "-o", "/dev/null", "--max-memory", "28000", "--plot"],
        &[&svg, &net],
    );
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("time points kept for --plot take") && err.contains("at t = "),
        "{err}"
    );
    let o = resona(&["run", "-o", "/dev/null", "--max-memory", "lots"], &[&net]);
    assert!(stderr(&o).contains("--max-memory 'lots': expected a positive number of bytes"));
    // .options maxpoints: at least ⌈TSTOP/TMAX⌉ = 1001 points (1e-3/1e-6 rounds up).
    let net = dir.join("points.cir");
    std::fs::write(&net, format!("{PULSE}.options maxpoints=500\n.end\n")).unwrap();
    let o = resona(&["run", "-o", "/dev/null"], &[&net]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains(
            "the run needs at least 1001 time points (TSTOP/TMAX), more than the limit of 500"
        ),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fresp_refuses_orbits_that_cannot_fit() {
    let o = resona(
        &[
            "fresp",
            "tests/data/analytic/rlc_driven.cir",
            "--source",
            "V1",
            "--omega",
            "800:1600:9",
            "--hz",
            "--probe",
            "v(c)",
            "--direction",
            "up",
            "--steps",
            "100000000",
        ],
        &[],
    );
    let err = stderr(&o);
    assert!(!o.status.success());
    // 1 unit in flight × (1e8 + 1) samples × (5 unknowns + ground) × 8 B.
    assert!(
        err.contains("1 periodic orbit(s) of 100000000 steps × (5 unknowns + ground) × 8 B = 4.5 GiB would be held in memory, more than the limit of 2.0 GiB"),
        "{err}"
    );
}
