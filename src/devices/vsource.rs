//! Independent voltage source (a branch-current unknown).

use super::waveform::SourceFunction;
use super::{AnalysisMode, Binder, Complex64, Device, Edge, EdgeKind, LoadContext, Waveform};
use crate::mna::{Slot, Stamp};

/// An independent voltage source: v(p) − v(n) = value(t). Its branch current
/// (A) flows from `p` through the source to `n` (SPICE's `i(vname)`).
#[derive(Debug, Clone)]
pub struct VoltageSource {
    name: String,
    p: usize,
    n: usize,
    branch: usize,
    source: SourceFunction,
    slots: [Slot; 4],
}

impl VoltageSource {
    /// A source with DC value `dc` (V) and an optional transient waveform.
    /// The operating point uses the waveform's value at t = 0 when one is given.
    pub fn new(
        name: impl Into<String>,
        p: usize,
        n: usize,
        branch: usize,
        dc: f64,
        waveform: Option<Waveform>,
    ) -> Self {
        VoltageSource {
            name: name.into(),
            p,
            n,
            branch,
            source: SourceFunction::new(dc, waveform),
            slots: [Slot::default(); 4],
        }
    }

    /// Sets the small-signal value `AC mag phase`: magnitude (V, peak), phase (degrees).
    pub fn with_ac(mut self, mag: f64, phase_deg: f64) -> Self {
        self.source.ac = Some((mag, phase_deg));
        self
    }

    /// Marks whether the DC value was written (`.op` and `.dc` use it over the
    /// waveform's t = 0 value only then; default: written).
    pub fn with_dc_given(mut self, given: bool) -> Self {
        self.source.dc_given = given;
        self
    }

    /// The source value at `time` in `mode`, before source stepping.
    pub fn value(&self, mode: AnalysisMode, time: f64) -> f64 {
        self.source.value(mode, time)
    }

    /// Replaces the transient waveform (used by frequency sweeps).
    pub fn set_waveform(&mut self, waveform: Option<Waveform>) {
        self.source.waveform = waveform;
    }

    /// The transient waveform, if any.
    pub fn waveform(&self) -> Option<&Waveform> {
        self.source.waveform.as_ref()
    }
}

impl Device for VoltageSource {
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
        ];
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        let [pk, nk, kp, kn] = self.slots;
        out.add(pk, 1.0);
        out.add(nk, -1.0);
        out.add(kp, 1.0);
        out.add(kn, -1.0);
        out.add_rhs(self.branch, self.source.load_value(ctx) * ctx.source_factor);
    }
    fn ac_excitation(&self, rhs: &mut [Complex64]) {
        let (re, im) = self.source.ac_phasor();
        rhs[self.branch] += Complex64::new(re, im);
    }
    fn dc_source(&mut self) -> Option<&mut SourceFunction> {
        Some(&mut self.source)
    }
    fn set_frequency(&mut self, hz: f64) -> Result<(), String> {
        self.source.set_frequency(&self.name, hz)
    }
    fn frequency(&self) -> Option<f64> {
        self.source.frequency()
    }
    fn breakpoints(&self, t_from: f64, t_to: f64, out: &mut Vec<f64>) {
        self.source.breakpoints(t_from, t_to, out);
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
}
