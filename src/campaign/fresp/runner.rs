//! A frequency-response campaign as `resona fresp` runs it: the work units of a shard, each
//! point journaled as it finishes, an interrupted run resumed from its journal, and the CSV
//! written in the documented order at the end.

use super::{
    Direction, ResponsePoint, SegmentRun, SweepOptions, SweepUnit, sweep_segment, sweep_units,
};
use crate::analysis::{Cancel, HbSettings, System, TimeLimit};
use crate::campaign::journal::{
    SweepIdentity, SweepJournal, SweepRecord, hash_hex, journal_path, write_output,
};
use crate::campaign::shard::Shard;
use crate::campaign::sweep::{Directions, LinearGrid};
use crate::error::SimError;
use crate::output::{OutputVector, format_number, resolve_vectors};
use crate::run::{RunError, include_dirs};
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

/// What a frequency-response campaign computes and where it writes: everything `resona fresp`
/// is given but how it reports.
#[derive(Clone, Debug, PartialEq)]
pub struct FrespSpec {
    /// The netlist (its drive must be a SIN source).
    pub netlist: PathBuf,
    /// Directories searched for `.include`/`.lib` files (`-I`; see [`include_dirs`]).
    pub include: Vec<PathBuf>,
    /// The driving SIN source, as named in the netlist (any case).
    pub source: String,
    /// The frequencies `LO:HI:N`, rad/s (Hz with `hz`).
    pub omega: LinearGrid,
    /// `omega` is in Hz.
    pub hz: bool,
    /// The probed vectors, e.g. `v(v1)`.
    pub probes: Vec<String>,
    /// Which sweeps.
    pub directions: Directions,
    /// Fixed trapezoidal steps per drive period.
    pub steps: usize,
    /// Retry on steps placed by truncation-error control where uniform steps fail.
    pub error_controlled_steps: bool,
    /// Periodicity tolerance (relative).
    pub tol: f64,
    /// Solve each point by harmonic balance instead of shooting.
    pub hb: Option<HbSettings>,
    /// The shard computed.
    pub shard: Shard,
    /// Segments per sweep direction (work units).
    pub segments: usize,
    /// Warm-up points of a segment after the first.
    pub overlap: usize,
    /// Memory limit for the orbits held while solving, bytes (`None`: `.options maxmem`).
    pub max_memory: Option<u64>,
    /// Time limit of each point (`None`: none).
    pub unit_timeout: Option<Duration>,
    /// The CSV written at the end (`None`: nowhere, the rows are only returned); its
    /// journal is `FILE.partial`.
    pub output: Option<PathBuf>,
    /// Continue from the journal of an interrupted run.
    pub resume: bool,
    /// Top-level `.param` values to use instead of the deck's (`--param NAME=VALUE`; see
    /// [`crate::run::param_overrides`]).
    pub params: Vec<(String, f64)>,
    /// Stops every point being computed when it fires (their units fail with
    /// "interrupted: cancelled"; finished points stay in the journal).
    pub cancel: Cancel,
}

impl FrespSpec {
    /// A campaign of `netlist` with the command line's defaults: both sweeps, 1000 steps per
    /// period, tolerance 1e-9, shooting, one segment (overlap 3), the whole campaign, no time
    /// limit, no output file.
    pub fn new(netlist: PathBuf, source: &str, omega: LinearGrid, probes: Vec<String>) -> Self {
        FrespSpec {
            netlist,
            include: Vec::new(),
            source: source.to_string(),
            omega,
            hz: false,
            probes,
            directions: Directions::Both,
            steps: 1000,
            error_controlled_steps: false,
            tol: 1e-9,
            hb: None,
            shard: Shard::WHOLE,
            segments: 1,
            overlap: 3,
            max_memory: None,
            unit_timeout: None,
            output: None,
            resume: false,
            params: Vec::new(),
            cancel: Cancel::new(),
        }
    }

    /// The drive frequencies, rad/s, increasing.
    pub fn omegas(&self) -> Vec<f64> {
        let mut w = self.omega.values();
        if self.hz {
            w.iter_mut().for_each(|w| *w *= 2.0 * std::f64::consts::PI);
        }
        w
    }

