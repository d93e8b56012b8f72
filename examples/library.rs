//! Using Resona as a library: an RC low-pass driven by a 1 V step, built in
//! Rust, integrated by the transient analysis and checked against the closed
//! form `v(out) = 1 − exp(−t/RC)`.
//!
//! Run with `cargo run --example library`; it exits non-zero if any sampled
//! value is further than 1 mV from the closed form.

use resona::analysis::{SimOptions, System, TransientOptions, transient};
use resona::circuit::CircuitBuilder;
use resona::devices::{Capacitor, Resistor, VoltageSource, Waveform};
use std::process::ExitCode;

/// R = 1 kΩ, C = 1 µF: RC = 1 ms.
pub const R: f64 = 1e3;
pub const C: f64 = 1e-6;

/// Builds the circuit `V1 in 0 PULSE(0 1 0 1n 1n 1 0)`, `R1 in out 1k`,
/// `C1 out 0 1u`, runs `.tran 10u 5m` and returns the accepted time points
/// with the value of `v(out)` at each.
pub fn rc_step() -> Result<(Vec<f64>, Vec<f64>), Box<dyn std::error::Error>> {
    let mut b = CircuitBuilder::new("rc low-pass step");
    let (inp, out) = (b.node("in"), b.node("out"));
    let k = b.branch("v1");
    let step = Waveform::Pulse {
        v1: 0.0,
        v2: 1.0,
        td: 0.0,
        tr: 1e-9,
        tf: 1e-9,
        pw: 1.0,
        per: 0.0,
        np: 0,
    };
    b.add(VoltageSource::new("v1", inp, 0, k, 0.0, Some(step)));
    b.add(Resistor::new("r1", inp, out, R));
    b.add(Capacitor::new("c1", out, 0, C, None));
    let mut sys = System::new(b.finish(), SimOptions::default())?;
    let (mut times, mut values) = (Vec::new(), Vec::new());
    // The sink sees every accepted time point; `x` is indexed by unknown
    // (x[0] is ground), so `x[out]` is the voltage of node `out`.
    transient(&mut sys, &TransientOptions::new(1e-5, 5e-3), &mut |t, x| {
        times.push(t);
        values.push(x[out]);
        Ok(())
    })?;
    Ok((times, values))
}

/// Linear interpolation of the waveform (`times`, `values`) at `t`.
pub fn value_at(times: &[f64], values: &[f64], t: f64) -> f64 {
    let k = times.partition_point(|&s| s < t).clamp(1, times.len() - 1);
    let (t0, t1) = (times[k - 1], times[k]);
    let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
    values[k - 1] + w * (values[k] - values[k - 1])
}

fn main() -> ExitCode {
    let (times, values) = match rc_step() {
        Ok(w) => w,
        Err(e) => {
            eprintln!("transient failed: {e}");
            return ExitCode::FAILURE;
        }
    };
    let rc = R * C;
    println!("{} time points; RC = {rc:e} s", times.len());
    println!(
        "{:>10} {:>12} {:>12} {:>10}",
        "t/RC", "v(out)", "1-exp(-t/RC)", "error"
    );
    let mut worst: f64 = 0.0;
    for m in [0.5, 1.0, 2.0, 3.0, 4.0] {
        let t = m * rc;
        let got = value_at(&times, &values, t);
        let want = 1.0 - (-t / rc).exp();
        worst = worst.max((got - want).abs());
        println!("{m:>10} {got:>12.6} {want:>12.6} {:>10.2e}", got - want);
    }
    if worst > 1e-3 {
        eprintln!("error {worst:e} V exceeds 1 mV");
        return ExitCode::FAILURE;
    }
    println!("largest error {worst:.2e} V");
    ExitCode::SUCCESS
}
