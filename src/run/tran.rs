//! A deck's transient and its outputs: the CSV streamed as points are accepted (with its size
//! estimated before the run), the raw file, and the waveforms kept for the plot.

use super::{DeckInfo, RunError, RunObserver, RunWarning};
use crate::analysis::{MethodSwitch, Stats, System, TransientOptions, format_bytes, transient};
use crate::error::SimError;
use crate::output::{CsvSink, OutputVector, RawFileWriter, RawFormat};
use std::cell::Cell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// Size of a CSV above which a run warns, bytes (100 MiB).
pub const CSV_WARN_BYTES: f64 = 100.0 * 1024.0 * 1024.0;

/// Bytes per CSV field assumed by the size estimate: a shortest round-trip
/// `{:e}` number and its separator (21.7 B on average in the 100 002 rows of
/// `netlists/duffing_pair.cir`'s CSV; 23 at most, as in -1.2345678901234567e-10,).
pub const CSV_FIELD_BYTES: f64 = 22.0;

/// How to write less than a large CSV.
const SMALLER_OUTPUT: &str = "\n  keep fewer vectors with .save, or write a binary raw file instead: -r FILE.raw -o /dev/null (8 B per value)";

/// The outputs of one transient.
pub(super) struct Outputs<'a> {
    pub csv_path: Option<&'a Path>,
    pub csv_writer: Option<&'a mut Box<dyn Write>>,
    pub raw: Option<&'a (PathBuf, RawFormat)>,
    pub plot: Option<&'a Path>,
    /// The deck's `.meas`/`.four` lines and what they need kept.
    pub measured: Option<Measured<'a>>,
}

/// What a transient's `.meas`/`.four` lines need.
pub(super) struct Measured<'a> {
    pub vectors: Vec<OutputVector>,
    pub measures: &'a [crate::measure::Measure],
    pub fours: &'a [crate::measure::four::FourRequest],
    pub params: &'a std::collections::HashMap<String, f64>,
    /// Also return the plot of every accepted point ([`TranResult::data`]).
    pub keep: bool,
}

/// A transient's result.
#[derive(Clone, Debug, PartialEq)]
pub struct TranResult {
    /// CSV rows written (accepted time points from TSTART on).
    pub rows: usize,
    /// Automatic switches to Gear-2 and back (empty when the transient failed).
    pub switches: Vec<MethodSwitch>,
    /// The solver's counts at the end of the transient (since the run began).
    pub stats: Stats,
    /// The plot written, if one was asked for and there were points to draw.
    pub plot: Option<PathBuf>,
    /// Every unknown and saved vector at every accepted point from TSTART on, when the
    /// run kept them (for a `.control` block).
    pub data: Option<crate::output::Plot>,
    /// The deck's transient `.meas` results, in deck order (empty when the transient
    /// failed).
    pub measures: Vec<crate::measure::MeasResult>,
    /// The deck's `.four` results, one per vector of each `.four` line (empty when the
    /// transient failed).
    pub fourier: Vec<super::FourResult>,
    /// Why the transient stopped before TSTOP, naming the netlist (and the CSV that holds the
    /// points computed before it); `None` when it reached TSTOP.
    pub error: Option<String>,
}

/// The size of a transient's CSV, estimated before the run: at least
/// ⌈(TSTOP − TSTART)/TMAX⌉ + 1 rows (every step is at most TMAX; error
/// control can take more, shorter steps), each of `columns` fields of
/// [`CSV_FIELD_BYTES`].
#[derive(Clone, Debug, PartialEq)]
pub struct CsvEstimate {
    /// Rows, at least.
    pub rows: f64,
    /// Columns (time and the vectors).
    pub columns: usize,
    /// Bytes, at least.
    pub bytes: f64,
    tstop: f64,
    tmax: f64,
}

impl CsvEstimate {
    /// The estimate for the transient `t` with `columns` columns.
    pub fn new(t: &TransientOptions, columns: usize) -> CsvEstimate {
        // (Less a round-off's worth, so that 1e-4/1e-6 counts 100 steps.)
        let rows = ((t.tstop - t.tstart) / t.max_step() * (1.0 - 1e-12)).ceil() + 1.0;
        CsvEstimate {
            rows,
            columns,
            bytes: rows * columns as f64 * CSV_FIELD_BYTES,
            tstop: t.tstop,
            tmax: t.max_step(),
        }
    }

