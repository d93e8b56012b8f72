//! The grammars of the sweeping and measuring directives (`.ac`, `.dc`, `.step`, `.meas`,
//! `.four`, `.temp` lists) and of `.control` blocks: good inputs give
//! the typed structure, bad inputs the documented message at file:line:col.

use resona::expr::Expr;
use resona::netlist::*;

fn parse(text: &str) -> Deck {
    match parse_str(text, "t.cir", &ParseOptions::default()) {
        Ok(d) => d,
        Err(e) => panic!("parse failed:\n{e}"),
    }
}

fn err(text: &str) -> NetlistError {
    match parse_str(text, "t.cir", &ParseOptions::default()) {
        Ok(d) => panic!("expected an error, got {:#?}", d.body.directives),
        Err(e) => e,
    }
}

/// The single directive of `title\n{line}\n`.
fn one(line: &str) -> Directive {
    let d = parse(&format!("title\n{line}\n"));
    assert_eq!(d.body.directives.len(), 1, "{line}");
    d.body.directives[0].clone()
}

fn n(e: &Expr) -> f64 {
    e.as_number()
        .unwrap_or_else(|| panic!("not a literal: {e:?}"))
}

fn v(node: &str) -> Expr {
    Expr::Voltage(node.into(), None)
}

/// `.ac` with each spacing; no warning (it runs); errors.
#[test]
fn ac() {
    let Directive::Ac { sweep, loc } = one(".AC DEC 10 1 1Meg") else {
        panic!()
    };
    assert_eq!(sweep.spacing, AcSpacing::Dec);
    assert_eq!(
        (n(&sweep.points), n(&sweep.fstart), n(&sweep.fstop)),
        (10.0, 1.0, 1e6)
    );
    assert_eq!(loc.to_string(), "t.cir:2:1");
    assert!(
        matches!(one(".ac oct 5 {fmin} 1k"), Directive::Ac { sweep, .. }
        if sweep.spacing == AcSpacing::Oct && sweep.fstart == Expr::Ident("fmin".into()))
    );
    assert!(
        matches!(one(".ac lin 101 1 100"), Directive::Ac { sweep, .. } if sweep.spacing == AcSpacing::Lin)
    );
    let d = parse("t\n.ac dec 10 1 1k\n");
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
    let e = err("t\n.ac log 10 1 1k\n");
    assert_eq!(e.message, ".ac needs DEC, OCT or LIN, found 'log'");
    assert_eq!(e.loc.to_string(), "t.cir:2:5");
    assert!(
        e.hint
            .unwrap()
            .starts_with(".ac DEC|OCT|LIN N FSTART FSTOP")
    );
    let e = err("t\n.ac dec 10 1\n");
    assert_eq!(e.message, ".ac needs 3 values after 'dec', got 2");
    assert_eq!(e.loc.to_string(), "t.cir:2:13");
    let e = err("t\n.ac dec 10 1 1k 5\n");
    assert_eq!(e.message, "too many values in .ac");
    assert_eq!(e.loc.to_string(), "t.cir:2:17");
    let e = err("t\n.ac dec 10 1 {1+}\n");
    assert!(e.message.starts_with("bad expression '1+'"), "{e}");
}

/// Sources' `AC mag [phase]` stays in `SourceSpec`.
#[test]
fn source_ac_part() {
    let d = parse("t\nV1 in 0 DC 0 AC 1 -90\nI1 a 0 AC {amp}\n");
    let ElementKind::VoltageSource { source, .. } = &d.body.elements[0].kind else {
        panic!()
    };
    let (m, p) = source.ac.clone().unwrap();
    assert_eq!((n(&m), p.as_ref().map(n)), (1.0, Some(-90.0)));
    let ElementKind::CurrentSource { source, .. } = &d.body.elements[1].kind else {
        panic!()
    };
    assert_eq!(
        source.ac.clone().unwrap(),
        (Expr::Ident("amp".into()), None)
    );
}

fn dc(line: &str) -> Vec<Sweep> {
    match one(line) {
        Directive::Dc { sweeps, .. } => sweeps,
        d => panic!("{d:?}"),
    }
}

