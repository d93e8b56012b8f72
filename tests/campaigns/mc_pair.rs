//! The paper's oscillator pair with 1 % resistors and 5 % capacitors
//! (`netlists/duffing_pair_mc.cir`): a few samples run, the first resonance moves by about
//! the component spread, and the histogram plots are written.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    let mut c = crate::common::resona();
    c.env("RAYON_NUM_THREADS", "2");
    c
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-mc-pair-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn netlist() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("netlists/duffing_pair_mc.cir")
        .display()
        .to_string()
}

fn campaign(out: &Path, extra: &[&str]) -> Vec<Vec<String>> {
    let o = out.display().to_string();
    let n = netlist();
    let mut args = vec!["mc", &n, "--seed", "3", "-o", &o, "-q"];
    args.extend_from_slice(extra);
    // 50 rad/s grid around the first resonance (≈ 1.04/RC = 1076 rad/s), 100 steps a period.
    args.extend_from_slice(&[
        "fresp",
        "--source",
        "VDRV",
        "--omega",
        "900:1300:9",
        "--steps",
        "100",
        "--measure",
        "f1=res(v(v1),1)",
    ]);
    let r = bin().args(&args).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let mut rd = csv::Reader::from_path(out).unwrap();
    rd.records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect()
}

#[test]
fn pair_resonance_moves_with_the_components() {
    // Tolerances overridden to zero: the nominal circuit, no toleranced columns.
    let nominal = campaign(&tmp("nominal.csv"), &["--runs", "1", "--tol", "R=0,C=0"]);
    assert_eq!(nominal[0].len(), 3);
    let f0: f64 = nominal[0][1].parse().unwrap();
    assert!((1000.0..1150.0).contains(&f0), "nominal resonance {f0}");
    let plot = tmp("f1.svg");
    let rows = campaign(
        &tmp("mc.csv"),
        &["--runs", "3", "--plot", &plot.display().to_string()],
    );
    // 24 resistors and 4 capacitors are toleranced.
    assert_eq!(rows[0].len(), 1 + 28 + 1 + 1);
    let mut moved = false;
    for r in &rows {
        let f1: f64 = r[29].parse().unwrap();
        // The cell frequency scales as 1/(RC): 5 % capacitors and 1 % resistors move it by
        // at most about 6 %; 8 % allows for the parabolic refinement on a 50 rad/s grid.
        assert!((f1 / f0 - 1.0).abs() < 0.08, "f1 {f1} against nominal {f0}");
        moved |= (f1 / f0 - 1.0).abs() > 1e-3;
    }
    assert!(moved, "no sample moved the resonance");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg") && svg.len() > 1000);
}
