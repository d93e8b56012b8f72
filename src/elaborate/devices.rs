//! Building the device of each flat element: passives and sources, behavioural
//! sources, the semiconductor devices (D, J, Q) from their `.model` cards, and
//! the POLY and TABLE controlled sources.

use super::flatten::FlatElement;
use super::waveform::{ac_value, source_values};
use crate::analysis::SimOptions;
use crate::circuit::{CircuitBuilder, closest_name};
use crate::devices::semiconductor::{ModelParams, positive};
use crate::devices::{
    Behavioral, BehavioralInput, BehavioralKind, Cccs, Ccvs, CurrentSource, Device, PolyKind,
    Resistor, Switch, SwitchControl, SwitchModel, TimeOperator, TimeOperatorKind, Vccs, Vcvs,
    VoltageSource,
};
use crate::devices::{Bjt, BjtModel, Diode, DiodeModel, Jfet, JfetModel, PolyControl, PolySource};
use crate::devices::{MosGeometry, MosLevel, MosModel, Mosfet};
use crate::expr::{BinaryOp, Builtin, Expr, Program};
use crate::netlist::{
    BehavioralOutput, CurrentControl, ElementKind, ModelDef, NetlistError, SwitchInput,
    VoltageControl, Warning,
};

pub(super) fn param<'e>(params: &'e [(String, Expr)], name: &str) -> Option<&'e Expr> {
    params.iter().find(|(k, _)| k == name).map(|(_, v)| v)
}

