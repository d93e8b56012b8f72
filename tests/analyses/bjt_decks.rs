//! The BJT conformance decks (tests/decks/bjt): the substrate capacitance CCS, the
//! transit-time bias dependence (XTF VTF ITF) and the current-dependent base resistance
//! (IRB RBM) in `.ac` and `.tran`, against the ngspice-39 goldens at the tolerances
//! tests/decks/README.md states (repeated, with the reason, where each is used).

use crate::common;

use resona::devices::Complex64;
use resona::measure::Measured;
use resona::run::{AnalysisResult, CsvOutput, DeckReport, RunOptions, run_deck};
use std::path::PathBuf;

fn deck(case: &str) -> PathBuf {
    common::root().join("tests/decks/bjt").join(case)
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-bjt-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs deck `text` with its `.print` lines replaced by `print` (before `.end`): the
/// report, the CSV header and rows of its swept analysis, and the stderr-style warnings.
fn run(text: &str, print: &str, tag: &str) -> (DeckReport, Vec<String>, Vec<Vec<f64>>) {
    let dir = scratch(tag);
    let mut out = String::new();
    for line in text.lines() {
        let lower = line.trim().to_ascii_lowercase();
        if lower.starts_with(".print") {
            continue;
        }
        if lower == ".end" && !print.is_empty() {
            out.push_str(print);
            out.push('\n');
        }
        out.push_str(line);
        out.push('\n');
    }
    let netlist = dir.join("deck.cir");
    std::fs::write(&netlist, out).unwrap();
    let csv = dir.join("out.csv");
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        ..RunOptions::default()
    };
    let report = run_deck(&netlist, opts, &mut ()).unwrap_or_else(|e| panic!("{tag}: {e}"));
    let (mut header, mut rows) = (Vec::new(), Vec::new());
    if csv.is_file() {
        let mut r = csv::Reader::from_path(&csv).unwrap();
        header = r.headers().unwrap().iter().map(str::to_string).collect();
        rows = r
            .records()
            .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
            .collect();
    }
    let _ = std::fs::remove_dir_all(&dir);
    (report, header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h.eq_ignore_ascii_case(name))
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// (frequency, phasor) of `node` in a `wr` golden with vr()/vi() columns.
fn golden_phasors(file: &str, node: &str) -> Vec<(f64, Complex64)> {
    let (h, rows) = common::read_table(&deck(file));
    let (re, im) = (
        col(&h, &format!("vr({node})")),
        col(&h, &format!("vi({node})")),
    );
    rows.iter()
        .map(|r| (r[0], Complex64::new(r[re], r[im])))
        .collect()
}

/// (frequency, phasor) of `node` in Resona's `.ac` of `text`.
fn resona_phasors(text: &str, node: &str, tag: &str) -> Vec<(f64, Complex64)> {
    let (_, h, rows) = run(text, &format!(".print ac vr({node}) vi({node})"), tag);
    let (re, im) = (
        col(&h, &format!("vr({node})")),
        col(&h, &format!("vi({node})")),
    );
    rows.iter()
        .map(|r| (r[0], Complex64::new(r[re], r[im])))
        .collect()
}

/// `CCS` on a four-terminal `Q c b e s` against an identical stage without it. Each
/// stage's phasor within 1e-5 of ngspice's (README: default op tolerances; measured
/// 2.2e-7), and the ratio v(c1)/v(c2), where the operating point cancels, within 1e-8 of
/// ngspice's ratio (README's ratio tolerance; measured 8.7e-9). Against the closed form
/// 1/(1 + j f/fp), fp = 1/(2π 4.7k 2p), ngspice's ratio is off by 4.7e-9 (one gmin across
/// the collector node, 4.7k·1e-12) and Resona's by 1.34e-8 at 1 GHz: printed, and bounded
/// here at 2e-8 (the extra 8.7e-9, independent of RELTOL and present only with CCS, is not
/// explained yet).
#[test]
fn ccs_puts_the_substrate_pole_on_the_collector() {
    let text = std::fs::read_to_string(deck("ccs.cir")).unwrap();
    let (g1, g2) = (
        golden_phasors("ccs.txt", "c1"),
        golden_phasors("ccs.txt", "c2"),
    );
    let r1 = resona_phasors(&text, "c1", "ccs-c1");
    let r2 = resona_phasors(&text, "c2", "ccs-c2");
    assert_eq!(r1.len(), g1.len());
    let fp = 1.0 / (2.0 * std::f64::consts::PI * 4.7e3 * 2e-12);
    let (mut stage, mut ratio, mut closed) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..g1.len() {
        let f = g1[k].0;
        assert!((r1[k].0 - f).abs() <= 1e-9 * f);
        stage = stage
            .max((r1[k].1 - g1[k].1).norm() / g1[k].1.norm())
            .max((r2[k].1 - g2[k].1).norm() / g2[k].1.norm());
        let (rr, gr) = (r1[k].1 / r2[k].1, g1[k].1 / g2[k].1);
        ratio = ratio.max((rr - gr).norm() / gr.norm());
        let h = 1.0 / Complex64::new(1.0, f / fp);
        closed = closed.max((rr - h).norm() / h.norm());
    }
    eprintln!("ccs: stages {stage:e}, ratio vs ngspice {ratio:e}, vs closed form {closed:e}");
    assert!(stage <= 1e-5, "stage off by {stage:e}");
    assert!(ratio <= 1e-8, "ratio off ngspice's by {ratio:e}");
    assert!(closed <= 2e-8, "ratio off the closed form by {closed:e}");
    // The pole is there: at fp the ratio is 1/(1 + j), 3 dB down.
    let at = r1
        .iter()
        .zip(&r2)
        .min_by(|a, b| (a.0.0 - fp).abs().total_cmp(&(b.0.0 - fp).abs()))
        .unwrap();
    let m = (at.0.1 / at.1.1).norm();
    let want = 1.0 / (1.0 + (at.0.0 / fp).powi(2)).sqrt();
    assert!((m - want).abs() < 1e-6, "|ratio| {m} at {} Hz", at.0.0);
}

/// The Gummel–Poon amplifier with ITF/VTF/XTF, IRB/RBM, IKF, ISE/NE, VAF, CJE/CJC/CJS,
/// RE/RC, 10 Hz … 1 GHz. PTF (excess phase) is not modelled, so the reference is ngspice's
/// run of the same deck with `altermod qamp ptf = 0` (`amp_ac.noptf.txt`): within 1e-5 of
/// |v| (README: 1e-5 relative in magnitude, 1e-5 rad in phase, reltol 1e-6 op; measured
/// 4.2e-6). Against the deck's own golden (PTF = 20°) the missing excess phase shows: the
/// error grows as ω·PTF·TF and passes 1e-3 above 1 MHz; asserted, so that modelling PTF
/// later shows up here.
#[test]
fn amp_ac_matches_ngspice_apart_from_ptf() {
    let text = std::fs::read_to_string(deck("amp_ac.cir")).unwrap();
    let want = golden_phasors("amp_ac.noptf.txt", "out");
    let with_ptf = golden_phasors("amp_ac.txt", "out");
    let got = resona_phasors(&text, "out", "amp-ac");
    assert_eq!(got.len(), want.len());
    let (mut worst, mut worst_phase) = (0.0f64, 0.0f64);
    for ((f, g), (fw, w)) in got.iter().zip(&want) {
        assert!((f - fw).abs() <= 1e-9 * fw);
        worst = worst.max((g - w).norm() / w.norm());
        let dphi = (g / w).arg().abs();
        worst_phase = worst_phase.max(dphi);
    }
    eprintln!("amp_ac (PTF = 0 reference): {worst:e} of |v|, phase {worst_phase:e} rad");
    assert!(worst <= 1e-5, "off by {worst:e} of |v|");
    assert!(worst_phase <= 1e-5, "phase off by {worst_phase:e} rad");
    let (_, g) = got.iter().find(|(f, _)| (*f - 1e8).abs() < 1.0).unwrap();
    let (_, p) = with_ptf
        .iter()
        .find(|(f, _)| (*f - 1e8).abs() < 1.0)
        .unwrap();
    assert!(
        (g - p).norm() / p.norm() > 1e-3,
        "PTF's excess phase is not modelled, yet Resona agrees with the PTF golden at 100 MHz"
    );
    // PTF is still reported as unmodelled; the newly modelled parameters are not.
    let dir = scratch("amp-ac-warn");
    let out = common::resona()
        .arg("run")
        .arg(deck("amp_ac.cir"))
        .arg("-o")
        .arg(dir.join("out.csv"))
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("amp_ac.cir:18"), "{err}");
    assert!(err.contains("parameter 'ptf' ignored"), "{err}");
    for p in ["irb", "rbm", "xtf", "vtf", "itf", "cjs"] {
        assert!(
            !err.contains(&format!("'{p}' ignored")),
            "{p} still warned: {err}"
        );
    }
}

