//! A deck's `.ac` and `.dc` and their CSVs: `frequency,vm(out),vp(out),…` (phases in
//! radians) and `v-sweep,v(out),…` (`i-sweep`, `temp-sweep`: ngspice's names), one row per
//! point, flushed as the sweep goes so a failed sweep keeps the points before the failure.

use super::{DeckInfo, RunError};
use crate::analysis::{
    AcOptions, DcSweep, DcVariable, System, ac_analysis, dc_sweep, operating_point,
};
use crate::elaborate::StepVariable;
use crate::error::SimError;
use crate::output::{AcVector, OutputVector, format_number};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where one analysis's CSV goes.
pub(super) enum CsvTarget<'a> {
    /// This file (created, or replaced).
    File(&'a Path),
    /// This writer.
    Writer(&'a mut Box<dyn Write>),
    /// Nowhere.
    None,
}

/// An `.ac`'s result.
#[derive(Clone, Debug, PartialEq)]
pub struct AcResult {
    /// Frequencies solved (CSV rows).
    pub points: usize,
    /// The CSV file written, if the rows went to one.
    pub csv: Option<PathBuf>,
    /// How the operating point was found ("newton", "gmin stepping", …).
    pub op_method: &'static str,
    /// The deck's `.meas ac` results, in deck order.
    pub measures: Vec<crate::measure::MeasResult>,
    /// Every unknown and saved vector at every frequency (complex), when the run kept
    /// them (for a raw file or a `.control` block).
    pub data: Option<crate::output::Plot>,
}

/// What a sweep's `.meas` lines need: the measures, the deck's parameters, and the vectors
/// kept for them (every unknown and saved vector).
pub(super) struct SweepMeasures<'a> {
    pub measures: &'a [crate::measure::Measure],
    pub params: &'a std::collections::HashMap<String, f64>,
    pub vectors: &'a [OutputVector],
    /// Also return the plot of every point ([`AcResult::data`], [`DcResult::data`]).
    pub keep: bool,
}

impl SweepMeasures<'_> {
    fn evaluate(&self, plot: &crate::output::Plot) -> Vec<crate::measure::MeasResult> {
        let lookup = |n: &str| self.params.get(n).copied();
        crate::measure::measure_plot(self.measures, plot, &lookup)
    }

    fn unit(v: &OutputVector) -> &'static str {
        match v.kind {
            crate::mna::UnknownKind::Voltage => "voltage",
            crate::mna::UnknownKind::Current => "current",
        }
    }

    /// The measures on a DC sweep's points (scale `column`; `columns[k]` the values of
    /// `self.vectors[k]`), and the plot of those points when `keep`.
    fn on_dc(
        &self,
        title: &str,
        column: &str,
        scale: Vec<f64>,
        columns: Vec<Vec<f64>>,
    ) -> (Vec<crate::measure::MeasResult>, Option<crate::output::Plot>) {
        let mut p = crate::output::Plot::new(title, crate::output::PlotKind::Dc, column);
        p.scale = scale;
        for (v, c) in self.vectors.iter().zip(columns) {
            p = p.with_real(&v.name, Self::unit(v), c);
        }
        (self.evaluate(&p), self.keep.then_some(p))
    }
}

/// Values kept along a sweep for its measures.
struct Kept<T> {
    scale: Vec<f64>,
    columns: Vec<Vec<T>>,
}

impl<T> Kept<T> {
    fn new(n: usize) -> Self {
        Kept {
            scale: Vec::new(),
            columns: (0..n).map(|_| Vec::new()).collect(),
        }
    }
}

/// A `.dc`'s result.
#[derive(Clone, Debug, PartialEq)]
pub struct DcResult {
    /// Points solved (CSV rows): inner × outer sweep.
    pub points: usize,
    /// The CSV file written, if the rows went to one.
    pub csv: Option<PathBuf>,
    /// Newton iterations in all.
    pub iterations: usize,
    /// Points that needed gmin or source stepping.
    pub stepped: usize,
    /// The deck's `.meas dc` results, in deck order.
    pub measures: Vec<crate::measure::MeasResult>,
    /// Every unknown and saved vector at every point, when the run kept them (for a raw
    /// file or a `.control` block).
    pub data: Option<crate::output::Plot>,
}

/// A CSV writer over the target, its header written.
fn open<'a>(
    target: &'a mut CsvTarget<'_>,
    header: &[String],
) -> Result<csv::Writer<Box<dyn Write + 'a>>, RunError> {
    let inner: Box<dyn Write + 'a> = match target {
        CsvTarget::File(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(&**p)
                .map_err(|e| format!("cannot create {}: {e}", p.display()))?,
        )),
        CsvTarget::Writer(w) => Box::new(&mut **w),
        CsvTarget::None => Box::new(std::io::sink()),
    };
    let mut w = csv::WriterBuilder::new().from_writer(inner);
    w.write_record(header).map_err(csv_error)?;
    Ok(w)
}

fn csv_error(e: csv::Error) -> SimError {
    SimError::Analysis(format!("cannot write CSV: {e}"))
}

