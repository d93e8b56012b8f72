//! Running what a deck asks for: its analyses in netlist order (`.op`, `.dc`, `.ac`, `.tran`;
//! an operating point when it asks for none) and their outputs (the CSVs of `.tran`, `.ac` and
//! `.dc`, the transient's raw file and plot).
//!
//! CSV files: with [`CsvOutput::File`], a deck with one analysis that writes rows (`.tran`,
//! `.ac` or `.dc`) writes that file; a deck with several writes one file each, named by
//! [`csv_paths`] (`out.csv` → `out.tran.csv`, `out.ac.csv`, `out.dc.csv`, then `out.ac2.csv`
//! for a second `.ac`), so none overwrites another. [`CsvOutput::Writer`] gets them one after
//! another, each with its header.
//!
//! [`run_deck`] prints nothing: it reports to a [`RunObserver`] as it goes (the deck read,
//! warnings, the transient's progress, each analysis finished) and returns a [`DeckReport`].
//! `resona run` is this function with a terminal observer.
//!
//! ```no_run
//! use resona::run::{CsvOutput, RunOptions, run_deck};
//!
//! let opts = RunOptions {
//!     csv: CsvOutput::File("pair.csv".into()),
//!     ..RunOptions::default()
//! };
//! let report = run_deck("netlists/duffing_pair.cir".as_ref(), opts, &mut ())?;
//! println!("{} analyses ran", report.results.len());
//! # Ok::<(), resona::run::RunError>(())
//! ```

mod control;
mod measure;
mod step;
mod sweeps;
mod tran;

pub use measure::FourResult;
pub use step::StepRun;
pub use sweeps::{AcResult, DcResult};

pub use tran::{
    CSV_FIELD_BYTES, CSV_WARN_BYTES, CsvEstimate, TranResult, Waveforms, check_plot_memory,
};

use crate::analysis::{Stats, System, TransientOptions, operating_point};
use crate::elaborate::load::with_source_line;
use crate::elaborate::{AnalysisRequest, ElaborateOptions, Elaborated, UnsupportedPolicy};
use crate::error::SimError;
use crate::netlist::{NetlistError, Warning};
use crate::output::{RawFormat, is_ac_only, resolve_ac_vectors, resolve_vectors};
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use sweeps::CsvTarget;

/// An error of a library runner ([`run_deck`], the campaigns of [`crate::campaign`]).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The request itself is wrong: a setting out of range, or settings that do not go
    /// together (the command line's usage errors, exit code 2).
    #[error("{0}")]
    Usage(String),
    /// Reading the input or simulating failed.
    #[error("{0}")]
    Failed(String),
}

impl From<String> for RunError {
    fn from(s: String) -> RunError {
        RunError::Failed(s)
    }
}

impl From<&str> for RunError {
    fn from(s: &str) -> RunError {
        RunError::Failed(s.to_string())
    }
}

impl From<NetlistError> for RunError {
    fn from(e: NetlistError) -> RunError {
        RunError::Failed(e.to_string())
    }
}

impl From<SimError> for RunError {
    fn from(e: SimError) -> RunError {
        RunError::Failed(e.to_string())
    }
}

impl From<std::io::Error> for RunError {
    fn from(e: std::io::Error) -> RunError {
        RunError::Failed(e.to_string())
    }
}

/// The directories searched for `.include`/`.lib` files after the netlist's own: `given`,
/// then `RESONA_VENDOR_MODELS` when it is set and not empty (set but empty counts as unset).
pub fn include_dirs(given: &[PathBuf]) -> Vec<PathBuf> {
    let mut dirs = given.to_vec();
    if let Some(v) = std::env::var_os("RESONA_VENDOR_MODELS").filter(|v| !v.is_empty()) {
        dirs.push(PathBuf::from(v));
    }
    dirs
}

/// Parses a byte count: a number with SPICE suffixes (`4g` = 4e9, `512meg`), at least 1.
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    match crate::netlist::parse_number(s.trim()) {
        Some(v) if v >= 1.0 && v.is_finite() => Ok(v.min(u64::MAX as f64) as u64),
        _ => Err(format!(
            "--max-memory '{s}': expected a positive number of bytes, e.g. 4g (4e9 B) or 512meg"
        )),
    }
}

