//! Eigenvalues of small dense real matrices, with a bounded iteration count.
//!
//! Every eigenvalue in the simulator (Floquet multipliers from a monodromy
//! matrix or an Arnoldi Hessenberg matrix, the Jacobian eigenvalues of the
//! slow-flow equations) goes through [`eigenvalues`]. It checks its input,
//! scales it by a power of two, reduces it to Hessenberg form and runs the
//! double-shift QR iteration of LAPACK's `dlahqr` (faer's implementation:
//! Ahues–Tisseur deflation and an exceptional shift after every 10 sweeps
//! without deflation), which stops after [`qr_sweep_limit`] sweeps. An
//! eigenvalue that has not deflated by then is an error, never a guess.
//!
//! nalgebra's `complex_eigenvalues()` is not used: its QR iteration has no
//! iteration limit, no exceptional shift and no check for a non-finite
//! entry, so it does not return on a matrix as simple as a cyclic shift of
//! the unit vectors (n = 6, 8, 10, 12, 60: no convergence in 10⁶ sweeps) or
//! one with a NaN. faer 0.24's `Mat::eigenvalues()` runs the same QR but
//! discards its non-convergence flag (its `Err` means a non-finite entry
//! only) and returns, for eigenvalues it did not find, what its output
//! held: zeros, or above n = 75 stale shifts; hence the NaN sentinels and
//! the `dlahqr` path at every size below.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{ComputeEigenvectors, EvdParams, evd_real, evd_scratch};
use faer::{Auto, Par, Spec};
use nalgebra::{Complex, DMatrix};

/// Why [`eigenvalues`] returned no eigenvalues.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EigenError {
    /// The matrix is not square.
    #[error("the matrix is {rows} × {cols}, not square")]
    NotSquare {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
    /// An entry is NaN or infinite.
    #[error("entry ({row}, {col}) of the {dim} × {dim} matrix is {value}")]
    NonFinite {
        /// 0-based row of the first such entry (column-major order).
        row: usize,
        /// 0-based column.
        col: usize,
        /// The entry.
        value: f64,
        /// The matrix dimension.
        dim: usize,
    },
    /// The QR iteration stopped at its sweep limit with eigenvalues left
    /// undeflated.
    #[error(
        "the QR iteration did not converge in {limit} sweeps: {unresolved} of {dim} eigenvalues unresolved"
    )]
    NoConvergence {
        /// The matrix dimension.
        dim: usize,
        /// Eigenvalues not found.
        unresolved: usize,
        /// The sweep limit ([`qr_sweep_limit`]).
        limit: usize,
    },
    /// An eigenvalue, scaled back to the matrix's size, is beyond the
    /// largest finite f64 (entries within a factor n of `f64::MAX`).
    #[error("an eigenvalue of the {dim} × {dim} matrix overflows f64")]
    Overflow {
        /// The matrix dimension.
        dim: usize,
    },
}

/// Largest number of double-shift QR sweeps for an n × n matrix:
/// 30·max(10, n), LAPACK's `dlahqr` limit (faer applies it).
pub fn qr_sweep_limit(n: usize) -> usize {
    30 * n.max(10)
}