pub(super) fn build_device(
    fe: &FlatElement,
    b: &mut CircuitBuilder,
    options: &SimOptions,
    tstep: f64,
    tstop: f64,
    warnings: &mut Vec<Warning>,
) -> Result<Box<dyn Device>, NetlistError> {
    let name = fe.name.clone();
    let n0 = if fe.nodes.is_empty() {
        0
    } else {
        fe.node(b, 0)
    };
    let n1 = if fe.nodes.len() > 1 { fe.node(b, 1) } else { 0 };
    let _ = options;
    Ok(match &fe.element.kind {
        // A value that reads node voltages or branch currents: a nonlinear element.
        ElementKind::Resistor {
            value,
            model,
            params,
            ..
        } if value
            .as_ref()
            .or(param(params, "r"))
            .is_some_and(Expr::has_probes) =>
        {
            let e = value
                .as_ref()
                .or(param(params, "r"))
                .expect("matched above");
            let mut ignored = unused_by_nonlinear(params, &["m", "r"]);
            ignored.extend(model.as_ref().map(|m| format!("model {m}")));
            warn_unmodelled(
                warnings,
                fe.loc(),
                &format!("resistor '{name}'"),
                &ignored,
                "a value of node voltages or currents is a behavioural current",
            );
            nonlinear_passive(fe, b, [n0, n1], e, params, NonlinearPassive::Resistance)?
        }
        ElementKind::Capacitor {
            value,
            model,
            ic,
            params,
            ..
        } if value.has_probes() => {
            let mut ignored = unused_by_nonlinear(params, &["m"]);
            ignored.extend(model.as_ref().map(|m| format!("model {m}")));
            ignored.extend(ic.as_ref().map(|_| "ic".to_string()));
            warn_unmodelled(
                warnings,
                fe.loc(),
                &format!("capacitor '{name}'"),
                &ignored,
                "a value of node voltages or currents is a behavioural current",
            );
            nonlinear_passive(
                fe,
                b,
                [n0, n1],
                value,
                params,
                NonlinearPassive::Capacitance,
            )?
        }
        ElementKind::Resistor { .. }
        | ElementKind::Capacitor { .. }
        | ElementKind::Inductor { .. } => super::passive::build_passive(fe, b, options, warnings)?,
        ElementKind::VoltageSource { source, .. } => {
            let k = b.branch_of(&name).expect("branch allocated");
            let (dc, w) = source_values(fe, source, tstep, tstop, options.seed)?;
            let (mag, phase) = ac_value(fe, source)?;
            // LTspice's Rser: a resistor from n+ to a hidden node, the source from there.
            let n0 = match &source.rser {
                Some(e) => match fe.eval(e)? {
                    0.0 => n0,
                    r if r > 0.0 && r.is_finite() => {
                        let mid = b.node(&format!("{name}#rser"));
                        b.add_boxed(Box::new(Resistor::new(format!("{name}#rser"), n0, mid, r)));
                        mid
                    }
                    r => {
                        return Err(fe.err(format!(
                            "Rser = {r} Ω of '{name}' must be positive (or 0: none)"
                        )));
                    }
                },
                None => n0,
            };
            Box::new(
                VoltageSource::new(name, n0, n1, k, dc, w)
                    .with_dc_given(source.dc.is_some())
                    .with_ac(mag, phase),
            )
        }
        ElementKind::CurrentSource { source, .. } => {
            let (dc, w) = source_values(fe, source, tstep, tstop, options.seed)?;
            let (mag, phase) = ac_value(fe, source)?;
            Box::new(
                CurrentSource::new(name, n0, n1, dc, w)
                    .with_dc_given(source.dc.is_some())
                    .with_ac(mag, phase),
            )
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
        ElementKind::Behavioral {
            output,
            expr,
            params,
            ..
        } => {
            let names: Vec<String> = params.iter().map(|(k, _)| k.clone()).collect();
            warn_unmodelled(
                warnings,
                fe.loc(),
                &format!("B source '{name}'"),
                &names,
                "B-source instance parameters are not modelled by Resona",
            );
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
        ElementKind::Mosfet { .. } => mosfet(fe, b, options, warnings)?,
        ElementKind::Switch {
            control, model, on, ..
        } => switch(fe, b, n0, n1, control, model, *on, options, warnings)?,
        ElementKind::Coupling {
            inductors,
            coefficient,
        } => super::coupling::build_coupling(fe, b, inductors, coefficient)?,
        ElementKind::Instance { .. } => unreachable!("instances are flattened"),
    })
}

/// Builds an S (`SW` model: VT, VH in V) or W (`CSW` model: IT, IH in A) switch.
/// Defaults as ngspice: threshold and hysteresis 0, RON = 1 Ω, ROFF = 1/GMIN.
#[allow(clippy::too_many_arguments)]
fn switch(
    fe: &FlatElement,
    b: &mut CircuitBuilder,
    n0: usize,
    n1: usize,
    control: &SwitchInput,
    model: &str,
    on: bool,
    options: &SimOptions,
    warnings: &mut Vec<Warning>,
) -> Result<Box<dyn Device>, NetlistError> {
    let (kind, threshold, hysteresis, control) = match control {
        SwitchInput::Voltage(_) => (
            "sw",
            "vt",
            "vh",
            SwitchControl::Voltage {
                p: fe.control_node(b, 0),
                n: fe.control_node(b, 1),
            },
        ),
        SwitchInput::Current(source) => (
            "csw",
            "it",
            "ih",
            SwitchControl::Current {
                branch: fe.branch_of(b, source)?,
            },
        ),
    };
    let card = model_card(fe, model, &[kind])?;
    let mut p = model_params(fe, card, "switch")?;
    let bad = |e: String| {
        fe.err(format!("model '{}' of '{}': {e}", card.name, fe.name))
            .with_hint(format!("'{}' is defined at {}", card.name, card.loc))
    };
    let m = SwitchModel {
        threshold: p.or(&[threshold], 0.0),
        hysteresis: p.or(&[hysteresis], 0.0),
        g_on: 1.0 / p.or(&["ron"], 1.0),
        g_off: p.get(&["roff"]).map_or(options.gmin, |r| 1.0 / r),
    };
    let upper = hysteresis.to_uppercase();
    if !(m.hysteresis >= 0.0 && m.hysteresis.is_finite()) {
        return Err(bad(format!(
            "{upper} = {} must be zero or positive (a negative hysteresis is not supported)",
            m.hysteresis
        )));
    }
    if !m.threshold.is_finite() {
        return Err(bad(format!(
            "{} = {} is not finite",
            threshold.to_uppercase(),
            m.threshold
        )));
    }
    for (what, g) in [("RON", m.g_on), ("ROFF", m.g_off)] {
        if !(g > 0.0 && g.is_finite()) {
            return Err(bad(format!("{what} = {} Ω must be positive", 1.0 / g)));
        }
    }
    report_unused(warnings, card, &p, &[]);
    Ok(Box::new(Switch::new(
        fe.name.clone(),
        n0,
        n1,
        control,
        m,
        on,
    )))
}

/// What the expression of a resistor or capacitor whose value reads node voltages or
/// branch currents gives.
enum NonlinearPassive {
    /// R(v) in Ω: the current v(a, b)/R.
    Resistance,
    /// C(v) in F: the current C·d v(a, b)/dt (ngspice's form, not a charge).
    Capacitance,
}

/// A resistor or capacitor whose value is an expression of node voltages or branch
/// currents (`R1 a b R='1k*(1 + v(a,b)^2)'`): a behavioural current source, as ngspice
/// builds it, times `m=`.
/// The instance parameters of a nonlinear R or C that it does not apply (all but `used`).
fn unused_by_nonlinear(params: &[(String, Expr)], used: &[&str]) -> Vec<String> {
    (params.iter())
        .map(|(k, _)| k.clone())
        .filter(|k| !used.contains(&k.as_str()))
        .collect()
}

fn nonlinear_passive(
    fe: &FlatElement,
    b: &CircuitBuilder,
    [n0, n1]: [usize; 2],
    value: &Expr,
    params: &[(String, Expr)],
    what: NonlinearPassive,
) -> Result<Box<dyn Device>, NetlistError> {
    let nodes = fe.element.kind.nodes();
    let across = Expr::Voltage(nodes[0].to_string(), Some(nodes[1].to_string()));
    let current = match what {
        NonlinearPassive::Resistance => {
            Expr::Binary(BinaryOp::Div, Box::new(across), Box::new(value.clone()))
        }
        NonlinearPassive::Capacitance => Expr::Binary(
            BinaryOp::Mul,
            Box::new(value.clone()),
            Box::new(Expr::Call("ddt".into(), vec![across])),
        ),
    };
    let current = match param(params, "m") {
        Some(m) => Expr::Binary(BinaryOp::Mul, Box::new(m.clone()), Box::new(current)),
        None => current,
    };
    behavioral(fe, b, n0, n1, BehavioralKind::Current, &current)
}

/// Builds a behavioural source: parameters substituted, node and source names
/// mapped to the flat circuit, then compiled.
pub(super) fn behavioral(
    fe: &FlatElement,
    b: &CircuitBuilder,
    p: usize,
    n: usize,
    kind: BehavioralKind,
    expr: &Expr,
) -> Result<Box<dyn Device>, NetlistError> {
    Ok(Box::new(behavioral_source(fe, b, p, n, kind, expr)?))
}

pub(super) fn behavioral_source(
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
        "time" | "temp" | "temper" => None,
        _ => scope.lookup(name),
    });
    let mapped = substituted.map_names(&|node| fe.map_node_name(node), &|src| {
        fe.map_source_name(src)
    });
    // `ddt(g)` / `idt(g, ic)` become inputs of the expression, innermost first.
    let mut operator_args: Vec<(TimeOperatorKind, Expr)> = Vec::new();
    let mut operator_error: Option<String> = None;
    let main = mapped.replace_calls(&mut |name, args| {
        let b = Builtin::from_name(name).filter(|b| b.is_stateful())?;
        let kind = match (b, args.get(1)) {
            (Builtin::Ddt, _) => TimeOperatorKind::Derivative,
            (_, None) => TimeOperatorKind::Integral { ic: 0.0 },
            (_, Some(ic)) => match ic.as_number() {
                Some(ic) => TimeOperatorKind::Integral { ic },
                None => {
                    operator_error.get_or_insert(format!(
                        "the initial value of {name}() in '{}' must be a constant, not '{ic}'",
                        fe.name
                    ));
                    TimeOperatorKind::Integral { ic: 0.0 }
                }
            },
        };
        operator_args.push((kind, args[0].clone()));
        Some(Expr::Ident(operator_name(operator_args.len() - 1)))
    });
    if let Some(e) = operator_error {
        return Err(fe.err(e));
    }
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
            Expr::Ident(i) if i == "temp" || i == "temper" => Some(BehavioralInput::Temperature),
            Expr::Ident(i) => (0..operator_args.len())
                .find(|&k| *i == operator_name(k))
                .map(BehavioralInput::Operator),
            _ => None,
        }
    };
    // Assign input slots in order of first appearance.
    let mut visit = |e: &Expr| {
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
    };
    main.visit(&mut visit);
    for (_, g) in &operator_args {
        g.visit(&mut visit);
    }
    if let Some(e) = error {
        return Err(fe.err(e));
    }
    let compile = |e: &Expr| {
        Program::compile(e, &|leaf| keys.iter().position(|k| k == leaf))
            .map_err(|e| fe.err(format!("in '{}': {}", fe.name, e.message)))
    };
    let program = compile(&main)?;
    let operators = (operator_args.iter())
        .map(|(kind, g)| {
            Ok(TimeOperator {
                kind: *kind,
                program: compile(g)?,
            })
        })
        .collect::<Result<Vec<_>, NetlistError>>()?;
    Ok(Behavioral::new(fe.name.clone(), p, n, kind, program, inputs).with_operators(operators))
}

