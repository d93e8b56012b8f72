//! `resona fresp`: the nonlinear frequency response of a netlist.

use super::run::include_dirs;
use super::{Jobs, UnitTimeout, usage};
use rayon::prelude::*;
use resona::analysis::{HbSettings, System};
use resona::error::SimError;
use resona::fresp::{
    Direction, ResponsePoint, SegmentRun, SweepOptions, SweepUnit, parse_range, sweep_segment,
    sweep_units,
};
use resona::load::load_netlist;
use resona::output::{OutputVector, format_number, resolve_vectors};
use resona::progress::Progress;
use resona::shard::Shard;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

mod journal;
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
    /// Fixed trapezoidal steps per drive period (the largest step with
    /// --error-controlled-steps).
    #[arg(long, default_value_t = 1000)]
    pub steps: usize,
    /// Where shooting on --steps uniform steps does not converge, solve the
    /// point again on steps placed by truncation-error control (and fall
    /// back to error-controlled integration).
    #[arg(long)]
    pub error_controlled_steps: bool,
    /// Periodicity tolerance of each steady state (relative).
    #[arg(long, default_value_t = 1e-9)]
    pub tol: f64,
    /// Solve each point by harmonic balance (frequency domain) instead of
    /// shooting; stability still comes from a time-domain period map with
    /// --stability-steps steps.
    #[arg(long)]
    pub hb: bool,
    /// Harmonic balance: harmonics K to start from (doubled while the top
    /// harmonic exceeds --truncation of the largest amplitude).
    #[arg(long, default_value_t = 8)]
    pub harmonics: usize,
    /// Harmonic balance: the largest K.
    #[arg(long, default_value_t = 64)]
    pub max_harmonics: usize,
    /// Harmonic balance: the largest magnitude of harmonic K allowed,
    /// relative to the largest AC amplitude of a node voltage.
    #[arg(long, default_value_t = 1e-8)]
    pub truncation: f64,
    /// Harmonic balance: fixed steps per period of the linearised period map
    /// that gives the Floquet multipliers (0: none, floquet_max NaN).
    #[arg(long, default_value_t = 200)]
    pub stability_steps: usize,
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
    /// Compute only shard I of N (1-based): the work units u with
    /// u mod N = I − 1 (units are numbered direction-major, see --segments).
    #[arg(long, default_value = "1/1")]
    pub shard: Shard,
    /// Cut each sweep direction into K contiguous segments, each computed
    /// independently (unit d·K + s is segment s of direction d, up before down).
    #[arg(long, default_value_t = 1)]
    pub segments: usize,
    /// Warm-up points: a segment after the first starts from the operating
    /// point M grid points before its first point (computed, not written).
    #[arg(long, default_value_t = 3)]
    pub overlap: usize,
    /// Memory limit, bytes, for the sampled orbits held while solving, e.g. 4g
    /// (SPICE suffixes); overrides `.options maxmem` (default 2 GiB).
    #[arg(long = "max-memory", value_name = "BYTES")]
    pub max_memory: Option<String>,
    /// Continue an interrupted run from its journal (FILE.partial next to -o FILE).
    #[arg(long)]
    pub resume: bool,
    /// Print one line per finished point (frequency, amplitudes, periods
    /// integrated, largest Floquet multiplier) instead of the progress bar.
    #[arg(short, long)]
    pub verbose: bool,
    /// Time limit of each frequency point, seconds, or `none`: a point still
    /// running after it fails alone (its row kept, the `error` column saying
    /// timeout) and the sweep goes on from the last point that succeeded.
    #[arg(long, value_name = "SECONDS", default_value = super::DEFAULT_UNIT_TIMEOUT,
          value_parser = super::parse_unit_timeout)]
    pub unit_timeout: UnitTimeout,
    #[command(flatten)]
    pub jobs: Jobs,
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

