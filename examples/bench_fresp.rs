//! Frequency-response benchmark of the 60-cell chain (run with `--release`).
//!
//! Two cases, both over ω·RC ∈ [0.5, 2.6] with up and down sweeps run in
//! parallel (one per core):
//!
//! - `circuit`: the ideal-op-amp chain netlist (`resona gen chain --n 60`), a
//!   periodic steady state per frequency (matrix-free shooting, the state
//!   carried between frequencies). Its amplitude error is measured at a few
//!   frequencies of the sweep against a converged reference (4× the time
//!   steps, tolerance 1e-10, started from the sweep's orbit). When `ngspice`
//!   is on the PATH, one 200-period transient at TMAX = T/1000 from rest (what
//!   ngspice needs for 1e-4 amplitude accuracy) is run at one frequency in the
//!   same process tree and its wall time extrapolated to every point of both
//!   sweeps — an extrapolation, printed as such.
//! - `ode`: the ideal equations (`resona duffing --n 60`), with the error
//!   measured at a few frequencies against a solve with 100× tighter
//!   tolerances.
//!
//! With `--hb` the circuit's points are solved by harmonic balance
//! (`fresp --hb`, stability from `--stability-steps` time steps per period)
//! and the amplitude error is measured against trapezoidal shooting at 2000
//! and 4000 steps per period started from the harmonic-balance orbit,
//! extrapolated to h → 0 (Richardson; the two differ by 4× the error left in
//! the finer one, which is printed). The error of an amplitude below 1e-6 of
//! A(v1) (v60 outside the pass band) is taken relative to A(v1).
//!
//! Usage: `cargo run --release --example bench_fresp -- [ode|circuit|all]
//! [--points N] [--steps S] [--tol T] [--hb [--stability-steps N]] [--no-ngspice]`.

use resona::analysis::{HbSettings, PssOptions, System, periodic_steady_state};
use resona::duffing::{DuffingChain, Shooter, ShootingOptions, SweepDirection, sweep};
use resona::fresp::{Direction, ResponsePoint, SweepOptions, measure, sweep_direction};
use resona::generate::{ChainSpec, chain_netlist};
use resona::load::load_str;
use resona::output::{OutputVector, resolve_vectors};
use std::time::Instant;

const N: usize = 60;
const LO: f64 = 0.5;
const HI: f64 = 2.6;

struct Args {
    case: String,
    points: usize,
    steps: usize,
    tol: f64,
    ngspice: bool,
    hb: bool,
    stability_steps: usize,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        case: "all".into(),
        points: 400,
        steps: 1000,
        tol: 1e-7,
        ngspice: true,
        hb: false,
        stability_steps: 200,
    };
    let mut it = std::env::args().skip(1);
    while let Some(s) = it.next() {
        let mut val = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        match s.as_str() {
            "ode" | "circuit" | "all" => a.case = s,
            "--points" => a.points = val("--points")?.parse().map_err(|e| format!("{e}"))?,
            "--steps" => a.steps = val("--steps")?.parse().map_err(|e| format!("{e}"))?,
            "--tol" => a.tol = val("--tol")?.parse().map_err(|e| format!("{e}"))?,
            "--no-ngspice" => a.ngspice = false,
            "--hb" => a.hb = true,
            "--stability-steps" => {
                a.stability_steps = val("--stability-steps")?
                    .parse()
                    .map_err(|e| format!("{e}"))?
            }
            _ => return Err(format!("unknown argument '{s}'")),
        }
    }
    if a.points < 2 {
        return Err("--points must be at least 2".into());
    }
    Ok(a)
}

fn grid(points: usize) -> Vec<f64> {
    (0..points)
        .map(|k| LO + (HI - LO) * k as f64 / (points - 1) as f64)
        .collect()
}

/// Peak resident memory of this process so far, MiB (Linux; NaN elsewhere).
fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}

fn bench_ode(points: usize) {
    let model = DuffingChain::new(N, 0.05, 1.0, 1.0, 1.0, 0.1);
    let omegas = grid(points);
    let t0 = Instant::now();
    let pts = sweep(&model, &omegas, SweepDirection::Both);
    let wall = t0.elapsed().as_secs_f64();
    // Accuracy: re-solve a few points with 100× tighter tolerances from the
    // sweep's own state (the same branch) and compare every Q_i.
    let tight = ShootingOptions {
        newton_tol: 1e-13,
        state_tol: 1e-9,
        var_tol: 3e-7,
        ..ShootingOptions::default()
    };
    let mut worst = 0.0f64;
    let mut sh = Shooter::new(&model, tight);
    for p in pts.iter().step_by((pts.len() / 12).max(1)) {
        if !p.periodic {
            continue;
        }
        let r = sh.solve(p.omega, &p.state, false);
        let qmax = r.amplitudes.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for (a, b) in p.amplitudes.iter().zip(&r.amplitudes) {
            worst = worst.max((a - b).abs() / qmax.max(1e-300));
        }
    }
    let nonperiodic = pts.iter().filter(|p| !p.periodic).count();
    println!(
        "ode    n = {N}: {} points (both directions) in {wall:.2} s; target < 5 s: {}; \
         largest amplitude error (relative to max Q) at 12 checked points {worst:.2e} \
         (target 1e-6); {nonperiodic} non-periodic points; peak RSS {:.0} MiB",
        pts.len(),
        if wall < 5.0 { "met" } else { "NOT met" },
        peak_rss_mib()
    );
}

