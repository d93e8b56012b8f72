//! A circuit bound to its MNA system: the pattern (built once), the solver
//! (analysed once), value and state arrays (allocated once), and the
//! Newton–Raphson iteration shared by every analysis.

use super::options::{MODIFIED_NEWTON_CONTRACTION, MODIFIED_NEWTON_RESIDUAL};
use super::{Cancel, SimOptions, Tolerances};
use crate::circuit::Circuit;
use crate::devices::{AnalysisMode, Binder, Edge, Integration, LoadContext, MAX_ORDER};
use crate::error::SimError;
use crate::mna::{
    LinearSolver, MatrixPattern, PatternBuilder, SolverError, Stamp, UnknownKind, new_solver,
};

/// Conductance (S) that holds a `.ic` node during the operating point.
const FORCE_CONDUCTANCE: f64 = 1e10;

/// Newton iterations between two readings of the clock for a
/// [`Cancel`] deadline (its flag is read at every iteration).
const CLOCK_POLL_INTERVAL: u32 = 8;

/// The parameters of one Newton–Raphson solve.
#[derive(Clone, Copy, Debug)]
pub struct NewtonParams {
    /// DC or transient.
    pub mode: AnalysisMode,
    /// Time, s.
    pub time: f64,
    /// Integration coefficients (transient).
    pub integration: Integration,
    /// Scale of all independent sources, 0..=1.
    pub source_factor: f64,
    /// Extra conductance from every node to ground, S (gmin stepping).
    pub gshunt: f64,
    /// Iteration limit: iterations that factor the Jacobian (all of them
    /// in full Newton). Modified-Newton iterations, which reuse a
    /// factorisation and must each contract the update at least
    /// [`MODIFIED_NEWTON_CONTRACTION`]×, have a budget of their own of as
    /// many.
    pub max_iter: usize,
    /// Start nonlinear junctions from their initial guesses.
    pub init_junctions: bool,
    /// Iterations after the first reuse the first one's factorisation
    /// while they contract (modified Newton, see [`SimOptions::modified_newton`]).
    pub modified: bool,
    /// The convergence tolerances of the solve.
    pub tolerances: Tolerances,
}

/// Why a Newton solve stopped without converging.
#[derive(Clone, Debug, PartialEq)]
pub enum NewtonFailure {
    /// The iteration limit was reached; `worst` is the unknown furthest from converged.
    NoConvergence {
        /// 1-based unknown index.
        worst: usize,
    },
    /// The matrix was singular; `unknown` is one that could not be determined.
    Singular {
        /// 1-based unknown index, if known.
        unknown: Option<usize>,
    },
    /// A device load or the solution contained NaN/inf.
    NonFinite {
        /// 1-based unknown index of the first affected equation, if known.
        unknown: Option<usize>,
        /// The element whose load was not finite, if one was.
        device: Option<String>,
    },
    /// The system's [`Cancel`] fired ([`System::interruption`] says why).
    Interrupted,
}

/// Counters of work done, for the run summary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Newton iterations (matrix loads and factorisations).
    pub newton_iterations: usize,
    /// Accepted time points.
    pub accepted_steps: usize,
    /// Rejected time steps (truncation error or Newton failure).
    pub rejected_steps: usize,
    /// LU factorisations (fewer than Newton iterations under modified Newton).
    pub factorisations: usize,
}

/// The circuit's equations F(x) = f(x, t) + dq(x)/dt at one point, split
/// into their static and charge parts ([`System::evaluate_split`]).
#[derive(Clone, Debug)]
pub struct SplitEvaluation {
    /// Static part f, per equation (index 0 = ground, zero): A for a node's
    /// current balance, V for a branch equation.
    pub f: Vec<f64>,
    /// Charge part q, per equation (C for a node, V·s for a branch).
    pub q: Vec<f64>,
    /// ∂f/∂x on the system's pattern (values, trash slot last).
    pub g: Vec<f64>,
    /// ∂q/∂x on the system's pattern.
    pub c: Vec<f64>,
}

