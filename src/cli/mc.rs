//! `resona mc`: Monte Carlo and worst-case tolerance analysis of a netlist.

use super::progress::Progress;
use super::{Jobs, UnitTimeout, usage};
use resona::campaign::mc::{McAnalysisSpec, McObserver, McSpec, McStart, Outcome, run_mc};
use resona::campaign::shard::Shard;
use resona::campaign::sweep::{Direction, LinearGrid};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

/// Exit code when an `--assert` bound is violated (1 is any other error).
pub const ASSERT_EXIT_CODE: i32 = 3;

/// Arguments of `resona mc`.
#[derive(clap::Args, Debug)]
pub struct McArgs {
    /// The netlist.
    pub netlist: PathBuf,
    /// Number of Monte Carlo samples (not with --worst-case).
    #[arg(long, required_unless_present = "worst_case")]
    pub runs: Option<usize>,
    /// Campaign seed: sample k's values depend only on (seed, k).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run sample K alone (0-based); its row is identical to that of the full run.
    #[arg(long, value_name = "K", conflicts_with_all = ["shard", "resume", "worst_case"])]
    pub sample: Option<usize>,
    /// Compute only shard I of N (units u with u % N = I − 1).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Continue an interrupted run from its journal (FILE.csv.partial); needs -o.
    #[arg(long, requires = "output")]
    pub resume: bool,
    /// Tolerance of every element of a kind, e.g. R=1%,C=5% (uniform), or
    /// R=1%,C=5%,dist=gauss:3sigma (Gaussian, the tolerance at 3 σ).
    #[arg(long, value_name = "SPEC")]
    pub tol: Option<String>,
    /// Worst case: corners of the tolerances instead of random samples.
    #[arg(long, conflicts_with = "runs")]
    pub worst_case: bool,
    /// Regression bound 'NAME in [LO, HI]' (repeatable); exit code 3 when violated.
    #[arg(long = "assert", value_name = "BOUND")]
    pub asserts: Vec<String>,
    /// Histogram of each measure (PNG or SVG by extension); with several measures,
    /// FILE_NAME.png per measure NAME.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Output CSV (default: standard output), written sorted at the end; finished
    /// units are journalled to FILE.partial as they come.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Also write the summary statistics to this CSV.
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// Directories searched for .include/.lib files.
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// Use VALUE for the deck's top-level .param NAME (SPICE suffixes: R=2.2k);
    /// repeatable. A NAME the deck does not define is an error.
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = resona::run::parse_param)]
    pub param: Vec<(String, f64)>,
    /// Print nothing but errors and assertion reports on standard error.
    #[arg(short, long)]
    pub quiet: bool,
    /// Time limit of each unit (sample or corner), seconds, or `none`: a unit
    /// still running after it fails (its row kept, the `error` column saying
    /// timeout) and the others go on.
    #[arg(long, value_name = "SECONDS", default_value = super::DEFAULT_UNIT_TIMEOUT,
          value_parser = super::parse_unit_timeout)]
    pub unit_timeout: UnitTimeout,
    #[command(flatten)]
    pub jobs: Jobs,
    /// The analysis each unit runs.
    #[command(subcommand)]
    pub analysis: McAnalysis,
}

/// The analysis of a campaign.
#[derive(clap::Subcommand, Debug)]
pub enum McAnalysis {
    /// The netlist's transient (.tran), measured .meas-style.
    Run(McRun),
    /// A frequency response (as resona fresp), measured at its extrema.
    Fresp(McFresp),
}

/// `mc … run`.
#[derive(clap::Args, Debug)]
pub struct McRun {
    /// NAME=FUNC(VECTOR, …): max, min, pp, rms, avg (VECTOR[, FROM, TO]),
    /// at(VECTOR, T), when(VECTOR, LEVEL[, rise|fall|cross[, N]]).
    #[arg(long = "measure", required = true)]
    pub measures: Vec<String>,
}

/// `mc … fresp`.
#[derive(clap::Args, Debug)]
pub struct McFresp {
    /// The driving SIN source, e.g. VDRV.
    #[arg(long)]
    pub source: String,
    /// Frequencies LO:HI:N, linearly spaced; rad/s unless --hz.
    #[arg(long)]
    pub omega: String,
    /// Frequencies (of --omega and of the measures) in Hz instead of rad/s.
    #[arg(long)]
    pub hz: bool,
    /// The sweep measured.
    #[arg(long, value_enum, default_value = "up")]
    pub direction: Direction,
    /// Fixed trapezoidal steps per drive period.
    #[arg(long, default_value_t = 1000)]
    pub steps: usize,
    /// Periodicity tolerance of each steady state (relative); `resona fresp --tol`.
    #[arg(long, default_value_t = 1e-9)]
    pub pss_tol: f64,
    /// NAME=FUNC(VECTOR, …): res, resamp, antires, antiresamp (VECTOR, K),
    /// amp(VECTOR, FREQ).
    #[arg(long = "measure", required = true)]
    pub measures: Vec<String>,
}

