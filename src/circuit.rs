//! A flat circuit: the node map, branch unknowns and devices, ready to be
//! bound into an MNA system. Built by elaboration from a netlist, or directly
//! in Rust with [`CircuitBuilder`].

use crate::devices::Device;
use crate::mna::UnknownKind;
use std::collections::HashMap;

/// One MNA unknown: a node voltage or a branch current.
#[derive(Clone, Debug, PartialEq)]
pub struct Unknown {
    /// Node name (for voltages) or owning element name (for branch currents),
    /// lower case, hierarchical (`x1.n2`, `vdrv`).
    pub name: String,
    /// Voltage or current.
    pub kind: UnknownKind,
}

impl Unknown {
    /// The SPICE vector name: `v(name)` or `i(name)`.
    pub fn vector_name(&self) -> String {
        match self.kind {
            UnknownKind::Voltage => format!("v({})", self.name),
            UnknownKind::Current => format!("i({})", self.name),
        }
    }
}

/// A flat circuit. Unknown 0 is ground; 1..=n are node voltages and branch
/// currents, numbered in the order they were created.
#[derive(Debug, Default)]
pub struct Circuit {
    /// The netlist's title line.
    pub title: String,
    unknowns: Vec<Unknown>,
    nodes: HashMap<String, usize>,
    branches: HashMap<String, usize>,
    devices: Vec<Box<dyn Device>>,
}

impl Circuit {
    /// Number of unknowns (node voltages plus branch currents).
    pub fn size(&self) -> usize {
        self.unknowns.len()
    }
    /// The unknown with 1-based index `i`.
    pub fn unknown(&self, i: usize) -> &Unknown {
        &self.unknowns[i - 1]
    }
    /// All unknowns in index order (index 1 first).
    pub fn unknowns(&self) -> &[Unknown] {
        &self.unknowns
    }
    /// The index of node `name` (lower case), 0 for ground.
    pub fn node(&self, name: &str) -> Option<usize> {
        if is_ground(name) {
            return Some(0);
        }
        self.nodes.get(name).copied()
    }
    /// The branch-current unknown owned by element `name`.
    pub fn branch(&self, name: &str) -> Option<usize> {
        self.branches.get(name).copied()
    }
    /// Node names, in index order.
    pub fn node_names(&self) -> impl Iterator<Item = &str> {
        self.unknowns
            .iter()
            .filter(|u| u.kind == UnknownKind::Voltage)
            .map(|u| u.name.as_str())
    }
    /// The devices.
    pub fn devices(&self) -> &[Box<dyn Device>] {
        &self.devices
    }
    /// The devices, mutably (for sweeps and tolerance analysis).
    pub fn devices_mut(&mut self) -> &mut [Box<dyn Device>] {
        &mut self.devices
    }
    /// Finds a device by its full name.
    pub fn device_mut(&mut self, name: &str) -> Option<&mut Box<dyn Device>> {
        self.devices.iter_mut().find(|d| d.name() == name)
    }
    /// A readable label for unknown `i` (1-based): `node x1.n2` or `branch current of vdrv`.
    pub fn describe(&self, i: usize) -> String {
        if i == 0 || i > self.unknowns.len() {
            return "ground".into();
        }
        let u = &self.unknowns[i - 1];
        match u.kind {
            UnknownKind::Voltage => format!("node {}", u.name),
            UnknownKind::Current => format!("branch current of {}", u.name),
        }
    }
}

/// Whether a node name denotes ground (`0` or `gnd`).
pub fn is_ground(name: &str) -> bool {
    name == "0" || name.eq_ignore_ascii_case("gnd")
}

/// Builds a [`Circuit`] node by node and device by device.
///
/// ```
/// use resona::circuit::CircuitBuilder;
/// use resona::devices::{Resistor, VoltageSource};
/// let mut b = CircuitBuilder::new("divider");
/// let (inp, out) = (b.node("in"), b.node("out"));
/// let k = b.branch("v1");
/// b.add(VoltageSource::new("v1", inp, 0, k, 1.0, None));
/// b.add(Resistor::new("r1", inp, out, 1e3));
/// b.add(Resistor::new("r2", out, 0, 1e3));
/// let circuit = b.finish();
/// assert_eq!(circuit.size(), 3);
/// ```
#[derive(Debug, Default)]
pub struct CircuitBuilder {
    circuit: Circuit,
}

