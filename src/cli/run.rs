//! `resona run`: operating point and transient of a netlist.

use resona::analysis::{System, TransientOptions, format_bytes, operating_point, transient};
use resona::elaborate::{AnalysisRequest, UnsupportedPolicy};
use resona::error::SimError;
use resona::load::{load_netlist, with_source_line};
use resona::output::{CsvSink, OutputVector, RawFileWriter, RawFormat, resolve_vectors};
use resona::progress::Progress;
use std::cell::Cell;
use std::io::Write;
use std::path::PathBuf;
use std::rc::Rc;
use std::time::Instant;

/// Size of a CSV above which `run` warns, bytes (100 MiB).
pub const CSV_WARN_BYTES: f64 = 100.0 * 1024.0 * 1024.0;

/// Bytes per CSV field assumed by the size estimate: a shortest round-trip
/// `{:e}` number and its separator (21.7 B on average in the 100 002 rows of
/// `netlists/duffing_pair.cir`'s CSV; 23 at most, as in -1.2345678901234567e-10,).
pub const CSV_FIELD_BYTES: f64 = 22.0;

/// Encoding of the `-r` raw file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RawFormatArg {
    /// Text, 15 decimals per value (≈ 23 B per value).
    Ascii,
    /// 8-byte little-endian doubles, as ngspice writes by default.
    Binary,
}

/// Arguments of `resona run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The netlist to run.
    pub netlist: PathBuf,
    /// Write the transient waveforms as CSV here (default: standard output).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Also write a SPICE raw file here (ASCII, or binary with --raw-format binary).
    #[arg(short = 'r', long = "raw")]
    pub raw: Option<PathBuf>,
    /// Encoding of the -r raw file: ascii, or binary (8 B per value, the
    /// smallest way to keep every time point).
    #[arg(
        long = "raw-format",
        value_enum,
        default_value = "ascii",
        requires = "raw"
    )]
    pub raw_format: RawFormatArg,
    /// Directories searched for .include/.lib files (after the netlist's own).
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// After the transient, plot the saved vectors against time (.png or .svg).
    #[arg(long = "plot", value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Memory limit, bytes, for results held in memory (the --plot waveforms),
    /// e.g. 4g (= 4e9 B, SPICE suffixes); overrides `.options maxmem`
    /// (default 2 GiB).
    #[arg(long = "max-memory", value_name = "BYTES")]
    pub max_memory: Option<String>,
    /// Print nothing but errors on standard error (no progress bar, no summary).
    #[arg(short, long, conflicts_with = "verbose")]
    pub quiet: bool,
    /// Print extra detail: the analyses, their settings and the saved vectors.
    #[arg(short, long)]
    pub verbose: bool,
    /// Run the analyses Resona supports even when the netlist asks for others
    /// (.ac, .dc, .step, .meas, .four, .control, ...), warning about those; without it
    /// such a netlist is an error.
    #[arg(long = "allow-unsupported")]
    pub allow_unsupported: bool,
}

/// Include directories from `-I` plus `RESONA_VENDOR_MODELS`, if set.
pub fn include_dirs(given: &[PathBuf]) -> Vec<PathBuf> {
    let mut dirs = given.to_vec();
    if let Some(v) = std::env::var_os("RESONA_VENDOR_MODELS") {
        dirs.push(PathBuf::from(v));
    }
    dirs
}