/// A circuit bound to its MNA system.
pub struct System {
    circuit: Circuit,
    pattern: MatrixPattern,
    solver: Box<dyn LinearSolver>,
    values: Vec<f64>,
    rhs: Vec<f64>,
    /// State vectors: the present one, then the accepted ones, newest first
    /// (as many as the highest integration order reads).
    states: [Vec<f64>; MAX_ORDER + 1],
    kinds: Vec<UnknownKind>,
    nonlinear: bool,
    /// Indices of the nonlinear devices (asked for current convergence).
    nonlinear_devices: Vec<usize>,
    /// Node voltages held during DC solutions (`.ic` without UIC), as
    /// (unknown, volts).
    forced: Vec<(usize, f64)>,
    /// Whether devices limit their junction voltages (off only inside
    /// [`System::evaluate_split`]).
    junction_limiting: bool,
    /// Whether DC solutions use the sources' written DC values ([`System::set_dc_values`]).
    dc_values: bool,
    /// The cancellation request the analyses check.
    cancel: Cancel,
    /// Newton iterations until the clock is read again for `cancel`.
    clock_countdown: u32,
    /// The error once `cancel` has fired (then every check fails at once).
    interrupted: Option<SimError>,
    /// Options in force.
    pub options: SimOptions,
    /// Work counters.
    pub stats: Stats,
}

impl System {
    /// Binds `circuit`: builds the pattern once and runs the symbolic analysis.
    pub fn new(mut circuit: Circuit, options: SimOptions) -> Result<Self, SimError> {
        let n = circuit.size();
        let mut pb = PatternBuilder::new(n);
        let nstates = {
            let mut binder = Binder::new(&mut pb);
            for d in circuit.devices_mut() {
                d.bind(&mut binder);
            }
            binder.state_count()
        };
        let pattern = pb.finish();
        let analyse =
            |e: SolverError| SimError::Circuit(format!("cannot analyse the MNA matrix: {e}"));
        let solver = new_solver(options.solver, &pattern).map_err(analyse)?;
        let mut kinds = vec![UnknownKind::Voltage];
        kinds.extend(circuit.unknowns().iter().map(|u| u.kind));
        let nonlinear_devices: Vec<usize> = (circuit.devices().iter().enumerate())
            .filter(|(_, d)| d.is_nonlinear())
            .map(|(k, _)| k)
            .collect();
        let nonlinear = !nonlinear_devices.is_empty();
        Ok(System {
            values: pattern.new_values(),
            rhs: vec![0.0; n + 1],
            states: std::array::from_fn(|_| vec![0.0; nstates]),
            pattern,
            solver,
            circuit,
            kinds,
            nonlinear,
            nonlinear_devices,
            forced: Vec::new(),
            junction_limiting: true,
            dc_values: false,
            cancel: Cancel::new(),
            clock_countdown: 0,
            interrupted: None,
            options,
            stats: Stats::default(),
        })
    }

    /// Makes what follows independent of the linear solver's history: the
    /// pivot sequence kept from earlier factorisations is dropped and chosen
    /// afresh at the next one. Analyses whose results must not depend on
    /// what ran before on this `System` (each point of a sweep, so that a
    /// resumed or sharded sweep reproduces an uninterrupted one bit for bit)
    /// call it at their start.
    pub fn forget_pivots(&mut self) {
        self.solver.forget_pivots();
    }

    /// Attaches a cancellation request: from its next check on, every
    /// analysis on this system stops with [`SimError::Interrupted`] once the
    /// request's flag is set or its deadline passes. Replaces the previous
    /// request (and forgets that it fired).
    pub fn set_cancel(&mut self, cancel: Cancel) {
        self.cancel = cancel;
        self.clock_countdown = 0;
        self.interrupted = None;
    }

    /// The attached cancellation request.
    pub fn cancel(&self) -> &Cancel {
        &self.cancel
    }

    /// [`SimError::Interrupted`] once the attached request has fired (reads
    /// the clock if it has a deadline); long loops call it once per pass.
    pub fn check_cancel(&mut self) -> Result<(), SimError> {
        if let Some(e) = &self.interrupted {
            return Err(e.clone());
        }
        self.cancel.check().inspect_err(|e| {
            self.interrupted = Some(e.clone());
        })
    }

    /// Why the last [`NewtonFailure::Interrupted`] happened, as the error the
    /// analysis returns.
    pub fn interruption(&self) -> SimError {
        self.interrupted
            .clone()
            .unwrap_or_else(|| SimError::Interrupted {
                reason: super::CANCELLED.to_string(),
            })
    }

    /// The per-iteration check of [`System::newton`]: the flag every time,
    /// the clock every [`CLOCK_POLL_INTERVAL`] calls. True: stop.
    fn poll_cancel(&mut self) -> bool {
        if self.interrupted.is_some() {
            return true;
        }
        if self.cancel.deadline().is_none() && !self.cancel.is_cancelled() {
            return false;
        }
        if self.clock_countdown == 0 || self.cancel.is_cancelled() {
            self.clock_countdown = CLOCK_POLL_INTERVAL;
            return self.check_cancel().is_err();
        }
        self.clock_countdown -= 1;
        false
    }