/// `.dc`: source, nested second source, LIN/DEC/OCT/LIST, PARAM, TEMP; errors.
#[test]
fn dc_sweeps() {
    let s = dc(".dc V1 0 5 0.1 V2 0 1 0.5");
    assert_eq!(s.len(), 2);
    assert_eq!(s[0].var, SweepVar::Source("v1".into()));
    let SweepValues::Linear { start, stop, step } = &s[0].values else {
        panic!()
    };
    assert_eq!((n(start), n(stop), n(step)), (0.0, 5.0, 0.1));
    assert_eq!(s[1].var, SweepVar::Source("v2".into()));
    assert_eq!(s[1].loc.to_string(), "t.cir:2:16");
    let s = dc(".dc LIN V1 0 5 0.1");
    assert!(matches!(s[0].values, SweepValues::Linear { .. }));
    assert_eq!(s[0].loc.to_string(), "t.cir:2:5");
    let s = dc(".DC DEC I1 1u 1m 10");
    assert_eq!(s[0].var, SweepVar::Source("i1".into()));
    assert!(matches!(&s[0].values, SweepValues::Dec { points, .. } if n(points) == 10.0));
    assert!(matches!(
        dc(".dc oct v1 1 16 2")[0].values,
        SweepValues::Oct { .. }
    ));
    let s = dc(".dc param Rload 1k 10k 1k");
    assert_eq!(s[0].var, SweepVar::Param("rload".into()));
    let s = dc(".dc TEMP -15 75 5");
    assert_eq!(s[0].var, SweepVar::Temp);
    assert!(matches!(&s[0].values, SweepValues::Linear { start, .. } if n(start) == -15.0));
    let s = dc(".dc V1 LIST 0 1 {vmax} temp 0 50 25");
    let SweepValues::List(vals) = &s[0].values else {
        panic!()
    };
    assert_eq!(vals.len(), 3);
    assert_eq!(vals[2], Expr::Ident("vmax".into()));
    assert_eq!(s[1].var, SweepVar::Temp);

    // ngspice sweeps a resistor's value.
    let s = dc(".dc R1 1k 10k 1k");
    assert_eq!(s[0].var, SweepVar::Element("r1".into()));
    let e = err("t\n.dc C1 0 1n 100p\n");
    assert_eq!(e.message, ".dc cannot sweep 'c1'");
    assert_eq!(e.loc.to_string(), "t.cir:2:5");
    assert!(e.hint.unwrap().contains("PARAM NAME"));
    let e = err("t\n.dc V1 0 5\n");
    assert_eq!(e.message, ".dc needs 3 values after 'V1', got 2");
    let e = err("t\n.dc V1 0 5 1 V2 0 1 0.5 V3\n");
    assert_eq!(e.message, "unexpected 'V3' in .dc");
    assert_eq!(e.loc.to_string(), "t.cir:2:25");
    let e = err("t\n.dc\n");
    assert_eq!(e.message, ".dc needs a sweep");
    assert_eq!(
        err("t\n.dc param\n").message,
        ".dc param needs a parameter name"
    );
    assert_eq!(err("t\n.dc V1 LIST\n").message, ".dc: LIST needs values");
}

fn step(line: &str) -> Sweep {
    match one(line) {
        Directive::Step { sweep, .. } => sweep,
        d => panic!("{d:?}"),
    }
}

/// `.step` (LTspice): param linear, LIST, dec/oct, temp, a source; nesting limit.
#[test]
fn step_sweeps() {
    let s = step(".step param R 1k 10k 1k");
    assert_eq!(s.var, SweepVar::Param("r".into()));
    assert!(matches!(&s.values, SweepValues::Linear { step, .. } if n(step) == 1e3));
    let s = step(".step param X LIST 1 2 5");
    assert!(matches!(&s.values, SweepValues::List(v) if v.len() == 3));
    let s = step(".step dec param f 1 1k 10");
    assert_eq!(s.var, SweepVar::Param("f".into()));
    assert!(matches!(&s.values, SweepValues::Dec { stop, .. } if n(stop) == 1e3));
    assert!(matches!(
        step(".step oct v1 1 20 5").values,
        SweepValues::Oct { .. }
    ));
    assert_eq!(step(".step temp -55 125 10").var, SweepVar::Temp);
    assert_eq!(step(".step V1 1 5 1").var, SweepVar::Source("v1".into()));
    let d = parse("t\n.step param a 1 2 1\n.step param b 1 2 1\n.step temp 0 50 50\n");
    assert_eq!(d.body.directives.len(), 3);
    let e =
        err("t\n.step param a 1 2 1\n.step param b 1 2 1\n.step temp 0 50 50\n.step V1 0 1 1\n");
    assert_eq!(e.message, "more than 3 .step directives (nested sweeps)");
    assert_eq!(e.loc.to_string(), "t.cir:5:1");
    // LTspice's model parameter: TYPE MODEL(PARAM).
    let s = step(".step NPN 2N2222(VAF) 50 100 25");
    assert_eq!(
        s.var,
        SweepVar::ModelParam {
            kind: "npn".into(),
            model: "2n2222".into(),
            param: "vaf".into()
        }
    );
    assert!(matches!(&s.values, SweepValues::Linear { step, .. } if n(step) == 25.0));
    let s = step(".step D DMOD(N) list 1 1.5 2");
    assert!(matches!(&s.values, SweepValues::List(v) if v.len() == 3));
    let e = err("t\n.step NPN 50 100 25\n");
    assert_eq!(e.message, ".step cannot sweep 'npn'");
    assert_eq!(e.loc.to_string(), "t.cir:2:7");
}

