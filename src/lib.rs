//! Resona: a SPICE-compatible circuit simulator.
//!
//! Data flows netlist text → [`netlist`] (parsed deck) → [`elaborate`] (flat
//! [`circuit`]) → [`analysis::System`] (MNA pattern and solver) → analyses
//! ([`analysis::operating_point`], [`analysis::transient`]) → [`output`].
//!
//! Units are SI throughout (V, A, Ω, F, H, s); angular frequencies are in
//! rad/s except in the ideal Duffing model ([`duffing`]), where ω and time are
//! dimensionless.
//!
//! # Example
//!
//! An RC low-pass (R = 1 kΩ, C = 1 µF, RC = 1 ms) driven by a 1 V step,
//! built in Rust and checked against `1 − exp(−t/RC)`. The transient streams
//! every accepted time point to a sink; `x` is indexed by unknown, with
//! `x[0]` the ground and `x[node]` a node voltage. The same circuit is in
//! `examples/library.rs` (`cargo run --example library`).
//!
//! ```
//! use resona::analysis::{SimOptions, System, TransientOptions, transient};
//! use resona::circuit::CircuitBuilder;
//! use resona::devices::{Capacitor, Resistor, VoltageSource, Waveform};
//!
//! let mut b = CircuitBuilder::new("rc step");
//! let (inp, out) = (b.node("in"), b.node("out"));
//! let k = b.branch("v1");
//! let step = Waveform::Pulse {
//!     v1: 0.0, v2: 1.0, td: 0.0, tr: 1e-9, tf: 1e-9, pw: 1.0, per: 0.0, np: 0,
//! };
//! b.add(VoltageSource::new("v1", inp, 0, k, 0.0, Some(step)));
//! b.add(Resistor::new("r1", inp, out, 1e3));
//! b.add(Capacitor::new("c1", out, 0, 1e-6, None));
//! let mut sys = System::new(b.finish(), SimOptions::default())?;
//!
//! let mut wave: Vec<(f64, f64)> = Vec::new();
//! transient(&mut sys, &TransientOptions::new(1e-5, 3e-3), &mut |t, x| {
//!     wave.push((t, x[out]));
//!     Ok(())
//! })?;
//! let (t, v) = *wave.iter().find(|(t, _)| *t >= 1e-3).unwrap();
//! assert!((v - (1.0 - (-t / 1e-3_f64).exp())).abs() < 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// Numerical kernels index several parallel arrays at once; iterator chains
// would obscure them.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod analysis;
pub mod campaign;
pub mod circuit;
pub mod devices;
pub mod duffing;
pub mod elaborate;
pub mod error;
pub mod expr;
pub mod linalg;
pub mod measure;
pub mod mna;
pub mod netlist;
pub mod output;
pub mod plot;
pub mod run;
pub mod signal;

// The paths of this crate's modules before they moved into folders, kept for
// one release (see CHANGELOG.md, "Unreleased"); new code uses the new paths.
/// Moved to [`campaign::compare`] (this path is removed in the next release).
pub use campaign::compare;
/// Moved to [`campaign::fresp`] (this path is removed in the next release).
pub use campaign::fresp;
/// Moved to [`campaign::mc`] (this path is removed in the next release).
pub use campaign::mc;
/// Moved to [`campaign::merge`] (this path is removed in the next release).
pub use campaign::merge;
/// Moved to [`campaign::shard`] (this path is removed in the next release).
pub use campaign::shard;
/// Moved to [`campaign::slurm`] (this path is removed in the next release).
pub use campaign::slurm;
/// Moved to [`duffing::generate`] (this path is removed in the next release).
pub use duffing::generate;
/// Moved to [`elaborate::load`] (this path is removed in the next release).
pub use elaborate::load;
/// Moved to [`netlist::diag`] (this path is removed in the next release).
pub use netlist::diag;
/// Moved to [`signal::fourier`] (this path is removed in the next release).
pub use signal::fourier;
/// Moved to [`signal::response`] (this path is removed in the next release).
pub use signal::response;
