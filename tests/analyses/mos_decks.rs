//! The MOSFET conformance decks (tests/decks/mos): levels 1, 2 and 3 output
//! characteristics, level-1 geometry (NRD/NRS with RSH, M, junction areas) and
//! temperature, and the CMOS inverter transients with Meyer gate capacitances, against
//! their ngspice-39 goldens at the tolerances tests/decks/README.md states (restated,
//! with why, at each case); and the errors and warnings of MOSFET lines.

use crate::common;

use resona::run::{CsvOutput, RunOptions, run_deck};
use std::path::{Path, PathBuf};

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-mos-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn deck(case: &str) -> PathBuf {
    common::root()
        .join("tests/decks/mos")
        .join(format!("{case}.cir"))
}

/// Runs `deck` and returns its CSV (header, rows).
fn run(deck: &Path, tag: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = scratch(tag);
    let csv = dir.join("out.csv");
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        ..RunOptions::default()
    };
    run_deck(deck, opts, &mut ()).unwrap_or_else(|e| panic!("{}: {e}", deck.display()));
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    (header, rows)
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = (header.iter())
        .position(|h| h.eq_ignore_ascii_case(name))
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[k]).collect()
}

/// Compares i(VDS) of a `.dc` deck with its golden point by point: |Δ| ≤ rel·|golden| +
/// abs. Returns the largest |Δ| and the largest |Δ|/|golden| (where |golden| > 1 nA).
fn dc_against_golden(case: &str, rel: f64, abs: f64) -> (f64, f64) {
    let (gh, grows) = common::read_table(&deck(case).with_extension("txt"));
    let (h, rows) = run(&deck(case), case);
    assert_eq!(rows.len(), grows.len(), "{case}: points");
    let got = column(&h, &rows, "i(vds)");
    let scale = column(&h, &rows, &h[0].clone());
    let k = gh.iter().position(|n| n == "i(VDS)").unwrap();
    let (mut worst_abs, mut worst_rel) = (0.0f64, 0.0f64);
    for (i, (g, a)) in grows.iter().zip(&got).enumerate() {
        assert!(
            (scale[i] - g[0]).abs() <= 1e-12 * g[0].abs().max(1.0),
            "{case}: sweep value at row {i}: {} vs {}",
            scale[i],
            g[0]
        );
        let want = g[k];
        let err = (a - want).abs();
        assert!(
            err <= rel * want.abs() + abs,
            "{case}: row {i} ({} = {}): i(VDS) = {a:e} vs ngspice {want:e} (|Δ| = {err:e})",
            gh[0],
            g[0]
        );
        worst_abs = worst_abs.max(err);
        if want.abs() > 1e-9 {
            worst_rel = worst_rel.max(err / want.abs());
        }
    }
    eprintln!("{case}: largest |Δ| = {worst_abs:e} A, largest relative {worst_rel:e}");
    (worst_abs, worst_rel)
}

/// Level 1, nested `.dc VDS 0 5 0.05 VGS 0 5 1` with M = 2, LD, RSH = 0: 1e-13 A (the
/// README's tolerance: Shichman–Hodges is closed-form, so only the Newton tolerance at
/// reltol 1e-9 separates the simulators; ngspice's own closed-form check is 4e-16).
#[test]
fn level1_output_characteristics_match_ngspice() {
    dc_against_golden("l1_outchar", 0.0, 1e-13);
}

/// Level 1 with RD = RSH·NRD/M, RS = RSH·NRS/M and junction areas: 1e-8 relative (the
/// series resistances make the current the root of a quadratic, solved by Newton to
/// reltol 1e-9 in both simulators) plus 1e-15 A where the current is the junction leak.
#[test]
fn level1_geometry_matches_ngspice() {
    dc_against_golden("l1_geometry", 1e-8, 1e-15);
}

/// Level 1 over `.dc TEMP -40 125 5`: KP ∝ T^−1.5 and PHI, VTO from the band gap:
/// 1e-8 relative (the README's; ngspice's against the closed form is 7e-16).
#[test]
fn level1_temperature_sweep_matches_ngspice() {
    dc_against_golden("l1_temp", 1e-8, 0.0);
}

