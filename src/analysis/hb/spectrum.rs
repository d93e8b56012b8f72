//! The Fourier coefficients of a periodic solution.

use std::f64::consts::PI;

/// Fourier coefficients of every unknown over one period (peak values):
/// for unknown i (1-based), a₀ at `[i − 1]`, aₖ at `[(2k − 1)·n + i − 1]`
/// and bₖ at `[2k·n + i − 1]`, so that
/// x_i(t) = a₀ + Σₖ (aₖ cos kωt + bₖ sin kωt).
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    pub(super) harmonics: usize,
    pub(super) n: usize,
    pub(super) coef: Vec<f64>,
}

impl Spectrum {
    /// The constant waveform `x` (index 0 = ground) with `harmonics` zero harmonics.
    pub fn constant(x: &[f64], harmonics: usize) -> Self {
        let n = x.len().saturating_sub(1);
        let mut coef = vec![0.0; (2 * harmonics + 1) * n];
        coef[..n].copy_from_slice(&x[1..]);
        Spectrum { harmonics, n, coef }
    }

    /// A spectrum from its coefficients in the layout above; `None` when
    /// the length is not (2K + 1)·n.
    pub fn from_coefficients(harmonics: usize, n: usize, coef: Vec<f64>) -> Option<Self> {
        (coef.len() == (2 * harmonics + 1) * n).then_some(Spectrum { harmonics, n, coef })
    }

    /// The harmonics K above DC.
    pub fn harmonics(&self) -> usize {
        self.harmonics
    }

    /// Number of unknowns n.
    pub fn unknowns(&self) -> usize {
        self.n
    }

    /// The coefficients (layout above).
    pub fn coefficients(&self) -> &[f64] {
        &self.coef
    }

    /// (aₖ, bₖ) of unknown `i` (1-based); (a₀, 0) for k = 0, (0, 0) above K.
    pub fn harmonic(&self, i: usize, k: usize) -> (f64, f64) {
        let n = self.n;
        if i == 0 || i > n || k > self.harmonics {
            return (0.0, 0.0);
        }
        if k == 0 {
            (self.coef[i - 1], 0.0)
        } else {
            (
                self.coef[(2 * k - 1) * n + i - 1],
                self.coef[2 * k * n + i - 1],
            )
        }
    }

    /// The waveform at phase θ = ωt into `out` (length n + 1, index 0 = 0).
    pub fn value_at(&self, theta: f64, out: &mut [f64]) {
        let n = self.n;
        out[0] = 0.0;
        out[1..=n].copy_from_slice(&self.coef[..n]);
        for k in 1..=self.harmonics {
            let (s, c) = ((k as f64) * theta).sin_cos();
            let a = &self.coef[(2 * k - 1) * n..2 * k * n];
            let b = &self.coef[2 * k * n..(2 * k + 1) * n];
            for i in 0..n {
                out[i + 1] += c * a[i] + s * b[i];
            }
        }
    }

    /// The same waveform with `harmonics` harmonics (truncated or padded with zeros).
    pub fn with_harmonics(&self, harmonics: usize) -> Spectrum {
        let n = self.n;
        let keep = (2 * harmonics.min(self.harmonics) + 1) * n;
        let mut coef = vec![0.0; (2 * harmonics + 1) * n];
        coef[..keep].copy_from_slice(&self.coef[..keep]);
        Spectrum { harmonics, n, coef }
    }

    /// The first `harmonics` harmonics of the waveform sampled at `samples`
    /// (each of length n + 1) equally spaced over one period, t = 0 first and
    /// t = T excluded.
    pub fn from_samples(samples: &[Vec<f64>], harmonics: usize) -> Spectrum {
        let m = samples.len();
        let n = samples.first().map_or(0, |s| s.len().saturating_sub(1));
        let mut coef = vec![0.0; (2 * harmonics + 1) * n];
        for (s, x) in samples.iter().enumerate() {
            let theta = 2.0 * PI * s as f64 / m as f64;
            for i in 0..n {
                coef[i] += x[i + 1] / m as f64;
            }
            for k in 1..=harmonics {
                let (sn, c) = ((k as f64) * theta).sin_cos();
                for i in 0..n {
                    coef[(2 * k - 1) * n + i] += 2.0 * c * x[i + 1] / m as f64;
                    coef[2 * k * n + i] += 2.0 * sn * x[i + 1] / m as f64;
                }
            }
        }
        Spectrum { harmonics, n, coef }
    }

    /// Largest magnitude of harmonic K over the voltage unknowns (all
    /// unknowns when `voltage` is `None`) relative to the largest AC
    /// amplitude among them; 0 for a constant waveform.
    pub fn truncation(&self, voltage: Option<&dyn Fn(usize) -> bool>) -> f64 {
        let k_top = self.harmonics;
        if k_top == 0 {
            return 0.0;
        }
        let (mut top, mut big) = (0.0f64, 0.0f64);
        for i in 1..=self.n {
            if voltage.is_some_and(|v| !v(i)) {
                continue;
            }
            for k in 1..=k_top {
                let (a, b) = self.harmonic(i, k);
                let mag = a.hypot(b);
                big = big.max(mag);
                if k == k_top {
                    top = top.max(mag);
                }
            }
        }
        if big > 0.0 { top / big } else { 0.0 }
    }
}