    /// Holds node voltages during DC solutions (`.ic` without UIC); an empty
    /// list releases them.
    pub fn set_forced_voltages(&mut self, forced: Vec<(usize, f64)>) {
        self.forced = forced;
    }

    /// Whether DC solutions take the independent sources' written DC values
    /// (`DC 0.25 PULSE(…)` gives 0.25 V), as SPICE's `.op` and `.dc` do, or
    /// their waveforms' values at t = 0, as the transient's initial point
    /// does (the default).
    pub fn set_dc_values(&mut self, on: bool) {
        self.dc_values = on;
    }

    /// The bound circuit.
    pub fn circuit(&self) -> &Circuit {
        &self.circuit
    }
    /// The bound circuit, mutably (device values may change; the pattern may not).
    pub fn circuit_mut(&mut self) -> &mut Circuit {
        &mut self.circuit
    }
    /// Releases the circuit.
    pub fn into_circuit(self) -> Circuit {
        self.circuit
    }
    /// Number of unknowns.
    pub fn size(&self) -> usize {
        self.circuit.size()
    }
    /// Whether any device is nonlinear.
    pub fn is_nonlinear(&self) -> bool {
        self.nonlinear
    }
    /// Structural non-zeros of the MNA matrix.
    pub fn nnz(&self) -> usize {
        self.pattern.nnz()
    }
    /// Whether unknown `i` is a voltage or a current.
    pub fn kind(&self, i: usize) -> UnknownKind {
        self.kinds[i]
    }
    /// The state vector at the last accepted point.
    pub fn accepted_state(&self) -> &[f64] {
        &self.states[1]
    }
    /// The state vector at the last accepted point, mutably.
    pub fn accepted_state_mut(&mut self) -> &mut [f64] {
        &mut self.states[1]
    }
    /// The state vector before the last accepted point, mutably.
    pub fn previous_state_mut(&mut self) -> &mut [f64] {
        &mut self.states[2]
    }
    /// Makes the present state the accepted one (shifting history).
    pub fn accept_state(&mut self) {
        self.states.rotate_right(1);
        // states[1] is now the present state just computed; states[0] is scratch.
    }
    /// Copies the accepted state into the history slot before it (used after the
    /// operating point, so the first step has a consistent two-point history).
    pub fn duplicate_accepted_state(&mut self) {
        let (a, b) = self.states.split_at_mut(2);
        b[0].copy_from_slice(&a[1]);
    }
    /// Copies the present (just evaluated) state into the accepted slot.
    pub fn present_state_as_accepted(&mut self) {
        let (a, b) = self.states.split_at_mut(1);
        b[0].copy_from_slice(&a[0]);
    }
    /// Sets every device's UIC initial state from `x`.
    pub fn set_initial_state(&mut self, x: &[f64]) {
        let st = &mut self.states[1];
        for d in self.circuit.devices() {
            d.initial_state(x, st);
        }
        let (a, b) = self.states.split_at_mut(2);
        b[0].copy_from_slice(&a[1]);
    }

    /// The device state vector implied by the solution `x` (charges from node
    /// voltages, derivatives zero), ignoring `IC=` values.
    pub fn state_from(&self, x: &[f64]) -> Vec<f64> {
        let mut st = vec![0.0; self.states[1].len()];
        for d in self.circuit.devices() {
            d.state_from(x, &mut st);
        }
        st
    }

    /// The smallest of the devices' [`crate::devices::Device::max_step`] after a step of
    /// `h` s whose solution is the present state.
    pub fn device_max_step(&self, h: f64) -> f64 {
        self.circuit
            .devices()
            .iter()
            .map(|d| d.max_step(&self.states[0], &self.states[1], h))
            .fold(f64::INFINITY, f64::min)
    }

    /// Collects every device's breakpoints in (t_from, t_to].
    pub fn breakpoints(&self, t_from: f64, t_to: f64, out: &mut Vec<f64>) {
        for d in self.circuit.devices() {
            d.breakpoints(t_from, t_to, out);
        }
    }

    /// Loads every device at `x` into the matrix and right-hand side.
    fn load(&mut self, x: &[f64], p: &NewtonParams) -> bool {
        self.load_devices(x, p, None)
    }

