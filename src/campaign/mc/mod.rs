//! Monte Carlo and worst-case tolerance analysis.
//!
//! A [`Campaign`] holds a parsed netlist, the tolerance overrides, one analysis (a transient or
//! a frequency response) and the [`measure::Measure`]s to take. Each work unit (a Monte Carlo
//! sample, or a worst-case corner) elaborates the netlist afresh with its own variates
//! ([`crate::elaborate::tolerance`]), simulates, and measures: [`Campaign::evaluate`]. Units are
//! independent, so they run in parallel and in any order, and a unit's numbers depend only on
//! its [`Draws`].
//!
//! The toleranced elements ([`Campaign::columns`]) are the resistors, capacitors and inductors
//! whose value changes when every tolerance variable goes to one end of its range.

pub mod measure;
mod runner;
pub mod stats;
pub mod worst;

pub use runner::{
    AssertionReport, McAnalysisSpec, McObserver, McOutcome, McSpec, McStart, parse_tol, run_mc,
};

use crate::analysis::{Cancel, System, transient};
use crate::campaign::fresp::{SweepOptions, sweep_direction};
use crate::campaign::sweep::Direction;
use crate::elaborate::tolerance::{
    Draws, KindTolerance, Sampled, ToleranceSettings, Variable, elaborate_toleranced,
};
use crate::elaborate::{AnalysisRequest, ElaborateOptions};
use crate::netlist::Deck;
use crate::output::resolve_vectors;
use measure::{Measure, eval_fresp, eval_transient};
use std::collections::HashMap;

/// Frequency-response settings of a campaign (as `resona fresp`).
#[derive(Debug, Clone, PartialEq)]
pub struct FrespSetup {
    /// The driving SIN source (lower case).
    pub source: String,
    /// Drive frequencies, rad/s, increasing.
    pub omegas: Vec<f64>,
    /// Fixed trapezoidal steps per period.
    pub steps: usize,
    /// Periodicity tolerance of each steady state.
    pub pss_tol: f64,
    /// The sweep measured.
    pub direction: Direction,
    /// Measures' frequencies in Hz (else rad/s).
    pub hz: bool,
}

/// The analysis each unit runs.
#[derive(Debug, Clone, PartialEq)]
pub enum Analysis {
    /// The netlist's `.tran`.
    Transient,
    /// A frequency response.
    Fresp(FrespSetup),
}

/// What one unit produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Value of each toleranced element ([`Campaign::columns`]), Ω/F/H.
    pub values: Vec<Option<f64>>,
    /// Each measure (`None`: could not be computed for this unit).
    pub measures: Vec<Option<f64>>,
    /// Why the unit failed (elaboration or simulation), if it did.
    pub error: Option<String>,
}

