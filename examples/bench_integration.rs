//! Measurement: the integration methods on the Duffing pair and chains, with
//! the vendors' macromodels and without.
//!
//!     cargo run --release --example bench_integration -- [pair] [ideal] [vendor10] [--policies P,…] [--periods N]
//!
//! Groups (default: all three):
//! - `pair`: `netlists/duffing_pair_vendor.cir` (d = 0.1) at ω·RC ∈ {0.9,
//!   1.08, 1.75, 2.1} × TMAX ∈ {T/100, T/400, T/1000}, over the netlist's 100
//!   periods (`--periods` overrides).
//! - `ideal`: `netlists/duffing_pair.cir` (ideal pair, d = 0.1, 100
//!   periods) and the n = 60 chains of `resona gen chain --d 0.05` with ideal
//!   and with behavioural op-amps (200 periods), each at ω·RC = 1.08 and
//!   TMAX = T/100.
//! - `vendor10`: `resona gen chain --n 10 --d 0.05 --model vendor`, 200
//!   periods at ω·RC = 1.08, TMAX = T/100.
//!
//! Policies (`--policies`, default `trap,auto,gear2,gear4`): `trap` is the
//! trapezoidal rule as `.options method=trap` gives it (no automatic switch);
//! `auto` the default options (trapezoidal with the automatic switch to
//! Gear-2); `gearK` is `.options method=gear maxord=K`.
//!
//! Per case and policy it prints whether the run completed (or the time and
//! message of its failure), accepted and rejected steps, Newton iterations,
//! automatic switches, and A1, the drive-frequency amplitude of V1 (peak, V)
//! over the last 10 periods, with its relative difference from the
//! reference: Gear-4 at TMAX = T/1000 on the same case (its own distance
//! from Gear-4 at T/400 is printed as `ref check`). Runs are in-process and
//! one at a time; the wall time (s) is printed but is only meaningful on a
//! quiet machine. The vendor models are read from `$RESONA_VENDOR_MODELS`
//! (default ../shared/vendor-models).

use resona::analysis::{Method, SimOptions, System, TransientOptions, transient};
use resona::elaborate::{AnalysisRequest, ElaborateOptions, Elaborated};
use resona::fourier::fourier_amplitude;
use resona::generate::{ChainModel, ChainSpec, chain_netlist};
use resona::load::{load_netlist_with, load_str};
use std::path::PathBuf;
use std::time::Instant;

const RC: f64 = 10e3 * 96.4e-9;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn includes() -> Vec<PathBuf> {
    let vendor = std::env::var_os("RESONA_VENDOR_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/vendor-models"));
    vec![vendor, root().join("netlists")]
}

/// An integration policy: how the options are set before the run.
#[derive(Clone, Copy, PartialEq)]
enum Policy {
    Trap,
    Auto,
    Gear(usize),
}

impl Policy {
    fn parse(s: &str) -> Option<Policy> {
        match s {
            "trap" => Some(Policy::Trap),
            "auto" => Some(Policy::Auto),
            g => g
                .strip_prefix("gear")
                .and_then(|k| k.parse().ok())
                .filter(|k| (1..=6).contains(k))
                .map(Policy::Gear),
        }
    }
    fn name(self) -> String {
        match self {
            Policy::Trap => "trap".into(),
            Policy::Auto => "auto (default)".into(),
            Policy::Gear(k) => format!("Gear-{k}"),
        }
    }
    fn apply(self, o: &mut SimOptions) {
        match self {
            Policy::Trap => {
                o.method = Method::Trapezoidal;
                o.auto_switch = false;
            }
            Policy::Auto => {}
            Policy::Gear(k) => {
                o.method = Method::Gear;
                o.maxord = k;
                o.auto_switch = false;
            }
        }
    }
}

