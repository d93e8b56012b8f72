//! Simulator options (`.options`), with SPICE defaults.

pub use crate::mna::SolverKind;

/// The time-integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The trapezoidal rule (order 2, A-stable, no numerical damping).
    Trapezoidal,
    /// Variable-step BDF (Gear) of order up to [`SimOptions::maxord`]:
    /// order 2 is L-stable and damps; orders 3–6 are more accurate on smooth
    /// waveforms but lose stability near the imaginary axis.
    Gear,
}

/// Tolerances and limits, as SPICE's `.options`.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Relative tolerance of voltages and currents (default 1e-3).
    pub reltol: f64,
    /// Absolute current tolerance, A (default 1e-12).
    pub abstol: f64,
    /// Absolute voltage tolerance, V (default 1e-6).
    pub vntol: f64,
    /// Charge tolerance, C (default 1e-14).
    pub chgtol: f64,
    /// Truncation-error overestimation factor (default 7).
    pub trtol: f64,
    /// Minimum conductance across junctions, S (default 1e-12).
    pub gmin: f64,
    /// Integration method (default trapezoidal).
    pub method: Method,
    /// Whether an error-controlled trapezoidal transient may switch to
    /// Gear-2 for a few steps where it detects the trapezoidal rule's
    /// growing ringing, then back (see [`crate::analysis::MethodSwitch`]).
    /// On by default; `.options method=…` turns it off, so an explicit
    /// method is followed exactly.
    pub auto_switch: bool,
    /// Highest integration order (`.options maxord`, default 2): 1 or 2 for
    /// the trapezoidal rule (1 = backward Euler throughout), 1..=6 for Gear.
    pub maxord: usize,
    /// DC iteration limit (default 100).
    pub itl1: usize,
    /// Source-stepping / gmin-stepping iteration limit per step (default 50).
    pub itl2: usize,
    /// Transient iteration limit per time point (default 10): iterations
    /// that factor the Jacobian; modified-Newton iterations have a budget of
    /// as many again.
    pub itl4: usize,
    /// Circuit temperature, °C (default 27).
    pub temp: f64,
    /// Nominal (model) temperature, °C (default 27).
    pub tnom: f64,
    /// Largest number of time points a transient may need: a run whose
    /// lower bound (TSTOP/TMAX) exceeds it is refused before it starts
    /// (`.options maxpoints`; 0 = no limit, the default).
    pub max_points: usize,
    /// Seed of the random sources (`TRNOISE`, `TRRANDOM`): `.options seed=N`,
    /// default [`DEFAULT_SEED`]. A source's values depend only on the seed and
    /// the source's name.
    pub seed: u64,
    /// Memory, bytes, that results held in memory (the waveforms of
    /// `resona run --plot`, the sampled orbits of `resona fresp`) may take,
    /// estimated as points × (vectors + 1) × 8 B; a run whose estimate
    /// exceeds it is refused up front (`.options maxmem`, default 2 GiB).
    pub max_memory: u64,
    /// Sparse LU used for the MNA matrix (default [`SolverKind::Refactor`]).
    pub solver: SolverKind,
    /// Transient Newton iterations after the first of a time point reuse
    /// that iteration's factorisation (modified Newton, `.options
    /// newton=modified`, the default) while they contract by at least
    /// [`MODIFIED_NEWTON_CONTRACTION`] per iteration; `false` (`newton=full`)
    /// refactors at every iteration, as SPICE does.
    pub modified_newton: bool,
    /// A Newton solve converges only when, besides the node voltages, every
    /// junction device's currents agree with those its previous
    /// linearisation predicts (SPICE's device test; `.options currentcheck=0`
    /// turns it off; default on).
    pub current_check: bool,
}

/// Largest per-iteration contraction of the update that modified Newton
/// accepts before the next iteration refactors: the error left after a
/// converged update is then at most 0.3/0.7 ≈ 0.43 of the tolerance.
pub const MODIFIED_NEWTON_CONTRACTION: f64 = 0.3;

/// Modified Newton counts as converged when its estimated remaining error,
/// θ/(1 − θ) times the last update (θ the contraction), is below this
/// fraction of the tolerance: a full Newton step's remaining error is
/// quadratically small, and the truncation-error estimate (divided
/// differences of the solutions) needs the modified one to be nearly as
/// small.
pub const MODIFIED_NEWTON_RESIDUAL: f64 = 0.01;

/// Default of [`SimOptions::max_memory`]: 2 GiB.
pub const DEFAULT_MAX_MEMORY: u64 = 2 << 30;

/// The seed of the random sources when `.options seed` is not given.
pub const DEFAULT_SEED: u64 = 1;

/// `bytes` for a message: `1.5 GiB`, `12.0 MiB`, `512 B`.
pub fn format_bytes(bytes: f64) -> String {
    const UNITS: [&str; 6] = ["KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    if bytes < 1024.0 {
        return format!("{bytes:.0} B");
    }
    let mut v = bytes / 1024.0;
    let mut unit = UNITS[0];
    for u in &UNITS[1..] {
        if v < 1024.0 {
            break;
        }
        v /= 1024.0;
        unit = u;
    }
    if v >= 1024.0 {
        return format!("{bytes:.3e} B");
    }
    format!("{v:.1} {unit}")
}

/// The convergence and truncation-error tolerances one solve works to (the
/// netlist's, or tighter ones an analysis chooses for its inner solves).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance of voltages and currents.
    pub reltol: f64,
    /// Absolute voltage tolerance, V.
    pub vntol: f64,
    /// Absolute current tolerance, A.
    pub abstol: f64,
    /// Truncation-error overestimation factor.
    pub trtol: f64,
}

impl SimOptions {
    /// The netlist's tolerances.
    pub fn tolerances(&self) -> Tolerances {
        Tolerances {
            reltol: self.reltol,
            vntol: self.vntol,
            abstol: self.abstol,
            trtol: self.trtol,
        }
    }

    /// The highest order the transient reaches with these options.
    pub fn max_order(&self) -> usize {
        let cap = match self.method {
            Method::Trapezoidal => 2,
            Method::Gear => crate::devices::MAX_ORDER,
        };
        self.maxord.clamp(1, cap)
    }
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            reltol: 1e-3,
            abstol: 1e-12,
            vntol: 1e-6,
            chgtol: 1e-14,
            trtol: 7.0,
            gmin: 1e-12,
            method: Method::Trapezoidal,
            auto_switch: true,
            maxord: 2,
            itl1: 100,
            itl2: 50,
            itl4: 10,
            temp: 27.0,
            tnom: 27.0,
            max_points: 0,
            seed: DEFAULT_SEED,
            max_memory: DEFAULT_MAX_MEMORY,
            solver: SolverKind::Refactor,
            modified_newton: true,
            current_check: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_are_shown_in_binary_units() {
        assert_eq!(format_bytes(512.0), "512 B");
        assert_eq!(format_bytes(1536.0), "1.5 KiB");
        assert_eq!(format_bytes(DEFAULT_MAX_MEMORY as f64), "2.0 GiB");
        assert_eq!(format_bytes(8e15), "7.1 PiB");
        assert_eq!(format_bytes(1e30), "1.000e30 B");
    }
}
