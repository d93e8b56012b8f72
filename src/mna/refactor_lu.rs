//! Sparse LU that keeps its pivot sequence: a left-looking (Gilbert–Peierls)
//! factorisation with threshold partial pivoting, then numeric
//! refactorisations that reuse the column order, the row pivots and the
//! structure of L and U (as KLU's `klu_refactor` does).
//!
//! Factors P·A·Q = L·U with L unit lower triangular. The column order Q is
//! the approximate minimum degree order of A + Aᵀ (faer's AMD), computed once
//! per pattern: it keeps fill low when most pivots stay on the diagonal, as
//! they do in MNA matrices (COLAMD, which orders for any row pivots, gave
//! 7× the fill on the vendor-model chain). A full factorisation chooses
//! each pivot by the threshold rule of KLU: the diagonal entry when its
//! magnitude is at least [`PIVOT_THRESHOLD`] times the column's largest
//! candidate, the largest candidate otherwise. A refactorisation does no
//! search; it recomputes the numbers on the stored structure and falls back
//! to a full factorisation when a pivot has become smaller than
//! [`REFACTOR_THRESHOLD`] times the largest entry below it (the stored
//! pivot sequence would then lose accuracy), or is zero.

use super::MatrixPattern;
use super::solver::{LinearSolver, SolverError};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::amd;

/// Diagonal preference of the full factorisation. KLU's default is 1e-3;
/// on the vendor-model chain (conductances from 1e-12 to 1e6 S, gains of
/// 1e6) that moves two thirds of the pivots off the diagonal and fills L·U
/// with 4× the entries of 1e-9 (48,800 against 13,200 at n = 10); iterative
/// refinement in [`LinearSolver::solve`] recovers the accuracy small pivots
/// cost (waveforms agree to 3e-12 V with either threshold).
pub const PIVOT_THRESHOLD: f64 = 1e-9;
/// A refactorisation pivot below this fraction of its column's largest
/// sub-diagonal magnitude triggers a new pivot search. Set near the round-off
/// floor (ngspice's absolute `pivtol` is 1e-13): a new search picks a new
/// structure, and on the vendor-model chain pivot sequences chosen on other
/// matrices fill L·U with 3–30× the entries of a good one (n = 60: 80,000
/// against 0.3–2.3 million); iterative refinement and the Newton iteration
/// absorb the growth a small pivot costs.
pub const REFACTOR_THRESHOLD: f64 = 1e-13;

const NONE: usize = usize::MAX;

/// The pivot-reusing sparse LU.
#[derive(Clone)]
pub struct RefactorLu {
    n: usize,
    nnz: usize,
    /// A's CSC structure (0-based).
    a_ptr: Vec<usize>,
    a_idx: Vec<usize>,
    /// Column order: step k factors column `q[k]` of A.
    q: Vec<usize>,
    /// Row pivot: step k pivots on row `p[k]` of A; `pinv` is its inverse.
    p: Vec<usize>,
    pinv: Vec<usize>,
    /// L by step, strictly lower part: rows as rows of A, values divided by the pivot.
    l_ptr: Vec<usize>,
    l_idx: Vec<usize>,
    l_val: Vec<f64>,
    /// U by step, strictly upper part: entries as step indices, stored in a
    /// topological order of the elimination.
    u_ptr: Vec<usize>,
    u_idx: Vec<usize>,
    u_val: Vec<f64>,
    /// Pivots, by step.
    diag: Vec<f64>,
    /// Whether the structure (p, L, U) is valid for a refactorisation.
    have_structure: bool,
    factored: bool,
    /// Dense work vector indexed by row of A (all zeros between columns).
    work: Vec<f64>,
    /// DFS scratch.
    mark: Vec<usize>,
    stack: Vec<usize>,
    child: Vec<usize>,
    reach: Vec<usize>,
    /// Matrix values of the last factorisation (for iterative refinement).
    values: Vec<f64>,
    b: Vec<f64>,
    residual: Vec<f64>,
    scale: Vec<f64>,
    tmp: Vec<f64>,
    /// Counters: full factorisations (with pivot search) and refactorisations.
    pub full_factorisations: usize,
    /// Numeric refactorisations on the stored pivot sequence.
    pub refactorisations: usize,
}

