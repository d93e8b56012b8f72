//! `--resume` belongs to every file the netlist read: a run killed part-way,
//! whose `.include`d file then changes, is refused rather than resumed with
//! stale points; with the file as it was, it resumes (fresp and mc).

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("resume-inputs-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run<S: AsRef<OsStr>>(dir: &Path, args: &[S]) -> Output {
    crate::common::resona()
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// Starts `args` in `dir` and kills it (SIGKILL) once `journal` holds
/// `rows` rows counted by `count`; the run cannot finish first (its last
/// unit takes tens of seconds or hours).
fn kill_after<S: AsRef<OsStr>>(
    dir: &Path,
    args: &[S],
    journal: &Path,
    rows: usize,
    count: fn(&str) -> usize,
) {
    let mut child = crate::common::resona()
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        let n = std::fs::read_to_string(journal).map_or(0, |t| count(&t));
        if n >= rows {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(300), "no journal rows");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the kill"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

/// The RC low-pass of `tests/data/watchdog/watchdog_clock.cir` with its resistor in
/// an included file.
const CLOCK_RC: &str = "RC low-pass, R from rc.inc, beside an unconnected clock
.include rc.inc
VDRV in 0 SIN(0 1 159.15)
R1 in out {RVAL}
C1 out 0 1u
VCLK clk 0 PULSE(0 1 0 1u 1u 49u 100u)
RCLK clk 0 1k
.tran 1m 10m
.end
";

#[test]
fn fresp_refuses_a_journal_whose_included_file_changed() {
    let dir = scratch("fresp");
    std::fs::write(dir.join("rc.cir"), CLOCK_RC).unwrap();
    std::fs::write(dir.join("rc.inc"), ".param RVAL=1k\n").unwrap();
    // Down sweep 3001, 2001, 1001 (milliseconds each), then 1 rad/s (tens of
    // seconds): killed once the three fast points are journaled.
    let args = |out: &str, extra: &[&'static str]| -> Vec<String> {
        let mut a: Vec<String> = [
            "fresp",
            "rc.cir",
            "--source",
            "VDRV",
            "--probe",
            "v(out)",
            "--steps",
            "100",
            "--omega",
            "1:3001:4",
            "--direction",
            "down",
            "-q",
            "-o",
        ]
        .map(String::from)
        .to_vec();
        a.push(out.to_string());
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let journal = dir.join("killed.csv.partial");
    let points = |t: &str| t.lines().filter(|l| l.starts_with("p\t")).count();
    let killed = args("killed.csv", &["--unit-timeout", "none"]);
    kill_after(&dir, &killed, &journal, 3, points);

    // The included file changes: refused, the journal left as it was.
    std::fs::write(dir.join("rc.inc"), ".param RVAL=2k\n").unwrap();
    let before = std::fs::read(&journal).unwrap();
    let resume = args("killed.csv", &["--resume", "--unit-timeout", "1"]);
    let o = run(&dir, &resume);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("it was written for a different netlist (the netlist, a file it includes, or the version of resona has changed)"),
        "{err}"
    );
    assert_eq!(std::fs::read(&journal).unwrap(), before);
    assert!(!dir.join("killed.csv").exists());

    // Back as it was: resumed (the slow point now times out), and the file
    // is that of an uninterrupted run.
    std::fs::write(dir.join("rc.inc"), ".param RVAL=1k\n").unwrap();
    let o = run(&dir, &resume);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = run(&dir, &args("whole.csv", &["--unit-timeout", "1"]));
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let resumed = std::fs::read_to_string(dir.join("killed.csv")).unwrap();
    assert_eq!(
        resumed,
        std::fs::read_to_string(dir.join("whole.csv")).unwrap()
    );
    assert_eq!(resumed.lines().count(), 5, "{resumed}");
}

/// The worst-case deck of `tests/data/watchdog/watchdog_corner.cir` with its resistor
/// in an included file: corners 0–2 take milliseconds, corner 3 hours.
const CORNER_RC: &str = "RC low-pass, R from rc.inc; corner 3 runs for hours
.include rc.inc
.param A={aunif(0.5, 0.5)} B={aunif(0.5, 0.5)}
V1 in 0 PULSE(0 1 0 1n 1n 1 2)
R1 in out {RVAL}
C1 out 0 1u
.tran 10u {1m + 1k*A*B} 0 10u
.end
";

#[test]
fn mc_refuses_a_journal_whose_included_file_changed() {
    let dir = scratch("mc");
    std::fs::write(dir.join("rc.cir"), CORNER_RC).unwrap();
    std::fs::write(dir.join("rc.inc"), ".param RVAL=1k\n").unwrap();
    let args = |out: &'static str, extra: &[&'static str]| -> Vec<&'static str> {
        let mut a = vec!["mc", "rc.cir", "--worst-case", "-q", "-o", out];
        a.extend(extra);
        a.extend(["run", "--measure", "v=max(v(out))"]);
        a
    };
    let journal = dir.join("killed.csv.partial");
    // Fingerprint and header, then one line per corner.
    let corners = |t: &str| t.lines().count().saturating_sub(2);
    kill_after(&dir, &args("killed.csv", &[]), &journal, 3, corners);

    std::fs::write(dir.join("rc.inc"), ".param RVAL=2k\n").unwrap();
    let resume = args("killed.csv", &["--resume", "--unit-timeout", "1"]);
    let o = run(&dir, &resume);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("belongs to a different campaign (changed: the content of the netlist or of a file it includes)"),
        "{err}"
    );
    assert!(!dir.join("killed.csv").exists());

    std::fs::write(dir.join("rc.inc"), ".param RVAL=1k\n").unwrap();
    let o = run(&dir, &resume);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let o = run(&dir, &args("whole.csv", &["--unit-timeout", "1"]));
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let resumed = std::fs::read_to_string(dir.join("killed.csv")).unwrap();
    assert_eq!(
        resumed,
        std::fs::read_to_string(dir.join("whole.csv")).unwrap()
    );
    assert!(
        resumed.ends_with("3,,timeout: the unit exceeded --unit-timeout of 1 s\n"),
        "{resumed}"
    );
}
