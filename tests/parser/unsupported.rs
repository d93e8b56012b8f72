//! Nothing is skipped in silence: directives and `.control` blocks Resona does not run are
//! listed by elaboration, refused by `check_supported` under the default policy and by
//! `resona run` (exit 1, naming the directive, file and line) unless
//! `--allow-unsupported` turns them into warnings.

use resona::elaborate::{UnsupportedPolicy, elaborate};
use resona::netlist::{ParseOptions, parse_str};
use std::path::PathBuf;

const DECK: &str = "ac deck\nV1 in 0 DC 1 AC 1\nR1 in out 1k\nC1 out 0 1u\n.op\n.noise v(out) v1 dec 10 1 1k\n.temp 0 50\n.control\nrun\n.endc\n";

/// Elaboration lists each unsupported item in netlist order; the default policy refuses
/// the first with its location, `Warn` lets the deck through.
#[test]
fn library_policy() {
    let deck = parse_str(DECK, "ac.cir", &ParseOptions::default()).unwrap();
    let el = elaborate(&deck).unwrap();
    let items: Vec<(&str, String)> = el
        .unsupported
        .iter()
        .map(|u| (u.directive.as_str(), u.loc.to_string()))
        .collect();
    assert_eq!(
        items,
        [
            (".noise", "ac.cir:6:1".to_string()),
            (".control", "ac.cir:8:1".to_string()),
        ]
    );
    assert_eq!(UnsupportedPolicy::default(), UnsupportedPolicy::Error);
    let e = el
        .check_supported(UnsupportedPolicy::default())
        .unwrap_err();
    assert_eq!(
        e.message,
        "'.noise' is not run by Resona (and 1 more unsupported directive)"
    );
    assert_eq!(e.loc.to_string(), "ac.cir:6:1");
    assert!(e.hint.unwrap().contains("--allow-unsupported"));
    assert!(el.check_supported(UnsupportedPolicy::Warn).is_ok());
    // The .temp list runs every temperature: it is the deck's (outermost) step.
    assert_eq!(el.steps.len(), 1);
    assert_eq!(el.steps[0].var, resona::elaborate::StepVariable::Temp);
    assert_eq!(el.steps[0].values, [0.0, 50.0]);
    // A deck of supported directives passes.
    let ok = parse_str(
        "t\nV1 a 0 1\nR1 a 0 1\n.op\n.temp 50\n",
        "ok.cir",
        &ParseOptions::default(),
    )
    .unwrap();
    let el = elaborate(&ok).unwrap();
    assert!(el.unsupported.is_empty());
    assert!(el.check_supported(UnsupportedPolicy::Error).is_ok());
}

/// Directives inside subcircuits count too.
#[test]
fn unsupported_inside_subckt() {
    let deck = parse_str(
        "t\n.subckt s a\nR1 a 0 1\n.four 1k v(a)\n.ends\nX1 n s\nV1 n 0 1\n",
        "s.cir",
        &ParseOptions::default(),
    )
    .unwrap();
    let el = elaborate(&deck).unwrap();
    assert_eq!(el.unsupported.len(), 1);
    assert_eq!(el.unsupported[0].loc.to_string(), "s.cir:4:1");
}

fn deck_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("resona-unsupported-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `resona run` refuses the deck by default (exit 1, the located message with the source
/// line and caret) and runs its `.op` with `--allow-unsupported`, warning about the rest.
/// (Without the `.control` block, which runs.)
#[test]
fn run_refuses_unless_allowed() {
    let p = deck_file("ac.cir", &DECK.replace(".control\nrun\n.endc\n", ""));
    let out = crate::common::resona().arg("run").arg(&p).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let want = format!(
        "{}:6:1: error: '.noise' is not run by Resona\n    6 | .noise v(out) v1 dec 10 1 1k\n      | ^^^^^^",
        p.display()
    );
    assert!(err.contains(&want), "{err}");
    assert!(out.stdout.is_empty());

    let out = crate::common::resona()
        .arg("run")
        .arg(&p)
        .arg("--allow-unsupported")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains(&format!(
            "{}:6:1: warning: '.noise' is not run by Resona",
            p.display()
        )),
        "{err}"
    );
    // The .temp list runs the .op at each temperature: one CSV row each.
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines,
        ["temp,v(in),v(out),i(v1)", "0,1e0,1e0,0", "5e1,1e0,1e0,0"],
        "{stdout}"
    );
    std::fs::remove_file(&p).ok();
}

/// A `.control` deck is checked before its block runs: an unsupported directive refuses
/// it as any deck (nothing printed), and a `.temp` list (runs the block cannot hold) is an
/// error naming the block.
#[test]
fn control_deck_is_checked_before_it_runs() {
    let p = deck_file("ctl.cir", DECK);
    let out = crate::common::resona().arg("run").arg(&p).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!(
            "{}:6:1: error: '.noise' is not run by Resona",
            p.display()
        )),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    let out = crate::common::resona()
        .arg("run")
        .arg(&p)
        .arg("--allow-unsupported")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains(&format!("{}:8:1:", p.display())), "{err}");
    assert!(err.contains(".temp list"), "{err}");
    std::fs::remove_file(&p).ok();
}
