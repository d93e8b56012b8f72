//! Time functions of independent sources: DC, SIN, PULSE, PWL, EXP, AM, SFFM,
//! TRNOISE, TRRANDOM, with ngspice semantics. Frequencies in Hz, phases in
//! degrees, times in s.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp, Poisson, StandardNormal};
use std::f64::consts::PI;

/// The random stream of a noise source: a ChaCha8 key. Sample `k` is drawn
/// from stream `k` of that key, so every sample is a function of (key, k)
/// alone: the same on every run, thread count and evaluation order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoiseKey(pub [u8; 32]);

impl NoiseKey {
    fn rng(&self, k: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::from_seed(self.0);
        rng.set_stream(k);
        rng
    }
    /// Sample `k` of a standard normal sequence (mean 0, RMS 1).
    pub fn gauss(&self, k: u64) -> f64 {
        self.rng(k).sample(StandardNormal)
    }
}

/// The distribution of a `TRRANDOM` source (its TYPE).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RandomKind {
    /// TYPE 1: uniform in [−PARAM1, PARAM1) plus PARAM2.
    Uniform,
    /// TYPE 2: Gaussian of standard deviation PARAM1 and mean PARAM2.
    Gauss,
    /// TYPE 3: exponential of mean PARAM1 plus PARAM2.
    Exponential,
    /// TYPE 4: Poisson of mean (λ) PARAM1 plus PARAM2.
    Poisson,
}

/// The value of an independent source as a function of time.
#[derive(Debug, Clone, PartialEq)]
pub enum Waveform {
    /// A constant.
    Dc(f64),
    /// `SIN(VO VA FREQ TD THETA PHASE)`:
    /// `VO + VA·exp(−(t−TD)·THETA)·sin(2π·FREQ·(t−TD) + PHASE·π/180)` for t ≥ TD.
    Sin {
        /// Offset.
        vo: f64,
        /// Peak amplitude.
        va: f64,
        /// Frequency, Hz.
        freq: f64,
        /// Delay, s.
        td: f64,
        /// Damping factor, 1/s.
        theta: f64,
        /// Phase, degrees.
        phase: f64,
    },
    /// `PULSE(V1 V2 TD TR TF PW PER [NP])`.
    Pulse {
        /// Initial value.
        v1: f64,
        /// Pulsed value.
        v2: f64,
        /// Delay, s.
        td: f64,
        /// Rise time, s.
        tr: f64,
        /// Fall time, s.
        tf: f64,
        /// Pulse width, s.
        pw: f64,
        /// Period, s.
        per: f64,
        /// Number of pulses (0 = unlimited).
        np: usize,
    },
    /// `PWL(t1 v1 t2 v2 …)`, linear between points, constant outside; `r` is the
    /// repeat start time (None = no repeat), `td` a delay.
    Pwl {
        /// (time, value) pairs, times non-decreasing.
        points: Vec<(f64, f64)>,
        /// Repeat from this time to the last point, if set.
        r: Option<f64>,
        /// Delay, s.
        td: f64,
    },
    /// `EXP(V1 V2 TD1 TAU1 TD2 TAU2)`.
    Exp {
        /// Initial value.
        v1: f64,
        /// Target value.
        v2: f64,
        /// Rise delay, s.
        td1: f64,
        /// Rise time constant, s.
        tau1: f64,
        /// Fall delay, s.
        td2: f64,
        /// Fall time constant, s.
        tau2: f64,
    },
    /// `AM(VA VO MF FC TD [PHASEC PHASES])`, as ngspice 39 computes it:
    /// `VA·(VO + sin(2π·MF·s + PHASES))·sin(2π·FC·s + PHASES)`, s = t − TD, for
    /// t ≥ TD and 0 before. ngspice 39 applies PHASES to both the modulation
    /// and the carrier and does not use PHASEC; so does this.
    Am {
        /// Amplitude (multiplies everything).
        va: f64,
        /// Offset added to the modulating sine.
        vo: f64,
        /// Modulation frequency, Hz.
        mf: f64,
        /// Carrier frequency, Hz.
        fc: f64,
        /// Delay, s.
        td: f64,
        /// Phase, degrees (modulation and carrier).
        phases: f64,
    },
    /// `SFFM(VO VA FC MDI FS [PHASEC PHASES])`:
    /// `VO + VA·sin(2π·FC·t + PHASEC + MDI·sin(2π·FS·t + PHASES))`.
    Sffm {
        /// Offset.
        vo: f64,
        /// Peak amplitude.
        va: f64,
        /// Carrier frequency, Hz.
        fc: f64,
        /// Modulation index (peak phase deviation, rad).
        mdi: f64,
        /// Signal (modulation) frequency, Hz.
        fs: f64,
        /// Carrier phase, degrees.
        phasec: f64,
        /// Signal phase, degrees.
        phases: f64,
    },
    /// `TRNOISE(NA NT 0 0)`: white Gaussian samples of RMS `na` at t = k·NT
    /// (k ≥ 1; the sample at t = 0 is 0, so the DC value holds at t = 0),
    /// linear in between, added to `offset` (the source's DC value).
    Trnoise {
        /// RMS of the samples (V or A).
        na: f64,
        /// Sample interval, s.
        nt: f64,
        /// The source's DC value, added.
        offset: f64,
        /// The random stream.
        key: NoiseKey,
    },
    /// `TRRANDOM(TYPE TS TD PARAM1 PARAM2)`: `offset + PARAM2` up to TD, then
    /// random value k (of `kind`) held over (TD + k·TS, TD + (k+1)·TS].
    Trrandom {
        /// The distribution.
        kind: RandomKind,
        /// Hold time, s.
        ts: f64,
        /// Delay, s.
        td: f64,
        /// PARAM1: range, standard deviation, mean or λ (see [`RandomKind`]).
        param1: f64,
        /// PARAM2: offset or mean.
        param2: f64,
        /// The source's DC value, added.
        offset: f64,
        /// The random stream.
        key: NoiseKey,
    },
}

