//! Raw files (`resona run -r`) of `.op`, `.ac`, `.dc`, several analyses and `.step`:
//! read back with the crate's raw reader, and checked against the layout ngspice 39
//! writes for the same decks (`ngspice -b -r x.raw deck.cir` on tests/decks/ac/rc_lowpass
//! and dc/vsweep, its header lines copied below).

use crate::common;

use resona::output::{Plot, Values, read_raw_file};
use rustfft::num_complex::Complex64;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-raw-files-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// `resona run DECK -r RAW [more]`.
fn run(deck: &Path, raw: &Path, more: &[&str]) {
    let out = common::resona()
        .arg("run")
        .arg(deck)
        .arg("-r")
        .arg(raw)
        .args(["-o", scratch("ignored.csv").to_str().unwrap()])
        .args(more)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}: {}",
        deck.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn decks(rel: &str) -> PathBuf {
    common::root().join("tests/decks").join(rel)
}

/// The header (up to `Binary:`) and the byte count after it.
fn split(raw: &Path) -> (String, usize) {
    let b = std::fs::read(raw).unwrap();
    let at = b
        .windows(8)
        .position(|w| w == b"Binary:\n")
        .expect("a Binary: section");
    (
        String::from_utf8(b[..at + 8].to_vec()).unwrap(),
        b.len() - at - 8,
    )
}

/// The header lines that ngspice 39 writes for the same deck, compared line by line
/// except those that differ by design: `Date:` (the run's), `Title:` (ngspice prints it
/// in lower case), `No. Points:` (ngspice pads the count with blanks to rewrite it in
/// place), the `.ac` scale's `grid=3` (ngspice's plotting hint), and Resona's extra
/// `Command:` line (which spicelib/PyLTspice read to pick the dialect).
fn same_layout(ours: &str, ngspice: &str) {
    let keep = |l: &&str| {
        !(l.starts_with("Date:") || l.starts_with("Title:") || l.starts_with("Command:"))
    };
    let norm = |l: &str| {
        let l = l.trim_end();
        l.strip_suffix("\tgrid=3").unwrap_or(l).to_string()
    };
    let a: Vec<String> = ours.lines().filter(keep).map(norm).collect();
    let b: Vec<String> = ngspice.lines().filter(keep).map(norm).collect();
    assert_eq!(a, b);
}

fn complex(p: &Plot, name: &str) -> Vec<Complex64> {
    match &p.vector(name).unwrap().values {
        Values::Complex(c) => c.clone(),
        Values::Real(_) => panic!("{name} is real"),
    }
}

/// `.ac` of the RC low-pass: one complex plot; header and byte count as ngspice's
/// (41 points × 4 variables × 16 B = 2624 B); v(out) = 1/(1 + j f/1 kHz) within 1e-12
/// (a linear solve), i(V1) = −(1 − H)/R.
#[test]
fn ac_raw_is_complex_with_ngspice_layout() {
    let raw = scratch("rc_lowpass.raw");
    run(&decks("ac/rc_lowpass.cir"), &raw, &[]);
    let (head, bytes) = split(&raw);
    same_layout(
        &head,
        "Plotname: AC Analysis\nFlags: complex\nNo. Variables: 4\nNo. Points: 41      \n\
         Variables:\n\t0\tfrequency\tfrequency\tgrid=3\n\t1\tv(in)\tvoltage\n\t2\tv(out)\tvoltage\n\
         \t3\ti(v1)\tcurrent\nBinary:\n",
    );
    assert_eq!(bytes, 2624);
    let plots = read_raw_file(&raw).unwrap();
    assert_eq!(plots.len(), 1);
    let p = &plots[0];
    assert_eq!(p.scale.len(), 41);
    let (vout, iv1) = (complex(p, "v(out)"), complex(p, "i(v1)"));
    let mut worst = 0f64;
    for (k, f) in p.scale.iter().enumerate() {
        let h = 1.0 / Complex64::new(1.0, f / 1e3);
        worst = worst.max((vout[k] - h).norm());
        assert!((vout[k] - h).norm() <= 1e-12, "{f} Hz");
        assert!((iv1[k] + (1.0 - h) / 1e3).norm() <= 1e-15, "{f} Hz");
    }
    eprintln!("ac raw: worst |v(out) − H| = {worst:.1e} (tolerance 1e-12)");
}

