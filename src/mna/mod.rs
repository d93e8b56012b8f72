//! The modified-nodal-analysis system: unknown numbering, the sparsity pattern
//! (built once per circuit), the value slots devices write into, and the
//! linear-solver seam.
//!
//! Unknowns are numbered from 1; index 0 is ground. They are node voltages
//! and branch currents (voltage sources, inductors, voltage-output controlled
//! sources). A branch current flows into the element's positive terminal,
//! through it, and out of its negative terminal (SPICE convention).

mod pattern;
mod refactor_lu;
mod solver;

pub use pattern::{MatrixPattern, PatternBuilder, Slot};
pub use refactor_lu::RefactorLu;
pub use solver::{LinearSolver, SolverError, SolverKind, SparseLuSolver, new_solver};

/// Whether an unknown is a node voltage (V) or a branch current (A).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnknownKind {
    /// A node voltage, in volts.
    Voltage,
    /// A branch current, in amperes.
    Current,
}

/// Where device evaluation writes its contributions for one Newton iteration:
/// matrix values (by slot), the right-hand side (by unknown index), and the
/// device state vector (charges and their currents).
pub struct Stamp<'a> {
    map: &'a [usize],
    matrix: &'a mut [f64],
    rhs: &'a mut [f64],
    /// Present values of the state variables (charges, fluxes and their time derivatives).
    pub state: &'a mut [f64],
    /// Set by a device when it limited its junction voltages this iteration
    /// (the iterate is then not converged).
    pub limited: bool,
}

impl<'a> Stamp<'a> {
    /// Wraps the slot map, matrix values (one trash slot last), RHS (index 0 =
    /// ground) and state.
    pub fn new(
        map: &'a [usize],
        matrix: &'a mut [f64],
        rhs: &'a mut [f64],
        state: &'a mut [f64],
    ) -> Self {
        Stamp {
            map,
            matrix,
            rhs,
            state,
            limited: false,
        }
    }

    /// Adds `value` to the matrix entry held by `slot`.
    #[inline]
    pub fn add(&mut self, slot: Slot, value: f64) {
        self.matrix[self.map[slot.0]] += value;
    }

    /// Adds `value` to the right-hand side of equation `row` (0 = ground, discarded).
    #[inline]
    pub fn add_rhs(&mut self, row: usize, value: f64) {
        self.rhs[row] += value;
    }

    /// Stamps a conductance `g` between unknowns `a` and `b` held by a
    /// [`ConductanceSlots`] quadruple.
    #[inline]
    pub fn conductance(&mut self, s: &ConductanceSlots, g: f64) {
        self.add(s.aa, g);
        self.add(s.bb, g);
        self.add(s.ab, -g);
        self.add(s.ba, -g);
    }

    /// Stamps a current `i` flowing from node `a` through the device to node `b`
    /// (leaves `a`, enters `b`) as a right-hand-side contribution.
    #[inline]
    pub fn current(&mut self, a: usize, b: usize, i: f64) {
        self.rhs[a] -= i;
        self.rhs[b] += i;
    }
}

/// The four matrix slots of a two-terminal conductance between `a` and `b`.
#[derive(Clone, Copy, Debug, Default)]
pub struct ConductanceSlots {
    /// (a, a)
    pub aa: Slot,
    /// (b, b)
    pub bb: Slot,
    /// (a, b)
    pub ab: Slot,
    /// (b, a)
    pub ba: Slot,
}
