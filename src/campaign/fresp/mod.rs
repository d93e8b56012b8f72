//! Nonlinear frequency response of a netlist: a sweep of the drive frequency
//! where each point is a periodic steady state, the state carried from one
//! frequency to the next so that up and down sweeps follow different branches
//! where the response is multivalued (hysteresis).
//!
//! Amplitudes are peak amplitudes (not RMS) of the drive-frequency harmonic,
//! over one drive period of the periodic orbit; phases are cosine phases in
//! degrees relative to t = 0 of the drive's period (the drive `SIN` starts
//! at phase 0 there). Frequencies are ω in rad/s (and f = ω/2π in Hz).

use crate::analysis::{
    HbSettings, PeriodicOrbit, PssOptions, Spectrum, System, TimeLimit, periodic_steady_state_from,
};
use crate::error::SimError;
use crate::output::OutputVector;
use crate::signal::fourier::fourier_coefficients;

mod runner;

pub use crate::campaign::sweep::{Direction, parse_range};
pub use runner::{FrespObserver, FrespOutcome, FrespSpec, header, parse_row, row, run_fresp};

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
    /// Drive periods integrated for this point (0 for a failed point).
    pub periods: usize,
    /// Why the point failed (it ran past [`SegmentRun::point_limit`]); its
    /// amplitudes, phases and multiplier are then NaN and it is neither
    /// periodic nor stable.
    pub error: Option<String>,
    /// Why the multipliers of this periodic point are unknown, each line
    /// naming the frequency (`at ω = … rad/s: …`); empty when they were
    /// found or not asked for.
    pub warnings: Vec<String>,
}

impl ResponsePoint {
    /// A point that has no result, for the reason `error`.
    pub fn failed(sweep: Direction, omega: f64, probes: usize, error: String) -> ResponsePoint {
        ResponsePoint {
            sweep,
            omega,
            amplitudes: vec![f64::NAN; probes],
            phases: vec![f64::NAN; probes],
            periodic: false,
            stable: false,
            max_multiplier: f64::NAN,
            periods: 0,
            error: Some(error),
            warnings: Vec::new(),
        }
    }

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
    /// Trapezoidal steps per drive period (the largest step is T/steps; see
    /// [`PssOptions::error_controlled_grid`]).
    pub steps: usize,
    /// Where shooting on uniform steps does not converge, try the
    /// truncation-error-controlled grid (see
    /// [`PssOptions::error_controlled_grid`]).
    pub error_controlled_steps: bool,
    /// Periodicity tolerance (see [`PssOptions::tol`]).
    pub tol: f64,
    /// Solve each point by harmonic balance (see [`HbSettings`]) instead of
    /// shooting; `steps` then applies to the fallback only.
    pub harmonic_balance: Option<HbSettings>,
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
    let mut out = Vec::with_capacity(o.omegas.len());
    let run = SegmentRun {
        direction,
        compute: 0..o.omegas.len(),
        deliver_from: 0,
        guess: None,
        point_limit: None,
    };
    sweep_segment(sys, probes, o, &run, &mut |_, p, _| {
        on_point(p)?;
        out.push(p.clone());
        Ok(())
    })?;
    Ok(out)
}

/// The starting guess of a periodic-steady-state solve: the solution and the
/// device state at t = 0 of the previous point's orbit.
#[derive(Clone, Debug, PartialEq)]
pub struct OrbitStart {
    /// Solution at t = 0, index 0 = ground (as [`PeriodicOrbit::x0`]).
    pub x0: Vec<f64>,
    /// Device state at t = 0 (as [`PeriodicOrbit::state0`]).
    pub state0: Vec<f64>,
    /// The orbit's Fourier coefficients (harmonic balance; as
    /// [`PeriodicOrbit::spectrum`]).
    pub spectrum: Option<Spectrum>,
}

/// Receives each delivered point of [`sweep_segment`]: its sweep-order
/// index, the point, and the start of the next point (`None`: the operating
/// point).
pub type SegmentSink<'a> =
    dyn FnMut(usize, &ResponsePoint, Option<&OrbitStart>) -> Result<(), SimError> + 'a;

