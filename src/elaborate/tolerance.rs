//! Component tolerances applied during elaboration, for Monte Carlo and worst-case analysis.
//!
//! Three sources of variation, all expressed as *tolerance variables*: a standardised variate
//! `t` per variable (see [`crate::expr::tolerance`]), `value = nominal + tol · t`:
//!
//! - the tolerance functions in expressions (`agauss`, `aunif`, `gauss`, `unif`, `mc`); each
//!   call is one variable named after what is being evaluated — the flattened element
//!   (`x1.r4#0` for its first call) or the parameter (`x1.rval#0`) — so a `.param` drawn once is
//!   shared by every element that uses it, and each subcircuit instance draws its own;
//! - PSpice device models `.model RMOD RES(R=1 DEV=1% LOT=5%)` (also `CAP` with `C=`, `IND`
//!   with `L=`): `R=`/`C=`/`L=` multiplies the element's value; `DEV` is one variable per
//!   element (`r1:dev`), `LOT` one per model (`lot:rmod`), the two added:
//!   `value · (1 + dev·t_dev + lot·t_lot)`. `DEV/GAUSS`, `DEV/UNIFORM` (and the same for `LOT`)
//!   choose the distribution: uniform by default, Gaussian with the tolerance at 3 σ;
//! - command-line overrides ([`KindTolerance`], `--tol R=1%,C=5%`): every resistor (capacitor,
//!   inductor) gets one variable `name:tol`, `value · (1 + tol·t)`, replacing its model's
//!   `DEV`/`LOT`; tolerance functions in its value expression still apply.
//!
//! Variates depend only on the [`Draws`]: for a Monte Carlo sample on `(seed, sample index,
//! variable name)`, through a ChaCha12 generator seeded from the three — never on evaluation
//! order or thread.
//!
//! The state of one [`elaborate_toleranced`] call (settings, variables drawn so far) is a
//! [`Sampler`] it owns and lends to the elaborator, which reaches it from the parameter scopes
//! and calls into this module at a few sites; an elaboration without tolerances has none.

use super::flatten::FlatElement;
use super::{ElaborateOptions, Elaborated, elaborate_sampled};
use crate::expr::Builtin;
use crate::expr::tolerance::{Spread, ToleranceCall};
use crate::netlist::{Deck, ElementKind, ModelDef, NetlistError};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha12Rng;
use rand_distr::StandardNormal;
use std::cell::RefCell;
use std::collections::HashMap;

/// How the variates of the tolerance variables are chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Draws {
    /// Every variate 0: nominal values.
    Nominal,
    /// A Monte Carlo sample: variates drawn from `(seed, sample, variable name)`.
    Random {
        /// Campaign seed.
        seed: u64,
        /// 0-based sample index.
        sample: u64,
    },
    /// Given variates by variable name (missing ones 0), e.g. worst-case corners (±1).
    Fixed(HashMap<String, f64>),
}

/// Kind of passive element a [`KindTolerance`] applies to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PassiveKind {
    /// Resistors.
    R,
    /// Capacitors.
    C,
    /// Inductors.
    L,
}

impl PassiveKind {
    /// `R`, `C` or `L`.
    pub fn letter(self) -> char {
        match self {
            PassiveKind::R => 'R',
            PassiveKind::C => 'C',
            PassiveKind::L => 'L',
        }
    }
}

/// A relative tolerance for every element of a kind (`--tol R=1%`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KindTolerance {
    /// Which elements.
    pub kind: PassiveKind,
    /// Relative tolerance (0.01 for 1 %).
    pub rel: f64,
    /// Its distribution.
    pub spread: Spread,
}

/// Tolerance settings of one elaboration.
#[derive(Clone, Debug, PartialEq)]
pub struct ToleranceSettings {
    /// How variates are chosen.
    pub draws: Draws,
    /// Command-line overrides by element kind.
    pub overrides: Vec<KindTolerance>,
}

/// A tolerance variable met while elaborating.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its name (see the module documentation).
    pub key: String,
    /// Its distribution.
    pub spread: Spread,
    /// The variate used.
    pub t: f64,
}

/// The value a resistor, capacitor or inductor was given (Ω, F, H; before `m=`).
#[derive(Clone, Debug, PartialEq)]
pub struct PassiveValue {
    /// Flattened element name, e.g. `x1.c2`.
    pub name: String,
    /// Its kind.
    pub kind: PassiveKind,
    /// The value.
    pub value: f64,
}

/// An elaborated circuit with the tolerance variables it used and its passive values.
#[derive(Debug)]
pub struct Sampled {
    /// The circuit and analyses.
    pub elaborated: Elaborated,
    /// Tolerance variables in order of first use.
    pub variables: Vec<Variable>,
    /// Every resistor, capacitor and inductor, in circuit order.
    pub passives: Vec<PassiveValue>,
}

