//! Elaboration: a parsed deck becomes a flat [`Circuit`]. Subcircuits are
//! flattened with hierarchical names (element `x1.r4`, node `x1.n2`),
//! parameters evaluated with lexical scoping (instance overrides, then the
//! subcircuit's defaults, then global `.param`s), nodes and branch currents
//! numbered, devices built, and the structure checked before anything is
//! solved.

use crate::analysis::{Method, SimOptions, SolverKind, TransientOptions};
use crate::circuit::{Circuit, CircuitBuilder, edit_distance, is_ground};
use crate::devices::{
    Behavioral, BehavioralInput, BehavioralKind, Capacitor, Cccs, Ccvs, CurrentSource, Device,
    Edge, EdgeKind, Inductor, MAX_ORDER, PolyKind, Resistor, Vccs, Vcvs, VoltageSource, Waveform,
};
use crate::diag::Loc;
use crate::expr::{Env, Expr, Program};
use crate::netlist::{
    BehavioralOutput, Body, CurrentControl, Deck, Directive, Element, ElementKind, ModelDef,
    NetlistError, OptionValue, SourceSpec, Subckt, TransientSource, VoltageControl, Warning,
};
use std::collections::{HashMap, HashSet};

mod devices;
pub mod load;
pub mod tolerance;
mod topology;
use devices::{poly_current, poly_voltage, semiconductor, table};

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
                "Resona runs .op and .tran; to run those and only warn about the rest, allow unsupported directives (resona run --allow-unsupported)",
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
            Directive::Ac { .. }
            | Directive::Dc { .. }
            | Directive::Step { .. }
            | Directive::Other { .. } => format!("'{directive}' is not run by Resona"),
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
    let mut warnings = deck.warnings.clone();
    let top = &deck.body;

    // Global parameters.
    let mut global = Scope::root();
    for (k, v) in &eo.param_overrides {
        global.values.insert(k.clone(), *v);
    }
    tolerance::enter_top();
    global.define_all(&top.params, &top.funcs, None)?;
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
    let mut seen = HashMap::new();
    for fe in &flat {
        if let Some(prev) = seen.insert(fe.name.clone(), fe.element.loc.clone()) {
            return Err(NetlistError::new(
                fe.element.loc.clone(),
                format!(
                    "duplicate element name '{}' (first defined at {prev})",
                    fe.name
                ),
            )
            .with_hint(
                "element names are case-insensitive and must be unique; rename one of them",
            ));
        }
        for n in fe.nodes.iter().chain(&fe.control_nodes) {
            b.node(n);
        }
    }
    for fe in &flat {
        if has_branch(&fe.element.kind) {
            b.branch(&fe.name);
        }
    }

    // Pass 3: devices.
    let mut options = SimOptions::default();
    apply_options(&top.directives, &global, &mut options, &mut warnings)?;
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

/// A parameter scope: values defined here, then the parent's.
#[derive(Clone, Debug, Default)]
struct Scope {
    values: HashMap<String, f64>,
    funcs: HashMap<String, (Vec<String>, Expr)>,
    parent: Option<Box<Scope>>,
}

struct ScopeEnv<'a>(&'a Scope, &'a CallBudget);

/// Bounds the `.func` calls made while evaluating one value: a function that calls
/// itself (possible through a redefinition) or an exponential call tree stops here.
#[derive(Default)]
struct CallBudget {
    depth: std::cell::Cell<usize>,
    calls: std::cell::Cell<usize>,
    exceeded: std::cell::Cell<bool>,
}

/// Deepest nesting of `.func` calls, and most calls, for one value.
const MAX_FUNC_DEPTH: usize = 32;
const MAX_FUNC_CALLS: usize = 100_000;

impl Env for ScopeEnv<'_> {
    fn param(&self, name: &str) -> Option<f64> {
        self.0.lookup(name)
    }
    fn call(&self, name: &str, args: &[f64]) -> Option<f64> {
        // Tolerance analysis: sampled values of agauss, gauss, ...
        if let Some(v) = tolerance::call(name, args) {
            return Some(v);
        }
        let (formals, body) = self.0.func(name)?;
        if formals.len() != args.len() {
            return None;
        }
        let budget = self.1;
        if budget.depth.get() >= MAX_FUNC_DEPTH || budget.calls.get() >= MAX_FUNC_CALLS {
            budget.exceeded.set(true);
            return None;
        }
        budget.calls.set(budget.calls.get() + 1);
        budget.depth.set(budget.depth.get() + 1);
        let mut local = Scope {
            parent: Some(Box::new(self.0.clone())),
            ..Default::default()
        };
        for (f, a) in formals.iter().zip(args) {
            local.values.insert(f.clone(), *a);
        }
        let v = body.eval(&ScopeEnv(&local, budget)).ok();
        budget.depth.set(budget.depth.get() - 1);
        v
    }
}