/// The run's error for a sweep stopped by `e` after `rows` points.
/// A sweep's CSV rows as they come: the swept value, then the vectors' values; flushed
/// every 1024 rows so an interrupted sweep keeps what it finished.
struct Rows<'a> {
    w: csv::Writer<Box<dyn Write + 'a>>,
    row: Vec<String>,
    rows: usize,
}

impl<'a> Rows<'a> {
    fn open(target: &'a mut CsvTarget<'_>, header: &[String]) -> Result<Rows<'a>, RunError> {
        Ok(Rows {
            w: open(target, header)?,
            row: Vec::with_capacity(header.len()),
            rows: 0,
        })
    }

    fn write(&mut self, x: f64, values: impl Iterator<Item = f64>) -> Result<(), SimError> {
        self.row.clear();
        self.row.push(format_number(x));
        self.row.extend(values.map(format_number));
        self.w.write_record(&self.row).map_err(csv_error)?;
        self.rows += 1;
        if self.rows.is_multiple_of(1024) {
            self.w
                .flush()
                .map_err(|e| SimError::Analysis(format!("cannot write CSV: {e}")))?;
        }
        Ok(())
    }

    /// Flushes the file; the number of rows written.
    fn finish(mut self) -> Result<usize, RunError> {
        self.w.flush()?;
        Ok(self.rows)
    }
}

fn failed(deck: &DeckInfo, e: SimError, rows: usize, path: Option<&Path>) -> RunError {
    let kept = match path {
        Some(p) if rows > 0 => format!(
            "; the {rows} points computed before it are in {}",
            p.display()
        ),
        _ => String::new(),
    };
    RunError::Failed(format!("{}: {e}{kept}", deck.path.display()))
}

/// Runs the `.ac` `opts`, writing its CSV to `target`.
pub(super) fn run_ac(
    sys: &mut System,
    deck: &DeckInfo,
    opts: &AcOptions,
    vectors: &[AcVector],
    measured: Option<SweepMeasures<'_>>,
    mut target: CsvTarget<'_>,
) -> Result<AcResult, RunError> {
    let path = match &target {
        CsvTarget::File(p) => Some(p.to_path_buf()),
        _ => None,
    };
    let mut header = vec!["frequency".to_string()];
    header.extend(vectors.iter().map(|v| v.name.clone()));
    let mut out = Rows::open(&mut target, &header)?;
    let n = measured.as_ref().map_or(0, |m| m.vectors.len());
    let mut kept = Kept::new(n);
    let result = ac_analysis(sys, opts, &mut |f, x| {
        if let Some(m) = &measured {
            kept.scale.push(f);
            for (c, v) in kept.columns.iter_mut().zip(m.vectors) {
                c.push(x[v.plus] - x[v.minus]);
            }
        }
        out.write(f, vectors.iter().map(|v| v.value(x)))
    });
    let rows = out.finish()?;
    let summary = result.map_err(|e| failed(deck, e, rows, path.as_deref()))?;
    let (measures, data) = match &measured {
        Some(m) => {
            let mut p =
                crate::output::Plot::new(&deck.title, crate::output::PlotKind::Ac, "frequency");
            p.scale = kept.scale;
            for (v, c) in m.vectors.iter().zip(kept.columns) {
                p = p.with_complex(&v.name, SweepMeasures::unit(v), c);
            }
            (m.evaluate(&p), m.keep.then_some(p))
        }
        None => (Vec::new(), None),
    };
    Ok(AcResult {
        points: summary.points,
        csv: path,
        op_method: summary.op_method,
        measures,
        data,
    })
}

/// Runs the `.dc` `sweeps`, writing its CSV to `target`.
pub(super) fn run_dc(
    sys: &mut System,
    deck: &DeckInfo,
    sweeps: &[DcSweep],
    vectors: &[OutputVector],
    measured: Option<SweepMeasures<'_>>,
    mut target: CsvTarget<'_>,
) -> Result<DcResult, RunError> {
    let path = match &target {
        CsvTarget::File(p) => Some(p.to_path_buf()),
        _ => None,
    };
    let mut header = vec![sweeps[0].var.column().to_string()];
    header.extend(vectors.iter().map(|v| v.name.clone()));
    let mut out = Rows::open(&mut target, &header)?;
    let n = measured.as_ref().map_or(0, |m| m.vectors.len());
    let mut kept = Kept::new(n);
    let result = dc_sweep(sys, sweeps, &mut |v, x| {
        if let Some(m) = &measured {
            kept.scale.push(v);
            for (c, o) in kept.columns.iter_mut().zip(m.vectors) {
                c.push(o.value(x));
            }
        }
        out.write(v, vectors.iter().map(|o| o.value(x)))
    });
    let rows = out.finish()?;
    let summary = result.map_err(|e| failed(deck, e, rows, path.as_deref()))?;
    let (measures, data) = match &measured {
        Some(m) => m.on_dc(
            &deck.title,
            sweeps[0].var.column(),
            kept.scale,
            kept.columns,
        ),
        None => (Vec::new(), None),
    };
    Ok(DcResult {
        points: summary.points,
        csv: path,
        iterations: summary.iterations,
        stepped: summary.stepped,
        measures,
        data,
    })
}

