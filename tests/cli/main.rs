//! The resona command: run, fresp, mc, merge, plot, limits, watchdog, errors, exit codes and documented examples.
//!
//! One test binary; each module was one file of tests. Shared helpers are in `tests/common/`.

#[macro_use]
#[path = "../common/mod.rs"]
mod common;

mod cli_fresp;
mod cli_run;
mod cli_usability;
mod cli_watchdog;
mod docs_examples;
mod duffing_cli_plot;
mod errors_cli;
mod limits_run;
mod mc_cli;
mod merge_cli;
mod plot_cli;
mod plot_envelope;
mod plot_files;
mod raw_files;
