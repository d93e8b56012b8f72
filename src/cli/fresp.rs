//! `resona fresp`: the nonlinear frequency response of a netlist.

use super::progress::Progress;
use super::{Jobs, UnitTimeout, usage};
use resona::analysis::HbSettings;
use resona::campaign::fresp::{FrespObserver, FrespSpec, ResponsePoint, SweepUnit, run_fresp};
use resona::campaign::shard::Shard;
use resona::campaign::sweep::{Directions, LinearGrid};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Arguments of `resona fresp`.
#[derive(clap::Args, Debug)]
pub struct FrespArgs {
    /// The netlist (its drive must be a SIN source).
    pub netlist: PathBuf,
    /// The driving SIN source, e.g. VDRV.
    #[arg(long)]
    pub source: String,
    /// Frequencies LO:HI:N, linearly spaced; rad/s unless --hz.
    #[arg(long, allow_hyphen_values = false)]
    pub omega: String,
    /// LO and HI are in Hz instead of rad/s.
    #[arg(long)]
    pub hz: bool,
    /// Probed vectors, comma separated, e.g. v(v1),v(v2).
    #[arg(long, value_delimiter = ',', required = true)]
    pub probe: Vec<String>,
    /// Sweep direction(s).
    #[arg(long, value_enum, default_value = "both")]
    pub direction: Directions,
    /// Output CSV (default: standard output).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Fixed trapezoidal steps per drive period (the largest step with
    /// --error-controlled-steps).
    #[arg(long, default_value_t = 1000)]
    pub steps: usize,
    /// Where shooting on --steps uniform steps does not converge, solve the
    /// point again on steps placed by truncation-error control (and fall
    /// back to error-controlled integration).
    #[arg(long)]
    pub error_controlled_steps: bool,
    /// Periodicity tolerance of each steady state (relative).
    #[arg(long, default_value_t = 1e-9)]
    pub tol: f64,
    /// Solve each point by harmonic balance (frequency domain) instead of
    /// shooting; stability still comes from a time-domain period map with
    /// --stability-steps steps.
    #[arg(long)]
    pub hb: bool,
    /// Harmonic balance: harmonics K to start from (doubled while the top
    /// harmonic exceeds --truncation of the largest amplitude).
    #[arg(long, default_value_t = 8)]
    pub harmonics: usize,
    /// Harmonic balance: the largest K.
    #[arg(long, default_value_t = 64)]
    pub max_harmonics: usize,
    /// Harmonic balance: the largest magnitude of harmonic K allowed,
    /// relative to the largest AC amplitude of a node voltage.
    #[arg(long, default_value_t = 1e-8)]
    pub truncation: f64,
    /// Harmonic balance: fixed steps per period of the linearised period map
    /// that gives the Floquet multipliers (0: none, floquet_max NaN).
    #[arg(long, default_value_t = 200)]
    pub stability_steps: usize,
    /// Directories searched for .include/.lib files.
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// Use VALUE for the deck's top-level .param NAME (SPICE suffixes: R=2.2k);
    /// repeatable. A NAME the deck does not define is an error.
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = resona::run::parse_param)]
    pub param: Vec<(String, f64)>,
    /// Also plot the response (PNG or SVG by extension): up and down sweeps
    /// told apart, unstable points hollow, jumps drawn.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print nothing but errors on standard error (no progress bar, no summary).
    #[arg(short, long, conflicts_with = "verbose")]
    pub quiet: bool,
    /// Compute only shard I of N (1-based): the work units u with
    /// u mod N = I − 1 (units are numbered direction-major, see --segments).
    #[arg(long, default_value = "1/1")]
    pub shard: Shard,
    /// Cut each sweep direction into K contiguous segments, each computed
    /// independently (unit d·K + s is segment s of direction d, up before down).
    #[arg(long, default_value_t = 1)]
    pub segments: usize,
    /// Warm-up points: a segment after the first starts from the operating
    /// point M grid points before its first point (computed, not written).
    #[arg(long, default_value_t = 3)]
    pub overlap: usize,
    /// Memory limit, bytes, for the sampled orbits held while solving, e.g. 4g
    /// (SPICE suffixes); overrides `.options maxmem` (default 2 GiB).
    #[arg(long = "max-memory", value_name = "BYTES")]
    pub max_memory: Option<String>,
    /// Continue an interrupted run from its journal (FILE.partial next to -o FILE).
    #[arg(long)]
    pub resume: bool,
    /// Print one line per finished point (frequency, amplitudes, periods
    /// integrated, largest Floquet multiplier) instead of the progress bar.
    #[arg(short, long)]
    pub verbose: bool,
    /// Time limit of each frequency point, seconds, or `none`: a point still
    /// running after it fails alone (its row kept, the `error` column saying
    /// timeout) and the sweep goes on from the last point that succeeded.
    #[arg(long, value_name = "SECONDS", default_value = super::DEFAULT_UNIT_TIMEOUT,
          value_parser = super::parse_unit_timeout)]
    pub unit_timeout: UnitTimeout,
    #[command(flatten)]
    pub jobs: Jobs,
}

