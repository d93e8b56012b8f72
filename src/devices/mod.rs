//! Circuit devices. Each device kind lives in its own file and owns its
//! construction, its stamp pattern (`bind`) and its evaluation (`load`);
//! devices see only [`Binder`], [`LoadContext`] and [`Stamp`], never the
//! linear solver.

mod behavioral;
mod bjt;
mod capacitor;
mod cccs;
mod ccvs;
mod diode;
mod inductor;
mod isource;
mod jfet;
mod mosfet;
mod mutual;
mod poly;
mod resistor;
pub mod semiconductor;
mod switch;
mod vccs;
mod vcvs;
mod vsource;
pub mod waveform;

pub use behavioral::{
    Behavioral, BehavioralInput, BehavioralKind, TimeOperator, TimeOperatorKind, table_lookup,
};
pub use bjt::{Bjt, BjtEval, BjtModel, IGNORED_BJT_PARAMS, Substrate};
pub use capacitor::Capacitor;
pub use cccs::Cccs;
pub use ccvs::Ccvs;
pub use diode::{Diode, DiodeEval, DiodeModel};
pub use inductor::Inductor;
pub use isource::CurrentSource;
pub use jfet::{Jfet, JfetModel};
pub use mosfet::{Channel, MosGeometry, MosLevel, MosModel, Mosfet, limvds, meyer};
pub use mutual::{CoupledInductor, Mutual};
pub use poly::{PolyControl, PolyKind, PolySource, spice2_terms};
pub use resistor::Resistor;
pub use switch::{Switch, SwitchControl, SwitchModel};
pub use vccs::Vccs;
pub use vcvs::Vcvs;
pub use vsource::VoltageSource;
pub use waveform::{NoiseKey, RandomKind, SourceFunction, Waveform};

use crate::mna::{ConductanceSlots, PatternBuilder, Slot, Stamp};
pub use rustfft::num_complex::Complex64;

/// What an analysis asks a device to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnalysisMode {
    /// DC operating point: capacitors open, inductors shorted, sources at their
    /// DC (time-zero) value.
    Dc,
    /// A transient time step: charges integrated with [`Integration`].
    Transient,
}

/// Highest order of the variable-step BDF (Gear) method, as SPICE's
/// `.options maxord` allows.
pub const MAX_ORDER: usize = 6;

/// Coefficients of the integration formula for one time step: the derivative
/// of a state is `c0·q(n+1) + Σ c[j]·q(n−j) + cb·q'(n)` over the
/// `steps` accepted values q(n), q(n−1), … (newest first).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Integration {
    /// Coefficient of the new value, 1/s.
    pub c0: f64,
    /// Coefficients of the accepted values, newest first, 1/s.
    pub c: [f64; MAX_ORDER],
    /// How many accepted values the formula uses (0..=[`MAX_ORDER`]).
    pub steps: usize,
    /// Coefficient of the last accepted derivative (dimensionless).
    pub cb: f64,
}