/// `.temp T1 T2 ...`.
#[test]
fn temp_list() {
    let Directive::Temp { value, more, .. } = one(".temp 0 27, 50") else {
        panic!()
    };
    assert_eq!(
        (n(&value), more.iter().map(n).collect::<Vec<_>>()),
        (0.0, vec![27.0, 50.0])
    );
    assert!(matches!(one(".temp 27"), Directive::Temp { more, .. } if more.is_empty()));
    assert_eq!(err("t\n.temp\n").message, ".temp needs a value");
}

/// `.four` in the ngspice, PSpice and LTspice forms.
#[test]
fn four() {
    let Directive::Four {
        freq,
        harmonics,
        periods,
        vectors,
        ..
    } = one(".four 1k v(out) V(a,b)")
    else {
        panic!()
    };
    assert_eq!(n(&freq), 1e3);
    assert_eq!((harmonics, periods), (None, None));
    assert_eq!(vectors, ["v(out)", "v(a,b)"]);
    let Directive::Four {
        harmonics, vectors, ..
    } = one(".four 1k 5 v(out)")
    else {
        panic!()
    };
    assert_eq!(harmonics.as_ref().map(n), Some(5.0));
    assert_eq!(vectors, ["v(out)"]);
    assert!(
        matches!(one(".four {f0} 9 3 out i(v1)"), Directive::Four { periods: Some(p), vectors, .. }
        if n(&p) == 3.0 && vectors == ["v(out)", "i(v1)"])
    );
    let e = err("t\n.four 1k\n");
    assert_eq!(e.message, ".four needs output vectors");
    assert_eq!(e.loc.to_string(), "t.cir:2:9");
    let e = err("t\n.four 1k 1 2 3 v(out)\n");
    assert_eq!(e.message, "too many values in .four");
    assert_eq!(e.loc.to_string(), "t.cir:2:14");
}

fn meas(line: &str) -> Measure {
    match one(line) {
        Directive::Meas(m) => m,
        d => panic!("{d:?}"),
    }
}

fn cross(p: &MeasPoint) -> (&Expr, &Expr, Option<Crossing>, Option<&Expr>) {
    match p {
        MeasPoint::Cross {
            signal,
            level,
            crossing,
            td,
            ..
        } => (signal, level, *crossing, td.as_ref()),
        p => panic!("{p:?}"),
    }
}

