//! `resona run`: operating point and transient of a netlist.

use resona::analysis::{System, operating_point, transient};
use resona::elaborate::AnalysisRequest;
use resona::load::load_netlist;
use resona::output::{CsvSink, OutputVector, resolve_vectors, write_raw};
use resona::progress::Progress;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `resona run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The netlist to run.
    pub netlist: PathBuf,
    /// Write the transient waveforms as CSV here (default: standard output).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Also write a SPICE raw file (ASCII) here.
    #[arg(short = 'r', long = "raw")]
    pub raw: Option<PathBuf>,
    /// Directories searched for .include/.lib files (after the netlist's own).
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// After the transient, plot the saved vectors against time (.png or .svg).
    #[arg(long = "plot", value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Print nothing but errors on standard error (no progress bar, no summary).
    #[arg(short, long, conflicts_with = "verbose")]
    pub quiet: bool,
    /// Print extra detail: the analyses, their settings and the saved vectors.
    #[arg(short, long)]
    pub verbose: bool,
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
        resona::plot::Format::from_path(p)?;
    }
    let el = load_netlist(&a.netlist, &include_dirs(&a.include))?;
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
    let mut sys = System::new(el.circuit, el.options)?;
    let n = sys.size();
    if a.verbose {
        eprintln!("{}: \"{title}\", {n} unknowns", a.netlist.display());
        let names: Vec<&str> = vectors.iter().map(|v| v.name.as_str()).collect();
        eprintln!("  saved vectors: {}", names.join(", "));
    }
    for an in &analyses {
        match an {
            AnalysisRequest::Op => {
                let op = operating_point(&mut sys, None)?;
                let mut out = std::io::stdout().lock();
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
                let mut raw_rows: Vec<(f64, Vec<f64>)> = Vec::new();
                let want_raw = a.raw.is_some() || a.plot.is_some();
                let writer: Box<dyn Write> = match &a.output {
                    Some(p) => Box::new(std::io::BufWriter::new(
                        std::fs::File::create(p)
                            .map_err(|e| format!("cannot create {}: {e}", p.display()))?,
                    )),
                    None => Box::new(std::io::BufWriter::new(std::io::stdout())),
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
                    if want_raw {
                        raw_rows.push((time, vectors.iter().map(|v| v.value(x)).collect()));
                    }
                    Ok(())
                });
                progress.finish();
                sink.flush()?;
                if let Some(p) = &a.raw {
                    write_raw_file(p, &title, &vectors, &raw_rows)?;
                }
                if let Some(p) = &a.plot
                    && !raw_rows.is_empty()
                {
                    match plot_rows(p, &title, &vectors, &raw_rows) {
                        Ok(()) if !a.quiet => eprintln!("plot: wrote {}", p.display()),
                        Ok(()) => {}
                        Err(e) if result.is_ok() => return Err(e),
                        Err(e) => eprintln!("{e}"),
                    }
                }
                let stats = sys.stats;
                if !a.quiet {
                    eprintln!(
                        "transient: {n} unknowns, {} accepted / {} rejected steps, {} Newton iterations, {:.3} s",
                        stats.accepted_steps,
                        stats.rejected_steps,
                        stats.newton_iterations,
                        started.elapsed().as_secs_f64()
                    );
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

/// Plots the transient `rows` (time, values) of `vectors` to `p`.
fn plot_rows(
    p: &std::path::Path,
    title: &str,
    vectors: &[OutputVector],
    rows: &[(f64, Vec<f64>)],
) -> Result<(), Box<dyn std::error::Error>> {
    let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let columns: Vec<Vec<f64>> = (0..vectors.len())
        .map(|k| rows.iter().map(|r| r.1[k]).collect())
        .collect();
    let names: Vec<&str> = vectors.iter().map(|v| v.name.as_str()).collect();
    let series: Vec<(&str, &[f64])> = names
        .iter()
        .zip(&columns)
        .map(|(n, c)| (*n, c.as_slice()))
        .collect();
    resona::plot::waveforms(
        p,
        title,
        &times,
        &series,
        None,
        Some(resona::plot::table::vector_label(&names)),
        &resona::plot::PlotOptions::default(),
    )?;
    Ok(())
}

fn write_raw_file(
    p: &PathBuf,
    title: &str,
    vectors: &[OutputVector],
    rows: &[(f64, Vec<f64>)],
) -> Result<(), Box<dyn std::error::Error>> {
    let f = std::fs::File::create(p).map_err(|e| format!("cannot create {}: {e}", p.display()))?;
    let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let values: Vec<Vec<f64>> = rows.iter().map(|r| r.1.clone()).collect();
    write_raw(
        std::io::BufWriter::new(f),
        title,
        "Transient Analysis",
        vectors,
        &times,
        &values,
    )?;
    Ok(())
}
