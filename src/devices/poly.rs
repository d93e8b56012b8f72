//! SPICE2 polynomial controlled sources (E/G/F/H `POLY(n)`): the output is a
//! polynomial in n controlling voltages or branch currents, with SPICE2's
//! term order — the constant, the n linear terms, then the quadratic terms
//! x1², x1·x2, …, x1·xn, x2², x2·x3, …, xn², then the cubic terms in the same
//! (lexicographic) order, and so on for as many coefficients as given.

use super::{Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{Slot, Stamp};

/// What the polynomial drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolyKind {
    /// v(p) − v(n) = P (V) with branch-current unknown `branch` (E, H).
    Voltage {
        /// Branch-current unknown.
        branch: usize,
    },
    /// A current P (A) from `p` through the source to `n` (G, F).
    Current,
}

/// One controlling quantity: `x[plus] − x[minus]` (a voltage difference, or a
/// branch current with `minus` = 0).
pub type PolyControl = (usize, usize);

/// A polynomial controlled source.
#[derive(Debug, Clone)]
pub struct PolySource {
    name: String,
    p: usize,
    n: usize,
    kind: PolyKind,
    controls: Vec<PolyControl>,
    /// Per coefficient: the control indices multiplied (empty = constant).
    terms: Vec<Vec<usize>>,
    coeffs: Vec<f64>,
    branch_slots: [Slot; 4],
    control_slots: Vec<[Slot; 4]>,
    x: Vec<f64>,
    grad: Vec<f64>,
}

/// The control-index lists of the first `count` SPICE2 polynomial terms in
/// `n` variables.
pub fn spice2_terms(n: usize, count: usize) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = vec![Vec::new()];
    let mut degree = 1;
    while out.len() < count && n > 0 {
        // Non-decreasing index tuples of length `degree`, lexicographic.
        let mut idx = vec![0usize; degree];
        loop {
            out.push(idx.clone());
            if out.len() >= count {
                break;
            }
            // Next non-decreasing tuple.
            let mut k = degree;
            while k > 0 && idx[k - 1] == n - 1 {
                k -= 1;
            }
            if k == 0 {
                break;
            }
            idx[k - 1] += 1;
            let v = idx[k - 1];
            idx[k..degree].fill(v);
        }
        degree += 1;
    }
    out.truncate(count);
    out
}

impl PolySource {
    /// A polynomial source with `coeffs` in SPICE2 order. A one-dimensional
    /// polynomial with a single coefficient is SPICE2's shorthand for the
    /// linear gain (constant 0).
    pub fn new(
        name: impl Into<String>,
        p: usize,
        n: usize,
        kind: PolyKind,
        controls: Vec<PolyControl>,
        coeffs: Vec<f64>,
    ) -> Self {
        let coeffs = if controls.len() == 1 && coeffs.len() == 1 {
            vec![0.0, coeffs[0]]
        } else {
            coeffs
        };
        let terms = spice2_terms(controls.len(), coeffs.len());
        let m = controls.len();
        PolySource {
            name: name.into(),
            p,
            n,
            kind,
            control_slots: vec![[Slot::default(); 4]; m],
            controls,
            terms,
            coeffs,
            branch_slots: [Slot::default(); 4],
            x: vec![0.0; m],
            grad: vec![0.0; m],
        }
    }

    /// The polynomial's value at the control values `x`, its gradient written to `grad`.
    pub fn eval(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let mut f = 0.0;
        for (c, t) in self.coeffs.iter().zip(&self.terms) {
            if *c == 0.0 {
                continue;
            }
            let prod: f64 = t.iter().map(|&i| x[i]).product();
            f += c * prod;
            // d/dx_i of the product: for each position, the product of the others.
            for (pos, &i) in t.iter().enumerate() {
                let others: f64 = t
                    .iter()
                    .enumerate()
                    .filter(|(q, _)| *q != pos)
                    .map(|(_, &j)| x[j])
                    .product();
                grad[i] += c * others;
            }
        }
        f
    }
}

