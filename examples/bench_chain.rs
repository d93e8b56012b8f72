//! Benchmark: transients of the chain of n coupled Duffing cells, Resona against
//! ngspice on the same netlist.
//!
//!     cargo run --release --example bench_chain -- [CASE...] [--periods N] [--ref] [--gear K [--ngspice-gear]]
//!
//! Cases: `ideal60` (n = 60, ideal op-amps), `behavioral60` (Resona's
//! TL082/AD633-like models), `vendor2`, `vendor10`, `vendor60` (the vendors'
//! macromodels; vendor60 is long), `scaling` (time per accepted step of the
//! ideal chain for n = 2 … 240). Default: ideal60 behavioral60 vendor2 vendor10.
//! Every case runs 200 drive periods (`--periods`) at ω = 1.08/RC with TMAX =
//! T/100, d = 0.05. Each simulation runs as a child process (Resona: this
//! program with `--child`; ngspice: `ngspice -b` when it is on the PATH), so
//! wall time and peak memory (VmHWM, polled from /proc) are per run.
//! Amplitudes are those of V1 and Vn at the drive frequency over the last 10
//! periods; with `--ref` each case also runs Resona at T/1000 and reports
//! both simulators' errors against it. `--gear K` runs Resona with `.options
//! method=gear maxord=K` (ngspice keeps its default, the trapezoidal rule,
//! unless `--ngspice-gear` gives it the same options; the reference stays
//! trapezoidal). The vendor models are read from
//! `$RESONA_VENDOR_MODELS` (default ../shared/vendor-models).

use resona::analysis::{System, transient};
use resona::elaborate::AnalysisRequest;
use resona::fourier::fourier_amplitude;
use resona::generate::{ChainModel, ChainSpec, chain_netlist};
use resona::load::load_netlist;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const RC: f64 = 10e3 * 96.4e-9;
const WN: f64 = 1.08;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn vendor_dir() -> PathBuf {
    std::env::var_os("RESONA_VENDOR_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/vendor-models"))
}

/// What one child run measured.
#[derive(Default, Clone)]
struct Measured {
    wall: f64,
    peak_mib: f64,
    a1: f64,
    an: f64,
    steps: usize,
}

/// Runs `cmd`, polling its peak resident memory; returns (wall s, peak MiB, stdout).
fn run_child(mut cmd: Command) -> Result<(f64, f64, String), String> {
    let start = Instant::now();
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot start {cmd:?}: {e}"))?;
    // Drain stdout while the child runs: a child that writes more than a
    // pipe holds (ngspice's warnings) would otherwise block forever.
    let reader = child.stdout.take().map(|mut o| {
        std::thread::spawn(move || {
            use std::io::Read;
            let mut out = String::new();
            let _ = o.read_to_string(&mut out);
            out
        })
    });
    let status_path = format!("/proc/{}/status", child.id());
    let mut peak_kib = 0u64;
    let status = loop {
        if let Ok(s) = std::fs::read_to_string(&status_path) {
            for l in s.lines() {
                if let Some(v) = l.strip_prefix("VmHWM:") {
                    let kib: u64 = v.trim().trim_end_matches("kB").trim().parse().unwrap_or(0);
                    peak_kib = peak_kib.max(kib);
                }
            }
        }
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => return Err(e.to_string()),
        }
    };
    let wall = start.elapsed().as_secs_f64();
    let out = reader.and_then(|r| r.join().ok()).unwrap_or_default();
    if !status.success() && out.is_empty() {
        return Err(format!("{cmd:?} failed ({status})"));
    }
    Ok((wall, peak_kib as f64 / 1024.0, out))
}

fn amplitudes(t: &[f64], v1: &[f64], vn: &[f64], periods: usize) -> (f64, f64) {
    let period = std::f64::consts::TAU * RC / WN;
    let w = std::f64::consts::TAU / period;
    let t0 = (periods.saturating_sub(10)) as f64 * period;
    let k = periods.min(10);
    (
        fourier_amplitude(t, v1, w, t0, k, 1).unwrap_or(f64::NAN),
        fourier_amplitude(t, vn, w, t0, k, 1).unwrap_or(f64::NAN),
    )
}

