//! Shared pieces of the semiconductor devices (D, J, Q): physical constants,
//! SPICE's Newton limiting (pnjlim, fetlim), the junction temperature
//! scaling, depletion charge with the FC linearisation, and `.model`
//! parameter lists.

/// Elementary charge, C (the value ngspice uses).
pub const CHARGE: f64 = 1.602_176_620_8e-19;
/// Boltzmann's constant, J/K (the value ngspice uses).
pub const BOLTZ: f64 = 1.380_648_52e-23;
/// k/q, V/K.
pub const K_OVER_Q: f64 = BOLTZ / CHARGE;
/// 0 °C in K.
pub const CTOK: f64 = 273.15;
/// SPICE's reference temperature for band-gap and potential scaling, K (27 °C).
pub const REFTEMP: f64 = 300.15;

/// Whether `x` is a positive number (false for NaN).
#[inline]
pub fn positive(x: f64) -> bool {
    x > 0.0
}

/// Thermal voltage kT/q at `t_kelvin`, V.
#[inline]
pub fn thermal_voltage(t_kelvin: f64) -> f64 {
    K_OVER_Q * t_kelvin
}

/// SPICE's critical voltage vt·ln(vt/(√2·is)), V: above it pnjlim limits
/// junction steps logarithmically.
#[inline]
pub fn vcrit(vt: f64, is: f64) -> f64 {
    vt * (vt / (std::f64::consts::SQRT_2 * is)).ln()
}

/// pnjlim as ngspice has it: limits the step of a junction voltage from
/// `vold` to `vnew` (V) with thermal voltage `vt` (including the emission
/// coefficient) and critical voltage `vcrit`. Returns the voltage to use and
/// whether it was changed.
pub fn pnjlim(vnew: f64, vold: f64, vt: f64, vcrit: f64) -> (f64, bool) {
    if vnew > vcrit && (vnew - vold).abs() > vt + vt {
        let v = if vold > 0.0 {
            let arg = (vnew - vold) / vt;
            if arg > 0.0 {
                vold + vt * (2.0 + (arg - 2.0).ln())
            } else {
                vold - vt * (2.0 + (2.0 - arg).ln())
            }
        } else {
            vt * (vnew / vt).ln()
        };
        (v, true)
    } else if vnew < 0.0 {
        let floor = if vold > 0.0 {
            -vold - 1.0
        } else {
            2.0 * vold - 1.0
        };
        if vnew < floor {
            (floor, true)
        } else {
            (vnew, false)
        }
    } else {
        (vnew, false)
    }
}

/// fetlim as ngspice has it: limits the step of a FET gate voltage (V)
/// around the threshold `vto` (V).
pub fn fetlim(vnew: f64, vold: f64, vto: f64) -> f64 {
    let vtsthi = (2.0 * (vold - vto)).abs() + 2.0;
    let vtstlo = vtsthi / 2.0 + 2.0;
    let vtox = vto + 3.5;
    let delv = vnew - vold;
    let mut v = vnew;
    if vold >= vto {
        if vold >= vtox {
            if delv <= 0.0 {
                // Going off.
                if v >= vtox {
                    if -delv > vtstlo {
                        v = vold - vtstlo;
                    }
                } else {
                    v = v.max(vto + 2.0);
                }
            } else if delv >= vtsthi {
                // Staying on.
                v = vold + vtsthi;
            }
        } else if delv <= 0.0 {
            // Middle region, decreasing.
            v = v.max(vto - 0.5);
        } else {
            // Middle region, increasing.
            v = v.min(vto + 4.0);
        }
    } else if delv <= 0.0 {
        // Off, going further off.
        if -delv > vtsthi {
            v = vold - vtsthi;
        }
    } else {
        let vtemp = vto + 0.5;
        if v <= vtemp {
            if delv > vtstlo {
                v = vold + vtstlo;
            }
        } else {
            v = vtemp;
        }
    }
    v
}

/// A junction's exponential current `is·(exp(v/nvt) − 1)` (A) and its
/// conductance (S), continued for v < −3·nvt by SPICE's cubic reverse form
/// `−is·(1 + (3·nvt/(e·v))³)`.
#[inline]
pub fn junction_current(v: f64, is: f64, nvt: f64) -> (f64, f64) {
    if v >= -3.0 * nvt {
        let e = (v / nvt).exp();
        (is * (e - 1.0), is * e / nvt)
    } else {
        let a = 3.0 * nvt / (v * std::f64::consts::E);
        let a3 = a * a * a;
        (-is * (1.0 + a3), is * 3.0 * a3 / v)
    }
}