/// One continuation run of [`sweep_segment`].
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentRun {
    /// The sweep direction.
    pub direction: Direction,
    /// Sweep-order indices computed, in order (index 0 is the lowest ω of
    /// an up sweep and the highest of a down sweep).
    pub compute: std::ops::Range<usize>,
    /// Points with a sweep-order index below this are warm-up: computed to
    /// carry the state forward but not delivered.
    pub deliver_from: usize,
    /// Guess of the first computed point; `None` starts from the operating point.
    pub guess: Option<OrbitStart>,
    /// Time each point may take (`None`: no limit). A point that runs past
    /// it is delivered as [failed](ResponsePoint::failed) and the next point
    /// starts from the last point that succeeded (or as the first one would).
    pub point_limit: Option<TimeLimit>,
}

/// The grid of `omegas` (increasing) in the sweep order of `direction`.
pub fn sweep_order(omegas: &[f64], direction: Direction) -> Vec<f64> {
    let mut order = omegas.to_vec();
    if direction == Direction::Down {
        order.reverse();
    }
    order
}

/// Computes the points `run.compute` of one sweep direction (sweep-order
/// indices), each point starting from the previous one's orbit and the first
/// from `run.guess` (or the operating point). `on_point(index, point, start)`
/// is called for every delivered point, where `start` is the guess the next
/// point will use (`None`: the operating point). Nothing but the guess
/// carries over from one point to the next, so a run restarted at index `k`
/// with the start delivered for `k − 1` reproduces the remaining points
/// exactly. The system's [`Cancel`](crate::analysis::Cancel) stops the whole
/// run; a point that exceeds `run.point_limit` fails alone.
pub fn sweep_segment(
    sys: &mut System,
    probes: &[OutputVector],
    o: &SweepOptions,
    run: &SegmentRun,
    on_point: &mut SegmentSink,
) -> Result<(), SimError> {
    let order = sweep_order(&o.omegas, run.direction);
    if run.compute.end > order.len() {
        return Err(SimError::Analysis(format!(
            "sweep points {}..{} asked of a grid of {} points",
            run.compute.start,
            run.compute.end,
            order.len()
        )));
    }
    let mut guess = run.guess.clone();
    let outer = sys.cancel().clone();
    for k in run.compute.clone() {
        let omega = order[k];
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
        po.error_controlled_grid = o.error_controlled_steps;
        po.tol = o.tol;
        po.harmonic_balance = o.harmonic_balance.clone();
        if let Some(limit) = &run.point_limit {
            sys.set_cancel(outer.limited(limit));
        }
        let solved = periodic_steady_state_from(
            sys,
            &po,
            guess
                .as_ref()
                .map(|g| (g.x0.as_slice(), g.state0.as_slice())),
            guess.as_ref().and_then(|g| g.spectrum.as_ref()),
        );
        if run.point_limit.is_some() {
            sys.set_cancel(outer.clone());
        }
        let at = |reason: &str| format!("{reason} at ω = {omega:.6e} rad/s");
        let orbit = match solved {
            Ok(orbit) => orbit,
            // This point's own limit passed (not the run's request): it
            // fails alone, and the guess stays the last good one.
            Err(SimError::Interrupted { reason })
                if run.point_limit.is_some() && outer.check().is_ok() =>
            {
                if k >= run.deliver_from {
                    let p = ResponsePoint::failed(run.direction, omega, probes.len(), at(&reason));
                    on_point(k, &p, guess.as_ref())?;
                }
                continue;
            }
            Err(SimError::Interrupted { reason }) => {
                return Err(SimError::Interrupted {
                    reason: at(&reason),
                });
            }
            Err(e) => {
                return Err(SimError::Analysis(format!("at ω = {omega:.6e} rad/s: {e}")));
            }
        };
        let (amplitudes, phases) = measure(&orbit, probes, omega)?;
        let p = ResponsePoint {
            sweep: run.direction,
            omega,
            amplitudes,
            phases,
            periodic: orbit.periodic,
            stable: orbit.stable,
            max_multiplier: orbit.max_multiplier,
            periods: orbit.periods,
            error: None,
            warnings: orbit
                .warnings
                .iter()
                .map(|w| format!("at ω = {omega:.6e} rad/s: {w}"))
                .collect(),
        };
        let next = OrbitStart {
            x0: orbit.x0,
            state0: orbit.state0,
            spectrum: orbit.spectrum,
        };
        if k >= run.deliver_from {
            on_point(k, &p, Some(&next))?;
        }
        guess = Some(next);
    }
    Ok(())
}