/// `.meas`: every form of the ngspice manual and of LTspice's help.
#[test]
fn measures() {
    let m = meas(".meas tran t1 TRIG v(in) VAL=0.5 RISE=1 TARG v(out) VAL=0.5 RISE=1");
    assert_eq!(
        (m.analysis, m.name.as_str()),
        (Some(MeasAnalysis::Tran), "t1")
    );
    let MeasKind::TrigTarg { trig, targ } = &m.kind else {
        panic!()
    };
    let (s, l, c, _) = cross(trig);
    assert_eq!(
        (s, n(l), c),
        (&v("in"), 0.5, Some(Crossing::Rise(CrossingCount::Nth(1))))
    );
    assert_eq!(cross(targ).0, &v("out"));

    let m = meas(".meas ac bw WHEN vdb(out)=-3 FALL=1");
    assert_eq!(m.analysis, Some(MeasAnalysis::Ac));
    let MeasKind::When(p) = &m.kind else { panic!() };
    let (s, l, c, _) = cross(p);
    assert_eq!(
        s,
        &Expr::Call("vdb".into(), vec![Expr::Ident("out".into())])
    );
    assert_eq!(
        (n(l), c),
        (-3.0, Some(Crossing::Fall(CrossingCount::Nth(1))))
    );

    let m = meas(".MEASURE TRAN teval WHEN v(2)=v(1) CROSS=LAST TD=1m");
    let MeasKind::When(p) = &m.kind else { panic!() };
    let (_, l, c, td) = cross(p);
    assert_eq!(l, &v("1"));
    assert_eq!(c, Some(Crossing::Cross(CrossingCount::Last)));
    assert_eq!(td.map(n), Some(1e-3));

    let m = meas(".meas tran yeval FIND v(2) WHEN v(1)=0.2 FALL=2");
    assert!(
        matches!(&m.kind, MeasKind::Find { expr, at: MeasPoint::Cross { crossing: Some(Crossing::Fall(CrossingCount::Nth(2))), .. } } if expr == &v("2"))
    );
    let m = meas(".meas tran y2 FIND v(2) AT=2m");
    assert!(matches!(&m.kind, MeasKind::Find { at: MeasPoint::At(t), .. } if n(t) == 2e-3));
    // LTspice: AT without '=', expressions without braces, no analysis word.
    let m = meas(".meas res1 FIND V(out)*I(Vout) AT 5m");
    assert_eq!(m.analysis, None);
    assert!(matches!(
        &m.kind,
        MeasKind::Find {
            expr: Expr::Binary(..),
            at: MeasPoint::At(_)
        }
    ));
    let m = meas(".meas TRAN res3 FIND V(out) WHEN V(x)=3*V(y) cross=3");
    assert!(matches!(
        &m.kind,
        MeasKind::Find {
            at: MeasPoint::Cross {
                level: Expr::Binary(..),
                ..
            },
            ..
        }
    ));

    for (w, stat) in [
        ("AVG", MeasStat::Avg),
        ("RMS", MeasStat::Rms),
        ("MIN", MeasStat::Min),
        ("MAX", MeasStat::Max),
        ("PP", MeasStat::Pp),
        ("INTEG", MeasStat::Integ),
        ("integral", MeasStat::Integ),
        ("max_at", MeasStat::MaxAt),
    ] {
        let m = meas(&format!(".meas tran y {w} v(1) from=2m to=4m"));
        let MeasKind::Stat {
            stat: s,
            expr,
            window,
        } = &m.kind
        else {
            panic!()
        };
        assert_eq!((*s, expr), (stat, &v("1")), "{w}");
        assert_eq!(
            (window.from.as_ref().map(n), window.to.as_ref().map(n)),
            (Some(2e-3), Some(4e-3))
        );
    }
    let m = meas(
        ".meas tran res7 AVG V(NS01) TRIG V(NS05) VAL=1.5 TD=1.1u FALL=1 TARG V(NS03) VAL=1.5 TD=1.1u FALL=1",
    );
    assert!(
        matches!(&m.kind, MeasKind::Stat { window, .. } if window.trig.is_some() && window.targ.is_some())
    );
    let m = meas(".meas tran d1 DERIV v(2) AT=1m");
    assert!(matches!(
        &m.kind,
        MeasKind::Deriv {
            at: MeasPoint::At(_),
            ..
        }
    ));
    let m = meas(".meas tran d2 DERIVATIVE v(2) WHEN v(1)=0.5 RISE=LAST");
    assert!(matches!(
        &m.kind,
        MeasKind::Deriv {
            at: MeasPoint::Cross {
                crossing: Some(Crossing::Rise(CrossingCount::Last)),
                ..
            },
            ..
        }
    ));
    let m = meas(".meas tran yadd param='t1 + 7'");
    assert_eq!(
        m.kind,
        MeasKind::Param(resona::expr::parse_expr("t1 + 7").unwrap())
    );
    let m = meas(".meas tran res6 PARAM 3*res1/res2");
    assert!(matches!(m.kind, MeasKind::Param(Expr::Binary(..))));
    let m = meas(".meas dc vx WHEN v(out)=1");
    assert_eq!(m.analysis, Some(MeasAnalysis::Dc));
    assert!(matches!(
        meas(".meas tran tr TRIG AT=1m TARG v(o) VAL=1").kind,
        MeasKind::TrigTarg {
            trig: MeasPoint::At(_),
            ..
        }
    ));
}

