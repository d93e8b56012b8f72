//! `.if / .elseif / .else / .endif` against tests/decks/cond: the ngspice-39 goldens of the
//! decks as written and of their variants (other parameter values, other `.lib` corners),
//! and the errors for blocks that do not close, conditions that cannot be read, and
//! overrides of a parameter a condition has read.

use crate::common;

use resona::run::{AnalysisResult, RunOptions, run_deck};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("resona-cond-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn cond(name: &str) -> PathBuf {
    common::root().join("tests/decks/cond").join(name)
}

/// Runs the deck's `.op`; its values by lowercase vector name.
fn op(deck: &Path, opts: RunOptions) -> Result<HashMap<String, f64>, String> {
    let report = run_deck(deck, opts, &mut ()).map_err(|e| e.to_string())?;
    let AnalysisResult::Op(op) = &report.results[0] else {
        panic!("{}: not an operating point", deck.display());
    };
    Ok(op.values.iter().cloned().collect())
}

/// `text` with the lines starting with `prefix` (any case) replaced by `with`.
fn replace_line(text: &str, prefix: &str, with: &str) -> String {
    (text.lines())
        .map(|l| {
            if l.to_ascii_lowercase().starts_with(prefix) {
                with
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// A `pr` golden line `name = value`.
fn golden_value(path: &Path, name: &str) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    (text.lines())
        .filter_map(|l| l.split_once('='))
        .find(|(n, _)| n.trim().eq_ignore_ascii_case(name))
        .map(|(_, v)| v.trim().parse().unwrap())
        .unwrap()
}

/// if_netlist.cir as written (MODE = 2) and with MODE, FINE set as in each row of
/// if_netlist.modes.txt (a nested `.if` inside the `.else`): v(out) equal to ngspice's to
/// 1e-12 V (a linear divider solved to round-off).
#[test]
fn if_netlist_matches_ngspice() {
    let deck = cond("if_netlist.cir");
    let got = op(&deck, RunOptions::default()).unwrap()["v(out)"];
    let want = golden_value(&cond("if_netlist.txt"), "v(out)");
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    let text = std::fs::read_to_string(&deck).unwrap();
    let (h, rows) = common::read_table(&cond("if_netlist.modes.txt"));
    assert_eq!(h, ["MODE", "FINE", "v(out)"]);
    let dir = scratch("modes");
    for row in &rows {
        let variant = replace_line(
            &text,
            ".param mode",
            &format!(".param MODE={} FINE={}", row[0], row[1]),
        );
        let p = dir.join("variant.cir");
        std::fs::write(&p, variant).unwrap();
        let got = op(&p, RunOptions::default()).unwrap()["v(out)"];
        assert!((got - row[2]).abs() < 1e-12, "{row:?}: {got}");
    }
    assert_eq!(rows.len(), 4);
    let _ = std::fs::remove_dir_all(&dir);
}

/// if_lib.cir reads the `slow` corner of models.lib, whose diode is chosen by `.if (HOT ==
/// 1)`; each corner and HOT of if_lib.corners.txt: v(a) equal to ngspice's to 1e-9 V (the
/// deck's vntol and reltol make Newton's test about 1e-10 V).
#[test]
fn if_inside_a_lib_section_matches_ngspice() {
    let deck = cond("if_lib.cir");
    let got = op(&deck, RunOptions::default()).unwrap()["v(a)"];
    let want = golden_value(&cond("if_lib.txt"), "v(a)");
    assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    let text = std::fs::read_to_string(&deck).unwrap();
    let table = std::fs::read_to_string(cond("if_lib.corners.txt")).unwrap();
    let dir = scratch("corners");
    std::fs::copy(cond("models.lib"), dir.join("models.lib")).unwrap();
    let mut checked = 0;
    for line in table.lines().skip(1) {
        let w: Vec<&str> = line.split_whitespace().collect();
        let (corner, hot, want): (&str, &str, f64) = (w[0], w[1], w[2].parse().unwrap());
        let variant = replace_line(&text, ".param hot", &format!(".param HOT={hot}"));
        let variant = replace_line(&variant, ".lib", &format!(".lib models.lib {corner}"));
        let p = dir.join("variant.cir");
        std::fs::write(&p, variant).unwrap();
        let got = op(&p, RunOptions::default()).unwrap()["v(a)"];
        assert!(
            (got - want).abs() < 1e-9,
            "{corner} HOT={hot}: {got} vs {want}"
        );
        checked += 1;
    }
    assert_eq!(checked, 3);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Blocks that do not close or open, a second `.else`, a condition that reads an undefined
/// parameter or a subcircuit's parameter: errors naming the file and line.
#[test]
fn malformed_blocks_are_errors() {
    let dir = scratch("errors");
    for (body, line, want) in [
        (".endif\n", 3, ".endif without a matching .if"),
        (".if (1)\nR2 a 0 1k\n", 3, "missing .endif"),
        (".if (1)\n.else\n.else\n.endif\n", 5, "after .else"),
        (".if (NOPE > 1)\n.endif\n", 3, "undefined parameter 'nope'"),
        (".if (P == 1\n.endif\n", 3, "bad condition"),
        (
            ".subckt s a params: K=1\n.if (K == 1)\nR1 a 0 1k\n.endif\n.ends\n",
            4,
            "a parameter of subcircuit 's'",
        ),
    ] {
        let p = dir.join("bad.cir");
        std::fs::write(
            &p,
            format!("t\n.param P=1\n{body}V1 a 0 1\nR1 a 0 1k\n.op\n.end\n"),
        )
        .unwrap();
        let e = op(&p, RunOptions::default()).unwrap_err();
        assert!(e.contains(want), "{body}: {e}");
        assert!(e.contains(&format!("bad.cir:{line}")), "{body}: {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--param MODE=1` on a deck whose `.if` read MODE is an error naming the `.if` line (the
/// branch was chosen when the deck was read).
#[test]
fn overriding_a_condition_parameter_is_an_error() {
    let deck = cond("if_netlist.cir");
    let opts = RunOptions {
        params: vec![("mode".into(), 1.0)],
        ..RunOptions::default()
    };
    let e = op(&deck, opts).unwrap_err();
    assert!(
        e.contains("'mode' chooses an .if branch") && e.contains("if_netlist.cir:8"),
        "{e}"
    );
}
