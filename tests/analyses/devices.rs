//! Semiconductor devices against closed forms: the diode with series
//! resistance (implicit equation solved independently), its depletion and
//! diffusion charge, the JFET in its linear and saturation regions (N and P
//! channel), the BJT in forward-active (with Early effect) and in the
//! Ebers–Moll limits, and a non-converging circuit that must fail cleanly.
//!
//! Every DC case runs with reltol = 1e-10 so the Newton stopping rule is far
//! below the 1e-8 relative tolerance the comparisons use; the closed forms
//! include gmin (1e-12 S) exactly where SPICE puts it.

use resona::analysis::{System, TransientOptions, operating_point, transient};
use resona::circuit::Circuit;
use resona::devices::semiconductor::{BOLTZ, CHARGE};
use resona::elaborate::{Elaborated, elaborate};
use resona::netlist::{ParseOptions, parse_str};

const GMIN: f64 = 1e-12;

fn vt27() -> f64 {
    BOLTZ / CHARGE * 300.15
}

fn load(text: &str) -> Elaborated {
    let deck =
        parse_str(text, "test.cir", &ParseOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    elaborate(&deck).unwrap_or_else(|e| panic!("{e}"))
}

/// Operating point of `text`; returns the circuit and the solution.
fn op(text: &str) -> (Circuit, Vec<f64>) {
    let el = load(text);
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    (sys.into_circuit(), op.x)
}

/// |got − want| ≤ rel·|want| + 1e-16 A: the floor is the round-off of a
/// current computed as G·Δv from node voltages of a few volts (ε·5 V·0.04 S).
fn close(got: f64, want: f64, rel: f64, what: &str) {
    let err = (got - want).abs();
    assert!(
        err <= rel * want.abs() + 1e-16,
        "{what}: got {got:.12e}, want {want:.12e} (relative error {:.2e})",
        err / want.abs()
    );
}

/// Bisection on a monotone function (root in [lo, hi]).
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let flo = f(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A diode with RS = 50 Ω, N = 1.5, area 2, driven by a voltage source:
/// I solves I = 2·IS·(exp((V − I·RS/2)/(N·vt)) − 1) + gmin·(V − I·RS/2),
/// found by bisection; forward and reverse bias.
#[test]
fn diode_with_series_resistance_matches_implicit_equation() {
    let (is, n, rs, area) = (1e-14, 1.5, 50.0, 2.0);
    for v in [0.3, 0.6, 0.8, 1.0, 2.0, -5.0] {
        let text = format!(
            "diode\nV1 a 0 {v}\nD1 a 0 dm {area}\n.model dm D(IS={is} N={n} RS={rs})\n.options reltol=1e-10 vntol=1e-14 abstol=1e-18\n.end\n"
        );
        let (c, x) = op(&text);
        let i_src = -x[c.branch("v1").unwrap()];
        let vt = vt27();
        let r = rs / area;
        let f = |i: f64| {
            let vd = v - i * r;
            area * is * ((vd / (n * vt)).exp() - 1.0) + GMIN * vd - i
        };
        let want = if v > 0.0 {
            bisect(f, 0.0, v / r)
        } else {
            bisect(f, -1e-9, 0.0)
        };
        close(i_src, want, 1e-8, &format!("diode current at {v} V"));
        // The internal node exists and sits one RS drop below the anode
        // (checked in forward bias, where the drop is well above round-off).
        let ai = c.node("d1#internal").expect("internal anode node");
        if v > 0.5 {
            close(v - x[ai], want * r, 1e-8, "RS drop");
        }
    }
}

/// Depletion charge below FC·VJ and its FC linearisation above, plus the
/// diffusion charge TT·I, against the textbook closed forms; the capacitance
/// is the exact derivative of the charge.
#[test]
fn diode_charge_and_capacitance_closed_forms() {
    use resona::devices::semiconductor::ModelParams;
    use resona::devices::{Diode, DiodeModel};
    let (cjo, vj, m, fc, tt, is) = (2e-12, 0.7, 0.4, 0.5, 5e-9, 1e-14);
    let mut p = ModelParams::new(vec![
        ("cjo".into(), cjo),
        ("vj".into(), vj),
        ("m".into(), m),
        ("fc".into(), fc),
        ("tt".into(), tt),
        ("is".into(), is),
    ]);
    let model = DiodeModel::from_params(&mut p, 27.0).unwrap();
    let mut d = Diode::new("d1", 1, 0, 1, model, 1.0, false, None, 27.0);
    let vt = vt27();
    for v in [-10.0, -1.0, 0.0, 0.2, 0.349, 0.351, 0.5, 0.7] {
        let e = d.evaluate(v, 27.0, 0.0);
        let i = is * ((v / vt).exp() - 1.0);
        let gd = is * (v / vt).exp() / vt;
        let (qdep, cdep) = if v < fc * vj {
            (
                vj * cjo * (1.0 - (1.0 - v / vj).powf(1.0 - m)) / (1.0 - m),
                cjo * (1.0 - v / vj).powf(-m),
            )
        } else {
            // Linear extrapolation of C from FC·VJ, integrated.
            let f1 = vj * (1.0 - (1.0 - fc).powf(1.0 - m)) / (1.0 - m);
            let f2 = (1.0 - fc).powf(1.0 + m);
            let f3 = 1.0 - fc * (1.0 + m);
            let v0 = fc * vj;
            let c = cjo / f2 * (f3 + m * v / vj);
            let q = cjo * f1 + cjo / f2 * (f3 * (v - v0) + m / (2.0 * vj) * (v * v - v0 * v0));
            (q, c)
        };
        close(e.q, qdep + tt * i, 1e-9, &format!("charge at {v} V"));
        close(e.c, cdep + tt * gd, 1e-9, &format!("capacitance at {v} V"));
        let h = 1e-7;
        let dq = (d.evaluate(v + h, 27.0, 0.0).q - d.evaluate(v - h, 27.0, 0.0).q) / (2.0 * h);
        close(dq, e.c, 1e-5, &format!("dq/dv at {v} V"));
    }
}

/// A linear voltage ramp across a reverse-biased junction, through the
/// transient machinery: the trapezoidal rule makes the mean of two successive
/// currents exactly (q(v₁) − q(v₀))/h, which is C(v_mid)·dV/dt to O(h²); it
/// is compared with the closed form C(v) = CJO/(1 − v/VJ)^M to 1e-4 (the
/// O(h²) term is ≈ 1e-6 at these steps). The first, backward-Euler step is
/// skipped.
#[test]
fn diode_depletion_current_in_transient() {
    let (cjo, vj, m) = (1e-9, 0.8, 0.5);
    let text = format!(
        "ramp\nV1 a 0 PWL(0 0 1m -10)\nD1 a 0 dm\n.model dm D(IS=1e-14 CJO={cjo} VJ={vj} M={m})\n.tran 5u 1m 0 5u\n.end\n"
    );
    let el = load(&text);
    let k = el.circuit.branch("v1").unwrap();
    let a = el.circuit.node("a").unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let slope = -10.0 / 1e-3;
    let mut pts: Vec<(f64, f64, f64)> = Vec::new();
    transient(&mut sys, &TransientOptions::new(5e-6, 1e-3), &mut |t, x| {
        // The junction a → 0 is reverse biased by v(a) < 0; its charging
        // current flows in V1's branch (into a through the source).
        pts.push((t, x[a], x[k]));
        Ok(())
    })
    .unwrap();
    assert!(pts.len() > 100);
    let mut worst: f64 = 0.0;
    for w in pts[1..].windows(2) {
        let ((_, va, ia), (_, vb, ib)) = ((w[0].0, w[0].1, w[0].2), (w[1].0, w[1].1, w[1].2));
        let v_mid = 0.5 * (va + vb);
        let want = -cjo / (1.0 - v_mid / vj).powf(m) * slope;
        let got = 0.5 * (ia + ib);
        worst = worst.max(((got - want) / want).abs());
    }
    assert!(worst < 1e-4, "depletion current off by {worst:.2e}");
}

/// Shichman–Hodges drain current, NJF and PJF, linear and saturation, with
/// channel-length modulation; the drain terminal current also carries the
/// reverse gate–drain junction current IS·(exp(vgd/vt) − 1) + gmin·vgd.
#[test]
fn jfet_linear_and_saturation_regions() {
    let (vto, beta, lambda, is) = (-2.0, 1.3e-3, 0.02, 1e-14);
    let vt = vt27();
    for (kind, pol) in [("njf", 1.0), ("pjf", -1.0)] {
        for (vgs, vds) in [
            (-0.5, 0.5),
            (-1.0, 0.3),
            (-0.5, 5.0),
            (0.0, 3.0),
            (-1.5, 10.0),
            (-2.5, 5.0),
        ] {
            let (g, d) = (pol * vgs, pol * vds);
            let text = format!(
                "jfet\nVD d 0 {d}\nVG g 0 {g}\nJ1 d g 0 jm\n.model jm {kind}(VTO={vto} BETA={beta} LAMBDA={lambda} IS={is})\n.options reltol=1e-10 vntol=1e-14 abstol=1e-18\n.end\n"
            );
            let (c, x) = op(&text);
            let got = -pol * x[c.branch("vd").unwrap()];
            let vgst = vgs - vto;
            let id = if vgst <= 0.0 {
                0.0
            } else if vds < vgst {
                beta * (1.0 + lambda * vds) * vds * (2.0 * vgst - vds)
            } else {
                beta * (1.0 + lambda * vds) * vgst * vgst
            };
            let vgd = vgs - vds;
            let igd = is * ((vgd / vt).exp() - 1.0) + GMIN * vgd;
            let want = id - igd;
            let what = format!("{kind} drain current at vgs = {vgs}, vds = {vds}");
            if id == 0.0 {
                assert!((got - want).abs() < 1e-20, "{what}: {got:e} vs {want:e}");
            } else {
                close(got, want, 1e-8, &what);
            }
        }
    }
}

/// Gummel–Poon reduces to Ebers–Moll without VAF/IKF/ISE: collector and base
/// currents in forward-active, saturation and reverse-active operation
/// (NPN and PNP), gmin in the base current across each junction and across
/// the substrate junction, as ngspice 39 places them.
#[test]
fn bjt_ebers_moll_limits() {
    let (is, bf, br) = (2e-16, 150.0, 3.0);
    let vt = vt27();
    for (kind, pol) in [("npn", 1.0), ("pnp", -1.0)] {
        for (vbe, vce) in [
            (0.65, 5.0),
            (0.7, 0.1),
            (0.7, 0.4),
            (-0.2, -3.0),
            (0.5, -0.3),
        ] {
            let text = format!(
                "bjt\nVC c 0 {}\nVB b 0 {}\nQ1 c b 0 qm\n.model qm {kind}(IS={is} BF={bf} BR={br})\n.options reltol=1e-10 vntol=1e-14 abstol=1e-20\n.end\n",
                pol * vce,
                pol * vbe
            );
            let (c, x) = op(&text);
            let ic = -pol * x[c.branch("vc").unwrap()];
            let ib = -pol * x[c.branch("vb").unwrap()];
            let vbc = vbe - vce;
            let (ef, er) = ((vbe / vt).exp() - 1.0, (vbc / vt).exp() - 1.0);
            // ngspice's substrate junction (no ISS): gmin from the collector
            // (vertical NPN) or the base (lateral PNP) to the substrate, here ground.
            let (sub_c, sub_b) = if pol > 0.0 {
                (GMIN * vce, 0.0)
            } else {
                (0.0, GMIN * vbe)
            };
            let ic_want = is * (ef - er) - is / br * er - GMIN * vbc + sub_c;
            let ib_want = is / bf * ef + is / br * er + GMIN * (vbe + vbc) + sub_b;
            let what = format!("{kind} at vbe = {vbe}, vce = {vce}");
            close(ic, ic_want, 1e-8, &format!("IC {what}"));
            close(ib, ib_want, 1e-8, &format!("IB {what}"));
        }
    }
}

/// Forward-active with the Early effect: IC = IS·(e^(vbe/vt) − e^(vbc/vt))·(1 − vbc/VAF)
/// − (IS/BR)(e^(vbc/vt) − 1) − gmin·vbc, and with a knee current the
/// high-injection qb = q1·(1 + √(1 + 4·IS·e^(vbe/vt)/IKF))/2.
#[test]
fn bjt_forward_active_early_and_high_injection() {
    let (is, bf, vaf, ikf) = (1e-15, 100.0, 60.0, 5e-3);
    let vt = vt27();
    for with_ikf in [false, true] {
        for (vbe, vce) in [(0.6, 2.0), (0.7, 5.0), (0.75, 10.0)] {
            let knee = if with_ikf {
                format!(" IKF={ikf}")
            } else {
                String::new()
            };
            let text = format!(
                "bjt\nVC c 0 {vce}\nVB b 0 {vbe}\nQ1 c b 0 qm\n.model qm NPN(IS={is} BF={bf} VAF={vaf}{knee})\n.options reltol=1e-10 vntol=1e-14 abstol=1e-20\n.end\n"
            );
            let (c, x) = op(&text);
            let ic = -x[c.branch("vc").unwrap()];
            let vbc = vbe - vce;
            let (cbe, cbc) = (is * ((vbe / vt).exp() - 1.0), is * ((vbc / vt).exp() - 1.0));
            let q1 = 1.0 / (1.0 - vbc / vaf);
            let qb = if with_ikf {
                q1 * (1.0 + (1.0 + 4.0 * cbe / ikf).sqrt()) / 2.0
            } else {
                q1
            };
            let want = (cbe - cbc) / qb - cbc / 1.0 - GMIN * vbc + GMIN * vce;
            close(
                ic,
                want,
                1e-8,
                &format!("IC at vbe = {vbe}, vce = {vce}, ikf: {with_ikf}"),
            );
        }
    }
}

/// Model cards Resona cannot honour are refused with a clear message.
#[test]
fn unsupported_levels_and_missing_models_are_errors() {
    let deck = parse_str(
        "lvl\nV1 a 0 1\nD1 a 0 dm\n.model dm D(LEVEL=3 IS=1e-14)\n.end\n",
        "t.cir",
        &ParseOptions::default(),
    )
    .unwrap();
    let e = elaborate(&deck).unwrap_err().to_string();
    assert!(e.contains("LEVEL=3") && e.contains("dm"), "{e}");
    let deck = parse_str(
        "m\nV1 a 0 1\nQ1 a a 0 qx\n.end\n",
        "t.cir",
        &ParseOptions::default(),
    )
    .unwrap();
    let e = elaborate(&deck).unwrap_err().to_string();
    assert!(e.contains("model 'qx'") && e.contains("q1"), "{e}");
    let deck = parse_str(
        "k\nV1 a 0 1\nQ1 a a 0 dm\n.model dm D(IS=1e-14)\n.end\n",
        "t.cir",
        &ParseOptions::default(),
    )
    .unwrap();
    let e = elaborate(&deck).unwrap_err().to_string();
    assert!(e.contains("npn or pnp"), "{e}");
}

/// With gmin = 0 a current source forcing 1 A backwards through a diode has
/// no operating point: the run must end with an error naming the diode's
/// node and the diode, after Newton, gmin stepping and source stepping.
#[test]
fn non_converging_circuit_reports_the_device() {
    let el =
        load("no solution\nI1 a 0 1\nD1 a 0 dm\n.model dm D(IS=1e-14)\n.options gmin=0\n.end\n");
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let started = std::time::Instant::now();
    let e = operating_point(&mut sys, None).unwrap_err().to_string();
    assert!(
        started.elapsed().as_secs() < 10,
        "took {:?}",
        started.elapsed()
    );
    assert!(e.contains("d1") && e.contains("node a"), "{e}");
}
