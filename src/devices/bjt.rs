//! Bipolar transistor, NPN and PNP: the Gummel–Poon model as SPICE3/ngspice
//! evaluate it (level 1). Transport current with Early effect and high-level
//! injection, B–E and B–C leakage, gmin across both junctions (in the base
//! current, where ngspice puts it), RB/RC/RE on internal nodes, depletion
//! charges (FC linearised), diffusion charges TF·I/qb (TF's bias dependence
//! through XTF, VTF, ITF) and TR·I, the substrate junction's depletion charge
//! (CJS), and the base resistance falling from RB to RBM with qb or through IRB.

use super::semiconductor::{
    CTOK, Depletion, Linearisation, ModelParams, bind_vccs, junction_current, junction_temp,
    pnjlim, positive, stamp_vccs, thermal_voltage, vcrit,
};
use super::{AnalysisMode, Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{ConductanceSlots, Slot, Stamp};

/// Gummel–Poon parameters Resona accepts but does not model.
pub const IGNORED_BJT_PARAMS: &[&str] = &[
    "ptf", "xcjc", "kf", "af", "iss", "ns", "nk", "quasimod", "rco", "vo", "gamma", "qco",
];

/// Where the substrate junction sits (ngspice's SUBS): on the collector of a
/// vertical transistor (NPN default) or the base of a lateral one (PNP default).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Substrate {
    /// Substrate–collector junction.
    Vertical,
    /// Substrate–base junction.
    Lateral,
}

/// `.model NAME NPN|PNP (...)` parameters (ngspice names and defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct BjtModel {
    /// +1 for NPN, −1 for PNP.
    pub polarity: f64,
    /// Transport saturation current IS, A (1e-16).
    pub is: f64,
    /// Ideal forward beta BF (100).
    pub bf: f64,
    /// Ideal reverse beta BR (1).
    pub br: f64,
    /// Forward emission coefficient NF (1).
    pub nf: f64,
    /// Reverse emission coefficient NR (1).
    pub nr: f64,
    /// Forward Early voltage VAF, V (∞; 0 = ∞).
    pub vaf: f64,
    /// Reverse Early voltage VAR, V (∞).
    pub var: f64,
    /// Forward knee current IKF, A (∞).
    pub ikf: f64,
    /// Reverse knee current IKR, A (∞).
    pub ikr: f64,
    /// B–E leakage saturation current ISE, A (0).
    pub ise: f64,
    /// B–E leakage emission coefficient NE (1.5).
    pub ne: f64,
    /// B–C leakage saturation current ISC, A (0).
    pub isc: f64,
    /// B–C leakage emission coefficient NC (2).
    pub nc: f64,
    /// Zero-bias base resistance RB, Ω (0).
    pub rb: f64,
    /// Minimum base resistance at high current RBM, Ω (RB).
    pub rbm: f64,
    /// Base current where the base resistance is halfway from RB to RBM, IRB, A
    /// (∞: RB falls with 1/qb instead).
    pub irb: f64,
    /// Emitter resistance RE, Ω (0).
    pub re: f64,
    /// Collector resistance RC, Ω (0).
    pub rc: f64,
    /// B–E zero-bias depletion capacitance CJE, F (0).
    pub cje: f64,
    /// B–E built-in potential VJE, V (0.75).
    pub vje: f64,
    /// B–E grading MJE (0.33).
    pub mje: f64,
    /// B–C zero-bias depletion capacitance CJC, F (0).
    pub cjc: f64,
    /// B–C built-in potential VJC, V (0.75).
    pub vjc: f64,
    /// B–C grading MJC (0.33).
    pub mjc: f64,
    /// Ideal forward transit time TF, s (0).
    pub tf: f64,
    /// TF bias coefficient XTF (0).
    pub xtf: f64,
    /// TF dependence on vbc, VTF, V (∞: none).
    pub vtf: f64,
    /// TF dependence on the forward current, ITF, A (0: none).
    pub itf: f64,
    /// Zero-bias substrate capacitance CJS (CCS, CSUB), F (0).
    pub cjs: f64,
    /// Substrate junction potential VJS (PS), V (0.75).
    pub vjs: f64,
    /// Substrate junction grading MJS (MS) (0).
    pub mjs: f64,
    /// Ideal reverse transit time TR, s (0).
    pub tr: f64,
    /// Forward-bias depletion coefficient FC (0.5).
    pub fc: f64,
    /// Energy gap EG, eV (1.11).
    pub eg: f64,
    /// IS temperature exponent XTI (3).
    pub xti: f64,
    /// Beta temperature exponent XTB (0).
    pub xtb: f64,
    /// Nominal temperature TNOM, °C.
    pub tnom: f64,
    /// Substrate junction placement (SUBS = 1 vertical, −1 lateral).
    pub subs: Substrate,
}

