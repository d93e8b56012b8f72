//! Harmonic-balance solutions for n = 2 against the paper's Table 1
//! (β = 20, d = 0.1, ω0² = 1, δ = 1, f = 0.1), and checks of the solver itself.
//!
//! Findings (see the printed table): the number of solutions per ω and the branch structure
//! agree with the paper; the amplitudes agree to 0.0–2.9 % for the six rows that satisfy the
//! paper's own Eq. 7b to within 6 %, and differ by 6–17 % on the three rows (ω = 2.0 upper,
//! 2.015, 2.5) that violate Eq. 7b by 15–45 %. No row satisfies Eq. 7b to better than 0.18 %
//! (checked below), so the table cannot be reproduced to its printed digits; our solutions
//! satisfy Eq. 6 to rounding. The paper's θ's are bare arctangents
//! (values modulo π, with some sign differences); ours take the quadrant from Eq. 6 (θ1 ∈ (0, π)
//! always, since f sin θ1 = dω(A1² + A2²)/A1 > 0). Our eigenvalues always have real parts
//! summing to −2d (trace of the slow-flow Jacobian, since ∂θ̇_i/∂θ_i = −d/2 at equilibrium);
//! the paper's unstable row at ω = 1.35 sums to −0.306, and it lists the ω = 2.0 upper branch as
//! stable whereas here it is an unstable focus (complex pair with positive real part), in line
//! with the ODE sweep, which finds no periodic upper-branch response for ω ∈ [1.955, 2.03].

#![allow(clippy::needless_range_loop)]
use resona::duffing::hb::HbParams;

fn p20() -> HbParams {
    HbParams {
        d: 0.1,
        w0sq: 1.0,
        beta: 20.0,
        delta: 1.0,
        f: 0.1,
    }
}

/// Paper Table 1: (ω, A1, A2, θ1, θ2, stable).
const TABLE1: [(f64, f64, f64, f64, f64, bool); 9] = [
    (1.0, 0.16076, 0.12828, 0.26899, 0.34902, true),
    (1.35, 0.25929, 0.24097, 0.73131, 0.85937, true),
    (1.35, 0.18618, 0.21345, 0.62381, -0.46827, false),
    (1.35, 0.03760, 0.10497, 0.44762, -0.07242, true),
    (1.75, 0.10911, 0.17609, 0.75379, 0.46881, true),
    (2.0, 0.25589, 0.22688, -1.42475, -1.58621, true),
    (2.015, 0.24531, 0.20141, -1.08309, -1.22100, false),
    (2.0, 0.06951, 0.03524, -0.17544, -0.27604, true),
    (2.5, 0.02513, 0.00633, -0.06684, -0.12560, true),
];