    /// Loads every device (`only = None`) or device `only` alone.
    fn load_devices(&mut self, x: &[f64], p: &NewtonParams, only: Option<usize>) -> bool {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        self.rhs.iter_mut().for_each(|v| *v = 0.0);
        let (present, hist) = self.states.split_at_mut(1);
        let ctx = LoadContext {
            x,
            mode: p.mode,
            time: p.time,
            source_factor: p.source_factor,
            integration: p.integration,
            history: std::array::from_fn(|j| &hist[j][..]),
            gmin: self.options.gmin,
            temp: self.options.temp,
            init_junctions: p.init_junctions,
            limiting: self.junction_limiting,
            dc_values: self.dc_values,
        };
        let mut stamp = Stamp::new(
            self.pattern.slot_map(),
            &mut self.values,
            &mut self.rhs,
            &mut present[0],
        );
        for (k, d) in self.circuit.devices_mut().iter_mut().enumerate() {
            if only.is_none_or(|o| o == k) {
                d.load(&ctx, &mut stamp);
            }
        }
        let limited = stamp.limited;
        if p.mode == AnalysisMode::Dc {
            // .ic without UIC: a 1e10 S conductance to the requested voltage,
            // as SPICE holds initial conditions during the operating point.
            for &(i, v) in &self.forced {
                let k = self.pattern.diagonal_index(i);
                self.values[k] += FORCE_CONDUCTANCE;
                self.rhs[i] += FORCE_CONDUCTANCE * v;
            }
        }
        if p.gshunt > 0.0 {
            for i in 1..self.kinds.len() {
                if self.kinds[i] == UnknownKind::Voltage {
                    let k = self.pattern.diagonal_index(i);
                    self.values[k] += p.gshunt;
                }
            }
        }
        limited
    }

    /// After a load: `None` when every matrix and right-hand-side value is
    /// finite; otherwise the first non-finite equation and the element that
    /// produced it (found by loading the devices one at a time).
    fn non_finite_load(&mut self, x: &[f64], p: &NewtonParams) -> Option<NewtonFailure> {
        if self.values.iter().chain(&self.rhs).all(|v| v.is_finite()) {
            return None;
        }
        let first_row = self
            .rhs
            .iter()
            .position(|v| !v.is_finite())
            .filter(|&i| i > 0);
        let n_devices = self.circuit.devices().len();
        for k in 0..n_devices {
            self.load_devices(x, p, Some(k));
            let bad_values = self.values.iter().any(|v| !v.is_finite());
            if bad_values || self.rhs.iter().any(|v| !v.is_finite()) {
                let unknown = self
                    .rhs
                    .iter()
                    .position(|v| !v.is_finite())
                    .filter(|&i| i > 0);
                let device = Some(self.circuit.devices()[k].name().to_string());
                return Some(NewtonFailure::NonFinite { unknown, device });
            }
        }
        Some(NewtonFailure::NonFinite {
            unknown: first_row,
            device: None,
        })
    }

