//! Elaboration: a parsed deck becomes a flat [`Circuit`]. Subcircuits are
//! flattened with hierarchical names (element `x1.r4`, node `x1.n2`),
//! parameters evaluated with lexical scoping (instance overrides, then the
//! subcircuit's defaults, then global `.param`s), nodes and branch currents
//! numbered, devices built, and the structure checked before anything is
//! solved.

use crate::analysis::{
    AcOptions, AcSpacing, DcSpacing, DcSweep, DcVariable, SimOptions, TransientOptions,
    sweep_values,
};
use crate::circuit::{Circuit, CircuitBuilder, edit_distance};
use crate::diag::Loc;
use crate::expr::Expr;
use crate::netlist::{
    Body, Deck, Directive, NetlistError, OptionValue, SweepValues, SweepVar, Warning,
};
use std::collections::{HashMap, HashSet};

mod checks;
mod devices;
mod flatten;
pub mod load;
mod nodes;
mod options;
mod passive;
mod scope;
pub mod tolerance;
mod topology;
mod waveform;
use checks::{check_structure, warn_dangling};
use devices::build_device;
use flatten::Flatten;
use options::apply_options;
use scope::Scope;

/// Deepest subcircuit nesting accepted (deeper means runaway recursion).
pub const MAX_DEPTH: usize = 64;

/// Most elements plus subcircuit instances a flattened circuit may have (nested
/// instances multiply: 64 levels of two instances each would be 2^64).
pub const MAX_ELEMENTS: usize = 10_000_000;

/// An analysis requested by the netlist.
#[derive(Clone, Debug, PartialEq)]
pub enum AnalysisRequest {
    /// `.op`
    Op,
    /// `.tran`
    Tran(TransientOptions),
    /// `.ac`
    Ac(AcOptions),
    /// `.dc`: one sweep, or two (the second is the outer loop).
    Dc(Vec<DcSweep>),
}

/// The result of elaboration: the flat circuit and what the netlist asks for.
#[derive(Debug)]
pub struct Elaborated {
    /// The flat circuit.
    pub circuit: Circuit,
    /// `.options` (and `.temp`) applied to the defaults.
    pub options: SimOptions,
    /// Analyses in netlist order.
    pub analyses: Vec<AnalysisRequest>,
    /// Output vectors from `.save`/`.print`/`.probe` (empty = all node voltages).
    pub saves: Vec<String>,
    /// Top-level parameter values.
    pub params: HashMap<String, f64>,
    /// Warnings from parsing and elaboration.
    pub warnings: Vec<Warning>,
    /// The top level's `.meas`/`.measure` lines, in order (evaluated after their analysis).
    pub measures: Vec<crate::netlist::Measure>,
    /// The top level's `.four` lines (evaluated after the transient).
    pub fours: Vec<crate::measure::four::FourRequest>,
    /// What the netlist asks for that Resona does not run (see [`check_supported`]
    /// (Elaborated::check_supported)), in netlist order.
    pub unsupported: Vec<Unsupported>,
}

/// Something a netlist asks for that Resona reads but does not run: an analysis or
/// output directive (`.ac`, `.dc`, `.step`, `.meas`, `.four`, `.noise`, ...), a `.temp`
/// list, a `.control` block.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unsupported {
    /// The directive as written in a deck (`.ac`, `.control`, ...).
    pub directive: String,
    /// What is not run, for messages.
    pub message: String,
    /// Where.
    pub loc: Loc,
}

/// What to do with a netlist that asks for something Resona does not run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum UnsupportedPolicy {
    /// Refuse the netlist: every analysis it asks for must run (the default).
    #[default]
    Error,
    /// Run what is supported; what is not stays a warning.
    Warn,
}

impl Elaborated {
    /// Applies `policy` to [`unsupported`](Self::unsupported): under
    /// [`UnsupportedPolicy::Error`] the first item is an error at its location (with the
    /// number of others), under [`UnsupportedPolicy::Warn`] nothing happens (the reader and
    /// elaboration have already warned about each).
    pub fn check_supported(&self, policy: UnsupportedPolicy) -> Result<(), NetlistError> {
        let Some(first) = self.unsupported.first() else {
            return Ok(());
        };
        if policy == UnsupportedPolicy::Warn {
            return Ok(());
        }
        let more = match self.unsupported.len() - 1 {
            0 => String::new(),
            1 => " (and 1 more unsupported directive)".to_string(),
            n => format!(" (and {n} more unsupported directives)"),
        };
        Err(NetlistError::new(first.loc.clone(), format!("{}{more}", first.message))
            .with_hint(
                "Resona runs .op, .tran, .ac and .dc; to run those and only warn about the rest, allow unsupported directives (resona run --allow-unsupported)",
            ))
    }
}