/// CSV header: `sweep,omega,freq_hz,A(<probe>)…,phase(<probe>)…,stable,periodic,floquet_max,periods,error`.
fn header(probes: &[OutputVector]) -> Vec<String> {
    let mut h: Vec<String> = vec!["sweep".into(), "omega".into(), "freq_hz".into()];
    h.extend(probes.iter().map(|p| format!("A({})", p.name)));
    h.extend(probes.iter().map(|p| format!("phase({})", p.name)));
    h.extend(["stable", "periodic", "floquet_max", "periods", "error"].map(String::from));
    h
}

/// The `error` field of a failed point: one line, without the commas and
/// tabs that the journal's record format reserves.
fn error_field(e: &str) -> String {
    let line = e.replace(',', ";").replace(['\t', '\n', '\r'], " ");
    line.split_whitespace().collect::<Vec<_>>().join(" ")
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
    r.push(p.error.as_deref().map(error_field).unwrap_or_default());
    r
}

/// Sort rank of a sweep in the output: every up row before every down row.
fn direction_rank(d: Direction) -> usize {
    match d {
        Direction::Up => 0,
        Direction::Down => 1,
    }
}

/// One finished point: its place in the output and its CSV row.
struct Finished {
    /// (direction rank, sweep-order index): the output order.
    key: (usize, usize),
    point: ResponsePoint,
    row: Vec<String>,
}

