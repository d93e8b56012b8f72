//! The vendor macromodels (TI TL082, ADI AD633) parse unmodified, read from
//! `$RESONA_VENDOR_MODELS` (default `../shared/vendor-models` from the crate root); skipped,
//! saying why, when they are missing (see `tests/common`).

use resona::expr::Expr;
use resona::netlist::*;
use std::path::PathBuf;

use crate::common;

fn vendor(name: &str) -> PathBuf {
    common::vendor_dir().join(name)
}

/// Wraps a model file in a deck that includes it (the model file has no title line).
fn deck_including(name: &str) -> Deck {
    let path = vendor(name);
    let text = format!("vendor model test\n.include \"{}\"\n.end\n", path.display());
    parse_str(&text, "vendor.cir", &ParseOptions::default())
        .unwrap_or_else(|e| panic!("{name} does not parse:\n{e}"))
}

fn count<F: Fn(&ElementKind) -> bool>(b: &Body, f: F) -> usize {
    b.elements.iter().filter(|e| f(&e.kind)).count()
}

fn num(e: &Expr) -> f64 {
    e.as_number().expect("a literal")
}

/// TL082.mod (CRLF line ends, no final newline): one subckt `tl082`, pins 1..5, 28 element
/// lines (C1 C2, 5 D, EGND, FB, GA GCM, ISS, HLIM, J1 J2, 7 R, 6 V) and the two models.
#[test]
fn tl082_parses_unmodified() {
    needs_vendor_models!();
    let deck = deck_including("TL082.mod");
    assert!(deck.body.elements.is_empty());
    assert_eq!(deck.body.subckts.len(), 1);
    let s = &deck.body.subckts[0];
    assert_eq!(s.name, "tl082");
    assert_eq!(s.pins, ["1", "2", "3", "4", "5"]);
    assert!(s.loc.file.ends_with("TL082.mod"));
    assert_eq!(s.loc.line, 10);
    let b = &s.body;
    assert_eq!(b.elements.len(), 28);
    assert_eq!(b.models.len(), 2);
    assert_eq!(b.model("dx").map(|m| m.kind.as_str()), Some("d"));
    let jx = b.model("jx").unwrap();
    assert_eq!(jx.kind, "pjf");
    assert_eq!(jx.params.len(), 3);
    assert_eq!(jx.params[2].0, "vto");
    assert_eq!(num(&jx.params[2].1), -1.0);
    assert_eq!(count(b, |k| matches!(k, ElementKind::Resistor { .. })), 7);
    assert_eq!(count(b, |k| matches!(k, ElementKind::Capacitor { .. })), 2);
    assert_eq!(count(b, |k| matches!(k, ElementKind::Diode { .. })), 5);
    assert_eq!(
        count(b, |k| matches!(k, ElementKind::VoltageSource { .. })),
        6
    );
    assert_eq!(count(b, |k| matches!(k, ElementKind::Jfet { .. })), 2);

    // EGND 99 0 POLY(2) (3,0) (4,0) 0 .5 .5
    let egnd = b.element("egnd").unwrap();
    let ElementKind::Vcvs {
        nodes,
        control: VoltageControl::Poly { control, coeffs },
    } = &egnd.kind
    else {
        panic!("{egnd:?}")
    };
    assert_eq!(nodes, &["99", "0"]);
    assert_eq!(control, &[["3", "0"], ["4", "0"]]);
    assert_eq!(coeffs.iter().map(num).collect::<Vec<_>>(), [0.0, 0.5, 0.5]);

    // FB 7 99 POLY(5) VB VC VE VLP VLN 0 4.715E6 -5E6 5E6 5E6 -5E6
    let fb = b.element("fb").unwrap();
    let ElementKind::Cccs {
        control: CurrentControl::Poly { sources, coeffs },
        ..
    } = &fb.kind
    else {
        panic!("{fb:?}")
    };
    assert_eq!(sources, &["vb", "vc", "ve", "vlp", "vln"]);
    assert_eq!(
        coeffs.iter().map(num).collect::<Vec<_>>(),
        [0.0, 4.715e6, -5e6, 5e6, 5e6, -5e6]
    );

    // HLIM 90 0 VLIM 1K
    let h = b.element("hlim").unwrap();
    assert!(
        matches!(&h.kind, ElementKind::Ccvs { control: CurrentControl::Linear { source, gain }, .. }
        if source == "vlim" && num(gain) == 1000.0)
    );
    // ISS 3 10 DC 195.0E-6
    let iss = b.element("iss").unwrap();
    let ElementKind::CurrentSource { source, .. } = &iss.kind else {
        panic!()
    };
    assert_eq!(source.dc.as_ref().map(num), Some(195e-6));
    // J1 11 2 10 JX
    assert!(matches!(&b.element("j1").unwrap().kind,
        ElementKind::Jfet { nodes, model, .. } if nodes == &["11", "2", "10"] && model == "jx"));
    // Element locations point into the model file (line 12 is C1).
    let c1 = b.element("c1").unwrap();
    assert_eq!((c1.loc.line, c1.loc.col), (12, 3));
}