struct Chain {
    text: String,
    rc: f64,
}

fn chain(steps: usize, periods: usize) -> Chain {
    let spec = ChainSpec {
        n: N,
        d: 0.05,
        periods,
        steps,
        ..ChainSpec::default()
    };
    Chain {
        text: chain_netlist(&spec).expect("chain netlist"),
        rc: spec.r * spec.c,
    }
}

fn system(text: &str) -> (System, Vec<OutputVector>) {
    let el = load_str(text, "chain60.cir", &[]).expect("chain netlist elaborates");
    let probes = resolve_vectors(&el.circuit, &["v(v1)".into(), "v(v60)".into()])
        .expect("probes v(v1), v(v60)");
    (System::new(el.circuit, el.options).expect("system"), probes)
}

fn bench_circuit(a: &Args) {
    let c = chain(a.steps, 0);
    let omegas: Vec<f64> = grid(a.points).iter().map(|w| w / c.rc).collect();
    let so = SweepOptions {
        source: "vdrv".into(),
        omegas: omegas.clone(),
        steps: a.steps,
        error_controlled_steps: false,
        tol: a.tol,
        harmonic_balance: a.hb.then_some(HbSettings {
            stability_steps: a.stability_steps,
            ..HbSettings::default()
        }),
    };
    let t0 = Instant::now();
    let run = |d: Direction| -> Result<Vec<ResponsePoint>, String> {
        let (mut sys, probes) = system(&c.text);
        sweep_direction(&mut sys, &probes, &so, d, &mut |p| {
            eprint!(
                "\r{} ω·RC = {:.4}: {} periods   ",
                d.as_str(),
                p.omega * c.rc,
                p.periods
            );
            Ok(())
        })
        .map_err(|e| e.to_string())
    };
    let (up, down) = std::thread::scope(|s| {
        let u = s.spawn(|| run(Direction::Up));
        let d = s.spawn(|| run(Direction::Down));
        (u.join().expect("up thread"), d.join().expect("down thread"))
    });
    let wall = t0.elapsed().as_secs_f64();
    eprintln!();
    let (up, down) = match (up, down) {
        (Ok(u), Ok(d)) => (u, d),
        (u, d) => {
            println!("circuit n = {N}: sweep failed: {:?} {:?}", u.err(), d.err());
            return;
        }
    };
    let all: Vec<&ResponsePoint> = up.iter().chain(&down).collect();
    let periods: usize = all.iter().map(|p| p.periods).sum();
    let nonperiodic = all.iter().filter(|p| !p.periodic).count();

    // Accuracy at a few points: 4× the steps and tolerance 1e-10 from the
    // sweep's orbit (re-solved at the sweep's steps to get its state).
    let (mut sys, probes) = system(&c.text);
    let mut worst = 0.0f64;
    let checks = [0.6, 1.08, 1.5, 2.0, 2.5];
    for &wrc in &checks {
        let k = omegas
            .iter()
            .enumerate()
            .min_by(|x, y| {
                (x.1 * c.rc - wrc)
                    .abs()
                    .total_cmp(&(y.1 * c.rc - wrc).abs())
            })
            .map(|(k, _)| k)
            .unwrap_or(0);
        let omega = omegas[k];
        let p = &up[k];
        let dev = sys.circuit_mut().device_mut("vdrv").expect("vdrv");
        dev.set_frequency(omega / (2.0 * std::f64::consts::PI))
            .expect("frequency");
        let period = 2.0 * std::f64::consts::PI / omega;
        if a.hb {
            match hb_check(&mut sys, &probes, omega, p) {
                Some((e1, e60)) => worst = worst.max(e1).max(e60),
                None => println!("  check at ω·RC = {wrc}: reference failed"),
            }
            continue;
        }
        let mut po = PssOptions::new(period);
        po.steps = a.steps;
        po.tol = a.tol;
        let Ok(o1) = periodic_steady_state(&mut sys, &po, None) else {
            println!("  check at ω·RC = {wrc}: PSS failed");
            continue;
        };
        po.steps = 4 * a.steps;
        po.tol = 1e-10;
        let Ok(o4) = periodic_steady_state(
            &mut sys,
            &po,
            Some((o1.x0.as_slice(), o1.state0.as_slice())),
        ) else {
            println!("  check at ω·RC = {wrc}: reference PSS failed");
            continue;
        };
        let (ar, _) = measure(&o4, &probes, omega).expect("measure");
        let e1 = (p.amplitudes[0] / ar[0] - 1.0).abs();
        let e60 = (p.amplitudes[1] / ar[1] - 1.0).abs();
        println!(
            "  check ω·RC = {:.4}: A(v1) {:.8} vs reference {:.8} (rel. error {e1:.2e}), \
             A(v60) {:.6e} vs {:.6e} ({e60:.2e})",
            omega * c.rc,
            p.amplitudes[0],
            ar[0],
            p.amplitudes[1],
            ar[1]
        );
        worst = worst.max(e1).max(e60);
    }
    println!(
        "circuit n = {N}: {} points (both directions) in {wall:.1} s, {periods} periods \
         integrated ({:.1} per point), {nonperiodic} non-periodic; largest checked amplitude \
         error {worst:.2e} (target 1e-4); peak RSS {:.0} MiB",
        all.len(),
        periods as f64 / all.len() as f64,
        peak_rss_mib()
    );

    if a.ngspice {
        match ngspice_one(&chain(1000, 200)) {
            Some(t) => {
                let total = t * all.len() as f64;
                println!(
                    "ngspice: one 200-period transient at TMAX = T/1000 (ω·RC = 1.08) took \
                     {t:.1} s; extrapolated to {} points: {total:.0} s. Ratio ngspice/Resona = \
                     {:.1}× (target ≥ 100×)",
                    all.len(),
                    total / wall
                );
            }
            None => println!("ngspice: not run (not on the PATH or failed)"),
        }
    }
}

