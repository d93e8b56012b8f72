//! File-level behaviour: includes relative to the including file, `.lib` sections,
//! recursion and missing-file errors, unclosed subcircuits, byte-level input quirks.
//! Fixtures live in tests/data/parser/.

use resona::netlist::*;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/parser")
        .join(name)
}

fn opts() -> ParseOptions {
    ParseOptions::default()
}

fn err_of(path: &Path) -> NetlistError {
    match parse_file(path, &opts()) {
        Ok(d) => panic!("expected an error, got {d:#?}"),
        Err(e) => e,
    }
}

/// `.include` resolves relative to the including file (nested includes relative to their
/// own file), quoted names keep case and spaces, `.lib file section` reads only that
/// section, and text after `.end` is ignored.
#[test]
fn includes_and_lib_sections() {
    let deck = parse_file(&data("main.cir"), &opts()).unwrap();
    assert_eq!(deck.title, "Include test: main deck");
    let b = &deck.body;
    let names: Vec<&str> = b.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["deep", "mixed", "speed", "rload"]);
    // Locations of included statements point into the included file.
    let deep = &b.params[0];
    assert!(deep.loc.file.ends_with("sub/deeper.inc"), "{}", deep.loc);
    assert_eq!((deep.loc.line, deep.loc.col), (1, 8));
    assert!(b.params[1].loc.file.ends_with("Mixed Case.inc"));
    // Only the `fast` section of the library.
    let models: Vec<&str> = b.models.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(models, ["dmod", "qfast"]);
    assert_eq!(b.params[2].value.as_number(), Some(1.0));
    let amp = b.subckt("amp").unwrap();
    assert_eq!(amp.pins, ["in", "out"]);
    assert_eq!(amp.params[0].name, "gain");
    assert_eq!(amp.params[0].value.as_number(), Some(2.0));
    assert!(amp.loc.file.ends_with("sub/models.inc"));
    assert_eq!(amp.loc.line, 4);
    assert_eq!(b.elements.len(), 2, "nothing after .end is read");
    assert!(deck.warnings.is_empty(), "{:?}", deck.warnings);
}

/// `.lib` sections can also be picked through `include_dirs` from an in-memory deck.
#[test]
fn lib_section_via_include_dirs() {
    let o = ParseOptions {
        include_dirs: vec![data("lib")],
    };
    let deck = parse_str("t\n.lib parts.lib SLOW\n", "mem.cir", &o).unwrap();
    assert_eq!(deck.body.models[0].name, "qslow");
    assert_eq!(deck.body.params[0].value.as_number(), Some(0.0));
    let e = parse_str("t\n.lib parts.lib typical\n", "mem.cir", &o).unwrap_err();
    assert!(e.message.contains("section 'typical' not found"), "{e}");
    assert_eq!((e.loc.line, e.loc.col), (2, 6));
}

/// In-file `.lib name` ... `.endl` blocks are section definitions and are skipped.
#[test]
fn inline_lib_section_skipped() {
    let deck = parse_str(
        "t\n.lib corner\nR9 a 0 1\n.endl\nR1 a 0 2\n",
        "m.cir",
        &opts(),
    )
    .unwrap();
    assert_eq!(deck.body.elements.len(), 1);
    assert_eq!(deck.body.elements[0].name, "r1");
}

/// A chain a -> b -> a is reported with the whole chain at the include line.
#[test]
fn recursive_include_is_an_error() {
    let e = err_of(&data("recursive.cir"));
    assert!(e.message.starts_with("recursive .include: "), "{e}");
    assert!(e.message.contains("recursive.cir -> "), "{e}");
    assert!(e.message.contains("rec_a.inc -> "), "{e}");
    assert!(e.message.ends_with("rec_a.inc"), "{e}");
    assert!(e.loc.file.ends_with("rec_b.inc"));
    assert_eq!((e.loc.line, e.loc.col), (2, 10));
    assert_eq!(e.source_line.as_deref(), Some(".include rec_a.inc"));
    let text = e.to_string();
    assert!(
        text.contains("    2 | .include rec_a.inc\n      |          ^^^^^^^^^"),
        "{text}"
    );
}

/// A file including itself directly.
#[test]
fn self_include_is_an_error() {
    let o = ParseOptions {
        include_dirs: vec![data("")],
    };
    let e = parse_str("t\n.include self.inc\n", "top.cir", &o).unwrap_err();
    assert!(e.message.contains("recursive .include"), "{e}");
    assert!(e.message.contains("self.inc -> "), "{e}");
}

/// A missing include names the including file:line and every path tried.
#[test]
fn missing_include_is_an_error() {
    let e = err_of(&data("missing.cir"));
    assert_eq!(e.message, "cannot find .include file 'does/not/exist.inc'");
    assert!(e.loc.file.ends_with("missing.cir"));
    assert_eq!((e.loc.line, e.loc.col), (3, 10));
    let hint = e.hint.unwrap();
    assert!(hint.starts_with("tried: "), "{hint}");
    assert!(
        hint.contains("tests/data/parser/does/not/exist.inc"),
        "{hint}"
    );
}