/// The placeholder for the k-th `ddt`/`idt` of an expression (not a valid parameter name).
fn operator_name(k: usize) -> String {
    format!("#op{k}")
}

pub(super) fn describe_leaf(_e: &Expr, a: &str) -> String {
    format!("v({a})")
}

/// `E`/`G` `POLY(n)`: the controls are the element's control node pairs.
pub(super) fn poly_voltage(
    fe: &FlatElement,
    b: &CircuitBuilder,
    p: usize,
    n: usize,
    kind: PolyKind,
    coeffs: &[Expr],
) -> Result<Box<dyn Device>, NetlistError> {
    let controls: Vec<PolyControl> = (0..fe.control_nodes.len() / 2)
        .map(|k| (fe.control_node(b, 2 * k), fe.control_node(b, 2 * k + 1)))
        .collect();
    let c = coeffs
        .iter()
        .map(|e| fe.eval(e))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Box::new(PolySource::new(
        fe.name.clone(),
        p,
        n,
        kind,
        controls,
        c,
    )))
}

/// `F`/`H` `POLY(n)`: the controls are the branch currents of the named sources.
pub(super) fn poly_current(
    fe: &FlatElement,
    b: &CircuitBuilder,
    p: usize,
    n: usize,
    kind: PolyKind,
    sources: &[String],
    coeffs: &[Expr],
) -> Result<Box<dyn Device>, NetlistError> {
    let controls = sources
        .iter()
        .map(|s| Ok((fe.branch_of(b, s)?, 0)))
        .collect::<Result<Vec<PolyControl>, NetlistError>>()?;
    let c = coeffs
        .iter()
        .map(|e| fe.eval(e))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Box::new(PolySource::new(
        fe.name.clone(),
        p,
        n,
        kind,
        controls,
        c,
    )))
}

