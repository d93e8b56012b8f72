//! Harmonic-balance solutions for n = 2 against the paper's Table 1
//! (β = 20, d = 0.1, ω0² = 1, δ = 1, f = 0.1).
use resona::duffing::hb::HbParams;

fn p20() -> HbParams {
    HbParams { d: 0.1, w0sq: 1.0, beta: 20.0, delta: 1.0, f: 0.1 }
}

#[test]
fn print_table() {
    let p = p20();
    for w in [1.0, 1.35, 1.75, 2.0, 2.015, 2.5] {
        for s in p.solve(w) {
            eprintln!(
                "w={w} A1={:.5} A2={:.5} th1={:.5} th2={:.5} stable={} res={:.1e} ev={:?}",
                s.a1, s.a2, s.theta1, s.theta2, s.stable, s.residual, s.eigenvalues
            );
        }
    }
}
