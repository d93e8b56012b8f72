//! SPICE raw files, ASCII or binary, as ngspice writes them; waveform viewers
//! such as ngspice's own, gaw and LTspice open them.

use super::{OutputVector, Plot};
use crate::mna::UnknownKind;
use rustfft::num_complex::Complex64;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The encoding of a raw file's values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RawFormat {
    /// Text, one value per line with 15 decimals (`Values:`).
    #[default]
    Ascii,
    /// 8-byte IEEE doubles, little-endian, time then each vector per point
    /// (`Binary:`, ngspice's default format): 8 B per value.
    Binary,
}

/// The `Command:` line's value: the simulator and the format, so that readers that
/// pick a dialect by this line (spicelib, PyLTspice) read Resona's files as ngspice's.
pub const RAW_COMMAND: &str = concat!(
    "resona ",
    env!("CARGO_PKG_VERSION"),
    " (ngspice raw format)"
);

/// Local time as ngspice's `Date:` line writes it (C's `asctime` with two blanks
/// before the year): `Mon Dec 21 14:07:06  2026`.
pub fn raw_date() -> String {
    raw_date_of(&chrono::Local::now().naive_local())
}

fn raw_date_of(t: &chrono::NaiveDateTime) -> String {
    t.format("%a %b %e %H:%M:%S  %Y").to_string()
}

/// The header lines up to `Variables:` (exclusive).
fn write_preamble(
    w: &mut impl Write,
    title: &str,
    plot: &str,
    flags: &str,
    nvars: usize,
    points: usize,
) -> std::io::Result<()> {
    writeln!(w, "Title: {title}")?;
    writeln!(w, "Date: {}", raw_date())?;
    writeln!(w, "Plotname: {plot}")?;
    writeln!(w, "Flags: {flags}")?;
    writeln!(w, "No. Variables: {nvars}")?;
    writeln!(w, "No. Points: {points}")?;
    writeln!(w, "Command: {RAW_COMMAND}")
}

fn write_header(
    w: &mut impl Write,
    title: &str,
    plot: &str,
    vectors: &[OutputVector],
    points: usize,
    format: RawFormat,
) -> std::io::Result<()> {
    write_preamble(w, title, plot, "real", vectors.len() + 1, points)?;
    writeln!(w, "Variables:")?;
    writeln!(w, "\t0\ttime\ttime")?;
    for (i, v) in vectors.iter().enumerate() {
        let kind = match v.kind {
            UnknownKind::Voltage => "voltage",
            UnknownKind::Current => "current",
        };
        writeln!(w, "\t{}\t{}\t{}", i + 1, v.name, kind)?;
    }
    match format {
        RawFormat::Ascii => writeln!(w, "Values:"),
        RawFormat::Binary => writeln!(w, "Binary:"),
    }
}

/// Writes a whole [`Plot`] (`.op`, `.ac`, `.dc`, one run of a `.step`, ...) in ngspice's
/// format: real plots as doubles, complex ones (`Flags: complex`) as pairs of doubles,
/// the scale too (ngspice writes an `.ac` frequency as a complex number with a zero
/// imaginary part); ASCII complex values as `re,im`. A stepped plot gets `Flags: ...
/// stepped` (LTspice's convention). Several plots may follow each other in one file:
/// call this once per plot.
pub fn write_plot(w: &mut impl Write, plot: &Plot, format: RawFormat) -> std::io::Result<()> {
    let complex = plot.is_complex();
    let n = plot.scale.len();
    if let Some(v) = plot.vectors.iter().find(|v| v.values.len() != n) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "vector {} has {} points, the scale {n}",
                v.name,
                v.values.len()
            ),
        ));
    }
    let mut flags = if complex { "complex" } else { "real" }.to_string();
    if !plot.steps.is_empty() {
        flags.push_str(" stepped");
    }
    write_preamble(
        w,
        &plot.title,
        &plot.name,
        &flags,
        plot.vectors.len() + 1,
        n,
    )?;
    writeln!(w, "Variables:")?;
    writeln!(w, "\t0\t{}\t{}", plot.scale_name, plot.scale_unit)?;
    for (i, v) in plot.vectors.iter().enumerate() {
        writeln!(w, "\t{}\t{}\t{}", i + 1, v.name, v.unit)?;
    }
    let values = |i: usize| {
        std::iter::once(Complex64::new(plot.scale[i], 0.0))
            .chain(plot.vectors.iter().map(move |v| v.values.at(i)))
    };
    match format {
        RawFormat::Ascii => {
            writeln!(w, "Values:")?;
            for i in 0..n {
                for (j, z) in values(i).enumerate() {
                    let lead = if j == 0 {
                        format!(" {i}\t")
                    } else {
                        "\t".to_string()
                    };
                    if complex {
                        writeln!(w, "{lead}{:.15e},{:.15e}", z.re, z.im)?;
                    } else {
                        writeln!(w, "{lead}{:.15e}", z.re)?;
                    }
                }
            }
        }
        RawFormat::Binary => {
            writeln!(w, "Binary:")?;
            for i in 0..n {
                for z in values(i) {
                    w.write_all(&z.re.to_le_bytes())?;
                    if complex {
                        w.write_all(&z.im.to_le_bytes())?;
                    }
                }
            }
        }
    }
    Ok(())
}