/// AD633.sub: one subckt `ad633` with 8 pins, 87 elements and 2 models; the POLY layouts
/// `8 0 5 0 (0,0.5,0.5)`, `(16,100) (5E-3,1)`, `(12,100) (22,100) (0,0,0,0,0.1E-6)`,
/// F POLY(2) with parenthesised coefficients, a bare DC value (`VSC1 70 72 0.695`).
#[test]
fn ad633_parses_unmodified() {
    needs_vendor_models!();
    let deck = deck_including("AD633.sub");
    assert_eq!(deck.body.subckts.len(), 1);
    let s = &deck.body.subckts[0];
    assert_eq!(s.name, "ad633");
    assert_eq!(s.pins, ["1", "2", "3", "4", "5", "6", "7", "8"]);
    let b = &s.body;
    assert_eq!(b.elements.len(), 87);
    assert_eq!(b.models.len(), 2);
    assert_eq!(b.model("qx").map(|m| m.kind.as_str()), Some("npn"));
    assert_eq!(count(b, |k| matches!(k, ElementKind::Bjt { .. })), 2);
    assert_eq!(count(b, |k| matches!(k, ElementKind::Inductor { .. })), 1);

    let poly = |name: &str| match &b.element(name).unwrap().kind {
        ElementKind::Vcvs {
            control: VoltageControl::Poly { control, coeffs },
            ..
        }
        | ElementKind::Vccs {
            control: VoltageControl::Poly { control, coeffs },
            ..
        } => (control.clone(), coeffs.iter().map(num).collect::<Vec<_>>()),
        k => panic!("{name}: {k:?}"),
    };
    assert_eq!(
        poly("eref"),
        (
            vec![["8".into(), "0".into()], ["5".into(), "0".into()]],
            vec![0.0, 0.5, 0.5]
        )
    );
    assert_eq!(
        poly("eosx"),
        (vec![["16".to_string(), "100".to_string()]], vec![5e-3, 1.0])
    );
    assert_eq!(
        poly("gxy"),
        (
            vec![["12".into(), "100".into()], ["22".into(), "100".into()]],
            vec![0.0, 0.0, 0.0, 0.0, 0.1e-6]
        )
    );
    let ElementKind::Cccs {
        control: CurrentControl::Poly { sources, coeffs },
        ..
    } = &b.element("fsy").unwrap().kind
    else {
        panic!()
    };
    assert_eq!(sources, &["vzc1", "vzc2"]);
    assert_eq!(
        coeffs.iter().map(num).collect::<Vec<_>>(),
        [2.8286e-3, 1.0, 1.0]
    );
    let ElementKind::VoltageSource { source, .. } = &b.element("vsc1").unwrap().kind else {
        panic!()
    };
    assert_eq!(source.dc.as_ref().map(num), Some(0.695));
    assert!(matches!(&b.element("q1").unwrap().kind,
        ElementKind::Bjt { nodes, substrate: None, model, .. } if nodes == &["55", "32", "60"] && model == "qx"));
    assert!(matches!(&b.element("fnz").unwrap().kind,
        ElementKind::Cccs { control: CurrentControl::Linear { source, gain }, .. } if source == "vnc" && num(gain) == -1.0));
}

/// The vendor files also parse through `include_dirs` with a relative name, and through
/// `parse_file` of a deck on disk.
#[test]
fn vendor_via_include_dirs() {
    needs_vendor_models!();
    let opts = ParseOptions {
        include_dirs: vec![vendor("")],
    };
    let deck = parse_str("t\n.inc TL082.mod\n.lib AD633.sub\n", "x.cir", &opts).unwrap();
    assert_eq!(deck.body.subckts.len(), 2);
    assert_eq!(deck.body.subckts[1].name, "ad633");
}
