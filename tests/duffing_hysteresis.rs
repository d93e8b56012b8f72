//! β = 20 (paper Fig. 5): up and down sweeps differ on two ω intervals; HB has three solutions
//! inside them.
use resona::duffing::hb::HbParams;
use resona::duffing::{DuffingChain, SweepDirection, sweep};
use resona::response::{find_jumps, hysteresis_intervals};

#[test]
fn two_hysteresis_intervals() {
    let model = DuffingChain::new(2, 0.1, 1.0, 20.0, 1.0, 0.1);
    let omegas: Vec<f64> = (0..=300).map(|k| 1.0 + 1.5 * k as f64 / 300.0).collect();
    let pts = sweep(&model, &omegas, SweepDirection::Both);
    let up: Vec<(f64, f64)> = pts.iter().filter(|p| p.sweep == SweepDirection::Up).map(|p| (p.omega, p.q[0])).collect();
    let down: Vec<(f64, f64)> = pts.iter().filter(|p| p.sweep == SweepDirection::Down).map(|p| (p.omega, p.q[0])).collect();
    for p in &pts {
        if !p.periodic || !p.stable {
            eprintln!("{:?} ω={:.4} periodic={} stable={} fm={}", p.sweep, p.omega, p.periodic, p.stable, p.floquet_max);
        }
    }
    let iv = hysteresis_intervals(&up, &down, 1e-3);
    eprintln!("hysteresis intervals: {iv:?}");
    let wu: Vec<f64> = up.iter().map(|p| p.0).collect();
    let qu: Vec<f64> = up.iter().map(|p| p.1).collect();
    eprintln!("up jumps: {:?}", find_jumps(&wu, &qu));
    let mut dd = down.clone();
    dd.sort_by(|a, b| a.0.total_cmp(&b.0));
    let wd: Vec<f64> = dd.iter().map(|p| p.0).collect();
    let qd: Vec<f64> = dd.iter().map(|p| p.1).collect();
    eprintln!("down jumps: {:?}", find_jumps(&wd, &qd));
    let hb = HbParams { d: 0.1, w0sq: 1.0, beta: 20.0, delta: 1.0, f: 0.1 };
    for w in [1.3, 1.45, 1.55, 1.95, 2.0, 2.03] {
        let s = hb.solve(w);
        eprintln!("HB ω={w}: {:?}", s.iter().map(|x| (x.a1 / 0.1, x.stable)).collect::<Vec<_>>());
    }
    assert_eq!(iv.len(), 2);
}