impl Device for PolySource {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        let (row_a, row_b) = match self.kind {
            PolyKind::Voltage { branch } => {
                self.branch_slots = [
                    b.entry(self.p, branch),
                    b.entry(self.n, branch),
                    b.entry(branch, self.p),
                    b.entry(branch, self.n),
                ];
                (branch, 0)
            }
            PolyKind::Current => (self.p, self.n),
        };
        for (k, &(plus, minus)) in self.controls.iter().enumerate() {
            self.control_slots[k] = [
                b.entry(row_a, plus),
                b.entry(row_a, minus),
                b.entry(row_b, plus),
                b.entry(row_b, minus),
            ];
        }
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        for (k, &(plus, minus)) in self.controls.iter().enumerate() {
            self.x[k] = ctx.x[plus] - ctx.x[minus];
        }
        let mut grad = std::mem::take(&mut self.grad);
        let f = self.eval(&self.x, &mut grad);
        let constant = f - grad.iter().zip(&self.x).map(|(g, x)| g * x).sum::<f64>();
        match self.kind {
            PolyKind::Voltage { branch } => {
                let [pk, nk, kp, kn] = self.branch_slots;
                out.add(pk, 1.0);
                out.add(nk, -1.0);
                out.add(kp, 1.0);
                out.add(kn, -1.0);
                for (s, g) in self.control_slots.iter().zip(&grad) {
                    out.add(s[0], -g);
                    out.add(s[1], *g);
                }
                out.add_rhs(branch, constant);
            }
            PolyKind::Current => {
                for (s, &g) in self.control_slots.iter().zip(&grad) {
                    out.add(s[0], g);
                    out.add(s[1], -g);
                    out.add(s[2], -g);
                    out.add(s[3], g);
                }
                out.current(self.p, self.n, constant);
            }
        }
        self.grad = grad;
    }
    fn is_nonlinear(&self) -> bool {
        self.terms
            .iter()
            .zip(&self.coeffs)
            .any(|(t, c)| t.len() > 1 && *c != 0.0)
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.p,
            b: self.n,
            kind: match self.kind {
                PolyKind::Voltage { .. } => EdgeKind::VoltageDefining,
                // Controlled by its own terminal voltages: it may conduct.
                PolyKind::Current
                    if self.controls.iter().any(|&(a, b)| {
                        [a, b]
                            .iter()
                            .any(|&u| u != 0 && (u == self.p || u == self.n))
                    }) =>
                {
                    EdgeKind::Conductive
                }
                PolyKind::Current => EdgeKind::CurrentSource,
            },
        });
    }
    fn branch(&self) -> Option<usize> {
        match self.kind {
            PolyKind::Voltage { branch } => Some(branch),
            PolyKind::Current => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spice2_term_order() {
        let t = spice2_terms(2, 10);
        let want: Vec<Vec<usize>> = vec![
            vec![],
            vec![0],
            vec![1],
            vec![0, 0],
            vec![0, 1],
            vec![1, 1],
            vec![0, 0, 0],
            vec![0, 0, 1],
            vec![0, 1, 1],
            vec![1, 1, 1],
        ];
        assert_eq!(t, want);
        let t3 = spice2_terms(3, 10);
        assert_eq!(
            t3[4..10],
            [
                vec![0, 0],
                vec![0, 1],
                vec![0, 2],
                vec![1, 1],
                vec![1, 2],
                vec![2, 2]
            ]
        );
    }

    #[test]
    fn value_and_exact_gradient() {
        // 1 + 2a + 3b + 4a² + 5ab + 6b²
        let p = PolySource::new(
            "e",
            1,
            0,
            PolyKind::Current,
            vec![(1, 0), (2, 0)],
            vec![1., 2., 3., 4., 5., 6.],
        );
        let (a, b) = (0.3, -1.7);
        let mut g = [0.0; 2];
        let f = p.eval(&[a, b], &mut g);
        assert!(
            (f - (1.0 + 2.0 * a + 3.0 * b + 4.0 * a * a + 5.0 * a * b + 6.0 * b * b)).abs() < 1e-12
        );
        assert!((g[0] - (2.0 + 8.0 * a + 5.0 * b)).abs() < 1e-12);
        assert!((g[1] - (3.0 + 5.0 * a + 12.0 * b)).abs() < 1e-12);
        // POLY(1) with one coefficient is a gain.
        let q = PolySource::new("e", 1, 0, PolyKind::Current, vec![(1, 0)], vec![2.5]);
        assert_eq!(q.eval(&[2.0], &mut [0.0]), 5.0);
    }
}