/// The unsupported directives of `body` (the top level when `top`) and the subcircuits in
/// it, in order. The top level's `.four` and `.meas` (for a transient, or no analysis
/// named) run; `.meas ac`/`.meas dc` wait for those analyses.
fn collect_unsupported(body: &Body, top: bool, out: &mut Vec<Unsupported>) {
    use crate::netlist::MeasAnalysis;
    for d in &body.directives {
        let directive = d.name().to_string();
        let message = match d {
            Directive::Meas(m) if top && matches!(m.analysis, None | Some(MeasAnalysis::Tran)) => {
                continue;
            }
            Directive::Four { .. } if top => continue,
            Directive::Meas(m) if top => format!(
                "'{directive} {}' is not run by Resona (Resona measures transients)",
                match m.analysis {
                    Some(MeasAnalysis::Ac) => "ac",
                    _ => "dc",
                }
            ),
            Directive::Meas(_) | Directive::Four { .. } => {
                format!(
                    "'{directive}' inside a subcircuit is not run by Resona (put it at the top level)"
                )
            }
            Directive::Dc { sweeps, .. }
                if sweeps.iter().any(|s| matches!(s.var, SweepVar::Param(_))) =>
            {
                "'.dc' over a parameter (PARAM NAME) is not run by Resona (it sweeps V and I sources and TEMP)".to_string()
            }
            Directive::Step { .. } | Directive::Other { .. } => format!("'{directive}' is not run by Resona"),
            Directive::Temp { more, .. } if !more.is_empty() => format!(
                "'.temp' with {} temperatures is not run by Resona (only one temperature is)",
                more.len() + 1
            ),
            _ => continue,
        };
        out.push(Unsupported {
            directive,
            message,
            loc: d.loc().clone(),
        });
    }
    for s in &body.subckts {
        collect_unsupported(&s.body, false, out);
    }
}

/// Overrides applied while elaborating (used by sweeps and tolerance analysis).
#[derive(Clone, Debug, Default)]
pub struct ElaborateOptions {
    /// Top-level parameters set before the netlist's own `.param`s are read
    /// (they take precedence over them).
    pub param_overrides: HashMap<String, f64>,
}

/// Elaborates a parsed deck.
pub fn elaborate(deck: &Deck) -> Result<Elaborated, NetlistError> {
    elaborate_with(deck, &ElaborateOptions::default())
}

/// Elaborates a parsed deck with overrides.
pub fn elaborate_with(deck: &Deck, eo: &ElaborateOptions) -> Result<Elaborated, NetlistError> {
    elaborate_sampled(deck, eo, None)
}