struct Active {
    settings: ToleranceSettings,
    /// What is being evaluated (element or parameter, flattened name).
    owner: String,
    /// Hierarchical prefix of the parameters being defined ("" or "x1.").
    prefix: String,
    /// Tolerance-function calls made so far per owner.
    calls: HashMap<String, usize>,
    variables: Vec<Variable>,
    index: HashMap<String, usize>,
    passives: Vec<PassiveValue>,
}

/// The tolerance state of one elaboration, lent to the elaborator (which evaluates on one
/// thread, hence the cell: expression evaluation sees it through a shared reference).
pub(super) struct Sampler(RefCell<Active>);

impl std::fmt::Debug for Sampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Sampler")
    }
}

/// Elaborates `deck` with tolerances: tolerance functions, device `DEV`/`LOT` and the
/// overrides take the variates `settings.draws` chooses.
pub fn elaborate_toleranced(
    deck: &Deck,
    eo: &ElaborateOptions,
    settings: &ToleranceSettings,
) -> Result<Sampled, NetlistError> {
    let sampler = Sampler(RefCell::new(Active {
        settings: settings.clone(),
        owner: String::new(),
        prefix: String::new(),
        calls: HashMap::new(),
        variables: Vec::new(),
        index: HashMap::new(),
        passives: Vec::new(),
    }));
    let result = elaborate_sampled(deck, eo, Some(&sampler));
    let active = sampler.0.into_inner();
    Ok(Sampled {
        elaborated: result?,
        variables: active.variables,
        passives: active.passives,
    })
}

/// FNV-1a hash of a variable name (stable across platforms and versions).
pub(super) fn fnv1a(s: &str, basis: u64) -> u64 {
    let mut h = basis;
    for b in s.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    h
}

/// The variate of variable `key` for Monte Carlo sample `sample` of campaign `seed`.
pub fn random_variate(seed: u64, sample: u64, key: &str, spread: Spread) -> f64 {
    let mut s = [0u8; 32];
    s[..8].copy_from_slice(&seed.to_le_bytes());
    s[8..16].copy_from_slice(&sample.to_le_bytes());
    s[16..24].copy_from_slice(&fnv1a(key, 0xcbf2_9ce4_8422_2325).to_le_bytes());
    s[24..].copy_from_slice(&fnv1a(key, 0x6c62_272e_07bb_0142).to_le_bytes());
    let mut rng = ChaCha12Rng::from_seed(s);
    match spread {
        Spread::Uniform => rng.random_range(-1.0..=1.0),
        Spread::Gauss { sigmas } => rng.sample::<f64, _>(StandardNormal) / sigmas,
    }
}

impl Active {
    /// The variate of `key` (recorded on first use).
    fn variate(&mut self, key: String, spread: Spread) -> f64 {
        if let Some(&i) = self.index.get(&key) {
            return self.variables[i].t;
        }
        let t = match &self.settings.draws {
            Draws::Nominal => 0.0,
            Draws::Random { seed, sample } => random_variate(*seed, *sample, &key, spread),
            Draws::Fixed(m) => m.get(&key).copied().unwrap_or(0.0),
        };
        self.index.insert(key.clone(), self.variables.len());
        self.variables.push(Variable { key, spread, t });
        t
    }
}

impl Sampler {
    /// Call site: the value of a tolerance function `name(args)`, or `None` to use the
    /// built-in (nominal) value when `name` is not one.
    pub(super) fn call(&self, name: &str, args: &[f64]) -> Option<f64> {
        let b = Builtin::from_name(name).filter(|b| b.is_tolerance())?;
        let a = &mut *self.0.borrow_mut();
        let Some(c) = ToleranceCall::new(b, args) else {
            // Invalid arguments (negative tolerance, σ count ≤ 0): NaN makes the
            // evaluation fail with the expression named.
            return Some(f64::NAN);
        };
        let n = a.calls.entry(a.owner.clone()).or_insert(0);
        let key = format!("{}#{n}", a.owner);
        *n += 1;
        let t = a.variate(key, c.spread);
        Some(c.value(t))
    }

    /// The variate of `key` (recorded on first use).
    fn variate(&self, key: String, spread: Spread) -> f64 {
        self.0.borrow_mut().variate(key, spread)
    }

    /// Call site: element `name` (flattened) is being evaluated.
    pub(super) fn owner_element(&self, name: &str) {
        let mut a = self.0.borrow_mut();
        if a.owner != name {
            a.owner = name.to_string();
        }
    }

