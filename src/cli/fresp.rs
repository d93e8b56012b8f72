//! `resona fresp`: the nonlinear frequency response of a netlist.

use super::run::include_dirs;
use resona::analysis::System;
use resona::error::SimError;
use resona::fresp::{Direction, ResponsePoint, SweepOptions, parse_range, sweep_direction};
use resona::load::load_netlist;
use resona::output::{OutputVector, format_number, resolve_vectors};
use resona::progress::Progress;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Which sweeps to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Directions {
    /// Increasing frequency only.
    Up,
    /// Decreasing frequency only.
    Down,
    /// Both, in parallel.
    Both,
}

/// Arguments of `resona fresp`.
#[derive(clap::Args, Debug)]
pub struct FrespArgs {
    /// The netlist (its drive must be a SIN source).
    pub netlist: PathBuf,
    /// The driving SIN source, e.g. VDRV.
    #[arg(long)]
    pub source: String,
    /// Frequencies LO:HI:N, linearly spaced; rad/s unless --hz.
    #[arg(long, allow_hyphen_values = false)]
    pub omega: String,
    /// LO and HI are in Hz instead of rad/s.
    #[arg(long)]
    pub hz: bool,
    /// Probed vectors, comma separated, e.g. v(v1),v(v2).
    #[arg(long, value_delimiter = ',', required = true)]
    pub probe: Vec<String>,
    /// Sweep direction(s).
    #[arg(long, value_enum, default_value = "both")]
    pub direction: Directions,
    /// Output CSV (default: standard output).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Fixed trapezoidal steps per drive period.
    #[arg(long, default_value_t = 1000)]
    pub steps: usize,
    /// Periodicity tolerance of each steady state (relative).
    #[arg(long, default_value_t = 1e-9)]
    pub tol: f64,
    /// Directories searched for .include/.lib files.
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// Also plot the response (PNG or SVG by extension): up and down sweeps
    /// told apart, unstable points hollow, jumps drawn.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print nothing but errors on standard error (no progress bar, no summary).
    #[arg(short, long, conflicts_with = "verbose")]
    pub quiet: bool,
    /// Print one line per finished point (frequency, amplitudes, periods
    /// integrated, largest Floquet multiplier) instead of the progress bar.
    #[arg(short, long)]
    pub verbose: bool,
}

fn setup(a: &FrespArgs) -> Result<(System, Vec<OutputVector>), Box<dyn std::error::Error>> {
    let el = load_netlist(&a.netlist, &include_dirs(&a.include))?;
    let probes = resolve_vectors(&el.circuit, &a.probe)?;
    let source = a.source.to_ascii_lowercase();
    let dev = el
        .circuit
        .devices()
        .iter()
        .find(|d| d.name() == source)
        .ok_or_else(|| format!("{}: no source named '{}'", a.netlist.display(), a.source))?;
    if dev.frequency().is_none() {
        return Err(format!(
            "{}: '{}' is not a SIN source",
            a.netlist.display(),
            a.source
        )
        .into());
    }
    Ok((System::new(el.circuit, el.options)?, probes))
}

/// CSV header: `sweep,omega,freq_hz,A(<probe>)…,phase(<probe>)…,stable,periodic,floquet_max,periods`.
fn header(probes: &[OutputVector]) -> Vec<String> {
    let mut h: Vec<String> = vec!["sweep".into(), "omega".into(), "freq_hz".into()];
    h.extend(probes.iter().map(|p| format!("A({})", p.name)));
    h.extend(probes.iter().map(|p| format!("phase({})", p.name)));
    h.extend(["stable", "periodic", "floquet_max", "periods"].map(String::from));
    h
}

fn row(p: &ResponsePoint) -> Vec<String> {
    let mut r = vec![
        p.sweep.as_str().to_string(),
        format_number(p.omega),
        format_number(p.freq_hz()),
    ];
    r.extend(p.amplitudes.iter().map(|v| format_number(*v)));
    r.extend(p.phases.iter().map(|v| format_number(*v)));
    r.push(p.stable.to_string());
    r.push(p.periodic.to_string());
    r.push(format_number(p.max_multiplier));
    r.push(p.periods.to_string());
    r
}

