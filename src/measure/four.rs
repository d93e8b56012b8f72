//! `.four FREQ [NHARM [NPERIODS]] V(a) ...`: the harmonics of transient vectors,
//! printed as ngspice prints them.
//!
//! Window: the last `NPERIODS` whole periods of the transient (the directive's third
//! value, else `.options fourperiods=K`, else 1: the last period, as SPICE); `-1`
//! takes as many whole periods as the run holds. Rows: harmonics 0 (the mean) to
//! `NHARM` (default 9: ten rows, ngspice's `nfreqs = 10`).
//!
//! The coefficients are Resona's exact non-uniform Fourier integrals
//! ([`crate::fourier::fourier_coefficients`]: a cubic spline through the accepted
//! time points integrated exactly against cos and sin), not ngspice's: ngspice
//! resamples the last period on 200 equally spaced points by linear interpolation
//! and sums a discrete Fourier transform. The two agree to the resampling error of
//! ngspice (e.g. its fundamental of a pure 1 V sine reads 0.999996 on 1 µs steps,
//! Resona's 1.000000); see docs/analyses.md for a measured comparison.
//!
//! Conventions as ngspice's table: **peak** magnitudes; the phase in **degrees**
//! of a **sine**, `y ≈ M₀ + Σ M_k sin(2πk f (t − t₀) + θ_k)`, referenced to the start
//! `t₀` of the window; normalised magnitude M_k/M₁, normalised phase θ_k − θ₁; THD
//! = 100·√(Σ_{k≥2} (M_k/M₁)²) %, over the rows printed.

use crate::fourier::fourier_coefficients;
use crate::output::cfmt::{c_e, c_g};
use crate::output::{Plot, PlotKind, format_number};
use std::f64::consts::PI;
use std::io::Write;

/// One harmonic of a `.four` table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourRow {
    /// Harmonic number (0: the mean).
    pub k: usize,
    /// k·FREQ, Hz.
    pub freq: f64,
    /// Peak magnitude (k = 0: the mean, signed).
    pub magnitude: f64,
    /// Sine phase, degrees, referenced to the window's start (0 for k = 0).
    pub phase_deg: f64,
    /// magnitude / magnitude of the fundamental (0 for k = 0).
    pub norm_magnitude: f64,
    /// phase − phase of the fundamental, degrees (0 for k = 0).
    pub norm_phase_deg: f64,
}

/// The `.four` result of one vector.
#[derive(Debug, Clone, PartialEq)]
pub struct FourTable {
    /// The vector, as named in the plot.
    pub vector: String,
    /// The fundamental, Hz.
    pub freq: f64,
    /// Harmonics 0 ..= NHARM.
    pub rows: Vec<FourRow>,
    /// Total harmonic distortion, percent.
    pub thd_percent: f64,
    /// Start of the window, s.
    pub from: f64,
    /// End of the window (the last time point), s.
    pub to: f64,
    /// Whole periods in the window.
    pub periods: usize,
    /// Accepted time points inside the window.
    pub samples: usize,
}

/// The whole periods analysed: a count ≥ 1, or every whole period the run holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FourPeriods {
    /// The last N periods.
    Last(usize),
    /// As many whole periods as fit (LTspice's NPERIODS = -1).
    All,
}

/// A deck's `.four` line, its values evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct FourRequest {
    /// The fundamental, Hz.
    pub freq: f64,
    /// The highest harmonic (rows 0 ..= it; default 9, ngspice's ten rows).
    pub harmonics: usize,
    /// The periods analysed.
    pub periods: FourPeriods,
    /// The vectors, as `.save` names them (`v(out)`).
    pub vectors: Vec<String>,
    /// Where.
    pub loc: crate::diag::Loc,
}

