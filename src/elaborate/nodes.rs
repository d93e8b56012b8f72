//! Numbering of the unknowns: node voltages in order of first appearance,
//! then one branch current per element that needs one.

use super::flatten::FlatElement;
use crate::circuit::CircuitBuilder;
use crate::netlist::{BehavioralOutput, ElementKind, NetlistError};
use std::collections::HashMap;

/// Creates the nodes of `flat` in order of appearance, then the branch unknowns;
/// a duplicate element name is an error.
pub(super) fn number_unknowns(
    b: &mut CircuitBuilder,
    flat: &[FlatElement],
) -> Result<(), NetlistError> {
    let mut seen = HashMap::new();
    for fe in flat {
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
    for fe in flat {
        if has_branch(&fe.element.kind) {
            b.branch(&fe.name);
        }
    }
    Ok(())
}

/// True for elements with a branch-current unknown.
pub(super) fn has_branch(k: &ElementKind) -> bool {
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
