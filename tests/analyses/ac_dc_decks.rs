//! `.ac` and `.dc` against the ngspice-39 goldens of tests/decks/ac and tests/decks/dc, the
//! closed forms of the RC low-pass, the series RLC band-pass and the linear coupled pair
//! (the reference paper's Eq. 9), and `.op`'s use of a source's DC value. Tolerances are
//! those of tests/decks/README.md, restated (with why) at each case.

use crate::common;

use resona::run::{CsvOutput, RunOptions, run_deck};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("resona-acdc-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Reads a CSV Resona wrote: header and rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Runs `deck` (its `.print` line replaced by one naming `vectors`, when given) and returns
/// its CSV as columns by name.
fn run(deck: &Path, vectors: Option<&[String]>, tag: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = scratch(tag);
    let netlist = match vectors {
        Some(v) => {
            let text = std::fs::read_to_string(deck).unwrap();
            let mut out = String::new();
            for line in text.lines() {
                if line.to_ascii_lowercase().starts_with(".print") {
                    out.push_str(&format!(".print {}\n", v.join(" ")));
                } else {
                    out.push_str(line);
                    out.push('\n');
                }
            }
            let p = dir.join(deck.file_name().unwrap());
            std::fs::write(&p, out).unwrap();
            p
        }
        None => deck.to_path_buf(),
    };
    let csv = dir.join("out.csv");
    let opts = RunOptions {
        csv: CsvOutput::File(csv.clone()),
        ..RunOptions::default()
    };
    run_deck(&netlist, opts, &mut ()).unwrap_or_else(|e| panic!("{}: {e}", deck.display()));
    let t = read_csv(&csv);
    let _ = std::fs::remove_dir_all(&dir);
    t
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = (header.iter())
        .position(|h| h.eq_ignore_ascii_case(name))
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[k]).collect()
}

/// How a column is compared with the golden.
#[derive(Clone, Copy)]
enum Tol {
    /// |a − b| ≤ tol · max |golden column| (a linear solve's round-off scales with the peak).
    OfPeak(f64),
    /// |a − b| ≤ tol · |z| at each point, z the complex vector the column is a part of.
    Relative(f64),
    /// |a − b| ≤ tol, in the column's unit.
    Absolute(f64),
}

/// Compares every golden column (scale included) with Resona's run of the deck. Phases
/// (radians) are compared modulo 2π, with the tolerance turned into radians by the value's
/// magnitude when a magnitude column of the same vector is at hand (`phase_tol`).
fn compare_with_golden(feature: &str, case: &str, tol: Tol, phase_tol: f64) {
    let dir = common::root().join("tests/decks").join(feature);
    let deck = dir.join(format!("{case}.cir"));
    let (gh, grows) = common::read_table(&dir.join(format!("{case}.txt")));
    let names: Vec<String> = gh[1..].to_vec();
    let (h, rows) = run(&deck, Some(&names), case);
    assert_eq!(h[0], gh[0], "{case}: scale column");
    assert_eq!(rows.len(), grows.len(), "{case}: points");
    let scale_peak = grows.iter().fold(0.0f64, |m, r| m.max(r[0].abs()));
    let mut worst: HashMap<String, f64> = HashMap::new();
    for (k, name) in gh.iter().enumerate() {
        let want: Vec<f64> = grows.iter().map(|r| r[k]).collect();
        let got = column(&h, &rows, name);
        let lower = name.to_ascii_lowercase();
        let phase = lower.starts_with("vp(") || lower.starts_with("ph(");
        let db = lower.starts_with("vdb(") || lower.starts_with("db(");
        let peak = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // The vector's magnitude at each row (for a relative tolerance of its parts).
        let mag_name = match lower.split_once('(') {
            Some(("vr" | "vi" | "vm", rest)) => format!("vm({rest}"),
            Some(("real" | "imag" | "mag", rest)) => format!("mag({rest}"),
            _ => lower.clone(),
        };
        let magnitude: Vec<f64> = match gh.iter().position(|h| h.eq_ignore_ascii_case(&mag_name)) {
            Some(m) => grows.iter().map(|r| r[m].abs()).collect(),
            None => want.iter().map(|v| v.abs()).collect(),
        };
        for (i, (a, b)) in got.iter().zip(&want).enumerate() {
            let (err, limit) = if phase {
                let d = (a - b + PI).rem_euclid(2.0 * PI) - PI;
                (d.abs(), phase_tol)
            } else if db {
                // 20 log10 |z|: a relative error ε of |z| is 8.7ε dB; 1e-12 of the peak
                // where |z| is 1e-2 of it (rc_lowpass at 100 kHz) is 8.7e-10 dB.
                ((a - b).abs(), 1e-9)
            } else if k == 0 {
                // The scale: frequencies and sweep values to 1e-13 of the largest (ngspice
                // adds up its steps: 2 − 40 × 0.05 comes out −1.2e-15, not 0).
                ((a - b).abs(), 1e-13 * scale_peak)
            } else {
                let e = (a - b).abs();
                match tol {
                    Tol::OfPeak(t) => (e, t * peak),
                    Tol::Relative(t) => (e, t * magnitude[i] + 1e-300),
                    Tol::Absolute(t) => (e, t),
                }
            };
            assert!(
                err <= limit,
                "{feature}/{case}: {name} at row {i} ({} = {}): {a} vs ngspice {b} (|Δ| = {err:e} > {limit:e})",
                gh[0],
                grows[i][0]
            );
            let w = worst.entry(name.clone()).or_default();
            *w = w.max(err);
        }
    }
    eprintln!("{feature}/{case}: largest |Δ| per column: {worst:?}");
}