pub fn run(a: &FrespArgs) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    if let Some(p) = &a.plot {
        resona::plot::Format::from_path(p)?;
    }
    let mut omegas = parse_range(&a.omega)?;
    if a.hz {
        omegas
            .iter_mut()
            .for_each(|w| *w *= 2.0 * std::f64::consts::PI);
    }
    let o = SweepOptions {
        source: a.source.to_ascii_lowercase(),
        omegas,
        steps: a.steps,
        tol: a.tol,
    };
    let dirs: Vec<Direction> = match a.direction {
        Directions::Up => vec![Direction::Up],
        Directions::Down => vec![Direction::Down],
        Directions::Both => vec![Direction::Up, Direction::Down],
    };
    // Finished points are appended to a journal as they come (durable), and
    // the final CSV is written in sweep order at the end.
    let (probes, journal) = {
        let (_, probes) = setup(a)?;
        let journal = match &a.output {
            Some(p) => {
                let jp = journal_path(p);
                let mut w = csv::Writer::from_path(&jp)
                    .map_err(|e| format!("cannot create {}: {e}", jp.display()))?;
                w.write_record(header(&probes))?;
                w.flush()?;
                Some(Mutex::new(w))
            }
            None => None,
        };
        (probes, journal)
    };
    // One bar over the points of every sweep; in verbose mode the per-point
    // lines replace it.
    let progress = Progress::new(
        (o.omegas.len() * dirs.len()) as u64,
        "fresp",
        a.quiet || a.verbose,
    );
    let run_dir = |d: Direction| -> Result<Vec<ResponsePoint>, String> {
        let (mut sys, probes) = setup(a).map_err(|e| e.to_string())?;
        sweep_direction(&mut sys, &probes, &o, d, &mut |p| {
            if let Some(j) = &journal {
                let mut w = j.lock().expect("journal lock");
                w.write_record(row(p))
                    .and_then(|_| Ok(w.flush()?))
                    .map_err(|e| SimError::Analysis(format!("cannot write the journal: {e}")))?;
            }
            progress.inc(1);
            if a.verbose {
                let amps: Vec<String> = p.amplitudes.iter().map(|v| format!("{v:.5e}")).collect();
                eprintln!(
                    "  {} ω = {:.6e} rad/s: A = [{}], {} periods, |μ|max = {:.4}, {}",
                    d.as_str(),
                    p.omega,
                    amps.join(", "),
                    p.periods,
                    p.max_multiplier,
                    match (p.periodic, p.stable) {
                        (false, _) => "not periodic",
                        (true, true) => "stable",
                        (true, false) => "unstable",
                    }
                );
            }
            Ok(())
        })
        .map_err(|e| format!("{} ({} sweep): {e}", a.netlist.display(), d.as_str()))
    };
    let results: Vec<Result<Vec<ResponsePoint>, String>> = if dirs.len() == 2 {
        let (u, d) = rayon::join(|| run_dir(Direction::Up), || run_dir(Direction::Down));
        vec![u, d]
    } else {
        vec![run_dir(dirs[0])]
    };
    progress.finish();
    let mut points = Vec::new();
    let mut errors = Vec::new();
    for r in results {
        match r {
            Ok(p) => points.extend(p),
            Err(e) => errors.push(e),
        }
    }
    let write_all = |w: &mut dyn Write| -> Result<(), Box<dyn std::error::Error>> {
        let mut c = csv::Writer::from_writer(w);
        c.write_record(header(&probes))?;
        for p in &points {
            c.write_record(row(p))?;
        }
        c.flush()?;
        Ok(())
    };
    match &a.output {
        Some(p) if errors.is_empty() => {
            let tmp = p.with_extension("csv.tmp");
            write_all(&mut std::fs::File::create(&tmp)?)?;
            std::fs::rename(&tmp, p)?;
            std::fs::remove_file(journal_path(p)).ok();
        }
        Some(_) => {}
        None => write_all(&mut std::io::stdout().lock())?,
    }
    if !a.quiet {
        eprintln!(
            "fresp: {} points in {:.2} s",
            points.len(),
            started.elapsed().as_secs_f64()
        );
        summarize(&points, &probes);
    }
    if let Some(path) = &a.plot {
        plot_response(path, &a.netlist, &points, &probes, a.hz)?;
    }
    if !errors.is_empty() {
        let kept = match &a.output {
            Some(p) => format!("; the finished points are in {}", journal_path(p).display()),
            None => String::new(),
        };
        return Err(format!("{}{kept}", errors.join("\n")).into());
    }
    Ok(())
}

