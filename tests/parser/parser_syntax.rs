//! Statement-level syntax: numbers, lines and comments, every element form, directives,
//! subcircuits and parameters, and the error messages with their file:line:col.

use resona::expr::{BinaryOp, Expr};
use resona::netlist::*;

fn parse(text: &str) -> Deck {
    match parse_str(text, "t.cir", &ParseOptions::default()) {
        Ok(d) => d,
        Err(e) => panic!("parse failed:\n{e}"),
    }
}

fn err(text: &str) -> NetlistError {
    match parse_str(text, "t.cir", &ParseOptions::default()) {
        Ok(d) => panic!("expected an error, got {:#?}", d.body),
        Err(e) => e,
    }
}

/// The single element of a one-element deck.
fn one(line: &str) -> ElementKind {
    let d = parse(&format!("title\n{line}\n"));
    assert_eq!(d.body.elements.len(), 1, "{line}");
    d.body.elements[0].kind.clone()
}

fn n(e: &Expr) -> f64 {
    e.as_number()
        .unwrap_or_else(|| panic!("not a literal: {e:?}"))
}

fn nums(v: &[Expr]) -> Vec<f64> {
    v.iter().map(n).collect()
}

fn id(s: &str) -> Expr {
    Expr::Ident(s.into())
}

/// Numbers with engineering suffixes, units and exponents.
#[test]
fn numbers() {
    assert_eq!(parse_number("10kOhm"), Some(1e4));
    assert_eq!(parse_number("96.4nF"), Some(96.4e-9));
    assert_eq!(parse_number("1meg"), Some(1e6));
    assert_eq!(parse_number("1m"), Some(1e-3));
    assert_eq!(parse_number("1MEG"), Some(1e6));
    assert_eq!(parse_number("3mil"), Some(3.0 * 25.4e-6));
    assert_eq!(parse_number("2.2uF"), Some(2.2e-6));
    assert_eq!(parse_number("1V"), Some(1.0));
    assert_eq!(parse_number("1.5E+6"), Some(1.5e6));
    assert_eq!(parse_number(".5"), Some(0.5));
    assert_eq!(parse_number("5."), Some(5.0));
    assert_eq!(parse_number("1e"), None);
    assert_eq!(parse_number("e5"), None);
    assert_eq!(parse_number("100e"), None);
    assert_eq!(parse_number("inf"), None);
    assert_eq!(parse_number("nan"), None);
}

/// The title is the first line whatever it holds; comments (`*`, `;`, `$ `, `//`),
/// blank lines and `+` continuations; case folding of names.
#[test]
fn lines_comments_continuations() {
    let d = parse(
        "R1 this title looks like an element\n\
         * comment line\n\
         \n\
         // ngspice comment\n\
         RLOAD OUT 0 1K ; inline comment\n\
         C1 Out 0 $ dollar comment\n\
         + 10p\n\
         *   a comment between continuation lines\n\
         +  IC=1\n\
         Rx a$b 0 5\n",
    );
    assert_eq!(d.title, "R1 this title looks like an element");
    let b = &d.body;
    assert_eq!(b.elements.len(), 3);
    assert_eq!(b.elements[0].name, "rload");
    assert!(matches!(&b.elements[0].kind,
        ElementKind::Resistor { nodes, value: Some(v), .. } if nodes == &["out", "0"] && n(v) == 1000.0));
    let ElementKind::Capacitor {
        nodes, value, ic, ..
    } = &b.elements[1].kind
    else {
        panic!()
    };
    assert_eq!(nodes, &["out", "0"]);
    assert_eq!(n(value), 10e-12);
    assert_eq!(ic.as_ref().map(n), Some(1.0));
    assert_eq!(b.elements[1].loc.line, 6);
    assert!(
        matches!(&b.elements[2].kind, ElementKind::Resistor { nodes, .. } if nodes[0] == "a$b")
    );
}

/// A column on a continuation line is reported on that physical line.
#[test]
fn error_column_on_continuation_line() {
    let e = err("t\nR1 a b\n+   1k foo bar\n");
    assert_eq!(e.message, "unexpected 'bar'");
    assert_eq!(e.loc.to_string(), "t.cir:3:12");
    assert_eq!(e.source_line.as_deref(), Some("+   1k foo bar"));
}

