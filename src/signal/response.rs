//! Frequency-response post-processing shared by the ideal-equation and circuit sweeps:
//! resonances (local maxima), anti-resonances (local minima), jumps and hysteresis intervals.
//!
//! Inputs are sampled curves `amp(ω)` with ω strictly increasing (any unit, rad/s or
//! dimensionless; results are in the same unit). NaN samples (no periodic response) break the
//! curve: no extremum or jump is reported across them.

// Index loops mirror the equations (several arrays indexed together).
#![allow(clippy::needless_range_loop)]

/// Kind of local extremum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExtremumKind {
    /// Local maximum (resonance).
    Max,
    /// Local minimum (anti-resonance).
    Min,
}

/// A local extremum of a sampled response curve, refined beyond the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// Maximum or minimum.
    pub kind: ExtremumKind,
    /// Index of the grid point at the extremum.
    pub index: usize,
    /// Refined abscissa.
    pub omega: f64,
    /// Refined value.
    pub value: f64,
}

/// A jump between grid points `index` and `index + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    /// Index of the last point before the jump.
    pub index: usize,
    /// Abscissa before the jump.
    pub omega_from: f64,
    /// Abscissa after the jump.
    pub omega_to: f64,
    /// Value before the jump.
    pub from: f64,
    /// Value after the jump.
    pub to: f64,
}

fn check_inputs(omega: &[f64], amp: &[f64]) {
    assert_eq!(omega.len(), amp.len(), "omega and amp lengths differ");
    assert!(
        omega.windows(2).all(|w| w[1] > w[0]),
        "omega must be strictly increasing"
    );
}