/// Level 3 (THETA, ETA, KAPPA, VMAX, XJ, NFS), same sweep as level 1: 1e-6 relative +
/// 1e-12 A (golden only, both at reltol 1e-9: a test of the model equations).
#[test]
fn level3_output_characteristics_match_ngspice() {
    dc_against_golden("l3_outchar", 1e-6, 1e-12);
}

/// Level 2 (UCRIT/UEXP, VMAX with NEFF, NFS, XJ): 1e-6 relative + 1e-12 A, as level 3.
#[test]
fn level2_output_characteristics_match_ngspice() {
    dc_against_golden("l2_outchar", 1e-6, 1e-12);
}

/// Linear interpolation of (t, v) at `at`.
fn interp(t: &[f64], v: &[f64], at: f64) -> f64 {
    let k = t.partition_point(|&x| x < at).clamp(1, t.len() - 1);
    let (t0, t1) = (t[k - 1], t[k]);
    if t1 == t0 {
        return v[k];
    }
    v[k - 1] + (v[k] - v[k - 1]) * (at - t0) / (t1 - t0)
}

/// The times `v` crosses `level`, by linear interpolation, with the crossing's direction.
fn crossings(t: &[f64], v: &[f64], level: f64) -> Vec<(f64, bool)> {
    let mut out = Vec::new();
    for k in 1..t.len() {
        let (a, b) = (v[k - 1] - level, v[k] - level);
        if a != b && (a < 0.0) != (b < 0.0) {
            out.push((t[k - 1] + (t[k] - t[k - 1]) * a / (a - b), b > a));
        }
    }
    out
}

/// A CMOS inverter transient against its golden: v(out) within 10 mV of ngspice at every
/// golden time point (Resona interpolated there; both run with TMAX = 20 ps on 1 ns edges,
/// so the interpolation error is far below it) and the 2.5 V crossings of v(out) within
/// 2 ps (a tenth of TMAX). Returns (largest |Δv| V, largest crossing difference s).
fn inverter_against_golden(case: &str) -> (f64, f64) {
    let (gh, grows) = common::read_table(&deck(case).with_extension("txt"));
    let (h, rows) = run(&deck(case), case);
    let t = column(&h, &rows, "time");
    let out = column(&h, &rows, "v(out)");
    let k = gh.iter().position(|n| n == "v(out)").unwrap();
    let gt: Vec<f64> = grows.iter().map(|r| r[0]).collect();
    let gv: Vec<f64> = grows.iter().map(|r| r[k]).collect();
    let mut worst_v = 0.0f64;
    for (i, (&at, &want)) in gt.iter().zip(&gv).enumerate() {
        let got = interp(&t, &out, at);
        let err = (got - want).abs();
        assert!(
            err <= 10e-3,
            "{case}: v(out) at t = {at:e} (row {i}) = {got} vs ngspice {want} (|Δ| = {err:e} V)"
        );
        worst_v = worst_v.max(err);
    }
    let ours = crossings(&t, &out, 2.5);
    let theirs = crossings(&gt, &gv, 2.5);
    assert_eq!(
        ours.len(),
        theirs.len(),
        "{case}: crossings {ours:?} vs ngspice {theirs:?}"
    );
    assert!(theirs.len() >= 3, "{case}: the golden has {theirs:?}");
    let mut worst_t = 0.0f64;
    for (a, b) in ours.iter().zip(&theirs) {
        assert_eq!(a.1, b.1, "{case}: crossing directions");
        let d = (a.0 - b.0).abs();
        assert!(
            d <= 2e-12,
            "{case}: 2.5 V crossing at {:e} s vs ngspice {:e} s",
            a.0,
            b.0
        );
        worst_t = worst_t.max(d);
    }
    eprintln!(
        "{case}: largest |Δv(out)| = {worst_v:e} V, largest crossing difference {worst_t:e} s"
    );
    (worst_v, worst_t)
}

