//! Expressions: parameter values and behavioural-source formulas.
//!
//! [`parse_expr`] reads the ngspice/PSpice expression language into an [`Expr`] tree;
//! [`Expr::eval`] evaluates it against an [`Env`]; [`Program`] compiles it into a flat
//! instruction list that evaluates the value and its exact gradient (forward-mode
//! differentiation) without allocating, for use inside Newton iterations.
//!
//! Conventions:
//! - identifiers, function names and node/source names in `V(..)`/`I(..)` are lowercased;
//! - numbers accept SPICE suffixes (`2k`, `1meg`, `3mil`, `10kOhm`), see [`parse_number`];
//! - precedence, loosest first: `c ? a : b` (right-assoc), `||`, `&&`, `==` `!=`,
//!   `<` `<=` `>` `>=`, `+` `-`, `*` `/`, unary `-` `+` `!`, then `^`/`**` (right-assoc, and
//!   tighter than unary minus: `-2^2` = -4, `2^-1` = 0.5);
//! - `{` `}` act as parentheses, so `{a}+1` is accepted;
//! - comparisons and logic yield 1 or 0; any nonzero value is true;
//! - `pi` is the only built-in constant (an [`Env`] may still override it); `time`, `temp`
//!   and every other identifier are parameters looked up in the [`Env`].

mod func;
mod number;
mod parse;
mod program;
pub mod tolerance;

use std::collections::HashSet;
use std::fmt;

pub use func::Builtin;
pub use number::parse_number;
pub(crate) use number::{Scan, scan_number};
pub use parse::{parse_expr, parse_expr_with};
pub use program::{Program, Scratch};

