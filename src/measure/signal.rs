//! Signals: the expressions of a measurement (`v(out)`, `vdb(out)`, `v(a)-v(b)`,
//! `V(out)*I(vout)`) evaluated point by point over a plot, in complex arithmetic so
//! that `.ac` data keeps its phase until a vector function takes it.
//!
//! - `v(a)`, `v(a,b)`, `i(src)` name the plot's vectors (`v(a,b)` is `v(a) − v(b)` when
//!   the plot has no such vector; node `0` is ground); a bare name inside a vector
//!   function (`vdb(out)`) is a node.
//! - `vdb`/`db` = 20·log10|z|, `vm`/`mag` = |z|, `vp`/`ph`/`phase` = arg z in
//!   **radians** (as ngspice's `.meas`), `vr`/`real`, `vi`/`imag`; `par(x)` = x.
//! - A complex value that reaches a measurement without one of those functions is
//!   taken by its real part (ngspice: "a bare v() in .meas ac is the real part").
//! - Other names are, in order: a measurement result or a parameter, the scale
//!   (`time`, `frequency`, or the scale's own name), a vector of that exact name.
//! - The built-in functions (`sin`, `exp`, ...) take real arguments; given a complex
//!   one they are an error that says which vector function to apply first.

use crate::expr::{BinaryOp, Builtin, Expr, UnaryOp};
use crate::output::{Plot, Values};
use rustfft::num_complex::Complex64;

/// Where a measurement's expressions find the names that are not vectors.
pub(crate) trait Names {
    /// A scalar by name: a measurement's result or a parameter. `Some(Err(why))` for a
    /// measurement that failed.
    fn scalar(&self, name: &str) -> Option<Result<f64, String>>;
    /// A complex scalar by name, asked before [`Names::scalar`] (`.control` vectors of one
    /// point); `None` by default.
    fn complex(&self, name: &str) -> Option<Complex64> {
        let _ = name;
        None
    }
}

/// The value of `e` on `plot`, complex: one value (`false`) or one per scale point
/// (`true`).
pub(crate) fn eval_complex(
    e: &Expr,
    plot: &Plot,
    names: &dyn Names,
) -> Result<(Vec<Complex64>, bool), String> {
    Ok(match eval(e, plot, names, 0)? {
        Sig::Const(c) => (vec![c], false),
        Sig::Points(v) => (v, true),
    })
}

/// A signal: one value, or one per scale point.
#[derive(Debug, Clone)]
enum Sig {
    Const(Complex64),
    Points(Vec<Complex64>),
}

impl Sig {
    fn at(&self, i: usize) -> Complex64 {
        match self {
            Sig::Const(c) => *c,
            Sig::Points(v) => v[i],
        }
    }

    fn map(self, f: impl Fn(Complex64) -> Complex64) -> Sig {
        match self {
            Sig::Const(c) => Sig::Const(f(c)),
            Sig::Points(v) => Sig::Points(v.into_iter().map(f).collect()),
        }
    }

    fn is_real(&self) -> bool {
        match self {
            Sig::Const(c) => c.im == 0.0,
            Sig::Points(v) => v.iter().all(|z| z.im == 0.0),
        }
    }
}

fn zip(a: Sig, b: Sig, f: impl Fn(Complex64, Complex64) -> Complex64) -> Sig {
    match (a, b) {
        (Sig::Const(x), Sig::Const(y)) => Sig::Const(f(x, y)),
        (a, b) => {
            let n = match (&a, &b) {
                (Sig::Points(v), _) | (_, Sig::Points(v)) => v.len(),
                _ => unreachable!(),
            };
            Sig::Points((0..n).map(|i| f(a.at(i), b.at(i))).collect())
        }
    }
}

fn real(x: f64) -> Complex64 {
    Complex64::new(x, 0.0)
}

/// The real values of `e` at every point of `plot` (length = the scale's).
pub(crate) fn eval_real(e: &Expr, plot: &Plot, names: &dyn Names) -> Result<Vec<f64>, String> {
    let n = plot.scale.len();
    Ok(match eval(e, plot, names, 0)? {
        Sig::Const(c) => vec![c.re; n],
        Sig::Points(v) => v.into_iter().map(|z| z.re).collect(),
    })
}