/// Level 1 inverter: Meyer gate capacitances from TOX, CGSO/CGDO/CGBO overlaps and the
/// junction capacitances from AD/AS/PD/PS, against ngspice.
#[test]
fn level1_inverter_transient_matches_ngspice() {
    inverter_against_golden("l1_inverter");
}

/// Level 3 inverter, as level 1.
#[test]
fn level3_inverter_transient_matches_ngspice() {
    inverter_against_golden("l3_inverter");
}

/// Level 2 inverter, as level 1.
#[test]
fn level2_inverter_transient_matches_ngspice() {
    inverter_against_golden("l2_inverter");
}

/// Level-1 common-source amplifier `.ac`: the small-signal model with the Meyer
/// capacitances (2 × half + overlap at the operating point) and the junction
/// capacitances. 2e-5 relative in vm and 2e-5 rad in vp (README): the operating points
/// agree to 1e-12, but `.ac` forms the capacitance matrix as (G + C) − G, which loses
/// ε·G/C ≈ 1e-6 of fF capacitances beside 0.1 mS conductances (measured 4.5e-6 at
/// 100 GHz, where the capacitances set the gain).
#[test]
fn level1_amplifier_ac_matches_ngspice() {
    let case = "l1_amp_ac";
    let (gh, grows) = common::read_table(&deck(case).with_extension("txt"));
    let (h, rows) = run(&deck(case), case);
    assert_eq!(rows.len(), grows.len(), "{case}: points");
    let (mut worst_m, mut worst_p) = (0.0f64, 0.0f64);
    for name in ["vm(out)", "vp(out)"] {
        let k = gh.iter().position(|n| n == name).unwrap();
        let got = column(&h, &rows, name);
        for (i, (g, a)) in grows.iter().zip(&got).enumerate() {
            let f = column(&h, &rows, "frequency")[i];
            assert!(
                (f - g[0]).abs() <= 1e-12 * g[0],
                "{case}: frequency {f} vs {}",
                g[0]
            );
            let err = (a - g[k]).abs();
            let (limit, worst) = if name == "vm(out)" {
                (2e-5 * g[k].abs(), &mut worst_m)
            } else {
                (2e-5, &mut worst_p)
            };
            assert!(
                err <= limit,
                "{case}: {name} at {} Hz: {a} vs ngspice {}",
                g[0],
                g[k]
            );
            *worst = worst.max(err);
        }
    }
    eprintln!("{case}: largest |Δvm| = {worst_m:e} V, largest |Δvp| = {worst_p:e} rad");
}