/// A Monte Carlo or worst-case campaign.
#[derive(Debug)]
pub struct Campaign {
    deck: Deck,
    eo: ElaborateOptions,
    overrides: Vec<KindTolerance>,
    analysis: Analysis,
    measures: Vec<Measure>,
    /// Names of the toleranced elements (flattened, lower case), in circuit order.
    pub columns: Vec<String>,
    /// The tolerance variables of the nominal circuit, in order of first use.
    pub variables: Vec<Variable>,
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl Campaign {
    /// Checks the netlist, the analysis and the measures on the nominal circuit and finds the
    /// toleranced elements.
    pub fn new(
        deck: Deck,
        eo: ElaborateOptions,
        overrides: Vec<KindTolerance>,
        analysis: Analysis,
        measures: Vec<Measure>,
    ) -> Result<Campaign, String> {
        if measures.is_empty() {
            return Err("no --measure given".into());
        }
        let fresp = matches!(analysis, Analysis::Fresp(_));
        for m in &measures {
            if m.is_fresp() != fresp {
                return Err(format!(
                    "measure '{}' is a {} measure, but the analysis is {}",
                    m.name,
                    if m.is_fresp() {
                        "frequency-response"
                    } else {
                        "transient"
                    },
                    if fresp { "fresp" } else { "run (transient)" }
                ));
            }
        }
        let mut names = std::collections::HashSet::new();
        for m in &measures {
            if !names.insert(m.name.clone()) {
                return Err(format!("measure '{}' is defined twice", m.name));
            }
        }
        let mut c = Campaign {
            deck,
            eo,
            overrides,
            analysis,
            measures,
            columns: Vec::new(),
            variables: Vec::new(),
        };
        let nominal = c.elaborate(&Draws::Nominal).map_err(|e| e.to_string())?;
        let circuit = &nominal.elaborated.circuit;
        let vectors: Vec<String> = c.measures.iter().map(|m| m.vector.clone()).collect();
        resolve_vectors(circuit, &vectors)?;
        match &c.analysis {
            Analysis::Transient => {
                if !nominal
                    .elaborated
                    .analyses
                    .iter()
                    .any(|a| matches!(a, AnalysisRequest::Tran(_)))
                {
                    return Err("the netlist has no .tran analysis to run".into());
                }
            }
            Analysis::Fresp(f) => {
                let dev = circuit
                    .devices()
                    .iter()
                    .find(|d| d.name() == f.source)
                    .ok_or_else(|| format!("no source named '{}'", f.source))?;
                if dev.frequency().is_none() {
                    return Err(format!("'{}' is not a SIN source", f.source));
                }
            }
        }
        c.variables = nominal.variables.clone();
        // Toleranced: the value moves when every variable goes to +1 or to −1.
        // (An end that cannot be elaborated, e.g. a value that turns negative under a
        // square root, says nothing.)
        let ends = |t: f64| -> Option<Sampled> {
            let m: HashMap<String, f64> = c.variables.iter().map(|v| (v.key.clone(), t)).collect();
            c.elaborate(&Draws::Fixed(m)).ok()
        };
        let (hi, lo) = (ends(1.0), ends(-1.0));
        let value_of = |s: &Option<Sampled>, name: &str| match s {
            Some(s) => s.passives.iter().find(|p| p.name == name).map(|p| p.value),
            None => None,
        };
        c.columns = nominal
            .passives
            .iter()
            .filter(|p| {
                [&hi, &lo]
                    .iter()
                    .any(|s| s.is_some() && value_of(s, &p.name) != Some(p.value))
            })
            .map(|p| p.name.clone())
            .collect();
        Ok(c)
    }

    /// The measures, in column order.
    pub fn measures(&self) -> &[Measure] {
        &self.measures
    }

    fn elaborate(&self, draws: &Draws) -> Result<Sampled, crate::netlist::NetlistError> {
        let settings = ToleranceSettings {
            draws: draws.clone(),
            overrides: self.overrides.clone(),
        };
        elaborate_toleranced(&self.deck, &self.eo, &settings)
            .map_err(crate::elaborate::load::with_source_line)
    }

    /// Runs one unit with the given variates.
    pub fn evaluate(&self, draws: &Draws) -> Outcome {
        self.evaluate_with(draws, &Cancel::new())
    }

    /// [`Campaign::evaluate`] under a cancellation request (e.g. the unit's
    /// deadline): when it fires, the unit fails with its reason as the error.
    pub fn evaluate_with(&self, draws: &Draws, cancel: &Cancel) -> Outcome {
        let mut out = Outcome {
            values: vec![None; self.columns.len()],
            measures: vec![None; self.measures.len()],
            error: None,
        };
        let s = match self.elaborate(draws) {
            Ok(s) => s,
            Err(e) => {
                out.error = Some(one_line(&e.to_string()));
                return out;
            }
        };
        for (i, c) in self.columns.iter().enumerate() {
            out.values[i] = s.passives.iter().find(|p| &p.name == c).map(|p| p.value);
        }
        match self.simulate(s, cancel) {
            Ok(m) => out.measures = m,
            Err(e) => out.error = Some(one_line(&e)),
        }
        out
    }

    fn simulate(&self, s: Sampled, cancel: &Cancel) -> Result<Vec<Option<f64>>, String> {
        let el = s.elaborated;
        let vectors: Vec<String> = self.measures.iter().map(|m| m.vector.clone()).collect();
        let probes = resolve_vectors(&el.circuit, &vectors)?;
        match &self.analysis {
            Analysis::Transient => {
                let tran = el
                    .analyses
                    .iter()
                    .find_map(|a| match a {
                        AnalysisRequest::Tran(t) => Some(t.clone()),
                        _ => None,
                    })
                    .ok_or("the netlist has no .tran analysis")?;
                let mut sys = System::new(el.circuit, el.options).map_err(|e| e.to_string())?;
                sys.set_cancel(cancel.clone());
                let mut t = Vec::new();
                let mut y: Vec<Vec<f64>> = vec![Vec::new(); probes.len()];
                transient(&mut sys, &tran, &mut |time, x| {
                    t.push(time);
                    for (k, p) in probes.iter().enumerate() {
                        y[k].push(p.value(x));
                    }
                    Ok(())
                })
                .map_err(|e| e.to_string())?;
                Ok(self
                    .measures
                    .iter()
                    .zip(&y)
                    .map(|(m, y)| eval_transient(&m.kind, &t, y))
                    .collect())
            }
            Analysis::Fresp(f) => {
                let mut sys = System::new(el.circuit, el.options).map_err(|e| e.to_string())?;
                sys.set_cancel(cancel.clone());
                let o = SweepOptions {
                    source: f.source.clone(),
                    omegas: f.omegas.clone(),
                    steps: f.steps,
                    error_controlled_steps: false,
                    tol: f.pss_tol,
                    harmonic_balance: None,
                };
                let mut pts = sweep_direction(&mut sys, &probes, &o, f.direction, &mut |_| Ok(()))
                    .map_err(|e| e.to_string())?;
                pts.sort_by(|a, b| a.omega.total_cmp(&b.omega));
                let scale = if f.hz {
                    1.0 / (2.0 * std::f64::consts::PI)
                } else {
                    1.0
                };
                let w: Vec<f64> = pts.iter().map(|p| p.omega * scale).collect();
                Ok(self
                    .measures
                    .iter()
                    .enumerate()
                    .map(|(k, m)| {
                        let a: Vec<f64> = pts
                            .iter()
                            .map(|p| {
                                if p.periodic {
                                    p.amplitudes[k]
                                } else {
                                    f64::NAN
                                }
                            })
                            .collect();
                        eval_fresp(&m.kind, &w, &a)
                    })
                    .collect())
            }
        }
    }
}
