//! Property tests of the bounded eigenvalue routine (`resona::linalg::eigenvalues`)
//! on random and adversarial matrices: every input ends in `Ok` or `Err` (no
//! panic, no hang), and where the answer is well conditioned it is right.

use nalgebra::{Complex, DMatrix};
use proptest::prelude::*;
use resona::linalg::{EigenError, eigenvalues};

/// Frobenius norm, without overflow or underflow of the squares.
fn fro(m: &DMatrix<f64>) -> f64 {
    let big = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if big == 0.0 {
        return 0.0;
    }
    big * m.iter().map(|x| (x / big).powi(2)).sum::<f64>().sqrt()
}

/// Checks every answer must pass: n values, finite, non-real ones in
/// conjugate pairs, and their sum the trace. A backward-stable method
/// returns the exact eigenvalues of A + E with ‖E‖ ≲ c·n·ε·‖A‖; the trace
/// then moves by at most n·‖E‖, hence the bound 64·n²·ε·‖A‖_F, plus n
/// subnormal spacings (2^-1074 each) for values scaled back below 1e-308.
fn check_ok(m: &DMatrix<f64>, ev: &[Complex<f64>]) -> Result<(), TestCaseError> {
    let n = m.nrows();
    prop_assert_eq!(ev.len(), n);
    prop_assert!(ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
    let up = ev.iter().filter(|z| z.im > 0.0).count();
    let down = ev.iter().filter(|z| z.im < 0.0).count();
    prop_assert_eq!(up, down, "unpaired complex eigenvalues: {:?}", ev);
    let sum: f64 = ev.iter().map(|z| z.re).sum();
    let bound = 64.0 * (n * n) as f64 * f64::EPSILON * fro(m) + n as f64 * 2f64.powi(-1074);
    prop_assert!(
        (sum - m.trace()).abs() <= bound,
        "Σλ = {} vs trace {} (bound {})",
        sum,
        m.trace(),
        bound
    );
    Ok(())
}

/// Ok, checked; or a convergence error (allowed, never a panic or a hang).
fn ok_or_no_convergence(m: &DMatrix<f64>) -> Result<(), TestCaseError> {
    match eigenvalues(m) {
        Ok(ev) => check_ok(m, &ev),
        Err(EigenError::NoConvergence { .. }) | Err(EigenError::Overflow { .. }) => Ok(()),
        Err(e) => Err(TestCaseError::fail(format!("unexpected error {e}"))),
    }
}

/// A random orthogonal matrix (Q of the QR of a random matrix).
fn orthogonal(n: usize, seed: &[f64]) -> DMatrix<f64> {
    let a = DMatrix::from_fn(n, n, |i, j| {
        seed[(i * n + j) % seed.len()] + (i == j) as u8 as f64
    });
    a.qr().q()
}

/// Matches `got` one to one against `want` (greedy nearest), returning the
/// largest distance.
fn match_spectra(got: &[Complex<f64>], want: &[Complex<f64>]) -> f64 {
    let mut used = vec![false; got.len()];
    let mut worst = 0.0f64;
    for w in want {
        let (j, d) = got
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, z)| (j, (z - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        used[j] = true;
        worst = worst.max(d);
    }
    worst
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Random dense matrices at any scale from 1e-300 to 1e300.
    #[test]
    fn random_matrices(n in 1usize..40, scale in -300i32..300, seed in proptest::collection::vec(-1.0f64..1.0, 64)) {
        let s = 10f64.powi(scale);
        let m = DMatrix::from_fn(n, n, |i, j| s * seed[(i * 7 + j * 3) % 64]);
        let ev = eigenvalues(&m);
        prop_assert!(ev.is_ok(), "{:?}", ev);
        check_ok(&m, &ev.unwrap())?;
    }

    /// Entries whose magnitudes span 1e-300 … 1e300 in one matrix.
    #[test]
    fn huge_dynamic_range(n in 1usize..30, exps in proptest::collection::vec(-300i32..300, 64), signs in proptest::collection::vec(any::<bool>(), 64)) {
        let m = DMatrix::from_fn(n, n, |i, j| {
            let k = (i * 5 + j * 11) % 64;
            let v = 10f64.powi(exps[k]);
            if signs[k] { v } else { -v }
        });
        ok_or_no_convergence(&m)?;
    }

    /// Defective: a Jordan block λI + N, as it is and under an orthogonal
    /// similarity. The computed eigenvalues of a block of size n scatter by
    /// about (ε‖A‖)^(1/n) around λ, but their mean (the trace / n) is
    /// well conditioned.
    #[test]
    fn jordan_blocks(n in 1usize..30, lambda in -3.0f64..3.0, seed in proptest::collection::vec(-1.0f64..1.0, 64), rotate in any::<bool>()) {
        let j = DMatrix::from_fn(n, n, |r, c| if r == c { lambda } else if c == r + 1 { 1.0 } else { 0.0 });
        let m = if rotate { let q = orthogonal(n, &seed); &q * j * q.transpose() } else { j };
        let ev = eigenvalues(&m);
        prop_assert!(ev.is_ok(), "{:?}", ev);
        let ev = ev.unwrap();
        check_ok(&m, &ev)?;
        // Scatter bound: 10·(n·ε·‖A‖_F)^(1/n) (factor 10 over the first-order
        // estimate, for the constant of the perturbation expansion).
        let spread = 10.0 * (n as f64 * f64::EPSILON * fro(&m)).powf(1.0 / n as f64);
        for z in &ev {
            prop_assert!((z - Complex::new(lambda, 0.0)).norm() <= spread.max(1e-12), "{} vs λ = {} (bound {})", z, lambda, spread);
        }
    }

    /// Repeated eigenvalues of a symmetric matrix Q·D·Qᵀ (normal, so
    /// conditioned: each within 1e-12·‖A‖·n of its value).
    #[test]
    fn repeated_eigenvalues(values in proptest::collection::vec(-2i32..3, 1..25), seed in proptest::collection::vec(-1.0f64..1.0, 64)) {
        let n = values.len();
        let q = orthogonal(n, &seed);
        let d = DMatrix::from_fn(n, n, |r, c| if r == c { values[r] as f64 } else { 0.0 });
        let m = &q * d * q.transpose();
        let ev = eigenvalues(&m);
        prop_assert!(ev.is_ok(), "{:?}", ev);
        let ev = ev.unwrap();
        check_ok(&m, &ev)?;
        let want: Vec<Complex<f64>> = values.iter().map(|&v| Complex::new(v as f64, 0.0)).collect();
        let err = match_spectra(&ev, &want);
        prop_assert!(err <= 1e-12 * fro(&m).max(1.0) * n as f64, "error {}", err);
    }

    /// Companion matrices of Π(x − r_i) with well-separated real roots
    /// r_i = i + δ_i (|δ_i| < 0.25): the roots back, to 1e-6 (a companion
    /// matrix's eigenvalues are sensitive to the coefficients' round-off).
    #[test]
    fn companion_matrices(n in 1usize..9, deltas in proptest::collection::vec(-0.25f64..0.25, 9)) {
        let roots: Vec<f64> = (0..n).map(|i| i as f64 - 4.0 + deltas[i]).collect();
        // Coefficients of the monic polynomial, c[k] for x^k.
        let mut c = vec![1.0f64];
        for r in &roots {
            let mut d = vec![0.0; c.len() + 1];
            for (k, &x) in c.iter().enumerate() {
                d[k + 1] += x;
                d[k] -= r * x;
            }
            c = d;
        }
        let m = DMatrix::from_fn(n, n, |i, j| if i == 0 { -c[n - 1 - j] } else if i == j + 1 { 1.0 } else { 0.0 });
        let ev = eigenvalues(&m);
        prop_assert!(ev.is_ok(), "{:?}", ev);
        let ev = ev.unwrap();
        check_ok(&m, &ev)?;
        let want: Vec<Complex<f64>> = roots.iter().map(|&r| Complex::new(r, 0.0)).collect();
        prop_assert!(match_spectra(&ev, &want) < 1e-6, "{:?} vs {:?}", ev, roots);
    }

    /// Scaled cyclic shifts s·P (the case nalgebra's iteration never
    /// deflates): every eigenvalue of modulus |s|.
    #[test]
    fn scaled_cyclic_shifts(n in 2usize..80, scale in -200i32..200) {
        let s = 10f64.powi(scale);
        let m = DMatrix::from_fn(n, n, |i, j| if i == (j + 1) % n { s } else { 0.0 });
        let ev = eigenvalues(&m);
        prop_assert!(ev.is_ok(), "{:?}", ev);
        let ev = ev.unwrap();
        check_ok(&m, &ev)?;
        for z in &ev {
            prop_assert!((z.norm() / s - 1.0).abs() < 1e-12, "|{}| vs {}", z, s);
        }
    }

    /// Sparse random matrices (mostly zeros, some rows and columns empty).
    #[test]
    fn sparse_and_zero(n in 1usize..40, entries in proptest::collection::vec((0usize..40, 0usize..40, -1e3f64..1e3), 0..30)) {
        let mut m = DMatrix::zeros(n, n);
        for (i, j, v) in entries {
            m[(i % n, j % n)] = v;
        }
        ok_or_no_convergence(&m)?;
    }

    /// A NaN or infinite entry anywhere: an error naming the first one in
    /// column-major order.
    #[test]
    fn non_finite_entries(n in 1usize..20, at in proptest::collection::vec((0usize..20, 0usize..20, 0u8..3), 1..4)) {
        let mut m = DMatrix::from_fn(n, n, |i, j| (i as f64 - j as f64) * 0.5);
        for &(i, j, kind) in &at {
            m[(i % n, j % n)] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][kind as usize];
        }
        let first = (0..n * n).map(|k| (k % n, k / n)).find(|&(i, j)| !m[(i, j)].is_finite()).unwrap();
        match eigenvalues(&m) {
            Err(EigenError::NonFinite { row, col, dim, .. }) => {
                prop_assert_eq!((row, col, dim), (first.0, first.1, n));
            }
            other => prop_assert!(false, "{:?}", other),
        }
    }
}
