//! Parse + elaborate never panic, hang or blow up: random but plausible netlists
//! (element mixes, nested and recursive subcircuits, parameters with huge, tiny, NaN and
//! infinite values, `.func`s, directives), very long lines and random bytes all end in
//! Ok or Err, each within a time bound.

use proptest::prelude::*;
use resona::elaborate::{MAX_ELEMENTS, elaborate};
use resona::netlist::{ParseOptions, parse_bytes, parse_str};
use std::time::{Duration, Instant};

/// Time allowed for one case (debug build, shared machine).
const CASE_LIMIT: Duration = Duration::from_secs(3);

fn opts() -> ParseOptions {
    ParseOptions {
        include_dirs: vec!["/nonexistent-resona-dir".into()],
    }
}

/// Parses and elaborates; Ok or Err are both fine, and so is any message.
#[track_caller]
fn run(text: &str) -> Result<(), String> {
    let started = Instant::now();
    let r = match parse_str(text, "prop.cir", &opts()) {
        Ok(deck) => elaborate(&deck).map(|el| {
            assert!(el.circuit.devices().len() <= MAX_ELEMENTS);
        }),
        Err(e) => Err(e),
    };
    let took = started.elapsed();
    if took > CASE_LIMIT {
        return Err(format!("took {took:?} for:\n{text}"));
    }
    if let Err(e) = r {
        // Every error renders, with a location in the netlist.
        let shown = e.to_string();
        if !shown.starts_with("prop.cir") && !shown.starts_with("/nonexistent") {
            return Err(format!("error without location: {shown}\nfor:\n{text}"));
        }
    }
    Ok(())
}

const NODES: &[&str] = &["0", "gnd", "a", "b", "c", "out", "in", "x1.a", "vcc", "n1"];

/// Values that elaborate (most of the time: `p2/p1` needs p1 nonzero).
const BENIGN: &[&str] = &[
    "1k",
    "1",
    "2.2u",
    "{p1}",
    "{p1*p2}",
    "{p2/p1}",
    "{f(2)}",
    "{g(p1, 3)}",
    "{pi}",
    "{p1 > 1 ? 1k : 2k}",
    "1meg",
    "3mil",
    "96.4nF",
    "{k}",
];

/// Values that are often invalid.
const VALUES: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "1e-308",
    "1e999",
    "1e-999",
    "{1/0}",
    "{0/0}",
    "{sqrt(-1)}",
    "{log(0)}",
    "{exp(710)}",
    "{p1}",
    "{p1*p2}",
    "{p2/p1}",
    "{undefined}",
    "{f(2)}",
    "{g(p1, 3)}",
    "{-p1}",
    "{pi}",
    "{temp}",
    "{p1 > 1 ? 1k : 2k}",
    "1meg",
    "3mil",
    "96.4nF",
    "{1e200*1e200}",
    "{-1e-320}",
    "nan",
    "inf",
];

const PARAM_VALUES: &[&str] = &[
    "1",
    "0",
    "1e300",
    "1e-300",
    "{1/0}",
    "{0/0}",
    "{p1+1}",
    "{p2*2}",
    "{p3}",
    "{f(p1)}",
    "{sqrt(-p1)}",
    "-5",
];

