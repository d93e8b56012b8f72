//! Independent current source.

use super::waveform::SourceFunction;
use super::{Binder, Complex64, Device, Edge, EdgeKind, LoadContext, Waveform};
use crate::mna::Stamp;

/// An independent current source: value(t) amperes flow from `p` through the
/// source to `n` (out of node `p`, into node `n`), as in SPICE.
#[derive(Debug, Clone)]
pub struct CurrentSource {
    name: String,
    p: usize,
    n: usize,
    source: SourceFunction,
}

impl CurrentSource {
    /// A source with DC value `dc` (A) and an optional transient waveform.
    pub fn new(
        name: impl Into<String>,
        p: usize,
        n: usize,
        dc: f64,
        waveform: Option<Waveform>,
    ) -> Self {
        CurrentSource {
            name: name.into(),
            p,
            n,
            source: SourceFunction::new(dc, waveform),
        }
    }

    /// Sets the small-signal value `AC mag phase`: magnitude (A, peak), phase (degrees).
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
}

impl Device for CurrentSource {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, _b: &mut Binder) {}
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        let v = self.source.load_value(ctx);
        out.current(self.p, self.n, v * ctx.source_factor);
    }
    fn ac_excitation(&self, rhs: &mut [Complex64]) {
        // As the DC value: flowing out of `p`, into `n`.
        let (re, im) = self.source.ac_phasor();
        rhs[self.p] -= Complex64::new(re, im);
        rhs[self.n] += Complex64::new(re, im);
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
            kind: EdgeKind::CurrentSource,
        });
    }
}
