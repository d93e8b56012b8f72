//! The channel equations of MOSFET levels 2 (Grove–Frohman) and 3 (the empirical
//! short-channel model), as ngspice has them, and their extra model parameters.

use super::{Channel, EPS_SI, EPS0, MosLevel, MosModel, Mosfet};
use crate::devices::semiconductor::{CHARGE, ModelParams};

/// Model parameters of levels 2 and 3 (ngspice names; SI units unless stated).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Extra {
    /// Length adjustment XL, m (level 3; 0).
    pub xl: f64,
    /// Width narrowing WD, m (level 3; 0).
    pub wd: f64,
    /// Width adjustment XW, m (level 3; 0).
    pub xw: f64,
    /// Threshold shift DELVT0, V (level 3; 0).
    pub delvt0: f64,
    /// Carrier saturation velocity VMAX, m/s (0: none).
    pub vmax: f64,
    /// Metallurgical junction depth XJ, m (0).
    pub xj: f64,
    /// Fast surface-state density NFS, 1/cm² (0: no weak inversion).
    pub nfs: f64,
    /// Static feedback ETA (level 3; 0).
    pub eta: f64,
    /// Width effect on threshold DELTA (0).
    pub delta: f64,
    /// Mobility modulation THETA, 1/V (level 3; 0).
    pub theta: f64,
    /// Saturation field factor KAPPA (level 3; 0.2).
    pub kappa: f64,
    /// Critical field for mobility degradation UCRIT, V/cm (level 2; 1e4).
    pub ucrit: f64,
    /// Critical field exponent UEXP (level 2; 0).
    pub uexp: f64,
    /// Channel charge coefficient NEFF (level 2; 1).
    pub neff: f64,
    /// 2·εsi/(q·NSUB), m²/V (0 without NSUB).
    pub alpha: f64,
    /// Depletion-layer width coefficient √alpha, m/√V (0 without NSUB).
    pub xd: f64,
    /// Narrow-width factor: DELTA·(π/2)·εsi/Cox, m (level 3); DELTA itself (level 2).
    pub narrow: f64,
    /// Substrate doping NSUB, 1/cm³ (0 when not given).
    pub nsub: f64,
}

impl Extra {
    /// Reads the level-2/3 parameters of `m` (NSUB in cm⁻³).
    pub fn from_params(p: &mut ModelParams, m: &MosModel, nsub: Option<f64>) -> Self {
        let three = m.level == MosLevel::Three;
        let eps_si = EPS_SI * EPS0;
        let mut e = Extra {
            vmax: p.or(&["vmax"], 0.0),
            xj: p.or(&["xj"], 0.0),
            nfs: p.or(&["nfs"], 0.0),
            delta: p.or(&["delta"], 0.0),
            neff: 1.0,
            ucrit: 1e4,
            kappa: 0.2,
            nsub: nsub.unwrap_or(0.0),
            ..Extra::default()
        };
        if three {
            e.xl = p.or(&["xl"], 0.0);
            e.wd = p.or(&["wd"], 0.0);
            e.xw = p.or(&["xw"], 0.0);
            e.delvt0 = p.or(&["delvt0"], 0.0);
            e.eta = p.or(&["eta"], 0.0);
            e.theta = p.or(&["theta"], 0.0);
            e.kappa = p.or(&["kappa"], 0.2);
            e.narrow = e.delta * 0.5 * std::f64::consts::PI * eps_si / m.cox;
        } else {
            e.ucrit = p.or(&["ucrit"], 1e4);
            e.uexp = p.or(&["uexp"], 0.0);
            e.neff = p.or(&["neff"], 1.0);
            e.narrow = e.delta;
        }
        if let Some(n) = nsub {
            e.alpha = 2.0 * eps_si / (CHARGE * n * 1e6);
            e.xd = e.alpha.sqrt();
        }
        e
    }
}