/// One random element line; `subs` holds the pin counts of the subcircuits `s0`, `s1`, ...
/// that instances mostly refer to (with the right pin count, mostly).
fn element(kind: u8, k: usize, n: [usize; 4], v: [usize; 3], sub: usize, subs: &[usize]) -> String {
    let node = |i: usize| NODES[n[i] % NODES.len()];
    // Mostly benign values, so that a good share of the netlists elaborate.
    let val = |i: usize| {
        if v[i] % 100 < 85 {
            BENIGN[(v[i] / 100) % BENIGN.len()]
        } else {
            VALUES[(v[i] / 100) % VALUES.len()]
        }
    };
    let (a, b, c, d) = (node(0), node(1), node(2), node(3));
    // A controlling source: the supply (present when the netlist is grounded) or v0..v3.
    let vsrc = |x: usize| match x % 8 {
        0..4 => "vsupply".to_string(),
        n => format!("v{}", n - 4),
    };
    match kind % 16 {
        0 => format!("r{k} {a} {b} {}", val(0)),
        1 => format!("c{k} {a} {b} {} ic={}", val(0), val(1)),
        2 => format!("l{k} {a} {b} {}", val(0)),
        3 => format!(
            "v{k} {a} {b} dc {} sin({} {} {})",
            val(0),
            val(1),
            val(2),
            val(0)
        ),
        4 => format!(
            "v{k} {a} {b} pulse({} {} 0 {} {} {} {})",
            val(0),
            val(1),
            val(2),
            val(0),
            val(1),
            val(2)
        ),
        5 => format!("i{k} {a} {b} pwl(0 {} {} {}) r=0", val(0), val(1), val(2)),
        6 => format!(
            "i{k} {a} {b} exp({} {} {} {})",
            val(0),
            val(1),
            val(2),
            val(0)
        ),
        7 => format!("e{k} {a} {b} {c} {d} {}", val(0)),
        8 => format!("g{k} {a} {b} {c} {d} {}", val(0)),
        9 => format!("f{k} {a} {b} {} {}", vsrc(v[1]), val(0)),
        10 => format!("h{k} {a} {b} {} {}", vsrc(v[1]), val(0)),
        11 => format!("b{k} {a} {b} v={{v({c})*{} + time}}", val(0)),
        12 => format!("b{k} {a} {b} i={{i({}) / {}}}", vsrc(v[1]), val(0)),
        13 => format!("e{k} {a} {b} value={{v({c},{d})*{}}}", val(0)),
        _ if subs.is_empty() && !v[1].is_multiple_of(8) => format!("r{k} {a} {b} {}", val(0)),
        _ => {
            let (sub, pins) = match subs.get(sub) {
                Some(&p) if !v[0].is_multiple_of(8) => (sub, p),
                _ => (sub, v[0] % 4),
            };
            let nodes: Vec<&str> = (0..pins).map(|i| node(i % 4)).collect();
            let p = match v[2] % 8 {
                5 => format!(" k={}", val(0)),
                6 => format!(" params: k={} j={}", val(0), val(1)),
                7 => " nope=1".to_string(),
                _ => String::new(),
            };
            format!("x{k} {} s{sub}{p}", nodes.join(" "))
        }
    }
}

type ElementSeed = (u8, [usize; 4], [usize; 3], usize, usize);

fn elements(max: usize) -> impl Strategy<Value = Vec<ElementSeed>> {
    proptest::collection::vec(
        (
            any::<u8>(),
            any::<[usize; 4]>(),
            any::<[usize; 3]>(),
            0usize..4,
            0usize..4,
        ),
        0..max,
    )
}

fn render(seeds: &[ElementSeed], subs: &[usize], out: &mut String) {
    for (k, &(kind, n, v, sub, _)) in seeds.iter().enumerate() {
        out.push_str(&element(kind, k, n, v, sub % subs.len().max(1), subs));
        out.push('\n');
    }
}

/// Directives that elaborate.
const GOOD_DIRECTIVES: &[&str] = &[
    ".tran 1u 1m",
    ".tran {p1*1u} {p2*1m} 0 {1u}",
    ".op",
    ".options reltol=1e-4 method=gear",
    ".options nopage abstol=1p",
    ".save v(a) all",
    ".temp 50",
    ".global vcc",
    ".nodeset v(a)=1",
];