/// The random part (without PARAM2) of value `k` of a TRRANDOM source.
fn random_value(kind: RandomKind, param1: f64, key: &NoiseKey, k: u64) -> f64 {
    let mut rng = key.rng(k);
    match kind {
        RandomKind::Uniform => param1 * (2.0 * rng.random::<f64>() - 1.0),
        RandomKind::Gauss => param1 * rng.sample::<f64, _>(StandardNormal),
        RandomKind::Exponential => Exp::new(1.0 / param1)
            .map(|d| d.sample(&mut rng))
            .unwrap_or(0.0),
        RandomKind::Poisson => Poisson::new(param1)
            .map(|d| d.sample(&mut rng))
            .unwrap_or(0.0),
    }
}

impl Waveform {
    /// The value at time `t` (s).
    pub fn value(&self, t: f64) -> f64 {
        match *self {
            Waveform::Dc(v) => v,
            Waveform::Sin {
                vo,
                va,
                freq,
                td,
                theta,
                phase,
            } => {
                let ph = phase * PI / 180.0;
                if t < td {
                    vo + va * ph.sin()
                } else {
                    let s = t - td;
                    vo + va * (-s * theta).exp() * (2.0 * PI * freq * s + ph).sin()
                }
            }
            Waveform::Pulse {
                v1,
                v2,
                td,
                tr,
                tf,
                pw,
                per,
                np,
            } => {
                if t < td {
                    return v1;
                }
                let mut s = t - td;
                if per > 0.0 {
                    let k = (s / per).floor();
                    if np == 0 || (k as usize) < np {
                        s -= k * per;
                    } else {
                        return v1;
                    }
                }
                if s < tr {
                    v1 + (v2 - v1) * s / tr
                } else if s < tr + pw {
                    v2
                } else if s < tr + pw + tf {
                    v2 + (v1 - v2) * (s - tr - pw) / tf
                } else {
                    v1
                }
            }
            Waveform::Pwl { ref points, r, td } => pwl_value(points, r, t - td),
            Waveform::Exp {
                v1,
                v2,
                td1,
                tau1,
                td2,
                tau2,
            } => {
                let mut v = v1;
                if t >= td1 {
                    v += (v2 - v1) * (1.0 - (-(t - td1) / tau1).exp());
                }
                if t >= td2 {
                    v += (v1 - v2) * (1.0 - (-(t - td2) / tau2).exp());
                }
                v
            }
            Waveform::Am {
                va,
                vo,
                mf,
                fc,
                td,
                phases,
            } => {
                if t < td {
                    return 0.0;
                }
                let s = t - td;
                let ph = phases.to_radians();
                va * (vo + (2.0 * PI * mf * s + ph).sin()) * (2.0 * PI * fc * s + ph).sin()
            }
            Waveform::Sffm {
                vo,
                va,
                fc,
                mdi,
                fs,
                phasec,
                phases,
            } => {
                let m = mdi * (2.0 * PI * fs * t + phases.to_radians()).sin();
                vo + va * (2.0 * PI * fc * t + phasec.to_radians() + m).sin()
            }
            Waveform::Trnoise {
                na,
                nt,
                offset,
                ref key,
            } => {
                if t <= 0.0 || na == 0.0 || nt <= 0.0 {
                    return offset;
                }
                let u = t / nt;
                let k = u.floor();
                let s = u - k;
                let k = k as u64;
                let sample = |k: u64| if k == 0 { 0.0 } else { key.gauss(k) };
                offset + na * (sample(k) * (1.0 - s) + sample(k + 1) * s)
            }
            Waveform::Trrandom {
                kind,
                ts,
                td,
                param1,
                param2,
                offset,
                ref key,
            } => {
                if t <= td || ts <= 0.0 {
                    return offset + param2;
                }
                let k = (((t - td) / ts).ceil() as u64).saturating_sub(1);
                offset + param2 + random_value(kind, param1, key, k)
            }
        }
    }

