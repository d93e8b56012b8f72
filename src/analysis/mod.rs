//! Analyses: DC operating point, DC sweep, small-signal AC, transient and periodic
//! steady state, over a shared [`System`].

mod ac;
mod cancel;
mod dc;
mod floquet;
mod hb;
mod krylov;
mod op;
mod options;
mod pss;
mod system;
mod tran;

pub use ac::{AcOptions, AcSink, AcSpacing, AcSummary, MAX_AC_POINTS, ac_analysis};
pub use cancel::{CANCELLED, Cancel, TimeLimit};
pub use dc::{
    DcSink, DcSpacing, DcSummary, DcSweep, DcVariable, MAX_DC_POINTS, dc_sweep, sweep_values,
};
pub use hb::{
    HbOptions, HbSettings, HbSolution, HbWorkspace, Spectrum, harmonic_balance, harmonic_balance_in,
};
pub use op::{OperatingPoint, operating_point, operating_point_with};
pub use options::{
    DEFAULT_MAX_MEMORY, DEFAULT_SEED, Method, SimOptions, SolverKind, Tolerances, format_bytes,
};
pub use pss::{
    PeriodicOrbit, PssCache, PssMethod, PssOptions, periodic_steady_state,
    periodic_steady_state_cached, periodic_steady_state_from,
};
pub use system::{NewtonFailure, NewtonParams, SplitEvaluation, Stats, System};
pub use tran::{
    GEAR_WINDOW_STEPS, MAX_SWITCHES, MethodSwitch, TransientOptions, TransientResult,
    TransientSink, TransientStart, transient, transient_from, transient_with,
};
