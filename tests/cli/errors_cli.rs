//! `resona run` on broken input: it exits non-zero with a located message on standard
//! error and never panics; a failing transient names the time and the node and keeps
//! the rows it computed.

use std::path::{Path, PathBuf};
use std::process::Output;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/robust")
        .join(name)
}

fn resona(args: &[&str]) -> Output {
    crate::common::resona()
        .args(args)
        .env_remove("RESONA_VENDOR_MODELS")
        .output()
        .expect("run resona")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `resona run FILE`, expecting failure; returns standard error.
#[track_caller]
fn fails(file: &Path, extra: &[&str]) -> String {
    let f = file.to_str().expect("utf-8 path");
    let mut args = vec!["run", f];
    args.extend_from_slice(extra);
    let o = resona(&args);
    let err = stderr(&o);
    assert!(!o.status.success(), "expected failure, stderr:\n{err}");
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("errors_cli");
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir.join(name)
}

#[test]
fn malformed_netlist() {
    let f = data("malformed.cir");
    let err = fails(&f, &[]);
    let want = format!(
        "{}:4:1: error: unknown element letter 'z' in \"z1 out 0 1k\"\n\
         \x20   4 | z1 out 0 1k\n\
         \x20     | ^^\n\
         \x20 hint: 'z' is a MESFET in SPICE, which Resona does not support; \
         supported elements: R C L K V I E F G H B D J Q M S W X\n",
        f.display()
    );
    assert_eq!(err, want);
}

#[test]
fn garbage_bytes() {
    let err = fails(&data("garbage.cir"), &[]);
    assert!(err.contains("garbage.cir:2:"), "{err}");
    assert!(err.contains(": error: "), "{err}");
}

#[test]
fn elaboration_error_quotes_the_line() {
    let err = fails(&data("bad_save.cir"), &[]);
    assert!(
        err.ends_with(
            "bad_save.cir:5:9: error: unknown node 'otu' in output vector 'v(otu)'\n\
             \x20   5 | .save v(otu)\n\
             \x20     |         ^^^\n\
             \x20 hint: did you mean 'out'?\n"
        ),
        "{err}"
    );
    let err = fails(&data("elab_error.cir"), &[]);
    assert!(
        err.contains(
            "parts.inc:3:1: error: undefined parameter 'gian' in 'x1.e1'\n\
             \x20   3 | e1 out 0 in 0 {gian}\n\
             \x20     | ^^\n\
             \x20 hint: did you mean 'gain'?"
        ),
        "{err}"
    );
}

#[test]
fn missing_file() {
    let err = fails(Path::new("no/such/netlist.cir"), &[]);
    assert!(
        err.starts_with("no/such/netlist.cir: error: cannot read netlist: "),
        "{err}"
    );
}

#[test]
fn missing_include_and_include_dirs() {
    let f = data("needs_include.cir");
    let err = fails(&f, &[]);
    assert!(
        err.contains("needs_include.cir:4:10: error: cannot find .include file 'divider.inc'"),
        "{err}"
    );
    assert!(err.contains("hint: tried: "), "{err}");
    // Found through -I, and through RESONA_VENDOR_MODELS.
    let models = data("models");
    let o = resona(&[
        "run",
        f.to_str().unwrap(),
        "-q",
        "-I",
        models.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = String::from_utf8_lossy(&o.stdout);
    assert!(csv.starts_with("time,v(mid)\n0,1e0\n"), "{csv}");
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    let o = crate::common::resona()
        .args(["run", f.to_str().unwrap(), "-q"])
        .env("RESONA_VENDOR_MODELS", &models)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    // Set but empty is unset: not the path "" (which would search the working directory,
    // here the folder that holds divider.inc).
    let o = crate::common::resona()
        .args(["run", f.to_str().unwrap(), "-q"])
        .env("RESONA_VENDOR_MODELS", "")
        .current_dir(&models)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot find .include file 'divider.inc'"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn recursive_include() {
    let err = fails(&data("rec_top.cir"), &[]);
    assert!(err.contains(": error: recursive .include: "), "{err}");
    assert!(
        err.contains("hint: a file may not include itself, directly or indirectly"),
        "{err}"
    );
}

/// The circuit of `tran_fail.cir` has no solution after t = 0.25 ms: the run stops
/// there with "timestep too small", names the node and the elements on it, and the
/// CSV and raw files keep every point computed before.
#[test]
fn failing_transient_keeps_its_rows() {
    let csv_path = scratch("tran_fail.csv");
    let raw_path = scratch("tran_fail.raw");
    let _ = std::fs::remove_file(&csv_path);
    let err = fails(
        &data("tran_fail.cir"),
        &[
            "-o",
            csv_path.to_str().unwrap(),
            "-r",
            raw_path.to_str().unwrap(),
            "--raw-ascii",
        ],
    );
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.contains("tran_fail.cir: timestep too small at t = 2.5000"),
        "{err}"
    );
    assert!(last.contains("node a (connected to r1, b1)"), "{err}");
    let kept = last
        .split("; the ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse::<usize>().ok())
        .expect("row count in the message");
    assert!(
        last.ends_with(&format!("are in {}", csv_path.display())),
        "{err}"
    );

    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("time,v(a)"));
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let (t, v) = l.split_once(',').expect("two columns");
            (t.parse().unwrap(), v.parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), kept);
    assert!(rows.len() > 50, "{} rows", rows.len());
    assert_eq!(rows[0], (0.0, 0.0));
    assert!(rows.windows(2).all(|w| w[1].0 > w[0].0));
    let (t_end, v_end) = *rows.last().unwrap();
    assert!((2.4e-4..2.6e-4).contains(&t_end), "{t_end}");
    // Each row solves v + v^2 + 1000 t = 0 (the root near 0).
    for &(t, v) in &rows {
        let want = (-1.0 + (1.0 - 4000.0 * t).max(0.0).sqrt()) / 2.0;
        assert!((v - want).abs() < 2e-2, "t = {t}: {v} vs {want}");
    }
    assert!(v_end < -0.45, "{v_end}");

    let raw = std::fs::read_to_string(&raw_path).unwrap();
    assert!(raw.contains(&format!("No. Points: {kept}\n")), "{raw:.300}");
}

/// A run without `-o` fails the same way, with the rows on standard output.
#[test]
fn failing_transient_to_stdout() {
    let f = data("tran_fail.cir");
    let o = resona(&["run", f.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("timestep too small at t = 2.5000"), "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.starts_with("time,v(a)\n0,0\n"), "{out:.200}");
    assert!(out.lines().count() > 50);
}

#[test]
fn usage_errors() {
    let o = resona(&["run"]);
    assert!(!o.status.success());
    assert!(!stderr(&o).contains("panicked"));
    let o = resona(&["frobnicate"]);
    assert!(!o.status.success());
    assert!(!stderr(&o).contains("panicked"));
}

/// A behavioural source turning NaN mid-run (sqrt of a negative number after
/// t = 1 ms): the error names the element and the time, exit code 1.
#[test]
fn nan_from_a_device_names_it() {
    let err = fails(&data("tran_nan.cir"), &[]);
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("non-finite value at t = 1.0000"), "{err}");
    assert!(err.contains("element b1 produced NaN or infinity"), "{err}");
}

/// A Jacobian that becomes singular at t = 0.5 ms (the only conductance on
/// node a switches off): the error names the time, the node and its elements.
#[test]
fn singular_jacobian_in_a_transient_names_the_node() {
    let err = fails(&data("tran_singular.cir"), &[]);
    assert!(err.contains("singular matrix at t = 5.0000"), "{err}");
    assert!(err.contains("node a (connected to i1, b1)"), "{err}");
}

/// `resona gen chain --method gear --maxord K` writes the option line;
/// `--maxord` without `--method gear`, or outside 1–6, is refused with a
/// message and a non-zero exit.
#[test]
fn gen_chain_integration_options() {
    let o = resona(&[
        "gen", "chain", "--n", "2", "--method", "gear", "--maxord", "4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("\n.options method=gear maxord=4\n"), "{text}");
    let o = resona(&["gen", "chain", "--n", "2", "--method", "gear"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("\n.options method=gear maxord=2\n"));
    let o = resona(&["gen", "chain", "--n", "2"]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("method="));
    // Options that do not go together: a usage error.
    let o = resona(&["gen", "chain", "--n", "2", "--maxord", "4"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--maxord applies to --method gear"),
        "{}",
        stderr(&o)
    );
    let o = resona(&[
        "gen", "chain", "--n", "2", "--method", "gear", "--maxord", "7",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("7 is not in 1..=6"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
}