    /// Work units in all (sweeps × segments).
    pub fn units(&self) -> usize {
        self.directions.list().len() * self.segments
    }

    /// Rows of the whole campaign's CSV (frequencies × sweeps).
    pub fn rows(&self) -> usize {
        self.omega.n * self.directions.list().len()
    }

    fn sweep_options(&self) -> SweepOptions {
        SweepOptions {
            source: self.source.to_ascii_lowercase(),
            omegas: self.omegas(),
            steps: self.steps,
            error_controlled_steps: self.error_controlled_steps,
            tol: self.tol,
            harmonic_balance: self.hb.clone(),
        }
    }

    fn point_limit(&self) -> Option<TimeLimit> {
        self.unit_timeout.map(|limit| TimeLimit {
            limit,
            reason: format!(
                "timeout: the point exceeded --unit-timeout of {} s",
                limit.as_secs_f64()
            ),
        })
    }

    /// Checks the settings that do not go together.
    fn check(&self) -> Result<(), RunError> {
        if let Some(h) = &self.hb {
            if h.harmonics == 0 || h.max_harmonics < h.harmonics {
                return Err(RunError::Usage(format!(
                    "--harmonics must be at least 1 and at most --max-harmonics (got {} and {})",
                    h.harmonics, h.max_harmonics
                )));
            }
            if h.stability_steps != 0 && h.stability_steps < 10 {
                return Err(RunError::Usage(format!(
                    "--stability-steps must be 0 or at least 10 (got {})",
                    h.stability_steps
                )));
            }
        }
        if self.resume && self.output.is_none() {
            return Err(RunError::Usage(
                "--resume needs -o FILE (the journal FILE.partial is next to it)".into(),
            ));
        }
        Ok(())
    }

    /// Everything that decides the rows, as one line: a journal written under other settings
    /// cannot be resumed.
    fn identity_options(&self, o: &SweepOptions, probes: &[OutputVector]) -> String {
        let grid: Vec<String> = o
            .omegas
            .iter()
            .map(|w| format!("{:016x}", w.to_bits()))
            .collect();
        let names: Vec<&str> = probes.iter().map(|p| p.name.as_str()).collect();
        let line = format!(
            "source={} omega={} points={} grid={} direction={} steps={} step_grid={} tol={:?} probes={} segments={} overlap={} shard={}",
            o.source,
            self.omega.text.trim(),
            o.omegas.len(),
            hash_hex(grid.join(",").as_bytes()),
            self.directions.as_str(),
            o.steps,
            if o.error_controlled_steps {
                "error-controlled"
            } else {
                "uniform"
            },
            o.tol,
            names.join(";"),
            self.segments,
            self.overlap,
            self.shard
        );
        let line = if self.params.is_empty() {
            line
        } else {
            let p: Vec<String> = (self.params.iter())
                .map(|(n, v)| format!("{n}={:016x}", v.to_bits()))
                .collect();
            format!("{line} params={}", p.join(","))
        };
        match &o.harmonic_balance {
            None => line,
            Some(h) => format!(
                "{line} hb harmonics={} max_harmonics={} truncation={:?} stability_steps={}",
                h.harmonics, h.max_harmonics, h.truncation, h.stability_steps
            ),
        }
    }

    /// Loads the netlist, binds it, resolves the probes and checks the source.
    fn setup(&self) -> Result<(System, Vec<OutputVector>), RunError> {
        let parse = crate::netlist::ParseOptions {
            include_dirs: include_dirs(&self.include),
        };
        let deck = crate::netlist::parse_file(&self.netlist, &parse)
            .map_err(crate::elaborate::load::with_source_line)?;
        let eo = crate::run::param_overrides(&deck, &self.params)?;
        let el = crate::elaborate::elaborate_with(&deck, &eo)
            .map_err(crate::elaborate::load::with_source_line)?;
        let probes = resolve_vectors(&el.circuit, &self.probes)?;
        let source = self.source.to_ascii_lowercase();
        let dev = el
            .circuit
            .devices()
            .iter()
            .find(|d| d.name() == source)
            .ok_or_else(|| {
                format!(
                    "{}: no source named '{}'",
                    self.netlist.display(),
                    self.source
                )
            })?;
        if dev.frequency().is_none() {
            return Err(format!(
                "{}: '{}' is not a SIN source",
                self.netlist.display(),
                self.source
            )
            .into());
        }
        Ok((System::new(el.circuit, el.options)?, probes))
    }
}