/// The journal of finished points next to the output file.
pub fn journal_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".partial");
    PathBuf::from(s)
}

fn summarize(points: &[ResponsePoint], probes: &[OutputVector]) {
    for d in [Direction::Up, Direction::Down] {
        let mut pts: Vec<&ResponsePoint> = points.iter().filter(|p| p.sweep == d).collect();
        if pts.is_empty() {
            continue;
        }
        pts.sort_by(|a, b| a.omega.total_cmp(&b.omega));
        let not_periodic = pts.iter().filter(|p| !p.periodic).count();
        if not_periodic > 0 {
            eprintln!(
                "  {} sweep: {not_periodic} point(s) not periodic (quasi-periodic or chaotic)",
                d.as_str()
            );
        }
        for (k, probe) in probes.iter().enumerate() {
            let w: Vec<f64> = pts.iter().map(|p| p.omega).collect();
            let amp: Vec<f64> = pts
                .iter()
                .map(|p| {
                    if p.periodic {
                        p.amplitudes[k]
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            // Extrema refined by a parabola through the grid neighbours
            // (beyond the grid); points next to a jump are not extrema.
            let mut line = format!("  {} sweep, A({}):", d.as_str(), probe.name);
            for e in resona::response::find_extrema(&w, &amp) {
                let what = match e.kind {
                    resona::response::ExtremumKind::Max => "resonance",
                    resona::response::ExtremumKind::Min => "anti-resonance",
                };
                line.push_str(&format!(
                    " {what} {:.4e} V at ω = {:.5e} rad/s;",
                    e.value, e.omega
                ));
            }
            for j in resona::response::find_jumps(&w, &amp) {
                line.push_str(&format!(
                    " jump {:.4e} → {:.4e} V between ω = {:.5e} and {:.5e} rad/s;",
                    j.from, j.to, j.omega_from, j.omega_to
                ));
            }
            eprintln!("{line}");
        }
    }
}

/// Plots every probe's amplitude against frequency, one curve per sweep.
fn plot_response(
    path: &Path,
    netlist: &Path,
    points: &[ResponsePoint],
    probes: &[OutputVector],
    hz: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    use resona::plot::{
        Direction as PlotDirection, FreqAxis, PlotOptions, ResponseCurve, frequency_response,
    };
    let mut curves = Vec::new();
    for (k, probe) in probes.iter().enumerate() {
        for d in [Direction::Up, Direction::Down] {
            let pts: Vec<&ResponsePoint> = points.iter().filter(|p| p.sweep == d).collect();
            if pts.is_empty() {
                continue;
            }
            curves.push(ResponseCurve {
                label: format!("A({}) {}", probe.name, d.as_str()),
                direction: match d {
                    Direction::Up => PlotDirection::Up,
                    Direction::Down => PlotDirection::Down,
                },
                omega: pts
                    .iter()
                    .map(|p| if hz { p.freq_hz() } else { p.omega })
                    .collect(),
                amplitude: pts
                    .iter()
                    .map(|p| {
                        if p.periodic {
                            p.amplitudes[k]
                        } else {
                            f64::NAN
                        }
                    })
                    .collect(),
                stable: Some(pts.iter().map(|p| p.stable).collect()),
            });
        }
    }
    let axis = if hz { FreqAxis::Hz } else { FreqAxis::Omega };
    let title = format!("frequency response of {}", netlist.display());
    frequency_response(path, &title, &curves, axis, None, &PlotOptions::default())?;
    Ok(())
}