// ---- .ac against ngspice -------------------------------------------------------------------

/// RC low-pass, DEC: 1e-12 of the peak (a linear solve: round-off only); phases to 1e-10 rad
/// (the error relative to |H|, which falls to 0.01 at 100 kHz).
#[test]
fn ac_rc_lowpass_matches_ngspice() {
    compare_with_golden("ac", "rc_lowpass", Tol::OfPeak(1e-12), 1e-10);
}

/// Series RLC band-pass, OCT: 1e-11 of |H| (|i|), point by point (|H| spans 0.02 … 1).
#[test]
fn ac_rlc_bandpass_matches_ngspice() {
    compare_with_golden("ac", "rlc_bandpass", Tol::Relative(1e-11), 1e-11);
}

/// Op-amp integrator, LIN, source AC 2 45: 1e-12 of the peak (linear solve).
#[test]
fn ac_integrator_matches_ngspice() {
    compare_with_golden("ac", "integrator", Tol::OfPeak(1e-12), 1e-10);
}

/// The linear coupled pair (32 unknowns, gains of 1e6): 1e-9 of the peak (README: the
/// two simulators' solves of the same equations agree to round-off amplified by the 1e6
/// op-amp gains); phases 1e-7 rad (near the anti-resonance |V1| is 1e-2 of the peak).
#[test]
fn ac_linear_pair_matches_ngspice() {
    compare_with_golden("ac", "linear_pair", Tol::OfPeak(1e-9), 1e-7);
}

// ---- .dc against ngspice -------------------------------------------------------------------

/// Resistive network, downward LIN steps: 1e-13 (linear, V and A).
#[test]
fn dc_vsweep_matches_ngspice() {
    compare_with_golden("dc", "vsweep", Tol::Absolute(1e-13), 0.0);
}

/// Current into a diode: 2e-9 V (reltol 1e-9 × ~1 V: Newton's convergence test is the error).
#[test]
fn dc_isweep_diode_matches_ngspice() {
    compare_with_golden("dc", "isweep_diode", Tol::Absolute(2e-9), 0.0);
}

/// Nested sweep (V1 inner, V2 outer; the scale holds V1 only): 1e-13 (linear).
#[test]
fn dc_nested_matches_ngspice() {
    compare_with_golden("dc", "nested", Tol::Absolute(1e-13), 0.0);
}

/// TEMP sweep of a diode at 100 µA: 1e-9 V (Newton's tolerance at reltol 1e-9).
#[test]
fn dc_temp_diode_matches_ngspice() {
    compare_with_golden("dc", "temp_diode", Tol::Absolute(1e-9), 0.0);
}