/// `.meas` errors name the offending word.
#[test]
fn measure_errors() {
    let e = err("t\n.meas tran x FOO v(1)\n");
    assert_eq!(e.message, "unknown measurement 'FOO'");
    assert_eq!(e.loc.to_string(), "t.cir:2:14");
    assert!(e.hint.unwrap().contains("TRIG"));
    let e = err("t\n.meas tran x TRIG v(1) VAL=0.5\n");
    assert_eq!(e.message, "TRIG needs a TARG");
    let e = err("t\n.meas tran x WHEN v(1)=0.5 RISE=0\n");
    assert_eq!(
        e.message,
        "RISE= takes a count (1, 2, ...) or LAST, found '0'"
    );
    assert_eq!(e.loc.to_string(), "t.cir:2:33");
    let e = err("t\n.meas tran x WHEN v(1)=0.5 RISE=1 FALL=1\n");
    assert_eq!(e.message, "only one of RISE, FALL, CROSS may be given");
    assert_eq!(e.loc.to_string(), "t.cir:2:35");
    let e = err("t\n.meas tran x FIND v(1)\n");
    assert_eq!(e.message, "FIND needs WHEN ... or AT=...");
    let e = err("t\n.meas tran x WHEN v(1)\n");
    assert_eq!(e.message, "expected VAL=level or =level");
    let e = err("t\n.meas noise x FIND v(1) AT=1\n");
    assert_eq!(e.message, ".meas of NOISE analyses is not supported");
    let e = err("t\n.meas tran x MAX v(1) from=1m from=2m\n");
    assert_eq!(e.message, "'from' given twice");
    let e = err("t\n.meas tran\n");
    assert_eq!(e.message, ".meas needs a result name");
    let e = err("t\n.meas tran x MAX v(1) + \n");
    assert!(e.message.starts_with("bad expression 'v(1) +'"), "{e}");
}

fn control(body: &str) -> Vec<ControlKind> {
    let d = parse(&format!("t\nR1 a 0 1\n.control\n{body}\n.endc\n"));
    assert_eq!(d.control.len(), 1);
    assert_eq!(d.control[0].loc.to_string(), "t.cir:3:1");
    d.control[0]
        .commands
        .iter()
        .map(|c| c.kind.clone())
        .collect()
}

