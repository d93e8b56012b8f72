//! Harmonic balance (`resona::analysis::harmonic_balance`, `fresp --hb`)
//! against a phasor solution, against fine-step shooting, and along a
//! frequency sweep with hysteresis.

use resona::analysis::{
    HbOptions, HbSettings, PssOptions, System, harmonic_balance, periodic_steady_state,
};
use resona::fourier::fourier_coefficients;
use resona::fresp::{Direction, SweepOptions, sweep_direction};
use resona::load::{load_netlist, load_str};
use resona::output::resolve_vectors;
use std::f64::consts::PI;
use std::path::Path;

/// Driven series RLC (tests/data/analytic/rlc_driven.cir) at 1.2 kHz: a
/// linear circuit, so harmonic balance is exact up to round-off: v(c) =
/// |H| sin(ωt + arg H) with H = 1/(1 − ω²LC + jωRC), to 1e-9 in amplitude
/// and phase; DC and the other harmonics below 1e-12 V. This also checks
/// the signs of the capacitor's charge and of the inductor's flux.
#[test]
fn hb_of_driven_rlc_is_the_phasor_solution() {
    let el = load_netlist(Path::new("tests/data/analytic/rlc_driven.cir"), &[]).unwrap();
    let c = el.circuit.node("c").unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let f = 1.2e3;
    let sol = harmonic_balance(&mut sys, &HbOptions::new(1.0 / f, 3), None).unwrap();
    assert!(sol.converged, "{sol:?}");
    assert!(sol.newton_iterations <= 3, "{}", sol.newton_iterations);
    let w = 2.0 * PI * f;
    let (r, l, cap) = (20.0, 10e-3, 2.2e-6);
    let (re, im) = (1.0 - w * w * l * cap, w * r * cap);
    let mag = 1.0 / re.hypot(im);
    let arg = -im.atan2(re);
    // |H| sin(ωt + arg) = a cos ωt + b sin ωt with a = |H| sin arg, b = |H| cos arg.
    let (a, b) = sol.spectrum.harmonic(c, 1);
    assert!((a - mag * arg.sin()).abs() < 1e-9 * mag, "a = {a}");
    assert!((b - mag * arg.cos()).abs() < 1e-9 * mag, "b = {b}");
    assert!(sol.spectrum.harmonic(c, 0).0.abs() < 1e-12);
    for k in 2..=3 {
        let (a, b) = sol.spectrum.harmonic(c, k);
        assert!(a.hypot(b) < 1e-12, "harmonic {k}: {a}, {b}");
    }
}

/// Drive-frequency amplitude and DC value of `node` on a shooting orbit.
fn shooting(sys: &mut System, period: f64, steps: usize, node: usize) -> (f64, f64) {
    let mut po = PssOptions::new(period);
    po.steps = steps;
    po.tol = 1e-11;
    let orbit = periodic_steady_state(sys, &po, None).unwrap();
    assert!(orbit.periodic, "{steps} steps");
    let (t, y) = orbit.waveform(|x| x[node]);
    let h = fourier_coefficients(&t, &y, 2.0 * PI / period, 0.0, 1, 1).unwrap();
    (h[1].amplitude, h[0].amplitude)
}

/// A diode clipper with junction charge (tests/data/hb/diode_clipper.cir,
/// 8 V into 1k and a diode: v(a) clipped at about 0.7 V, DC −0.19 V):
/// rectifying and strongly nonlinear, with junction-voltage limiting. The
/// trapezoidal shooting orbit converges as h²: at 1000 and 2000 steps its
/// error against harmonic balance must fall by 4 (3 to 5), and harmonic
/// balance must agree with the shooting results extrapolated to h → 0
/// (Richardson, (4·S₂₀₀₀ − S₁₀₀₀)/3) to 1e-6 of the amplitude, for the
/// fundamental of v(a) and for its DC value.
#[test]
fn hb_of_diode_clipper_is_the_limit_of_fine_shooting() {
    let el = load_netlist(Path::new("tests/data/hb/diode_clipper.cir"), &[]).unwrap();
    let a = el.circuit.node("a").unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let period = 1e-3;
    let mut ho = HbOptions::new(period, 48);
    ho.tol = 1e-11;
    let sol = harmonic_balance(&mut sys, &ho, None).unwrap();
    assert!(sol.converged, "{sol:?}");
    eprintln!(
        "HB: {} Newton, {} GMRES, truncation {:.2e}",
        sol.newton_iterations, sol.linear_iterations, sol.truncation
    );
    assert!(
        sol.truncation < 1e-7,
        "K = 48 resolves the clipper: {}",
        sol.truncation
    );
    let (ha, hb) = sol.spectrum.harmonic(a, 1);
    let hb_amp = ha.hypot(hb);
    let hb_dc = sol.spectrum.harmonic(a, 0).0;
    let (a1, d1) = shooting(&mut sys, period, 1000, a);
    let (a2, d2) = shooting(&mut sys, period, 2000, a);
    let ratio = (a1 - hb_amp) / (a2 - hb_amp);
    let ratio_dc = (d1 - hb_dc) / (d2 - hb_dc);
    eprintln!(
        "A: HB {hb_amp:.9} S1000 {a1:.9} S2000 {a2:.9} ratio {ratio:.3}; DC: HB {hb_dc:.9} {d1:.9} {d2:.9} ratio {ratio_dc:.3}"
    );
    assert!((3.0..5.0).contains(&ratio), "amplitude error ratio {ratio}");
    assert!((3.0..5.0).contains(&ratio_dc), "DC error ratio {ratio_dc}");
    let extrapolated = (4.0 * a2 - a1) / 3.0;
    let extrapolated_dc = (4.0 * d2 - d1) / 3.0;
    assert!((extrapolated - hb_amp).abs() < 1e-6 * hb_amp);
    assert!((extrapolated_dc - hb_dc).abs() < 1e-6 * hb_amp);
}

