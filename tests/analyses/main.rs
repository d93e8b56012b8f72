//! Devices and analyses on circuits: closed forms, ngspice goldens, vendor models, operating point, transient, periodic steady state, harmonic balance, Floquet, solvers.
//!
//! One test binary; each module was one file of tests. Shared helpers are in `tests/common/`.

#[macro_use]
#[path = "../common/mod.rs"]
mod common;

mod ac_dc_decks;
mod analytic_netlists;
mod bjt_decks;
mod cancel;
mod chain_generate;
mod cond_decks;
mod control_decks;
mod controlled_sources;
mod coupled_decks;
mod current_convergence;
mod devices;
mod digital_decks;
mod eigen_props;
mod engine_builder;
mod expr_decks;
mod floquet_chain;
mod fourier_nonuniform;
mod harmonic_balance;
mod jfet_temperature;
mod meas_decks;
mod mos_decks;
mod newton_modes;
mod passive_decks;
mod pss;
mod pss_matrix_free;
mod raw_files;
mod solvers;
mod source_decks;
mod step_decks;
mod switch_decks;
mod vendor_models;
mod vendor_pss;
