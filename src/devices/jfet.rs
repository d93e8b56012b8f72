//! Junction FET, N and P channel (ngspice level 1: Shichman–Hodges with the
//! Parker–Skellern doping-tail parameter B): two gate junctions with gmin,
//! drain and source resistances on internal nodes, gate charges with the
//! FC linearisation (grading 0.5).

use super::semiconductor::{
    CTOK, Depletion, Linearisation, ModelParams, bind_vccs, fetlim, junction_current,
    junction_temp, pnjlim, positive, stamp_vccs, thermal_voltage, vcrit,
};
use super::{AnalysisMode, Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{ConductanceSlots, Slot, Stamp};

/// `.model NAME NJF|PJF (...)` parameters (ngspice names and defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct JfetModel {
    /// +1 for NJF, −1 for PJF.
    pub polarity: f64,
    /// Threshold VTO, V (−2).
    pub vto: f64,
    /// Transconductance BETA, A/V² (1e-4).
    pub beta: f64,
    /// Channel-length modulation LAMBDA, 1/V (0).
    pub lambda: f64,
    /// Gate saturation current IS, A (1e-14).
    pub is: f64,
    /// Gate emission coefficient N (1).
    pub n: f64,
    /// Drain resistance RD, Ω (0).
    pub rd: f64,
    /// Source resistance RS, Ω (0).
    pub rs: f64,
    /// Zero-bias gate–source capacitance CGS, F (0).
    pub cgs: f64,
    /// Zero-bias gate–drain capacitance CGD, F (0).
    pub cgd: f64,
    /// Gate junction potential PB, V (1).
    pub pb: f64,
    /// Forward-bias depletion coefficient FC (0.5).
    pub fc: f64,
    /// Doping-tail parameter B (1 = plain Shichman–Hodges).
    pub b: f64,
    /// Activation energy EG of the gate saturation current, eV (1.11).
    pub eg: f64,
    /// Saturation-current temperature exponent XTI; as in ngspice 39 the
    /// (T/TNOM)^XTI factor is applied only when XTI is given.
    pub xti: Option<f64>,
    /// Nominal temperature TNOM, °C.
    pub tnom: f64,
}

impl JfetModel {
    /// Reads the parameters; `polarity` from the model type, `tnom` the default TNOM (°C).
    pub fn from_params(p: &mut ModelParams, polarity: f64, tnom: f64) -> Result<Self, String> {
        let m = JfetModel {
            polarity,
            vto: p.or(&["vto", "vt0"], -2.0),
            beta: p.or(&["beta"], 1e-4),
            lambda: p.or(&["lambda"], 0.0),
            is: p.or(&["is"], 1e-14),
            n: p.or(&["n"], 1.0),
            rd: p.or(&["rd"], 0.0),
            rs: p.or(&["rs"], 0.0),
            cgs: p.or(&["cgs"], 0.0),
            cgd: p.or(&["cgd"], 0.0),
            pb: p.or(&["pb"], 1.0),
            fc: p.or(&["fc"], 0.5),
            b: p.or(&["b"], 1.0),
            eg: p.or(&["eg"], 1.11),
            xti: p.get(&["xti"]),
            tnom: p.or(&["tnom"], tnom),
        };
        if !positive(m.is)
            || !positive(m.n)
            || m.rd < 0.0
            || m.rs < 0.0
            || !positive(m.pb)
            || !(0.0..1.0).contains(&m.fc)
            || !m.eg.is_finite()
            || m.xti.is_some_and(|x| !x.is_finite())
        {
            return Err(
                "JFET model needs IS > 0, N > 0, RD, RS ≥ 0, PB > 0, 0 ≤ FC < 1 and finite EG, XTI"
                    .into(),
            );
        }
        Ok(m)
    }

    /// Drain current from d' to s' (polarity-normalised voltages, V) and its
    /// derivatives (gm = ∂/∂vgs, gds = ∂/∂vds), A and S, `beta` area-scaled.
    pub fn drain_current(&self, beta: f64, vgs: f64, vds: f64) -> (f64, f64, f64) {
        let (vto, lam, b) = (self.vto, self.lambda, self.b);
        let bfac = (1.0 - b) / (self.pb - vto);
        if vds >= 0.0 {
            let vgst = vgs - vto;
            if vgst <= 0.0 {
                return (0.0, 0.0, 0.0);
            }
            let betap = beta * (1.0 + lam * vds);
            if vgst >= vds {
                let apart = 2.0 * b + 3.0 * bfac * (vgst - vds);
                let cpart = vds * (vds * (bfac * vds - b) + vgst * apart);
                let gm = betap * vds * (apart + 3.0 * bfac * vgst);
                let gds = betap * (vgst - vds) * apart + beta * lam * cpart;
                (betap * cpart, gm, gds)
            } else {
                let bf = vgst * bfac;
                let gm = betap * vgst * (2.0 * b + 3.0 * bf);
                let cpart = vgst * vgst * (b + bf);
                (betap * cpart, gm, lam * beta * cpart)
            }
        } else {
            let vgdt = vgs - vds - vto;
            if vgdt <= 0.0 {
                return (0.0, 0.0, 0.0);
            }
            let betap = beta * (1.0 - lam * vds);
            if vgdt + vds >= 0.0 {
                let apart = 2.0 * b + 3.0 * bfac * (vgdt + vds);
                let cpart = vds * (-vds * (-bfac * vds - b) + vgdt * apart);
                let gm = betap * vds * (apart + 3.0 * bfac * vgdt);
                let gds = betap * (vgdt + vds) * apart - beta * lam * cpart - gm;
                (betap * cpart, gm, gds)
            } else {
                let bf = vgdt * bfac;
                let gm = -betap * vgdt * (2.0 * b + 3.0 * bf);
                let cpart = vgdt * vgdt * (b + bf);
                (-betap * cpart, gm, lam * beta * cpart - gm)
            }
        }
    }
}

