//! MOSFET, N and P channel, SPICE levels 1 (Shichman–Hodges), 2 (Grove–Frohman) and 3
//! (the empirical short-channel model), as ngspice has them: drain and source series
//! resistances on internal nodes, bulk–drain and bulk–source junctions (with gmin) and
//! their depletion charges, Meyer's gate capacitances plus the overlaps, temperature
//! scaling, and SPICE3's Newton limiting (fetlim, limvds, pnjlim). The channel equations
//! of levels 2 and 3 are in [`levels`].

mod levels;

use super::semiconductor::{
    BOLTZ, CHARGE, CTOK, Depletion, K_OVER_Q, ModelParams, REFTEMP, bind_vccs, fetlim,
    junction_temp, pnjlim, positive, stamp_vccs, thermal_voltage,
};
use super::{AnalysisMode, Binder, Device, Edge, EdgeKind, LoadContext};
use crate::mna::{ConductanceSlots, Slot, Stamp};

/// Permittivity of free space, F/m (the value ngspice's MOS models use).
pub(crate) const EPS0: f64 = 8.854_214_871e-12;
/// Relative permittivity of SiO2.
pub(crate) const EPS_OX: f64 = 3.9;
/// Relative permittivity of silicon.
pub(crate) const EPS_SI: f64 = 11.7;
/// Intrinsic carrier density of silicon at 300 K used by SPICE, 1/cm³.
pub(crate) const NI: f64 = 1.45e10;

/// SPICE3's limvds: limits the step of a drain–source voltage (V) from `vold` to `vnew`.
pub fn limvds(vnew: f64, vold: f64) -> f64 {
    if vold >= 3.5 {
        if vnew > vold {
            vnew.min(3.0 * vold + 2.0)
        } else if vnew < 3.5 {
            vnew.max(2.0)
        } else {
            vnew
        }
    } else if vnew > vold {
        vnew.min(4.0)
    } else {
        vnew.max(-0.5)
    }
}

/// Meyer's gate capacitances (SPICE's DEVqmeyer): half of the bias-dependent part of
/// (Cgs, Cgd, Cgb), F, at gate voltages `vgs`, `vgd` (V) of a device in its normal
/// orientation, threshold `von` and saturation voltage `vdsat` (V), surface potential
/// `phi` (V) and oxide capacitance `cox` (F).
pub fn meyer(vgs: f64, vgd: f64, von: f64, vdsat: f64, phi: f64, cox: f64) -> [f64; 3] {
    // ngspice floors vdsat at 25 mV so that the linear-region split stays finite.
    let vdsat = vdsat.max(0.025);
    let vgst = vgs - von;
    let vds = vgs - vgd;
    let split = |c: f64| -> (f64, f64) {
        if vds >= vdsat {
            (c, 0.0)
        } else {
            let vddif = 2.0 * vdsat - vds;
            let vddif1 = vdsat - vds;
            let vddif2 = vddif * vddif;
            (
                c * (1.0 - vddif1 * vddif1 / vddif2),
                c * (1.0 - vdsat * vdsat / vddif2),
            )
        }
    };
    if vgst <= -phi {
        [0.0, 0.0, cox / 2.0]
    } else if vgst <= -phi / 2.0 {
        [0.0, 0.0, -vgst * cox / (2.0 * phi)]
    } else if vgst <= 0.0 {
        let (cgs, cgd) = split(vgst * cox / (1.5 * phi) + cox / 3.0);
        [cgs, cgd, -vgst * cox / (2.0 * phi)]
    } else {
        let (cgs, cgd) = split(cox / 3.0);
        [cgs, cgd, 0.0]
    }
}

/// Which set of channel equations a model uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MosLevel {
    /// Shichman–Hodges.
    One,
    /// Grove–Frohman.
    Two,
    /// The empirical short-channel model.
    Three,
}

/// `.model NAME NMOS|PMOS (LEVEL=1|2|3 ...)` parameters, ngspice names and defaults;
/// the process parameters (NSUB, TOX, UO, NSS, TPG) already turned into KP, GAMMA, PHI
/// and VTO where those were not given.
#[derive(Clone, Debug, PartialEq)]
pub struct MosModel {
    /// +1 for NMOS, −1 for PMOS.
    pub polarity: f64,
    /// The channel equations.
    pub level: MosLevel,
    /// Zero-bias threshold VTO, V (0; from NSUB when not given).
    pub vto: f64,
    /// Transconductance KP, A/V² (2e-5, or UO·Cox with TOX).
    pub kp: f64,
    /// Body-effect coefficient GAMMA, √V (0; from NSUB).
    pub gamma: f64,
    /// Surface potential PHI, V (0.6; from NSUB).
    pub phi: f64,
    /// Channel-length modulation LAMBDA, 1/V (0).
    pub lambda: f64,
    /// Drain and source resistances RD, RS, Ω (given: they win over RSH).
    pub rd: Option<f64>,
    /// Source resistance RS, Ω.
    pub rs: Option<f64>,
    /// Sheet resistance RSH, Ω/square, for NRD/NRS.
    pub rsh: Option<f64>,
    /// Zero-bias bulk–drain and bulk–source capacitances CBD, CBS, F (given: they win over CJ·AD).
    pub cbd: Option<f64>,
    /// Zero-bias bulk–source capacitance CBS, F.
    pub cbs: Option<f64>,
    /// Bottom junction capacitance CJ, F/m² (with AD/AS).
    pub cj: Option<f64>,
    /// Bottom grading MJ (0.5).
    pub mj: f64,
    /// Sidewall capacitance CJSW, F/m (with PD/PS).
    pub cjsw: Option<f64>,
    /// Sidewall grading MJSW (0.5 at level 1, 0.33 at levels 2 and 3).
    pub mjsw: f64,
    /// Junction saturation current IS, A (1e-14).
    pub is: f64,
    /// Junction saturation current density JS, A/m² (0; with AD/AS it replaces IS).
    pub js: f64,
    /// Junction potential PB, V (0.8).
    pub pb: f64,
    /// Forward-bias depletion coefficient FC (0.5).
    pub fc: f64,
    /// Overlap capacitances per width CGSO, CGDO and per length CGBO, F/m (0).
    pub cgso: f64,
    /// Gate–drain overlap CGDO, F/m.
    pub cgdo: f64,
    /// Gate–bulk overlap CGBO, F/m.
    pub cgbo: f64,
    /// Oxide capacitance per area εox/TOX, F/m² (0 without TOX: no Meyer capacitances
    /// at level 1).
    pub cox: f64,
    /// Lateral diffusion LD, m (0).
    pub ld: f64,
    /// Surface mobility UO, cm²/V·s (600).
    pub u0: f64,
    /// Nominal temperature TNOM, °C.
    pub tnom: f64,
    /// The level 2/3 parameters.
    pub ext: levels::Extra,
}