/// True when `e` refers to a vector of the plot (anything but scalars).
pub(crate) fn uses_vectors(e: &Expr, plot: &Plot, names: &dyn Names) -> bool {
    let mut found = false;
    e.visit(&mut |x| match x {
        Expr::Voltage(..) | Expr::Current(_) => found = true,
        Expr::Call(f, _) if vector_function(f).is_some() => found = true,
        Expr::Ident(n) if names.scalar(n).is_none() && ident_vector(n, plot).is_some() => {
            found = true
        }
        _ => {}
    });
    found
}

#[derive(Clone, Copy)]
enum VecFn {
    Db,
    Mag,
    Phase,
    Re,
    Im,
    Par,
}

fn vector_function(name: &str) -> Option<VecFn> {
    Some(match name {
        "vdb" | "db" => VecFn::Db,
        "vm" | "mag" => VecFn::Mag,
        "vp" | "ph" | "phase" => VecFn::Phase,
        "vr" | "real" => VecFn::Re,
        "vi" | "imag" => VecFn::Im,
        "par" => VecFn::Par,
        _ => return None,
    })
}

fn values(v: &Values) -> Sig {
    match v {
        Values::Real(r) => Sig::Points(r.iter().map(|&x| real(x)).collect()),
        Values::Complex(c) => Sig::Points(c.clone()),
    }
}

fn is_ground(n: &str) -> bool {
    n == "0" || n.eq_ignore_ascii_case("gnd")
}

/// `v(a)` (or, with `b`, `v(a,b)`).
fn voltage(plot: &Plot, a: &str, b: Option<&str>) -> Result<Sig, String> {
    let one = |n: &str| -> Result<Sig, String> {
        if is_ground(n) {
            return Ok(Sig::Const(real(0.0)));
        }
        match plot.vector(&format!("v({n})")).or_else(|| plot.vector(n)) {
            Some(v) => Ok(values(&v.values)),
            None => Err(format!("no vector v({n}) in the {}", describe(plot))),
        }
    };
    match b {
        None => one(a),
        Some(b) => match plot.vector(&format!("v({a},{b})")) {
            Some(v) => Ok(values(&v.values)),
            None => Ok(zip(one(a)?, one(b)?, |x, y| x - y)),
        },
    }
}

fn current(plot: &Plot, s: &str) -> Result<Sig, String> {
    match plot
        .vector(&format!("i({s})"))
        .or_else(|| plot.vector(&format!("{s}#branch")))
    {
        Some(v) => Ok(values(&v.values)),
        None => Err(format!("no vector i({s}) in the {}", describe(plot))),
    }
}

fn describe(plot: &Plot) -> String {
    let names: Vec<&str> = plot.vectors.iter().map(|v| v.name.as_str()).collect();
    const SHOWN: usize = 8;
    let list = if names.len() > SHOWN {
        format!(
            "{}, ... ({} in all)",
            names[..SHOWN].join(", "),
            names.len()
        )
    } else {
        names.join(", ")
    };
    format!("{} (vectors: {list})", plot.name.to_lowercase())
}

fn ident_vector(n: &str, plot: &Plot) -> Option<Sig> {
    let scale = n.eq_ignore_ascii_case(&plot.scale_name)
        || (n == "time" && plot.kind == crate::output::PlotKind::Tran)
        || (matches!(n, "frequency" | "freq") && plot.kind == crate::output::PlotKind::Ac);
    if scale {
        return Some(Sig::Points(plot.scale.iter().map(|&x| real(x)).collect()));
    }
    plot.vector(n).map(|v| values(&v.values))
}