/// `.options solver=faer` reaches the harmonic-balance preconditioner: the
/// clipper's solve (K = 16) under faer's LU agrees with the refactoring LU's
/// to 1e-9 of the amplitude (both converge to the Newton tolerance 1e-11 of
/// the amplitude; the preconditioner changes only the GMRES path). That the
/// workspace builds faer's LU then is checked beside the code.
#[test]
fn hb_preconditioner_follows_the_solver_option() {
    let solve = |solver: &str| {
        let el = load_netlist(Path::new("tests/data/hb/diode_clipper.cir"), &[]).unwrap();
        let a = el.circuit.node("a").unwrap();
        let mut options = el.options.clone();
        options.solver = match solver {
            "faer" => resona::analysis::SolverKind::Faer,
            _ => resona::analysis::SolverKind::Refactor,
        };
        let mut sys = System::new(el.circuit, options).unwrap();
        let mut ho = HbOptions::new(1e-3, 16);
        ho.tol = 1e-11;
        let sol = harmonic_balance(&mut sys, &ho, None).unwrap();
        assert!(sol.converged, "{solver}: {sol:?}");
        let (ha, hb) = sol.spectrum.harmonic(a, 1);
        (
            ha.hypot(hb),
            sol.spectrum.harmonic(a, 0).0,
            sol.linear_iterations,
        )
    };
    let (amp_r, dc_r, it_r) = solve("refactor");
    let (amp_f, dc_f, it_f) = solve("faer");
    eprintln!(
        "refactor: A {amp_r:.12} DC {dc_r:.12} ({it_r} GMRES); faer: A {amp_f:.12} DC {dc_f:.12} ({it_f} GMRES)"
    );
    assert!((amp_r - amp_f).abs() < 1e-9 * amp_r);
    assert!((dc_r - dc_f).abs() < 1e-9 * amp_r);
}

/// The Duffing pair (netlists/duffing_pair.cir) driven at F = 0.4 V, where
/// its first resonance is bistable: `fresp` by harmonic balance against
/// `fresp` by shooting at 800 steps per period, ω·RC 1.0 … 1.6, both
/// directions. The same points jump (up and down differ by more than 1 %
/// at the same frequencies), and every amplitude agrees with shooting to
/// 2e-4, the trapezoidal error of 800 steps near this resonance (3.7e-4
/// measured at 400 steps, scaling as h²). Stability flags agree.
#[test]
fn hb_fresp_of_bistable_pair_matches_shooting() {
    let text = std::fs::read_to_string("netlists/duffing_pair.cir")
        .unwrap()
        .replace(".param F=0.1 WN=1.08", ".param F=0.4 WN=1.08");
    assert!(text.contains(".param F=0.4"));
    let rc = 10e3 * 96.4e-9;
    let omegas: Vec<f64> = (0..25).map(|k| (1.0 + 0.025 * k as f64) / rc).collect();
    let run = |hb: bool, d: Direction| {
        let el = load_str(&text, "pair_f04.cir", &[]).unwrap();
        let probes = resolve_vectors(&el.circuit, &["v(v1)".into(), "v(v2)".into()]).unwrap();
        let mut sys = System::new(el.circuit, el.options).unwrap();
        let o = SweepOptions {
            source: "vdrv".into(),
            omegas: omegas.clone(),
            steps: 800,
            error_controlled_steps: false,
            tol: 1e-9,
            harmonic_balance: hb.then(HbSettings::default),
        };
        sweep_direction(&mut sys, &probes, &o, d, &mut |_| Ok(())).unwrap()
    };
    let (hb_up, hb_down) = (run(true, Direction::Up), run(true, Direction::Down));
    let (sh_up, sh_down) = (run(false, Direction::Up), run(false, Direction::Down));
    let n = omegas.len();
    let mut bistable = 0;
    for k in 0..n {
        let (hu, hd) = (&hb_up[k], &hb_down[n - 1 - k]);
        let (su, sd) = (&sh_up[k], &sh_down[n - 1 - k]);
        assert_eq!(hu.omega, hd.omega);
        for (h, s) in [(hu, su), (hd, sd)] {
            assert!(h.periodic && s.periodic);
            assert_eq!(h.stable, s.stable, "ω·RC = {}", h.omega * rc);
            for p in 0..2 {
                let (x, y) = (h.amplitudes[p], s.amplitudes[p]);
                assert!(
                    (x / y - 1.0).abs() < 2e-4,
                    "ω·RC = {:.3}, probe {p}: HB {x} vs shooting {y}",
                    h.omega * rc
                );
            }
        }
        let hb_split = (hu.amplitudes[0] / hd.amplitudes[0] - 1.0).abs() > 0.01;
        let sh_split = (su.amplitudes[0] / sd.amplitudes[0] - 1.0).abs() > 0.01;
        assert_eq!(hb_split, sh_split, "ω·RC = {:.3}", hu.omega * rc);
        bistable += hb_split as usize;
    }
    assert!(
        bistable >= 3,
        "the sweep crosses the bistable interval ({bistable} points)"
    );
    // Harmonic balance integrates only the stability periods.
    let hb_periods: usize = hb_up.iter().chain(&hb_down).map(|p| p.periods).sum();
    let sh_periods: usize = sh_up.iter().chain(&sh_down).map(|p| p.periods).sum();
    eprintln!("periods integrated: HB {hb_periods}, shooting {sh_periods}");
}