/// Runs `text` as `name` with the binary and returns (exit success, stderr).
fn run_text(name: &str, text: &str) -> (bool, String) {
    let p = scratch(name).join(name);
    std::fs::write(&p, text).unwrap();
    let out = common::resona().arg("run").arg(&p).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A BSIM level is refused naming the element, its line, the level and the model; so
/// are a missing model and a malformed line.
#[test]
fn unsupported_levels_and_bad_lines_are_errors_naming_file_line_and_element() {
    let head = "mos errors\nVD d 0 DC 1\nVG g 0 DC 1\n";
    let cases = [
        (
            "bsim.cir",
            "M1 d g 0 0 NB L=1u W=1u\n.model NB NMOS(LEVEL=49 VTH0=0.5)\n.op\n.end\n",
            "bsim.cir:4",
            "MOSFET 'm1': model 'nb' is LEVEL=49 (BSIM3)",
        ),
        (
            "bsim4.cir",
            "M7 d g 0 0 NB\n.model NB PMOS(LEVEL=54)\n.op\n.end\n",
            "bsim4.cir:4",
            "MOSFET 'm7': model 'nb' is LEVEL=54 (BSIM4)",
        ),
        (
            "missing.cir",
            "M1 d g 0 0 NOPE\n.op\n.end\n",
            "missing.cir:4",
            "model 'nope' of 'm1' is not defined",
        ),
        (
            "wrong_type.cir",
            "M1 d g 0 0 DX\n.model DX D(IS=1e-14)\n.op\n.end\n",
            "wrong_type.cir:4",
            "model 'dx' of 'm1' is of type 'd', expected nmos or pmos",
        ),
        (
            "three_nodes.cir",
            "M1 d g 0\n.op\n.end\n",
            "three_nodes.cir:4",
            "missing bulk node",
        ),
        (
            "positional.cir",
            "M1 d g 0 0 NM 2u\n.model NM NMOS(LEVEL=1)\n.op\n.end\n",
            "positional.cir:4",
            "unexpected '2u'",
        ),
        (
            "short.cir",
            "M1 d g 0 0 NM L=1u\n.model NM NMOS(LD=0.6u)\n.op\n.end\n",
            "short.cir:4",
            "effective channel length",
        ),
    ];
    for (name, body, at, what) in cases {
        let (ok, err) = run_text(name, &format!("{head}{body}"));
        assert!(!ok, "{name} ran");
        assert!(err.contains(at), "{name}: no {at} in {err}");
        assert!(err.contains(what), "{name}: no '{what}' in {err}");
    }
}

/// Parameters Resona does not model (an instance's SA=, a model's KF and an unknown
/// name) and an IC= it does not apply are warnings naming them; the deck still runs.
#[test]
fn unmodelled_mos_parameters_are_warned() {
    let (ok, err) = run_text(
        "warn.cir",
        "mos warnings\nVD d 0 DC 1\nVG g 0 DC 1\n\
         M1 d g 0 0 NM L=2u W=10u SA=1u IC=1,1,0\n\
         .model NM NMOS(LEVEL=1 VTO=0.7 KF=1e-25 BOGUS=3)\n.op\n.end\n",
    );
    assert!(ok, "{err}");
    for want in [
        "MOSFET 'm1': parameter 'sa' ignored",
        "model 'nm': parameter 'bogus' ignored (unknown parameter)",
        "model 'nm': parameter 'kf' ignored (accepted but not modelled",
        "IC= on 'm1' is ignored",
    ] {
        assert!(err.contains(want), "no '{want}' in {err}");
    }
}

/// A level-1 NMOS and the same PMOS with every voltage mirrored carry opposite currents
/// (the polarity handling), and a device written with source and drain swapped carries
/// the same current (reverse mode).
#[test]
fn pmos_mirrors_nmos_and_reverse_mode_is_symmetric() {
    let text = |kind: &str, vd: f64, vg: f64, vs: f64| {
        format!(
            "mirror\nVD d 0 DC {vd}\nVG g 0 DC {vg}\nVS s 0 DC {vs}\n\
             M1 d g s 0 MM L=2u W=10u\n\
             .model MM {kind}(LEVEL=1 VTO={} KP=5e-5 GAMMA=0.4 LAMBDA=0.02)\n.op\n.end\n",
            if kind == "NMOS" { 0.7 } else { -0.7 }
        )
    };
    let op = |name: &str, t: String| -> f64 {
        let dir = scratch(name);
        let p = dir.join(format!("{name}.cir"));
        std::fs::write(&p, t).unwrap();
        let r = run_deck(&p, RunOptions::default(), &mut ()).unwrap();
        let resona::run::AnalysisResult::Op(o) = &r.results[0] else {
            panic!("not an op")
        };
        o.values
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case("i(vd)"))
            .map(|(_, v)| *v)
            .unwrap()
    };
    let n = op("n", text("NMOS", 3.0, 2.0, 0.5));
    let p = op("p", text("PMOS", -3.0, -2.0, -0.5));
    assert!(n < -1e-5, "NMOS drain current {n}");
    // Mirrored arithmetic: equal to rounding.
    assert!((n + p).abs() <= 1e-9 * n.abs(), "{n} vs {p}");
    // The same device written with drain and source swapped (bulk on the grounded
    // terminal both times) runs in reverse mode and carries the same current.
    let fwd = op("f", text("NMOS", 3.0, 2.0, 0.0));
    let rev = op(
        "r",
        text("NMOS", 3.0, 2.0, 0.0).replace("M1 d g s 0", "M1 s g d 0"),
    );
    assert!(fwd < -1e-5, "{fwd}");
    assert!((fwd - rev).abs() <= 1e-9 * fwd.abs(), "{fwd} vs {rev}");
}