impl MosModel {
    /// Reads the parameters of `level`; `polarity` from the model type, `tnom` the default
    /// TNOM (°C). Returns the model and the parameters accepted but not modelled.
    pub fn from_params(
        p: &mut ModelParams,
        polarity: f64,
        level: MosLevel,
        tnom: f64,
    ) -> Result<(Self, Vec<String>), String> {
        let tnom = p.or(&["tnom"], tnom);
        let tox = p.get(&["tox"]);
        let kp_given = p.get(&["kp"]);
        let u0 = p.or(&["u0", "uo"], 600.0);
        let nsub = p.get(&["nsub"]);
        let nss = p.or(&["nss"], 0.0);
        let tpg = p.or(&["tpg"], 1.0);
        let mut phi = p.get(&["phi"]);
        let mut gamma = p.get(&["gamma"]);
        let mut vto = p.get(&["vto", "vt0"]);
        let mjsw_default = if level == MosLevel::One { 0.5 } else { 0.33 };
        let tox_default = if level == MosLevel::One {
            None
        } else {
            Some(1e-7)
        };
        let tox = match tox {
            Some(0.0) => None,
            Some(t) => Some(t),
            None => tox_default,
        };
        if tox.is_some_and(|t| !positive(t)) {
            return Err("TOX must be positive".into());
        }
        let cox = tox.map_or(0.0, |t| EPS_OX * EPS0 / t);
        let mut kp = kp_given.unwrap_or(2e-5);
        let tnom_k = tnom + CTOK;
        let vtnom = thermal_voltage(tnom_k);
        let egfet1 = 1.16 - 7.02e-4 * tnom_k * tnom_k / (tnom_k + 1108.0);
        if cox != 0.0 {
            if kp_given.is_none() {
                kp = u0 * cox * 1e-4;
            }
            if let Some(nsub) = nsub {
                // Level 3 corrects the intrinsic density to TNOM; levels 1 and 2 do not.
                let ni = if level == MosLevel::Three {
                    let r = tnom_k / 300.0;
                    NI * r
                        * r.sqrt()
                        * (0.5 * egfet1 * (1.0 / 300.0 - 1.0 / tnom_k) / K_OVER_Q).exp()
                } else {
                    NI
                };
                if nsub <= ni {
                    return Err(format!("NSUB = {nsub} cm⁻³ is below the intrinsic density"));
                }
                let phi_v = *phi.get_or_insert_with(|| (2.0 * vtnom * (nsub / ni).ln()).max(0.1));
                let fermis = polarity * 0.5 * phi_v;
                let mut wkfng = 3.2;
                if tpg != 0.0 {
                    let fermig = polarity * tpg * 0.5 * egfet1;
                    wkfng = 3.25 + 0.5 * egfet1 - fermig;
                }
                let wkfngs = wkfng - (3.25 + 0.5 * egfet1 + fermis);
                let g = *gamma.get_or_insert_with(|| {
                    (2.0 * EPS_SI * EPS0 * CHARGE * nsub * 1e6).sqrt() / cox
                });
                if vto.is_none() {
                    let vfb = wkfngs - nss * 1e4 * CHARGE / cox;
                    vto = Some(vfb + polarity * (g * phi_v.sqrt() + phi_v));
                }
            }
        }
        let m = MosModel {
            polarity,
            level,
            vto: vto.unwrap_or(0.0),
            kp,
            gamma: gamma.unwrap_or(0.0),
            phi: phi.unwrap_or(0.6),
            lambda: p.or(&["lambda"], 0.0),
            rd: p.get(&["rd"]),
            rs: p.get(&["rs"]),
            rsh: p.get(&["rsh"]),
            cbd: p.get(&["cbd"]),
            cbs: p.get(&["cbs"]),
            cj: p.get(&["cj"]),
            mj: p.or(&["mj"], 0.5),
            cjsw: p.get(&["cjsw"]),
            mjsw: p.or(&["mjsw"], mjsw_default),
            is: p.or(&["is"], 1e-14),
            js: p.or(&["js"], 0.0),
            pb: p.or(&["pb"], 0.8),
            fc: p.or(&["fc"], 0.5),
            cgso: p.or(&["cgso"], 0.0),
            cgdo: p.or(&["cgdo"], 0.0),
            cgbo: p.or(&["cgbo"], 0.0),
            cox,
            ld: p.or(&["ld"], 0.0),
            u0,
            tnom,
            ext: levels::Extra::default(),
        };
        let mut m = m;
        if level != MosLevel::One {
            m.ext = levels::Extra::from_params(p, &m, nsub);
        }
        let resistance_ok = |x: Option<f64>| x.is_none_or(|v| v >= 0.0 && v.is_finite());
        let ok = positive(m.phi)
            && positive(m.pb)
            && (0.0..1.0).contains(&m.fc)
            && m.is >= 0.0
            && m.js >= 0.0
            && (0.0..1.0).contains(&m.mj)
            && (0.0..1.0).contains(&m.mjsw)
            && resistance_ok(m.rd)
            && resistance_ok(m.rs)
            && resistance_ok(m.rsh)
            && [m.vto, m.kp, m.gamma, m.lambda, m.ld, m.cgso, m.cgdo, m.cgbo]
                .iter()
                .all(|v| v.is_finite());
        if !ok {
            return Err("MOSFET model needs PHI > 0, PB > 0, 0 ≤ FC < 1, 0 ≤ MJ, MJSW < 1, \
                 IS, JS ≥ 0, RD, RS, RSH ≥ 0 and finite VTO, KP, GAMMA, LAMBDA, LD, CGSO, CGDO, CGBO"
                .into());
        }
        // Noise, and level 2's UTRA (which ngspice 39 does not read either).
        let unmodelled: &[&str] = if level == MosLevel::Two {
            &["kf", "af", "utra"]
        } else {
            &["kf", "af"]
        };
        let ignored = p.ignore(unmodelled);
        Ok((m, ignored))
    }
}