#[derive(Clone, Copy, Debug, Default)]
struct Scaled {
    temp: f64,
    vt: f64,
    csat: f64,
    beta: f64,
    vcrit: f64,
    gs: Depletion,
    gd: Depletion,
}

/// A JFET: drain, gate, source; internal drain/source nodes `dp`/`sp`
/// (equal to the external ones without RD/RS).
#[derive(Debug, Clone)]
pub struct Jfet {
    name: String,
    d: usize,
    g: usize,
    s: usize,
    dp: usize,
    sp: usize,
    model: JfetModel,
    area: f64,
    off: bool,
    temp: Option<f64>,
    scaled: Scaled,
    rd_slots: ConductanceSlots,
    rs_slots: ConductanceSlots,
    /// g→s' junction, g→d' junction, d'→s' by (g,s'), d'→s' by (d',s').
    slots: [[Slot; 4]; 4],
    state: usize,
    vgs_old: f64,
    vgd_old: f64,
    last_time: f64,
    /// Gate and drain currents linearised in (vgs, vgd), at the previous
    /// load and at the last one.
    lin: [Linearisation; 2],
}

impl Jfet {
    /// A JFET (see [`super::Diode::new`] for `area`, `temp`, `circuit_temp`).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        [d, g, s]: [usize; 3],
        [dp, sp]: [usize; 2],
        model: JfetModel,
        area: f64,
        off: bool,
        temp: Option<f64>,
        circuit_temp: f64,
    ) -> Self {
        let mut j = Jfet {
            name: name.into(),
            d,
            g,
            s,
            dp,
            sp,
            model,
            area,
            off,
            temp,
            scaled: Scaled {
                temp: f64::NAN,
                ..Default::default()
            },
            rd_slots: ConductanceSlots::default(),
            rs_slots: ConductanceSlots::default(),
            slots: [[Slot::default(); 4]; 4],
            state: 0,
            vgs_old: 0.0,
            vgd_old: 0.0,
            last_time: f64::NAN,
            lin: [Linearisation::default(); 2],
        };
        j.scale(circuit_temp);
        j
    }

    fn scale(&mut self, circuit_temp: f64) {
        let tc = self.temp.unwrap_or(circuit_temp);
        if self.scaled.temp == tc {
            return;
        }
        let md = &self.model;
        let (t, tnom) = (tc + CTOK, md.tnom + CTOK);
        let vt = thermal_voltage(t);
        // IS(T) = IS·exp((T/TNOM − 1)·EG/(N·vt))·(T/TNOM)^(XTI/N): ngspice 39's
        // law for N = 1 (it has no N), the diode's form otherwise.
        let nvt = md.n * vt;
        let xti = md.xti.unwrap_or(0.0);
        let is_t = md.is * ((t / tnom - 1.0) * md.eg / nvt + xti / md.n * (t / tnom).ln()).exp();
        let (pb, cfac) = junction_temp(md.pb, 0.5, tnom, t);
        let csat = is_t * self.area;
        self.scaled = Scaled {
            temp: tc,
            vt,
            csat,
            beta: md.beta * self.area,
            vcrit: vcrit(vt, csat),
            gs: Depletion::new(md.cgs * cfac * self.area, pb, 0.5, md.fc),
            gd: Depletion::new(md.cgd * cfac * self.area, pb, 0.5, md.fc),
        };
    }

    /// DC terminal behaviour at polarity-normalised vgs, vds (V): (drain
    /// current d'→s', gate current into the gate), A, with `gmin` (S) across
    /// each gate junction, at temperature `temp` (°C).
    pub fn dc(&mut self, vgs: f64, vds: f64, temp: f64, gmin: f64) -> (f64, f64) {
        self.scale(temp);
        let s = self.scaled;
        let nvt = self.model.n * s.vt;
        let (igs, _) = junction_current(vgs, s.csat, nvt);
        let (igd, _) = junction_current(vgs - vds, s.csat, nvt);
        let (id, _, _) = self.model.drain_current(s.beta, vgs, vds);
        (
            id - igd - gmin * (vgs - vds),
            igs + igd + gmin * (2.0 * vgs - vds),
        )
    }
}