/// The child: runs the netlist's .tran in-process and prints
/// `steps a1 an` on standard output.
fn child(netlist: &Path, n: usize, periods: usize) -> Result<(), String> {
    let el = load_netlist(netlist, &[vendor_dir(), root().join("netlists")])
        .map_err(|e| e.to_string())?;
    let tran = el
        .analyses
        .iter()
        .find_map(|a| match a {
            AnalysisRequest::Tran(t) => Some(t.clone()),
            _ => None,
        })
        .ok_or("no .tran")?;
    let i1 = el.circuit.node("v1").ok_or("no v1")?;
    let iname = format!("v{n}");
    let i_n = el.circuit.node(&iname).ok_or("no vn")?;
    let mut sys = System::new(el.circuit, el.options).map_err(|e| e.to_string())?;
    let (mut t, mut v1, mut vn) = (Vec::new(), Vec::new(), Vec::new());
    transient(&mut sys, &tran, &mut |tt, x| {
        t.push(tt);
        v1.push(x[i1]);
        vn.push(x[i_n]);
        Ok(())
    })
    .map_err(|e| e.to_string())?;
    let (a1, an) = amplitudes(&t, &v1, &vn, periods);
    println!(
        "{} {a1:.12e} {an:.12e} {}",
        sys.stats.accepted_steps, sys.stats.newton_iterations
    );
    Ok(())
}

/// Writes the case's netlist into `dir` (with links to the model files, so
/// ngspice finds its includes) and returns its path.
fn write_case(dir: &Path, name: &str, spec: &ChainSpec, ngspice: bool) -> PathBuf {
    let mut text = chain_netlist(spec).expect("valid chain");
    if ngspice {
        let n = spec.n;
        let ctrl = format!(
            ".control\nrun\nset wr_singlescale\nset wr_vecnames\noption numdgt=12\nwrdata {name}.ng.txt v(v1) v(v{n})\n.endc\n.end\n"
        );
        text = text.trim_end().trim_end_matches(".end").to_string();
        text.push('\n');
        text.push_str(&ctrl);
    }
    let p = dir.join(format!("{name}{}.cir", if ngspice { ".ng" } else { "" }));
    std::fs::write(&p, text).expect("write netlist");
    p
}

fn resona_run(exe: &Path, netlist: &Path, n: usize, periods: usize) -> Option<Measured> {
    let mut cmd = Command::new(exe);
    cmd.arg("--child")
        .arg(netlist)
        .arg(n.to_string())
        .arg(periods.to_string());
    match run_child(cmd) {
        Ok((wall, peak, out)) => {
            let f: Vec<f64> = out
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect();
            if f.len() < 3 {
                eprintln!("resona child failed on {}", netlist.display());
                return None;
            }
            Some(Measured {
                wall,
                peak_mib: peak,
                a1: f[1],
                an: f[2],
                steps: f[0] as usize,
            })
        }
        Err(e) => {
            eprintln!("{e}");
            None
        }
    }
}

fn ngspice_run(dir: &Path, netlist: &Path, name: &str, periods: usize) -> Option<Measured> {
    let mut cmd = Command::new("ngspice");
    cmd.arg("-b").arg(netlist).current_dir(dir);
    let (wall, peak, _) = run_child(cmd).ok()?;
    let text = std::fs::read_to_string(dir.join(format!("{name}.ng.txt"))).ok()?;
    let (mut t, mut v1, mut vn) = (Vec::new(), Vec::new(), Vec::new());
    for l in text.lines().skip(1) {
        let f: Vec<f64> = l
            .split_whitespace()
            .filter_map(|x| x.parse().ok())
            .collect();
        if f.len() >= 3 && t.last().is_none_or(|&last| f[0] > last) {
            t.push(f[0]);
            v1.push(f[1]);
            vn.push(f[2]);
        }
    }
    let (a1, an) = amplitudes(&t, &v1, &vn, periods);
    Some(Measured {
        wall,
        peak_mib: peak,
        a1,
        an,
        steps: t.len(),
    })
}