    /// In words, e.g. "at least 1.5 MiB: 70001 rows (…) × 3 columns × ≈ 22 B".
    pub fn describe(&self) -> String {
        format!(
            "at least {}: {:.0} rows ((TSTOP − TSTART)/TMAX + 1 with TSTOP = {:e} s, TMAX = {:e} s) × {} columns × ≈ {CSV_FIELD_BYTES} B",
            format_bytes(self.bytes),
            self.rows,
            self.tstop,
            self.tmax,
            self.columns
        )
    }
}

/// A writer that counts the bytes written through it.
struct CountingWriter<W: Write> {
    inner: W,
    count: Rc<Cell<u64>>,
}

impl<W: Write> Write for CountingWriter<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.count.set(self.count.get() + n as u64);
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Time points and vector values kept in memory for the plot, one column
/// per vector: (vectors + 1) × 8 B per point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Waveforms {
    /// Time points, s.
    pub times: Vec<f64>,
    /// Each vector's values at the time points.
    pub columns: Vec<Vec<f64>>,
}

impl Waveforms {
    fn new(vectors: usize) -> Self {
        Waveforms {
            times: Vec::new(),
            columns: vec![Vec::new(); vectors],
        }
    }

    fn push(&mut self, t: f64, x: &[f64], vectors: &[OutputVector]) {
        self.times.push(t);
        for (c, v) in self.columns.iter_mut().zip(vectors) {
            c.push(v.value(x));
        }
    }

    /// Memory taken by the values, bytes.
    pub fn bytes(&self) -> u64 {
        (self.times.len() * (self.columns.len() + 1) * 8) as u64
    }
}

/// Refuses a transient whose plot would not fit in `limit` bytes: the run
/// takes at least ⌈(TSTOP − TSTART)/TMAX⌉ + 1 time points, each kept as
/// (vectors + 1) values of 8 B.
pub fn check_plot_memory(t: &TransientOptions, vectors: usize, limit: u64) -> Result<(), String> {
    let points = ((t.tstop - t.tstart) / t.max_step()).ceil() + 1.0;
    let bytes = points * (vectors as f64 + 1.0) * 8.0;
    if bytes > limit as f64 {
        return Err(format!(
            "--plot would keep at least {points:.3e} time points × ({vectors} vectors + time) × 8 B = {} in memory ((TSTOP − TSTART)/TMAX with TSTOP = {:e} s, TMAX = {:e} s), more than the limit of {}; raise TMAX, save fewer vectors (.save), drop --plot (the CSV and raw files are streamed to disk), or raise the limit with .options maxmem / --max-memory",
            format_bytes(bytes),
            t.tstop,
            t.max_step(),
            format_bytes(limit as f64)
        ));
    }
    Ok(())
}

