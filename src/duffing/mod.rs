//! The ideal-equation side: `n` coupled Duffing oscillators (the paper's Eq. 1), an accurate
//! integrator, periodic steady states by shooting with Floquet stability, frequency sweeps,
//! the harmonic-balance theory for `n = 2` (paper Eq. 4–7), and the netlists of the paper's
//! analog-computer chains ([`generate`]).
//!
//! Everything here is dimensionless (time, ω); amplitudes are peak values of the
//! drive-frequency harmonic; `Q_i = A_i / f`.

pub mod generate;
pub mod hb;
pub mod integrate;
pub mod model;
pub mod shooting;
pub mod sweep;

pub use integrate::{Trajectory, simulate};
pub use model::{Coupling, DrivePhase, DuffingChain};
pub use shooting::{PeriodicOrbit, Shooter, ShootingOptions, periodic_orbit};
pub use sweep::{
    Direction, Directions, PointCallback, SweepDirection, SweepPoint, sweep, sweep_cancellable,
    sweep_with, sweep_with_callback,
};
