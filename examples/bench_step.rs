//! Benchmark: a `.step` of 8 values (the runs in parallel on the rayon pool) against the
//! same 8 runs one after another (`--param` of each value), on a diode clipper's transient
//! (a 1 kHz, 2 V sine through R into antiparallel diodes; 20 periods at TMAX = 1 µs).
//!
//!     cargo run --release --example bench_step -- [REPEATS]
//!
//! Prints the cores available, rayon's threads, the time of the `.step` deck and of the 8
//! single runs (best of REPEATS, default 3), and their ratio (sequential / `.step`: the
//! speed-up; at most the number of cores). The CSVs are not written (computation only).
//! On a shared machine the times depend on the load: quote `uptime` with them.

use resona::run::{CsvOutput, RunOptions, run_deck};
use std::time::Instant;

const DECK: &str = "\
diode clipper for bench_step
.param RL=1k
V1 in 0 SIN(0 2 1k)
R1 in out {RL}
D1 out 0 DMOD
D2 0 out DMOD
C1 out 0 10n
.model DMOD D(IS=1e-14 N=1 CJO=2p)
.tran 1u 20m 0 1u
";

const VALUES: [f64; 8] = [1e3, 2e3, 3e3, 4e3, 5e3, 6e3, 7e3, 8e3];

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .map_or(3, |a| a.parse().expect("REPEATS"));
    let dir = std::env::temp_dir().join(format!("resona-bench-step-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let single = dir.join("single.cir");
    std::fs::write(&single, format!("{DECK}.end\n")).expect("deck");
    let stepped = dir.join("stepped.cir");
    let list: Vec<String> = VALUES.iter().map(|v| v.to_string()).collect();
    std::fs::write(
        &stepped,
        format!("{DECK}.step param RL list {}\n.end\n", list.join(" ")),
    )
    .expect("deck");

    let mut best_step = f64::INFINITY;
    let mut best_seq = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..repeats {
        let t = Instant::now();
        let r = run_deck(&stepped, RunOptions::default(), &mut ()).expect(".step deck");
        best_step = best_step.min(t.elapsed().as_secs_f64());
        steps = r.stats.accepted_steps;

        let t = Instant::now();
        let mut seq_steps = 0;
        for v in VALUES {
            let opts = RunOptions {
                csv: CsvOutput::None,
                params: vec![("rl".into(), v)],
                ..RunOptions::default()
            };
            let r = run_deck(&single, opts, &mut ()).expect("single run");
            seq_steps += r.stats.accepted_steps;
        }
        best_seq = best_seq.min(t.elapsed().as_secs_f64());
        assert_eq!(seq_steps, steps, "the same work both ways");
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "cores available: {cores}, rayon threads: {}",
        rayon::current_num_threads()
    );
    println!("accepted time steps of the 8 runs: {steps}");
    println!(".step of 8 values: {best_step:.3} s (best of {repeats})");
    println!("8 single runs:     {best_seq:.3} s (best of {repeats})");
    println!(
        "ratio (8 single runs / .step): {:.2} (at most {cores})",
        best_seq / best_step
    );
    let _ = std::fs::remove_dir_all(&dir);
}
