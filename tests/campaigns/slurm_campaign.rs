//! `resona slurm` on a real single-node Slurm cluster: submit a sharded frequency response, lose
//! one shard's result and tear another's, resume, merge, and compare with the single-machine run.
//!
//! The cluster is the one running (`scontrol ping` answers) or, when `RESONA_REQUIRE_SLURM` is
//! set (`.ci/run` sets it), one started by `scripts/local-slurm/start.sh`; if that fails the test
//! fails. Without the variable and without a running cluster the test is skipped, so
//! `cargo test` works on a machine without Slurm.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Instant;

const BIN: &str = env!("CARGO_BIN_EXE_resona");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn cluster_answers() -> bool {
    Command::new("scontrol")
        .arg("ping")
        .output()
        .is_ok_and(|o| o.status.success() && String::from_utf8_lossy(&o.stdout).contains("UP"))
}

/// Whether a cluster is there to test on; starts one when it is required.
fn cluster() -> bool {
    if cluster_answers() {
        return true;
    }
    if std::env::var_os("RESONA_REQUIRE_SLURM").is_none() {
        eprintln!("skipped: no Slurm cluster answers and RESONA_REQUIRE_SLURM is not set");
        return false;
    }
    let st = Command::new("bash")
        .arg(Path::new(ROOT).join("scripts/local-slurm/start.sh"))
        .status()
        .expect("cannot run scripts/local-slurm/start.sh");
    assert!(st.success(), "scripts/local-slurm/start.sh failed ({st})");
    assert!(
        cluster_answers(),
        "the cluster does not answer after start.sh"
    );
    true
}

fn resona(args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(ROOT)
        .args(args)
        .output()
        .expect("cannot run resona")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "exit {}\nstdout: {}\nstderr: {}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn submissions(dir: &Path) -> Vec<Vec<u64>> {
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("campaign.json")).unwrap()).unwrap();
    j["submissions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            s["shards"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap())
                .collect()
        })
        .collect()
}

/// 12 frequencies × 2 sweeps of the driven RLC in 4 segments per sweep (8 work units) on
/// 3 shards, arrays of at most 2 tasks (so the submission is split). Exact comparison: a shard
/// computes its units exactly as the single run does, and merging copies rows byte for byte.
#[test]
fn campaign_submit_lose_resume_merge_matches_single_run() {
    if !cluster() {
        return;
    }
    let t0 = Instant::now();
    let work = std::env::temp_dir().join(format!("resona-slurm-campaign-{}", std::process::id()));
    std::fs::remove_dir_all(&work).ok();
    std::fs::create_dir_all(&work).unwrap();
    let dir = work.join("campaign");
    let d = dir.to_str().unwrap();
    let fresp = [
        "fresp",
        "tests/data/analytic/rlc_driven.cir",
        "--source",
        "V1",
        "--omega",
        "800:1600:12",
        "--hz",
        "--probe",
        "v(c),v(a)",
        "--segments",
        "4",
    ];
    let single = work.join("single.csv");
    let mut args = fresp.to_vec();
    args.extend(["-o", single.to_str().unwrap(), "--quiet"]);
    ok(&resona(&args));

    let mut args = vec![
        "slurm",
        "submit",
        "--shards",
        "3",
        "--max-array-size",
        "2",
        "--time",
        "5",
        "--dir",
        d,
        "--",
    ];
    args.extend(fresp);
    ok(&resona(&args));
    assert_eq!(submissions(&dir), vec![vec![1, 2], vec![3]]);
    let wait = [
        "slurm",
        "status",
        d,
        "--wait",
        "--timeout",
        "40",
        "--poll",
        "0.3",
    ];
    let out = ok(&resona(&wait));
    assert!(
        out.contains("3 shards: done 3, running 0, pending 0, failed 0"),
        "{out}"
    );

    // Lose shard 2's result; tear shard 3's last line (as a copy cut short would).
    let shards = dir.join("shards");
    std::fs::remove_file(shards.join("shard-2.csv")).unwrap();
    let s3 = shards.join("shard-3.csv");
    let mut bytes = std::fs::read(&s3).unwrap();
    bytes.truncate(bytes.len() - 5);
    std::fs::write(&s3, &bytes).unwrap();
    let out = ok(&resona(&["slurm", "status", d]));
    assert!(
        out.contains("done 1, running 0, pending 0, failed 2"),
        "{out}"
    );
    assert!(out.contains("shard 2: no result file"), "{out}");
    assert!(out.contains("shard 3: incomplete result"), "{out}");
    let merged = work.join("merged.csv");
    let m = merged.to_str().unwrap();
    let refused = resona(&["slurm", "merge", d, "-o", m]);
    assert!(!refused.status.success() && !merged.exists());

    ok(&resona(&["slurm", "resume", d]));
    assert_eq!(
        submissions(&dir),
        vec![vec![1, 2], vec![3], vec![2, 3]],
        "only the lost and torn shards are resubmitted"
    );
    let out = ok(&resona(&wait));
    assert!(
        out.contains("done 3, running 0, pending 0, failed 0"),
        "{out}"
    );
    let again = ok(&resona(&["slurm", "resume", d]));
    assert!(again.contains("done 3"), "{again}");
    assert_eq!(submissions(&dir).len(), 3, "nothing left to resubmit");

    ok(&resona(&["slurm", "merge", d, "-o", m]));
    let want = std::fs::read(&single).unwrap();
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        want,
        "merged campaign differs from the single-machine run"
    );
    let merged2 = work.join("merged2.csv");
    ok(&resona(&[
        "merge",
        "-o",
        merged2.to_str().unwrap(),
        shards.to_str().unwrap(),
    ]));
    assert_eq!(std::fs::read(&merged2).unwrap(), want);
    eprintln!("campaign test: {:.1} s", t0.elapsed().as_secs_f64());
    std::fs::remove_dir_all(&work).ok();
}

