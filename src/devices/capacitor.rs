//! Linear capacitor.

use super::{Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{ConductanceSlots, Stamp};

/// A linear capacitor between nodes `a` and `b`, capacitance in F, with an
/// optional initial voltage v(a) − v(b) used when the operating point is skipped.
#[derive(Debug, Clone)]
pub struct Capacitor {
    name: String,
    a: usize,
    b: usize,
    capacitance: f64,
    ic: Option<f64>,
    slots: ConductanceSlots,
    state: usize,
}

impl Capacitor {
    /// A capacitor of `capacitance` F between unknowns `a` and `b`.
    pub fn new(
        name: impl Into<String>,
        a: usize,
        b: usize,
        capacitance: f64,
        ic: Option<f64>,
    ) -> Self {
        Capacitor {
            name: name.into(),
            a,
            b,
            capacitance,
            ic,
            slots: ConductanceSlots::default(),
            state: 0,
        }
    }
}

impl Device for Capacitor {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        self.slots = b.conductance(self.a, self.b);
        self.state = b.states(2);
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        let v = ctx.vd(self.a, self.b);
        let q = self.capacitance * v;
        let (c0, i) = ctx.integrate(out.state, self.state, q);
        if c0 != 0.0 {
            let geq = c0 * self.capacitance;
            out.conductance(&self.slots, geq);
            out.current(self.a, self.b, i - geq * v);
        }
    }
    fn initial_state(&self, x: &[f64], state: &mut [f64]) {
        let v = self.ic.unwrap_or(x[self.a] - x[self.b]);
        state[self.state] = self.capacitance * v;
        state[self.state + 1] = 0.0;
    }
    fn state_from(&self, x: &[f64], state: &mut [f64]) {
        state[self.state] = self.capacitance * (x[self.a] - x[self.b]);
        state[self.state + 1] = 0.0;
    }
    fn initial_voltage(&self) -> Option<(usize, usize, f64)> {
        self.ic.map(|v| (self.a, self.b, v))
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.a,
            b: self.b,
            kind: EdgeKind::Capacitive,
        });
    }
    fn scale_value(&mut self, factor: f64) -> bool {
        self.capacitance *= factor;
        true
    }
}