/// An instance's geometry and multiplier (SI units: m, m², squares).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MosGeometry {
    /// Channel length L and width W, m (ngspice's defaults: 100 µm).
    pub l: f64,
    /// Channel width W, m.
    pub w: f64,
    /// Drain and source diffusion areas AD, AS, m² (0).
    pub ad: f64,
    /// Source area AS, m².
    pub as_: f64,
    /// Drain and source perimeters PD, PS, m (0).
    pub pd: f64,
    /// Source perimeter PS, m.
    pub ps: f64,
    /// Drain and source squares NRD, NRS (1).
    pub nrd: f64,
    /// Source squares NRS.
    pub nrs: f64,
    /// Parallel multiplier M (1).
    pub m: f64,
}

impl Default for MosGeometry {
    fn default() -> Self {
        MosGeometry {
            l: 100e-6,
            w: 100e-6,
            ad: 0.0,
            as_: 0.0,
            pd: 0.0,
            ps: 0.0,
            nrd: 1.0,
            nrs: 1.0,
            m: 1.0,
        }
    }
}

impl MosGeometry {
    /// The drain and source conductances (S) the model's RD/RS or RSH give: ngspice's
    /// rules (RD wins over RSH·NRD; 0 means none).
    pub fn series_conductances(&self, md: &MosModel) -> (f64, f64) {
        let g = |r: Option<f64>, squares: f64| -> f64 {
            match (r, md.rsh) {
                (Some(r), _) if r != 0.0 => self.m / r,
                (Some(_), _) => 0.0,
                (None, Some(rsh)) if rsh != 0.0 && squares != 0.0 => self.m / (rsh * squares),
                _ => 0.0,
            }
        };
        (g(md.rd, self.nrd), g(md.rs, self.nrs))
    }
}

/// Temperature-dependent quantities of one instance (polarity-signed as ngspice keeps
/// them: `vbi`, `vto` carry the model's sign).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Scaled {
    /// Device temperature, °C (NaN before the first scaling).
    pub temp: f64,
    /// kT/q, V.
    pub vt: f64,
    /// KP(T), A/V².
    pub kp: f64,
    /// UO(T), cm²/V·s.
    pub u0: f64,
    /// PHI(T), V.
    pub phi: f64,
    /// PB(T), V.
    pub pb: f64,
    /// Built-in voltage at T, V (signed).
    pub vbi: f64,
    /// VTO(T), V (signed).
    pub vto: f64,
    /// Drain and source junction saturation currents (× M), A.
    pub isd: f64,
    pub iss: f64,
    /// pnjlim critical voltages of the drain and source junctions, V.
    pub vcrit_d: f64,
    pub vcrit_s: f64,
    /// Drain junction bottom and sidewall depletion charges.
    pub bd: Depletion,
    pub bd_sw: Depletion,
    /// Source junction bottom and sidewall depletion charges.
    pub bs: Depletion,
    pub bs_sw: Depletion,
}

/// The channel at one bias, in the device's normal orientation (drain the higher side
/// for NMOS): current and its derivatives, threshold and saturation voltage.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Channel {
    /// Drain current, A.
    pub id: f64,
    /// ∂id/∂vgs, S.
    pub gm: f64,
    /// ∂id/∂vds, S.
    pub gds: f64,
    /// ∂id/∂vbs, S.
    pub gmbs: f64,
    /// Threshold voltage, V.
    pub von: f64,
    /// Saturation voltage, V.
    pub vdsat: f64,
}