/// `.dc V1 2 -2 -0.05`: one real plot, header and bytes as ngspice's (81 × 5 × 8 B =
/// 3240 B) but for the scale's name (`v-sweep`, ngspice `v(v-sweep)`); v(2) = 0.4·V1,
/// i(V1) = −V1/1875 within 1e-13.
#[test]
fn dc_raw_is_real_with_ngspice_layout() {
    let raw = scratch("vsweep.raw");
    run(&decks("dc/vsweep.cir"), &raw, &[]);
    let (head, bytes) = split(&raw);
    same_layout(
        &head.replace("\tv-sweep\t", "\tv(v-sweep)\t"),
        "Plotname: DC transfer characteristic\nFlags: real\nNo. Variables: 5\nNo. Points: 81      \n\
         Variables:\n\t0\tv(v-sweep)\tvoltage\n\t1\tv(1)\tvoltage\n\t2\tv(2)\tvoltage\n\t3\tv(3)\tvoltage\n\
         \t4\ti(v1)\tcurrent\nBinary:\n",
    );
    assert_eq!(bytes, 3240);
    let p = &read_raw_file(&raw).unwrap()[0];
    let v2 = p.vector("v(2)").unwrap().values.real();
    let i = p.vector("i(v1)").unwrap().values.real();
    for (k, s) in p.scale.iter().enumerate() {
        assert!((v2[k] - 0.4 * s).abs() <= 1e-13, "{s}");
        assert!((i[k] + s / 1875.0).abs() <= 1e-13, "{s}");
    }
    assert_eq!(p.scale[0], 2.0);
    assert!((p.scale[80] + 2.0).abs() < 1e-12);
}

/// `.op`: ngspice's layout (no scale: the first node in its place, one point), ASCII
/// with --raw-ascii; the values are the DC ones (README §1: v(1) = 0.25, v(2) = 0.1875,
/// v(3) = −1, v(4) = 0.5; 1e-12).
#[test]
fn op_raw_has_ngspice_layout_in_ascii_too() {
    let raw = scratch("dc_value.raw");
    run(&decks("op/dc_value.cir"), &raw, &["--raw-ascii"]);
    let text = std::fs::read_to_string(&raw).unwrap();
    assert!(
        text.contains("Plotname: Operating Point\nFlags: real\n"),
        "{text}"
    );
    assert!(text.contains("No. Points: 1\n"), "{text}");
    assert!(text.contains("Variables:\n\t0\tv(1)\tvoltage\n"), "{text}");
    assert!(text.contains("\nValues:\n"), "{text}");
    let p = &read_raw_file(&raw).unwrap()[0];
    assert_eq!(p.scale_name, "v(1)");
    assert!((p.scale[0] - 0.25).abs() <= 1e-12);
    for (n, want) in [("v(2)", 0.1875), ("v(3)", -1.0), ("v(4)", 0.5)] {
        let v = p.vector(n).unwrap().values.real()[0];
        assert!((v - want).abs() <= 1e-12, "{n} = {v}");
    }
}

/// A deck with `.op`, `.ac` and `.tran`: one plot per analysis, in the deck's order, in one
/// file (as ngspice writes them).
#[test]
fn several_analyses_give_one_plot_each_in_order() {
    let deck = scratch("three.cir");
    std::fs::write(
        &deck,
        "three analyses\nV1 in 0 DC 1 AC 1\nR1 in out 1k\nC1 out 0 1u\n.op\n.ac dec 2 10 1k\n\
         .tran 10u 100u\n.end\n",
    )
    .unwrap();
    let raw = scratch("three.raw");
    run(&deck, &raw, &[]);
    let plots = read_raw_file(&raw).unwrap();
    let names: Vec<&str> = plots.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        ["Operating Point", "AC Analysis", "Transient Analysis"]
    );
    assert_eq!(plots[1].scale.len(), 5);
    assert!(plots[2].scale.len() > 10);
    assert!(
        !std::fs::read_dir(raw.parent().unwrap()).unwrap().any(|e| e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".part"))
    );
}

/// `.step temp` with `.op`: one Operating Point plot per step, in step order; v(r) =
/// 1 + 3e-3 (T − 27) (README §7, 1e-9).
#[test]
fn step_op_gives_one_plot_per_step() {
    let raw = scratch("step_temp.raw");
    run(&decks("step/temp.cir"), &raw, &[]);
    let plots = read_raw_file(&raw).unwrap();
    assert_eq!(plots.len(), 4);
    for (p, t) in plots.iter().zip([-40.0, 15.0, 70.0, 125.0]) {
        assert_eq!(p.name, "Operating Point");
        let vr = p.vector("v(r)").unwrap().values.real()[0];
        let want = 1.0 + 3e-3 * (t - 27.0);
        assert!((vr - want).abs() <= 1e-9, "T = {t}: {vr} vs {want}");
    }
}