/// What a running campaign reports. Points finish on several threads at once, so the
/// methods take `&self`; each does nothing by default.
pub trait FrespObserver: Sync {
    /// There is no journal to resume at `journal`: the run starts from the beginning.
    fn no_journal(&self, _journal: &Path) {}
    /// The points are about to be computed: `resumed` were read from the journal,
    /// `remaining` are still to compute.
    fn started(&self, _resumed: usize, _remaining: usize) {}
    /// A point of `unit` has finished (journaled, when there is a journal).
    fn point(&self, _unit: &SweepUnit, _point: &ResponsePoint) {}
}

impl FrespObserver for () {}

/// What a campaign computed.
#[derive(Clone, Debug, PartialEq)]
pub struct FrespOutcome {
    /// The CSV header: `sweep,omega,freq_hz,A(<probe>)…,phase(<probe>)…,stable,periodic,
    /// floquet_max,periods,error`.
    pub header: Vec<String>,
    /// The probed vectors' names.
    pub probes: Vec<String>,
    /// The finished points in output order (up sweep by increasing ω, then down by
    /// decreasing ω), with their CSV rows; resumed ones included.
    pub points: Vec<(ResponsePoint, Vec<String>)>,
    /// Points read back from the journal.
    pub resumed: usize,
    /// Work units that stopped on an error (each naming the netlist, sweep and segment). When
    /// there are any, the output file is not written and the journal keeps the finished
    /// points for `--resume`.
    pub unit_errors: Vec<String>,
    /// The output file written (when one was asked for and no unit stopped).
    pub written: Option<PathBuf>,
}

impl FrespOutcome {
    /// Writes the CSV (header and rows) to `w`.
    pub fn write_csv(&self, w: &mut dyn Write) -> Result<(), RunError> {
        let mut c = csv::Writer::from_writer(w);
        let io = |e: csv::Error| RunError::Failed(format!("cannot write the CSV: {e}"));
        c.write_record(&self.header).map_err(io)?;
        for (_, row) in &self.points {
            c.write_record(row).map_err(io)?;
        }
        c.flush()
            .map_err(|e| RunError::Failed(format!("cannot write the CSV: {e}")))?;
        Ok(())
    }

    /// The finished points alone, in output order.
    pub fn response(&self) -> Vec<ResponsePoint> {
        self.points.iter().map(|(p, _)| p.clone()).collect()
    }

    /// Points that failed (their rows hold the error), one line each: `  up sweep: …`.
    pub fn failed(&self) -> Vec<String> {
        self.points
            .iter()
            .filter_map(|(p, _)| {
                p.error
                    .as_ref()
                    .map(|e| format!("  {} sweep: {e}", p.sweep.as_str()))
            })
            .collect()
    }

    /// Why the campaign did not fully succeed, as the command line reports it: units that
    /// stopped (with where their finished points are), else points that failed; `None` when
    /// every point finished.
    pub fn error(&self, output: Option<&Path>) -> Option<String> {
        if !self.unit_errors.is_empty() {
            let kept = match output {
                Some(p) => format!(
                    "; the finished points are in {} (rerun with --resume to continue)",
                    journal_path(p).display()
                ),
                None => String::new(),
            };
            return Some(format!("{}{kept}", self.unit_errors.join("\n")));
        }
        let failed = self.failed();
        if !failed.is_empty() {
            return Some(format!(
                "fresp: {} point(s) failed (their rows hold the error):\n{}",
                failed.len(),
                failed.join("\n")
            ));
        }
        None
    }

