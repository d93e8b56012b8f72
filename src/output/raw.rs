//! SPICE raw files (ASCII), as ngspice writes them; waveform viewers such
//! as ngspice's own, gaw and LTspice open them.

use super::OutputVector;
use crate::mna::UnknownKind;
use std::io::Write;
use std::path::{Path, PathBuf};

fn write_header(
    w: &mut impl Write,
    title: &str,
    plot: &str,
    vectors: &[OutputVector],
    points: usize,
) -> std::io::Result<()> {
    writeln!(w, "Title: {title}")?;
    writeln!(w, "Date: resona")?;
    writeln!(w, "Plotname: {plot}")?;
    writeln!(w, "Flags: real")?;
    writeln!(w, "No. Variables: {}", vectors.len() + 1)?;
    writeln!(w, "No. Points: {points}")?;
    writeln!(w, "Variables:")?;
    writeln!(w, "\t0\ttime\ttime")?;
    for (i, v) in vectors.iter().enumerate() {
        let kind = match v.kind {
            UnknownKind::Voltage => "voltage",
            UnknownKind::Current => "current",
        };
        writeln!(w, "\t{}\t{}\t{}", i + 1, v.name, kind)?;
    }
    writeln!(w, "Values:")
}

fn write_point(w: &mut impl Write, k: usize, t: f64, row: &[f64]) -> std::io::Result<()> {
    writeln!(w, " {k}\t{t:.15e}")?;
    for v in row {
        writeln!(w, "\t{v:.15e}")?;
    }
    Ok(())
}

/// Writes an ASCII raw file of a transient: `times[k]` with `rows[k]` holding
/// one value per vector.
pub fn write_raw(
    mut w: impl Write,
    title: &str,
    plot: &str,
    vectors: &[OutputVector],
    times: &[f64],
    rows: &[Vec<f64>],
) -> std::io::Result<()> {
    write_header(&mut w, title, plot, vectors, times.len())?;
    for (k, (t, row)) in times.iter().zip(rows).enumerate() {
        write_point(&mut w, k, *t, row)?;
    }
    Ok(())
}

/// Streams a raw file to disk as time points come, holding none of them in
/// memory: the values go to `FILE.values.tmp`, and [`RawFileWriter::finish`]
/// writes the header (which states the point count) and the values to
/// `FILE.tmp`, then renames it to `FILE`.
pub struct RawFileWriter {
    path: PathBuf,
    values_path: PathBuf,
    values: std::io::BufWriter<std::fs::File>,
    title: String,
    plot: String,
    vectors: Vec<OutputVector>,
    points: usize,
    row: Vec<f64>,
}

fn with_suffix(p: &Path, suffix: &str) -> PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

impl RawFileWriter {
    /// Starts a raw file at `path` of the plot `plot` (e.g. `Transient Analysis`).
    pub fn create(
        path: &Path,
        title: &str,
        plot: &str,
        vectors: &[OutputVector],
    ) -> Result<Self, String> {
        let values_path = with_suffix(path, ".values.tmp");
        let f = std::fs::File::create(&values_path)
            .map_err(|e| format!("cannot create {}: {e}", values_path.display()))?;
        Ok(RawFileWriter {
            path: path.to_path_buf(),
            values_path,
            values: std::io::BufWriter::new(f),
            title: title.to_string(),
            plot: plot.to_string(),
            vectors: vectors.to_vec(),
            points: 0,
            row: Vec::with_capacity(vectors.len()),
        })
    }

    /// Appends the time point `t` with every vector evaluated on solution `x`.
    pub fn push(&mut self, t: f64, x: &[f64]) -> Result<(), String> {
        self.row.clear();
        self.row.extend(self.vectors.iter().map(|v| v.value(x)));
        write_point(&mut self.values, self.points, t, &self.row)
            .map_err(|e| format!("cannot write {}: {e}", self.values_path.display()))?;
        self.points += 1;
        Ok(())
    }

    /// Points written so far.
    pub fn points(&self) -> usize {
        self.points
    }

    /// Writes the file (header and values) and removes the temporary one.
    pub fn finish(mut self) -> Result<(), String> {
        let werr = |p: &Path, e: std::io::Error| format!("cannot write {}: {e}", p.display());
        self.values
            .flush()
            .map_err(|e| werr(&self.values_path, e))?;
        let tmp = with_suffix(&self.path, ".tmp");
        {
            let f = std::fs::File::create(&tmp).map_err(|e| werr(&tmp, e))?;
            let mut w = std::io::BufWriter::new(f);
            write_header(&mut w, &self.title, &self.plot, &self.vectors, self.points)
                .map_err(|e| werr(&tmp, e))?;
            let mut values =
                std::fs::File::open(&self.values_path).map_err(|e| werr(&self.values_path, e))?;
            std::io::copy(&mut values, &mut w).map_err(|e| werr(&tmp, e))?;
            w.flush().map_err(|e| werr(&tmp, e))?;
        }
        std::fs::remove_file(&self.values_path).ok();
        super::replace_file(&tmp, &self.path).map_err(|e| werr(&self.path, e))
    }
}