/// Where the rows of `.tran` (`time,<vector>,…`, one row per accepted point), `.ac`
/// (`frequency,vm(out),vp(out),…`) and `.dc` (`v-sweep,<vector>,…`) go as CSV.
#[derive(Default)]
pub enum CsvOutput {
    /// Nowhere.
    #[default]
    None,
    /// This file (created, or replaced); with several analyses writing rows, the files
    /// [`csv_paths`] names.
    File(PathBuf),
    /// This writer (e.g. standard output); every analysis's CSV goes to it in turn.
    Writer(Box<dyn Write>),
}

impl CsvOutput {
    /// The file, when the rows go to one.
    pub fn path(&self) -> Option<&Path> {
        match self {
            CsvOutput::File(p) => Some(p),
            _ => None,
        }
    }
}

/// What [`run_deck`] runs and writes.
#[derive(Default)]
pub struct RunOptions {
    /// Directories searched for `.include`/`.lib` files after the netlist's own (see
    /// [`include_dirs`]: `RESONA_VENDOR_MODELS` is added).
    pub include_dirs: Vec<PathBuf>,
    /// What to do when the deck asks for analyses or directives that are not supported.
    pub unsupported: UnsupportedPolicy,
    /// Memory limit for results held in memory (the plot's waveforms), bytes; overrides
    /// `.options maxmem`.
    pub max_memory: Option<u64>,
    /// The CSVs of `.tran`, `.ac` and `.dc`.
    pub csv: CsvOutput,
    /// Also a SPICE raw file of the transient, in this encoding.
    pub raw: Option<(PathBuf, RawFormat)>,
    /// Plot the transient's saved vectors against time to this file (`.png` or `.svg`); the
    /// waveforms are kept in memory for it (within the memory limit).
    pub plot: Option<PathBuf>,
    /// Write the transient's `.meas` results here as CSV (when the deck has `.meas` lines).
    pub meas_csv: Option<PathBuf>,
    /// Write the transient's `.four` tables here as CSV (when the deck has `.four` lines).
    pub four_csv: Option<PathBuf>,
    /// Top-level `.param` values to use instead of the deck's (`--param NAME=VALUE`), in
    /// order (a later one of a name wins); a name the deck does not define is an error.
    pub params: Vec<(String, f64)>,
    /// Stops the analyses when it fires (checked at every Newton iteration): the run ends
    /// with the analysis's error ("interrupted: cancelled").
    pub cancel: Option<crate::analysis::Cancel>,
}

/// A deck as read, before its analyses run.
#[derive(Clone, Debug, PartialEq)]
pub struct DeckInfo {
    /// The netlist file.
    pub path: PathBuf,
    /// Its title line.
    pub title: String,
    /// Unknowns of the circuit (node voltages and branch currents, ground excluded).
    pub unknowns: usize,
    /// The saved vectors of the transient and `.dc`, as named in their CSV headers.
    pub vectors: Vec<String>,
    /// The analyses to run, in order.
    pub analyses: Vec<AnalysisRequest>,
}

/// An operating point's result.
#[derive(Clone, Debug, PartialEq)]
pub struct OpResult {
    /// How it was found: "newton", "gmin stepping" or "source stepping".
    pub method: &'static str,
    /// Newton iterations in all.
    pub iterations: usize,
    /// Every unknown, as (vector name, value in V or A), in unknown order.
    pub values: Vec<(String, f64)>,
}

impl OpResult {
    /// The operating point as a one-point plot in ngspice's layout: no scale of its own,
    /// the first unknown stands in the scale's place (as in ngspice's raw file).
    pub fn plot(&self, title: &str) -> crate::output::Plot {
        let unit = |n: &str| {
            if n.starts_with("i(") {
                "current"
            } else {
                "voltage"
            }
        };
        let (first, rest) = match self.values.split_first() {
            Some((f, r)) => (Some(f), r),
            None => (None, &[][..]),
        };
        let name = first.map_or("v(0)", |f| f.0.as_str());
        let mut p = crate::output::Plot::new(title, crate::output::PlotKind::Op, name);
        p.scale_unit = unit(name).to_string();
        p.scale = first.map(|f| vec![f.1]).unwrap_or_default();
        for (n, v) in rest {
            p = p.with_real(n, unit(n), vec![*v]);
        }
        p
    }
}

