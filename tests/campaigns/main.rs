//! Campaigns: circuit against equations, Monte Carlo and tolerances, shards, merge, resume, Slurm.
//!
//! One test binary; each module was one file of tests. Shared helpers are in `tests/common/`.

#[macro_use]
#[path = "../common/mod.rs"]
mod common;

mod cli_fresp_shard;
mod compare;
mod mc_pair;
mod mc_tolerance;
mod merge_fresp;
mod merge_mc;
mod resume_fresp;
mod resume_inputs;
mod slurm_campaign;