/// The ngspice `.four` table of a `.out` golden: (harmonic magnitudes 0..=9, THD %).
fn golden_four(file: &str) -> (Vec<f64>, f64) {
    let text = std::fs::read_to_string(deck(file)).unwrap();
    let thd: f64 = text
        .split("THD:")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .unwrap()
        .parse()
        .unwrap();
    let mut mags = Vec::new();
    let mut inside = false;
    for l in text.lines() {
        if l.starts_with("-------- ---------") {
            inside = true;
            continue;
        }
        if inside {
            let f: Vec<&str> = l.split_whitespace().collect();
            if f.len() < 6 {
                break;
            }
            mags.push(f[2].parse().unwrap());
        }
    }
    assert_eq!(mags.len(), 10, "{file}: ten harmonics");
    (mags, thd)
}

/// The amplifier clipped by 30 mV at 1 kHz (`.four 1k v(out)` of the 5th period): each
/// harmonic within 1e-4 of H1 and THD within 1e-3 relative of ngspice's table (README).
/// PTF is not modelled; its excess phase delays the collector current by PTF·TF·π/180 =
/// 0.1 ns, ω·0.1 ns = 6.6e-7 of the 1 kHz fundamental, far below these tolerances.
#[test]
fn amp_tran_fourier_matches_ngspice() {
    let text = std::fs::read_to_string(deck("amp_tran.cir")).unwrap();
    let (report, _, _) = run(&text, "", "amp-tran");
    let t = report
        .results
        .iter()
        .find_map(|a| match a {
            AnalysisResult::Tran(t) => Some(t),
            _ => None,
        })
        .expect("a transient");
    assert!(t.error.is_none(), "{:?}", t.error);
    let table = t.fourier[0].outcome.as_ref().expect(".four table");
    let (want, thd) = golden_four("amp_tran.out");
    let h1 = want[1];
    let mut worst = 0.0f64;
    for (row, w) in table.rows.iter().zip(&want) {
        let e = (row.magnitude.abs() - w.abs()).abs() / h1;
        worst = worst.max(e);
        assert!(e <= 1e-4, "H{} = {} vs ngspice {w}", row.k, row.magnitude);
    }
    let thd_err = (table.thd_percent - thd).abs() / thd;
    eprintln!("amp_tran: harmonics {worst:e} of H1, THD {thd_err:e} relative");
    assert!(thd_err <= 1e-3, "THD {} vs {thd}", table.thd_percent);
}

