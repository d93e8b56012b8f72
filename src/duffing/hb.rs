//! Harmonic-balance (slowly-varying amplitude) theory for two coupled Duffing oscillators,
//! paper Eq. 4–7.
//!
//! Ansatz `x_i = A_i cos(ωt − θ_i)` (paper: `a_i cos ωt + b_i sin ωt`, `a_i = A_i cos θ_i`,
//! `b_i = A_i sin θ_i`), so `θ_i` is a phase *lag*: the cosine phase in the
//! [`crate::signal::fourier`] convention is `−θ_i`. Amplitudes are peak values, ω dimensionless.
//!
//! Every equilibrium of the slow flow (Eq. 6) is found: Eq. 7b gives `A1²` explicitly from
//! `A2`, turning Eq. 7a into one scalar equation `F(A2²) = 0`; it is scanned on a fine grid of
//! `s = A2²` up to the power-balance bound `A2 ≤ f/(2dω)` (input power `f A1 sin θ1/(2ω)`
//! equals the dissipation `d(A1² + A2²)/2`), every sign change is refined by Brent's method,
//! and each root is checked by substitution into Eq. 6. The angles come from `P = Q = R = S = 0`
//! with `atan2` (the right quadrant), not from the bare arctangents of Eq. 7c/7d; the paper's
//! Table 1 lists the principal arctangent values, i.e. `θ1 (mod π)` shifted into (−π/2, π/2].

// Index loops mirror the equations (several arrays indexed together).
#![allow(clippy::needless_range_loop)]

use nalgebra::Matrix4;
use rustfft::num_complex::Complex64;

/// Parameters of the two-oscillator system (paper Eq. 1 with n = 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HbParams {
    /// Damping `d`.
    pub d: f64,
    /// `ω0²`.
    pub w0sq: f64,
    /// Cubic stiffness `β`.
    pub beta: f64,
    /// Coupling `δ`.
    pub delta: f64,
    /// Drive amplitude `f` (peak).
    pub f: f64,
}

/// One equilibrium of the slow flow (one harmonic-balance solution).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HbSolution {
    /// Drive frequency ω.
    pub omega: f64,
    /// Peak amplitude of oscillator 1.
    pub a1: f64,
    /// Peak amplitude of oscillator 2.
    pub a2: f64,
    /// Phase lag θ1 (radians, in (−π, π]); `x1 ≈ A1 cos(ωt − θ1)`.
    pub theta1: f64,
    /// Phase lag θ2 (radians, in (−π, π]).
    pub theta2: f64,
    /// Eigenvalues of the 4×4 slow-flow Jacobian in (A1, θ1, A2, θ2), sorted by descending
    /// real part.
    pub eigenvalues: [Complex64; 4],
    /// All eigenvalues have negative real part.
    pub stable: bool,
    /// Index of this solution among those at the same ω, by increasing `A2` (0 = lowest).
    pub branch: usize,
    /// Largest |P|, |Q|, |R|, |S| of Eq. 6 at the solution (substitution check).
    pub residual: f64,
}

impl HbParams {
    fn u(&self, omega: f64, a_sq: f64) -> f64 {
        self.w0sq - omega * omega + self.delta + 0.75 * self.beta * a_sq
    }

    /// `A1²` from `A2² = s` by Eq. 7b.
    fn a1_sq(&self, omega: f64, s: f64) -> f64 {
        let u2 = self.u(omega, s);
        let dw = self.d * omega;
        s * (u2 * u2 + dw * dw) / (self.delta * self.delta)
    }

    /// Eq. 7a residual as a function of `s = A2²` (with `A1²` from Eq. 7b), scaled by `1/f²`.
    fn eq7a(&self, omega: f64, s: f64) -> f64 {
        let a1s = self.a1_sq(omega, s);
        let u1 = self.u(omega, a1s);
        let u2 = self.u(omega, s);
        let dw2 = (self.d * omega).powi(2);
        (a1s * (u1 * u1 + dw2) + (2.0 * dw2 + self.delta * self.delta) * s - 2.0 * u1 * u2 * s)
            / (self.f * self.f)
            - 1.0
    }

