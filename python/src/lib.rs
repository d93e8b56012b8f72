//! `resona._native`: the Resona library seen from Python. Every call runs the same library
//! functions as the `resona` command line (`run::run_elaborated`, `campaign::fresp::run_fresp`,
//! `duffing::sweep_cancellable`, `duffing::HbParams::solve`, `signal::fourier`,
//! `output::read_raw_file`, `campaign::mc::run_mc`, `campaign::compare::compare`); the
//! friendlier classes are in `resona/__init__.py`.
//!
//! Simulations run on a worker thread with the GIL released; the calling thread waits for it
//! and polls `Python::check_signals` every 50 ms, so Ctrl-C sets the run's
//! [`Cancel`](resona::analysis::Cancel) and raises `KeyboardInterrupt` once the worker stops.

use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use resona::analysis::{AcOptions, AcSpacing, Cancel, HbSettings};
use resona::campaign::fresp::{FrespSpec, run_fresp};
use resona::campaign::sweep::{Direction, Directions, LinearGrid};
use resona::elaborate::load::{with_source_line, with_source_text};
use resona::elaborate::{
    AnalysisRequest, ElaborateOptions, Elaborated, UnsupportedPolicy, elaborate_with,
};
use resona::netlist::{Deck, ParseOptions, parse_file, parse_str};
use resona::output::{is_ac_only, resolve_ac_vectors, resolve_vectors};
use resona::run::{
    AnalysisResult, CsvOutput, RunError, RunOptions, include_dirs, param_overrides, run_elaborated,
};
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, mpsc};
use std::time::Duration;

create_exception!(
    _native,
    NetlistError,
    PyException,
    "A netlist that cannot be read: the message names file:line:col and shows the line with a caret."
);
create_exception!(
    _native,
    SimulationError,
    PyException,
    "A simulation that failed: the message names the time point, node or element."
);

/// How often the waiting thread looks for a pending signal (Ctrl-C).
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a worker thread with the GIL released. A signal handler that raises (Ctrl-C's
/// `KeyboardInterrupt`) fires `cancel`; the worker then stops at its next check and the
/// handler's exception is returned.
fn run_released<T, F>(py: Python<'_>, cancel: &Cancel, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        // (A Mutex makes the receiver shareable with the GIL-free closure below.)
        let rx = Mutex::new(rx);
        let worker = s.spawn(move || {
            let out = work();
            let _ = tx.send(());
            out
        });
        let mut interrupted: Option<PyErr> = None;
        loop {
            let got =
                py.allow_threads(|| rx.lock().expect("receiver lock").recv_timeout(SIGNAL_POLL));
            match got {
                Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
            if interrupted.is_none()
                && let Err(e) = py.check_signals()
            {
                cancel.cancel();
                interrupted = Some(e);
            }
        }
        let out = py
            .allow_threads(|| worker.join())
            .map_err(|_| SimulationError::new_err("the simulation panicked"))?;
        match interrupted {
            Some(e) => Err(e),
            None => Ok(out),
        }
    })
}

/// Where a circuit comes from.
#[derive(Clone)]
struct Source {
    /// The netlist file, or the name used in messages for text.
    path: PathBuf,
    /// The netlist text, when not read from `path`.
    text: Option<String>,
    include: Vec<PathBuf>,
    params: HashMap<String, f64>,
}

impl Source {
    fn load(&self) -> Result<Elaborated, String> {
        self.parsed().map(|(_, _, el)| el)
    }

    /// The deck as parsed, the elaboration options and the elaborated circuit.
    fn parsed(&self) -> Result<(Deck, ElaborateOptions, Elaborated), String> {
        let opts = ParseOptions {
            include_dirs: include_dirs(&self.include),
        };
        let name = self.path.to_string_lossy();
        let deck = match &self.text {
            Some(t) => parse_str(t, &name, &opts),
            None => parse_file(&self.path, &opts),
        }
        .map_err(|e| e.to_string())?;
        // As the command line's --param: a name the deck does not define is an error.
        let eo = param_overrides(&deck, &self.param_list()).map_err(|e| format!("{name}: {e}"))?;
        let el = elaborate_with(&deck, &eo).map_err(|e| {
            match &self.text {
                Some(t) => with_source_text(e, &name, t),
                None => with_source_line(e),
            }
            .to_string()
        })?;
        // The saved vectors as the run resolves them (`.save i(r1)` of an element without a
        // branch current, `.print ac vm(nope)`): a netlist error before anything runs.
        let real: Vec<String> = (el.saves.iter())
            .filter(|v| !is_ac_only(v))
            .cloned()
            .collect();
        resolve_vectors(&el.circuit, &real)
            .map(|_| ())
            .and_then(|()| resolve_ac_vectors(&el.circuit, &el.saves).map(|_| ()))
            .map_err(|e| format!("{name}: {e}"))?;
        Ok((deck, eo, el))
    }