/// Harmonics of `vector` of a transient `plot` at fundamental `freq` (Hz), rows
/// 0 ..= `harmonics`, over the last `periods` periods.
pub fn four(
    plot: &Plot,
    vector: &str,
    freq: f64,
    harmonics: usize,
    periods: FourPeriods,
) -> Result<FourTable, String> {
    if plot.kind != PlotKind::Tran {
        return Err(".four needs a transient".into());
    }
    if !(freq.is_finite() && freq > 0.0) {
        return Err(format!(
            ".four: the fundamental must be positive, got {freq}"
        ));
    }
    if harmonics < 1 {
        return Err(".four: NHARM must be at least 1".into());
    }
    let v = plot
        .vector(vector)
        .ok_or_else(|| format!(".four: no vector {vector} in the transient"))?;
    let crate::output::Values::Real(y) = &v.values else {
        return Err(format!(".four: {vector} is complex"));
    };
    let t = &plot.scale;
    let (Some(&t0), Some(&t1)) = (t.first(), t.last()) else {
        return Err(".four: the transient has no points".into());
    };
    let period = 1.0 / freq;
    let fit = ((t1 - t0) / period * (1.0 + 1e-12)).floor() as usize;
    let n = match periods {
        FourPeriods::Last(n) => n,
        FourPeriods::All => fit,
    };
    if n == 0 || n > fit {
        return Err(format!(
            ".four {freq:e} Hz: {} whole period(s) of {period:e} s asked for, the transient holds {:e} s ({fit} period(s))",
            n.max(1),
            t1 - t0
        ));
    }
    let from = t1 - n as f64 * period;
    let omega = 2.0 * PI * freq;
    let h = fourier_coefficients(t, y, omega, from, n, harmonics)
        .map_err(|e| format!(".four of {vector}: {e}"))?;
    // Sine phase about the window start: A cos(kω(t₀ + τ) + φ) = A sin(kωτ + φ + kωt₀ + 90°).
    let sine_phase = |k: usize, phi: f64| -> f64 {
        let p = phi + k as f64 * omega * from + PI / 2.0;
        let w = p.rem_euclid(2.0 * PI);
        let w = if w > PI { w - 2.0 * PI } else { w };
        w.to_degrees()
    };
    let m1 = h[1].amplitude;
    let p1 = sine_phase(1, h[1].phase);
    let mut rows = Vec::with_capacity(h.len());
    let mut thd2 = 0.0;
    for hk in &h {
        let k = hk.k;
        if k == 0 {
            rows.push(FourRow {
                k,
                freq: 0.0,
                magnitude: hk.amplitude,
                phase_deg: 0.0,
                norm_magnitude: 0.0,
                norm_phase_deg: 0.0,
            });
            continue;
        }
        let ph = sine_phase(k, hk.phase);
        let nm = hk.amplitude / m1;
        if k >= 2 {
            thd2 += nm * nm;
        }
        rows.push(FourRow {
            k,
            freq: k as f64 * freq,
            magnitude: hk.amplitude,
            phase_deg: ph,
            norm_magnitude: nm,
            norm_phase_deg: ph - p1,
        });
    }
    let samples = t.iter().filter(|&&x| x >= from && x <= t1).count();
    Ok(FourTable {
        vector: v.name.clone(),
        freq,
        rows,
        thd_percent: 100.0 * thd2.sqrt(),
        from,
        to: t1,
        periods: n,
        samples,
    })
}

/// ngspice's number format in the table: `%.6g`, `%.5g` for negative values.
fn pnum(v: f64) -> String {
    if v < 0.0 { c_g(v, 5) } else { c_g(v, 6) }
}