/// [`elaborate_with`], drawing tolerance variates from `sampler` when there is one.
fn elaborate_sampled(
    deck: &Deck,
    eo: &ElaborateOptions,
    sampler: Option<&tolerance::Sampler>,
) -> Result<Elaborated, NetlistError> {
    let mut warnings = deck.warnings.clone();
    let top = &deck.body;

    // Global parameters.
    let mut global = Scope::root(sampler);
    for (k, v) in &eo.param_overrides {
        global.values.insert(k.clone(), *v);
    }
    if let Some(t) = sampler {
        t.enter_top();
    }
    global.define_all(&top.params, &top.funcs, None)?;
    // The settings (`.options`, `.temp`) first: element values may read `temper`.
    let mut options = SimOptions::default();
    apply_options(&top.directives, &global, &mut options, &mut warnings)?;
    global
        .values
        .entry("temper".to_string())
        .or_insert(options.temp);
    let global_nodes: HashSet<String> = top
        .directives
        .iter()
        .filter_map(|d| match d {
            Directive::Global { nodes, .. } => Some(nodes.clone()),
            _ => None,
        })
        .flatten()
        .collect();

    // Pass 1: flatten into elements with resolved node names and scopes.
    let mut flat = Vec::new();
    let mut ctx = Flatten {
        flat: &mut flat,
        global_nodes: &global_nodes,
        globals: std::rc::Rc::new(global_nodes.clone()),
        warnings: &mut warnings,
        count: 0,
        sizes: HashMap::new(),
    };
    let defs = vec![top];
    ctx.body(top, &defs, "", &HashMap::new(), &global, 0)?;

    // Pass 2: nodes in order of appearance, then branch unknowns.
    let mut b = CircuitBuilder::new(deck.title.trim());
    nodes::number_unknowns(&mut b, &flat)?;

    // Pass 3: devices.
    let tran_settings = top.directives.iter().find_map(|d| match d {
        Directive::Tran { tstep, tstop, .. } => Some((tstep, tstop)),
        _ => None,
    });
    let (tstep_default, tstop_default) = match tran_settings {
        Some((a, b)) => (
            global.eval(a, &top_loc(deck)).unwrap_or(0.0),
            global.eval(b, &top_loc(deck)).unwrap_or(0.0),
        ),
        None => (0.0, 0.0),
    };
    for fe in &flat {
        let dev = build_device(
            fe,
            &mut b,
            &options,
            tstep_default,
            tstop_default,
            &mut warnings,
        )?;
        b.add_boxed(dev);
    }
    let circuit = b.finish();
    check_structure(&circuit, &flat)?;
    passive::check_temperature_sweeps(&top.directives, &flat)?;
    warn_dangling(&flat, &mut warnings);

    // Analyses and outputs.
    let mut analyses = Vec::new();
    let mut saves = Vec::new();
    let mut ic = Vec::new();
    for d in &top.directives {
        match d {
            Directive::Ic { items, loc } => {
                for (node, e) in items {
                    let i = circuit
                        .node(node)
                        .ok_or_else(|| unknown_node(&circuit, node, ".ic", loc))?;
                    ic.push((i, global.eval(e, loc)?));
                }
            }
            Directive::Save { vectors, loc } => {
                // Node names of v(..) vectors are checked here, where the line is known.
                for v in vectors {
                    if let Some(inner) = v.strip_prefix("v(").and_then(|s| s.strip_suffix(')')) {
                        for node in inner.split(',').map(str::trim) {
                            if circuit.node(node).is_none() {
                                let what = format!("output vector '{v}'");
                                return Err(unknown_node(&circuit, node, &what, loc));
                            }
                        }
                    }
                }
                saves.extend(vectors.iter().cloned())
            }
            _ => {}
        }
    }
    for d in &top.directives {
        match d {
            Directive::Op { .. } => analyses.push(AnalysisRequest::Op),
            Directive::Tran {
                tstep,
                tstop,
                tstart,
                tmax,
                uic,
                loc,
            } => {
                let tstep = positive(global.eval(tstep, loc)?, "TSTEP", loc)?;
                let tstop = positive(global.eval(tstop, loc)?, "TSTOP", loc)?;
                let tstart = match tstart {
                    Some(e) => global.eval(e, loc)?,
                    None => 0.0,
                };
                if !(0.0..tstop).contains(&tstart) {
                    return Err(NetlistError::new(
                        loc.clone(),
                        format!(".tran: TSTART = {tstart} must lie in [0, TSTOP = {tstop})"),
                    ));
                }
                let tmax = match tmax {
                    Some(e) => Some(positive(global.eval(e, loc)?, "TMAX", loc)?),
                    None => None,
                };
                analyses.push(AnalysisRequest::Tran(TransientOptions {
                    tstep,
                    tstop,
                    tstart,
                    tmax,
                    uic: *uic,
                    ic: ic.clone(),
                    grid: Vec::new(),
                }));
            }
            // Directives Resona does not run were reported by the reader.
            Directive::Ac { sweep, loc } => {
                let err = |m: String| NetlistError::new(loc.clone(), m);
                let points = global.eval(&sweep.points, loc)?;
                if !(points >= 1.0 && points.fract() == 0.0 && points < 1e9) {
                    return Err(err(format!(
                        ".ac needs a whole number of points N ≥ 1, got {points}"
                    )));
                }
                let opts = AcOptions {
                    spacing: match sweep.spacing {
                        crate::netlist::AcSpacing::Dec => AcSpacing::Dec,
                        crate::netlist::AcSpacing::Oct => AcSpacing::Oct,
                        crate::netlist::AcSpacing::Lin => AcSpacing::Lin,
                    },
                    points: points as usize,
                    fstart: global.eval(&sweep.fstart, loc)?,
                    fstop: global.eval(&sweep.fstop, loc)?,
                };
                opts.validate().map_err(err)?;
                analyses.push(AnalysisRequest::Ac(opts));
            }
            Directive::Dc { sweeps, loc }
                if !sweeps.iter().any(|s| matches!(s.var, SweepVar::Param(_))) =>
            {
                let mut out = Vec::new();
                for s in sweeps {
                    out.push(dc_sweep_of(&circuit, &global, s)?);
                }
                let total: f64 = out.iter().map(|s| s.values.len() as f64).product();
                if total > crate::analysis::MAX_DC_POINTS as f64 {
                    return Err(NetlistError::new(
                        loc.clone(),
                        format!(
                            ".dc asks for {total:.3e} points, more than {}",
                            crate::analysis::MAX_DC_POINTS
                        ),
                    ));
                }
                analyses.push(AnalysisRequest::Dc(out));
            }
            Directive::Other { .. } => {}
            Directive::Nodeset { loc, .. } => warnings.push(Warning {
                loc: loc.clone(),
                message: "'.nodeset' is ignored (the operating point is found without it)".into(),
            }),
            _ => {}
        }
    }
    let (measures, fours) = measures_and_fours(top, &global)?;
    let params = global.values.clone();
    let mut unsupported = Vec::new();
    collect_unsupported(top, true, &mut unsupported);
    for d in &top.directives {
        if let Directive::Temp { more, loc, .. } = d
            && !more.is_empty()
        {
            warnings.push(Warning {
                loc: loc.clone(),
                message: format!(
                    "'.temp' lists {} temperatures; only the first is used",
                    more.len() + 1
                ),
            });
        }
    }
    for c in &deck.control {
        unsupported.push(Unsupported {
            directive: ".control".into(),
            message: format!(
                "the .control block ({} commands) is not run by Resona",
                c.commands.len()
            ),
            loc: c.loc.clone(),
        });
    }
    Ok(Elaborated {
        circuit,
        options,
        analyses,
        saves,
        params,
        warnings,
        measures,
        fours,
        unsupported,
    })
}

