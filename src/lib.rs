//! Resona: a SPICE-compatible circuit simulator.

pub mod diag;
pub mod mna;
pub mod devices;
pub mod analysis;
pub mod circuit;
pub mod error;
pub mod output;
