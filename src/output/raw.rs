//! SPICE raw files (ASCII), as ngspice writes them; waveform viewers such
//! as ngspice's own, gaw and LTspice open them.

use super::OutputVector;
use crate::mna::UnknownKind;
use std::io::Write;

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
    writeln!(w, "Title: {title}")?;
    writeln!(w, "Date: resona")?;
    writeln!(w, "Plotname: {plot}")?;
    writeln!(w, "Flags: real")?;
    writeln!(w, "No. Variables: {}", vectors.len() + 1)?;
    writeln!(w, "No. Points: {}", times.len())?;
    writeln!(w, "Variables:")?;
    writeln!(w, "\t0\ttime\ttime")?;
    for (i, v) in vectors.iter().enumerate() {
        let kind = match v.kind {
            UnknownKind::Voltage => "voltage",
            UnknownKind::Current => "current",
        };
        writeln!(w, "\t{}\t{}\t{}", i + 1, v.name, kind)?;
    }
    writeln!(w, "Values:")?;
    for (k, (t, row)) in times.iter().zip(rows).enumerate() {
        writeln!(w, " {k}\t{t:.15e}")?;
        for v in row {
            writeln!(w, "\t{v:.15e}")?;
        }
    }
    Ok(())
}