/// Jumps of `amp(ω)`: steps between neighbours that are far larger than the local slope
/// suggests. A step `Δ_i = amp[i+1] − amp[i]` is a jump when `|Δ_i|` exceeds 4× the larger of
/// the neighbouring steps (scaled by their ω spacing) and 2% of the larger of the two values.
pub fn find_jumps(omega: &[f64], amp: &[f64]) -> Vec<Jump> {
    check_inputs(omega, amp);
    let n = amp.len();
    let mut out = Vec::new();
    if n < 3 {
        return out;
    }
    let slope = |i: usize| -> Option<f64> {
        if i + 1 >= n || !amp[i].is_finite() || !amp[i + 1].is_finite() {
            None
        } else {
            Some(((amp[i + 1] - amp[i]) / (omega[i + 1] - omega[i])).abs())
        }
    };
    for i in 0..n - 1 {
        let Some(s) = slope(i) else {
            continue;
        };
        let left = if i > 0 { slope(i - 1) } else { None };
        let right = slope(i + 1);
        let local = match (left, right) {
            (Some(a), Some(b)) => a.max(b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => continue,
        };
        let big = (amp[i + 1] - amp[i]).abs() > 0.02 * amp[i].abs().max(amp[i + 1].abs());
        if big && s > 4.0 * local {
            out.push(Jump {
                index: i,
                omega_from: omega[i],
                omega_to: omega[i + 1],
                from: amp[i],
                to: amp[i + 1],
            });
        }
    }
    out
}

/// Vertex of the parabola through three points, clamped to their span.
fn parabola(x: [f64; 3], y: [f64; 3]) -> (f64, f64) {
    let h1 = x[1] - x[0];
    let h2 = x[2] - x[1];
    let d1 = (y[1] - y[0]) / h1;
    let d2 = (y[2] - y[1]) / h2;
    let c2 = (d2 - d1) / (h1 + h2);
    if c2 == 0.0 {
        return (x[1], y[1]);
    }
    let b = d1 + c2 * h1;
    let dx = (-b / (2.0 * c2)).clamp(-h1, h2);
    (x[1] + dx, y[1] + b * dx + c2 * dx * dx)
}

fn grid_extrema(omega: &[f64], amp: &[f64]) -> Vec<(ExtremumKind, usize)> {
    check_inputs(omega, amp);
    let n = amp.len();
    let jumps = find_jumps(omega, amp);
    let near_jump = |i: usize| jumps.iter().any(|j| i == j.index || i == j.index + 1);
    let mut out = Vec::new();
    for i in 1..n.saturating_sub(1) {
        let (a, b, c) = (amp[i - 1], amp[i], amp[i + 1]);
        if !(a.is_finite() && b.is_finite() && c.is_finite()) || near_jump(i) {
            continue;
        }
        // Plateaus: take the first point of a run of equal values.
        if b > a && b >= c {
            out.push((ExtremumKind::Max, i));
        } else if b < a && b <= c {
            out.push((ExtremumKind::Min, i));
        }
    }
    out
}

/// Local maxima and minima of `amp(ω)`, refined by the parabola through the three grid points
/// around each grid extremum. Extrema at a jump (see [`find_jumps`]) and at the ends of the
/// range are not reported.
pub fn find_extrema(omega: &[f64], amp: &[f64]) -> Vec<Extremum> {
    grid_extrema(omega, amp)
        .into_iter()
        .map(|(kind, i)| {
            let (w, v) = parabola(
                [omega[i - 1], omega[i], omega[i + 1]],
                [amp[i - 1], amp[i], amp[i + 1]],
            );
            Extremum {
                kind,
                index: i,
                omega: w,
                value: v,
            }
        })
        .collect()
}

/// Like [`find_extrema`], but each extremum is refined by golden-section search on
/// `[ω_{i−1}, ω_{i+1}]` using `refine(ω)` to evaluate the response at new frequencies, to an
/// abscissa tolerance `tol`.
pub fn find_extrema_refined(
    omega: &[f64],
    amp: &[f64],
    refine: &dyn Fn(f64) -> f64,
    tol: f64,
) -> Vec<Extremum> {
    grid_extrema(omega, amp)
        .into_iter()
        .map(|(kind, i)| {
            let sign = if kind == ExtremumKind::Max { -1.0 } else { 1.0 };
            let g = |w: f64| sign * refine(w);
            let (w, v) = golden_min(&g, omega[i - 1], omega[i + 1], tol);
            Extremum {
                kind,
                index: i,
                omega: w,
                value: sign * v,
            }
        })
        .collect()
}

/// Golden-section minimisation of `g` on `[a, b]` to abscissa tolerance `tol`.
pub fn golden_min(g: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> (f64, f64) {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let mut gc = g(c);
    let mut gd = g(d);
    while (b - a).abs() > tol {
        if gc < gd {
            b = d;
            d = c;
            gd = gc;
            c = b - r * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + r * (b - a);
            gd = g(d);
        }
    }
    if gc < gd { (c, gc) } else { (d, gd) }
}

/// Linear interpolation of a sorted curve at `x` (NaN outside or across NaN samples).
fn interp(curve: &[(f64, f64)], x: f64) -> f64 {
    let i = curve.partition_point(|p| p.0 < x);
    if i < curve.len() && curve[i].0 == x {
        return curve[i].1;
    }
    if i == 0 || i == curve.len() {
        return f64::NAN;
    }
    let (x0, y0) = curve[i - 1];
    let (x1, y1) = curve[i];
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

/// ω intervals where the up and down sweeps differ by more than `rel_tol` relative to the
/// larger of the two values, or where only one of them is finite (a NaN marks a point without
/// periodic response). Each curve is a list of `(ω, amp)` in any order; the down curve
/// is interpolated linearly onto the up curve's ω. An interval is reported as
/// `(first differing ω, last differing ω)` of a run of consecutive differing up-sweep points.
pub fn hysteresis_intervals(
    up: &[(f64, f64)],
    down: &[(f64, f64)],
    rel_tol: f64,
) -> Vec<(f64, f64)> {
    let mut u = up.to_vec();
    let mut d = down.to_vec();
    u.sort_by(|a, b| a.0.total_cmp(&b.0));
    d.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = Vec::new();
    let mut run: Option<(f64, f64)> = None;
    for &(w, a) in &u {
        let b = interp(&d, w);
        // A point where only one sweep has a periodic response (NaN in the other) differs too.
        let differs = match (a.is_finite(), b.is_finite()) {
            (true, true) => (a - b).abs() > rel_tol * a.abs().max(b.abs()),
            (true, false) | (false, true) => true,
            (false, false) => false,
        };
        match (&mut run, differs) {
            (Some(r), true) => r.1 = w,
            (None, true) => run = Some((w, w)),
            (Some(_), false) => out.push(run.take().unwrap()),
            (None, false) => {}
        }
    }
    if let Some(r) = run {
        out.push(r);
    }
    out
}
