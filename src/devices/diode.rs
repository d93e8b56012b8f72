//! Junction diode (SPICE3 / ngspice level 1): exponential junction with
//! emission coefficient, optional reverse breakdown, gmin across the junction,
//! series resistance on an internal anode node, depletion charge (FC
//! linearised) and diffusion charge TT·I.

use super::semiconductor::{
    CTOK, Depletion, Linearisation, ModelParams, bind_vccs, junction_current, junction_temp,
    pnjlim, positive, stamp_vccs, thermal_voltage, vcrit,
};
use super::{AnalysisMode, Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{ConductanceSlots, Slot, Stamp};

/// `.model NAME D (...)` parameters (ngspice names and defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct DiodeModel {
    /// Saturation current IS, A (1e-14).
    pub is: f64,
    /// Emission coefficient N (1).
    pub n: f64,
    /// Series resistance RS, Ω (0).
    pub rs: f64,
    /// Zero-bias junction capacitance CJO, F (0).
    pub cjo: f64,
    /// Junction potential VJ, V (1).
    pub vj: f64,
    /// Grading coefficient M (0.5).
    pub m: f64,
    /// Transit time TT, s (0).
    pub tt: f64,
    /// Forward-bias depletion coefficient FC (0.5).
    pub fc: f64,
    /// Reverse breakdown voltage BV, V (none).
    pub bv: Option<f64>,
    /// Current at BV, A (1e-3).
    pub ibv: f64,
    /// Activation energy EG, eV (1.11).
    pub eg: f64,
    /// Saturation-current temperature exponent XTI (3).
    pub xti: f64,
    /// Nominal temperature TNOM, °C (the circuit's TNOM option).
    pub tnom: f64,
}

impl DiodeModel {
    /// Reads the parameters from a model card; `tnom` is the default TNOM (°C).
    pub fn from_params(p: &mut ModelParams, tnom: f64) -> Result<Self, String> {
        let m = DiodeModel {
            is: p.or(&["is", "js"], 1e-14),
            n: p.or(&["n"], 1.0),
            rs: p.or(&["rs"], 0.0),
            cjo: p.or(&["cjo", "cj0", "cj"], 0.0),
            vj: p.or(&["vj", "pb"], 1.0),
            m: p.or(&["m", "mj"], 0.5),
            tt: p.or(&["tt"], 0.0),
            fc: p.or(&["fc"], 0.5),
            bv: p.get(&["bv"]),
            ibv: p.or(&["ibv"], 1e-3),
            eg: p.or(&["eg"], 1.11),
            xti: p.or(&["xti"], 3.0),
            tnom: p.or(&["tnom"], tnom),
        };
        if !positive(m.is)
            || !positive(m.n)
            || m.rs < 0.0
            || !positive(m.vj)
            || m.m >= 1.0
            || !(0.0..1.0).contains(&m.fc)
        {
            return Err(
                "diode model needs IS > 0, N > 0, RS ≥ 0, VJ > 0, M < 1 and 0 ≤ FC < 1".into(),
            );
        }
        Ok(m)
    }
}

/// Temperature- and area-scaled constants of one diode.
#[derive(Clone, Copy, Debug, Default)]
struct Scaled {
    temp: f64,
    vte: f64,
    csat: f64,
    vcrit: f64,
    bv: Option<f64>,
    depl: Depletion,
}

/// DC and charge evaluation of the junction at `vd` (V).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiodeEval {
    /// Junction current including gmin·vd, A.
    pub id: f64,
    /// Its conductance, S.
    pub gd: f64,
    /// Junction charge (depletion + TT·I), C.
    pub q: f64,
    /// Its capacitance, F.
    pub c: f64,
}

/// A diode from `anode` to `cathode` (current flows anode → cathode).
#[derive(Debug, Clone)]
pub struct Diode {
    name: String,
    a: usize,
    k: usize,
    /// Internal anode (= `a` without series resistance).
    ap: usize,
    model: DiodeModel,
    area: f64,
    off: bool,
    temp: Option<f64>,
    scaled: Scaled,
    rs_slots: ConductanceSlots,
    j_slots: [Slot; 4],
    state: usize,
    vd_old: f64,
    last_time: f64,
    /// The junction's linearisation at the previous load and at the last one.
    lin: [Linearisation; 2],
}