/// What one load computed, for the current convergence test and the next load's
/// limiting (polarity-normalised voltages, V; currents A; conductances S).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Operating {
    vbs: f64,
    vbd: f64,
    vgs: f64,
    vds: f64,
    /// Drain terminal current of the intrinsic device (channel minus bulk–drain junction).
    cd: f64,
    cbs: f64,
    cbd: f64,
    gm: f64,
    gds: f64,
    gmbs: f64,
    gbs: f64,
    gbd: f64,
    reverse: bool,
}

// State layout: charges with their currents, then values kept between time points.
const QGS: usize = 0;
const QBD: usize = 6;
const QBS: usize = 8;
const VBS: usize = 10;
const VGS: usize = 11;
const VDS: usize = 12;
/// Three half Meyer capacitances (gs, gd, gb) at the time point.
const CAPS: usize = 13;
const N_STATES: usize = 16;

/// Largest exponent argument before exp overflows (ngspice's MAX_EXP_ARG).
const MAX_EXP_ARG: f64 = 709.0;

/// A MOSFET: drain, gate, source, bulk; internal drain/source nodes `dp`/`sp` (equal to
/// the external ones without series resistance).
#[derive(Debug, Clone)]
pub struct Mosfet {
    name: String,
    d: usize,
    g: usize,
    s: usize,
    b: usize,
    dp: usize,
    sp: usize,
    model: MosModel,
    geo: MosGeometry,
    off: bool,
    temp: Option<f64>,
    pub(crate) scaled: Scaled,
    gdrain: f64,
    gsource: f64,
    rd_slots: ConductanceSlots,
    rs_slots: ConductanceSlots,
    /// Junctions b→d', b→s'; gate capacitances g–s', g–d', g–b.
    junction_slots: [[Slot; 4]; 2],
    gate_slots: [[Slot; 4]; 3],
    /// Channel current d'→s' by the voltages of d', g, s', b (rows d', s').
    channel_slots: [[Slot; 4]; 2],
    state: usize,
    /// The last load's voltages (the limiting reference) and threshold (signed as the
    /// normalised voltages).
    old: [f64; 3],
    von: f64,
    last_time: f64,
    ops: [Operating; 2],
}