/// Runs a `.dc` that sweeps a parameter, a resistor or TEMP (and perhaps a source as the
/// other sweep): at each point the deck of `redo` is elaborated again with the point's
/// parameter, resistance or temperature, and Newton starts from the previous point's
/// solution (the circuit's unknowns are the same at every point). The CSV is as
/// [`run_dc`]'s.
pub(super) fn run_dc_elaborated(
    sys: &mut System,
    redo: &super::Redo<'_>,
    deck: &DeckInfo,
    sweeps: &[DcSweep],
    vectors: &[OutputVector],
    measured: Option<SweepMeasures<'_>>,
    mut target: CsvTarget<'_>,
) -> Result<DcResult, RunError> {
    let path = match &target {
        CsvTarget::File(p) => Some(p.to_path_buf()),
        _ => None,
    };
    let mut header = vec![sweeps[0].var.column().to_string()];
    header.extend(vectors.iter().map(|v| v.name.clone()));
    let mut out = Rows::open(&mut target, &header)?;
    let n = measured.as_ref().map_or(0, |m| m.vectors.len());
    let mut kept = Kept::new(n);
    let outer: Vec<Option<f64>> = match sweeps.get(1) {
        Some(s) => s.values.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let (mut points, mut iterations, mut stepped) = (0, 0, 0);
    let mut last: Option<Vec<f64>> = None;
    let mut result = Ok(());
    'sweep: for o in outer {
        for &v in &sweeps[0].values {
            let mut set = vec![(&sweeps[0].var, v)];
            if let (Some(s), Some(ov)) = (sweeps.get(1), o) {
                set.push((&s.var, ov));
            }
            let at = (set.iter())
                .map(|(var, x)| format!("{} = {x:e}{}", var.label(), unit_of(var)))
                .collect::<Vec<_>>()
                .join(", ");
            let point = dc_point(sys, redo, &set, last.as_deref());
            match point {
                Ok(op) => {
                    points += 1;
                    iterations += op.iterations;
                    if op.method != "newton" {
                        stepped += 1;
                    }
                    if let Some(m) = &measured {
                        kept.scale.push(v);
                        for (c, o) in kept.columns.iter_mut().zip(m.vectors) {
                            c.push(o.value(&op.x));
                        }
                    }
                    if let Err(e) = out.write(v, vectors.iter().map(|o| o.value(&op.x))) {
                        result = Err(e);
                        break 'sweep;
                    }
                    last = Some(op.x);
                }
                Err(e) => {
                    result = Err(SimError::Analysis(format!(".dc at {at}: {e}")));
                    break 'sweep;
                }
            }
        }
    }
    let rows = out.finish()?;
    result.map_err(|e| failed(deck, e, rows, path.as_deref()))?;
    let (measures, data) = match &measured {
        Some(m) => m.on_dc(
            &deck.title,
            sweeps[0].var.column(),
            kept.scale,
            kept.columns,
        ),
        None => (Vec::new(), None),
    };
    Ok(DcResult {
        points,
        csv: path,
        iterations,
        stepped,
        measures,
        data,
    })
}

fn unit_of(var: &DcVariable) -> String {
    match var.unit() {
        "" => String::new(),
        u => format!(" {u}"),
    }
}

/// One point of [`run_dc_elaborated`]: the deck elaborated with the point's parameters and
/// resistances, its sources and temperature set, the operating point from `guess`. The
/// solver's counts go to `sys`.
fn dc_point(
    sys: &mut System,
    redo: &super::Redo<'_>,
    set: &[(&DcVariable, f64)],
    guess: Option<&[f64]>,
) -> Result<crate::analysis::OperatingPoint, SimError> {
    let mut varied = Vec::new();
    for (var, v) in set {
        match var {
            DcVariable::Param(p) => varied.push((StepVariable::Param(p.clone()), *v)),
            DcVariable::Resistor(r) => varied.push((StepVariable::Resistor(r.clone()), *v)),
            DcVariable::Temp => varied.push((StepVariable::Temp, *v)),
            _ => {}
        }
    }
    let (d, eo) = super::step::vary(redo.deck, redo.eo, &varied);
    let el =
        crate::elaborate::elaborate_with(&d, &eo).map_err(|e| SimError::Analysis(e.to_string()))?;
    let mut options = el.options;
    options.max_memory = sys.options.max_memory;
    let mut point = System::new(el.circuit, options)?;
    for (var, v) in set {
        match var {
            DcVariable::Temp => point.options.temp = *v,
            DcVariable::Source(name) => {
                let dev = (point.circuit_mut().devices_mut().iter_mut())
                    .find(|d| d.name() == name)
                    .ok_or_else(|| SimError::Analysis(format!(".dc: no source named '{name}'")))?;
                if let Some(f) = dev.dc_source() {
                    f.dc = *v;
                    f.dc_given = true;
                }
            }
            _ => {}
        }
    }
    point.set_dc_values(true);
    let guess = guess.filter(|g| g.len() == point.size() + 1);
    let op = operating_point(&mut point, guess);
    super::add_stats(&mut sys.stats, &point.stats);
    op
}
