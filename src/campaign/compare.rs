//! Circuit against equations: the frequency response of an analog-computer netlist mapped onto
//! the dimensionless variables of the coupled Duffing equations, next to the ideal-equation
//! sweep on the same grid.
//!
//! The circuit's time scale is `RC` (its integrators' `R·C`): circuit time `t = RC·t'`, so a
//! circuit drive frequency `ω` (rad/s) is the dimensionless `ω' = ω·RC`. Each oscillator's
//! output voltage is the dimensionless `x_i` in volts, so `Q_i = A_i / f` with `A_i` the peak
//! amplitude (V) of the drive-frequency harmonic of the probed node and `f` the drive
//! amplitude (V). Frequencies here are always the dimensionless `ω·RC`.

use crate::analysis::{Cancel, System};
use crate::campaign::fresp::{ResponsePoint, SweepOptions, sweep_direction};
use crate::campaign::sweep::{Direction, Directions};
use crate::duffing::{DrivePhase, DuffingChain, ShootingOptions, SweepPoint, sweep_cancellable};
use crate::elaborate::Elaborated;
use crate::elaborate::load::with_source_line;
use crate::error::SimError;
use crate::output::resolve_vectors;
use crate::signal::response::{Extremum, find_extrema, find_jumps};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The netlist's time scale `r·c` from its top-level parameters `r` and `c` (any case).
pub fn rc_from_params(params: &HashMap<String, f64>) -> Option<f64> {
    let get = |k: &str| {
        params
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(k))
            .map(|(_, v)| *v)
    };
    match (get("r"), get("c")) {
        (Some(r), Some(c)) if r > 0.0 && c > 0.0 => Some(r * c),
        _ => None,
    }
}

/// What to compare.
#[derive(Debug, Clone)]
pub struct CompareSetup {
    /// The netlist.
    pub netlist: PathBuf,
    /// Directories searched for `.include`/`.lib`.
    pub include: Vec<PathBuf>,
    /// Driving SIN source (any case).
    pub source: String,
    /// Probes, one per oscillator in order (e.g. `v(v1)`, `v(v2)`).
    pub probes: Vec<String>,
    /// The ideal equations (its `f` is also the circuit's drive amplitude in volts).
    pub model: DuffingChain,
    /// Dimensionless frequencies `ω·RC`, increasing.
    pub omegas: Vec<f64>,
    /// Time scale in seconds; `None`: `r·c` from the netlist's parameters.
    pub rc: Option<f64>,
    /// Sweep direction(s).
    pub direction: Directions,
    /// Trapezoidal steps per drive period of the circuit sweep.
    pub steps: usize,
    /// Periodicity tolerance of the circuit's steady states.
    pub tol: f64,
    /// Values of the netlist's top-level `.param`s, replacing its own (names as
    /// [`crate::run::param_overrides`] takes them; an unknown name is an error).
    pub params: Vec<(String, f64)>,
    /// Stops both sweeps ([`SimError::Interrupted`]) when fired.
    pub cancel: Cancel,
}

/// One grid point of both sweeps.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparePoint {
    /// Sweep direction (`Up` or `Down`).
    pub sweep: Direction,
    /// Dimensionless frequency `ω·RC`.
    pub omega: f64,
    /// `A_i / f` of the circuit (NaN when not periodic).
    pub q_circuit: Vec<f64>,
    /// `Q_i` of the equations (NaN when not periodic).
    pub q_ode: Vec<f64>,
    /// The circuit's steady state is periodic and stable.
    pub stable_circuit: bool,
    /// The equations' orbit is periodic and stable.
    pub stable_ode: bool,
}

impl ComparePoint {
    /// `|Q_circuit − Q_ode| / Q_ode` of oscillator `i` (NaN if either is missing).
    pub fn rel_dev(&self, i: usize) -> f64 {
        (self.q_circuit[i] - self.q_ode[i]).abs() / self.q_ode[i].abs()
    }
}

/// The result of [`compare`].
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Time scale used (s).
    pub rc: f64,
    /// Up points (increasing ω) then down points (increasing ω).
    pub points: Vec<ComparePoint>,
}

impl Comparison {
    /// The points of one sweep, increasing ω.
    pub fn sweep(&self, d: Direction) -> Vec<&ComparePoint> {
        self.points.iter().filter(|p| p.sweep == d).collect()
    }
}

/// The netlist elaborated with the setup's parameter values.
fn load(s: &CompareSetup) -> Result<Elaborated, SimError> {
    let failed = |e: String| SimError::Analysis(format!("{}: {e}", s.netlist.display()));
    let parse = crate::netlist::ParseOptions {
        include_dirs: s.include.clone(),
    };
    let deck = crate::netlist::parse_file(&s.netlist, &parse).map_err(|e| failed(e.to_string()))?;
    let eo = crate::run::param_overrides(&deck, &s.params).map_err(|e| failed(e.to_string()))?;
    crate::elaborate::elaborate_with(&deck, &eo)
        .map_err(|e| failed(with_source_line(e).to_string()))
}

fn circuit_sweep(
    s: &CompareSetup,
    omegas_rad: &[f64],
    d: Direction,
    on_point: &(dyn Fn() + Sync),
) -> Result<Vec<ResponsePoint>, SimError> {
    let el = load(s)?;
    let probes = resolve_vectors(&el.circuit, &s.probes).map_err(SimError::Analysis)?;
    let mut sys = System::new(el.circuit, el.options)?;
    sys.set_cancel(s.cancel.clone());
    let o = SweepOptions {
        source: s.source.to_ascii_lowercase(),
        omegas: omegas_rad.to_vec(),
        steps: s.steps,
        error_controlled_steps: false,
        tol: s.tol,
        harmonic_balance: None,
    };
    let mut pts = sweep_direction(&mut sys, &probes, &o, d, &mut |_| {
        on_point();
        Ok(())
    })?;
    pts.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    Ok(pts)
}