/// A device's (up to) two branch currents and their derivatives by its (up
/// to) two controlling junction voltages, as one load evaluated and stamped
/// them: the input of SPICE's current convergence test. Unused entries stay 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Linearisation {
    /// The controlling voltages used, V (after limiting).
    pub v: [f64; 2],
    /// The currents at `v`, A.
    pub i: [f64; 2],
    /// `g[k][j]` = ∂i[k]/∂v[j], S.
    pub g: [[f64; 2]; 2],
}

impl Linearisation {
    /// SPICE's "cdhat" test between the previous load's linearisation
    /// (`self`) and the present one (`now`): each current predicted at the
    /// new voltages by the previous linearisation, î = i + g·(v_now − v), must
    /// agree with the current computed there to reltol·max(|î|, |i_now|) +
    /// abstol (A).
    pub fn predicts(&self, now: &Linearisation, reltol: f64, abstol: f64) -> bool {
        let dv = [now.v[0] - self.v[0], now.v[1] - self.v[1]];
        (0..2).all(|k| {
            let hat = self.i[k] + self.g[k][0] * dv[0] + self.g[k][1] * dv[1];
            (hat - now.i[k]).abs() <= reltol * hat.abs().max(now.i[k].abs()) + abstol
        })
    }
}

/// Depletion charge of a junction (SPICE's form): zero-bias capacitance
/// `cj0` (F), potential `pb` (V), grading `m`, FC·pb as `fcpb`, and the
/// linearisation constants `f1 = pb(1 − (1−FC)^(1−m))/(1−m)`,
/// `f2 = (1−FC)^(1+m)`, `f3 = 1 − FC(1+m)`. Returns (charge C, capacitance F).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Depletion {
    /// Zero-bias capacitance, F.
    pub cj0: f64,
    /// Junction potential, V.
    pub pb: f64,
    /// Grading coefficient.
    pub m: f64,
    /// FC·pb, V: the charge is continued quadratically above it.
    pub fcpb: f64,
    /// pb·(1 − (1−FC)^(1−m))/(1−m), V.
    pub f1: f64,
    /// (1−FC)^(1+m).
    pub f2: f64,
    /// 1 − FC·(1+m).
    pub f3: f64,
}

impl Depletion {
    /// The depletion model for `cj0`, `pb`, `m` and forward-bias coefficient `fc`.
    pub fn new(cj0: f64, pb: f64, m: f64, fc: f64) -> Self {
        let xfc = (1.0 - fc).ln();
        Depletion {
            cj0,
            pb,
            m,
            fcpb: fc * pb,
            f1: pb * (1.0 - ((1.0 - m) * xfc).exp()) / (1.0 - m),
            f2: ((1.0 + m) * xfc).exp(),
            f3: 1.0 - fc * (1.0 + m),
        }
    }
    /// (charge C, capacitance F) at junction voltage `v`.
    pub fn eval(&self, v: f64) -> (f64, f64) {
        if self.cj0 == 0.0 {
            return (0.0, 0.0);
        }
        let (cj0, pb, m) = (self.cj0, self.pb, self.m);
        if v < self.fcpb {
            let arg = 1.0 - v / pb;
            let sarg = (-m * arg.ln()).exp();
            (pb * cj0 * (1.0 - arg * sarg) / (1.0 - m), cj0 * sarg)
        } else {
            let c = cj0 / self.f2;
            let q = cj0 * self.f1
                + c * (self.f3 * (v - self.fcpb)
                    + m / (2.0 * pb) * (v * v - self.fcpb * self.fcpb));
            (q, c * (self.f3 + m * v / pb))
        }
    }
}

/// SPICE's temperature scaling of a junction potential and its zero-bias
/// capacitance: returns (pb at `t`, factor applied to cj0) for a junction of
/// potential `pb` and grading `m` measured at `tnom` (both K).
pub fn junction_temp(pb: f64, m: f64, tnom: f64, t: f64) -> (f64, f64) {
    let pbfact = |t: f64| -> f64 {
        let egfet = 1.16 - (7.02e-4 * t * t) / (t + 1108.0);
        let arg = -egfet / (2.0 * BOLTZ * t) + 1.115_087_7 / (BOLTZ * (REFTEMP + REFTEMP));
        -2.0 * thermal_voltage(t) * (1.5 * (t / REFTEMP).ln() + CHARGE * arg)
    };
    let fact1 = tnom / REFTEMP;
    let pbo = (pb - pbfact(tnom)) / fact1;
    let gmaold = (pb - pbo) / pbo;
    let pb_t = (t / REFTEMP) * pbo + pbfact(t);
    let gmanew = (pb_t - pbo) / pbo;
    let cfac = (1.0 + m * (4e-4 * (t - REFTEMP) - gmanew))
        / (1.0 + m * (4e-4 * (tnom - REFTEMP) - gmaold));
    (pb_t, cfac)
}

