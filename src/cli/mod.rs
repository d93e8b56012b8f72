//! Subcommands of the `resona` binary; each lives in its own file.

mod compare;
pub mod duffing;
pub mod fourier;
mod fresp;
mod generate;
pub mod hb;
mod mc;
mod merge;
mod plot;
mod progress;
pub mod run;
mod slurm;

use clap::{Parser, Subcommand};
use std::time::Duration;

/// Exit status of a command-line error: an unknown option, a missing or
/// malformed argument (as clap's own).
pub const USAGE_EXIT_CODE: u8 = 2;

/// The exit codes, as `resona --help` lists them.
const EXIT_CODES: &str = "Exit codes:
  0  success: every analysis asked for ran (fresp, mc: every point or unit finished)
  1  an error: unreadable or malformed input, a simulation that failed, or some
     points/units failed (fresp, mc: the output is written, their rows hold the error)
  2  a usage error: unknown option, missing or malformed argument
  3  an --assert bound was violated (mc, when no unit failed)";

/// Resona: a SPICE-compatible circuit simulator for nonlinear analog circuits.
#[derive(Parser, Debug)]
#[command(name = "resona", version, about, long_about = None, after_help = EXIT_CODES)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a netlist's analyses (.op, .tran) and write the waveforms.
    #[command(
        after_help = "Examples:\n  resona run netlists/duffing_pair.cir -o pair.csv\n  resona run amp.cir -r amp.raw -I ../models"
    )]
    Run(run::RunArgs),
    /// Frequency response: periodic steady state at each drive frequency,
    /// swept up and down (both in parallel) so hysteresis shows.
    #[command(
        after_help = "Examples:\n  resona fresp netlists/duffing_pair.cir --source VDRV --omega 500:2800:47 --probe 'v(v1),v(v2)' -o fresp.csv\n  resona fresp amp.cir --source V1 --omega 100:10k:50 --hz --probe 'v(out)' --direction up"
    )]
    Fresp(fresp::FrespArgs),
    /// Generate netlists (the chain of n coupled Duffing cells).
    #[command(
        subcommand,
        after_help = "Example:\n  resona gen chain --n 60 --d 0.05 -o chain60.cir"
    )]
    Gen(generate::GenWhat),
    /// Frequency sweep of the ideal n-coupled Duffing equations (shooting).
    #[command(
        after_help = "Example:\n  resona duffing --n 2 --d 0.1 --w0sq 1 --beta 1 --delta 1 --f 0.1 --omega 0.5:2.6:211 -o ode.csv"
    )]
    Duffing(duffing::DuffingArgs),
    /// Harmonic-balance solutions (all branches) of the two-oscillator equations.
    #[command(
        after_help = "Example:\n  resona hb --d 0.1 --w0sq 1 --beta 20 --delta 1 --f 0.1 --omega 0.8:2.6:181 -o hb.csv"
    )]
    Hb(hb::HbArgs),
    /// Fourier analysis (peak amplitudes, phases, THD) of a CSV transient.
    #[command(
        after_help = "Example:\n  resona fourier pair.csv --vector 'v(v1)' --omega 1120.3 --periods 10 --last"
    )]
    Fourier(fourier::FourierArgs),
    /// Plot CSV results or raw files (frequency responses, waveforms, Bode plots,
    /// overlays) as PNG or SVG.
    #[command(
        after_help = "Examples:\n  resona plot sweep.csv -o sweep.svg\n  resona plot pair.csv --y 'v(v1)' --title 'oscillator 1'\n  resona plot pair.csv --last-periods 5 --omega 1120.3 -o steady.png\n  resona plot circuit.csv ode.csv -o overlay.png\n  resona plot ngspice.raw --y 'v(out)'\n  resona plot out.csv ngspice.raw --y 'v(out)' -o both.png"
    )]
    Plot(plot::PlotArgs),
    /// A circuit's frequency response against the ideal Duffing equations (ω·RC grid).
    #[command(
        after_help = "Example:\n  resona compare netlists/duffing_pair.cir --source VDRV --omega 0.9:2.0:23 --probe 'v(v1),v(v2)' --n 2 --d 0.1 --w0sq 1 --beta 1 --delta 1 --f 0.1 -o cmp.csv --plot cmp.png"
    )]
    Compare(compare::CompareArgs),
    /// Merge shard result files (`--shard I/N`) into the file one machine writes.
    #[command(
        after_help = "Examples:\n  resona merge -o fresp.csv shard-1.csv shard-2.csv shard-3.csv\n  resona merge -o mc.csv campaign/shards/"
    )]
    Merge(merge::MergeArgs),
    /// Run a sharded campaign on a Slurm cluster: submit, status, resume, merge.
    #[command(
        subcommand,
        after_help = "Examples:\n  resona slurm submit --shards 8 --time 00:10:00 --dir run1 -- fresp netlists/duffing_pair.cir --source VDRV --omega 500:2800:96 --segments 4 --probe 'v(v1)'\n  resona slurm status run1 --wait\n  resona slurm merge run1 -o fresp.csv"
    )]
    Slurm(slurm::SlurmWhat),
    /// Monte Carlo and worst-case tolerance analysis: resonances, transient
    /// measures, statistics, histograms and regression bounds.
    #[command(
        after_help = "Examples:\n  resona mc netlists/duffing_pair_mc.cir --runs 200 --seed 1 -o mc.csv fresp --source VDRV --omega 800:2200:29 --steps 200 --measure 'f1=res(v(v1),1)' --measure 'fa=antires(v(v1),1)'\n  resona mc rc.cir --runs 500 --seed 7 --tol R=1%,C=5% --assert 'tau in [0.9m, 1.1m]' run --measure 'tau=when(v(out),0.6321,rise)'\n  resona mc divider.cir --worst-case --tol R=1% run --measure 'vout=at(v(out),1m)'\n  resona mc rc.cir --runs 500 --seed 7 --sample 42 --tol R=1% run --measure 'tau=when(v(out),0.6321,rise)'\n  resona mc rc.cir --runs 10000 --seed 7 --shard 3/16 --resume -o part3.csv --tol R=1% run --measure 'v=max(v(out))'\n\nExit codes: 0 success, 1 an error (bad input, or some units failed: their rows hold the error), 2 a usage error, 3 an --assert bound violated (when no unit failed)."
    )]
    Mc(mc::McArgs),
}

