//! Resona: a SPICE-compatible circuit simulator.

pub mod diag;
pub mod duffing;
pub mod fourier;
pub mod response;