impl Integration {
    /// Backward Euler with step `h` (s).
    pub fn backward_euler(h: f64) -> Self {
        let mut c = [0.0; MAX_ORDER];
        c[0] = -1.0 / h;
        Integration {
            c0: 1.0 / h,
            c,
            steps: 1,
            cb: 0.0,
        }
    }
    /// The trapezoidal rule with step `h` (s).
    pub fn trapezoidal(h: f64) -> Self {
        let mut c = [0.0; MAX_ORDER];
        c[0] = -2.0 / h;
        Integration {
            c0: 2.0 / h,
            c,
            steps: 1,
            cb: -1.0,
        }
    }
    /// Variable-step BDF2 (Gear-2) with step `h` and previous step `h_prev` (s).
    pub fn gear2(h: f64, h_prev: f64) -> Self {
        let r = h / h_prev;
        let mut c = [0.0; MAX_ORDER];
        c[0] = -(1.0 + r) / h;
        c[1] = r * r / ((1.0 + r) * h);
        Integration {
            c0: (1.0 + 2.0 * r) / ((1.0 + r) * h),
            c,
            steps: 2,
            cb: 0.0,
        }
    }
    /// Variable-step BDF of order `past.len()` (1..=[`MAX_ORDER`]) for the
    /// step ending at `t_new` (s), over the accepted times `past` (s, newest
    /// first): the derivative at `t_new` of the polynomial through the new
    /// point and the accepted ones. Order 2 is [`Integration::gear2`].
    pub fn bdf(t_new: f64, past: &[f64]) -> Self {
        let k = past.len();
        assert!(
            (1..=MAX_ORDER).contains(&k),
            "BDF order {k} outside 1..={MAX_ORDER}"
        );
        match k {
            1 => return Integration::backward_euler(t_new - past[0]),
            2 => return Integration::gear2(t_new - past[0], past[0] - past[1]),
            _ => {}
        }
        // Lagrange basis derivatives at t_new over the nodes t_new, past[..].
        let mut c = [0.0; MAX_ORDER];
        let c0: f64 = past.iter().map(|&t| 1.0 / (t_new - t)).sum();
        for (j, &tj) in past.iter().enumerate() {
            let mut num = 1.0;
            let mut den = tj - t_new;
            for (m, &tm) in past.iter().enumerate() {
                if m != j {
                    num *= t_new - tm;
                    den *= tj - tm;
                }
            }
            c[j] = num / den;
        }
        Integration {
            c0,
            c,
            steps: k,
            cb: 0.0,
        }
    }
    /// The derivative the formula gives for the new value `q` and the
    /// accepted values `past(j)` (q(n−j)) and last derivative `dq_prev`.
    #[inline]
    pub fn derivative(&self, q: f64, past: impl Fn(usize) -> f64, dq_prev: f64) -> f64 {
        let mut i = self.c0 * q;
        for j in 0..self.steps {
            i += self.c[j] * past(j);
        }
        i + self.cb * dq_prev
    }
}

/// Everything a device may read while it is evaluated.
pub struct LoadContext<'a> {
    /// The present Newton iterate; index 0 (ground) is 0.
    pub x: &'a [f64],
    /// DC or transient.
    pub mode: AnalysisMode,
    /// Simulation time (s); 0 in DC.
    pub time: f64,
    /// Scale applied to every independent source (source stepping), 0..=1.
    pub source_factor: f64,
    /// Integration coefficients (transient only).
    pub integration: Integration,
    /// State vectors at the accepted time points, newest first
    /// (`history[0]` the last one).
    pub history: [&'a [f64]; MAX_ORDER],
    /// Minimum conductance across nonlinear junctions, S.
    pub gmin: f64,
    /// Circuit temperature, °C.
    pub temp: f64,
    /// The first iteration of a DC solution: nonlinear devices start from
    /// their initial junction voltages instead of `x`.
    pub init_junctions: bool,
    /// Junction-voltage limiting (SPICE's pnjlim/fetlim) against the last
    /// iterate; off where the caller damps its own iteration (harmonic
    /// balance), so that devices are evaluated exactly at `x`.
    pub limiting: bool,
    /// In DC: independent sources take their written DC value rather than
    /// their waveform at t = 0 (SPICE's `.op` and `.dc`; off for the
    /// transient's initial point).
    pub dc_values: bool,
}

impl LoadContext<'_> {
    /// Voltage of unknown `i` (0 = ground).
    #[inline]
    pub fn v(&self, i: usize) -> f64 {
        self.x[i]
    }
    /// Voltage difference v(a) − v(b).
    #[inline]
    pub fn vd(&self, a: usize, b: usize) -> f64 {
        self.x[a] - self.x[b]
    }

    /// Integrates the charge-like state held at `slot` (its derivative at
    /// `slot + 1`): stores `q`, returns `(c0, dq/dt)` where `c0` is the
    /// factor turning a capacitance into a companion conductance. In DC it
    /// stores `q`, a zero derivative, and returns `(0, 0)`.
    #[inline]
    pub fn integrate(&self, state: &mut [f64], slot: usize, q: f64) -> (f64, f64) {
        state[slot] = q;
        match self.mode {
            AnalysisMode::Dc => {
                state[slot + 1] = 0.0;
                (0.0, 0.0)
            }
            AnalysisMode::Transient => {
                let k = &self.integration;
                let i = k.derivative(q, |j| self.history[j][slot], self.history[0][slot + 1]);
                state[slot + 1] = i;
                (k.c0, i)
            }
        }
    }
}

/// Hands out matrix entries and state slots while the circuit is bound.
pub struct Binder<'a> {
    pattern: &'a mut PatternBuilder,
    states: usize,
}

