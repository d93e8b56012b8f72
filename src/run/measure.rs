//! A deck's `.meas` and `.four` lines evaluated after its transient, on every unknown and
//! saved vector at the accepted time points, and their CSV files.

use crate::diag::Loc;
use crate::measure::four::{FourRequest, FourTable, four};
use crate::measure::{MeasAnalysis, MeasResult, Measure, measure_plot};
use crate::output::{OutputVector, Plot, PlotKind};
use std::collections::HashMap;
use std::path::Path;

/// The `.four` result of one vector of one `.four` line.
#[derive(Clone, Debug, PartialEq)]
pub struct FourResult {
    /// The vector, as the `.four` line names it.
    pub vector: String,
    /// The `.four` line.
    pub loc: Loc,
    /// The table, or why there is none.
    pub outcome: Result<FourTable, String>,
}

/// What a transient's `.meas`/`.four` lines need kept: every unknown (a measure may name
/// any node or branch current) and the saved vectors that are not unknowns (`v(a,b)`).
pub(super) fn measured_vectors(
    circuit: &crate::circuit::Circuit,
    saved: &[OutputVector],
) -> Vec<OutputVector> {
    let mut out: Vec<OutputVector> = circuit
        .unknowns()
        .iter()
        .enumerate()
        .map(|(i, u)| OutputVector {
            name: u.vector_name(),
            plus: i + 1,
            minus: 0,
            kind: u.kind,
        })
        .collect();
    for v in saved {
        if !out.iter().any(|o| o.name == v.name) {
            out.push(v.clone());
        }
    }
    out
}

/// The kept points as a transient plot.
pub(super) fn plot_of(title: &str, vectors: &[OutputVector], kept: &super::Waveforms) -> Plot {
    let mut p = Plot::new(title, PlotKind::Tran, "time");
    p.scale = kept.times.clone();
    for (v, c) in vectors.iter().zip(&kept.columns) {
        let unit = match v.kind {
            crate::mna::UnknownKind::Voltage => "voltage",
            crate::mna::UnknownKind::Current => "current",
        };
        p = p.with_real(&v.name, unit, c.clone());
    }
    p
}

/// Evaluates the transient measures of `measures` and every `.four` vector on `plot`;
/// `params` are the deck's `.param` values.
pub(super) fn evaluate(
    plot: &Plot,
    measures: &[Measure],
    fours: &[FourRequest],
    params: &HashMap<String, f64>,
) -> (Vec<MeasResult>, Vec<FourResult>) {
    let lookup = |n: &str| params.get(n).copied();
    let meas = measure_plot(measures, plot, &lookup);
    let mut tables = Vec::new();
    for f in fours {
        for v in &f.vectors {
            tables.push(FourResult {
                vector: v.clone(),
                loc: f.loc.clone(),
                outcome: four(plot, v, f.freq, f.harmonics, f.periods),
            });
        }
    }
    (meas, tables)
}

/// Writes the measures of each analysis in turn (`FILE.meas.csv`, columns
/// [`crate::measure::report::CSV_HEADER`], one header).
pub(super) fn write_meas_csv(
    path: &Path,
    results: &[(MeasAnalysis, Vec<MeasResult>)],
) -> Result<(), String> {
    let io = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", path.display());
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(|e| io(&e))?);
    for (k, (analysis, r)) in results.iter().enumerate() {
        crate::measure::report::write_csv(&mut f, k == 0, *analysis, r).map_err(|e| io(&e))?;
    }
    std::io::Write::flush(&mut f).map_err(|e| io(&e))
}

/// Writes the `.four` tables that were computed (`FILE.four.csv`, columns
/// [`crate::measure::four::CSV_HEADER`]).
pub(super) fn write_four_csv(path: &Path, results: &[FourResult]) -> Result<(), String> {
    let io = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", path.display());
    let tables: Vec<FourTable> = results
        .iter()
        .filter_map(|r| r.outcome.as_ref().ok().cloned())
        .collect();
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(|e| io(&e))?);
    crate::measure::four::write_csv(&mut f, &tables).map_err(|e| io(&e))?;
    std::io::Write::flush(&mut f).map_err(|e| io(&e))
}