/// R forms: value, r=, model with value (both orders), parameter reference, extras.
#[test]
fn resistors() {
    let ElementKind::Resistor {
        nodes,
        value,
        model,
        params,
    } = one("R1 1 2 {R0*2} tc1=1m tc2=0 m=2")
    else {
        panic!()
    };
    assert_eq!(nodes, ["1", "2"]);
    assert_eq!(
        value,
        Some(Expr::Binary(
            BinaryOp::Mul,
            Box::new(id("r0")),
            Box::new(Expr::Number(2.0))
        ))
    );
    assert_eq!(model, None);
    assert_eq!(
        params.iter().map(|p| p.0.as_str()).collect::<Vec<_>>(),
        ["tc1", "tc2", "m"]
    );
    assert!(
        matches!(one("R2 a b r=10k"), ElementKind::Resistor { value: Some(v), .. } if n(&v) == 1e4)
    );
    assert!(
        matches!(one("R3 a b RVAL"), ElementKind::Resistor { value: Some(v), model: None, .. } if v == id("rval"))
    );
    assert!(matches!(one("R4 a b 1k rmod"),
        ElementKind::Resistor { value: Some(v), model: Some(m), .. } if n(&v) == 1e3 && m == "rmod"));
    assert!(matches!(one("R5 a b RMOD 1k"),
        ElementKind::Resistor { value: Some(v), model: Some(m), .. } if n(&v) == 1e3 && m == "rmod"));
    assert!(matches!(
        one("R6 a b 'x + 1'"),
        ElementKind::Resistor {
            value: Some(Expr::Binary(..)),
            ..
        }
    ));
    let e = err("t\nR1 a b\n");
    assert_eq!(e.message, "resistor needs a value in \"R1 a b\"");
    assert_eq!(e.loc.to_string(), "t.cir:2:7");
}

/// C and L with initial conditions.
#[test]
fn capacitors_inductors() {
    let ElementKind::Capacitor {
        value, ic, params, ..
    } = one("C1 a 0 96.4nF IC=0.5 m=2")
    else {
        panic!()
    };
    assert!((n(&value) - 96.4e-9).abs() < 1e-20);
    assert_eq!(ic.as_ref().map(n), Some(0.5));
    assert_eq!(params[0].0, "m");
    let ElementKind::Inductor { value, ic, .. } = one("L1 a b 1e-7 ic=1m") else {
        panic!()
    };
    assert_eq!(n(&value), 1e-7);
    assert_eq!(ic.as_ref().map(n), Some(1e-3));
    assert!(
        matches!(one("C2 a b c={cx}"), ElementKind::Capacitor { value, .. } if value == id("cx"))
    );
    assert_eq!(
        err("t\nL1 a b\n").message,
        "inductor needs a value in \"L1 a b\""
    );
}

fn src(line: &str) -> SourceSpec {
    match one(line) {
        ElementKind::VoltageSource { source, .. } | ElementKind::CurrentSource { source, .. } => {
            source
        }
        k => panic!("{k:?}"),
    }
}

