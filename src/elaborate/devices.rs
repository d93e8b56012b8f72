//! Building the semiconductor devices (D, J, Q) from their `.model` cards, and
//! the POLY and TABLE controlled sources.

use super::{FlatElement, behavioral_source, param};
use crate::analysis::SimOptions;
use crate::circuit::{CircuitBuilder, closest_name};
use crate::devices::semiconductor::{ModelParams, positive};
use crate::devices::{
    BehavioralKind, Bjt, BjtModel, Device, Diode, DiodeModel, Jfet, JfetModel, PolyControl,
    PolyKind, PolySource,
};
use crate::expr::Expr;
use crate::netlist::{ElementKind, ModelDef, NetlistError, Warning};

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
fn model_card<'a>(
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

/// Warns about model parameters that were not read.
fn report_unused(warnings: &mut Vec<Warning>, m: &ModelDef, p: &ModelParams, ignored: &[String]) {
    let unused = p.unused();
    if !unused.is_empty() {
        warn_once(
            warnings,
            &m.loc,
            format!(
                "model '{}': unknown parameter(s) {} ignored",
                m.name,
                unused.join(", ")
            ),
        );
    }
    if !ignored.is_empty() {
        warn_once(
            warnings,
            &m.loc,
            format!(
                "model '{}': parameter(s) {} are accepted but not modelled by Resona; ignored",
                m.name,
                ignored.join(", ")
            ),
        );
    }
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