/// DEC sweep (ngspice lacks it: the golden is one op per point): v to 1e-9 V (reltol 1e-7
/// of the deck × 0.6 V … and Newton's tolerance), points to 1e-13 relative.
#[test]
fn dc_dec_diode_matches_ngspice() {
    compare_with_golden("dc", "dec_diode", Tol::Absolute(1e-9), 0.0);
}

/// OCT sweep of a divider: 1e-13 (linear).
#[test]
fn dc_oct_matches_ngspice() {
    compare_with_golden("dc", "oct", Tol::Absolute(1e-13), 0.0);
}

/// LIST sweep of a current source: 1e-13 (linear).
#[test]
fn dc_list_matches_ngspice() {
    compare_with_golden("dc", "list", Tol::Absolute(1e-13), 0.0);
}

/// The decks as written: their `.print` columns, in order, after the scale.
#[test]
fn print_lines_name_the_columns() {
    let root = common::root().join("tests/decks");
    let (h, _) = run(&root.join("ac/rc_lowpass.cir"), None, "hdr-rc");
    assert_eq!(
        h,
        [
            "frequency",
            "vm(out)",
            "vp(out)",
            "vdb(out)",
            "vr(out)",
            "vi(out)"
        ]
    );
    let (h, _) = run(&root.join("dc/vsweep.cir"), None, "hdr-vs");
    assert_eq!(h, ["v-sweep", "v(2)", "v(3)", "i(v1)"]);
    // No .print: every node voltage as magnitude and phase.
    let (h, rows) = run(&root.join("ac/rc_lowpass.cir"), Some(&[]), "hdr-all");
    assert_eq!(h, ["frequency", "vm(in)", "vp(in)", "vm(out)", "vp(out)"]);
    assert!(
        rows.iter()
            .all(|r| (r[1] - 1.0).abs() < 1e-15 && r[2].abs() < 1e-15)
    );
}

// ---- closed forms --------------------------------------------------------------------------

/// RC low-pass: H = 1/(1 + j f/fc), fc = 1/(2π·1k·159.1549430918953n) = 1 kHz; real and
/// imaginary parts to 1e-12 (the deck's C is fc = 1 kHz to 16 digits; the solve is exact
/// to round-off).
#[test]
fn ac_rc_lowpass_closed_form() {
    let deck = common::root().join("tests/decks/ac/rc_lowpass.cir");
    let (h, rows) = run(&deck, None, "cf-rc");
    let (f, re, im) = (
        column(&h, &rows, "frequency"),
        column(&h, &rows, "vr(out)"),
        column(&h, &rows, "vi(out)"),
    );
    let fc = 1.0 / (2.0 * PI * 1e3 * 159.1549430918953e-9);
    for i in 0..f.len() {
        let x = f[i] / fc;
        let d = 1.0 + x * x;
        assert!((re[i] - 1.0 / d).abs() < 1e-12, "f = {}: re", f[i]);
        assert!((im[i] + x / d).abs() < 1e-12, "f = {}: im", f[i]);
    }
}

/// Series RLC, output across R: H = jωRC/(1 − ω²LC + jωRC); |H| and arg H to 1e-11
/// relative / rad; |H(f0 = 1 kHz)| = 1 (f0 is the grid point 125·2^3).
#[test]
fn ac_rlc_bandpass_closed_form() {
    let deck = common::root().join("tests/decks/ac/rlc_bandpass.cir");
    let (h, rows) = run(&deck, None, "cf-rlc");
    let (f, vm, vp) = (
        column(&h, &rows, "frequency"),
        column(&h, &rows, "vm(out)"),
        column(&h, &rows, "vp(out)"),
    );
    let (r, l, c) = (10.0, 10e-3, 2.533029591058444e-6);
    for i in 0..f.len() {
        let w = 2.0 * PI * f[i];
        let (nr, ni) = (0.0, w * r * c);
        let (dr, di) = (1.0 - w * w * l * c, w * r * c);
        let mag = (nr * nr + ni * ni).sqrt() / (dr * dr + di * di).sqrt();
        let ph = ni.atan2(nr) - di.atan2(dr);
        assert!((vm[i] / mag - 1.0).abs() < 1e-11, "f = {}: |H|", f[i]);
        assert!((vp[i] - ph).abs() < 1e-11, "f = {}: arg H", f[i]);
    }
    let k0 = f.iter().position(|&x| (x - 1000.0).abs() < 1e-9).unwrap();
    assert!((vm[k0] - 1.0).abs() < 1e-9, "|H(f0)| = {}", vm[k0]);
}