impl Scope {
    fn root() -> Self {
        Scope::default()
    }
    fn child(&self) -> Self {
        Scope {
            parent: Some(Box::new(self.clone())),
            ..Default::default()
        }
    }
    fn lookup(&self, name: &str) -> Option<f64> {
        match self.values.get(name) {
            Some(v) => Some(*v),
            None => match name {
                "temp" => None,
                _ => self.parent.as_ref().and_then(|p| p.lookup(name)),
            },
        }
    }
    fn func(&self, name: &str) -> Option<&(Vec<String>, Expr)> {
        self.funcs
            .get(name)
            .or_else(|| self.parent.as_ref().and_then(|p| p.func(name)))
    }
    fn eval(&self, e: &Expr, loc: &Loc) -> Result<f64, NetlistError> {
        self.eval_in(e, loc, None)
    }
    /// Evaluates a value of element `owner` (named in the messages), if given.
    fn eval_in(&self, e: &Expr, loc: &Loc, owner: Option<&str>) -> Result<f64, NetlistError> {
        let of = owner.map(|o| format!(" in '{o}'")).unwrap_or_default();
        let budget = CallBudget::default();
        let v = e.eval(&ScopeEnv(self, &budget)).map_err(|err| {
            if budget.exceeded.get() {
                return NetlistError::new(
                    loc.clone(),
                    format!(
                        "function calls nested more than {MAX_FUNC_DEPTH} deep, or more than {MAX_FUNC_CALLS} of them{of}"
                    ),
                )
                .with_hint("a .func may not call itself, directly or through a redefinition");
            }
            let mut ne = NetlistError::new(loc.clone(), format!("{err}{of}"));
            if let crate::expr::EvalError::UndefinedParam(p) = &err {
                let names: Vec<&str> = self.all_names();
                ne = match closest_name(p, names.into_iter()) {
                    Some(s) => ne.with_hint(format!("did you mean '{s}'?")),
                    None => ne.with_hint(format!(
                        "define '{p}' with .param, or as a subcircuit parameter (params: {p}=...)"
                    )),
                };
            }
            if let crate::expr::EvalError::NotANumber(_) = &err {
                ne = ne.with_hint("check for sqrt or log of a negative value, or 0/0");
            }
            ne
        })?;
        if !v.is_finite() {
            return Err(
                NetlistError::new(loc.clone(), format!("value is not finite ({v}){of}"))
                    .with_hint("check for a division by zero or an overflowing exponent"),
            );
        }
        Ok(v)
    }
    fn all_names(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self.values.keys().map(String::as_str).collect();
        if let Some(p) = &self.parent {
            v.extend(p.all_names());
        }
        v
    }
    /// Defines `.param`s in order (each may use the ones before it, and the
    /// ones after it when they do not depend on it).
    fn define_all(
        &mut self,
        params: &[crate::netlist::ParamDef],
        funcs: &[crate::netlist::FuncDef],
        _loc: Option<&Loc>,
    ) -> Result<(), NetlistError> {
        for f in funcs {
            self.funcs
                .insert(f.name.clone(), (f.args.clone(), f.body.clone()));
        }
        let mut pending: Vec<&crate::netlist::ParamDef> = params.iter().collect();
        // Repeatedly evaluate what can be evaluated; bounded by the count.
        for _ in 0..=params.len() {
            if pending.is_empty() {
                break;
            }
            let mut rest = Vec::new();
            let mut progressed = false;
            for p in pending {
                if self.values.contains_key(&p.name)
                    && self.parent.is_none()
                    && self.is_override(&p.name)
                {
                    progressed = true;
                    continue;
                }
                tolerance::owner_param(&p.name);
                match p.value.eval(&ScopeEnv(self, &CallBudget::default())) {
                    Ok(v) if v.is_finite() => {
                        self.values.insert(p.name.clone(), v);
                        progressed = true;
                    }
                    _ => rest.push(p),
                }
            }
            pending = rest;
            if !progressed {
                break;
            }
        }
        if let Some(p) = pending.first() {
            // Report the first failure with its real cause.
            let v = self.eval(&p.value, &p.loc)?;
            return Err(NetlistError::new(
                p.loc.clone(),
                format!("parameter '{}' could not be evaluated ({v})", p.name),
            ));
        }
        Ok(())
    }
    fn is_override(&self, _name: &str) -> bool {
        true
    }
}

/// One flattened element instance.
struct FlatElement<'a> {
    name: String,
    element: &'a Element,
    nodes: Vec<String>,
    scope: std::rc::Rc<Scope>,
    /// Hierarchical prefix ("" at top level, "x1." inside x1).
    prefix: String,
    /// Pin map of the enclosing instance (to resolve node names inside expressions).
    node_map: std::rc::Rc<HashMap<String, String>>,
    models: Vec<&'a ModelDef>,
    /// Controlling node names (E/G), mapped to the flat circuit.
    control_nodes: Vec<String>,
    /// `.global` nodes (kept unprefixed inside subcircuits).
    globals: std::rc::Rc<HashSet<String>>,
}

struct Flatten<'a, 'b> {
    flat: &'b mut Vec<FlatElement<'a>>,
    global_nodes: &'b HashSet<String>,
    globals: std::rc::Rc<HashSet<String>>,
    warnings: &'b mut Vec<Warning>,
    /// Elements and instances flattened so far.
    count: usize,
    /// Memo of [`Flatten::expanded_size`] by body, depth and the definitions in scope.
    sizes: HashMap<(usize, usize, Vec<usize>), usize>,
}