impl RefactorLu {
    /// Orders the pattern's columns (AMD on A + Aᵀ); the first [`LinearSolver::factor`]
    /// then chooses the pivots.
    pub fn new(pattern: &MatrixPattern) -> Result<Self, SolverError> {
        let n = pattern.size();
        let a_ptr = pattern.col_ptr().to_vec();
        let a_idx = pattern.row_idx().to_vec();
        let nnz = pattern.nnz();
        let mut q: Vec<usize> = (0..n).collect();
        if n > 0 {
            let mut perm = vec![0usize; n];
            let mut perm_inv = vec![0usize; n];
            let sym = SymbolicSparseColMatRef::new_checked(n, n, &a_ptr, None, &a_idx);
            let mut mem = MemBuffer::try_new(amd::order_scratch::<usize>(n, nnz))
                .map_err(|e| SolverError::Analysis(format!("{e:?}")))?;
            amd::order(
                &mut perm,
                &mut perm_inv,
                sym,
                amd::Control::default(),
                MemStack::new(&mut mem),
            )
            .map_err(|e| SolverError::Analysis(format!("{e:?}")))?;
            q = perm;
        }
        Ok(RefactorLu {
            n,
            nnz,
            a_ptr,
            a_idx,
            q,
            p: vec![NONE; n],
            pinv: vec![NONE; n],
            l_ptr: vec![0; n + 1],
            l_idx: Vec::new(),
            l_val: Vec::new(),
            u_ptr: vec![0; n + 1],
            u_idx: Vec::new(),
            u_val: Vec::new(),
            diag: vec![0.0; n],
            have_structure: false,
            factored: false,
            work: vec![0.0; n],
            mark: vec![NONE; n],
            stack: Vec::with_capacity(n),
            child: vec![0; n],
            reach: Vec::with_capacity(n),
            values: Vec::new(),
            b: vec![0.0; n],
            residual: vec![0.0; n],
            scale: vec![0.0; n],
            tmp: vec![0.0; n],
            full_factorisations: 0,
            refactorisations: 0,
        })
    }

    /// Non-zeros of L and U together (without the unit diagonal), after a factorisation.
    pub fn factor_nnz(&self) -> usize {
        self.l_idx.len() + self.u_idx.len() + self.n
    }

    /// Rows of A reachable from column `j`'s entries through the columns of
    /// L factored so far, in topological order (pivotal rows before the
    /// rows they update), left in `self.reach`.
    fn reach_of(&mut self, j: usize, stamp: usize) {
        self.reach.clear();
        for e in self.a_ptr[j]..self.a_ptr[j + 1] {
            let start = self.a_idx[e];
            if self.mark[start] == stamp {
                continue;
            }
            // Iterative DFS; `child[r]` is the next L entry of r's column to visit.
            self.mark[start] = stamp;
            self.stack.push(start);
            if self.pinv[start] != NONE {
                self.child[start] = self.l_ptr[self.pinv[start]];
            }
            while let Some(&r) = self.stack.last() {
                let s = self.pinv[r];
                let mut descended = false;
                if s != NONE {
                    let end = self.l_ptr[s + 1];
                    while self.child[r] < end {
                        let c = self.l_idx[self.child[r]];
                        self.child[r] += 1;
                        if self.mark[c] != stamp {
                            self.mark[c] = stamp;
                            if self.pinv[c] != NONE {
                                self.child[c] = self.l_ptr[self.pinv[c]];
                            }
                            self.stack.push(c);
                            descended = true;
                            break;
                        }
                    }
                }
                if !descended {
                    self.stack.pop();
                    self.reach.push(r);
                }
            }
        }
        // Post-order reversed is a topological order.
        self.reach.reverse();
    }