/// The linear coupled pair (β = 0) against the paper's Eq. 9: z = 2 − ω'² + j d ω',
/// V1 = f z/(z² − δ²), V2 = f δ/(z² − δ²), d = 0.1, δ = 1, f = 0.1 V, ω' = 2π·freq·RC.
/// Tolerance 1e-4 of the peak: the op-amps' finite gain 1e6 shifts the response by 8.5e-5
/// of it (README), the rest is round-off. The resonances are at ω' = 1 and √3.
#[test]
fn ac_linear_pair_closed_form() {
    let deck = common::root().join("tests/decks/ac/linear_pair.cir");
    let names = ["vr(v1)", "vi(v1)", "vr(v2)", "vi(v2)"].map(String::from);
    let (h, rows) = run(&deck, Some(&names), "cf-pair");
    let f = column(&h, &rows, "frequency");
    let cols: Vec<Vec<f64>> = names.iter().map(|n| column(&h, &rows, n)).collect();
    let rc = 10e3 * 96.4e-9;
    let (d, delta, drive) = (0.1, 1.0, 0.1);
    let mut exact = Vec::new();
    for &fr in &f {
        let w = 2.0 * PI * fr * rc;
        let z = (2.0 - w * w, d * w);
        // z² − δ²
        let den = (z.0 * z.0 - z.1 * z.1 - delta * delta, 2.0 * z.0 * z.1);
        let n2 = den.0 * den.0 + den.1 * den.1;
        let div = |a: (f64, f64)| {
            (
                (a.0 * den.0 + a.1 * den.1) / n2,
                (a.1 * den.0 - a.0 * den.1) / n2,
            )
        };
        let v1 = div((drive * z.0, drive * z.1));
        let v2 = div((drive * delta, 0.0));
        exact.push([v1.0, v1.1, v2.0, v2.1]);
    }
    let peak = exact
        .iter()
        .flat_map(|e| [e[0].hypot(e[1]), e[2].hypot(e[3])])
        .fold(0.0f64, f64::max);
    let mut worst = 0.0f64;
    for (i, e) in exact.iter().enumerate() {
        for k in 0..4 {
            let err = (cols[k][i] - e[k]).abs();
            worst = worst.max(err);
            assert!(
                err < 1e-4 * peak,
                "f = {}: {} = {} vs Eq. 9 {} (peak {peak})",
                f[i],
                names[k],
                cols[k][i],
                e[k]
            );
        }
    }
    eprintln!(
        "linear pair vs Eq. 9: largest error {:.3e} of the peak",
        worst / peak
    );
    // The resonances: |V2| peaks near ω' = 1 and ω' = √3.
    let m2: Vec<f64> = (0..f.len()).map(|i| cols[2][i].hypot(cols[3][i])).collect();
    let peaks: Vec<f64> = (1..f.len() - 1)
        .filter(|&i| m2[i] > m2[i - 1] && m2[i] > m2[i + 1])
        .map(|i| 2.0 * PI * f[i] * rc)
        .collect();
    assert_eq!(peaks.len(), 2, "peaks at ω' = {peaks:?}");
    assert!((peaks[0] - 1.0).abs() < 0.01 && (peaks[1] - 3f64.sqrt()).abs() < 0.01);
}

// ---- .op semantics -------------------------------------------------------------------------

