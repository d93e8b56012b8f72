//! The pair with β = 1 (paper Fig. 1): two resonances and one anti-resonance of Q1, ODE vs HB.

#![allow(clippy::needless_range_loop)]
use resona::duffing::hb::HbParams;
use resona::duffing::{DuffingChain, Shooter, ShootingOptions, SweepDirection, sweep};
use resona::response::{ExtremumKind, find_extrema_refined, golden_min};

#[test]
fn two_resonances_one_antiresonance() {
    let model = DuffingChain::new(2, 0.1, 1.0, 1.0, 1.0, 0.1);
    let omegas: Vec<f64> = (0..=200).map(|k| 0.8 + 1.2 * k as f64 / 200.0).collect();
    let pts = sweep(&model, &omegas, SweepDirection::Up);
    assert!(pts.iter().all(|p| p.periodic && p.stable));
    let w: Vec<f64> = pts.iter().map(|p| p.omega).collect();
    let mut report = Vec::new();
    for i in 0..2 {
        let q: Vec<f64> = pts.iter().map(|p| p.q[i]).collect();
        let refine = |om: f64| {
            let k = w.partition_point(|&x| x < om).min(w.len() - 1);
            let mut sh = Shooter::new(&model, ShootingOptions::default());
            sh.solve(om, &pts[k].state, false).amplitudes[i] / model.f
        };
        let ex = find_extrema_refined(&w, &q, &refine, 1e-6);
        let kinds: Vec<ExtremumKind> = ex.iter().map(|e| e.kind).collect();
        assert_eq!(
            kinds,
            vec![ExtremumKind::Max, ExtremumKind::Min, ExtremumKind::Max],
            "Q{}: {ex:?}",
            i + 1
        );
        // Harmonic balance: the same extrema of A_i(ω) (single solution at β = 1).
        let p = HbParams {
            d: 0.1,
            w0sq: 1.0,
            beta: 1.0,
            delta: 1.0,
            f: 0.1,
        };
        let hb = |om: f64| {
            let s = p.solve(om);
            assert_eq!(s.len(), 1, "β = 1 has a single HB solution at ω = {om}");
            if i == 0 { s[0].a1 / p.f } else { s[0].a2 / p.f }
        };
        for e in &ex {
            let sign = if e.kind == ExtremumKind::Max {
                -1.0
            } else {
                1.0
            };
            let (wh, vh) = golden_min(&|x| sign * hb(x), e.omega - 0.05, e.omega + 0.05, 1e-9);
            let vh = sign * vh;
            report.push(format!(
                "Q{} {:?}: ODE ω={:.5} Q={:.5} | HB ω={:.5} Q={:.5}",
                i + 1,
                e.kind,
                e.omega,
                e.value,
                wh,
                vh
            ));
            // Tolerance 2e-3 in ω and 2% in Q: HB drops the third harmonic (relative size
            // ~βA²/(32ω²)... ≲ 1e-2 here) and the resulting frequency shift is second order in
            // it; the observed differences are reported below.
            assert!((e.omega - wh).abs() < 2e-3, "{}", report.last().unwrap());
            assert!(
                (e.value - vh).abs() < 0.02 * vh,
                "{}",
                report.last().unwrap()
            );
        }
    }
    for r in report {
        eprintln!("{r}");
    }
}