/// Unary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `-x`
    Neg,
    /// `+x`
    Plus,
    /// `!x` (1 if x = 0, else 0)
    Not,
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^` or `**`; see [`Builtin::Pow`] for negative bases.
    Pow,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `==`
    Eq,
    /// `!=`
    Ne,
    /// `&&`
    And,
    /// `||`
    Or,
}

impl BinaryOp {
    fn symbol(self) -> &'static str {
        use BinaryOp::*;
        match self {
            Add => "+",
            Sub => "-",
            Mul => "*",
            Div => "/",
            Pow => "^",
            Lt => "<",
            Le => "<=",
            Gt => ">",
            Ge => ">=",
            Eq => "==",
            Ne => "!=",
            And => "&&",
            Or => "||",
        }
    }

    /// Applies the operator to two values.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        use BinaryOp::*;
        let t = |c: bool| if c { 1.0 } else { 0.0 };
        match self {
            Add => a + b,
            Sub => a - b,
            Mul => a * b,
            Div => a / b,
            Pow => func::power(a, b),
            Lt => t(a < b),
            Le => t(a <= b),
            Gt => t(a > b),
            Ge => t(a >= b),
            Eq => t(a == b),
            Ne => t(a != b),
            And => t(a != 0.0 && b != 0.0),
            Or => t(a != 0.0 || b != 0.0),
        }
    }
}

impl UnaryOp {
    /// Applies the operator to a value.
    pub fn apply(self, a: f64) -> f64 {
        match self {
            UnaryOp::Neg => -a,
            UnaryOp::Plus => a,
            UnaryOp::Not => {
                if a == 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

/// An expression tree. Names are lowercase.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A literal.
    Number(f64),
    /// A parameter or a special variable (`time`, `temp`, `pi`, ...).
    Ident(String),
    /// A unary operation.
    Unary(UnaryOp, Box<Expr>),
    /// A binary operation.
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// `cond ? a : b`
    Ternary(Box<Expr>, Box<Expr>, Box<Expr>),
    /// A function call: a [`Builtin`] or a user function (`.func`).
    Call(String, Vec<Expr>),
    /// `V(a)` (second name `None`) or `V(a, b)`.
    Voltage(String, Option<String>),
    /// `I(vsrc)`: the current through a voltage source.
    Current(String),
}

/// A syntax error in an expression: a byte offset into the parsed text and a message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message} (at offset {offset})")]
pub struct ExprError {
    /// Byte offset into the text given to the parser (0-based).
    pub offset: usize,
    /// What went wrong.
    pub message: String,
}

/// An evaluation failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// An identifier the environment does not define.
    #[error("undefined parameter '{0}'")]
    UndefinedParam(String),
    /// `V(..)` the environment cannot supply.
    #[error("voltage v({0}) is not available here")]
    UnknownVoltage(String),
    /// `I(..)` the environment cannot supply.
    #[error("current i({0}) is not available here")]
    UnknownCurrent(String),
    /// A call to a function that is neither built in nor supplied by the environment.
    #[error("unknown function '{0}'")]
    UnknownFunction(String),
    /// A call with the wrong number of arguments.
    #[error("function '{name}' takes {expected} argument(s), got {got}")]
    Arity {
        /// The function.
        name: String,
        /// What it accepts, as text (`2` or `2..3`).
        expected: String,
        /// How many it was given.
        got: usize,
    },
    /// The result is not a number (for example `0/0`, `sqrt(-1)`).
    #[error("expression '{0}' evaluates to NaN")]
    NotANumber(String),
    /// The expression is nested too deeply to evaluate (or to inline its functions).
    #[error("expression nested too deeply")]
    TooDeep,
    /// `ddt`/`idt` outside a source evaluated along a simulation.
    #[error("'{0}()' has a value only along a simulation (in a B source), not here")]
    Stateful(String),
}

/// What an expression may refer to while it is evaluated. Only [`param`](Env::param) is
/// required; the other lookups default to "not available".
pub trait Env {
    /// The value of a parameter or special variable (`time`, `temp`, ...).
    fn param(&self, name: &str) -> Option<f64>;
    /// `V(a)` or `V(a, b)`.
    fn voltage(&self, a: &str, b: Option<&str>) -> Option<f64> {
        let _ = (a, b);
        None
    }
    /// `I(src)`.
    fn current(&self, src: &str) -> Option<f64> {
        let _ = src;
        None
    }
    /// A function call, asked before the built-ins: user `.func`s and overrides of the
    /// tolerance functions (`agauss`, `gauss`, ...). `None` falls back to the built-in.
    fn call(&self, name: &str, args: &[f64]) -> Option<f64> {
        let _ = (name, args);
        None
    }
}

/// Finds a user function by name: its argument names and body (see [`Expr::inline_calls`]).
pub type FuncLookup<'a> = dyn Fn(&str) -> Option<(Vec<String>, Expr)> + 'a;

/// An [`Env`] with no parameters at all.
pub struct EmptyEnv;

impl Env for EmptyEnv {
    fn param(&self, _: &str) -> Option<f64> {
        None
    }
}

impl<F: Fn(&str) -> Option<f64>> Env for F {
    fn param(&self, name: &str) -> Option<f64> {
        self(name)
    }
}

/// Deepest tree the evaluators walk (the parser refuses deeper trees).
pub(crate) const MAX_DEPTH: usize = 400;

impl Expr {
    /// Evaluates the expression. Errors name undefined parameters, unavailable voltages
    /// and currents, and unknown functions; a NaN result is an error, ±inf is returned.
    pub fn eval(&self, env: &dyn Env) -> Result<f64, EvalError> {
        let v = self.eval_inner(env, 0)?;
        if v.is_nan() {
            Err(EvalError::NotANumber(self.to_string()))
        } else {
            Ok(v)
        }
    }

    fn eval_inner(&self, env: &dyn Env, depth: usize) -> Result<f64, EvalError> {
        if depth > MAX_DEPTH {
            return Err(EvalError::TooDeep);
        }
        let d = depth + 1;
        Ok(match self {
            Expr::Number(v) => *v,
            Expr::Ident(n) => match env.param(n) {
                Some(v) => v,
                None if n == "pi" => std::f64::consts::PI,
                None => return Err(EvalError::UndefinedParam(n.clone())),
            },
            Expr::Unary(op, a) => op.apply(a.eval_inner(env, d)?),
            Expr::Binary(op, a, b) => {
                let a = a.eval_inner(env, d)?;
                // Short-circuit the logical operators.
                match op {
                    BinaryOp::And if a == 0.0 => return Ok(0.0),
                    BinaryOp::Or if a != 0.0 && !a.is_nan() => return Ok(1.0),
                    _ => {}
                }
                op.apply(a, b.eval_inner(env, d)?)
            }
            Expr::Ternary(c, a, b) => {
                if c.eval_inner(env, d)? != 0.0 {
                    a.eval_inner(env, d)?
                } else {
                    b.eval_inner(env, d)?
                }
            }
            Expr::Call(name, args) => {
                let builtin = Builtin::from_name(name);
                if builtin == Some(Builtin::If) && args.len() == 3 {
                    // Lazy: only the chosen branch is evaluated.
                    let c = args[0].eval_inner(env, d)?;
                    return if c != 0.0 {
                        args[1].eval_inner(env, d)
                    } else {
                        args[2].eval_inner(env, d)
                    };
                }
                let mut vals = Vec::with_capacity(args.len());
                for a in args {
                    vals.push(a.eval_inner(env, d)?);
                }
                if let Some(v) = env.call(name, &vals) {
                    return Ok(v);
                }
                let Some(b) = builtin else {
                    return Err(EvalError::UnknownFunction(name.clone()));
                };
                if b.is_stateful() {
                    return Err(EvalError::Stateful(name.clone()));
                }
                check_arity(name, b, vals.len())?;
                b.value(&vals)
            }
            Expr::Voltage(a, b) => match env.voltage(a, b.as_deref()) {
                Some(v) => v,
                None => {
                    let n = match b {
                        Some(b) => format!("{a},{b}"),
                        None => a.clone(),
                    };
                    return Err(EvalError::UnknownVoltage(n));
                }
            },
            Expr::Current(s) => match env.current(s) {
                Some(v) => v,
                None => return Err(EvalError::UnknownCurrent(s.clone())),
            },
        })
    }

    /// Replaces every identifier for which `f` returns a value by that number and folds
    /// constant subexpressions (built-in calls included, tolerance functions excepted, so
    /// their meaning can still be chosen later). `V(..)`, `I(..)`, unknown identifiers,
    /// and user function calls stay. `pi` folds to π unless `f` defines it. A fold that
    /// would give NaN is left unfolded.
    pub fn substitute(&self, f: &dyn Fn(&str) -> Option<f64>) -> Expr {
        self.subst_inner(f, 0)
    }

    fn subst_inner(&self, f: &dyn Fn(&str) -> Option<f64>, depth: usize) -> Expr {
        if depth > MAX_DEPTH {
            return self.clone();
        }
        let d = depth + 1;
        let num = |v: f64, orig: Expr| {
            if v.is_nan() { orig } else { Expr::Number(v) }
        };
        match self {
            Expr::Number(_) | Expr::Voltage(..) | Expr::Current(_) => self.clone(),
            Expr::Ident(n) => match f(n) {
                Some(v) => Expr::Number(v),
                None if n == "pi" => Expr::Number(std::f64::consts::PI),
                None => self.clone(),
            },
            Expr::Unary(op, a) => {
                let a = a.subst_inner(f, d);
                match a {
                    Expr::Number(x) => num(op.apply(x), Expr::Unary(*op, Box::new(a))),
                    _ => Expr::Unary(*op, Box::new(a)),
                }
            }
            Expr::Binary(op, a, b) => {
                let a = a.subst_inner(f, d);
                let b = b.subst_inner(f, d);
                match (&a, &b) {
                    (Expr::Number(x), Expr::Number(y)) => {
                        let v = op.apply(*x, *y);
                        num(v, Expr::Binary(*op, Box::new(a), Box::new(b)))
                    }
                    _ => Expr::Binary(*op, Box::new(a), Box::new(b)),
                }
            }
            Expr::Ternary(c, a, b) => {
                let c = c.subst_inner(f, d);
                match c {
                    Expr::Number(x) if x != 0.0 => a.subst_inner(f, d),
                    Expr::Number(_) => b.subst_inner(f, d),
                    _ => Expr::Ternary(
                        Box::new(c),
                        Box::new(a.subst_inner(f, d)),
                        Box::new(b.subst_inner(f, d)),
                    ),
                }
            }
            Expr::Call(name, args) => {
                let args: Vec<Expr> = args.iter().map(|a| a.subst_inner(f, d)).collect();
                let b = Builtin::from_name(name);
                if let Some(b) = b.filter(|b| !b.is_tolerance() && !b.is_stateful())
                    && b.check_count(args.len()).is_ok()
                {
                    {
                        if b == Builtin::If
                            && let Expr::Number(c) = args[0]
                        {
                            let pick = if c != 0.0 { 1 } else { 2 };
                            return args[pick].clone();
                        }
                        let vals: Option<Vec<f64>> = args
                            .iter()
                            .map(|a| match a {
                                Expr::Number(v) => Some(*v),
                                _ => None,
                            })
                            .collect();
                        if let Some(vals) = vals {
                            let v = b.value(&vals);
                            if !v.is_nan() {
                                return Expr::Number(v);
                            }
                        }
                    }
                }
                Expr::Call(name.clone(), args)
            }
        }
    }

    /// Renames the nodes in `V(..)` with `node` and the sources in `I(..)` with `source`
    /// (for flattening subcircuits into hierarchical names).
    pub fn map_names(
        &self,
        node: &dyn Fn(&str) -> String,
        source: &dyn Fn(&str) -> String,
    ) -> Expr {
        self.map_inner(node, source, 0)
    }

    fn map_inner(
        &self,
        node: &dyn Fn(&str) -> String,
        source: &dyn Fn(&str) -> String,
        depth: usize,
    ) -> Expr {
        if depth > MAX_DEPTH {
            return self.clone();
        }
        let d = depth + 1;
        let m = |e: &Expr| Box::new(e.map_inner(node, source, d));
        match self {
            Expr::Number(_) | Expr::Ident(_) => self.clone(),
            Expr::Voltage(a, b) => Expr::Voltage(node(a), b.as_deref().map(node)),
            Expr::Current(s) => Expr::Current(source(s)),
            Expr::Unary(op, a) => Expr::Unary(*op, m(a)),
            Expr::Binary(op, a, b) => Expr::Binary(*op, m(a), m(b)),
            Expr::Ternary(c, a, b) => Expr::Ternary(m(c), m(a), m(b)),
            Expr::Call(n, args) => Expr::Call(
                n.clone(),
                args.iter().map(|a| a.map_inner(node, source, d)).collect(),
            ),
        }
    }

    /// The free identifiers (every `Ident`, `time`/`temp`/`pi` included), each once, in
    /// order of first appearance.
    pub fn idents(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut seen = HashSet::new();
        self.visit(&mut |e| {
            if let Expr::Ident(n) = e
                && seen.insert(n.clone())
            {
                out.push(n.clone());
            }
        });
        out
    }

    /// The names of the functions called (built-in and user), each once, in order.
    pub fn calls(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut seen = HashSet::new();
        self.visit(&mut |e| {
            if let Expr::Call(n, _) = e
                && seen.insert(n.clone())
            {
                out.push(n.clone());
            }
        });
        out
    }

    /// True if the expression depends on circuit quantities (`V(..)` or `I(..)`).
    pub fn has_probes(&self) -> bool {
        let mut found = false;
        self.visit(&mut |e| {
            if matches!(e, Expr::Voltage(..) | Expr::Current(_)) {
                found = true;
            }
        });
        found
    }

    /// Calls `f` on every node, parents before children.
    pub fn visit(&self, f: &mut dyn FnMut(&Expr)) {
        self.visit_inner(f, 0)
    }

    fn visit_inner(&self, f: &mut dyn FnMut(&Expr), depth: usize) {
        f(self);
        if depth > MAX_DEPTH {
            return;
        }
        match self {
            Expr::Unary(_, a) => a.visit_inner(f, depth + 1),
            Expr::Binary(_, a, b) => {
                a.visit_inner(f, depth + 1);
                b.visit_inner(f, depth + 1);
            }
            Expr::Ternary(c, a, b) => {
                c.visit_inner(f, depth + 1);
                a.visit_inner(f, depth + 1);
                b.visit_inner(f, depth + 1);
            }
            Expr::Call(_, args) => args.iter().for_each(|a| a.visit_inner(f, depth + 1)),
            _ => {}
        }
    }

    /// Replaces every identifier for which `f` returns an expression by that expression
    /// (used to inline function bodies).
    pub fn replace_idents(&self, f: &dyn Fn(&str) -> Option<Expr>) -> Expr {
        self.replace_inner(f, 0)
    }

    fn replace_inner(&self, f: &dyn Fn(&str) -> Option<Expr>, depth: usize) -> Expr {
        if depth > MAX_DEPTH {
            return self.clone();
        }
        let d = depth + 1;
        let m = |e: &Expr| Box::new(e.replace_inner(f, d));
        match self {
            Expr::Ident(n) => f(n).unwrap_or_else(|| self.clone()),
            Expr::Number(_) | Expr::Voltage(..) | Expr::Current(_) => self.clone(),
            Expr::Unary(op, a) => Expr::Unary(*op, m(a)),
            Expr::Binary(op, a, b) => Expr::Binary(*op, m(a), m(b)),
            Expr::Ternary(c, a, b) => Expr::Ternary(m(c), m(a), m(b)),
            Expr::Call(n, args) => Expr::Call(
                n.clone(),
                args.iter().map(|a| a.replace_inner(f, d)).collect(),
            ),
        }
    }

    /// Rewrites calls bottom-up: the arguments first, then the call, which `f(name, args)`
    /// replaces when it returns `Some`. Used to take `ddt`/`idt` out of an expression.
    pub fn replace_calls(&self, f: &mut dyn FnMut(&str, &[Expr]) -> Option<Expr>) -> Expr {
        self.replace_calls_inner(f, 0)
    }

    fn replace_calls_inner(
        &self,
        f: &mut dyn FnMut(&str, &[Expr]) -> Option<Expr>,
        depth: usize,
    ) -> Expr {
        if depth > MAX_DEPTH {
            return self.clone();
        }
        let d = depth + 1;
        match self {
            Expr::Ident(_) | Expr::Number(_) | Expr::Voltage(..) | Expr::Current(_) => self.clone(),
            Expr::Unary(op, a) => Expr::Unary(*op, Box::new(a.replace_calls_inner(f, d))),
            Expr::Binary(op, a, b) => {
                let a = a.replace_calls_inner(f, d);
                let b = b.replace_calls_inner(f, d);
                Expr::Binary(*op, Box::new(a), Box::new(b))
            }
            Expr::Ternary(c, a, b) => {
                let c = c.replace_calls_inner(f, d);
                let a = a.replace_calls_inner(f, d);
                let b = b.replace_calls_inner(f, d);
                Expr::Ternary(Box::new(c), Box::new(a), Box::new(b))
            }
            Expr::Call(n, args) => {
                let args: Vec<Expr> = args.iter().map(|a| a.replace_calls_inner(f, d)).collect();
                f(n, &args).unwrap_or_else(|| Expr::Call(n.clone(), args))
            }
        }
    }

    /// Inlines calls of user functions: `lookup(name)` gives a function's argument names and
    /// body (`.func`). Built-in names are never looked up. Bodies may call other user
    /// functions; nesting deeper than 64 calls (for example through recursion) or more
    /// than 10 000 inlined calls in all is an error, as is a call with the wrong number of
    /// arguments.
    pub fn inline_calls(&self, lookup: &FuncLookup) -> Result<Expr, EvalError> {
        self.inline_inner(lookup, 0, 0, &std::cell::Cell::new(0))
    }

    fn inline_inner(
        &self,
        lookup: &FuncLookup<'_>,
        depth: usize,
        calls: usize,
        budget: &std::cell::Cell<usize>,
    ) -> Result<Expr, EvalError> {
        if depth > MAX_DEPTH || calls > 64 || budget.get() > 10_000 {
            return Err(EvalError::TooDeep);
        }
        let d = depth + 1;
        let m = |e: &Expr| e.inline_inner(lookup, d, calls, budget).map(Box::new);
        Ok(match self {
            Expr::Number(_) | Expr::Ident(_) | Expr::Voltage(..) | Expr::Current(_) => self.clone(),
            Expr::Unary(op, a) => Expr::Unary(*op, m(a)?),
            Expr::Binary(op, a, b) => Expr::Binary(*op, m(a)?, m(b)?),
            Expr::Ternary(c, a, b) => Expr::Ternary(m(c)?, m(a)?, m(b)?),
            Expr::Call(name, args) => {
                let args = args
                    .iter()
                    .map(|a| a.inline_inner(lookup, d, calls, budget))
                    .collect::<Result<Vec<_>, _>>()?;
                if Builtin::from_name(name).is_some() {
                    return Ok(Expr::Call(name.clone(), args));
                }
                let Some((params, body)) = lookup(name) else {
                    return Ok(Expr::Call(name.clone(), args));
                };
                if params.len() != args.len() {
                    return Err(EvalError::Arity {
                        name: name.clone(),
                        expected: params.len().to_string(),
                        got: args.len(),
                    });
                }
                budget.set(budget.get() + 1);
                let body = body.inline_inner(lookup, d, calls + 1, budget)?;
                let out = body.replace_idents(&|n| {
                    params.iter().position(|p| p == n).map(|i| args[i].clone())
                });
                if out.height() > MAX_DEPTH {
                    return Err(EvalError::TooDeep);
                }
                out
            }
        })
    }

    /// Height of the tree (a leaf has height 1); computed without recursion.
    pub fn height(&self) -> usize {
        let mut max = 0;
        let mut stack = vec![(self, 1usize)];
        while let Some((e, h)) = stack.pop() {
            max = max.max(h);
            match e {
                Expr::Unary(_, a) => stack.push((a, h + 1)),
                Expr::Binary(_, a, b) => {
                    stack.push((a, h + 1));
                    stack.push((b, h + 1));
                }
                Expr::Ternary(c, a, b) => {
                    stack.push((c, h + 1));
                    stack.push((a, h + 1));
                    stack.push((b, h + 1));
                }
                Expr::Call(_, args) => stack.extend(args.iter().map(|a| (a, h + 1))),
                _ => {}
            }
        }
        max
    }

    /// The number as a constant, if the expression is a literal (possibly negated).
    pub fn as_number(&self) -> Option<f64> {
        match self {
            Expr::Number(v) => Some(*v),
            Expr::Unary(UnaryOp::Neg, a) => a.as_number().map(|v| -v),
            Expr::Unary(UnaryOp::Plus, a) => a.as_number(),
            _ => None,
        }
    }
}

fn check_arity(name: &str, b: Builtin, got: usize) -> Result<(), EvalError> {
    let (lo, hi) = b.arity();
    if b.check_count(got).is_err() {
        let expected = if matches!(b, Builtin::Pwl | Builtin::Table) {
            format!("an odd number {lo}..{hi}")
        } else if lo == hi {
            lo.to_string()
        } else {
            format!("{lo}..{hi}")
        };
        return Err(EvalError::Arity {
            name: name.to_string(),
            expected,
            got,
        });
    }
    Ok(())
}

/// Prints the expression fully parenthesised, in a form [`parse_expr`] reads back.
impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Expr::Number(v) => {
                if *v < 0.0 || (*v == 0.0 && v.is_sign_negative()) {
                    write!(f, "(-{:?})", -v)
                } else if v.is_infinite() {
                    write!(f, "(1/0)")
                } else {
                    write!(f, "{v:?}")
                }
            }
            Expr::Ident(n) => write!(f, "{n}"),
            Expr::Unary(op, a) => {
                let s = match op {
                    UnaryOp::Neg => "-",
                    UnaryOp::Plus => "+",
                    UnaryOp::Not => "!",
                };
                write!(f, "({s}{a})")
            }
            Expr::Binary(op, a, b) => write!(f, "({a} {} {b})", op.symbol()),
            Expr::Ternary(c, a, b) => write!(f, "({c} ? {a} : {b})"),
            Expr::Call(n, args) => {
                write!(f, "{n}(")?;
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        write!(f, ", ")?;
                    }
                    write!(f, "{a}")?;
                }
                write!(f, ")")
            }
            Expr::Voltage(a, None) => write!(f, "v({a})"),
            Expr::Voltage(a, Some(b)) => write!(f, "v({a},{b})"),
            Expr::Current(s) => write!(f, "i({s})"),
        }
    }
}