impl Mosfet {
    /// A MOSFET with internal nodes `dp`, `sp` (see [`super::Diode::new`] for `temp`,
    /// `circuit_temp`).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        [d, g, s, b]: [usize; 4],
        [dp, sp]: [usize; 2],
        model: MosModel,
        geo: MosGeometry,
        off: bool,
        temp: Option<f64>,
        circuit_temp: f64,
    ) -> Self {
        let (gdrain, gsource) = geo.series_conductances(&model);
        let mut m = Mosfet {
            name: name.into(),
            d,
            g,
            s,
            b,
            dp,
            sp,
            model,
            geo,
            off,
            temp,
            scaled: Scaled {
                temp: f64::NAN,
                ..Default::default()
            },
            gdrain,
            gsource,
            rd_slots: ConductanceSlots::default(),
            rs_slots: ConductanceSlots::default(),
            junction_slots: [[Slot::default(); 4]; 2],
            gate_slots: [[Slot::default(); 4]; 3],
            channel_slots: [[Slot::default(); 4]; 2],
            state: 0,
            old: [0.0; 3],
            von: 0.0,
            last_time: f64::NAN,
            ops: [Operating::default(); 2],
        };
        m.scale(circuit_temp);
        m
    }

    /// Effective channel length (m) of the level's equations.
    fn leff(&self) -> f64 {
        self.geo.l - 2.0 * self.model.ld + self.model.ext.xl
    }

    /// Effective channel width (m).
    fn weff(&self) -> f64 {
        match self.model.level {
            MosLevel::Three => self.geo.w - 2.0 * self.model.ext.wd + self.model.ext.xw,
            _ => self.geo.w,
        }
    }

    /// Oxide capacitance of the channel, F (× M).
    fn oxide_cap(&self) -> f64 {
        self.model.cox * self.leff() * self.geo.m * self.weff()
    }

    fn scale(&mut self, circuit_temp: f64) {
        let tc = self.temp.unwrap_or(circuit_temp);
        if self.scaled.temp == tc {
            return;
        }
        let md = &self.model;
        let geo = &self.geo;
        let (t, tnom) = (tc + CTOK, md.tnom + CTOK);
        let vt = thermal_voltage(t);
        let vtnom = thermal_voltage(tnom);
        let eg = |t: f64| 1.16 - 7.02e-4 * t * t / (t + 1108.0);
        let pbfact = |t: f64| -> f64 {
            let arg = -eg(t) / (2.0 * BOLTZ * t) + 1.115_087_7 / (BOLTZ * (REFTEMP + REFTEMP));
            -2.0 * thermal_voltage(t) * (1.5 * (t / REFTEMP).ln() + CHARGE * arg)
        };
        let (egfet, egfet1) = (eg(t), eg(tnom));
        let ratio = t / tnom;
        let ratio4 = ratio * ratio.sqrt();
        let phio = (md.phi - pbfact(tnom)) / (tnom / REFTEMP);
        let phi = (t / REFTEMP) * phio + pbfact(t);
        let pol = md.polarity;
        let vbi = md.ext.delvt0 + md.vto - pol * md.gamma * md.phi.sqrt()
            + 0.5 * (egfet1 - egfet)
            + pol * 0.5 * (phi - md.phi);
        let vto = vbi + pol * md.gamma * phi.sqrt();
        let sat = (-egfet / vt + egfet1 / vtnom).exp();
        let (is_t, js_t) = (md.is * sat, md.js * sat);
        let by_area = js_t != 0.0 && geo.ad != 0.0 && geo.as_ != 0.0;
        let (isd, iss) = if by_area {
            (js_t * geo.m * geo.ad, js_t * geo.m * geo.as_)
        } else {
            (is_t * geo.m, is_t * geo.m)
        };
        let vcrit = |i: f64| vt * (vt / (std::f64::consts::SQRT_2 * i)).ln();
        let (pb, cfac) = junction_temp(md.pb, md.mj, tnom, t);
        let (_, cfac_sw) = junction_temp(md.pb, md.mjsw, tnom, t);
        let bottom = |given: Option<f64>, area: f64| -> f64 {
            match (given, md.cj) {
                (Some(c), _) => c * cfac * geo.m,
                (None, Some(cj)) => cj * cfac * geo.m * area,
                _ => 0.0,
            }
        };
        let side = |perim: f64| md.cjsw.map_or(0.0, |c| c * cfac_sw * perim * geo.m);
        self.scaled = Scaled {
            temp: tc,
            vt,
            kp: md.kp / ratio4,
            u0: md.u0 / ratio4,
            phi,
            pb,
            vbi,
            vto,
            isd,
            iss,
            vcrit_d: vcrit(isd),
            vcrit_s: vcrit(iss),
            bd: Depletion::new(bottom(md.cbd, geo.ad), pb, md.mj, md.fc),
            bd_sw: Depletion::new(side(geo.pd), pb, md.mjsw, md.fc),
            bs: Depletion::new(bottom(md.cbs, geo.as_), pb, md.mj, md.fc),
            bs_sw: Depletion::new(side(geo.ps), pb, md.mjsw, md.fc),
        };
    }

    /// The channel at polarity-normalised `vgs`, `vds` ≥ 0, `vbs` (V) of the device
    /// in its normal orientation, at the scaled temperature.
    pub(crate) fn channel(&self, vgs: f64, vds: f64, vbs: f64) -> Channel {
        let s = &self.scaled;
        let md = &self.model;
        let leff = self.leff();
        let beta = s.kp * self.geo.m * self.weff() / leff;
        match md.level {
            MosLevel::One => {
                let sarg = if vbs <= 0.0 {
                    (s.phi - vbs).sqrt()
                } else {
                    let r = s.phi.sqrt();
                    (r - vbs / (r + r)).max(0.0)
                };
                let von = s.vbi * md.polarity + md.gamma * sarg;
                let vgst = vgs - von;
                let vdsat = vgst.max(0.0);
                let arg = if sarg <= 0.0 {
                    0.0
                } else {
                    md.gamma / (sarg + sarg)
                };
                if vgst <= 0.0 {
                    return Channel {
                        von,
                        vdsat,
                        ..Channel::default()
                    };
                }
                let betap = beta * (1.0 + md.lambda * vds);
                let (id, gm, gds) = if vgst <= vds {
                    (
                        betap * vgst * vgst * 0.5,
                        betap * vgst,
                        md.lambda * beta * vgst * vgst * 0.5,
                    )
                } else {
                    (
                        betap * vds * (vgst - 0.5 * vds),
                        betap * vds,
                        betap * (vgst - vds) + md.lambda * beta * vds * (vgst - 0.5 * vds),
                    )
                };
                Channel {
                    id,
                    gm,
                    gds,
                    gmbs: gm * arg,
                    von,
                    vdsat,
                }
            }
            MosLevel::Two => levels::level2(self, beta, vgs, vds, vbs),
            MosLevel::Three => levels::level3(self, beta, vgs, vds, vbs),
        }
    }

    /// A bulk junction's current and conductance at `v` (V) with saturation current `is`.
    fn junction(&self, v: f64, is: f64, gmin: f64) -> (f64, f64) {
        let vt = self.scaled.vt;
        if v <= -3.0 * vt && self.model.level == MosLevel::Three {
            // Level 3 continues the reverse current with SPICE's cubic form.
            let a = 3.0 * vt / (v * std::f64::consts::E);
            let a3 = a * a * a;
            (-is * (1.0 + a3) + gmin * v, is * 3.0 * a3 / v + gmin)
        } else if v <= -3.0 * vt {
            (gmin * v - is, gmin)
        } else {
            let e = (v / vt).min(MAX_EXP_ARG).exp();
            (is * (e - 1.0) + gmin * v, is * e / vt + gmin)
        }
    }

    /// The polarity-normalised (vbs, vgs, vds) at `x`.
    fn voltages(&self, x: &[f64]) -> (f64, f64, f64) {
        let pol = self.model.polarity;
        (
            pol * (x[self.b] - x[self.sp]),
            pol * (x[self.g] - x[self.sp]),
            pol * (x[self.dp] - x[self.sp]),
        )
    }

    /// SPICE3's limiting of the new voltages against the last ones; whether any voltage
    /// was changed. A fetlim or limvds change counts as well as a pnjlim one: ngspice
    /// does not flag them but then fails its current test, which it evaluates at the
    /// unlimited voltages; here a clamped iterate is simply not a converged one (with
    /// every terminal held by sources nothing else would tell the two apart).
    fn limit(&self, raw: (f64, f64, f64)) -> ((f64, f64, f64), bool) {
        let (vbs, vgs, vds) = raw;
        let [vbs_old, vgs_old, vds_old] = self.old;
        let s = &self.scaled;
        let vgd = vgs - vds;
        let (vgs, vds) = if vds_old >= 0.0 {
            let vgs = fetlim(vgs, vgs_old, self.von);
            let vds = limvds(vgs - vgd, vds_old);
            (vgs, vds)
        } else {
            let vgd = fetlim(vgd, vgs_old - vds_old, self.von);
            let vds = -limvds(-(vgs - vgd), -vds_old);
            (vgd + vds, vds)
        };
        let (vbs, lim) = if vds >= 0.0 {
            pnjlim(vbs, vbs_old, s.vt, s.vcrit_s)
        } else {
            let (vbd, lim) = pnjlim(vbs - vds, vbs_old - vds_old, s.vt, s.vcrit_d);
            (vbd + vds, lim)
        };
        let moved = |a: f64, b: f64| (a - b).abs() > 1e-12 * (1.0 + a.abs() + b.abs());
        let clamped = moved(vgs, raw.1) || moved(vds, raw.2) || moved(vbs, raw.0);
        ((vbs, vgs, vds), lim || clamped)
    }

    /// Channel in the terminal orientation: the normal-orientation evaluation and
    /// whether the device is reversed (vds < 0).
    fn oriented(&self, vbs: f64, vgs: f64, vds: f64) -> (Channel, bool) {
        if vds >= 0.0 {
            (self.channel(vgs, vds, vbs), false)
        } else {
            (self.channel(vgs - vds, -vds, vbs - vds), true)
        }
    }

    /// Half Meyer capacitances (gs, gd, gb), F, at the bias of `ch`.
    fn meyer_halves(&self, vgs: f64, vds: f64, ch: &Channel, reverse: bool) -> [f64; 3] {
        let cox = self.oxide_cap();
        if cox == 0.0 {
            return [0.0; 3];
        }
        let vgd = vgs - vds;
        let phi = self.scaled.phi;
        if reverse {
            let [cgd, cgs, cgb] = meyer(vgd, vgs, ch.von, ch.vdsat, phi, cox);
            [cgs, cgd, cgb]
        } else {
            meyer(vgs, vgd, ch.von, ch.vdsat, phi, cox)
        }
    }

    /// Overlap capacitances (gs, gd, gb), F.
    fn overlaps(&self) -> [f64; 3] {
        let md = &self.model;
        let m = self.geo.m;
        let w = self.weff();
        [md.cgso * m * w, md.cgdo * m * w, md.cgbo * m * self.leff()]
    }

    fn junction_charges(&self, vbd: f64, vbs: f64) -> [(f64, f64); 2] {
        let s = &self.scaled;
        let add = |a: (f64, f64), b: (f64, f64)| (a.0 + b.0, a.1 + b.1);
        [
            add(s.bd.eval(vbd), s.bd_sw.eval(vbd)),
            add(s.bs.eval(vbs), s.bs_sw.eval(vbs)),
        ]
    }

    fn has_junction_caps(&self) -> bool {
        let s = &self.scaled;
        [s.bd, s.bd_sw, s.bs, s.bs_sw].iter().any(|d| d.cj0 != 0.0)
    }
}