/// One analysis's result.
#[derive(Clone, Debug, PartialEq)]
pub enum AnalysisResult {
    /// `.op`.
    Op(OpResult),
    /// `.tran`: finished, or stopped by an error (see [`TranResult::error`]).
    Tran(TranResult),
    /// `.ac`.
    Ac(AcResult),
    /// `.dc`.
    Dc(DcResult),
}

/// A warning of a run.
#[derive(Clone, Debug, PartialEq)]
pub enum RunWarning {
    /// From reading or elaborating the netlist.
    Netlist(Warning),
    /// The CSV will be large, or has grown past the limit ([`CSV_WARN_BYTES`]).
    LargeCsv(String),
    /// The plot could not be written after the transient had failed (the transient's error
    /// is the run's).
    Plot(String),
    /// An output asked for does not apply to an analysis (the raw file and the plot are the
    /// transient's).
    Output(String),
    /// A warning some runs of a `.step` deck gave and others did not: those runs' step
    /// values (`r=1e3, c=2e-9`) and the warning.
    Steps {
        /// The step values of each run that gave it.
        steps: Vec<String>,
        /// The warning.
        warning: Box<RunWarning>,
    },
}

impl fmt::Display for RunWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunWarning::Netlist(w) => write!(f, "{w}"),
            RunWarning::LargeCsv(m) => write!(f, "run: warning: {m}"),
            RunWarning::Plot(m) => f.write_str(m),
            RunWarning::Output(m) => write!(f, "run: warning: {m}"),
            RunWarning::Steps { steps, warning } => {
                write!(f, "{warning} (in step {})", steps.join("; in step "))
            }
        }
    }
}

/// What [`run_deck`] reports as it goes. Every method does nothing by default; `()` is the
/// observer that ignores everything.
pub trait RunObserver {
    /// The deck is read and its circuit bound.
    fn loaded(&mut self, _deck: &DeckInfo) {}
    /// A warning.
    fn warning(&mut self, _warning: &RunWarning) {}
    /// A transient starts, with its settings and the estimated size of its CSV.
    fn transient_started(&mut self, _options: &TransientOptions, _csv: &CsvEstimate) {}
    /// The transient has reached `fraction` (0 to 1) of TSTOP.
    fn transient_progress(&mut self, _fraction: f64) {}
    /// An analysis has finished (a transient also when it failed: [`TranResult::error`]);
    /// `stats` are the solver's counts since the run began.
    fn analysis_done(&mut self, _result: &AnalysisResult, _stats: &Stats) {}
    /// The results of one run of a `.step` deck follow (reported after all runs finished,
    /// in step order): its step values as (column, value).
    fn step_started(&mut self, _values: &[(String, f64)]) {}
    /// One run of a `.step` deck failed with `error`.
    fn step_failed(&mut self, _values: &[(String, f64)], _error: &str) {}
    /// Text a `.control` block prints (`print`, `echo`, `meas`, `fft`, `show`): whole
    /// lines, each ending in a newline, as ngspice prints them on standard output.
    fn control_output(&mut self, _text: &str) {}
}

impl RunObserver for () {}

/// Everything a run computed.
#[derive(Clone, Debug, PartialEq)]
pub struct DeckReport {
    /// The deck.
    pub deck: DeckInfo,
    /// Each analysis's result, in order.
    pub results: Vec<AnalysisResult>,
    /// The solver's counts over the whole run.
    pub stats: Stats,
    /// A `.step` deck's runs in step order (the first `.step` line varies fastest); empty
    /// for a deck without `.step` (then [`results`](Self::results) are its results;
    /// with it, `results` are every run's, one run after another).
    pub steps: Vec<StepRun>,
}

/// Where an `.ac` or `.dc` writes: its file, else the writer, else nowhere.
fn target<'a>(path: &'a Option<PathBuf>, writer: Option<&'a mut Box<dyn Write>>) -> CsvTarget<'a> {
    match (path, writer) {
        (Some(p), _) => CsvTarget::File(p),
        (None, Some(w)) => CsvTarget::Writer(w),
        (None, None) => CsvTarget::None,
    }
}

/// The CSV file of each analysis in `analyses` when the rows go to the file `base`: `base`
/// itself when at most one of them writes rows (`.tran`, `.ac`, `.dc`); otherwise `base` with
/// `.tran`, `.ac` or `.dc` put before its extension, numbered from the second of a kind on
/// (`out.csv` → `out.tran.csv`, `out.ac.csv`, `out.ac2.csv`). `None` for `.op`.
pub fn csv_paths(base: &Path, analyses: &[AnalysisRequest]) -> Vec<Option<PathBuf>> {
    csv_paths_for(base, analyses, false)
}