    /// The parameter values as the library's runners take them, sorted by name.
    fn param_list(&self) -> Vec<(String, f64)> {
        let mut v: Vec<(String, f64)> = self.params.iter().map(|(k, v)| (k.clone(), *v)).collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    /// Checks what a campaign on this circuit names before it runs, so that a wrong name is
    /// a [`NetlistError`] as in [`check`]: the netlist itself, the `probes` (output vectors)
    /// and the driving `source` (a SIN source).
    fn check_names(&self, probes: &[String], source: Option<&str>) -> PyResult<()> {
        let el = self.load().map_err(NetlistError::new_err)?;
        let name = self.path.display();
        resolve_vectors(&el.circuit, probes)
            .map_err(|e| NetlistError::new_err(format!("{name}: {e}")))?;
        if let Some(src) = source {
            let lower = src.to_ascii_lowercase();
            match el.circuit.devices().iter().find(|d| d.name() == lower) {
                None => {
                    return Err(NetlistError::new_err(format!(
                        "{name}: no source named '{src}'"
                    )));
                }
                Some(d) if d.frequency().is_none() => {
                    return Err(NetlistError::new_err(format!(
                        "{name}: '{src}' is not a SIN source"
                    )));
                }
                Some(_) => {}
            }
        }
        Ok(())
    }
}

fn source(
    path: String,
    text: Option<String>,
    include: Vec<String>,
    params: HashMap<String, f64>,
) -> Source {
    Source {
        path: PathBuf::from(path),
        text,
        include: include.into_iter().map(PathBuf::from).collect(),
        params: params
            .into_iter()
            .map(|(k, v)| (k.to_ascii_lowercase(), v))
            .collect(),
    }
}

/// A `Write` into a shared buffer (the CSV of one analysis, read back after the run).
#[derive(Clone, Default)]
struct Buffer(Arc<Mutex<Vec<u8>>>);

impl Write for Buffer {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().expect("buffer lock").extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Reads a CSV of numbers (header row, then rows) into its columns.
fn csv_columns(bytes: &[u8]) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut rd = csv::ReaderBuilder::new().from_reader(bytes);
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| e.to_string())?
        .iter()
        .map(str::to_string)
        .collect();
    let mut cols = vec![Vec::new(); header.len()];
    for rec in rd.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        for (c, field) in cols.iter_mut().zip(rec.iter()) {
            c.push(
                field
                    .parse::<f64>()
                    .map_err(|e| format!("CSV field '{field}': {e}"))?,
            );
        }
    }
    Ok((header, cols))
}

/// What one analysis returned: the operating point's values, or the CSV's columns.
enum Outcome {
    Op(Vec<(String, f64)>),
    Table(Vec<String>, Vec<Vec<f64>>),
}

/// Why a run failed.
enum Failure {
    Netlist(String),
    Simulation(String),
    Usage(String),
}

impl Failure {
    fn into_py(self) -> PyErr {
        match self {
            Failure::Netlist(m) => NetlistError::new_err(m),
            Failure::Simulation(m) => SimulationError::new_err(m),
            Failure::Usage(m) => PyValueError::new_err(m),
        }
    }
}

/// Loads `src`, replaces its analyses by what `pick` makes of them, and runs that one
/// analysis as `resona run` does.
fn run_one(
    src: &Source,
    cancel: Cancel,
    pick: impl FnOnce(&[AnalysisRequest]) -> Result<AnalysisRequest, String>,
) -> Result<Outcome, Failure> {
    let (deck, eo, mut el) = src.parsed().map_err(Failure::Netlist)?;
    el.check_supported(UnsupportedPolicy::Error)
        .map_err(|e| Failure::Netlist(e.to_string()))?;
    let an = pick(&el.analyses).map_err(Failure::Usage)?;
    el.analyses = vec![an];
    let buf = Buffer::default();
    let opts = RunOptions {
        csv: CsvOutput::Writer(Box::new(buf.clone())),
        cancel: Some(cancel),
        ..RunOptions::default()
    };
    let report = run_elaborated(&deck, &eo, el, &src.path, opts, &mut ()).map_err(|e| match e {
        RunError::Usage(m) => Failure::Usage(m),
        RunError::Failed(m) => Failure::Simulation(m),
    })?;
    match report.results.into_iter().next() {
        Some(AnalysisResult::Op(op)) => Ok(Outcome::Op(op.values)),
        Some(_) => {
            let bytes = buf.0.lock().expect("buffer lock").clone();
            let (h, c) = csv_columns(&bytes).map_err(Failure::Simulation)?;
            Ok(Outcome::Table(h, c))
        }
        None => Err(Failure::Simulation("the analysis did not run".into())),
    }
}

fn table<'py>(
    py: Python<'py>,
    header: Vec<String>,
    cols: Vec<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (h, c) in header.into_iter().zip(cols) {
        d.set_item(h, c.into_pyarray(py))?;
    }
    Ok(d)
}

/// Reads a netlist and reports its title, unknowns, saved vectors and analyses; raises
/// NetlistError when it cannot be read.
#[pyfunction]
#[pyo3(signature = (path, text, include, params))]
fn check(
    py: Python<'_>,
    path: String,
    text: Option<String>,
    include: Vec<String>,
    params: HashMap<String, f64>,
) -> PyResult<(String, Vec<String>, Vec<String>)> {
    let src = source(path, text, include, params);
    let el = py
        .allow_threads(|| src.load())
        .map_err(NetlistError::new_err)?;
    el.check_supported(UnsupportedPolicy::Error).map_err(|e| {
        let e = match &src.text {
            Some(t) => with_source_text(e, &src.path.to_string_lossy(), t),
            None => with_source_line(e),
        };
        NetlistError::new_err(e.to_string())
    })?;
    let names = el
        .circuit
        .unknowns()
        .iter()
        .map(|u| u.vector_name())
        .collect();
    let analyses = el
        .analyses
        .iter()
        .map(|a| match a {
            AnalysisRequest::Op => "op",
            AnalysisRequest::Tran(_) => "tran",
            AnalysisRequest::Ac(_) => "ac",
            AnalysisRequest::Dc(_) => "dc",
        })
        .map(String::from)
        .collect();
    Ok((el.circuit.title.clone(), names, analyses))
}

