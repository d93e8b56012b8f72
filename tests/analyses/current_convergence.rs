//! SPICE's device current convergence test (`.options currentcheck`).
//!
//! A diode with a 1 mΩ series resistance carries 1 A from a current source
//! into a 100 V node. The node test allows each node voltage to move by
//! RELTOL·100 V ≈ 0.1 V in the last iteration, four thermal voltages of the
//! junction: the node voltages can agree while the junction current is still
//! far from the 1 A that flows. The current test asks the diode's current
//! itself to agree to RELTOL with the previous linearisation's prediction.
//!
//! Expected values: the junction voltage is n·vt·ln(I/IS + 1) (closed form;
//! the series resistance only shifts the anode by I·RS and gmin·v is 1e-10 of
//! the current), so the diode current computed at the returned junction
//! voltage must be 1 A to RELTOL (1e-3) — the test's guarantee: the last
//! iteration's prediction error within RELTOL, and the returned solution a
//! Newton step beyond it. Without the test the same netlist returns a current
//! off by far more than RELTOL (asserted as > 10·RELTOL). Measured: with the
//! test 1 A to 7e-12 in 7 iterations; without it 1.528166 A after 3, the value
//! `ngspice -b` (version 39) also prints for this netlist (`@d1[id]`).

use resona::analysis::{System, operating_point};
use resona::devices::semiconductor::{BOLTZ, CHARGE};
use resona::elaborate::elaborate;
use resona::netlist::{ParseOptions, parse_str};

const IS: f64 = 1e-14;
const I: f64 = 1.0;

/// The diode current (A) at the operating point of the circuit with the
/// current test on or off, and the Newton iterations used.
fn diode_current(check: bool) -> (f64, usize) {
    let text = format!(
        "diode at 100 V\nI1 0 a {I}\nD1 a k dm\nV1 k 0 100\n.model dm D(IS={IS} RS=1m)\n\
         .options currentcheck={}\n.end\n",
        u8::from(check)
    );
    let deck =
        parse_str(&text, "test.cir", &ParseOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let el = elaborate(&deck).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(el.options.current_check, check);
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    let c = sys.circuit();
    let (ap, k) = (c.node("d1#internal").unwrap(), c.node("k").unwrap());
    let vt = BOLTZ / CHARGE * 300.15;
    let vj = op.x[ap] - op.x[k];
    (IS * ((vj / vt).exp() - 1.0), op.iterations)
}

#[test]
fn diode_current_converges_to_reltol_only_with_the_current_test() {
    let reltol = 1e-3;
    let (on, it_on) = diode_current(true);
    let (off, it_off) = diode_current(false);
    let (e_on, e_off) = ((on - I).abs() / I, (off - I).abs() / I);
    eprintln!(
        "current test on: {on:.9} A ({e_on:.2e}, {it_on} iterations); \
         off: {off:.9} A ({e_off:.2e}, {it_off} iterations)"
    );
    assert!(e_on <= reltol, "with the test: {on} A, error {e_on:.2e}");
    assert!(
        e_off > 10.0 * reltol,
        "without the test the node criterion alone was already accurate: {off} A"
    );
}