/// [`csv_paths`]; with `op_rows` an `.op` writes rows too (a `.step` deck's, one per run),
/// tagged `op`.
pub(crate) fn csv_paths_for(
    base: &Path,
    analyses: &[AnalysisRequest],
    op_rows: bool,
) -> Vec<Option<PathBuf>> {
    let kind = |a: &AnalysisRequest| match a {
        AnalysisRequest::Op if op_rows => Some("op"),
        AnalysisRequest::Op => None,
        AnalysisRequest::Tran(_) => Some("tran"),
        AnalysisRequest::Ac(_) => Some("ac"),
        AnalysisRequest::Dc(_) => Some("dc"),
    };
    let tabular = analyses.iter().filter(|a| kind(a).is_some()).count();
    let mut seen = std::collections::HashMap::new();
    analyses
        .iter()
        .map(|a| {
            let k = kind(a)?;
            if tabular <= 1 {
                return Some(base.to_path_buf());
            }
            let n = seen.entry(k).or_insert(0);
            *n += 1;
            let tag = if *n == 1 {
                k.to_string()
            } else {
                format!("{k}{n}")
            };
            let stem = base.file_stem().unwrap_or_default().to_string_lossy();
            let name = match base.extension() {
                Some(e) => format!("{stem}.{tag}.{}", e.to_string_lossy()),
                None => format!("{stem}.{tag}"),
            };
            Some(base.with_file_name(name))
        })
        .collect()
}

/// Reads the netlist `path`, runs its analyses in order (an operating point when it asks for
/// none) and writes the outputs `opts` asks for. A deck that asks for something unsupported
/// fails under [`UnsupportedPolicy::Error`] before anything runs. A failed analysis ends the
/// run with its error (the rows computed before it stay in the CSV); the analyses after it do
/// not run.
pub fn run_deck(
    path: &Path,
    opts: RunOptions,
    observer: &mut dyn RunObserver,
) -> Result<DeckReport, RunError> {
    let parse = crate::netlist::ParseOptions {
        include_dirs: include_dirs(&opts.include_dirs),
    };
    let deck = crate::netlist::parse_file(path, &parse).map_err(with_source_line)?;
    let eo = param_overrides(&deck, &opts.params)?;
    let el = crate::elaborate::elaborate_with(&deck, &eo).map_err(with_source_line)?;
    run_elaborated(&deck, &eo, el, path, opts, observer)
}

/// As [`run_deck`], on a netlist already parsed (`deck`, from `path` or from text with
/// `path` its name in messages) and elaborated with `eo` (`el`, whose analyses the caller
/// may have replaced). `deck` and `eo` elaborate it again where an analysis needs that
/// (`.step`, `.dc` of a parameter, a resistor or TEMP); `opts.include_dirs` and
/// `opts.params` are not used.
pub fn run_elaborated(
    deck: &crate::netlist::Deck,
    eo: &ElaborateOptions,
    el: Elaborated,
    path: &Path,
    opts: RunOptions,
    observer: &mut dyn RunObserver,
) -> Result<DeckReport, RunError> {
    if !deck.control.is_empty() {
        // The control block says what runs: the dot analyses only with `run`.
        let (meas_csv, four_csv) = (opts.meas_csv.clone(), opts.four_csv.clone());
        let report = control::run_control(path, deck, eo, opts, observer)?;
        write_measure_csvs(&meas_csv, &four_csv, &report.results)?;
        return Ok(report);
    }
    el.check_supported(opts.unsupported)
        .map_err(with_source_line)?;
    if !el.steps.is_empty() {
        return step::run_steps(path, deck, eo, el, opts, observer);
    }
    for w in &el.warnings {
        observer.warning(&RunWarning::Netlist(w.clone()));
    }
    let redo = Redo { deck, eo };
    let mut opts = opts;
    let (csv, per_analysis) = (std::mem::take(&mut opts.csv), Vec::new());
    let plan = Plan {
        csv,
        per_analysis,
        keep_plots: false,
    };
    let run = run_once(path, &redo, el, plan, &opts, observer)?;
    let report = run.report;
    if let Some(e) = run.error {
        return Err(e);
    }
    write_measure_csvs(&opts.meas_csv, &opts.four_csv, &report.results)?;
    Ok(report)
}