/// One circuit at one drive frequency: how to load it.
#[derive(Clone)]
enum Source {
    /// A shipped netlist with `.param wn` overridden.
    Netlist(&'static str),
    /// A generated chain.
    Chain(ChainSpec),
}

#[derive(Clone)]
struct Case {
    label: String,
    source: Source,
    wn: f64,
    periods: usize,
}

/// What one run gave.
struct Outcome {
    failure: Option<String>,
    accepted: usize,
    rejected: usize,
    newton: usize,
    switches: usize,
    first_switch: String,
    a1: f64,
    wall: f64,
}

fn load(case: &Case) -> Result<Elaborated, String> {
    match &case.source {
        Source::Netlist(name) => {
            let mut eo = ElaborateOptions::default();
            eo.param_overrides.insert("wn".into(), case.wn);
            load_netlist_with(&root().join("netlists").join(name), &includes(), &eo)
                .map_err(|e| e.to_string())
        }
        Source::Chain(spec) => {
            let text = chain_netlist(&ChainSpec {
                omega: case.wn,
                periods: 0,
                ..spec.clone()
            })
            .map_err(|e| e.to_string())?;
            load_str(&text, "chain.cir", &includes()).map_err(|e| e.to_string())
        }
    }
}

fn run(case: &Case, steps: usize, policy: Policy) -> Outcome {
    let start = Instant::now();
    let mut out = Outcome {
        failure: None,
        accepted: 0,
        rejected: 0,
        newton: 0,
        switches: 0,
        first_switch: String::new(),
        a1: f64::NAN,
        wall: 0.0,
    };
    let el = match load(case) {
        Ok(el) => el,
        Err(e) => {
            out.failure = Some(e);
            return out;
        }
    };
    // The netlist's own .tran only for UIC/ICs; the length and steps are the case's.
    let uic = el.analyses.iter().any(|a| match a {
        AnalysisRequest::Tran(t) => t.uic,
        _ => false,
    });
    let i1 = el.circuit.node("v1").expect("node v1");
    let mut options = el.options.clone();
    policy.apply(&mut options);
    let mut sys = match System::new(el.circuit, options) {
        Ok(s) => s,
        Err(e) => {
            out.failure = Some(e.to_string());
            return out;
        }
    };
    let period = std::f64::consts::TAU * RC / case.wn;
    let mut opts = TransientOptions::new(period / steps as f64, case.periods as f64 * period);
    opts.tmax = Some(period / steps as f64);
    opts.uic = uic;
    let (mut ts, mut vs) = (Vec::new(), Vec::new());
    let r = transient(&mut sys, &opts, &mut |t, x| {
        ts.push(t);
        vs.push(x[i1]);
        Ok(())
    });
    out.accepted = sys.stats.accepted_steps;
    out.rejected = sys.stats.rejected_steps;
    out.newton = sys.stats.newton_iterations;
    match r {
        Ok(r) => {
            out.switches = r.switches.len();
            if let Some(s) = r.switches.first() {
                out.first_switch = format!(" first at {:.4} s, {}", s.at, s.unknown);
            }
            let w = std::f64::consts::TAU / period;
            let window = 10.min(case.periods);
            out.a1 = fourier_amplitude(
                &ts,
                &vs,
                w,
                (case.periods - window) as f64 * period,
                window,
                1,
            )
            .unwrap_or(f64::NAN);
        }
        Err(e) => out.failure = Some(e.to_string()),
    }
    out.wall = start.elapsed().as_secs_f64();
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut groups: Vec<String> = Vec::new();
    let mut policies = vec![Policy::Trap, Policy::Auto, Policy::Gear(2), Policy::Gear(4)];
    let mut pair_periods = 100usize;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--policies" => {
                let list = it.next().map(String::as_str).unwrap_or("");
                policies = list.split(',').filter_map(Policy::parse).collect();
                if policies.is_empty() {
                    eprintln!("--policies needs a list of trap, auto, gear1 … gear6");
                    std::process::exit(2);
                }
            }
            "--periods" => pair_periods = it.next().and_then(|v| v.parse().ok()).unwrap_or(100),
            g @ ("pair" | "ideal" | "vendor10") => groups.push(g.to_string()),
            other => {
                eprintln!("unknown argument {other}");
                std::process::exit(2);
            }
        }
    }
    if groups.is_empty() {
        groups = ["pair", "ideal", "vendor10"].map(String::from).to_vec();
    }
    let chain = |n, model| {
        Source::Chain(ChainSpec {
            n,
            d: 0.05,
            model,
            ..ChainSpec::default()
        })
    };
    // (case, TMAX divisors)
    let mut cases: Vec<(Case, Vec<usize>)> = Vec::new();
    for g in &groups {
        match g.as_str() {
            "pair" => {
                for wn in [0.9, 1.08, 1.75, 2.1] {
                    cases.push((
                        Case {
                            label: format!("vendor pair ω·RC = {wn}"),
                            source: Source::Netlist("duffing_pair_vendor.cir"),
                            wn,
                            periods: pair_periods,
                        },
                        vec![100, 400, 1000],
                    ));
                }
            }
            "ideal" => {
                cases.push((
                    Case {
                        label: "ideal pair ω·RC = 1.08".into(),
                        source: Source::Netlist("duffing_pair.cir"),
                        wn: 1.08,
                        periods: 100,
                    },
                    vec![100],
                ));
                for (label, model) in [
                    ("ideal chain n = 60", ChainModel::Ideal),
                    ("behavioural chain n = 60", ChainModel::Behavioral),
                ] {
                    cases.push((
                        Case {
                            label: format!("{label} ω·RC = 1.08"),
                            source: chain(60, model),
                            wn: 1.08,
                            periods: 200,
                        },
                        vec![100],
                    ));
                }
            }
            _ => cases.push((
                Case {
                    label: "vendor chain n = 10 ω·RC = 1.08".into(),
                    source: chain(10, ChainModel::Vendor),
                    wn: 1.08,
                    periods: 200,
                },
                vec![100],
            )),
        }
    }
    println!("Reference: Gear-4 at TMAX = T/1000 on the same case; A1 over the last 10 periods.\n");
    println!(
        "| case | TMAX | policy | result | accepted | rejected | Newton it. | switches | A1 (V) | A1 / ref − 1 | wall s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (case, divisors) in &cases {
        let reference = run(case, 1000, Policy::Gear(4));
        let check = run(case, 400, Policy::Gear(4));
        let ra = reference.a1;
        println!(
            "| {} | ref | Gear-4 T/1000 | {} | {} | {} | {} | – | {:.7} | ref check: Gear-4 T/400 {:+.1e} | {:.1} |",
            case.label,
            reference
                .failure
                .as_deref()
                .and_then(|f| f.lines().next())
                .unwrap_or("completed"),
            reference.accepted,
            reference.rejected,
            reference.newton,
            ra,
            check.a1 / ra - 1.0,
            reference.wall
        );
        for &d in divisors {
            for &p in &policies {
                // Gear-4 at T/400 and T/1000 are the runs made above.
                let fresh;
                let o = match (p, d) {
                    (Policy::Gear(4), 400) => &check,
                    (Policy::Gear(4), 1000) => &reference,
                    _ => {
                        fresh = run(case, d, p);
                        &fresh
                    }
                };
                let result = match &o.failure {
                    Some(f) => format!("**failed**: {}", f.lines().next().unwrap_or("")),
                    None => "completed".into(),
                };
                println!(
                    "| {} | T/{d} | {} | {result} | {} | {} | {} | {}{} | {:.7} | {:+.2e} | {:.1} |",
                    case.label,
                    p.name(),
                    o.accepted,
                    o.rejected,
                    o.newton,
                    o.switches,
                    o.first_switch,
                    o.a1,
                    o.a1 / ra - 1.0,
                    o.wall
                );
            }
        }
    }
}