pub fn run(a: &FrespArgs) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    if let Some(p) = &a.plot {
        resona::plot::Format::from_path(p).map_err(|e| usage(format!("--plot: {e}")))?;
    }
    if a.resume && a.output.is_none() {
        return Err(usage(
            "--resume needs -o FILE (the journal FILE.partial is next to it)",
        ));
    }
    let mut omegas = parse_range(&a.omega).map_err(|e| usage(format!("--omega: {e}")))?;
    if a.hz {
        omegas
            .iter_mut()
            .for_each(|w| *w *= 2.0 * std::f64::consts::PI);
    }
    let o = SweepOptions {
        source: a.source.to_ascii_lowercase(),
        omegas,
        steps: a.steps,
        error_controlled_steps: a.error_controlled_steps,
        tol: a.tol,
        harmonic_balance: a.hb.then_some(HbSettings {
            harmonics: a.harmonics,
            max_harmonics: a.max_harmonics,
            truncation: a.truncation,
            stability_steps: a.stability_steps,
        }),
    };
    if a.hb && (a.harmonics == 0 || a.max_harmonics < a.harmonics) {
        return Err(usage(format!(
            "--harmonics must be at least 1 and at most --max-harmonics (got {} and {})",
            a.harmonics, a.max_harmonics
        )));
    }
    if a.hb && a.stability_steps != 0 && a.stability_steps < 10 {
        return Err(usage(format!(
            "--stability-steps must be 0 or at least 10 (got {})",
            a.stability_steps
        )));
    }
    let dirs: Vec<Direction> = match a.direction {
        Directions::Up => vec![Direction::Up],
        Directions::Down => vec![Direction::Down],
        Directions::Both => vec![Direction::Up, Direction::Down],
    };
    let units = sweep_units(o.omegas.len(), &dirs, a.segments, a.overlap).map_err(usage)?;
    let mine: Vec<SweepUnit> = units
        .into_iter()
        .filter(|u| a.shard.owns(u.number))
        .collect();
    let (sys, probes) = setup(a)?;
    // Each unit in flight keeps one period of every unknown (steps + 1
    // samples); refuse a grid of steps that cannot fit.
    let limit = match &a.max_memory {
        Some(m) => super::run::parse_bytes(m).map_err(usage)?,
        None => sys.options.max_memory,
    };
    let in_flight = rayon::current_num_threads().min(mine.len()).max(1);
    let bytes = in_flight as f64 * (a.steps as f64 + 1.0) * (sys.size() as f64 + 1.0) * 8.0;
    if bytes > limit as f64 {
        return Err(format!(
            "--steps {}: {in_flight} periodic orbit(s) of {} steps × ({} unknowns + ground) × 8 B = {} would be held in memory, more than the limit of {}; use fewer --steps or raise the limit with .options maxmem / --max-memory",
            a.steps,
            a.steps,
            sys.size(),
            resona::analysis::format_bytes(bytes),
            resona::analysis::format_bytes(limit as f64)
        )
        .into());
    }
    drop(sys);
    // The journal belongs to the content of every file read and to this
    // version of resona.
    let deck = resona::netlist::parse_file(
        &a.netlist,
        &resona::netlist::ParseOptions {
            include_dirs: include_dirs(&a.include),
        },
    )?;
    let identity = journal::RunIdentity {
        netlist_hash: deck.input_hash(),
        options: run_options(a, &o, &probes),
    };
    drop(deck);
    // Finished points are appended to a journal as they come (durable), and
    // the final CSV is written in the documented order at the end.
    let mut resumed: Vec<journal::Entry> = Vec::new();
    let journal = match &a.output {
        Some(p) => {
            let jp = journal_path(p);
            let j = if a.resume && jp.exists() {
                let (j, entries) = journal::Journal::resume(&jp, &identity)?;
                resumed = entries;
                j
            } else {
                if a.resume && !a.quiet {
                    eprintln!(
                        "fresp: no journal {} to resume; starting from the beginning",
                        jp.display()
                    );
                }
                journal::Journal::create(&jp, &identity)?
            };
            Some(Mutex::new(j))
        }
        None => None,
    };
    // Where each unit starts: after its last journaled point, or at its warm-up.
    let mut plans = Vec::new();
    let mut done: Vec<Finished> = Vec::new();
    for u in &mine {
        let mut entries: Vec<&journal::Entry> =
            resumed.iter().filter(|e| e.unit == u.number).collect();
        entries.sort_by_key(|e| e.index);
        for (k, e) in entries.iter().enumerate() {
            if e.index != u.points.start + k {
                return Err(format!(
                    "journal {}: unit {} has point {} where point {} was expected; the journal is corrupt, delete it to start over",
                    journal_path(a.output.as_deref().unwrap_or(Path::new(""))).display(),
                    u.number,
                    e.index,
                    u.points.start + k
                )
                .into());
            }
            let point = parse_row(&e.row, u.direction, probes.len()).map_err(|m| {
                format!(
                    "journal {}: unit {} point {}: {m}",
                    journal_path(a.output.as_deref().unwrap_or(Path::new(""))).display(),
                    u.number,
                    e.index
                )
            })?;
            done.push(Finished {
                key: (direction_rank(u.direction), e.index),
                point,
                row: e.row.clone(),
            });
        }
        let run = match entries.last() {
            Some(last) if last.index + 1 >= u.points.end => continue,
            Some(last) => SegmentRun {
                direction: u.direction,
                compute: last.index + 1..u.points.end,
                deliver_from: last.index + 1,
                guess: last.start.clone(),
                point_limit: a.unit_timeout.limit("point"),
            },
            None => SegmentRun {
                direction: u.direction,
                compute: u.warmup_from..u.points.end,
                deliver_from: u.points.start,
                guess: None,
                point_limit: a.unit_timeout.limit("point"),
            },
        };
        plans.push((u.clone(), run));
    }
    let remaining: usize = plans
        .iter()
        .map(|(_, r)| r.compute.end - r.deliver_from)
        .sum();
    if !done.is_empty() && !a.quiet {
        eprintln!(
            "fresp: resuming with {} finished point(s), {remaining} to go",
            done.len()
        );
    }
    // One bar over the points still to compute; in verbose mode the
    // per-point lines replace it.
    let progress = Progress::new(remaining as u64, "fresp", a.quiet || a.verbose);
    let run_unit = |(u, plan): &(SweepUnit, SegmentRun)| -> Result<Vec<Finished>, String> {
        let label = || {
            if a.segments > 1 {
                format!(
                    "{} ({} sweep, segment {})",
                    a.netlist.display(),
                    u.direction.as_str(),
                    u.segment
                )
            } else {
                format!("{} ({} sweep)", a.netlist.display(), u.direction.as_str())
            }
        };
        let (mut sys, probes) = setup(a).map_err(|e| format!("{}: {e}", label()))?;
        let mut out = Vec::new();
        sweep_segment(&mut sys, &probes, &o, plan, &mut |index, p, next| {
            let r = row(p);
            if let Some(j) = &journal {
                j.lock()
                    .expect("journal lock")
                    .append(&journal::Entry {
                        unit: u.number,
                        index,
                        row: r.clone(),
                        start: next.cloned(),
                    })
                    .map_err(SimError::Analysis)?;
            }
            progress.inc(1);
            // Printed as each point finishes (two sweeps in parallel each
            // print their own), above the bar.
            if !a.quiet {
                for w in &p.warnings {
                    progress.println(format!(
                        "fresp: warning: {} ({} sweep) {w}",
                        a.netlist.display(),
                        u.direction.as_str()
                    ));
                }
            }
            if let (true, Some(e)) = (a.verbose, &p.error) {
                eprintln!(
                    "  {} ω = {:.6e} rad/s: failed: {e}",
                    u.direction.as_str(),
                    p.omega
                );
            } else if a.verbose {
                let amps: Vec<String> = p.amplitudes.iter().map(|v| format!("{v:.5e}")).collect();
                eprintln!(
                    "  {} ω = {:.6e} rad/s: A = [{}], {} periods, |μ|max = {:.4}, {}",
                    u.direction.as_str(),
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
            out.push(Finished {
                key: (direction_rank(u.direction), index),
                point: p.clone(),
                row: r,
            });
            Ok(())
        })
        .map_err(|e| format!("{}: {e}", label()))?;
        Ok(out)
    };
    let results: Vec<Result<Vec<Finished>, String>> = plans.par_iter().map(run_unit).collect();
    progress.finish();
    let mut errors = Vec::new();
    for r in results {
        match r {
            Ok(p) => done.extend(p),
            Err(e) => errors.push(e),
        }
    }
    done.sort_by_key(|f| f.key);
    let write_all = |w: &mut dyn Write| -> Result<(), Box<dyn std::error::Error>> {
        let mut c = csv::Writer::from_writer(w);
        c.write_record(header(&probes))?;
        for f in &done {
            c.write_record(&f.row)?;
        }
        c.flush()?;
        Ok(())
    };
    let failed: Vec<String> = done
        .iter()
        .filter_map(|f| {
            let p = &f.point;
            p.error
                .as_ref()
                .map(|e| format!("  {} sweep: {e}", p.sweep.as_str()))
        })
        .collect();
    match &a.output {
        Some(p) if errors.is_empty() => {
            let mut tmp = p.as_os_str().to_owned();
            tmp.push(".tmp");
            let tmp = PathBuf::from(tmp);
            {
                let mut f = std::fs::File::create(&tmp)
                    .map_err(|e| format!("cannot create {}: {e}", tmp.display()))?;
                write_all(&mut f)?;
                f.sync_all()?;
            }
            resona::output::replace_file(&tmp, p)
                .map_err(|e| format!("cannot rename {} to {}: {e}", tmp.display(), p.display()))?;
            drop(journal);
            std::fs::remove_file(journal_path(p)).ok();
        }
        Some(_) => {}
        None => write_all(&mut std::io::stdout().lock())?,
    }
    let points: Vec<ResponsePoint> = done.into_iter().map(|f| f.point).collect();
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
            Some(p) => format!(
                "; the finished points are in {} (rerun with --resume to continue)",
                journal_path(p).display()
            ),
            None => String::new(),
        };
        return Err(format!("{}{kept}", errors.join("\n")).into());
    }
    if !failed.is_empty() {
        return Err(format!(
            "fresp: {} point(s) failed (their rows hold the error):\n{}",
            failed.len(),
            failed.join("\n")
        )
        .into());
    }
    Ok(())
}