impl<'a> Binder<'a> {
    /// A binder over a pattern builder.
    pub fn new(pattern: &'a mut PatternBuilder) -> Self {
        Binder { pattern, states: 0 }
    }
    /// Requests the matrix entry (row, col), 1-based (0 = ground, discarded).
    pub fn entry(&mut self, row: usize, col: usize) -> Slot {
        self.pattern.entry(row, col)
    }
    /// Requests the four entries of a conductance between `a` and `b`.
    pub fn conductance(&mut self, a: usize, b: usize) -> ConductanceSlots {
        ConductanceSlots {
            aa: self.entry(a, a),
            bb: self.entry(b, b),
            ab: self.entry(a, b),
            ba: self.entry(b, a),
        }
    }
    /// Allocates `n` consecutive state slots and returns the first index.
    /// States come in pairs (a charge-like quantity, then its time
    /// derivative) as [`LoadContext::integrate`] writes them, so `n` is even.
    pub fn states(&mut self, n: usize) -> usize {
        let s = self.states;
        self.states += n;
        s
    }
    /// Number of state slots allocated so far.
    pub fn state_count(&self) -> usize {
        self.states
    }
}

/// How a device connects two nodes, for the structural checks run before
/// solving.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeKind {
    /// A DC-conducting path (resistor, junction, VCCS output…).
    Conductive,
    /// A voltage-defining branch (V, E, H, voltage-form B).
    VoltageDefining,
    /// An inductor: conducts at DC, defines voltage in a loop sense.
    Inductive,
    /// A capacitor: no DC path.
    Capacitive,
    /// An independent or controlled current source: no DC path.
    CurrentSource,
}

/// One connection between two nodes (unknown indices, 0 = ground).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    /// First node.
    pub a: usize,
    /// Second node.
    pub b: usize,
    /// What kind of connection it is.
    pub kind: EdgeKind,
}

