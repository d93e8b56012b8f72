//! `resona fresp --shard I/N --segments K`: shards are disjoint, cover the
//! sweep, and their rows, concatenated and put in the documented order
//! (every `up` row before every `down` row; up rows by increasing ω, down rows
//! by decreasing ω), are byte for byte the single-machine file with the same
//! `--segments`.

use std::path::Path;

fn fresp(out: &Path, extra: &[&str]) {
    let st = crate::common::resona()
        .args([
            "fresp",
            "netlists/duffing_pair.cir",
            "--source",
            "VDRV",
            "--omega",
            "1000:1500:8",
            "--probe",
            "v(v1),v(v2)",
            "--steps",
            "200",
            "--tol",
            "1e-7",
            "--segments",
            "4",
            "-q",
            "-o",
        ])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
}

/// The merge order: (sweep, omega) with up before down, up by increasing ω
/// and down by decreasing ω.
fn merge_key(line: &str) -> (bool, f64) {
    let mut f = line.split(',');
    let down = f.next().unwrap() == "down";
    let w: f64 = f.next().unwrap().parse().unwrap();
    (down, if down { -w } else { w })
}

#[test]
fn three_shards_of_eight_units_merge_to_the_single_run() {
    let dir = std::env::temp_dir().join(format!("resona-shard-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 2 directions × 4 segments = 8 units; shard i/3 owns units u ≡ i − 1 (mod 3).
    let single = dir.join("single.csv");
    fresp(&single, &[]);
    let mut header = None;
    let mut rows: Vec<String> = Vec::new();
    for i in 1..=3 {
        let out = dir.join(format!("shard{i}.csv"));
        fresp(&out, &["--shard", &format!("{i}/3")]);
        assert!(
            !dir.join(format!("shard{i}.csv.partial")).exists(),
            "journal removed"
        );
        let text = std::fs::read_to_string(&out).unwrap();
        let mut lines = text.lines();
        let h = lines.next().unwrap().to_string();
        assert_eq!(header.get_or_insert(h.clone()), &h, "same columns");
        rows.extend(lines.map(String::from));
    }
    // 8 grid points, segments of ⌊s·8/4⌋: 2 points each; shard 1 owns units
    // 0, 3, 6 (6 rows), shard 2 units 1, 4, 7 (6), shard 3 units 2, 5 (4).
    assert_eq!(rows.len(), 16, "disjoint and complete");
    rows.sort_by(|a, b| {
        let (ka, kb) = (merge_key(a), merge_key(b));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    let merged = format!("{}\n{}\n", header.unwrap(), rows.join("\n"));
    let want = std::fs::read_to_string(&single).unwrap();
    assert_eq!(merged, want, "merged shards == single run, byte for byte");
    std::fs::remove_dir_all(&dir).ok();
}

/// Shard, segment and overlap arguments are checked before any work.
#[test]
fn bad_shard_and_segment_arguments_are_refused() {
    for (args, want) in [
        (&["--shard", "4/3"][..], "bad shard '4/3'"),
        (&["--segments", "0"][..], "--segments 0"),
        (&["--segments", "9"][..], "--segments 9"),
    ] {
        let st = crate::common::resona()
            .args([
                "fresp",
                "tests/data/analytic/rlc_driven.cir",
                "--source",
                "V1",
                "--omega",
                "800:1600:8",
                "--hz",
                "--probe",
                "v(c)",
            ])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert!(!st.status.success(), "{args:?} accepted");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
