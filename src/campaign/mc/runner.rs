//! A Monte Carlo or worst-case campaign as `resona mc` runs it: the units of a shard (or one
//! sample), each journaled as it finishes, an interrupted run resumed from its journal, the
//! CSV written sorted at the end, and the statistics, histograms and assertions of its
//! measures.

use super::measure::parse_measure;
use super::stats::{Assertion, summarize};
use super::worst::Plan;
use super::{Analysis, Campaign, FrespSetup, Outcome};
use crate::analysis::{Cancel, TimeLimit};
use crate::campaign::journal::{
    UnitJournal, UnitJournalContent, csv_line, journal_path, write_output,
};
use crate::campaign::shard::Shard;
use crate::campaign::sweep::{Direction, LinearGrid};
use crate::elaborate::ElaborateOptions;
use crate::elaborate::load::with_source_line;
use crate::elaborate::tolerance::{Draws, KindTolerance, PassiveKind};
use crate::expr::tolerance::Spread;
use crate::netlist::{ParseOptions, parse_file};
use crate::output::format_number;
use crate::run::{RunError, include_dirs};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

/// The analysis each unit of a campaign runs, with its measures (`NAME=FUNC(…)` texts).
#[derive(Clone, Debug, PartialEq)]
pub enum McAnalysisSpec {
    /// The netlist's `.tran`, measured `.meas`-style (`mc … run`).
    Transient {
        /// The measures.
        measures: Vec<String>,
    },
    /// A frequency response, measured at its extrema (`mc … fresp`).
    Fresp {
        /// The driving SIN source (any case).
        source: String,
        /// The frequencies `LO:HI:N`, rad/s (Hz with `hz`).
        omega: LinearGrid,
        /// `omega` and the measures' frequencies are in Hz.
        hz: bool,
        /// The sweep measured.
        direction: Direction,
        /// Fixed trapezoidal steps per drive period (at least 8).
        steps: usize,
        /// Periodicity tolerance of each steady state (relative).
        pss_tol: f64,
        /// The measures.
        measures: Vec<String>,
    },
}

impl McAnalysisSpec {
    /// The measures' texts.
    pub fn measures(&self) -> &[String] {
        match self {
            McAnalysisSpec::Transient { measures } | McAnalysisSpec::Fresp { measures, .. } => {
                measures
            }
        }
    }

    /// The analysis as the journal's fingerprint records it (`analysis=…`), unchanged since
    /// the fingerprint was introduced.
    fn fingerprint(&self) -> String {
        match self {
            McAnalysisSpec::Transient { measures } => {
                format!("Run(McRun {{ measures: {measures:?} }})")
            }
            McAnalysisSpec::Fresp {
                source,
                omega,
                hz,
                direction,
                steps,
                pss_tol,
                measures,
            } => format!(
                "Fresp(McFresp {{ source: {source:?}, omega: {:?}, hz: {hz:?}, direction: {direction:?}, steps: {steps:?}, pss_tol: {pss_tol:?}, measures: {measures:?} }})",
                omega.text
            ),
        }
    }
}

/// What a Monte Carlo or worst-case campaign computes and where it writes: everything
/// `resona mc` is given but how it reports.
#[derive(Clone, Debug, PartialEq)]
pub struct McSpec {
    /// The netlist.
    pub netlist: PathBuf,
    /// Directories searched for `.include`/`.lib` files (`-I`; see [`include_dirs`]).
    pub include: Vec<PathBuf>,
    /// Monte Carlo samples (`None` with `worst_case`).
    pub runs: Option<usize>,
    /// Corners of the tolerances instead of random samples.
    pub worst_case: bool,
    /// Campaign seed: sample k's values depend only on (seed, k).
    pub seed: u64,
    /// Run this sample alone (0-based); its row is that of the full run.
    pub sample: Option<usize>,
    /// The shard computed (`None`: the whole campaign).
    pub shard: Option<Shard>,
    /// Tolerances of every element of a kind, e.g. `R=1%,C=5%,dist=gauss:3sigma`.
    pub tol: Option<String>,
    /// Regression bounds `NAME in [LO, HI]`.
    pub asserts: Vec<String>,
    /// The analysis each unit runs.
    pub analysis: McAnalysisSpec,
    /// The CSV written sorted at the end (`None`: nowhere, the rows are only returned); its
    /// journal is `FILE.partial`.
    pub output: Option<PathBuf>,
    /// Continue from the journal of an interrupted run.
    pub resume: bool,
    /// Time limit of each unit (`None`: none).
    pub unit_timeout: Option<Duration>,
    /// Top-level `.param` values to use instead of the deck's (`--param NAME=VALUE`; see
    /// [`crate::run::param_overrides`]).
    pub params: Vec<(String, f64)>,
    /// Stops every unit being computed when it fires (their rows hold "interrupted:
    /// cancelled"; finished units stay in the journal).
    pub cancel: Cancel,
}