/// Directives, many of them invalid.
const DIRECTIVES: &[&str] = &[
    ".tran 1u 1m",
    ".tran 0 1m",
    ".tran 1u -1m",
    ".tran {p1} {p2} 0 {p3}",
    ".tran 1e-300 1e300",
    ".tran 1u 1m 2m uic",
    ".op",
    ".options reltol=1e-4 method=gear",
    ".options reltl=1",
    ".options reltol={0/0}",
    ".options itl4=1e300",
    ".options gmin=-1 nopage",
    ".options method=euler",
    ".ic v(a)=1 v(b)={p1}",
    ".ic v(zz)=1",
    ".save v(a) v(b,c) i(v0) all",
    ".save v(nope)",
    ".temp {1/0}",
    ".temp -300",
    ".global vcc",
    ".nodeset v(a)=1",
    ".four 1k v(a)",
    ".func f(x) {f(x)+1}",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Random element mixes with parameters, functions, subcircuits (nested,
    /// self-instantiating, fanning out) and directives.
    #[test]
    fn plausible_netlists(
        params in proptest::collection::vec(0usize..8 * PARAM_VALUES.len(), 3..5),
        top in elements(14),
        subs in proptest::collection::vec((1usize..4, elements(6), 0usize..PARAM_VALUES.len(), any::<bool>()), 0..4),
        dirs in proptest::collection::vec(0usize..4 * DIRECTIVES.len(), 0..6),
        nest in any::<bool>(),
        grounded in any::<bool>(),
    ) {
        // One directive in four from the wild list.
        let dirs: Vec<&str> = dirs
            .iter()
            .map(|&d| match DIRECTIVES.get(d) {
                Some(w) => *w,
                None => GOOD_DIRECTIVES[d % GOOD_DIRECTIVES.len()],
            })
            .collect();
        let mut text = String::from("random netlist\n.func f(x) {x*p1}\n.func g(x, y) {x + f(y)}\n");
        for (i, p) in params.iter().enumerate() {
            // Seven in eight are plain numbers.
            let v = PARAM_VALUES.get(*p).copied().unwrap_or(["1", "2", "1k"][p % 3]);
            text.push_str(&format!(".param p{} = {}\n", i + 1, v));
        }
        if grounded {
            // Every node gets a DC path, so more netlists get past the structure check.
            text.push_str(".param k=1\nvsupply in 0 1\n");
            for n in &NODES[2..] {
                text.push_str(&format!("rg_{} {n} 0 1meg\n", n.replace('.', "_")));
            }
        }
        for d in &dirs {
            // `.func` must come before its uses.
            if d.starts_with(".func") {
                text.push_str(d);
                text.push('\n');
            }
        }
        let pin_counts: Vec<usize> = subs.iter().map(|s| s.0).collect();
        render(&top, &pin_counts, &mut text);
        for (i, (npins, body, pv, with_params)) in subs.iter().enumerate() {
            let pins: Vec<String> = (0..*npins).map(|k| ["a", "b", "c", "in"][k].to_string()).collect();
            let header = if *with_params {
                format!(".subckt s{i} {} params: k={} j=2\n", pins.join(" "), PARAM_VALUES[*pv])
            } else {
                format!(".subckt s{i} {}\n", pins.join(" "))
            };
            text.push_str(&header);
            if nest && i == 0 {
                // A nested definition that shadows a top-level one.
                text.push_str(".subckt s1 a\nr1 a 0 {k}\n.ends s1\n");
            }
            render(body, &pin_counts, &mut text);
            text.push_str(&format!(".ends s{i}\n"));
        }
        for d in &dirs {
            if !d.starts_with(".func") {
                text.push_str(d);
                text.push('\n');
            }
        }
        text.push_str(".end\n");
        prop_assert!(run(&text).is_ok(), "{}", run(&text).unwrap_err());
    }

    /// Arbitrary bytes through parse and elaborate.
    #[test]
    fn random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        if let Ok(deck) = parse_bytes(&bytes, "bytes.cir", &opts()) {
            let _ = elaborate(&deck);
        }
    }

    /// Random lines made of netlist-ish characters (most fail to parse; those that
    /// parse must elaborate or fail cleanly).
    #[test]
    fn random_lines(lines in proptest::collection::vec("[rclvieghfbxRCLVX][0-9]? [a-c0] [a-c0] [-+*/(){}a-z0-9 .=]{0,20}", 0..12)) {
        let text = format!("t\n{}\n", lines.join("\n"));
        prop_assert!(run(&text).is_ok(), "{}", run(&text).unwrap_err());
    }
}

/// Subcircuits that instantiate each other in every combination: chains, cycles and
/// fan-outs, all stopped quickly by the depth or element limits.
#[test]
fn recursive_instantiation_patterns() {
    for fanout in 1..=3 {
        for cycle in 1..=3 {
            let mut text = String::from("t\nv1 a 0 1\nx1 a s0\n");
            for i in 0..cycle {
                text.push_str(&format!(".subckt s{i} p\nr1 p 0 1k\n"));
                for k in 0..fanout {
                    text.push_str(&format!("x{k} p s{}\n", (i + 1) % cycle));
                }
                text.push_str(".ends\n");
            }
            let started = Instant::now();
            let deck = parse_str(&text, "t.cir", &opts()).unwrap();
            let e = elaborate(&deck).expect_err("recursion must fail");
            assert!(
                e.message.contains("nesting deeper than")
                    || e.message.contains("expands to more than"),
                "{e}"
            );
            assert!(started.elapsed() < CASE_LIMIT, "{:?}", started.elapsed());
        }
    }
    // Two subcircuits each instantiating both: 2^64 paths, not 2^64 steps.
    let text = "t\nv1 a 0 1\nx1 a s0\n\
                .subckt s0 p\nxa p s0\nxb p s1\n.ends\n\
                .subckt s1 p\nxa p s1\nxb p s0\n.ends\n";
    let started = Instant::now();
    let e = elaborate(&parse_str(text, "t.cir", &opts()).unwrap()).unwrap_err();
    assert!(e.message.contains("expands to more than"), "{e}");
    assert!(started.elapsed() < CASE_LIMIT, "{:?}", started.elapsed());
    // Empty subcircuits fanning out still count their instances.
    let mut text = String::from("t\nv1 a 0 1\nr1 a 0 1\nxtop a e0\n");
    for k in 0..40 {
        text.push_str(&format!(
            ".subckt e{k} p\nxa p e{n}\nxb p e{n}\n.ends\n",
            n = k + 1
        ));
    }
    text.push_str(".subckt e40 p\n.ends\n");
    let started = Instant::now();
    let e = elaborate(&parse_str(&text, "t.cir", &opts()).unwrap()).unwrap_err();
    assert!(e.message.contains("expands to more than"), "{e}");
    assert!(started.elapsed() < CASE_LIMIT, "{:?}", started.elapsed());
}