impl<'a> Flatten<'a, '_> {
    fn map_node(&self, node: &str, prefix: &str, pins: &HashMap<String, String>) -> String {
        if is_ground(node) {
            return "0".to_string();
        }
        if let Some(m) = pins.get(node) {
            return m.clone();
        }
        if prefix.is_empty() || self.global_nodes.contains(node) {
            return node.to_string();
        }
        format!("{prefix}{node}")
    }

    /// How many elements and instances `body` flattens to when its subcircuit names
    /// resolve through `defs` (which ends with `body`), capped a little above
    /// [`MAX_ELEMENTS`].
    fn expanded_size(&mut self, body: &'a Body, defs: &[&'a Body], depth: usize) -> usize {
        // Only the bodies on the chain that define subcircuits affect name resolution.
        let scope: Vec<usize> = defs
            .iter()
            .filter(|d| !d.subckts.is_empty())
            .map(|d| std::ptr::from_ref(*d) as usize)
            .collect();
        let key = (std::ptr::from_ref(body) as usize, depth, scope);
        if let Some(&v) = self.sizes.get(&key) {
            return v;
        }
        let mut total = 0usize;
        for el in &body.elements {
            total = total.saturating_add(1);
            if let ElementKind::Instance { subckt, .. } = &el.kind
                && let Some(def) = find_subckt(defs, subckt)
                && depth < MAX_DEPTH
            {
                let mut chain = defs.to_vec();
                chain.push(&def.body);
                total = total.saturating_add(self.expanded_size(&def.body, &chain, depth + 1));
            }
            if total > MAX_ELEMENTS {
                break;
            }
        }
        self.sizes.insert(key, total);
        total
    }

    /// Flattens `body` (the top level or one subcircuit instance).
    fn body(
        &mut self,
        body: &'a Body,
        defs: &[&'a Body],
        prefix: &str,
        pins: &HashMap<String, String>,
        scope: &Scope,
        depth: usize,
    ) -> Result<(), NetlistError> {
        let scope_rc = std::rc::Rc::new(scope.clone());
        let pins_rc = std::rc::Rc::new(pins.clone());
        let mut models: Vec<&'a ModelDef> = Vec::new();
        for d in defs.iter().rev() {
            models.extend(d.models.iter());
        }
        for d in &body.directives {
            if let (false, Directive::Tran { loc, .. } | Directive::Op { loc }) =
                (prefix.is_empty(), d)
            {
                self.warnings.push(Warning {
                    loc: loc.clone(),
                    message: "analysis directive inside a subcircuit is ignored".into(),
                });
            }
        }
        for el in &body.elements {
            let name = format!("{prefix}{}", el.name);
            self.count += 1;
            if self.count > MAX_ELEMENTS {
                return Err(NetlistError::new(
                    el.loc.clone(),
                    format!(
                        "the flattened circuit has more than {MAX_ELEMENTS} elements and instances (at '{name}')"
                    ),
                ));
            }
            if let ElementKind::Instance {
                nodes,
                subckt,
                params,
            } = &el.kind
            {
                let def = find_subckt(defs, subckt).ok_or_else(|| {
                    let mut names: Vec<&str> = Vec::new();
                    for d in defs {
                        names.extend(d.subckts.iter().map(|s| s.name.as_str()));
                    }
                    let e = NetlistError::new(
                        el.loc.clone(),
                        format!("unknown subcircuit '{subckt}' in instance '{}'", el.name),
                    );
                    match closest_name(subckt, names.into_iter()) {
                        Some(s) => e.with_hint(format!("did you mean '{s}'?")),
                        None => {
                            e.with_hint("define it with .subckt or .include the file that does")
                        }
                    }
                })?;
                if def.pins.len() != nodes.len() {
                    return Err(NetlistError::new(
                        el.loc.clone(),
                        format!(
                            "instance '{}' connects {} node(s) but subcircuit '{}' has {} pin(s) ({})",
                            el.name,
                            nodes.len(),
                            def.name,
                            def.pins.len(),
                            def.pins.join(" ")
                        ),
                    )
                    .with_hint(format!("'{}' is defined at {}", def.name, def.loc)));
                }
                if depth + 1 > MAX_DEPTH {
                    return Err(NetlistError::new(
                        el.loc.clone(),
                        format!(
                            "subcircuit nesting deeper than {MAX_DEPTH} levels at '{name}': recursive instantiation of '{}'?",
                            def.name
                        ),
                    ));
                }
                // Instance scope: defaults, overridden by instance values (evaluated in the caller's scope).
                let mut child = scope.child();
                tolerance::enter_instance(&name);
                for (k, v) in params {
                    if !def.params.iter().any(|p| &p.name == k) {
                        let names = def.params.iter().map(|p| p.name.as_str());
                        let e = NetlistError::new(
                            el.loc.clone(),
                            format!(
                                "subcircuit '{}' has no parameter '{k}' (instance '{name}')",
                                def.name
                            ),
                        );
                        return Err(match closest_name(k, names) {
                            Some(s) => e.with_hint(format!("did you mean '{s}'?")),
                            None if def.params.is_empty() => e.with_hint(format!(
                                "'{}' (defined at {}) takes no parameters",
                                def.name, def.loc
                            )),
                            None => e.with_hint(format!(
                                "'{}' takes: {}",
                                def.name,
                                def.params
                                    .iter()
                                    .map(|p| p.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(" ")
                            )),
                        });
                    }
                    tolerance::owner_param(k);
                    child.values.insert(k.clone(), scope.eval(v, &el.loc)?);
                }
                let mut defaults = Vec::new();
                for p in &def.params {
                    if !child.values.contains_key(&p.name) {
                        defaults.push(p.clone());
                    }
                }
                child.define_all(&defaults, &[], Some(&el.loc))?;
                child.define_all(&def.body.params, &def.body.funcs, Some(&el.loc))?;
                let mut child_pins = HashMap::new();
                for (pin, actual) in def.pins.iter().zip(nodes) {
                    child_pins.insert(pin.clone(), self.map_node(actual, prefix, pins));
                }
                let mut child_defs = defs.to_vec();
                child_defs.push(&def.body);
                let size = self.expanded_size(&def.body, &child_defs, depth + 1);
                if self.count.saturating_add(size) > MAX_ELEMENTS {
                    let e = NetlistError::new(
                        el.loc.clone(),
                        format!(
                            "instance '{name}' of subcircuit '{}' expands to more than {MAX_ELEMENTS} elements and instances",
                            def.name
                        ),
                    );
                    return Err(if instantiates_itself(def, &child_defs) {
                        e.with_hint(format!(
                            "'{}' instantiates itself (directly or through other subcircuits), so its expansion never ends",
                            def.name
                        ))
                    } else {
                        e.with_hint(format!("'{}' is defined at {}", def.name, def.loc))
                    });
                }
                let child_prefix = format!("{name}.");
                self.body(
                    &def.body,
                    &child_defs,
                    &child_prefix,
                    &child_pins,
                    &child,
                    depth + 1,
                )?;
                continue;
            }
            let nodes = el
                .kind
                .nodes()
                .into_iter()
                .map(|n| self.map_node(n, prefix, pins))
                .collect();
            let control_nodes = match &el.kind {
                ElementKind::Vcvs { control, .. } | ElementKind::Vccs { control, .. } => {
                    match control {
                        VoltageControl::Linear { control, .. } => control.to_vec(),
                        VoltageControl::Poly { control, .. } => {
                            control.iter().flat_map(|c| c.iter().cloned()).collect()
                        }
                        _ => Vec::new(),
                    }
                }
                _ => Vec::new(),
            }
            .into_iter()
            .map(|n| self.map_node(&n, prefix, pins))
            .collect();
            self.flat.push(FlatElement {
                name,
                element: el,
                nodes,
                scope: scope_rc.clone(),
                prefix: prefix.to_string(),
                node_map: pins_rc.clone(),
                models: models.clone(),
                control_nodes,
                globals: self.globals.clone(),
            });
        }
        Ok(())
    }
}

/// True if subcircuit `def`, whose body ends `defs`, instantiates itself directly or
/// through other subcircuits.
fn instantiates_itself(def: &Subckt, defs: &[&Body]) -> bool {
    let mut seen = HashSet::new();
    let mut stack = vec![defs.to_vec()];
    while let Some(chain) = stack.pop() {
        let Some(body) = chain.last() else { continue };
        if !seen.insert(std::ptr::from_ref(*body)) {
            continue;
        }
        for el in &body.elements {
            if let ElementKind::Instance { subckt, .. } = &el.kind
                && let Some(d) = find_subckt(&chain, subckt)
            {
                if std::ptr::eq(d, def) {
                    return true;
                }
                let mut next = chain.clone();
                next.push(&d.body);
                stack.push(next);
            }
        }
    }
    false
}

fn find_subckt<'a>(defs: &[&'a Body], name: &str) -> Option<&'a Subckt> {
    defs.iter().rev().find_map(|d| d.subckt(name))
}

