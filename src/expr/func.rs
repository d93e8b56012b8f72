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
    /// `min(a, b)`; `min(a)` is `a`.
    Min,
    /// `max(a, b)`; `max(a)` is `a`.
    Max,
    /// `hypot(x, y)` = √(x² + y²).
    Hypot,
    /// `sqr(x)` = x².
    Sqr,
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
    /// `u2(x)`: ramp-limited step, 0 for x ≤ 0, x for 0 < x < 1, 1 for x ≥ 1 (as ngspice).
    U2,
    /// `uramp(x)` = max(x, 0).
    Uramp,
    /// `eq0(x)`: 1 if x = 0, else 0 (as ngspice).
    Eq0,
    /// `ne0(x)`: 1 if x ≠ 0, else 0.
    Ne0,
    /// `gt0(x)`: 1 if x > 0, else 0.
    Gt0,
    /// `lt0(x)`: 1 if x < 0, else 0.
    Lt0,
    /// `ge0(x)`: 1 if x ≥ 0, else 0.
    Ge0,
    /// `le0(x)`: 1 if x ≤ 0, else 0.
    Le0,
    /// `pwl(x, x1, y1, x2, y2, …)`: piecewise-linear in x through the points (x ascending),
    /// the end segments extended linearly beyond the first and last points (as ngspice).
    Pwl,
    /// `table(x, x1, y1, x2, y2, …)`: piecewise-linear in x through the points (x
    /// ascending), constant y1 below x1 and the last y above the last x (as LTspice).
    Table,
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
    /// `ddt(x)`: the time derivative of x, per s (0 in DC). Only in a B source.
    Ddt,
    /// `idt(x[, ic])` and `sdt(x[, ic])`: the time integral of x from t = 0, plus ic
    /// (ic, default 0, in DC). Only in a B source.
    Idt,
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
            "atan" | "arctan" => Atan,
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
            "hypot" => Hypot,
            "sqr" => Sqr,
            "u2" => U2,
            "eq0" => Eq0,
            "ne0" => Ne0,
            "gt0" => Gt0,
            "lt0" => Lt0,
            "ge0" => Ge0,
            "le0" => Le0,
            "pwl" => Pwl,
            "table" => Table,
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
            "ddt" => Ddt,
            "idt" | "sdt" => Idt,
            _ => return None,
        })
    }

    /// The accepted number of arguments, inclusive range.
    pub fn arity(self) -> (usize, usize) {
        use Builtin::*;
        match self {
            Atan2 | Hypot | Pow | Pwr | Aunif | Unif | Mc => (2, 2),
            Min | Max => (1, 2),
            Pwl | Table => (3, MAX_ARGS),
            Idt => (1, 2),
            Gauss => (2, 3),
            Limit | If | Agauss => (3, 3),
            _ => (1, 1),
        }
    }

    /// Checks an argument count: the [`arity`](Self::arity), and for `pwl`/`table` an x
    /// followed by whole (x, y) pairs. The error says what is expected.
    pub fn check_count(self, got: usize) -> Result<(), String> {
        let (lo, hi) = self.arity();
        if matches!(self, Builtin::Pwl | Builtin::Table) {
            if got < lo || got > hi || got.is_multiple_of(2) {
                return Err(format!(
                    "takes x and then (x, y) pairs (an odd number of arguments, 3 to {hi}), got {got}"
                ));
            }
            return Ok(());
        }
        if got < lo || got > hi {
            let want = if lo == hi {
                lo.to_string()
            } else {
                format!("{lo} to {hi}")
            };
            return Err(format!("takes {want} argument(s), got {got}"));
        }
        Ok(())
    }

    /// True for `ddt` and `idt`, whose value depends on the past of a transient: they
    /// have no value in a parameter, only in a source evaluated along a simulation.
    pub fn is_stateful(self) -> bool {
        matches!(self, Builtin::Ddt | Builtin::Idt)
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
            Min | Max if a.len() == 1 => x,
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
            Hypot => x.hypot(y),
            Sqr => x * x,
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
            U2 => x.clamp(0.0, 1.0),
            Uramp => {
                if x > 0.0 {
                    x
                } else {
                    0.0
                }
            }
            Eq0 => indicator(x == 0.0),
            Ne0 => indicator(x != 0.0),
            Gt0 => indicator(x > 0.0),
            Lt0 => indicator(x < 0.0),
            Ge0 => indicator(x >= 0.0),
            Le0 => indicator(x <= 0.0),
            Pwl | Table => piecewise_linear(x, &a[1..], self == Table).0,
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
            Ddt | Idt => f64::NAN,
        }
    }

    /// The value and the partial derivatives with respect to each argument (`d[k]` for
    /// argument k; `d` has at least `a.len()` entries; entries beyond are left 0).
    pub fn value_and_partials(self, a: &[f64], d: &mut [f64]) -> f64 {
        d.fill(0.0);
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
                if r2 > 0.0 {
                    d[0] = y / r2;
                    d[1] = -x / r2;
                }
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
            Min | Max if a.len() == 1 => d[0] = 1.0,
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
            Hypot => {
                if v > 0.0 {
                    d[0] = x / v;
                    d[1] = y / v;
                }
            }
            Sqr => d[0] = 2.0 * x,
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
            Floor | Ceil | Int | Nint | Sgn | U | Eq0 | Ne0 | Gt0 | Lt0 | Ge0 | Le0 => {}
            U2 => {
                if x > 0.0 && x < 1.0 {
                    d[0] = 1.0
                }
            }
            Pwl | Table => {
                let (_, seg) = piecewise_linear(x, &a[1..], self == Table);
                if let Some((k, w, slope)) = seg {
                    // y = (1 − w)·y_k + w·y_{k+1}, w = (x − x_k)/(x_{k+1} − x_k).
                    d[0] = slope;
                    let (xk, xk1) = (a[1 + 2 * k], a[1 + 2 * (k + 1)]);
                    let h = xk1 - xk;
                    d[2 + 2 * k] = 1.0 - w;
                    d[2 + 2 * (k + 1)] = w;
                    // ∂y/∂x_k and ∂y/∂x_{k+1} through w.
                    d[1 + 2 * k] = slope * (x - xk1) / h;
                    d[1 + 2 * (k + 1)] = -slope * (x - xk) / h;
                } else if let Some(j) = clamped_point(x, &a[1..]) {
                    d[2 + 2 * j] = 1.0;
                }
            }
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
            Ddt | Idt => {}
        }
        v
    }
}

