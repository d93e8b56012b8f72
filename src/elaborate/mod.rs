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
use crate::circuit::closest_name;
use crate::circuit::{Circuit, CircuitBuilder};
use crate::diag::Loc;
use crate::expr::Expr;
use crate::netlist::{
    Body, Deck, Directive, NetlistError, OptionValue, SweepValues, SweepVar, Warning,
};
use std::collections::{HashMap, HashSet};

mod checks;
mod coupling;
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
    /// The top level's `.step` lines in order (the first is the innermost loop), then a
    /// `.temp` list of more than one temperature as the outermost; empty for one run.
    pub steps: Vec<StepSweep>,
    /// What the netlist asks for that Resona does not run (see [`check_supported`]
    /// (Elaborated::check_supported)), in netlist order.
    pub unsupported: Vec<Unsupported>,
}

/// What a `.step` line (or a `.temp` list) varies from run to run.
#[derive(Clone, Debug, PartialEq)]
pub enum StepVariable {
    /// A top-level `.param` (lowercase name).
    Param(String),
    /// The circuit temperature, °C (`.step temp`, a `.temp` list).
    Temp,
    /// The DC value (V or A) of the independent source of this lowercase name.
    Source(String),
    /// The value of the top-level resistor of this lowercase name, Ω.
    Resistor(String),
    /// A parameter of the top-level `.model` `model` (lowercase names).
    ModelParam {
        /// The model's name.
        model: String,
        /// The parameter.
        param: String,
    },
}

impl StepVariable {
    /// The name of the variable's column in CSVs: the parameter's, `temp`, the source's or
    /// resistor's (`V1`), or the model parameter's (`DMOD(N)`).
    pub fn column(&self) -> String {
        match self {
            StepVariable::Param(p) => p.clone(),
            StepVariable::Temp => "temp".into(),
            StepVariable::Source(n) | StepVariable::Resistor(n) => n.to_uppercase(),
            StepVariable::ModelParam { model, param } => {
                format!("{}({})", model.to_uppercase(), param.to_uppercase())
            }
        }
    }
}

/// One `.step` line evaluated: the variable and its values in order.
#[derive(Clone, Debug, PartialEq)]
pub struct StepSweep {
    /// What is varied.
    pub var: StepVariable,
    /// Its values (the variable's unit: °C, V, A, Ω, or the parameter's).
    pub values: Vec<f64>,
    /// The `.step` (or `.temp`) line.
    pub loc: Loc,
}

