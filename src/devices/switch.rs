//! Voltage- and current-controlled switches with hysteresis (S and W).
//!
//! The switch is a conductance `g_on` or `g_off` between its terminals. It
//! turns on when the control (a voltage v(nc+) − v(nc−) for S, the branch
//! current of a voltage source for W) is above `threshold + hysteresis`, off
//! when it is below `threshold − hysteresis`, and keeps its state in between.
//!
//! The state is part of the accepted history (state slot `s`: 1 on, 0 off;
//! slot `s + 1`: the control value). Within one Newton solve the state
//! starts from the accepted one and may change from iterate to iterate only
//! when the control leaves the hysteresis band; a change forces another
//! iteration. So a switch cannot flip back and forth inside the band while
//! Newton converges, and it changes state only through an accepted point.
//!
//! [`Switch::max_step`] limits the time step while the control approaches
//! the threshold it would cross next, so that the switching instant is
//! resolved: the step is cut so the control moves by at most 3/4 of its
//! remaining distance plus a fixed overshoot (50 mV for S, 50 µA for W).

use super::{AnalysisMode, Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{ConductanceSlots, Stamp};

/// What controls a switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SwitchControl {
    /// S: the voltage v(p) − v(n) (unknown indices, 0 = ground), V.
    Voltage {
        /// Positive controlling node.
        p: usize,
        /// Negative controlling node.
        n: usize,
    },
    /// W: the branch current of a voltage-defining element (its unknown
    /// index), A, flowing into its positive terminal.
    Current {
        /// Branch-current unknown.
        branch: usize,
    },
}

/// A switch model (`.model NAME SW(...)` or `CSW(...)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchModel {
    /// VT (V) or IT (A): the centre of the hysteresis band.
    pub threshold: f64,
    /// VH (V) or IH (A), ≥ 0: half the width of the hysteresis band.
    pub hysteresis: f64,
    /// 1/RON, S.
    pub g_on: f64,
    /// 1/ROFF, S.
    pub g_off: f64,
}

impl SwitchModel {
    /// The control value above which the switch turns on.
    pub fn on_level(&self) -> f64 {
        self.threshold + self.hysteresis
    }
    /// The control value below which the switch turns off.
    pub fn off_level(&self) -> f64 {
        self.threshold - self.hysteresis
    }
    /// The state at control value `c` given the state `held` kept inside
    /// the hysteresis band.
    pub fn next_state(&self, c: f64, held: bool) -> bool {
        if c > self.on_level() {
            true
        } else if c < self.off_level() {
            false
        } else {
            held
        }
    }
}

/// A voltage- or current-controlled switch between nodes `a` and `b`.
#[derive(Debug, Clone)]
pub struct Switch {
    name: String,
    a: usize,
    b: usize,
    control: SwitchControl,
    model: SwitchModel,
    /// `ON` on the instance line: the state of the first DC iteration.
    initially_on: bool,
    /// The overshoot allowed past a threshold by [`Switch::max_step`]
    /// (control units: V or A).
    overshoot: f64,
    slots: ConductanceSlots,
    state: usize,
    /// The last load's time (s), mode and state: the iterate memory of the
    /// present Newton solve.
    last: Option<(f64, AnalysisMode, bool)>,
}

impl Switch {
    /// A switch between unknowns `a` and `b`; `initially_on` is the
    /// instance's `ON` flag.
    pub fn new(
        name: impl Into<String>,
        a: usize,
        b: usize,
        control: SwitchControl,
        model: SwitchModel,
        initially_on: bool,
    ) -> Self {
        let overshoot = match control {
            SwitchControl::Voltage { .. } => 0.05,
            SwitchControl::Current { .. } => 50e-6,
        };
        Switch {
            name: name.into(),
            a,
            b,
            control,
            model,
            initially_on,
            overshoot,
            slots: ConductanceSlots::default(),
            state: 0,
            last: None,
        }
    }

    fn control_value(&self, x: &[f64]) -> f64 {
        match self.control {
            SwitchControl::Voltage { p, n } => x[p] - x[n],
            SwitchControl::Current { branch } => x[branch],
        }
    }
}