fn has_ngspice() -> bool {
    Command::new("ngspice")
        .arg("-v")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--child") {
        let (Some(p), Some(n), Some(per)) = (args.get(1), args.get(2), args.get(3)) else {
            std::process::exit(2);
        };
        if let Err(e) = child(
            Path::new(p),
            n.parse().unwrap_or(1),
            per.parse().unwrap_or(200),
        ) {
            eprintln!("{e}");
            std::process::exit(1);
        }
        return;
    }
    let mut periods = 200usize;
    let mut with_ref = false;
    let mut gear: Option<usize> = None;
    let mut ngspice_gear = false;
    let mut cases: Vec<String> = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--periods" => periods = it.next().and_then(|v| v.parse().ok()).unwrap_or(200),
            "--ref" => with_ref = true,
            "--gear" => match it.next().and_then(|v| v.parse().ok()) {
                Some(k @ 1..=6) => gear = Some(k),
                _ => {
                    eprintln!("--gear needs an order from 1 to 6");
                    std::process::exit(2);
                }
            },
            "--ngspice-gear" => ngspice_gear = true,
            c => cases.push(c.to_string()),
        }
    }
    if cases.is_empty() {
        cases = ["ideal60", "behavioral60", "vendor2", "vendor10"]
            .map(String::from)
            .to_vec();
    }
    let exe = std::env::current_exe().expect("own path");
    let dir = std::env::temp_dir().join(format!("resona-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    for f in ["TL082.mod", "AD633.sub"] {
        let _ = std::os::unix::fs::symlink(vendor_dir().join(f), dir.join(f));
    }
    let _ = std::os::unix::fs::symlink(root().join("netlists/models"), dir.join("models"));
    let ng = has_ngspice();
    println!(
        "| case | unknowns | Resona s | ngspice s | ratio | Resona MiB | ngspice MiB | Resona steps | A1 Resona | A1 ngspice | An Resona | An ngspice | ref A1 | ref An |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for case in &cases {
        if case == "scaling" {
            scaling(&exe, &dir, periods.min(20));
            continue;
        }
        let (n, model) = match case.as_str() {
            "ideal60" => (60, ChainModel::Ideal),
            "behavioral60" => (60, ChainModel::Behavioral),
            "vendor2" => (2, ChainModel::Vendor),
            "vendor10" => (10, ChainModel::Vendor),
            "vendor60" => (60, ChainModel::Vendor),
            other => {
                eprintln!("unknown case {other}");
                continue;
            }
        };
        let spec = ChainSpec {
            n,
            d: 0.05,
            model,
            periods,
            steps: 100,
            ..ChainSpec::default()
        };
        let trap_spec = spec.clone();
        let spec = ChainSpec {
            gear_order: gear,
            ..spec
        };
        let p = write_case(&dir, case, &spec, false);
        let unknowns = load_netlist(&p, &[vendor_dir(), root().join("netlists")])
            .map(|e| e.circuit.size())
            .unwrap_or(0);
        let r = resona_run(&exe, &p, n, periods);
        let g = if ng {
            let ng_spec = if ngspice_gear { &spec } else { &trap_spec };
            let pn = write_case(&dir, case, ng_spec, true);
            ngspice_run(&dir, &pn, case, periods)
        } else {
            None
        };
        let reference = if with_ref {
            let rs = ChainSpec {
                steps: 1000,
                ..trap_spec.clone()
            };
            let pr = write_case(&dir, &format!("{case}_ref"), &rs, false);
            resona_run(&exe, &pr, n, periods)
        } else {
            None
        };
        let f = |m: &Option<Measured>, g: fn(&Measured) -> f64| {
            m.as_ref()
                .map_or("-".to_string(), |m| format!("{:.6}", g(m)))
        };
        let ratio = match (&r, &g) {
            (Some(r), Some(g)) => format!("{:.2}", r.wall / g.wall),
            _ => "-".into(),
        };
        println!(
            "| {case} | {unknowns} | {} | {} | {ratio} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            f(&r, |m| m.wall),
            f(&g, |m| m.wall),
            f(&r, |m| m.peak_mib),
            f(&g, |m| m.peak_mib),
            r.as_ref().map_or("-".into(), |m| m.steps.to_string()),
            f(&r, |m| m.a1),
            f(&g, |m| m.a1),
            f(&r, |m| m.an),
            f(&g, |m| m.an),
            f(&reference, |m| m.a1),
            f(&reference, |m| m.an),
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Time per accepted step of the ideal chain against n.
fn scaling(exe: &Path, dir: &Path, periods: usize) {
    println!("\n| n | unknowns | accepted steps | wall s | µs per step |");
    println!("|---|---|---|---|---|");
    for n in [2, 5, 10, 20, 40, 60, 120, 240] {
        let spec = ChainSpec {
            n,
            d: 0.05,
            periods,
            steps: 100,
            ..ChainSpec::default()
        };
        let p = write_case(dir, &format!("scaling{n}"), &spec, false);
        let unknowns = load_netlist(&p, &[]).map(|e| e.circuit.size()).unwrap_or(0);
        if let Some(m) = resona_run(exe, &p, n, periods) {
            println!(
                "| {n} | {unknowns} | {} | {:.3} | {:.1} |",
                m.steps,
                m.wall,
                m.wall / m.steps.max(1) as f64 * 1e6
            );
        }
    }
    println!();
}