impl McSpec {
    /// Units of the whole campaign, when its arguments tell (`runs`; a worst case's corner
    /// count depends on the netlist's tolerances).
    pub fn units(&self) -> Option<usize> {
        if self.worst_case { None } else { self.runs }
    }

    /// The unit's time limit with its error text.
    fn unit_limit(&self) -> Option<TimeLimit> {
        self.unit_timeout.map(|limit| TimeLimit {
            limit,
            reason: format!(
                "timeout: the unit exceeded --unit-timeout of {} s",
                limit.as_secs_f64()
            ),
        })
    }
}

/// Parses `R=1%,C=5%[,dist=uniform|gauss:3sigma]`: the tolerance of every resistor,
/// capacitor or inductor, uniform or Gaussian (the tolerance at N σ).
pub fn parse_tol(s: &str) -> Result<Vec<KindTolerance>, String> {
    let bad = |why: String| {
        format!("bad --tol '{s}': {why} (expected e.g. R=1%,C=5% or R=1%,dist=gauss:3sigma)")
    };
    let mut spread = Spread::Uniform;
    let mut kinds = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| bad(format!("'{part}' is not KIND=VALUE")))?;
        let k = k.trim().to_ascii_lowercase();
        let v = v.trim().to_ascii_lowercase();
        if k == "dist" {
            spread = if v == "uniform" {
                Spread::Uniform
            } else if let Some(rest) = v.strip_prefix("gauss") {
                let n = rest.strip_prefix(':').unwrap_or(rest);
                let n = n.strip_suffix("sigma").unwrap_or(n);
                let sigmas = if n.is_empty() {
                    3.0
                } else {
                    n.parse::<f64>()
                        .ok()
                        .filter(|x| *x > 0.0 && x.is_finite())
                        .ok_or_else(|| bad(format!("'{v}': expected gauss:Nsigma, N > 0")))?
                };
                Spread::Gauss { sigmas }
            } else {
                return Err(bad(format!("unknown distribution '{v}'")));
            };
            continue;
        }
        let kind = match k.as_str() {
            "r" => PassiveKind::R,
            "c" => PassiveKind::C,
            "l" => PassiveKind::L,
            _ => return Err(bad(format!("unknown element kind '{k}' (R, C or L)"))),
        };
        let rel = crate::netlist::parse_number(&v)
            .filter(|x| (0.0..1.0).contains(x))
            .ok_or_else(|| bad(format!("'{v}' is not a tolerance in [0, 100%)")))?;
        if kinds.iter().any(|t: &KindTolerance| t.kind == kind) {
            return Err(bad(format!("{} given twice", kind.letter())));
        }
        kinds.push(KindTolerance {
            kind,
            rel,
            spread: Spread::Uniform,
        });
    }
    if kinds.is_empty() {
        return Err(bad("no element kind given".into()));
    }
    for k in &mut kinds {
        k.spread = spread;
    }
    Ok(kinds)
}

/// The campaign about to run.
#[derive(Clone, Debug, PartialEq)]
pub struct McStart {
    /// Toleranced elements (the CSV's value columns).
    pub elements: usize,
    /// Tolerance variables.
    pub variables: usize,
    /// Units this run owns.
    pub units: usize,
    /// Units of the whole campaign.
    pub total: usize,
    /// `sample` or `corner`: the CSV's first column and the name of a unit.
    pub unit_name: &'static str,
    /// The shard.
    pub shard: Shard,
}