/// All n eigenvalues of the real n × n matrix `m`, complex pairs as
/// conjugates, in no particular order.
///
/// Errors: a non-square matrix, a NaN or infinite entry, an iteration that
/// leaves eigenvalues undeflated after [`qr_sweep_limit`]`(n)` sweeps, or an
/// eigenvalue that overflows. The work is O(n³) and bounded for every input.
///
/// The matrix is first scaled by the power of two that brings its largest
/// entry near 1 (exact), so entries up to `f64::MAX` do not overflow inside
/// the iteration; entries below about 1e-308 of the largest become
/// negligible there, as they are in any backward-stable answer.
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigenError> {
    let (rows, cols) = m.shape();
    if rows != cols {
        return Err(EigenError::NotSquare { rows, cols });
    }
    let n = rows;
    for col in 0..n {
        for row in 0..n {
            let value = m[(row, col)];
            if !value.is_finite() {
                return Err(EigenError::NonFinite {
                    row,
                    col,
                    value,
                    dim: n,
                });
            }
        }
    }
    let amax = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if amax == 0.0 {
        return Ok(vec![Complex::new(0.0, 0.0); n]);
    }
    // 2^−e with amax·2^−e in [0.5, 1): exact, and split in two factors so
    // that neither overflows nor underflows when amax is near an end of the
    // exponent range.
    let e = amax.log2().floor() as i32 + 1;
    let (s1, s2) = (2f64.powi(-(e / 2)), 2f64.powi(-(e - e / 2)));
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| m[(i, j)] * s1 * s2);
    // LAPACK's dlahqr at every size (faer's multishift sweeps with
    // aggressive early deflation above 75 would reuse the eigenvalue
    // vectors for its shifts): an eigenvalue is written only once deflated,
    // so one still NaN at the end was never found.
    let mut params: EvdParams = <EvdParams as Auto<f64>>::auto();
    params.schur.blocking_threshold = usize::MAX;
    let params: Spec<EvdParams, f64> = Spec::new(params);
    let mut re = faer::diag::Diag::<f64>::full(n, f64::NAN);
    let mut im = faer::diag::Diag::<f64>::full(n, f64::NAN);
    let par = Par::Seq;
    let mut mem = MemBuffer::new(evd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        par,
        params,
    ));
    evd_real(
        a.as_ref(),
        re.as_mut(),
        im.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut mem),
        params,
    )
    .map_err(|_| EigenError::NoConvergence {
        dim: n,
        unresolved: n,
        limit: qr_sweep_limit(n),
    })?;
    let (re, im) = (re.column_vector(), im.column_vector());
    let unresolved = (0..n)
        .filter(|&i| !(re[i].is_finite() && im[i].is_finite()))
        .count();
    if unresolved > 0 {
        return Err(EigenError::NoConvergence {
            dim: n,
            unresolved,
            limit: qr_sweep_limit(n),
        });
    }
    let out: Vec<Complex<f64>> = (0..n)
        .map(|i| Complex::new(re[i] / s1 / s2, im[i] / s1 / s2))
        .collect();
    if out.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(EigenError::Overflow { dim: n });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::{EigenError, eigenvalues, qr_sweep_limit};
    use nalgebra::{Complex, DMatrix};
    use std::f64::consts::PI;

    /// The n × n cyclic shift (e_j ↦ e_{j+1 mod n}): eigenvalues the n-th
    /// roots of unity, all of modulus 1, and both Francis shifts 0 (its
    /// trailing 2 × 2 block is nilpotent). nalgebra's iteration, which has
    /// no exceptional shift, does not deflate it: `Schur::try_new` with 10⁶
    /// sweeps returns `None` for n = 6, 8, 10, 12 and 60 (measured), and
    /// `complex_eigenvalues()`, which has no limit, does not return.
    fn cyclic(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| if i == (j + 1) % n { 1.0 } else { 0.0 })
    }

    /// Runs `f` on another thread and fails the test if it has not returned
    /// after `secs` seconds (a hang guard, not a timing: the computations
    /// below take milliseconds).
    fn returns_within<T: Send + 'static>(secs: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || tx.send(f()).ok());
        rx.recv_timeout(std::time::Duration::from_secs(secs))
            .expect("the eigenvalue computation did not return")
    }

    #[test]
    fn cyclic_shifts_give_the_roots_of_unity() {
        for n in [3, 10, 17, 60, 64, 100] {
            let ev = returns_within(60, move || eigenvalues(&cyclic(n))).unwrap();
            assert_eq!(ev.len(), n);
            // Each root of unity e^{2πik/n} is matched by one eigenvalue
            // (simple, well-conditioned eigenvalues of a normal matrix:
            // error O(n·ε)).
            let mut used = vec![false; n];
            for k in 0..n {
                let w = Complex::from_polar(1.0, 2.0 * PI * k as f64 / n as f64);
                let (j, d) = ev
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| !used[*j])
                    .map(|(j, z)| (j, (z - w).norm()))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap();
                assert!(d < 1e-12, "n = {n}: e^(2πi·{k}/{n}) missed by {d}");
                used[j] = true;
            }
        }
    }

    /// The Arnoldi Hessenberg matrix of the 60-cell chain's Floquet
    /// estimate at ω·RC = 1.28 (tests/data/eigen, provenance in its header).
    fn chain_hessenberg() -> DMatrix<f64> {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/eigen/chain60_w1327.8_arnoldi18.txt"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let rows: Vec<Vec<f64>> = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
            .collect();
        let n = rows.len();
        assert!(rows.iter().all(|r| r.len() == n));
        DMatrix::from_fn(n, n, |i, j| rows[i][j])
    }

    #[test]
    fn chain_hessenberg_matches_an_independent_schur() {
        let h = chain_hessenberg();
        let n = h.nrows();
        assert_eq!(n, 18);
        let ev = returns_within(60, {
            let h = h.clone();
            move || eigenvalues(&h)
        })
        .unwrap();
        // floquet_max of that point, as the sweep reported it.
        let top = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!((top - 0.8828853215981974).abs() < 1e-12, "{top}");
        // nalgebra's Schur form (converges here, in 47 sweeps or fewer
        // under relative perturbations up to 1e-8): the same spectrum to
        // 1e-12 (simple eigenvalues of an 18 × 18 matrix of norm ≈ 1).
        let other = nalgebra::Schur::try_new(h.clone(), f64::EPSILON, qr_sweep_limit(n))
            .unwrap()
            .complex_eigenvalues();
        for z in other.iter() {
            let d = ev
                .iter()
                .map(|w| (w - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-12, "{z} missed by {d}");
        }
        let tr: f64 = ev.iter().map(|z| z.re).sum();
        assert!((tr - h.trace()).abs() < 1e-13, "{tr} vs {}", h.trace());
    }

    #[test]
    fn bad_input_is_an_error_naming_it() {
        let mut m = DMatrix::from_element(4, 4, 1.0);
        m[(2, 1)] = f64::NAN;
        m[(3, 3)] = f64::INFINITY;
        let e = returns_within(10, move || eigenvalues(&m)).unwrap_err();
        assert!(
            matches!(e, EigenError::NonFinite { row: 2, col: 1, dim: 4, value } if value.is_nan()),
            "{e:?}"
        );
        assert!(e.to_string().contains("(2, 1)"), "{e}");
        let e = eigenvalues(&DMatrix::from_element(2, 3, 1.0)).unwrap_err();
        assert_eq!(e, EigenError::NotSquare { rows: 2, cols: 3 });
        assert_eq!(eigenvalues(&DMatrix::zeros(0, 0)).unwrap(), vec![]);
        assert_eq!(
            eigenvalues(&DMatrix::zeros(5, 5)).unwrap(),
            vec![Complex::new(0.0, 0.0); 5]
        );
    }

    #[test]
    fn extreme_scales_are_exact_powers_of_two() {
        // diag(3, −5) rotated by 45°, scaled to 1e300 and 1e-300: the
        // eigenvalues 3s and −5s to round-off, none overflowing or flushed
        // to zero (the power-of-two scaling is exact).
        for s in [1e300, 1e-300, 1.0, 2f64.powi(-1070)] {
            let c = std::f64::consts::FRAC_1_SQRT_2;
            let q = nalgebra::Matrix2::new(c, -c, c, c);
            let d = nalgebra::Matrix2::new(3.0, 0.0, 0.0, -5.0);
            let a = q * d * q.transpose() * s;
            let m = DMatrix::from_column_slice(2, 2, a.as_slice());
            let mut ev: Vec<f64> = eigenvalues(&m).unwrap().iter().map(|z| z.re / s).collect();
            ev.sort_by(f64::total_cmp);
            // The entries −s and 4s are exact (2^-1070 included: subnormal
            // but exact), so only the iteration's round-off remains.
            assert!(
                (ev[0] + 5.0).abs() < 1e-14 && (ev[1] - 3.0).abs() < 1e-14,
                "{s}: {ev:?}"
            );
        }
        let big = DMatrix::from_element(3, 3, f64::MAX);
        assert_eq!(
            eigenvalues(&big).unwrap_err(),
            EigenError::Overflow { dim: 3 }
        );
    }
}