fn has_branch(k: &ElementKind) -> bool {
    matches!(
        k,
        ElementKind::VoltageSource { .. }
            | ElementKind::Inductor { .. }
            | ElementKind::Vcvs { .. }
            | ElementKind::Ccvs { .. }
            | ElementKind::Behavioral {
                output: BehavioralOutput::Voltage,
                ..
            }
    )
}

impl FlatElement<'_> {
    fn loc(&self) -> &Loc {
        &self.element.loc
    }
    fn eval(&self, e: &Expr) -> Result<f64, NetlistError> {
        tolerance::owner_element(&self.name);
        self.scope.eval_in(e, self.loc(), Some(&self.name))
    }
    fn node(&self, b: &CircuitBuilder, k: usize) -> usize {
        // Every node was created in pass 2.
        b.node_index_or_ground(&self.nodes[k])
    }
    fn control_node(&self, b: &CircuitBuilder, k: usize) -> usize {
        b.node_index_or_ground(&self.control_nodes[k])
    }
    fn err(&self, msg: impl Into<String>) -> NetlistError {
        NetlistError::new(self.loc().clone(), msg)
    }
    fn map_node_name(&self, n: &str) -> String {
        if is_ground(n) {
            return "0".into();
        }
        if let Some(m) = self.node_map.get(n) {
            return m.clone();
        }
        if self.globals.contains(n) {
            return n.to_string();
        }
        format!("{}{n}", self.prefix)
    }
    fn map_source_name(&self, s: &str) -> String {
        format!("{}{s}", self.prefix)
    }
    fn branch_of(&self, b: &CircuitBuilder, source: &str) -> Result<usize, NetlistError> {
        let full = self.map_source_name(source);
        b.branch_of(&full).ok_or_else(|| {
            self.err(format!(
                "'{}' refers to the current of '{source}', which is not a voltage source, inductor or voltage-output source in this scope",
                self.element.name
            ))
        })
    }
}

fn finite_nonzero(fe: &FlatElement, v: f64, what: &str) -> Result<f64, NetlistError> {
    if v == 0.0 {
        return Err(fe
            .err(format!("{what} of '{}' must not be zero", fe.name))
            .with_hint(
                "for a short circuit use a 0 V voltage source, or a small value such as 1u",
            ));
    }
    Ok(v)
}

fn param<'e>(params: &'e [(String, Expr)], name: &str) -> Option<&'e Expr> {
    params.iter().find(|(k, _)| k == name).map(|(_, v)| v)
}