/// The elaboration overrides of `--param NAME=VALUE` (`params`), each name checked against
/// the deck's top-level `.param`s.
pub fn param_overrides(
    deck: &crate::netlist::Deck,
    params: &[(String, f64)],
) -> Result<ElaborateOptions, RunError> {
    let mut eo = ElaborateOptions::default();
    for (name, value) in params {
        let name = name.to_lowercase();
        if !deck.body.params.iter().any(|p| p.name == name) {
            let known: Vec<&str> = deck.body.params.iter().map(|p| p.name.as_str()).collect();
            let has = if known.is_empty() {
                "the deck has no top-level .param".to_string()
            } else {
                format!("its top-level .params are {}", known.join(", "))
            };
            return Err(RunError::Usage(format!(
                "--param {name}={value}: the deck defines no top-level .param '{name}' ({has})"
            )));
        }
        eo.param_overrides.insert(name, *value);
    }
    Ok(eo)
}

/// Parses `NAME=VALUE` (VALUE a number with SPICE suffixes, `2.2k`), as `--param` takes it.
pub fn parse_param(s: &str) -> Result<(String, f64), String> {
    let form = || format!("--param '{s}': expected NAME=VALUE, e.g. --param R=2.2k");
    let (name, value) = s.split_once('=').ok_or_else(form)?;
    let name = name.trim();
    let ok_name = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if !ok_name {
        return Err(form());
    }
    match crate::netlist::parse_number(value.trim()) {
        Some(v) if v.is_finite() => Ok((name.to_lowercase(), v)),
        _ => Err(format!(
            "--param '{s}': '{}' is not a number (SPICE suffixes allowed: 2.2k, 10u)",
            value.trim()
        )),
    }
}

/// The deck as parsed and the overrides it was elaborated with: what a `.dc` of a
/// parameter or resistor elaborates again at each point.
pub(crate) struct Redo<'a> {
    pub deck: &'a crate::netlist::Deck,
    pub eo: &'a ElaborateOptions,
}

/// Where one run's CSVs go: `csv`, or (a `.step` run's) one writer per analysis.
pub(crate) struct Plan {
    pub csv: CsvOutput,
    pub per_analysis: Vec<Box<dyn Write>>,
    /// Keep every analysis's plot in its result (`data`), as a `.control` block needs.
    pub keep_plots: bool,
}

/// One run of the analyses: its report, and the error that stopped it (the results before
/// it are in the report).
pub(crate) struct Ran {
    pub report: DeckReport,
    pub error: Option<RunError>,
}

/// The raw file's part of analysis `k`: `FILE.aK.part` beside it.
fn analysis_part(raw: &Path, k: usize) -> PathBuf {
    let name = raw.file_name().unwrap_or_default().to_string_lossy();
    raw.with_file_name(format!("{name}.a{k}.part"))
}

/// Runs the analyses of `el` (read from `path`; `redo` is its deck) with the outputs of
/// `opts` but the CSVs of `plan`. The `.meas`/`.four` CSVs are the caller's. The raw file
/// holds one plot per analysis, in order (those finished when one fails).
pub(crate) fn run_once(
    path: &Path,
    redo: &Redo<'_>,
    el: Elaborated,
    plan: Plan,
    opts: &RunOptions,
    observer: &mut dyn RunObserver,
) -> Result<Ran, RunError> {
    let n = el.analyses.len().max(1);
    let ran = run_analyses(path, redo, el, plan, opts, observer);
    if let Some((raw, _)) = &opts.raw {
        let io =
            |e: std::io::Error| RunError::Failed(format!("cannot write {}: {e}", raw.display()));
        let parts: Vec<PathBuf> = (0..n)
            .map(|k| analysis_part(raw, k))
            .filter(|p| p.exists())
            .collect();
        if !parts.is_empty() {
            let mut out = std::io::BufWriter::new(std::fs::File::create(raw).map_err(io)?);
            for part in &parts {
                let mut f = std::fs::File::open(part).map_err(io)?;
                std::io::copy(&mut f, &mut out).map_err(io)?;
                drop(f);
                let _ = std::fs::remove_file(part);
            }
            out.flush().map_err(io)?;
        }
    }
    ran
}