/// `.op` takes a source's DC value (`DC 0.25 PULSE(-1 1 …)` is 0.25 V); a PULSE without DC
/// its t = 0 value (−1 V), a SIN its offset (0.5 V): the golden op/dc_value.txt to 1e-12.
#[test]
fn op_uses_the_written_dc_value() {
    let deck = common::root().join("tests/decks/op/dc_value.cir");
    let opts = RunOptions::default();
    let report = run_deck(&deck, opts, &mut ()).unwrap();
    let resona::run::AnalysisResult::Op(op) = &report.results[0] else {
        panic!("not an operating point: {:?}", report.results[0]);
    };
    let text = std::fs::read_to_string(deck.with_extension("txt")).unwrap();
    let mut checked = 0;
    for line in text.lines() {
        let Some((name, v)) = line.split_once('=') else {
            continue;
        };
        let (name, want): (String, f64) =
            (name.trim().to_ascii_lowercase(), v.trim().parse().unwrap());
        let got = op.values.iter().find(|(n, _)| *n == name).map(|(_, v)| *v);
        let got = got.unwrap_or_else(|| panic!("no {name} in {:?}", op.values));
        assert!(
            (got - want).abs() < 1e-12,
            "{name}: {got} vs ngspice {want}"
        );
        checked += 1;
    }
    assert!(checked >= 4);
}

/// The transient's initial point uses the waveform at t = 0 (−1 V), not DC 0.25, as
/// ngspice (op/dc_value_tran.txt: v(2)(0) = −1).
#[test]
fn transient_starts_from_the_waveform_at_zero() {
    let deck = common::root().join("tests/decks/op/dc_value_tran.cir");
    let (h, rows) = run(&deck, None, "tran0");
    let v2 = column(&h, &rows, "v(2)");
    assert!((v2[0] + 1.0).abs() < 1e-9, "v(2)(0) = {}", v2[0]);
}

// ---- failures and several analyses ---------------------------------------------------------

/// Runs `resona run DECK -o out.csv` in a scratch folder; returns (exit code, stderr, folder).
fn cli(deck: &str, tag: &str) -> (i32, String, PathBuf) {
    let dir = scratch(tag);
    std::fs::write(dir.join("deck.cir"), deck).unwrap();
    let out = crate::common::resona()
        .current_dir(&dir)
        .args(["run", "deck.cir", "-o", "out.csv"])
        .output()
        .unwrap();
    let code = out.status.code().unwrap_or(-1);
    (code, String::from_utf8_lossy(&out.stderr).into_owned(), dir)
}

