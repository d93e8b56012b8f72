//! Things a new user trips on: `run`'s standard output is one CSV, a large
//! CSV is announced before the run, exit codes (and their documentation),
//! and `--jobs N` on the parallel subcommands.

use std::path::{Path, PathBuf};
use std::process::Output;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("usability-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn resona_in(dir: &Path, args: &[&str]) -> Output {
    crate::common::resona()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("resona runs")
}

fn resona(args: &[&str]) -> Output {
    resona_in(&root(), args)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn run_with_op_and_tran_writes_one_csv_to_stdout() {
    let dir = scratch("op-tran");
    std::fs::write(
        dir.join("rc.cir"),
        "RC with an operating point and a transient\nV1 in 0 DC 1\nR1 in out 1k\nC1 out 0 1u\n.op\n.tran 0.1m 1m\n.end\n",
    )
    .unwrap();
    let o = resona_in(&dir, &["run", "rc.cir"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Standard output parses as one CSV: the header, then rows of numbers.
    let mut r = csv::Reader::from_reader(o.stdout.as_slice());
    assert_eq!(r.headers().unwrap(), vec!["time", "v(in)", "v(out)"]);
    let mut rows = 0;
    for rec in r.records() {
        let rec = rec.expect("every line is a CSV row of the header's width");
        assert_eq!(rec.len(), 3);
        for f in &rec {
            f.parse::<f64>()
                .unwrap_or_else(|_| panic!("'{f}' in {rec:?}"));
        }
        rows += 1;
    }
    assert!(rows > 10, "{rows} rows");
    // The operating point went to standard error.
    let err = stderr(&o);
    assert!(err.contains("# operating point (newton"), "{err}");
    assert!(err.contains("v(out) = 1.000000000e0"), "{err}");
    // With -o, standard output holds the operating point as before.
    let o = resona_in(&dir, &["run", "rc.cir", "-o", "rc.csv", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.starts_with("# operating point") && out.contains("v(in) = 1.000000000e0"),
        "{out}"
    );
}

/// An RC ladder of `sections` sections, every node saved (no `.save`), with
/// steps of at most TMAX = 1 µs up to `tstop`.
fn ladder(sections: usize, tstop: &str, options: &str) -> String {
    let mut s = String::from("RC ladder\nV1 n0 0 PULSE(0 1 0 1n 1n 1 2)\n");
    for k in 1..=sections {
        s += &format!("R{k} n{} n{k} 1k\nC{k} n{k} 0 1n\n", k - 1);
    }
    s += &format!(".tran 1u {tstop} 0 1u\n{options}\n.end\n");
    s
}

#[test]
fn a_large_csv_is_announced_before_the_run() {
    let dir = scratch("csv-size");
    // 200 sections over 30 ms: at least 30 001 rows × 202 columns × 22 B ≈
    // 127 MiB. `.options maxpoints` stops it right after the estimate.
    std::fs::write(
        dir.join("big.cir"),
        ladder(200, "30m", ".options maxpoints=100"),
    )
    .unwrap();
    let o = resona_in(&dir, &["run", "big.cir", "-o", "big.csv"]);
    let err = stderr(&o);
    // The run itself is refused (maxpoints); the warning came first.
    assert_eq!(o.status.code(), Some(1), "{err}");
    let warning = "run: warning: the CSV will take at least 127.1 MiB: 30001 rows ((TSTOP − TSTART)/TMAX + 1 with TSTOP = 3e-2 s, TMAX = 1e-6 s) × 202 columns × ≈ 22 B;";
    assert!(err.contains(warning), "{err}");
    assert!(
        err.contains("keep fewer vectors with .save, or write a binary raw file instead: -r FILE.raw -o /dev/null"),
        "{err}"
    );
    assert!(
        err.find(warning) < err.find("more than the limit of 100"),
        "{err}"
    );
    // A small run: no warning; --verbose shows the estimate all the same.
    std::fs::write(dir.join("small.cir"), ladder(2, "100u", "")).unwrap();
    let o = resona_in(&dir, &["run", "small.cir", "-o", "small.csv", "-v"]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("warning"), "{err}");
    // 101 rows × 4 columns × 22 B = 8 888 B = 8.7 KiB.
    assert!(err.contains("CSV: at least 8.7 KiB: 101 rows"), "{err}");
    // The binary raw file it suggests: 8 bytes per value after the header.
    let o = resona_in(
        &dir,
        &[
            "run",
            "small.cir",
            "-o",
            "small.csv",
            "-r",
            "small.raw",
            "--raw-format",
            "binary",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = std::fs::read_to_string(dir.join("small.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    let raw = std::fs::read(dir.join("small.raw")).unwrap();
    let marker = b"Binary:\n";
    let at = raw.windows(marker.len()).position(|w| w == marker).unwrap() + marker.len();
    assert_eq!(raw.len() - at, rows * 4 * 8);
}

#[test]
fn exit_codes_are_documented_and_hold() {
    // Documented in the top-level help and the README.
    let o = resona(&["--help"]);
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for line in [
        "Exit codes:",
        "0  success",
        "1  an error",
        "2  a usage error",
        "3  an --assert bound was violated (mc",
    ] {
        assert!(help.contains(line), "'{line}' not in:\n{help}");
    }
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    assert!(
        readme.contains("## Exit codes"),
        "README has no exit codes section"
    );
    // Usage errors exit 2: clap's own, and those found after parsing.
    let pair = "netlists/duffing_pair.cir";
    let usage: &[&[&str]] = &[
        &["--no-such-option"],
        &["fresp"],
        &["run", pair, "--plot", "pair.jpg"],
        &["run", pair, "--max-memory", "lots"],
        &[
            "fresp", pair, "--source", "VDRV", "--probe", "v(v1)", "--omega", "2:1:5",
        ],
        &[
            "fresp", pair, "--source", "VDRV", "--probe", "v(v1)", "--omega", "1:2:5", "--resume",
        ],
        &[
            "fresp", pair, "--source", "VDRV", "--probe", "v(v1)", "--omega", "1:2:5", "--jobs",
            "0",
        ],
        &[
            "fresp",
            pair,
            "--source",
            "VDRV",
            "--probe",
            "v(v1)",
            "--omega",
            "1:2:5",
            "--segments",
            "9",
        ],
        &[
            "mc",
            pair,
            "--runs",
            "0",
            "run",
            "--measure",
            "x=max(v(v1))",
        ],
        &[
            "mc",
            pair,
            "--runs",
            "2",
            "--tol",
            "Q=1%",
            "run",
            "--measure",
            "x=max(v(v1))",
        ],
        &[
            "mc",
            pair,
            "--runs",
            "2",
            "run",
            "--measure",
            "x=maximum(v(v1))",
        ],
        &["duffing", "--n", "0", "--omega", "1:2:3"],
        &[
            "compare", pair, "--source", "VDRV", "--omega", "1:2:3", "--probe", "v(v1)",
        ],
        &["gen", "chain", "--n", "0"],
        &["plot", "pair.csv", "--last-periods", "3"],
        &["plot", "pair.csv", "--from", "2", "--to", "1"],
    ];
    for args in usage {
        let o = resona(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    // Bad input exits 1.
    let o = resona(&["run", "no/such/netlist.cir"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
}

/// `--jobs 1` and the default pool give the same bytes.
#[test]
fn jobs_one_gives_the_default_output() {
    let dir = scratch("jobs");
    let clock = root().join("tests/data/watchdog/watchdog_clock.cir");
    let clock = clock.to_str().unwrap();
    let mc_rc = root().join("tests/data/mc/mc_rc.cir");
    let mc_rc = mc_rc.to_str().unwrap();
    // The options, then (for mc) the analysis.
    let runs: &[(&str, &[&str], &[&str])] = &[
        (
            "fresp",
            &[
                "fresp",
                clock,
                "--source",
                "VDRV",
                "--probe",
                "v(out)",
                "--omega",
                "1000:3000:3",
                "--steps",
                "100",
                "-q",
            ],
            &[],
        ),
        (
            "mc",
            &[
                "mc",
                mc_rc,
                "--runs",
                "8",
                "--seed",
                "3",
                "--tol",
                "R=5%,C=5%",
                "-q",
            ],
            &["run", "--measure", "t=when(v(out),0.5,rise)"],
        ),
        (
            "duffing",
            &[
                "duffing",
                "--n",
                "2",
                "--beta",
                "20",
                "--omega",
                "1.9:2.1:9",
                "-q",
            ],
            &[],
        ),
        (
            "compare",
            &[
                "compare",
                "netlists/duffing_pair.cir",
                "--source",
                "VDRV",
                "--omega",
                "1.0:1.2:3",
                "--probe",
                "v(v1),v(v2)",
                "--steps",
                "100",
                "-q",
            ],
            &[],
        ),
    ];
    for (name, args, analysis) in runs {
        let mut outs = Vec::new();
        for jobs in [None, Some("1"), Some("2")] {
            let out = dir.join(format!("{name}-{}.csv", jobs.unwrap_or("default")));
            let mut a: Vec<&str> = args.to_vec();
            let out_s = out.to_str().unwrap().to_string();
            a.extend(["-o", &out_s]);
            if let Some(j) = jobs {
                a.extend(["--jobs", j]);
            }
            a.extend(analysis.iter());
            let o = resona(&a);
            assert!(o.status.success(), "{name} {jobs:?}: {}", stderr(&o));
            outs.push(std::fs::read(&out).unwrap());
        }
        assert!(outs[0].len() > 100, "{name}: {} bytes", outs[0].len());
        assert!(
            outs[1] == outs[0] && outs[2] == outs[0],
            "{name}: --jobs changed the output"
        );
    }
}