/// What a running campaign reports. Units finish on several threads at once, so the methods
/// take `&self`; each does nothing by default.
pub trait McObserver: Sync {
    /// The netlist has no tolerances: every unit is nominal.
    fn no_tolerances(&self) {}
    /// The units are about to be computed.
    fn started(&self, _start: &McStart) {}
    /// `done` of the run's `units` were read back from the journal.
    fn resumed(&self, _done: usize, _units: usize) {}
    /// The units not yet done are about to be computed (`done` of `units` are).
    fn computing(&self, _done: usize, _units: usize) {}
    /// A unit has finished (journaled, when there is a journal).
    fn unit_done(&self, _unit: usize, _outcome: &Outcome) {}
}

impl McObserver for () {}

/// One assertion checked on every unit that did not fail.
#[derive(Clone, Debug, PartialEq)]
pub struct AssertionReport {
    /// The bound.
    pub assertion: Assertion,
    /// Units checked (those that did not fail).
    pub checked: usize,
    /// Each violation: `sample 7: 1.234567e-3` (or `(not computed)`).
    pub violations: Vec<String>,
}

/// What a campaign computed.
#[derive(Debug)]
pub struct McOutcome {
    /// The campaign (its toleranced elements and measures).
    pub campaign: Campaign,
    /// `sample` or `corner`.
    pub unit_name: &'static str,
    /// The CSV header: `sample|corner,<element>…,<measure>…,error`.
    pub header: Vec<String>,
    /// Each finished unit's outcome, by unit (resumed ones included).
    pub rows: BTreeMap<usize, Outcome>,
    /// Units read back from the journal.
    pub resumed: usize,
    /// The assertions, checked.
    pub assertions: Vec<AssertionReport>,
    /// The output file written.
    pub written: Option<PathBuf>,
}

fn cell(v: Option<f64>) -> String {
    v.map(format_number).unwrap_or_default()
}

/// A unit's CSV row.
fn row_fields(unit: usize, o: &Outcome) -> Vec<String> {
    let mut r = vec![unit.to_string()];
    r.extend(o.values.iter().map(|v| cell(*v)));
    r.extend(o.measures.iter().map(|v| cell(*v)));
    r.push(o.error.clone().unwrap_or_default());
    r
}

/// Reads a row back (values are printed exactly, so this is lossless).
fn parse_row(fields: &[String], ncols: usize, nmeas: usize) -> Option<(usize, Outcome)> {
    if fields.len() != 2 + ncols + nmeas {
        return None;
    }
    let unit = fields[0].parse().ok()?;
    let num = |s: &String| -> Option<Option<f64>> {
        if s.is_empty() {
            Some(None)
        } else {
            s.parse::<f64>().ok().map(Some)
        }
    };
    let values = fields[1..1 + ncols]
        .iter()
        .map(num)
        .collect::<Option<Vec<_>>>()?;
    let measures = fields[1 + ncols..1 + ncols + nmeas]
        .iter()
        .map(num)
        .collect::<Option<Vec<_>>>()?;
    let e = &fields[1 + ncols + nmeas];
    Some((
        unit,
        Outcome {
            values,
            measures,
            error: (!e.is_empty()).then(|| e.clone()),
        },
    ))
}

/// What differs between a journal's first lines and this campaign's
/// fingerprint and header, in words.
fn campaign_difference(lines: &[Vec<String>], fingerprint: &[String], header: &[String]) -> String {
    let Some(old) = lines.first() else {
        return "the journal is empty".into();
    };
    let key = |f: &str| f.split_once('=').map_or(f, |(k, _)| k).to_string();
    let mut what: Vec<String> = Vec::new();
    for f in fingerprint {
        let k = key(f);
        if !old.iter().any(|o| o == f) {
            what.push(match k.as_str() {
                "inputs" => "the content of the netlist or of a file it includes".into(),
                "resona" => "the version of resona".into(),
                "units" => "the number of runs".into(),
                "tol" => "the tolerances".into(),
                "analysis" => "the analysis or its measures".into(),
                other if other.starts_with('#') => "the journal's format".into(),
                other => format!("the {other}"),
            });
        }
    }
    if what.is_empty() && lines.get(1).map(Vec::as_slice) != Some(header) {
        what.push("the columns".into());
    }
    if what.is_empty() {
        "it differs".into()
    } else {
        format!("changed: {}", what.join(", "))
    }
}

impl McOutcome {
    /// The CSV, sorted by unit.
    pub fn csv(&self) -> String {
        let mut text = csv_line(&self.header);
        for (u, o) in &self.rows {
            text += &csv_line(&row_fields(*u, o));
        }
        text
    }