fn eval(e: &Expr, plot: &Plot, names: &dyn Names, depth: usize) -> Result<Sig, String> {
    if depth > 400 {
        return Err("expression nested too deeply".into());
    }
    let d = depth + 1;
    Ok(match e {
        Expr::Number(v) => Sig::Const(real(*v)),
        Expr::Ident(n) if names.complex(n).is_some() => {
            Sig::Const(names.complex(n).unwrap_or_default())
        }
        Expr::Ident(n) => match names.scalar(n) {
            Some(Ok(v)) => Sig::Const(real(v)),
            Some(Err(why)) => return Err(why),
            None => match ident_vector(n, plot) {
                Some(s) => s,
                None if n == "pi" => Sig::Const(real(std::f64::consts::PI)),
                None => {
                    return Err(format!(
                        "'{n}' is neither a measurement, a parameter nor a vector of the {}",
                        describe(plot)
                    ));
                }
            },
        },
        Expr::Voltage(a, b) => voltage(plot, a, b.as_deref())?,
        Expr::Current(s) => current(plot, s)?,
        Expr::Unary(op, a) => {
            let a = eval(a, plot, names, d)?;
            match op {
                UnaryOp::Neg => a.map(|z| -z),
                UnaryOp::Plus => a,
                UnaryOp::Not => {
                    need_real(&a, "!")?;
                    a.map(|z| real(op.apply(z.re)))
                }
            }
        }
        Expr::Binary(op, a, b) => {
            let (a, b) = (eval(a, plot, names, d)?, eval(b, plot, names, d)?);
            match op {
                BinaryOp::Add => zip(a, b, |x, y| x + y),
                BinaryOp::Sub => zip(a, b, |x, y| x - y),
                BinaryOp::Mul => zip(a, b, |x, y| x * y),
                BinaryOp::Div => zip(a, b, |x, y| x / y),
                BinaryOp::Pow if a.is_real() && b.is_real() => {
                    zip(a, b, |x, y| real(op.apply(x.re, y.re)))
                }
                BinaryOp::Pow => zip(a, b, |x, y| x.powc(y)),
                _ => {
                    need_real(&a, op_name(*op))?;
                    need_real(&b, op_name(*op))?;
                    zip(a, b, |x, y| real(op.apply(x.re, y.re)))
                }
            }
        }
        Expr::Ternary(c, a, b) => {
            let c = eval(c, plot, names, d)?;
            need_real(&c, "?:")?;
            let (a, b) = (eval(a, plot, names, d)?, eval(b, plot, names, d)?);
            match c {
                Sig::Const(c) => {
                    if c.re != 0.0 {
                        a
                    } else {
                        b
                    }
                }
                Sig::Points(cv) => Sig::Points(
                    (0..cv.len())
                        .map(|i| if cv[i].re != 0.0 { a.at(i) } else { b.at(i) })
                        .collect(),
                ),
            }
        }
        Expr::Call(f, args) => {
            if let Some(vf) = vector_function(f) {
                let arg = match args.as_slice() {
                    [Expr::Ident(a)]
                        if names.scalar(a).is_none()
                            && names.complex(a).is_none()
                            && ident_vector(a, plot).is_none() =>
                    {
                        voltage(plot, a, None)?
                    }
                    [Expr::Ident(a), Expr::Ident(b)] => voltage(plot, a, Some(b))?,
                    [x] => eval(x, plot, names, d)?,
                    _ => {
                        return Err(format!(
                            "{f}() takes one vector, got {} arguments",
                            args.len()
                        ));
                    }
                };
                return Ok(arg.map(|z| match vf {
                    VecFn::Db => real(20.0 * z.norm().log10()),
                    VecFn::Mag => real(z.norm()),
                    VecFn::Phase => real(z.arg()),
                    VecFn::Re => real(z.re),
                    VecFn::Im => real(z.im),
                    VecFn::Par => z,
                }));
            }
            let Some(b) = Builtin::from_name(f) else {
                return Err(format!("unknown function '{f}'"));
            };
            if let Err(e) = b.check_count(args.len()) {
                return Err(format!("function '{f}' {e}"));
            }
            let mut vals = Vec::with_capacity(args.len());
            for a in args {
                let s = eval(a, plot, names, d)?;
                if b == Builtin::Abs && !s.is_real() {
                    vals.push(s.map(|z| real(z.norm())));
                    continue;
                }
                need_real(&s, f)?;
                vals.push(s);
            }
            if b == Builtin::Abs {
                return Ok(vals
                    .pop()
                    .expect("abs takes one argument")
                    .map(|z| real(z.re.abs())));
            }
            let n = vals.iter().find_map(|s| match s {
                Sig::Points(v) => Some(v.len()),
                Sig::Const(_) => None,
            });
            let point = |i: usize| -> f64 {
                let a: Vec<f64> = vals.iter().map(|s| s.at(i).re).collect();
                b.value(&a)
            };
            match n {
                None => Sig::Const(real(point(0))),
                Some(n) => Sig::Points((0..n).map(|i| real(point(i))).collect()),
            }
        }
    })
}