    /// Newton–Raphson from the initial guess in `x` (length n + 1, `x[0] = 0`).
    /// On success `x` holds the solution and the present state vector holds
    /// the devices' states at it; returns the iterations used. Stops with
    /// [`NewtonFailure::Interrupted`] once the attached [`Cancel`] fires.
    pub fn newton(&mut self, x: &mut [f64], p: &NewtonParams) -> Result<usize, NewtonFailure> {
        let n = self.size();
        let tol = p.tolerances;
        let (reltol, vntol, abstol) = (tol.reltol, tol.vntol, tol.abstol);
        let mut first = p.init_junctions;
        let mut worst = 1;
        // Modified Newton: whether a factorisation from this solve may be
        // reused, and the previous iteration's largest update ratio.
        let mut have_factor = false;
        let mut allow_modified = p.modified;
        let mut last_ratio = f64::INFINITY;
        let budget = p.max_iter.max(1);
        let (mut full_iters, mut modified_iters) = (0usize, 0usize);
        for iter in 0..2 * budget {
            if full_iters == budget && !(have_factor && modified_iters < budget) {
                break;
            }
            if self.poll_cancel() {
                return Err(NewtonFailure::Interrupted);
            }
            let params = NewtonParams {
                init_junctions: first,
                ..*p
            };
            let limited = self.load(x, &params);
            if let Some(f) = self.non_finite_load(x, &params) {
                return Err(f);
            }
            first = false;
            self.stats.newton_iterations += 1;
            let modified_step =
                have_factor && !limited && self.nonlinear && modified_iters < budget;
            if modified_step {
                modified_iters += 1;
            } else if full_iters == budget {
                break;
            } else {
                full_iters += 1;
            }
            let solved = if modified_step {
                // Modified Newton: x + J₀⁻¹ (b − A·x) with the factorisation
                // J₀ of an earlier iteration; equals A⁻¹·b when A = J₀.
                self.residual_into_rhs(x);
                let r = self.solver.solve_unrefined(&mut self.rhs);
                for i in 1..=n {
                    self.rhs[i] += x[i];
                }
                r
            } else {
                if let Err(e) = self.solver.factor(&self.values) {
                    let SolverError::Singular { unknown } = e else {
                        return Err(NewtonFailure::Singular { unknown: None });
                    };
                    return Err(NewtonFailure::Singular { unknown });
                }
                self.stats.factorisations += 1;
                have_factor = allow_modified;
                last_ratio = f64::INFINITY;
                if allow_modified && self.nonlinear {
                    // The next iteration's residual corrects this solve's
                    // round-off as iterative refinement would.
                    self.solver.solve_unrefined(&mut self.rhs)
                } else {
                    self.solver.solve(&mut self.rhs)
                }
            };
            if let Err(SolverError::Singular { unknown }) = solved {
                return Err(match unknown {
                    Some(u) if self.values.iter().any(|v| !v.is_finite()) => {
                        NewtonFailure::NonFinite {
                            unknown: Some(u),
                            device: None,
                        }
                    }
                    _ => NewtonFailure::Singular { unknown },
                });
            }
            // Convergence: every unknown moved less than its tolerance.
            let mut converged = !limited;
            let mut worst_ratio = 0.0;
            for i in 1..=n {
                let new = self.rhs[i];
                let old = x[i];
                let atol = if self.kinds[i] == UnknownKind::Voltage {
                    vntol
                } else {
                    abstol
                };
                let tol = reltol * new.abs().max(old.abs()) + atol;
                let ratio = (new - old).abs() / tol;
                if ratio > 1.0 {
                    converged = false;
                }
                if ratio > worst_ratio {
                    worst_ratio = ratio;
                    worst = i;
                }
            }
            // A slowly contracting modified iteration is not trusted to have
            // converged (its remaining error may exceed its update); the next
            // iteration refactors.
            if modified_step {
                let theta = worst_ratio / last_ratio;
                if theta > MODIFIED_NEWTON_CONTRACTION {
                    // Full Newton for the rest of this solve.
                    allow_modified = false;
                    have_factor = false;
                    converged = false;
                } else if worst_ratio * theta / (1.0 - theta) > MODIFIED_NEWTON_RESIDUAL {
                    converged = false;
                }
            }
            last_ratio = worst_ratio;
            // SPICE's device current test, once the node voltages agree: the
            // currents this load computed must match those the previous
            // load's linearisation predicts (a tiny junction-voltage change
            // can still be a large current change).
            if converged && iter > 0 && self.options.current_check {
                let devices = self.circuit.devices();
                converged = self
                    .nonlinear_devices
                    .iter()
                    .all(|&k| devices[k].currents_converged(reltol, abstol));
            }
            x[1..=n].copy_from_slice(&self.rhs[1..=n]);
            x[0] = 0.0;
            if !self.nonlinear || (converged && iter > 0) {
                if !self.nonlinear {
                    // A linear circuit: the solve is exact; refresh the states at it.
                    let params = NewtonParams {
                        init_junctions: false,
                        ..*p
                    };
                    self.load(x, &params);
                }
                return Ok(iter + 1);
            }
        }
        Err(NewtonFailure::NoConvergence { worst })
    }

    /// Replaces the loaded right-hand side b by the residual b − A·x of the
    /// loaded matrix A at `x`.
    fn residual_into_rhs(&mut self, x: &[f64]) {
        self.pattern
            .multiply_add(&self.values, x, &mut self.rhs, -1.0);
    }