/// Writes `plot` as the raw file part of analysis `k` (when a raw file is asked for).
fn write_raw_part(opts: &RunOptions, k: usize, plot: &crate::output::Plot) -> Result<(), RunError> {
    let Some((raw, format)) = &opts.raw else {
        return Ok(());
    };
    let part = analysis_part(raw, k);
    let io = |e: std::io::Error| RunError::Failed(format!("cannot write {}: {e}", raw.display()));
    let mut w = std::io::BufWriter::new(std::fs::File::create(&part).map_err(io)?);
    crate::output::write_plot(&mut w, plot, *format).map_err(io)?;
    w.flush().map_err(io)
}

fn run_analyses(
    path: &Path,
    redo: &Redo<'_>,
    el: Elaborated,
    plan: Plan,
    opts: &RunOptions,
    observer: &mut dyn RunObserver,
) -> Result<Ran, RunError> {
    // `.print ac vm(out)` and the like name parts of complex vectors: the `.ac` columns.
    let real_saves: Vec<String> = (el.saves.iter())
        .filter(|s| !is_ac_only(s))
        .cloned()
        .collect();
    let vectors = resolve_vectors(&el.circuit, &real_saves)?;
    let ac_vectors = resolve_ac_vectors(&el.circuit, &el.saves)?;
    let measured_vectors = measure::measured_vectors(&el.circuit, &vectors);
    let tran_measures: Vec<crate::measure::Measure> = el
        .measures
        .iter()
        .filter(|m| crate::measure::applies(m, crate::output::PlotKind::Tran))
        .cloned()
        .collect();
    let sweep_measures = |a: crate::netlist::MeasAnalysis| -> Vec<crate::measure::Measure> {
        (el.measures.iter())
            .filter(|m| m.analysis == Some(a))
            .cloned()
            .collect()
    };
    let ac_measures = sweep_measures(crate::netlist::MeasAnalysis::Ac);
    let dc_measures = sweep_measures(crate::netlist::MeasAnalysis::Dc);
    for (measures, kind) in [(&ac_measures, "ac"), (&dc_measures, "dc")] {
        let has = el.analyses.iter().any(|a| match a {
            AnalysisRequest::Ac(_) => kind == "ac",
            AnalysisRequest::Dc(_) => kind == "dc",
            _ => false,
        });
        if !has && let Some(m) = measures.first() {
            return Err(RunError::Failed(format!(
                "{}: '.meas {kind} {}' needs an .{kind} and the deck has none",
                m.loc, m.name
            )));
        }
    }
    let fours = el.fours.clone();
    let params = el.params.clone();
    let has_tran = el
        .analyses
        .iter()
        .any(|a| matches!(a, AnalysisRequest::Tran(_)));
    if !has_tran && let Some(m) = tran_measures.first() {
        return Err(RunError::Failed(format!(
            "{}: '.meas {}' needs a transient and the deck has no .tran",
            m.loc, m.name
        )));
    }
    if !has_tran && let Some(f) = fours.first() {
        return Err(RunError::Failed(format!(
            "{}: '.four' needs a transient and the deck has no .tran",
            f.loc
        )));
    }
    let title = el.circuit.title.clone();
    let analyses = if el.analyses.is_empty() {
        vec![AnalysisRequest::Op]
    } else {
        el.analyses.clone()
    };
    let mut options = el.options;
    if let Some(m) = opts.max_memory {
        options.max_memory = m;
    }
    let mut sys = System::new(el.circuit, options)?;
    if let Some(c) = &opts.cancel {
        sys.set_cancel(c.clone());
    }
    let deck = DeckInfo {
        path: path.to_path_buf(),
        title,
        unknowns: sys.size(),
        vectors: vectors.iter().map(|v| v.name.clone()).collect(),
        analyses: analyses.clone(),
    };
    observer.loaded(&deck);
    let (csv_files, mut csv_writer) = match plan.csv {
        CsvOutput::None => (vec![None; analyses.len()], None),
        CsvOutput::File(p) => (csv_paths(&p, &analyses), None),
        CsvOutput::Writer(w) => (vec![None; analyses.len()], Some(w)),
    };
    let mut per_analysis: Vec<Option<Box<dyn Write>>> =
        plan.per_analysis.into_iter().map(Some).collect();
    per_analysis.resize_with(analyses.len(), || None);
    let has_tran = analyses
        .iter()
        .any(|a| matches!(a, AnalysisRequest::Tran(_)));
    if !has_tran && opts.plot.is_some() {
        observer.warning(&RunWarning::Output(
            "the plot (--plot) is drawn for a .tran only; this deck has none (the raw file -r holds every analysis)".into(),
        ));
    }
    // The sweeps and the operating point keep their plots for the raw file too.
    let keep = plan.keep_plots || opts.raw.is_some();
    let mut results = Vec::new();
    for (k, (an, csv_path)) in analyses.iter().zip(&csv_files).enumerate() {
        let writer = match per_analysis[k].as_mut() {
            Some(w) => Some(w),
            None => csv_writer.as_mut(),
        };
        let done = |results: Vec<AnalysisResult>, sys: System, error: RunError| Ran {
            report: DeckReport {
                deck: deck.clone(),
                results,
                stats: sys.stats,
                steps: Vec::new(),
            },
            error: Some(error),
        };
        let result = match an {
            AnalysisRequest::Op => {
                // `.op` takes the sources' DC values (`DC 0.25 PULSE(…)` is 0.25 V).
                sys.set_dc_values(true);
                let op = operating_point(&mut sys, None);
                sys.set_dc_values(false);
                let op = match op {
                    Ok(op) => op,
                    Err(e) => return Ok(done(results, sys, e.into())),
                };
                let values = sys
                    .circuit()
                    .unknowns()
                    .iter()
                    .enumerate()
                    .map(|(i, u)| (u.vector_name(), op.x[i + 1]))
                    .collect();
                let op = OpResult {
                    method: op.method,
                    iterations: op.iterations,
                    values,
                };
                if let Err(e) = write_raw_part(opts, k, &op.plot(&deck.title)) {
                    return Ok(done(results, sys, e));
                }
                AnalysisResult::Op(op)
            }
            AnalysisRequest::Tran(t) => {
                let raw_part = (opts.raw.as_ref()).map(|(p, f)| (analysis_part(p, k), *f));
                let outputs = tran::Outputs {
                    csv_path: csv_path.as_deref(),
                    csv_writer: writer,
                    raw: raw_part.as_ref(),
                    plot: opts.plot.as_deref(),
                    measured: (!tran_measures.is_empty() || !fours.is_empty() || plan.keep_plots)
                        .then(|| tran::Measured {
                            vectors: measured_vectors.clone(),
                            measures: &tran_measures,
                            fours: &fours,
                            params: &params,
                            keep: plan.keep_plots,
                        }),
                };
                match tran::run_transient(&mut sys, &deck, t, &vectors, outputs, observer) {
                    Ok(r) => AnalysisResult::Tran(r),
                    Err(e) => return Ok(done(results, sys, e)),
                }
            }
            AnalysisRequest::Ac(a) => {
                let measured = (!ac_measures.is_empty() || keep).then(|| sweeps::SweepMeasures {
                    measures: &ac_measures,
                    params: &params,
                    vectors: &measured_vectors,
                    keep,
                });
                let to = target(csv_path, writer);
                match sweeps::run_ac(&mut sys, &deck, a, &ac_vectors, measured, to) {
                    Ok(r) => {
                        if let Some(p) = &r.data
                            && let Err(e) = write_raw_part(opts, k, p)
                        {
                            return Ok(done(results, sys, e));
                        }
                        AnalysisResult::Ac(r)
                    }
                    Err(e) => return Ok(done(results, sys, e)),
                }
            }
            AnalysisRequest::Dc(d) => {
                let measured = (!dc_measures.is_empty() || keep).then(|| sweeps::SweepMeasures {
                    measures: &dc_measures,
                    params: &params,
                    vectors: &measured_vectors,
                    keep,
                });
                let to = target(csv_path, writer);
                let r = if d.iter().any(|s| s.var.needs_elaboration()) {
                    sweeps::run_dc_elaborated(&mut sys, redo, &deck, d, &vectors, measured, to)
                } else {
                    sweeps::run_dc(&mut sys, &deck, d, &vectors, measured, to)
                };
                match r {
                    Ok(r) => {
                        if let Some(p) = &r.data
                            && let Err(e) = write_raw_part(opts, k, p)
                        {
                            return Ok(done(results, sys, e));
                        }
                        AnalysisResult::Dc(r)
                    }
                    Err(e) => return Ok(done(results, sys, e)),
                }
            }
        };
        observer.analysis_done(&result, &sys.stats);
        let failed = match &result {
            AnalysisResult::Tran(r) => r.error.clone(),
            _ => None,
        };
        results.push(result);
        if let Some(e) = failed {
            return Ok(done(results, sys, RunError::Failed(e)));
        }
    }
    Ok(Ran {
        report: DeckReport {
            deck,
            results,
            stats: sys.stats,
            steps: Vec::new(),
        },
        error: None,
    })
}

