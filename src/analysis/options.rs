//! Simulator options (`.options`), with SPICE defaults.

/// The time-integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The trapezoidal rule (order 2, A-stable, no numerical damping).
    Trapezoidal,
    /// Variable-step BDF2 (Gear order 2, L-stable, damps).
    Gear2,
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
    /// DC iteration limit (default 100).
    pub itl1: usize,
    /// Source-stepping / gmin-stepping iteration limit per step (default 50).
    pub itl2: usize,
    /// Transient iteration limit per time point (default 10).
    pub itl4: usize,
    /// Circuit temperature, °C (default 27).
    pub temp: f64,
    /// Nominal (model) temperature, °C (default 27).
    pub tnom: f64,
    /// Maximum number of accepted time points before the run is refused (0 = no limit).
    pub max_points: usize,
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
            itl1: 100,
            itl2: 50,
            itl4: 10,
            temp: 27.0,
            tnom: 27.0,
            max_points: 0,
        }
    }
}
