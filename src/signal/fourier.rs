//! Fourier analysis of sampled waveforms on non-uniform time grids.
//!
//! Conventions used throughout:
//! * `omega` is an angular frequency (rad per unit of `t`; rad/s when `t` is in seconds,
//!   dimensionless for the dimensionless Duffing equations).
//! * Amplitudes are **peak** values (not RMS): `y(t) ≈ A_0 + Σ_{k≥1} A_k cos(kωt + φ_k)`.
//! * Phases are those of a cosine, in radians, referenced to the absolute time origin
//!   `t = 0` (not to the start of the analysis window).
//!
//! [`fourier_coefficients`] integrates a C² cubic spline (not-a-knot ends) through the samples
//! exactly against `cos(kωt)` / `sin(kωt)`, segment by segment, with the window ends clipped
//! exactly. No resampling is involved, so the result is accurate on the irregular grids an
//! adaptive transient produces. The interpolation error of a cubic spline is `O(h⁴)`; for a
//! harmonic `k` the relative coefficient error is of order `(kωh)⁴/720` on uniform grids
//! (the spline's Fourier attenuation factor) and of the same order, with a larger constant,
//! on smoothly varying non-uniform grids.

// Index loops mirror the equations (several arrays indexed together).
#![allow(clippy::needless_range_loop)]

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Errors from the Fourier routines.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FourierError {
    /// `t` and `y` lengths differ.
    #[error("time and value vectors differ in length ({0} vs {1})")]
    LengthMismatch(usize, usize),
    /// Fewer than 4 samples cover the window (a cubic needs at least 4).
    #[error("too few samples: {0} (at least 4 are needed in and around the window)")]
    TooFewPoints(usize),
    /// Time is not strictly increasing at the given index.
    #[error("time is not strictly increasing at sample {0}")]
    NonMonotonic(usize),
    /// A NaN or infinite sample at the given index.
    #[error("non-finite time or value at sample {0}")]
    NonFinite(usize),
    /// The analysis window is not covered by the data.
    #[error("window [{start}, {end}] is outside the data range [{t0}, {t1}]")]
    WindowOutside {
        /// Window start.
        start: f64,
        /// Window end.
        end: f64,
        /// First sample time.
        t0: f64,
        /// Last sample time.
        t1: f64,
    },
    /// `omega` not positive/finite, or `periods == 0`.
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
}

/// One Fourier component of a waveform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Harmonic number (0 = mean, 1 = fundamental, ...).
    pub k: usize,
    /// Peak amplitude `sqrt(a² + b²)` (for `k = 0`: the mean value, possibly negative).
    pub amplitude: f64,
    /// Cosine phase in radians, referenced to `t = 0`: component `= A cos(kωt + φ)`.
    pub phase: f64,
    /// Cosine coefficient: component `= a cos(kωt) + b sin(kωt)`.
    pub a: f64,
    /// Sine coefficient.
    pub b: f64,
}

/// A natural-order cubic piece `y = c0 + c1 u + c2 u² + c3 u³`, `u = t - t0`, valid on `[t0, t0 + h]`.
#[derive(Debug, Clone, Copy)]
struct Piece {
    t0: f64,
    h: f64,
    c: [f64; 4],
}

impl Piece {
    /// The same polynomial re-expanded about `t0 + s` and restricted to length `len`.
    fn shifted(&self, s: f64, len: f64) -> Piece {
        let [c0, c1, c2, c3] = self.c;
        Piece {
            t0: self.t0 + s,
            h: len,
            c: [
                c0 + s * (c1 + s * (c2 + s * c3)),
                c1 + s * (2.0 * c2 + 3.0 * s * c3),
                c2 + 3.0 * s * c3,
                c3,
            ],
        }
    }
}

