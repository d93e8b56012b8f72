//! The JFET away from its nominal temperature (75 °C, TNOM 27 °C) against
//! golden data from ngspice 39 (tests/data/ngspice/jfet_temp*.cir; each is
//! run as `ngspice -b CASE.cir` by regenerate.sh there, which writes the
//! data files next to it).
//!
//! - `jfet_temp`: gate leakage (reverse-biased gate), forward gate current
//!   and drain current of N- and P-channel devices, with EG and XTI given
//!   and with their defaults. Every node voltage and branch current to 1e-6
//!   relative (both runs use reltol = 1e-9, so each simulator's own answer
//!   is far more accurate than that) plus 1e-18 A or 1 pV absolute for the
//!   exact zeros.
//! - `jfet_temp_tran`: the gate charged through 100 kΩ, which the
//!   temperature-scaled CGS, CGD and PB set; the waveform to 1e-3 of its
//!   peak (both runs use reltol = 1e-6; what remains is the two step
//!   controls' time points and linear interpolation between them). Scaling
//!   the capacitances by the 27 °C values instead moves the waveform by
//!   about 1e-2 of its peak.

use resona::analysis::{System, operating_point, transient};
use resona::elaborate::{AnalysisRequest, Elaborated};
use resona::load::load_netlist;
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ngspice")
        .join(name)
}

fn load_case(name: &str) -> Elaborated {
    load_netlist(&data(&format!("{name}.cir")), &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn read(name: &str) -> String {
    std::fs::read_to_string(data(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn jfet_currents_at_75c_match_ngspice() {
    let el = load_case("jfet_temp");
    assert_eq!(el.options.temp, 75.0);
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let op = operating_point(&mut sys, None).unwrap_or_else(|e| panic!("{e}"));
    let c = sys.circuit();
    let mut checked = 0;
    for line in read("jfet_temp.op.txt").lines() {
        let Some((name, v)) = line.split_once(" = ") else {
            continue;
        };
        let (name, v): (&str, f64) = (name.trim(), v.trim().parse().unwrap());
        let (i, floor, what) = match name.strip_suffix("#branch") {
            Some(src) => (c.branch(src), 1e-18, format!("i({src})")),
            None => (c.node(name), 1e-12, format!("v({name})")),
        };
        let i = i.unwrap_or_else(|| panic!("ngspice's {name} is not in Resona's circuit"));
        let err = (op.x[i] - v).abs();
        let tol = 1e-6 * v.abs() + floor;
        assert!(
            err <= tol,
            "{what}: Resona {:.12e}, ngspice {v:.12e}, error {err:.3e} > {tol:.3e}",
            op.x[i]
        );
        checked += 1;
    }
    assert_eq!(checked, 26);
    // The law itself, for J1's leakage (vgs = −3 V, vgd = −13 V, drain
    // off): 2·IS(T) + gmin·16 V (gmin = 1e-12 S), into the gate.
    let t = 75.0 + 273.15;
    let (tn, vt) = (27.0 + 273.15, resona::devices::semiconductor::K_OVER_Q * t);
    let is_t = 2e-12 * ((t / tn - 1.0) * 1.25 / vt).exp() * (t / tn).powf(2.2);
    let leak = 2.0 * is_t + 16e-12;
    let i_vg1 = op.x[c.branch("vg1").unwrap()];
    assert!(
        (i_vg1 + leak).abs() < 1e-6 * leak,
        "gate leakage {i_vg1:e} A vs −{leak:e} A"
    );
}

#[test]
fn jfet_gate_charging_at_75c_matches_ngspice() {
    let el = load_case("jfet_temp_tran");
    let tran = el
        .analyses
        .iter()
        .find_map(|a| match a {
            AnalysisRequest::Tran(t) => Some(t.clone()),
            _ => None,
        })
        .expect("a .tran");
    let g = el.circuit.node("g").unwrap();
    let mut sys = System::new(el.circuit, el.options).unwrap();
    let mut w: Vec<(f64, f64)> = Vec::new();
    transient(&mut sys, &tran, &mut |t, x| {
        w.push((t, x[g]));
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let text = read("jfet_temp_tran.tran.txt");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
    assert_eq!(header, ["time", "v(in)", "v(g)"]);
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let peak = rows.iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    let worst = rows
        .iter()
        .map(|r| {
            let j = w.partition_point(|p| p.0 < r[0]).clamp(1, w.len() - 1);
            let ((t0, a), (t1, b)) = (w[j - 1], w[j]);
            (a + (b - a) * (r[0] - t0) / (t1 - t0) - r[2]).abs()
        })
        .fold(0.0, f64::max);
    eprintln!("v(g): worst deviation {:.2e} of the peak", worst / peak);
    assert!(worst <= 1e-3 * peak, "v(g) deviates by {worst:e} V");
}