/// The RC phase-shift oscillator settling for 150 ms: its frequency over ten cycles and its
/// swing within 1e-3 relative of ngspice's `.meas` (README).
#[test]
fn phase_shift_oscillator_matches_ngspice() {
    let text = std::fs::read_to_string(deck("phase_shift.cir")).unwrap();
    let (report, _, _) = run(&text, "", "phase-shift");
    let t = report
        .results
        .iter()
        .find_map(|a| match a {
            AnalysisResult::Tran(t) => Some(t),
            _ => None,
        })
        .expect("a transient");
    assert!(t.error.is_none(), "{:?}", t.error);
    let golden = std::fs::read_to_string(deck("phase_shift.out")).unwrap();
    for name in ["freq", "vc_max", "vc_min"] {
        let want: f64 = golden
            .lines()
            .find(|l| l.split('=').next().is_some_and(|n| n.trim() == name))
            .and_then(|l| l.split('=').nth(1))
            .and_then(|s| s.split_whitespace().next())
            .unwrap()
            .parse()
            .unwrap();
        let m = t.measures.iter().find(|m| m.name == name).unwrap();
        let got = match m.outcome.as_ref() {
            Ok(Measured::When { at }) => *at,
            Ok(v) => v.value(),
            Err(e) => panic!("{name}: {e}"),
        };
        let e = (got - want).abs() / want.abs();
        eprintln!("phase_shift {name}: {got} vs {want} ({e:e})");
        assert!(e <= 1e-3, "{name} = {got}, ngspice {want}");
    }
}
