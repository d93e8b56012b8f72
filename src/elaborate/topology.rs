//! Cut sets of current sources and capacitors, found before solving.
//!
//! A set of nodes joined to the rest of the circuit (and to ground) only
//! through current sources is a cut set of current sources: Kirchhoff's
//! current law fixes the sum of their currents, which the sources set
//! independently, and no element fixes the nodes' voltages — the matrix is
//! singular at every time point (two current sources in series are the
//! simplest case). Joined only through current sources and capacitors, the
//! nodes have no DC solution: the operating point is singular. Both are
//! reported naming the nodes and the elements of the cut set. (Nodes joined to
//! the rest through capacitors alone are reported by the no-DC-path check.)

use super::checks::UnionFind;
use super::flatten::FlatElement;
use crate::circuit::Circuit;
use crate::devices::{Edge, EdgeKind};
use crate::diag::Loc;
use crate::mna::UnknownKind;
use crate::netlist::NetlistError;

/// At most this many nodes and elements are named in a message.
const NAMED: usize = 8;

/// One group of nodes without a path to ground, and the elements joining it
/// to the rest of the circuit.
struct Isolated {
    nodes: Vec<usize>,
    /// (element name, edge kind) of the boundary, in circuit order, each once.
    boundary: Vec<(String, EdgeKind)>,
}

/// The groups of nodes not joined to ground by edges for which `joins` is
/// true, each with its boundary elements, in order of their first node.
fn isolated_groups(c: &Circuit, joins: impl Fn(EdgeKind) -> bool) -> Vec<Isolated> {
    let n = c.size();
    let mut uf = UnionFind::new(n + 1);
    let mut edges: Vec<Edge> = Vec::new();
    let mut all: Vec<(usize, Edge)> = Vec::new();
    for (k, d) in c.devices().iter().enumerate() {
        edges.clear();
        d.edges(&mut edges);
        for e in &edges {
            if joins(e.kind) {
                uf.union(e.a, e.b);
            }
            all.push((k, *e));
        }
    }
    let ground = uf.find(0);
    let mut groups: Vec<(usize, Isolated)> = Vec::new();
    for i in 1..=n {
        if c.unknown(i).kind != UnknownKind::Voltage {
            continue;
        }
        let r = uf.find(i);
        if r == ground {
            continue;
        }
        match groups.iter_mut().find(|(root, _)| *root == r) {
            Some((_, g)) => g.nodes.push(i),
            None => groups.push((
                r,
                Isolated {
                    nodes: vec![i],
                    boundary: Vec::new(),
                },
            )),
        }
    }
    for (k, e) in &all {
        let (ra, rb) = (uf.find(e.a), uf.find(e.b));
        if ra == rb {
            continue;
        }
        let name = c.devices()[*k].name();
        for (root, g) in groups.iter_mut() {
            if (*root == ra || *root == rb) && !g.boundary.iter().any(|(n, _)| n == name) {
                g.boundary.push((name.to_string(), e.kind));
            }
        }
    }
    groups.into_iter().map(|(_, g)| g).collect()
}

fn quoted(names: impl Iterator<Item = String>, total: usize) -> String {
    let mut s: Vec<String> = names.take(NAMED).map(|n| format!("'{n}'")).collect();
    if total > NAMED {
        s.push(format!("and {} more", total - NAMED));
    }
    s.join(", ")
}

fn nodes_phrase(c: &Circuit, nodes: &[usize]) -> String {
    let list = quoted(
        nodes.iter().map(|&i| c.unknown(i).name.clone()),
        nodes.len(),
    );
    if nodes.len() == 1 {
        format!("node {list} is")
    } else {
        format!("nodes {list} are")
    }
}

/// Errors on a cut set of current sources (with or without capacitors).
pub(super) fn check_cut_sets(c: &Circuit, flat: &[FlatElement]) -> Result<(), NetlistError> {
    let loc_of = |name: &str| {
        flat.iter()
            .find(|f| f.name == name)
            .map(|f| f.loc().clone())
            .unwrap_or_else(|| Loc::new("<netlist>".into(), 0, 0))
    };
    // Current sources alone: capacitors join nodes here.
    let conducts_or_stores = |k: EdgeKind| k != EdgeKind::CurrentSource;
    for g in isolated_groups(c, conducts_or_stores) {
        if g.boundary.is_empty() {
            continue;
        }
        let names = quoted(g.boundary.iter().map(|(n, _)| n.clone()), g.boundary.len());
        let voltage = if g.nodes.len() == 1 {
            "the voltage"
        } else {
            "the voltages"
        };
        let what = match g.boundary.len() {
            1 => format!(
                "current source {names}: its current has no return path and nothing fixes {voltage}"
            ),
            2 => format!(
                "current sources {names}, which are in series: Kirchhoff's current law forces their currents to be equal and nothing fixes {voltage}"
            ),
            _ => format!(
                "current sources {names}, a cut set: Kirchhoff's current law fixes the sum of their currents and nothing fixes {voltage}"
            ),
        };
        return Err(NetlistError::new(
            loc_of(&g.boundary[0].0),
            format!(
                "{} joined to the rest of the circuit only through {what}",
                nodes_phrase(c, &g.nodes)
            ),
        )
        .with_hint("connect these nodes to the rest of the circuit through a resistor (e.g. 1G in parallel with a current source)"));
    }
    // Current sources and capacitors: no DC solution.
    let conducts = |k: EdgeKind| {
        matches!(
            k,
            EdgeKind::Conductive | EdgeKind::VoltageDefining | EdgeKind::Inductive
        )
    };
    for g in isolated_groups(c, conducts) {
        if !g
            .boundary
            .iter()
            .any(|(_, k)| *k == EdgeKind::CurrentSource)
        {
            continue;
        }
        let first = g
            .boundary
            .iter()
            .find(|(_, k)| *k == EdgeKind::CurrentSource)
            .map(|(n, _)| n.clone())
            .unwrap_or_default();
        return Err(NetlistError::new(
            loc_of(&first),
            format!(
                "{} joined to the rest of the circuit only through current sources and capacitors ({}), a cut set with no DC path: the operating point is undetermined",
                nodes_phrase(c, &g.nodes),
                quoted(g.boundary.iter().map(|(n, _)| n.clone()), g.boundary.len())
            ),
        )
        .with_hint("add a DC path, e.g. a large resistor (1G) from one of these nodes to 0"));
    }
    Ok(())
}
