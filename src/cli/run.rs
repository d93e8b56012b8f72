//! `resona run`: the analyses of a netlist (`.op`, `.dc`, `.ac`, `.tran`).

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
    /// Write the CSV of the .tran, .ac or .dc here (default: standard output); a deck
    /// with several of them writes one file each, FILE's name with .tran, .ac or .dc
    /// before its extension (out.tran.csv, out.ac.csv, out.ac2.csv for a second .ac).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Also write a SPICE raw file here (binary, as ngspice and LTspice write it; ASCII
    /// with --raw-ascii).
    #[arg(short = 'r', long = "raw")]
    pub raw: Option<PathBuf>,
    /// Write the -r raw file as ASCII text instead of binary.
    #[arg(long = "raw-ascii", requires = "raw", conflicts_with = "raw_format")]
    pub raw_ascii: bool,
    /// Encoding of the -r raw file: binary (the default; 8 B per value) or ascii
    /// (the same as --raw-ascii).
    #[arg(
        long = "raw-format",
        value_enum,
        default_value = "binary",
        requires = "raw"
    )]
    pub raw_format: RawFormatArg,
    /// Write the deck's .meas results here as CSV (default: next to the -o CSV, or to the
    /// netlist, as NAME.meas.csv; written only when the deck has .meas lines).
    #[arg(long = "meas", value_name = "FILE")]
    pub meas: Option<PathBuf>,
    /// Write the deck's .four tables here as CSV (default: NAME.four.csv, as --meas).
    #[arg(long = "four", value_name = "FILE")]
    pub four: Option<PathBuf>,
    /// Exit 0 even when a .meas or .four result could not be evaluated (each is still
    /// reported as failed).
    #[arg(long = "allow-failed-measures")]
    pub allow_failed_measures: bool,
    /// Directories searched for .include/.lib files (after the netlist's own).
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// Use VALUE for the deck's top-level .param NAME (SPICE suffixes: R=2.2k);
    /// repeatable. A NAME the deck does not define is an error.
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = resona::run::parse_param)]
    pub param: Vec<(String, f64)>,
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
    /// (.noise, .tf, .control, ...), warning about those; without it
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
    // When the CSVs go to standard output, the operating point goes to standard error, so
    // that standard output holds only CSV.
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
            let format = match (a.raw_ascii, a.raw_format) {
                (true, _) | (_, RawFormatArg::Ascii) => RawFormat::Ascii,
                (false, RawFormatArg::Binary) => RawFormat::Binary,
            };
            (p, format)
        }),
        plot: a.plot.clone(),
        meas_csv: Some(
            a.meas
                .clone()
                .unwrap_or_else(|| beside_output(a, "meas.csv")),
        ),
        four_csv: Some(
            a.four
                .clone()
                .unwrap_or_else(|| beside_output(a, "four.csv")),
        ),
        params: a.param.clone(),
        cancel: None,
    };
    let mut terminal = Terminal {
        a,
        started,
        csv_on_stdout: false,
        unknowns: 0,
        progress: None,
        stepped: false,
        step: None,
    };
    let report = run_deck(&a.netlist, opts, &mut terminal).map_err(super::from_run_error)?;
    let failed = report.failed_measures();
    if !failed.is_empty() {
        let msg = format!(
            "{}: {} measurement(s) failed: {}",
            a.netlist.display(),
            failed.len(),
            failed.join(", ")
        );
        if !a.allow_failed_measures {
            return Err(format!(
                "{msg} (see above; --allow-failed-measures exits 0 with them reported)"
            )
            .into());
        }
        if !a.quiet {
            eprintln!("run: warning: {msg}");
        }
    }
    Ok(())
}

/// `NAME.<ext>` beside the -o CSV (`out.csv` → `out.meas.csv`), or beside the netlist
/// when the CSV goes to standard output (`deck.cir` → `deck.meas.csv`).
fn beside_output(a: &RunArgs, ext: &str) -> PathBuf {
    let base = a.output.as_ref().unwrap_or(&a.netlist);
    base.with_extension(ext)
}

/// `resona run`'s report on the terminal.
struct Terminal<'a> {
    a: &'a RunArgs,
    started: Instant,
    csv_on_stdout: bool,
    unknowns: usize,
    progress: Option<Progress>,
    stepped: bool,
    /// The values of the `.step` run whose results are being reported.
    step: Option<String>,
}

