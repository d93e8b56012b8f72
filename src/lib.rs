//! Resona: a SPICE-compatible circuit simulator.

pub mod diag;
pub mod fourier;
