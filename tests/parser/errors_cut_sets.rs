//! Cut sets of current sources (and capacitors) are errors before solving,
//! naming the nodes and the elements: exact messages and locations.

use resona::load::load_str;
use resona::netlist::NetlistError;

fn err(text: &str) -> NetlistError {
    match load_str(text, "t.cir", &[]) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

const SERIES_HINT: &str = "connect these nodes to the rest of the circuit through a resistor (e.g. 1G in parallel with a current source)";
const DC_HINT: &str = "add a DC path, e.g. a large resistor (1G) from one of these nodes to 0";

#[track_caller]
fn check(text: &str, line: u32, message: &str, hint: &str) {
    let e = err(text);
    assert_eq!(e.message, message, "{e}");
    assert_eq!(e.loc.line, line, "{e}");
    assert_eq!(e.hint.as_deref(), Some(hint), "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("t.cir:{line}:1: error: {message}")),
        "{e}"
    );
}

const SUPPLY: &str = "t\nv1 x 0 1\nr0 x 0 1k\n";

#[test]
fn current_sources_in_series() {
    check(
        &format!("{SUPPLY}i1 x a 1m\ni2 a 0 2m\n"),
        4,
        "node 'a' is joined to the rest of the circuit only through current sources 'i1', 'i2', which are in series: Kirchhoff's current law forces their currents to be equal and nothing fixes the voltage",
        SERIES_HINT,
    );
    // Inside a subcircuit: hierarchical names, located at the definition.
    check(
        &format!("{SUPPLY}x1 x y cs\nr9 y 0 1k\n.subckt cs p q\ni1 p m 1m\ni2 m q 1m\n.ends\n"),
        7,
        "node 'x1.m' is joined to the rest of the circuit only through current sources 'x1.i1', 'x1.i2', which are in series: Kirchhoff's current law forces their currents to be equal and nothing fixes the voltage",
        SERIES_HINT,
    );
    // A VCCS output is a current source too.
    check(
        &format!("{SUPPLY}g1 a 0 x 0 1m\ni1 x a 1m\n"),
        4,
        "node 'a' is joined to the rest of the circuit only through current sources 'g1', 'i1', which are in series: Kirchhoff's current law forces their currents to be equal and nothing fixes the voltage",
        SERIES_HINT,
    );
}

#[test]
fn node_touched_only_by_current_sources_or_capacitors() {
    check(
        &format!("{SUPPLY}i1 x a 1m\n"),
        4,
        "node 'a' is joined to the rest of the circuit only through current source 'i1': its current has no return path and nothing fixes the voltage",
        SERIES_HINT,
    );
    check(
        &format!("{SUPPLY}i1 x a 1m\nc1 a b 1n\nr1 b 0 1k\n"),
        4,
        "node 'a' is joined to the rest of the circuit only through current sources and capacitors ('i1', 'c1'), a cut set with no DC path: the operating point is undetermined",
        DC_HINT,
    );
}

#[test]
fn cut_set_of_several_nodes() {
    // a–b joined by a resistor, and to the rest only by three current sources.
    check(
        &format!("{SUPPLY}i1 x a 1m\nr1 a b 1k\ni2 b 0 2m\ni3 b x 1m\n"),
        4,
        "nodes 'a', 'b' are joined to the rest of the circuit only through current sources 'i1', 'i2', 'i3', a cut set: Kirchhoff's current law fixes the sum of their currents and nothing fixes the voltages",
        SERIES_HINT,
    );
    // The same island held by a capacitor: no DC solution. Nodes are named
    // in the order the netlist first uses them.
    check(
        &format!("{SUPPLY}c9 b 0 1n\ni1 x a 1m\nr1 a b 1k\ni2 b 0 2m\n"),
        5,
        "nodes 'b', 'a' are joined to the rest of the circuit only through current sources and capacitors ('c9', 'i1', 'i2'), a cut set with no DC path: the operating point is undetermined",
        DC_HINT,
    );
}

#[test]
fn legitimate_current_sources_and_capacitors_pass() {
    for ok in [
        // A current source into a resistor, a Norton source, a cap across a source.
        format!("{SUPPLY}i1 0 a 1m\nr1 a 0 1k\n"),
        format!("{SUPPLY}i1 x a 1m\nr1 a 0 1k\nc1 a x 1n\n"),
        format!("{SUPPLY}i1 x a 1m\ni2 a 0 1m\nr1 a 0 1meg\n"),
        // Capacitors in series with a resistive path across them.
        format!("{SUPPLY}c1 x a 1n\nc2 a 0 1n\nr1 a 0 1k\n"),
    ] {
        if let Err(e) = load_str(&ok, "t.cir", &[]) {
            panic!("{ok}\nrejected: {e}");
        }
    }
}