/// PSpice `TABLE {expr} = (x1,y1) …`: the expression compiled as a
/// behavioural source whose value is mapped through the table.
pub(super) fn table(
    fe: &FlatElement,
    b: &CircuitBuilder,
    p: usize,
    n: usize,
    kind: BehavioralKind,
    input: &Expr,
    points: &[(Expr, Expr)],
) -> Result<Box<dyn Device>, NetlistError> {
    let mut pts = Vec::with_capacity(points.len());
    for (x, y) in points {
        let (x, y) = (fe.eval(x)?, fe.eval(y)?);
        if let Some(&(xp, _)) = pts.last()
            && x < xp
        {
            return Err(fe.err(format!(
                "TABLE of '{}': x values must not decrease ({x} after {xp})",
                fe.name
            )));
        }
        pts.push((x, y));
    }
    Ok(Box::new(
        behavioral_source(fe, b, p, n, kind, input)?.with_table(pts),
    ))
}

/// The `.model` named `name` visible from `fe` (innermost scope first),
/// which must be of one of `kinds`.
pub(super) fn model_card<'a>(
    fe: &FlatElement<'a>,
    name: &str,
    kinds: &[&str],
) -> Result<&'a ModelDef, NetlistError> {
    let Some(m) = fe.models.iter().find(|m| m.name == name) else {
        let e = fe.err(format!("model '{name}' of '{}' is not defined", fe.name));
        return Err(
            match closest_name(name, fe.models.iter().map(|m| m.name.as_str())) {
                Some(s) => e.with_hint(format!("did you mean '{s}'?")),
                None => e.with_hint("define it with .model or .include the file that does"),
            },
        );
    };
    if !kinds.contains(&m.kind.as_str()) {
        return Err(fe
            .err(format!(
                "model '{name}' of '{}' is of type '{}', expected {}",
                fe.name,
                m.kind,
                kinds.join(" or ")
            ))
            .with_hint(format!("'{name}' is defined at {}", m.loc)));
    }
    Ok(m)
}

