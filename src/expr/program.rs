//! Compiled expressions: a flat stack program evaluating a value and its gradient.
//!
//! Forward-mode differentiation: every stack slot carries a value and its partial
//! derivatives with respect to the program inputs. Evaluation walks the instruction list
//! once and allocates nothing once the [`Scratch`] has grown to the program's size.

use super::{BinaryOp, Builtin, Expr, ExprError, MAX_DEPTH, UnaryOp};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    Const(f64),
    Input(usize),
    Neg,
    Not,
    Bin(BinaryOp),
    Call(Builtin, u8),
    /// Pops `c a b`, pushes `a` if c ≠ 0 else `b`.
    Select,
}

/// A compiled expression: evaluates the value and ∂value/∂input for every input slot.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    ops: Vec<Op>,
    n_inputs: usize,
    max_stack: usize,
}

/// Working memory for [`Program::eval`]; reuse one per thread to avoid allocation.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    vals: Vec<f64>,
    grads: Vec<f64>,
    /// A call's partial derivatives with respect to its arguments.
    partials: Vec<f64>,
}

impl Scratch {
    /// Empty scratch space; it grows on first use.
    pub fn new() -> Self {
        Self::default()
    }
}

fn cerr(message: String) -> ExprError {
    ExprError { offset: 0, message }
}

impl Program {
    /// Compiles `expr`. `inputs` maps each leaf that is not a constant — `Voltage`,
    /// `Current`, and `Ident` (`time`, `temp`, parameters not substituted beforehand) — to an
    /// input slot; `None` for such a leaf is an error naming it. `pi` is π unless `inputs`
    /// maps it. User functions must be expanded before compiling; tolerance functions
    /// (`agauss`, ...) compile to their nominal first argument. Constant subexpressions are
    /// folded.
    pub fn compile(
        expr: &Expr,
        inputs: &dyn Fn(&Expr) -> Option<usize>,
    ) -> Result<Program, ExprError> {
        let mut p = Program {
            ops: Vec::new(),
            n_inputs: 0,
            max_stack: 0,
        };
        let folded = expr.substitute(&|_| None);
        let mut depth = 0;
        p.emit(&folded, inputs, 0, &mut depth)?;
        Ok(p)
    }