/// A circuit device.
pub trait Device: Send + Sync + std::fmt::Debug {
    /// The element's full (hierarchical, lower-case) name, e.g. `x1.r4`.
    fn name(&self) -> &str;
    /// Requests matrix entries and state slots; called once per circuit.
    fn bind(&mut self, b: &mut Binder);
    /// Evaluates the device at `ctx` and stamps its linearisation.
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp);
    /// Whether the device is nonlinear (needs more than one Newton iteration).
    fn is_nonlinear(&self) -> bool {
        false
    }
    /// SPICE's device current convergence test, asked by the Newton loop
    /// after a load whose node voltages converged: whether the currents the
    /// previous load's linearisation predicts at this load's voltages agree
    /// with the currents this load computed, to `reltol`·max(|predicted|,
    /// |computed|) + `abstol` (A). Devices without such currents always agree.
    fn currents_converged(&self, _reltol: f64, _abstol: f64) -> bool {
        true
    }
    /// The largest next time step (s) the device allows, given the state
    /// `present` just computed over a step of `h` s and the `accepted` state
    /// before it (a switch approaching its threshold); a value below 0.9·h
    /// rejects the step. Unlimited by default.
    fn max_step(&self, _present: &[f64], _accepted: &[f64], _h: f64) -> f64 {
        f64::INFINITY
    }
    /// Time points in (t_from, t_to] where the device's sources have corners.
    fn breakpoints(&self, _t_from: f64, _t_to: f64, _out: &mut Vec<f64>) {}
    /// Sets the initial state for a transient that skips the operating point
    /// (UIC): charges from `IC=` values or from the node voltages in `x`.
    fn initial_state(&self, _x: &[f64], _state: &mut [f64]) {}
    /// An initial voltage v(a) − v(b) the device imposes when the operating
    /// point is skipped (a capacitor's `IC=`), as (a, b, volts).
    fn initial_voltage(&self) -> Option<(usize, usize, f64)> {
        None
    }
    /// Sets the device's state from the node voltages in `x` alone, ignoring
    /// `IC=` values (used by periodic steady-state analysis). Defaults to
    /// [`Device::initial_state`].
    fn state_from(&self, x: &[f64], state: &mut [f64]) {
        self.initial_state(x, state);
    }
    /// The device's connections, for structural checks.
    fn edges(&self, _out: &mut Vec<Edge>) {}
    /// Branch-current unknowns the device owns (for `I(name)` outputs).
    fn branch(&self) -> Option<usize> {
        None
    }
    /// An inductor's branch, inductance and `IC=`, for a `K` coupling; `None`
    /// for any other device.
    fn coupled_inductor(&self) -> Option<CoupledInductor> {
        None
    }
    /// Sets the frequency (Hz) of a sinusoidal independent source; an error
    /// for any other device.
    fn set_frequency(&mut self, _hz: f64) -> Result<(), String> {
        Err(format!(
            "'{}' is not a sinusoidal (SIN) source",
            self.name()
        ))
    }
    /// The frequency (Hz) of a sinusoidal independent source.
    fn frequency(&self) -> Option<f64> {
        None
    }
    /// Adds the device's small-signal excitation (an independent source's
    /// `AC mag phase`, as a peak phasor) to the right-hand side `rhs` of the
    /// AC system (index 0 = ground), with the signs its DC value has in the
    /// real right-hand side.
    fn ac_excitation(&self, _rhs: &mut [Complex64]) {}
    /// An independent source's value, to set its DC value (a `.dc` sweep);
    /// `None` for any other device.
    fn dc_source(&mut self) -> Option<&mut SourceFunction> {
        None
    }
    /// Scales the device's principal value (resistance, capacitance, gain…),
    /// for tolerance analysis; returns false if the device has none.
    fn scale_value(&mut self, _factor: f64) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::Integration;

    /// At a constant step the variable-step formula is the textbook BDF-k:
    /// h·y' = Σ_{j=1..k} (1/j)·∇^j y, e.g. BDF3 = (11/6, −3, 3/2, −1/3)/h.
    #[test]
    fn bdf_at_constant_step_is_the_textbook_formula() {
        let h = 0.25;
        let table: [&[f64]; 5] = [
            &[3.0 / 2.0, -2.0, 1.0 / 2.0],
            &[11.0 / 6.0, -3.0, 3.0 / 2.0, -1.0 / 3.0],
            &[25.0 / 12.0, -4.0, 3.0, -4.0 / 3.0, 1.0 / 4.0],
            &[137.0 / 60.0, -5.0, 5.0, -10.0 / 3.0, 5.0 / 4.0, -1.0 / 5.0],
            &[
                49.0 / 20.0,
                -6.0,
                15.0 / 2.0,
                -20.0 / 3.0,
                15.0 / 4.0,
                -6.0 / 5.0,
                1.0 / 6.0,
            ],
        ];
        for want in table {
            let k = want.len() - 1;
            let past: Vec<f64> = (1..=k).map(|j| -(j as f64) * h).collect();
            let f = Integration::bdf(0.0, &past);
            assert_eq!(f.steps, k);
            assert!((f.c0 * h - want[0]).abs() < 1e-12, "k = {k}: c0");
            for j in 0..k {
                assert!(
                    (f.c[j] * h - want[j + 1]).abs() < 1e-12,
                    "k = {k}: c[{j}] = {} vs {}",
                    f.c[j] * h,
                    want[j + 1]
                );
            }
        }
    }

    /// On uneven steps BDF-k differentiates every polynomial of degree ≤ k
    /// exactly (to round-off) and misses t^(k+1).
    #[test]
    fn bdf_is_exact_on_polynomials_of_its_order() {
        let times = [1.0, 0.9, 0.75, 0.7, 0.52, 0.47, 0.3];
        for k in 1..=6 {
            let f = Integration::bdf(times[0], &times[1..=k]);
            for deg in 0..=k + 1 {
                let y = |t: f64| t.powi(deg as i32);
                let got = f.derivative(y(times[0]), |j| y(times[j + 1]), 0.0);
                let want = deg as f64 * times[0].powi(deg as i32 - 1);
                if deg <= k {
                    assert!(
                        (got - want).abs() < 1e-9,
                        "k = {k}, t^{deg}: {got} vs {want}"
                    );
                } else {
                    assert!((got - want).abs() > 1e-6, "k = {k}, t^{deg} exact?");
                }
            }
        }
        // Order 2 is the Gear-2 formula.
        let g = Integration::gear2(0.5, 0.25);
        assert_eq!(Integration::bdf(1.0, &[0.5, 0.25]), g);
    }
}