/// The operating point: each unknown's vector name and value (V or A).
#[pyfunction]
#[pyo3(signature = (path, text, include, params))]
fn op<'py>(
    py: Python<'py>,
    path: String,
    text: Option<String>,
    include: Vec<String>,
    params: HashMap<String, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let src = source(path, text, include, params);
    let cancel = Cancel::new();
    let c = cancel.clone();
    let out = run_released(py, &cancel, move || {
        run_one(&src, c, |_| Ok(AnalysisRequest::Op))
    })?;
    match out.map_err(Failure::into_py)? {
        Outcome::Op(values) => {
            let d = PyDict::new(py);
            for (k, v) in values {
                d.set_item(k, v)?;
            }
            Ok(d)
        }
        Outcome::Table(..) => Err(SimulationError::new_err(
            "the operating point returned rows",
        )),
    }
}

/// The deck's `.tran` (or `.tran tstep tstop` when it has none), with the settings given
/// overriding its own; the CSV's columns (`time`, then the saved vectors).
#[pyfunction]
#[pyo3(signature = (path, text, include, params, tstep=None, tstop=None, tstart=None, tmax=None, uic=None))]
#[allow(clippy::too_many_arguments)]
fn tran<'py>(
    py: Python<'py>,
    path: String,
    text: Option<String>,
    include: Vec<String>,
    params: HashMap<String, f64>,
    tstep: Option<f64>,
    tstop: Option<f64>,
    tstart: Option<f64>,
    tmax: Option<f64>,
    uic: Option<bool>,
) -> PyResult<Bound<'py, PyDict>> {
    let src = source(path, text, include, params);
    let cancel = Cancel::new();
    let c = cancel.clone();
    let out = run_released(py, &cancel, move || {
        run_one(&src, c, |analyses| {
            let deck = analyses.iter().find_map(|a| match a {
                AnalysisRequest::Tran(t) => Some(t.clone()),
                _ => None,
            });
            let mut t = match (deck, tstep, tstop) {
                (Some(t), _, _) => t,
                (None, Some(step), Some(stop)) => {
                    resona::analysis::TransientOptions::new(step, stop)
                }
                (None, _, _) => {
                    return Err("the deck has no .tran: give tstep and tstop (s)".to_string());
                }
            };
            if let Some(v) = tstep {
                t.tstep = v;
            }
            if let Some(v) = tstop {
                t.tstop = v;
            }
            if let Some(v) = tstart {
                t.tstart = v;
            }
            if let Some(v) = tmax {
                t.tmax = Some(v);
            }
            if let Some(v) = uic {
                t.uic = v;
            }
            if !(t.tstep > 0.0 && t.tstop > 0.0 && t.tstart >= 0.0 && t.tstart < t.tstop)
                || t.tmax.is_some_and(|m| m.is_nan() || m <= 0.0)
            {
                return Err(format!(
                    "transient settings out of range: tstep = {:e} s, tstop = {:e} s, tstart = {:e} s (need tstep > 0, 0 ≤ tstart < tstop, tmax > 0)",
                    t.tstep, t.tstop, t.tstart
                ));
            }
            Ok(AnalysisRequest::Tran(t))
        })
    })?;
    match out.map_err(Failure::into_py)? {
        Outcome::Table(h, c) => table(py, h, c),
        Outcome::Op(_) => Err(SimulationError::new_err("the transient returned no rows")),
    }
}

