//! The linear-solver seam: symbolic analysis once per pattern, numeric
//! refactorisation per Newton iteration, solve in place. Devices never see it.

use super::MatrixPattern;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{LuSymbolicParams, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};

/// Why a linear solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// The matrix is (numerically) singular; `unknown` is the 1-based index of
    /// an unknown whose solution came out non-finite, when known.
    #[error("singular matrix")]
    Singular {
        /// An unknown whose value could not be determined (1-based), if found.
        unknown: Option<usize>,
    },
    /// The symbolic analysis failed (out of memory, or structurally singular).
    #[error("sparse LU analysis failed: {0}")]
    Analysis(String),
}

/// The sparse LU behind every analysis (`.options solver=`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverKind {
    /// Pivot-reusing left-looking LU (AMD order from faer, KLU-style
    /// refactorisation on the stored pivot sequence); the default.
    Refactor,
    /// faer's sparse LU: symbolic analysis once, partial pivoting at every
    /// numeric factorisation (slower, the reference).
    Faer,
}

/// A new solver of `kind` for matrices of `pattern` (symbolic analysis done):
/// every analysis builds its LUs here, so `.options solver=` reaches them all.
pub fn new_solver(
    kind: SolverKind,
    pattern: &MatrixPattern,
) -> Result<Box<dyn LinearSolver>, SolverError> {
    Ok(match kind {
        SolverKind::Refactor => Box::new(super::RefactorLu::new(pattern)?),
        SolverKind::Faer => Box::new(SparseLuSolver::new(pattern)?),
    })
}

/// A linear solver for one fixed sparsity pattern.
pub trait LinearSolver: Send {
    /// Factors the matrix with the given values (length `nnz + 1`, last is trash).
    fn factor(&mut self, values: &[f64]) -> Result<(), SolverError>;
    /// Solves in place: on entry `rhs[1..=n]` is the right-hand side, on exit the
    /// solution; `rhs[0]` (ground) is left untouched.
    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), SolverError>;
    /// [`LinearSolver::solve`] without iterative refinement: one forward and
    /// one backward substitution. For corrections inside an iteration that
    /// itself removes the solve's error (a Newton step from a residual).
    fn solve_unrefined(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        self.solve(rhs)
    }
    /// Forgets any pivot sequence kept from earlier factorisations, so the
    /// next factorisation (and every result after it) depends only on the
    /// matrices from then on. No-op for solvers that keep none.
    fn forget_pivots(&mut self) {}
}

/// faer's sparse LU with COLAMD ordering and partial pivoting: analysed once,
/// refactored per iteration without allocating.
pub struct SparseLuSolver {
    n: usize,
    nnz: usize,
    symbolic_matrix: SymbolicSparseColMat<usize>,
    symbolic_lu: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
    factored: bool,
    /// The factored matrix's values, for the residual of iterative refinement.
    values: Vec<f64>,
    /// Scratch: the right-hand side, the residual and its row scales.
    b: Vec<f64>,
    residual: Vec<f64>,
    scale: Vec<f64>,
}

impl SparseLuSolver {
    /// Runs the symbolic analysis of `pattern`.
    pub fn new(pattern: &MatrixPattern) -> Result<Self, SolverError> {
        let n = pattern.size();
        let symbolic_matrix = SymbolicSparseColMat::<usize>::new_checked(
            n,
            n,
            pattern.col_ptr().to_vec(),
            None,
            pattern.row_idx().to_vec(),
        );
        let symbolic_lu = factorize_symbolic_lu(symbolic_matrix.rb(), LuSymbolicParams::default())
            .map_err(|e| SolverError::Analysis(format!("{e:?}")))?;
        let factor_req: StackReq =
            symbolic_lu.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default());
        let solve_req: StackReq = symbolic_lu.solve_in_place_scratch::<f64>(1, Par::Seq);
        Ok(SparseLuSolver {
            n,
            nnz: pattern.nnz(),
            symbolic_matrix,
            symbolic_lu,
            numeric: NumericLu::new(),
            factor_mem: MemBuffer::new(factor_req),
            solve_mem: MemBuffer::new(solve_req),
            factored: false,
            values: Vec::new(),
            b: vec![0.0; n],
            residual: vec![0.0; n],
            scale: vec![0.0; n],
        })
    }
}

use faer::reborrow::Reborrow;

/// Sets `residual` to r = b − A·x for the CSC matrix (`cp`, `ri`, `values`)
/// and the solution `x`; returns whether any row's residual exceeds 64 ε of
/// its scale |b| + |A|·|x| (`scale` is scratch).
pub(super) fn refine_residual(
    (cp, ri, values): (&[usize], &[usize], &[f64]),
    b: &[f64],
    x: &[f64],
    residual: &mut [f64],
    scale: &mut [f64],
) -> bool {
    residual.copy_from_slice(b);
    for (s, b) in scale.iter_mut().zip(b) {
        *s = b.abs();
    }
    for (c, &xc) in x.iter().enumerate() {
        for k in cp[c]..cp[c + 1] {
            let a = values[k] * xc;
            residual[ri[k]] -= a;
            scale[ri[k]] += a.abs();
        }
    }
    let tol = 64.0 * f64::EPSILON;
    residual
        .iter()
        .zip(scale.iter())
        .any(|(r, s)| r.abs() > tol * s)
}

