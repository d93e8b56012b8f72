//! Built-in functions: names, arities, values and partial derivatives.
//!
//! Values and derivatives are computed by the same code for tree evaluation
//! ([`Expr::eval`](super::Expr::eval)) and for compiled programs ([`Program`](super::Program)),
//! so the two agree exactly. Non-differentiable points use the subgradient SPICE uses:
//! d|x|/dx = sgn(x), steps and rounding have derivative 0, `min`/`max`/`limit` pass the
//! derivative of the selected argument.

/// A built-in function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Builtin {
    /// `sin(x)`
    Sin,
    /// `cos(x)`
    Cos,
    /// `tan(x)`
    Tan,
    /// `asin(x)`
    Asin,
    /// `acos(x)`
    Acos,
    /// `atan(x)`
    Atan,
    /// `atan2(y, x)`
    Atan2,
    /// `sinh(x)`
    Sinh,
    /// `cosh(x)`
    Cosh,
    /// `tanh(x)`
    Tanh,
    /// `asinh(x)`
    Asinh,
    /// `acosh(x)`
    Acosh,
    /// `atanh(x)`
    Atanh,
    /// `exp(x)`
    Exp,
    /// `ln(x)` and `log(x)`: natural logarithm (as in ngspice).
    Ln,
    /// `log10(x)`
    Log10,
    /// `sqrt(x)`
    Sqrt,
    /// `abs(x)`
    Abs,
    /// `min(a, b)`
    Min,
    /// `max(a, b)`
    Max,
    /// `pow(x, y)`, same as `x ^ y` and `x ** y`.
    Pow,
    /// `pwr(x, y)` (also `pwrs`) = sgn(x)·|x|^y.
    Pwr,
    /// `floor(x)`
    Floor,
    /// `ceil(x)`
    Ceil,
    /// `int(x)`: truncation toward zero.
    Int,
    /// `nint(x)`: nearest integer, ties to even (as ngspice).
    Nint,
    /// `sgn(x)` and `sign(x)`: -1, 0 or 1.
    Sgn,
    /// `u(x)`: unit step, 0 for x < 0, 0.5 at 0, 1 for x > 0 (as ngspice).
    U,
    /// `uramp(x)` = max(x, 0).
    Uramp,
    /// `limit(x, lo, hi)`: x clamped to [lo, hi].
    Limit,
    /// `if(c, a, b)`: a if c ≠ 0 else b.
    If,
    /// `agauss(nom, abs, sigma)`: tolerance function, nominal by default.
    Agauss,
    /// `aunif(nom, abs)`: tolerance function, nominal by default.
    Aunif,
    /// `gauss(nom, rel[, sigma])`: tolerance function, nominal by default.
    Gauss,
    /// `unif(nom, rel)`: tolerance function, nominal by default.
    Unif,
    /// `mc(nom, tol)`: tolerance function, nominal by default.
    Mc,
}

impl Builtin {
    /// Looks a (lowercase) function name up.
    pub fn from_name(name: &str) -> Option<Builtin> {
        use Builtin::*;
        Some(match name {
            "sin" => Sin,
            "cos" => Cos,
            "tan" => Tan,
            "asin" => Asin,
            "acos" => Acos,
            "atan" => Atan,
            "atan2" => Atan2,
            "sinh" => Sinh,
            "cosh" => Cosh,
            "tanh" => Tanh,
            "asinh" => Asinh,
            "acosh" => Acosh,
            "atanh" => Atanh,
            "exp" => Exp,
            "log" | "ln" => Ln,
            "log10" => Log10,
            "sqrt" => Sqrt,
            "abs" => Abs,
            "min" => Min,
            "max" => Max,
            "pow" => Pow,
            "pwr" | "pwrs" => Pwr,
            "floor" => Floor,
            "ceil" => Ceil,
            "int" => Int,
            "nint" => Nint,
            "sgn" | "sign" => Sgn,
            "u" => U,
            "uramp" => Uramp,
            "limit" => Limit,
            "if" | "ternary_fcn" => If,
            "agauss" => Agauss,
            "aunif" => Aunif,
            "gauss" => Gauss,
            "unif" => Unif,
            "mc" => Mc,
            _ => return None,
        })
    }

    /// The accepted number of arguments, inclusive range.
    pub fn arity(self) -> (usize, usize) {
        use Builtin::*;
        match self {
            Atan2 | Min | Max | Pow | Pwr | Aunif | Unif | Mc => (2, 2),
            Gauss => (2, 3),
            Limit | If | Agauss => (3, 3),
            _ => (1, 1),
        }
    }

    /// True for the statistical functions whose meaning the caller may override through
    /// [`Env::call`](super::Env::call); they evaluate to their first (nominal) argument.
    pub fn is_tolerance(self) -> bool {
        matches!(
            self,
            Builtin::Agauss | Builtin::Aunif | Builtin::Gauss | Builtin::Unif | Builtin::Mc
        )
    }