/// The deck's `.ac` (or the one given: variation "dec", "oct" or "lin", points, fstart and
/// fstop in Hz); the CSV's columns (`frequency` in Hz, `vm(…)`, `vp(…)` in radians).
#[pyfunction]
#[pyo3(signature = (path, text, include, params, variation=None, points=None, fstart=None, fstop=None))]
#[allow(clippy::too_many_arguments)]
fn ac<'py>(
    py: Python<'py>,
    path: String,
    text: Option<String>,
    include: Vec<String>,
    params: HashMap<String, f64>,
    variation: Option<String>,
    points: Option<usize>,
    fstart: Option<f64>,
    fstop: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let src = source(path, text, include, params);
    let spacing = match variation.as_deref().map(str::to_ascii_lowercase).as_deref() {
        None => None,
        Some("dec") => Some(AcSpacing::Dec),
        Some("oct") => Some(AcSpacing::Oct),
        Some("lin") => Some(AcSpacing::Lin),
        Some(v) => {
            return Err(PyValueError::new_err(format!(
                "variation '{v}': expected 'dec', 'oct' or 'lin'"
            )));
        }
    };
    let cancel = Cancel::new();
    let c = cancel.clone();
    let out = run_released(py, &cancel, move || {
        run_one(&src, c, |analyses| {
            let deck = analyses.iter().find_map(|a| match a {
                AnalysisRequest::Ac(o) => Some(o.clone()),
                _ => None,
            });
            let mut o = match (deck, spacing, points, fstart, fstop) {
                (Some(o), ..) => o,
                (None, Some(spacing), Some(points), Some(fstart), Some(fstop)) => AcOptions {
                    spacing,
                    points,
                    fstart,
                    fstop,
                },
                _ => {
                    return Err(
                        "the deck has no .ac: give variation, points, fstart and fstop (Hz)"
                            .to_string(),
                    );
                }
            };
            if let Some(v) = spacing {
                o.spacing = v;
            }
            if let Some(v) = points {
                o.points = v;
            }
            if let Some(v) = fstart {
                o.fstart = v;
            }
            if let Some(v) = fstop {
                o.fstop = v;
            }
            if o.points == 0
                || o.fstart.is_nan()
                || o.fstart <= 0.0
                || o.fstop.is_nan()
                || o.fstop < o.fstart
            {
                return Err(format!(
                    "ac settings out of range: points = {}, fstart = {:e} Hz, fstop = {:e} Hz (need points ≥ 1, 0 < fstart ≤ fstop)",
                    o.points, o.fstart, o.fstop
                ));
            }
            Ok(AnalysisRequest::Ac(o))
        })
    })?;
    match out.map_err(Failure::into_py)? {
        Outcome::Table(h, c) => table(py, h, c),
        Outcome::Op(_) => Err(SimulationError::new_err("the AC analysis returned no rows")),
    }
}

/// The deck's `.dc` (its first sweep's values replaced by `values` when given); the CSV's
/// columns (`v-sweep`, `i-sweep` or `temp-sweep`, then the saved vectors).
#[pyfunction]
#[pyo3(signature = (path, text, include, params, values=None))]
fn dc<'py>(
    py: Python<'py>,
    path: String,
    text: Option<String>,
    include: Vec<String>,
    params: HashMap<String, f64>,
    values: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let src = source(path, text, include, params);
    let cancel = Cancel::new();
    let c = cancel.clone();
    let out = run_released(py, &cancel, move || {
        run_one(&src, c, |analyses| {
            let mut sweeps = analyses
                .iter()
                .find_map(|a| match a {
                    AnalysisRequest::Dc(s) => Some(s.clone()),
                    _ => None,
                })
                .ok_or("the deck has no .dc")?;
            if let Some(v) = values {
                if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
                    return Err("values: expected finite numbers, at least one".to_string());
                }
                sweeps
                    .first_mut()
                    .ok_or("the deck's .dc sweeps nothing")?
                    .values = v;
            }
            Ok(AnalysisRequest::Dc(sweeps))
        })
    })?;
    match out.map_err(Failure::into_py)? {
        Outcome::Table(h, c) => table(py, h, c),
        Outcome::Op(_) => Err(SimulationError::new_err("the DC sweep returned no rows")),
    }
}

/// The linear grid `omega` holds (at least one value, equally spaced to 1e-9 relative).
fn linear_grid(omega: &[f64]) -> PyResult<LinearGrid> {
    let n = omega.len();
    let (lo, hi) = match (omega.first(), omega.last()) {
        (Some(&lo), Some(&hi)) => (lo, hi),
        _ => return Err(PyValueError::new_err("omega: expected at least one value")),
    };
    let text = format!("{lo}:{hi}:{n}");
    let g = LinearGrid::parse(&text).map_err(|e| PyValueError::new_err(format!("omega: {e}")))?;
    let values = g.values();
    let span = (hi - lo).abs().max(lo.abs());
    for (i, (a, b)) in omega.iter().zip(&values).enumerate() {
        if (a - b).abs() > 1e-9 * span {
            return Err(PyValueError::new_err(format!(
                "omega: the values must be equally spaced (numpy.linspace); omega[{i}] = {a} is not {b}"
            )));
        }
    }
    Ok(g)
}

fn directions(s: &str) -> PyResult<Directions> {
    match s {
        "both" => Ok(Directions::Both),
        "up" => Ok(Directions::Up),
        "down" => Ok(Directions::Down),
        _ => Err(PyValueError::new_err(format!(
            "direction '{s}': expected 'up', 'down' or 'both'"
        ))),
    }
}

/// A netlist file for a campaign that reads one: the circuit's own, or its text written to a
/// scratch file (removed on drop).
struct NetlistFile {
    path: PathBuf,
    scratch: bool,
}

impl NetlistFile {
    fn new(src: &Source) -> PyResult<NetlistFile> {
        match &src.text {
            None => Ok(NetlistFile {
                path: src.path.clone(),
                scratch: false,
            }),
            Some(t) => {
                static COUNTER: std::sync::atomic::AtomicUsize =
                    std::sync::atomic::AtomicUsize::new(0);
                let k = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let path =
                    std::env::temp_dir().join(format!("resona-py-{}-{k}.cir", std::process::id()));
                std::fs::write(&path, t).map_err(|e| {
                    SimulationError::new_err(format!("cannot write {}: {e}", path.display()))
                })?;
                Ok(NetlistFile {
                    path,
                    scratch: true,
                })
            }
        }
    }
}