impl Device for Jfet {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        if self.dp != self.d {
            self.rd_slots = b.conductance(self.d, self.dp);
        }
        if self.sp != self.s {
            self.rs_slots = b.conductance(self.s, self.sp);
        }
        let (g, dp, sp) = (self.g, self.dp, self.sp);
        self.slots = [
            bind_vccs(b, g, sp, g, sp),
            bind_vccs(b, g, dp, g, dp),
            bind_vccs(b, dp, sp, g, sp),
            bind_vccs(b, dp, sp, dp, sp),
        ];
        // qgs, its current, qgd, its current, then vgs and vgd as used (the
        // limiting references at the next time point).
        self.state = b.states(6);
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        self.scale(ctx.temp);
        let s = self.scaled;
        if ctx.mode == AnalysisMode::Transient && ctx.time != self.last_time {
            self.last_time = ctx.time;
            self.vgs_old = ctx.history[0][self.state + 4];
            self.vgd_old = ctx.history[0][self.state + 5];
        }
        let md = &self.model;
        let pol = md.polarity;
        let (vgs, vgd) = if ctx.init_junctions {
            if self.off { (0.0, 0.0) } else { (-1.0, -1.0) }
        } else if !ctx.limiting {
            (pol * ctx.vd(self.g, self.sp), pol * ctx.vd(self.g, self.dp))
        } else {
            let vgs = pol * ctx.vd(self.g, self.sp);
            let vgd = pol * ctx.vd(self.g, self.dp);
            let (vgs, l1) = pnjlim(vgs, self.vgs_old, s.vt, s.vcrit);
            let (vgd, l2) = pnjlim(vgd, self.vgd_old, s.vt, s.vcrit);
            out.limited |= l1 || l2;
            (
                fetlim(vgs, self.vgs_old, md.vto),
                fetlim(vgd, self.vgd_old, md.vto),
            )
        };
        self.vgs_old = vgs;
        self.vgd_old = vgd;
        out.state[self.state + 4] = vgs;
        out.state[self.state + 5] = vgd;
        let vds = vgs - vgd;
        let nvt = md.n * s.vt;
        let (cgs, ggs) = junction_current(vgs, s.csat, nvt);
        let (cgd, ggd) = junction_current(vgd, s.csat, nvt);
        let (mut cgs, mut ggs) = (cgs + ctx.gmin * vgs, ggs + ctx.gmin);
        let (mut cgd, mut ggd) = (cgd + ctx.gmin * vgd, ggd + ctx.gmin);
        let (id, gm, gds) = md.drain_current(s.beta, vgs, vds);

        let (qgs, capgs) = s.gs.eval(vgs);
        let (qgd, capgd) = s.gd.eval(vgd);
        if s.gs.cj0 != 0.0 || s.gd.cj0 != 0.0 {
            let (c0, i) = ctx.integrate(out.state, self.state, qgs);
            cgs += i;
            ggs += c0 * capgs;
            let (c0, i) = ctx.integrate(out.state, self.state + 2, qgd);
            cgd += i;
            ggd += c0 * capgd;
        }

        // Gate current cgs + cgd and drain current id − cgd (into d′), as
        // ngspice checks them, by vgs and vgd (vds = vgs − vgd).
        self.lin = [
            self.lin[1],
            Linearisation {
                v: [vgs, vgd],
                i: [cgs + cgd, id - cgd],
                g: [[ggs, ggd], [gm + gds, -gds - ggd]],
            },
        ];
        let md = &self.model;
        if self.dp != self.d {
            out.conductance(&self.rd_slots, self.area / md.rd);
        }
        if self.sp != self.s {
            out.conductance(&self.rs_slots, self.area / md.rs);
        }
        let [sgs, sgd, sgm, sgds] = &self.slots;
        stamp_vccs(out, sgs, ggs);
        stamp_vccs(out, sgd, ggd);
        stamp_vccs(out, sgm, gm);
        stamp_vccs(out, sgds, gds);
        out.current(self.g, self.sp, pol * (cgs - ggs * vgs));
        out.current(self.g, self.dp, pol * (cgd - ggd * vgd));
        out.current(self.dp, self.sp, pol * (id - gm * vgs - gds * vds));
    }
    fn is_nonlinear(&self) -> bool {
        true
    }
    fn currents_converged(&self, reltol: f64, abstol: f64) -> bool {
        self.lin[0].predicts(&self.lin[1], reltol, abstol)
    }
    fn initial_state(&self, x: &[f64], state: &mut [f64]) {
        let pol = self.model.polarity;
        let vgs = pol * (x[self.g] - x[self.sp]);
        let vgd = pol * (x[self.g] - x[self.dp]);
        state[self.state] = self.scaled.gs.eval(vgs).0;
        state[self.state + 1] = 0.0;
        state[self.state + 2] = self.scaled.gd.eval(vgd).0;
        state[self.state + 3] = 0.0;
        state[self.state + 4] = vgs;
        state[self.state + 5] = vgd;
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        let c = EdgeKind::Conductive;
        for (a, b) in [
            (self.d, self.dp),
            (self.s, self.sp),
            (self.g, self.sp),
            (self.g, self.dp),
            (self.dp, self.sp),
        ] {
            if a != b {
                out.push(Edge { a, b, kind: c });
            }
        }
    }
}
