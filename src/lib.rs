//! Resona: a SPICE-compatible circuit simulator.
//!
//! Data flows netlist text → [`netlist`] (parsed deck) → [`elaborate`] (flat
//! [`circuit`]) → [`analysis::System`] (MNA pattern and solver) → analyses
//! ([`analysis::operating_point`], [`analysis::transient`]) → [`output`].

// Numerical kernels index several parallel arrays at once; iterator chains
// would obscure them.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod circuit;
pub mod compare;
pub mod devices;
pub mod diag;
pub mod duffing;
pub mod elaborate;
pub mod error;
pub mod expr;
pub mod fourier;
pub mod fresp;
pub mod generate;
pub mod load;
pub mod mna;
pub mod netlist;
pub mod output;
pub mod plot;
pub mod progress;
pub mod response;