/// Adds the counts of `more` to `to`.
pub(crate) fn add_stats(to: &mut Stats, more: &Stats) {
    to.newton_iterations += more.newton_iterations;
    to.accepted_steps += more.accepted_steps;
    to.rejected_steps += more.rejected_steps;
    to.factorisations += more.factorisations;
}

/// Writes the `.meas` and `.four` results of the run's transients to the files asked for
/// (a file only when there is something for it).
fn write_measure_csvs(
    meas_csv: &Option<PathBuf>,
    four_csv: &Option<PathBuf>,
    results: &[AnalysisResult],
) -> Result<(), RunError> {
    use crate::measure::MeasAnalysis;
    let (mut meas, mut fourier) = (Vec::new(), Vec::new());
    for r in results {
        match r {
            AnalysisResult::Tran(t) => {
                meas.push((MeasAnalysis::Tran, t.measures.clone()));
                fourier.extend(t.fourier.iter().cloned());
            }
            AnalysisResult::Ac(a) => meas.push((MeasAnalysis::Ac, a.measures.clone())),
            AnalysisResult::Dc(d) => meas.push((MeasAnalysis::Dc, d.measures.clone())),
            AnalysisResult::Op(_) => {}
        }
    }
    meas.retain(|(_, m)| !m.is_empty());
    if let Some(p) = meas_csv
        && !meas.is_empty()
    {
        measure::write_meas_csv(p, &meas)?;
    }
    if let Some(p) = four_csv
        && !fourier.is_empty()
    {
        measure::write_four_csv(p, &fourier)?;
    }
    Ok(())
}

