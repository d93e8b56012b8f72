//! POLY(n) controlled sources (E, G, F, H; both coefficient layouts), PSpice
//! TABLE and VALUE with TEMP, and `.include` inside `.subckt` and `.lib`
//! sections, end to end through operating points (exact to round-off: the
//! circuits are solved by Newton to reltol = 1e-12).

use resona::analysis::{System, operating_point};
use resona::elaborate::elaborate;
use resona::load::load_netlist;
use resona::netlist::{ParseOptions, parse_str};

fn solve(text: &str) -> (resona::circuit::Circuit, Vec<f64>) {
    let deck = parse_str(text, "t.cir", &ParseOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let el = elaborate(&deck).unwrap_or_else(|e| panic!("{e}"));
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    (sys.into_circuit(), op.x)
}

fn v(c: &resona::circuit::Circuit, x: &[f64], n: &str) -> f64 {
    x[c.node(n).unwrap_or_else(|| panic!("no node {n}"))]
}

fn close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
}

#[test]
fn poly_sources_follow_spice2_term_order() {
    let (a, b) = (1.5, -0.7);
    let text = format!(
        "poly\nVA a 0 {a}\nVB b 0 {b}\n\
         E1 e1 0 POLY(2) (a,0) (b,0) 0.5 1 2 3 4 5\n\
         E2 e2 0 POLY(2) a 0 b 0 (0.5, 1, 2, 3, 4, 5)\n\
         G1 0 g1 POLY(1) (a,0) (0,2,1)\nRG g1 0 1\n\
         F1 0 f1 POLY(2) VA VB 0 1m 2m 0 3m\nRF f1 0 1k\n\
         H1 h1 0 POLY(1) VA 0 1k\n\
         E3 e3 0 POLY(1) (a,0) 2.5\n\
         RA a 0 1k\nRB b 0 2k\n\
         .options reltol=1e-12\n.end\n"
    );
    let (c, x) = solve(&text);
    let want = 0.5 + a + 2.0 * b + 3.0 * a * a + 4.0 * a * b + 5.0 * b * b;
    close(v(&c, &x, "e1"), want);
    close(v(&c, &x, "e2"), want);
    close(v(&c, &x, "g1"), 2.0 * a + a * a);
    // Source currents: VA carries −a/1k (into RA through the source), VB −b/2k.
    let (ia, ib) = (x[c.branch("va").unwrap()], x[c.branch("vb").unwrap()]);
    close(
        v(&c, &x, "f1"),
        1e3 * (1e-3 * ia + 2e-3 * ib + 3e-3 * ia * ib),
    );
    close(v(&c, &x, "h1"), 1e3 * ia);
    close(v(&c, &x, "e3"), 2.5 * a);
}

#[test]
fn table_and_value_with_temp() {
    let text = "abm\n.temp 50\nVIN in 0 0.25\n\
                E1 t1 0 TABLE {V(in)*4} = (0,0) (1,10) (2,15)\n\
                E2 t2 0 TABLE {V(in)-5} = (0,0) (1,10)\n\
                E3 t3 0 TABLE {V(in)+5} = (0,0) (1,10)\n\
                G1 0 g TABLE {V(in)} (0,0) (0.5,1m)\nRG g 0 1k\n\
                E4 tv 0 VALUE = {TEMP/100 + tanh(V(in))}\n\
                .options reltol=1e-12\n.end\n";
    let (c, x) = solve(text);
    close(v(&c, &x, "t1"), 10.0); // x = 1 exactly on a point
    close(v(&c, &x, "t2"), 0.0); // clamped below
    close(v(&c, &x, "t3"), 10.0); // clamped above
    close(v(&c, &x, "g"), 0.5); // 0.5 mA into 1k
    close(v(&c, &x, "tv"), 0.5 + 0.25f64.tanh());
}

/// `.include` inside a `.subckt` and a `.lib` section, with a model card
/// and a semiconductor inside the included file.
#[test]
fn include_inside_subckt_and_lib_sections() {
    let dir = std::env::temp_dir().join(format!("resona-incl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("body.inc"),
        "R1 a mid 1k\nD1 mid b dm\n.model dm D(IS=1e-14)\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("parts.lib"),
        ".lib fast\n.subckt half a b\nR1 a b 1k\nR2 b 0 1k\n.ends\n.endl fast\n.lib slow\n.subckt half a b\nR1 a b 9k\nR2 b 0 1k\n.ends\n.endl slow\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("top.cir"),
        "top\n.subckt chain a b\n.include body.inc\n.ends\n.lib parts.lib slow\nV1 in 0 5\nX1 in out chain\nRL out 0 1k\nX2 in h half\n.end\n",
    )
    .unwrap();
    let el = load_netlist(&dir.join("top.cir"), &[]).unwrap_or_else(|e| panic!("{e}"));
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap();
    let c = sys.circuit();
    let h = op.x[c.node("h").unwrap()];
    close(h, 0.5); // the 'slow' section: 9k/1k divider
    let out = op.x[c.node("out").unwrap()];
    assert!(out > 1.5 && out < 2.5, "diode chain output {out}");
    assert!(
        c.node("x1.d1#internal").is_none(),
        "no RS, no internal node"
    );
    std::fs::remove_dir_all(&dir).ok();
}
