//! `resona plot` on frequency-response and transient CSVs, overlays and
//! errors; `resona run --plot`.

use crate::common::plot as plot_support;

use plot_support::{check_png, has_all, svg_text, tmp_dir};
use std::path::Path;
use std::process::Output;

fn resona(args: &[&str], dir: &Path) -> Output {
    crate::common::resona()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("resona runs")
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "resona failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn fails_with(out: &Output, msg: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "resona should fail");
    assert!(err.contains(msg), "'{msg}' not in: {err}");
}

/// A circuit-style sweep: up branch drops at ω = 1300, down branch jumps at 1100.
fn write_sweep(path: &Path) {
    let mut s = String::from("sweep,omega,freq_hz,A(v(x1.v)),A(v(x2.v)),stable\n");
    let w: Vec<f64> = (0..30).map(|i| 700.0 + 25.0 * i as f64).collect();
    let upper = |x: f64| 0.2 + 1.5 * ((x - 600.0) / 700.0).powi(2);
    let lower = |x: f64| 300.0 / x;
    for &x in &w {
        let a = if x <= 1300.0 { upper(x) } else { lower(x) };
        s += &format!("up,{x},{},{a},{},1\n", x / std::f64::consts::TAU, 0.5 * a);
    }
    for &x in w.iter().rev() {
        let a = if x >= 1100.0 { lower(x) } else { upper(x) };
        s += &format!(
            "down,{x},{},{a},{},{}\n",
            x / std::f64::consts::TAU,
            0.5 * a,
            u8::from(x != 900.0)
        );
    }
    std::fs::write(path, s).unwrap();
}

fn write_ode(path: &Path) {
    let mut s = String::from("sweep,omega,Q1,Q2,stable\n");
    for dir in ["up", "down"] {
        for i in 0..20 {
            let w = 0.7 + 0.05 * i as f64;
            s += &format!("{dir},{w},{},{},true\n", 1.0 / (w - 0.2), 0.5 / w);
        }
    }
    std::fs::write(path, s).unwrap();
}

fn write_tran(path: &Path) {
    let mut s = String::from("time,v(v1),v(v2),v(drive)\n");
    for i in 0..400 {
        let t = i as f64 * 5e-6;
        let p = std::f64::consts::TAU * 1000.0 * t;
        s += &format!(
            "{t:e},{},{},{}\n",
            p.sin(),
            0.5 * p.cos(),
            0.2 * (2.0 * p).sin()
        );
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn frequency_response_csv_default_output() {
    let d = tmp_dir("cli_sweep");
    write_sweep(&d.join("sweep.csv"));
    let out = resona(&["plot", "sweep.csv"], &d);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stderr).contains("sweep.png"));
    check_png(&d.join("sweep.png"), 1200, 800);
    let out = resona(
        &[
            "plot",
            "sweep.csv",
            "-o",
            "sweep.svg",
            "--title",
            "pair",
            "--logy",
        ],
        &d,
    );
    ok(&out);
    has_all(
        &svg_text(&d.join("sweep.svg"), 1200, 800),
        &[
            "pair",
            "ω (rad/s)",
            "amplitude (V, peak)",
            "A(v(x1.v)), up sweep",
            "A(v(x2.v)), down sweep",
            "jump",
            "unstable (hollow)",
        ],
    );
    let out = resona(
        &[
            "plot",
            "sweep.csv",
            "-o",
            "hz.svg",
            "--x",
            "freq_hz",
            "--y",
            "A(v(x2.v))",
        ],
        &d,
    );
    ok(&out);
    let text = svg_text(&d.join("hz.svg"), 1200, 800);
    has_all(&text, &["f (Hz)", "A(v(x2.v)), up sweep"]);
    assert!(!text.contains("A(v(x1.v))"));
}

#[test]
fn ode_csv_uses_normalised_axes() {
    let d = tmp_dir("cli_ode");
    write_ode(&d.join("ode.csv"));
    ok(&resona(&["plot", "ode.csv", "-o", "ode.svg"], &d));
    has_all(
        &svg_text(&d.join("ode.svg"), 1200, 800),
        &[
            "ω·RC (dimensionless)",
            "Q = A/f",
            "Q1, up sweep",
            "Q2, down sweep",
        ],
    );
}

