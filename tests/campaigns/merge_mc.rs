//! `resona merge` of `resona mc --shard I/N` files (Monte Carlo samples and worst-case corners)
//! reproduces the single-machine file byte for byte: a sample's values depend only on (seed,
//! sample) and the merge orders rows by the first column, as the single run writes them.

use std::path::{Path, PathBuf};

fn mc(args: &[&str], out: &Path) {
    let o = crate::common::resona()
        .arg("mc")
        .arg("-o")
        .arg(out)
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn check(name: &str, args: &[&str], shards: usize, rows: &str) {
    let d = std::env::temp_dir().join(format!("resona-merge-mc-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(d.join("shards")).unwrap();
    let single = d.join("single.csv");
    mc(args, &single);
    for i in 1..=shards {
        let mut a = vec!["--shard"];
        let s = format!("{i}/{shards}");
        a.push(&s);
        a.extend(args);
        mc(&a, &d.join(format!("shards/shard-{i}.csv")));
    }
    let merged: PathBuf = d.join("merged.csv");
    let o = crate::common::resona()
        .args(["merge", "--expect-rows", rows, "-o"])
        .arg(&merged)
        .arg(d.join("shards"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&single).unwrap(),
        "{name}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn merged_samples_equal_the_single_run() {
    check(
        "samples",
        &[
            "tests/data/mc/mc_rc.cir",
            "--runs",
            "20",
            "--seed",
            "7",
            "--tol",
            "R=1%,C=5%",
            "--quiet",
            "run",
            "--measure",
            "tau=when(v(out),0.6321,rise)",
        ],
        3,
        "20",
    );
}

#[test]
fn merged_corners_equal_the_single_run() {
    // Two toleranced resistors: 4 corners over 3 shards.
    check(
        "corners",
        &[
            "tests/data/mc/mc_divider.cir",
            "--worst-case",
            "--tol",
            "R=1%",
            "--quiet",
            "run",
            "--measure",
            "vout=at(v(out),1m)",
        ],
        3,
        "4",
    );
}