    /// Factorisation with pivot search; builds the structure.
    fn factor_full(&mut self, values: &[f64]) -> Result<(), SolverError> {
        let n = self.n;
        self.full_factorisations += 1;
        self.have_structure = false;
        self.p.iter_mut().for_each(|v| *v = NONE);
        self.pinv.iter_mut().for_each(|v| *v = NONE);
        self.mark.iter_mut().for_each(|v| *v = NONE);
        self.l_idx.clear();
        self.l_val.clear();
        self.u_idx.clear();
        self.u_val.clear();
        self.l_ptr[0] = 0;
        self.u_ptr[0] = 0;
        for k in 0..n {
            let j = self.q[k];
            self.reach_of(j, k);
            for e in self.a_ptr[j]..self.a_ptr[j + 1] {
                self.work[self.a_idx[e]] = values[e];
            }
            // Eliminate with the pivotal rows, in topological order.
            for t in 0..self.reach.len() {
                let r = self.reach[t];
                let s = self.pinv[r];
                if s == NONE {
                    continue;
                }
                let xr = self.work[r];
                if xr != 0.0 {
                    for e in self.l_ptr[s]..self.l_ptr[s + 1] {
                        self.work[self.l_idx[e]] -= self.l_val[e] * xr;
                    }
                }
            }
            // Pivot: the diagonal if large enough, else the largest candidate.
            let mut best = NONE;
            let mut best_abs = 0.0;
            for &r in &self.reach {
                if self.pinv[r] == NONE {
                    let a = self.work[r].abs();
                    if a > best_abs || best == NONE {
                        best_abs = a;
                        best = r;
                    }
                }
            }
            let diag_row = j;
            let piv = if self.pinv[diag_row] == NONE
                && self.mark[diag_row] == k
                && self.work[diag_row].abs() >= PIVOT_THRESHOLD * best_abs
                && self.work[diag_row] != 0.0
            {
                diag_row
            } else {
                best
            };
            if piv == NONE || self.work[piv] == 0.0 || !self.work[piv].is_finite() {
                for &r in &self.reach {
                    self.work[r] = 0.0;
                }
                return Err(SolverError::Singular {
                    unknown: Some(j + 1),
                });
            }
            let d = self.work[piv];
            self.diag[k] = d;
            self.p[k] = piv;
            self.pinv[piv] = k;
            for t in 0..self.reach.len() {
                let r = self.reach[t];
                let s = self.pinv[r];
                if r == piv {
                } else if s != NONE && s < k {
                    self.u_idx.push(s);
                    self.u_val.push(self.work[r]);
                } else {
                    self.l_idx.push(r);
                    self.l_val.push(self.work[r] / d);
                }
                self.work[r] = 0.0;
            }
            self.l_ptr[k + 1] = self.l_idx.len();
            self.u_ptr[k + 1] = self.u_idx.len();
        }
        self.have_structure = true;
        Ok(())
    }

    /// Numeric refactorisation on the stored structure; `false` when a pivot
    /// has become too small (the caller then searches again).
    fn refactor(&mut self, values: &[f64]) -> bool {
        let n = self.n;
        for k in 0..n {
            let j = self.q[k];
            for e in self.a_ptr[j]..self.a_ptr[j + 1] {
                self.work[self.a_idx[e]] = values[e];
            }
            for e in self.u_ptr[k]..self.u_ptr[k + 1] {
                let s = self.u_idx[e];
                let xr = self.work[self.p[s]];
                self.u_val[e] = xr;
                self.work[self.p[s]] = 0.0;
                if xr != 0.0 {
                    for f in self.l_ptr[s]..self.l_ptr[s + 1] {
                        self.work[self.l_idx[f]] -= self.l_val[f] * xr;
                    }
                }
            }
            let pr = self.p[k];
            let d = self.work[pr];
            self.work[pr] = 0.0;
            let mut below = 0.0f64;
            for e in self.l_ptr[k]..self.l_ptr[k + 1] {
                below = below.max(self.work[self.l_idx[e]].abs());
            }
            let ok = d != 0.0 && d.is_finite() && d.abs() >= REFACTOR_THRESHOLD * below;
            let inv = 1.0 / d;
            for e in self.l_ptr[k]..self.l_ptr[k + 1] {
                let r = self.l_idx[e];
                self.l_val[e] = self.work[r] * inv;
                self.work[r] = 0.0;
            }
            if !ok {
                // Clear what later columns would have scattered: nothing, the
                // work vector is clean after each column.
                return false;
            }
            self.diag[k] = d;
        }
        true
    }

    /// Solves A·x = b in place (`x` indexed by unknown, 0-based).
    fn solve_once(&mut self, x: &mut [f64]) {
        let n = self.n;
        // Forward: L·y = P·b, y_k held at x[p[k]].
        for k in 0..n {
            let xr = x[self.p[k]];
            if xr != 0.0 {
                for e in self.l_ptr[k]..self.l_ptr[k + 1] {
                    x[self.l_idx[e]] -= self.l_val[e] * xr;
                }
            }
        }
        // Backward: U·z = y, then x[q[k]] = z_k.
        for k in (0..n).rev() {
            let zk = x[self.p[k]] / self.diag[k];
            self.tmp[k] = zk;
            if zk != 0.0 {
                for e in self.u_ptr[k]..self.u_ptr[k + 1] {
                    x[self.p[self.u_idx[e]]] -= self.u_val[e] * zk;
                }
            }
        }
        for k in 0..n {
            x[self.q[k]] = self.tmp[k];
        }
    }
}

impl LinearSolver for RefactorLu {
    fn forget_pivots(&mut self) {
        self.have_structure = false;
    }