/// Every command of the `.control` subset.
#[test]
fn control_commands() {
    let c = control(
        "op\ntran 1u 1m uic\nac dec 10 1 1k\ndc v1 0 1 0.1\nrun\nic v(a)=1\nsave v(a) i(v1)\n\
         set wr_singlescale numdgt=15 filetype = ascii\noption reltol=1e-6\n\
         wrdata out.txt v(a) v(a)-v(b)\nwrite run.raw v(a)\nwrite\nprint v(a) mag(v(b))\n\
         meas tran m1 MAX v(a)\nlet g = db(v(out)/v(in))\nlinearize v(a)\nfft v(a)\n\
         plot v(a) v(b) vs time\nhardcopy p.svg v(a)\necho done: it's $x ; c\nrusage all\n\
         alter R1 = 2k\nalter @r1[resistance] = 3k\nalter v1 dc = 2\naltermod dmod is=1e-15 n=2\nquit",
    );
    assert_eq!(c.len(), 26);
    assert_eq!(c[0], ControlKind::Op);
    assert!(matches!(
        &c[1],
        ControlKind::Tran {
            uic: true,
            tmax: None,
            ..
        }
    ));
    assert!(matches!(&c[2], ControlKind::Ac(s) if s.spacing == AcSpacing::Dec));
    assert!(matches!(&c[3], ControlKind::Dc(s) if s.len() == 1));
    assert_eq!(c[4], ControlKind::Run);
    assert!(matches!(&c[5], ControlKind::Ic(v) if v[0].0 == "a"));
    assert_eq!(c[6], ControlKind::Save(vec!["v(a)".into(), "i(v1)".into()]));
    assert_eq!(
        c[7],
        ControlKind::Set(vec![
            ("wr_singlescale".into(), None),
            ("numdgt".into(), Some("15".into())),
            ("filetype".into(), Some("ascii".into())),
        ])
    );
    assert!(matches!(&c[8], ControlKind::Option(o) if o[0].0 == "reltol"));
    let ControlKind::Wrdata { file, vectors } = &c[9] else {
        panic!()
    };
    assert_eq!(file, "out.txt");
    assert_eq!(vectors.len(), 2);
    assert_eq!(vectors[1].to_string(), "(v(a) - v(b))");
    assert!(
        matches!(&c[10], ControlKind::Write { file: Some(f), vectors } if f == "run.raw" && vectors.len() == 1)
    );
    assert_eq!(
        c[11],
        ControlKind::Write {
            file: None,
            vectors: vec![]
        }
    );
    assert!(matches!(&c[12], ControlKind::Print(v) if v.len() == 2));
    assert!(matches!(&c[13], ControlKind::Meas(m) if m.name == "m1"));
    let ControlKind::Let { name, value } = &c[14] else {
        panic!()
    };
    assert_eq!(name, "g");
    assert_eq!(value.to_string(), "db((v(out) / v(in)))");
    assert_eq!(c[15], ControlKind::Linearize(vec!["v(a)".into()]));
    assert_eq!(c[16], ControlKind::Fft(vec!["v(a)".into()]));
    assert!(
        matches!(&c[17], ControlKind::Plot { file: None, vectors, vs: Some(Expr::Ident(t)) } if vectors.len() == 2 && t == "time")
    );
    assert!(matches!(&c[18], ControlKind::Plot { file: Some(f), .. } if f == "p.svg"));
    // `;` starts a comment everywhere; the quote in echo's text is not a token.
    assert_eq!(c[19], ControlKind::Echo("done: it's $x".into()));
    assert_eq!(c[20], ControlKind::Rusage(vec!["all".into()]));
    assert!(
        matches!(&c[21], ControlKind::Alter { target: AlterTarget::Element { element, param: None }, value } if element == "r1" && n(value) == 2e3)
    );
    assert!(
        matches!(&c[22], ControlKind::Alter { target: AlterTarget::Element { element, param: Some(p) }, .. } if element == "r1" && p == "resistance")
    );
    assert!(
        matches!(&c[23], ControlKind::Alter { target: AlterTarget::Element { element, param: Some(p) }, .. } if element == "v1" && p == "dc")
    );
    assert!(
        matches!(&c[24], ControlKind::Altermod { model, params } if model == "dmod" && params.len() == 2)
    );
    assert_eq!(c[25], ControlKind::Quit);
}

/// Commands outside the subset are errors naming them, with the subset in the hint.
#[test]
fn control_errors() {
    let e = err("t\n.control\nrun\nforeach x 1 2\n.endc\n");
    assert_eq!(
        e.message,
        "'foreach' is not a .control command Resona supports"
    );
    assert_eq!(e.loc.to_string(), "t.cir:4:1");
    let hint = e.hint.unwrap();
    assert!(hint.contains("op tran ac dc run"), "{hint}");
    for cmd in [
        "if $x = 1",
        "shell ls",
        "while 1",
        "repeat 3",
        "dowhile 1",
        "source x.cir",
    ] {
        let e = err(&format!("t\n.control\n{cmd}\n.endc\n"));
        let word = cmd.split(' ').next().unwrap();
        assert_eq!(
            e.message,
            format!("'{word}' is not a .control command Resona supports"),
            "{cmd}"
        );
    }
    let e = err("t\n.control\n  tarn 1u 1m\n.endc\n");
    assert_eq!(e.loc.to_string(), "t.cir:3:3");
    assert!(e.hint.unwrap().starts_with("did you mean 'tran'?"));
    let e = err("t\n.control\nplot v(a) xlimit 0 1m\n.endc\n");
    assert_eq!(e.message, "plot option 'xlimit' is not supported");
    let e = err("t\n.control\nrun now\n.endc\n");
    assert_eq!(e.message, "'run' takes no arguments");
    let e = err("t\n.control\ntran 1u\n.endc\n");
    assert!(
        e.message.starts_with("tran needs 2 to 4 values, got 1"),
        "{e}"
    );
    let e = err("t\nR1 a 0 1\n.control\nrun\n");
    assert_eq!(e.message, ".control block without .endc");
    assert_eq!(e.loc.to_string(), "t.cir:3:1");
}

