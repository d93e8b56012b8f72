//! Runge–Kutta integrators for the ideal equations.
//!
//! * [`simulate`]: adaptive Dormand–Prince 5(4) with step-size control on the embedded error
//!   estimate and Hairer's 4th-order continuous extension (dense output) for uniform samples.
//! * `FixedDopri`: the same 5th-order tableau with a fixed step, used by the shooting method
//!   on a whole number of steps per drive period (for the state alone or the state together
//!   with its variational equations).

// Index loops mirror the equations (several arrays indexed together).
#![allow(clippy::needless_range_loop)]

use super::model::DuffingChain;

// Dormand–Prince 5(4) tableau.
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A21: f64 = 0.2;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error coefficients (5th minus 4th order weights).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer & Wanner, dopri5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Work space and one step of the Dormand–Prince 5(4) pair for a system of dimension `m`.
pub struct Dopri {
    m: usize,
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
}

impl Dopri {
    /// Work space for dimension `m`.
    pub fn new(m: usize) -> Self {
        Dopri {
            m,
            k: std::array::from_fn(|_| vec![0.0; m]),
            tmp: vec![0.0; m],
        }
    }

    /// One step from `(t, y)` of size `h` into `out`; `k[0]` must hold `f(t, y)` on entry.
    /// On return `k[6]` holds `f(t+h, out)` (first-same-as-last). Returns nothing; the error
    /// estimate is available through [`Dopri::error_norm`].
    pub fn step<F: FnMut(f64, &[f64], &mut [f64])>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) {
        let m = self.m;
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let tmp = &mut self.tmp;
        for i in 0..m {
            tmp[i] = y[i] + h * A21 * k1[i];
        }
        f(t + C[1] * h, tmp, k2);
        for i in 0..m {
            tmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        f(t + C[2] * h, tmp, k3);
        for i in 0..m {
            tmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        f(t + C[3] * h, tmp, k4);
        for i in 0..m {
            tmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        f(t + C[4] * h, tmp, k5);
        for i in 0..m {
            tmp[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        f(t + h, tmp, k6);
        for i in 0..m {
            out[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
        }
        f(t + h, out, k7);
    }

    /// Scaled RMS norm of the embedded error estimate of the last step.
    pub fn error_norm(&self, h: f64, y: &[f64], out: &[f64], rtol: f64, atol: f64) -> f64 {
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let mut s = 0.0;
        for i in 0..self.m {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = atol + rtol * y[i].abs().max(out[i].abs());
            s += (e / sc) * (e / sc);
        }
        (s / self.m as f64).sqrt()
    }

    /// Dense output at `t + θh` (θ ∈ [0, 1]) of the last step from `y` to `out`.
    pub fn dense(&self, h: f64, theta: f64, y: &[f64], out: &[f64], res: &mut [f64]) {
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let th1 = 1.0 - theta;
        for i in 0..self.m {
            let r2 = out[i] - y[i];
            let r3 = h * k1[i] - r2;
            let r4 = r2 - h * k7[i] - r3;
            let r5 =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            res[i] = y[i] + theta * (r2 + th1 * (r3 + theta * (r4 + th1 * r5)));
        }
    }

    /// Move the FSAL derivative (`k7`) into `k1` for the next step.
    pub fn accept(&mut self) {
        // k7 is fully overwritten by the next step, so a swap is enough.
        self.k.swap(0, 6);
    }

    /// Mutable access to `k1` (the derivative at the start of the next step).
    pub fn k1_mut(&mut self) -> &mut [f64] {
        &mut self.k[0]
    }
}

/// Uniformly sampled trajectory of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample times `0, dt, 2dt, …` (dimensionless time).
    pub t: Vec<f64>,
    /// `states[j]` is the full state (positions then velocities, length `2n`) at `t[j]`.
    pub states: Vec<Vec<f64>>,
    /// Number of accepted integration steps.
    pub steps: usize,
}

impl Trajectory {
    /// Time series of position `x_i` (0-based `i`).
    pub fn x(&self, i: usize) -> Vec<f64> {
        self.states.iter().map(|s| s[i]).collect()
    }

    /// Time series of velocity `ẋ_i` (0-based `i`); `n` is the number of oscillators.
    pub fn v(&self, n: usize, i: usize) -> Vec<f64> {
        self.states.iter().map(|s| s[n + i]).collect()
    }
}

/// Integrate the chain from `t = 0`, state `x0` (length `2n`: positions then velocities), to
/// `t_end`, returning samples every `sample_dt` (the last sample is at the largest multiple of
/// `sample_dt` not beyond `t_end`, plus `t_end` itself when it is not on the grid).
///
/// Adaptive Dormand–Prince 5(4): the local error is kept below `rtol·|y| + atol` with
/// `atol = 1e-3·rtol` (states of order 1e-3..1), samples come from the 4th-order continuous
/// extension. `rtol = 1e-10` gives about 1e-8 relative accuracy over hundreds of periods.
pub fn simulate(
    model: &DuffingChain,
    omega: f64,
    x0: &[f64],
    t_end: f64,
    sample_dt: f64,
    rtol: f64,
) -> Trajectory {
    let m = model.dim();
    assert_eq!(x0.len(), m, "x0 must have length 2n");
    assert!(sample_dt > 0.0 && t_end >= 0.0);
    let atol = 1e-3 * rtol;
    let mut f = |t: f64, y: &[f64], dy: &mut [f64]| model.rhs(t, omega, y, dy);
    let mut rk = Dopri::new(m);
    let mut y = x0.to_vec();
    let mut ynew = vec![0.0; m];
    let mut buf = vec![0.0; m];
    let mut t = 0.0;
    f(t, &y, rk.k1_mut());
    let mut traj = Trajectory {
        t: vec![0.0],
        states: vec![y.clone()],
        steps: 0,
    };
    let nsamp = (t_end / sample_dt + 1e-9).floor() as usize;
    let mut next = 1usize;
    let mut h = (0.01 / omega.max(1e-3)).min(t_end.max(1e-12));
    let hmax = 0.25 * std::f64::consts::PI / omega.max(1e-3);
    while t < t_end {
        if t + h > t_end {
            h = t_end - t;
        }
        rk.step(&mut f, t, &y, h, &mut ynew);
        let err = rk.error_norm(h, &y, &ynew, rtol, atol);
        if err <= 1.0 || h < 1e-14 {
            while next <= nsamp && (next as f64) * sample_dt <= t + h {
                let ts = next as f64 * sample_dt;
                rk.dense(h, (ts - t) / h, &y, &ynew, &mut buf);
                traj.t.push(ts);
                traj.states.push(buf.clone());
                next += 1;
            }
            t += h;
            std::mem::swap(&mut y, &mut ynew);
            rk.accept();
            traj.steps += 1;
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            h = (h * fac).min(hmax);
        } else {
            h *= (0.9 * err.powf(-0.2)).clamp(0.1, 0.9);
        }
    }
    let last = *traj.t.last().unwrap();
    if t_end - last > 1e-9 * sample_dt {
        traj.t.push(t_end);
        traj.states.push(y.clone());
    }
    traj
}

/// Fixed-step Dormand–Prince 5th-order integration of `y' = f(t, y)` over `[t0, t0 + steps·h]`
/// in place; `obs(j, y)` is called after each step `j = 1..=steps` (and with `j = 0` first).
pub fn fixed_dopri<F, O>(
    rk: &mut Dopri,
    f: &mut F,
    y: &mut Vec<f64>,
    t0: f64,
    h: f64,
    steps: usize,
    mut obs: O,
) where
    F: FnMut(f64, &[f64], &mut [f64]),
    O: FnMut(usize, &[f64]),
{
    let mut ynew = vec![0.0; y.len()];
    f(t0, y, rk.k1_mut());
    obs(0, y);
    for j in 0..steps {
        let t = t0 + j as f64 * h;
        rk.step(f, t, y, h, &mut ynew);
        std::mem::swap(y, &mut ynew);
        rk.accept();
        obs(j + 1, y);
    }
}