/// Runs the transient `t` of the bound deck `sys`, streaming its outputs. An error of the
/// transient itself is returned in [`TranResult::error`] (after the outputs are closed and the
/// plot drawn from the points computed); an output that cannot be written is an `Err`.
pub(super) fn run_transient(
    sys: &mut System,
    deck: &DeckInfo,
    t: &TransientOptions,
    vectors: &[OutputVector],
    out: Outputs<'_>,
    observer: &mut dyn RunObserver,
) -> Result<TranResult, RunError> {
    let netlist = deck.path.display();
    // The plot needs every point in memory: refuse up front when even the fewest points the
    // run can take would not fit.
    let limit = sys.options.max_memory;
    if out.plot.is_some() {
        check_plot_memory(t, vectors.len(), limit).map_err(|e| format!("{netlist}: {e}"))?;
    }
    let mut kept = Waveforms::new(vectors.len());
    // `.meas`/`.four` evaluate every unknown at every accepted point from TSTART on.
    let mut measured = out
        .measured
        .as_ref()
        .map(|m| Waveforms::new(m.vectors.len()));
    let mut raw = match out.raw {
        Some((p, format)) => Some(RawFileWriter::create_as(
            p,
            &deck.title,
            "Transient Analysis",
            vectors,
            *format,
        )?),
        None => None,
    };
    // The CSV's size, before the run: warn when it will be large.
    let estimate = CsvEstimate::new(t, vectors.len() + 1);
    observer.transient_started(t, &estimate);
    let mut warned = estimate.bytes > CSV_WARN_BYTES;
    if warned {
        observer.warning(&RunWarning::LargeCsv(format!(
            "the CSV will take {};{SMALLER_OUTPUT}",
            estimate.describe()
        )));
    }
    let written = Rc::new(Cell::new(0u64));
    let inner: Box<dyn Write + '_> = match (out.csv_path, out.csv_writer) {
        (Some(p), _) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(|e| format!("cannot create {}: {e}", p.display()))?,
        )),
        (None, Some(w)) => Box::new(w),
        (None, None) => Box::new(std::io::sink()),
    };
    let writer = CountingWriter {
        inner,
        count: written.clone(),
    };
    let mut sink = CsvSink::new(writer, vectors.to_vec(), "time")?;
    let tstop = t.tstop;
    let result = transient(sys, t, &mut |time, x| {
        observer.transient_progress((time / tstop).clamp(0.0, 1.0));
        sink.push(time, x)?;
        // Steps shorter than TMAX make more rows than estimated: say so once the CSV passes
        // the limit.
        if !warned && written.get() as f64 > CSV_WARN_BYTES && time > t.tstart {
            warned = true;
            let end = written.get() as f64 * (t.tstop - t.tstart) / (time - t.tstart);
            let w = RunWarning::LargeCsv(format!(
                "the CSV has passed {} at t = {time:e} s ({:.1} % of the run): about {} at TSTOP;{SMALLER_OUTPUT}",
                format_bytes(CSV_WARN_BYTES),
                100.0 * (time - t.tstart) / (t.tstop - t.tstart),
                format_bytes(end),
            ));
            observer.warning(&w);
        }
        if let Some(r) = &mut raw {
            r.push(time, x).map_err(SimError::Analysis)?;
        }
        if let (Some(w), Some(m)) = (&mut measured, &out.measured)
            && time >= t.tstart
        {
            w.push(time, x, &m.vectors);
            if w.bytes() + kept.bytes() > limit {
                return Err(SimError::Analysis(format!(
                    "at t = {time:e} s: the {} time points × {} vectors kept for .meas/.four take {}, more than the memory limit of {} (.options maxmem / --max-memory)",
                    w.times.len(),
                    m.vectors.len(),
                    format_bytes(w.bytes() as f64),
                    format_bytes(limit as f64)
                )));
            }
        }
        if out.plot.is_some() {
            kept.push(time, x, vectors);
            if kept.bytes() > limit {
                return Err(SimError::Analysis(format!(
                    "at t = {time:e} s: the {} time points kept for --plot take {}, more than the memory limit of {} (.options maxmem / --max-memory); the run takes more, smaller steps than TMAX",
                    kept.times.len(),
                    format_bytes(kept.bytes() as f64),
                    format_bytes(limit as f64)
                )));
            }
        }
        Ok(())
    });
    sink.flush()?;
    let rows = sink.rows();
    drop(sink);
    if let Some(r) = raw {
        r.finish()?;
    }
    let mut plotted = None;
    if let Some(p) = out.plot
        && !kept.times.is_empty()
    {
        match plot_waveforms(p, &deck.title, &deck.vectors, &kept) {
            Ok(()) => plotted = Some(p.to_path_buf()),
            Err(e) if result.is_ok() => return Err(RunError::Failed(e.to_string())),
            Err(e) => observer.warning(&RunWarning::Plot(e.to_string())),
        }
    }
    let (mut meas_results, mut four_results) = (Vec::new(), Vec::new());
    let mut data = None;
    if let (Ok(_), Some(w), Some(m)) = (&result, &measured, &out.measured) {
        let plot = super::measure::plot_of(&deck.title, &m.vectors, w);
        (meas_results, four_results) =
            super::measure::evaluate(&plot, m.measures, m.fours, m.params);
        data = m.keep.then_some(plot);
    }
    let (switches, error) = match result {
        Ok(r) => (r.switches, None),
        Err(e) => {
            let kept = match out.csv_path {
                Some(p) => format!(
                    "; the {rows} points computed before it are in {}",
                    p.display()
                ),
                None => String::new(),
            };
            (Vec::new(), Some(format!("{netlist}: {e}{kept}")))
        }
    };
    Ok(TranResult {
        rows,
        switches,
        stats: sys.stats,
        plot: plotted,
        data,
        measures: meas_results,
        fourier: four_results,
        error,
    })
}

/// Plots the kept waveforms of the vectors `names` to `p`.
fn plot_waveforms(
    p: &Path,
    title: &str,
    names: &[String],
    kept: &Waveforms,
) -> Result<(), Box<dyn std::error::Error>> {
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let series: Vec<(&str, &[f64])> = names
        .iter()
        .zip(&kept.columns)
        .map(|(n, c)| (*n, c.as_slice()))
        .collect();
    crate::plot::waveforms(
        p,
        title,
        &kept.times,
        &series,
        None,
        Some(crate::plot::table::vector_label(&names)),
        &crate::plot::PlotOptions::default(),
    )?;
    Ok(())
}