fn build_device(
    fe: &FlatElement,
    b: &mut CircuitBuilder,
    options: &SimOptions,
    tstep: f64,
    tstop: f64,
    warnings: &mut Vec<Warning>,
) -> Result<Box<dyn Device>, NetlistError> {
    let name = fe.name.clone();
    let n0 = fe.node(b, 0);
    let n1 = if fe.nodes.len() > 1 { fe.node(b, 1) } else { 0 };
    let _ = options;
    Ok(match &fe.element.kind {
        ElementKind::Resistor {
            value,
            model,
            params,
            ..
        } => {
            let v = match (value, param(params, "r")) {
                (Some(v), _) | (None, Some(v)) => fe.eval(v)?,
                (None, None) => {
                    let m = model
                        .as_ref()
                        .and_then(|m| fe.models.iter().find(|d| &d.name == m));
                    match m.and_then(|m| param(&m.params, "r")) {
                        Some(v) => fe.eval(v)?,
                        None => return Err(fe.err(format!("resistor '{name}' has no value"))),
                    }
                }
            };
            let m = match param(params, "m") {
                Some(e) => fe.eval(e)?,
                None => 1.0,
            };
            let v = tolerance::passive(fe, v)?;
            Box::new(Resistor::new(
                name,
                n0,
                n1,
                finite_nonzero(fe, v, "resistance")? / m,
            ))
        }
        ElementKind::Capacitor {
            value, ic, params, ..
        } => {
            let m = match param(params, "m") {
                Some(e) => fe.eval(e)?,
                None => 1.0,
            };
            let ic = ic.as_ref().map(|e| fe.eval(e)).transpose()?;
            let c = tolerance::passive(fe, fe.eval(value)?)?;
            Box::new(Capacitor::new(name, n0, n1, c * m, ic))
        }
        ElementKind::Inductor { value, ic, .. } => {
            let k = b.branch_of(&name).expect("branch allocated");
            let ic = ic.as_ref().map(|e| fe.eval(e)).transpose()?;
            let l = tolerance::passive(fe, fe.eval(value)?)?;
            Box::new(Inductor::new(
                name,
                n0,
                n1,
                k,
                finite_nonzero(fe, l, "inductance")?,
                ic,
            ))
        }
        ElementKind::VoltageSource { source, .. } => {
            let k = b.branch_of(&name).expect("branch allocated");
            let (dc, w) = source_values(fe, source, tstep, tstop)?;
            Box::new(VoltageSource::new(name, n0, n1, k, dc, w))
        }
        ElementKind::CurrentSource { source, .. } => {
            let (dc, w) = source_values(fe, source, tstep, tstop)?;
            Box::new(CurrentSource::new(name, n0, n1, dc, w))
        }
        ElementKind::Vcvs { control, .. } => {
            let k = b.branch_of(&name).expect("branch allocated");
            match control {
                VoltageControl::Linear { gain, .. } => {
                    let (cp, cn) = (fe.control_node(b, 0), fe.control_node(b, 1));
                    Box::new(Vcvs::new(name, n0, n1, cp, cn, k, fe.eval(gain)?))
                }
                VoltageControl::Value(e) => {
                    behavioral(fe, b, n0, n1, BehavioralKind::Voltage { branch: k }, e)?
                }
                VoltageControl::Poly { coeffs, .. } => {
                    poly_voltage(fe, b, n0, n1, PolyKind::Voltage { branch: k }, coeffs)?
                }
                VoltageControl::Table { input, points } => table(
                    fe,
                    b,
                    n0,
                    n1,
                    BehavioralKind::Voltage { branch: k },
                    input,
                    points,
                )?,
            }
        }
        ElementKind::Vccs { control, .. } => match control {
            VoltageControl::Linear { gain, .. } => {
                let (cp, cn) = (fe.control_node(b, 0), fe.control_node(b, 1));
                Box::new(Vccs::new(name, n0, n1, cp, cn, fe.eval(gain)?))
            }
            VoltageControl::Value(e) => behavioral(fe, b, n0, n1, BehavioralKind::Current, e)?,
            VoltageControl::Poly { coeffs, .. } => {
                poly_voltage(fe, b, n0, n1, PolyKind::Current, coeffs)?
            }
            VoltageControl::Table { input, points } => {
                table(fe, b, n0, n1, BehavioralKind::Current, input, points)?
            }
        },
        ElementKind::Cccs { control, .. } => match control {
            CurrentControl::Linear { source, gain } => {
                let kc = fe.branch_of(b, source)?;
                Box::new(Cccs::new(name, n0, n1, kc, fe.eval(gain)?))
            }
            CurrentControl::Poly { sources, coeffs } => {
                poly_current(fe, b, n0, n1, PolyKind::Current, sources, coeffs)?
            }
        },
        ElementKind::Ccvs { control, .. } => {
            let k = b.branch_of(&name).expect("branch allocated");
            match control {
                CurrentControl::Linear { source, gain } => {
                    let kc = fe.branch_of(b, source)?;
                    Box::new(Ccvs::new(name, n0, n1, kc, k, fe.eval(gain)?))
                }
                CurrentControl::Poly { sources, coeffs } => poly_current(
                    fe,
                    b,
                    n0,
                    n1,
                    PolyKind::Voltage { branch: k },
                    sources,
                    coeffs,
                )?,
            }
        }
        ElementKind::Behavioral { output, expr, .. } => {
            let kind = match output {
                BehavioralOutput::Voltage => BehavioralKind::Voltage {
                    branch: b.branch_of(&name).expect("branch allocated"),
                },
                BehavioralOutput::Current => BehavioralKind::Current,
            };
            behavioral(fe, b, n0, n1, kind, expr)?
        }
        ElementKind::Diode { .. } | ElementKind::Jfet { .. } | ElementKind::Bjt { .. } => {
            semiconductor(fe, b, options, warnings)?
        }
        ElementKind::Instance { .. } => unreachable!("instances are flattened"),
    })
}

/// Builds a behavioural source: parameters substituted, node and source names
/// mapped to the flat circuit, then compiled.
fn behavioral(
    fe: &FlatElement,
    b: &CircuitBuilder,
    p: usize,
    n: usize,
    kind: BehavioralKind,
    expr: &Expr,
) -> Result<Box<dyn Device>, NetlistError> {
    Ok(Box::new(behavioral_source(fe, b, p, n, kind, expr)?))
}