    /// The value at `a` (length already checked against [`arity`](Self::arity)).
    pub fn value(self, a: &[f64]) -> f64 {
        let x = a.first().copied().unwrap_or(f64::NAN);
        let y = a.get(1).copied().unwrap_or(f64::NAN);
        use Builtin::*;
        match self {
            Sin => x.sin(),
            Cos => x.cos(),
            Tan => x.tan(),
            Asin => x.asin(),
            Acos => x.acos(),
            Atan => x.atan(),
            Atan2 => x.atan2(y),
            Sinh => x.sinh(),
            Cosh => x.cosh(),
            Tanh => x.tanh(),
            Asinh => x.asinh(),
            Acosh => x.acosh(),
            Atanh => x.atanh(),
            Exp => x.exp(),
            Ln => x.ln(),
            Log10 => x.log10(),
            Sqrt => x.sqrt(),
            Abs => x.abs(),
            Min => {
                if x > y {
                    y
                } else {
                    x
                }
            }
            Max => {
                if x > y {
                    x
                } else {
                    y
                }
            }
            Pow => power(x, y),
            Pwr => pwr(x, y),
            Floor => x.floor(),
            Ceil => x.ceil(),
            Int => x.trunc(),
            Nint => x.round_ties_even(),
            Sgn => sgn(x),
            U => {
                if x < 0.0 {
                    0.0
                } else if x > 0.0 {
                    1.0
                } else {
                    0.5
                }
            }
            Uramp => {
                if x > 0.0 {
                    x
                } else {
                    0.0
                }
            }
            Limit => {
                let (lo, hi) = (y, a.get(2).copied().unwrap_or(f64::NAN));
                if x < lo {
                    lo
                } else if x > hi {
                    hi
                } else {
                    x
                }
            }
            If => {
                if x != 0.0 {
                    y
                } else {
                    a.get(2).copied().unwrap_or(f64::NAN)
                }
            }
            Agauss | Aunif | Gauss | Unif | Mc => x,
        }
    }

    /// The value and the partial derivatives with respect to each argument (`d[k]` for
    /// argument k; entries beyond the arity are left 0).
    pub fn value_and_partials(self, a: &[f64], d: &mut [f64; 3]) -> f64 {
        *d = [0.0; 3];
        let x = a.first().copied().unwrap_or(f64::NAN);
        let y = a.get(1).copied().unwrap_or(f64::NAN);
        let v = self.value(a);
        use Builtin::*;
        match self {
            Sin => d[0] = x.cos(),
            Cos => d[0] = -x.sin(),
            Tan => {
                let c = x.cos();
                d[0] = 1.0 / (c * c);
            }
            Asin => d[0] = 1.0 / (1.0 - x * x).sqrt(),
            Acos => d[0] = -1.0 / (1.0 - x * x).sqrt(),
            Atan => d[0] = 1.0 / (1.0 + x * x),
            Atan2 => {
                // atan2(y=x, x=y) with our argument names: a[0] is the ordinate.
                let r2 = x * x + y * y;
                d[0] = y / r2;
                d[1] = -x / r2;
            }
            Sinh => d[0] = x.cosh(),
            Cosh => d[0] = x.sinh(),
            Tanh => {
                let t = x.tanh();
                d[0] = 1.0 - t * t;
            }
            Asinh => d[0] = 1.0 / (x * x + 1.0).sqrt(),
            Acosh => d[0] = 1.0 / (x * x - 1.0).sqrt(),
            Atanh => d[0] = 1.0 / (1.0 - x * x),
            Exp => d[0] = v,
            Ln => d[0] = 1.0 / x,
            Log10 => d[0] = 1.0 / (x * std::f64::consts::LN_10),
            Sqrt => d[0] = 0.5 / v,
            Abs => d[0] = sgn(x),
            Min => {
                if x > y {
                    d[1] = 1.0
                } else {
                    d[0] = 1.0
                }
            }
            Max => {
                if x > y {
                    d[0] = 1.0
                } else {
                    d[1] = 1.0
                }
            }
            Pow => {
                let (dx, dy) = power_partials(x, y, v);
                d[0] = dx;
                d[1] = dy;
            }
            Pwr => {
                let ax = x.abs();
                if ax > 0.0 {
                    let m = ax.powf(y);
                    d[0] = y * m / ax;
                    d[1] = sgn(x) * m * ax.ln();
                } else {
                    d[0] = if y == 1.0 {
                        1.0
                    } else if y > 1.0 {
                        0.0
                    } else {
                        f64::INFINITY
                    };
                }
            }
            Floor | Ceil | Int | Nint | Sgn | U => {}
            Uramp => {
                if x > 0.0 {
                    d[0] = 1.0
                }
            }
            Limit => {
                let hi = a.get(2).copied().unwrap_or(f64::NAN);
                if x < y {
                    d[1] = 1.0
                } else if x > hi {
                    d[2] = 1.0
                } else {
                    d[0] = 1.0
                }
            }
            If => {
                if x != 0.0 {
                    d[1] = 1.0
                } else {
                    d[2] = 1.0
                }
            }
            Agauss | Aunif | Gauss | Unif | Mc => d[0] = 1.0,
        }
        v
    }
}

fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// `x ^ y`: the true power when it is real (x ≥ 0, or x < 0 with an integer y); for x < 0
/// and a non-integer y, |x|^y (as ngspice, which takes |x| there).
pub(crate) fn power(x: f64, y: f64) -> f64 {
    if x < 0.0 && y.fract() != 0.0 {
        (-x).powf(y)
    } else {
        x.powf(y)
    }
}

/// Partial derivatives of [`power`] given its value `v`.
pub(crate) fn power_partials(x: f64, y: f64, v: f64) -> (f64, f64) {
    if x > 0.0 {
        (y * v / x, v * x.ln())
    } else if x < 0.0 {
        if y.fract() != 0.0 {
            // v = (-x)^y
            (-y * v / -x, v * (-x).ln())
        } else {
            // integer exponent: v = x^n, dv/dx = n x^(n-1); no derivative in y.
            (y * x.powf(y - 1.0), 0.0)
        }
    } else {
        let dx = if y == 0.0 {
            0.0
        } else if y == 1.0 {
            1.0
        } else if y > 1.0 {
            0.0
        } else {
            f64::INFINITY
        };
        (dx, 0.0)
    }
}

/// `pwr(x, y)` = sgn(x)·|x|^y.
pub(crate) fn pwr(x: f64, y: f64) -> f64 {
    if x < 0.0 { -(-x).powf(y) } else { x.powf(y) }
}
