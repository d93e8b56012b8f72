//! Mutual inductance (`K`): couples the branch equations of two or more
//! inductors.

use super::{AnalysisMode, Binder, Device, LoadContext};
use crate::mna::{Slot, Stamp};

/// One coupled inductor as the coupling sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledInductor {
    /// The inductor's branch-current unknown (A, from its first node to its second).
    pub branch: usize,
    /// Its inductance, H.
    pub inductance: f64,
    /// Its `IC=` current (A), used when the operating point is skipped.
    pub ic: Option<f64>,
}

/// Mutual inductance between every pair of `inductors`, M = k·sqrt(Li·Lj) (H),
/// with the dots on each inductor's first node: the flux of inductor i gains
/// Σⱼ M·iⱼ, so its branch equation v(a) − v(b) = d/dt(Li·ii + Σⱼ M·iⱼ). The
/// inductors' own terms stay with them; this device adds the mutual ones, as
/// a flux state per inductor integrated by the same formula.
#[derive(Debug, Clone)]
pub struct Mutual {
    name: String,
    inductors: Vec<CoupledInductor>,
    coefficient: f64,
    /// Matrix entry (row i, column j) per ordered pair i ≠ j, row-major.
    slots: Vec<Slot>,
    state: usize,
}

impl Mutual {
    /// A coupling of coefficient `coefficient` (|k| ≤ 1, checked by the caller)
    /// between every pair of `inductors` (at least two, distinct branches).
    pub fn new(name: impl Into<String>, inductors: Vec<CoupledInductor>, coefficient: f64) -> Self {
        Mutual {
            name: name.into(),
            inductors,
            coefficient,
            slots: Vec::new(),
            state: 0,
        }
    }

    /// M between inductors `i` and `j`, H.
    fn mutual(&self, i: usize, j: usize) -> f64 {
        self.coefficient * (self.inductors[i].inductance * self.inductors[j].inductance).sqrt()
    }

    /// The mutual flux Σⱼ≠ᵢ M·iⱼ (Wb) of inductor `i` for branch currents `current(j)`.
    fn flux(&self, i: usize, current: impl Fn(usize) -> f64) -> f64 {
        (0..self.inductors.len())
            .filter(|&j| j != i)
            .map(|j| self.mutual(i, j) * current(j))
            .sum()
    }
}

impl Device for Mutual {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        let n = self.inductors.len();
        self.slots.clear();
        for i in 0..n {
            for j in 0..n {
                if i != j {
                    let slot = b.entry(self.inductors[i].branch, self.inductors[j].branch);
                    self.slots.push(slot);
                }
            }
        }
        self.state = b.states(2 * n);
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        let n = self.inductors.len();
        let mut slot = 0;
        for i in 0..n {
            let flux = self.flux(i, |j| ctx.v(self.inductors[j].branch));
            let (c0, v) = ctx.integrate(out.state, self.state + 2 * i, flux);
            if ctx.mode == AnalysisMode::Transient {
                // Row i gains −(the linearised d/dt of Σⱼ M·iⱼ), as the
                // inductor's own row does for L·i.
                let mut linear = 0.0;
                for j in 0..n {
                    if j == i {
                        continue;
                    }
                    let req = c0 * self.mutual(i, j);
                    out.add(self.slots[slot], -req);
                    linear += req * ctx.v(self.inductors[j].branch);
                    slot += 1;
                }
                out.add_rhs(self.inductors[i].branch, v - linear);
            }
        }
    }
    fn initial_state(&self, x: &[f64], state: &mut [f64]) {
        for i in 0..self.inductors.len() {
            let flux = self.flux(i, |j| {
                let l = &self.inductors[j];
                l.ic.unwrap_or(x[l.branch])
            });
            state[self.state + 2 * i] = flux;
            state[self.state + 2 * i + 1] = 0.0;
        }
    }
    fn state_from(&self, x: &[f64], state: &mut [f64]) {
        for i in 0..self.inductors.len() {
            state[self.state + 2 * i] = self.flux(i, |j| x[self.inductors[j].branch]);
            state[self.state + 2 * i + 1] = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(l1: f64, l2: f64, k: f64) -> Mutual {
        let l = |branch, inductance| CoupledInductor {
            branch,
            inductance,
            ic: None,
        };
        Mutual::new("k1", vec![l(1, l1), l(2, l2)], k)
    }

    /// M = k·sqrt(L1·L2), and each inductor's mutual flux is M times the
    /// other's current.
    #[test]
    fn mutual_flux_is_k_sqrt_l1_l2_times_the_other_current() {
        let (l1, l2, k) = (1e-3, 4e-3, 0.5);
        let m = pair(l1, l2, k);
        let mm = k * (l1 * l2).sqrt();
        assert!((m.mutual(0, 1) - 1e-3).abs() < 1e-18);
        assert!((m.mutual(1, 0) - mm).abs() < 1e-18);
        assert!((m.flux(0, |j| [0.0, 3.0][j]) - 3.0 * mm).abs() < 1e-15);
        assert!((m.flux(1, |j| [2.0, 0.0][j]) - 2.0 * mm).abs() < 1e-15);
    }

    /// The initial state takes an inductor's IC= over the solution's current.
    #[test]
    fn initial_state_uses_ic_currents() {
        let mut m = pair(1e-3, 4e-3, 0.5);
        m.inductors[1].ic = Some(2.0);
        let x = [0.0, 1.0, 5.0];
        let mut st = [9.0; 4];
        m.initial_state(&x, &mut st);
        assert_eq!(st, [2.0 * 1e-3, 0.0, 1.0 * 1e-3, 0.0]);
        m.state_from(&x, &mut st);
        assert_eq!(st, [5.0 * 1e-3, 0.0, 1.0 * 1e-3, 0.0]);
    }
}