    fn factor(&mut self, values: &[f64]) -> Result<(), SolverError> {
        self.factored = false;
        if self.n == 0 {
            self.factored = true;
            return Ok(());
        }
        let values = &values[..self.nnz];
        let refactored = self.have_structure && {
            self.refactorisations += 1;
            self.refactor(values)
        };
        if !refactored {
            self.factor_full(values)?;
        }
        self.values.clear();
        self.values.extend_from_slice(values);
        self.factored = true;
        Ok(())
    }

    fn solve_unrefined(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        if !self.factored {
            return Err(SolverError::Singular { unknown: None });
        }
        let n = self.n;
        self.solve_once(&mut rhs[1..=n]);
        if let Some(k) = rhs[1..=n].iter().position(|v| !v.is_finite()) {
            return Err(SolverError::Singular {
                unknown: Some(k + 1),
            });
        }
        Ok(())
    }

    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), SolverError> {
        if !self.factored {
            return Err(SolverError::Singular { unknown: None });
        }
        let n = self.n;
        if n == 0 {
            return Ok(());
        }
        self.b.copy_from_slice(&rhs[1..=n]);
        let mut x = std::mem::take(&mut self.residual);
        x.copy_from_slice(&rhs[1..=n]);
        self.solve_once(&mut x);
        rhs[1..=n].copy_from_slice(&x);
        self.residual = x;
        // Iterative refinement while the residual exceeds 64 ε of the row's
        // scale |b| + |A|·|x| (at most twice), as in the faer-backed solver.
        for _ in 0..2 {
            let a = (&self.a_ptr[..], &self.a_idx[..], &self.values[..]);
            if !super::solver::refine_residual(
                a,
                &self.b,
                &rhs[1..=n],
                &mut self.residual,
                &mut self.scale,
            ) {
                break;
            }
            let mut d = std::mem::take(&mut self.residual);
            self.solve_once(&mut d);
            for (x, d) in rhs[1..=n].iter_mut().zip(&d) {
                *x += d;
            }
            self.residual = d;
        }
        if let Some(k) = rhs[1..=n].iter().position(|v| !v.is_finite()) {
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

    /// A random sparse matrix with a strong diagonal plus off-diagonal
    /// entries, some columns needing row exchanges; checks A·x = b to round-off
    /// after a full factorisation and after refactorisations with new values.
    #[test]
    fn factor_and_refactor_solve_random_systems() {
        let n = 40;
        let mut seed = 12345u64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 10_000) as f64 / 10_000.0
        };
        let mut pb = PatternBuilder::new(n);
        let mut entries = Vec::new();
        for i in 1..=n {
            for _ in 0..3 {
                let j = 1 + (rnd() * n as f64) as usize % n;
                entries.push((i, j, pb.entry(i, j)));
            }
            entries.push((i, i, pb.entry(i, i)));
        }
        let pat = pb.finish();
        let mut lu = RefactorLu::new(&pat).unwrap();
        for round in 0..4 {
            let mut v = pat.new_values();
            for &(i, j, s) in &entries {
                // Rows 1..5 have a zero diagonal in round 0 (pivoting needed).
                let x = if i == j {
                    if i <= 5 && round == 0 {
                        0.0
                    } else {
                        2.0 + rnd()
                    }
                } else {
                    rnd() - 0.5
                };
                v[pat.value_index(s)] += x;
            }
            let x_true: Vec<f64> = (0..=n)
                .map(|i| if i == 0 { 0.0 } else { rnd() - 0.5 })
                .collect();
            let mut b = vec![0.0; n + 1];
            for c in 1..=n {
                for r in 1..=n {
                    b[r] += pat.get(&v, r, c) * x_true[c];
                }
            }
            lu.factor(&v).unwrap();
            lu.solve(&mut b).unwrap();
            for i in 1..=n {
                assert!((b[i] - x_true[i]).abs() < 1e-10, "round {round} x[{i}]");
            }
        }
        assert!(lu.refactorisations >= 1);
    }

    #[test]
    fn singular_matrix_is_reported() {
        let mut p = PatternBuilder::new(2);
        let s: Vec<_> = [(1, 1), (1, 2), (2, 1), (2, 2)]
            .iter()
            .map(|&(i, j)| p.entry(i, j))
            .collect();
        let pat = p.finish();
        let mut lu = RefactorLu::new(&pat).unwrap();
        let mut v = pat.new_values();
        for &k in &s {
            v[pat.value_index(k)] = 1.0;
        }
        let r = lu.factor(&v).and_then(|_| lu.solve(&mut [0.0, 1.0, 2.0]));
        assert!(matches!(r, Err(SolverError::Singular { .. })));
    }
}