#[test]
fn table1_comparison() {
    let p = p20();
    let mut worst_a = 0.0f64;
    for &(w, a1, a2, t1, t2, st) in &TABLE1 {
        let sols = p.solve(w);
        // The nearest solution in (A1, A2).
        let s = sols
            .iter()
            .min_by(|x, y| {
                let dx = (x.a1 - a1).hypot(x.a2 - a2);
                let dy = (y.a1 - a1).hypot(y.a2 - a2);
                dx.total_cmp(&dy)
            })
            .unwrap();
        let ra1 = (s.a1 - a1) / a1;
        let ra2 = (s.a2 - a2) / a2;
        worst_a = worst_a.max(ra1.abs()).max(ra2.abs());
        let ev: Vec<String> = s
            .eigenvalues
            .iter()
            .map(|e| format!("{:.5}{:+.5}i", e.re, e.im))
            .collect();
        eprintln!(
            "ω={w:<5} ({} sol.) A1={:.5} ({:+.2}%) A2={:.5} ({:+.2}%) θ1={:.5} [paper {t1}] θ2={:.5} [paper {t2}] stable={} [paper {st}] λ={}",
            sols.len(),
            s.a1,
            100.0 * ra1,
            s.a2,
            100.0 * ra2,
            s.theta1,
            s.theta2,
            s.stable,
            ev.join(", ")
        );
        // Tolerance tied to how far the paper's row is from satisfying its own Eq. 7b
        // (`eq7b_residual`): rows consistent with Eq. 7b to < 6 % match ours to 3 %; the three
        // rows violating it by 15–45 % (ω = 2.0 upper, 2.015, 2.5) only to 20 %.
        let tol = if eq7b_residual(&p, w, a1, a2) < 0.06 {
            0.03
        } else {
            0.20
        };
        assert!(ra1.abs() < tol && ra2.abs() < tol, "ω={w}: {ra1} {ra2}");
        // Every reported solution satisfies the slow-flow equilibrium to rounding.
        for x in &sols {
            assert!(x.residual < 1e-12);
            let tr: f64 = x.eigenvalues.iter().map(|e| e.re).sum();
            assert!((tr + 2.0 * p.d).abs() < 1e-9);
        }
        // Stability agrees with the paper except at ω = 2.0 upper branch (see module docs).
        if !(w == 2.0 && a1 > 0.2) {
            assert_eq!(s.stable, st, "ω={w} A1={a1}");
        }
    }
    eprintln!(
        "largest relative amplitude deviation from Table 1: {:.2}%",
        100.0 * worst_a
    );
    // Solution counts: one at 1.0, 1.75, 2.5; three at 1.35, 2.0, 2.015.
    for (w, k) in [
        (1.0, 1),
        (1.35, 3),
        (1.75, 1),
        (2.0, 3),
        (2.015, 3),
        (2.5, 1),
    ] {
        assert_eq!(p.solve(w).len(), k, "ω={w}");
    }
}

/// Relative residual of Eq. 7b, `|A2²(u2² + d²ω²) − δ²A1²| / (δ²A1²)`, at a table row.
fn eq7b_residual(p: &HbParams, w: f64, a1: f64, a2: f64) -> f64 {
    let u2 = p.w0sq - w * w + p.delta + 0.75 * p.beta * a2 * a2;
    let lhs = a2 * a2 * (u2 * u2 + (p.d * w).powi(2));
    (lhs - p.delta * p.delta * a1 * a1).abs() / (p.delta * p.delta * a1 * a1)
}

/// The paper's rows violate Eq. 7b, `A2²(u2² + d²ω²) = δ²A1²`, by more than 0.1 %.
#[test]
fn paper_rows_are_not_exact_solutions_of_eq7b() {
    let p = p20();
    for &(w, a1, a2, ..) in &TABLE1 {
        let rel = eq7b_residual(&p, w, a1, a2);
        eprintln!("ω={w}: Eq.7b relative residual of the paper's row {rel:.2e}");
        assert!(rel > 1e-3);
    }
}

/// The analytic slow-flow Jacobian matches central finite differences (1e-6 relative).
#[test]
fn jacobian_matches_finite_differences() {
    let p = p20();
    for s in p.solve(1.35).iter().chain(p.solve(2.0).iter()) {
        let x = [s.a1, s.theta1, s.a2, s.theta2];
        let flow = |y: [f64; 4]| {
            let [pp, q, r, ss] = p.slow_flow(s.omega, y[0], y[1], y[2], y[3]);
            [pp, q / y[0], r, ss / y[2]]
        };
        let j = p.jacobian(s.omega, x[0], x[1], x[2], x[3]);
        for k in 0..4 {
            let h = 1e-6;
            let mut xp = x;
            let mut xm = x;
            xp[k] += h;
            xm[k] -= h;
            let (fp, fm) = (flow(xp), flow(xm));
            for r in 0..4 {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                assert!(
                    (fd - j[(r, k)]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "J[{r},{k}]: {fd} vs {}",
                    j[(r, k)]
                );
            }
        }
    }
}