    /// Call site: parameter `name` of the current scope is being evaluated.
    pub(super) fn owner_param(&self, name: &str) {
        let mut a = self.0.borrow_mut();
        a.owner = format!("{}{name}", a.prefix);
    }

    /// Call site: the parameters of instance `name` (flattened) are about to be defined.
    pub(super) fn enter_instance(&self, name: &str) {
        self.0.borrow_mut().prefix = format!("{name}.");
    }

    /// Call site: the scope of global parameters is about to be defined.
    pub(super) fn enter_top(&self) {
        self.0.borrow_mut().prefix.clear();
    }
}

/// A model parameter's relative tolerance and distribution: `dev`, `dev/gauss`,
/// `dev/uniform` (and `lot…`).
fn model_tolerance(
    fe: &FlatElement,
    params: &[(String, crate::expr::Expr)],
    what: &str,
) -> Result<Option<(f64, Spread)>, NetlistError> {
    for (k, v) in params {
        let spread = if k == what || *k == format!("{what}/uniform") {
            Spread::Uniform
        } else if *k == format!("{what}/gauss") {
            Spread::Gauss { sigmas: 3.0 }
        } else {
            continue;
        };
        let rel = fe.eval(v)?;
        if rel.is_nan() || rel < 0.0 {
            return Err(fe.err(format!(
                "{} of model used by '{}' must be ≥ 0, got {rel}",
                what.to_ascii_uppercase(),
                fe.name
            )));
        }
        return Ok(Some((rel, spread)));
    }
    Ok(None)
}

/// Call site: the value of resistor, capacitor or inductor `fe` before temperature and `m`
/// (`value`, from the instance when `own_value`, else from `model`): the PSpice model
/// multiplier applied (models of type `res`, `cap`, `ind`, to an instance's own value),
/// then the tolerances, and the result recorded.
pub(super) fn passive(
    fe: &FlatElement,
    value: f64,
    model: Option<&ModelDef>,
    own_value: bool,
) -> Result<f64, NetlistError> {
    let (kind, key) = match &fe.element.kind {
        ElementKind::Resistor { .. } => (PassiveKind::R, "r"),
        ElementKind::Capacitor { .. } => (PassiveKind::C, "c"),
        ElementKind::Inductor { .. } => (PassiveKind::L, "l"),
        _ => return Ok(value),
    };
    let model_type = match kind {
        PassiveKind::R => "res",
        PassiveKind::C => "cap",
        PassiveKind::L => "ind",
    };
    let model = model.filter(|m| m.kind == model_type);
    let mut v = value;
    if let Some(m) = model
        && own_value
        && let Some((_, e)) = m.params.iter().find(|(k, _)| k == key)
    {
        v *= fe.eval(e)?;
    }
    let Some(sampler) = fe.sampler() else {
        return Ok(v);
    };
    let mut a = sampler.0.borrow_mut();
    let over = a
        .settings
        .overrides
        .iter()
        .find(|o| o.kind == kind)
        .copied();
    let mut factor = 1.0;
    if let Some(o) = over {
        let t = a.variate(format!("{}:tol", fe.name), o.spread);
        factor += o.rel * t;
    } else if let Some(m) = model {
        // The tolerances' own expressions are evaluated with the state released.
        drop(a);
        if let Some((rel, spread)) = model_tolerance(fe, &m.params, "dev")? {
            let t = sampler.variate(format!("{}:dev", fe.name), spread);
            factor += rel * t;
        }
        if let Some((rel, spread)) = model_tolerance(fe, &m.params, "lot")? {
            let t = sampler.variate(format!("lot:{}", m.name), spread);
            factor += rel * t;
        }
        a = sampler.0.borrow_mut();
    }
    v *= factor;
    if !(factor > 0.0 && v.is_finite()) {
        return Err(fe
            .err(format!(
                "'{}' takes the value {v} with its tolerances (factor {factor})",
                fe.name
            ))
            .with_hint("a tolerance of 100 % or more can make a value zero or negative"));
    }
    a.passives.push(PassiveValue {
        name: fe.name.clone(),
        kind,
        value: v,
    });
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variates_depend_only_on_seed_sample_and_key() {
        let a = random_variate(7, 3, "r1:tol", Spread::Uniform);
        assert_eq!(a, random_variate(7, 3, "r1:tol", Spread::Uniform));
        assert_ne!(a, random_variate(7, 4, "r1:tol", Spread::Uniform));
        assert_ne!(a, random_variate(8, 3, "r1:tol", Spread::Uniform));
        assert_ne!(a, random_variate(7, 3, "r2:tol", Spread::Uniform));
        assert!((-1.0..=1.0).contains(&a));
    }
}