    /// The slow-flow right-hand sides `(P, Q, R, S)` of Eq. 6.
    pub fn slow_flow(&self, omega: f64, a1: f64, th1: f64, a2: f64, th2: f64) -> [f64; 4] {
        let w2 = 2.0 * omega;
        let ph = th1 - th2;
        let (dl, f, d) = (self.delta, self.f, self.d);
        let p = -d * a1 / 2.0 + dl * a2 * ph.sin() / w2 + f * th1.sin() / w2;
        let q = -a1 * self.u(omega, a1 * a1) / w2 + dl * a2 * ph.cos() / w2 + f * th1.cos() / w2;
        let r = -d * a2 / 2.0 - dl * a1 * ph.sin() / w2;
        let s = -a2 * self.u(omega, a2 * a2) / w2 + dl * a1 * ph.cos() / w2;
        [p, q, r, s]
    }

    /// Jacobian of the slow flow `(Ȧ1, θ̇1, Ȧ2, θ̇2) = (P, Q/A1, R, S/A2)` with respect to
    /// `(A1, θ1, A2, θ2)`.
    pub fn jacobian(&self, omega: f64, a1: f64, th1: f64, a2: f64, th2: f64) -> Matrix4<f64> {
        let w2 = 2.0 * omega;
        let ph = th1 - th2;
        let (sp, cp) = ph.sin_cos();
        let (s1, c1) = th1.sin_cos();
        let (dl, f, d, b) = (self.delta, self.f, self.d, self.beta);
        let c = self.w0sq - omega * omega + dl;
        let [_, q, _, s] = self.slow_flow(omega, a1, th1, a2, th2);
        // Rows of P, Q, R, S.
        let dp = [
            -d / 2.0,
            (dl * a2 * cp + f * c1) / w2,
            dl * sp / w2,
            -dl * a2 * cp / w2,
        ];
        let dq = [
            -(c + 2.25 * b * a1 * a1) / w2,
            -(dl * a2 * sp + f * s1) / w2,
            dl * cp / w2,
            dl * a2 * sp / w2,
        ];
        let dr = [
            -dl * sp / w2,
            -dl * a1 * cp / w2,
            -d / 2.0,
            dl * a1 * cp / w2,
        ];
        let ds = [
            dl * cp / w2,
            -dl * a1 * sp / w2,
            -(c + 2.25 * b * a2 * a2) / w2,
            dl * a1 * sp / w2,
        ];
        let mut j = Matrix4::zeros();
        for k in 0..4 {
            j[(0, k)] = dp[k];
            j[(1, k)] = dq[k] / a1;
            j[(2, k)] = dr[k];
            j[(3, k)] = ds[k] / a2;
        }
        // Derivative of 1/A_i in θ̇_i = Q/A1, S/A2 (zero at an equilibrium, kept for generality).
        j[(1, 0)] -= q / (a1 * a1);
        j[(3, 2)] -= s / (a2 * a2);
        j
    }

    /// Angles from the equilibrium conditions, with the right quadrant.
    fn angles(&self, omega: f64, a1: f64, a2: f64) -> (f64, f64) {
        let u1 = self.u(omega, a1 * a1);
        let u2 = self.u(omega, a2 * a2);
        let dw = self.d * omega;
        // f sin θ1 = dω(A1² + A2²)/A1, f cos θ1 = (A1² u1 − A2² u2)/A1.
        let th1 = (dw * (a1 * a1 + a2 * a2)).atan2(a1 * a1 * u1 - a2 * a2 * u2);
        // δA1 sin(θ1−θ2) = −dωA2, δA1 cos(θ1−θ2) = A2 u2.
        let ph = (-dw).atan2(u2);
        let mut th2 = th1 - ph;
        if th2 > std::f64::consts::PI {
            th2 -= 2.0 * std::f64::consts::PI;
        } else if th2 <= -std::f64::consts::PI {
            th2 += 2.0 * std::f64::consts::PI;
        }
        (th1, th2)
    }

