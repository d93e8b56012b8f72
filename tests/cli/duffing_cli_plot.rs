//! `resona duffing --plot`: the frequency-response plot is written next to
//! the CSV, as PNG or SVG by extension, with both sweeps in the legend; an
//! unknown extension is refused before the sweep runs.

use crate::common::plot as plot_support;

use plot_support::{check_png, has_all, svg_text, tmp_dir};

fn duffing(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    crate::common::resona()
        .arg("duffing")
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

const SWEEP: [&str; 12] = [
    "--n",
    "2",
    "--d",
    "0.1",
    "--beta",
    "20",
    "--omega",
    "0.8:2.6:37",
    "-o",
    "ode.csv",
    "-q",
    "--plot",
];

#[test]
fn png_and_svg_plots_of_both_sweeps() {
    let d = tmp_dir("duffing_plot");
    let mut a = SWEEP.to_vec();
    a.push("ode.png");
    let out = duffing(&a, &d);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The default chart size of the plot module.
    check_png(&d.join("ode.png"), 1200, 800);
    let csv = std::fs::read_to_string(d.join("ode.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 37);

    let mut a = SWEEP.to_vec();
    a.push("ode.svg");
    let out = duffing(&a, &d);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = svg_text(&d.join("ode.svg"), 1200, 800);
    has_all(&svg, &["Q1 up", "Q1 down", "Q2 up", "Q2 down", "ω·RC"]);
}

#[test]
fn unknown_plot_extension_is_an_error() {
    let d = tmp_dir("duffing_plot_bad");
    let mut a = SWEEP.to_vec();
    a.push("ode.jpg");
    let out = duffing(&a, &d);
    assert!(!out.status.success());
    assert!(
        !d.join("ode.csv").exists(),
        "the sweep ran before the error"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("jpg") || err.contains("png"), "{err}");
}