fn behavioral_source(
    fe: &FlatElement,
    b: &CircuitBuilder,
    p: usize,
    n: usize,
    kind: BehavioralKind,
    expr: &Expr,
) -> Result<Behavioral, NetlistError> {
    let scope = &fe.scope;
    // User functions (.func) are inlined before compiling.
    let expr = &expr
        .inline_calls(&|name| scope.func(name).cloned())
        .map_err(|e| fe.err(format!("in '{}': {e}", fe.name)))?;
    let substituted = expr.substitute(&|name| match name {
        "time" | "temp" => None,
        _ => scope.lookup(name),
    });
    let mapped = substituted.map_names(&|node| fe.map_node_name(node), &|src| {
        fe.map_source_name(src)
    });
    let mut inputs: Vec<BehavioralInput> = Vec::new();
    let mut error: Option<String> = None;
    let mut keys: Vec<Expr> = Vec::new();
    let resolve = |leaf: &Expr| -> Option<BehavioralInput> {
        match leaf {
            Expr::Voltage(a, bn) => {
                let ia = b.node_index_or_none(a)?;
                let ib = match bn {
                    Some(x) => b.node_index_or_none(x)?,
                    None => 0,
                };
                Some(BehavioralInput::Unknowns {
                    plus: ia,
                    minus: ib,
                })
            }
            Expr::Current(s) => b
                .branch_of(s)
                .map(|k| BehavioralInput::Unknowns { plus: k, minus: 0 }),
            Expr::Ident(i) if i == "time" => Some(BehavioralInput::Time),
            Expr::Ident(i) if i == "temp" => Some(BehavioralInput::Temperature),
            _ => None,
        }
    };
    // Assign input slots in order of first appearance.
    mapped.visit(&mut |e| {
        if matches!(e, Expr::Voltage(..) | Expr::Current(_) | Expr::Ident(_)) && !keys.contains(e) {
            match resolve(e) {
                Some(inp) => {
                    keys.push(e.clone());
                    inputs.push(inp);
                }
                None => {
                    if error.is_none() {
                        error = Some(match e {
                            Expr::Voltage(a, _) => {
                                format!(
                                    "unknown node in '{}' of '{}'",
                                    describe_leaf(e, a),
                                    fe.name
                                )
                            }
                            Expr::Current(s) => {
                                format!("i({s}) in '{}': no such voltage source", fe.name)
                            }
                            Expr::Ident(i) => format!("undefined parameter '{i}' in '{}'", fe.name),
                            _ => "unresolved input".into(),
                        });
                    }
                }
            }
        }
    });
    if let Some(e) = error {
        return Err(fe.err(e));
    }
    let program = Program::compile(&mapped, &|leaf| keys.iter().position(|k| k == leaf))
        .map_err(|e| fe.err(format!("in '{}': {}", fe.name, e.message)))?;
    Ok(Behavioral::new(
        fe.name.clone(),
        p,
        n,
        kind,
        program,
        inputs,
    ))
}

fn describe_leaf(_e: &Expr, a: &str) -> String {
    format!("v({a})")
}

/// Evaluates a source's DC value and transient waveform (ngspice defaults:
/// PULSE TR/TF default to TSTEP, PW/PER to TSTOP).
fn source_values(
    fe: &FlatElement,
    s: &SourceSpec,
    tstep: f64,
    tstop: f64,
) -> Result<(f64, Option<Waveform>), NetlistError> {
    let dc = match &s.dc {
        Some(e) => fe.eval(e)?,
        None => 0.0,
    };
    let args = |v: &Vec<Expr>, max: usize, what: &str| -> Result<Vec<f64>, NetlistError> {
        if v.len() > max {
            return Err(fe.err(format!(
                "{what} takes at most {max} values, got {}",
                v.len()
            )));
        }
        v.iter().map(|e| fe.eval(e)).collect()
    };
    let w = match &s.transient {
        None => None,
        Some(TransientSource::Sin(v)) => {
            let a = args(v, 6, "SIN")?;
            if a.len() < 2 {
                return Err(fe.err(format!("SIN of '{}' needs at least VO VA", fe.name)));
            }
            let g = |k: usize| a.get(k).copied().unwrap_or(0.0);
            // ngspice: FREQ defaults to 1/TSTOP.
            let freq = match a.get(2) {
                Some(&f) => f,
                None if tstop > 0.0 => 1.0 / tstop,
                None => {
                    return Err(fe.err(format!(
                        "SIN of '{}' has no FREQ and there is no .tran to default it from",
                        fe.name
                    )));
                }
            };
            Some(Waveform::Sin {
                vo: g(0),
                va: g(1),
                freq,
                td: g(3),
                theta: g(4),
                phase: g(5),
            })
        }
        Some(TransientSource::Pulse(v)) => {
            let a = args(v, 8, "PULSE")?;
            if a.len() < 2 {
                return Err(fe.err(format!("PULSE of '{}' needs at least V1 V2", fe.name)));
            }
            let g = |k: usize, d: f64| {
                a.get(k)
                    .copied()
                    .filter(|x| *x != 0.0 || k < 3)
                    .unwrap_or(d)
            };
            let tr = g(3, tstep);
            let tf = g(4, tstep);
            let pw = g(5, tstop);
            let per = g(6, tstop.max(tr + tf + pw));
            let np = a.get(7).map(|x| *x as usize).unwrap_or(0);
            Some(Waveform::Pulse {
                v1: a[0],
                v2: a[1],
                td: g(2, 0.0),
                tr: if tr > 0.0 {
                    tr
                } else {
                    tstop.max(1e-12) * 1e-6
                },
                tf: if tf > 0.0 {
                    tf
                } else {
                    tstop.max(1e-12) * 1e-6
                },
                pw,
                per,
                np,
            })
        }
        Some(TransientSource::Pwl { points, options }) => {
            let mut pts = Vec::with_capacity(points.len());
            for (t, v) in points {
                let (t, v) = (fe.eval(t)?, fe.eval(v)?);
                if let Some(&(tp, _)) = pts.last()
                    && t < tp
                {
                    return Err(fe.err(format!(
                        "PWL times of '{}' must not decrease ({t} after {tp})",
                        fe.name
                    )));
                }
                pts.push((t, v));
            }
            if pts.is_empty() {
                return Err(fe.err(format!("PWL of '{}' has no points", fe.name)));
            }
            let mut r = None;
            let mut td = 0.0;
            for (k, e) in options {
                match k.as_str() {
                    "r" => r = Some(fe.eval(e)?),
                    "td" => td = fe.eval(e)?,
                    other => return Err(fe.err(format!("unknown PWL option '{other}'"))),
                }
            }
            Some(Waveform::Pwl { points: pts, r, td })
        }
        Some(TransientSource::Exp(v)) => {
            let a = args(v, 6, "EXP")?;
            if a.len() < 2 {
                return Err(fe.err(format!("EXP of '{}' needs at least V1 V2", fe.name)));
            }
            let g = |k: usize, d: f64| a.get(k).copied().unwrap_or(d);
            let td1 = g(2, 0.0);
            let tau1 = g(3, tstep);
            Some(Waveform::Exp {
                v1: a[0],
                v2: a[1],
                td1,
                tau1: if tau1 > 0.0 { tau1 } else { 1e-12 },
                td2: g(4, td1 + tstep),
                tau2: {
                    let t = g(5, tstep);
                    if t > 0.0 { t } else { 1e-12 }
                },
            })
        }
    };
    Ok((dc, w))
}

