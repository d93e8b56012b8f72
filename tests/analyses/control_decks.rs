//! The `.control` conformance decks (tests/decks/control) run by `resona run` in a scratch
//! folder and compared with their ngspice-39 goldens (`*.out`, and the data file a deck
//! writes) at the tolerances tests/decks/README.md §8 states (each repeated where it is
//! used); and the errors for commands outside the subset.

use crate::common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Output;

fn deck(case: &str) -> PathBuf {
    common::root().join("tests/decks/control").join(case)
}

/// A fresh folder holding a copy of the deck `case.cir` (its data files are written
/// beside it, as ngspice writes them relative to the working directory).
fn scratch(case: &str, text: Option<&str>) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("resona-control-decks-{}", std::process::id()))
        .join(case);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let body = match text {
        Some(t) => t.to_string(),
        None => std::fs::read_to_string(deck(&format!("{case}.cir"))).unwrap(),
    };
    std::fs::write(d.join(format!("{case}.cir")), body).unwrap();
    d
}

/// `resona run CASE.cir` in `dir`.
fn run_in(dir: &Path, case: &str) -> Output {
    common::resona()
        .current_dir(dir)
        .args(["run", &format!("{case}.cir")])
        .output()
        .unwrap()
}

fn run_ok(case: &str, text: Option<&str>) -> (PathBuf, String) {
    let dir = scratch(case, text);
    let out = run_in(&dir, case);
    assert!(
        out.status.success(),
        "{case}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (dir, String::from_utf8(out.stdout).unwrap())
}

/// The `name = value` lines of a printout (a name without blanks, then a number in
/// exponent form after `=`), in order.
fn scalars(text: &str) -> Vec<(String, f64)> {
    text.lines()
        .filter_map(|l| {
            let (n, v) = l.split_once('=')?;
            let n = n.trim();
            let v = v.split_whitespace().next()?;
            if n.contains(' ') || !v.contains('e') {
                return None;
            }
            Some((n.to_string(), v.parse().ok()?))
        })
        .collect()
}

fn golden_out(case: &str) -> String {
    let text = std::fs::read_to_string(deck(&format!("{case}.out"))).unwrap();
    text.split("--- stderr ---").next().unwrap().to_string()
}

/// The vectors of `print` tables, by column name: the values in row order.
fn tables(text: &str) -> HashMap<String, Vec<f64>> {
    let mut out: HashMap<String, Vec<f64>> = HashMap::new();
    let mut names: Vec<String> = Vec::new();
    for l in text.lines() {
        if l.starts_with("Index ") {
            names = l.split_whitespace().skip(1).map(str::to_string).collect();
            for n in &names {
                out.insert(n.clone(), Vec::new());
            }
            continue;
        }
        let f: Vec<&str> = l.split('\t').collect();
        if names.is_empty() || f.len() != names.len() + 1 || f[0].parse::<usize>().is_err() {
            continue;
        }
        for (n, v) in names.iter().zip(&f[1..]) {
            out.get_mut(n).unwrap().push(v.trim().parse().unwrap());
        }
    }
    out
}

/// Four operating points between `alter`/`altermod` runs; README: 1e-9 V (the deck's
/// reltol 1e-9, vntol 1e-12 make Newton's error the tolerance). Also `echo $var` and
/// `show` print as ngspice prints them.
#[test]
fn alter_runs_match_ngspice() {
    let (_, got) = run_ok("alter_runs", None);
    let want = scalars(&golden_out("alter_runs"));
    let have = scalars(&got);
    assert_eq!(want.len(), 8, "golden: {want:?}");
    let names: Vec<&str> = have.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["v(a)", "v(b)"].repeat(4), "{got}");
    let mut worst = 0f64;
    for ((n, w), (_, h)) in want.iter().zip(&have) {
        worst = worst.max((w - h).abs());
        assert!((w - h).abs() <= 1e-9, "{n}: {h} vs ngspice {w}");
    }
    eprintln!("alter_runs: worst difference {worst:.2e} V (tolerance 1e-9)");
    assert!(got.contains("\nfour runs done\n"), "{got}");
    // `print` with numdgt = 10 writes the digits ngspice writes.
    assert!(got.contains("v(a) = 6.6103263439e-01\n"), "{got}");
    for line in [
        " Resistor: Simple linear resistor",
        "     device                    r2",
        "      model                     R",
        " resistance                   200",
    ] {
        assert!(got.contains(line), "missing '{line}' in\n{got}");
    }
}