/// Independent sources: DC forms, AC, each waveform with and without parentheses and
/// commas, PWL options.
#[test]
fn sources() {
    assert_eq!(src("VSC1 70 72 0.695").dc.as_ref().map(n), Some(0.695));
    assert_eq!(src("V1 a 0 DC 5").dc.as_ref().map(n), Some(5.0));
    assert_eq!(src("V1 a 0 dc {vdd}").dc, Some(id("vdd")));
    assert_eq!(src("V1 a 0 vdd").dc, Some(id("vdd")));
    let s = src("V1 a 0 DC 1 AC 2 45 SIN(0 1 1k)");
    assert_eq!(s.dc.as_ref().map(n), Some(1.0));
    let (m, p) = s.ac.unwrap();
    assert_eq!((n(&m), p.as_ref().map(n)), (2.0, Some(45.0)));
    assert!(matches!(s.transient, Some(TransientSource::Sin(a)) if nums(&a) == [0.0, 1.0, 1e3]));
    let s = src("V1 a 0 AC");
    assert_eq!(s.ac.as_ref().map(|a| n(&a.0)), Some(1.0));
    assert!(
        matches!(src("V1 a 0 SIN 0 1 1k").transient, Some(TransientSource::Sin(a)) if nums(&a) == [0.0, 1.0, 1e3])
    );
    assert!(matches!(src("V1 a 0 sin(0, 1, 1k, 0, 0, 90)").transient,
        Some(TransientSource::Sin(a)) if nums(&a) == [0.0, 1.0, 1e3, 0.0, 0.0, 90.0]));
    assert!(
        matches!(src("I1 a 0 PULSE(0 1m 1n 1n 1n 5u 10u)").transient,
        Some(TransientSource::Pulse(a)) if a.len() == 7)
    );
    assert!(
        matches!(src("V1 a 0 EXP(0 1 0 1u 5u 1u)").transient, Some(TransientSource::Exp(a)) if a.len() == 6)
    );
    let Some(TransientSource::Pwl { points, options }) =
        src("V1 a 0 PWL(0 0 1u 1 2u 0) r=0 td=1n").transient
    else {
        panic!()
    };
    assert_eq!(points.len(), 3);
    assert_eq!((n(&points[1].0), n(&points[1].1)), (1e-6, 1.0));
    assert_eq!(
        options.iter().map(|o| o.0.as_str()).collect::<Vec<_>>(),
        ["r", "td"]
    );
    let Some(TransientSource::Pwl { points, .. }) = src("V1 a 0 PWL (0,0) (1,{vmax})").transient
    else {
        panic!()
    };
    assert_eq!(points[1].1, id("vmax"));
    let e = err("t\nV1 a 0 PWL(0 0 1)\n");
    assert_eq!(e.message, "PWL needs time/value pairs, got 3 value(s)");
    assert_eq!(e.loc.to_string(), "t.cir:2:8");
    assert!(
        err("t\nV1 a 0 SIN(1)\n")
            .message
            .starts_with("SIN takes 2 to 6 values")
    );
    assert!(
        err("t\nV1 a 0 DISTOF1(0 1)\n")
            .message
            .contains("'distof1' is not supported")
    );
    // SFFM, AM, TRNOISE, TRRANDOM and `sine` (as SIN), parentheses optional.
    assert!(matches!(
        src("V1 a 0 SFFM(0 1 1k)").transient,
        Some(TransientSource::Sffm(v)) if v.len() == 3
    ));
    assert!(matches!(
        src("V1 a 0 am 1 0.5 1k 10k 0").transient,
        Some(TransientSource::Am(v)) if v.len() == 5
    ));
    assert!(matches!(
        src("V1 a 0 DC 0 TRNOISE(1m 1u 0 0)").transient,
        Some(TransientSource::Trnoise(v)) if v.len() == 4
    ));
    assert!(matches!(
        src("I1 a 0 TRRANDOM(2, 10u, 0, 0.1, 0.5)").transient,
        Some(TransientSource::Trrandom(v)) if v.len() == 5
    ));
    assert!(matches!(
        src("V1 a 0 sine(0 1 1k)").transient,
        Some(TransientSource::Sin(v)) if v.len() == 3
    ));
    assert!(
        err("t\nV1 a 0 AM(1 2 3)\n")
            .message
            .starts_with("AM takes 4 to 7 values")
    );
    assert!(
        err("t\nV1 a 0 TRRANDOM(1 2 3 4 5 6)\n")
            .message
            .starts_with("TRRANDOM takes 2 to 5 values")
    );
}

fn vctl(line: &str) -> VoltageControl {
    match one(line) {
        ElementKind::Vcvs { control, .. } | ElementKind::Vccs { control, .. } => control,
        k => panic!("{k:?}"),
    }
}