impl Drop for NetlistFile {
    fn drop(&mut self) {
        if self.scratch {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// The include directories of a campaign on `src`: its own, and the working directory for
/// a circuit given as text (written to a scratch file elsewhere).
fn campaign_include(src: &Source) -> Vec<PathBuf> {
    let mut dirs = src.include.clone();
    if src.text.is_some()
        && let Ok(d) = std::env::current_dir()
    {
        dirs.push(d);
    }
    dirs
}

/// `resona fresp`: the periodic steady state at each ω (rad/s, or Hz with `hz`), swept up
/// and/or down. Returns the CSV header and, per point, its values.
#[pyfunction]
#[pyo3(signature = (path, text, include, params, source, omega, probes, direction="both", hb=false, steps=1000, tol=1e-9, hz=false, error_controlled_steps=false, harmonics=8, max_harmonics=64, truncation=1e-8, stability_steps=200))]
#[allow(clippy::too_many_arguments)]
fn fresp<'py>(
    py: Python<'py>,
    path: String,
    text: Option<String>,
    include: Vec<String>,
    params: HashMap<String, f64>,
    source: String,
    omega: Vec<f64>,
    probes: Vec<String>,
    direction: &str,
    hb: bool,
    steps: usize,
    tol: f64,
    hz: bool,
    error_controlled_steps: bool,
    harmonics: usize,
    max_harmonics: usize,
    truncation: f64,
    stability_steps: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let src = self::source(path, text, include, params);
    py.allow_threads(|| src.check_names(&probes, Some(&source)))?;
    let file = NetlistFile::new(&src)?;
    let mut spec = FrespSpec::new(file.path.clone(), &source, linear_grid(&omega)?, probes);
    spec.params = src.param_list();
    spec.include = campaign_include(&src);
    spec.hz = hz;
    spec.directions = directions(direction)?;
    spec.steps = steps;
    spec.tol = tol;
    spec.error_controlled_steps = error_controlled_steps;
    spec.hb = hb.then_some(HbSettings {
        harmonics,
        max_harmonics,
        truncation,
        stability_steps,
    });
    let cancel = spec.cancel.clone();
    let out = run_released(py, &cancel, || run_fresp(&spec, &()))?;
    drop(file);
    let outcome = out.map_err(|e| match e {
        RunError::Usage(m) => PyValueError::new_err(m),
        RunError::Failed(m) => SimulationError::new_err(m),
    })?;
    if let Some(e) = outcome.error(None) {
        return Err(SimulationError::new_err(e));
    }
    let d = PyDict::new(py);
    d.set_item("probes", outcome.probes.clone())?;
    let sweeps = PyDict::new(py);
    for dir in [Direction::Up, Direction::Down] {
        let pts: Vec<_> = outcome
            .points
            .iter()
            .filter(|(p, _)| p.sweep == dir)
            .collect();
        if pts.is_empty() {
            continue;
        }
        let s = PyDict::new(py);
        let col = |f: &dyn Fn(&resona::campaign::fresp::ResponsePoint) -> f64| {
            pts.iter().map(|(p, _)| f(p)).collect::<Vec<f64>>()
        };
        s.set_item("omega", col(&|p| p.omega).into_pyarray(py))?;
        let np = outcome.probes.len();
        let amp: Vec<Vec<f64>> = (0..np).map(|i| col(&|p| p.amplitudes[i])).collect();
        let ph: Vec<Vec<f64>> = (0..np).map(|i| col(&|p| p.phases[i])).collect();
        s.set_item(
            "amplitudes",
            amp.into_iter()
                .map(|v| v.into_pyarray(py))
                .collect::<Vec<_>>(),
        )?;
        s.set_item(
            "phases",
            ph.into_iter()
                .map(|v| v.into_pyarray(py))
                .collect::<Vec<_>>(),
        )?;
        let bools = |f: &dyn Fn(&resona::campaign::fresp::ResponsePoint) -> bool| {
            pts.iter().map(|(p, _)| f(p)).collect::<Vec<bool>>()
        };
        s.set_item("stable", bools(&|p| p.stable).into_pyarray(py))?;
        s.set_item("periodic", bools(&|p| p.periodic).into_pyarray(py))?;
        s.set_item("floquet_max", col(&|p| p.max_multiplier).into_pyarray(py))?;
        s.set_item(
            "periods",
            pts.iter()
                .map(|(p, _)| p.periods as u64)
                .collect::<Vec<u64>>()
                .into_pyarray(py),
        )?;
        let errors: Vec<Option<String>> = pts.iter().map(|(p, _)| p.error.clone()).collect();
        s.set_item("error", errors)?;
        let rows: Vec<Vec<String>> = pts.iter().map(|(_, r)| r.clone()).collect();
        s.set_item("csv_rows", rows)?;
        sweeps.set_item(dir.as_str(), s)?;
    }
    d.set_item("header", outcome.header.clone())?;
    d.set_item("sweeps", sweeps)?;
    Ok(d)
}

/// `resona duffing`: the sweep of the ideal equations (dimensionless ω).
#[pyfunction]
#[pyo3(signature = (n, d, w0sq, beta, delta, f, omega, direction="both", coupling="position", all_driven=false, sine=false))]
#[allow(clippy::too_many_arguments)]
fn duffing<'py>(
    py: Python<'py>,
    n: usize,
    d: f64,
    w0sq: f64,
    beta: f64,
    delta: f64,
    f: f64,
    omega: Vec<f64>,
    direction: &str,
    coupling: &str,
    all_driven: bool,
    sine: bool,
) -> PyResult<Bound<'py, PyDict>> {
    use resona::duffing::{Coupling, DrivePhase, DuffingChain, ShootingOptions, sweep_cancellable};
    if n == 0 {
        return Err(PyValueError::new_err("n must be at least 1"));
    }
    if omega.is_empty() || omega.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(PyValueError::new_err(
            "omega: expected positive finite values, at least one",
        ));
    }
    let model = DuffingChain {
        n,
        d,
        w0sq,
        beta,
        delta,
        f,
        coupling: match coupling {
            "position" => Coupling::Position,
            "velocity" => Coupling::Velocity,
            "unidirectional" => Coupling::Unidirectional,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "coupling '{coupling}': expected 'position', 'velocity' or 'unidirectional'"
                )));
            }
        },
        all_driven,
        drive: if sine {
            DrivePhase::Sin
        } else {
            DrivePhase::Cos
        },
    };
    let dir = directions(direction)?;
    let cancel = Cancel::new();
    let pts = run_released(py, &cancel, || {
        let shooting = ShootingOptions::default();
        sweep_cancellable(&model, &omega, dir, &shooting, &|_| {}, &cancel)
    })?
    .map_err(|e| SimulationError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    for sd in [Direction::Up, Direction::Down] {
        let v: Vec<_> = pts.iter().filter(|p| p.sweep == sd).collect();
        if v.is_empty() {
            continue;
        }
        let s = PyDict::new(py);
        s.set_item(
            "omega",
            v.iter()
                .map(|p| p.omega)
                .collect::<Vec<f64>>()
                .into_pyarray(py),
        )?;
        let q: Vec<_> = (0..n)
            .map(|i| {
                v.iter()
                    .map(|p| p.q[i])
                    .collect::<Vec<f64>>()
                    .into_pyarray(py)
            })
            .collect();
        s.set_item("q", q)?;
        let a: Vec<_> = (0..n)
            .map(|i| {
                v.iter()
                    .map(|p| p.amplitudes[i])
                    .collect::<Vec<f64>>()
                    .into_pyarray(py)
            })
            .collect();
        s.set_item("amplitudes", a)?;
        s.set_item(
            "stable",
            v.iter()
                .map(|p| p.stable)
                .collect::<Vec<bool>>()
                .into_pyarray(py),
        )?;
        s.set_item(
            "periodic",
            v.iter()
                .map(|p| p.periodic)
                .collect::<Vec<bool>>()
                .into_pyarray(py),
        )?;
        s.set_item(
            "floquet_max",
            v.iter()
                .map(|p| p.floquet_max)
                .collect::<Vec<f64>>()
                .into_pyarray(py),
        )?;
        out.set_item(sd.as_str(), s)?;
    }
    Ok(out)
}