/// Validate the common inputs and return the slice range `[lo, hi)` of samples used.
fn validate(
    t: &[f64],
    y: &[f64],
    omega: f64,
    t_start: f64,
    periods: usize,
) -> Result<(f64, usize, usize), FourierError> {
    if t.len() != y.len() {
        return Err(FourierError::LengthMismatch(t.len(), y.len()));
    }
    if !(omega.is_finite() && omega > 0.0) {
        return Err(FourierError::InvalidParameter(format!(
            "omega must be positive and finite, got {omega}"
        )));
    }
    if periods == 0 {
        return Err(FourierError::InvalidParameter(
            "periods must be >= 1".into(),
        ));
    }
    if !t_start.is_finite() {
        return Err(FourierError::InvalidParameter(
            "t_start is not finite".into(),
        ));
    }
    if t.len() < 4 {
        return Err(FourierError::TooFewPoints(t.len()));
    }
    for i in 0..t.len() {
        if !t[i].is_finite() || !y[i].is_finite() {
            return Err(FourierError::NonFinite(i));
        }
        if i > 0 && t[i] <= t[i - 1] {
            return Err(FourierError::NonMonotonic(i));
        }
    }
    let t_end = t_start + periods as f64 * 2.0 * PI / omega;
    let (t0, t1) = (t[0], t[t.len() - 1]);
    // Allow a relative slack of a few ulps at the ends (window computed in floating point).
    let slack = 1e-12 * (t1 - t0).abs().max(t1.abs());
    if t_start < t0 - slack || t_end > t1 + slack {
        return Err(FourierError::WindowOutside {
            start: t_start,
            end: t_end,
            t0,
            t1,
        });
    }
    // Index of the segment containing t_start / t_end, then widen by a margin so that the
    // spline's end conditions do not affect the window.
    let seg_of = |x: f64| -> usize {
        let i = t.partition_point(|&ti| ti <= x);
        i.saturating_sub(1).min(t.len() - 2)
    };
    const MARGIN: usize = 12;
    let lo = seg_of(t_start).saturating_sub(MARGIN);
    let hi = (seg_of(t_end) + 2 + MARGIN).min(t.len());
    if hi - lo < 4 {
        return Err(FourierError::TooFewPoints(hi - lo));
    }
    Ok((t_end, lo, hi))
}

/// Cubic spline (not-a-knot) pieces through `(t, y)`; requires `t.len() >= 4`.
fn spline_pieces(t: &[f64], y: &[f64]) -> Vec<Piece> {
    let n = t.len();
    let h: Vec<f64> = (0..n - 1).map(|i| t[i + 1] - t[i]).collect();
    let sl: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    // Unknowns: second derivatives M_0..M_{n-1}. Interior rows i = 1..n-2:
    // h_{i-1} M_{i-1} + 2(h_{i-1}+h_i) M_i + h_i M_{i+1} = 6 (sl_i - sl_{i-1}).
    // Not-a-knot rows eliminate M_0 and M_{n-1}.
    let m = n - 2; // unknowns M_1..M_{n-2}
    let mut lower = vec![0.0; m];
    let mut diag = vec![0.0; m];
    let mut upper = vec![0.0; m];
    let mut rhs = vec![0.0; m];
    for r in 0..m {
        let i = r + 1;
        lower[r] = h[i - 1];
        diag[r] = 2.0 * (h[i - 1] + h[i]);
        upper[r] = h[i];
        rhs[r] = 6.0 * (sl[i] - sl[i - 1]);
    }
    // M_0 = ((h0+h1) M_1 - h0 M_2)/h1
    let (h0, h1) = (h[0], h[1]);
    let (hl, hp) = (h[n - 2], h[n - 3]); // last and previous step
    if m == 2 {
        // n = 4: not-a-knot at both ends makes the spline a single cubic; solve directly
        // by taking the interpolating cubic of the 4 points.
        return single_cubic(t, y);
    }
    diag[0] += h0 * (h0 + h1) / h1;
    upper[0] -= h0 * h0 / h1;
    // M_{n-1} = ((hl+hp) M_{n-2} - hl M_{n-3})/hp
    diag[m - 1] += hl * (hl + hp) / hp;
    lower[m - 1] -= hl * hl / hp;
    // Thomas algorithm.
    for r in 1..m {
        let w = lower[r] / diag[r - 1];
        diag[r] -= w * upper[r - 1];
        rhs[r] -= w * rhs[r - 1];
    }
    let mut mm = vec![0.0; n];
    mm[m] = rhs[m - 1] / diag[m - 1];
    for r in (0..m - 1).rev() {
        mm[r + 1] = (rhs[r] - upper[r] * mm[r + 2]) / diag[r];
    }
    mm[0] = ((h0 + h1) * mm[1] - h0 * mm[2]) / h1;
    mm[n - 1] = ((hl + hp) * mm[n - 2] - hl * mm[n - 3]) / hp;
    (0..n - 1)
        .map(|i| Piece {
            t0: t[i],
            h: h[i],
            c: [
                y[i],
                sl[i] - h[i] * (2.0 * mm[i] + mm[i + 1]) / 6.0,
                mm[i] / 2.0,
                (mm[i + 1] - mm[i]) / (6.0 * h[i]),
            ],
        })
        .collect()
}

