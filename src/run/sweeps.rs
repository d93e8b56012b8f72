//! A deck's `.ac` and `.dc` and their CSVs: `frequency,vm(out),vp(out),…` (phases in
//! radians) and `v-sweep,v(out),…` (`i-sweep`, `temp-sweep`: ngspice's names), one row per
//! point, flushed as the sweep goes so a failed sweep keeps the points before the failure.

use super::{DeckInfo, RunError};
use crate::analysis::{AcOptions, DcSweep, System, ac_analysis, dc_sweep};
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
    mut target: CsvTarget<'_>,
) -> Result<AcResult, RunError> {
    let path = match &target {
        CsvTarget::File(p) => Some(p.to_path_buf()),
        _ => None,
    };
    let mut header = vec!["frequency".to_string()];
    header.extend(vectors.iter().map(|v| v.name.clone()));
    let mut out = Rows::open(&mut target, &header)?;
    let result = ac_analysis(sys, opts, &mut |f, x| {
        out.write(f, vectors.iter().map(|v| v.value(x)))
    });
    let rows = out.finish()?;
    let summary = result.map_err(|e| failed(deck, e, rows, path.as_deref()))?;
    Ok(AcResult {
        points: summary.points,
        csv: path,
        op_method: summary.op_method,
    })
}

/// Runs the `.dc` `sweeps`, writing its CSV to `target`.
pub(super) fn run_dc(
    sys: &mut System,
    deck: &DeckInfo,
    sweeps: &[DcSweep],
    vectors: &[OutputVector],
    mut target: CsvTarget<'_>,
) -> Result<DcResult, RunError> {
    let path = match &target {
        CsvTarget::File(p) => Some(p.to_path_buf()),
        _ => None,
    };
    let mut header = vec![sweeps[0].var.column().to_string()];
    header.extend(vectors.iter().map(|v| v.name.clone()));
    let mut out = Rows::open(&mut target, &header)?;
    let result = dc_sweep(sys, sweeps, &mut |v, x| {
        out.write(v, vectors.iter().map(|o| o.value(x)))
    });
    let rows = out.finish()?;
    let summary = result.map_err(|e| failed(deck, e, rows, path.as_deref()))?;
    Ok(DcResult {
        points: summary.points,
        csv: path,
        iterations: summary.iterations,
        stepped: summary.stepped,
    })
}