/// The analog-computer oscillator: `.ic` + `tran ... uic` + `wrdata` in the control
/// block. README: x = cos ωt, y = −sin ωt within 3e-4 V (the trapezoidal phase error
/// (ωh)²/12·ωt at h = 10 µs over 2 periods); against ngspice's file (interpolated at its
/// time points) the same bound. The file's layout is ngspice's: the same header line,
/// each number `% .15e` and a blank.
#[test]
fn analog_computer_wrdata_matches_ngspice() {
    let (dir, _) = run_ok("analog_computer", None);
    let file = dir.join("analog_computer.txt");
    let text = std::fs::read_to_string(&file).unwrap();
    let golden_path = deck("analog_computer.txt");
    let golden = std::fs::read_to_string(&golden_path).unwrap();
    assert_eq!(text.lines().next(), golden.lines().next(), "header line");
    let row = text.lines().nth(5).unwrap();
    assert_eq!(row.len(), golden.lines().nth(5).unwrap().len(), "{row:?}");
    assert!(row.starts_with(' ') && row.ends_with(' '), "{row:?}");
    let (head, rows) = common::read_table(&file);
    assert_eq!(head, ["time", "v(x)", "v(y)"]);
    let (_, want) = common::read_table(&golden_path);
    let w = 1000.0;
    let (mut e_exact, mut e_ng) = (0f64, 0f64);
    for r in &rows {
        let (t, x, y) = (r[0], r[1], r[2]);
        e_exact = e_exact.max((x - (w * t).cos()).abs().max((y + (w * t).sin()).abs()));
    }
    for g in &want {
        let t = g[0];
        let k = rows.partition_point(|r| r[0] < t).clamp(1, rows.len() - 1);
        let (a, b) = (&rows[k - 1], &rows[k]);
        let f = (t - a[0]) / (b[0] - a[0]);
        for c in 1..3 {
            let v = a[c] + f * (b[c] - a[c]);
            e_ng = e_ng.max((v - g[c]).abs());
        }
    }
    eprintln!(
        "analog_computer: {} rows; vs closed form {e_exact:.2e} V, vs ngspice {e_ng:.2e} V (tolerance 3e-4)",
        rows.len()
    );
    assert!(rows.last().unwrap()[0] > 12.566e-3, "runs to TSTOP");
    assert!(e_exact <= 3e-4, "{e_exact}");
    assert!(e_ng <= 3e-4, "{e_ng}");
}

/// `ic v(1)=1` in the control block (not an ngspice 39 command: its golden runs from
/// 0 V): Resona applies it, so with `uic` v(1) = e^(−t/1 ms). Checked at the points of
/// the deck's own `print v(1)[10]` and at TSTOP; 1e-4 V (the trapezoidal error at
/// h = 10 µs is below 1e-5 of the value).
#[test]
fn ic_command_sets_the_initial_condition() {
    let text = std::fs::read_to_string(deck("ic_command.cir"))
        .unwrap()
        .replace(
            "print v(1)[10]",
            "print v(1)[10]\nprint time[10]\nprint v(1)[0]\nlet n = length(time) - 1\nprint time[n] v(1)[n]",
        );
    let (_, got) = run_ok("ic_command", Some(&text));
    let s: HashMap<String, f64> = scalars(&got).into_iter().collect();
    let (v10, t10) = (s["v(1)[10]"], s["time[10]"]);
    assert!(t10 > 0.0, "{got}");
    assert!((v10 - (-t10 / 1e-3).exp()).abs() <= 1e-4, "{got}");
    assert!((s["v(1)[0]"] - 1.0).abs() <= 1e-12, "{got}");
    let (tn, vn) = (s["time[n]"], s["v(1)[n]"]);
    assert!((tn - 1e-3).abs() < 1e-9, "{got}");
    assert!((vn - (-1f64).exp()).abs() <= 1e-4, "{vn}");
    eprintln!(
        "ic_command: v(1)({t10:e}) = {v10} (e^-t/tau = {}), v(1)(1 ms) = {vn}",
        (-t10 / 1e-3).exp()
    );
}

/// `linearize` onto the TSTEP grid, `fft` with the default (hanning) window and with
/// `specwindow=none`, `setplot`: every number the deck prints against ngspice's.
/// README: 2e-5 (linearize interpolates the 1 µs points; ngspice's and Resona's time
/// points differ).
#[test]
fn linearize_fft_matches_ngspice() {
    let (_, got) = run_ok("linearize_fft", None);
    let want = scalars(&golden_out("linearize_fft"));
    let have = scalars(&got);
    let names = |v: &[(String, f64)]| v.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&have), names(&want), "{got}");
    let mut worst = 0f64;
    for ((n, w), (_, h)) in want.iter().zip(&have) {
        let d = (w - h).abs() / w.abs().max(1.0);
        worst = worst.max(d);
        assert!(d <= 2e-5, "{n}: {h} vs ngspice {w}");
    }
    eprintln!(
        "linearize_fft: {} values, worst difference {worst:.2e} (tolerance 2e-5)",
        have.len()
    );
    for line in [
        "FFT: Time span: 0.00798438 s, input length: 512, zero padding: 0",
        "FFT: Frequency resolution: 125.245 Hz, output length: 257",
    ] {
        assert!(got.contains(line), "missing '{line}' in\n{got}");
    }
}

