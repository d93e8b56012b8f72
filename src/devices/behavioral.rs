//! Behavioural source (ngspice `B`, PSpice `E/G … VALUE = {…}`): a voltage or
//! current given by an expression of node voltages, branch currents and time,
//! compiled once and evaluated with its exact gradient in the Newton loop.
//! `ddt(g)` and `idt(g)` inside the expression are integrated by the transient's own
//! formula (the one capacitors use), so their values are exact for that formula and
//! their Jacobian is c0·∂g/∂x and ∂g/∂x / c0.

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
    /// The value of the source's k-th [`TimeOperator`].
    Operator(usize),
}

/// What a [`TimeOperator`] computes from its argument g.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeOperatorKind {
    /// `ddt(g)`: dg/dt, per s; 0 in DC.
    Derivative,
    /// `idt(g, ic)`: ic + ∫₀ᵗ g dt; `ic` in DC.
    Integral {
        /// The value in DC and at t = 0.
        ic: f64,
    },
}

/// A `ddt` or `idt` inside a behavioural expression: its argument g compiled over the
/// source's inputs (which may include the values of earlier operators).
#[derive(Clone, Debug, PartialEq)]
pub struct TimeOperator {
    /// Derivative or integral.
    pub kind: TimeOperatorKind,
    /// The argument g.
    pub program: Program,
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
    /// `ddt`/`idt` terms, evaluated in order before the expression.
    operators: Vec<TimeOperator>,
    /// Per operator: its input slot.
    operator_slot: Vec<usize>,
    /// Per operator: its total gradient over the input slots (row-major, operators × inputs).
    operator_grad: Vec<f64>,
    /// First state slot of the operators (two per operator).
    operator_state: usize,
    /// The temperature of the last load, °C (for the initial states).
    last_temp: f64,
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
            operators: Vec::new(),
            operator_slot: Vec::new(),
            operator_grad: Vec::new(),
            operator_state: 0,
            last_temp: 27.0,
        }
    }

    /// Adds the `ddt`/`idt` terms: `operators[k]` gives the input that reads
    /// [`BehavioralInput::Operator`]`(k)`; an operator's argument may read only earlier ones.
    pub fn with_operators(mut self, operators: Vec<TimeOperator>) -> Self {
        let m = self.values.len();
        self.operator_slot = (0..operators.len())
            .map(|k| {
                (self.inputs.iter())
                    .position(|i| *i == BehavioralInput::Operator(k))
                    .unwrap_or(usize::MAX)
            })
            .collect();
        self.operator_grad = vec![0.0; operators.len() * m];
        self.operators = operators;
        self
    }

    fn set_inputs(&mut self, x: &[f64], time: f64, temp: f64) {
        for (k, inp) in self.inputs.iter().enumerate() {
            self.values[k] = match *inp {
                BehavioralInput::Unknowns { plus, minus } => x[plus] - x[minus],
                BehavioralInput::Time => time,
                BehavioralInput::Temperature => temp,
                BehavioralInput::Operator(_) => 0.0,
            };
        }
    }

    /// Evaluates operator `j`'s argument g at the current inputs; leaves its total
    /// gradient over the unknowns' input slots in `operator_grad` row `j`.
    fn operator_argument(&mut self, j: usize) -> f64 {
        let m = self.values.len();
        let g = self.operators[j]
            .program
            .eval(&self.values, &mut self.grad, &mut self.scratch);
        let n = self.operators[j].program.n_inputs();
        let (done, rest) = self.operator_grad.split_at_mut(j * m);
        let row = &mut rest[..m];
        row.fill(0.0);
        for i in 0..n {
            match self.inputs[i] {
                BehavioralInput::Unknowns { .. } => row[i] += self.grad[i],
                BehavioralInput::Operator(l) if l < j => {
                    let gi = self.grad[i];
                    if gi != 0.0 {
                        for (r, o) in row.iter_mut().zip(&done[l * m..(l + 1) * m]) {
                            *r += gi * o;
                        }
                    }
                }
                _ => {}
            }
        }
        g
    }

    /// Gives each operator its value (in its input slot) and its total gradient, in
    /// order; integrates their states through `ctx`.
    fn load_operators(&mut self, ctx: &LoadContext, state: &mut [f64]) {
        let m = self.values.len();
        for j in 0..self.operators.len() {
            let g = self.operator_argument(j);
            let slot = self.operator_state + 2 * j;
            let row = &mut self.operator_grad[j * m..(j + 1) * m];
            let value = match self.operators[j].kind {
                TimeOperatorKind::Derivative => {
                    let (c0, i) = ctx.integrate(state, slot, g);
                    row.iter_mut().for_each(|r| *r *= c0);
                    i
                }
                TimeOperatorKind::Integral { ic } => {
                    // The formula's derivative is affine in the state with slope c0:
                    // find the state y whose derivative is g.
                    let (c0, h) = ctx.integrate(state, slot, 0.0);
                    if c0 == 0.0 {
                        ctx.integrate(state, slot, ic);
                        row.fill(0.0);
                        ic
                    } else {
                        let y = (g - h) / c0;
                        ctx.integrate(state, slot, y);
                        row.iter_mut().for_each(|r| *r /= c0);
                        y
                    }
                }
            };
            let k = self.operator_slot[j];
            if k < m {
                self.values[k] = value;
            }
        }
    }

    /// The operators' states at the start of a transient from `x`: a derivative's
    /// state is g(x) with a zero derivative, an integral's is ic with derivative g(x).
    fn operator_states(&self, x: &[f64], state: &mut [f64]) {
        if self.operators.is_empty() {
            return;
        }
        let mut me = self.clone();
        me.set_inputs(x, 0.0, self.last_temp);
        for j in 0..me.operators.len() {
            let g = me.operator_argument(j);
            let slot = me.operator_state + 2 * j;
            let value = match me.operators[j].kind {
                TimeOperatorKind::Derivative => {
                    state[slot] = g;
                    state[slot + 1] = 0.0;
                    0.0
                }
                TimeOperatorKind::Integral { ic } => {
                    state[slot] = ic;
                    state[slot + 1] = g;
                    ic
                }
            };
            let k = me.operator_slot[j];
            if k < me.values.len() {
                me.values[k] = value;
            }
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
        self.operator_state = b.states(2 * self.operators.len());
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
        self.last_temp = ctx.temp;
        self.set_inputs(ctx.x, ctx.time, ctx.temp);
        if !self.operators.is_empty() {
            self.load_operators(ctx, out.state);
        }
        let mut f = self
            .program
            .eval(&self.values, &mut self.grad, &mut self.scratch);
        // Through the operators to the unknowns: ∂f/∂x += ∂f/∂op · ∂op/∂x.
        let m = self.values.len();
        for (j, &k) in self.operator_slot.iter().enumerate() {
            if k < m {
                let gk = std::mem::take(&mut self.grad[k]);
                if gk != 0.0 {
                    for (g, o) in
                        (self.grad.iter_mut()).zip(&self.operator_grad[j * m..(j + 1) * m])
                    {
                        *g += gk * o;
                    }
                }
            }
        }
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
    fn initial_state(&self, x: &[f64], state: &mut [f64]) {
        self.operator_states(x, state);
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
        // What a `ddt` differentiates is a state, as a capacitor's voltage: the transient
        // controls its truncation error there (these edges conduct nothing).
        for op in &self.operators {
            if op.kind != TimeOperatorKind::Derivative {
                continue;
            }
            for inp in &self.inputs[..op.program.n_inputs().min(self.inputs.len())] {
                if let BehavioralInput::Unknowns { plus, minus } = *inp {
                    out.push(Edge {
                        a: plus,
                        b: minus,
                        kind: EdgeKind::Capacitive,
                    });
                }
            }
        }
    }
    fn branch(&self) -> Option<usize> {
        match self.kind {
            BehavioralKind::Voltage { branch } => Some(branch),
            BehavioralKind::Current => None,
        }
    }
}
