//! The ideal coupled-Duffing equations: model, integrator, shooting, sweeps, hysteresis, the harmonic-balance theory.
//!
//! One test binary; each module was one file of tests. Shared helpers are in `tests/common/`.

#[macro_use]
#[path = "../common/mod.rs"]
mod common;

mod duffing_chain;
mod duffing_hysteresis;
mod duffing_integrator;
mod duffing_linear;
mod duffing_model;
mod duffing_ode_pair;
mod duffing_pair;
mod duffing_response;
mod hb_table1;
