//! Linear current-controlled current source (F).

use super::{Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{Slot, Stamp};

/// A current gain · i(control) flows from `p` through the source to `n`, where
/// i(control) is the branch current of a voltage-defining element.
#[derive(Debug, Clone)]
pub struct Cccs {
    name: String,
    p: usize,
    n: usize,
    control: usize,
    gain: f64,
    slots: [Slot; 2],
}

impl Cccs {
    /// A CCCS with current gain `gain` (A/A), controlled by branch unknown `control`.
    pub fn new(name: impl Into<String>, p: usize, n: usize, control: usize, gain: f64) -> Self {
        Cccs {
            name: name.into(),
            p,
            n,
            control,
            gain,
            slots: [Slot::default(); 2],
        }
    }
}

impl Device for Cccs {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        self.slots = [b.entry(self.p, self.control), b.entry(self.n, self.control)];
    }
    fn load(&mut self, _ctx: &LoadContext, out: &mut Stamp) {
        out.add(self.slots[0], self.gain);
        out.add(self.slots[1], -self.gain);
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.p,
            b: self.n,
            kind: EdgeKind::CurrentSource,
        });
    }
    fn scale_value(&mut self, factor: f64) -> bool {
        self.gain *= factor;
        true
    }
}