/// Everything that decides the rows of a run, as one line: a journal
/// written under other settings cannot be resumed.
fn run_options(a: &FrespArgs, o: &SweepOptions, probes: &[OutputVector]) -> String {
    let grid: Vec<String> = o
        .omegas
        .iter()
        .map(|w| format!("{:016x}", w.to_bits()))
        .collect();
    let names: Vec<&str> = probes.iter().map(|p| p.name.as_str()).collect();
    let line = format!(
        "source={} omega={} points={} grid={} direction={} steps={} step_grid={} tol={:?} probes={} segments={} overlap={} shard={}",
        o.source,
        a.omega.trim(),
        o.omegas.len(),
        journal::hash_hex(grid.join(",").as_bytes()),
        match a.direction {
            Directions::Up => "up",
            Directions::Down => "down",
            Directions::Both => "both",
        },
        o.steps,
        if o.error_controlled_steps {
            "error-controlled"
        } else {
            "uniform"
        },
        o.tol,
        names.join(";"),
        a.segments,
        a.overlap,
        a.shard
    );
    match &o.harmonic_balance {
        None => line,
        Some(h) => format!(
            "{line} hb harmonics={} max_harmonics={} truncation={:?} stability_steps={}",
            h.harmonics, h.max_harmonics, h.truncation, h.stability_steps
        ),
    }
}