/// `meas` after `tran`, `let` on the results, `echo $&var`; README: 1e-5 relative.
#[test]
fn meas_control_matches_ngspice() {
    let (_, got) = run_ok("meas_control", None);
    let want = scalars(&golden_out("meas_control"));
    let have: HashMap<String, f64> = scalars(&got).into_iter().collect();
    assert_eq!(want.len(), 5, "{want:?}");
    for (n, w) in &want {
        let h = have.get(n).unwrap_or_else(|| panic!("no {n} in\n{got}"));
        let d = (h - w).abs() / w.abs();
        eprintln!("meas_control: {n} = {h:e} (ngspice {w:e}, {d:.1e})");
        assert!(d <= 1e-5, "{n}: {h} vs ngspice {w}");
    }
    // The extra values of TRIG/TARG too.
    assert!(got.contains("targ=  2.30258"), "{got}");
    assert!(
        got.contains("\nrise/half = 3.16992 (ln 9/ln 2 = 3.169925)\n"),
        "{got}"
    );
}

/// `let` arithmetic on an `.ac` result, `mag db ph real imag`, `units=degrees`, `mean`,
/// `length`, `echo`; the `print` tables as ngspice lays them out. README: 1e-5 relative
/// (7 printed digits); `check` (m² − re² − im², round-off) within 1e-15.
#[test]
fn vectors_match_ngspice() {
    let (_, got) = run_ok("vectors", None);
    let golden = golden_out("vectors");
    let (want, have) = (tables(&golden), tables(&got));
    for n in ["frequency", "m", "d", "p", "re", "im", "pdeg"] {
        let (w, h) = (&want[n], &have[n]);
        assert_eq!(w.len(), 5, "{n}");
        assert_eq!(h.len(), w.len(), "{n}: {got}");
        for (a, b) in w.iter().zip(h) {
            assert!((a - b).abs() <= 1e-5 * a.abs(), "{n}: {b} vs ngspice {a}");
        }
    }
    assert!(have["check"].iter().all(|c| c.abs() <= 1e-15), "{got}");
    // The closed form: phase in degrees = −atan(f/fc).
    for (f, p) in have["frequency"].iter().zip(&have["pdeg"]) {
        let exact = -(f / 1e3).atan().to_degrees();
        assert!((p - exact).abs() <= 1e-5 * exact.abs(), "{p} vs {exact}");
    }
    // The layout lines (the title line differs: ngspice prints it in lower case).
    let rule = "-".repeat(80);
    for line in [
        "Index   frequency       m               d",
        "Index   frequency       p               re",
        "Index   frequency       im",
        "0\t1.000000e+02\t9.950372e-01\t-4.32137e-02",
        rule.as_str(),
        "\u{c}",
        "fc = 1000 Hz",
        "mean_m = 6.113243e-01",
        "length(frequency) = 5.000000e+00",
    ] {
        assert!(golden.lines().any(|l| l == line), "golden lacks {line:?}");
        assert!(got.lines().any(|l| l == line), "missing {line:?} in\n{got}");
    }
}

/// A command outside the subset stops the deck before anything runs, naming the command
/// and its line.
#[test]
fn commands_outside_the_subset_are_errors_naming_command_and_line() {
    for (case, body, cmd, line) in [
        (
            "foreach_loop",
            "foreach loop\nR1 a 0 1k\nI1 0 a 1m\n.control\nop\nforeach v 1 2 3\necho $v\nend\n.endc\n.end\n",
            "foreach",
            6,
        ),
        (
            "unknown_cmd",
            "unknown command\nR1 a 0 1k\nI1 0 a 1m\n.control\nop\nprint v(a)\nfrobnicate v(a)\n.endc\n.end\n",
            "frobnicate",
            7,
        ),
        (
            "shell_cmd",
            "shell\nR1 a 0 1k\nI1 0 a 1m\n.control\nshell ls\n.endc\n.end\n",
            "shell",
            5,
        ),
    ] {
        let dir = scratch(case, Some(body));
        let out = run_in(&dir, case);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{case}: exit 0\n{err}");
        assert!(
            err.contains(&format!("{case}.cir:{line}:")),
            "{case}: no file:line in\n{err}"
        );
        assert!(
            err.contains(&format!("'{cmd}'")),
            "{case}: command not named in\n{err}"
        );
        assert!(out.stdout.is_empty(), "{case}: something ran");
    }
}