fn write_binary_point(w: &mut impl Write, t: f64, row: &[f64]) -> std::io::Result<()> {
    w.write_all(&t.to_le_bytes())?;
    for v in row {
        w.write_all(&v.to_le_bytes())?;
    }
    Ok(())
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
    write_header(&mut w, title, plot, vectors, times.len(), RawFormat::Ascii)?;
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
    format: RawFormat,
}

fn with_suffix(p: &Path, suffix: &str) -> PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

impl RawFileWriter {
    /// Starts an ASCII raw file at `path` of the plot `plot` (e.g. `Transient Analysis`).
    pub fn create(
        path: &Path,
        title: &str,
        plot: &str,
        vectors: &[OutputVector],
    ) -> Result<Self, String> {
        Self::create_as(path, title, plot, vectors, RawFormat::Ascii)
    }

    /// [`RawFileWriter::create`] in the given format.
    pub fn create_as(
        path: &Path,
        title: &str,
        plot: &str,
        vectors: &[OutputVector],
        format: RawFormat,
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
            format,
        })
    }

    /// Appends the time point `t` with every vector evaluated on solution `x`.
    pub fn push(&mut self, t: f64, x: &[f64]) -> Result<(), String> {
        self.row.clear();
        self.row.extend(self.vectors.iter().map(|v| v.value(x)));
        match self.format {
            RawFormat::Ascii => write_point(&mut self.values, self.points, t, &self.row),
            RawFormat::Binary => write_binary_point(&mut self.values, t, &self.row),
        }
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
            write_header(
                &mut w,
                &self.title,
                &self.plot,
                &self.vectors,
                self.points,
                self.format,
            )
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_values_read_back_exactly_after_the_text_header() {
        let dir = std::env::temp_dir().join(format!("resona-raw-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("b.raw");
        let vectors = [("v(a)", 1, 0), ("v(a,b)", 1, 2)].map(|(n, p, m)| OutputVector {
            name: n.into(),
            plus: p,
            minus: m,
            kind: UnknownKind::Voltage,
        });
        let mut w = RawFileWriter::create_as(
            &path,
            "t",
            "Transient Analysis",
            &vectors,
            RawFormat::Binary,
        )
        .unwrap();
        let xs = [[0.0, 1.0 / 3.0, -2.5], [0.0, 1e-300, 7.0]];
        w.push(0.0, &xs[0]).unwrap();
        w.push(1e-6, &xs[1]).unwrap();
        w.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let marker = b"Binary:\n";
        let at = bytes
            .windows(marker.len())
            .position(|w| w == marker)
            .expect("a Binary: section");
        let header = std::str::from_utf8(&bytes[..at]).unwrap();
        assert!(header.contains("No. Variables: 3\n"), "{header}");
        assert!(header.contains("No. Points: 2\n"), "{header}");
        let values: Vec<f64> = bytes[at + marker.len()..]
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        // Time, v(a), v(a,b) per point; 8 bytes each, nothing after.
        let want: [f64; 6] = [0.0, 1.0 / 3.0, 1.0 / 3.0 + 2.5, 1e-6, 1e-300, 1e-300 - 7.0];
        assert_eq!(values.len(), want.len());
        for (g, w) in values.iter().zip(want) {
            assert_eq!(g.to_bits(), w.to_bits());
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