/// Evaluates a model card's parameters and checks its LEVEL (only 1).
fn model_params(fe: &FlatElement, m: &ModelDef, what: &str) -> Result<ModelParams, NetlistError> {
    let values = m
        .params
        .iter()
        .map(|(k, e)| Ok((k.clone(), fe.eval(e)?)))
        .collect::<Result<Vec<_>, NetlistError>>()?;
    let mut p = ModelParams::new(values);
    if let Some(level) = p.get(&["level"])
        && level != 1.0
    {
        return Err(fe
            .err(format!(
                "model '{}': LEVEL={level} {what} models are not implemented (Resona has level 1 only)",
                m.name
            ))
            .with_hint(format!("'{}' is defined at {}", m.name, m.loc)));
    }
    Ok(p)
}

fn warn_once(warnings: &mut Vec<Warning>, loc: &crate::diag::Loc, message: String) {
    if !warnings.iter().any(|w| w.message == message) {
        warnings.push(Warning {
            loc: loc.clone(),
            message,
        });
    }
}

/// The one warning for parameters Resona reads but does not model: `owner` (e.g.
/// "resistor 'r1'", "model 'dmod'") and the parameter names, at `loc` (file:line), with
/// `why` they are ignored. Identical warnings (a model used by many elements) are given once.
pub(super) fn warn_unmodelled(
    warnings: &mut Vec<Warning>,
    loc: &crate::diag::Loc,
    owner: &str,
    names: &[String],
    why: &str,
) {
    if names.is_empty() {
        return;
    }
    let (noun, list) = match names {
        [one] => ("parameter", format!("'{one}'")),
        _ => (
            "parameters",
            names
                .iter()
                .map(|n| format!("'{n}'"))
                .collect::<Vec<_>>()
                .join(", "),
        ),
    };
    warn_once(
        warnings,
        loc,
        format!("{owner}: {noun} {list} ignored ({why})"),
    );
}

/// Warns about model parameters that were not read.
fn report_unused(warnings: &mut Vec<Warning>, m: &ModelDef, p: &ModelParams, ignored: &[String]) {
    let owner = format!("model '{}'", m.name);
    warn_unmodelled(warnings, &m.loc, &owner, &p.unused(), "unknown parameter");
    warn_unmodelled(
        warnings,
        &m.loc,
        &owner,
        ignored,
        "accepted but not modelled by Resona",
    );
}

/// Area × multiplier, the instance temperature (°C) and the `off` flag.
fn instance(
    fe: &FlatElement,
    area: &Option<Expr>,
    params: &[(String, Expr)],
    options: &SimOptions,
) -> Result<(f64, Option<f64>), NetlistError> {
    let area = match area {
        Some(e) => fe.eval(e)?,
        None => 1.0,
    };
    let mult = match param(params, "m") {
        Some(e) => fe.eval(e)?,
        None => 1.0,
    };
    let a = area * mult;
    if !positive(a) {
        return Err(fe.err(format!(
            "area factor of '{}' must be positive, got {a}",
            fe.name
        )));
    }
    let temp = match (param(params, "temp"), param(params, "dtemp")) {
        (Some(t), _) => Some(fe.eval(t)?),
        (None, Some(d)) => Some(options.temp + fe.eval(d)?),
        (None, None) => None,
    };
    for (k, _) in params {
        if !matches!(k.as_str(), "m" | "temp" | "dtemp" | "area") {
            return Err(fe.err(format!("unknown instance parameter '{k}' on '{}'", fe.name)));
        }
    }
    Ok((a, temp))
}

/// An internal node `<device>#<what>` when `needed`, else the external node.
fn internal(
    b: &mut CircuitBuilder,
    name: &str,
    what: &str,
    external: usize,
    needed: bool,
) -> usize {
    if needed {
        b.node(&format!("{name}#{what}"))
    } else {
        external
    }
}