/// E and G: linear, each POLY layout, VALUE (braced, spaced, unbraced) and TABLE.
#[test]
fn controlled_voltage_sources() {
    let VoltageControl::Linear { control, gain } = vctl("GA 6 0 11 12 282.8E-6") else {
        panic!()
    };
    assert_eq!(control, ["11", "12"]);
    assert_eq!(n(&gain), 282.8e-6);
    let VoltageControl::Linear { control, gain } = vctl("E2 6 0 (In, Ref) 1e6") else {
        panic!()
    };
    assert_eq!(control, ["in", "ref"]);
    assert_eq!(n(&gain), 1e6);
    let poly = |l: &str| match vctl(l) {
        VoltageControl::Poly { control, coeffs } => (control, nums(&coeffs)),
        k => panic!("{k:?}"),
    };
    let p = |a: &str, b: &str| [a.to_string(), b.to_string()];
    assert_eq!(
        poly("EGND 99 0 POLY(2) (3,0) (4,0) 0 .5 .5"),
        (vec![p("3", "0"), p("4", "0")], vec![0.0, 0.5, 0.5])
    );
    assert_eq!(
        poly("EREF 100 0 POLY(2) 8 0 5 0 (0,0.5,0.5)"),
        (vec![p("8", "0"), p("5", "0")], vec![0.0, 0.5, 0.5])
    );
    assert_eq!(
        poly("EOSX 10 1 POLY(1) (16,100) (5E-3,1)"),
        (vec![p("16", "100")], vec![5e-3, 1.0])
    );
    assert_eq!(
        poly("GXY 100 40 POLY(2) (12,100) (22,100) (0,0,0,0,0.1E-6)"),
        (
            vec![p("12", "100"), p("22", "100")],
            vec![0.0, 0.0, 0.0, 0.0, 0.1e-6]
        )
    );
    assert_eq!(
        poly("E1 a b POLY(1) (c d) 0 1"),
        (vec![p("c", "d")], vec![0.0, 1.0])
    );
    let want = Expr::Binary(
        BinaryOp::Mul,
        Box::new(Expr::Voltage("in".into(), Some("ref".into()))),
        Box::new(Expr::Number(2.0)),
    );
    for l in [
        "E1 o 0 VALUE = {V(IN,REF)*2}",
        "E1 o 0 VALUE={V(in,ref)*2}",
        "E1 o 0 value {v(in, ref) * 2}",
        "E1 o 0 VALUE = V(in,ref) * 2",
        "G1 o 0 VALUE = {V(in,ref)*2}",
        "G1 o 0 cur='v(in,ref)*2'",
    ] {
        assert_eq!(vctl(l), VoltageControl::Value(want.clone()), "{l}");
    }
    let VoltageControl::Table { input, points } =
        vctl("E1 o 0 TABLE {V(a)} = (-1,-10) (1, 10) (2,12)")
    else {
        panic!()
    };
    assert_eq!(input, Expr::Voltage("a".into(), None));
    assert_eq!(
        points.iter().map(|(x, y)| (n(x), n(y))).collect::<Vec<_>>(),
        [(-1.0, -10.0), (1.0, 10.0), (2.0, 12.0)]
    );
    let e = err("t\nE1 a b POLY(2) (1,0)\n");
    assert!(e.message.starts_with("missing controlling node"), "{e}");
    // `0 1` is taken as the second control pair, leaving no coefficients.
    assert_eq!(
        err("t\nE1 a b POLY(2) (1,0) 0 1\n").message,
        "POLY(2) needs coefficients"
    );
    let e = err("t\nE1 a b c\n");
    assert_eq!(e.message, "expected 'nc+ nc- gain' in \"E1 a b c\"");
    assert!(
        err("t\nE1 a b LAPLACE {v(c)} = {1/(1+s)}\n")
            .message
            .contains("not supported")
    );
}

/// F and H: linear and POLY with space-separated and parenthesised coefficients.
#[test]
fn controlled_current_sources() {
    assert!(matches!(one("HLIM 90 0 VLIM 1K"),
        ElementKind::Ccvs { control: CurrentControl::Linear { source, gain }, .. } if source == "vlim" && n(&gain) == 1e3));
    let ElementKind::Cccs {
        control: CurrentControl::Poly { sources, coeffs },
        ..
    } = one("FB 7 99 POLY(5) VB VC VE VLP VLN 0 4.715E6 -5E6 5E6 5E6 -5E6")
    else {
        panic!()
    };
    assert_eq!(sources, ["vb", "vc", "ve", "vlp", "vln"]);
    assert_eq!(nums(&coeffs), [0.0, 4.715e6, -5e6, 5e6, 5e6, -5e6]);
    let ElementKind::Cccs {
        control: CurrentControl::Poly { sources, coeffs },
        ..
    } = one("FSY 8 5 POLY(2) VZC1 VZC2 (2.8286E-3,1,1)")
    else {
        panic!()
    };
    assert_eq!(sources, ["vzc1", "vzc2"]);
    assert_eq!(nums(&coeffs), [2.8286e-3, 1.0, 1.0]);
    assert_eq!(
        err("t\nF1 a b vx\n").message,
        "expected 'vsrc gain' in \"F1 a b vx\""
    );
}

