//! The switch conformance decks (tests/decks/switch): `S` with an `SW` model and `W`
//! with a `CSW` model, run by `run_deck` and compared with their closed forms and their
//! ngspice-39 goldens (`*.out`) at the tolerances tests/decks/README.md states (each
//! repeated, with its reason, where it is used); and the errors of bad switch lines.

use crate::common;

use resona::measure::Measured;
use resona::run::{AnalysisResult, RunOptions, run_deck};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn deck(rel: &str) -> PathBuf {
    common::root().join("tests/decks").join(rel)
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-switch-decks-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// The value of each `.meas` line of a golden `.out` (`name = value ...`).
fn golden(rel: &str) -> HashMap<String, f64> {
    let text = std::fs::read_to_string(deck(rel)).unwrap();
    let mut g = HashMap::new();
    let mut inside = false;
    for l in text.lines() {
        if l.trim_start().starts_with("Measurements for") {
            inside = true;
            continue;
        }
        if let (true, Some((name, rest))) = (inside, l.split_once('=')) {
            let v = rest.split_whitespace().next().unwrap().parse().unwrap();
            g.insert(name.trim().to_string(), v);
        }
    }
    assert!(!g.is_empty(), "no measures in {rel}");
    g
}

/// Resona's `.meas tran` values of the deck at `path` (a `TRIG/TARG` gives targ − trig,
/// a `WHEN` its time, `FIND`/`MIN`/`MAX` their value).
fn measures(path: &Path) -> HashMap<String, f64> {
    let r = run_deck(path, RunOptions::default(), &mut ())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let t = r
        .results
        .iter()
        .find_map(|a| match a {
            AnalysisResult::Tran(t) => Some(t),
            _ => None,
        })
        .expect("a transient");
    assert!(t.error.is_none(), "{:?}", t.error);
    t.measures
        .iter()
        .map(|m| {
            let v = match m.outcome.as_ref() {
                Ok(Measured::When { at }) => *at,
                Ok(v) => v.value(),
                Err(e) => panic!("{}: {e}", m.name),
            };
            (m.name.clone(), v)
        })
        .collect()
}

fn rel_err(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

/// The relaxation oscillator's closed forms (deck comments): C charges through R1 from
/// 5 V against ROFF, discharges through RON, between VT − VH = 1.5 V and VT + VH = 3.5 V.
struct Relaxation {
    period: f64,
    t_low: f64,
    t_first: f64,
}

fn relaxation() -> Relaxation {
    let (r, c, ron, roff) = (10e3, 100e-9, 100.0, 1e9);
    let par = |a: f64, b: f64| a * b / (a + b);
    let (v1, tau1) = (5.0 * roff / (r + roff), c * par(r, roff));
    let (v2, tau2) = (5.0 * ron / (r + ron), c * par(r, ron));
    let charge = |from: f64, to: f64| tau1 * ((v1 - from) / (v1 - to)).ln();
    let discharge = |from: f64, to: f64| tau2 * ((from - v2) / (to - v2)).ln();
    Relaxation {
        period: charge(1.5, 3.5) + discharge(3.5, 1.5),
        t_low: discharge(2.5, 1.5) + charge(1.5, 2.5),
        t_first: charge(0.0, 3.4),
    }
}

#[test]
fn s_relaxation_matches_its_closed_form_and_ngspice() {
    let m = measures(&deck("switch/s_relaxation.cir"));
    let g = golden("switch/s_relaxation.out");
    let cf = relaxation();
    // Each switching instant is resolved to one step (TMAX = 50 ns): 5.8e-5 of the
    // period per switching, two per period (measured 1.3e-5 and 2.9e-5).
    assert!(
        rel_err(m["period"], cf.period) < 1.5e-4,
        "period {}",
        m["period"]
    );
    assert!(
        rel_err(m["t_low"], cf.t_low) < 1.5e-4,
        "t_low {}",
        m["t_low"]
    );
    // No switching before the first rise: the RC charge itself (measured 1e-6).
    assert!(
        rel_err(m["t_first"], cf.t_first) < 1e-5,
        "t_first {}",
        m["t_first"]
    );
    assert!(rel_err(m["t_first"], g["t_first"]) < 1e-5);
    // ngspice's own period and t_low are 6.4e-4 and 1.6e-3 off the closed form: the
    // golden is matched to that bound, 2e-3.
    for k in ["period", "t_low"] {
        assert!(
            rel_err(m[k], g[k]) < 2e-3,
            "{k}: {} vs ngspice {}",
            m[k],
            g[k]
        );
    }
    // The swing stays within 5 mV of the levels (the README's bound on the golden;
    // measured 1e-6 and 3.1e-4 V).
    assert!((m["v_max"] - 3.5).abs() < 5e-3, "v_max {}", m["v_max"]);
    assert!((m["v_min"] - 1.5).abs() < 5e-3, "v_min {}", m["v_min"]);
}

/// With TMAX = 20 µs, longer than the 8.6 µs discharge, the switch's step control
/// places the switching instants: the period stays within 5e-4 of the closed form
/// (measured 2.1e-4; without the switch's step limit 1.4e-3, and ngspice 39 gives
/// 1.4e-3 here) and the discharge ends within 1 mV of VT − VH (measured 0.17 mV; 3 mV
/// without the limit: one step at the 0.15 V/µs discharge rate overshoots).
#[test]
fn s_relaxation_switching_instants_survive_a_coarse_tmax() {
    let text = std::fs::read_to_string(deck("switch/s_relaxation.cir")).unwrap();
    let coarse: String = text
        .lines()
        .map(|l| {
            if l.starts_with(".tran") {
                ".tran 1u 3m 0 20u uic"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let p = scratch("s_relaxation_coarse.cir");
    std::fs::write(&p, coarse).unwrap();
    let m = measures(&p);
    let cf = relaxation();
    assert!(
        rel_err(m["period"], cf.period) < 5e-4,
        "period {}",
        m["period"]
    );
    assert!((m["v_min"] - 1.5).abs() < 1e-3, "v_min {}", m["v_min"]);
    assert!((m["v_max"] - 3.5).abs() < 1e-3, "v_max {}", m["v_max"]);
}

#[test]
fn w_modes_integrates_holds_and_resets_as_ngspice() {
    let m = measures(&deck("switch/w_modes.cir"));
    let g = golden("switch/w_modes.out");
    // OPERATE from 1.02 ms to 3.02 ms and from 5.02 ms to 6 ms through RON = 1 Ω in
    // series with R1 = 10 kΩ: −(10k/10001) V/ms; the 1.1 mA bump at 4 ms is inside the
    // hysteresis band (0.8 … 1.2 mA) and changes nothing.
    let slope = 1e4 / (1e4 + 1.0) * 1e3;
    let t_on = 1.02e-3;
    let hold = -slope * 2e-3;
    let end = -slope * (2e-3 + 0.98e-3);
    // A switching instant resolved to one 1 µs step of a 1 V/ms ramp: 1 mV (measured
    // 2.1e-4 V against both the closed form and ngspice).
    for (k, want) in [("v_hold", hold), ("v_end", end)] {
        assert!((m[k] - want).abs() < 1e-3, "{k} = {} vs {want}", m[k]);
        assert!(
            (m[k] - g[k]).abs() < 1e-3,
            "{k} = {} vs ngspice {}",
            m[k],
            g[k]
        );
    }
    // ... and the ramp's crossings to one step, 1 µs (measured 0.21 µs).
    for (k, want) in [
        ("t_start", t_on + 0.01 / slope),
        ("t_hold", t_on + 1.99 / slope),
    ] {
        assert!((m[k] - want).abs() < 1e-6, "{k} = {} vs {want}", m[k]);
        assert!(
            (m[k] - g[k]).abs() < 1e-6,
            "{k} = {} vs ngspice {}",
            m[k],
            g[k]
        );
    }
}

/// Runs `text` as `name` and returns (exit success, stderr).
fn run_text(name: &str, text: &str) -> (bool, String) {
    let p = scratch(name);
    std::fs::write(&p, text).unwrap();
    let out = common::resona().arg("run").arg(&p).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_switch_lines_are_errors_naming_file_line_and_element() {
    let head = "switch errors\nV1 c 0 DC 1\nR1 c 0 1k\n";
    let cases = [
        (
            "missing_model.cir",
            "S1 c 0 c 0 NOPE\n.tran 1u 10u\n.end\n",
            "missing_model.cir:4",
            "model 'nope' of 's1' is not defined",
        ),
        (
            "wrong_type.cir",
            "W1 c 0 V1 SMOD\n.model SMOD SW(VT=1)\n.tran 1u 10u\n.end\n",
            "wrong_type.cir:4",
            "model 'smod' of 'w1' is of type 'sw', expected csw",
        ),
        (
            "unknown_source.cir",
            "W1 c 0 VX WMOD\n.model WMOD CSW(IT=1m)\n.tran 1u 10u\n.end\n",
            "unknown_source.cir:4",
            "'w1' refers to the current of 'vx'",
        ),
        (
            "no_model_name.cir",
            "S1 c 0 c 0\n.tran 1u 10u\n.end\n",
            "no_model_name.cir:4",
            "missing model name",
        ),
        (
            "negative_vh.cir",
            "S1 c 0 c 0 SMOD\n.model SMOD SW(VT=1 VH=-0.5)\n.tran 1u 10u\n.end\n",
            "negative_vh.cir:4",
            "VH = -0.5 must be zero or positive",
        ),
    ];
    for (name, body, at, what) in cases {
        let (ok, err) = run_text(name, &format!("{head}{body}"));
        assert!(!ok, "{name} ran");
        assert!(err.contains(at), "{name}: no {at} in {err}");
        assert!(err.contains(what), "{name}: no '{what}' in {err}");
    }
}

/// A parameter ngspice's SW model does not have (LTspice's VSER) is a warning naming
/// the model; the deck still runs.
#[test]
fn unmodelled_switch_parameters_are_warned() {
    let (ok, err) = run_text(
        "vser.cir",
        "switch warning\nV1 c 0 DC 1\nR1 c 0 1k\nS1 c 0 c 0 SMOD ON\n\
         .model SMOD SW(VT=0.5 VSER=0.1)\n.tran 1u 10u\n.end\n",
    );
    assert!(ok, "{err}");
    assert!(
        err.contains("model 'smod'") && err.contains("'vser'"),
        "{err}"
    );
}