    /// The units that failed (their rows hold the error).
    pub fn failed(&self) -> Vec<(usize, &Outcome)> {
        self.rows
            .iter()
            .filter(|(_, o)| o.error.is_some())
            .map(|(u, o)| (*u, o))
            .collect()
    }

    /// Each measure's values over the units that have one.
    fn values(&self, k: usize) -> Vec<f64> {
        self.rows.values().filter_map(|o| o.measures[k]).collect()
    }

    /// One line per measure: its statistics (n, mean, std, min, max, p5, p50, p95), and for
    /// a worst case the settings of the corners where it is largest and smallest.
    pub fn summary(&self) -> Vec<String> {
        let mut lines = Vec::new();
        let worst = self.unit_name == "corner";
        for (k, m) in self.campaign.measures().iter().enumerate() {
            let Some(s) = summarize(&self.values(k)) else {
                lines.push(format!("  {}: no values", m.name));
                continue;
            };
            lines.push(format!(
                "  {}: n = {}, mean = {:.6e}, std = {:.4e}, min = {:.6e}, max = {:.6e}, p5 = {:.6e}, p50 = {:.6e}, p95 = {:.6e}",
                m.name, s.count, s.mean, s.std_dev, s.min, s.max, s.p5, s.p50, s.p95
            ));
            if worst {
                for (what, want) in [("max", s.max), ("min", s.min)] {
                    if let Some((u, o)) =
                        self.rows.iter().find(|(_, o)| o.measures[k] == Some(want))
                    {
                        let settings: Vec<String> = self
                            .campaign
                            .columns
                            .iter()
                            .zip(&o.values)
                            .map(|(c, v)| {
                                format!("{c}={}", v.map(format_number).unwrap_or_default())
                            })
                            .collect();
                        lines.push(format!(
                            "    {what} {want:.6e} at {} {u}: {}",
                            self.unit_name,
                            settings.join(" ")
                        ));
                    }
                }
            }
        }
        lines
    }

    /// The measures that could not be computed for some units that did not fail: (measure
    /// name, those units).
    pub fn missing_measures(&self) -> Vec<(String, Vec<usize>)> {
        let mut out = Vec::new();
        for (k, m) in self.campaign.measures().iter().enumerate() {
            let missing: Vec<usize> = self
                .rows
                .iter()
                .filter(|(_, o)| o.error.is_none() && o.measures[k].is_none())
                .map(|(u, _)| *u)
                .collect();
            if !missing.is_empty() {
                out.push((m.name.clone(), missing));
            }
        }
        out
    }

    /// Writes the statistics as CSV: `measure,count,mean,std,min,max,p5,p50,p95`.
    pub fn write_summary(&self, path: &Path) -> Result<(), RunError> {
        let err = |e: csv::Error| RunError::Failed(format!("{}: {e}", path.display()));
        let mut w = csv::Writer::from_path(path)
            .map_err(|e| RunError::Failed(format!("cannot create {}: {e}", path.display())))?;
        w.write_record([
            "measure", "count", "mean", "std", "min", "max", "p5", "p50", "p95",
        ])
        .map_err(err)?;
        for (k, m) in self.campaign.measures().iter().enumerate() {
            let mut r = vec![m.name.clone()];
            match summarize(&self.values(k)) {
                Some(s) => {
                    r.push(s.count.to_string());
                    r.extend(
                        [s.mean, s.std_dev, s.min, s.max, s.p5, s.p50, s.p95].map(format_number),
                    );
                }
                None => {
                    r.push("0".into());
                    r.extend(std::iter::repeat_n(String::new(), 7));
                }
            }
            w.write_record(&r).map_err(err)?;
        }
        w.flush()
            .map_err(|e| RunError::Failed(format!("{}: {e}", path.display())))?;
        Ok(())
    }