/// Builds a diode, JFET or BJT.
pub(super) fn semiconductor(
    fe: &FlatElement,
    b: &mut CircuitBuilder,
    options: &SimOptions,
    warnings: &mut Vec<Warning>,
) -> Result<Box<dyn Device>, NetlistError> {
    let name = fe.name.clone();
    let bad = |m: &ModelDef, e: String| fe.err(format!("model '{}': {e}", m.name));
    let ic_warning = |warnings: &mut Vec<Warning>, has_ic: bool| {
        if has_ic {
            warn_once(
                warnings,
                fe.loc(),
                format!(
                    "IC= on '{}' is ignored (junction initial conditions are not used)",
                    fe.name
                ),
            );
        }
    };
    match &fe.element.kind {
        ElementKind::Diode {
            model,
            area,
            off,
            ic,
            params,
            ..
        } => {
            let card = model_card(fe, model, &["d"])?;
            let mut p = model_params(fe, card, "diode")?;
            let md = DiodeModel::from_params(&mut p, options.tnom).map_err(|e| bad(card, e))?;
            p.ignore(&["kf", "af"]);
            report_unused(warnings, card, &p, &[]);
            ic_warning(warnings, ic.is_some());
            let (a, temp) = instance(fe, area, params, options)?;
            let (an, k) = (fe.node(b, 0), fe.node(b, 1));
            let ap = internal(b, &name, "internal", an, md.rs > 0.0);
            Ok(Box::new(Diode::new(
                name,
                an,
                k,
                ap,
                md,
                a,
                *off,
                temp,
                options.temp,
            )))
        }
        ElementKind::Jfet {
            model,
            area,
            off,
            ic,
            params,
            ..
        } => {
            let card = model_card(fe, model, &["njf", "pjf"])?;
            let mut p = model_params(fe, card, "JFET")?;
            let pol = if card.kind == "njf" { 1.0 } else { -1.0 };
            let md = JfetModel::from_params(&mut p, pol, options.tnom).map_err(|e| bad(card, e))?;
            let ignored = p.ignore(&["kf", "af"]);
            report_unused(warnings, card, &p, &ignored);
            ic_warning(warnings, !ic.is_empty());
            let (a, temp) = instance(fe, area, params, options)?;
            let (d, g, s) = (fe.node(b, 0), fe.node(b, 1), fe.node(b, 2));
            let dp = internal(b, &name, "drain", d, md.rd > 0.0);
            let sp = internal(b, &name, "source", s, md.rs > 0.0);
            Ok(Box::new(Jfet::new(
                name,
                [d, g, s],
                [dp, sp],
                md,
                a,
                *off,
                temp,
                options.temp,
            )))
        }
        ElementKind::Bjt {
            model,
            area,
            off,
            ic,
            params,
            ..
        } => {
            let card = model_card(fe, model, &["npn", "pnp"])?;
            let mut p = model_params(fe, card, "BJT")?;
            let pol = if card.kind == "npn" { 1.0 } else { -1.0 };
            let (md, ignored) =
                BjtModel::from_params(&mut p, pol, options.tnom).map_err(|e| bad(card, e))?;
            report_unused(warnings, card, &p, &ignored);
            ic_warning(warnings, !ic.is_empty());
            let (a, temp) = instance(fe, area, params, options)?;
            let (c, bn, e) = (fe.node(b, 0), fe.node(b, 1), fe.node(b, 2));
            let sub = if fe.nodes.len() > 3 { fe.node(b, 3) } else { 0 };
            let cp = internal(b, &name, "collector", c, md.rc > 0.0);
            let bp = internal(b, &name, "base", bn, md.rb > 0.0);
            let ep = internal(b, &name, "emitter", e, md.re > 0.0);
            Ok(Box::new(Bjt::new(
                name,
                [c, bn, e, sub],
                [cp, bp, ep],
                md,
                a,
                *off,
                temp,
                options.temp,
            )))
        }
        _ => unreachable!("only semiconductor elements are built here"),
    }
}

/// What SPICE's other MOSFET levels are, for the refusal.
fn mos_level_name(level: f64) -> &'static str {
    match level as i64 {
        4 => " (BSIM1)",
        5 => " (BSIM2)",
        6 => " (MOS6)",
        8 | 49 => " (BSIM3)",
        9 => " (MOS9)",
        10 | 58 => " (BSIM-SOI)",
        14 | 54 => " (BSIM4)",
        44 => " (EKV)",
        _ => "",
    }
}