/// B sources: braced, quoted and unbraced expressions; V and I outputs.
#[test]
fn behavioral_sources() {
    let ElementKind::Behavioral {
        nodes,
        output,
        expr,
        ..
    } = one("B1 out 0 V={V(a)*V(b)/10}")
    else {
        panic!()
    };
    assert_eq!(nodes, ["out", "0"]);
    assert_eq!(output, BehavioralOutput::Voltage);
    assert_eq!(expr.to_string(), "((v(a) * v(b)) / 10.0)");
    let ElementKind::Behavioral { output, expr, .. } = one("B2 a b I = I(Vsense) * 2 + time")
    else {
        panic!()
    };
    assert_eq!(output, BehavioralOutput::Current);
    assert_eq!(expr.to_string(), "((i(vsense) * 2.0) + time)");
    assert!(matches!(
        one("B3 a 0 v='sin(2*pi*1k*time)'"),
        ElementKind::Behavioral { .. }
    ));
    let e = err("t\nB1 a 0 V={V(a) +* 2}\n");
    assert!(
        e.message
            .starts_with("bad expression 'V(a) +* 2': unexpected '*'"),
        "{e}"
    );
    assert_eq!(e.loc.to_string(), "t.cir:2:17");
    assert!(
        err("t\nB1 a 0 X={1}\n")
            .message
            .contains("V={expr} or I={expr}")
    );
}

/// D, J, Q with area, off, ic and the substrate rule.
#[test]
fn semiconductors() {
    let ElementKind::Diode {
        nodes,
        model,
        area,
        off,
        ic,
        ..
    } = one("D1 a k DMOD 2 OFF IC=0.6")
    else {
        panic!()
    };
    assert_eq!(
        (
            nodes,
            model.as_str(),
            area.as_ref().map(n),
            off,
            ic.as_ref().map(n)
        ),
        (
            ["a".to_string(), "k".to_string()],
            "dmod",
            Some(2.0),
            true,
            Some(0.6)
        )
    );
    assert!(
        matches!(one("DC 5 53 DX"), ElementKind::Diode { model, area: None, off: false, .. } if model == "dx")
    );
    let ElementKind::Jfet {
        nodes, model, area, ..
    } = one("J1 11 2 10 JX 1.5")
    else {
        panic!()
    };
    assert_eq!(nodes, ["11", "2", "10"]);
    assert_eq!((model.as_str(), area.as_ref().map(n)), ("jx", Some(1.5)));
    let bjt = |l: &str| match one(l) {
        ElementKind::Bjt {
            substrate,
            model,
            area,
            off,
            ic,
            ..
        } => (substrate, model, area.as_ref().map(n), off, ic.len()),
        k => panic!("{k:?}"),
    };
    assert_eq!(bjt("Q1 55 32 60 QX"), (None, "qx".into(), None, false, 0));
    assert_eq!(
        bjt("Q1 c b e QX 2 off"),
        (None, "qx".into(), Some(2.0), true, 0)
    );
    assert_eq!(
        bjt("Q1 c b e sub QX"),
        (Some("sub".into()), "qx".into(), None, false, 0)
    );
    assert_eq!(
        bjt("Q1 c b e sub QX 3 ic=0.7,5"),
        (Some("sub".into()), "qx".into(), Some(3.0), false, 2)
    );
    assert!(matches!(one("Q1 c b e QX {a}"),
        ElementKind::Bjt { substrate: None, model, area: Some(a), .. } if model == "qx" && a == id("a")));
    assert!(matches!(one("M1 d g s b NM L=2u W=10u off ic=1,2"),
        ElementKind::Mosfet { nodes, model, off: true, ic, params }
            if nodes == ["d", "g", "s", "b"] && model == "nm" && ic.len() == 2 && params.len() == 2));
    assert!(matches!(one("M1 d g s b NM off L=2u"),
        ElementKind::Mosfet { off: true, params, .. } if params.len() == 1));
    assert!(matches!(
        one("M1 d g s b NM L=2u"),
        ElementKind::Mosfet { off: false, .. }
    ));
    let e = err("t\nM1 d g s b NM 2u\n");
    assert_eq!(e.message, "unexpected '2u'");
    assert_eq!(e.loc.to_string(), "t.cir:2:15");
    assert_eq!(
        err("t\nD1 a b\n").message,
        "missing model name in \"D1 a b\""
    );
}