/// The single cubic through 4 points, as 3 pieces.
fn single_cubic(t: &[f64], y: &[f64]) -> Vec<Piece> {
    // Newton divided differences about t[0].
    let d1: Vec<f64> = (0..3)
        .map(|i| (y[i + 1] - y[i]) / (t[i + 1] - t[i]))
        .collect();
    let d2: Vec<f64> = (0..2)
        .map(|i| (d1[i + 1] - d1[i]) / (t[i + 2] - t[i]))
        .collect();
    let d3 = (d2[1] - d2[0]) / (t[3] - t[0]);
    // p(u) = y0 + d1_0 u + d2_0 u (u - a1) + d3 u (u - a1)(u - a2), u = t - t0
    let (a1, a2) = (t[1] - t[0], t[2] - t[0]);
    let base = Piece {
        t0: t[0],
        h: t[3] - t[0],
        c: [
            y[0],
            d1[0] - d2[0] * a1 + d3 * a1 * a2,
            d2[0] - d3 * (a1 + a2),
            d3,
        ],
    };
    (0..3)
        .map(|i| base.shifted(t[i] - t[0], t[i + 1] - t[i]))
        .collect()
}

/// `∫_0^L u^m e^{iλu} du` for m = 0..3.
fn moments(lambda: f64, len: f64) -> [Complex64; 4] {
    let z = lambda * len;
    let mut out = [Complex64::new(0.0, 0.0); 4];
    if z.abs() < 0.5 {
        // Power series: Σ_j (iλ)^j / j! · L^{m+j+1}/(m+j+1).
        for (m, o) in out.iter_mut().enumerate() {
            let mut term = Complex64::new(1.0, 0.0); // (i z)^j / j!
            let mut acc = Complex64::new(0.0, 0.0);
            for j in 0..30 {
                let c = term / (m + j + 1) as f64;
                acc += c;
                if c.norm() < 1e-18 {
                    break;
                }
                term *= Complex64::new(0.0, z) / (j + 1) as f64;
            }
            *o = acc * len.powi(m as i32 + 1);
        }
    } else {
        // Integration by parts: I_m = [u^m e^{iλu}/(iλ)]_0^L - m/(iλ) I_{m-1}.
        let il = Complex64::new(0.0, lambda);
        let e = Complex64::from_polar(1.0, z);
        let mut prev = (e - 1.0) / il;
        out[0] = prev;
        for m in 1..4 {
            let cur = (e * len.powi(m as i32) - (m as f64) * prev) / il;
            out[m] = cur;
            prev = cur;
        }
    }
    out
}

/// Pieces of the spline restricted exactly to `[t_start, t_end]`.
fn window_pieces(
    t: &[f64],
    y: &[f64],
    t_start: f64,
    t_end: f64,
    lo: usize,
    hi: usize,
) -> Vec<Piece> {
    let all = spline_pieces(&t[lo..hi], &y[lo..hi]);
    let mut out = Vec::new();
    let last = all.len() - 1;
    for (j, p) in all.iter().enumerate() {
        // Extend the first/last pieces to cover tiny floating-point overhangs.
        let a = if j == 0 { f64::NEG_INFINITY } else { p.t0 };
        let b = if j == last { f64::INFINITY } else { p.t0 + p.h };
        let s = t_start.max(a);
        let e = t_end.min(b);
        if e > s {
            out.push(p.shifted(s - p.t0, e - s));
        }
    }
    out
}

/// Exact `∫ p(t) e^{-ikωt} dt` summed over the pieces.
fn integrate_harmonic(pieces: &[Piece], lambda: f64) -> Complex64 {
    let mut acc = Complex64::new(0.0, 0.0);
    for p in pieces {
        let mo = moments(-lambda, p.h);
        let local: Complex64 = (0..4).map(|m| mo[m] * p.c[m]).sum();
        acc += local * Complex64::from_polar(1.0, -lambda * p.t0);
    }
    acc
}

/// Fourier coefficients of `y(t)` for harmonics `0..=harmonics` of `omega`, over the window
/// `[t_start, t_start + periods·2π/omega]`.
///
/// `t` must be strictly increasing (any spacing); the window must lie inside `[t[0], t[last]]`.
/// `omega` in rad per unit of `t`. Amplitudes are peak values; phases are cosine phases in
/// radians relative to `t = 0`. See the module docs for the method and its accuracy.
pub fn fourier_coefficients(
    t: &[f64],
    y: &[f64],
    omega: f64,
    t_start: f64,
    periods: usize,
    harmonics: usize,
) -> Result<Vec<Harmonic>, FourierError> {
    let (t_end, lo, hi) = validate(t, y, omega, t_start, periods)?;
    let pieces = window_pieces(t, y, t_start, t_end, lo, hi);
    let tw = t_end - t_start;
    let mut out = Vec::with_capacity(harmonics + 1);
    for k in 0..=harmonics {
        let c = integrate_harmonic(&pieces, k as f64 * omega);
        if k == 0 {
            let mean = c.re / tw;
            out.push(Harmonic {
                k,
                amplitude: mean,
                phase: 0.0,
                a: mean,
                b: 0.0,
            });
        } else {
            let a = 2.0 * c.re / tw;
            let b = -2.0 * c.im / tw;
            out.push(Harmonic {
                k,
                amplitude: a.hypot(b),
                phase: (-b).atan2(a),
                a,
                b,
            });
        }
    }
    Ok(out)
}