#[test]
fn transient_csv_plots_waveforms() {
    let d = tmp_dir("cli_tran");
    write_tran(&d.join("pair.csv"));
    ok(&resona(
        &[
            "plot", "pair.csv", "-o", "pair.svg", "--width", "900", "--height", "600",
        ],
        &d,
    ));
    has_all(
        &svg_text(&d.join("pair.svg"), 900, 600),
        &["time (s)", "voltage (V)", "v(v1)", "v(v2)", "v(drive)"],
    );
    ok(&resona(
        &["plot", "pair.csv", "-q", "--y", "v(v1)", "v(v2)"],
        &d,
    ));
    check_png(&d.join("pair.png"), 1200, 800);
}

#[test]
fn two_files_overlay() {
    let d = tmp_dir("cli_overlay");
    write_tran(&d.join("circuit.csv"));
    write_tran(&d.join("ode.csv"));
    ok(&resona(
        &[
            "plot",
            "circuit.csv",
            "ode.csv",
            "-o",
            "o.svg",
            "--y",
            "v(v1)",
        ],
        &d,
    ));
    has_all(
        &svg_text(&d.join("o.svg"), 1200, 800),
        &["circuit vs ode", "circuit: v(v1)", "ode: v(v1)"],
    );
    write_sweep(&d.join("sweep.csv"));
    fails_with(
        &resona(&["plot", "sweep.csv", "ode.csv"], &d),
        "one is a frequency response and the other is not",
    );
}

#[test]
fn errors_name_the_problem() {
    let d = tmp_dir("cli_errors");
    write_tran(&d.join("pair.csv"));
    fails_with(
        &resona(&["plot", "pair.csv", "--y", "v(nope)"], &d),
        "pair.csv: no column 'v(nope)' (the columns are: time, v(v1), v(v2), v(drive))",
    );
    fails_with(
        &resona(&["plot", "pair.csv", "--x", "t"], &d),
        "no column 't'",
    );
    fails_with(
        &resona(&["plot", "pair.csv", "-o", "pair.pdf"], &d),
        "pair.pdf: unknown plot format",
    );
    assert!(!d.join("pair.pdf").exists());
    fails_with(
        &resona(&["plot", "missing.csv"], &d),
        "missing.csv: cannot read",
    );
    std::fs::write(d.join("odd.csv"), "a,b\n1,2\n").unwrap();
    fails_with(
        &resona(&["plot", "odd.csv"], &d),
        "cannot tell what to plot",
    );
    std::fs::write(d.join("bad.csv"), "time,v(a)\n0,1\n1,x\n").unwrap();
    fails_with(
        &resona(&["plot", "bad.csv"], &d),
        "data row 2: column 'v(a)': 'x' is not a number",
    );
    std::fs::write(d.join("noamp.csv"), "sweep,omega,stable\nup,1,1\n").unwrap();
    fails_with(
        &resona(&["plot", "noamp.csv"], &d),
        "no A(...) or Q... columns",
    );
}

#[test]
fn run_plot_writes_the_transient() {
    let d = tmp_dir("cli_run");
    std::fs::write(
        d.join("rc.cir"),
        "* RC low-pass\nV1 in 0 SIN(0 1 1k)\nR1 in out 1k\nC1 out 0 100n\n.tran 10u 3m\n.end\n",
    )
    .unwrap();
    ok(&resona(
        &["run", "rc.cir", "-o", "rc.csv", "--plot", "rc.svg", "-q"],
        &d,
    ));
    has_all(
        &svg_text(&d.join("rc.svg"), 1200, 800),
        &["time (s)", "voltage (V)", "v(out)"],
    );
    ok(&resona(
        &["run", "rc.cir", "-o", "rc.csv", "--plot", "rc.png", "-q"],
        &d,
    ));
    check_png(&d.join("rc.png"), 1200, 800);
    fails_with(
        &resona(&["run", "rc.cir", "--plot", "rc.jpg"], &d),
        "unknown plot format",
    );
}