/// X instances: nodes, subckt name before `params:` or the first k=v.
#[test]
fn instances() {
    let ElementKind::Instance {
        nodes,
        subckt,
        params,
    } = one("XA1 1 2 3 4 5 TL082")
    else {
        panic!()
    };
    assert_eq!(
        (nodes.len(), subckt.as_str(), params.len()),
        (5, "tl082", 0)
    );
    let ElementKind::Instance {
        nodes,
        subckt,
        params,
    } = one("X1 a b filt PARAMS: R=1k C={cval*2}")
    else {
        panic!()
    };
    assert_eq!(nodes, ["a", "b"]);
    assert_eq!(subckt, "filt");
    assert_eq!(params[0].0, "r");
    assert_eq!(params[1].0, "c");
    let ElementKind::Instance { subckt, params, .. } = one("X2 a b filt r=2k") else {
        panic!()
    };
    assert_eq!((subckt.as_str(), params.len()), ("filt", 1));
    assert_eq!(
        err("t\nX1 r=1\n").message,
        "missing subcircuit name in \"X1 r=1\""
    );
}

/// Unknown element letters: the documented message, location and caret.
#[test]
fn unknown_element_letter() {
    let e = parse_str(
        "t\n* c\n\n   z1 a b 10k\n",
        "netlists/bad.cir",
        &ParseOptions::default(),
    )
    .unwrap_err();
    assert_eq!(e.message, "unknown element letter 'z' in \"z1 a b 10k\"");
    assert_eq!(e.loc.to_string(), "netlists/bad.cir:4:4");
    let text = e.to_string();
    assert!(
        text.starts_with(
            "netlists/bad.cir:4:4: error: unknown element letter 'z' in \"z1 a b 10k\"\n    4 |    z1 a b 10k\n      |    ^^\n  hint: 'z' is a MESFET"
        ),
        "{text}"
    );
    let e = err("t\n#bad\n");
    assert!(e.message.starts_with("cannot parse statement"), "{e}");
}

/// Subcircuits nest, take `params:`/`PARAMS:`/bare defaults, and contain params and models.
#[test]
fn subcircuits() {
    let d = parse(
        "t\n\
         .SUBCKT outer a b PARAMS: g=2 h={g*3}\n\
         .param inner_p=5\n\
         .subckt inner x y k=1\n\
         R1 x y {k}\n\
         .ends inner\n\
         .model dm d is=1e-15, n=1\n\
         X1 a b inner k={g}\n\
         .ENDS\n\
         X1 1 2 outer g=4\n",
    );
    let outer = d.body.subckt("outer").unwrap();
    assert_eq!(outer.pins, ["a", "b"]);
    assert_eq!(
        outer
            .params
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>(),
        ["g", "h"]
    );
    assert_eq!(outer.body.params[0].name, "inner_p");
    assert_eq!(outer.body.models[0].params.len(), 2);
    let inner = outer.body.subckt("inner").unwrap();
    assert_eq!(inner.params[0].name, "k");
    assert_eq!(inner.body.elements.len(), 1);
    assert_eq!(outer.body.elements.len(), 1);
    assert_eq!(d.body.elements.len(), 1);
    assert_eq!(d.body.element_count_deep(), 3);
    assert!(d.warnings.is_empty());
    let d = parse("t\n.subckt a p\n.ends b\n");
    assert_eq!(d.warnings[0].message, ".ends b closes .subckt a");
}

