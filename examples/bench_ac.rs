//! Benchmark: `.ac` of 1000 frequencies on the 60-cell ideal chain (what `resona gen chain
//! --n 60 --d 0.05` writes, its drive given `AC {F}` and its `.tran` replaced by `.ac lin
//! 1000`), against a target of one second.
//!
//!     cargo run --release --example bench_ac -- [N_CELLS] [POINTS]
//!
//! Prints the unknowns, the matrix non-zeros, the operating point's time, the sweep's time,
//! points per second and the ratio of the whole to the 1 s target (below 1 is within it),
//! over the best of 5 runs.

use resona::analysis::{AcOptions, AcSpacing, System, ac_analysis};
use resona::generate::{ChainSpec, chain_netlist};
use resona::load::load_str;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(60, |a| a.parse().expect("N_CELLS"));
    let points: usize = args.get(1).map_or(1000, |a| a.parse().expect("POINTS"));
    let spec = ChainSpec {
        n,
        d: 0.05,
        periods: 0,
        ..ChainSpec::default()
    };
    let mut text = String::new();
    for line in chain_netlist(&spec).expect("chain").lines() {
        if line.to_ascii_lowercase().starts_with("vdrv") {
            text.push_str("VDRV drive 0 DC 0 AC {F}\n");
        } else {
            text.push_str(line);
            text.push('\n');
        }
    }
    // ω' = 0.5 … 2.5 (RC = 0.964 ms): the band of the chain's resonances.
    let rc = spec.r * spec.c;
    let (f0, f1) = (
        0.5 / (2.0 * std::f64::consts::PI * rc),
        2.5 / (2.0 * std::f64::consts::PI * rc),
    );
    let opts = AcOptions {
        spacing: AcSpacing::Lin,
        points,
        fstart: f0,
        fstop: f1,
    };
    let mut best = f64::INFINITY;
    let mut report = String::new();
    for _ in 0..5 {
        let el = load_str(&text, "chain.cir", &[]).expect("netlist");
        let start = Instant::now();
        let mut sys = System::new(el.circuit, el.options).expect("system");
        let (unknowns, nnz) = (sys.size(), sys.nnz());
        let mut last = 0.0;
        let summary = ac_analysis(&mut sys, &opts, &mut |_, x| {
            last = x[1].norm();
            Ok(())
        })
        .expect(".ac");
        let t = start.elapsed().as_secs_f64();
        if t < best {
            best = t;
            report = format!(
                "chain n = {n}: {unknowns} unknowns, {nnz} non-zeros; {} frequencies {f0:.2} … {f1:.2} Hz (operating point by {})\n\
                 time {:.4} s (system + operating point + sweep), {:.0} points/s, {:.3} × the 1 s target",
                summary.points,
                summary.op_method,
                t,
                summary.points as f64 / t,
                t / 1.0
            );
        }
        std::hint::black_box(last);
    }
    println!("{report}");
}
