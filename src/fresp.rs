//! Nonlinear frequency response of a netlist: a sweep of the drive frequency
//! where each point is a periodic steady state, the state carried from one
//! frequency to the next so that up and down sweeps follow different branches
//! where the response is multivalued (hysteresis).
//!
//! Amplitudes are peak amplitudes (not RMS) of the drive-frequency harmonic,
//! over one drive period of the periodic orbit; phases are cosine phases in
//! degrees relative to t = 0 of the drive's period (the drive `SIN` starts
//! at phase 0 there). Frequencies are ω in rad/s (and f = ω/2π in Hz).

use crate::analysis::{PeriodicOrbit, PssOptions, System, periodic_steady_state};
use crate::error::SimError;
use crate::fourier::fourier_coefficients;
use crate::output::OutputVector;

/// Sweep direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// Increasing frequency.
    Up,
    /// Decreasing frequency.
    Down,
}

impl Direction {
    /// `up` or `down`, as in the CSV `sweep` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
        }
    }
}

/// One point of a frequency response.
#[derive(Clone, Debug, PartialEq)]
pub struct ResponsePoint {
    /// The sweep it belongs to.
    pub sweep: Direction,
    /// Drive angular frequency, rad/s.
    pub omega: f64,
    /// Peak amplitude of each probe at the drive frequency (V or A).
    pub amplitudes: Vec<f64>,
    /// Cosine phase of each probe's drive-frequency harmonic, degrees.
    pub phases: Vec<f64>,
    /// A converged periodic orbit.
    pub periodic: bool,
    /// Periodic and attracting.
    pub stable: bool,
    /// Largest |Floquet multiplier| (NaN if not computed).
    pub max_multiplier: f64,
    /// Drive periods integrated for this point.
    pub periods: usize,
}

impl ResponsePoint {
    /// Drive frequency in Hz.
    pub fn freq_hz(&self) -> f64 {
        self.omega / (2.0 * std::f64::consts::PI)
    }
}

/// Settings of a frequency-response sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOptions {
    /// Name of the driving SIN source (lower case), e.g. `vdrv`.
    pub source: String,
    /// Angular frequencies, rad/s, in increasing order.
    pub omegas: Vec<f64>,
    /// Fixed trapezoidal steps per drive period.
    pub steps: usize,
    /// Periodicity tolerance (see [`PssOptions::tol`]).
    pub tol: f64,
}

/// Measures the probes on an orbit at angular frequency `omega`.
pub fn measure(
    orbit: &PeriodicOrbit,
    probes: &[OutputVector],
    omega: f64,
) -> Result<(Vec<f64>, Vec<f64>), SimError> {
    let mut amps = Vec::with_capacity(probes.len());
    let mut phases = Vec::with_capacity(probes.len());
    for p in probes {
        let (t, y) = orbit.waveform(|x| p.value(x));
        let h = fourier_coefficients(&t, &y, omega, 0.0, 1, 1)
            .map_err(|e| SimError::Analysis(format!("Fourier analysis of {}: {e}", p.name)))?;
        amps.push(h[1].amplitude);
        phases.push(h[1].phase.to_degrees());
    }
    Ok((amps, phases))
}

/// Runs one sweep direction on `sys`, calling `on_point` after every point
/// (in sweep order). The first point starts from the operating point; each
/// later one from the previous orbit. A point whose computation fails ends
/// the sweep with the error; the points before it have been delivered.
pub fn sweep_direction(
    sys: &mut System,
    probes: &[OutputVector],
    o: &SweepOptions,
    direction: Direction,
    on_point: &mut dyn FnMut(&ResponsePoint) -> Result<(), SimError>,
) -> Result<Vec<ResponsePoint>, SimError> {
    let mut order: Vec<f64> = o.omegas.clone();
    if direction == Direction::Down {
        order.reverse();
    }
    let mut guess: Option<(Vec<f64>, Vec<f64>)> = None;
    let mut out = Vec::with_capacity(order.len());
    for &omega in &order {
        if !(omega > 0.0 && omega.is_finite()) {
            return Err(SimError::Analysis(format!(
                "drive frequency must be positive, got ω = {omega}"
            )));
        }
        let dev = sys.circuit_mut().device_mut(&o.source).ok_or_else(|| {
            SimError::Analysis(format!("no source named '{}' in the circuit", o.source))
        })?;
        dev.set_frequency(omega / (2.0 * std::f64::consts::PI))
            .map_err(SimError::Analysis)?;
        let period = 2.0 * std::f64::consts::PI / omega;
        let mut po = PssOptions::new(period);
        po.steps = o.steps;
        po.tol = o.tol;
        let orbit = periodic_steady_state(
            sys,
            &po,
            guess.as_ref().map(|(x, s)| (x.as_slice(), s.as_slice())),
        )
        .map_err(|e| SimError::Analysis(format!("at ω = {omega:.6e} rad/s: {e}")))?;
        let (amplitudes, phases) = measure(&orbit, probes, omega)?;
        let p = ResponsePoint {
            sweep: direction,
            omega,
            amplitudes,
            phases,
            periodic: orbit.periodic,
            stable: orbit.stable,
            max_multiplier: orbit.max_multiplier,
            periods: orbit.periods,
        };
        on_point(&p)?;
        out.push(p);
        guess = Some((orbit.x0, orbit.state0));
    }
    Ok(out)
}

/// Parses `LO:HI:N` into N linearly spaced values from LO to HI.
pub fn parse_range(s: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(format!("expected LO:HI:N, got '{s}'"));
    }
    let num = |t: &str| {
        crate::netlist::parse_number(t.trim())
            .ok_or_else(|| format!("'{t}' is not a number in '{s}'"))
    };
    let (lo, hi) = (num(parts[0])?, num(parts[1])?);
    let n: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| format!("'{}' is not a point count in '{s}'", parts[2]))?;
    if n == 0 || !(lo.is_finite() && hi.is_finite()) || (n > 1 && hi <= lo) || lo <= 0.0 {
        return Err(format!("'{s}': need 0 < LO < HI and N ≥ 1"));
    }
    if n == 1 {
        return Ok(vec![lo]);
    }
    Ok((0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect())
}
