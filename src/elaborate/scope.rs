//! Parameter scopes: `.param` values and `.func` definitions with lexical
//! scoping (instance overrides, then the subcircuit's defaults, then global
//! `.param`s), and the evaluation of expressions in them.

use super::{closest_name, tolerance};
use crate::diag::Loc;
use crate::expr::{Env, Expr};
use crate::netlist::NetlistError;
use std::collections::HashMap;

/// A parameter scope: values defined here, then the parent's.
#[derive(Clone, Debug, Default)]
pub(super) struct Scope<'t> {
    pub(super) values: HashMap<String, f64>,
    pub(super) funcs: HashMap<String, (Vec<String>, Expr)>,
    pub(super) parent: Option<Box<Scope<'t>>>,
    /// The tolerance state of the elaboration, when it draws variates.
    pub(super) sampler: Option<&'t tolerance::Sampler>,
}

pub(super) struct ScopeEnv<'a, 't>(&'a Scope<'t>, &'a CallBudget);

/// Bounds the `.func` calls made while evaluating one value: a function that calls
/// itself (possible through a redefinition) or an exponential call tree stops here.
#[derive(Default)]
pub(super) struct CallBudget {
    pub(super) depth: std::cell::Cell<usize>,
    pub(super) calls: std::cell::Cell<usize>,
    pub(super) exceeded: std::cell::Cell<bool>,
}

/// Deepest nesting of `.func` calls, and most calls, for one value.
pub(super) const MAX_FUNC_DEPTH: usize = 32;
pub(super) const MAX_FUNC_CALLS: usize = 100_000;

impl Env for ScopeEnv<'_, '_> {
    fn param(&self, name: &str) -> Option<f64> {
        self.0.lookup(name)
    }
    fn call(&self, name: &str, args: &[f64]) -> Option<f64> {
        // Tolerance analysis: sampled values of agauss, gauss, ...
        if let Some(v) = self.0.sampler.and_then(|t| t.call(name, args)) {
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
        let mut local = self.0.child();
        for (f, a) in formals.iter().zip(args) {
            local.values.insert(f.clone(), *a);
        }
        let v = body.eval(&ScopeEnv(&local, budget)).ok();
        budget.depth.set(budget.depth.get() - 1);
        v
    }
}

impl<'t> Scope<'t> {
    pub(super) fn root(sampler: Option<&'t tolerance::Sampler>) -> Self {
        Scope {
            sampler,
            ..Default::default()
        }
    }
    pub(super) fn child(&self) -> Self {
        Scope {
            parent: Some(Box::new(self.clone())),
            sampler: self.sampler,
            ..Default::default()
        }
    }
    pub(super) fn lookup(&self, name: &str) -> Option<f64> {
        match self.values.get(name) {
            Some(v) => Some(*v),
            None => match name {
                "temp" => None,
                _ => self.parent.as_ref().and_then(|p| p.lookup(name)),
            },
        }
    }
    pub(super) fn func(&self, name: &str) -> Option<&(Vec<String>, Expr)> {
        self.funcs
            .get(name)
            .or_else(|| self.parent.as_ref().and_then(|p| p.func(name)))
    }
    pub(super) fn eval(&self, e: &Expr, loc: &Loc) -> Result<f64, NetlistError> {
        self.eval_in(e, loc, None)
    }
    /// Evaluates a value of element `owner` (named in the messages), if given.
    pub(super) fn eval_in(
        &self,
        e: &Expr,
        loc: &Loc,
        owner: Option<&str>,
    ) -> Result<f64, NetlistError> {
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
    pub(super) fn all_names(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self.values.keys().map(String::as_str).collect();
        if let Some(p) = &self.parent {
            v.extend(p.all_names());
        }
        v
    }
    /// Defines `.param`s in order (each may use the ones before it, and the
    /// ones after it when they do not depend on it).
    pub(super) fn define_all(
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
                if let Some(t) = self.sampler {
                    t.owner_param(&p.name);
                }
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
    pub(super) fn is_override(&self, _name: &str) -> bool {
        true
    }
}
