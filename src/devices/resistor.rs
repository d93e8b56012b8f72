//! Linear resistor.

use super::{Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{ConductanceSlots, Stamp};

/// A linear resistor between nodes `a` and `b`, resistance in Ω.
#[derive(Debug, Clone)]
pub struct Resistor {
    name: String,
    a: usize,
    b: usize,
    resistance: f64,
    slots: ConductanceSlots,
}

impl Resistor {
    /// A resistor of `resistance` Ω (non-zero) between unknowns `a` and `b`.
    pub fn new(name: impl Into<String>, a: usize, b: usize, resistance: f64) -> Self {
        Resistor {
            name: name.into(),
            a,
            b,
            resistance,
            slots: ConductanceSlots::default(),
        }
    }
    /// Resistance in Ω.
    pub fn resistance(&self) -> f64 {
        self.resistance
    }
}

impl Device for Resistor {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        self.slots = b.conductance(self.a, self.b);
    }
    fn load(&mut self, _ctx: &LoadContext, out: &mut Stamp) {
        out.conductance(&self.slots, 1.0 / self.resistance);
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.a,
            b: self.b,
            kind: EdgeKind::Conductive,
        });
    }
    fn scale_value(&mut self, factor: f64) -> bool {
        self.resistance *= factor;
        true
    }
}
