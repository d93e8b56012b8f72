//! Analyses: DC operating point and transient, over a shared [`System`].

mod op;
mod options;
mod system;
mod tran;

pub use op::{OperatingPoint, operating_point};
pub use options::{Method, SimOptions};
pub use system::{NewtonFailure, NewtonParams, Stats, System};
pub use tran::{TransientOptions, TransientResult, TransientSink, transient};
