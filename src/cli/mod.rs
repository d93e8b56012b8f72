//! Command-line subcommands.

pub mod duffing;
pub mod fourier;
pub mod hb;