    /// The summary of each sweep, one line each: failed and non-periodic points, points with
    /// unknown multipliers, and each probe's resonances, anti-resonances and jumps.
    pub fn summary(&self) -> Vec<String> {
        let mut lines = Vec::new();
        for d in [Direction::Up, Direction::Down] {
            let mut pts: Vec<&ResponsePoint> = self
                .points
                .iter()
                .map(|(p, _)| p)
                .filter(|p| p.sweep == d)
                .collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by(|a, b| a.omega.total_cmp(&b.omega));
            let failed = pts.iter().filter(|p| p.error.is_some()).count();
            if failed > 0 {
                lines.push(format!("  {} sweep: {failed} point(s) failed", d.as_str()));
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
                lines.push(format!(
                    "  {} sweep: {} periodic point(s) with unknown Floquet multipliers (floquet_max = NaN; warnings above), at ω = {} rad/s",
                    d.as_str(),
                    unknown.len(),
                    unknown.join(", ")
                ));
            }
            if not_periodic > 0 {
                lines.push(format!(
                    "  {} sweep: {not_periodic} point(s) not periodic (quasi-periodic or chaotic)",
                    d.as_str()
                ));
            }
            for (k, probe) in self.probes.iter().enumerate() {
                let w: Vec<f64> = pts.iter().map(|p| p.omega).collect();
                let amp: Vec<f64> = pts.iter().map(|p| amplitude(p, k)).collect();
                // Extrema refined by a parabola through the grid neighbours (beyond the
                // grid); points next to a jump are not extrema.
                let mut line = format!("  {} sweep, A({probe}):", d.as_str());
                for e in crate::signal::response::find_extrema(&w, &amp) {
                    let what = match e.kind {
                        crate::signal::response::ExtremumKind::Max => "resonance",
                        crate::signal::response::ExtremumKind::Min => "anti-resonance",
                    };
                    line.push_str(&format!(
                        " {what} {:.4e} V at ω = {:.5e} rad/s;",
                        e.value, e.omega
                    ));
                }
                for j in crate::signal::response::find_jumps(&w, &amp) {
                    line.push_str(&format!(
                        " jump {:.4e} → {:.4e} V between ω = {:.5e} and {:.5e} rad/s;",
                        j.from, j.to, j.omega_from, j.omega_to
                    ));
                }
                lines.push(line);
            }
        }
        lines
    }