impl FrespArgs {
    /// The campaign these arguments describe.
    pub fn spec(&self) -> Result<FrespSpec, Box<dyn std::error::Error>> {
        let omega = LinearGrid::parse(&self.omega).map_err(|e| usage(format!("--omega: {e}")))?;
        let max_memory = match &self.max_memory {
            Some(m) => Some(super::run::parse_bytes(m).map_err(usage)?),
            None => None,
        };
        Ok(FrespSpec {
            netlist: self.netlist.clone(),
            include: self.include.clone(),
            params: self.param.clone(),
            source: self.source.clone(),
            omega,
            hz: self.hz,
            probes: self.probe.clone(),
            directions: self.direction,
            steps: self.steps,
            error_controlled_steps: self.error_controlled_steps,
            tol: self.tol,
            hb: self.hb.then_some(HbSettings {
                harmonics: self.harmonics,
                max_harmonics: self.max_harmonics,
                truncation: self.truncation,
                stability_steps: self.stability_steps,
            }),
            shard: self.shard,
            segments: self.segments,
            overlap: self.overlap,
            max_memory,
            unit_timeout: self.unit_timeout.0,
            output: self.output.clone(),
            resume: self.resume,
            cancel: resona::analysis::Cancel::new(),
        })
    }
}

/// `resona fresp`'s report on the terminal: a bar over the points, or a line per point.
struct Terminal<'a> {
    a: &'a FrespArgs,
    progress: Mutex<Option<Progress>>,
}

impl FrespObserver for Terminal<'_> {
    fn no_journal(&self, journal: &Path) {
        if !self.a.quiet {
            eprintln!(
                "fresp: no journal {} to resume; starting from the beginning",
                journal.display()
            );
        }
    }

    fn started(&self, resumed: usize, remaining: usize) {
        if resumed > 0 && !self.a.quiet {
            eprintln!("fresp: resuming with {resumed} finished point(s), {remaining} to go");
        }
        // One bar over the points still to compute; in verbose mode the per-point lines
        // replace it.
        *self.progress.lock().expect("progress lock") = Some(Progress::new(
            remaining as u64,
            "fresp",
            self.a.quiet || self.a.verbose,
        ));
    }

    fn point(&self, u: &SweepUnit, p: &ResponsePoint) {
        let a = self.a;
        let guard = self.progress.lock().expect("progress lock");
        let Some(progress) = guard.as_ref() else {
            return;
        };
        progress.inc(1);
        // Printed as each point finishes (two sweeps in parallel each print their own),
        // above the bar.
        if !a.quiet {
            for w in &p.warnings {
                progress.println(format!(
                    "fresp: warning: {} ({} sweep) {w}",
                    a.netlist.display(),
                    u.direction.as_str()
                ));
            }
        }
        if let (true, Some(e)) = (a.verbose, &p.error) {
            eprintln!(
                "  {} ω = {:.6e} rad/s: failed: {e}",
                u.direction.as_str(),
                p.omega
            );
        } else if a.verbose {
            let amps: Vec<String> = p.amplitudes.iter().map(|v| format!("{v:.5e}")).collect();
            eprintln!(
                "  {} ω = {:.6e} rad/s: A = [{}], {} periods, |μ|max = {:.4}, {}",
                u.direction.as_str(),
                p.omega,
                amps.join(", "),
                p.periods,
                p.max_multiplier,
                match (p.periodic, p.stable) {
                    (false, _) => "not periodic",
                    (true, true) => "stable",
                    (true, false) => "unstable",
                }
            );
        }
    }
}

pub fn run(a: &FrespArgs) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    if let Some(p) = &a.plot {
        resona::plot::Format::from_path(p).map_err(|e| usage(format!("--plot: {e}")))?;
    }
    if a.resume && a.output.is_none() {
        return Err(usage(
            "--resume needs -o FILE (the journal FILE.partial is next to it)",
        ));
    }
    let spec = a.spec()?;
    let terminal = Terminal {
        a,
        progress: Mutex::new(None),
    };
    let outcome = run_fresp(&spec, &terminal).map_err(super::from_run_error)?;
    if let Some(p) = terminal.progress.lock().expect("progress lock").take() {
        p.finish();
    }
    if a.output.is_none() {
        outcome.write_csv(&mut std::io::stdout().lock())?;
    }
    if !a.quiet {
        eprintln!(
            "fresp: {} points in {:.2} s",
            outcome.points.len(),
            started.elapsed().as_secs_f64()
        );
        for line in outcome.summary() {
            eprintln!("{line}");
        }
    }
    if let Some(path) = &a.plot {
        let title = format!("frequency response of {}", a.netlist.display());
        outcome.plot(path, &title, a.hz)?;
    }
    match outcome.error(a.output.as_deref()) {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}
