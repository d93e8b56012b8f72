//! `resona fresp --resume` after `kill -9`: the resumed run's CSV is byte for
//! byte the uninterrupted run's, finished points are not recomputed, a torn
//! last journal record is dropped, and a journal of other options is refused.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const ARGS: &[&str] = &[
    "fresp",
    "netlists/duffing_pair.cir",
    "--source",
    "VDRV",
    "--omega",
    "1000:1500:12",
    "--probe",
    "v(v1),v(v2)",
    "--steps",
    "300",
    "--tol",
    "1e-8",
    "--segments",
    "2",
];

/// Harmonic balance on the 60-cell chain: slow enough per point (≈ 0.2 s)
/// to be killed mid-run; the spectrum carried from point to point is
/// journaled with each point.
const HB_ARGS: &[&str] = &[
    "fresp",
    "netlists/chain60.cir",
    "--source",
    "VDRV",
    "--omega",
    "1000:1200:8",
    "--probe",
    "v(v1),v(v60)",
    "--hb",
    "--stability-steps",
    "0",
];

fn resona(out: &Path, extra: &[&str]) -> Command {
    resona_with(ARGS, out, extra)
}

fn resona_with(args: &[&str], out: &Path, extra: &[&str]) -> Command {
    let mut c = crate::common::resona();
    c.args(args).arg("-o").arg(out).args(extra);
    c
}

fn ok(o: Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    err
}

fn point_lines(journal: &Path) -> usize {
    std::fs::read_to_string(journal)
        .map(|t| t.lines().filter(|l| l.starts_with("p\t")).count())
        .unwrap_or(0)
}

/// Starts `cmd` and kills it (SIGKILL) once 4 points are in `journal`,
/// well before the end.
fn kill_after_4_points(mut cmd: Command, journal: &Path) {
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while point_lines(journal) < 4 {
        assert!(t0.elapsed() < Duration::from_secs(120), "no journal rows");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the kill"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-resume-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn kill_9_then_resume_equals_an_uninterrupted_run() {
    let dir = scratch("kill");
    let whole = dir.join("whole.csv");
    ok(resona(&whole, &["-q"]).output().unwrap());
    let want = std::fs::read(&whole).unwrap();
    let total = 24; // 12 frequencies × 2 directions

    let out = dir.join("killed.csv");
    let journal = dir.join("killed.csv.partial");
    kill_after_4_points(resona(&out, &["-q"]), &journal);
    assert!(!out.exists(), "killed before writing the CSV");
    let finished = point_lines(&journal);
    assert!(
        (4..total).contains(&finished),
        "{finished} of {total} points journaled"
    );
    // A torn write after the last intact record: half a line, no newline.
    let mut text = std::fs::read_to_string(&journal).unwrap();
    let last = text.lines().last().unwrap().to_string();
    text.push_str(&last[..last.len() / 2]);
    std::fs::write(&journal, &text).unwrap();

    // Other options: refused, the journal untouched.
    let o = resona(&out, &["--resume", "--overlap", "5"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("cannot resume from")
            && err.contains("other options")
            && err.contains("overlap=5"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&journal).unwrap(), text);

    let err = ok(resona(&out, &["--resume"]).output().unwrap());
    let resumed_line = format!(
        "resuming with {finished} finished point(s), {} to go",
        total - finished
    );
    assert!(err.contains(&resumed_line), "{err}");
    assert!(!journal.exists(), "journal removed after success");
    let got = std::fs::read(&out).unwrap();
    assert!(
        got == want,
        "resumed CSV differs from the uninterrupted one:\n{}\nvs\n{}",
        String::from_utf8_lossy(&got),
        String::from_utf8_lossy(&want)
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The same for a harmonic-balance sweep: killed after a few points and
/// resumed from the journaled spectra, the CSV equals the uninterrupted
/// run's byte for byte.
#[test]
fn kill_9_then_resume_of_harmonic_balance_equals_an_uninterrupted_run() {
    let dir = scratch("kill-hb");
    let whole = dir.join("whole.csv");
    ok(resona_with(HB_ARGS, &whole, &["-q"]).output().unwrap());
    let want = std::fs::read(&whole).unwrap();
    let total = 16;
    let out = dir.join("killed.csv");
    let journal = dir.join("killed.csv.partial");
    kill_after_4_points(resona_with(HB_ARGS, &out, &["-q"]), &journal);
    let finished = point_lines(&journal);
    assert!((4..total).contains(&finished), "{finished} of {total}");
    let text = std::fs::read_to_string(&journal).unwrap();
    assert!(
        text.lines()
            .filter(|l| l.starts_with("p\t"))
            .all(|l| l.split('\t').count() == 8),
        "every record carries its spectrum"
    );
    let err = ok(resona_with(HB_ARGS, &out, &["--resume"]).output().unwrap());
    assert!(
        err.contains(&format!("resuming with {finished} finished point(s)")),
        "{err}"
    );
    assert!(std::fs::read(&out).unwrap() == want, "resumed CSV differs");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn resume_needs_an_output_file() {
    let o = crate::common::resona()
        .args(ARGS)
        .arg("--resume")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("--resume needs -o FILE (the journal FILE.partial is next to it)")
    );
}