impl Device for Mosfet {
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
        let (g, dp, sp, bk) = (self.g, self.dp, self.sp, self.b);
        self.junction_slots = [bind_vccs(b, bk, dp, bk, dp), bind_vccs(b, bk, sp, bk, sp)];
        self.gate_slots = [
            bind_vccs(b, g, sp, g, sp),
            bind_vccs(b, g, dp, g, dp),
            bind_vccs(b, g, bk, g, bk),
        ];
        let cols = [dp, g, sp, bk];
        self.channel_slots = [dp, sp].map(|row| cols.map(|c| b.entry(row, c)));
        self.state = b.states(N_STATES);
    }
    fn load(&mut self, ctx: &LoadContext, out: &mut Stamp) {
        self.scale(ctx.temp);
        let st = self.state;
        if ctx.mode == AnalysisMode::Transient && ctx.time != self.last_time {
            self.last_time = ctx.time;
            let h = ctx.history[0];
            self.old = [h[st + VBS], h[st + VGS], h[st + VDS]];
        }
        let pol = self.model.polarity;
        let (vbs, vgs, vds) = if ctx.init_junctions {
            if self.off {
                (0.0, 0.0, 0.0)
            } else {
                (-1.0, pol * self.scaled.vto, 0.0)
            }
        } else if !ctx.limiting {
            self.voltages(ctx.x)
        } else {
            let (v, lim) = self.limit(self.voltages(ctx.x));
            out.limited |= lim;
            v
        };
        let vbd = vbs - vds;
        let vgd = vgs - vds;
        let vgb = vgs - vbs;
        let s = self.scaled;
        let (mut cbs, mut gbs) = self.junction(vbs, s.iss, ctx.gmin);
        let (mut cbd, mut gbd) = self.junction(vbd, s.isd, ctx.gmin);
        let (ch, reverse) = self.oriented(vbs, vgs, vds);
        self.von = ch.von;
        let mode = if reverse { -1.0 } else { 1.0 };
        let mut cd = mode * ch.id - cbd;

        let transient = ctx.mode == AnalysisMode::Transient;
        if self.has_junction_caps() {
            // In DC this stores the charges (the transient's starting state).
            let [(qbd, capbd), (qbs, capbs)] = self.junction_charges(vbd, vbs);
            let (c0, i) = ctx.integrate(out.state, st + QBD, qbd);
            gbd += c0 * capbd;
            cbd += i;
            cd -= i;
            let (c0, i) = ctx.integrate(out.state, st + QBS, qbs);
            gbs += c0 * capbs;
            cbs += i;
        }
        out.state[st + VBS] = vbs;
        out.state[st + VGS] = vgs;
        out.state[st + VDS] = vds;
        self.old = [vbs, vgs, vds];

        // Meyer: q(n+1) = q(n) + C·Δv with C the mean of the capacitances at the two
        // time points (their halves added) plus the overlap, as SPICE integrates them.
        let halves = self.meyer_halves(vgs, vds, &ch, reverse);
        out.state[st + CAPS..st + CAPS + 3].copy_from_slice(&halves);
        let mut gate = [(0.0, 0.0); 3];
        if !transient {
            // The operating point's charges, C·v with C the full capacitance there.
            let ovl = self.overlaps();
            for (k, v) in [vgs, vgd, vgb].into_iter().enumerate() {
                let q = v * (2.0 * halves[k] + ovl[k]);
                ctx.integrate(out.state, st + QGS + 2 * k, q);
            }
        } else {
            let h = ctx.history[0];
            let (vgs1, vds1, vbs1) = (h[st + VGS], h[st + VDS], h[st + VBS]);
            let v_now = [vgs, vgd, vgb];
            let v_then = [vgs1, vgs1 - vds1, vgs1 - vbs1];
            let ovl = self.overlaps();
            for k in 0..3 {
                let c = halves[k] + h[st + CAPS + k] + ovl[k];
                let slot = st + QGS + 2 * k;
                let q = h[slot] + (v_now[k] - v_then[k]) * c;
                let (c0, i) = ctx.integrate(out.state, slot, q);
                let gc = c0 * c;
                gate[k] = (gc, i - gc * v_now[k]);
            }
        }

        self.ops = [
            self.ops[1],
            Operating {
                vbs,
                vbd,
                vgs,
                vds,
                cd,
                cbs,
                cbd,
                gm: ch.gm,
                gds: ch.gds,
                gmbs: ch.gmbs,
                gbs,
                gbd,
                reverse,
            },
        ];

        if self.dp != self.d {
            out.conductance(&self.rd_slots, self.gdrain);
        }
        if self.sp != self.s {
            out.conductance(&self.rs_slots, self.gsource);
        }
        // Junctions: currents b → d′ and b → s′.
        stamp_vccs(out, &self.junction_slots[0], gbd);
        stamp_vccs(out, &self.junction_slots[1], gbs);
        out.current(self.b, self.dp, pol * (cbd - gbd * vbd));
        out.current(self.b, self.sp, pol * (cbs - gbs * vbs));
        // Gate capacitances g–s′, g–d′, g–b.
        let gate_nodes = [self.sp, self.dp, self.b];
        for k in 0..3 {
            stamp_vccs(out, &self.gate_slots[k], gate[k].0);
            out.current(self.g, gate_nodes[k], pol * gate[k].1);
        }
        // Channel d′ → s′ by the voltages of (d′, g, s′, b).
        let (gm, gds, gmbs) = (ch.gm, ch.gds, ch.gmbs);
        let (partials, ieq) = if reverse {
            (
                [gm + gds + gmbs, -gm, -gds, -gmbs],
                -(ch.id - gds * (-vds) - gm * vgd - gmbs * vbd),
            )
        } else {
            (
                [gds, gm, -(gm + gds + gmbs), gmbs],
                ch.id - gds * vds - gm * vgs - gmbs * vbs,
            )
        };
        for (k, &p) in partials.iter().enumerate() {
            out.add(self.channel_slots[0][k], p);
            out.add(self.channel_slots[1][k], -p);
        }
        out.current(self.dp, self.sp, pol * ieq);
    }
    fn is_nonlinear(&self) -> bool {
        true
    }
    fn currents_converged(&self, reltol: f64, abstol: f64) -> bool {
        let [p, n] = &self.ops;
        let (dvbs, dvbd, dvgs, dvds) = (n.vbs - p.vbs, n.vbd - p.vbd, n.vgs - p.vgs, n.vds - p.vds);
        let dvgd = dvgs - dvds;
        let cdhat = if p.reverse {
            p.cd - (p.gbd - p.gmbs) * dvbd - p.gm * dvgd + p.gds * dvds
        } else {
            p.cd - p.gbd * dvbd + p.gmbs * dvbs + p.gm * dvgs + p.gds * dvds
        };
        let cbhat = p.cbs + p.cbd + p.gbd * dvbd + p.gbs * dvbs;
        let ok =
            |hat: f64, now: f64| (hat - now).abs() <= reltol * hat.abs().max(now.abs()) + abstol;
        ok(cdhat, n.cd) && ok(cbhat, n.cbs + n.cbd)
    }
    fn initial_state(&self, x: &[f64], state: &mut [f64]) {
        let st = self.state;
        let (vbs, vgs, vds) = self.voltages(x);
        let (ch, reverse) = self.oriented(vbs, vgs, vds);
        let halves = self.meyer_halves(vgs, vds, &ch, reverse);
        let ovl = self.overlaps();
        let v = [vgs, vgs - vds, vgs - vbs];
        for k in 0..3 {
            state[st + QGS + 2 * k] = v[k] * (2.0 * halves[k] + ovl[k]);
            state[st + QGS + 2 * k + 1] = 0.0;
        }
        let [(qbd, _), (qbs, _)] = self.junction_charges(vbs - vds, vbs);
        state[st + QBD] = qbd;
        state[st + QBD + 1] = 0.0;
        state[st + QBS] = qbs;
        state[st + QBS + 1] = 0.0;
        state[st + VBS] = vbs;
        state[st + VGS] = vgs;
        state[st + VDS] = vds;
        state[st + CAPS..st + CAPS + 3].copy_from_slice(&halves);
    }
    fn edges(&self, out: &mut Vec<Edge>) {
        let c = EdgeKind::Conductive;
        let cap = EdgeKind::Capacitive;
        for (a, b, kind) in [
            (self.d, self.dp, c),
            (self.s, self.sp, c),
            (self.dp, self.sp, c),
            (self.b, self.dp, c),
            (self.b, self.sp, c),
            (self.g, self.sp, cap),
            (self.g, self.dp, cap),
            (self.g, self.b, cap),
        ] {
            if a != b {
                out.push(Edge { a, b, kind });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SPICE3's limvds: below 3.5 V a step up stops at 4 V and a step down at −0.5 V;
    /// above 3.5 V a step up is at most to 3·vold + 2 and a step down stops at 2 V.
    #[test]
    fn limvds_bounds_drain_steps() {
        assert_eq!(limvds(10.0, 0.0), 4.0);
        assert_eq!(limvds(3.0, 0.0), 3.0);
        assert_eq!(limvds(-5.0, 1.0), -0.5);
        assert_eq!(limvds(-0.2, 1.0), -0.2);
        assert_eq!(limvds(50.0, 4.0), 14.0);
        assert_eq!(limvds(10.0, 4.0), 10.0);
        assert_eq!(limvds(-3.0, 5.0), 2.0);
        assert_eq!(limvds(3.6, 5.0), 3.6);
    }

    /// fetlim (SPICE3's, as MOSFET loads use it with the last threshold): off and turning
    /// on stops at vto + 0.5 V; off going further off moves at most |2(vold − vto)| + 2;
    /// deep on (vold ≥ vto + 3.5) a step up is at most |2(vold − vto)| + 2 and a step
    /// down below vto + 3.5 stops at vto + 2; the middle region clamps to
    /// [vto − 0.5, vto + 4].
    #[test]
    fn fetlim_bounds_gate_steps() {
        let vto = 1.0;
        assert_eq!(fetlim(5.0, 0.0, vto), 1.5);
        assert_eq!(fetlim(1.2, -2.0, vto), 1.2);
        assert_eq!(fetlim(-10.0, 0.0, vto), -4.0);
        assert_eq!(fetlim(-3.0, 0.0, vto), -3.0);
        assert_eq!(fetlim(20.0, 5.0, vto), 15.0);
        assert_eq!(fetlim(12.0, 5.0, vto), 12.0);
        assert_eq!(fetlim(4.6, 9.0, vto), 4.6);
        assert_eq!(fetlim(-0.5, 5.0, vto), 3.0);
        assert_eq!(fetlim(-5.0, 2.0, vto), 0.5);
        assert_eq!(fetlim(9.0, 2.0, vto), 5.0);
        assert_eq!(fetlim(3.0, 2.0, vto), 3.0);
        // At the threshold itself the middle region's clamp applies.
        assert!((fetlim(-10.0, 0.7, 0.7) - 0.2).abs() < 1e-15);
    }

    /// A level-1 device's limiting, as a Newton iterate jumps from off to far on: vgs
    /// stops at VTO + 0.5 V, vds at 4 V, and a forward bulk step is pnjlim-limited.
    #[test]
    fn limiting_of_a_level1_device() {
        let mut p = ModelParams::new(vec![("vto".into(), 0.7), ("kp".into(), 5e-5)]);
        let (md, _) = MosModel::from_params(&mut p, 1.0, MosLevel::One, 27.0).unwrap();
        let mut m = Mosfet::new(
            "m1",
            [1, 2, 0, 0],
            [1, 0],
            md,
            MosGeometry::default(),
            false,
            None,
            27.0,
        );
        m.old = [0.0, 0.0, 0.0];
        m.von = 0.7;
        let ((vbs, vgs, vds), lim) = m.limit((0.0, 10.0, 20.0));
        assert_eq!((vbs, vgs, vds), (0.0, 1.2, 4.0));
        assert!(lim);
        let (v, lim) = m.limit((0.0, 0.0, 0.0));
        assert!(!lim && v == (0.0, 0.0, 0.0));
        let ((vbs, _, _), lim) = m.limit((5.0, 0.0, 0.0));
        assert!(lim && vbs > 0.0 && vbs < 1.0, "vbs = {vbs}");
    }

    #[test]
    fn meyer_in_saturation_is_two_thirds_cox_to_the_source() {
        let c = meyer(3.0, -1.0, 1.0, 2.0, 0.7, 3e-15);
        assert!((c[0] - 1e-15).abs() < 1e-30 && c[1] == 0.0 && c[2] == 0.0);
        // Accumulation: all to the bulk.
        let c = meyer(-2.0, -2.0, 1.0, 0.0, 0.7, 3e-15);
        assert_eq!(c, [0.0, 0.0, 1.5e-15]);
        // At vds = 0 in strong inversion the channel splits evenly.
        let c = meyer(3.0, 3.0, 1.0, 2.0, 0.7, 3e-15);
        assert!((c[0] - c[1]).abs() < 1e-30 && (c[0] - 0.75e-15).abs() < 1e-28);
    }
}