fn op_name(op: BinaryOp) -> &'static str {
    match op {
        BinaryOp::Lt => "<",
        BinaryOp::Le => "<=",
        BinaryOp::Gt => ">",
        BinaryOp::Ge => ">=",
        BinaryOp::Eq => "==",
        BinaryOp::Ne => "!=",
        BinaryOp::And => "&&",
        BinaryOp::Or => "||",
        _ => "an operator",
    }
}

fn need_real(s: &Sig, what: &str) -> Result<(), String> {
    if s.is_real() {
        Ok(())
    } else {
        Err(format!(
            "'{what}' of a complex vector: take its vm(), vdb(), vp(), vr() or vi() first"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::PlotKind;

    struct NoNames;
    impl Names for NoNames {
        fn scalar(&self, name: &str) -> Option<Result<f64, String>> {
            (name == "k").then_some(Ok(2.0))
        }
    }

    fn parse(s: &str) -> Expr {
        let d = crate::netlist::parse_str(
            &format!("t\n.meas tran x FIND {s} AT=0\n"),
            "t.cir",
            &Default::default(),
        )
        .unwrap();
        match &d.body.directives[0] {
            crate::netlist::Directive::Meas(m) => match &m.kind {
                crate::netlist::MeasKind::Find { expr, .. } => expr.clone(),
                k => panic!("{k:?}"),
            },
            d => panic!("{d:?}"),
        }
    }

    #[test]
    fn ac_vector_functions_and_the_real_part_by_default() {
        // v(out) = 1 + i at 1 Hz, -2 at 2 Hz.
        let z = vec![Complex64::new(1.0, 1.0), Complex64::new(-2.0, 0.0)];
        let mut p = Plot::new("t", PlotKind::Ac, "frequency").with_complex("v(out)", "voltage", z);
        p.scale = vec![1.0, 2.0];
        let e = |s: &str| eval_real(&parse(s), &p, &NoNames).unwrap();
        let r2 = 2f64.sqrt();
        assert_eq!(e("vm(out)"), vec![r2, 2.0]);
        assert_eq!(e("mag(v(out))"), vec![r2, 2.0]);
        let db = e("vdb(out)");
        assert!(
            (db[0] - 20.0 * r2.log10()).abs() < 1e-12
                && (db[1] - 20.0 * 2f64.log10()).abs() < 1e-12
        );
        let ph = e("vp(out)");
        assert!((ph[0] - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        assert!((ph[1] - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(e("vi(out)"), vec![1.0, 0.0]);
        assert_eq!(e("v(out)"), vec![1.0, -2.0]);
        // Complex product before the real part: (1+i)² = 2i.
        assert_eq!(e("v(out)*v(out)"), vec![0.0, 4.0]);
        assert_eq!(e("k*frequency"), vec![2.0, 4.0]);
        assert_eq!(e("abs(v(out))"), vec![r2, 2.0]);
        let err = eval_real(&parse("sin(v(out))"), &p, &NoNames).unwrap_err();
        assert!(err.contains("take its vm()"), "{err}");
        let err = eval_real(&parse("v(nope)"), &p, &NoNames).unwrap_err();
        assert!(
            err.contains("no vector v(nope)") && err.contains("v(out)"),
            "{err}"
        );
    }

    #[test]
    fn differences_currents_and_ground() {
        let mut p = Plot::new("t", PlotKind::Tran, "time")
            .with_real("v(a)", "voltage", vec![3.0, 4.0])
            .with_real("v(b)", "voltage", vec![1.0, 1.5])
            .with_real("v1#branch", "current", vec![1e-3, 2e-3]);
        p.scale = vec![0.0, 1.0];
        let e = |s: &str| eval_real(&parse(s), &p, &NoNames).unwrap();
        assert_eq!(e("v(a,b)"), vec![2.0, 2.5]);
        assert_eq!(e("v(a,0)"), vec![3.0, 4.0]);
        assert_eq!(e("i(v1)*1k"), vec![1.0, 2.0]);
        assert_eq!(e("time+1"), vec![1.0, 2.0]);
        assert_eq!(e("max(v(a),3.5)"), vec![3.5, 4.0]);
        assert!(uses_vectors(&parse("v(a)+1"), &p, &NoNames));
        assert!(!uses_vectors(&parse("k*2"), &p, &NoNames));
    }
}
