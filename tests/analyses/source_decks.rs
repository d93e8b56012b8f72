//! Independent-source functions against tests/decks/sources: `AM` and `SFFM` against their
//! ngspice-39 goldens and closed forms; `TRNOISE` and `TRRANDOM` by their statistics and
//! structure (another generator than ngspice's: the values differ, the distributions not),
//! reproducibility under `.options seed`; `sine(...)` as `SIN(...)`; the errors for what is
//! not modelled.

use crate::common;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("resona-sources-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(tag)
}

fn deck(case: &str) -> PathBuf {
    common::root().join(format!("tests/decks/sources/{case}.cir"))
}

/// A transient's CSV header, its rows, and the `.meas` values by name.
type TranOutput = (Vec<String>, Vec<Vec<f64>>, Vec<(String, f64)>);

/// Runs `deck` with `resona run -o`, returns (header, rows) of the CSV and the `.meas`
/// values by name (empty without `.meas`).
fn run_csv(deck: &Path, tag: &str) -> TranOutput {
    let csv = scratch(&format!("{tag}.csv"));
    let meas = scratch(&format!("{tag}.meas.csv"));
    let _ = std::fs::remove_file(&meas);
    let out = common::resona()
        .arg("run")
        .arg(deck)
        .arg("-o")
        .arg(&csv)
        .arg("--meas")
        .arg(&meas)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}: {}",
        deck.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let measures = std::fs::read_to_string(&meas)
        .map(|t| {
            t.lines()
                .skip(1)
                .map(|l| {
                    let f: Vec<&str> = l.split(',').collect();
                    (f[1].to_string(), f[2].parse().unwrap())
                })
                .collect()
        })
        .unwrap_or_default();
    (header, rows, measures)
}

fn meas(m: &[(String, f64)], name: &str) -> f64 {
    m.iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no measure {name} in {m:?}"))
        .1
}

