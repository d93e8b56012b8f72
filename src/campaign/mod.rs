//! The campaign wing: many simulations of one netlist, resumable, shardable, and merged.
//!
//! | module | what |
//! |---|---|
//! | [`fresp`] | frequency responses: a periodic steady state per drive frequency, swept up and down |
//! | [`compare`] | a circuit's frequency response against the ideal Duffing equations |
//! | [`mc`] | Monte Carlo and worst-case tolerance analysis |
//! | [`shard`] | which work units shard `I/N` computes |
//! | [`merge`] | the CSV files of the shards merged into the file one machine writes |
//! | [`slurm`] | a sharded campaign run as Slurm job arrays |
//! | [`journal`] | the journal of finished units next to an output file, for resuming |
//! | [`sweep`] | the words of a sweep: its direction, which sweeps, the grid `LO:HI:N` |
//!
//! Work units are independent and numbered; a unit's rows depend only on the campaign's
//! description and the unit's number, never on timing or thread count, so a resumed, sharded or
//! merged campaign writes the same bytes as one uninterrupted run.

pub mod compare;
pub mod fresp;
pub mod journal;
pub mod mc;
pub mod merge;
pub mod shard;
pub mod slurm;
pub mod sweep;