pub fn run(a: &RunArgs) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    if let Some(p) = &a.plot {
        resona::plot::Format::from_path(p).map_err(|e| super::usage(format!("--plot: {e}")))?;
    }
    let el = load_netlist(&a.netlist, &include_dirs(&a.include))?;
    let policy = if a.allow_unsupported {
        UnsupportedPolicy::Warn
    } else {
        UnsupportedPolicy::Error
    };
    el.check_supported(policy).map_err(with_source_line)?;
    if !a.quiet {
        for w in &el.warnings {
            eprintln!("{w}");
        }
    }
    let vectors = resolve_vectors(&el.circuit, &el.saves)?;
    let title = el.circuit.title.clone();
    let analyses = if el.analyses.is_empty() {
        vec![AnalysisRequest::Op]
    } else {
        el.analyses.clone()
    };
    let mut options = el.options;
    if let Some(m) = &a.max_memory {
        options.max_memory = parse_bytes(m).map_err(super::usage)?;
    }
    let mut sys = System::new(el.circuit, options)?;
    let n = sys.size();
    if a.verbose {
        eprintln!("{}: \"{title}\", {n} unknowns", a.netlist.display());
        let names: Vec<&str> = vectors.iter().map(|v| v.name.as_str()).collect();
        eprintln!("  saved vectors: {}", names.join(", "));
    }
    // When the transient's CSV goes to standard output, the operating point
    // goes to standard error, so that standard output is one CSV.
    let csv_on_stdout = a.output.is_none()
        && analyses
            .iter()
            .any(|an| matches!(an, AnalysisRequest::Tran(_)));
    for an in &analyses {
        match an {
            AnalysisRequest::Op => {
                let op = operating_point(&mut sys, None)?;
                let mut out: Box<dyn Write> = if csv_on_stdout {
                    Box::new(std::io::stderr().lock())
                } else {
                    Box::new(std::io::stdout().lock())
                };
                writeln!(
                    out,
                    "# operating point ({}, {} iterations)",
                    op.method, op.iterations
                )?;
                for (i, u) in sys.circuit().unknowns().iter().enumerate() {
                    writeln!(out, "{} = {:.9e}", u.vector_name(), op.x[i + 1])?;
                }
            }
            AnalysisRequest::Tran(t) => {
                // The plot needs every point in memory: refuse up front when
                // even the fewest points the run can take would not fit.
                let limit = sys.options.max_memory;
                if a.plot.is_some() {
                    check_plot_memory(t, vectors.len(), limit)
                        .map_err(|e| format!("{}: {e}", a.netlist.display()))?;
                }
                let mut kept = Waveforms::new(vectors.len());
                let raw_format = match a.raw_format {
                    RawFormatArg::Ascii => RawFormat::Ascii,
                    RawFormatArg::Binary => RawFormat::Binary,
                };
                let mut raw = match &a.raw {
                    Some(p) => Some(RawFileWriter::create_as(
                        p,
                        &title,
                        "Transient Analysis",
                        &vectors,
                        raw_format,
                    )?),
                    None => None,
                };
                // The CSV's size, before the run: warn when it will be large.
                let estimate = CsvEstimate::new(t, vectors.len() + 1);
                if a.verbose {
                    eprintln!("  CSV: {}", estimate.describe());
                }
                let mut warned = estimate.bytes > CSV_WARN_BYTES;
                if warned && !a.quiet {
                    eprintln!(
                        "run: warning: the CSV will take {};{}",
                        estimate.describe(),
                        SMALLER_OUTPUT
                    );
                }
                let written = Rc::new(Cell::new(0u64));
                let inner: Box<dyn Write> = match &a.output {
                    Some(p) => Box::new(std::io::BufWriter::new(
                        std::fs::File::create(p)
                            .map_err(|e| format!("cannot create {}: {e}", p.display()))?,
                    )),
                    None => Box::new(std::io::BufWriter::new(std::io::stdout())),
                };
                let writer = CountingWriter {
                    inner,
                    count: written.clone(),
                };
                let mut sink = CsvSink::new(writer, vectors.clone(), "time")?;
                if a.verbose {
                    eprintln!(
                        "  .tran: TSTEP = {:e} s, TSTOP = {:e} s, TSTART = {:e} s, TMAX = {:e} s{}",
                        t.tstep,
                        t.tstop,
                        t.tstart,
                        t.max_step(),
                        if t.uic { ", UIC" } else { "" }
                    );
                }
                // A bar over simulated time 0..TSTOP, advanced in 1 % steps.
                let progress = Progress::new(100, "transient", a.quiet);
                let tstop = t.tstop;
                let result = transient(&mut sys, t, &mut |time, x| {
                    let pct = ((time / tstop) * 100.0).clamp(0.0, 100.0) as u64;
                    if pct > progress.position() {
                        progress.set_position(pct);
                    }
                    sink.push(time, x)?;
                    // Steps shorter than TMAX make more rows than estimated:
                    // say so once the CSV passes the limit.
                    if !warned && written.get() as f64 > CSV_WARN_BYTES && time > t.tstart {
                        warned = true;
                        if !a.quiet {
                            let end =
                                written.get() as f64 * (t.tstop - t.tstart) / (time - t.tstart);
                            eprintln!(
                                "run: warning: the CSV has passed {} at t = {time:e} s ({:.1} % of the run): about {} at TSTOP;{}",
                                format_bytes(CSV_WARN_BYTES),
                                100.0 * (time - t.tstart) / (t.tstop - t.tstart),
                                format_bytes(end),
                                SMALLER_OUTPUT
                            );
                        }
                    }
                    if let Some(r) = &mut raw {
                        r.push(time, x).map_err(SimError::Analysis)?;
                    }
                    if a.plot.is_some() {
                        kept.push(time, x, &vectors);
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
                progress.finish();
                sink.flush()?;
                if let Some(r) = raw {
                    r.finish()?;
                }
                if let Some(p) = &a.plot
                    && !kept.times.is_empty()
                {
                    match plot_rows(p, &title, &vectors, &kept) {
                        Ok(()) if !a.quiet => eprintln!("plot: wrote {}", p.display()),
                        Ok(()) => {}
                        Err(e) if result.is_ok() => return Err(e),
                        Err(e) => eprintln!("{e}"),
                    }
                }
                let stats = sys.stats;
                if !a.quiet {
                    eprintln!(
                        "transient: {n} unknowns, {} accepted / {} rejected steps, {} Newton iterations, {} LU factorisations, {:.3} s",
                        stats.accepted_steps,
                        stats.rejected_steps,
                        stats.newton_iterations,
                        stats.factorisations,
                        started.elapsed().as_secs_f64()
                    );
                }
                if !a.quiet
                    && let Ok(r) = &result
                {
                    const SHOWN: usize = 10;
                    for sw in r.switches.iter().take(SHOWN) {
                        eprintln!("transient: {}", sw.describe());
                    }
                    if r.switches.len() > SHOWN {
                        eprintln!(
                            "transient: … {} more switches to Gear-2 and back",
                            r.switches.len() - SHOWN
                        );
                    }
                }
                if let Err(e) = result {
                    let kept = match &a.output {
                        Some(p) => format!(
                            "; the {} points computed before it are in {}",
                            sink.rows(),
                            p.display()
                        ),
                        None => String::new(),
                    };
                    return Err(format!("{}: {e}{kept}", a.netlist.display()).into());
                }
            }
        }
    }
    Ok(())
}

/// How to write less than a large CSV.
const SMALLER_OUTPUT: &str = "\n  keep fewer vectors with .save, or write a binary raw file instead: -r FILE.raw --raw-format binary -o /dev/null (8 B per value)";

/// The size of a transient's CSV, estimated before the run: at least
/// ⌈(TSTOP − TSTART)/TMAX⌉ + 1 rows (every step is at most TMAX; error
/// control can take more, shorter steps), each of `columns` fields of
/// [`CSV_FIELD_BYTES`].
struct CsvEstimate {
    rows: f64,
    columns: usize,
    bytes: f64,
    tstop: f64,
    tmax: f64,
}

impl CsvEstimate {
    fn new(t: &TransientOptions, columns: usize) -> CsvEstimate {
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

    fn describe(&self) -> String {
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
struct Waveforms {
    times: Vec<f64>,
    columns: Vec<Vec<f64>>,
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
    fn bytes(&self) -> u64 {
        (self.times.len() * (self.columns.len() + 1) * 8) as u64
    }
}

/// Parses a byte count: a number with SPICE suffixes (`4g` = 4e9, `512meg`).
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    match resona::netlist::parse_number(s.trim()) {
        Some(v) if v >= 1.0 && v.is_finite() => Ok(v.min(u64::MAX as f64) as u64),
        _ => Err(format!(
            "--max-memory '{s}': expected a positive number of bytes, e.g. 4g (4e9 B) or 512meg"
        )),
    }
}

/// Refuses a transient whose plot would not fit in `limit` bytes: the run
/// takes at least ⌈(TSTOP − TSTART)/TMAX⌉ + 1 time points, each kept as
/// (vectors + 1) values of 8 B.
fn check_plot_memory(t: &TransientOptions, vectors: usize, limit: u64) -> Result<(), String> {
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

/// Plots the kept waveforms of `vectors` to `p`.
fn plot_rows(
    p: &std::path::Path,
    title: &str,
    vectors: &[OutputVector],
    kept: &Waveforms,
) -> Result<(), Box<dyn std::error::Error>> {
    let names: Vec<&str> = vectors.iter().map(|v| v.name.as_str()).collect();
    let series: Vec<(&str, &[f64])> = names
        .iter()
        .zip(&kept.columns)
        .map(|(n, c)| (*n, c.as_slice()))
        .collect();
    resona::plot::waveforms(
        p,
        title,
        &kept.times,
        &series,
        None,
        Some(resona::plot::table::vector_label(&names)),
        &resona::plot::PlotOptions::default(),
    )?;
    Ok(())
}