/// The largest argument count a call may have (`pwl`/`table` with 127 points).
pub const MAX_ARGS: usize = 255;

fn indicator(c: bool) -> f64 {
    if c { 1.0 } else { 0.0 }
}

/// Piecewise-linear interpolation in `pts` = x1, y1, x2, y2, … (x ascending). Returns the
/// value and, where it lies on a segment (inside or, without `clamp`, extended), that
/// segment's index k, the weight w of point k+1 and the slope. With `clamp`, x outside
/// [x1, xn] gives the end value and no segment. A single point is a constant.
fn piecewise_linear(x: f64, pts: &[f64], clamp: bool) -> (f64, Option<(usize, f64, f64)>) {
    let n = pts.len() / 2;
    let px = |k: usize| pts[2 * k];
    let py = |k: usize| pts[2 * k + 1];
    if n == 0 || x.is_nan() {
        return (f64::NAN, None);
    }
    if n == 1 {
        return (py(0), None);
    }
    if clamp {
        if x <= px(0) {
            return (py(0), None);
        }
        if x >= px(n - 1) {
            return (py(n - 1), None);
        }
    }
    // The segment: the first k with x < x_{k+1}, else the last one.
    let mut k = 0;
    while k + 2 < n && x >= px(k + 1) {
        k += 1;
    }
    let h = px(k + 1) - px(k);
    if h == 0.0 {
        // A vertical step: the value after it.
        return (py(k + 1), None);
    }
    let w = (x - px(k)) / h;
    let slope = (py(k + 1) - py(k)) / h;
    ((1.0 - w) * py(k) + w * py(k + 1), Some((k, w, slope)))
}