/// Runs the circuit frequency response and the equations' sweep on the same dimensionless grid.
pub fn compare(s: &CompareSetup) -> Result<Comparison, SimError> {
    compare_with_progress(s, &|| {})
}

/// [`compare`], calling `on_point` after each circuit point (from the sweep threads).
pub fn compare_with_progress(
    s: &CompareSetup,
    on_point: &(dyn Fn() + Sync),
) -> Result<Comparison, SimError> {
    if s.probes.len() != s.model.n {
        return Err(SimError::Analysis(format!(
            "{} probes for {} oscillators",
            s.probes.len(),
            s.model.n
        )));
    }
    let rc = match s.rc {
        Some(rc) => rc,
        None => {
            let el = load(s)?;
            rc_from_params(&el.params).ok_or_else(|| {
                SimError::Analysis(format!(
                    "{}: no top-level parameters r and c; give the time scale with --rc",
                    s.netlist.display()
                ))
            })?
        }
    };
    let mut omegas = s.omegas.clone();
    omegas.sort_by(|a, b| a.total_cmp(b));
    let rad: Vec<f64> = omegas.iter().map(|w| w / rc).collect();
    let mut model = s.model.clone();
    // The circuit's SIN drive is f·sin(ωt) (the paper's Eq. 12); amplitudes do not depend on it.
    model.drive = DrivePhase::Sin;
    let dirs: Vec<Direction> = s.direction.list().to_vec();
    type Sweeps = (
        Result<Vec<Vec<ResponsePoint>>, SimError>,
        Result<Vec<SweepPoint>, SimError>,
    );
    let (circ, ode): Sweeps = rayon::join(
        || {
            dirs.par_iter()
                .map(|&d| circuit_sweep(s, &rad, d, on_point))
                .collect()
        },
        || {
            let shooting = ShootingOptions::default();
            sweep_cancellable(&model, &omegas, s.direction, &shooting, &|_| {}, &s.cancel)
        },
    );
    let circ = circ?;
    let ode = ode?;
    let mut points = Vec::new();
    for (k, &d) in dirs.iter().enumerate() {
        let mut o: Vec<&SweepPoint> = ode.iter().filter(|p| p.sweep == d).collect();
        o.sort_by(|a, b| a.omega.total_cmp(&b.omega));
        for (j, (c, e)) in circ[k].iter().zip(o).enumerate() {
            let q_circuit = c
                .amplitudes
                .iter()
                .map(|a| if c.periodic { a / s.model.f } else { f64::NAN })
                .collect();
            let q_ode =
                e.q.iter()
                    .map(|q| if e.periodic { *q } else { f64::NAN })
                    .collect();
            points.push(ComparePoint {
                sweep: d,
                omega: omegas[j],
                q_circuit,
                q_ode,
                stable_circuit: c.periodic && c.stable,
                stable_ode: e.periodic && e.stable,
            });
        }
    }
    Ok(Comparison { rc, points })
}

/// Grid indices next to a jump (either side) of either curve of oscillator `i`.
pub fn near_jumps(pts: &[&ComparePoint], i: usize) -> Vec<bool> {
    let w: Vec<f64> = pts.iter().map(|p| p.omega).collect();
    let mut mask = vec![false; pts.len()];
    for q in [
        pts.iter().map(|p| p.q_circuit[i]).collect::<Vec<f64>>(),
        pts.iter().map(|p| p.q_ode[i]).collect(),
    ] {
        for j in find_jumps(&w, &q) {
            mask[j.index] = true;
            mask[(j.index + 1).min(pts.len() - 1)] = true;
        }
    }
    // Where the two disagree about which branch they are on, the jump is between grid points
    // of one curve and not the other; count the disagreeing points as next to a jump.
    for (k, p) in pts.iter().enumerate() {
        if p.stable_circuit != p.stable_ode {
            mask[k] = true;
        }
    }
    mask
}

/// Largest relative deviation of oscillator `i` over `pts` (skipping points where `skip` is
/// set): `(deviation, ω)`, or `None` without comparable points.
pub fn max_deviation(pts: &[&ComparePoint], i: usize, skip: &[bool]) -> Option<(f64, f64)> {
    pts.iter()
        .zip(skip)
        .filter(|(_, s)| !**s)
        .map(|(p, _)| (p.rel_dev(i), p.omega))
        .filter(|(d, _)| d.is_finite())
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// Resonances and anti-resonances of oscillator `i` of both curves: `(circuit, equations)`.
pub fn extrema(pts: &[&ComparePoint], i: usize) -> (Vec<Extremum>, Vec<Extremum>) {
    let w: Vec<f64> = pts.iter().map(|p| p.omega).collect();
    let qc: Vec<f64> = pts.iter().map(|p| p.q_circuit[i]).collect();
    let qo: Vec<f64> = pts.iter().map(|p| p.q_ode[i]).collect();
    (find_extrema(&w, &qc), find_extrema(&w, &qo))
}

/// Convenience for callers holding a path.
pub fn setup_for(netlist: &Path, model: DuffingChain, omegas: Vec<f64>) -> CompareSetup {
    let probes = (1..=model.n).map(|i| format!("v(v{i})")).collect();
    CompareSetup {
        netlist: netlist.to_path_buf(),
        include: Vec::new(),
        source: "VDRV".into(),
        probes,
        model,
        omegas,
        rc: None,
        direction: Directions::Both,
        steps: 1000,
        tol: 1e-9,
        params: Vec::new(),
        cancel: Cancel::new(),
    }
}