impl LinearSolver for SparseLuSolver {
    fn factor(&mut self, values: &[f64]) -> Result<(), SolverError> {
        self.factored = false;
        if self.n == 0 {
            self.factored = true;
            return Ok(());
        }
        let a = SparseColMatRef::new(self.symbolic_matrix.rb(), &values[..self.nnz]);
        let stack = MemStack::new(&mut self.factor_mem);
        match self.symbolic_lu.factorize_numeric_lu(
            &mut self.numeric,
            a,
            Par::Seq,
            stack,
            Default::default(),
        ) {
            Ok(_) => {
                self.values.clear();
                self.values.extend_from_slice(&values[..self.nnz]);
                self.factored = true;
                Ok(())
            }
            Err(_) => Err(SolverError::Singular { unknown: None }),
        }
    }

    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        if !self.factored {
            return Err(SolverError::Singular { unknown: None });
        }
        if self.n == 0 {
            return Ok(());
        }
        let lu = faer::sparse::linalg::lu::LuRef::new_unchecked(&self.symbolic_lu, &self.numeric);
        self.b.copy_from_slice(&rhs[1..=self.n]);
        let b = MatMut::from_column_major_slice_mut(&mut rhs[1..=self.n], self.n, 1);
        let stack = MemStack::new(&mut self.solve_mem);
        lu.solve_in_place_with_conj(Conj::No, b, Par::Seq, stack);
        // Iterative refinement: MNA matrices of macromodels mix conductances
        // from 1e-12 to 1e6 S and gains of 1e6, and one LU solve can leave a
        // residual far above round-off (seen on the AD633 model: 1e-4 of the
        // output). While the residual r = b − A·x exceeds 64 ε of the row's
        // scale |b| + |A|·|x|, solve A·d = r and add d (at most twice).
        for _ in 0..2 {
            let a = (
                self.symbolic_matrix.col_ptr(),
                self.symbolic_matrix.row_idx(),
                &self.values[..],
            );
            if !refine_residual(
                a,
                &self.b,
                &rhs[1..=self.n],
                &mut self.residual,
                &mut self.scale,
            ) {
                break;
            }
            let d = MatMut::from_column_major_slice_mut(&mut self.residual, self.n, 1);
            let stack = MemStack::new(&mut self.solve_mem);
            lu.solve_in_place_with_conj(Conj::No, d, Par::Seq, stack);
            for (x, d) in rhs[1..=self.n].iter_mut().zip(&self.residual) {
                *x += d;
            }
        }
        if let Some(k) = rhs[1..=self.n].iter().position(|v| !v.is_finite()) {
            return Err(SolverError::Singular {
                unknown: Some(k + 1),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mna::PatternBuilder;

    #[test]
    fn solves_small_system_and_refactors() {
        // [2 1; 1 3] x = [3; 5] -> x = [0.8, 1.4]
        let mut p = PatternBuilder::new(2);
        let s11 = p.entry(1, 1);
        let s12 = p.entry(1, 2);
        let s21 = p.entry(2, 1);
        let s22 = p.entry(2, 2);
        let g = p.entry(0, 1);
        let pat = p.finish();
        let mut solver = SparseLuSolver::new(&pat).unwrap();
        let mut v = pat.new_values();
        for (s, x) in [(s11, 2.0), (s12, 1.0), (s21, 1.0), (s22, 3.0), (g, 99.0)] {
            v[pat.value_index(s)] += x;
        }
        solver.factor(&v).unwrap();
        let mut rhs = vec![0.0, 3.0, 5.0];
        solver.solve(&mut rhs).unwrap();
        assert!((rhs[1] - 0.8).abs() < 1e-14 && (rhs[2] - 1.4).abs() < 1e-14);
        // refactor with new numbers, same pattern: [0 1; 1 0] needs pivoting
        v.iter_mut().for_each(|x| *x = 0.0);
        v[pat.value_index(s12)] = 1.0;
        v[pat.value_index(s21)] = 1.0;
        solver.factor(&v).unwrap();
        let mut rhs = vec![0.0, 7.0, -2.0];
        solver.solve(&mut rhs).unwrap();
        assert!((rhs[1] + 2.0).abs() < 1e-14 && (rhs[2] - 7.0).abs() < 1e-14);
    }

    #[test]
    fn singular_matrix_is_reported() {
        let mut p = PatternBuilder::new(2);
        let s11 = p.entry(1, 1);
        let s12 = p.entry(1, 2);
        let s21 = p.entry(2, 1);
        let s22 = p.entry(2, 2);
        let pat = p.finish();
        let mut solver = SparseLuSolver::new(&pat).unwrap();
        let mut v = pat.new_values();
        for (s, x) in [(s11, 1.0), (s12, 1.0), (s21, 1.0), (s22, 1.0)] {
            v[pat.value_index(s)] += x;
        }
        let r = solver.factor(&v).and_then(|_| {
            let mut rhs = vec![0.0, 1.0, 2.0];
            solver.solve(&mut rhs)
        });
        assert!(matches!(r, Err(SolverError::Singular { .. })));
    }
}
