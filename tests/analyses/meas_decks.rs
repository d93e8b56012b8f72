//! The `.meas` and `.four` conformance decks (tests/decks/meas, four, real) run by
//! `run_deck` and compared with their ngspice-39 goldens (`*.out`) at the tolerances
//! tests/decks/README.md states (§4, §5, "Real decks"; each repeated where it is used).

use crate::common;

use resona::elaborate::UnsupportedPolicy;
use resona::measure::four::{FourPeriods, four};
use resona::measure::{MeasResult, Measured};
use resona::output::{Plot, PlotKind};
use resona::run::{AnalysisResult, DeckReport, FourResult, RunOptions, run_deck};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn deck(rel: &str) -> PathBuf {
    common::root().join("tests/decks").join(rel)
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-meas-decks-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// One measure as ngspice printed it: the value and the `key= value` pairs after it;
/// `None` for one it reports as failed.
type Golden = HashMap<String, Option<(f64, HashMap<String, f64>)>>;

/// The `.meas` lines of a golden `.out`: the block under "Measurements for", and the
/// measures its stderr reports as `... failed!`.
fn golden_measures(out: &Path) -> Golden {
    let text = std::fs::read_to_string(out).unwrap();
    let mut g = Golden::new();
    let mut lines = text.lines();
    while let Some(l) = lines.next() {
        if l.trim_start().starts_with("Measurements for") {
            lines.next(); // the blank line after the heading
            for l in lines.by_ref() {
                let Some((name, rest)) = l.split_once('=') else {
                    break;
                };
                let name = name.trim().to_string();
                let rest = rest.trim();
                if rest == "failed" {
                    g.insert(name, None);
                    continue;
                }
                // "2.197225e-03 targ=  2.302586e-03 trig=  1.053610e-04"
                let toks: Vec<&str> = rest.split_whitespace().collect();
                let value: f64 = toks[0].parse().unwrap();
                let mut extra = HashMap::new();
                let mut k = 1;
                while k + 1 < toks.len() {
                    extra.insert(
                        toks[k].trim_end_matches('=').to_string(),
                        toks[k + 1].parse().unwrap(),
                    );
                    k += 2;
                }
                g.insert(name, Some((value, extra)));
            }
        }
        // " .meas tran never when v(out)=2 failed!"
        let t = l.trim();
        if t.starts_with(".meas") && t.ends_with("failed!") {
            let name = t.split_whitespace().nth(2).unwrap().to_string();
            g.insert(name, None);
        }
    }
    assert!(!g.is_empty(), "no measures in {}", out.display());
    g
}

/// A `.four` table of a golden: (harmonic magnitudes, phases in degrees, THD %).
fn golden_four(out: &Path, vector: &str) -> (Vec<f64>, Vec<f64>, f64) {
    let text = std::fs::read_to_string(out).unwrap();
    let head = format!("Fourier analysis for {vector}:");
    let mut lines = text.lines().skip_while(|l| l.trim() != head).skip(1);
    let thd_line = lines.next().unwrap();
    let thd: f64 = thd_line
        .split("THD:")
        .nth(1)
        .unwrap()
        .split('%')
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let (mut mag, mut ph) = (Vec::new(), Vec::new());
    for l in lines.skip(3) {
        let f: Vec<f64> = l
            .split_whitespace()
            .filter_map(|x| x.parse().ok())
            .collect();
        if f.len() != 6 {
            break;
        }
        mag.push(f[2]);
        ph.push(f[3]);
    }
    (mag, ph, thd)
}

fn run(rel: &str, policy: UnsupportedPolicy) -> DeckReport {
    let stem = rel.replace('/', "_");
    let opts = RunOptions {
        unsupported: policy,
        meas_csv: Some(scratch(&format!("{stem}.meas.csv"))),
        four_csv: Some(scratch(&format!("{stem}.four.csv"))),
        ..RunOptions::default()
    };
    run_deck(&deck(rel), opts, &mut ()).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn tran(r: &DeckReport) -> (&[MeasResult], &[FourResult]) {
    let t = r
        .results
        .iter()
        .find_map(|a| match a {
            AnalysisResult::Tran(t) => Some(t),
            _ => None,
        })
        .expect("a transient");
    (&t.measures, &t.fourier)
}

/// Every measure of the golden has Resona's counterpart: a failed one failed, the others
/// within `rel` of ngspice's value (relative; absolute for |value| < 1e-12), and so are
/// TRIG/TARG's `trig`/`targ`. The abscissa of MIN/MAX is not compared: ngspice keeps the
/// later of equal samples (README quirk 6), and on a sine sampled at 0.1 µs the peak
/// samples of successive periods are equal to rounding. `skip` lists measures the golden
/// has no usable value for, each with its reason at the call.
fn compare(rel: &str, results: &[MeasResult], golden: &Golden, rel_tol: f64, skip: &[&str]) {
    for (name, want) in golden {
        if skip.contains(&name.as_str()) {
            continue;
        }
        let got = results
            .iter()
            .find(|m| &m.name == name)
            .unwrap_or_else(|| panic!("{rel}: no measure {name}"));
        match (want, &got.outcome) {
            (None, Err(_)) => {}
            (None, Ok(v)) => panic!("{rel}: {name} failed in ngspice, Resona gives {v:?}"),
            (Some(_), Err(e)) => panic!("{rel}: {name} failed: {e}"),
            (Some((w, extra)), Ok(v)) => {
                let close = |a: f64, b: f64| (a - b).abs() <= rel_tol * b.abs().max(1e-12);
                assert!(
                    close(v.value(), *w),
                    "{rel}: {name} = {} vs ngspice {w}",
                    v.value()
                );
                if let Measured::Interval { trig, targ, .. } = v {
                    assert!(close(*trig, extra["trig"]), "{rel}: {name} trig {trig}");
                    assert!(close(*targ, extra["targ"]), "{rel}: {name} targ {targ}");
                }
            }
        }
    }
}

fn value(results: &[MeasResult], name: &str) -> f64 {
    match &results.iter().find(|m| m.name == name).unwrap().outcome {
        Ok(v) => v.value(),
        Err(e) => panic!("{name}: {e}"),
    }
}

#[test]
fn meas_tran_matches_ngspice() {
    let r = run("meas/tran.cir", UnsupportedPolicy::Error);
    let (m, _) = tran(&r);
    let g = golden_measures(&deck("meas/tran.out"));
    // 1e-5 relative: ngspice prints 6–7 significant digits and samples at TMAX = 0.1 µs
    // (README §4). `slope` (DERIV) fails in ngspice 39 (quirk 5): checked below instead.
    compare("meas/tran", m, &g, 1e-5, &["slope"]);
    // DERIV against its closed form e⁻¹/τ = 367.879 s⁻¹ at 1e-3 (README §4).
    let slope = value(m, "slope");
    let want = (-1.0f64).exp() / 1e-3;
    assert!((slope - want).abs() < 1e-3 * want, "slope {slope}");
    // Every measure is in the CSV, one row each, in deck order.
    let csv = std::fs::read_to_string(scratch("meas_tran.cir.meas.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], resona::measure::report::CSV_HEADER);
    assert_eq!(rows.len(), 1 + m.len());
    assert!(rows[1].starts_with("tran,trise,2.19722"), "{}", rows[1]);
}

#[test]
fn meas_failing_reports_each_failure_and_keeps_the_others() {
    let r = run("meas/failing.cir", UnsupportedPolicy::Error);
    let (m, _) = tran(&r);
    let g = golden_measures(&deck("meas/failing.out"));
    // The good values at 1e-5 relative (README §4); each failed one failed.
    compare("meas/failing", m, &g, 1e-5, &[]);
    assert_eq!(
        r.failed_measures(),
        ["never", "rise9", "late", "no_targ", "from_param"]
    );
    let csv = std::fs::read_to_string(scratch("meas_failing.cir.meas.csv")).unwrap();
    let never = csv.lines().find(|l| l.starts_with("tran,never,")).unwrap();
    assert!(
        never.starts_with("tran,never,,") && never.contains("no crossing"),
        "{never}"
    );
}

#[test]
fn four_pure_sine_matches_ngspice_and_the_closed_form() {
    let r = run("four/pure_sine.cir", UnsupportedPolicy::Error);
    let (_, f) = tran(&r);
    assert_eq!(f.len(), 1);
    let t = f[0].outcome.as_ref().unwrap();
    let (gm, gp, gthd) = golden_four(&deck("four/pure_sine.out"), "v(a)");
    assert_eq!(t.rows.len(), gm.len());
    // Magnitudes within 1e-5 (of H1 = 1 V) of ngspice's: its 200-point linear resampling
    // lowers each by ≈ (kωh)²/12 (README §5); THD within 1e-3 %.
    for (row, want) in t.rows.iter().zip(&gm) {
        assert!(
            (row.magnitude - want).abs() < 1e-5,
            "H{}: {} vs {want}",
            row.k,
            row.magnitude
        );
    }
    assert!(
        (t.thd_percent - gthd).abs() < 1e-3,
        "THD {} vs {gthd}",
        t.thd_percent
    );
    // The closed form: DC 0.2, H1 = 1 at 0°, H3 = 0.1 at 30°, THD 10 %; Resona's
    // integral is exact to the spline's error (< 1e-6 at 1 µs steps).
    let rows = &t.rows;
    assert!((rows[0].magnitude - 0.2).abs() < 1e-6);
    assert!((rows[1].magnitude - 1.0).abs() < 1e-6 && rows[1].phase_deg.abs() < 1e-4);
    assert!((rows[3].magnitude - 0.1).abs() < 1e-6 && (rows[3].phase_deg - gp[3]).abs() < 1e-3);
    assert!((t.thd_percent - 10.0).abs() < 1e-4);
}

#[test]
fn four_clipped_sine_matches_ngspice() {
    let r = run("four/clipped_sine.cir", UnsupportedPolicy::Error);
    let (_, f) = tran(&r);
    assert_eq!(
        f.iter().map(|x| x.vector.as_str()).collect::<Vec<_>>(),
        ["v(out)", "v(in)"]
    );
    let t = f[0].outcome.as_ref().unwrap();
    let (gm, _, gthd) = golden_four(&deck("four/clipped_sine.out"), "v(out)");
    // Resona's own run: every magnitude within 1e-4 of H1 (README §5: two simulators'
    // samples and two Fourier methods); THD within 1e-4 relative, the same bound on
    // the ratios it is made of.
    let h1 = gm[1];
    for (row, want) in t.rows.iter().zip(&gm) {
        assert!(
            (row.magnitude - want).abs() < 1e-4 * h1,
            "H{}: {} vs {want}",
            row.k,
            row.magnitude
        );
    }
    assert!(
        (t.thd_percent - gthd).abs() < 1e-4 * gthd,
        "THD {} vs {gthd}",
        t.thd_percent
    );
    let csv = std::fs::read_to_string(scratch("four_clipped_sine.cir.four.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 10);
}

/// Resona's `.four` applied to ngspice's own samples of the last period
/// (clipped_sine.txt) against ngspice's table. ngspice resamples the 1 µs samples on 200
/// points by linear interpolation, which lowers harmonic k by up to (kωh)²/8 of itself
/// (a chord of a sinusoid, h = 1 µs; README §5 quotes the average (kωh)²/12); Resona
/// integrates a spline through the samples and has no such loss. So each of ngspice's
/// magnitudes lies between Resona's lowered by that bound and Resona's, give or take
/// 5e-6 of H1 (6 printed digits); the THD likewise. (The README's flat 5e-6 of H1 does
/// not hold for H3: the chord loss there is 7e-6.)
#[test]
fn four_of_ngspice_samples_matches_ngspice_table() {
    let (names, rows) = common::read_table(&deck("four/clipped_sine.txt"));
    assert_eq!(names[..2], ["time", "v(out)"]);
    let mut p = Plot::new("clipped", PlotKind::Tran, "time").with_real(
        "v(out)",
        "voltage",
        rows.iter().map(|r| r[1]).collect(),
    );
    p.scale = rows.iter().map(|r| r[0]).collect();
    // The samples cover 1.99 ms .. 3 ms: the last period is 2 ms .. 3 ms.
    let t = four(&p, "v(out)", 1e3, 9, FourPeriods::Last(1)).unwrap();
    let (gm, _, gthd) = golden_four(&deck("four/clipped_sine.out"), "v(out)");
    let h1 = gm[1];
    let wh = 2.0 * std::f64::consts::PI * 1e3 * 1e-6;
    let loss = |k: usize| (k as f64 * wh).powi(2) / 8.0;
    let mut lowered = Vec::new();
    for (row, want) in t.rows.iter().zip(&gm) {
        let lo = row.magnitude * (1.0 - loss(row.k)) - 5e-6 * h1;
        let hi = row.magnitude + 5e-6 * h1;
        assert!(
            (lo..=hi).contains(want),
            "H{}: ngspice {want} outside Resona's {} lowered by the chord loss",
            row.k,
            row.magnitude
        );
        lowered.push(row.magnitude * (1.0 - loss(row.k)));
    }
    let thd_lo = 100.0
        * (2..10)
            .map(|k| (lowered[k] / t.rows[1].magnitude).powi(2))
            .sum::<f64>()
            .sqrt();
    assert!(
        gthd >= thd_lo * (1.0 - 1e-5) && gthd <= t.thd_percent * (1.0 + 1e-5),
        "THD: ngspice {gthd}, Resona {} (lowered {thd_lo})",
        t.thd_percent
    );
}

#[test]
fn real_duffing_pair_matches_ngspice() {
    let r = run("real/duffing_pair.cir", UnsupportedPolicy::Error);
    let (m, f) = tran(&r);
    let g = golden_measures(&deck("real/duffing_pair.out"));
    // 1e-4 relative vs the golden (README, "Real decks").
    compare("real/duffing_pair", m, &g, 1e-4, &[]);
    let t = f[0].outcome.as_ref().unwrap();
    let (gm, _, _) = golden_four(&deck("real/duffing_pair.out"), "v(v1)");
    // The fundamental at 1e-4 relative; the harmonics are 1e-5 of it and below.
    assert!((t.rows[1].magnitude - gm[1]).abs() < 1e-4 * gm[1]);
}

#[test]
fn real_sallen_key_tran_measures_match_ngspice() {
    let r = run("real/sallen_key.cir", UnsupportedPolicy::Warn);
    let (m, _) = tran(&r);
    let g = golden_measures(&deck("real/sallen_key.out"));
    // 1e-4 relative (README, "Real decks": op-amp gain 1e5). ngspice prints only the
    // .meas tran results here (quirk 11), so only they are compared.
    compare("real/sallen_key", m, &g, 1e-4, &[]);
    assert!(
        m.iter().all(|x| x.name != "f3db"),
        "the .meas ac is the .ac's, not the transient's"
    );
}

/// The measures of the deck's `analysis` (the `.ac` or `.dc` of a deck with one).
fn sweep_measures(r: &DeckReport, ac: bool) -> &[MeasResult] {
    r.results
        .iter()
        .find_map(|a| match a {
            AnalysisResult::Ac(x) if ac => Some(&x.measures[..]),
            AnalysisResult::Dc(x) if !ac => Some(&x.measures[..]),
            _ => None,
        })
        .expect("the analysis")
}

/// `.meas ac` on the series RLC band-pass: every measure within 1e-5 relative of ngspice
/// (README §4: its 6–7 printed digits), except `pk` (MAX vdb = 0 dB at resonance: the
/// golden prints round-off, 1.9e-15, so it is compared absolutely, 1e-9 dB).
#[test]
fn meas_ac_matches_ngspice() {
    let r = run("meas/ac.cir", UnsupportedPolicy::Error);
    let m = sweep_measures(&r, true);
    let g = golden_measures(&deck("meas/ac.out"));
    compare("meas/ac", m, &g, 1e-5, &["pk"]);
    assert!(value(m, "pk").abs() < 1e-9);
    // The closed forms: bandwidth R/(2πL) = 159.155 Hz, Q = 2π f0 L/R (README §4).
    let bw = 10.0 / (2.0 * std::f64::consts::PI * 10e-3);
    assert!((value(m, "bw") / bw - 1.0).abs() < 1e-5);
    let csv = std::fs::read_to_string(scratch("meas_ac.cir.meas.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("ac,pk,"), "{csv}");
}

/// `.meas dc` on the diode sweep: every measure within 1e-5 relative of ngspice (README §4).
#[test]
fn meas_dc_matches_ngspice() {
    let r = run("meas/dc.cir", UnsupportedPolicy::Error);
    let m = sweep_measures(&r, false);
    let g = golden_measures(&deck("meas/dc.out"));
    compare("meas/dc", m, &g, 1e-5, &[]);
    // r_on = (1.5 − v(d))/(−i(V1)) is R1 exactly (to round-off).
    assert!((value(m, "r_on") - 1e3).abs() < 1e-9);
}

/// `.meas dc` over a current-source sweep: ngspice 39 fails MAX and AVG there (README quirk
/// 8); Resona gives v(1) = 1k·I1's values, 1e-9 (linear).
#[test]
fn meas_dc_over_a_current_sweep() {
    let r = run("meas/dc_isweep.cir", UnsupportedPolicy::Error);
    let m = sweep_measures(&r, false);
    for (name, want) in [
        ("v_max", 1.0),
        ("v_avg", 0.5),
        ("v_half", 0.5),
        ("i_quarter", 0.25e-3),
    ] {
        assert!((value(m, name) - want).abs() < 1e-9, "{name}");
    }
}

/// A `.meas ac` or `.meas dc` in a deck without that analysis is an error naming it.
#[test]
fn meas_ac_without_ac_is_an_error() {
    let dir = scratch("meas_no_ac");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("d.cir");
    std::fs::write(
        &p,
        "t\nV1 a 0 1\nR1 a 0 1k\n.op\n.meas ac x MAX vm(a)\n.end\n",
    )
    .unwrap();
    let e = run_deck(&p, RunOptions::default(), &mut ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("'.meas ac x' needs an .ac"), "{e}");
}