    /// Number of input slots the program reads (one more than the largest slot index).
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// True if the program has no instructions (never the case for a compiled program).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    fn push(&mut self, op: Op, stack: &mut usize, delta: isize) {
        self.ops.push(op);
        *stack = (*stack as isize + delta) as usize;
        self.max_stack = self.max_stack.max(*stack);
    }

    fn emit(
        &mut self,
        e: &Expr,
        inputs: &dyn Fn(&Expr) -> Option<usize>,
        level: usize,
        sp: &mut usize,
    ) -> Result<(), ExprError> {
        if level > MAX_DEPTH {
            return Err(cerr("expression nested too deeply to compile".into()));
        }
        let l = level + 1;
        match e {
            Expr::Number(v) => self.push(Op::Const(*v), sp, 1),
            Expr::Ident(_) | Expr::Voltage(..) | Expr::Current(_) => match inputs(e) {
                Some(k) => {
                    self.n_inputs = self.n_inputs.max(k + 1);
                    self.push(Op::Input(k), sp, 1);
                }
                None if matches!(e, Expr::Ident(n) if n == "pi") => {
                    self.push(Op::Const(std::f64::consts::PI), sp, 1)
                }
                None => {
                    let what = match e {
                        Expr::Ident(n) => format!("parameter '{n}'"),
                        other => format!("'{other}'"),
                    };
                    return Err(cerr(format!("unresolved {what} in compiled expression")));
                }
            },
            Expr::Unary(op, a) => {
                self.emit(a, inputs, l, sp)?;
                match op {
                    UnaryOp::Plus => {}
                    UnaryOp::Neg => self.push(Op::Neg, sp, 0),
                    UnaryOp::Not => self.push(Op::Not, sp, 0),
                }
            }
            Expr::Binary(op, a, b) => {
                self.emit(a, inputs, l, sp)?;
                self.emit(b, inputs, l, sp)?;
                self.push(Op::Bin(*op), sp, -1);
            }
            Expr::Ternary(c, a, b) => {
                self.emit(c, inputs, l, sp)?;
                self.emit(a, inputs, l, sp)?;
                self.emit(b, inputs, l, sp)?;
                self.push(Op::Select, sp, -2);
            }
            Expr::Call(name, args) => {
                let Some(b) = Builtin::from_name(name) else {
                    return Err(cerr(format!(
                        "function '{name}' cannot be compiled (expand user functions first)"
                    )));
                };
                if let Err(e) = b.check_count(args.len()) {
                    return Err(cerr(format!("function '{name}' {e}")));
                }
                for a in args {
                    self.emit(a, inputs, l, sp)?;
                }
                let n = args.len();
                self.push(Op::Call(b, n as u8), sp, 1 - n as isize);
            }
        }
        Ok(())
    }

    /// Evaluates the program at `inputs`, writes ∂value/∂`inputs[k]` into `grad[k]` for
    /// k < [`n_inputs`](Self::n_inputs) and returns the value. Non-differentiable points
    /// use SPICE's subgradients (see [`Builtin`]); comparisons have derivative 0.
    ///
    /// # Panics
    /// If `inputs` or `grad` is shorter than [`n_inputs`](Self::n_inputs).
    pub fn eval(&self, inputs: &[f64], grad: &mut [f64], scratch: &mut Scratch) -> f64 {
        let n = self.n_inputs;
        assert!(
            inputs.len() >= n && grad.len() >= n,
            "Program::eval: {n} inputs needed (got {} inputs, {} gradient slots)",
            inputs.len(),
            grad.len()
        );
        if scratch.vals.len() < self.max_stack {
            scratch.vals.resize(self.max_stack, 0.0);
        }
        if scratch.grads.len() < self.max_stack * n {
            scratch.grads.resize(self.max_stack * n, 0.0);
        }
        let Scratch {
            vals,
            grads,
            partials,
        } = scratch;
        let (vals, grads) = (&mut vals[..], &mut grads[..]);
        // A term c·g that is zero whenever g is (so a constant operand never turns an
        // infinite or NaN partial into NaN).
        #[inline(always)]
        fn term(c: f64, g: f64) -> f64 {
            if g == 0.0 || c == 0.0 { 0.0 } else { c * g }
        }
        let mut sp = 0usize;
        for op in &self.ops {
            match *op {
                Op::Const(c) => {
                    vals[sp] = c;
                    grads[sp * n..(sp + 1) * n].fill(0.0);
                    sp += 1;
                }
                Op::Input(k) => {
                    vals[sp] = inputs[k];
                    let g = &mut grads[sp * n..(sp + 1) * n];
                    g.fill(0.0);
                    g[k] = 1.0;
                    sp += 1;
                }
                Op::Neg => {
                    let t = sp - 1;
                    vals[t] = -vals[t];
                    grads[t * n..sp * n].iter_mut().for_each(|g| *g = -*g);
                }
                Op::Not => {
                    let t = sp - 1;
                    vals[t] = UnaryOp::Not.apply(vals[t]);
                    grads[t * n..sp * n].fill(0.0);
                }
                Op::Bin(bop) => {
                    let (ia, ib) = (sp - 2, sp - 1);
                    let (a, b) = (vals[ia], vals[ib]);
                    let v = bop.apply(a, b);
                    let (ca, cb) = match bop {
                        BinaryOp::Add => (1.0, 1.0),
                        BinaryOp::Sub => (1.0, -1.0),
                        BinaryOp::Mul => (b, a),
                        BinaryOp::Div => (1.0 / b, -a / (b * b)),
                        BinaryOp::Pow => super::func::power_partials(a, b, v),
                        _ => (0.0, 0.0),
                    };
                    let (lo, hi) = grads.split_at_mut(ib * n);
                    let ga = &mut lo[ia * n..];
                    let gb = &hi[..n];
                    for k in 0..n {
                        ga[k] = term(ca, ga[k]) + term(cb, gb[k]);
                    }
                    vals[ia] = v;
                    sp -= 1;
                }
                Op::Select => {
                    let (ic, ia, ib) = (sp - 3, sp - 2, sp - 1);
                    let pick = if vals[ic] != 0.0 { ia } else { ib };
                    vals[ic] = vals[pick];
                    grads.copy_within(pick * n..(pick + 1) * n, ic * n);
                    sp -= 2;
                }
                Op::Call(b, nargs) => {
                    let na = nargs as usize;
                    let base = sp - na;
                    if partials.len() < na {
                        partials.resize(na, 0.0);
                    }
                    let d = &mut partials[..na];
                    let v = b.value_and_partials(&vals[base..sp], d);
                    for k in 0..n {
                        let mut s = 0.0;
                        for (j, dj) in d.iter().enumerate().take(na) {
                            s += term(*dj, grads[(base + j) * n + k]);
                        }
                        grads[base * n + k] = s;
                    }
                    vals[base] = v;
                    sp = base + 1;
                }
            }
        }
        grad[..n].copy_from_slice(&grads[..n]);
        vals[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::parse_expr;

    fn slots(e: &Expr) -> Option<usize> {
        match e {
            Expr::Voltage(a, None) if a == "a" => Some(0),
            Expr::Voltage(a, None) if a == "b" => Some(1),
            Expr::Ident(n) if n == "time" => Some(2),
            _ => None,
        }
    }

    /// Value and gradient of a polynomial in two node voltages.
    #[test]
    fn gradient_of_product() {
        let e = parse_expr("v(a)*v(b)*2 + v(a)^2 - time").unwrap();
        let p = Program::compile(&e, &slots).unwrap();
        assert_eq!(p.n_inputs(), 3);
        let mut g = [0.0; 3];
        let mut s = Scratch::new();
        let v = p.eval(&[3.0, 4.0, 1.0], &mut g, &mut s);
        assert_eq!(v, 24.0 + 9.0 - 1.0);
        assert_eq!(g, [8.0 + 6.0, 6.0, -1.0]);
    }

    /// Unresolved leaves are reported by name.
    #[test]
    fn unresolved_leaf() {
        let e = parse_expr("v(c) + 1").unwrap();
        let err = Program::compile(&e, &slots).unwrap_err();
        assert!(err.message.contains("v(c)"), "{}", err.message);
        let e = parse_expr("k*v(a)").unwrap();
        let err = Program::compile(&e, &slots).unwrap_err();
        assert!(err.message.contains("parameter 'k'"), "{}", err.message);
    }
}