impl Diode {
    /// A diode; `ap` is its internal anode node (pass `a` when RS = 0), `area`
    /// the area factor, `temp` an instance temperature (°C) overriding the
    /// circuit's, `circuit_temp` the circuit temperature (°C) assumed until the
    /// first evaluation.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        a: usize,
        k: usize,
        ap: usize,
        model: DiodeModel,
        area: f64,
        off: bool,
        temp: Option<f64>,
        circuit_temp: f64,
    ) -> Self {
        let mut d = Diode {
            name: name.into(),
            a,
            k,
            ap,
            model,
            area,
            off,
            temp,
            scaled: Scaled {
                temp: f64::NAN,
                ..Default::default()
            },
            rs_slots: ConductanceSlots::default(),
            j_slots: [Slot::default(); 4],
            state: 0,
            vd_old: 0.0,
            last_time: f64::NAN,
            lin: [Linearisation::default(); 2],
        };
        d.scale(circuit_temp);
        d
    }

    fn scale(&mut self, circuit_temp: f64) {
        let tc = self.temp.unwrap_or(circuit_temp);
        if self.scaled.temp == tc {
            return;
        }
        let md = &self.model;
        let (t, tnom) = (tc + CTOK, md.tnom + CTOK);
        let vt = thermal_voltage(t);
        let vte = md.n * vt;
        let is_t = md.is * ((t / tnom - 1.0) * md.eg / vte + md.xti / md.n * (t / tnom).ln()).exp();
        let csat = is_t * self.area;
        let (pb, cfac) = junction_temp(md.vj, md.m, tnom, t);
        // Breakdown: the knee voltage that gives IBV at BV (SPICE's iteration).
        let bv = md.bv.map(|bv| {
            let cbv = md.ibv * self.area;
            if cbv < csat * bv / vt {
                bv
            } else {
                let mut xbv = bv - vt * (1.0 + cbv / csat).ln();
                for _ in 0..25 {
                    xbv = bv - vt * (cbv / csat + 1.0 - xbv / vt).ln();
                    let xcbv = csat * (((bv - xbv) / vt).exp() - 1.0 + xbv / vt);
                    if (xcbv - cbv).abs() <= 1e-3 * cbv {
                        break;
                    }
                }
                xbv
            }
        });
        self.scaled = Scaled {
            temp: tc,
            vte,
            csat,
            vcrit: vcrit(vte, csat),
            bv,
            depl: Depletion::new(md.cjo * cfac * self.area, pb, md.m, md.fc),
        };
    }

    /// The junction's current, conductance, charge and capacitance at `vd`
    /// (V) and temperature `temp` (°C), with `gmin` (S) across it.
    pub fn evaluate(&mut self, vd: f64, temp: f64, gmin: f64) -> DiodeEval {
        self.scale(temp);
        let s = &self.scaled;
        let (i, g) = match s.bv {
            Some(bv) if vd < -bv => {
                let e = (-(bv + vd) / s.vte).exp();
                (-s.csat * e, s.csat * e / s.vte)
            }
            _ => junction_current(vd, s.csat, s.vte),
        };
        let (qd, cd) = s.depl.eval(vd);
        DiodeEval {
            id: i + gmin * vd,
            gd: g + gmin,
            q: qd + self.model.tt * i,
            c: cd + self.model.tt * g,
        }
    }

    fn has_charge(&self) -> bool {
        self.model.cjo != 0.0 || self.model.tt != 0.0
    }
}

impl Device for Diode {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        if self.ap != self.a {
            self.rs_slots = b.conductance(self.a, self.ap);
        }
        self.j_slots = bind_vccs(b, self.ap, self.k, self.ap, self.k);
        // Charge, its current, the junction voltage used (the limiting
        // reference at the next time point, as SPICE keeps it in its state)
        // and an unused slot that keeps the (charge, derivative) pairs of
        // every device bound after this one at even indices.
        self.state = b.states(4);
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        self.scale(ctx.temp);
        let s = self.scaled;
        if ctx.mode == AnalysisMode::Transient && ctx.time != self.last_time {
            // A new time point (or a retry): limit from the last accepted point.
            self.last_time = ctx.time;
            self.vd_old = ctx.history[0][self.state + 2];
        }
        let vd = if ctx.init_junctions {
            if self.off { 0.0 } else { s.vcrit }
        } else if !ctx.limiting {
            ctx.vd(self.ap, self.k)
        } else {
            let v = ctx.vd(self.ap, self.k);
            let (v, lim) = match s.bv {
                Some(bv) if v < (-bv + 10.0 * s.vte).min(0.0) => {
                    let (t, lim) = pnjlim(-(v + bv), -(self.vd_old + bv), s.vte, s.vcrit);
                    (-(t + bv), lim)
                }
                _ => pnjlim(v, self.vd_old, s.vte, s.vcrit),
            };
            out.limited |= lim;
            v
        };
        self.vd_old = vd;
        out.state[self.state + 2] = vd;
        let e = self.evaluate(vd, ctx.temp, ctx.gmin);
        let (mut i, mut g) = (e.id, e.gd);
        if self.has_charge() {
            let (c0, iq) = ctx.integrate(out.state, self.state, e.q);
            i += iq;
            g += c0 * e.c;
        }
        self.lin = [
            self.lin[1],
            Linearisation {
                v: [vd, 0.0],
                i: [i, 0.0],
                g: [[g, 0.0], [0.0, 0.0]],
            },
        ];
        if self.ap != self.a {
            out.conductance(&self.rs_slots, self.area / self.model.rs);
        }
        stamp_vccs(out, &self.j_slots, g);
        out.current(self.ap, self.k, i - g * vd);
    }
    fn is_nonlinear(&self) -> bool {
        true
    }
    fn currents_converged(&self, reltol: f64, abstol: f64) -> bool {
        self.lin[0].predicts(&self.lin[1], reltol, abstol)
    }
    fn initial_state(&self, x: &[f64], state: &mut [f64]) {
        let mut d = self.clone();
        let e = d.evaluate(x[self.ap] - x[self.k], self.scaled.temp, 0.0);
        state[self.state] = e.q;
        state[self.state + 1] = 0.0;
        state[self.state + 2] = x[self.ap] - x[self.k];
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        if self.ap != self.a {
            out.push(Edge {
                a: self.a,
                b: self.ap,
                kind: EdgeKind::Conductive,
            });
        }
        out.push(Edge {
            a: self.ap,
            b: self.k,
            kind: EdgeKind::Conductive,
        });
    }
}