/// `.param` with braces, quotes, spaces and commas; `.func`.
#[test]
fn params_and_funcs() {
    let d = parse(
        "t\n\
         .param a=1 b = {a*2}, c='a + b' d = a + b + c\n\
         .PARAM E=1k\n\
         .func sq(x) {x*x}\n\
         .func hyp(x, y) = sqrt(sq(x) + sq(y))\n\
         R1 1 0 {hyp(3, 4) * e}\n",
    );
    let p = &d.body.params;
    assert_eq!(
        p.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(),
        ["a", "b", "c", "d", "e"]
    );
    assert_eq!(p[3].value.to_string(), "((a + b) + c)");
    assert_eq!(p[3].loc.to_string(), "t.cir:2:33");
    assert_eq!(d.body.funcs.len(), 2);
    assert_eq!(d.body.funcs[1].args, ["x", "y"]);
    let e = err("t\nR1 1 0 {nofunc(3)}\n");
    assert!(e.message.contains("unknown function 'nofunc'"), "{e}");
    assert_eq!(e.loc.to_string(), "t.cir:2:9");
    assert_eq!(
        err("t\n.param a\n").message,
        "expected name=value, found 'a'"
    );
    assert_eq!(err("t\n.param a=\n").message, "missing value for 'a'");
}

/// Models with and without parentheses, commas, LEVEL.
#[test]
fn models() {
    let d = parse(
        "t\n.MODEL DX D(IS=800.0E-18)\n.model q1 NPN (BF=100, VAF=50 LEVEL=1)\n.model r1 res r=2\n.model d2 d\n",
    );
    let m = &d.body.models;
    assert_eq!((m[0].name.as_str(), m[0].kind.as_str()), ("dx", "d"));
    assert_eq!(
        m[1].params.iter().map(|p| p.0.as_str()).collect::<Vec<_>>(),
        ["bf", "vaf", "level"]
    );
    assert_eq!(m[2].kind, "res");
    assert!(m[3].params.is_empty());
}

/// Analysis, option and output directives.
#[test]
fn directives() {
    let d = parse(
        "t\n\
         .tran 1u 10m 0 10n UIC\n\
         .op\n\
         .options method=gear reltol=1e-4 noopiter abstol={1e-6}\n\
         .ic V(x1.v)=1 v(B)=-2\n\
         .nodeset v(a)=0.5\n\
         .save v(x1.v) V(A,B) i(Vdrv) out all\n\
         .print tran v(a)\n\
         .probe i(v1)\n\
         .temp 27\n\
         .global vcc VEE\n\
         .four 1k v(out)\n\
         .meas tran vmax MAX v(out)\n\
         .control\nrun\nplot v(out)\n.endc\n\
         .end\n",
    );
    let ds = &d.body.directives;
    let Directive::Tran {
        tstep,
        tstop,
        tstart,
        tmax,
        uic,
        ..
    } = &ds[0]
    else {
        panic!()
    };
    assert_eq!(
        (
            n(tstep),
            n(tstop),
            tstart.as_ref().map(n),
            tmax.as_ref().map(n),
            *uic
        ),
        (1e-6, 10e-3, Some(0.0), Some(10e-9), true)
    );
    assert!(matches!(ds[1], Directive::Op { .. }));
    let Directive::Options { items, .. } = &ds[2] else {
        panic!()
    };
    assert_eq!(
        items[0],
        ("method".to_string(), OptionValue::Word("gear".into()))
    );
    assert_eq!(
        items[1],
        (
            "reltol".to_string(),
            OptionValue::Number(Expr::Number(1e-4))
        )
    );
    assert_eq!(items[2], ("noopiter".to_string(), OptionValue::Flag));
    assert!(matches!(&items[3].1, OptionValue::Number(_)));
    let Directive::Ic { items, .. } = &ds[3] else {
        panic!()
    };
    assert_eq!(
        items
            .iter()
            .map(|i| (i.0.as_str(), n(&i.1)))
            .collect::<Vec<_>>(),
        [("x1.v", 1.0), ("b", -2.0)]
    );
    assert!(matches!(&ds[4], Directive::Nodeset { items, .. } if items.len() == 1));
    let Directive::Save { vectors, .. } = &ds[5] else {
        panic!()
    };
    assert_eq!(vectors, &["v(x1.v)", "v(a,b)", "i(vdrv)", "v(out)", "all"]);
    assert!(matches!(&ds[6], Directive::Save { vectors, .. } if vectors == &["v(a)"]));
    assert!(matches!(&ds[7], Directive::Save { vectors, .. } if vectors == &["i(v1)"]));
    assert!(matches!(&ds[8], Directive::Temp { value, .. } if n(value) == 27.0));
    assert!(matches!(&ds[9], Directive::Global { nodes, .. } if nodes == &["vcc", "vee"]));
    assert!(
        matches!(&ds[10], Directive::Four { freq, vectors, .. } if n(freq) == 1e3 && vectors == &["v(out)"])
    );
    assert!(matches!(&ds[11], Directive::Meas(m) if m.name == "vmax"));
    assert_eq!(ds.len(), 12);
    let w: Vec<&str> = d.warnings.iter().map(|w| w.message.as_str()).collect();
    // `.four`, `.meas` and the .control block run: nothing is warned of.
    assert!(w.is_empty(), "{w:?}");
}