impl Device for Switch {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        self.slots = b.conductance(self.a, self.b);
        self.state = b.states(2);
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        let c = self.control_value(ctx.x);
        // The state kept inside the band: the previous iterate's within a
        // solve; at the start of a transient solve the accepted one; at the
        // first DC iteration the instance's ON/OFF.
        let same_solve = self.last.filter(|&(t, mode, _)| {
            mode == ctx.mode && (mode == AnalysisMode::Dc || t == ctx.time)
        });
        let on = if ctx.mode == AnalysisMode::Dc && (ctx.init_junctions || self.last.is_none()) {
            self.initially_on
        } else {
            let held = match same_solve {
                Some((_, _, s)) => s,
                None => ctx.history[0][self.state] > 0.5,
            };
            self.model.next_state(c, held)
        };
        if let Some((_, _, prev)) = same_solve
            && prev != on
        {
            // As SPICE's non-convergence flag: one more iteration.
            out.limited = true;
        }
        self.last = Some((ctx.time, ctx.mode, on));
        out.state[self.state] = if on { 1.0 } else { 0.0 };
        out.state[self.state + 1] = c;
        let g = if on {
            self.model.g_on
        } else {
            self.model.g_off
        };
        out.conductance(&self.slots, g);
    }
    fn is_nonlinear(&self) -> bool {
        true
    }
    fn initial_state(&self, x: &[f64], state: &mut [f64]) {
        state[self.state] = if self.initially_on { 1.0 } else { 0.0 };
        state[self.state + 1] = self.control_value(x);
    }
    fn state_from(&self, x: &[f64], state: &mut [f64]) {
        let c = self.control_value(x);
        let on = self.model.next_state(c, self.initially_on);
        state[self.state] = if on { 1.0 } else { 0.0 };
        state[self.state + 1] = c;
    }
    fn max_step(&self, present: &[f64], accepted: &[f64], h: f64) -> f64 {
        let c = present[self.state + 1];
        let change = c - accepted[self.state + 1];
        let on = present[self.state] > 0.5;
        // The threshold the control would cross next, approached at the
        // rate of this step: cut the step to reach 3/4 of the way plus the
        // overshoot.
        let allowed = if !on && c < self.model.on_level() && change > 0.0 {
            (self.model.on_level() - c) * 0.75 + self.overshoot
        } else if on && c > self.model.off_level() && change < 0.0 {
            (self.model.off_level() - c) * 0.75 - self.overshoot
        } else {
            return f64::INFINITY;
        };
        allowed / change * h
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.a,
            b: self.b,
            kind: EdgeKind::Conductive,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::devices::Integration;
    use crate::mna::PatternBuilder;

    const MODEL: SwitchModel = SwitchModel {
        threshold: 2.5,
        hysteresis: 1.0,
        g_on: 1e-2,
        g_off: 1e-9,
    };

    /// Loads `sw` at control voltage `vc` (node 1) and returns the state it
    /// wrote and whether it asked for another iteration.
    fn load_at(
        sw: &mut Switch,
        vc: f64,
        mode: AnalysisMode,
        time: f64,
        accepted: &[f64],
    ) -> (bool, bool) {
        let x = [0.0, vc, 0.0];
        let mut pb = PatternBuilder::new(2);
        let mut binder = Binder::new(&mut pb);
        sw.bind(&mut binder);
        let pattern = pb.finish();
        let mut values = pattern.new_values();
        let mut rhs = vec![0.0; 3];
        let mut state = vec![0.0; 2];
        let ctx = LoadContext {
            x: &x,
            mode,
            time,
            source_factor: 1.0,
            integration: Integration::backward_euler(1e-6),
            history: [accepted; crate::devices::MAX_ORDER],
            gmin: 1e-12,
            temp: 27.0,
            init_junctions: false,
            limiting: true,
            dc_values: false,
        };
        let mut out = Stamp::new(pattern.slot_map(), &mut values, &mut rhs, &mut state);
        sw.load(&ctx, &mut out);
        let limited = out.limited;
        (state[0] > 0.5, limited)
    }

    fn switch() -> Switch {
        Switch::new(
            "s1",
            2,
            0,
            SwitchControl::Voltage { p: 1, n: 0 },
            MODEL,
            false,
        )
    }

    #[test]
    fn hysteresis_band_keeps_the_state() {
        assert!(MODEL.next_state(3.6, false));
        assert!(!MODEL.next_state(1.4, true));
        assert!(MODEL.next_state(2.0, true));
        assert!(!MODEL.next_state(3.4, false));
        // Exactly at a level: still inside the band.
        assert!(!MODEL.next_state(3.5, false));
        assert!(MODEL.next_state(1.5, true));
    }

    /// Each transient solve starts from the accepted state, not from the
    /// last iterate of a rejected attempt; within a solve a state change
    /// forces another iteration and then sticks inside the band.
    #[test]
    fn a_solve_starts_from_the_accepted_state() {
        let mut sw = switch();
        let off = [0.0, 2.0];
        let tr = AnalysisMode::Transient;
        // An iterate above the on level turns it on and asks for one more.
        assert_eq!(load_at(&mut sw, 2.0, tr, 1e-6, &off), (false, false));
        assert_eq!(load_at(&mut sw, 3.6, tr, 1e-6, &off), (true, true));
        // Back inside the band in the same solve: stays on, converged.
        assert_eq!(load_at(&mut sw, 3.0, tr, 1e-6, &off), (true, false));
        // A retried step (new time) inside the band: the accepted state (off).
        assert_eq!(load_at(&mut sw, 3.0, tr, 0.5e-6, &off), (false, false));
    }

    #[test]
    fn the_first_dc_iteration_takes_the_on_flag() {
        let mut sw = Switch::new(
            "s1",
            2,
            0,
            SwitchControl::Voltage { p: 1, n: 0 },
            MODEL,
            true,
        );
        let dc = AnalysisMode::Dc;
        let none = [0.0, 0.0];
        assert!(load_at(&mut sw, 0.0, dc, 0.0, &none).0);
        // Then the control decides: 0 V is below the off level.
        assert_eq!(load_at(&mut sw, 0.0, dc, 0.0, &none), (false, true));
    }

    /// Approaching the on level at 0.5 V per step from 3 V (0.5 V left):
    /// the next step may move the control by 0.75·0.5 + 0.05 = 0.425 V.
    #[test]
    fn the_step_is_limited_near_a_threshold() {
        let sw = switch();
        let h = sw.max_step(&[0.0, 3.0], &[0.0, 2.5], 1e-6);
        assert!((h - 0.425 / 0.5 * 1e-6).abs() < 1e-18, "{h}");
        // Moving away, or already past: no limit.
        assert_eq!(sw.max_step(&[0.0, 3.0], &[0.0, 3.2], 1e-6), f64::INFINITY);
        assert_eq!(sw.max_step(&[1.0, 3.6], &[0.0, 3.2], 1e-6), f64::INFINITY);
        // On and falling towards the off level at 1.5 V.
        let h = sw.max_step(&[1.0, 2.0], &[1.0, 2.5], 1e-6);
        assert!((h - 0.425 / 0.5 * 1e-6).abs() < 1e-18, "{h}");
    }
}
