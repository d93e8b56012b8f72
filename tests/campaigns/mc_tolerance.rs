//! Statistics of the sampled component values: each tolerance function, PSpice DEV/LOT
//! models and `--tol` overrides, against their stated distributions.
//!
//! With N samples, a sample mean is within 5 σ/√N of the true mean and a sample standard
//! deviation within 5·√((κ − 1)/N)/2 of σ (relative; κ = 3 for a Gaussian, 1.8 for a uniform
//! distribution) except with probability below 1e-6 each: those are the tolerances below.

use resona::elaborate::ElaborateOptions;
use resona::elaborate::tolerance::{
    Draws, KindTolerance, PassiveKind, ToleranceSettings, elaborate_toleranced,
};
use resona::expr::tolerance::Spread;
use resona::netlist::{Deck, ParseOptions, parse_file};
use std::collections::HashMap;
use std::path::Path;

const N: u64 = 4000;

fn deck(name: &str) -> Deck {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/mc")
        .join(name);
    parse_file(&p, &ParseOptions::default()).unwrap()
}

fn sample(deck: &Deck, k: u64, overrides: &[KindTolerance]) -> HashMap<String, f64> {
    let s = ToleranceSettings {
        draws: Draws::Random {
            seed: 11,
            sample: k,
        },
        overrides: overrides.to_vec(),
    };
    let out = elaborate_toleranced(deck, &ElaborateOptions::default(), &s).unwrap();
    out.passives
        .into_iter()
        .map(|p| (p.name, p.value))
        .collect()
}

fn samples(overrides: &[KindTolerance]) -> Vec<HashMap<String, f64>> {
    let d = deck("mc_functions.cir");
    (0..N).map(|k| sample(&d, k, overrides)).collect()
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    (
        m,
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
    )
}

/// Checks mean and σ of `name` (κ: kurtosis of the distribution) and returns the values.
fn check(
    all: &[HashMap<String, f64>],
    name: &str,
    mean: f64,
    sigma: f64,
    kurtosis: f64,
) -> Vec<f64> {
    let v: Vec<f64> = all.iter().map(|s| s[name]).collect();
    let (m, s) = mean_std(&v);
    let n = v.len() as f64;
    assert!(
        (m - mean).abs() < 5.0 * sigma / n.sqrt(),
        "{name}: mean {m}, want {mean} ± {}",
        5.0 * sigma / n.sqrt()
    );
    let rel = 5.0 * ((kurtosis - 1.0) / n).sqrt() / 2.0;
    assert!(
        (s / sigma - 1.0).abs() < rel,
        "{name}: std {s}, want {sigma} (relative tolerance {rel})"
    );
    v
}

const GAUSS: f64 = 3.0;
const UNIFORM: f64 = 1.8;

#[test]
fn each_distribution_has_its_stated_mean_and_spread() {
    let all = samples(&[]);
    // agauss(1k, 30, 3): σ = 10.
    check(&all, "rag", 1e3, 10.0, GAUSS);
    // gauss(2k, 0.03): the tolerance is 1 σ by default, σ = 60.
    check(&all, "rga", 2e3, 60.0, GAUSS);
    // aunif(1k, 50): uniform on [950, 1050], σ = 50/√3.
    let v = check(&all, "rau", 1e3, 50.0 / 3f64.sqrt(), UNIFORM);
    assert!(v.iter().all(|x| (950.0..=1050.0).contains(x)));
    // unif(1k, 0.1) and mc(1k, 0.2): uniform, ±10 % and ±20 %.
    let v = check(&all, "run", 1e3, 100.0 / 3f64.sqrt(), UNIFORM);
    assert!(v.iter().all(|x| (900.0..=1100.0).contains(x)));
    let v = check(&all, "rmc", 1e3, 200.0 / 3f64.sqrt(), UNIFORM);
    assert!(v.iter().all(|x| (800.0..=1200.0).contains(x)));
    // A .param drawn once is shared by the elements that use it.
    check(&all, "rs1", 1e3, 10.0, GAUSS);
    assert!(all.iter().all(|s| s["rs1"] == s["rs2"]));
    // LOT: one deviation per model, uniform ±5 %; R=1 multiplies the value.
    check(&all, "rl1", 1e3, 50.0 / 3f64.sqrt(), UNIFORM);
    assert!(
        all.iter()
            .all(|s| (s["rl2"] / s["rl1"] - 3.0).abs() < 1e-12)
    );
    // DEV/GAUSS=6 % with C=2: mean 2 µF, the tolerance at 3 σ.
    check(&all, "cd", 2e-6, 2e-6 * 0.06 / 3.0, GAUSS);
    // Each subcircuit instance draws its own value.
    let a = check(&all, "x1.rc", 2e3, 20.0, GAUSS);
    let b = check(&all, "x2.rc", 2e3, 20.0, GAUSS);
    let (ma, sa) = mean_std(&a);
    let (mb, sb) = mean_std(&b);
    let r = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - ma) * (y - mb))
        .sum::<f64>()
        / ((N - 1) as f64 * sa * sb);
    // The correlation of independent samples has σ ≈ 1/√N.
    assert!(r.abs() < 5.0 / (N as f64).sqrt(), "correlation {r}");
}