fn inv(x: f64) -> f64 {
    if x == 0.0 || x.is_infinite() {
        0.0
    } else {
        1.0 / x
    }
}

impl BjtModel {
    /// Reads the parameters; the names of parameters accepted but not
    /// modelled are returned alongside.
    pub fn from_params(
        p: &mut ModelParams,
        polarity: f64,
        tnom: f64,
    ) -> Result<(Self, Vec<String>), String> {
        let m = BjtModel {
            polarity,
            is: p.or(&["is"], 1e-16),
            bf: p.or(&["bf"], 100.0),
            br: p.or(&["br"], 1.0),
            nf: p.or(&["nf"], 1.0),
            nr: p.or(&["nr"], 1.0),
            vaf: p.or(&["vaf", "va"], 0.0),
            var: p.or(&["var", "vb"], 0.0),
            ikf: p.or(&["ikf", "ik"], 0.0),
            ikr: p.or(&["ikr"], 0.0),
            ise: p.or(&["ise"], 0.0),
            ne: p.or(&["ne"], 1.5),
            isc: p.or(&["isc"], 0.0),
            nc: p.or(&["nc"], 2.0),
            rb: p.or(&["rb"], 0.0),
            rbm: p.get(&["rbm"]).unwrap_or_else(|| p.or(&["rb"], 0.0)),
            irb: p.or(&["irb"], 0.0),
            re: p.or(&["re"], 0.0),
            rc: p.or(&["rc"], 0.0),
            cje: p.or(&["cje"], 0.0),
            vje: p.or(&["vje", "pe"], 0.75),
            mje: p.or(&["mje", "me"], 0.33),
            cjc: p.or(&["cjc"], 0.0),
            vjc: p.or(&["vjc", "pc"], 0.75),
            mjc: p.or(&["mjc", "mc"], 0.33),
            tf: p.or(&["tf"], 0.0),
            xtf: p.or(&["xtf"], 0.0),
            vtf: p.or(&["vtf"], 0.0),
            itf: p.or(&["itf"], 0.0),
            cjs: p.or(&["cjs", "ccs", "csub"], 0.0),
            vjs: p.or(&["vjs", "ps"], 0.75),
            mjs: p.or(&["mjs", "ms"], 0.0),
            tr: p.or(&["tr"], 0.0),
            fc: p.or(&["fc"], 0.5),
            eg: p.or(&["eg"], 1.11),
            xti: p.or(&["xti"], 3.0),
            xtb: p.or(&["xtb"], 0.0),
            tnom: p.or(&["tnom"], tnom),
            subs: match p.get(&["subs"]) {
                Some(s) if s < 0.0 => Substrate::Lateral,
                Some(_) => Substrate::Vertical,
                None if polarity > 0.0 => Substrate::Vertical,
                None => Substrate::Lateral,
            },
        };
        let ignored = p.ignore(IGNORED_BJT_PARAMS);
        if !positive(m.is)
            || !positive(m.bf)
            || !positive(m.br)
            || !positive(m.nf)
            || !positive(m.nr)
        {
            return Err("BJT model needs IS, BF, BR, NF, NR > 0".into());
        }
        if m.rb < 0.0
            || m.rbm < 0.0
            || m.irb < 0.0
            || m.xtf < 0.0
            || m.itf < 0.0
            || m.cjs < 0.0
            || !positive(m.vjs)
            || !(0.0..1.0).contains(&m.mjs)
            || m.re < 0.0
            || m.rc < 0.0
            || !positive(m.vje)
            || !positive(m.vjc)
            || !(0.0..1.0).contains(&m.fc)
        {
            return Err("BJT model needs RB, RBM, IRB, RE, RC, XTF, ITF, CJS ≥ 0, VJE, VJC, VJS > 0, 0 ≤ FC < 1 and 0 ≤ MJS < 1".into());
        }
        Ok((m, ignored))
    }
}