impl McArgs {
    /// The campaign these arguments describe.
    pub fn spec(&self) -> Result<McSpec, Box<dyn std::error::Error>> {
        let analysis = match &self.analysis {
            McAnalysis::Run(r) => McAnalysisSpec::Transient {
                measures: r.measures.clone(),
            },
            McAnalysis::Fresp(f) => McAnalysisSpec::Fresp {
                source: f.source.clone(),
                omega: LinearGrid::parse(&f.omega).map_err(|e| usage(format!("--omega: {e}")))?,
                hz: f.hz,
                direction: f.direction,
                steps: f.steps,
                pss_tol: f.pss_tol,
                measures: f.measures.clone(),
            },
        };
        Ok(McSpec {
            netlist: self.netlist.clone(),
            include: self.include.clone(),
            params: self.param.clone(),
            runs: self.runs,
            worst_case: self.worst_case,
            seed: self.seed,
            sample: self.sample,
            shard: self.shard,
            tol: self.tol.clone(),
            asserts: self.asserts.clone(),
            analysis,
            output: self.output.clone(),
            resume: self.resume,
            unit_timeout: self.unit_timeout.0,
            cancel: resona::analysis::Cancel::new(),
        })
    }
}

/// `resona mc`'s report on the terminal.
struct Terminal<'a> {
    a: &'a McArgs,
    progress: Mutex<Option<Progress>>,
}

impl McObserver for Terminal<'_> {
    fn no_tolerances(&self) {
        if !self.a.quiet {
            eprintln!(
                "mc: warning: {} has no tolerances (give --tol, DEV= in a model, or agauss/unif/… in values); every unit is nominal",
                self.a.netlist.display()
            );
        }
    }

    fn started(&self, s: &McStart) {
        if !self.a.quiet {
            eprintln!(
                "mc: {} toleranced element(s), {} tolerance variable(s), {} {}(s){}",
                s.elements,
                s.variables,
                s.units,
                s.unit_name,
                if s.shard.is_whole() {
                    String::new()
                } else {
                    format!(" (shard {} of {})", s.shard, s.total)
                }
            );
        }
    }

    fn resumed(&self, done: usize, units: usize) {
        if !self.a.quiet {
            eprintln!("mc: resuming: {done} of {units} unit(s) already done");
        }
    }

    fn computing(&self, done: usize, units: usize) {
        let p = Progress::new(units as u64, "mc", self.a.quiet);
        p.inc(done as u64);
        *self.progress.lock().expect("progress lock") = Some(p);
    }

    fn unit_done(&self, _unit: usize, _outcome: &Outcome) {
        if let Some(p) = self.progress.lock().expect("progress lock").as_ref() {
            p.inc(1);
        }
    }
}

pub fn run(a: &McArgs) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    if let Some(p) = &a.plot {
        resona::plot::Format::from_path(p).map_err(|e| usage(format!("--plot: {e}")))?;
    }
    let spec = a.spec()?;
    let terminal = Terminal {
        a,
        progress: Mutex::new(None),
    };
    let outcome = run_mc(&spec, &terminal).map_err(super::from_run_error)?;
    if let Some(p) = terminal.progress.lock().expect("progress lock").take() {
        p.finish();
    }
    if a.output.is_none() {
        std::io::stdout()
            .lock()
            .write_all(outcome.csv().as_bytes())?;
    }
    let unit = outcome.unit_name;
    let failed = outcome.failed().len();
    if !a.quiet {
        eprintln!(
            "mc: {} {unit}(s) in {:.2} s{}",
            outcome.rows.len(),
            started.elapsed().as_secs_f64(),
            if failed == 0 {
                String::new()
            } else {
                format!(", {failed} failed")
            }
        );
        for line in outcome.summary() {
            eprintln!("{line}");
        }
    }
    if let Some(p) = &a.summary {
        outcome.write_summary(p)?;
    }
    if let Some(p) = &a.plot {
        let (written, empty) = outcome.plot_histograms(p, &a.netlist)?;
        for name in empty {
            eprintln!("mc: no values of '{name}' to plot");
        }
        if !a.quiet {
            for f in written {
                eprintln!("plot: wrote {}", f.display());
            }
        }
    }
    // Missing measures are warned about; failed units are errors.
    if !a.quiet {
        for (name, units) in outcome.missing_measures() {
            let list: Vec<String> = units.iter().map(|u| u.to_string()).collect();
            eprintln!(
                "mc: warning: '{name}' could not be computed for {} {unit}(s): {}",
                list.len(),
                abbreviate(&list)
            );
        }
    }
    let mut violated = false;
    for r in &outcome.assertions {
        let s = &r.assertion;
        if r.violations.is_empty() {
            if !a.quiet {
                eprintln!(
                    "mc: assert {} in [{}, {}]: holds for all {} {unit}(s)",
                    s.name, s.lo, s.hi, r.checked
                );
            }
        } else {
            violated = true;
            eprintln!(
                "mc: ASSERTION FAILED: {} in [{}, {}] violated by {} of {} {unit}(s):",
                s.name,
                s.lo,
                s.hi,
                r.violations.len(),
                r.checked
            );
            for b in r.violations.iter().take(50) {
                eprintln!("  {b}");
            }
            if r.violations.len() > 50 {
                eprintln!("  … and {} more", r.violations.len() - 50);
            }
        }
    }
    if let Some(e) = outcome.error() {
        return Err(e.into());
    }
    if violated {
        std::io::stdout().flush().ok();
        std::process::exit(ASSERT_EXIT_CODE);
    }
    Ok(())
}

fn abbreviate(list: &[String]) -> String {
    if list.len() <= 20 {
        list.join(", ")
    } else {
        format!("{}, … ({} more)", list[..20].join(", "), list.len() - 20)
    }
}
