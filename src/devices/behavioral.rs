//! Behavioural source (ngspice `B`, PSpice `E/G … VALUE = {…}`): a voltage or
//! current given by an expression of node voltages, branch currents and time,
//! compiled once and evaluated with its exact gradient in the Newton loop.

use super::{Binder, Device, Edge, EdgeKind, LoadContext};
use crate::expr::{Program, Scratch};
use crate::mna::{Slot, Stamp};

/// One input of a behavioural expression.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BehavioralInput {
    /// `x[plus] − x[minus]`: a node voltage, a voltage difference, or a branch
    /// current (with `minus` = 0).
    Unknowns {
        /// Unknown added.
        plus: usize,
        /// Unknown subtracted (0 = none).
        minus: usize,
    },
    /// Simulation time, s (0 in DC).
    Time,
    /// Circuit temperature, °C.
    Temperature,
}

/// What the expression gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BehavioralKind {
    /// v(p) − v(n) = f (V); `branch` is the source's branch-current unknown.
    Voltage {
        /// Branch-current unknown.
        branch: usize,
    },
    /// A current f (A) flowing from `p` through the source to `n`.
    Current,
}

/// A behavioural voltage or current source.
#[derive(Debug, Clone)]
pub struct Behavioral {
    name: String,
    p: usize,
    n: usize,
    kind: BehavioralKind,
    program: Program,
    inputs: Vec<BehavioralInput>,
    branch_slots: [Slot; 4],
    /// Per input: slots for (row_a, plus), (row_a, minus), (row_b, plus), (row_b, minus).
    input_slots: Vec<[Slot; 4]>,
    scratch: Scratch,
    values: Vec<f64>,
    grad: Vec<f64>,
    /// PSpice `TABLE`: the expression's value is mapped through these
    /// (x, y) points, piecewise linearly, clamped at the ends.
    table: Option<Vec<(f64, f64)>>,
}

/// Piecewise-linear interpolation through `pts` (x increasing), clamped at
/// the ends: (value, slope).
pub fn table_lookup(pts: &[(f64, f64)], x: f64) -> (f64, f64) {
    let (first, last) = (pts[0], pts[pts.len() - 1]);
    if x <= first.0 {
        return (first.1, 0.0);
    }
    if x >= last.0 {
        return (last.1, 0.0);
    }
    let k = pts.partition_point(|p| p.0 <= x).clamp(1, pts.len() - 1);
    let ((x0, y0), (x1, y1)) = (pts[k - 1], pts[k]);
    let slope = (y1 - y0) / (x1 - x0);
    (y0 + slope * (x - x0), slope)
}

impl Behavioral {
    /// Whether the expression reads the voltage of one of its own output nodes.
    fn reads_own_terminals(&self) -> bool {
        let own = |u: usize| u != 0 && (u == self.p || u == self.n);
        self.inputs.iter().any(|i| match i {
            BehavioralInput::Unknowns { plus, minus } => own(*plus) || own(*minus),
            _ => false,
        })
    }

    /// A source computing `program` over `inputs` (input slot k of the program
    /// reads `inputs[k]`).
    pub fn new(
        name: impl Into<String>,
        p: usize,
        n: usize,
        kind: BehavioralKind,
        program: Program,
        inputs: Vec<BehavioralInput>,
    ) -> Self {
        let m = inputs.len().max(program.n_inputs());
        Behavioral {
            name: name.into(),
            p,
            n,
            kind,
            program,
            input_slots: vec![[Slot::default(); 4]; inputs.len()],
            inputs,
            branch_slots: [Slot::default(); 4],
            scratch: Scratch::new(),
            values: vec![0.0; m],
            grad: vec![0.0; m],
            table: None,
        }
    }

    /// Maps the expression's value through a PSpice `TABLE` of (x, y)
    /// points with increasing x (at least one).
    pub fn with_table(mut self, points: Vec<(f64, f64)>) -> Self {
        self.table = Some(points);
        self
    }
}

impl Device for Behavioral {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        let (row_a, row_b) = match self.kind {
            BehavioralKind::Voltage { branch } => {
                self.branch_slots = [
                    b.entry(self.p, branch),
                    b.entry(self.n, branch),
                    b.entry(branch, self.p),
                    b.entry(branch, self.n),
                ];
                (branch, 0)
            }
            BehavioralKind::Current => (self.p, self.n),
        };
        for (k, inp) in self.inputs.iter().enumerate() {
            if let BehavioralInput::Unknowns { plus, minus } = *inp {
                self.input_slots[k] = [
                    b.entry(row_a, plus),
                    b.entry(row_a, minus),
                    b.entry(row_b, plus),
                    b.entry(row_b, minus),
                ];
            }
        }
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        for (k, inp) in self.inputs.iter().enumerate() {
            self.values[k] = match *inp {
                BehavioralInput::Unknowns { plus, minus } => ctx.x[plus] - ctx.x[minus],
                BehavioralInput::Time => ctx.time,
                BehavioralInput::Temperature => ctx.temp,
            };
        }
        let mut f = self
            .program
            .eval(&self.values, &mut self.grad, &mut self.scratch);
        if let Some(t) = &self.table {
            let (y, slope) = table_lookup(t, f);
            f = y;
            self.grad.iter_mut().for_each(|g| *g *= slope);
        }
        // Linearisation: f(d) ≈ f0 + Σ g_k (d_k − d_k0); constant part f0 − Σ g_k d_k0.
        let mut constant = f;
        for (k, inp) in self.inputs.iter().enumerate() {
            if matches!(inp, BehavioralInput::Unknowns { .. }) {
                constant -= self.grad[k] * self.values[k];
            }
        }
        match self.kind {
            BehavioralKind::Voltage { branch } => {
                let [pk, nk, kp, kn] = self.branch_slots;
                out.add(pk, 1.0);
                out.add(nk, -1.0);
                out.add(kp, 1.0);
                out.add(kn, -1.0);
                for (k, s) in self.input_slots.iter().enumerate() {
                    if matches!(self.inputs[k], BehavioralInput::Unknowns { .. }) {
                        let g = self.grad[k];
                        out.add(s[0], -g);
                        out.add(s[1], g);
                    }
                }
                out.add_rhs(branch, constant);
            }
            BehavioralKind::Current => {
                for (k, s) in self.input_slots.iter().enumerate() {
                    if matches!(self.inputs[k], BehavioralInput::Unknowns { .. }) {
                        let g = self.grad[k];
                        out.add(s[0], g);
                        out.add(s[1], -g);
                        out.add(s[2], -g);
                        out.add(s[3], g);
                    }
                }
                out.current(self.p, self.n, constant);
            }
        }
    }
    fn is_nonlinear(&self) -> bool {
        true
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.p,
            b: self.n,
            kind: match self.kind {
                BehavioralKind::Voltage { .. } => EdgeKind::VoltageDefining,
                // A current that depends on its own terminal voltages may
                // conduct (I = f(V(a)) is a nonlinear conductance).
                BehavioralKind::Current if self.reads_own_terminals() => EdgeKind::Conductive,
                BehavioralKind::Current => EdgeKind::CurrentSource,
            },
        });
    }
    fn branch(&self) -> Option<usize> {
        match self.kind {
            BehavioralKind::Voltage { branch } => Some(branch),
            BehavioralKind::Current => None,
        }
    }
}