    /// The frequency of a SIN waveform, Hz.
    pub fn frequency(&self) -> Option<f64> {
        match self {
            Waveform::Sin { freq, .. } => Some(*freq),
            _ => None,
        }
    }
    /// Sets the frequency of a SIN waveform (Hz); false for other waveforms.
    pub fn set_frequency(&mut self, hz: f64) -> bool {
        match self {
            Waveform::Sin { freq, .. } => {
                *freq = hz;
                true
            }
            _ => false,
        }
    }

    /// Appends the waveform's corners in (t_from, t_to] to `out`.
    pub fn breakpoints(&self, t_from: f64, t_to: f64, out: &mut Vec<f64>) {
        let mut push = |t: f64| {
            if t > t_from && t <= t_to {
                out.push(t);
            }
        };
        match *self {
            Waveform::Dc(_) => {}
            Waveform::Sin { td, .. } => push(td),
            Waveform::Pulse {
                td,
                tr,
                tf,
                pw,
                per,
                np,
                ..
            } => {
                let corners = [0.0, tr, tr + pw, tr + pw + tf];
                if per > 0.0 {
                    let first = ((t_from - td) / per).floor().max(0.0) as usize;
                    let mut k = first;
                    loop {
                        if np != 0 && k >= np {
                            break;
                        }
                        let base = td + k as f64 * per;
                        if base > t_to {
                            break;
                        }
                        for c in corners {
                            push(base + c);
                        }
                        k += 1;
                    }
                } else {
                    for c in corners {
                        push(td + c);
                    }
                }
            }
            Waveform::Pwl { ref points, r, td } => {
                match (r, points.last()) {
                    (Some(r), Some(&(tlast, _))) if tlast > r => {
                        let period = tlast - r;
                        for &(tp, _) in points {
                            push(td + tp);
                        }
                        // repeated copies
                        let mut k = 1usize;
                        loop {
                            let shift = td + tlast + (k - 1) as f64 * period;
                            if shift > t_to {
                                break;
                            }
                            for &(tp, _) in points.iter().filter(|p| p.0 >= r) {
                                push(shift + tp - r);
                            }
                            k += 1;
                        }
                    }
                    _ => {
                        for &(tp, _) in points {
                            push(td + tp);
                        }
                    }
                }
            }
            Waveform::Exp { td1, td2, .. } => {
                push(td1);
                push(td2);
            }
            Waveform::Am { td, .. } => push(td),
            Waveform::Sffm { .. } => {}
            Waveform::Trnoise { na, nt, .. } => {
                if na != 0.0 && nt > 0.0 {
                    sample_instants(0.0, nt, t_from, t_to, &mut push);
                }
            }
            Waveform::Trrandom { ts, td, .. } => {
                push(td);
                if ts > 0.0 {
                    sample_instants(td, ts, t_from, t_to, &mut push);
                }
            }
        }
    }
}

