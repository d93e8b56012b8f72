//! `resona run`: operating point and transient of a netlist.

use super::progress::Progress;
use resona::analysis::{Stats, TransientOptions};
use resona::elaborate::{AnalysisRequest, UnsupportedPolicy};
use resona::output::RawFormat;
use resona::run::{
    AnalysisResult, CsvEstimate, CsvOutput, DeckInfo, RunObserver, RunOptions, RunWarning, run_deck,
};
pub use resona::run::{include_dirs, parse_bytes};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Encoding of the `-r` raw file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RawFormatArg {
    /// Text, 15 decimals per value (≈ 23 B per value).
    Ascii,
    /// 8-byte little-endian doubles, as ngspice writes by default.
    Binary,
}

/// Arguments of `resona run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The netlist to run.
    pub netlist: PathBuf,
    /// Write the transient waveforms as CSV here (default: standard output).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Also write a SPICE raw file here (ASCII, or binary with --raw-format binary).
    #[arg(short = 'r', long = "raw")]
    pub raw: Option<PathBuf>,
    /// Encoding of the -r raw file: ascii, or binary (8 B per value, the
    /// smallest way to keep every time point).
    #[arg(
        long = "raw-format",
        value_enum,
        default_value = "ascii",
        requires = "raw"
    )]
    pub raw_format: RawFormatArg,
    /// Directories searched for .include/.lib files (after the netlist's own).
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// After the transient, plot the saved vectors against time (.png or .svg).
    #[arg(long = "plot", value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Memory limit, bytes, for results held in memory (the --plot waveforms),
    /// e.g. 4g (= 4e9 B, SPICE suffixes); overrides `.options maxmem`
    /// (default 2 GiB).
    #[arg(long = "max-memory", value_name = "BYTES")]
    pub max_memory: Option<String>,
    /// Print nothing but errors on standard error (no progress bar, no summary).
    #[arg(short, long, conflicts_with = "verbose")]
    pub quiet: bool,
    /// Print extra detail: the analyses, their settings and the saved vectors.
    #[arg(short, long)]
    pub verbose: bool,
    /// Run the analyses Resona supports even when the netlist asks for others
    /// (.ac, .dc, .step, .meas, .four, .control, ...), warning about those; without it
    /// such a netlist is an error.
    #[arg(long = "allow-unsupported")]
    pub allow_unsupported: bool,
}

pub fn run(a: &RunArgs) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    if let Some(p) = &a.plot {
        resona::plot::Format::from_path(p).map_err(|e| super::usage(format!("--plot: {e}")))?;
    }
    let max_memory = match &a.max_memory {
        Some(m) => Some(parse_bytes(m).map_err(super::usage)?),
        None => None,
    };
    // When the transient's CSV goes to standard output, the operating point goes to standard
    // error, so that standard output is one CSV.
    let csv = match &a.output {
        Some(p) => CsvOutput::File(p.clone()),
        None => CsvOutput::Writer(Box::new(std::io::BufWriter::new(std::io::stdout()))),
    };
    let opts = RunOptions {
        include_dirs: a.include.clone(),
        unsupported: if a.allow_unsupported {
            UnsupportedPolicy::Warn
        } else {
            UnsupportedPolicy::Error
        },
        max_memory,
        csv,
        raw: a.raw.clone().map(|p| {
            let format = match a.raw_format {
                RawFormatArg::Ascii => RawFormat::Ascii,
                RawFormatArg::Binary => RawFormat::Binary,
            };
            (p, format)
        }),
        plot: a.plot.clone(),
    };
    let mut terminal = Terminal {
        a,
        started,
        csv_on_stdout: false,
        unknowns: 0,
        progress: None,
    };
    run_deck(&a.netlist, opts, &mut terminal).map_err(super::from_run_error)?;
    Ok(())
}

/// `resona run`'s report on the terminal.
struct Terminal<'a> {
    a: &'a RunArgs,
    started: Instant,
    csv_on_stdout: bool,
    unknowns: usize,
    progress: Option<Progress>,
}

impl RunObserver for Terminal<'_> {
    fn loaded(&mut self, deck: &DeckInfo) {
        self.unknowns = deck.unknowns;
        self.csv_on_stdout = self.a.output.is_none()
            && deck
                .analyses
                .iter()
                .any(|an| matches!(an, AnalysisRequest::Tran(_)));
        if self.a.verbose {
            eprintln!(
                "{}: \"{}\", {} unknowns",
                self.a.netlist.display(),
                deck.title,
                deck.unknowns
            );
            eprintln!("  saved vectors: {}", deck.vectors.join(", "));
        }
    }

    fn warning(&mut self, w: &RunWarning) {
        if let RunWarning::Plot(_) = w {
            // The plot failed after the transient had: the bar is done.
            if let Some(p) = self.progress.take() {
                p.finish();
            }
            eprintln!("{w}");
        } else if !self.a.quiet {
            eprintln!("{w}");
        }
    }

    fn transient_started(&mut self, t: &TransientOptions, csv: &CsvEstimate) {
        if self.a.verbose {
            eprintln!("  CSV: {}", csv.describe());
            eprintln!(
                "  .tran: TSTEP = {:e} s, TSTOP = {:e} s, TSTART = {:e} s, TMAX = {:e} s{}",
                t.tstep,
                t.tstop,
                t.tstart,
                t.max_step(),
                if t.uic { ", UIC" } else { "" }
            );
        }
        // A bar over simulated time 0..TSTOP, advanced in 1 % steps.
        self.progress = Some(Progress::new(100, "transient", self.a.quiet));
    }

    fn transient_progress(&mut self, fraction: f64) {
        if let Some(p) = &self.progress {
            let pct = (fraction * 100.0).clamp(0.0, 100.0) as u64;
            if pct > p.position() {
                p.set_position(pct);
            }
        }
    }

    fn analysis_done(&mut self, result: &AnalysisResult, stats: &Stats) {
        match result {
            AnalysisResult::Op(op) => {
                let mut out: Box<dyn Write> = if self.csv_on_stdout {
                    Box::new(std::io::stderr().lock())
                } else {
                    Box::new(std::io::stdout().lock())
                };
                let _ = writeln!(
                    out,
                    "# operating point ({}, {} iterations)",
                    op.method, op.iterations
                );
                for (name, v) in &op.values {
                    let _ = writeln!(out, "{name} = {v:.9e}");
                }
            }
            AnalysisResult::Tran(r) => {
                if let Some(p) = self.progress.take() {
                    p.finish();
                }
                if self.a.quiet {
                    return;
                }
                if let Some(p) = &r.plot {
                    eprintln!("plot: wrote {}", p.display());
                }
                eprintln!(
                    "transient: {} unknowns, {} accepted / {} rejected steps, {} Newton iterations, {} LU factorisations, {:.3} s",
                    self.unknowns,
                    stats.accepted_steps,
                    stats.rejected_steps,
                    stats.newton_iterations,
                    stats.factorisations,
                    self.started.elapsed().as_secs_f64()
                );
                const SHOWN: usize = 10;
                for sw in r.switches.iter().take(SHOWN) {
                    eprintln!("transient: {}", sw.describe());
                }
                if r.switches.len() > SHOWN {
                    eprintln!(
                        "transient: … {} more switches to Gear-2 and back",
                        r.switches.len() - SHOWN
                    );
                }
            }
        }
    }
}