    /// Every harmonic-balance solution at `omega` (all branches, stable or not).
    pub fn solve(&self, omega: f64) -> Vec<HbSolution> {
        assert!(self.d > 0.0 && self.delta != 0.0 && self.f != 0.0 && omega > 0.0);
        let a2max = self.f.abs() / (2.0 * self.d * omega);
        let smax = a2max * a2max * (1.0 + 1e-9);
        // Grid in s = A2², denser near 0 (s = smax·(j/N)²) so small-amplitude roots resolve.
        const N: usize = 20000;
        let g = |j: usize| smax * (j as f64 / N as f64).powi(2);
        let mut roots = Vec::new();
        let mut s_prev = 0.0;
        let mut f_prev = self.eq7a(omega, 0.0); // = −1 < 0
        for j in 1..=N {
            let s = g(j);
            let fv = self.eq7a(omega, s);
            if fv == 0.0 {
                roots.push(s);
            } else if f_prev != 0.0 && (fv > 0.0) != (f_prev > 0.0) {
                roots.push(brent(|x| self.eq7a(omega, x), s_prev, s, 1e-15 * smax));
            }
            s_prev = s;
            f_prev = fv;
        }
        let mut out = Vec::new();
        for s in roots {
            let a2 = s.sqrt();
            let a1 = self.a1_sq(omega, s).sqrt();
            let (th1, th2) = self.angles(omega, a1, a2);
            let pqrs = self.slow_flow(omega, a1, th1, a2, th2);
            let residual = pqrs.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            // Substitution check (scale: f/(2ω) is the size of the drive term).
            if residual > 1e-7 * self.f / (2.0 * omega) {
                continue;
            }
            let jac = self.jacobian(omega, a1, th1, a2, th2);
            let mut eig: [Complex64; 4] = match crate::linalg::eigenvalues(
                &nalgebra::DMatrix::from_column_slice(4, 4, jac.as_slice()),
            ) {
                Ok(ev) if ev.len() == 4 => {
                    std::array::from_fn(|k| Complex64::new(ev[k].re, ev[k].im))
                }
                _ => [Complex64::new(f64::NAN, f64::NAN); 4],
            };
            eig.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
            let stable = eig.iter().all(|e| e.re < 0.0); // NaN → unstable
            out.push(HbSolution {
                omega,
                a1,
                a2,
                theta1: th1,
                theta2: th2,
                eigenvalues: eig,
                stable,
                branch: out.len(),
                residual,
            });
        }
        out
    }
}

/// Brent's root finder on a bracket `[a, b]` with `f(a)·f(b) ≤ 0`.
pub fn brent<F: Fn(f64) -> f64>(f: F, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let mut fa = f(a);
    let mut fb = f(b);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
    }
    b
}

/// Linear (β = 0) harmonic-balance amplitudes, paper Eq. 9: returns `(A1, A2)`.
///
/// For β = 0 the slowly-varying ansatz is exact at steady state (all neglected terms contain
/// `ȧ`, `ḃ`), and Eq. 9 coincides with the exact phasor solution `|X| = |(K − ω² + iωd)⁻¹F|`.
pub fn linear_amplitudes(p: &HbParams, omega: f64) -> (f64, f64) {
    let c = p.w0sq - omega * omega + p.delta;
    let dw2 = (p.d * omega).powi(2);
    let up = c * c + dw2;
    let um = c * c - dw2;
    let d4 = p.delta.powi(4);
    let a1 = (p.f * p.f * up / (up * up + d4 - 2.0 * p.delta * p.delta * um)).sqrt();
    (a1, p.delta * a1 / up.sqrt())
}

/// Anti-resonance frequency of oscillator 1 from paper Eq. 10, `sqrt(ω0² + δ − d²/2)`: the
/// minimum of `u₊`, which is only an approximation to the minimum of `A1(ω)`.
pub fn antiresonance_eq10(p: &HbParams) -> f64 {
    (p.w0sq + p.delta - p.d * p.d / 2.0).sqrt()
}