/// The value of an independent source: a DC value, an optional transient
/// waveform and an optional small-signal (`AC`) value. As in SPICE, `.op` and
/// `.dc` use the DC value when one was written (`DC 0.25 PULSE(…)`), the
/// transient's initial point uses the waveform at t = 0 (see
/// [`LoadContext::dc_values`](super::LoadContext::dc_values)).
#[derive(Debug, Clone, PartialEq)]
pub struct SourceFunction {
    /// DC value (V or A).
    pub dc: f64,
    /// Whether the DC value was written (`DC v` or a bare value) rather than defaulted.
    pub dc_given: bool,
    /// Transient waveform, if any.
    pub waveform: Option<Waveform>,
    /// Small-signal value `AC mag phase`: magnitude (V or A, peak) and phase (degrees).
    pub ac: Option<(f64, f64)>,
}

impl SourceFunction {
    /// A source of DC value `dc` (written) and an optional waveform, no AC value.
    pub fn new(dc: f64, waveform: Option<Waveform>) -> Self {
        SourceFunction {
            dc,
            dc_given: true,
            waveform,
            ac: None,
        }
    }
    /// The value in `mode` at `time` (s), before source stepping; in DC the
    /// waveform's value at t = 0 when there is one.
    pub fn value(&self, mode: super::AnalysisMode, time: f64) -> f64 {
        match (&self.waveform, mode) {
            (Some(w), super::AnalysisMode::Transient) => w.value(time),
            (Some(w), super::AnalysisMode::Dc) => w.value(0.0),
            (None, _) => self.dc,
        }
    }
    /// The value a load at `ctx` uses, before source stepping: the written DC
    /// value in a DC solution that asks for DC values (`.op`, `.dc`), otherwise
    /// [`SourceFunction::value`].
    pub fn load_value(&self, ctx: &super::LoadContext) -> f64 {
        if ctx.mode == super::AnalysisMode::Dc && ctx.dc_values && self.dc_given {
            self.dc
        } else {
            self.value(ctx.mode, ctx.time)
        }
    }
    /// The small-signal phasor (V or A, peak) as (real, imaginary), zero without `AC`.
    pub fn ac_phasor(&self) -> (f64, f64) {
        match self.ac {
            Some((mag, deg)) => {
                let ph = deg.to_radians();
                (mag * ph.cos(), mag * ph.sin())
            }
            None => (0.0, 0.0),
        }
    }
    /// Sets the frequency (Hz) of a SIN waveform; `name` is for the error.
    pub fn set_frequency(&mut self, name: &str, hz: f64) -> Result<(), String> {
        if self.waveform.as_mut().is_some_and(|w| w.set_frequency(hz)) {
            Ok(())
        } else {
            Err(format!("'{name}' has no SIN waveform"))
        }
    }
    /// The frequency of a SIN waveform, Hz.
    pub fn frequency(&self) -> Option<f64> {
        self.waveform.as_ref().and_then(Waveform::frequency)
    }
    /// The waveform's corners in (t_from, t_to].
    pub fn breakpoints(&self, t_from: f64, t_to: f64, out: &mut Vec<f64>) {
        if let Some(w) = &self.waveform {
            w.breakpoints(t_from, t_to, out);
        }
    }
}

/// Pushes `start + k·step` (k ≥ 1) that fall in (t_from, t_to].
fn sample_instants(start: f64, step: f64, t_from: f64, t_to: f64, push: &mut impl FnMut(f64)) {
    let first = ((t_from - start) / step).floor().max(0.0) as u64 + 1;
    let last = ((t_to - start) / step).ceil().max(0.0) as u64;
    for k in first..=last {
        push(start + k as f64 * step);
    }
}