/// The point whose y a clamped `table` returns at `x` (None inside the table).
fn clamped_point(x: f64, pts: &[f64]) -> Option<usize> {
    let n = pts.len() / 2;
    if n == 0 {
        return None;
    }
    if n == 1 || x <= pts[0] {
        Some(0)
    } else if x >= pts[2 * (n - 1)] {
        Some(n - 1)
    } else {
        None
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every partial of `b` at `a` against a central difference (step 1e-6, so the
    /// difference is exact to about 1e-9 for these piecewise-smooth functions away from
    /// their corners).
    fn check_partials(b: Builtin, a: &[f64]) {
        let mut d = vec![0.0; a.len()];
        let v = b.value_and_partials(a, &mut d);
        assert_eq!(v, b.value(a));
        for k in 0..a.len() {
            let h = 1e-6;
            let (mut up, mut dn) = (a.to_vec(), a.to_vec());
            up[k] += h;
            dn[k] -= h;
            let fd = (b.value(&up) - b.value(&dn)) / (2.0 * h);
            assert!(
                (fd - d[k]).abs() < 1e-7,
                "{b:?}{a:?} ∂{k}: {} vs {fd}",
                d[k]
            );
        }
    }

    #[test]
    fn pwl_and_table_interpolate_extend_and_clamp() {
        let pts = [0.0, 0.0, 1.0, 10.0, 2.0, 0.0];
        let at = |b: Builtin, x: f64| b.value(&[&[x][..], &pts[..]].concat());
        assert_eq!(at(Builtin::Pwl, 0.5), 5.0);
        assert_eq!(at(Builtin::Pwl, 1.5), 5.0);
        assert_eq!(at(Builtin::Pwl, -3.0), -30.0);
        assert_eq!(at(Builtin::Pwl, 3.0), -10.0);
        assert_eq!(at(Builtin::Table, -3.0), 0.0);
        assert_eq!(at(Builtin::Table, 3.0), 0.0);
        assert_eq!(at(Builtin::Table, 0.25), 2.5);
        for x in [-0.7, 0.3, 1.4, 2.6] {
            check_partials(Builtin::Pwl, &[&[x][..], &pts[..]].concat());
            check_partials(Builtin::Table, &[&[x][..], &pts[..]].concat());
        }
    }

    #[test]
    fn steps_and_comparisons_with_zero() {
        use Builtin::*;
        assert_eq!(
            [-1.0, 0.0, 0.5, 2.0].map(|x| U2.value(&[x])),
            [0.0, 0.0, 0.5, 1.0]
        );
        for (b, want) in [
            (Eq0, [0.0, 1.0, 0.0]),
            (Ne0, [1.0, 0.0, 1.0]),
            (Gt0, [0.0, 0.0, 1.0]),
            (Lt0, [1.0, 0.0, 0.0]),
            (Ge0, [0.0, 1.0, 1.0]),
            (Le0, [1.0, 1.0, 0.0]),
        ] {
            assert_eq!([-1.0, 0.0, 1.0].map(|x| b.value(&[x])), want, "{b:?}");
        }
        assert_eq!(Min.value(&[3.0]), 3.0);
        assert_eq!(Max.value(&[3.0]), 3.0);
        check_partials(Hypot, &[0.5, -1.0]);
        check_partials(Sqr, &[-1.5]);
        check_partials(U2, &[0.4]);
        // atan2 at the origin: a finite (zero) gradient, not NaN.
        let mut d = [1.0; 2];
        assert_eq!(Atan2.value_and_partials(&[0.0, 0.0], &mut d), 0.0);
        assert_eq!(d, [0.0, 0.0]);
    }

    #[test]
    fn argument_counts() {
        assert!(Builtin::Pwl.check_count(5).is_ok());
        assert!(Builtin::Pwl.check_count(4).is_err());
        assert!(Builtin::Table.check_count(1).is_err());
        assert!(Builtin::Idt.check_count(2).is_ok());
        assert!(Builtin::Ddt.check_count(2).is_err());
        assert!(Builtin::Min.check_count(3).is_err());
    }
}