#[derive(Clone, Copy, Debug, Default)]
struct Scaled {
    temp: f64,
    vt: f64,
    csat: f64,
    bf: f64,
    br: f64,
    c2: f64,
    c4: f64,
    vcrit: f64,
    be: Depletion,
    bc: Depletion,
    sub: Depletion,
}

/// One evaluation of the transistor at polarity-normalised vbe, vbc (V).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BjtEval {
    /// Transport current c'→e', A.
    pub it: f64,
    /// ∂it/∂vbe, ∂it/∂vbc, S.
    pub dit: [f64; 2],
    /// B–E base current b'→e' (with gmin), A, and its conductance, S.
    pub ibe: f64,
    /// ∂ibe/∂vbe, S.
    pub gpi: f64,
    /// B–C base current b'→c' (with gmin), A.
    pub ibc: f64,
    /// ∂ibc/∂vbc, S.
    pub gmu: f64,
    /// B–E charge, C, and ∂/∂vbe, ∂/∂vbc (F).
    pub qbe: f64,
    /// ∂qbe/∂vbe, ∂qbe/∂vbc, F.
    pub cbe: [f64; 2],
    /// B–C charge, C.
    pub qbc: f64,
    /// ∂qbc/∂vbc, F.
    pub cbc: f64,
    /// Conductance of the base resistance b→b′ (RBM + (RB − RBM)/qb, or IRB's
    /// form), S; 0 without RB. Held constant within an iteration, as ngspice does.
    pub gx: f64,
}

/// A bipolar transistor: collector, base, emitter and their internal nodes.
#[derive(Debug, Clone)]
pub struct Bjt {
    name: String,
    c: usize,
    b: usize,
    e: usize,
    cp: usize,
    bp: usize,
    ep: usize,
    /// Substrate node (ground for a three-terminal instance).
    sub: usize,
    model: BjtModel,
    area: f64,
    off: bool,
    temp: Option<f64>,
    scaled: Scaled,
    r_slots: [ConductanceSlots; 3],
    sub_slots: ConductanceSlots,
    /// it by (b',e'), it by (b',c'), ibe by (b',e'), ibe by (b',c'), ibc by (b',c').
    slots: [[Slot; 4]; 5],
    state: usize,
    vbe_old: f64,
    vbc_old: f64,
    last_time: f64,
    /// Collector and base currents linearised in (vbe, vbc), at the
    /// previous load and at the last one.
    lin: [Linearisation; 2],
}