/// The amplitude errors of a harmonic-balance point `p` against shooting at
/// 2000 and 4000 steps per period from its orbit, extrapolated to h → 0.
fn hb_check(
    sys: &mut System,
    probes: &[OutputVector],
    omega: f64,
    p: &ResponsePoint,
) -> Option<(f64, f64)> {
    let period = 2.0 * std::f64::consts::PI / omega;
    let mut po = PssOptions::new(period);
    po.harmonic_balance = Some(HbSettings {
        stability_steps: 0,
        ..HbSettings::default()
    });
    let orbit = periodic_steady_state(sys, &po, None).ok()?;
    let (again, _) = measure(&orbit, probes, omega).ok()?;
    let mut refs = Vec::new();
    for steps in [2000, 4000] {
        let mut ps = PssOptions::new(period);
        ps.steps = steps;
        ps.tol = 1e-10;
        let o = periodic_steady_state(
            sys,
            &ps,
            Some((orbit.x0.as_slice(), orbit.state0.as_slice())),
        )
        .ok()?;
        refs.push(measure(&o, probes, omega).ok()?.0);
    }
    let exact: Vec<f64> = (0..2)
        .map(|i| (4.0 * refs[1][i] - refs[0][i]) / 3.0)
        .collect();
    // An amplitude below 1e-6 of A(v1) (the far cell outside the chain's
    // pass band, 1e-11 … 1e-25 V) has no relative accuracy in any
    // simulator: its error is measured relative to A(v1).
    let e: Vec<f64> = (0..2)
        .map(|i| {
            let scale = if exact[i].abs() < 1e-6 * exact[0].abs() {
                exact[0].abs()
            } else {
                exact[i].abs()
            };
            (p.amplitudes[i] - exact[i]).abs() / scale
        })
        .collect();
    println!(
        "  check ω·RC = {:.4}: A(v1) {:.9} (re-solved {:.9}) vs reference {:.9} (rel. error {:.2e}; \
         S4000 {:.9}, left in it {:.1e}), A(v60) {:.6e} vs {:.6e} ({:.2e})",
        omega * 10e3 * 96.4e-9,
        p.amplitudes[0],
        again[0],
        exact[0],
        e[0],
        refs[1][0],
        (refs[1][0] - exact[0]).abs() / exact[0],
        p.amplitudes[1],
        exact[1],
        e[1]
    );
    Some((e[0], e[1]))
}

/// Wall time of one ngspice batch run of `c` (None if ngspice is missing).
fn ngspice_one(c: &Chain) -> Option<f64> {
    let dir = std::env::temp_dir().join(format!("bench_fresp_{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let path = dir.join("chain60_ng.cir");
    // ngspice 39 knows no `pi` in `.param` expressions.
    let text = c.text.replace("2*pi", "(2*3.141592653589793)");
    // Batch mode runs nothing without an output request.
    let text = match text.to_lowercase().rfind("\n.end") {
        Some(i) => format!("{}\n.print tran v(v1) v(v60){}", &text[..i], &text[i..]),
        None => text,
    };
    std::fs::write(&path, text).ok()?;
    let t0 = Instant::now();
    let out = std::process::Command::new("ngspice")
        .arg("-b")
        .arg(&path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .ok()?;
    let t = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    out.success().then_some(t)
}

fn main() {
    let a = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("bench_fresp: {e}");
            std::process::exit(2);
        }
    };
    if a.case == "ode" || a.case == "all" {
        bench_ode(a.points);
    }
    if a.case == "circuit" || a.case == "all" {
        bench_circuit(&a);
    }
}