impl CircuitBuilder {
    /// A new, empty circuit.
    pub fn new(title: impl Into<String>) -> Self {
        CircuitBuilder {
            circuit: Circuit {
                title: title.into(),
                ..Default::default()
            },
        }
    }
    /// The index of node `name`, created if new (`0`/`gnd` is ground, index 0).
    pub fn node(&mut self, name: &str) -> usize {
        if is_ground(name) {
            return 0;
        }
        if let Some(&i) = self.circuit.nodes.get(name) {
            return i;
        }
        self.circuit.unknowns.push(Unknown {
            name: name.to_string(),
            kind: UnknownKind::Voltage,
        });
        let i = self.circuit.unknowns.len();
        self.circuit.nodes.insert(name.to_string(), i);
        i
    }
    /// The index of an existing node (0 for ground), or None.
    pub fn node_index(&self, name: &str) -> Option<usize> {
        if is_ground(name) {
            return Some(0);
        }
        self.circuit.nodes.get(name).copied()
    }
    /// The index of an existing node, or ground (0) if it does not exist.
    pub fn node_index_or_ground(&self, name: &str) -> usize {
        self.node_index(name).unwrap_or(0)
    }
    /// The index of an existing node (0 for ground), or None (alias of [`Self::node_index`]).
    pub fn node_index_or_none(&self, name: &str) -> Option<usize> {
        self.node_index(name)
    }
    /// Whether node `name` exists already.
    pub fn has_node(&self, name: &str) -> bool {
        is_ground(name) || self.circuit.nodes.contains_key(name)
    }
    /// A new branch-current unknown owned by element `name` (A).
    pub fn branch(&mut self, name: &str) -> usize {
        self.circuit.unknowns.push(Unknown {
            name: name.to_string(),
            kind: UnknownKind::Current,
        });
        let i = self.circuit.unknowns.len();
        self.circuit.branches.insert(name.to_string(), i);
        i
    }
    /// The branch unknown of element `name`, if it has one already.
    pub fn branch_of(&self, name: &str) -> Option<usize> {
        self.circuit.branches.get(name).copied()
    }
    /// Adds a device.
    pub fn add(&mut self, device: impl Device + 'static) {
        self.circuit.devices.push(Box::new(device));
    }
    /// Adds a boxed device.
    pub fn add_boxed(&mut self, device: Box<dyn Device>) {
        self.circuit.devices.push(device);
    }
    /// The devices added so far.
    pub fn devices(&self) -> &[Box<dyn Device>] {
        &self.circuit.devices
    }
    /// Whether a device of that name exists.
    pub fn has_device(&self, name: &str) -> bool {
        self.circuit.devices.iter().any(|d| d.name() == name)
    }
    /// Number of unknowns so far.
    pub fn size(&self) -> usize {
        self.circuit.unknowns.len()
    }
    /// The finished circuit.
    pub fn finish(self) -> Circuit {
        self.circuit
    }
}

/// The candidate closest to `name` by edit distance (one swap of adjacent letters,
/// `rlaod` for `rload`, counts as one edit), if any is close enough to be a plausible
/// misspelling (at most a third of its letters): for "did you mean" hints. `name` itself
/// is not offered; ties go to the alphabetically first.
pub fn closest_name<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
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

/// Levenshtein distance between two strings (bytes).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod closest_name_tests {
    use super::closest_name;

    #[test]
    fn swaps_ties_and_the_name_itself() {
        let names = ["rload", "rl", "r3", "r1", "vin"];
        // One swap of adjacent letters is one edit.
        assert_eq!(closest_name("rlaod", names.into_iter()), Some("rload"));
        // Equal distances: the alphabetically first.
        assert_eq!(closest_name("r2", names.into_iter()), Some("r1"));
        // The name itself is never offered, and a far name gets no hint.
        assert_eq!(closest_name("vin", ["vin"].into_iter()), None);
        assert_eq!(closest_name("xyz", names.into_iter()), None);
    }
}