/// The `.op` printed by `resona run deck` (`name = value` lines), as a lookup by name.
fn op_values(deck: &Path) -> impl Fn(&str) -> f64 {
    let out = common::resona()
        .arg("run")
        .arg(deck)
        .arg("-o")
        .arg(scratch("op_values.csv"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    move |node: &str| -> f64 {
        text.lines()
            .find_map(|l| {
                let (n, v) = l.split_once(" = ")?;
                (n.trim() == node).then(|| v.trim().parse().ok())?
            })
            .unwrap_or_else(|| panic!("no {node} in {text}"))
    }
}

/// Writes `text` as a deck and returns its path.
fn write_deck(tag: &str, text: &str) -> PathBuf {
    let p = scratch(&format!("{tag}.cir"));
    std::fs::write(&p, text).unwrap();
    p
}

fn am(t: f64, va: f64, vo: f64, mf: f64, fc: f64, td: f64, phases_deg: f64) -> f64 {
    if t < td {
        return 0.0;
    }
    let (s, p) = (t - td, phases_deg.to_radians());
    va * (vo + (2.0 * PI * mf * s + p).sin()) * (2.0 * PI * fc * s + p).sin()
}

#[allow(clippy::too_many_arguments)]
fn sffm(t: f64, vo: f64, va: f64, fc: f64, mdi: f64, fs: f64, pc: f64, ps: f64) -> f64 {
    let m = mdi * (2.0 * PI * fs * t + ps.to_radians()).sin();
    vo + va * (2.0 * PI * fc * t + pc.to_radians() + m).sin()
}

/// The golden (ngspice 39) and Resona's CSV both follow `fa`, `fb` (v(a), v(b)) at their
/// own time points. Tolerance 1e-12 V: the golden prints 16 digits and ngspice's time
/// points carry rounding (measured residual ≤ 9e-14 V on signals of ≤ 3 V); Resona's
/// sources are pure voltages across resistors, so its node voltages are the formula to
/// rounding.
fn compare_closed_form(case: &str, fa: impl Fn(f64) -> f64, fb: impl Fn(f64) -> f64) {
    let (gh, golden) =
        common::read_table(&common::root().join(format!("tests/decks/sources/{case}.txt")));
    assert_eq!(gh, ["time", "v(a)", "v(b)"]);
    assert!(golden.len() > 300, "{case}: golden too short");
    for r in &golden {
        assert!(
            (r[1] - fa(r[0])).abs() < 1e-12,
            "{case} golden v(a) at {}",
            r[0]
        );
        assert!(
            (r[2] - fb(r[0])).abs() < 1e-12,
            "{case} golden v(b) at {}",
            r[0]
        );
    }
    let (h, rows, _) = run_csv(&deck(case), case);
    assert_eq!(h, ["time", "v(a)", "v(b)"]);
    assert!(
        (rows.last().unwrap()[0] - 2e-3).abs() < 1e-12,
        "{case}: reaches TSTOP"
    );
    for r in &rows {
        assert!((r[1] - fa(r[0])).abs() < 1e-12, "{case} v(a) at {}", r[0]);
        assert!((r[2] - fb(r[0])).abs() < 1e-12, "{case} v(b) at {}", r[0]);
    }
    // Directly against the golden, interpolating Resona linearly at the golden's points
    // inside (0.1 ms, 2 ms): both are sampled at ≤ 5 µs, so the interpolation error is
    // below (2π·10 kHz·5 µs)²/8 · 3 V = 0.037 V; a wrong formula or phase is off by ~1 V.
    let interp = |t: f64, col: usize| {
        let k = rows.partition_point(|r| r[0] <= t).clamp(1, rows.len() - 1);
        let (a, b) = (&rows[k - 1], &rows[k]);
        a[col] + (b[col] - a[col]) * (t - a[0]) / (b[0] - a[0])
    };
    for r in golden.iter().filter(|r| r[0] > 1e-4 && r[0] < 2e-3) {
        for col in [1, 2] {
            let d = (interp(r[0], col) - r[col]).abs();
            assert!(d < 0.04, "{case} col {col} at {}: off by {d}", r[0]);
        }
    }
}

#[test]
fn am_matches_ngspice_golden() {
    compare_closed_form(
        "am",
        |t| am(t, 2.0, 0.5, 1e3, 1e4, 0.0, 0.0),
        // ngspice 39 applies PHASES (30°) to carrier and modulation, not PHASEC (90°).
        |t| am(t, 1.0, 1.0, 1e3, 1e4, 1e-4, 30.0),
    );
}

#[test]
fn sffm_matches_ngspice_golden() {
    compare_closed_form(
        "sffm",
        |t| sffm(t, 0.5, 1.0, 1e4, 5.0, 1e3, 0.0, 0.0),
        |t| sffm(t, 0.0, 2.0, 1e4, 2.0, 1e3, 45.0, -30.0),
    );
}

/// The operating point of AM and SFFM is their value at t = 0 (ngspice's DC mode uses
/// time 0): SFFM(0 2 10k 2 1k 45 -30) → 2 sin(45° − 2 sin 30°) = −0.425917 V, an AM
/// delayed by TD → 0; a written DC value wins, as for every source.
#[test]
fn am_sffm_operating_point() {
    let p = write_deck(
        "am_sffm_op",
        "am sffm op\nV1 a 0 SFFM(0 2 10k 2 1k 45 -30)\nR1 a 0 1k\nV2 b 0 AM(1 1 1k 10k 0.1m 90 30)\n\
         R2 b 0 1k\nV3 c 0 DC 0.25 SFFM(0 2 10k 2 1k 45 -30)\nR3 c 0 1k\n.op\n.end\n",
    );
    let val = op_values(&p);
    let want = 2.0 * (PI / 4.0 - 2.0 * (PI / 6.0).sin()).sin();
    // 1e-9 V: `resona run` prints 10 significant digits.
    assert!((val("v(a)") - want).abs() < 1e-9);
    assert!(val("v(b)").abs() < 1e-12);
    assert!((val("v(c)") - 0.25).abs() < 1e-12);
}

/// Sample-instant values of the TRNOISE deck: t = k·NT, k = 1..N.
fn samples_at(rows: &[Vec<f64>], nt: f64, col: usize) -> Vec<(f64, f64)> {
    rows.iter()
        .filter(|r| {
            let k = (r[0] / nt).round();
            k >= 1.0 && (r[0] - k * nt).abs() < 1e-6 * nt
        })
        .map(|r| (r[0], r[col]))
        .collect()
}

#[test]
fn trnoise_white_statistics_and_structure() {
    let (h, rows, m) = run_csv(&deck("trnoise"), "trnoise");
    assert_eq!(h, ["time", "v(n)"]);
    let (na, nt) = (1e-3, 1e-6);
    assert_eq!(rows[0][1], 0.0, "t = 0: the DC value, no noise");
    let s = samples_at(&rows, nt, 1);
    // Every sample instant is a breakpoint, so the time points hit all 20000 of them.
    assert_eq!(s.len(), 20000);
    let n = s.len() as f64;
    let mean = s.iter().map(|x| x.1).sum::<f64>() / n;
    let rms = (s.iter().map(|x| x.1 * x.1).sum::<f64>() / n).sqrt();
    // 4 σ bounds for N Gaussian samples: mean NA/√N = 7.1 µV; RMS NA/√(2N) = 0.5 %.
    assert!(mean.abs() < 4.0 * na / n.sqrt(), "mean {mean}");
    assert!((rms / na - 1.0).abs() < 4.0 / (2.0 * n).sqrt(), "rms {rms}");
    // Lag-1 correlation of the samples: independent → |ρ| < 4/√N = 0.028.
    let rho = s.windows(2).map(|w| w[0].1 * w[1].1).sum::<f64>() / (n - 1.0) / (rms * rms);
    assert!(rho.abs() < 4.0 / n.sqrt(), "lag-1 correlation {rho}");
    // Between samples: the straight line through the neighbouring samples (to rounding).
    let mut between = 0;
    for r in rows.iter().filter(|r| r[0] > nt && r[0] < 0.02 - nt) {
        let k = (r[0] / nt).floor();
        let (a, b) = (
            s[(k as usize) - 1].1,
            s.get(k as usize).map_or(f64::NAN, |x| x.1),
        );
        let frac = r[0] / nt - k;
        if frac > 1e-6 && frac < 1.0 - 1e-6 {
            let lin = a + (b - a) * frac;
            assert!(
                (r[1] - lin).abs() < 1e-9 * na.max(r[1].abs()) + 1e-15,
                "at {}",
                r[0]
            );
            between += 1;
        }
    }
    assert!(between > 100_000, "{between} points between samples");
    // The continuous waveform's RMS (.meas, TMAX = NT/10) is that of the lines through the
    // samples, √(Σ(a² + ab + b²)/3N), to the trapezoid rule's error on the 10 sub-steps
    // (≤ 1 %), and close to NA √(2/3) = 0.8165 mV (4 σ ≈ 3 %).
    let line_ms = s
        .windows(2)
        .map(|w| (w[0].1 * w[0].1 + w[0].1 * w[1].1 + w[1].1 * w[1].1) / 3.0)
        .sum::<f64>()
        / (n - 1.0);
    let n_rms = meas(&m, "n_rms");
    assert!((n_rms / line_ms.sqrt() - 1.0).abs() < 0.01, "n_rms {n_rms}");
    assert!(
        (n_rms / (na * (2.0f64 / 3.0).sqrt()) - 1.0).abs() < 0.03,
        "n_rms {n_rms}"
    );
    assert!(meas(&m, "n_avg").abs() < 4.0 * na / n.sqrt());
}

#[test]
fn trnoise_reproducible_and_seeded() {
    let base = std::fs::read_to_string(deck("trnoise"))
        .unwrap()
        .replace(".tran 0.1u 20m 0 0.1u", ".tran 0.1u 200u 0 0.1u");
    let d7 = write_deck("trn7", &base);
    let d8 = write_deck("trn8", &base.replace("seed=7", "seed=8"));
    let (_, a, _) = run_csv(&d7, "trn7a");
    let (_, b, _) = run_csv(&d7, "trn7b");
    let (_, c, _) = run_csv(&d8, "trn8");
    assert_eq!(a, b, "the same deck gives the same waveform");
    let sa = samples_at(&a, 1e-6, 1);
    let sc = samples_at(&c, 1e-6, 1);
    assert_eq!(sa.len(), 200);
    assert_eq!(sa.len(), sc.len());
    let same = sa.iter().zip(&sc).filter(|(x, y)| x.1 == y.1).count();
    assert_eq!(same, 0, "seed 8 gives other samples than seed 7");
    // Without .options seed: the documented default seed (1), repeatable too.
    let d_default = write_deck("trn_default", &base.replace(".options seed=7\n", ""));
    let (_, e, _) = run_csv(&d_default, "trn_default_a");
    let (_, f, _) = run_csv(&d_default, "trn_default_b");
    assert_eq!(e, f);
    assert_ne!(e, a);
}

/// `.op` of a TRNOISE source is its DC value (no noise); the transient adds the noise to it.
#[test]
fn trnoise_dc_value() {
    let p = write_deck(
        "trn_op",
        "trnoise op\nVN n 0 DC 0.3 TRNOISE(1m 1u 0 0)\nRN n 0 1k\nVZ z 0 TRNOISE(1m 1u)\nRZ z 0 1k\n\
         .op\n.tran 0.1u 100u 0 0.1u\n.end\n",
    );
    let val = op_values(&p);
    assert_eq!(val("v(n)"), 0.3);
    assert_eq!(val("v(z)"), 0.0);
    let (_, rows, _) = run_csv(&p, "trn_op");
    let s = samples_at(&rows, 1e-6, 1);
    let mean = s.iter().map(|x| x.1).sum::<f64>() / s.len() as f64;
    // 100 samples of RMS 1 mV: mean 0.3 V ± 0.4 mV (4 σ).
    assert!((mean - 0.3).abs() < 4e-4, "mean {mean}");
    assert!(s.iter().any(|x| (x.1 - 0.3).abs() > 1e-4), "noise added");
}

#[test]
fn trrandom_statistics_and_hold() {
    let (h, rows, m) = run_csv(&deck("trrandom"), "trrandom");
    assert_eq!(h, ["time", "v(u)", "v(g)", "v(e)"]);
    // Initial point as ngspice's "Initial Transient Solution" (trrandom.out): PARAM2 up
    // to TD: u = 0.5, g = 0.5, e = 0.
    assert_eq!(&rows[0][1..], &[0.5, 0.5, 0.0]);
    // Held: constant over each (k TS, (k+1) TS], a new value at each TS.
    let ts = 1e-5;
    let mut held = Vec::new();
    for r in rows.iter().skip(1) {
        let k = ((r[0] / ts).ceil() as usize).saturating_sub(1);
        if held.len() <= k {
            held.resize(k + 1, None);
        }
        match held[k] {
            None => held[k] = Some([r[1], r[2], r[3]]),
            Some(v) => assert_eq!(v, [r[1], r[2], r[3]], "held over interval {k} at {}", r[0]),
        }
    }
    let vals: Vec<[f64; 3]> = held.into_iter().flatten().collect();
    assert_eq!(vals.len(), 2000, "one value per TS over 20 ms");
    let n = vals.len() as f64;
    let stat = |c: usize| {
        let mean = vals.iter().map(|v| v[c]).sum::<f64>() / n;
        let rms = (vals.iter().map(|v| v[c] * v[c]).sum::<f64>() / n).sqrt();
        (mean, rms)
    };
    // 4 σ of the mean of N = 2000: σ/√N with σ = 0.577 (uniform), 0.1, 0.2 (exponential).
    let (um, urms) = stat(0);
    let (gm, grms) = stat(1);
    let (em, erms) = stat(2);
    assert!(
        (um - 0.5).abs() < 4.0 * 0.577 / n.sqrt(),
        "uniform mean {um}"
    );
    assert!((gm - 0.5).abs() < 4.0 * 0.1 / n.sqrt(), "gauss mean {gm}");
    assert!(
        (em - 0.2).abs() < 4.0 * 0.2 / n.sqrt(),
        "exponential mean {em}"
    );
    // RMS within 3 % of √(mean² + σ²): 0.763763, 0.509902, 0.282843 (4 σ of these
    // estimators at N = 2000 is ≤ 2.6 %, the exponential's heavy tail the widest).
    for (got, want) in [(urms, 0.763763), (grms, 0.509902), (erms, 0.282843)] {
        assert!((got / want - 1.0).abs() < 0.03, "rms {got}, want {want}");
    }
    assert!(
        vals.iter().all(|v| v[0] >= -0.5 && v[0] < 1.5),
        "uniform in [-0.5, 1.5)"
    );
    assert!(vals.iter().all(|v| v[2] >= 0.0), "exponential ≥ offset");
    // The .meas agree with the held values (time averages of a sample-and-hold).
    assert!((meas(&m, "u_avg") - um).abs() < 1e-3);
    assert!((meas(&m, "e_min")).abs() < 1e-15);
    // The same deck, the same values.
    let (_, again, _) = run_csv(&deck("trrandom"), "trrandom2");
    assert_eq!(rows, again);
}

/// TYPE 4 (Poisson, λ = PARAM1 = 3) plus PARAM2 = 1, after TD = 50 µs: integers ≥ 1 held for
/// TS, mean λ + 1 = 4 (4 σ of 1000 values: 4·√3/√1000 = 0.22), and 1 before TD.
#[test]
fn trrandom_poisson_and_delay() {
    let p = write_deck(
        "trr_poisson",
        "poisson\nVP p 0 TRRANDOM(4 10u 50u 3 1)\nRP p 0 1k\n.options seed=3\n.tran 1u 10.05m 0 10u\n.end\n",
    );
    let (_, rows, _) = run_csv(&p, "trr_poisson");
    assert!(rows.iter().filter(|r| r[0] <= 50e-6).all(|r| r[1] == 1.0));
    let after: Vec<f64> = rows
        .iter()
        .filter(|r| r[0] > 50e-6 && ((r[0] - 50e-6) / 10e-6).fract() > 0.01)
        .map(|r| r[1])
        .collect();
    assert!(after.iter().all(|v| v.fract() == 0.0 && *v >= 1.0));
    let held = samples_at(&rows, 10e-6, 1);
    let vals: Vec<f64> = held.iter().filter(|x| x.0 > 55e-6).map(|x| x.1).collect();
    assert!(vals.len() >= 990, "{} values", vals.len());
    let mean = vals.iter().sum::<f64>() / vals.len() as f64;
    assert!((mean - 4.0).abs() < 0.22, "mean {mean}");
}

/// `sine(...)` (LTspice, PSpice) is `SIN(...)`.
#[test]
fn sine_is_sin() {
    let a = write_deck(
        "sine_a",
        "sine\nV1 a 0 sine(0.5 2 1k 0.1m 100 30)\nR1 a 0 1k\n.tran 10u 2m\n.end\n",
    );
    let b = write_deck(
        "sine_b",
        "sine\nV1 a 0 SIN(0.5 2 1k 0.1m 100 30)\nR1 a 0 1k\n.tran 10u 2m\n.end\n",
    );
    let (_, ra, _) = run_csv(&a, "sine_a");
    let (_, rb, _) = run_csv(&b, "sine_b");
    assert!(ra.len() > 100);
    assert_eq!(ra, rb);
}

/// What is not modelled fails naming the element, line and the missing part.
#[test]
fn unsupported_noise_parts_are_errors() {
    for (tag, src, words) in [
        ("onef", "TRNOISE(1m 1u 1 1m)", &["1/f", "NALPHA"][..]),
        (
            "rts",
            "TRNOISE(0 1u 0 0 1m 10u 10u)",
            &["telegraph", "RTSAM"][..],
        ),
        ("type", "TRRANDOM(5 10u)", &["TYPE 5"][..]),
        ("expmean", "TRRANDOM(3 10u 0 0)", &["PARAM1"][..]),
        ("nont", "TRNOISE(1m 0)", &["NT"][..]),
    ] {
        let p = write_deck(
            &format!("bad_{tag}"),
            &format!("bad\nV1 a 0 {src}\nR1 a 0 1k\n.tran 1u 1m\n.end\n"),
        );
        let out = common::resona().arg("run").arg(&p).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{tag}: accepted");
        assert!(err.contains("v1") || err.contains("V1"), "{tag}: {err}");
        assert!(err.contains(":2"), "{tag}: names line 2: {err}");
        for w in words {
            assert!(err.contains(w), "{tag}: no '{w}' in {err}");
        }
    }
}

/// `.options seed` takes a non-negative integer; anything else is an error naming it.
#[test]
fn seed_must_be_a_non_negative_integer() {
    for bad in ["-1", "1.5"] {
        let p = write_deck(
            &format!("seed_{bad}"),
            &format!(
                "seed\nV1 a 0 TRNOISE(1m 1u)\nR1 a 0 1k\n.options seed={bad}\n.tran 1u 10u\n.end\n"
            ),
        );
        let out = common::resona().arg("run").arg(&p).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "seed={bad} accepted");
        assert!(
            err.contains("option 'seed' must be a non-negative integer"),
            "{err}"
        );
    }
}