    /// Plots every probe's amplitude against frequency (Hz with `hz`, else rad/s), one curve
    /// per sweep, to `path` (`.png` or `.svg`).
    pub fn plot(&self, path: &Path, title: &str, hz: bool) -> Result<(), RunError> {
        use crate::plot::{FreqAxis, PlotOptions, ResponseCurve, frequency_response};
        let mut curves = Vec::new();
        for (k, probe) in self.probes.iter().enumerate() {
            for d in [Direction::Up, Direction::Down] {
                let pts: Vec<&ResponsePoint> = self
                    .points
                    .iter()
                    .map(|(p, _)| p)
                    .filter(|p| p.sweep == d)
                    .collect();
                if pts.is_empty() {
                    continue;
                }
                curves.push(ResponseCurve {
                    label: format!("A({probe}) {}", d.as_str()),
                    direction: Some(d),
                    omega: pts
                        .iter()
                        .map(|p| if hz { p.freq_hz() } else { p.omega })
                        .collect(),
                    amplitude: pts.iter().map(|p| amplitude(p, k)).collect(),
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
        frequency_response(path, title, &curves, axis, None, &PlotOptions::default())
            .map_err(|e| RunError::Failed(e.to_string()))
    }
}

/// Probe `k`'s amplitude at a periodic point, NaN elsewhere.
fn amplitude(p: &ResponsePoint, k: usize) -> f64 {
    if p.periodic {
        p.amplitudes[k]
    } else {
        f64::NAN
    }
}

/// CSV header: `sweep,omega,freq_hz,A(<probe>)…,phase(<probe>)…,stable,periodic,floquet_max,periods,error`.
pub fn header(probes: &[String]) -> Vec<String> {
    let mut h: Vec<String> = vec!["sweep".into(), "omega".into(), "freq_hz".into()];
    h.extend(probes.iter().map(|p| format!("A({p})")));
    h.extend(probes.iter().map(|p| format!("phase({p})")));
    h.extend(["stable", "periodic", "floquet_max", "periods", "error"].map(String::from));
    h
}

/// The `error` field of a failed point: one line, without the commas and
/// tabs that the journal's record format reserves.
fn error_field(e: &str) -> String {
    let line = e.replace(',', ";").replace(['\t', '\n', '\r'], " ");
    line.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A point's CSV row (see [`header`]).
pub fn row(p: &ResponsePoint) -> Vec<String> {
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

/// Reads a CSV row written by [`row`] back into a point of the sweep `sweep` with `n` probes.
pub fn parse_row(r: &[String], sweep: Direction, n: usize) -> Result<ResponsePoint, String> {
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

/// Sort rank of a sweep in the output: every up row before every down row.
fn direction_rank(d: Direction) -> usize {
    match d {
        Direction::Up => 0,
        Direction::Down => 1,
    }
}

/// One finished point: its place in the output, the point and its CSV row.
struct Finished {
    /// (direction rank, sweep-order index): the output order.
    key: (usize, usize),
    point: ResponsePoint,
    row: Vec<String>,
}

/// Runs the campaign `spec`: the work units of its shard, in parallel on the current rayon
/// pool, each point journaled as it finishes (with an output file) and the CSV written
/// atomically at the end when no unit stopped. With `resume`, the points of the journal are
/// read back (the journal must be of the same netlist, included files, version and settings)
/// and every unit continues after its last journaled point, computing exactly what the
/// uninterrupted run would have. A point that fails (`unit_timeout`) keeps its row with the
/// error; a unit that stops on an error is listed in [`FrespOutcome::unit_errors`].
pub fn run_fresp(spec: &FrespSpec, observer: &dyn FrespObserver) -> Result<FrespOutcome, RunError> {
    spec.check()?;
    let o = spec.sweep_options();
    let units = sweep_units(
        o.omegas.len(),
        spec.directions.list(),
        spec.segments,
        spec.overlap,
    )
    .map_err(RunError::Usage)?;
    let mine: Vec<SweepUnit> = units
        .into_iter()
        .filter(|u| spec.shard.owns(u.number))
        .collect();
    let (sys, probes) = spec.setup()?;
    // Each unit in flight keeps one period of every unknown (steps + 1 samples); refuse a
    // grid of steps that cannot fit.
    let limit = spec.max_memory.unwrap_or(sys.options.max_memory);
    let in_flight = rayon::current_num_threads().min(mine.len()).max(1);
    let bytes = in_flight as f64 * (spec.steps as f64 + 1.0) * (sys.size() as f64 + 1.0) * 8.0;
    if bytes > limit as f64 {
        return Err(format!(
            "--steps {}: {in_flight} periodic orbit(s) of {} steps × ({} unknowns + ground) × 8 B = {} would be held in memory, more than the limit of {}; use fewer --steps or raise the limit with .options maxmem / --max-memory",
            spec.steps,
            spec.steps,
            sys.size(),
            crate::analysis::format_bytes(bytes),
            crate::analysis::format_bytes(limit as f64)
        )
        .into());
    }
    drop(sys);
    // The journal belongs to the content of every file read and to this version of resona.
    let deck = crate::netlist::parse_file(
        &spec.netlist,
        &crate::netlist::ParseOptions {
            include_dirs: include_dirs(&spec.include),
        },
    )?;
    let identity = SweepIdentity {
        netlist_hash: deck.input_hash(),
        options: spec.identity_options(&o, &probes),
    };
    drop(deck);
    // Finished points are appended to a journal as they come (durable), and the final CSV is
    // written in the documented order at the end.
    let mut resumed: Vec<SweepRecord> = Vec::new();
    let journal = match &spec.output {
        Some(p) => {
            let jp = journal_path(p);
            let j = if spec.resume && jp.exists() {
                let (j, records) = SweepJournal::resume(&jp, &identity)?;
                resumed = records;
                j
            } else {
                if spec.resume {
                    observer.no_journal(&jp);
                }
                SweepJournal::create(&jp, &identity)?
            };
            Some(Mutex::new(j))
        }
        None => None,
    };
    let shown_journal = || journal_path(spec.output.as_deref().unwrap_or(Path::new("")));
    // Where each unit starts: after its last journaled point, or at its warm-up.
    let mut plans = Vec::new();
    let mut done: Vec<Finished> = Vec::new();
    for u in &mine {
        let mut records: Vec<&SweepRecord> =
            resumed.iter().filter(|e| e.unit == u.number).collect();
        records.sort_by_key(|e| e.index);
        for (k, e) in records.iter().enumerate() {
            if e.index != u.points.start + k {
                return Err(format!(
                    "journal {}: unit {} has point {} where point {} was expected; the journal is corrupt, delete it to start over",
                    shown_journal().display(),
                    u.number,
                    e.index,
                    u.points.start + k
                )
                .into());
            }
            let point = parse_row(&e.row, u.direction, probes.len()).map_err(|m| {
                format!(
                    "journal {}: unit {} point {}: {m}",
                    shown_journal().display(),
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
        let run = match records.last() {
            Some(last) if last.index + 1 >= u.points.end => continue,
            Some(last) => SegmentRun {
                direction: u.direction,
                compute: last.index + 1..u.points.end,
                deliver_from: last.index + 1,
                guess: last.start.clone(),
                point_limit: spec.point_limit(),
            },
            None => SegmentRun {
                direction: u.direction,
                compute: u.warmup_from..u.points.end,
                deliver_from: u.points.start,
                guess: None,
                point_limit: spec.point_limit(),
            },
        };
        plans.push((u.clone(), run));
    }
    let remaining: usize = plans
        .iter()
        .map(|(_, r)| r.compute.end - r.deliver_from)
        .sum();
    let resumed_points = done.len();
    observer.started(resumed_points, remaining);
    let run_unit = |(u, plan): &(SweepUnit, SegmentRun)| -> Result<Vec<Finished>, String> {
        let label = || {
            if spec.segments > 1 {
                format!(
                    "{} ({} sweep, segment {})",
                    spec.netlist.display(),
                    u.direction.as_str(),
                    u.segment
                )
            } else {
                format!(
                    "{} ({} sweep)",
                    spec.netlist.display(),
                    u.direction.as_str()
                )
            }
        };
        let (mut sys, probes) = spec.setup().map_err(|e| format!("{}: {e}", label()))?;
        sys.set_cancel(spec.cancel.clone());
        let mut out = Vec::new();
        sweep_segment(&mut sys, &probes, &o, plan, &mut |index, p, next| {
            let r = row(p);
            if let Some(j) = &journal {
                j.lock()
                    .expect("journal lock")
                    .append(&SweepRecord {
                        unit: u.number,
                        index,
                        row: r.clone(),
                        start: next.cloned(),
                    })
                    .map_err(SimError::Analysis)?;
            }
            observer.point(u, p);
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
    let mut unit_errors = Vec::new();
    for r in results {
        match r {
            Ok(p) => done.extend(p),
            Err(e) => unit_errors.push(e),
        }
    }
    done.sort_by_key(|f| f.key);
    let names: Vec<String> = probes.iter().map(|p| p.name.clone()).collect();
    let mut outcome = FrespOutcome {
        header: header(&names),
        probes: names,
        points: done.into_iter().map(|f| (f.point, f.row)).collect(),
        resumed: resumed_points,
        unit_errors,
        written: None,
    };
    if let Some(p) = &spec.output
        && outcome.unit_errors.is_empty()
    {
        let mut bytes = Vec::new();
        outcome.write_csv(&mut bytes)?;
        drop(journal);
        write_output(p, &bytes)?;
        outcome.written = Some(p.clone());
    }
    Ok(outcome)
}
