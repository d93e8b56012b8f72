//! Linear inductor (a branch-current unknown).

use super::{AnalysisMode, Binder, CoupledInductor, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{Slot, Stamp};

/// A linear inductor between `a` and `b`, inductance in H; its branch current
/// (A) flows from `a` through the inductor to `b`.
#[derive(Debug, Clone)]
pub struct Inductor {
    name: String,
    a: usize,
    b: usize,
    branch: usize,
    inductance: f64,
    ic: Option<f64>,
    slots: [Slot; 5],
    state: usize,
}

impl Inductor {
    /// An inductor of `inductance` H with branch unknown `branch`.
    pub fn new(
        name: impl Into<String>,
        a: usize,
        b: usize,
        branch: usize,
        inductance: f64,
        ic: Option<f64>,
    ) -> Self {
        Inductor {
            name: name.into(),
            a,
            b,
            branch,
            inductance,
            ic,
            slots: [Slot::default(); 5],
            state: 0,
        }
    }
}

impl Device for Inductor {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        let k = self.branch;
        self.slots = [
            b.entry(self.a, k),
            b.entry(self.b, k),
            b.entry(k, self.a),
            b.entry(k, self.b),
            b.entry(k, k),
        ];
        self.state = b.states(2);
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        let [ak, bk, ka, kb, kk] = self.slots;
        out.add(ak, 1.0);
        out.add(bk, -1.0);
        out.add(ka, 1.0);
        out.add(kb, -1.0);
        let i = ctx.v(self.branch);
        let flux = self.inductance * i;
        let (c0, v) = ctx.integrate(out.state, self.state, flux);
        if ctx.mode == AnalysisMode::Transient {
            // v(a) − v(b) − c0·L·i = v − c0·L·i  (linearised flux derivative)
            let req = c0 * self.inductance;
            out.add(kk, -req);
            out.add_rhs(self.branch, v - req * i);
        }
    }
    fn initial_state(&self, x: &[f64], state: &mut [f64]) {
        let i = self.ic.unwrap_or(x[self.branch]);
        state[self.state] = self.inductance * i;
        state[self.state + 1] = 0.0;
    }
    fn state_from(&self, x: &[f64], state: &mut [f64]) {
        state[self.state] = self.inductance * x[self.branch];
        state[self.state + 1] = 0.0;
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.a,
            b: self.b,
            kind: EdgeKind::Inductive,
        });
    }
    fn branch(&self) -> Option<usize> {
        Some(self.branch)
    }
    fn coupled_inductor(&self) -> Option<CoupledInductor> {
        Some(CoupledInductor {
            branch: self.branch,
            inductance: self.inductance,
            ic: self.ic,
        })
    }
    fn scale_value(&mut self, factor: f64) -> bool {
        self.inductance *= factor;
        true
    }
}
