//! Decks with `.step` lines (LTspice) or a `.temp` list (PSpice): every combination of the
//! step values is one run of the deck's analyses, elaborated with the run's parameter,
//! temperature, model parameter or resistance (a source's DC value is set on the elaborated
//! circuit). The runs go in parallel on the rayon pool; their outputs are put together in
//! step order (the first `.step` line varies fastest, as LTspice orders them):
//!
//! - each analysis's CSV holds every run's rows, the step values as leading columns (an
//!   `.op` writes one row per run: the step values, then every unknown);
//! - the raw file holds one plot per run (its transient), in step order;
//! - the `.meas` CSV has one row per run: the step values, then each measure's value
//!   (empty where it failed);
//! - the `.four` CSV (`NAME.four.csv`) has every run's rows behind its step values;
//! - `--plot` draws every run's transient in one plot: one trace per run and vector, the
//!   legend naming the run by its step values;
//! - a warning that every run gives is printed once; one that only some runs give is
//!   printed once, naming those runs' step values.
//!
//! A failed run is reported by its step values; the other runs keep their results, and the
//! run as a whole ends with an error naming the failed steps.

use super::{
    AnalysisResult, CsvOutput, DeckReport, Plan, Ran, Redo, RunError, RunObserver, RunOptions,
    RunWarning, add_stats, csv_paths_for, run_once,
};
use crate::analysis::Stats;
use crate::diag::Loc;
use crate::elaborate::{
    AnalysisRequest, ElaborateOptions, Elaborated, StepSweep, StepVariable, UnsupportedPolicy,
    elaborate_with,
};
use crate::expr::Expr;
use crate::netlist::{Deck, Directive, ElementKind};
use crate::output::format_number;
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// One run of a `.step` deck.
#[derive(Clone, Debug, PartialEq)]
pub struct StepRun {
    /// The step values, as (column, value), in `.step` order.
    pub values: Vec<(String, f64)>,
    /// The run's results, in analysis order (those finished before a failure).
    pub results: Vec<AnalysisResult>,
    /// Why the run failed, if it did.
    pub error: Option<String>,
}

impl StepRun {
    /// The step values for messages: `r=1e3, c=2e-9`.
    pub fn label(&self) -> String {
        label(&self.values)
    }
}