/// Prints the table as ngspice 39 does: `Fourier analysis for v(out):`, the line
/// `  No. Harmonics: 10, THD: 29.0652 %, Gridsize: 200, Interpolation Degree: 1`
/// (for Resona: Gridsize = the time points in the window, Interpolation Degree 3, the
/// spline's), a blank line, the column heads and one row per harmonic, a blank line.
pub fn print(w: &mut dyn Write, t: &FourTable) -> std::io::Result<()> {
    writeln!(w, "Fourier analysis for {}:", t.vector)?;
    writeln!(
        w,
        "  No. Harmonics: {}, THD: {} %, Gridsize: {}, Interpolation Degree: 3\n",
        t.rows.len(),
        c_g(t.thd_percent, 6),
        t.samples
    )?;
    const FW: usize = 11;
    writeln!(
        w,
        "Harmonic {:<FW$} {:<FW$} {:<FW$} {:<FW$} {:<FW$}",
        "Frequency", "Magnitude", "Phase", "Norm. Mag", "Norm. Phase"
    )?;
    writeln!(
        w,
        "-------- {:<FW$} {:<FW$} {:<FW$} {:<FW$} {:<FW$}",
        "---------", "---------", "-----", "---------", "-----------"
    )?;
    for r in &t.rows {
        let line = format!(
            " {:<4}    {:<FW$} {:<FW$} {:<FW$} {:<FW$} {:<FW$}",
            r.k,
            pnum(r.freq),
            pnum(r.magnitude),
            pnum(r.phase_deg),
            pnum(r.norm_magnitude),
            pnum(r.norm_phase_deg)
        );
        writeln!(w, "{}", line.trim_end())?;
    }
    writeln!(w)
}

/// The CSV header of [`write_csv`].
pub const CSV_HEADER: &str =
    "vector,harmonic,freq_hz,magnitude,phase_deg,norm_magnitude,norm_phase_deg,thd_percent,from,to";

/// Writes tables as CSV (`FILE.four.csv`): one row per harmonic, columns
/// [`CSV_HEADER`] (conventions as the printed table; `from`/`to` the window, s).
pub fn write_csv(w: &mut dyn Write, tables: &[FourTable]) -> Result<(), csv::Error> {
    let mut c = csv::Writer::from_writer(w);
    c.write_record(CSV_HEADER.split(','))?;
    for t in tables {
        for r in &t.rows {
            c.write_record([
                t.vector.clone(),
                r.k.to_string(),
                format_number(r.freq),
                format_number(r.magnitude),
                format_number(r.phase_deg),
                format_number(r.norm_magnitude),
                format_number(r.norm_phase_deg),
                format_number(t.thd_percent),
                format_number(t.from),
                format_number(t.to),
            ])?;
        }
    }
    c.flush()?;
    Ok(())
}