/// Level 2 at normal-orientation voltages (V), `beta` = KP(T)·M·W/Leff (A/V²).
pub(super) fn level2(dev: &Mosfet, beta: f64, lvgs: f64, lvds: f64, lvbs: f64) -> Channel {
    let md = &dev.model;
    let e = &md.ext;
    let s = &dev.scaled;
    let (phi, vt) = (s.phi, s.vt);
    let leff = dev.leff();
    let oxide_cap = dev.oxide_cap();
    let eps_si = EPS_SI * EPS0;
    let gamma = md.gamma;
    let phi_min_vbs = phi - lvbs;
    let sphi = phi.sqrt();
    let sphi3 = phi * sphi;
    let (sarg, dsrgdb, d2sdb2) = if lvbs <= 0.0 {
        let sarg = phi_min_vbs.sqrt();
        let d = -0.5 / sarg;
        (sarg, d, 0.5 * d / phi_min_vbs)
    } else {
        let sarg = sphi / (1.0 + 0.5 * lvbs / phi);
        let tmp = sarg / sphi3;
        let d = -0.5 * sarg * tmp;
        (sarg, d, -d * tmp)
    };
    let (mut barg, mut dbrgdb, d2bdb2) = if lvbs - lvds <= 0.0 {
        let barg = (phi_min_vbs + lvds).sqrt();
        let d = -0.5 / barg;
        (barg, d, 0.5 * d / (phi_min_vbs + lvds))
    } else {
        let barg = sphi / (1.0 + 0.5 * (lvbs - lvds) / phi);
        let tmp = barg / sphi3;
        let d = -0.5 * barg * tmp;
        (barg, d, -d * tmp)
    };
    // Threshold with the narrow-channel and short-channel effects.
    let factor = 0.125 * e.narrow * 2.0 * std::f64::consts::PI * eps_si / oxide_cap * leff;
    let eta = 1.0 + factor;
    let vbin = s.vbi * md.polarity + factor * phi_min_vbs;
    let (gamasd, dgddvb, dgdvds, dgddb2) = if gamma > 0.0 || e.nsub > 0.0 {
        let xwd = e.xd * barg;
        let xws = e.xd * sarg;
        let (mut argss, mut argsd, mut dbargs, mut dbargd, mut dgdvds, mut dgddb2) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut args, mut argd, mut argxs, mut argxd) = (0.0, 0.0, 0.0, 0.0);
        if e.xj > 0.0 {
            let tmp = 2.0 / e.xj;
            argxs = 1.0 + xws * tmp;
            argxd = 1.0 + xwd * tmp;
            args = argxs.sqrt();
            argd = argxd.sqrt();
            let tmp = 0.5 * e.xj / leff;
            argss = tmp * (args - 1.0);
            argsd = tmp * (argd - 1.0);
        }
        let gamasd = gamma * (1.0 - argss - argsd);
        let dbxwd = e.xd * dbrgdb;
        let dbxws = e.xd * dsrgdb;
        if e.xj > 0.0 {
            let tmp = 0.5 / leff;
            dbargs = tmp * dbxws / args;
            dbargd = tmp * dbxwd / argd;
            let dasdb2 = -e.xd * (d2sdb2 + dsrgdb * dsrgdb * e.xd / (e.xj * argxs)) / (leff * args);
            let daddb2 = -e.xd * (d2bdb2 + dbrgdb * dbrgdb * e.xd / (e.xj * argxd)) / (leff * argd);
            dgddb2 = -0.5 * gamma * (dasdb2 + daddb2);
        }
        let dgddvb = -gamma * (dbargs + dbargd);
        if e.xj > 0.0 {
            dgdvds = -gamma * 0.5 * (-dbxwd) / (leff * argd);
        }
        (gamasd, dgddvb, dgdvds, dgddb2)
    } else {
        (gamma, 0.0, 0.0, 0.0)
    };
    let mut von = vbin + gamasd * sarg;
    let weak = e.nfs != 0.0 && oxide_cap != 0.0;
    let cutoff = |von: f64, vdsat: f64, gds: f64| Channel {
        gds,
        von,
        vdsat,
        ..Channel::default()
    };
    let (mut xn, mut argg) = (0.0, 0.0);
    let vgst;
    if weak {
        let cfs = CHARGE * e.nfs * 1e4;
        let cdonco = -(gamasd * dsrgdb + dgddvb * sarg) + factor;
        xn = 1.0 + cfs / oxide_cap * dev.geo.m * dev.geo.w * leff + cdonco;
        let tmp = vt * xn;
        von += tmp;
        argg = 1.0 / tmp;
        vgst = lvgs - von;
    } else {
        vgst = lvgs - von;
        if lvgs <= vbin {
            return cutoff(von, 0.0, 0.0);
        }
    }
    let sarg3 = sarg * sarg * sarg;
    let sbiarg = s.pb.sqrt();
    let mut gammad = gamasd;
    let mut dgdvbs = dgddvb;
    let mut body = barg * barg * barg - sarg3;
    let mut gdbdv = 2.0 * gammad * (barg * barg * dbrgdb - sarg * sarg * dsrgdb);
    let mut dodvbs = -factor + dgdvbs * sarg + gammad * dsrgdb;
    let (mut dxndvb, mut dxndvd, mut dodvds) = (0.0, 0.0, 0.0);
    if weak {
        dxndvb = 2.0 * dgdvbs * dsrgdb + gammad * d2sdb2 + dgddb2 * sarg;
        dodvbs += vt * dxndvb;
        dxndvd = dgdvds * dsrgdb;
        dodvds = dgdvds * sarg + vt * dxndvd;
    }
    // Effective mobility (UCRIT, UEXP).
    let u0 = md.u0 * 1e-4;
    let (mut ufact, mut ueff, mut dudvgs, mut dudvbs) = (1.0, u0, 0.0, 0.0);
    let dudvds = 0.0;
    if oxide_cap > 0.0 {
        let tmp = e.ucrit * 100.0 * eps_si / md.cox;
        if vgst > tmp {
            ufact = (e.uexp * (tmp / vgst).ln()).exp();
            ueff = u0 * ufact;
            dudvgs = -ufact * e.uexp / vgst;
            dudvbs = e.uexp * ufact * dodvbs / vgst;
        }
    }
    // Saturation voltage (Grove–Frohman).
    let mut vgsx = lvgs;
    gammad = gamasd / eta;
    dgdvbs = dgddvb;
    if weak {
        vgsx = lvgs.max(von);
    }
    let (mut vdsat, mut dsdvgs, mut dsdvbs);
    if gammad > 0.0 {
        let gammd2 = gammad * gammad;
        let argv = (vgsx - vbin) / eta + phi_min_vbs;
        if argv <= 0.0 {
            vdsat = 0.0;
            dsdvgs = 0.0;
            dsdvbs = 0.0;
        } else {
            let arg = (1.0 + 4.0 * argv / gammd2).sqrt();
            vdsat = ((vgsx - vbin) / eta + gammd2 * (1.0 - arg) / 2.0).max(0.0);
            dsdvgs = (1.0 - 1.0 / arg) / eta;
            dsdvbs = (gammad * (1.0 - arg) + 2.0 * argv / (gammad * arg)) / eta * dgdvbs
                + 1.0 / arg
                + factor * dsdvgs;
        }
    } else {
        vdsat = ((vgsx - vbin) / eta).max(0.0);
        dsdvgs = 1.0;
        dsdvbs = 0.0;
    }
    if e.vmax > 0.0 {
        // Baum's scattering-limited saturation: the smallest positive root of a quartic.
        let v1 = (vgsx - vbin) / eta + phi_min_vbs;
        let v2 = phi_min_vbs;
        let xv = e.vmax * leff / ueff;
        let a1 = gammad / 0.75;
        let b1 = -2.0 * (v1 + xv);
        let c1 = -2.0 * gammad * xv;
        let d1 = 2.0 * v1 * (v2 + xv) - v2 * v2 - 4.0 / 3.0 * gammad * sarg3;
        if let Some(x) = quartic_root(a1, b1, c1, d1) {
            vdsat = x * x - phi_min_vbs;
        }
    }
    // Channel-length modulation.
    let mut xlamda = md.lambda;
    let (mut dldvgs, mut dldvds, mut dldvbs) = (0.0, 0.0, 0.0);
    let (mut bsarg, mut dbsrdb, mut bodys, mut gdbdvs) = (0.0, 0.0, 0.0, 0.0);
    if lvds != 0.0 {
        gammad = gamasd;
        if lvbs - vdsat <= 0.0 {
            bsarg = (vdsat + phi_min_vbs).sqrt();
            dbsrdb = -0.5 / bsarg;
        } else {
            bsarg = sphi / (1.0 + 0.5 * (lvbs - vdsat) / phi);
            dbsrdb = -0.5 * bsarg * bsarg / sphi3;
        }
        bodys = bsarg * bsarg * bsarg - sarg3;
        gdbdvs = 2.0 * gammad * (bsarg * bsarg * dbsrdb - sarg * sarg * dsrgdb);
        let mut dldsat = None;
        if e.vmax <= 0.0 {
            if e.nsub != 0.0 && xlamda <= 0.0 {
                let argv = (lvds - vdsat) / 4.0;
                let sargv = (1.0 + argv * argv).sqrt();
                let arg = (argv + sargv).sqrt();
                xlamda = e.xd / (leff * lvds) * arg;
                dldsat = Some(lvds * xlamda / (8.0 * sargv));
            }
        } else {
            let argv = (vgsx - vbin) / eta - vdsat;
            let xdv = e.xd / e.neff.sqrt();
            let xlv = e.vmax * xdv / (2.0 * ueff);
            let vqchan = argv - gammad * bsarg;
            let dqdsat = -1.0 + gammad * dbsrdb;
            let vl = e.vmax * leff;
            let dfunds = vl * dqdsat - ueff * vqchan;
            let dfundg = (vl - ueff * vdsat) / eta;
            let dfundb =
                -vl * (1.0 + dqdsat - factor / eta) + ueff * (gdbdvs - dgdvbs * bodys / 1.5) / eta;
            dsdvgs = -dfundg / dfunds;
            dsdvbs = -dfundb / dfunds;
            if e.nsub != 0.0 && xlamda <= 0.0 {
                let argv = (lvds - vdsat).max(0.0);
                let xls = (xlv * xlv + argv).sqrt();
                xlamda = xdv / (leff * lvds) * (xls - xlv);
                dldsat = Some(xdv / (2.0 * xls) / leff);
            }
        }
        if let Some(dldsat) = dldsat {
            dldvgs = dldsat * dsdvgs;
            dldvds = -xlamda + dldsat;
            dldvbs = dldsat * dsdvbs;
        }
    }
    // Limit the channel shortening at punch-through.
    let mut xwb = e.xd * sbiarg;
    let xld = leff - xwb;
    let mut clfact = 1.0 - xlamda * lvds;
    dldvds = -xlamda - dldvds;
    let mut xleff = leff * clfact;
    let deltal = xlamda * lvds * leff;
    if e.nsub == 0.0 {
        xwb = 0.25e-6;
    }
    if xleff < xwb {
        xleff = xwb / (1.0 + (deltal - xld) / xwb);
        clfact = xleff / leff;
        let dfact = xleff * xleff / (xwb * xwb);
        dldvgs *= dfact;
        dldvds *= dfact;
        dldvbs *= dfact;
    }
    let beta1 = beta * ufact / clfact;
    gammad = gamasd;
    dgdvbs = dgddvb;
    if lvds <= 1e-10 {
        let gds = if lvgs <= von {
            if !weak {
                0.0
            } else {
                beta1 * (von - vbin - gammad * sarg) * (argg * (lvgs - von)).exp()
            }
        } else {
            beta1 * (lvgs - vbin - gammad * sarg)
        };
        return cutoff(von, vdsat, gds);
    }
    let on = lvgs > if weak { von } else { vbin };
    let (id, gm, gds, gmbs);
    if !on {
        // Weak inversion (with NFS only: without it lvgs ≤ vbin returned above).
        if vdsat <= 0.0 {
            return cutoff(von, vdsat, 0.0);
        }
        let vdson = vdsat.min(lvds);
        if lvds > vdsat {
            barg = bsarg;
            dbrgdb = dbsrdb;
            body = bodys;
            gdbdv = gdbdvs;
        }
        let _ = dbrgdb;
        let cdson = beta1 * ((von - vbin - eta * vdson * 0.5) * vdson - gammad * body / 1.5);
        let didvds = beta1 * (von - vbin - eta * vdson - gammad * barg);
        let mut gdson = -cdson * dldvds / clfact - beta1 * dgdvds * body / 1.5;
        if lvds < vdsat {
            gdson += didvds;
        }
        let mut gbson = -cdson * dldvbs / clfact
            + beta1 * (dodvbs * vdson + factor * vdson - dgdvbs * body / 1.5 - gdbdv);
        if lvds > vdsat {
            gbson += didvds * dsdvbs;
        }
        let expg = (argg * (lvgs - von)).exp();
        id = cdson * expg;
        let gmw = id * argg;
        gm = if lvds > vdsat {
            gmw + didvds * dsdvgs * expg
        } else {
            gmw
        };
        let tmp = gmw * (lvgs - von) / xn;
        gds = gdson * expg - gm * dodvds - tmp * dxndvd;
        gmbs = gbson * expg - gm * dodvbs - tmp * dxndvb;
    } else if lvds <= vdsat {
        // Linear region.
        id = beta1 * ((lvgs - vbin - eta * lvds / 2.0) * lvds - gammad * body / 1.5);
        gm = id * (dudvgs / ufact - dldvgs / clfact) + beta1 * lvds;
        gds = id * (dudvds / ufact - dldvds / clfact)
            + beta1 * (lvgs - vbin - eta * lvds - gammad * barg - dgdvds * body / 1.5);
        gmbs = id * (dudvbs / ufact - dldvbs / clfact)
            - beta1 * (gdbdv + dgdvbs * body / 1.5 - factor * lvds);
    } else {
        // Saturation.
        id = beta1 * ((lvgs - vbin - eta * vdsat / 2.0) * vdsat - gammad * bodys / 1.5);
        let over = lvgs - vbin - eta * vdsat - gammad * bsarg;
        gm = id * (dudvgs / ufact - dldvgs / clfact) + beta1 * vdsat + beta1 * over * dsdvgs;
        gds = -id * dldvds / clfact - beta1 * dgdvds * bodys / 1.5;
        gmbs = id * (dudvbs / ufact - dldvbs / clfact)
            - beta1 * (gdbdvs + dgdvbs * bodys / 1.5 - factor * vdsat)
            + beta1 * over * dsdvbs;
    }
    Channel {
        id,
        gm,
        gds,
        gmbs,
        von,
        vdsat,
    }
}

