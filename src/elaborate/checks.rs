//! Structural checks made before anything is solved: a DC path to ground from
//! every node, no loop of voltage sources and inductors alone, cut sets
//! ([`super::topology`]), and warnings about dangling nodes.

use super::flatten::FlatElement;
use super::{closest_name, topology};
use crate::circuit::{Circuit, is_ground};
use crate::devices::{Edge, EdgeKind};
use crate::diag::Loc;
use crate::expr::Expr;
use crate::netlist::{ElementKind, NetlistError, VoltageControl, Warning};
use std::collections::HashMap;

/// Structural checks: every node needs a DC path to ground, and no loop may
/// consist only of voltage sources and inductors.
pub(super) fn check_structure(c: &Circuit, flat: &[FlatElement]) -> Result<(), NetlistError> {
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
pub(super) fn warn_dangling(flat: &[FlatElement], warnings: &mut Vec<Warning>) {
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

pub(super) struct UnionFind {
    pub(super) parent: Vec<usize>,
}

impl UnionFind {
    pub(super) fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
        }
    }
    pub(super) fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }
    /// Joins the sets of a and b; false if they were already joined.
    pub(super) fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        self.parent[ra] = rb;
        true
    }
}