/// A mistake in the command line found after parsing (a value out of range,
/// options that do not go together): exit code [`USAGE_EXIT_CODE`].
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// A [`UsageError`] as the subcommands return errors.
pub fn usage(msg: impl Into<String>) -> Box<dyn std::error::Error> {
    Box::new(UsageError(msg.into()))
}

/// `--jobs N` of the subcommands that run in parallel.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct Jobs {
    /// Worker threads (default: one per core, or RAYON_NUM_THREADS when set).
    #[arg(short = 'j', long = "jobs", value_name = "N",
          value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
}

/// `--unit-timeout`: a time limit per unit of work, or none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitTimeout(pub Option<Duration>);

/// Default of `--unit-timeout`, seconds: three times the slowest points
/// measured (the vendor-model n = 10 chain's non-periodic points, 3000
/// fallback periods: ≈ 300 s of CPU, up to ≈ 1200 s of wall time on a loaded
/// machine), so that it catches a unit that hangs, not one that is slow.
pub const DEFAULT_UNIT_TIMEOUT: &str = "3600";

/// Parses `--unit-timeout`: seconds (> 0), or `none`.
pub fn parse_unit_timeout(s: &str) -> Result<UnitTimeout, String> {
    if s.trim().eq_ignore_ascii_case("none") {
        return Ok(UnitTimeout(None));
    }
    match s.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(UnitTimeout(Duration::try_from_secs_f64(v).ok())),
        _ => Err(format!("'{s}': expected a number of seconds > 0, or none")),
    }
}

/// A library runner's error as the subcommands return errors: a usage error keeps exit
/// code [`USAGE_EXIT_CODE`].
pub fn from_run_error(e: resona::run::RunError) -> Box<dyn std::error::Error> {
    match e {
        resona::run::RunError::Usage(m) => usage(m),
        resona::run::RunError::Failed(m) => m.into(),
    }
}

/// An error carried out of a worker pool (`Box<dyn Error>` is not `Send`).
enum PoolError {
    Usage(String),
    Other(String),
}

/// Runs `f` on a pool of `jobs.jobs` threads, or on the global pool (one
/// thread per core, or `RAYON_NUM_THREADS`) without `--jobs`.
fn with_jobs(
    jobs: Jobs,
    f: impl FnOnce() -> Result<(), Box<dyn std::error::Error>> + Send,
) -> Result<(), Box<dyn std::error::Error>> {
    let Some(n) = jobs.jobs else {
        return f();
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(usize::from(n))
        .build()
        .map_err(|e| format!("--jobs {n}: cannot start the worker threads: {e}"))?;
    pool.install(|| {
        f().map_err(|e| match e.downcast_ref::<UsageError>() {
            Some(u) => PoolError::Usage(u.0.clone()),
            None => PoolError::Other(e.to_string()),
        })
    })
    .map_err(|e| match e {
        PoolError::Usage(m) => usage(m),
        PoolError::Other(m) => m.into(),
    })
}

/// Runs the chosen subcommand.
pub fn dispatch(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Command::Run(a) => run::run(&a),
        Command::Fresp(a) => with_jobs(a.jobs, || fresp::run(&a)),
        Command::Gen(w) => generate::run(&w),
        Command::Plot(a) => plot::run(&a),
        Command::Duffing(a) => with_jobs(a.jobs, || duffing::run(&a)),
        Command::Hb(a) => hb::run(&a),
        Command::Fourier(a) => fourier::run(&a),
        Command::Compare(a) => with_jobs(a.jobs, || compare::run(&a)),
        Command::Merge(a) => merge::run(&a),
        Command::Slurm(w) => slurm::run(&w),
        Command::Mc(a) => with_jobs(a.jobs, || mc::run(&a)),
    }
}
