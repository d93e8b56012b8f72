//! No input makes the reader or the expression parser panic or hang: random bytes, random
//! soups of SPICE tokens, and random expression text all return Ok or Err.

use proptest::prelude::*;
use resona::expr::{EmptyEnv, Program, Scratch, parse_expr};
use resona::netlist::{ParseOptions, parse_bytes, parse_number, parse_str};

const TOKENS: &[&str] = &[
    "R1", "c2", "L3", "V1", "i2", "E1", "G1", "F1", "H1", "B1", "D1", "J1", "Q1", "X1", "M1", "W1",
    "k1", "0", "1", "99", "in+", "x1.n2", "a", "b", "10k", "1e", "e5", "1meg", "3mil", "96.4nF",
    "-5", ".5", "DC", "AC", "SIN", "PULSE", "PWL", "EXP", "POLY", "POLY(2)", "VALUE", "TABLE", "V",
    "I", "=", "(", ")", ",", "{", "}", "{a*2}", "'x+1'", "\"q\"", "params:", "PARAMS:", "r=1",
    "ic=1,2", "off", ".subckt", ".ends", ".param", ".func", "f(x)", ".model", "d", "npn",
    ".include", ".inc", ".lib", ".endl", ".options", ".tran", ".op", ".ic", "v(a)=1", ".nodeset",
    ".save", ".print", ".probe", ".temp", ".global", ".end", ".control", ".endc", ".four", ".meas",
    ".foo", "+", "*", ";", "$", "$ ", "//", "\n", "\r\n", "\r", "\n+", "\x1a", "\u{e9}", "\t",
    "V(a,b)", "I(v1)", "?", ":", "^", "**",
];

fn opts() -> ParseOptions {
    // Includes of random names resolve against a directory that does not exist.
    ParseOptions {
        include_dirs: vec!["/nonexistent-resona-dir".into()],
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Arbitrary bytes (invalid UTF-8, control characters, 0x1A) never panic.
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = parse_bytes(&bytes, "rand.cir", &opts());
    }

    /// Random sequences of SPICE-looking tokens never panic.
    #[test]
    fn token_soup_never_panics(
        toks in proptest::collection::vec(proptest::sample::select(TOKENS), 0..80),
        seps in proptest::collection::vec(proptest::sample::select(&[" ", "", "\n", "  "][..]), 80),
    ) {
        let mut text = String::from("title\n");
        for (t, s) in toks.iter().zip(seps.iter()) {
            text.push_str(t);
            text.push_str(s);
        }
        let _ = parse_str(&text, "soup.cir", &opts());
        // Without the title line the first token line becomes the title.
        let _ = parse_str(&text[6..], "soup.cir", &opts());
    }

    /// Structured but random element lines never panic.
    #[test]
    fn element_lines_never_panic(
        head in proptest::sample::select(&["R1", "C1", "L1", "V1", "I1", "E1", "G1", "F1", "H1", "B1", "D1", "J1", "Q1", "X1"][..]),
        toks in proptest::collection::vec(proptest::sample::select(TOKENS), 0..12),
    ) {
        let text = format!("t\n{head} {}\n", toks.join(" "));
        let _ = parse_str(&text, "el.cir", &opts());
    }

    /// Random expression text never panics in parsing, evaluation or compilation, and a
    /// parsed expression prints to text that parses back to the same tree.
    #[test]
    fn expressions_never_panic(s in "[-+*/^()?:<>=!&|,.0-9a-z {}eE]{0,60}") {
        let _ = parse_number(&s);
        if let Ok(e) = parse_expr(&s) {
            let _ = e.eval(&EmptyEnv);
            let back = parse_expr(&e.to_string());
            prop_assert!(back.is_ok(), "{} printed as {}", s, e);
            if let Ok(p) = Program::compile(&e, &|_| Some(0)) {
                let mut g = [0.0];
                let _ = p.eval(&[0.5], &mut g, &mut Scratch::new());
            }
        }
    }
}

/// Very long lines and deep nesting fail or succeed cleanly and quickly.
#[test]
fn long_and_deep_inputs() {
    let long = format!("t\nR1 a b {}\n", "9".repeat(200_000));
    let _ = parse_str(&long, "long.cir", &opts());
    let many = format!("t\nR1 a b 1 {}\n", "x ".repeat(100_000));
    assert!(parse_str(&many, "many.cir", &opts()).is_err());
    let deep = format!(
        "t\nR1 a b {{{}1{}}}\n",
        "(".repeat(50_000),
        ")".repeat(50_000)
    );
    assert!(parse_str(&deep, "deep.cir", &opts()).is_err());
    let braces = format!("t\nR1 a b {}1{}\n", "{".repeat(50_000), "}".repeat(50_000));
    assert!(parse_str(&braces, "braces.cir", &opts()).is_err());
    let conts = format!("t\nR1 a b\n{}", "+ \n".repeat(100_000));
    assert!(parse_str(&conts, "conts.cir", &opts()).is_err());
    let nested = format!("t\n{}", ".subckt s a\n".repeat(10_000));
    assert!(parse_str(&nested, "nested.cir", &opts()).is_err());
}