/// One `.dc` sweep with its values evaluated and its source checked.
fn dc_sweep_of(
    circuit: &Circuit,
    global: &Scope,
    s: &crate::netlist::Sweep,
) -> Result<DcSweep, NetlistError> {
    let loc = &s.loc;
    let var = match &s.var {
        SweepVar::Source(name) => {
            let found = circuit.devices().iter().any(|d| d.name() == name);
            let is_source = name.starts_with('v') || name.starts_with('i');
            if !found || !is_source {
                let e = NetlistError::new(
                    loc.clone(),
                    format!(".dc sweeps '{name}', which is not a V or I source of the circuit"),
                );
                let names = circuit.devices().iter().map(|d| d.name());
                return Err(match closest_name(name, names) {
                    Some(c) => e.with_hint(format!("did you mean '{c}'?")),
                    None => e,
                });
            }
            DcVariable::Source(name.clone())
        }
        SweepVar::Temp => DcVariable::Temp,
        SweepVar::Param(p) => {
            return Err(NetlistError::new(
                loc.clone(),
                format!(".dc PARAM {p} is not run by Resona"),
            ));
        }
    };
    let ev = |e: &Expr| global.eval(e, loc);
    let values = match &s.values {
        SweepValues::Linear { start, stop, step } => {
            sweep_values(DcSpacing::Lin, ev(start)?, ev(stop)?, ev(step)?)
        }
        SweepValues::Dec {
            start,
            stop,
            points,
        } => sweep_values(DcSpacing::Dec, ev(start)?, ev(stop)?, ev(points)?),
        SweepValues::Oct {
            start,
            stop,
            points,
        } => sweep_values(DcSpacing::Oct, ev(start)?, ev(stop)?, ev(points)?),
        SweepValues::List(v) => v.iter().map(ev).collect::<Result<Vec<_>, _>>().map(Ok)?,
    }
    .map_err(|m| NetlistError::new(loc.clone(), format!(".dc: {m}")))?;
    Ok(DcSweep { var, values })
}

/// The top level's `.meas` lines and its `.four` lines evaluated: NHARM (default 9),
/// NPERIODS (else `.options fourperiods`, else 1; -1: every whole period).
fn measures_and_fours(
    top: &Body,
    global: &Scope,
) -> Result<
    (
        Vec<crate::netlist::Measure>,
        Vec<crate::measure::four::FourRequest>,
    ),
    NetlistError,
