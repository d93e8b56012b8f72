//! Expressions: precedence, every built-in function's value, evaluation errors,
//! substitution and renaming, printing, and compiled programs whose gradients are checked
//! against central finite differences at many pseudo-random points.

use resona::expr::*;
use std::collections::HashMap;
use std::f64::consts::PI;

fn ev(s: &str) -> f64 {
    parse_expr(s)
        .unwrap_or_else(|e| panic!("{s}: {e}"))
        .eval(&EmptyEnv)
        .unwrap_or_else(|e| panic!("{s}: {e}"))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    a == b || (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Precedence and associativity (loosest first: ?:, ||, &&, == !=, < <= > >=, + -, * /,
/// unary, ^ / **).
#[test]
fn precedence() {
    let cases = [
        ("1 + 2 * 3", 7.0),
        ("2 * 3 ^ 2", 18.0),
        ("-2^2", -4.0),
        ("-2**2", -4.0),
        ("(-2)^2", 4.0),
        ("2^3^2", 512.0),
        ("2^-2", 0.25),
        ("10 - 4 - 3", 3.0),
        ("12 / 3 / 2", 2.0),
        ("1 + 2 < 4", 1.0),
        ("3 > 2 == 1", 1.0),
        ("1 == 1 && 2 > 3", 0.0),
        ("0 && 1 || 1", 1.0),
        ("1 || 0 && 0", 1.0),
        ("1 ? 2 : 3", 2.0),
        ("0 ? 2 : 1 ? 4 : 5", 4.0),
        ("1 > 2 ? 10 : 20 + 1", 21.0),
        ("!1 + 1", 1.0),
        ("-(3)", -3.0),
        ("+3", 3.0),
        ("2k * 1m", 2.0),
        ("1meg / 1m", 1e9),
        ("{1 + 1} * 3", 6.0),
        ("5 != 4", 1.0),
        ("5 <= 5", 1.0),
        ("5 >= 6", 0.0),
    ];
    for (s, v) in cases {
        assert!(close(ev(s), v, 1e-12), "{s} = {} (want {v})", ev(s));
    }
}

/// Every built-in function at representative points (ngspice semantics: log/ln natural,
/// nint ties to even, u(0) = 0.5, pwr = sgn(x)|x|^y, negative base with integer exponent
/// is the true power, with a non-integer one |x|^y).
#[test]
fn function_values() {
    let cases: &[(&str, f64)] = &[
        ("sin(pi/2)", 1.0),
        ("cos(pi)", -1.0),
        ("tan(pi/4)", 1.0),
        ("asin(1)", PI / 2.0),
        ("acos(1)", 0.0),
        ("atan(1)", PI / 4.0),
        ("atan2(1, -1)", 3.0 * PI / 4.0),
        ("sinh(1)", 1f64.sinh()),
        ("cosh(1)", 1f64.cosh()),
        ("tanh(1)", 1f64.tanh()),
        ("asinh(1)", 1f64.asinh()),
        ("acosh(2)", 2f64.acosh()),
        ("atanh(0.5)", 0.5f64.atanh()),
        ("exp(1)", std::f64::consts::E),
        ("log(100)", 100f64.ln()),
        ("ln(100)", 100f64.ln()),
        ("log10(1000)", 3.0),
        ("sqrt(16)", 4.0),
        ("abs(-3)", 3.0),
        ("min(2, -1)", -1.0),
        ("max(2, -1)", 2.0),
        ("pow(2, 10)", 1024.0),
        ("pow(-2, 3)", -8.0),
        ("(-4)^0.5", 2.0),
        ("pwr(-4, 0.5)", -2.0),
        ("pwr(4, 0.5)", 2.0),
        ("floor(-1.5)", -2.0),
        ("ceil(-1.5)", -1.0),
        ("int(-1.7)", -1.0),
        ("nint(2.5)", 2.0),
        ("nint(3.5)", 4.0),
        ("nint(-1.2)", -1.0),
        ("sgn(-2)", -1.0),
        ("sign(0)", 0.0),
        ("sgn(3)", 1.0),
        ("u(-1)", 0.0),
        ("u(0)", 0.5),
        ("u(2)", 1.0),
        ("uramp(-2)", 0.0),
        ("uramp(2)", 2.0),
        ("limit(5, 0, 3)", 3.0),
        ("limit(-5, 0, 3)", 0.0),
        ("limit(1, 0, 3)", 1.0),
        ("if(1, 2, 3)", 2.0),
        ("if(0, 2, 3)", 3.0),
        ("agauss(1k, 100, 3)", 1000.0),
        ("aunif(5, 1)", 5.0),
        ("gauss(10, 0.1, 3)", 10.0),
        ("gauss(10, 0.1)", 10.0),
        ("unif(7, 0.2)", 7.0),
        ("mc(3, 0.1)", 3.0),
    ];
    for &(s, v) in cases {
        assert!(close(ev(s), v, 1e-12), "{s} = {} (want {v})", ev(s));
    }
}

struct TestEnv {
    params: HashMap<&'static str, f64>,
}

impl Env for TestEnv {
    fn param(&self, name: &str) -> Option<f64> {
        self.params.get(name).copied()
    }
    fn voltage(&self, a: &str, b: Option<&str>) -> Option<f64> {
        let v = |n: &str| match n {
            "a" => Some(2.0),
            "b" => Some(0.5),
            "0" => Some(0.0),
            _ => None,
        };
        Some(v(a)? - b.map_or(Some(0.0), v)?)
    }
    fn current(&self, src: &str) -> Option<f64> {
        (src == "vs").then_some(1e-3)
    }
    fn call(&self, name: &str, args: &[f64]) -> Option<f64> {
        match name {
            "agauss" => Some(args[0] + args[1]), // a deterministic "worst case"
            "twice" => Some(2.0 * args[0]),
            _ => None,
        }
    }
}

fn env() -> TestEnv {
    TestEnv {
        params: HashMap::from([("r", 1e3), ("time", 1e-3), ("temp", 27.0)]),
    }
}

/// The environment supplies params, V(), I(), user functions and tolerance overrides;
/// the failures name what is missing.
#[test]
fn environment_and_errors() {
    let e = env();
    let p = |s: &str| parse_expr_with(s, &|n| (n == "twice").then_some(1)).unwrap();
    assert_eq!(
        p("V(A) * r + V(a, B) + I(VS) * 1k + time + temp")
            .eval(&e)
            .unwrap(),
        2000.0 + 1.5 + 1.0 + 1e-3 + 27.0
    );
    assert_eq!(p("agauss(10, 1, 3)").eval(&e).unwrap(), 11.0);
    assert_eq!(p("twice(r)").eval(&e).unwrap(), 2e3);
    assert_eq!(p("pi").eval(&e).unwrap(), PI);
    assert_eq!(
        p("missing + 1").eval(&e),
        Err(EvalError::UndefinedParam("missing".into()))
    );
    assert_eq!(
        p("v(zz)").eval(&e),
        Err(EvalError::UnknownVoltage("zz".into()))
    );
    assert_eq!(
        p("i(vx)").eval(&e),
        Err(EvalError::UnknownCurrent("vx".into()))
    );
    assert_eq!(
        p("twice(1)").eval(&EmptyEnv),
        Err(EvalError::UnknownFunction("twice".into()))
    );
    assert!(matches!(p("0/0").eval(&e), Err(EvalError::NotANumber(_))));
    assert!(matches!(
        p("sqrt(-1)").eval(&e),
        Err(EvalError::NotANumber(_))
    ));
    assert_eq!(p("1/0").eval(&e), Ok(f64::INFINITY));
    // Laziness: the branch not taken is not evaluated.
    assert_eq!(p("1 ? 2 : missing").eval(&e), Ok(2.0));
    assert_eq!(p("if(0, missing, 3)").eval(&e), Ok(3.0));
    assert_eq!(p("0 && missing").eval(&e), Ok(0.0));
    assert_eq!(
        EvalError::UndefinedParam("rx".into()).to_string(),
        "undefined parameter 'rx'"
    );
}

/// Parse errors carry byte offsets; unknown functions and bad arity are rejected.
#[test]
fn parse_errors() {
    let cases = [
        ("1 +", 3, "unexpected end of expression"),
        ("foo(1)", 0, "unknown function 'foo'"),
        (
            "2 * sin(1, 2)",
            4,
            "function 'sin' takes 1 argument(s), got 2",
        ),
        ("(1 + 2", 6, "expected ')'"),
        ("1 ? 2", 5, "expected ':'"),
        ("3 $ 4", 2, "unexpected character '$'"),
        ("1e+ 2", 0, "malformed number"),
        ("", 0, "empty expression"),
        ("v()", 2, "bad name in v(...)"),
        ("v(a,b,c)", 2, "v(...) takes at most 2 name(s)"),
        ("1 2", 2, "unexpected number 2"),
    ];
    for (s, off, msg) in cases {
        let e = parse_expr(s).unwrap_err();
        assert_eq!(e.offset, off, "{s}: {e}");
        assert!(e.message.starts_with(msg), "{s}: {}", e.message);
    }
}

/// substitute folds known parameters and constants, keeps V/I/unknowns and tolerance
/// calls; map_names renames nodes and sources; idents lists free identifiers once.
#[test]
fn substitute_map_idents() {
    let e = parse_expr("r * 2 + v(out) * k + sqrt(4) + agauss(1, 0.1, 3) + time").unwrap();
    let known = |n: &str| (n == "r").then_some(5.0);
    let s = e.substitute(&known);
    assert_eq!(
        s.to_string(),
        "((((10.0 + (v(out) * k)) + 2.0) + agauss(1.0, 0.1, 3.0)) + time)"
    );
    assert_eq!(e.idents(), ["r", "k", "time"]);
    assert_eq!(
        parse_expr("r + r * pi").unwrap().substitute(&known),
        Expr::Number(5.0 + 5.0 * PI)
    );
    assert_eq!(
        parse_expr("0 ? x : 3").unwrap().substitute(&known),
        Expr::Number(3.0)
    );
    let m = parse_expr("v(a, b) + i(vin) + q")
        .unwrap()
        .map_names(&|n| format!("x1.{n}"), &|s| format!("v.x1.{s}"));
    assert_eq!(m.to_string(), "((v(x1.a,x1.b) + i(v.x1.vin)) + q)");
    assert!(m.has_probes());
    assert!(!parse_expr("1 + q").unwrap().has_probes());
}

/// Display prints a form that parses back to the same tree.
#[test]
fn display_round_trip() {
    for s in [
        "-2^2 + 3*(4 - v(a,b)) / i(vx)",
        "a ? b : c ? d : -e",
        "!(x <= 1) && y != 2 || z == 3",
        "limit(v(a), -1e-3, 2.5e6) ** 2",
        "1e300 * 1e-300 - 0.1",
    ] {
        let e = parse_expr(s).unwrap();
        let again = parse_expr(&e.to_string()).unwrap();
        assert_eq!(e, again, "{s} -> {e}");
    }
}

/// A small deterministic generator (xorshift64*), so the test needs no extra crates.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// An interval `(lo, hi)` for one input.
type Domain = (f64, f64);

fn slot(e: &Expr) -> Option<usize> {
    match e {
        Expr::Voltage(a, None) if a == "x" => Some(0),
        Expr::Voltage(a, None) if a == "y" => Some(1),
        Expr::Current(s) if s == "vz" => Some(2),
        Expr::Ident(n) if n == "time" => Some(3),
        _ => None,
    }
}

struct Inputs<'a>(&'a [f64; 4]);
impl Env for Inputs<'_> {
    fn param(&self, n: &str) -> Option<f64> {
        (n == "time").then_some(self.0[3])
    }
    fn voltage(&self, a: &str, _: Option<&str>) -> Option<f64> {
        match a {
            "x" => Some(self.0[0]),
            "y" => Some(self.0[1]),
            _ => None,
        }
    }
    fn current(&self, s: &str) -> Option<f64> {
        (s == "vz").then_some(self.0[2])
    }
}

/// Compiled values equal tree evaluation, and gradients match central finite differences,
/// for every function and operator over many pseudo-random points inside each one's smooth
/// domain (x = v(x), y = v(y), z = i(vz), t = time).
#[test]
fn program_gradients_match_finite_differences() {
    // (expression, domain of x, domain of y); z in [-2, 2], t in [0, 1].
    let cases: &[(&str, Domain, Domain)] = &[
        ("v(x) + v(y) - i(vz) * time", (-3.0, 3.0), (-3.0, 3.0)),
        ("v(x) * v(y) / (1 + time)", (-3.0, 3.0), (-3.0, 3.0)),
        ("v(x) / v(y)", (-3.0, 3.0), (0.5, 3.0)),
        ("-v(x)^3 + +v(y)", (-2.0, 2.0), (-2.0, 2.0)),
        ("v(x) ** v(y)", (0.2, 3.0), (-2.0, 2.0)),
        ("v(x) ^ 2", (-3.0, -0.1), (0.0, 1.0)),
        ("v(x) ^ 1.5", (-3.0, -0.1), (0.0, 1.0)),
        ("pow(v(x), v(y))", (0.2, 3.0), (-2.0, 2.0)),
        ("pwr(v(x), v(y))", (-3.0, -0.2), (0.5, 2.0)),
        ("pwr(v(x), v(y))", (0.2, 3.0), (0.5, 2.0)),
        ("sin(v(x) * time) + cos(v(y))", (-3.0, 3.0), (-3.0, 3.0)),
        ("tan(v(x))", (-1.2, 1.2), (0.0, 1.0)),
        ("asin(v(x)) + acos(v(y))", (-0.9, 0.9), (-0.9, 0.9)),
        ("atan(v(x)) * atan2(v(y), v(x))", (0.2, 2.0), (-2.0, 2.0)),
        ("atan2(v(x), v(y))", (-2.0, 2.0), (-2.0, -0.2)),
        (
            "sinh(v(x)) + cosh(v(y)) + tanh(i(vz))",
            (-2.0, 2.0),
            (-2.0, 2.0),
        ),
        (
            "asinh(v(x)) + acosh(v(y)) + atanh(i(vz) / 3)",
            (-2.0, 2.0),
            (1.1, 3.0),
        ),
        (
            "exp(v(x)) * ln(v(y)) + log(v(y)) - log10(v(y))",
            (-2.0, 2.0),
            (0.1, 3.0),
        ),
        ("sqrt(v(x)) * abs(v(y))", (0.1, 3.0), (0.1, 3.0)),
        ("abs(v(y))", (0.0, 1.0), (-3.0, -0.1)),
        (
            "min(v(x), v(y)) + max(v(x), v(y)) * 2",
            (-3.0, -1.0),
            (1.0, 3.0),
        ),
        (
            "min(v(x), v(y)) + max(v(x), v(y)) * 2",
            (1.0, 3.0),
            (-3.0, -1.0),
        ),
        (
            "floor(v(x)) + ceil(v(x)) + int(v(x)) + nint(v(x)) + sgn(v(x)) + u(v(x)) + v(y)",
            (0.1, 0.4),
            (-1.0, 1.0),
        ),
        ("uramp(v(x)) + uramp(v(y))", (0.1, 3.0), (-3.0, -0.1)),
        ("limit(v(x), -1, 1) * v(y)", (-0.9, 0.9), (-2.0, 2.0)),
        ("limit(v(x), v(y), 2)", (-3.0, -2.5), (-2.0, 1.0)),
        ("limit(v(x), -1, v(y))", (2.5, 3.0), (-0.5, 2.0)),
        ("if(v(x) > 0, v(y) * v(x), -v(y))", (0.1, 3.0), (-2.0, 2.0)),
        (
            "if(v(x) > 0, v(y) * v(x), -v(y))",
            (-3.0, -0.1),
            (-2.0, 2.0),
        ),
        ("v(x) > v(y) ? v(x)^2 : v(y) * 3", (1.0, 2.0), (-2.0, 0.5)),
        ("v(x) > v(y) ? v(x)^2 : v(y) * 3", (-2.0, 0.5), (1.0, 2.0)),
        (
            "(v(x) < 1) + (v(x) <= 1) + (v(x) >= 1) + (v(x) == 1) + (v(x) != 1) + !v(x) + (v(x) && v(y)) + (v(x) || 0) + v(y)",
            (-3.0, 3.0),
            (-3.0, 3.0),
        ),
        (
            "agauss(v(x), 1, 3) + gauss(v(y), 0.1) + aunif(v(x), 1) + unif(v(y), 1) + mc(v(x), 1)",
            (-3.0, 3.0),
            (-3.0, 3.0),
        ),
        ("pi * v(x) + 2k * v(y) * time", (-3.0, 3.0), (-3.0, 3.0)),
        (
            "exp(-(v(x) - 1)^2 / (2 * 0.3^2)) * tanh(v(y) * 10)",
            (-1.0, 3.0),
            (-0.3, 0.3),
        ),
    ];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut scratch = Scratch::new();
    for &(src, (xl, xh), (yl, yh)) in cases {
        let e = parse_expr(src).unwrap();
        let p = Program::compile(&e, &slot).unwrap_or_else(|err| panic!("{src}: {err}"));
        let n = p.n_inputs();
        for _ in 0..200 {
            let mut x = [
                rng.range(xl, xh),
                rng.range(yl, yh),
                rng.range(-2.0, 2.0),
                rng.range(0.0, 1.0),
            ];
            let mut g = [0.0; 4];
            let v = p.eval(&x[..n], &mut g[..n], &mut scratch);
            let tree = e.eval(&Inputs(&x)).unwrap();
            assert!(
                close(v, tree, 1e-12),
                "{src} at {x:?}: program {v}, tree {tree}"
            );
            for k in 0..n {
                let h = 1e-6 * x[k].abs().max(1.0);
                let x0 = x[k];
                x[k] = x0 + h;
                let fp = e.eval(&Inputs(&x)).unwrap();
                x[k] = x0 - h;
                let fm = e.eval(&Inputs(&x)).unwrap();
                x[k] = x0;
                let fd = (fp - fm) / (2.0 * h);
                assert!(
                    close(g[k], fd, 1e-5),
                    "{src} at {x:?}: d/dx{k} = {} but finite difference {fd}",
                    g[k]
                );
            }
        }
    }
}

/// SPICE subgradients at the kinks: d|x|/dx = sgn(x) (0 at 0), steps 0, uramp 1 above 0.
#[test]
fn program_subgradients() {
    let e = parse_expr("abs(v(x)) + 10 * uramp(v(x)) + 100 * floor(v(x)) + u(v(x))").unwrap();
    let p = Program::compile(&e, &slot).unwrap();
    let mut s = Scratch::new();
    let mut g = [0.0];
    p.eval(&[0.0], &mut g, &mut s);
    assert_eq!(g[0], 0.0);
    p.eval(&[-1.0], &mut g, &mut s);
    assert_eq!(g[0], -1.0);
    p.eval(&[2.0], &mut g, &mut s);
    assert_eq!(g[0], 11.0);
}

/// Constant programs, unresolved leaves, user functions and reuse of one scratch across
/// programs of different sizes.
#[test]
fn program_edge_cases() {
    let p = Program::compile(&parse_expr("2 * pi + sqrt(9)").unwrap(), &|_| None).unwrap();
    assert_eq!(p.n_inputs(), 0);
    assert_eq!(p.len(), 1, "constants are folded");
    let mut s = Scratch::new();
    assert_eq!(p.eval(&[], &mut [], &mut s), 2.0 * PI + 3.0);
    let err = Program::compile(&parse_expr("v(q) * 2").unwrap(), &slot).unwrap_err();
    assert!(err.message.contains("v(q)"), "{}", err.message);
    let err =
        Program::compile(&parse_expr_with("f(v(x))", &|_| Some(1)).unwrap(), &slot).unwrap_err();
    assert!(err.message.contains("function 'f'"), "{}", err.message);
    let big = Program::compile(
        &parse_expr("v(x)*v(y)*i(vz)*time + v(x)/(v(y)+3)").unwrap(),
        &slot,
    )
    .unwrap();
    let mut g = [0.0; 4];
    let v = big.eval(&[1.0, 2.0, 3.0, 4.0], &mut g, &mut s);
    assert!(close(v, 24.0 + 0.2, 1e-14));
    assert_eq!(p.eval(&[], &mut [], &mut s), 2.0 * PI + 3.0);
}
