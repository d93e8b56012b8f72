//! Analyses: DC operating point, transient and periodic steady state, over a
//! shared [`System`].

mod op;
mod options;
mod pss;
mod system;
mod tran;

pub use op::{OperatingPoint, operating_point};
pub use options::{DEFAULT_MAX_MEMORY, Method, SimOptions, SolverKind, format_bytes};
pub use pss::{PeriodicOrbit, PssOptions, periodic_steady_state};
pub use system::{NewtonFailure, NewtonParams, Stats, System};
pub use tran::{
    TransientOptions, TransientResult, TransientSink, TransientStart, transient, transient_from,
};