/// Without the Slurm client on PATH, submit fails with a message saying so (no cluster needed).
#[test]
fn submit_without_sbatch_is_a_clear_error() {
    let work = std::env::temp_dir().join(format!("resona-slurm-nosbatch-{}", std::process::id()));
    std::fs::remove_dir_all(&work).ok();
    let empty = work.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let out = Command::new(BIN)
        .current_dir(ROOT)
        .env("PATH", &empty)
        .args([
            "slurm",
            "submit",
            "--shards",
            "2",
            "--max-array-size",
            "10",
            "--dir",
        ])
        .arg(work.join("c"))
        .args([
            "--", "fresp", "x.cir", "--source", "V1", "--probe", "v(a)", "--omega", "1:2:3",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("sbatch not found"), "{err}");
    // A dry run writes the scripts without Slurm.
    let out = Command::new(BIN)
        .current_dir(ROOT)
        .env("PATH", &empty)
        .args([
            "slurm",
            "submit",
            "--points-per-task",
            "3",
            "--max-array-size",
            "2",
        ])
        .args(["--dry-run", "--dir"])
        .arg(work.join("dry"))
        .args([
            "--",
            "fresp",
            "x.cir",
            "--source",
            "V1",
            "--probe",
            "v(a)",
            "--omega",
            "1:2:9",
            "--segments",
            "3",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // 18 points at 3 per task would be 6 shards, capped at the 6 units (2 sweeps × 3 segments);
    // arrays of 2 tasks → 3 scripts.
    let jobs: Vec<PathBuf> = (1..=3)
        .map(|k| work.join(format!("dry/jobs/array-{k}.sbatch")))
        .collect();
    assert!(jobs.iter().all(|j| j.exists()));
    let s3 = std::fs::read_to_string(&jobs[2]).unwrap();
    assert!(
        s3.contains("SHARD=$(( 5 + SLURM_ARRAY_TASK_ID ))\nN=6\n"),
        "{s3}"
    );
    // Commands that clash with what each task sets are refused.
    for bad in [["-o", "x.csv"], ["--shard", "1/2"], ["--plot", "x.png"]] {
        let out = Command::new(BIN)
            .current_dir(ROOT)
            .args(["slurm", "submit", "--shards", "2", "--dry-run", "--dir"])
            .arg(work.join("bad"))
            .args([
                "--", "fresp", "x.cir", "--source", "V1", "--probe", "v(a)", "--omega", "1:2:3",
            ])
            .args(bad)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{bad:?} accepted");
        assert!(String::from_utf8_lossy(&out.stderr).contains(bad[0]));
    }
    // A command that the subcommand itself would refuse is refused before anything is
    // written: here fresp without its required --source and --probe, and an unknown flag.
    for bad in [
        &["fresp", "x.cir", "--omega", "1:2:3"][..],
        &[
            "fresp", "x.cir", "--source", "V1", "--probe", "v(a)", "--omega", "1:2:3", "--bogus",
        ],
    ] {
        let out = Command::new(BIN)
            .current_dir(ROOT)
            .args(["slurm", "submit", "--shards", "2", "--dry-run", "--dir"])
            .arg(work.join("malformed"))
            .arg("--")
            .args(bad)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{bad:?} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("is not a valid resona command"), "{err}");
        assert!(!work.join("malformed").join("campaign.json").exists());
    }
    std::fs::remove_dir_all(&work).ok();
}

/// A Monte Carlo campaign (20 samples, 7 per task → 3 shards): the options go before `mc`'s
/// nested analysis, and the merged file equals the single-machine run's.
#[test]
fn monte_carlo_campaign_matches_single_run() {
    if !cluster() {
        return;
    }
    let work = std::env::temp_dir().join(format!("resona-slurm-mc-{}", std::process::id()));
    std::fs::remove_dir_all(&work).ok();
    std::fs::create_dir_all(&work).unwrap();
    let dir = work.join("campaign");
    let d = dir.to_str().unwrap();
    let mc = [
        "mc",
        "tests/data/mc/mc_rc.cir",
        "--runs",
        "20",
        "--seed",
        "7",
        "--tol",
        "R=1%,C=5%",
        "run",
        "--measure",
        "tau=when(v(out),0.6321,rise)",
    ];
    let single = work.join("single.csv");
    let mut args = vec!["mc", "-o", single.to_str().unwrap()];
    args.extend(&mc[1..]);
    ok(&resona(&args));
    let mut args = vec![
        "slurm",
        "submit",
        "--points-per-task",
        "7",
        "--dir",
        d,
        "--",
    ];
    args.extend(mc);
    ok(&resona(&args));
    assert_eq!(submissions(&dir), vec![vec![1, 2, 3]]);
    let out = ok(&resona(&[
        "slurm",
        "status",
        d,
        "--wait",
        "--timeout",
        "40",
        "--poll",
        "0.3",
    ]));
    assert!(out.contains("3 shards: done 3"), "{out}");
    let merged = work.join("merged.csv");
    ok(&resona(&[
        "slurm",
        "merge",
        d,
        "-o",
        merged.to_str().unwrap(),
    ]));
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&single).unwrap()
    );
    std::fs::remove_dir_all(&work).ok();
}