/// `resona hb`: every harmonic-balance solution of the two-oscillator equations at each ω.
#[pyfunction]
#[pyo3(signature = (d, w0sq, beta, delta, f, omega))]
fn hb<'py>(
    py: Python<'py>,
    d: f64,
    w0sq: f64,
    beta: f64,
    delta: f64,
    f: f64,
    omega: Vec<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    use resona::duffing::hb::{HbParams, HbSolution};
    if !(d > 0.0 && delta != 0.0 && f != 0.0)
        || [d, w0sq, beta, delta, f].iter().any(|x| !x.is_finite())
    {
        return Err(PyValueError::new_err(format!(
            "hb: need finite d > 0, delta ≠ 0 and f ≠ 0 (d = {d}, w0sq = {w0sq}, beta = {beta}, delta = {delta}, f = {f})"
        )));
    }
    if omega.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(PyValueError::new_err(
            "omega: expected positive finite values",
        ));
    }
    let p = HbParams {
        d,
        w0sq,
        beta,
        delta,
        f,
    };
    let cancel = Cancel::new();
    // One ω takes about a millisecond: the cancel is checked between them.
    let sols = run_released(py, &cancel, || {
        let mut sols = Vec::new();
        for &w in &omega {
            cancel.check()?;
            sols.extend(p.solve(w));
        }
        Ok::<_, resona::error::SimError>(sols)
    })?
    .map_err(|e| SimulationError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    let col = |g: &dyn Fn(&HbSolution) -> f64| sols.iter().map(g).collect::<Vec<f64>>();
    out.set_item("omega", col(&|s| s.omega).into_pyarray(py))?;
    out.set_item("a1", col(&|s| s.a1).into_pyarray(py))?;
    out.set_item("a2", col(&|s| s.a2).into_pyarray(py))?;
    out.set_item("theta1", col(&|s| s.theta1).into_pyarray(py))?;
    out.set_item("theta2", col(&|s| s.theta2).into_pyarray(py))?;
    out.set_item(
        "stable",
        sols.iter()
            .map(|s| s.stable)
            .collect::<Vec<bool>>()
            .into_pyarray(py),
    )?;
    out.set_item(
        "branch",
        sols.iter()
            .map(|s| s.branch as u64)
            .collect::<Vec<u64>>()
            .into_pyarray(py),
    )?;
    out.set_item("residual", col(&|s| s.residual).into_pyarray(py))?;
    let mut ev = Vec::with_capacity(sols.len() * 4);
    for s in &sols {
        for e in s.eigenvalues {
            ev.push(numpy::Complex64::new(e.re, e.im));
        }
    }
    let ev = numpy::PyArray1::from_vec(py, ev).reshape([sols.len(), 4])?;
    out.set_item("eigenvalues", ev)?;
    Ok(out)
}