fn pwl_value(points: &[(f64, f64)], r: Option<f64>, t: f64) -> f64 {
    let Some(&(t0, v0)) = points.first() else {
        return 0.0;
    };
    let &(tl, vl) = points.last().expect("non-empty");
    let mut t = t;
    if t > tl {
        match r {
            Some(r) if tl > r => t = r + (t - tl) % (tl - r),
            _ => return vl,
        }
    }
    if t <= t0 {
        return v0;
    }
    let k = points.partition_point(|p| p.0 <= t);
    let (ta, va) = points[k - 1];
    if k >= points.len() {
        return va;
    }
    let (tb, vb) = points[k];
    if tb > ta {
        va + (vb - va) * (t - ta) / (tb - ta)
    } else {
        vb
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_matches_formula() {
        let w = Waveform::Sin {
            vo: 0.5,
            va: 2.0,
            freq: 1e3,
            td: 1e-4,
            theta: 100.0,
            phase: 30.0,
        };
        assert_eq!(w.value(0.0), 0.5 + 2.0 * (PI / 6.0).sin());
        let t: f64 = 3.3e-4;
        let s = t - 1e-4;
        let want = 0.5 + 2.0 * (-s * 100.0).exp() * (2.0 * PI * 1e3 * s + PI / 6.0).sin();
        assert!((w.value(t) - want).abs() < 1e-15);
    }

    #[test]
    fn pulse_corners_and_values() {
        let w = Waveform::Pulse {
            v1: 0.0,
            v2: 1.0,
            td: 1.0,
            tr: 0.5,
            tf: 0.5,
            pw: 1.0,
            per: 4.0,
            np: 0,
        };
        assert_eq!(w.value(0.5), 0.0);
        assert_eq!(w.value(1.25), 0.5);
        assert_eq!(w.value(2.0), 1.0);
        assert_eq!(w.value(2.75), 0.5);
        assert_eq!(w.value(3.5), 0.0);
        assert_eq!(w.value(6.0), 1.0);
        let mut bp = Vec::new();
        w.breakpoints(0.0, 6.0, &mut bp);
        assert_eq!(bp, vec![1.0, 1.5, 2.5, 3.0, 5.0, 5.5]);
    }

    #[test]
    fn pwl_interpolates_and_repeats() {
        let w = Waveform::Pwl {
            points: vec![(0.0, 0.0), (1.0, 2.0), (2.0, 0.0)],
            r: Some(0.0),
            td: 0.0,
        };
        assert_eq!(w.value(0.5), 1.0);
        assert_eq!(w.value(1.5), 1.0);
        assert!((w.value(2.5) - 1.0).abs() < 1e-12);
        let once = Waveform::Pwl {
            points: vec![(0.0, 0.0), (1.0, 2.0)],
            r: None,
            td: 0.5,
        };
        assert_eq!(once.value(0.2), 0.0);
        assert_eq!(once.value(1.0), 1.0);
        assert_eq!(once.value(9.0), 2.0);
    }

    #[test]
    fn exp_rises_and_falls() {
        let w = Waveform::Exp {
            v1: 0.0,
            v2: 1.0,
            td1: 0.0,
            tau1: 1.0,
            td2: 10.0,
            tau2: 1.0,
        };
        assert!((w.value(1.0) - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
        assert!(w.value(30.0).abs() < 1e-8);
    }

    fn key(b: u8) -> NoiseKey {
        NoiseKey([b; 32])
    }

    #[test]
    fn am_and_sffm_formulas() {
        let am = Waveform::Am {
            va: 2.0,
            vo: 0.5,
            mf: 1e3,
            fc: 1e4,
            td: 1e-4,
            phases: 30.0,
        };
        assert_eq!(am.value(0.5e-4), 0.0);
        let t: f64 = 3.7e-4;
        let (s, p) = (t - 1e-4, PI / 6.0);
        let want = 2.0 * (0.5 + (2.0 * PI * 1e3 * s + p).sin()) * (2.0 * PI * 1e4 * s + p).sin();
        assert!((am.value(t) - want).abs() < 1e-15);
        let sffm = Waveform::Sffm {
            vo: 0.5,
            va: 2.0,
            fc: 1e4,
            mdi: 3.0,
            fs: 1e3,
            phasec: 45.0,
            phases: -30.0,
        };
        // t = 0: 0.5 + 2 sin(45° + 3 sin(−30°)).
        let want0 = 0.5 + 2.0 * (PI / 4.0 - 1.5).sin();
        assert!((sffm.value(0.0) - want0).abs() < 1e-15);
        let m = 3.0 * (2.0 * PI * 1e3 * t - PI / 6.0).sin();
        let want = 0.5 + 2.0 * (2.0 * PI * 1e4 * t + PI / 4.0 + m).sin();
        assert!((sffm.value(t) - want).abs() < 1e-14);
    }

    #[test]
    fn trnoise_interpolates_samples_and_starts_at_dc() {
        let w = Waveform::Trnoise {
            na: 1e-3,
            nt: 1e-6,
            offset: 0.25,
            key: key(3),
        };
        assert_eq!(w.value(0.0), 0.25);
        let k = key(3);
        // At the sample instants: offset + NA·g(k); k = 0 is 0.
        for j in 1..50u64 {
            let got = w.value(j as f64 * 1e-6);
            assert!(
                (got - (0.25 + 1e-3 * k.gauss(j))).abs() < 1e-12,
                "sample {j}"
            );
        }
        // Between: the straight line (first interval from 0 to g(1)).
        let mid = w.value(0.25e-6);
        assert!((mid - (0.25 + 0.25 * 1e-3 * k.gauss(1))).abs() < 1e-12);
        let mid = w.value(7.5e-6);
        let lin = 0.25 + 1e-3 * 0.5 * (k.gauss(7) + k.gauss(8));
        assert!((mid - lin).abs() < 1e-12);
        let mut bp = Vec::new();
        w.breakpoints(0.0, 10e-6, &mut bp);
        assert_eq!(bp.len(), 10);
        for (j, t) in bp.iter().enumerate() {
            assert!((t - (j + 1) as f64 * 1e-6).abs() < 1e-18);
        }
    }

    #[test]
    fn noise_samples_depend_only_on_key_and_index() {
        let k = key(9);
        let fwd: Vec<f64> = (0..100).map(|j| k.gauss(j)).collect();
        let rev: Vec<f64> = (0..100).rev().map(|j| k.gauss(j)).collect();
        assert!(fwd.iter().eq(rev.iter().rev()));
        let other: Vec<f64> = (0..100).map(|j| key(10).gauss(j)).collect();
        assert!(fwd.iter().zip(&other).all(|(a, b)| a != b));
        // 20000 standard normal samples: mean 0 ± 4/√N, RMS 1 ± 4/√(2N).
        let n: f64 = 20000.0;
        let (sum, sq) = (0..20000u64)
            .map(|j| k.gauss(j))
            .fold((0.0, 0.0), |(s, q), x| (s + x, q + x * x));
        assert!((sum / n).abs() < 4.0 / f64::sqrt(n));
        assert!(((sq / n).sqrt() - 1.0).abs() < 4.0 / f64::sqrt(2.0 * n));
    }

    #[test]
    fn trrandom_holds_after_delay() {
        let w = Waveform::Trrandom {
            kind: RandomKind::Uniform,
            ts: 1e-5,
            td: 2e-5,
            param1: 1.0,
            param2: 0.5,
            offset: 0.0,
            key: key(1),
        };
        assert_eq!(w.value(0.0), 0.5);
        assert_eq!(w.value(2e-5), 0.5);
        let a = w.value(2.1e-5);
        assert_eq!(a, w.value(3e-5), "held up to TD + TS inclusive");
        assert_ne!(a, w.value(3.01e-5), "a new value after TD + TS");
        assert!((-0.5..1.5).contains(&a));
        let mut bp = Vec::new();
        // TD, then TD + k·TS: 2, 3, 4, 5 (× 10 µs) up to 55 µs.
        w.breakpoints(0.0, 5.5e-5, &mut bp);
        assert_eq!(bp.len(), 4, "{bp:?}");
        let p = Waveform::Trrandom {
            kind: RandomKind::Poisson,
            ts: 1.0,
            td: 0.0,
            param1: 2.5,
            param2: 0.0,
            offset: 1.0,
            key: key(2),
        };
        let vals: Vec<f64> = (0..4000).map(|j| p.value(j as f64 + 0.5)).collect();
        assert!(vals.iter().all(|v| v.fract() == 0.0 && *v >= 1.0));
        // mean 1 + λ = 3.5 ± 4·√2.5/√4000 = 0.1.
        let mean = vals.iter().sum::<f64>() / 4000.0;
        assert!((mean - 3.5).abs() < 0.1, "{mean}");
        let e = Waveform::Trrandom {
            kind: RandomKind::Exponential,
            ts: 1.0,
            td: 0.0,
            param1: 0.2,
            param2: 0.0,
            offset: 0.0,
            key: key(4),
        };
        // mean 0.2 ± 4·0.2/√4000 = 0.0127, all ≥ 0.
        let vals: Vec<f64> = (0..4000).map(|j| e.value(j as f64 + 0.5)).collect();
        assert!(vals.iter().all(|v| *v >= 0.0));
        let mean = vals.iter().sum::<f64>() / 4000.0;
        assert!((mean - 0.2).abs() < 0.0127, "{mean}");
    }
}