impl Bjt {
    /// A BJT with external nodes `[c, b, e, substrate]` and internal
    /// `[c', b', e']` (equal to the external ones where RC/RB/RE are zero).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        [c, b, e, sub]: [usize; 4],
        [cp, bp, ep]: [usize; 3],
        model: BjtModel,
        area: f64,
        off: bool,
        temp: Option<f64>,
        circuit_temp: f64,
    ) -> Self {
        let mut q = Bjt {
            name: name.into(),
            c,
            b,
            e,
            cp,
            bp,
            ep,
            sub,
            model,
            area,
            off,
            temp,
            scaled: Scaled {
                temp: f64::NAN,
                ..Default::default()
            },
            r_slots: [ConductanceSlots::default(); 3],
            sub_slots: ConductanceSlots::default(),
            slots: [[Slot::default(); 4]; 5],
            state: 0,
            vbe_old: 0.0,
            vbc_old: 0.0,
            last_time: f64::NAN,
            lin: [Linearisation::default(); 2],
        };
        q.scale(circuit_temp);
        q
    }

    fn scale(&mut self, circuit_temp: f64) {
        let tc = self.temp.unwrap_or(circuit_temp);
        if self.scaled.temp == tc {
            return;
        }
        let md = &self.model;
        let (t, tnom) = (tc + CTOK, md.tnom + CTOK);
        let vt = thermal_voltage(t);
        let ratlog = (t / tnom).ln();
        let factlog = (t / tnom - 1.0) * md.eg / vt + md.xti * ratlog;
        let bfactor = (ratlog * md.xtb).exp();
        let (pe, fe) = junction_temp(md.vje, md.mje, tnom, t);
        let (pc, fcc) = junction_temp(md.vjc, md.mjc, tnom, t);
        let csat = md.is * factlog.exp() * self.area;
        self.scaled = Scaled {
            temp: tc,
            vt,
            csat,
            bf: md.bf * bfactor,
            br: md.br * bfactor,
            c2: md.ise * (factlog / md.ne).exp() / bfactor * self.area,
            c4: md.isc * (factlog / md.nc).exp() / bfactor * self.area,
            vcrit: vcrit(vt, csat),
            be: Depletion::new(md.cje * fe * self.area, pe, md.mje, md.fc),
            bc: Depletion::new(md.cjc * fcc * self.area, pc, md.mjc, md.fc),
            // The substrate junction has no FC: its charge is continued from 0 V.
            sub: {
                let (ps, fs) = junction_temp(md.vjs, md.mjs, tnom, t);
                Depletion::new(md.cjs * fs * self.area, ps, md.mjs, 0.0)
            },
        };
    }

    /// Evaluates the transistor at polarity-normalised `vbe`, `vbc` (V), at
    /// temperature `temp` (°C), with `gmin` (S) across each junction.
    pub fn evaluate(&mut self, vbe: f64, vbc: f64, temp: f64, gmin: f64) -> BjtEval {
        self.scale(temp);
        let s = self.scaled;
        let md = &self.model;
        let vt = s.vt;
        let (cbe, gbe) = junction_current(vbe, s.csat, md.nf * vt);
        let (mut cben, mut gben) = if s.c2 == 0.0 {
            (0.0, 0.0)
        } else {
            junction_current(vbe, s.c2, md.ne * vt)
        };
        cben += gmin * vbe;
        gben += gmin;
        let (cbc, gbc) = junction_current(vbc, s.csat, md.nr * vt);
        let (mut cbcn, mut gbcn) = if s.c4 == 0.0 {
            (0.0, 0.0)
        } else {
            junction_current(vbc, s.c4, md.nc * vt)
        };
        cbcn += gmin * vbc;
        gbcn += gmin;
        // Base charge qb (Early effect and high injection).
        let (ivaf, ivar) = (inv(md.vaf), inv(md.var));
        let (oik, oikr) = (inv(md.ikf * self.area), inv(md.ikr * self.area));
        let q1 = 1.0 / (1.0 - ivaf * vbc - ivar * vbe);
        let (qb, dqbdve, dqbdvc) = if oik == 0.0 && oikr == 0.0 {
            (q1, q1 * q1 * ivar, q1 * q1 * ivaf)
        } else {
            let q2 = oik * cbe + oikr * cbc;
            let arg = (1.0 + 4.0 * q2).max(0.0);
            let sq = if arg != 0.0 { arg.sqrt() } else { 1.0 };
            let qb = q1 * (1.0 + sq) / 2.0;
            (
                qb,
                q1 * (qb * ivar + oik * gbe / sq),
                q1 * (qb * ivaf + oikr * gbc / sq),
            )
        };
        let it = (cbe - cbc) / qb;
        let go = (gbc + (cbe - cbc) * dqbdvc / qb) / qb;
        let gm = (gbe - (cbe - cbc) * dqbdve / qb) / qb - go;
        // Charges.
        let (mut qf, mut cf, mut cf_bc) = (md.tf * cbe, md.tf * gbe, 0.0);
        if md.tf != 0.0 && vbe > 0.0 {
            // TF·(1 + XTF·(IF/(IF + ITF))²·exp(vbc/(1.44·VTF))): argtf multiplies
            // IF, arg2 is its vbe derivative's factor, arg3 the vbc one's.
            let (mut argtf, mut arg2, mut arg3) = (0.0, 0.0, 0.0);
            if md.xtf != 0.0 {
                let vbc_factor = inv(1.44 * md.vtf);
                argtf = md.xtf * (vbc * vbc_factor).exp();
                arg2 = argtf;
                if md.itf != 0.0 {
                    let r = cbe / (cbe + md.itf * self.area);
                    argtf *= r * r;
                    arg2 = argtf * (3.0 - r - r);
                }
                arg3 = cbe * argtf * vbc_factor;
            }
            let c = cbe * (1.0 + argtf) / qb;
            qf = md.tf * c;
            cf = md.tf * (gbe * (1.0 + arg2) - c * dqbdve) / qb;
            cf_bc = md.tf * (arg3 - c * dqbdvc) / qb;
        }
        let (qje, cje) = s.be.eval(vbe);
        let (qjc, cjc) = s.bc.eval(vbc);
        // Base resistance (ngspice's rbpr, rbpi, xjrb), area-scaled.
        let gx = if md.rb == 0.0 {
            0.0
        } else {
            let rbpr = md.rbm / self.area;
            let rbpi = md.rb / self.area - rbpr;
            let irb = md.irb * self.area;
            let rx = if irb != 0.0 {
                // DC base current (with gmin), as ngspice's cb.
                let cb = cbe / s.bf + cben + cbc / s.br + cbcn;
                let a1 = (cb / irb).max(1e-9);
                let z = (-1.0 + (1.0 + 14.59025 * a1).sqrt()) / 2.4317 / a1.sqrt();
                let tz = z.tan();
                rbpr + 3.0 * rbpi * (tz - z) / z / tz / tz
            } else {
                rbpr + rbpi / qb
            };
            if rx != 0.0 { 1.0 / rx } else { 0.0 }
        };
        BjtEval {
            it,
            dit: [gm + go, -go],
            ibe: cbe / s.bf + cben,
            gpi: gbe / s.bf + gben,
            ibc: cbc / s.br + cbcn,
            gmu: gbc / s.br + gbcn,
            qbe: qf + qje,
            cbe: [cf + cje, cf_bc],
            qbc: md.tr * cbc + qjc,
            cbc: md.tr * gbc + cjc,
            gx,
        }
    }

    /// The internal node the substrate junction connects to.
    fn sub_node(&self) -> usize {
        match self.model.subs {
            Substrate::Vertical => self.cp,
            Substrate::Lateral => self.bp,
        }
    }

    fn has_charge(&self) -> bool {
        let m = &self.model;
        m.cje != 0.0 || m.cjc != 0.0 || m.tf != 0.0 || m.tr != 0.0
    }

    /// +1 or −1: the substrate junction voltage is this times v(sub) − v(conn)
    /// (ngspice's type·SUBS).
    fn sub_sign(&self) -> f64 {
        match self.model.subs {
            Substrate::Vertical => self.model.polarity,
            Substrate::Lateral => -self.model.polarity,
        }
    }
}

