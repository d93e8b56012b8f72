//! The ideal equations: `n` coupled Duffing oscillators (paper Eq. 1 and variants).
//!
//! `ẍ_i + d ẋ_i + ω0² x_i + β x_i³ + coupling_i = drive_i`, time and ω dimensionless.
//! State vectors have length `2n`: positions `x_1..x_n` first, then velocities `ẋ_1..ẋ_n`.

// Index loops mirror the equations (several arrays indexed together).
#![allow(clippy::needless_range_loop)]

/// How neighbouring oscillators are coupled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coupling {
    /// `δ(x_i − x_{i−1}) + δ(x_i − x_{i+1})`, end cells have one neighbour (paper Eq. 1).
    Position,
    /// The same on the velocities: `δ(ẋ_i − ẋ_{i−1}) + δ(ẋ_i − ẋ_{i+1})`.
    Velocity,
    /// `δ(x_i − x_{i−1})` for `i ≥ 2` only; oscillator 1 is not influenced by the others.
    Unidirectional,
}

/// Phase of the drive: `f cos ωt` (paper Eq. 1) or `f sin ωt` (paper Eq. 12).
/// Steady-state amplitudes do not depend on it; phases shift by π/2.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrivePhase {
    /// `f cos(ωt)`.
    Cos,
    /// `f sin(ωt)`.
    Sin,
}

/// A chain of `n` coupled Duffing oscillators.
#[derive(Debug, Clone, PartialEq)]
pub struct DuffingChain {
    /// Number of oscillators (≥ 1).
    pub n: usize,
    /// Damping coefficient `d`.
    pub d: f64,
    /// Squared natural frequency `ω0²`.
    pub w0sq: f64,
    /// Cubic stiffness `β`.
    pub beta: f64,
    /// Coupling strength `δ`.
    pub delta: f64,
    /// Drive amplitude `f` (peak).
    pub f: f64,
    /// Coupling type.
    pub coupling: Coupling,
    /// Drive every oscillator (true) or oscillator 1 only (false, paper Eq. 1).
    pub all_driven: bool,
    /// Drive phase (cosine or sine).
    pub drive: DrivePhase,
}

impl DuffingChain {
    /// The paper's chain (Eq. 1): position coupling, cosine drive on oscillator 1.
    pub fn new(n: usize, d: f64, w0sq: f64, beta: f64, delta: f64, f: f64) -> Self {
        DuffingChain {
            n,
            d,
            w0sq,
            beta,
            delta,
            f,
            coupling: Coupling::Position,
            all_driven: false,
            drive: DrivePhase::Cos,
        }
    }

    /// Dimension of the state vector (`2n`).
    pub fn dim(&self) -> usize {
        2 * self.n
    }

    /// The drive value `f cos ωt` or `f sin ωt`.
    #[inline]
    pub fn drive_value(&self, t: f64, omega: f64) -> f64 {
        match self.drive {
            DrivePhase::Cos => self.f * (omega * t).cos(),
            DrivePhase::Sin => self.f * (omega * t).sin(),
        }
    }

    /// Coupling force on oscillator `i` computed from `p` (positions or velocities).
    #[inline]
    fn coupling_term(&self, p: &[f64], i: usize) -> f64 {
        let n = self.n;
        match self.coupling {
            Coupling::Position | Coupling::Velocity => {
                let mut c = 0.0;
                if i > 0 {
                    c += p[i] - p[i - 1];
                }
                if i + 1 < n {
                    c += p[i] - p[i + 1];
                }
                self.delta * c
            }
            Coupling::Unidirectional => {
                if i > 0 {
                    self.delta * (p[i] - p[i - 1])
                } else {
                    0.0
                }
            }
        }
    }

    /// Right-hand side `dz/dt` of the first-order system at time `t` for drive frequency `omega`.
    pub fn rhs(&self, t: f64, omega: f64, z: &[f64], dz: &mut [f64]) {
        let n = self.n;
        let (x, v) = z.split_at(n);
        let (dx, dv) = dz.split_at_mut(n);
        dx.copy_from_slice(v);
        let g = self.drive_value(t, omega);
        let cp = if self.coupling == Coupling::Velocity {
            v
        } else {
            x
        };
        for i in 0..n {
            let xi = x[i];
            let mut a = -self.d * v[i]
                - self.w0sq * xi
                - self.beta * xi * xi * xi
                - self.coupling_term(cp, i);
            if i == 0 || self.all_driven {
                a += g;
            }
            dv[i] = a;
        }
    }

    /// Variational right-hand side: `dφ = J(x) φ` for one tangent vector `φ` (layout as the state),
    /// given the positions `x` of the trajectory. `J` is block-tridiagonal in the oscillators, so
    /// this costs `O(n)`.
    #[inline]
    pub fn var_rhs(&self, x: &[f64], phi: &[f64], dphi: &mut [f64]) {
        let n = self.n;
        let (px, pv) = phi.split_at(n);
        let (dx, dv) = dphi.split_at_mut(n);
        dx.copy_from_slice(pv);
        let cp = if self.coupling == Coupling::Velocity {
            pv
        } else {
            px
        };
        for i in 0..n {
            let k = self.w0sq + 3.0 * self.beta * x[i] * x[i];
            dv[i] = -self.d * pv[i] - k * px[i] - self.coupling_term(cp, i);
        }
    }

    /// Variational right-hand side for a whole bundle of tangent vectors stored **row-major**:
    /// `phi[r·cols + c]` is component `r` (state layout) of tangent vector `c`. Every row
    /// operation is a contiguous vector operation over the `cols` tangents, and the
    /// block-tridiagonal structure of `J` keeps the cost at `O(n·cols)`.
    pub fn var_rhs_rows(&self, x: &[f64], phi: &[f64], dphi: &mut [f64], cols: usize) {
        let n = self.n;
        let (px, pv) = phi.split_at(n * cols);
        let (dx, dv) = dphi.split_at_mut(n * cols);
        dx.copy_from_slice(pv);
        let src = if self.coupling == Coupling::Velocity {
            pv
        } else {
            px
        };
        let dl = self.delta;
        let d = self.d;
        let uni = self.coupling == Coupling::Unidirectional;
        let zero = vec![0.0; cols];
        for i in 0..n {
            let k = self.w0sq + 3.0 * self.beta * x[i] * x[i];
            let out = &mut dv[i * cols..(i + 1) * cols];
            let xi = &px[i * cols..(i + 1) * cols];
            let vi = &pv[i * cols..(i + 1) * cols];
            let si = &src[i * cols..(i + 1) * cols];
            // Neighbour rows (a zero row and zero weight where there is no neighbour), so the
            // inner loop is a single branch-free pass.
            let (wl, sl) = if i > 0 {
                (dl, &src[(i - 1) * cols..i * cols])
            } else {
                (0.0, &zero[..])
            };
            let (wr, sr) = if i + 1 < n && !uni {
                (dl, &src[(i + 1) * cols..(i + 2) * cols])
            } else {
                (0.0, &zero[..])
            };
            let wself = wl + wr;
            for c in 0..cols {
                out[c] = -d * vi[c] - k * xi[c] - wself * si[c] + wl * sl[c] + wr * sr[c];
            }
        }
    }
}