/// Reads a CSV row written by [`row`] back into a point.
fn parse_row(r: &[String], sweep: Direction, n: usize) -> Result<ResponsePoint, String> {
    if r.len() != 3 + 2 * n + 5 {
        return Err(format!(
            "expected {} fields, found {}",
            3 + 2 * n + 5,
            r.len()
        ));
    }
    if r[0] != sweep.as_str() {
        return Err(format!(
            "sweep '{}' where '{}' was expected",
            r[0],
            sweep.as_str()
        ));
    }
    let num = |s: &str| {
        s.parse::<f64>()
            .map_err(|_| format!("'{s}' is not a number"))
    };
    let flag = |s: &str| {
        s.parse::<bool>()
            .map_err(|_| format!("'{s}' is not true/false"))
    };
    Ok(ResponsePoint {
        sweep,
        omega: num(&r[1])?,
        amplitudes: r[3..3 + n]
            .iter()
            .map(|s| num(s))
            .collect::<Result<_, _>>()?,
        phases: r[3 + n..3 + 2 * n]
            .iter()
            .map(|s| num(s))
            .collect::<Result<_, _>>()?,
        stable: flag(&r[3 + 2 * n])?,
        periodic: flag(&r[4 + 2 * n])?,
        max_multiplier: num(&r[5 + 2 * n])?,
        periods: r[6 + 2 * n]
            .parse()
            .map_err(|_| format!("'{}' is not a period count", r[6 + 2 * n]))?,
        error: Some(r[7 + 2 * n].clone()).filter(|e| !e.is_empty()),
        // Printed when the point was computed; the journal keeps rows only.
        warnings: Vec::new(),
    })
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
        let failed = pts.iter().filter(|p| p.error.is_some()).count();
        if failed > 0 {
            eprintln!("  {} sweep: {failed} point(s) failed", d.as_str());
        }
        let not_periodic = pts
            .iter()
            .filter(|p| !p.periodic && p.error.is_none())
            .count();
        let unknown: Vec<String> = pts
            .iter()
            .filter(|p| !p.warnings.is_empty())
            .map(|p| format!("{:.6e}", p.omega))
            .collect();
        if !unknown.is_empty() {
            eprintln!(
                "  {} sweep: {} periodic point(s) with unknown Floquet multipliers (floquet_max = NaN; warnings above), at ω = {} rad/s",
                d.as_str(),
                unknown.len(),
                unknown.join(", ")
            );
        }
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
                non_periodic: Some(
                    pts.iter()
                        .map(|p| !p.periodic && p.error.is_none())
                        .collect(),
                ),
            });
        }
    }
    let axis = if hz { FreqAxis::Hz } else { FreqAxis::Omega };
    let title = format!("frequency response of {}", netlist.display());
    frequency_response(path, &title, &curves, axis, None, &PlotOptions::default())?;
    Ok(())
}