/// Peak amplitude of harmonic `k` of `omega` (for `k = 0`: the mean) over the window
/// `[t_start, t_start + periods·2π/omega]`. Same method and conventions as
/// [`fourier_coefficients`].
pub fn fourier_amplitude(
    t: &[f64],
    y: &[f64],
    omega: f64,
    t_start: f64,
    periods: usize,
    k: usize,
) -> Result<f64, FourierError> {
    let (t_end, lo, hi) = validate(t, y, omega, t_start, periods)?;
    let pieces = window_pieces(t, y, t_start, t_end, lo, hi);
    let tw = t_end - t_start;
    let c = integrate_harmonic(&pieces, k as f64 * omega);
    Ok(if k == 0 {
        c.re / tw
    } else {
        2.0 * c.norm() / tw
    })
}

/// One bin of an FFT [`spectrum`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumBin {
    /// Angular frequency of the bin (same unit as the `omega` argument).
    pub omega: f64,
    /// Peak amplitude (bin 0: the mean).
    pub amplitude: f64,
    /// Cosine phase in radians referenced to `t = 0`.
    pub phase: f64,
}

/// FFT amplitude spectrum of `y(t)` over `periods` whole periods of `omega` starting at `t_start`.
///
/// The spline through the samples (see module docs) is resampled uniformly at
/// `samples_per_period` points per period (`periods·samples_per_period` points in total, window
/// end excluded), and transformed with rustfft. Because the window holds an integer number of
/// periods, harmonic `k` of `omega` falls exactly on bin `k·periods` (no leakage for periodic
/// signals); the bin spacing is `omega/periods`. Bins up to the Nyquist frequency are returned.
/// Resampling aliases content above `samples_per_period/2` harmonics; prefer
/// [`fourier_coefficients`] for accurate individual harmonics.
pub fn spectrum(
    t: &[f64],
    y: &[f64],
    omega: f64,
    t_start: f64,
    periods: usize,
    samples_per_period: usize,
) -> Result<Vec<SpectrumBin>, FourierError> {
    let (t_end, lo, hi) = validate(t, y, omega, t_start, periods)?;
    if samples_per_period < 2 {
        return Err(FourierError::InvalidParameter(
            "samples_per_period must be >= 2".into(),
        ));
    }
    let pieces = spline_pieces(&t[lo..hi], &y[lo..hi]);
    let npts = periods * samples_per_period;
    let dt = (t_end - t_start) / npts as f64;
    let mut buf: Vec<Complex64> = Vec::with_capacity(npts);
    let mut j = 0usize;
    for i in 0..npts {
        let ti = t_start + i as f64 * dt;
        while j + 1 < pieces.len() && pieces[j + 1].t0 <= ti {
            j += 1;
        }
        let p = &pieces[j];
        let u = ti - p.t0;
        let v = p.c[0] + u * (p.c[1] + u * (p.c[2] + u * p.c[3]));
        buf.push(Complex64::new(v, 0.0));
    }
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(npts).process(&mut buf);
    let dw = omega / periods as f64;
    let nbins = npts / 2 + 1;
    Ok((0..nbins)
        .map(|m| {
            // X_m = Σ y_i e^{-2πi m i/N}; the sample times start at t_start, so rotate the phase
            // to the absolute origin.
            let c = buf[m] / npts as f64;
            let w = m as f64 * dw;
            let c0 = c * Complex64::from_polar(1.0, -w * t_start);
            if m == 0 {
                SpectrumBin {
                    omega: 0.0,
                    amplitude: c0.re,
                    phase: 0.0,
                }
            } else {
                let scale = if 2 * m == npts { 1.0 } else { 2.0 };
                SpectrumBin {
                    omega: w,
                    amplitude: scale * c0.norm(),
                    phase: c0.im.atan2(c0.re),
                }
            }
        })
        .collect())
}

/// Total harmonic distortion as a ratio (not percent): `sqrt(Σ_{k≥2} A_k²) / A_1`.
///
/// Harmonics are identified by their `k` field; `k = 0` (DC) is ignored. Returns NaN if the
/// fundamental is missing or zero.
pub fn thd(harmonics: &[Harmonic]) -> f64 {
    let a1 = harmonics
        .iter()
        .find(|h| h.k == 1)
        .map(|h| h.amplitude)
        .unwrap_or(0.0);
    if a1 == 0.0 {
        return f64::NAN;
    }
    let s: f64 = harmonics
        .iter()
        .filter(|h| h.k >= 2)
        .map(|h| h.amplitude * h.amplitude)
        .sum();
    s.sqrt() / a1
}
