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

mod measure;
mod sweeps;
mod tran;

pub use measure::FourResult;
pub use sweeps::{AcResult, DcResult};

pub use tran::{
    CSV_FIELD_BYTES, CSV_WARN_BYTES, CsvEstimate, TranResult, Waveforms, check_plot_memory,
};

use crate::analysis::{Stats, System, TransientOptions, operating_point};
use crate::elaborate::load::{load_netlist, with_source_line};
use crate::elaborate::{AnalysisRequest, UnsupportedPolicy};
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
/// then `RESONA_VENDOR_MODELS` when it is set.
pub fn include_dirs(given: &[PathBuf]) -> Vec<PathBuf> {
    let mut dirs = given.to_vec();
    if let Some(v) = std::env::var_os("RESONA_VENDOR_MODELS") {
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
}

impl fmt::Display for RunWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunWarning::Netlist(w) => write!(f, "{w}"),
            RunWarning::LargeCsv(m) => write!(f, "run: warning: {m}"),
            RunWarning::Plot(m) => f.write_str(m),
            RunWarning::Output(m) => write!(f, "run: warning: {m}"),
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
}

/// Where an `.ac` or `.dc` writes: its file, else the writer, else nowhere.
fn target<'a>(path: &'a Option<PathBuf>, writer: &'a mut Option<Box<dyn Write>>) -> CsvTarget<'a> {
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
    let kind = |a: &AnalysisRequest| match a {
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
    let el = load_netlist(path, &include_dirs(&opts.include_dirs))?;
    run_elaborated(el, path, opts, observer)
}

/// As [`run_deck`], on a netlist already read and elaborated (from `path`, or from text
/// with `path` its name in messages); `opts.include_dirs` is not used.
pub fn run_elaborated(
    el: crate::elaborate::Elaborated,
    path: &Path,
    opts: RunOptions,
    observer: &mut dyn RunObserver,
) -> Result<DeckReport, RunError> {
    el.check_supported(opts.unsupported)
        .map_err(with_source_line)?;
    for w in &el.warnings {
        observer.warning(&RunWarning::Netlist(w.clone()));
    }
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
    if let Some(c) = opts.cancel {
        sys.set_cancel(c);
    }
    let deck = DeckInfo {
        path: path.to_path_buf(),
        title,
        unknowns: sys.size(),
        vectors: vectors.iter().map(|v| v.name.clone()).collect(),
        analyses: analyses.clone(),
    };
    observer.loaded(&deck);
    let (csv_files, mut csv_writer) = match opts.csv {
        CsvOutput::None => (vec![None; analyses.len()], None),
        CsvOutput::File(p) => (csv_paths(&p, &analyses), None),
        CsvOutput::Writer(w) => (vec![None; analyses.len()], Some(w)),
    };
    let has_tran = analyses
        .iter()
        .any(|a| matches!(a, AnalysisRequest::Tran(_)));
    if !has_tran && (opts.raw.is_some() || opts.plot.is_some()) {
        observer.warning(&RunWarning::Output(
            "the raw file and the plot are written for a .tran only; this deck has none".into(),
        ));
    }
    let mut results = Vec::new();
    for (an, csv_path) in analyses.iter().zip(&csv_files) {
        let result = match an {
            AnalysisRequest::Op => {
                // `.op` takes the sources' DC values (`DC 0.25 PULSE(…)` is 0.25 V).
                sys.set_dc_values(true);
                let op = operating_point(&mut sys, None);
                sys.set_dc_values(false);
                let op = op?;
                let values = sys
                    .circuit()
                    .unknowns()
                    .iter()
                    .enumerate()
                    .map(|(i, u)| (u.vector_name(), op.x[i + 1]))
                    .collect();
                AnalysisResult::Op(OpResult {
                    method: op.method,
                    iterations: op.iterations,
                    values,
                })
            }
            AnalysisRequest::Tran(t) => {
                let outputs = tran::Outputs {
                    csv_path: csv_path.as_deref(),
                    csv_writer: csv_writer.as_mut(),
                    raw: opts.raw.as_ref(),
                    plot: opts.plot.as_deref(),
                    measured: (!tran_measures.is_empty() || !fours.is_empty()).then(|| {
                        tran::Measured {
                            vectors: measured_vectors.clone(),
                            measures: &tran_measures,
                            fours: &fours,
                            params: &params,
                        }
                    }),
                };
                AnalysisResult::Tran(tran::run_transient(
                    &mut sys, &deck, t, &vectors, outputs, observer,
                )?)
            }
            AnalysisRequest::Ac(a) => AnalysisResult::Ac(sweeps::run_ac(
                &mut sys,
                &deck,
                a,
                &ac_vectors,
                target(csv_path, &mut csv_writer),
            )?),
            AnalysisRequest::Dc(d) => AnalysisResult::Dc(sweeps::run_dc(
                &mut sys,
                &deck,
                d,
                &vectors,
                target(csv_path, &mut csv_writer),
            )?),
        };
        observer.analysis_done(&result, &sys.stats);
        let failed = match &result {
            AnalysisResult::Tran(r) => r.error.clone(),
            _ => None,
        };
        results.push(result);
        if let Some(e) = failed {
            return Err(RunError::Failed(e));
        }
    }
    write_measure_csvs(&opts.meas_csv, &opts.four_csv, &results)?;
    Ok(DeckReport {
        deck,
        results,
        stats: sys.stats,
    })
}

/// Writes the `.meas` and `.four` results of the run's transients to the files asked for
/// (a file only when there is something for it).
fn write_measure_csvs(
    meas_csv: &Option<PathBuf>,
    four_csv: &Option<PathBuf>,
    results: &[AnalysisResult],
) -> Result<(), RunError> {
    let trans = results.iter().filter_map(|r| match r {
        AnalysisResult::Tran(t) => Some(t),
        _ => None,
    });
    let (mut meas, mut fourier) = (Vec::new(), Vec::new());
    for t in trans {
        meas.extend(t.measures.iter().cloned());
        fourier.extend(t.fourier.iter().cloned());
    }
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
            if let AnalysisResult::Tran(t) = r {
                for m in &t.measures {
                    if m.outcome.is_err() {
                        out.push(m.name.clone());
                    }
                }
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
