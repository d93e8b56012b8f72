//! `resona fresp` end to end on a linear circuit, against the phasor
//! solution, and its CSV contract.

/// Driven series RLC (tests/data/analytic/rlc_driven.cir): |v(c)| over
/// 0.8–1.6 kHz against |1/(1 − ω²LC + jωRC)|. Steps of T/1000 shift the
/// resonance by (ωh)²/12 ≈ 3e-6 relative; the resonant gain 2.4 amplifies
/// that to ≲ 2e-5, so the tolerance is 1e-4.
#[test]
fn fresp_of_rlc_matches_phasor_and_keeps_columns() {
    let dir = std::env::temp_dir().join(format!("resona-fresp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("rlc.csv");
    let st = crate::common::resona()
        .args([
            "fresp",
            "tests/data/analytic/rlc_driven.cir",
            "--source",
            "V1",
            "--omega",
            "800:1600:9",
            "--hz",
        ])
        .args(["--probe", "v(c),v(a)", "-o"])
        .arg(&out)
        .arg("--plot")
        .arg(dir.join("rlc.svg"))
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let mut rdr = csv::Reader::from_path(&out).unwrap();
    let h: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(&h[..5], ["sweep", "omega", "freq_hz", "A(v(c))", "A(v(a))"]);
    assert!(h.contains(&"stable".to_string()));
    let rows: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 18, "9 points up and 9 down");
    let (r, l, c) = (20.0f64, 10e-3f64, 2.2e-6f64);
    for row in &rows {
        let w: f64 = row[1].parse().unwrap();
        let f: f64 = row[2].parse().unwrap();
        assert!((w / (2.0 * std::f64::consts::PI * f) - 1.0).abs() < 1e-12);
        let a: f64 = row[3].parse().unwrap();
        let want = 1.0 / (1.0 - w * w * l * c).hypot(w * r * c);
        assert!((a / want - 1.0).abs() < 1e-4, "ω = {w}: {a} vs {want}");
        assert_eq!(&row[h.iter().position(|x| x == "stable").unwrap()], "true");
    }
    // A linear circuit has no hysteresis: up and down agree.
    for k in 0..9 {
        let up: f64 = rows[k][3].parse().unwrap();
        let down: f64 = rows[17 - k][3].parse().unwrap();
        assert!((up / down - 1.0).abs() < 1e-7, "{up} vs {down}");
    }
    assert!(
        !dir.join("rlc.csv.partial").exists(),
        "journal removed after success"
    );
    // --plot: an SVG with the frequency axis in Hz (--hz) and a curve per sweep.
    let svg = std::fs::read_to_string(dir.join("rlc.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("f (Hz)") && svg.contains("A(v(c)) up"));
    std::fs::remove_dir_all(&dir).ok();
}