/// The smallest positive root x of x⁴ + a1·x³ + b1·x² + c1·x + d1 (to 1e-6 in the
/// polynomial's value), by Ferrari's resolvent cubic as SPICE's level 2 solves it.
fn quartic_root(a1: f64, b1: f64, c1: f64, d1: f64) -> Option<f64> {
    let a = -b1;
    let b = a1 * c1 - 4.0 * d1;
    let c = -d1 * (a1 * a1 - 4.0 * b1) - c1 * c1;
    let r = -a * a / 3.0 + b;
    let s = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    let r3 = r * r * r;
    let s2 = s * s;
    let p = s2 / 4.0 + r3 / 27.0;
    let p0 = p.abs();
    let p2 = p0.sqrt();
    let y3 = if p < 0.0 {
        let ro = ((s2 / 4.0 + p0).sqrt().ln() / 3.0).exp();
        let fi = (-2.0 * p2 / s).atan();
        2.0 * ro * (fi / 3.0).cos() - a / 3.0
    } else {
        let p3 = ((-s / 2.0 + p2).abs().ln() / 3.0).exp();
        let p4 = ((-s / 2.0 - p2).abs().ln() / 3.0).exp();
        p3 + p4 - a / 3.0
    };
    let a3 = (a1 * a1 / 4.0 - b1 + y3).sqrt();
    let b3 = (y3 * y3 / 4.0 - d1).sqrt();
    let mut best: Option<f64> = None;
    for (s1, s2) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
        let a4 = a1 / 2.0 + s1 * a3;
        let b4 = y3 / 2.0 + s2 * b3;
        let delta4 = a4 * a4 / 4.0 - b4;
        if delta4 < 0.0 {
            continue;
        }
        let t = delta4.sqrt();
        for x in [-a4 / 2.0 + t, -a4 / 2.0 - t] {
            if x <= 0.0 {
                continue;
            }
            let poly = x * x * x * x + a1 * x * x * x + b1 * x * x + c1 * x + d1;
            if poly.abs() > 1e-6 {
                continue;
            }
            best = Some(best.map_or(x, |b: f64| b.min(x)));
        }
    }
    best
}