/// A singular matrix at one frequency (an L‖C tank at ω = 1/√(LC) exactly, driven by a
/// current source): the error names `.ac`, the frequency and the node; exit 1; the rows
/// before it stay in the CSV.
#[test]
fn ac_singular_matrix_names_the_frequency() {
    let deck =
        "tank\nI1 0 a DC 0 AC 1\nL1 a 0 1\nC1 a 0 1\n.ac lin 3 0.1 0.15915494309189535\n.end\n";
    let (code, err, dir) = cli(deck, "acfail");
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains(".ac: singular matrix at f = 1.5915494309189535e-1 Hz"),
        "{err}"
    );
    assert!(err.contains("node a") && !err.contains("panicked"), "{err}");
    let (_, rows) = read_csv(&dir.join("out.csv"));
    assert_eq!(rows.len(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sweep point without a solution (1/(V(a) + 2) at V1 = −2): the error names `.dc` and
/// the value; exit 1; the three points before it stay in the CSV.
#[test]
fn dc_failure_names_the_sweep_value() {
    let deck =
        "pole\nV1 a 0 0\nR1 a 0 1k\nB1 b 0 V = {1/(V(a)+2)}\nR2 b 0 1k\n.dc V1 1 -3 -1\n.end\n";
    let (code, err, dir) = cli(deck, "dcfail");
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains(".dc at V1 = -2e0 V: no DC operating point"),
        "{err}"
    );
    let (h, rows) = read_csv(&dir.join("out.csv"));
    assert_eq!(h[0], "v-sweep");
    assert_eq!(rows.len(), 3);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `.op` + `.dc` + `.ac` + `.tran` in one deck: each CSV in its own file (out.dc.csv,
/// out.ac.csv, out.tran.csv), none overwritten; the operating point on standard output.
/// The swept source's DC value is restored after the `.dc` (the `.ac`'s operating point
/// and the transient start from DC 1 V).
#[test]
fn several_analyses_write_several_files() {
    let deck = "rc\nV1 in 0 DC 1 AC 1\nR1 in out 1k\nC1 out 0 159.1549430918953n\n.op\n\
                .dc V1 0 2 1\n.ac dec 1 100 10k\n.tran 1u 10u\n.print ac vdb(out)\n.end\n";
    let (code, err, dir) = cli(deck, "multi");
    assert_eq!(code, 0, "{err}");
    let (h, rows) = read_csv(&dir.join("out.dc.csv"));
    assert_eq!(h, ["v-sweep", "v(in)", "v(out)"]);
    assert_eq!(rows.len(), 3);
    assert!((rows[2][2] - 2.0).abs() < 1e-12);
    let (h, rows) = read_csv(&dir.join("out.ac.csv"));
    assert_eq!(h, ["frequency", "vdb(out)"]);
    assert_eq!(rows.len(), 3);
    // |H(1 kHz)| = 1/√2: −3.0103 dB.
    assert!((rows[1][1] + 10.0 * 2f64.log10()).abs() < 1e-9);
    let (h, rows) = read_csv(&dir.join("out.tran.csv"));
    assert_eq!(h, ["time", "v(in)", "v(out)"]);
    assert!(
        (rows[0][2] - 1.0).abs() < 1e-9,
        "the transient starts at DC 1 V"
    );
    assert!(!dir.join("out.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The vendors' TL082/AD633 macromodels linearised (their BJT, JFET and diode charges,
/// controlled and behavioural sources): the `.ac` of the vendor-model Duffing pair at
/// ω·RC = 1.08 with a 10 mV drive against the amplitude at the drive frequency of a
/// 100-period transient of the same deck (last 20 periods). Tolerance 1e-3 relative: the
/// transient's residual nonlinearity at 30 mV (the cubic term, 3e-4 of the stiffness) and
/// its sampling at TMAX = T/100 (measured: 2.6e-4 and 1.4e-4).
#[test]
fn ac_of_vendor_models_matches_a_small_signal_transient() {
    needs_vendor_models!();
    let text = std::fs::read_to_string(common::root().join("netlists/duffing_pair_vendor.cir"))
        .unwrap()
        .replace(".param F=0.1 WN=1.08", ".param F=0.01 WN=1.08");
    assert!(text.contains("F=0.01"));
    let dir = scratch("vendor");
    let run_text = |name: &str, text: String| -> (Vec<String>, Vec<Vec<f64>>) {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let csv = dir.join(format!("{name}.csv"));
        let opts = RunOptions {
            csv: CsvOutput::File(csv.clone()),
            include_dirs: vec![common::vendor_dir()],
            ..RunOptions::default()
        };
        run_deck(&p, opts, &mut ()).unwrap();
        read_csv(&csv)
    };
    let mut ac = String::new();
    for line in text.lines() {
        let l = line.to_ascii_lowercase();
        if l.starts_with("vdrv") {
            ac.push_str("VDRV drive 0 DC 0 AC {F}\n");
        } else if l.starts_with(".tran") {
            ac.push_str(".ac lin 1 {W/(2*pi)} {W/(2*pi)}\n");
        } else if l.starts_with(".save") {
            ac.push_str(".print ac vm(v1) vm(v2)\n");
        } else {
            ac.push_str(line);
            ac.push('\n');
        }
    }
    let (ah, arows) = run_text("ac.cir", ac);
    let (th, trows) = run_text("tran.cir", text);
    let w = 1.08 / (10e3 * 96.4e-9);
    let period = 2.0 * PI / w;
    let t = column(&th, &trows, "time");
    let tend = *t.last().unwrap();
    for name in ["v(v1)", "v(v2)"] {
        let v = column(&th, &trows, name);
        let (mut s, mut c) = (0.0, 0.0);
        let k0 = t.iter().position(|&x| x >= tend - 20.0 * period).unwrap();
        for k in k0..t.len() - 1 {
            let dt = t[k + 1] - t[k];
            s += 0.5 * dt * (v[k] * (w * t[k]).sin() + v[k + 1] * (w * t[k + 1]).sin());
            c += 0.5 * dt * (v[k] * (w * t[k]).cos() + v[k + 1] * (w * t[k + 1]).cos());
        }
        let tran = 2.0 * s.hypot(c) / (tend - t[k0]);
        let small = column(&ah, &arows, &format!("vm{}", &name[1..]))[0];
        assert!(
            (small / tran - 1.0).abs() < 1e-3,
            "{name}: .ac {small} vs transient {tran}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