/// Option names Resona accepts and ignores (they tune other simulators).
const IGNORED_OPTIONS: &[&str] = &[
    "acct",
    "noacct",
    "list",
    "nolist",
    "node",
    "nonode",
    "opts",
    "nopage",
    "numdgt",
    "ingold",
    "post",
    "probe",
    "pivrel",
    "pivtol",
    "keepopinfo",
    "savecurrents",
    "noinit",
    "brief",
    "warn",
    "maxwarns",
    "interp",
    "rshunt",
    "cshunt",
    "defad",
    "defas",
    "defl",
    "defw",
    "limpts",
    "lvlcod",
    "lvltim",
    "itl3",
    "itl5",
    "itl6",
    "xmu",
    "autostop",
    "ngbehavior",
    "seed",
    "gminsteps",
    "srcsteps",
    "klu",
    "sparse",
];

fn apply_options(
    directives: &[Directive],
    scope: &Scope,
    o: &mut SimOptions,
    warnings: &mut Vec<Warning>,
) -> Result<(), NetlistError> {
    for d in directives {
        match d {
            Directive::Temp { value, loc, .. } => o.temp = scope.eval(value, loc)?,
            Directive::Options { items, loc } => {
                for (k, v) in items {
                    let num = |v: &OptionValue| -> Result<f64, NetlistError> {
                        match v {
                            OptionValue::Number(e) => scope.eval(e, loc),
                            OptionValue::Word(w) => Err(NetlistError::new(
                                loc.clone(),
                                format!("option '{k}' needs a number, got '{w}'"),
                            )),
                            OptionValue::Flag => Err(NetlistError::new(
                                loc.clone(),
                                format!("option '{k}' needs a value"),
                            )),
                        }
                    };
                    let pos = |x: f64| -> Result<f64, NetlistError> {
                        if x > 0.0 && x.is_finite() {
                            Ok(x)
                        } else {
                            Err(NetlistError::new(
                                loc.clone(),
                                format!("option '{k}' must be positive, got {x}"),
                            ))
                        }
                    };
                    match k.as_str() {
                        "reltol" => o.reltol = pos(num(v)?)?,
                        "abstol" => o.abstol = pos(num(v)?)?,
                        "vntol" => o.vntol = pos(num(v)?)?,
                        "chgtol" => o.chgtol = pos(num(v)?)?,
                        "trtol" => o.trtol = pos(num(v)?)?,
                        "gmin" => o.gmin = num(v)?.max(0.0),
                        "itl1" => o.itl1 = pos(num(v)?)? as usize,
                        "itl2" => o.itl2 = pos(num(v)?)? as usize,
                        "itl4" => o.itl4 = pos(num(v)?)? as usize,
                        "temp" => o.temp = num(v)?,
                        "tnom" => o.tnom = num(v)?,
                        "maxmem" => o.max_memory = pos(num(v)?)?.min(u64::MAX as f64) as u64,
                        "maxpoints" => o.max_points = pos(num(v)?)?.min(usize::MAX as f64) as usize,
                        "currentcheck" => o.current_check = num(v)? != 0.0,
                        // Read with the `.four` lines (measures_and_fours).
                        "fourperiods" => {}
                        "maxord" => {
                            let x = num(v)?;
                            if x.fract() != 0.0 || !(1.0..=MAX_ORDER as f64).contains(&x) {
                                return Err(NetlistError::new(
                                    loc.clone(),
                                    format!(
                                        "option 'maxord' must be an integer from 1 to {MAX_ORDER}, got {x}"
                                    ),
                                ));
                            }
                            o.maxord = x as usize;
                        }
                        "method" => {
                            let w = match v {
                                OptionValue::Word(w) => w.as_str(),
                                _ => "",
                            };
                            // An explicit method is followed exactly: no
                            // automatic switch away from it.
                            o.auto_switch = false;
                            o.method = match w {
                                "trap" | "trapezoidal" => Method::Trapezoidal,
                                "gear" => Method::Gear,
                                other => {
                                    return Err(NetlistError::new(
                                        loc.clone(),
                                        format!(
                                            "unknown integration method '{other}' (use trap or gear)"
                                        ),
                                    ));
                                }
                            };
                        }
                        "newton" => {
                            let w = match v {
                                OptionValue::Word(w) => w.as_str(),
                                _ => "",
                            };
                            o.modified_newton = match w {
                                "modified" => true,
                                "full" => false,
                                other => {
                                    return Err(NetlistError::new(
                                        loc.clone(),
                                        format!(
                                            "unknown newton mode '{other}' (use modified or full)"
                                        ),
                                    ));
                                }
                            };
                        }
                        "solver" => {
                            let w = match v {
                                OptionValue::Word(w) => w.as_str(),
                                _ => "",
                            };
                            o.solver = match w {
                                "refactor" => SolverKind::Refactor,
                                "faer" => SolverKind::Faer,
                                other => {
                                    return Err(NetlistError::new(
                                        loc.clone(),
                                        format!("unknown solver '{other}' (use refactor or faer)"),
                                    ));
                                }
                            };
                        }
                        other if IGNORED_OPTIONS.contains(&other) => warnings.push(Warning {
                            loc: loc.clone(),
                            message: format!("option '{other}' has no effect in Resona; ignored"),
                        }),
                        other => {
                            let known = [
                                "reltol",
                                "abstol",
                                "vntol",
                                "chgtol",
                                "trtol",
                                "gmin",
                                "itl1",
                                "itl2",
                                "itl4",
                                "temp",
                                "tnom",
                                "method",
                                "maxord",
                                "maxmem",
                                "maxpoints",
                                "solver",
                                "newton",
                                "currentcheck",
                                "fourperiods",
                            ];
                            let e =
                                NetlistError::new(loc.clone(), format!("unknown option '{other}'"));
                            return Err(match closest_name(other, known.into_iter()) {
                                Some(s) => e.with_hint(format!("did you mean '{s}'?")),
                                None => e.with_hint(format!(
                                    "options Resona uses: {}; see docs/netlist.md for those it ignores",
                                    known.join(" ")
                                )),
                            });
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Structural checks: every node needs a DC path to ground, and no loop may
/// consist only of voltage sources and inductors.
fn check_structure(c: &Circuit, flat: &[FlatElement]) -> Result<(), NetlistError> {
    let n = c.size();
    let loc_of = |name: &str| {
        flat.iter()
            .find(|f| f.name == name)
            .map(|f| f.loc().clone())
    };
    let mut dc = UnionFind::new(n + 1);
    let mut vl = UnionFind::new(n + 1);
    let mut edges: Vec<Edge> = Vec::new();
    let mut touched = vec![0usize; n + 1];
    for d in c.devices() {
        edges.clear();
        d.edges(&mut edges);
        for e in &edges {
            touched[e.a] += 1;
            touched[e.b] += 1;
            match e.kind {
                EdgeKind::Conductive => {
                    dc.union(e.a, e.b);
                }
                EdgeKind::VoltageDefining | EdgeKind::Inductive => {
                    dc.union(e.a, e.b);
                    if !vl.union(e.a, e.b) {
                        let loc =
                            loc_of(d.name()).unwrap_or_else(|| Loc::new("<netlist>".into(), 0, 0));
                        return Err(NetlistError::new(
                            loc,
                            format!(
                                "'{}' closes a loop of voltage sources and/or inductors (between {} and {}): the loop current is undetermined",
                                d.name(),
                                c.describe(e.a),
                                c.describe(e.b)
                            ),
                        )
                        .with_hint("add a small series resistance (e.g. 1m) to one of the elements in the loop"));
                    }
                }
                EdgeKind::Capacitive | EdgeKind::CurrentSource => {}
            }
        }
    }
    topology::check_cut_sets(c, flat)?;
    let mut floating = Vec::new();
    for i in 1..=n {
        if c.unknown(i).kind == crate::mna::UnknownKind::Voltage && dc.find(i) != dc.find(0) {
            floating.push(i);
        }
    }
    if let Some(&i) = floating.first() {
        let name = &c.unknown(i).name;
        // The element that introduced the node, for the location.
        let fe = flat
            .iter()
            .find(|f| f.nodes.iter().chain(&f.control_nodes).any(|x| x == name));
        let loc = fe
            .map(|f| f.loc().clone())
            .unwrap_or_else(|| Loc::new("<netlist>".into(), 0, 0));
        let names: Vec<String> = floating
            .iter()
            .take(8)
            .map(|&k| c.unknown(k).name.clone())
            .collect();
        let what = if touched[i] <= 1 {
            "is connected to only one terminal and has"
        } else {
            "has"
        };
        return Err(NetlistError::new(
            loc,
            format!(
                "node '{name}' {what} no DC path to ground{}",
                if names.len() > 1 {
                    format!(" (nor do: {})", names[1..].join(", "))
                } else {
                    String::new()
                }
            ),
        )
        .with_hint(
            "every node needs a resistive, source or inductor path to ground; add e.g. a large resistor to 0",
        ));
    }
    Ok(())
}

/// Warns about every node that only one element terminal uses (often a misspelt node
/// name); controlling inputs and `V(..)` in expressions count as uses.
fn warn_dangling(flat: &[FlatElement], warnings: &mut Vec<Warning>) {
    let mut order: Vec<String> = Vec::new();
    let mut uses: HashMap<String, (usize, usize)> = HashMap::new();
    let mut add = |n: String, k: usize| {
        if is_ground(&n) {
            return;
        }
        let e = uses.entry(n.clone()).or_insert_with(|| {
            order.push(n);
            (0, k)
        });
        e.0 += 1;
    };
    for (k, fe) in flat.iter().enumerate() {
        for n in fe.nodes.iter().chain(&fe.control_nodes) {
            add(n.clone(), k);
        }
        let exprs: Vec<&Expr> = match &fe.element.kind {
            ElementKind::Behavioral { expr, .. } => vec![expr],
            ElementKind::Vcvs { control, .. } | ElementKind::Vccs { control, .. } => {
                match control {
                    VoltageControl::Value(e) => vec![e],
                    VoltageControl::Table { input, .. } => vec![input],
                    _ => Vec::new(),
                }
            }
            _ => Vec::new(),
        };
        for e in exprs {
            e.visit(&mut |leaf| {
                if let Expr::Voltage(a, b) = leaf {
                    add(fe.map_node_name(a), k);
                    if let Some(b) = b {
                        add(fe.map_node_name(b), k);
                    }
                }
            });
        }
    }
    let busy: Vec<&str> = order
        .iter()
        .filter(|n| uses[n.as_str()].0 > 1)
        .map(String::as_str)
        .collect();
    for n in &order {
        let (count, k) = uses[n.as_str()];
        if count != 1 {
            continue;
        }
        let fe = &flat[k];
        let guess = match closest_name(n, busy.iter().copied()) {
            Some(s) => format!(" (a misspelt node name? did you mean '{s}'?)"),
            None => String::new(),
        };
        warnings.push(Warning {
            loc: fe.loc().clone(),
            message: format!(
                "node '{n}' is connected to only one terminal (of '{}'){guess}",
                fe.name
            ),
        });
    }
}

struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
        }
    }
    fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }
    /// Joins the sets of a and b; false if they were already joined.
    fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        self.parent[ra] = rb;
        true
    }
}
