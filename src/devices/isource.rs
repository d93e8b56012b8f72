//! Independent current source.

use super::{AnalysisMode, Binder, Device, Edge, EdgeKind, LoadContext, Waveform};
use crate::mna::Stamp;

/// An independent current source: value(t) amperes flow from `p` through the
/// source to `n` (out of node `p`, into node `n`), as in SPICE.
#[derive(Debug, Clone)]
pub struct CurrentSource {
    name: String,
    p: usize,
    n: usize,
    dc: f64,
    waveform: Option<Waveform>,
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
            dc,
            waveform,
        }
    }
}

impl Device for CurrentSource {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, _b: &mut Binder) {}
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        let v = match (&self.waveform, ctx.mode) {
            (Some(w), AnalysisMode::Transient) => w.value(ctx.time),
            (Some(w), AnalysisMode::Dc) => w.value(0.0),
            (None, _) => self.dc,
        };
        out.current(self.p, self.n, v * ctx.source_factor);
    }
    fn set_frequency(&mut self, hz: f64) -> Result<(), String> {
        if self.waveform.as_mut().is_some_and(|w| w.set_frequency(hz)) {
            Ok(())
        } else {
            Err(format!("'{}' has no SIN waveform", self.name))
        }
    }
    fn frequency(&self) -> Option<f64> {
        self.waveform.as_ref().and_then(Waveform::frequency)
    }
    fn breakpoints(&self, t_from: f64, t_to: f64, out: &mut Vec<f64>) {
        if let Some(w) = &self.waveform {
            w.breakpoints(t_from, t_to, out);
        }
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        out.push(Edge {
            a: self.p,
            b: self.n,
            kind: EdgeKind::CurrentSource,
        });
    }
}