/// A `.model` card's evaluated parameters, read by name (aliases allowed);
/// the names never read are reported afterwards.
#[derive(Clone, Debug, Default)]
pub struct ModelParams {
    values: Vec<(String, f64)>,
    used: Vec<bool>,
}

impl ModelParams {
    /// Parameters as (lower-case name, value), in card order (a later one wins).
    pub fn new(values: Vec<(String, f64)>) -> Self {
        let used = vec![false; values.len()];
        ModelParams { values, used }
    }
    /// The value of the first of `names` present (the last occurrence wins).
    pub fn get(&mut self, names: &[&str]) -> Option<f64> {
        let mut found = None;
        for (k, (n, v)) in self.values.iter().enumerate() {
            if names.contains(&n.as_str()) {
                self.used[k] = true;
                found = Some(*v);
            }
        }
        found
    }
    /// The value of `names`, or `default`.
    pub fn or(&mut self, names: &[&str], default: f64) -> f64 {
        self.get(names).unwrap_or(default)
    }
    /// Marks `names` as read without using them; returns those present.
    pub fn ignore(&mut self, names: &[&str]) -> Vec<String> {
        let mut out = Vec::new();
        for (k, (n, _)) in self.values.iter().enumerate() {
            if names.contains(&n.as_str()) {
                self.used[k] = true;
                if !out.contains(n) {
                    out.push(n.clone());
                }
            }
        }
        out
    }
    /// Parameter names never read.
    pub fn unused(&self) -> Vec<String> {
        self.values
            .iter()
            .zip(&self.used)
            .filter(|(_, u)| !**u)
            .map(|((n, _), _)| n.clone())
            .collect()
    }
}

/// Stamps a current `i(vc)` flowing from `a` through the device to `b`,
/// linearised in one controlling voltage `vc = v(p) − v(n)` at `vc0` with
/// slope `g`: slots (a,p) (a,n) (b,p) (b,n).
#[inline]
pub fn stamp_vccs(out: &mut crate::mna::Stamp, s: &[crate::mna::Slot; 4], g: f64) {
    out.add(s[0], g);
    out.add(s[1], -g);
    out.add(s[2], -g);
    out.add(s[3], g);
}

/// Requests the four slots [`stamp_vccs`] uses.
#[inline]
pub fn bind_vccs(
    b: &mut super::Binder,
    a: usize,
    bn: usize,
    p: usize,
    n: usize,
) -> [crate::mna::Slot; 4] {
    [b.entry(a, p), b.entry(a, n), b.entry(bn, p), b.entry(bn, n)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pnjlim_limits_large_forward_steps() {
        let vt = 0.025;
        let vc = vcrit(vt, 1e-14);
        let (v, lim) = pnjlim(5.0, 0.6, vt, vc);
        assert!(lim && v < 0.9 && v > 0.6);
        let (v, lim) = pnjlim(0.61, 0.6, vt, vc);
        assert!(!lim && v == 0.61);
        let (v, lim) = pnjlim(-10.0, 0.0, vt, vc);
        assert!(lim && v == -1.0);
    }

    #[test]
    fn depletion_is_continuous_at_fc() {
        let d = Depletion::new(1e-12, 0.8, 0.4, 0.5);
        let (q1, c1) = d.eval(0.4 - 1e-9);
        let (q2, c2) = d.eval(0.4 + 1e-9);
        assert!((q1 - q2).abs() < 1e-20 && (c1 - c2).abs() < 1e-18);
        // dq/dv = c on both sides.
        for v in [-2.0, 0.1, 0.6] {
            let h = 1e-6;
            let num = (d.eval(v + h).0 - d.eval(v - h).0) / (2.0 * h);
            assert!((num - d.eval(v).1).abs() < 1e-9 * d.eval(v).1);
        }
    }

    #[test]
    fn nominal_temperature_leaves_junctions_alone() {
        let (pb, f) = junction_temp(0.75, 0.33, REFTEMP, REFTEMP);
        assert!((pb - 0.75).abs() < 1e-6 && (f - 1.0).abs() < 1e-6);
    }
}
