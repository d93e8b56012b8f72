//! Elaboration errors for the usual netlist mistakes: the exact message, the
//! file:line:col, the hint, and the quoted source line with a caret under the
//! offending name.

use resona::elaborate::{MAX_DEPTH, MAX_ELEMENTS};
use resona::load::{load_netlist, load_str};
use resona::netlist::NetlistError;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/robust")
        .join(name)
}

/// The error of netlist `text` (read as file `t.cir`).
fn err(text: &str) -> NetlistError {
    match load_str(text, "t.cir", &[]) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

/// Checks message, `line:col`, caret width and hint, and that the display quotes the
/// source line with the caret under the reported column.
#[track_caller]
fn check(e: &NetlistError, at: (u32, u32, u32), message: &str, hint: Option<&str>) {
    assert_eq!(e.message, message, "{e}");
    assert_eq!((e.loc.line, e.loc.col, e.span), at, "{e}");
    assert_eq!(e.hint.as_deref(), hint, "{e}");
    let shown = e.to_string();
    let first = shown.lines().next().unwrap_or("");
    assert_eq!(
        first,
        format!("{}:{}:{}: error: {message}", e.loc.file, at.0, at.1)
    );
    let src = e.source_line.as_deref().expect("source line");
    let lines: Vec<&str> = shown.lines().collect();
    assert!(lines[1].ends_with(&format!(" | {src}")), "{shown}");
    let caret = lines[2].split(" | ").nth(1).expect("caret line");
    assert_eq!(caret.find('^'), Some(at.1 as usize - 1), "{shown}");
    assert_eq!(caret.trim_start().len(), at.2 as usize, "{shown}");
    if let Some(h) = hint {
        assert_eq!(lines.last().copied(), Some(format!("  hint: {h}").as_str()));
    }
}

const AMP: &str = ".subckt amp in out params: gain=1\ne1 out 0 in 0 {gain}\n.ends amp\n";

#[test]
fn unknown_subcircuit_suggests_a_name() {
    let e = err(&format!("t\nv1 a 0 1\nx1 a b amq\nr1 b 0 1k\n{AMP}"));
    check(
        &e,
        (3, 1, 2),
        "unknown subcircuit 'amq' in instance 'x1'",
        Some("did you mean 'amp'?"),
    );
    assert_eq!(e.source_line.as_deref(), Some("x1 a b amq"));
    let e = err("t\nv1 a 0 1\nx1 a b zzzzzz\nr1 b 0 1k\n");
    check(
        &e,
        (3, 1, 2),
        "unknown subcircuit 'zzzzzz' in instance 'x1'",
        Some("define it with .subckt or .include the file that does"),
    );
}

#[test]
fn wrong_pin_count() {
    let e = err(&format!("t\nv1 a 0 1\n  XAMP a b c amp\nr1 b 0 1k\n{AMP}"));
    check(
        &e,
        (3, 3, 4),
        "instance 'xamp' connects 3 node(s) but subcircuit 'amp' has 2 pin(s) (in out)",
        Some("'amp' is defined at t.cir:5:1"),
    );
    assert_eq!(
        e.to_string(),
        "t.cir:3:3: error: instance 'xamp' connects 3 node(s) but subcircuit 'amp' has 2 pin(s) (in out)\n\
         \x20   3 |   XAMP a b c amp\n\
         \x20     |   ^^^^\n\
         \x20 hint: 'amp' is defined at t.cir:5:1"
    );
}

#[test]
fn undefined_parameter_suggests_a_name() {
    // A swap of two letters is suggested as readily as one wrong letter.
    let e = err("t\n.param rload=1k\nv1 a 0 1\nr1 a 0 {rlaod}\n");
    check(
        &e,
        (4, 1, 2),
        "undefined parameter 'rlaod' in 'r1'",
        Some("did you mean 'rload'?"),
    );
    let e = err("t\nv1 a 0 1\nr1 a 0 {2*width}\n");
    check(
        &e,
        (3, 1, 2),
        "undefined parameter 'width' in 'r1'",
        Some("define 'width' with .param, or as a subcircuit parameter (params: width=...)"),
    );
    // Inside a subcircuit the message names the flattened element.
    let e = err("t\nv1 a 0 1\nx1 a amp\n.subckt amp p\nr1 p n1 1k\nr2 n1 0 {gian}\n.ends\n");
    check(
        &e,
        (6, 1, 2),
        "undefined parameter 'gian' in 'x1.r2'",
        Some("define 'gian' with .param, or as a subcircuit parameter (params: gian=...)"),
    );
}

#[test]
fn unknown_parameter_on_an_instance() {
    let e = err(&format!("t\nv1 a 0 1\nx1 a b amp gian=2\nr1 b 0 1k\n{AMP}"));
    check(
        &e,
        (3, 1, 2),
        "subcircuit 'amp' has no parameter 'gian' (instance 'x1')",
        Some("did you mean 'gain'?"),
    );
    let e = err(&format!(
        "t\nv1 a 0 1\nx1 a b amp offset=2\nr1 b 0 1k\n{AMP}"
    ));
    check(
        &e,
        (3, 1, 2),
        "subcircuit 'amp' has no parameter 'offset' (instance 'x1')",
        Some("'amp' takes: gain"),
    );
    let e = err("t\nv1 a 0 1\nx1 a b buf k=2\nr1 b 0 1k\n.subckt buf i o\ne1 o 0 i 0 1\n.ends\n");
    check(
        &e,
        (3, 1, 2),
        "subcircuit 'buf' has no parameter 'k' (instance 'x1')",
        Some("'buf' (defined at t.cir:5:1) takes no parameters"),
    );
}

#[test]
fn duplicate_element_name() {
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\nR1 a 0 2k\n");
    check(
        &e,
        (4, 1, 2),
        "duplicate element name 'r1' (first defined at t.cir:3:1)",
        Some("element names are case-insensitive and must be unique; rename one of them"),
    );
}

#[test]
fn invalid_values() {
    let e = err("t\nv1 a 0 1\nr1 a 0 0\n");
    check(
        &e,
        (3, 1, 2),
        "resistance of 'r1' must not be zero",
        Some("for a short circuit use a 0 V voltage source, or a small value such as 1u"),
    );
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\nl1 a 0 {0}\n");
    check(
        &e,
        (4, 1, 2),
        "inductance of 'l1' must not be zero",
        Some("for a short circuit use a 0 V voltage source, or a small value such as 1u"),
    );
    // Infinity and NaN from expressions.
    let e = err("t\n.param z=0\nv1 a 0 1\nrdiv a 0 {1/z}\n");
    check(
        &e,
        (4, 1, 4),
        "value is not finite (inf) in 'rdiv'",
        Some("check for a division by zero or an overflowing exponent"),
    );
    let e = err("t\nv1 a 0 1\nr1 a 0 {exp(1000)}\n");
    check(
        &e,
        (3, 1, 2),
        "value is not finite (inf) in 'r1'",
        Some("check for a division by zero or an overflowing exponent"),
    );
    let e = err("t\nv1 a 0 1\nr1 a 0 {sqrt(-1)}\n");
    assert!(e.message.ends_with("evaluates to NaN in 'r1'"), "{e}");
    assert_eq!((e.loc.line, e.loc.col, e.span), (3, 1, 2));
    assert_eq!(
        e.hint.as_deref(),
        Some("check for sqrt or log of a negative value, or 0/0")
    );
    // A huge literal overflows to infinity in the parser and is refused here.
    let e = err("t\nv1 a 0 1e999\nr1 a 0 1k\n");
    check(
        &e,
        (2, 1, 2),
        "value is not finite (inf) in 'v1'",
        Some("check for a division by zero or an overflowing exponent"),
    );
    // .tran times.
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\n.tran 1u -1m\n");
    check(
        &e,
        (4, 1, 5),
        ".tran TSTOP must be positive and finite, got -0.001",
        Some(".tran TSTEP TSTOP [TSTART [TMAX]] [UIC], times in seconds"),
    );
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\n.tran 0 1m\n");
    check(
        &e,
        (4, 1, 5),
        ".tran TSTEP must be positive and finite, got 0",
        Some(".tran TSTEP TSTOP [TSTART [TMAX]] [UIC], times in seconds"),
    );
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\n.tran 1u 1m 2m\n");
    check(
        &e,
        (4, 1, 5),
        ".tran: TSTART = 0.002 must lie in [0, TSTOP = 0.001)",
        None,
    );
}

#[test]
fn loops_of_voltage_sources_and_inductors() {
    let e = err("t\nv1 a 0 1\nv2 a 0 2\n");
    let hint = Some("add a small series resistance (e.g. 1m) to one of the elements in the loop");
    check(
        &e,
        (3, 1, 2),
        "'v2' closes a loop of voltage sources and/or inductors (between node a and ground): the loop current is undetermined",
        hint,
    );
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\nlshort a 0 1m\n");
    check(
        &e,
        (4, 1, 6),
        "'lshort' closes a loop of voltage sources and/or inductors (between node a and ground): the loop current is undetermined",
        hint,
    );
    // A loop through a subcircuit: the element is named hierarchically.
    let e = err("t\nv1 a 0 1\nx1 a buf\n.subckt buf p\nl1 p 0 1u\n.ends\n");
    check(
        &e,
        (5, 1, 2),
        "'x1.l1' closes a loop of voltage sources and/or inductors (between node a and ground): the loop current is undetermined",
        hint,
    );
}

#[test]
fn node_without_dc_path() {
    let hint = Some(
        "every node needs a resistive, source or inductor path to ground; add e.g. a large resistor to 0",
    );
    // Only a capacitor connects `mid` (and `b`) to the rest.
    let e = err("t\nv1 a 0 1\nr1 a b 1k\nc1 b mid 1n\nr2 mid out 1k\nc2 out 0 1n\n");
    check(
        &e,
        (4, 1, 2),
        "node 'mid' has no DC path to ground (nor do: out)",
        hint,
    );
    // A node reached by a single capacitor terminal.
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\ncx a lone 1p\n");
    check(
        &e,
        (4, 1, 2),
        "node 'lone' is connected to only one terminal and has no DC path to ground",
        hint,
    );
    // A node only sensed by a controlling input: located at that element.
    let e = err("t\nv1 a 0 1\nr1 out 0 1k\ne1 out 0 a sense 2\n");
    check(
        &e,
        (4, 1, 2),
        "node 'sense' is connected to only one terminal and has no DC path to ground",
        hint,
    );
    // Current sources do not conduct either: with a capacitor they form a
    // cut set (tests/parser/errors_cut_sets.rs), reported by name.
    let e = err("t\ni1 0 a 1m\nc1 a 0 1n\n");
    check(
        &e,
        (2, 1, 2),
        "node 'a' is joined to the rest of the circuit only through current sources and capacitors ('i1', 'c1'), a cut set with no DC path: the operating point is undetermined",
        Some("add a DC path, e.g. a large resistor (1G) from one of these nodes to 0"),
    );
}

#[test]
fn node_with_one_terminal_is_a_warning() {
    let el = load_str(
        "t\nv1 in 0 1\nr1 in out 1k\nr2 out 0 1k\nr3 ot 0 1k\n",
        "t.cir",
        &[],
    )
    .expect("a dangling node is not fatal");
    let w: Vec<String> = el.warnings.iter().map(ToString::to_string).collect();
    assert_eq!(
        w,
        [
            "t.cir:5:1: warning: node 'ot' is connected to only one terminal (of 'r3') (a misspelt node name? did you mean 'out'?)"
        ]
    );
    // Controlling inputs and V(..) in expressions count as connections.
    let el = load_str(
        "t\nv1 in 0 1\nr1 in s 1k\ne1 o 0 s 0 2\nr2 o 0 1k\nrb in q 1k\nb1 y 0 v={v(q)}\nry y 0 1k\n",
        "t.cir",
        &[],
    )
    .unwrap();
    assert!(el.warnings.is_empty(), "{:?}", el.warnings);
}

#[test]
fn unknown_option() {
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\n.options reltl=1e-3\n");
    check(
        &e,
        (4, 10, 5),
        "unknown option 'reltl'",
        Some("did you mean 'reltol'?"),
    );
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\n.options method=gear foo=1\n");
    check(
        &e,
        (4, 22, 3),
        "unknown option 'foo'",
        Some(
            "options Resona uses: reltol abstol vntol chgtol trtol gmin itl1 itl2 itl4 temp tnom method maxord maxmem maxpoints solver newton currentcheck fourperiods; see docs/netlist.md for those it ignores",
        ),
    );
    // Options of other simulators are accepted with a warning.
    let el = load_str("t\nv1 a 0 1\nr1 a 0 1k\n.options nopage\n", "t.cir", &[]).unwrap();
    assert_eq!(
        el.warnings[0].to_string(),
        "t.cir:4:1: warning: option 'nopage' has no effect in Resona; ignored"
    );
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\n.options method=euler\n");
    check(
        &e,
        (4, 17, 5),
        "unknown integration method 'euler' (use trap or gear)",
        None,
    );
    // MAXORD is an integer order from 1 to 6.
    for bad in ["7", "0", "2.5"] {
        let e = err(&format!(
            "t\nv1 a 0 1\nr1 a 0 1k\n.options method=gear maxord={bad}\n"
        ));
        check(
            &e,
            (4, 22, 6),
            &format!("option 'maxord' must be an integer from 1 to 6, got {bad}"),
            None,
        );
    }
    let el = load_str(
        "t\nv1 a 0 1\nr1 a 0 1k\n.options method=gear maxord=4\n",
        "t.cir",
        &[],
    )
    .unwrap();
    assert_eq!((el.options.maxord, el.options.max_order()), (4, 4));
    assert!(el.warnings.is_empty(), "{:?}", el.warnings);
}

#[test]
fn misspelt_node_in_save_and_ic() {
    let e = err("t\nv1 in 0 1\nr1 in out 1k\nr2 out 0 1k\n.save v(in) v(otu)\n");
    check(
        &e,
        (5, 15, 3),
        "unknown node 'otu' in output vector 'v(otu)'",
        Some("did you mean 'out'?"),
    );
    // Bare node names and differences are checked as well.
    let e = err("t\nv1 in 0 1\nr1 in out 1k\nr2 out 0 1k\n.print tran v(out,inn)\n");
    check(
        &e,
        (5, 19, 3),
        "unknown node 'inn' in output vector 'v(out,inn)'",
        Some("did you mean 'in'?"),
    );
    let e = err("t\nv1 in 0 1\nr1 in out 1k\nc1 out 0 1n\n.ic v(uot)=1\n");
    check(
        &e,
        (5, 7, 3),
        "unknown node 'uot' in .ic",
        Some("did you mean 'out'?"),
    );
    // Hierarchical names are valid vectors.
    let el = load_str(
        "t\nv1 a 0 1\nx1 a amp\n.subckt amp p\nr1 p n1 1k\nr2 n1 0 1k\n.ends\n.save v(x1.n1) i(v1)\n",
        "t.cir",
        &[],
    )
    .unwrap();
    assert_eq!(el.saves, ["v(x1.n1)", "i(v1)"]);
}

#[test]
fn missing_ends() {
    let e = err("t\nv1 a 0 1\nr1 a 0 1k\n.subckt amp in out\ne1 out 0 in 0 1\n");
    check(
        &e,
        (4, 1, 7),
        "missing .ends for .subckt 'amp'",
        Some("every .subckt needs a matching .ends in the same file"),
    );
}

/// Errors in an included file name that file and quote its line, through `load_netlist`.
#[test]
fn error_in_an_included_file() {
    let e = match load_netlist(&data("elab_error.cir"), &[]) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    };
    assert!(e.loc.file.ends_with("parts.inc"), "{e}");
    check(
        &e,
        (3, 1, 2),
        "undefined parameter 'gian' in 'x1.e1'",
        Some("did you mean 'gain'?"),
    );
    assert_eq!(e.source_line.as_deref(), Some("e1 out 0 in 0 {gian}"));
}