/// Level 3 at normal-orientation voltages (V), `beta` = KP(T)·M·Weff/Leff (A/V²).
pub(super) fn level3(dev: &Mosfet, mut beta: f64, vgs: f64, vds: f64, vbs: f64) -> Channel {
    const C0: f64 = 0.063_135_3;
    const C1: f64 = 0.801_329_2;
    const C2: f64 = -0.011_107_77;
    let md = &dev.model;
    let e = &md.ext;
    let s = &dev.scaled;
    let (leff, weff) = (dev.leff(), dev.weff());
    let (phi, vt) = (s.phi, s.vt);
    let oneoverxl = 1.0 / leff;
    let eta = e.eta * 8.15e-22 / (md.cox * leff * leff * leff);
    // Square-root term of the depletion charge.
    let (phibs, sqphbs, dsqdvb) = if vbs <= 0.0 {
        let phibs = phi - vbs;
        let r = phibs.sqrt();
        (phibs, r, -0.5 / r)
    } else {
        let sqphis = phi.sqrt();
        let sqphs3 = phi * sqphis;
        let r = sqphis / (1.0 + vbs / (phi + phi));
        (r * r, r, -r * r / (sqphs3 + sqphs3))
    };
    // Short-channel factor of the body effect.
    let (fshort, dfsdvb) = if e.xj != 0.0 && e.xd != 0.0 {
        let wps = e.xd * sqphbs;
        let oneoverxj = 1.0 / e.xj;
        let xjonxl = e.xj * oneoverxl;
        let djonxj = md.ld * oneoverxj;
        let wponxj = wps * oneoverxj;
        let wconxj = C0 + C1 * wponxj + C2 * wponxj * wponxj;
        let arga = wconxj + djonxj;
        let argc = wponxj / (1.0 + wponxj);
        let argb = (1.0 - argc * argc).sqrt();
        let dwpdvb = e.xd * dsqdvb;
        let dadvb = (C1 + C2 * (wponxj + wponxj)) * dwpdvb * oneoverxj;
        let dbdvb = -argc * argc * (1.0 - argc) * dwpdvb / (argb * wps);
        (
            1.0 - xjonxl * (arga * argb - djonxj),
            -xjonxl * (dadvb * argb + arga * dbdvb),
        )
    } else {
        (1.0, 0.0)
    };
    let gammas = md.gamma * fshort;
    let fbodys = 0.5 * gammas / (sqphbs + sqphbs);
    let fbody = fbodys + e.narrow / weff;
    let onfbdy = 1.0 / (1.0 + fbody);
    let dfbdvb = -fbodys * dsqdvb / sqphbs + fbodys * dfsdvb / fshort;
    let qbonco = gammas * sqphbs + e.narrow * phibs / weff;
    let dqbdvb = gammas * dsqdvb + md.gamma * dfsdvb * sqphbs - e.narrow / weff;
    // Threshold with the static feedback (drain-induced barrier lowering).
    let vth = s.vbi * md.polarity - eta * vds + qbonco;
    let dvtdvd = -eta;
    let dvtdvb = dqbdvb;
    let mut von = vth;
    let (mut xn, mut dxndvb, mut dvodvd, mut dvodvb) = (0.0, 0.0, 0.0, 0.0);
    if e.nfs != 0.0 {
        let csonco = CHARGE * e.nfs * 1e4 * leff * weff * dev.geo.m / dev.oxide_cap();
        let cdonco = qbonco / (phibs + phibs);
        xn = 1.0 + csonco + cdonco;
        von = vth + vt * xn;
        dxndvb = dqbdvb / (phibs + phibs) - qbonco * dsqdvb / (phibs * sqphbs);
        dvodvd = dvtdvd;
        dvodvb = dvtdvb + vt * dxndvb;
    } else if vgs <= von {
        return Channel {
            von,
            ..Channel::default()
        };
    }
    let vgsx = vgs.max(von);
    // Mobility modulation by the gate field.
    let onfg = 1.0 + e.theta * (vgsx - vth);
    let fgate = 1.0 / onfg;
    let us = s.u0 * 1e-4 * fgate;
    let dfgdvg = -e.theta * fgate * fgate;
    let dfgdvd = -dfgdvg * dvtdvd;
    let dfgdvb = -dfgdvg * dvtdvb;
    // Saturation voltage.
    let mut vdsat = (vgsx - vth) * onfbdy;
    let (dvsdvg, dvsdvd, dvsdvb, onvdsc);
    if e.vmax <= 0.0 {
        dvsdvg = onfbdy;
        dvsdvd = -dvsdvg * dvtdvd;
        dvsdvb = -dvsdvg * dvtdvb - vdsat * dfbdvb * onfbdy;
        onvdsc = 0.0;
    } else {
        let vdsc = leff * e.vmax / us;
        onvdsc = 1.0 / vdsc;
        let arga = (vgsx - vth) * onfbdy;
        let argb = (arga * arga + vdsc * vdsc).sqrt();
        vdsat = arga + vdsc - argb;
        let dvsdga = (1.0 - arga / argb) * onfbdy;
        dvsdvg = dvsdga - (1.0 - vdsc / argb) * vdsc * dfgdvg * onfg;
        dvsdvd = -dvsdvg * dvtdvd;
        dvsdvb = -dvsdvg * dvtdvb - arga * dvsdga * dfbdvb;
    }
    let vdsx = vds.min(vdsat);
    if vdsx == 0.0 {
        beta *= fgate;
        let mut gds = beta * (vgsx - vth);
        if e.nfs != 0.0 && vgs < von {
            gds *= ((vgs - von) / (vt * xn)).exp();
        }
        return Channel {
            gds,
            von,
            vdsat,
            ..Channel::default()
        };
    }
    // Linear-region current factors.
    let cdo = vgsx - vth - 0.5 * (1.0 + fbody) * vdsx;
    let dcodvb = -dvtdvb - 0.5 * dfbdvb * vdsx;
    let cdnorm = cdo * vdsx;
    let saturated = vds > vdsat;
    let mut gm = vdsx;
    let mut gds = if saturated {
        -dvtdvd * vdsx
    } else {
        vgsx - vth - (1.0 + fbody + dvtdvd) * vdsx
    };
    let mut gmbs = dcodvb * vdsx;
    let cd1 = beta * cdnorm;
    beta *= fgate;
    let mut id = beta * cdnorm;
    gm = beta * gm + dfgdvg * cd1;
    gds = beta * gds + dfgdvd * cd1;
    gmbs = beta * gmbs + dfgdvb * cd1;
    // Velocity saturation.
    let (mut fdrain, mut dfddvg, mut dfddvd, mut dfddvb) = (0.0, 0.0, 0.0, 0.0);
    if e.vmax > 0.0 {
        fdrain = 1.0 / (1.0 + vdsx * onvdsc);
        let fd2 = fdrain * fdrain;
        let arga = fd2 * vdsx * onvdsc * onfg;
        dfddvg = -dfgdvg * arga;
        dfddvd = if saturated {
            -dfgdvd * arga
        } else {
            -dfgdvd * arga - fd2 * onvdsc
        };
        dfddvb = -dfgdvb * arga;
        gm = fdrain * gm + dfddvg * id;
        gds = fdrain * gds + dfddvd * id;
        gmbs = fdrain * gmbs + dfddvb * id;
        id *= fdrain;
    }
    // Channel-length modulation: ΔL and its derivatives, when it applies.
    let clm = if !saturated {
        if e.vmax > 0.0 || e.alpha == 0.0 {
            None
        } else {
            let arga = vds / vdsat;
            let delxl = (e.kappa * e.alpha * vdsat / 8.0).sqrt();
            let dldvd = 4.0 * delxl * arga * arga * arga / vdsat;
            let a4 = arga * arga * arga * arga;
            Some((delxl * a4, dldvd, 0.0, -dldvd, 0.0))
        }
    } else if e.vmax <= 0.0 {
        let x = vds - vdsat + vdsat / 8.0;
        let delxl = (e.kappa * e.alpha * x).sqrt();
        let dldvd = 0.5 * delxl / x;
        Some((delxl, dldvd, 0.0, -dldvd, 0.0))
    } else if e.alpha == 0.0 {
        None
    } else {
        let cdsat = id;
        let gdsat = (cdsat * (1.0 - fdrain) * onvdsc).max(1e-12);
        let gdoncd = gdsat / cdsat;
        let gdonfd = gdsat / (1.0 - fdrain);
        let gdonfg = gdsat * onfg;
        let dgdvg = gdoncd * gm - gdonfd * dfddvg + gdonfg * dfgdvg;
        let dgdvd = gdoncd * gds - gdonfd * dfddvd + gdonfg * dfgdvd;
        let dgdvb = gdoncd * gmbs - gdonfd * dfddvb + gdonfg * dfgdvb;
        let emax = e.kappa * cdsat * oneoverxl / gdsat;
        let emoncd = emax / cdsat;
        let emongd = emax / gdsat;
        let demdvg = emoncd * gm - emongd * dgdvg;
        let demdvd = emoncd * gds - emongd * dgdvd;
        let demdvb = emoncd * gmbs - emongd * dgdvb;
        let arga = 0.5 * emax * e.alpha;
        let argc = e.kappa * e.alpha;
        let argb = (arga * arga + argc * (vds - vdsat)).sqrt();
        let (dldvd, dldem) = if argb != 0.0 {
            (argc / (argb + argb), 0.5 * (arga / argb - 1.0) * e.alpha)
        } else {
            (0.0, 0.0)
        };
        Some((
            argb - arga,
            dldvd,
            dldem * demdvg,
            dldem * demdvd - dldvd,
            dldem * demdvb,
        ))
    };
    let mut gds0 = 0.0;
    if let Some((mut delxl, mut dldvd, mut ddldvg, mut ddldvd, mut ddldvb)) = clm {
        // Punch-through approximation.
        if delxl > 0.5 * leff {
            delxl = leff - leff * leff / (4.0 * delxl);
            let arga = 4.0 * (leff - delxl) * (leff - delxl) / (leff * leff);
            ddldvg *= arga;
            ddldvd *= arga;
            ddldvb *= arga;
            dldvd *= arga;
        }
        let xlfact = 1.0 / (1.0 - delxl * oneoverxl);
        id *= xlfact;
        let diddl = id / (leff - delxl);
        gm = gm * xlfact + diddl * ddldvg;
        gmbs = gmbs * xlfact + diddl * ddldvb;
        gds0 = diddl * ddldvd;
        gm += gds0 * dvsdvg;
        gmbs += gds0 * dvsdvb;
        gds = gds * xlfact + diddl * dldvd + gds0 * dvsdvd;
    }
    // Weak inversion below von (only with NFS).
    if vgs < von {
        let onxn = 1.0 / xn;
        let ondvt = onxn / vt;
        let wfact = ((vgs - von) * ondvt).exp();
        id *= wfact;
        let gms = gm * wfact;
        let gmw = id * ondvt;
        gm = gmw;
        if saturated {
            gm += gds0 * dvsdvg * wfact;
        }
        gds = gds * wfact + (gms - gmw) * dvodvd;
        gmbs = gmbs * wfact + (gms - gmw) * dvodvb - gmw * (vgs - von) * onxn * dxndvb;
    }
    Channel {
        id,
        gm,
        gds,
        gmbs,
        von,
        vdsat,
    }
}