/// Most runs the `.step` lines of a deck may ask for, all nested together.
pub const MAX_STEP_RUNS: usize = 100_000;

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
    for d in &body.directives {
        let directive = d.name().to_string();
        let message = match d {
            Directive::Meas(_) | Directive::Four { .. } if top => continue,
            Directive::Meas(_) | Directive::Four { .. } => {
                format!(
                    "'{directive}' inside a subcircuit is not run by Resona (put it at the top level)"
                )
            }
            Directive::Step { .. } if top => continue,
            Directive::Step { .. } => {
                "'.step' inside a subcircuit is not run by Resona (put it at the top level)"
                    .to_string()
            }
            Directive::Other { .. } => format!("'{directive}' is not run by Resona"),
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
    // `.if` branches were chosen when the deck was read: a parameter they read is fixed.
    for (name, loc) in &deck.condition_params {
        if eo.param_overrides.contains_key(name) {
            return Err(NetlistError::new(
                loc.clone(),
                format!(
                    "parameter '{name}' chooses an .if branch here, so it cannot be overridden (--param, .step, .dc)"
                ),
            )
            .with_hint("the branches are chosen when the netlist is read; edit the .param line instead"));
        }
    }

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
    // Couplings (K) last: they read the inductors they name.
    let is_coupling = |fe: &&flatten::FlatElement| {
        matches!(
            fe.element.kind,
            crate::netlist::ElementKind::Coupling { .. }
        )
    };
    let in_order = flat
        .iter()
        .filter(|fe| !is_coupling(fe))
        .chain(flat.iter().filter(is_coupling));
    for fe in in_order {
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
            Directive::Dc { sweeps, loc } => {
                let mut out = Vec::new();
                for s in sweeps {
                    out.push(dc_sweep_of(&circuit, top, &global, s)?);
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
    let steps = steps_of(&circuit, top, &global)?;
    let mut unsupported = Vec::new();
    collect_unsupported(top, true, &mut unsupported);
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
        steps,
        unsupported,
    })
}

/// The deck's `.step` lines (first = innermost) and a `.temp` list (outermost), evaluated
/// and checked against the circuit.
fn steps_of(circuit: &Circuit, top: &Body, global: &Scope) -> Result<Vec<StepSweep>, NetlistError> {
    let mut out: Vec<StepSweep> = Vec::new();
    for d in &top.directives {
        let Directive::Step { sweep: s, loc } = d else {
            continue;
        };
        let var = match &s.var {
            SweepVar::Param(p) => {
                check_param(top, global, p, ".step", &s.loc)?;
                StepVariable::Param(p.clone())
            }
            SweepVar::Temp => StepVariable::Temp,
            SweepVar::Source(n) => {
                check_source(circuit, n, ".step", &s.loc)?;
                StepVariable::Source(n.clone())
            }
            SweepVar::Element(n) => {
                check_resistor(top, n, ".step", &s.loc)?;
                StepVariable::Resistor(n.clone())
            }
            SweepVar::ModelParam { kind, model, param } => {
                let Some(m) = top.models.iter().find(|m| &m.name == model) else {
                    let e = NetlistError::new(
                        s.loc.clone(),
                        format!(".step: no top-level .model named '{model}'"),
                    );
                    return Err(
                        match closest_name(model, top.models.iter().map(|m| m.name.as_str())) {
                            Some(c) => e.with_hint(format!("did you mean '{c}'?")),
                            None => e,
                        },
                    );
                };
                if !m.kind.eq_ignore_ascii_case(kind) {
                    return Err(NetlistError::new(
                        s.loc.clone(),
                        format!(
                            ".step {kind} {model}({param}): the model '{model}' is of type '{}', not '{kind}'",
                            m.kind
                        ),
                    ));
                }
                StepVariable::ModelParam {
                    model: model.clone(),
                    param: param.clone(),
                }
            }
        };
        if out.iter().any(|o| o.var == var) {
            return Err(NetlistError::new(
                s.loc.clone(),
                format!(".step: '{}' is stepped twice", var.column()),
            ));
        }
        let values = sweep_values_of(global, s, ".step")?;
        out.push(StepSweep {
            var,
            values,
            loc: loc.clone(),
        });
    }
    for d in &top.directives {
        if let Directive::Temp { value, more, loc } = d
            && !more.is_empty()
        {
            if out.iter().any(|o| o.var == StepVariable::Temp) {
                return Err(NetlistError::new(
                    loc.clone(),
                    "a .temp list and a .step temp in one deck: step the temperature once",
                ));
            }
            let values = std::iter::once(value)
                .chain(more)
                .map(|e| global.eval(e, loc))
                .collect::<Result<Vec<_>, _>>()?;
            out.push(StepSweep {
                var: StepVariable::Temp,
                values,
                loc: loc.clone(),
            });
        }
    }
    let runs: f64 = out.iter().map(|s| s.values.len() as f64).product();
    if let Some(s) = out.first()
        && runs > MAX_STEP_RUNS as f64
    {
        return Err(NetlistError::new(
            s.loc.clone(),
            format!(".step asks for {runs:.3e} runs, more than {MAX_STEP_RUNS}"),
        ));
    }
    Ok(out)
}

/// `p` must be a top-level `.param` (a `what` sweep of an unknown name is an error).
fn check_param(
    top: &Body,
    global: &Scope,
    p: &str,
    what: &str,
    loc: &Loc,
) -> Result<(), NetlistError> {
    if top.params.iter().any(|d| d.name == p) || global.values.contains_key(p) {
        return Ok(());
    }
    let e = NetlistError::new(
        loc.clone(),
        format!("{what} PARAM {p}: the deck has no top-level .param '{p}'"),
    );
    Err(
        match closest_name(p, top.params.iter().map(|d| d.name.as_str())) {
            Some(c) => e.with_hint(format!("did you mean '{c}'?")),
            None => e.with_hint(format!("define it: .param {p}=VALUE")),
        },
    )
}

/// `name` must be an independent V or I source of the circuit.
fn check_source(circuit: &Circuit, name: &str, what: &str, loc: &Loc) -> Result<(), NetlistError> {
    let found = circuit.devices().iter().any(|d| d.name() == name);
    let is_source = name.starts_with('v') || name.starts_with('i');
    if found && is_source {
        return Ok(());
    }
    let e = NetlistError::new(
        loc.clone(),
        format!("{what} sweeps '{name}', which is not a V or I source of the circuit"),
    );
    let names = circuit.devices().iter().map(|d| d.name());
    Err(match closest_name(name, names) {
        Some(c) => e.with_hint(format!("did you mean '{c}'?")),
        None => e,
    })
}

/// `name` must be a resistor at the top level of the deck.
fn check_resistor(top: &Body, name: &str, what: &str, loc: &Loc) -> Result<(), NetlistError> {
    let found = top
        .elements
        .iter()
        .any(|e| e.name == name && matches!(e.kind, crate::netlist::ElementKind::Resistor { .. }));
    if found {
        return Ok(());
    }
    let e = NetlistError::new(
        loc.clone(),
        format!("{what} sweeps '{name}', which is not a resistor at the top level of the deck"),
    );
    Err(
        match closest_name(name, top.elements.iter().map(|e| e.name.as_str())) {
            Some(c) => e.with_hint(format!("did you mean '{c}'?")),
            None => e,
        },
    )
}

/// One `.dc` sweep with its values evaluated and its source checked.
fn dc_sweep_of(
    circuit: &Circuit,
    top: &Body,
    global: &Scope,
    s: &crate::netlist::Sweep,
) -> Result<DcSweep, NetlistError> {
    let loc = &s.loc;
    let var = match &s.var {
        SweepVar::Source(name) => {
            check_source(circuit, name, ".dc", loc)?;
            DcVariable::Source(name.clone())
        }
        SweepVar::Temp => DcVariable::Temp,
        SweepVar::Param(p) => {
            check_param(top, global, p, ".dc", loc)?;
            DcVariable::Param(p.clone())
        }
        SweepVar::Element(name) => {
            check_resistor(top, name, ".dc", loc)?;
            DcVariable::Resistor(name.clone())
        }
        SweepVar::ModelParam { kind, model, param } => {
            return Err(NetlistError::new(
                loc.clone(),
                format!(".dc cannot sweep the model parameter {kind} {model}({param})"),
            )
            .with_hint(".step it instead: .step TYPE MODEL(PARAM) START STOP STEP"));
        }
    };
    let values = sweep_values_of(global, s, ".dc")?;
    Ok(DcSweep { var, values })
}

/// A sweep's values evaluated; `what` (`.dc`, `.step`) names it in errors.
fn sweep_values_of(
    global: &Scope,
    s: &crate::netlist::Sweep,
    what: &str,
) -> Result<Vec<f64>, NetlistError> {
    let loc = &s.loc;
    let ev = |e: &Expr| global.eval(e, loc);
    match &s.values {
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
    .map_err(|m| NetlistError::new(loc.clone(), format!("{what}: {m}")))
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

fn unknown_node(c: &Circuit, node: &str, what: &str, loc: &Loc) -> NetlistError {
    let e = NetlistError::new(loc.clone(), format!("unknown node '{node}' in {what}"));
    match closest_name(node, c.node_names()) {
        Some(s) => e.with_hint(format!("did you mean '{s}'?")),
        None => e,
    }
}