/// An error while the block runs (a vector that does not exist) names the command, its
/// line and the vector, and exits non-zero.
#[test]
fn a_failing_command_names_its_line() {
    let body = "bad vector\nR1 a 0 1k\nI1 0 a 1m\n.control\nop\nprint v(nosuch)\n.endc\n.end\n";
    let dir = scratch("bad_vector", Some(body));
    let out = run_in(&dir, "bad_vector");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("bad_vector.cir:6:1: print:"), "{err}");
    assert!(err.contains("v(nosuch)"), "{err}");
}

/// `write` in the block: the current plot as a raw file that the raw reader reads back
/// (binary by default, ASCII under `set filetype=ascii`); `-r` holds every plot made.
#[test]
fn write_and_raw_hold_the_control_plots() {
    let body = "write\nV1 in 0 DC 1 AC 1\nR1 in out 1k\nC1 out 0 1u\n.control\nop\nwrite op.raw\n\
                ac lin 5 100 500\nwrite ac.raw v(out)\nset filetype=ascii\nwrite ac_ascii.raw\n.endc\n.end\n";
    let dir = scratch("write_raw", Some(body));
    let out = common::resona()
        .current_dir(&dir)
        .args(["run", "write_raw.cir", "-r", "all.raw"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let op = resona::output::read_raw_file(&dir.join("op.raw")).unwrap();
    assert_eq!(op[0].name, "Operating Point");
    assert_eq!(op[0].scale_name, "v(in)");
    assert_eq!(op[0].scale, vec![1.0]);
    assert_eq!(op[0].vector("v(out)").unwrap().values.real(), vec![1.0]);
    let ac = resona::output::read_raw_file(&dir.join("ac.raw")).unwrap();
    assert_eq!(ac[0].name, "AC Analysis");
    assert_eq!(ac[0].vectors.len(), 1);
    let ascii = std::fs::read(dir.join("ac_ascii.raw")).unwrap();
    assert!(String::from_utf8_lossy(&ascii).contains("\nValues:\n"));
    let back = resona::output::read_raw(&ascii).unwrap();
    for (k, f) in back[0].scale.iter().enumerate() {
        let h =
            1.0 / rustfft::num_complex::Complex64::new(1.0, 2.0 * std::f64::consts::PI * f * 1e-3);
        let v = back[0].vector("v(out)").unwrap().values.at(k);
        assert!((v - h).norm() <= 1e-12, "{f} Hz: {v} vs {h}");
    }
    let all = resona::output::read_raw_file(&dir.join("all.raw")).unwrap();
    let names: Vec<&str> = all.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["Operating Point", "AC Analysis"]);
}

/// `run` (the deck's `.dc` line), `dc` in the block, `wrdata` without `wr_singlescale`
/// (the scale before every vector, as ngspice 39), `hardcopy` and `plot` to SVG files,
/// `rusage`, and `quit` (nothing after it runs). The divider gives v(2) = V1/2 exactly
/// (1e-12).
#[test]
fn run_dc_wrdata_plot_and_quit() {
    let body = "divider\nV1 1 0 DC 0\nR1 1 2 1k\nR2 2 0 1k\n.dc V1 0 2 0.5\n.control\nrun\n\
                wrdata two.txt v(1) v(2)\ndc V1 0 1 0.25\nprint v(2)\nhardcopy div.svg v(2) v(1)\n\
                plot v(2) vs v(1)\nrusage\nsetplot dc1\nprint length(v(2))\nquit\necho after quit\n.endc\n.end\n";
    let (dir, got) = run_ok("run_dc", Some(body));
    let text = std::fs::read_to_string(dir.join("two.txt")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 5, "{text}");
    for r in &rows {
        assert_eq!(r.len(), 4, "scale, v(1), scale, v(2): {text}");
        assert_eq!(r[0], r[2]);
        assert!(
            (r[1] - r[0]).abs() <= 1e-12 && (r[3] - r[0] / 2.0).abs() <= 1e-12,
            "{r:?}"
        );
    }
    let t = tables(&got);
    assert_eq!(t["v-sweep"], [0.0, 0.25, 0.5, 0.75, 1.0], "{got}");
    for (s, v) in t["v-sweep"].iter().zip(&t["v(2)"]) {
        assert!((v - s / 2.0).abs() <= 1e-12, "{got}");
    }
    assert!(got.contains("\nlength(v(2)) = 5.000000e+00\n"), "{got}");
    assert!(got.contains("Total elapsed time (seconds) = "), "{got}");
    assert!(!got.contains("after quit"), "{got}");
    for svg in ["div.svg", "run_dc.plot1.svg"] {
        let s = std::fs::read_to_string(dir.join(svg)).unwrap();
        assert!(s.starts_with("<svg") || s.contains("<svg"), "{svg}");
        assert!(s.contains("v(2)"), "{svg}: no legend for v(2)");
    }
}