/// A one-line summary for logs: `v(out): THD 29.07 % over 2e-3 .. 3e-3 s (1 period)`.
pub fn summary(t: &FourTable) -> String {
    format!(
        "{}: THD {} % over {} .. {} s ({} period{})",
        t.vector,
        c_g(t.thd_percent, 4),
        c_e(t.from, 4),
        c_e(t.to, 4),
        t.periods,
        if t.periods == 1 { "" } else { "s" }
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// v = 0.2 + sin(2π·1k·t) + 0.1·sin(2π·3k·t + 30°) (the waveform of
    /// tests/decks/four/pure_sine.cir) on uneven steps over 3 ms: DC 0.2, M₁ = 1,
    /// M₃ = 0.1 at 30°, THD 10 %. Tolerance: the spline's (kωh)⁴/720 relative error,
    /// below 1e-9 here.
    #[test]
    fn a_known_waveform_exactly() {
        let mut t = vec![0.0];
        let mut i = 0;
        while *t.last().unwrap() < 3e-3 {
            let h = 1e-6 * (1.0 + 0.5 * (i as f64 * 0.7).sin());
            t.push((t.last().unwrap() + h).min(3e-3));
            i += 1;
        }
        let w = 2.0 * PI * 1e3;
        let y: Vec<f64> = t
            .iter()
            .map(|&x| 0.2 + (w * x).sin() + 0.1 * (3.0 * w * x + PI / 6.0).sin())
            .collect();
        let mut p = Plot::new("t", PlotKind::Tran, "time").with_real("v(a)", "voltage", y);
        p.scale = t;
        let f = four(&p, "v(a)", 1e3, 9, FourPeriods::Last(1)).unwrap();
        assert_eq!(f.rows.len(), 10);
        assert!((f.from - 2e-3).abs() < 1e-15 && f.to == 3e-3);
        let r = &f.rows;
        assert!((r[0].magnitude - 0.2).abs() < 1e-9);
        assert!((r[1].magnitude - 1.0).abs() < 1e-9 && r[1].phase_deg.abs() < 1e-6);
        assert!((r[3].magnitude - 0.1).abs() < 1e-9 && (r[3].phase_deg - 30.0).abs() < 1e-5);
        assert!((r[3].norm_phase_deg - 30.0).abs() < 1e-5);
        for k in [2, 4, 5, 6, 7, 8, 9] {
            assert!(r[k].magnitude < 1e-9, "{k}: {}", r[k].magnitude);
        }
        assert!((f.thd_percent - 10.0).abs() < 1e-6);
        // Two periods give the same harmonics.
        let f2 = four(&p, "v(a)", 1e3, 3, FourPeriods::Last(2)).unwrap();
        assert_eq!(f2.rows.len(), 4);
        assert!((f2.rows[3].magnitude - 0.1).abs() < 1e-9);
        assert_eq!(
            four(&p, "v(a)", 1e3, 3, FourPeriods::All).unwrap().periods,
            3
        );
        // Too many periods, a missing vector: errors naming them.
        let e = four(&p, "v(a)", 1e3, 9, FourPeriods::Last(4)).unwrap_err();
        assert!(
            e.contains("4 whole period(s)") && e.contains("(3 period(s))"),
            "{e}"
        );
        assert!(
            four(&p, "v(b)", 1e3, 9, FourPeriods::Last(1))
                .unwrap_err()
                .contains("no vector v(b)")
        );
    }

    #[test]
    fn table_as_ngspice_prints_it() {
        let t = FourTable {
            vector: "v(out)".into(),
            freq: 1e3,
            rows: vec![
                FourRow {
                    k: 0,
                    freq: 0.0,
                    magnitude: -1.3145e-15,
                    phase_deg: 0.0,
                    norm_magnitude: 0.0,
                    norm_phase_deg: 0.0,
                },
                FourRow {
                    k: 1,
                    freq: 1e3,
                    magnitude: 0.814296,
                    phase_deg: 7.72718e-08,
                    norm_magnitude: 1.0,
                    norm_phase_deg: 0.0,
                },
                FourRow {
                    k: 4,
                    freq: 4e3,
                    magnitude: 8.33623e-15,
                    phase_deg: -98.773,
                    norm_magnitude: 1.02373e-14,
                    norm_phase_deg: -98.773,
                },
            ],
            thd_percent: 29.06524,
            from: 2e-3,
            to: 3e-3,
            periods: 1,
            samples: 1001,
        };
        let mut out = Vec::new();
        print(&mut out, &t).unwrap();
        let s = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = s.lines().map(|l| l.trim_end()).collect();
        assert_eq!(lines[0], "Fourier analysis for v(out):");
        assert_eq!(
            lines[1],
            "  No. Harmonics: 3, THD: 29.0652 %, Gridsize: 1001, Interpolation Degree: 3"
        );
        assert_eq!(lines[2], "");
        // The rest as in ngspice's golden (tests/decks/four/clipped_sine.out), trailing
        // blanks aside.
        assert_eq!(
            lines[3],
            "Harmonic Frequency   Magnitude   Phase       Norm. Mag   Norm. Phase"
        );
        assert_eq!(
            lines[4],
            "-------- ---------   ---------   -----       ---------   -----------"
        );
        assert_eq!(
            lines[5],
            " 0       0           -1.3145e-15 0           0           0"
        );
        assert_eq!(
            lines[6],
            " 1       1000        0.814296    7.72718e-08 1           0"
        );
        assert_eq!(
            lines[7],
            " 4       4000        8.33623e-15 -98.773     1.02373e-14 -98.773"
        );
        assert!(s.ends_with("\n\n"));
    }
}