/// `resona fourier`: harmonics 0..=harmonics of `omega` (rad/s) over `periods` periods from
/// `t_start`; (k, amplitude (peak; k = 0 the mean), phase (radians, cosine), thd).
#[pyfunction]
#[pyo3(signature = (time, values, omega, periods, t_start, harmonics))]
#[allow(clippy::type_complexity)]
fn fourier<'py>(
    py: Python<'py>,
    time: Vec<f64>,
    values: Vec<f64>,
    omega: f64,
    periods: usize,
    t_start: f64,
    harmonics: usize,
) -> PyResult<(
    Bound<'py, PyArray1<u64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    f64,
)> {
    use resona::signal::fourier::{fourier_coefficients, thd};
    if time.len() != values.len() {
        return Err(PyValueError::new_err(format!(
            "time and values differ in length ({} and {})",
            time.len(),
            values.len()
        )));
    }
    let cancel = Cancel::new();
    let h = run_released(py, &cancel, || {
        fourier_coefficients(&time, &values, omega, t_start, periods, harmonics)
    })?
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let d = thd(&h);
    Ok((
        h.iter()
            .map(|c| c.k as u64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
        h.iter()
            .map(|c| c.amplitude)
            .collect::<Vec<_>>()
            .into_pyarray(py),
        h.iter()
            .map(|c| c.phase)
            .collect::<Vec<_>>()
            .into_pyarray(py),
        d,
    ))
}

/// Every plot of a SPICE raw file (ngspice, LTspice, Resona; ASCII or binary): per plot its
/// title, name, scale name, and (name, unit, values) for the scale (real: an AC plot's
/// frequencies in Hz) and then each vector (complex for AC plots).
#[pyfunction]
fn read_raw<'py>(py: Python<'py>, path: String) -> PyResult<Bound<'py, PyList>> {
    use resona::output::{Values, read_raw_file};
    let cancel = Cancel::new();
    let p = PathBuf::from(&path);
    let plots = run_released(py, &cancel, || read_raw_file(Path::new(&p)))?
        .map_err(|e| PyValueError::new_err(format!("{path}: {e}")))?;
    let list = PyList::empty(py);
    for plot in plots {
        let d = PyDict::new(py);
        d.set_item("title", &plot.title)?;
        d.set_item("name", &plot.name)?;
        d.set_item("scale", &plot.scale_name)?;
        let vecs = PyList::empty(py);
        vecs.append((
            plot.scale_name.clone(),
            plot.scale_unit.clone(),
            plot.scale.clone().into_pyarray(py),
        ))?;
        for v in &plot.vectors {
            let values: PyObject = match &v.values {
                Values::Real(r) => r.clone().into_pyarray(py).into_any().unbind(),
                Values::Complex(c) => c
                    .iter()
                    .map(|z| numpy::Complex64::new(z.re, z.im))
                    .collect::<Vec<_>>()
                    .into_pyarray(py)
                    .into_any()
                    .unbind(),
            };
            vecs.append((v.name.clone(), v.unit.clone(), values))?;
        }
        d.set_item("vectors", vecs)?;
        list.append(d)?;
    }
    Ok(list)
}

