//! Linear voltage-controlled voltage source (E).

use super::{Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{Slot, Stamp};

/// v(p) − v(n) = gain · (v(cp) − v(cn)); branch current flows p → n inside.
#[derive(Debug, Clone)]
pub struct Vcvs {
    name: String,
    p: usize,
    n: usize,
    cp: usize,
    cn: usize,
    branch: usize,
    gain: f64,
    slots: [Slot; 6],
}

impl Vcvs {
    /// A VCVS with voltage gain `gain` (V/V).
    pub fn new(
        name: impl Into<String>,
        p: usize,
        n: usize,
        cp: usize,
        cn: usize,
        branch: usize,
        gain: f64,
    ) -> Self {
        Vcvs {
            name: name.into(),
            p,
            n,
            cp,
            cn,
            branch,
            gain,
            slots: [Slot::default(); 6],
        }
    }
}

impl Device for Vcvs {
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
            b.entry(k, self.cp),
            b.entry(k, self.cn),
        ];
    }
    fn load(&mut self, _ctx: &LoadContext, out: &mut Stamp) {
        let [pk, nk, kp, kn, kcp, kcn] = self.slots;
        out.add(pk, 1.0);
        out.add(nk, -1.0);
        out.add(kp, 1.0);
        out.add(kn, -1.0);
        out.add(kcp, -self.gain);
        out.add(kcn, self.gain);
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
        self.gain *= factor;
        true
    }
}