impl Device for Bjt {
    fn name(&self) -> &str {
        &self.name
    }
    fn bind(&mut self, b: &mut Binder) {
        let pairs = [(self.c, self.cp), (self.b, self.bp), (self.e, self.ep)];
        for (k, (x, xp)) in pairs.into_iter().enumerate() {
            if x != xp {
                self.r_slots[k] = b.conductance(x, xp);
            }
        }
        let (cp, bp, ep) = (self.cp, self.bp, self.ep);
        self.slots = [
            bind_vccs(b, cp, ep, bp, ep),
            bind_vccs(b, cp, ep, bp, cp),
            bind_vccs(b, bp, ep, bp, ep),
            bind_vccs(b, bp, ep, bp, cp),
            bind_vccs(b, bp, cp, bp, cp),
        ];
        self.sub_slots = b.conductance(self.sub, self.sub_node());
        // qbe, its current, qbc, its current, then vbe and vbc as used (the
        // limiting references at the next time point), then the substrate
        // charge and its current.
        self.state = b.states(8);
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        self.scale(ctx.temp);
        let s = self.scaled;
        let pol = self.model.polarity;
        if ctx.mode == AnalysisMode::Transient && ctx.time != self.last_time {
            self.last_time = ctx.time;
            self.vbe_old = ctx.history[0][self.state + 4];
            self.vbc_old = ctx.history[0][self.state + 5];
        }
        // The substrate junction (no saturation current modelled) is its gmin,
        // with its depletion charge (CJS) beside it.
        let mut gsub = ctx.gmin;
        if self.model.cjs != 0.0 {
            let ss = self.sub_sign();
            let vsub = ss * ctx.vd(self.sub, self.sub_node());
            let (q, c) = s.sub.eval(vsub);
            let (c0, i) = ctx.integrate(out.state, self.state + 6, q);
            gsub += c0 * c;
            out.current(self.sub, self.sub_node(), ss * (i - c0 * c * vsub));
        }
        out.conductance(&self.sub_slots, gsub);
        let (vbe, vbc) = if ctx.init_junctions {
            if self.off { (0.0, 0.0) } else { (s.vcrit, 0.0) }
        } else if !ctx.limiting {
            (
                pol * ctx.vd(self.bp, self.ep),
                pol * ctx.vd(self.bp, self.cp),
            )
        } else {
            let vbe = pol * ctx.vd(self.bp, self.ep);
            let vbc = pol * ctx.vd(self.bp, self.cp);
            let (vbe, l1) = pnjlim(vbe, self.vbe_old, s.vt, s.vcrit);
            let (vbc, l2) = pnjlim(vbc, self.vbc_old, s.vt, s.vcrit);
            out.limited |= l1 || l2;
            (vbe, vbc)
        };
        self.vbe_old = vbe;
        self.vbc_old = vbc;
        out.state[self.state + 4] = vbe;
        out.state[self.state + 5] = vbc;
        let ev = self.evaluate(vbe, vbc, ctx.temp, ctx.gmin);
        let (mut ibe, mut gpi, mut gbe_c) = (ev.ibe, ev.gpi, 0.0);
        let (mut ibc, mut gmu) = (ev.ibc, ev.gmu);
        if self.has_charge() {
            let (c0, i) = ctx.integrate(out.state, self.state, ev.qbe);
            ibe += i;
            gpi += c0 * ev.cbe[0];
            gbe_c = c0 * ev.cbe[1];
            let (c0, i) = ctx.integrate(out.state, self.state + 2, ev.qbc);
            ibc += i;
            gmu += c0 * ev.cbc;
        }
        // Collector current it − ibc (into c′) and base current ibe + ibc,
        // as ngspice checks them.
        self.lin = [
            self.lin[1],
            Linearisation {
                v: [vbe, vbc],
                i: [ev.it - ibc, ibe + ibc],
                g: [[ev.dit[0], ev.dit[1] - gmu], [gpi, gbe_c + gmu]],
            },
        ];
        let md = &self.model;
        let gs = [self.area / md.rc, ev.gx, self.area / md.re];
        let pairs = [(self.c, self.cp), (self.b, self.bp), (self.e, self.ep)];
        for k in 0..3 {
            if pairs[k].0 != pairs[k].1 {
                out.conductance(&self.r_slots[k], gs[k]);
            }
        }
        let [s_it_be, s_it_bc, s_be, s_be_bc, s_bc] = &self.slots;
        stamp_vccs(out, s_it_be, ev.dit[0]);
        stamp_vccs(out, s_it_bc, ev.dit[1]);
        stamp_vccs(out, s_be, gpi);
        stamp_vccs(out, s_be_bc, gbe_c);
        stamp_vccs(out, s_bc, gmu);
        out.current(
            self.cp,
            self.ep,
            pol * (ev.it - ev.dit[0] * vbe - ev.dit[1] * vbc),
        );
        out.current(self.bp, self.ep, pol * (ibe - gpi * vbe - gbe_c * vbc));
        out.current(self.bp, self.cp, pol * (ibc - gmu * vbc));
    }
    fn is_nonlinear(&self) -> bool {
        true
    }
    fn currents_converged(&self, reltol: f64, abstol: f64) -> bool {
        self.lin[0].predicts(&self.lin[1], reltol, abstol)
    }
    fn initial_state(&self, x: &[f64], state: &mut [f64]) {
        let pol = self.model.polarity;
        let mut q = self.clone();
        let ev = q.evaluate(
            pol * (x[self.bp] - x[self.ep]),
            pol * (x[self.bp] - x[self.cp]),
            self.scaled.temp,
            0.0,
        );
        state[self.state] = ev.qbe;
        state[self.state + 1] = 0.0;
        state[self.state + 2] = ev.qbc;
        state[self.state + 3] = 0.0;
        state[self.state + 4] = pol * (x[self.bp] - x[self.ep]);
        state[self.state + 5] = pol * (x[self.bp] - x[self.cp]);
        let vsub = self.sub_sign() * (x[self.sub] - x[self.sub_node()]);
        state[self.state + 6] = self.scaled.sub.eval(vsub).0;
        state[self.state + 7] = 0.0;
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        let c = EdgeKind::Conductive;
        let list = [
            (self.c, self.cp),
            (self.b, self.bp),
            (self.e, self.ep),
            (self.bp, self.ep),
            (self.bp, self.cp),
            (self.cp, self.ep),
            (self.sub, self.sub_node()),
        ];
        for (a, b) in list {
            if a != b {
                out.push(Edge { a, b, kind: c });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(extra: &[(&str, f64)]) -> BjtModel {
        let mut v: Vec<(String, f64)> = vec![("is".into(), 1e-15), ("tf".into(), 0.3e-9)];
        v.extend(extra.iter().map(|(k, x)| (k.to_string(), *x)));
        let mut p = ModelParams::new(v);
        BjtModel::from_params(&mut p, 1.0, 27.0).unwrap().0
    }

    fn bjt(m: BjtModel) -> Bjt {
        Bjt::new("q1", [1, 2, 3, 0], [1, 2, 3], m, 1.0, false, None, 27.0)
    }

    /// With XTF, VTF, ITF the forward charge's capacitances are its derivatives:
    /// central differences of qbe in vbe and vbc agree to 1e-6 relative.
    #[test]
    fn transit_time_bias_dependence_has_consistent_derivatives() {
        let mut q = bjt(model(&[
            ("xtf", 4.0),
            ("vtf", 6.0),
            ("itf", 30e-3),
            ("ikf", 20e-3),
            ("vaf", 80.0),
        ]));
        let (vbe, vbc, h) = (0.72, -3.0, 1e-6);
        let ev = q.evaluate(vbe, vbc, 27.0, 0.0);
        let d_be = (q.evaluate(vbe + h, vbc, 27.0, 0.0).qbe
            - q.evaluate(vbe - h, vbc, 27.0, 0.0).qbe)
            / (2.0 * h);
        let d_bc = (q.evaluate(vbe, vbc + h, 27.0, 0.0).qbe
            - q.evaluate(vbe, vbc - h, 27.0, 0.0).qbe)
            / (2.0 * h);
        assert!(
            (ev.cbe[0] - d_be).abs() <= 1e-6 * d_be.abs(),
            "{} vs {d_be}",
            ev.cbe[0]
        );
        assert!(
            (ev.cbe[1] - d_bc).abs() <= 1e-6 * d_bc.abs(),
            "{} vs {d_bc}",
            ev.cbe[1]
        );
        // The charge is TF·IF/qb times 1 + XTF·(IF/(IF + ITF))²·exp(vbc/(1.44·VTF)).
        let plain = bjt(model(&[("ikf", 20e-3), ("vaf", 80.0)])).evaluate(vbe, vbc, 27.0, 0.0);
        let i_f = 1e-15 * ((vbe / thermal_voltage(27.0 + CTOK)).exp() - 1.0);
        let r = i_f / (i_f + 30e-3);
        let factor = 1.0 + 4.0 * r * r * (vbc / (1.44 * 6.0)).exp();
        let got = ev.qbe / plain.qbe;
        assert!((got - factor).abs() < 1e-12, "{got} vs {factor}");
    }

    /// The base resistance: RB at zero current, falling towards RBM, through IRB's
    /// form (RB − RBM halves near IB ≈ IRB) or, without IRB, as RBM + (RB − RBM)/qb.
    #[test]
    fn base_resistance_falls_from_rb_to_rbm() {
        let mut q = bjt(model(&[("rb", 200.0), ("rbm", 20.0), ("irb", 1e-3)]));
        let r_low = 1.0 / q.evaluate(0.3, -1.0, 27.0, 0.0).gx;
        assert!((r_low - 200.0).abs() < 0.01, "{r_low}");
        let r_high = 1.0 / q.evaluate(0.95, -1.0, 27.0, 0.0).gx;
        assert!(r_high > 20.0 && r_high < 60.0, "{r_high}");
        // Without RBM the resistance is RB whatever the bias.
        let mut c = bjt(model(&[("rb", 200.0), ("ikf", 1e-3)]));
        assert!((1.0 / c.evaluate(0.9, -1.0, 27.0, 0.0).gx - 200.0).abs() < 1e-9);
        // RBM without IRB: RBM + (RB − RBM)/qb, qb > 1 at high injection.
        let mut d = bjt(model(&[("rb", 200.0), ("rbm", 20.0), ("ikf", 1e-3)]));
        let r = 1.0 / d.evaluate(0.9, -1.0, 27.0, 0.0).gx;
        assert!(r > 20.0 && r < 150.0, "{r}");
    }

    /// CJS is the substrate junction's zero-bias capacitance; MJS = 0 (the default)
    /// keeps it constant under reverse bias.
    #[test]
    fn substrate_capacitance_is_cjs() {
        let q = bjt(model(&[("ccs", 2e-12)]));
        let (qs, cs) = q.scaled.sub.eval(-5.0);
        assert!((cs - 2e-12).abs() < 1e-24);
        assert!((qs + 1e-11).abs() < 1e-22);
        assert_eq!(q.sub_sign(), 1.0);
    }
}
