//! Resona: a SPICE-compatible circuit simulator.

pub mod analysis;
pub mod circuit;
pub mod devices;
pub mod diag;
pub mod error;
pub mod expr;
pub mod mna;
pub mod output;