    /// Draws a histogram of each measure to `path` (`.png` or `.svg`; with several
    /// measures, `STEM_NAME.EXT` per measure `NAME`), titled after `netlist`. Returns the files
    /// written, and the measures without values (not drawn).
    pub fn plot_histograms(
        &self,
        path: &Path,
        netlist: &Path,
    ) -> Result<(Vec<PathBuf>, Vec<String>), RunError> {
        let ms = self.campaign.measures();
        let (mut written, mut empty) = (Vec::new(), Vec::new());
        for (k, m) in ms.iter().enumerate() {
            let vals = self.values(k);
            let file = if ms.len() == 1 {
                path.to_path_buf()
            } else {
                let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mc");
                let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("png");
                path.with_file_name(format!("{stem}_{}.{ext}", m.name))
            };
            if vals.is_empty() {
                empty.push(m.name.clone());
                continue;
            }
            let bins = ((vals.len() as f64).sqrt().ceil() as usize).clamp(5, 50);
            let title = format!(
                "{} over {} units of {}",
                m.name,
                vals.len(),
                netlist.display()
            );
            crate::plot::histogram(
                &file,
                &title,
                &vals,
                bins,
                &format!("{} = {}", m.name, m.vector),
                &crate::plot::PlotOptions::default(),
            )
            .map_err(|e| RunError::Failed(e.to_string()))?;
            written.push(file);
        }
        Ok((written, empty))
    }

    /// Why the campaign did not fully succeed because units failed, as the command line
    /// reports it (at most 20 units listed); `None` when none failed.
    pub fn error(&self) -> Option<String> {
        let failed = self.failed();
        if failed.is_empty() {
            return None;
        }
        let list: Vec<String> = failed
            .iter()
            .take(20)
            .map(|(u, o)| {
                format!(
                    "  {} {u}: {}",
                    self.unit_name,
                    o.error.as_deref().unwrap_or("")
                )
            })
            .collect();
        Some(format!(
            "mc: {} {}(s) failed (their rows hold the error):\n{}",
            failed.len(),
            self.unit_name,
            list.join("\n")
        ))
    }
}