/// The reader warns about each directive it does not run, so the caller can refuse or
/// allow them (`.dc`, `.ac` and `.control` blocks run: no warning).
#[test]
fn not_run_warnings() {
    let d = parse(
        "t\n.dc v1 0 1 0.1\n.step param a 1 2 1\n.meas tran x MAX v(a)\n.four 1k v(a)\n.noise v(a) v1 dec 10 1 1k\n.control\nrun\n.endc\n",
    );
    let w: Vec<String> = d.warnings.iter().map(ToString::to_string).collect();
    assert_eq!(
        w,
        ["t.cir:6:1: warning: '.noise' is not run by Resona (kept as an unexecuted directive)",]
    );
    assert!(
        matches!(&d.body.directives[4], Directive::Other { name, args, .. } if name == ".noise" && args == "v(a) v1 dec 10 1 1k")
    );
}

mod soup {
    use proptest::prelude::*;
    use resona::netlist::{ParseOptions, parse_str};

    const HEADS: &[&str] = &[
        ".ac",
        ".dc",
        ".step",
        ".meas tran",
        ".measure ac",
        ".meas",
        ".four",
        ".temp",
    ];
    const CONTROL: &[&str] = &[
        "op",
        "run",
        "tran",
        "ac",
        "dc",
        "meas tran",
        "let",
        "print",
        "plot",
        "wrdata",
        "write",
        "set",
        "option",
        "alter",
        "altermod",
        "echo",
        "rusage",
        "fft",
        "linearize",
        "ic",
        "save",
        "hardcopy",
        "foreach",
        "if",
        "quit",
    ];
    const WORDS: &[&str] = &[
        "dec",
        "oct",
        "lin",
        "list",
        "param",
        "temp",
        "v1",
        "i1",
        "r1",
        "x",
        "1",
        "0.5",
        "1k",
        "-3",
        "{p}",
        "'a+1'",
        "trig",
        "targ",
        "when",
        "find",
        "at",
        "at=",
        "from=",
        "to=",
        "td=",
        "val=",
        "rise=",
        "fall=1",
        "cross=last",
        "avg",
        "rms",
        "min",
        "max",
        "pp",
        "integ",
        "deriv",
        "param=",
        "v(out)",
        "vdb(out)=-3",
        "v(a,b)",
        "i(v1)",
        "mag(v(a))",
        "=",
        "(",
        ")",
        ",",
        "vs",
        "@r1[r]",
        "xlimit",
        "'",
        "\"",
        "{",
    ];

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

        /// Random arguments after every directive and control command end in Ok or a
        /// located error, never a panic.
        #[test]
        fn directive_soup_never_panics(
            head in proptest::sample::select(HEADS),
            cmd in proptest::sample::select(CONTROL),
            words in proptest::collection::vec(proptest::sample::select(WORDS), 0..14),
        ) {
            let args = words.join(" ");
            let text = format!("t\nV1 a 0 1\n{head} {args}\n.control\n{cmd} {args}\n.endc\n");
            if let Err(e) = parse_str(&text, "soup.cir", &ParseOptions::default()) {
                prop_assert!(e.to_string().starts_with("soup.cir:"), "{}", e);
            }
        }
    }
}

/// The control commands the interpreter adds to the subset (`unset`, `setplot`, `show`),
/// indexing `x[k]` and the vector reductions; the texts of expression lists.
#[test]
fn control_indexing_and_more_commands() {
    let d = parse(
        "t\nR1 a 0 1\n.control\nunset units numdgt\nsetplot tran2\nshow r1 : resistance\n\
         print v(a)[3] length(time) mean(v(a))-1\n.endc\n",
    );
    let c = &d.control[0].commands;
    assert_eq!(
        c[0].kind,
        ControlKind::Unset(vec!["units".into(), "numdgt".into()])
    );
    assert_eq!(c[1].kind, ControlKind::Setplot("tran2".into()));
    assert_eq!(
        c[2].kind,
        ControlKind::Show {
            element: "r1".into(),
            params: vec!["resistance".into()]
        }
    );
    let ControlKind::Print(v) = &c[3].kind else {
        panic!("{:?}", c[3].kind)
    };
    assert_eq!(c[3].texts, ["v(a)[3]", "length(time)", "mean(v(a))-1"]);
    assert!(matches!(&v[0], Expr::Call(f, a) if f == "[]" && a[1] == Expr::Number(3.0)));
    assert!(matches!(&v[1], Expr::Call(f, _) if f == "length"));
    let e = err("t\n.control\nsetplot\n.endc\n");
    assert_eq!(e.message, "setplot needs one plot name");
}
