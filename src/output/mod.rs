//! Output vectors and writers: CSV (csv crate) and SPICE ASCII raw files.

pub mod cfmt;
mod plot;
mod raw;
mod raw_read;
mod vectors;

pub use plot::{Plot, PlotKind, Values, Vector};
pub use raw::{RAW_COMMAND, RawFileWriter, RawFormat, raw_date, write_plot, write_raw};
pub use raw_read::{looks_like_raw, read_raw, read_raw_file};
pub use vectors::{
    AcPart, AcVector, OutputVector, is_ac_only, resolve_ac_vectors, resolve_vectors,
};

use crate::error::SimError;
use std::io::Write;

/// Streams transient rows to a CSV file as they are computed: header
/// `time,<vector>,…`, one row per accepted time point, flushed regularly so a
/// failed run keeps what it computed.
pub struct CsvSink<W: Write> {
    writer: csv::Writer<W>,
    vectors: Vec<OutputVector>,
    row: Vec<String>,
    rows: usize,
}

impl<W: Write> CsvSink<W> {
    /// Writes the header and returns the sink.
    pub fn new(inner: W, vectors: Vec<OutputVector>, x_label: &str) -> Result<Self, SimError> {
        let mut writer = csv::WriterBuilder::new().from_writer(inner);
        let mut header = vec![x_label.to_string()];
        header.extend(vectors.iter().map(|v| v.name.clone()));
        writer
            .write_record(&header)
            .map_err(|e| SimError::Analysis(format!("cannot write CSV: {e}")))?;
        Ok(CsvSink {
            writer,
            vectors,
            row: Vec::new(),
            rows: 0,
        })
    }

    /// Appends one row: `t` and every vector evaluated on `x`.
    pub fn push(&mut self, t: f64, x: &[f64]) -> Result<(), SimError> {
        self.row.clear();
        self.row.push(format_number(t));
        for v in &self.vectors {
            self.row.push(format_number(v.value(x)));
        }
        self.writer
            .write_record(&self.row)
            .map_err(|e| SimError::Analysis(format!("cannot write CSV: {e}")))?;
        self.rows += 1;
        if self.rows.is_multiple_of(4096) {
            self.flush()?;
        }
        Ok(())
    }

    /// Flushes buffered rows to the file.
    pub fn flush(&mut self) -> Result<(), SimError> {
        self.writer
            .flush()
            .map_err(|e| SimError::Analysis(format!("cannot write CSV: {e}")))
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }
}

/// Formats a number for CSV with full round-trip precision.
pub fn format_number(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v:e}")
    }
}

/// Puts the finished file `tmp` in place of `dest`: an atomic rename, except
/// when `dest` exists and is not a regular file (`/dev/null`, a FIFO, a
/// terminal), which must not be replaced: the bytes are copied into it and
/// `tmp` removed.
pub fn replace_file(tmp: &std::path::Path, dest: &std::path::Path) -> std::io::Result<()> {
    let special = std::fs::metadata(dest).is_ok_and(|m| !m.is_file() && !m.is_dir());
    if special {
        let mut from = std::fs::File::open(tmp)?;
        let mut to = std::fs::OpenOptions::new().write(true).open(dest)?;
        std::io::copy(&mut from, &mut to)?;
        std::fs::remove_file(tmp)
    } else {
        std::fs::rename(tmp, dest)
    }
}
