//! Flattening: subcircuit instances expanded into elements with hierarchical
//! names (element `x1.r4`, node `x1.n2`) and the parameter scope of each.

use super::scope::Scope;
use super::{MAX_DEPTH, MAX_ELEMENTS, closest_name, tolerance};
use crate::circuit::{CircuitBuilder, is_ground};
use crate::diag::Loc;
use crate::expr::Expr;
use crate::netlist::{
    Body, Directive, Element, ElementKind, ModelDef, NetlistError, Subckt, SwitchInput,
    VoltageControl, Warning,
};
use std::collections::{HashMap, HashSet};

/// One flattened element instance.
pub(super) struct FlatElement<'a> {
    pub(super) name: String,
    pub(super) element: &'a Element,
    pub(super) nodes: Vec<String>,
    pub(super) scope: std::rc::Rc<Scope<'a>>,
    /// Hierarchical prefix ("" at top level, "x1." inside x1).
    pub(super) prefix: String,
    /// Pin map of the enclosing instance (to resolve node names inside expressions).
    pub(super) node_map: std::rc::Rc<HashMap<String, String>>,
    pub(super) models: Vec<&'a ModelDef>,
    /// Controlling node names (E/G), mapped to the flat circuit.
    pub(super) control_nodes: Vec<String>,
    /// `.global` nodes (kept unprefixed inside subcircuits).
    pub(super) globals: std::rc::Rc<HashSet<String>>,
}

pub(super) struct Flatten<'a, 'b> {
    pub(super) flat: &'b mut Vec<FlatElement<'a>>,
    pub(super) global_nodes: &'b HashSet<String>,
    pub(super) globals: std::rc::Rc<HashSet<String>>,
    pub(super) warnings: &'b mut Vec<Warning>,
    /// Elements and instances flattened so far.
    pub(super) count: usize,
    /// Memo of [`Flatten::expanded_size`] by body, depth and the definitions in scope.
    pub(super) sizes: HashMap<(usize, usize, Vec<usize>), usize>,
}

impl<'a> Flatten<'a, '_> {
    pub(super) fn map_node(
        &self,
        node: &str,
        prefix: &str,
        pins: &HashMap<String, String>,
    ) -> String {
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
    pub(super) fn expanded_size(
        &mut self,
        body: &'a Body,
        defs: &[&'a Body],
        depth: usize,
    ) -> usize {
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
    pub(super) fn body(
        &mut self,
        body: &'a Body,
        defs: &[&'a Body],
        prefix: &str,
        pins: &HashMap<String, String>,
        scope: &Scope<'a>,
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
                if let Some(t) = scope.sampler {
                    t.enter_instance(&name);
                }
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
                    if let Some(t) = scope.sampler {
                        t.owner_param(k);
                    }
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
                ElementKind::Switch {
                    control: SwitchInput::Voltage(control),
                    ..
                } => control.to_vec(),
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
pub(super) fn instantiates_itself(def: &Subckt, defs: &[&Body]) -> bool {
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

pub(super) fn find_subckt<'a>(defs: &[&'a Body], name: &str) -> Option<&'a Subckt> {
    defs.iter().rev().find_map(|d| d.subckt(name))
}

impl<'a> FlatElement<'a> {
    pub(super) fn loc(&self) -> &Loc {
        &self.element.loc
    }
    /// The tolerance state of the elaboration, when it draws variates.
    pub(super) fn sampler(&self) -> Option<&'a tolerance::Sampler> {
        self.scope.sampler
    }
    pub(super) fn eval(&self, e: &Expr) -> Result<f64, NetlistError> {
        if let Some(t) = self.sampler() {
            t.owner_element(&self.name);
        }
        self.scope.eval_in(e, self.loc(), Some(&self.name))
    }
    pub(super) fn node(&self, b: &CircuitBuilder, k: usize) -> usize {
        // Every node was created in pass 2.
        b.node_index_or_ground(&self.nodes[k])
    }
    pub(super) fn control_node(&self, b: &CircuitBuilder, k: usize) -> usize {
        b.node_index_or_ground(&self.control_nodes[k])
    }
    pub(super) fn err(&self, msg: impl Into<String>) -> NetlistError {
        NetlistError::new(self.loc().clone(), msg)
    }
    pub(super) fn map_node_name(&self, n: &str) -> String {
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
    pub(super) fn map_source_name(&self, s: &str) -> String {
        format!("{}{s}", self.prefix)
    }
    pub(super) fn branch_of(
        &self,
        b: &CircuitBuilder,
        source: &str,
    ) -> Result<usize, NetlistError> {
        let full = self.map_source_name(source);
        b.branch_of(&full).ok_or_else(|| {
            self.err(format!(
                "'{}' refers to the current of '{source}', which is not a voltage source, inductor or voltage-output source in this scope",
                self.element.name
            ))
        })
    }
}
