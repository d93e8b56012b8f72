//! `resona merge` of `resona fresp --shard I/N` files reproduces the single-machine file byte
//! for byte: a shard computes its (sweep, segment) units exactly as the single run does, and the
//! merge orders rows as the single run writes them (up by increasing ω, then down by decreasing ω).

#[test]
fn merged_fresp_shards_equal_the_single_run() {
    let d = std::env::temp_dir().join(format!("resona-merge-fresp-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    let run = |extra: &[&str], out: &std::path::Path| {
        let o = crate::common::resona()
            .args([
                "fresp",
                "tests/data/analytic/rlc_driven.cir",
                "--source",
                "V1",
            ])
            .args(["--omega", "800:1600:11", "--hz", "--probe", "v(c),v(a)"])
            .args(["--segments", "3", "--quiet"])
            .args(extra)
            .arg("-o")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let single = d.join("single.csv");
    run(&[], &single);
    // 2 sweeps × 3 segments = 6 units over 4 shards (shard 4 holds units 3 only).
    let mut shards = Vec::new();
    for i in 1..=4 {
        let f = d.join(format!("shard-{i}.csv"));
        run(&["--shard", &format!("{i}/4")], &f);
        shards.push(f);
    }
    let merged = d.join("merged.csv");
    let o = crate::common::resona()
        .args(["merge", "--expect-rows", "22", "-o"])
        .arg(&merged)
        .args(shards.iter().rev())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&single).unwrap()
    );
    // Without shard 2 (units 1 and 5: up segment 1, down segment 2) the sweeps disagree.
    let o = crate::common::resona()
        .args(["merge", "-o"])
        .arg(d.join("bad.csv"))
        .args([&shards[0], &shards[2], &shards[3]])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("sweep is missing omega"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}
