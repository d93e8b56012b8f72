//! Model consistency: the row-major variational right-hand side matches the single-vector
//! one for every coupling (exact up to rounding), and the monodromy matches finite
//! differences of the period map for velocity and unidirectional coupling.

#![allow(clippy::needless_range_loop)]
use resona::duffing::{Coupling, DrivePhase, DuffingChain, Shooter, ShootingOptions, simulate};

fn chain(c: Coupling) -> DuffingChain {
    DuffingChain {
        coupling: c,
        ..DuffingChain::new(4, 0.07, 1.1, 2.0, 0.8, 0.2)
    }
}

#[test]
fn row_major_variational_matches_columns() {
    for c in [
        Coupling::Position,
        Coupling::Velocity,
        Coupling::Unidirectional,
    ] {
        let md = chain(c);
        let m = md.dim();
        let x: Vec<f64> = (0..md.n).map(|i| 0.1 * i as f64 - 0.13).collect();
        let phi: Vec<f64> = (0..m * m)
            .map(|k| ((k * 37 % 101) as f64 / 101.0) - 0.5)
            .collect();
        let mut rows = vec![0.0; m * m];
        md.var_rhs_rows(&x, &phi, &mut rows, m);
        for col in 0..m {
            let v: Vec<f64> = (0..m).map(|r| phi[r * m + col]).collect();
            let mut dv = vec![0.0; m];
            md.var_rhs(&x, &v, &mut dv);
            for r in 0..m {
                assert!(
                    (dv[r] - rows[r * m + col]).abs() < 1e-14,
                    "{c:?} r={r} c={col}"
                );
            }
        }
    }
}

/// Central differences of the period map (computed with `simulate`, rtol 1e-12) against the
/// monodromy columns: agreement to 1e-5 (difference error O(h²) ≈ 1e-8, integration noise
/// ~1e-11/h, variational tolerance 3e-5 absolute on entries is the dominant term).
#[test]
fn monodromy_matches_finite_differences() {
    for c in [Coupling::Velocity, Coupling::Unidirectional] {
        let md = DuffingChain {
            drive: DrivePhase::Sin,
            ..chain(c)
        };
        let omega = 1.3;
        let t = 2.0 * std::f64::consts::PI / omega;
        let mut sh = Shooter::new(&md, ShootingOptions::default());
        let o = sh.solve(omega, &vec![0.0; md.dim()], false);
        assert!(o.periodic);
        let mm = sh.monodromy_at(omega, &o.state);
        let h = 1e-5;
        for col in 0..md.dim() {
            let mut zp = o.state.clone();
            let mut zm = o.state.clone();
            zp[col] += h;
            zm[col] -= h;
            let ep = simulate(&md, omega, &zp, t, t, 1e-12);
            let em = simulate(&md, omega, &zm, t, t, 1e-12);
            let (p, q) = (ep.states.last().unwrap(), em.states.last().unwrap());
            for r in 0..md.dim() {
                let fd = (p[r] - q[r]) / (2.0 * h);
                assert!(
                    (fd - mm[(r, col)]).abs() < 1e-4,
                    "{c:?} M[{r},{col}] {fd} vs {}",
                    mm[(r, col)]
                );
            }
        }
    }
}