    /// Evaluates the circuit at `x` and time `time` the way a frequency-domain
    /// method needs it, splitting every equation F(x) = f(x, t) + dq(x)/dt:
    /// `out.f` gets the static part f (currents leaving each node, branch
    /// equations; sources at `time`) and `out.g` its Jacobian G; `out.q` gets
    /// the charges and fluxes q in the same equations and `out.c` their
    /// Jacobian C. `state` is the evaluation point's own device state (the
    /// junctions' limiting references), read and updated. Returns whether a
    /// device limited its junction voltages (the evaluation is then at a
    /// nearby point, as in a Newton iteration that has not converged).
    pub fn evaluate_split(
        &mut self,
        x: &[f64],
        time: f64,
        state: &mut [f64],
        out: &mut SplitEvaluation,
    ) -> Result<bool, NewtonFailure> {
        let n = self.size();
        self.states[1].copy_from_slice(state);
        self.states[2].copy_from_slice(state);
        let mut p = NewtonParams {
            mode: AnalysisMode::Transient,
            time,
            integration: Integration::default(),
            source_factor: 1.0,
            gshunt: 0.0,
            max_iter: 1,
            init_junctions: false,
            modified: false,
            tolerances: self.options.tolerances(),
        };
        // No integration: the charges contribute nothing, the rest is f.
        // Devices are evaluated exactly at x: no junction limiting.
        self.junction_limiting = false;
        let limited_static = self.load(x, &p);
        if let Some(f) = self.non_finite_load(x, &p) {
            self.junction_limiting = true;
            return Err(f);
        }
        out.g.copy_from_slice(&self.values);
        for i in 0..=n {
            out.f[i] = -self.rhs[i];
        }
        self.pattern.multiply_add(&self.values, x, &mut out.f, 1.0);
        out.f[0] = 0.0;
        // dq/dt replaced by q itself (c0 = 1, no history): the difference
        // from the static load is q and its Jacobian C.
        p.integration = Integration {
            c0: 1.0,
            ..Integration::default()
        };
        let limited_charge = self.load(x, &p);
        let bad = self.non_finite_load(x, &p);
        self.junction_limiting = true;
        if let Some(f) = bad {
            return Err(f);
        }
        for ((c, v), g) in out.c.iter_mut().zip(&self.values).zip(&out.g) {
            *c = v - g;
        }
        for i in 0..=n {
            out.q[i] = -self.rhs[i] - out.f[i];
        }
        self.pattern.multiply_add(&self.values, x, &mut out.q, 1.0);
        out.q[0] = 0.0;
        state.copy_from_slice(&self.states[0]);
        Ok(limited_static || limited_charge)
    }

    /// A zeroed [`SplitEvaluation`] for this system.
    pub fn new_split_evaluation(&self) -> SplitEvaluation {
        let n = self.size();
        SplitEvaluation {
            f: vec![0.0; n + 1],
            q: vec![0.0; n + 1],
            g: self.pattern.new_values(),
            c: self.pattern.new_values(),
        }
    }

    /// The matrix pattern every Jacobian of this system lives on.
    pub fn pattern(&self) -> &MatrixPattern {
        &self.pattern
    }

    /// Number of device state slots.
    pub fn state_len(&self) -> usize {
        self.states[0].len()
    }

    /// A readable description of unknown `i` and the elements touching it.
    pub fn describe_unknown(&self, i: usize) -> String {
        let c = &self.circuit;
        let mut s = c.describe(i);
        if self.kinds.get(i) == Some(&UnknownKind::Voltage) {
            let mut names = Vec::new();
            let mut edges: Vec<Edge> = Vec::new();
            for d in c.devices() {
                edges.clear();
                d.edges(&mut edges);
                if edges.iter().any(|e| e.a == i || e.b == i) {
                    names.push(d.name().to_string());
                }
            }
            if !names.is_empty() {
                names.truncate(6);
                s.push_str(&format!(" (connected to {})", names.join(", ")));
            }
        }
        s
    }

    /// Turns a Newton failure into an error message fragment.
    pub fn describe_failure(&self, f: &NewtonFailure) -> String {
        match f {
            NewtonFailure::NoConvergence { worst } => {
                format!(
                    "Newton iteration did not converge; worst: {}",
                    self.describe_unknown(*worst)
                )
            }
            NewtonFailure::Singular { unknown: Some(u) } => {
                format!(
                    "singular matrix; cannot determine {}",
                    self.describe_unknown(*u)
                )
            }
            NewtonFailure::Singular { unknown: None } => "singular matrix".to_string(),
            NewtonFailure::Interrupted => self.interruption().to_string(),
            NewtonFailure::NonFinite { unknown, device } => {
                let what = match device {
                    Some(d) => format!("element {d} produced NaN or infinity"),
                    None => "a device produced NaN or infinity".to_string(),
                };
                match unknown {
                    Some(u) => format!("{what}; first affected: {}", self.describe_unknown(*u)),
                    None => what,
                }
            }
        }
    }
}