/// Unknown directives are errors naming the directive; malformed directives too.
#[test]
fn directive_errors() {
    let e = err("t\nR1 a 0 1\n.foo bar\n");
    assert_eq!(e.message, "unknown directive '.foo'");
    assert_eq!(e.loc.to_string(), "t.cir:3:1");
    assert!(e.hint.unwrap().contains(".tran"));
    assert!(
        err("t\n.tran 1u\n")
            .message
            .starts_with(".tran needs 2 to 4 values, got 1")
    );
    assert!(
        err("t\n.ic x=1\n")
            .message
            .starts_with("expected v(node)=value")
    );
    assert!(err("t\n+ R1 a b 1\n").message.contains("continuation line"));
    let e = err("t\nR1 a b {1+\n");
    assert!(e.message.contains("unterminated '{'"), "{e}");
    assert_eq!(e.loc.to_string(), "t.cir:2:8");
}

/// `.title` replaces the title; a deck of only a title line is valid.
#[test]
fn title_forms() {
    assert_eq!(
        parse("first\n.title The Real Title\n").title,
        "The Real Title"
    );
    let d = parse("only a title");
    assert_eq!(d.title, "only a title");
    assert_eq!(d.body.elements.len(), 0);
    assert_eq!(parse("").title, "");
}

/// `.func` bodies inline into expressions (`expand_funcs`), nested calls included, so the
/// result evaluates without the function table; wrong arity and recursion are errors.
#[test]
fn func_expansion() {
    use resona::expr::{EmptyEnv, EvalError};
    let d = parse(
        "t\n.func sq(x) {x*x}\n.func hyp(x, y) = sqrt(sq(x) + sq(y))\nB1 o 0 V={hyp(v(a), 4) + sq(2)}\n",
    );
    let ElementKind::Behavioral { expr, .. } = &d.body.elements[0].kind else {
        panic!()
    };
    let flat = expand_funcs(expr, &d.body.funcs).unwrap();
    assert_eq!(
        flat.to_string(),
        "(sqrt(((v(a) * v(a)) + (4.0 * 4.0))) + (2.0 * 2.0))"
    );
    let prog =
        resona::expr::Program::compile(&flat, &|e| matches!(e, Expr::Voltage(..)).then_some(0))
            .unwrap();
    let mut g = [0.0];
    let v = prog.eval(&[3.0], &mut g, &mut resona::expr::Scratch::new());
    assert_eq!(v, 9.0);
    assert!((g[0] - 0.6).abs() < 1e-15);
    let hyp = Expr::Call("hyp".into(), vec![Expr::Number(3.0)]);
    assert!(matches!(
        expand_funcs(&hyp, &d.body.funcs),
        Err(EvalError::Arity { .. })
    ));
    // A function calling itself through another one is caught.
    let d = parse("t\n.func f(x) {x}\n.func g(x) {f(x)}\n");
    let mut funcs = d.body.funcs.clone();
    funcs[0].body = Expr::Call("g".into(), vec![Expr::Ident("x".into())]);
    let call = Expr::Call("g".into(), vec![Expr::Number(1.0)]);
    assert_eq!(expand_funcs(&call, &funcs), Err(EvalError::TooDeep));
    assert_eq!(
        expand_funcs(&Expr::Number(1.0), &[])
            .unwrap()
            .eval(&EmptyEnv),
        Ok(1.0)
    );
}
