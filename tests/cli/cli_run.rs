//! `resona run` end to end: CSV header and rows, raw file, op printout.

use std::process::Command;

use crate::common;

fn resona() -> Command {
    crate::common::resona()
}

#[test]
fn run_writes_csv_with_spice_vector_names() {
    let dir = std::env::temp_dir().join(format!("resona-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("rc.csv");
    let raw = dir.join("rc.raw");
    let out = resona()
        .args(["run", "tests/data/analytic/rc_step.cir", "-o"])
        .arg(&csv)
        .arg("-r")
        .arg(&raw)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("accepted")
            && stderr.contains("Newton iterations")
            && stderr.contains("unknowns")
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    // No .save: every node voltage, in order of appearance.
    assert_eq!(lines.next(), Some("time,v(in),v(out)"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 50);
    let last = rows.last().unwrap();
    assert!((last[0] - 5e-3).abs() < 1e-12, "ends at TSTOP");
    assert!((last[2] - (1.0 - (-5.0f64).exp())).abs() < 1e-4);
    // Raw file, binary by default: header fields, then 8 B per value (time and two
    // vectors per point).
    let bytes = std::fs::read(&raw).unwrap();
    let marker = b"Binary:\n";
    let at = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("a binary raw file")
        + marker.len();
    let raw_text = String::from_utf8_lossy(&bytes[..at]);
    assert!(raw_text.contains("Plotname: Transient Analysis"));
    assert!(raw_text.contains("No. Variables: 3"));
    assert!(raw_text.contains(&format!("No. Points: {}", rows.len())));
    assert!(raw_text.contains("\t1\tv(in)\tvoltage"));
    assert!(raw_text.contains("\nDate: ") && raw_text.contains("\nCommand: resona "));
    assert_eq!(bytes.len() - at, rows.len() * 3 * 8);
    // --raw-ascii: the same header with `Values:`.
    let out = resona()
        .args(["run", "tests/data/analytic/rc_step.cir", "-q", "-o"])
        .arg(&csv)
        .arg("-r")
        .arg(&raw)
        .arg("--raw-ascii")
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(&raw).unwrap();
    assert!(text.contains("\nValues:\n") && text.contains("No. Variables: 3"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn run_prints_operating_point() {
    let out = resona()
        .args(["run", "tests/data/analytic/controlled.cir"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("v(3) = 1.000000000e0"), "{s}");
    assert!(s.contains("i(vsense) = 1.000000000e-3"), "{s}");
}

#[test]
fn bad_netlist_fails_with_location() {
    let dir = std::env::temp_dir().join(format!("resona-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.cir");
    std::fs::write(&f, "title\nR1 a 0 1k\nX1 a b nosuch\n.end\n").unwrap();
    let out = resona().arg("run").arg(&f).output().unwrap();
    assert!(!out.status.success());
    let s = String::from_utf8_lossy(&out.stderr);
    assert!(
        s.contains("bad.cir:3") && s.contains("unknown subcircuit 'nosuch'"),
        "{s}"
    );
    assert!(!s.contains("panicked"));
    std::fs::remove_dir_all(&dir).ok();
}

/// `resona run` on the vendor pair at ω·RC = 1.75 with TMAX = T/1000 for 15
/// periods (0.052 s): the trapezoidal rule's ringing collapses the step at
/// t ≈ 0.0442 s; with default options the run completes and its summary
/// names the switch to Gear-2 and the return, and with `.options
/// method=trap` it stops there, exit status non-zero.
#[test]
fn run_reports_the_automatic_switch_to_gear() {
    needs_vendor_models!();
    let dir = std::env::temp_dir().join(format!("resona-cli-switch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string("netlists/duffing_pair_vendor.cir").unwrap();
    assert!(text.contains("WN=1.08") && text.contains("\n.tran {T/100} {100*T} 0 {T/100}\n"));
    let text = text.replace("WN=1.08", "WN=1.75").replace(
        ".tran {T/100} {100*T} 0 {T/100}",
        ".tran {T/1000} {15*T} 0 {T/1000}",
    );
    let run = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        resona()
            .arg("run")
            .arg(&p)
            .arg("-I")
            .arg(common::vendor_dir())
            .arg("-o")
            .arg(dir.join("out.csv"))
            .output()
            .unwrap()
    };
    let out = run("pair.cir", &text);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let line = stderr
        .lines()
        .find(|l| l.starts_with("transient: switched to Gear-2 at t = 4.41"))
        .unwrap_or_else(|| panic!("no switch reported:\n{stderr}"));
    assert!(
        line.contains("growing trapezoidal ringing at v(x")
            && line.contains("back to trapezoidal at t = "),
        "{line}"
    );
    let trap = text.replace(
        ".options reltol=1e-4 abstol=1e-6",
        ".options reltol=1e-4 abstol=1e-6 method=trap",
    );
    assert_ne!(trap, text);
    let out = run("pair_trap.cir", &trap);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "method=trap completed:\n{stderr}");
    assert!(
        stderr.contains("timestep too small at t = 4.41"),
        "{stderr}"
    );
    assert!(!stderr.contains("switched to Gear-2"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
