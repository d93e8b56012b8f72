//! Linear current-controlled voltage source (H).

use super::{Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{Slot, Stamp};

/// v(p) − v(n) = r · i(control); its own branch current flows p → n inside.
#[derive(Debug, Clone)]
pub struct Ccvs {
    name: String,
    p: usize,
    n: usize,
    control: usize,
    branch: usize,
    r: f64,
    slots: [Slot; 5],
}

impl Ccvs {
    /// A CCVS with transresistance `r` (Ω), controlled by branch unknown `control`.
    pub fn new(
        name: impl Into<String>,
        p: usize,
        n: usize,
        control: usize,
        branch: usize,
        r: f64,
    ) -> Self {
        Ccvs {
            name: name.into(),
            p,
            n,
            control,
            branch,
            r,
            slots: [Slot::default(); 5],
        }
    }
}

impl Device for Ccvs {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        let k = self.branch;
        self.slots = [
            b.entry(self.p, k),
            b.entry(self.n, k),
            b.entry(k, self.p),
            b.entry(k, self.n),
            b.entry(k, self.control),
        ];
    }
    fn load(&mut self, _ctx: &LoadContext, out: &mut Stamp) {
        let [pk, nk, kp, kn, kc] = self.slots;
        out.add(pk, 1.0);
        out.add(nk, -1.0);
        out.add(kp, 1.0);
        out.add(kn, -1.0);
        out.add(kc, -self.r);
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.p,
            b: self.n,
            kind: EdgeKind::VoltageDefining,
        });
    }
    fn branch(&self) -> Option<usize> {
        Some(self.branch)
    }
    fn scale_value(&mut self, factor: f64) -> bool {
        self.r *= factor;
        true
    }
}
