//! Linear voltage-controlled current source (G).

use super::{Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{Slot, Stamp};

/// A current gm · (v(cp) − v(cn)) flows from `p` through the source to `n`.
#[derive(Debug, Clone)]
pub struct Vccs {
    name: String,
    p: usize,
    n: usize,
    cp: usize,
    cn: usize,
    gm: f64,
    slots: [Slot; 4],
}

impl Vccs {
    /// A VCCS with transconductance `gm` (S).
    pub fn new(name: impl Into<String>, p: usize, n: usize, cp: usize, cn: usize, gm: f64) -> Self {
        Vccs {
            name: name.into(),
            p,
            n,
            cp,
            cn,
            gm,
            slots: [Slot::default(); 4],
        }
    }
}

impl Device for Vccs {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        self.slots = [
            b.entry(self.p, self.cp),
            b.entry(self.p, self.cn),
            b.entry(self.n, self.cp),
            b.entry(self.n, self.cn),
        ];
    }
    fn load(&mut self, _ctx: &LoadContext, out: &mut Stamp) {
        let [pcp, pcn, ncp, ncn] = self.slots;
        out.add(pcp, self.gm);
        out.add(pcn, -self.gm);
        out.add(ncp, -self.gm);
        out.add(ncn, self.gm);
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.p,
            b: self.n,
            // Controlled by its own terminal voltages (G1 a 0 a 0 1m is a
            // conductance): it may conduct.
            kind: if [self.cp, self.cn]
                .iter()
                .any(|&u| u != 0 && (u == self.p || u == self.n))
            {
                EdgeKind::Conductive
            } else {
                EdgeKind::CurrentSource
            },
        });
    }
    fn scale_value(&mut self, factor: f64) -> bool {
        self.gm *= factor;
        true
    }
}