/// `.func`s that call themselves, or double their calls at every level, are stopped.
#[test]
fn runaway_functions() {
    let text = "t\n.func f(x) {x}\n.func f(x) {f(x)+1}\n.param a={f(1)}\nv1 a 0 1\nr1 a 0 {a}\n";
    let e = elaborate(&parse_str(text, "t.cir", &opts()).unwrap()).unwrap_err();
    assert!(
        e.message.starts_with("function calls nested more than"),
        "{e}"
    );
    let mut text = String::from("t\n.func f0(x) {x}\n");
    for k in 1..=40 {
        text.push_str(&format!(".func f{k}(x) {{f{j}(x)+f{j}(x)}}\n", j = k - 1));
    }
    text.push_str("v1 a 0 1\nr1 a 0 {f40(1)}\n");
    let started = Instant::now();
    let e = elaborate(&parse_str(&text, "t.cir", &opts()).unwrap()).unwrap_err();
    assert!(
        e.message.starts_with("function calls nested more than"),
        "{e}"
    );
    assert!(started.elapsed() < CASE_LIMIT, "{:?}", started.elapsed());
    // Ten levels (1024 calls) is fine.
    let text = text.replace("{f40(1)}", "{f10(1)}");
    let el = elaborate(&parse_str(&text, "t.cir", &opts()).unwrap()).unwrap();
    assert_eq!(el.circuit.devices().len(), 2);
}

/// Very long lines: many nodes, long names, long expressions, many parameters.
#[test]
fn very_long_lines() {
    let n = 20_000;
    // An instance with many pins.
    let pins: Vec<String> = (0..n).map(|i| format!("p{i}")).collect();
    let nodes: Vec<String> = (0..n).map(|i| format!("n{i}")).collect();
    let mut text = format!(
        "t\nv1 n0 0 1\n.subckt wide {}\nr1 p0 0 1k\n.ends\nx1 {} wide\n",
        pins.join(" "),
        nodes.join(" ")
    );
    check_bounded(&text);
    // And with a pin missing.
    text = text.replace(" wide\n", "\n");
    check_bounded(&text);
    // A 100k-character name.
    let long = "n".repeat(100_000);
    check_bounded(&format!("t\nv1 {long} 0 1\nr1 {long} 0 1k\n"));
    // A long flat sum (the parser bounds nesting depth) and a long product of params.
    let sum = vec!["1"; 5000].join("+");
    check_bounded(&format!("t\nv1 a 0 1\nr1 a 0 {{{sum}}}\n"));
    let params: Vec<String> = (0..2000).map(|i| format!("q{i}={}", i + 1)).collect();
    let prod: Vec<String> = (0..2000).map(|i| format!("q{i}")).collect();
    check_bounded(&format!(
        "t\n.param {}\nv1 a 0 1\nr1 a 0 {{{}}}\n",
        params.join(" "),
        prod.join("*")
    ));
    // Parameters defined in reverse dependency order (each needs the next one).
    let chain: Vec<String> = (0..500)
        .map(|i| format!(".param c{i}={{c{}+1}}", i + 1))
        .collect();
    check_bounded(&format!(
        "t\n{}\n.param c500=0\nv1 a 0 1\nr1 a 0 {{c0+1}}\n",
        chain.join("\n")
    ));
    // A long PWL.
    let pts: Vec<String> = (0..20_000).map(|i| format!("{i}u {}", i % 7)).collect();
    check_bounded(&format!(
        "t\nv1 a 0 pwl({})\nr1 a 0 1k\n.tran 1u 1m\n",
        pts.join(" ")
    ));
}

#[track_caller]
fn check_bounded(text: &str) {
    let started = Instant::now();
    let r = parse_str(text, "long.cir", &opts()).map(|d| elaborate(&d).map(|_| ()));
    let took = started.elapsed();
    assert!(took < Duration::from_secs(10), "took {took:?}");
    if let Ok(Err(e)) | Err(e) = r {
        let _ = e.to_string();
    }
}