> {
    use crate::measure::four::{FourPeriods, FourRequest};
    let periods_of = |x: f64, loc: &Loc, what: &str| -> Result<FourPeriods, NetlistError> {
        if x == -1.0 {
            Ok(FourPeriods::All)
        } else if x >= 1.0 && x.fract() == 0.0 && x <= 1e9 {
            Ok(FourPeriods::Last(x as usize))
        } else {
            Err(NetlistError::new(
                loc.clone(),
                format!("{what} must be a whole number of periods ≥ 1 (or -1: all), got {x}"),
            ))
        }
    };
    let mut default_periods = FourPeriods::Last(1);
    for d in &top.directives {
        if let Directive::Options { items, loc } = d {
            for (k, v) in items {
                if k == "fourperiods" {
                    let OptionValue::Number(e) = v else {
                        return Err(NetlistError::new(
                            loc.clone(),
                            "option 'fourperiods' needs a number",
                        ));
                    };
                    default_periods = periods_of(global.eval(e, loc)?, loc, "fourperiods")?;
                }
            }
        }
    }
    let mut measures = Vec::new();
    let mut fours = Vec::new();
    for d in &top.directives {
        match d {
            Directive::Meas(m) => measures.push(m.clone()),
            Directive::Four {
                freq,
                harmonics,
                periods,
                vectors,
                loc,
            } => {
                let freq = positive(global.eval(freq, loc)?, ".four FREQ", loc)?;
                let harmonics = match harmonics {
                    Some(e) => {
                        let n = global.eval(e, loc)?;
                        if !(n >= 1.0 && n.fract() == 0.0 && n <= 1e6) {
                            return Err(NetlistError::new(
                                loc.clone(),
                                format!(".four: NHARM must be a whole number ≥ 1, got {n}"),
                            ));
                        }
                        n as usize
                    }
                    None => 9,
                };
                let periods = match periods {
                    Some(e) => periods_of(global.eval(e, loc)?, loc, ".four NPERIODS")?,
                    None => default_periods,
                };
                fours.push(FourRequest {
                    freq,
                    harmonics,
                    periods,
                    vectors: vectors.clone(),
                    loc: loc.clone(),
                });
            }
            _ => {}
        }
    }
    Ok((measures, fours))
}

fn top_loc(deck: &Deck) -> Loc {
    deck.body
        .elements
        .first()
        .map(|e| e.loc.clone())
        .unwrap_or_else(|| Loc::new("<netlist>".into(), 1, 0))
}

fn positive(v: f64, what: &str, loc: &Loc) -> Result<f64, NetlistError> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(NetlistError::new(
            loc.clone(),
            format!(".tran {what} must be positive and finite, got {v}"),
        )
        .with_hint(".tran TSTEP TSTOP [TSTART [TMAX]] [UIC], times in seconds"))
    }
}

/// The candidate closest to `name` (as [`crate::circuit::closest_name`], ties broken
/// alphabetically), also accepting one swap of adjacent letters (`rlaod` for `rload`).
fn closest_name<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let mut cands: Vec<&str> = candidates.filter(|c| *c != name).collect();
    cands.sort_unstable();
    cands.dedup();
    let limit = (name.len() / 3).max(1);
    let swapped = |c: &str| {
        let (a, b) = (name.as_bytes(), c.as_bytes());
        a.len() == b.len() && {
            let diff: Vec<usize> = (0..a.len()).filter(|&i| a[i] != b[i]).collect();
            diff.len() == 2
                && diff[1] == diff[0] + 1
                && a[diff[0]] == b[diff[1]]
                && a[diff[1]] == b[diff[0]]
        }
    };
    cands
        .iter()
        .map(|c| {
            (
                if swapped(c) {
                    1
                } else {
                    edit_distance(name, c)
                },
                *c,
            )
        })
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

fn unknown_node(c: &Circuit, node: &str, what: &str, loc: &Loc) -> NetlistError {
    let e = NetlistError::new(loc.clone(), format!("unknown node '{node}' in {what}"));
    match closest_name(node, c.node_names()) {
        Some(s) => e.with_hint(format!("did you mean '{s}'?")),
        None => e,
    }
}