impl DeckReport {
    /// The names of the measures and `.four` vectors that could not be evaluated (each
    /// `.four` vector as `.four v(out)`), in order.
    pub fn failed_measures(&self) -> Vec<String> {
        let mut out = Vec::new();
        for r in &self.results {
            let measures = match r {
                AnalysisResult::Tran(t) => &t.measures[..],
                AnalysisResult::Ac(a) => &a.measures[..],
                AnalysisResult::Dc(d) => &d.measures[..],
                AnalysisResult::Op(_) => &[],
            };
            for m in measures {
                if m.outcome.is_err() {
                    out.push(m.name.clone());
                }
            }
            if let AnalysisResult::Tran(t) = r {
                for f in &t.fourier {
                    if f.outcome.is_err() {
                        out.push(format!(".four {}", f.vector));
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{AcOptions, AcSpacing, TransientOptions};

    #[test]
    fn csv_paths_keep_one_file_and_split_several() {
        let ac = AnalysisRequest::Ac(AcOptions {
            spacing: AcSpacing::Dec,
            points: 1,
            fstart: 1.0,
            fstop: 10.0,
        });
        let tran = AnalysisRequest::Tran(TransientOptions::new(1.0, 2.0));
        let base = Path::new("dir/out.csv");
        let one = csv_paths(base, &[AnalysisRequest::Op, tran.clone()]);
        assert_eq!(one, vec![None, Some(PathBuf::from("dir/out.csv"))]);
        let many = csv_paths(base, &[ac.clone(), tran, ac]);
        let names: Vec<PathBuf> = many.into_iter().flatten().collect();
        assert_eq!(
            names,
            ["dir/out.ac.csv", "dir/out.tran.csv", "dir/out.ac2.csv"].map(PathBuf::from)
        );
        let bare = csv_paths(
            Path::new("out"),
            &[
                AnalysisRequest::Dc(Vec::new()),
                AnalysisRequest::Op,
                AnalysisRequest::Dc(Vec::new()),
            ],
        );
        assert_eq!(bare[0], Some(PathBuf::from("out.dc")));
        assert_eq!(bare[2], Some(PathBuf::from("out.dc2")));
    }
}