/// One work unit of a segmented sweep: a contiguous run of one direction's
/// grid, computed independently of every other unit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SweepUnit {
    /// Unit number (see [`sweep_units`]).
    pub number: usize,
    /// The sweep direction.
    pub direction: Direction,
    /// Segment number within the direction, 0-based, in sweep order.
    pub segment: usize,
    /// Sweep-order indices of the delivered points.
    pub points: std::ops::Range<usize>,
    /// First sweep-order index computed: `points.start` minus the overlap
    /// (warm-up points), clamped at 0; segment 0 has no warm-up.
    pub warmup_from: usize,
}

/// Cuts each direction's sweep (in sweep order, `n_points` points) into
/// `segments` contiguous segments and numbers the units: unit
/// `d · segments + s` is segment `s` of `directions[d]`. Segment `s` holds
/// the sweep-order indices `⌊s·n/K⌋ .. ⌊(s+1)·n/K⌋` (K = `segments`); a
/// segment other than the first starts from the operating point `overlap`
/// grid points before its first point and continues through them, so that
/// its first point has a history like the single sweep's.
pub fn sweep_units(
    n_points: usize,
    directions: &[Direction],
    segments: usize,
    overlap: usize,
) -> Result<Vec<SweepUnit>, String> {
    if segments == 0 || segments > n_points {
        return Err(format!(
            "--segments {segments}: need 1 ≤ segments ≤ the number of frequencies ({n_points})"
        ));
    }
    let mut units = Vec::with_capacity(directions.len() * segments);
    for (d, &direction) in directions.iter().enumerate() {
        for s in 0..segments {
            let start = s * n_points / segments;
            let end = (s + 1) * n_points / segments;
            units.push(SweepUnit {
                number: d * segments + s,
                direction,
                segment: s,
                points: start..end,
                warmup_from: if s == 0 {
                    0
                } else {
                    start.saturating_sub(overlap)
                },
            });
        }
    }
    Ok(units)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_cover_each_direction_once_in_order() {
        let dirs = [Direction::Up, Direction::Down];
        let units = sweep_units(10, &dirs, 4, 3).unwrap();
        assert_eq!(units.len(), 8);
        for (u, unit) in units.iter().enumerate() {
            assert_eq!(unit.number, u);
            assert_eq!(unit.direction, dirs[u / 4]);
            assert_eq!(unit.segment, u % 4);
        }
        // ⌊s·10/4⌋ = 0, 2, 5, 7, 10: contiguous, covering 0..10.
        let ranges: Vec<_> = units[..4].iter().map(|u| u.points.clone()).collect();
        assert_eq!(ranges, [0..2, 2..5, 5..7, 7..10]);
        let warm: Vec<usize> = units[..4].iter().map(|u| u.warmup_from).collect();
        assert_eq!(warm, [0, 0, 2, 4]);
        assert!(sweep_units(3, &dirs, 4, 0).is_err());
        assert!(sweep_units(3, &dirs, 0, 0).is_err());
        let one = sweep_units(5, &dirs[..1], 1, 7).unwrap();
        assert_eq!(
            one,
            [SweepUnit {
                number: 0,
                direction: Direction::Up,
                segment: 0,
                points: 0..5,
                warmup_from: 0
            }]
        );
    }
}