/// Runs the campaign `spec`: the units of its shard (or its one sample), in parallel on the
/// current rayon pool, each journaled as it finishes (with an output file, not with a
/// sample) and the CSV written atomically, sorted by unit, at the end. With `resume` the
/// journal's units are read back (it must be of the same netlist, included files, version and
/// settings) and only the others computed; without it an existing journal is an error (an
/// interrupted run is never overwritten). A unit that fails keeps its row with the error.
pub fn run_mc(spec: &McSpec, observer: &dyn McObserver) -> Result<McOutcome, RunError> {
    let usage = RunError::Usage;
    if spec.resume && spec.output.is_none() {
        return Err(usage("--resume needs -o FILE".into()));
    }
    let analysis = match &spec.analysis {
        McAnalysisSpec::Transient { .. } => Analysis::Transient,
        McAnalysisSpec::Fresp {
            source,
            omega,
            hz,
            direction,
            steps,
            pss_tol,
            ..
        } => {
            let mut omegas = omega.values();
            if *hz {
                omegas
                    .iter_mut()
                    .for_each(|w| *w *= 2.0 * std::f64::consts::PI);
            }
            if *steps < 8 {
                return Err(usage(format!("--steps must be at least 8, got {steps}")));
            }
            Analysis::Fresp(FrespSetup {
                source: source.to_ascii_lowercase(),
                omegas,
                steps: *steps,
                pss_tol: *pss_tol,
                direction: *direction,
                hz: *hz,
            })
        }
    };
    let measures = spec
        .analysis
        .measures()
        .iter()
        .map(|t| parse_measure(t))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| usage(format!("--measure: {e}")))?;
    let asserts = spec
        .asserts
        .iter()
        .map(|t| Assertion::parse(t))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| usage(format!("--assert: {e}")))?;
    for s in &asserts {
        if !measures.iter().any(|m| m.name == s.name) {
            let names: Vec<&str> = measures.iter().map(|m| m.name.as_str()).collect();
            return Err(usage(format!(
                "--assert names '{}', which is not a measure (measures: {})",
                s.name,
                names.join(", ")
            )));
        }
    }
    let overrides = match &spec.tol {
        Some(t) => parse_tol(t).map_err(usage)?,
        None => Vec::new(),
    };
    let deck = parse_file(
        &spec.netlist,
        &ParseOptions {
            include_dirs: include_dirs(&spec.include),
        },
    )
    .map_err(with_source_line)?;
    let inputs = deck.input_hash();
    let eo: ElaborateOptions = crate::run::param_overrides(&deck, &spec.params)?;
    let campaign = Campaign::new(deck, eo, overrides, analysis, measures)
        .map_err(|e| format!("{}: {e}", spec.netlist.display()))?;
    let keys: Vec<String> = campaign.variables.iter().map(|v| v.key.clone()).collect();
    if campaign.variables.is_empty() {
        observer.no_tolerances();
    }
    let plan = spec
        .worst_case
        .then(|| Plan::new(keys.len(), campaign.measures().len()));
    let total = match (&plan, spec.runs) {
        (Some(p), _) => p.units(),
        (None, Some(n)) if n > 0 => n,
        _ => return Err(usage("--runs must be at least 1".into())),
    };
    if let Some(p) = &plan
        && matches!(p, Plan::Exhaustive { .. })
        && keys.len() > 20
    {
        return Err("too many corners".into());
    }
    let shard = spec.shard.unwrap_or(Shard::WHOLE);
    let units: Vec<usize> = match spec.sample {
        Some(k) if k >= total => {
            return Err(usage(format!(
                "--sample {k}: the campaign has samples 0..{}",
                total - 1
            )));
        }
        Some(k) => vec![k],
        None => shard.units(total).collect(),
    };
    let unit_name = if spec.worst_case { "corner" } else { "sample" };
    let mut header: Vec<String> = vec![unit_name.into()];
    header.extend(campaign.columns.iter().cloned());
    header.extend(campaign.measures().iter().map(|m| m.name.clone()));
    header.push("error".into());
    let (ncols, nmeas) = (campaign.columns.len(), campaign.measures().len());
    // Identifies the campaign a journal belongs to.
    let mut fingerprint = vec![
        "# resona mc".to_string(),
        format!("netlist={}", spec.netlist.display()),
        format!("inputs={inputs}"),
        format!("resona={}", env!("CARGO_PKG_VERSION")),
        format!("seed={}", spec.seed),
        format!("units={total}"),
        format!("worst_case={}", spec.worst_case),
        format!("shard={shard}"),
        format!("tol={}", spec.tol.clone().unwrap_or_default()),
        format!("analysis={}", spec.analysis.fingerprint()),
    ];
    if !spec.params.is_empty() {
        let p: Vec<String> = (spec.params.iter())
            .map(|(n, v)| format!("{n}={}", crate::output::format_number(*v)))
            .collect();
        fingerprint.push(format!("params={}", p.join(",")));
    }
    observer.started(&McStart {
        elements: ncols,
        variables: keys.len(),
        units: units.len(),
        total,
        unit_name,
        shard,
    });

    // Finished units from an earlier run.
    let mut done: BTreeMap<usize, Outcome> = BTreeMap::new();
    let journal = match (&spec.output, spec.sample) {
        (Some(out), None) => {
            let jp = journal_path(out);
            let j = if spec.resume && jp.exists() {
                let rows = match UnitJournal::read(&jp, &fingerprint, &header)? {
                    UnitJournalContent::Rows(rows) => rows,
                    UnitJournalContent::Other(lines) => {
                        return Err(format!(
                            "{} belongs to a different campaign ({}); delete it or rerun with the same options and files",
                            jp.display(),
                            campaign_difference(&lines, &fingerprint, &header)
                        )
                        .into());
                    }
                };
                for l in &rows {
                    if let Some((u, o)) = parse_row(l, ncols, nmeas)
                        && units.contains(&u)
                    {
                        done.insert(u, o);
                    }
                }
                // Rewrite the journal with only complete lines, then append.
                let kept: Vec<Vec<String>> = done.iter().map(|(u, o)| row_fields(*u, o)).collect();
                let j = UnitJournal::rewrite(&jp, &fingerprint, &header, &kept)?;
                observer.resumed(done.len(), units.len());
                j
            } else {
                if jp.exists() {
                    return Err(format!(
                        "{} exists (an interrupted run): add --resume to continue it, or delete it",
                        jp.display()
                    )
                    .into());
                }
                UnitJournal::create(&jp, &fingerprint, &header)?
            };
            Some(Mutex::new(j))
        }
        _ => None,
    };
    let resumed = done.len();
    observer.computing(resumed, units.len());
    let journal_error: Mutex<Option<String>> = Mutex::new(None);
    let record = |u: usize, o: &Outcome| {
        if let Some(j) = &journal
            && let Err(e) = j.lock().expect("journal lock").append(&row_fields(u, o))
        {
            journal_error.lock().expect("lock").get_or_insert(e);
        }
        observer.unit_done(u, o);
    };
    let draws_mc = |u: usize| Draws::Random {
        seed: spec.seed,
        sample: u as u64,
    };
    // Each unit's own deadline starts when the unit does.
    let limit = spec.unit_limit();
    let unit_cancel = || match &limit {
        Some(l) => spec.cancel.limited(l),
        None => spec.cancel.clone(),
    };
    // The sensitivity runs of a guided worst case are needed by every later corner.
    let mut first: Vec<Outcome> = Vec::new();
    if let Some(p) = &plan
        && p.first_phase() > 0
        && units.iter().any(|&u| u >= p.first_phase())
    {
        let computed: Vec<(usize, Outcome)> = (0..p.first_phase())
            .into_par_iter()
            .map(|u| {
                if let Some(o) = done.get(&u) {
                    return (u, o.clone());
                }
                let o = campaign
                    .evaluate_with(&Draws::Fixed(p.variates(u, &keys, &[])), &unit_cancel());
                if units.contains(&u) {
                    record(u, &o);
                }
                (u, o)
            })
            .collect();
        for (u, o) in &computed {
            if units.contains(u) {
                done.entry(*u).or_insert_with(|| o.clone());
            }
        }
        first = computed.into_iter().map(|(_, o)| o).collect();
    }
    let todo: Vec<usize> = units
        .iter()
        .copied()
        .filter(|u| !done.contains_key(u))
        .collect();
    let fresh: Vec<(usize, Outcome)> = todo
        .par_iter()
        .map(|&u| {
            let draws = match &plan {
                Some(p) => Draws::Fixed(p.variates(u, &keys, &first)),
                None => draws_mc(u),
            };
            let o = campaign.evaluate_with(&draws, &unit_cancel());
            record(u, &o);
            (u, o)
        })
        .collect();
    done.extend(fresh);
    if let Some(e) = journal_error.lock().expect("lock").take() {
        return Err(e.into());
    }
    let assertions = asserts
        .into_iter()
        .map(|s| {
            let k = campaign
                .measures()
                .iter()
                .position(|m| m.name == s.name)
                .expect("checked above");
            let ok: Vec<(&usize, &Outcome)> =
                done.iter().filter(|(_, o)| o.error.is_none()).collect();
            let violations = ok
                .iter()
                .filter(|(_, o)| !s.holds(o.measures[k]))
                .map(|(u, o)| format!("{unit_name} {u}: {}", shown(o.measures[k])))
                .collect();
            AssertionReport {
                assertion: s,
                checked: ok.len(),
                violations,
            }
        })
        .collect();
    let mut outcome = McOutcome {
        campaign,
        unit_name,
        header,
        rows: done,
        resumed,
        assertions,
        written: None,
    };
    // The final file, sorted by unit.
    if let Some(p) = &spec.output {
        let text = outcome.csv();
        drop(journal);
        write_output(p, text.as_bytes())?;
        outcome.written = Some(p.clone());
    }
    Ok(outcome)
}

fn shown(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.6e}"))
        .unwrap_or_else(|| "(not computed)".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The journal's `analysis=` field is the text earlier versions wrote (the derived
    /// `Debug` of the command line's structs), so that their journals still resume.
    #[test]
    fn analysis_fingerprint_is_unchanged() {
        let run = McAnalysisSpec::Transient {
            measures: vec!["tau=when(v(out),0.6321,rise)".into()],
        };
        assert_eq!(
            run.fingerprint(),
            r#"Run(McRun { measures: ["tau=when(v(out),0.6321,rise)"] })"#
        );
        let fresp = McAnalysisSpec::Fresp {
            source: "VDRV".into(),
            omega: LinearGrid::parse("800:2200:29").unwrap(),
            hz: false,
            direction: Direction::Up,
            steps: 200,
            pss_tol: 1e-9,
            measures: vec!["f1=res(v(v1),1)".into(), "fa=antires(v(v1),1)".into()],
        };
        assert_eq!(
            fresp.fingerprint(),
            r#"Fresp(McFresp { source: "VDRV", omega: "800:2200:29", hz: false, direction: Up, steps: 200, pss_tol: 1e-9, measures: ["f1=res(v(v1),1)", "fa=antires(v(v1),1)"] })"#
        );
    }
}