/// `resona mc`: Monte Carlo samples (or worst-case corners) of the netlist's toleranced
/// elements, each measured by `measures` (`NAME=FUNC(…)`). Returns the CSV header, the rows
/// (unit, element values, measures, error) and the summary lines.
#[pyfunction]
#[pyo3(signature = (path, text, include, params, runs, seed, tol, worst_case, asserts, analysis, measures, source=None, omega=None, hz=false, direction="up", steps=1000, pss_tol=1e-9))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn mc(
    py: Python<'_>,
    path: String,
    text: Option<String>,
    include: Vec<String>,
    params: HashMap<String, f64>,
    runs: Option<usize>,
    seed: u64,
    tol: Option<String>,
    worst_case: bool,
    asserts: Vec<String>,
    analysis: &str,
    measures: Vec<String>,
    source: Option<String>,
    omega: Option<Vec<f64>>,
    hz: bool,
    direction: &str,
    steps: usize,
    pss_tol: f64,
) -> PyResult<(
    Vec<String>,
    Vec<(usize, Vec<Option<f64>>, Vec<Option<f64>>, Option<String>)>,
    Vec<String>,
    String,
)> {
    use resona::campaign::mc::{McAnalysisSpec, McSpec, measure::parse_measure, run_mc};
    let src = self::source(path, text, include, params);
    // The vectors measured are checked against the netlist as fresp's probes are.
    let measured: Vec<String> = (measures.iter())
        .map(|m| parse_measure(m).map(|m| m.vector))
        .collect::<Result<_, _>>()
        .map_err(PyValueError::new_err)?;
    py.allow_threads(|| src.check_names(&measured, source.as_deref()))?;
    let analysis = match analysis {
        "tran" => McAnalysisSpec::Transient { measures },
        "fresp" => {
            let source = source.ok_or_else(|| {
                PyValueError::new_err("mc(analysis=\"fresp\") needs source (the SIN drive)")
            })?;
            let omega = omega.ok_or_else(|| {
                PyValueError::new_err("mc(analysis=\"fresp\") needs omega (rad/s)")
            })?;
            let direction = match direction {
                "up" => Direction::Up,
                "down" => Direction::Down,
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "direction '{direction}': expected 'up' or 'down'"
                    )));
                }
            };
            McAnalysisSpec::Fresp {
                source,
                omega: linear_grid(&omega)?,
                hz,
                direction,
                steps,
                pss_tol,
                measures,
            }
        }
        _ => {
            return Err(PyValueError::new_err(format!(
                "analysis '{analysis}': expected 'tran' or 'fresp'"
            )));
        }
    };
    let file = NetlistFile::new(&src)?;
    let spec = McSpec {
        netlist: file.path.clone(),
        include: campaign_include(&src),
        runs: if worst_case { None } else { runs },
        worst_case,
        seed,
        sample: None,
        shard: None,
        tol,
        asserts,
        analysis,
        output: None,
        resume: false,
        unit_timeout: None,
        params: src.param_list(),
        cancel: Cancel::new(),
    };
    let cancel = spec.cancel.clone();
    let out = run_released(py, &cancel, || run_mc(&spec, &()))?;
    drop(file);
    let outcome = out.map_err(|e| match e {
        RunError::Usage(m) => PyValueError::new_err(m),
        RunError::Failed(m) => SimulationError::new_err(m),
    })?;
    let rows = outcome
        .rows
        .iter()
        .map(|(u, o)| (*u, o.values.clone(), o.measures.clone(), o.error.clone()))
        .collect();
    Ok((
        outcome.header.clone(),
        rows,
        outcome.summary(),
        outcome.csv(),
    ))
}

/// `resona compare`: the circuit's frequency response against the ideal equations on the
/// dimensionless grid `omega` (ω·RC). Returns (RC in s, per point: sweep, ω, Q circuit, Q
/// equations, stable circuit, stable equations).
#[pyfunction]
#[pyo3(signature = (path, text, include, params, source, probes, n, d, w0sq, beta, delta, f, omega, rc=None, direction="both", steps=1000, tol=1e-9))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn compare(
    py: Python<'_>,
    path: String,
    text: Option<String>,
    include: Vec<String>,
    params: HashMap<String, f64>,
    source: String,
    probes: Vec<String>,
    n: usize,
    d: f64,
    w0sq: f64,
    beta: f64,
    delta: f64,
    f: f64,
    omega: Vec<f64>,
    rc: Option<f64>,
    direction: &str,
    steps: usize,
    tol: f64,
) -> PyResult<(f64, Vec<(String, f64, Vec<f64>, Vec<f64>, bool, bool)>)> {
    use resona::campaign::compare::{CompareSetup, compare};
    use resona::duffing::DuffingChain;
    if n == 0 || probes.len() != n {
        return Err(PyValueError::new_err(format!(
            "compare: give one probe per oscillator (n = {n}, {} probes)",
            probes.len()
        )));
    }
    let src = self::source(path, text, include, params);
    py.allow_threads(|| src.check_names(&probes, Some(&source)))?;
    let file = NetlistFile::new(&src)?;
    let setup = CompareSetup {
        netlist: file.path.clone(),
        include: include_dirs(&campaign_include(&src)),
        source,
        probes,
        model: DuffingChain::new(n, d, w0sq, beta, delta, f),
        omegas: omega,
        rc,
        direction: directions(direction)?,
        steps,
        tol,
        params: src.param_list(),
        cancel: Cancel::new(),
    };
    let out = run_released(py, &setup.cancel, || compare(&setup))?;
    drop(file);
    let c = out.map_err(|e| SimulationError::new_err(e.to_string()))?;
    let pts = c
        .points
        .iter()
        .map(|p| {
            (
                p.sweep.as_str().to_string(),
                p.omega,
                p.q_circuit.clone(),
                p.q_ode.clone(),
                p.stable_circuit,
                p.stable_ode,
            )
        })
        .collect();
    Ok((c.rc, pts))
}

/// The values of the linear grid `LO:HI:N` (the command line's `--omega`), exactly as the
/// command line computes them.
#[pyfunction]
fn grid<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let g = LinearGrid::parse(text).map_err(|e| PyValueError::new_err(format!("grid: {e}")))?;
    Ok(g.values().into_pyarray(py))
}

/// The library's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("NetlistError", py.get_type::<NetlistError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(op, m)?)?;
    m.add_function(wrap_pyfunction!(tran, m)?)?;
    m.add_function(wrap_pyfunction!(ac, m)?)?;
    m.add_function(wrap_pyfunction!(dc, m)?)?;
    m.add_function(wrap_pyfunction!(fresp, m)?)?;
    m.add_function(wrap_pyfunction!(duffing, m)?)?;
    m.add_function(wrap_pyfunction!(hb, m)?)?;
    m.add_function(wrap_pyfunction!(fourier, m)?)?;
    m.add_function(wrap_pyfunction!(read_raw, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(grid, m)?)?;
    m.add_function(wrap_pyfunction!(mc, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    Ok(())
}