fn label(values: &[(String, f64)]) -> String {
    (values.iter())
        .map(|(n, v)| format!("{n}={}", format_number(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `deck` and `eo` with the values `set` in place: a parameter as an override, the
/// temperature as the deck's only `.temp`, a resistor's value and a model parameter written
/// into the deck. A source's DC value is not in the deck (see [`set_sources`]).
pub(crate) fn vary(
    deck: &Deck,
    eo: &ElaborateOptions,
    set: &[(StepVariable, f64)],
) -> (Deck, ElaborateOptions) {
    let mut deck = deck.clone();
    let mut eo = eo.clone();
    for (var, v) in set {
        match var {
            StepVariable::Param(p) => {
                eo.param_overrides.insert(p.clone(), *v);
            }
            StepVariable::Temp => {
                let body = &mut deck.body;
                let loc = (body.directives.iter())
                    .find(|d| matches!(d, Directive::Temp { .. }))
                    .map(|d| d.loc().clone())
                    .unwrap_or_else(|| Loc::new(Arc::from("<.step temp>"), 0, 0));
                body.directives
                    .retain(|d| !matches!(d, Directive::Temp { .. }));
                body.directives.push(Directive::Temp {
                    value: Expr::Number(*v),
                    more: Vec::new(),
                    loc,
                });
            }
            StepVariable::Resistor(name) => {
                for e in deck.body.elements.iter_mut().filter(|e| &e.name == name) {
                    if let ElementKind::Resistor { value, .. } = &mut e.kind {
                        *value = Some(Expr::Number(*v));
                    }
                }
            }
            StepVariable::ModelParam { model, param } => {
                for m in deck.body.models.iter_mut().filter(|m| &m.name == model) {
                    match m.params.iter_mut().find(|(k, _)| k == param) {
                        Some((_, e)) => *e = Expr::Number(*v),
                        None => m.params.push((param.clone(), Expr::Number(*v))),
                    }
                }
            }
            StepVariable::Source(_) => {}
        }
    }
    (deck, eo)
}

/// Sets the DC value of each stepped source of `set` in the elaborated circuit.
fn set_sources(el: &mut Elaborated, set: &[(StepVariable, f64)]) -> Result<(), String> {
    for (var, v) in set {
        if let StepVariable::Source(name) = var {
            let dev = (el.circuit.devices_mut().iter_mut())
                .find(|d| d.name() == name)
                .ok_or_else(|| format!(".step: no source named '{name}'"))?;
            let f = dev
                .dc_source()
                .ok_or_else(|| format!(".step: '{name}' is not an independent V or I source"))?;
            f.dc = *v;
            f.dc_given = true;
        }
    }
    Ok(())
}

/// Every combination of the steps' values, the first step varying fastest.
fn combinations(steps: &[StepSweep]) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = vec![Vec::new()];
    for s in steps {
        out = (s.values.iter())
            .flat_map(|v| {
                out.iter().map(move |c| {
                    let mut c = c.clone();
                    c.push(*v);
                    c
                })
            })
            .collect();
    }
    out
}

/// A byte buffer several owners write to (one run's CSV of one analysis).
#[derive(Clone, Default)]
struct SharedBuf(Arc<Mutex<Vec<u8>>>);

impl Write for SharedBuf {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .map_err(|_| std::io::Error::other("CSV buffer poisoned"))?
            .extend_from_slice(b);
        Ok(b.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl SharedBuf {
    fn take(&self) -> Vec<u8> {
        self.0
            .lock()
            .map(|mut b| std::mem::take(&mut *b))
            .unwrap_or_default()
    }
}

/// What one run left: its report (or why it could not start), its CSVs and warnings.
struct Outcome {
    values: Vec<(String, f64)>,
    ran: Result<Ran, RunError>,
    csvs: Vec<Vec<u8>>,
    raw_part: Option<PathBuf>,
    warnings: Vec<RunWarning>,
}

/// The observer of one run: keeps its warnings.
#[derive(Default)]
struct Warnings(Vec<RunWarning>);

impl RunObserver for Warnings {
    fn warning(&mut self, w: &RunWarning) {
        self.0.push(w.clone());
    }
}

/// The raw file's part of run `k`: `FILE.stepK.part` beside it.
fn raw_part(raw: &Path, k: usize) -> PathBuf {
    let name = raw.file_name().unwrap_or_default().to_string_lossy();
    raw.with_file_name(format!("{name}.step{k}.part"))
}

/// What every run shares of the run's options.
struct Shared {
    include_dirs: Vec<PathBuf>,
    max_memory: Option<u64>,
    raw: Option<(PathBuf, crate::output::RawFormat)>,
    /// The CSVs go somewhere (else the runs write none).
    csv: bool,
    /// The deck's analyses.
    analyses: usize,
}

/// One run: the deck varied by `values`, elaborated, its analyses run into buffers.
fn run_one(
    path: &Path,
    deck: &Deck,
    eo: &ElaborateOptions,
    steps: &[StepSweep],
    values: &[f64],
    k: usize,
    opts: &Shared,
) -> Outcome {
    let set: Vec<(StepVariable, f64)> = (steps.iter())
        .zip(values)
        .map(|(s, v)| (s.var.clone(), *v))
        .collect();
    let named = (steps.iter())
        .zip(values)
        .map(|(s, v)| (s.var.column(), *v))
        .collect();
    let bufs: Vec<SharedBuf> = match opts.csv {
        true => (0..opts.analyses).map(|_| SharedBuf::default()).collect(),
        false => Vec::new(),
    };
    let part = opts.raw.as_ref().map(|(p, _)| raw_part(p, k));
    let step_opts = RunOptions {
        include_dirs: opts.include_dirs.clone(),
        unsupported: UnsupportedPolicy::Warn,
        max_memory: opts.max_memory,
        csv: CsvOutput::None,
        raw: (opts.raw.as_ref()).map(|(p, f)| (raw_part(p, k), *f)),
        plot: None,
        meas_csv: None,
        four_csv: None,
        params: Vec::new(),
        cancel: None,
    };
    let (d, e) = vary(deck, eo, &set);
    let mut warnings = Warnings::default();
    let ran = elaborate_with(&d, &e)
        .map_err(|e| RunError::Failed(crate::elaborate::load::with_source_line(e).to_string()))
        .and_then(|mut el| {
            (warnings.0).extend(el.warnings.iter().cloned().map(RunWarning::Netlist));
            set_sources(&mut el, &set)?;
            let plan = Plan {
                csv: CsvOutput::None,
                per_analysis: (bufs.iter())
                    .map(|b| Box::new(b.clone()) as Box<dyn Write>)
                    .collect(),
                keep_plots: false,
            };
            let redo = Redo { deck: &d, eo: &e };
            run_once(path, &redo, el, plan, &step_opts, &mut warnings)
        });
    Outcome {
        values: named,
        ran,
        csvs: bufs.iter().map(SharedBuf::take).collect(),
        raw_part: part,
        warnings: warnings.0,
    }
}

/// Runs every step of `base.steps` (the deck `deck` read from `path`, elaborated with `eo`
/// into `base`) and writes the outputs `opts` asks for; see the module's description.
pub(super) fn run_steps(
    path: &Path,
    deck: &Deck,
    eo: &ElaborateOptions,
    base: Elaborated,
    mut opts: RunOptions,
    observer: &mut dyn RunObserver,
) -> Result<DeckReport, RunError> {
    for w in &base.warnings {
        observer.warning(&RunWarning::Netlist(w.clone()));
    }
    let steps = base.steps.clone();
    let columns: Vec<String> = steps.iter().map(|s| s.var.column()).collect();
    let analyses = if base.analyses.is_empty() {
        vec![AnalysisRequest::Op]
    } else {
        base.analyses.clone()
    };
    let base_warnings: Vec<String> = base.warnings.iter().map(|w| w.to_string()).collect();
    drop(base);
    let mut csv = std::mem::take(&mut opts.csv);
    // The plot is drawn from the runs' raw parts: written for it when no -r asks for them.
    let raw = match (&opts.raw, &opts.plot) {
        (Some(r), _) => Some(r.clone()),
        (None, Some(p)) => Some((plot_raw_base(p), crate::output::RawFormat::Binary)),
        (None, None) => None,
    };
    let shared = Shared {
        include_dirs: opts.include_dirs.clone(),
        max_memory: opts.max_memory,
        raw: raw.clone(),
        csv: !matches!(csv, CsvOutput::None),
        analyses: analyses.len(),
    };
    let points = combinations(&steps);
    let outcomes: Vec<Outcome> = (points.par_iter().enumerate())
        .map(|(k, values)| run_one(path, deck, eo, &steps, values, k, &shared))
        .collect();

    report_warnings(&outcomes, &base_warnings, observer);
    // Report in step order.
    let mut stats = Stats::default();
    let mut loaded = false;
    let mut runs = Vec::new();
    for o in &outcomes {
        observer.step_started(&o.values);
        let (results, error) = match &o.ran {
            Ok(ran) => {
                if !loaded {
                    observer.loaded(&ran.report.deck);
                    loaded = true;
                }
                let mut at = Stats::default();
                for r in &ran.report.results {
                    // The counts since the step's run began, as in a single run.
                    if let AnalysisResult::Tran(t) = r {
                        at = t.stats;
                    }
                    observer.analysis_done(r, &at);
                }
                add_stats(&mut stats, &ran.report.stats);
                (
                    ran.report.results.clone(),
                    ran.error.as_ref().map(|e| e.to_string()),
                )
            }
            Err(e) => (Vec::new(), Some(e.to_string())),
        };
        if let Some(e) = &error {
            observer.step_failed(&o.values, e);
        }
        runs.push(StepRun {
            values: o.values.clone(),
            results,
            error,
        });
    }
    let deck_info = outcomes
        .iter()
        .find_map(|o| o.ran.as_ref().ok().map(|r| r.report.deck.clone()));

    write_csvs(&mut csv, &analyses, &columns, &outcomes, &runs)?;
    let plotted = match &opts.plot {
        Some(p) => plot_runs(p, path, &outcomes, &deck_info),
        None => Ok(()),
    };
    match &opts.raw {
        Some((raw, _)) => join_raw(raw, &outcomes)?,
        None => remove_parts(&outcomes),
    }
    plotted?;
    if let Some(p) = &opts.meas_csv {
        write_meas(p, &columns, &runs)?;
    }
    if let Some(p) = &opts.four_csv {
        write_four(p, &columns, &runs)?;
    }
    let failed: Vec<&StepRun> = runs.iter().filter(|r| r.error.is_some()).collect();
    if !failed.is_empty() {
        let list = (failed.iter())
            .map(|r| {
                format!(
                    "  step {}: {}",
                    r.label(),
                    r.error.as_deref().unwrap_or_default()
                )
            })
            .collect::<Vec<_>>()
            .join("\n");
        return Err(RunError::Failed(format!(
            "{}: {} of {} steps failed (the others' results are written):\n{list}",
            path.display(),
            failed.len(),
            runs.len()
        )));
    }
    let Some(deck) = deck_info else {
        return Err(RunError::Failed(format!("{}: no step ran", path.display())));
    };
    Ok(DeckReport {
        deck,
        results: runs.iter().flat_map(|r| r.results.clone()).collect(),
        stats,
        steps: runs,
    })
}

/// Each analysis's CSV: every run's rows behind its step values, in step order.
fn write_csvs(
    csv: &mut CsvOutput,
    analyses: &[AnalysisRequest],
    columns: &[String],
    outcomes: &[Outcome],
    runs: &[StepRun],
) -> Result<(), RunError> {
    let paths = match &*csv {
        CsvOutput::File(p) => csv_paths_for(p, analyses, true),
        _ => vec![None; analyses.len()],
    };
    let mut writer = match csv {
        CsvOutput::Writer(w) => Some(w),
        _ => None,
    };
    let err = |e: csv::Error| RunError::Failed(format!("cannot write CSV: {e}"));
    for (a, an) in analyses.iter().enumerate() {
        let mut file;
        let out: &mut dyn Write = match (&paths[a], writer.as_mut()) {
            (Some(p), _) => {
                file = std::io::BufWriter::new(
                    std::fs::File::create(p)
                        .map_err(|e| format!("cannot create {}: {e}", p.display()))?,
                );
                &mut file
            }
            (None, Some(w)) => &mut ***w,
            (None, None) => continue,
        };
        let mut w = csv::WriterBuilder::new().from_writer(&mut *out);
        if matches!(an, AnalysisRequest::Op) {
            let names: Option<Vec<String>> = runs.iter().find_map(|r| match r.results.get(a) {
                Some(AnalysisResult::Op(op)) => {
                    Some(op.values.iter().map(|(n, _)| n.clone()).collect())
                }
                _ => None,
            });
            let Some(names) = names else { continue };
            w.write_record(columns.iter().chain(&names)).map_err(err)?;
            for r in runs {
                if let Some(AnalysisResult::Op(op)) = r.results.get(a) {
                    let row = (r.values.iter().map(|(_, v)| *v))
                        .chain(op.values.iter().map(|(_, v)| *v))
                        .map(format_number);
                    w.write_record(row).map_err(err)?;
                }
            }
        } else {
            let mut header_done = false;
            for o in outcomes {
                let Some(bytes) = o.csvs.get(a) else { continue };
                let mut rd = csv::ReaderBuilder::new().from_reader(&bytes[..]);
                if !header_done {
                    match rd.headers() {
                        Ok(h) if !h.is_empty() => {
                            w.write_record(columns.iter().map(String::as_str).chain(h.iter()))
                                .map_err(err)?;
                            header_done = true;
                        }
                        _ => continue,
                    }
                }
                let lead: Vec<String> = o.values.iter().map(|(_, v)| format_number(*v)).collect();
                for rec in rd.records() {
                    let rec = rec.map_err(err)?;
                    w.write_record(lead.iter().map(String::as_str).chain(rec.iter()))
                        .map_err(err)?;
                }
            }
        }
        w.flush()?;
        drop(w);
        out.flush()?;
    }
    Ok(())
}

/// The runs' raw files joined into `raw`, one plot per run in step order; the parts removed.
fn join_raw(raw: &Path, outcomes: &[Outcome]) -> Result<(), RunError> {
    let io = |e: std::io::Error| RunError::Failed(format!("cannot write {}: {e}", raw.display()));
    let mut out = std::io::BufWriter::new(std::fs::File::create(raw).map_err(io)?);
    for part in outcomes.iter().filter_map(|o| o.raw_part.as_ref()) {
        if let Ok(mut f) = std::fs::File::open(part) {
            std::io::copy(&mut f, &mut out).map_err(io)?;
            drop(f);
            let _ = std::fs::remove_file(part);
        }
    }
    out.flush().map_err(io)
}

/// Where the runs' raw parts go for `--plot` without `-r`: beside the plot.
fn plot_raw_base(plot: &Path) -> PathBuf {
    let name = plot.file_name().unwrap_or_default().to_string_lossy();
    plot.with_file_name(format!(".{name}.raw"))
}

/// The runs' raw parts removed (written only for the plot).
fn remove_parts(outcomes: &[Outcome]) {
    for part in outcomes.iter().filter_map(|o| o.raw_part.as_ref()) {
        let _ = std::fs::remove_file(part);
    }
}

/// Reports the runs' warnings: each distinct warning once, in order of first appearance,
/// those the deck's own elaboration gave (already reported) left out; a warning not every
/// run gives names the runs that did.
fn report_warnings(outcomes: &[Outcome], reported: &[String], observer: &mut dyn RunObserver) {
    let mut seen: Vec<(String, RunWarning, Vec<usize>)> = Vec::new();
    for (k, o) in outcomes.iter().enumerate() {
        for w in &o.warnings {
            let text = w.to_string();
            if reported.contains(&text) {
                continue;
            }
            match seen.iter_mut().find(|(t, _, _)| *t == text) {
                Some((_, _, runs)) if !runs.contains(&k) => runs.push(k),
                Some(_) => {}
                None => seen.push((text, w.clone(), vec![k])),
            }
        }
    }
    for (_, w, runs) in seen {
        if runs.len() == outcomes.len() {
            observer.warning(&w);
        } else {
            observer.warning(&RunWarning::Steps {
                steps: runs.iter().map(|&k| label(&outcomes[k].values)).collect(),
                warning: Box::new(w),
            });
        }
    }
}

/// `--plot` of a `.step` deck: the transient of every run that has one (read back from
/// its raw part), one trace per run and vector, labelled by the run's step values.
fn plot_runs(
    plot: &Path,
    deck: &Path,
    outcomes: &[Outcome],
    info: &Option<super::DeckInfo>,
) -> Result<(), RunError> {
    use crate::output::PlotKind;
    use crate::plot::table::{CsvPlot, Table, plot_tables};
    let mut tables = Vec::new();
    for o in outcomes {
        let Some(part) = o.raw_part.as_ref().filter(|p| p.is_file()) else {
            continue;
        };
        let plots = crate::output::read_raw_file(part).map_err(RunError::Failed)?;
        for p in plots.iter().filter(|p| p.kind == PlotKind::Tran) {
            let mut t = Table::from_plot(deck, p);
            t.run = Some(label(&o.values));
            tables.push(t);
        }
    }
    if tables.is_empty() {
        return Err(RunError::Failed(format!(
            "--plot {}: no run of {} has a transient to draw",
            plot.display(),
            deck.display()
        )));
    }
    let title = info.as_ref().map_or(String::new(), |d| d.title.clone());
    plot_tables(&[tables], plot, &title, &CsvPlot::default())
        .map_err(|e| RunError::Failed(format!("--plot {}: {e}", plot.display())))
}

/// The `.four` CSV of a `.step` deck (`NAME.four.csv`): the columns of a single run's
/// ([`crate::measure::four::CSV_HEADER`]) behind the step values, every run's rows in step
/// order (a run whose `.four` failed has no rows).
fn write_four(path: &Path, columns: &[String], runs: &[StepRun]) -> Result<(), RunError> {
    let tables = |r: &StepRun| -> Vec<crate::measure::four::FourTable> {
        (r.results.iter())
            .filter_map(|a| match a {
                AnalysisResult::Tran(t) => Some(t.fourier.clone()),
                _ => None,
            })
            .flatten()
            .filter_map(|f| f.outcome.ok())
            .collect()
    };
    if runs.iter().all(|r| tables(r).is_empty()) {
        return Ok(());
    }
    let io = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", path.display());
    let f = std::fs::File::create(path).map_err(|e| io(&e))?;
    let mut w = csv::WriterBuilder::new().from_writer(std::io::BufWriter::new(f));
    w.write_record(
        (columns.iter().map(String::as_str)).chain(crate::measure::four::CSV_HEADER.split(',')),
    )
    .map_err(|e| io(&e))?;
    for r in runs {
        let mut bytes = Vec::new();
        crate::measure::four::write_csv(&mut bytes, &tables(r)).map_err(|e| io(&e))?;
        let lead: Vec<String> = r.values.iter().map(|(_, v)| format_number(*v)).collect();
        let mut rd = csv::ReaderBuilder::new().from_reader(&bytes[..]);
        for rec in rd.records() {
            let rec = rec.map_err(|e| io(&e))?;
            w.write_record(lead.iter().map(String::as_str).chain(rec.iter()))
                .map_err(|e| io(&e))?;
        }
    }
    w.flush().map_err(|e| io(&e))?;
    Ok(())
}

/// The `.meas` CSV of a `.step` deck: one row per run, its step values then each measure's
/// value (empty where the measure failed or the run did not reach it).
fn write_meas(path: &Path, columns: &[String], runs: &[StepRun]) -> Result<(), RunError> {
    let measures = |r: &StepRun| -> Vec<crate::measure::MeasResult> {
        (r.results.iter())
            .filter_map(|a| match a {
                AnalysisResult::Tran(t) => Some(t.measures.clone()),
                AnalysisResult::Ac(a) => Some(a.measures.clone()),
                AnalysisResult::Dc(d) => Some(d.measures.clone()),
                AnalysisResult::Op(_) => None,
            })
            .flatten()
            .collect()
    };
    let Some(names) = runs.iter().map(measures).find(|m| !m.is_empty()) else {
        return Ok(());
    };
    let names: Vec<String> = names.into_iter().map(|m| m.name).collect();
    let io = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", path.display());
    let f = std::fs::File::create(path).map_err(|e| io(&e))?;
    let mut w = csv::WriterBuilder::new().from_writer(std::io::BufWriter::new(f));
    w.write_record(columns.iter().chain(&names))
        .map_err(|e| io(&e))?;
    for r in runs {
        let got = measures(r);
        let mut row: Vec<String> = r.values.iter().map(|(_, v)| format_number(*v)).collect();
        for n in &names {
            let v = got
                .iter()
                .find(|m| &m.name == n)
                .and_then(|m| m.outcome.as_ref().ok());
            row.push(v.map(|m| format_number(m.value())).unwrap_or_default());
        }
        w.write_record(&row).map_err(|e| io(&e))?;
    }
    w.flush().map_err(|e| io(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_of_the_runs_are_reported_once_each() {
        #[derive(Default)]
        struct Seen(Vec<String>);
        impl RunObserver for Seen {
            fn warning(&mut self, w: &RunWarning) {
                self.0.push(w.to_string());
            }
        }
        let w = |m: &str| RunWarning::Output(m.to_string());
        let run = |r: f64, ws: Vec<RunWarning>| Outcome {
            values: vec![("r".to_string(), r)],
            ran: Err(RunError::Failed("not run".into())),
            csvs: Vec::new(),
            raw_part: None,
            warnings: ws,
        };
        let outcomes = [
            run(1e3, vec![w("all"), w("some"), w("deck"), w("all")]),
            run(2e3, vec![w("all")]),
            run(3e3, vec![w("some"), w("all")]),
        ];
        let mut seen = Seen::default();
        report_warnings(&outcomes, &[w("deck").to_string()], &mut seen);
        assert_eq!(
            seen.0,
            [
                "run: warning: all",
                "run: warning: some (in step r=1e3; in step r=3e3)"
            ]
        );
    }

    #[test]
    fn the_first_step_varies_fastest() {
        let loc = Loc::new(Arc::from("t"), 1, 1);
        let s = |v: &[f64]| StepSweep {
            var: StepVariable::Temp,
            values: v.to_vec(),
            loc: loc.clone(),
        };
        let c = combinations(&[s(&[1.0, 2.0, 3.0]), s(&[10.0, 20.0])]);
        assert_eq!(
            c,
            vec![
                vec![1.0, 10.0],
                vec![2.0, 10.0],
                vec![3.0, 10.0],
                vec![1.0, 20.0],
                vec![2.0, 20.0],
                vec![3.0, 20.0]
            ]
        );
        assert_eq!(combinations(&[]), vec![Vec::<f64>::new()]);
    }
}