/// Recursive `.include`s (through two files, or of the deck itself) are errors.
#[test]
fn recursive_include() {
    let e = match load_netlist(&data("rec_top.cir"), &[]) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    };
    assert!(e.message.starts_with("recursive .include: "), "{e}");
    assert!(e.message.contains("rec_top.cir -> "), "{e}");
    assert!(e.message.ends_with("rec_two.inc -> ") || e.message.contains("rec_one.inc"));
    assert!(e.loc.file.ends_with("rec_two.inc"), "{e}");
    assert_eq!((e.loc.line, e.loc.col), (2, 10));
    assert_eq!(
        e.hint.as_deref(),
        Some("a file may not include itself, directly or indirectly")
    );
    let e = match load_netlist(&data("self_include.cir"), &[]) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    };
    assert!(e.message.starts_with("recursive .include: "), "{e}");
    assert_eq!((e.loc.line, e.loc.col), (4, 10));
}

/// Self-instantiation is caught: a chain by the depth limit, a fan-out (which would
/// double at every level) by the element limit, before anything is built.
#[test]
fn recursive_and_exploding_subcircuits() {
    let e = err("t\nv1 a 0 1\nx1 a rec\n.subckt rec p\nr1 p 0 1k\nxr p rec\n.ends\n");
    assert_eq!(
        e.message,
        format!(
            "subcircuit nesting deeper than {MAX_DEPTH} levels at '{}xr': recursive instantiation of 'rec'?",
            "x1.".to_string() + &"xr.".repeat(MAX_DEPTH - 1)
        )
    );
    assert_eq!((e.loc.line, e.loc.col), (6, 1));

    let started = std::time::Instant::now();
    let e =
        err("t\nv1 a 0 1\nx1 a 0 rec\n.subckt rec p q\nxa p m rec\nxb m q rec\nr1 p q 1k\n.ends\n");
    check(
        &e,
        (3, 1, 2),
        &format!(
            "instance 'x1' of subcircuit 'rec' expands to more than {MAX_ELEMENTS} elements and instances"
        ),
        Some(
            "'rec' instantiates itself (directly or through other subcircuits), so its expansion never ends",
        ),
    );
    // No recursion: 30 levels of two instances each is 2^30 resistors.
    let mut text = String::from("t\nv1 a 0 1\nxtop a 0 s0\n");
    for k in 0..30 {
        text.push_str(&format!(
            ".subckt s{k} p q\nxa p m s{n}\nxb m q s{n}\n.ends\n",
            n = k + 1
        ));
    }
    text.push_str(".subckt s30 p q\nr1 p q 1k\n.ends\n");
    let e = err(&text);
    assert_eq!(
        e.message,
        format!(
            "instance 'xtop' of subcircuit 's0' expands to more than {MAX_ELEMENTS} elements and instances"
        )
    );
    assert_eq!(e.hint.as_deref(), Some("'s0' is defined at t.cir:4:1"));
    assert!(started.elapsed().as_secs() < 10, "{:?}", started.elapsed());
    // 2^10 of them is fine.
    let text = text.replace("xtop a 0 s0", "xtop a 0 s20");
    let el = load_str(&text, "t.cir", &[]).unwrap();
    assert_eq!(el.circuit.devices().len(), 1 + 1024);
}
