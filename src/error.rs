//! Errors of the simulation stages after parsing.

/// A simulation failure, with enough context to find the cause: the time
/// point, the element and the nodes involved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The circuit is malformed (structure or values), found before solving.
    #[error("{0}")]
    Circuit(String),
    /// Newton–Raphson found no DC operating point, even with gmin and source stepping.
    #[error("no DC operating point: {0}")]
    OperatingPoint(String),
    /// The transient step fell below the minimum step.
    #[error("timestep too small at t = {time:.6e} s: {detail}")]
    TimestepTooSmall {
        /// Simulation time, s.
        time: f64,
        /// Which unknowns/elements failed to converge.
        detail: String,
    },
    /// The matrix was singular.
    #[error("singular matrix{}: {detail}", time.map(|t| format!(" at t = {t:.6e} s")).unwrap_or_default())]
    Singular {
        /// Simulation time, s (None in DC).
        time: Option<f64>,
        /// The unknown that could not be determined and what touches it.
        detail: String,
    },
    /// A device produced NaN or infinity.
    #[error("non-finite value{}: {detail}", time.map(|t| format!(" at t = {t:.6e} s")).unwrap_or_default())]
    NonFinite {
        /// Simulation time, s (None in DC).
        time: Option<f64>,
        /// Which unknown or element.
        detail: String,
    },
    /// Analysis settings that cannot be run.
    #[error("{0}")]
    Analysis(String),
    /// The computation was stopped by its [`crate::analysis::Cancel`]: the
    /// flag was set from outside ("cancelled") or its deadline passed (the
    /// deadline's own text, e.g. a timeout).
    #[error("{reason}")]
    Interrupted {
        /// Why it stopped.
        reason: String,
    },
    /// The eigenvalues of a matrix could not be computed (see
    /// [`crate::linalg::eigenvalues`]).
    #[error("no eigenvalues of {what}: {source}")]
    Eigen {
        /// Which matrix.
        what: String,
        /// Why.
        source: crate::linalg::EigenError,
    },
}