/// Builds a MOSFET (levels 1, 2, 3) from its `.model NMOS|PMOS` card and its geometry.
fn mosfet(
    fe: &FlatElement,
    b: &mut CircuitBuilder,
    options: &SimOptions,
    warnings: &mut Vec<Warning>,
) -> Result<Box<dyn Device>, NetlistError> {
    let ElementKind::Mosfet {
        model,
        off,
        ic,
        params,
        ..
    } = &fe.element.kind
    else {
        unreachable!("only MOSFETs are built here")
    };
    let name = fe.name.clone();
    let card = model_card(fe, model, &["nmos", "pmos"])?;
    let values = (card.params.iter())
        .map(|(k, e)| Ok((k.clone(), fe.eval(e)?)))
        .collect::<Result<Vec<_>, NetlistError>>()?;
    let mut p = ModelParams::new(values);
    let level = match p.get(&["level"]).unwrap_or(1.0) {
        1.0 => MosLevel::One,
        2.0 => MosLevel::Two,
        3.0 => MosLevel::Three,
        l => {
            return Err(fe
                .err(format!(
                    "MOSFET '{name}': model '{}' is LEVEL={l}{}, which Resona does not implement \
                     (it has MOSFET levels 1, 2 and 3)",
                    card.name,
                    mos_level_name(l)
                ))
                .with_hint(format!("'{}' is defined at {}", card.name, card.loc)));
        }
    };
    let pol = if card.kind == "nmos" { 1.0 } else { -1.0 };
    let (md, ignored) = MosModel::from_params(&mut p, pol, level, options.tnom)
        .map_err(|e| fe.err(format!("model '{}' of '{name}': {e}", card.name)))?;
    report_unused(warnings, card, &p, &ignored);
    let mut geo = MosGeometry::default();
    let mut temp = None;
    let mut dtemp = None;
    let mut unknown = Vec::new();
    for (k, e) in params {
        let v = fe.eval(e)?;
        let slot = match k.as_str() {
            "l" => &mut geo.l,
            "w" => &mut geo.w,
            "ad" => &mut geo.ad,
            "as" => &mut geo.as_,
            "pd" => &mut geo.pd,
            "ps" => &mut geo.ps,
            "nrd" => &mut geo.nrd,
            "nrs" => &mut geo.nrs,
            "m" => &mut geo.m,
            "temp" => {
                temp = Some(v);
                continue;
            }
            "dtemp" => {
                dtemp = Some(v);
                continue;
            }
            _ => {
                unknown.push(k.clone());
                continue;
            }
        };
        if !(v >= 0.0 && v.is_finite()) {
            return Err(fe.err(format!(
                "{} = {v} of '{name}' must be zero or positive",
                k.to_uppercase()
            )));
        }
        *slot = v;
    }
    if !positive(geo.m) || !positive(geo.w) {
        return Err(fe.err(format!("W and M of '{name}' must be positive")));
    }
    let leff = geo.l - 2.0 * md.ld;
    if !positive(leff) {
        return Err(fe.err(format!(
            "the effective channel length L − 2·LD of '{name}' is {leff} m; it must be positive"
        )));
    }
    let temp = temp.or(dtemp.map(|d| options.temp + d));
    warn_unmodelled(
        warnings,
        fe.loc(),
        &format!("MOSFET '{name}'"),
        &unknown,
        "not a level 1-3 instance parameter Resona models",
    );
    if !ic.is_empty() {
        warn_once(
            warnings,
            fe.loc(),
            format!("IC= on '{name}' is ignored (MOSFET initial conditions are not used)"),
        );
    }
    let nodes = [fe.node(b, 0), fe.node(b, 1), fe.node(b, 2), fe.node(b, 3)];
    let (gd, gs) = geo.series_conductances(&md);
    let dp = internal(b, &name, "drain", nodes[0], gd != 0.0);
    let sp = internal(b, &name, "source", nodes[2], gs != 0.0);
    Ok(Box::new(Mosfet::new(
        name,
        nodes,
        [dp, sp],
        md,
        geo,
        *off,
        temp,
        options.temp,
    )))
}