#[test]
fn kind_overrides_replace_model_tolerances() {
    let tol = [KindTolerance {
        kind: PassiveKind::R,
        rel: 0.01,
        spread: Spread::Gauss { sigmas: 3.0 },
    }];
    let all = samples(&tol);
    // --tol R=1%,dist=gauss:3sigma on a model-toleranced resistor: LOT gone, σ = 1k·1 %/3.
    check(&all, "rl1", 1e3, 10.0 / 3.0, GAUSS);
    assert!(all.iter().any(|s| (s["rl2"] / s["rl1"] - 3.0).abs() > 1e-6));
    // On top of an expression's tolerance: independent, so the variances add.
    let sigma = (10f64.powi(2) + (1e3 * 0.01 / 3.0f64).powi(2)).sqrt();
    check(&all, "rag", 1e3, sigma, GAUSS);
    // Capacitors are untouched by an R override.
    check(&all, "cd", 2e-6, 2e-6 * 0.06 / 3.0, GAUSS);
}

#[test]
fn a_sample_depends_only_on_seed_and_index() {
    let d = deck("mc_functions.cir");
    let a = sample(&d, 17, &[]);
    let b = sample(&d, 17, &[]);
    assert_eq!(a, b);
    assert_ne!(a["rag"], sample(&d, 18, &[])["rag"]);
    // Nominal elaboration gives the nominal values.
    let s = ToleranceSettings {
        draws: Draws::Nominal,
        overrides: vec![],
    };
    let n = elaborate_toleranced(&d, &ElaborateOptions::default(), &s).unwrap();
    let v: HashMap<String, f64> = n.passives.into_iter().map(|p| (p.name, p.value)).collect();
    assert_eq!((v["rag"], v["rl2"], v["cd"]), (1e3, 3e3, 2e-6));
}

/// A Monte Carlo sample of a K-coupled transformer (tests/decks/coupled/transformer.cir)
/// with 10 % uniform inductor tolerances: the mutual inductance follows the sampled
/// inductances, M = k·√(L1·L2). Each of 20 samples' `.ac` response at 1 kHz equals the
/// two-port closed form evaluated at that sample's L1 and L2 to 1e-9 (the nominal check in
/// tests/analyses/coupled_decks.rs holds to 8e-15), and differs from the nominal response
/// by more than 1e-4, so a sampler that left M at its nominal value would fail.
#[test]
fn coupled_inductors_follow_their_sampled_inductances() {
    use resona::analysis::{AcOptions, AcSpacing, System, ac_analysis};
    use rustfft::num_complex::Complex64;
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/decks/coupled/transformer.cir");
    let d = parse_file(&p, &ParseOptions::default()).unwrap();
    let h = |l1: f64, l2: f64| {
        let (r1, k, rl) = (50.0, 0.98, 1e3);
        let w = 2.0 * std::f64::consts::PI * 1e3;
        let m = k * f64::sqrt(l1 * l2);
        let z1 = Complex64::new(r1, w * l1);
        let z2 = Complex64::new(rl, w * l2);
        let jwm = Complex64::new(0.0, w * m);
        rl * jwm / (z1 * z2 - jwm * jwm)
    };
    let nominal = h(1e-3, 4e-3);
    let tol = [KindTolerance {
        kind: PassiveKind::L,
        rel: 0.1,
        spread: Spread::Uniform,
    }];
    for k in 0..20 {
        let s = ToleranceSettings {
            draws: Draws::Random { seed: 5, sample: k },
            overrides: tol.to_vec(),
        };
        let out = elaborate_toleranced(&d, &ElaborateOptions::default(), &s).unwrap();
        let value = |name: &str| {
            out.passives
                .iter()
                .find(|p| p.name == name)
                .map(|p| p.value)
                .unwrap()
        };
        let (l1, l2) = (value("l1"), value("l2"));
        let el = out.elaborated;
        let node = el.circuit.node("s").unwrap();
        let mut sys = System::new(el.circuit, el.options).unwrap();
        let opts = AcOptions {
            spacing: AcSpacing::Lin,
            points: 1,
            fstart: 1e3,
            fstop: 1e3,
        };
        let mut got = Complex64::new(f64::NAN, f64::NAN);
        ac_analysis(&mut sys, &opts, &mut |_, x| {
            got = x[node];
            Ok(())
        })
        .unwrap();
        let want = h(l1, l2);
        assert!(
            (got - want).norm() <= 1e-9 * want.norm(),
            "sample {k}: L1 = {l1}, L2 = {l2}: {got} vs {want}"
        );
        assert!(
            (got - nominal).norm() > 1e-4 * nominal.norm(),
            "sample {k}: L1 = {l1}, L2 = {l2} give the nominal response"
        );
    }
}