/// A `.step` run's values as `r=1e3, c=2e-9`.
fn step_label(values: &[(String, f64)]) -> String {
    (values.iter())
        .map(|(n, v)| format!("{n}={}", resona::output::format_number(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Terminal<'_> {
    /// The `.four` tables and `.meas` results as ngspice prints them, on standard output
    /// (standard error when the CSV is on standard output); why each failed one failed,
    /// on standard error.
    fn print_measures(
        &self,
        analysis: resona::measure::MeasAnalysis,
        measures: &[resona::measure::MeasResult],
        fourier: &[resona::run::FourResult],
    ) {
        if measures.is_empty() && fourier.is_empty() {
            return;
        }
        let mut out: Box<dyn Write> = if self.csv_on_stdout {
            Box::new(std::io::stderr().lock())
        } else {
            Box::new(std::io::stdout().lock())
        };
        if let Some(s) = &self.step {
            let _ = writeln!(out, "\nstep {s}:");
        }
        for f in fourier {
            match &f.outcome {
                Ok(t) => {
                    let _ = resona::measure::four::print(&mut out, t);
                }
                Err(e) => eprintln!("{}: .four {} failed: {e}", f.loc, f.vector),
            }
        }
        if !measures.is_empty() {
            let _ = resona::measure::report::print(&mut out, analysis, measures);
        }
        let _ = out.flush();
        drop(out);
        for m in measures {
            if let Err(e) = &m.outcome {
                eprintln!("measure {} failed: {e}", m.name);
            }
        }
    }
}

impl RunObserver for Terminal<'_> {
    fn loaded(&mut self, deck: &DeckInfo) {
        self.unknowns = deck.unknowns;
        // A `.step` deck's operating points are CSV rows too.
        self.csv_on_stdout = self.a.output.is_none()
            && (self.stepped
                || deck
                    .analyses
                    .iter()
                    .any(|an| !matches!(an, AnalysisRequest::Op)));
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

    fn step_started(&mut self, values: &[(String, f64)]) {
        self.stepped = true;
        self.step = Some(step_label(values));
        if self.a.verbose {
            eprintln!("step {}:", step_label(values));
        }
    }

    fn control_output(&mut self, text: &str) {
        let mut out = std::io::stdout().lock();
        let _ = out.write_all(text.as_bytes());
        let _ = out.flush();
    }

    fn step_failed(&mut self, values: &[(String, f64)], error: &str) {
        eprintln!("step {} failed: {error}", step_label(values));
    }

    fn analysis_done(&mut self, result: &AnalysisResult, stats: &Stats) {
        use resona::measure::MeasAnalysis;
        if let (AnalysisResult::Tran(_), Some(p)) = (result, self.progress.take()) {
            p.finish();
        }
        match result {
            AnalysisResult::Tran(r) => {
                self.print_measures(MeasAnalysis::Tran, &r.measures, &r.fourier)
            }
            AnalysisResult::Ac(r) => self.print_measures(MeasAnalysis::Ac, &r.measures, &[]),
            AnalysisResult::Dc(r) => self.print_measures(MeasAnalysis::Dc, &r.measures, &[]),
            AnalysisResult::Op(_) => {}
        }
        if self.stepped && !self.a.verbose {
            // One summary line per analysis and step would bury the results.
            return;
        }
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
            AnalysisResult::Ac(r) => {
                if !self.a.quiet {
                    let to = r.csv.as_ref().map(|p| format!(", wrote {}", p.display()));
                    eprintln!(
                        "ac: {} frequencies, {} unknowns (operating point by {}){}",
                        r.points,
                        self.unknowns,
                        r.op_method,
                        to.unwrap_or_default()
                    );
                }
            }
            AnalysisResult::Dc(r) => {
                if !self.a.quiet {
                    let to = r.csv.as_ref().map(|p| format!(", wrote {}", p.display()));
                    eprintln!(
                        "dc: {} points, {} Newton iterations, {} needed gmin or source stepping{}",
                        r.points,
                        r.iterations,
                        r.stepped,
                        to.unwrap_or_default()
                    );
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
