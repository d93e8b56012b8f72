//! Building a `K` coupling from the inductors it names (built before it).

use super::closest_name;
use super::flatten::FlatElement;
use crate::circuit::CircuitBuilder;
use crate::devices::{Device, Mutual};
use crate::expr::Expr;
use crate::netlist::NetlistError;

/// The `K` element `fe` coupling `inductors` (names in its scope) with
/// `coefficient`: |k| ≤ 1, each name an inductor of the circuit built so far.
pub(super) fn build_coupling(
    fe: &FlatElement,
    b: &CircuitBuilder,
    inductors: &[String],
    coefficient: &Expr,
) -> Result<Box<dyn Device>, NetlistError> {
    let k = fe.eval(coefficient)?;
    if !(k.is_finite() && k.abs() <= 1.0) {
        return Err(fe
            .err(format!(
                "coupling coefficient k = {k} of '{}' is outside -1 <= k <= 1",
                fe.name
            ))
            .with_hint("k is M/sqrt(L1 L2), dimensionless; a perfect coupling is 1"));
    }
    let mut coupled = Vec::with_capacity(inductors.len());
    for name in inductors {
        let full = fe.map_source_name(name);
        let found = b
            .devices()
            .iter()
            .find(|d| d.name() == full)
            .and_then(|d| d.coupled_inductor());
        let Some(l) = found else {
            let scope_names = b
                .devices()
                .iter()
                .filter(|d| d.coupled_inductor().is_some())
                .filter_map(|d| d.name().strip_prefix(fe.prefix.as_str()))
                .filter(|n| !n.contains('.'));
            let e = fe.err(format!(
                "'{}' couples '{name}', which is not an inductor in this scope",
                fe.name
            ));
            return Err(match closest_name(name, scope_names) {
                Some(s) => e.with_hint(format!("did you mean '{s}'?")),
                None => e.with_hint("a K element names inductors (L elements) of its own scope"),
            });
        };
        coupled.push(l);
    }
    Ok(Box::new(Mutual::new(fe.name.clone(), coupled, k)))
}