/// `.subckt` without `.ends`, in the top file and in an included file, points at the
/// `.subckt` line; a stray `.ends` is an error too.
#[test]
fn missing_and_stray_ends() {
    let e = parse_str("t\n.subckt foo a b\nR1 a b 1\n", "top.cir", &opts()).unwrap_err();
    assert_eq!(e.message, "missing .ends for .subckt 'foo'");
    assert_eq!(e.loc.to_string(), "top.cir:2:1");
    assert!(
        e.to_string()
            .contains("    2 | .subckt foo a b\n      | ^^^^^^^"),
        "{e}"
    );

    let o = ParseOptions {
        include_dirs: vec![data("")],
    };
    let e = parse_str("t\n.include noends.inc\n.ends\n", "top.cir", &o).unwrap_err();
    assert_eq!(e.message, "missing .ends for .subckt 'open'");
    assert!(e.loc.file.ends_with("noends.inc"));
    assert_eq!(e.loc.line, 2);

    let e = err_of(&data("strayends.cir"));
    assert_eq!(e.message, ".ends without a matching .subckt");
    assert_eq!((e.loc.line, e.loc.col), (3, 1));
}

/// CRLF and lone-CR line ends, a continuation, Latin-1 bytes in comments and the title,
/// and a trailing 0x1A.
#[test]
fn crlf_latin1_and_dos_eof() {
    let deck = parse_file(&data("crlf_latin1.cir"), &opts()).unwrap();
    assert_eq!(deck.title, "CRLF deck with Latin-1 bytes µ");
    let b = &deck.body;
    assert_eq!(b.elements.len(), 3);
    let ElementKind::Resistor { value, .. } = &b.elements[0].kind else {
        panic!()
    };
    assert_eq!(value.as_ref().and_then(|v| v.as_number()), Some(1e4));
    let ElementKind::Capacitor { value, .. } = &b.elements[1].kind else {
        panic!()
    };
    assert!((value.as_number().unwrap() - 96.4e-9).abs() < 1e-20);
    let ElementKind::VoltageSource { source, .. } = &b.elements[2].kind else {
        panic!()
    };
    assert_eq!(source.dc.as_ref().and_then(|v| v.as_number()), Some(1.0));
    assert_eq!(source.ac.as_ref().and_then(|a| a.0.as_number()), Some(1.0));
    assert_eq!(b.elements[2].loc.line, 5);
    assert_eq!(b.directives.len(), 1);
}

/// An unreadable top file is an error naming the file.
#[test]
fn unreadable_file() {
    let e = err_of(&data("no-such-deck.cir"));
    assert!(e.message.starts_with("cannot read netlist"), "{e}");
    assert!(
        e.to_string()
            .contains("no-such-deck.cir: error: cannot read netlist")
    );
}

/// Include depth is bounded: a chain of distinct in-memory-generated files deeper than
/// the limit fails cleanly.
#[test]
fn include_depth_bounded() {
    let dir = std::env::temp_dir().join(format!("resona-depth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let n = MAX_INCLUDE_DEPTH + 5;
    for i in 0..n {
        std::fs::write(
            dir.join(format!("f{i}.inc")),
            format!(".include f{}.inc\n", i + 1),
        )
        .unwrap();
    }
    std::fs::write(dir.join(format!("f{n}.inc")), "R1 a 0 1\n").unwrap();
    let o = ParseOptions {
        include_dirs: vec![dir.clone()],
    };
    let e = parse_str("t\n.include f0.inc\n", "top.cir", &o).unwrap_err();
    assert!(e.message.contains("nested more than 64 levels"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// An include inside a `.subckt` body adds to that subcircuit; `.end` in an included file
/// ends only that file.
#[test]
fn include_inside_subckt_and_end_in_include() {
    let o = ParseOptions {
        include_dirs: vec![data("")],
    };
    let deck = parse_str(
        "t\n.subckt s a b\nR1 a b 1k\n.include inner.inc\n.ends\nR9 x 0 1\n",
        "top.cir",
        &o,
    )
    .unwrap();
    let s = deck.body.subckt("s").unwrap();
    assert_eq!(
        s.body
            .elements
            .iter()
            .map(|e| e.name.as_str())
            .collect::<Vec<_>>(),
        ["r1", "r2"]
    );
    assert_eq!(s.body.models[0].name, "dinner");
    assert!(s.body.elements[1].loc.file.ends_with("inner.inc"));
    assert_eq!(s.body.elements[1].loc.line, 2);
    assert_eq!(deck.body.elements[0].name, "r9");
}
