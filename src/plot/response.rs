//! Frequency-response plots: amplitude against drive frequency, with up and
//! down sweeps told apart and the jumps between branches marked.

use super::chart::{Body, Chart, Ctx, Layout, Range1, YCoord};
use super::{AMPLITUDE_LABEL, PlotError, PlotOptions};
use plotters::element::ComposedElement;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;

pub use crate::campaign::sweep::Direction;

/// One frequency-response curve: the points of one sweep, in sweep order.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseCurve {
    /// Legend text.
    pub label: String,
    /// Sweep direction, which sets colour and marker: up ▲ in cool colours, down ▼ in warm
    /// colours, `None` (not a sweep, or unknown) ● in greys.
    pub direction: Option<Direction>,
    /// Drive frequencies, in the unit of the chosen [`FreqAxis`].
    pub omega: Vec<f64>,
    /// Response amplitudes (V peak, or normalised), one per frequency.
    pub amplitude: Vec<f64>,
    /// Stability of each point, if known; unstable points are drawn hollow.
    pub stable: Option<Vec<bool>>,
    /// Points where the sweep found no periodic orbit (a quasi-periodic or
    /// chaotic response), if known; each stretch of them is shaded.
    pub non_periodic: Option<Vec<bool>>,
}

/// Legend text of the shading of stretches without a periodic orbit
/// (quasi-periodic or chaotic responses).
pub const NON_PERIODIC_LABEL: &str = "not periodic";

/// Opacity of the shading of non-periodic stretches.
pub(crate) const NON_PERIODIC_OPACITY: f64 = 0.15;

/// The x extents of the stretches of consecutive flagged points of a
/// sweep (`x` in sweep order, up or down): each from halfway to the point
/// before the stretch to halfway to the point after it (half the
/// neighbouring spacing at an end of the sweep), low end first.
pub fn non_periodic_spans(x: &[f64], flagged: &[bool]) -> Vec<(f64, f64)> {
    let n = x.len().min(flagged.len());
    let mut spans = Vec::new();
    let mut i = 0;
    while i < n {
        if !flagged[i] || !x[i].is_finite() {
            i += 1;
            continue;
        }
        let mut j = i;
        while j + 1 < n && flagged[j + 1] && x[j + 1].is_finite() {
            j += 1;
        }
        let half = |a: usize, b: usize| 0.5 * (x[b] - x[a]);
        let before = if i > 0 && x[i - 1].is_finite() {
            half(i, i - 1)
        } else if i + 1 < n && x[i + 1].is_finite() {
            -half(i, i + 1)
        } else {
            0.0
        };
        let after = if j + 1 < n && x[j + 1].is_finite() {
            half(j, j + 1)
        } else if j > 0 && x[j - 1].is_finite() {
            -half(j, j - 1)
        } else {
            0.0
        };
        let (a, b) = (x[i] + before, x[j] + after);
        spans.push((a.min(b), a.max(b)));
        i = j + 1;
    }
    spans
}

/// Shades `spans` (x extents) over the whole height of the chart in `color`.
pub(crate) fn draw_spans<'a, DB: DrawingBackend + 'a, Y: YCoord>(
    chart: &mut Ctx<'a, DB, Y>,
    spans: &[(f64, f64)],
    color: RGBColor,
) -> Result<(), String> {
    let y = chart.y_range();
    chart
        .draw_series(spans.iter().map(|&(a, b)| {
            Rectangle::new(
                [(a, y.start), (b, y.end)],
                color.mix(NON_PERIODIC_OPACITY).filled(),
            )
        }))
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// The legend entry `label` of the shading in `color` (a shaded square).
pub(crate) fn legend_spans<'a, DB: DrawingBackend + 'a, Y: YCoord>(
    chart: &mut Ctx<'a, DB, Y>,
    r: i32,
    label: &str,
    color: RGBColor,
) -> Result<(), String> {
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
        .map_err(|e| e.to_string())?
        .label(label)
        .legend(move |(x, y)| {
            Rectangle::new(
                [(x - 2 * r, y - 2 * r), (x + 2 * r, y + 2 * r)],
                color.mix(2.0 * NON_PERIODIC_OPACITY).filled(),
            )
        });
    Ok(())
}

/// What the frequency axis holds (sets its label).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreqAxis {
    /// Angular frequency ω in rad/s.
    Omega,
    /// Normalised angular frequency ω·RC (dimensionless).
    OmegaRc,
    /// Frequency f in Hz.
    Hz,
}

impl FreqAxis {
    /// The axis label: "ω (rad/s)", "ω·RC (dimensionless)" or "f (Hz)".
    pub fn label(self) -> &'static str {
        match self {
            FreqAxis::Omega => "ω (rad/s)",
            FreqAxis::OmegaRc => "ω·RC (dimensionless)",
            FreqAxis::Hz => "f (Hz)",
        }
    }
}

/// Finds the jumps of a sweep: returns each `i` such that the step from
/// `amplitude[i]` to `amplitude[i + 1]` is much larger than the steps around
/// it (over 5× their median) and over 10 % of the curve's whole span.
pub fn find_jumps(amplitude: &[f64]) -> Vec<usize> {
    let n = amplitude.len();
    if n < 3 {
        return Vec::new();
    }
    let mut r = Range1::default();
    amplitude.iter().for_each(|&a| r.add(a));
    if r.is_empty() {
        return Vec::new();
    }
    let (lo, hi) = r.bounds();
    let span = hi - lo;
    if span <= 0.0 {
        return Vec::new();
    }
    let d: Vec<f64> = amplitude.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    let mut jumps = Vec::new();
    const HALF_WINDOW: usize = 4;
    for i in 0..d.len() {
        if !d[i].is_finite() || d[i] <= 0.1 * span {
            continue;
        }
        let mut near: Vec<f64> = (i.saturating_sub(HALF_WINDOW)
            ..(i + HALF_WINDOW + 1).min(d.len()))
            .filter(|&j| j != i && d[j].is_finite())
            .map(|j| d[j])
            .collect();
        near.sort_by(f64::total_cmp);
        let median = if near.is_empty() {
            0.0
        } else if near.len() % 2 == 1 {
            near[near.len() / 2]
        } else {
            0.5 * (near[near.len() / 2 - 1] + near[near.len() / 2])
        };
        if d[i] > 5.0 * median {
            jumps.push(i);
        }
    }
    jumps
}

/// Plots frequency responses: each curve's points joined by lines in sweep
/// order, the line broken at jumps (see [`find_jumps`]) and each jump drawn
/// as a dashed vertical arrow; up sweeps ▲ in blue/green, down sweeps ▼ in
/// red/orange, unstable points hollow, stretches without a periodic orbit
/// shaded in the curve's colour (see [`non_periodic_spans`]).
///
/// `y_label` defaults to [`AMPLITUDE_LABEL`]; with `opts.log_y` amplitudes
/// ≤ 0 are left out.
pub fn frequency_response(
    path: &Path,
    title: &str,
    curves: &[ResponseCurve],
    x_axis: FreqAxis,
    y_label: Option<&str>,
    opts: &PlotOptions,
) -> Result<(), PlotError> {
    if curves.is_empty() {
        return Err(PlotError::Data(format!(
            "{}: no curves to plot",
            path.display()
        )));
    }
    let mut xr = Range1::default();
    let mut yr = Range1::default();
    let mut points = Vec::new();
    for c in curves {
        if c.omega.len() != c.amplitude.len() {
            return Err(PlotError::Data(format!(
                "curve '{}' has {} frequencies and {} amplitudes",
                c.label,
                c.omega.len(),
                c.amplitude.len()
            )));
        }
        if let Some(s) = &c.stable
            && s.len() != c.omega.len()
        {
            return Err(PlotError::Data(format!(
                "curve '{}' has {} stability flags for {} points",
                c.label,
                s.len(),
                c.omega.len()
            )));
        }
        if let Some(s) = &c.non_periodic
            && s.len() != c.omega.len()
        {
            return Err(PlotError::Data(format!(
                "curve '{}' has {} periodicity flags for {} points",
                c.label,
                s.len(),
                c.omega.len()
            )));
        }
        for (&x, &y) in c.omega.iter().zip(&c.amplitude) {
            if x.is_finite() && y.is_finite() && (!opts.log_y || y > 0.0) {
                xr.add(x);
                yr.add(y);
                points.push((x, y));
            }
        }
    }
    Chart {
        path,
        title,
        x_label: x_axis.label(),
        y_label: y_label.unwrap_or(AMPLITUDE_LABEL),
        x_range: xr,
        y_range: yr,
        opts,
        x_margin: true,
        points,
    }
    .render(&ResponseBody { curves })
}

struct ResponseBody<'a> {
    curves: &'a [ResponseCurve],
}

/// The index of a direction among the colour families.
fn direction_slot(dir: Option<Direction>) -> usize {
    match dir {
        Some(Direction::Up) => 0,
        Some(Direction::Down) => 1,
        None => 2,
    }
}

/// The colour of the `k`-th curve of a direction.
fn colour(dir: Option<Direction>, k: usize) -> RGBColor {
    const UP: [RGBColor; 4] = [
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(23, 190, 207),
        RGBColor(148, 103, 189),
    ];
    const DOWN: [RGBColor; 4] = [
        RGBColor(214, 39, 40),
        RGBColor(255, 127, 14),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
    ];
    const NONE: [RGBColor; 3] = [
        RGBColor(40, 40, 40),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
    ];
    match dir {
        Some(Direction::Up) => UP[k % UP.len()],
        Some(Direction::Down) => DOWN[k % DOWN.len()],
        None => NONE[k % NONE.len()],
    }
}

/// The outline of a marker of radius `r` pixels, centred on (0, 0).
fn marker_outline(dir: Option<Direction>, r: i32) -> Vec<(i32, i32)> {
    let rf = f64::from(r);
    let pts = |angles: &[f64], scale: f64| -> Vec<(i32, i32)> {
        angles
            .iter()
            .map(|a| {
                let t = a.to_radians();
                (
                    (scale * rf * t.cos()).round() as i32,
                    (-scale * rf * t.sin()).round() as i32,
                )
            })
            .collect()
    };
    match dir {
        Some(Direction::Up) => pts(&[90.0, 210.0, 330.0], 1.3),
        Some(Direction::Down) => pts(&[270.0, 30.0, 150.0], 1.3),
        None => {
            let a: Vec<f64> = (0..16).map(|k| f64::from(k) * 22.5).collect();
            pts(&a, 1.0)
        }
    }
}

type Marker<C, DB> = ComposedElement<C, DB, Polygon<(i32, i32)>, PathElement<(i32, i32)>>;

/// A marker at `at`: filled with `color`, or hollow (white inside).
fn marker<C, DB: DrawingBackend>(
    at: C,
    dir: Option<Direction>,
    r: i32,
    color: RGBColor,
    filled: bool,
    w: u32,
) -> Marker<C, DB> {
    let outline = marker_outline(dir, r);
    let mut closed = outline.clone();
    closed.push(outline[0]);
    let fill = if filled { color } else { WHITE };
    EmptyElement::at(at)
        + Polygon::new(outline, fill.filled())
        + PathElement::new(closed, color.stroke_width(w))
}

impl Body for ResponseBody<'_> {
    fn draw<'a, DB: DrawingBackend + 'a, Y: YCoord>(
        &self,
        chart: &mut Ctx<'a, DB, Y>,
        layout: &Layout,
        log_y: bool,
    ) -> Result<(), String> {
        let w = layout.line_width;
        let r = layout.marker;
        let mut counts = [0usize; 3];
        let mut any_jump = false;
        let mut any_unstable = false;
        let ok = |x: f64, y: f64| x.is_finite() && y.is_finite() && (!log_y || y > 0.0);
        // The shading first, under every curve: one band per stretch of a
        // sweep (the curves of one sweep share its points), in the colour of
        // the sweep's first curve.
        let mut shaded: [Vec<(f64, f64)>; 3] = Default::default();
        for c in self.curves {
            if let Some(flags) = &c.non_periodic {
                let slot = direction_slot(c.direction);
                for span in non_periodic_spans(&c.omega, flags) {
                    if !shaded[slot].contains(&span) {
                        shaded[slot].push(span);
                    }
                }
            }
        }
        let dirs = [Some(Direction::Up), Some(Direction::Down), None];
        for (spans, dir) in shaded.iter().zip(dirs) {
            draw_spans(chart, spans, colour(dir, 0))?;
        }
        for c in self.curves {
            let slot = direction_slot(c.direction);
            let color = colour(c.direction, counts[slot]);
            counts[slot] += 1;
            let jumps = find_jumps(&c.amplitude);
            // Lines between consecutive drawable points, broken at jumps.
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for (i, (&x, &y)) in c.omega.iter().zip(&c.amplitude).enumerate() {
                if ok(x, y) {
                    runs.last_mut().expect("non-empty").push((x, y));
                } else if !runs.last().expect("non-empty").is_empty() {
                    runs.push(Vec::new());
                }
                if jumps.contains(&i) && !runs.last().expect("non-empty").is_empty() {
                    runs.push(Vec::new());
                }
            }
            for run in runs.iter().filter(|r| r.len() > 1) {
                chart
                    .draw_series(LineSeries::new(run.iter().copied(), color.stroke_width(w)))
                    .map_err(|e| e.to_string())?;
            }
            // Jumps: dashed vertical arrows at the mid frequency.
            let arrow = layout.px(16.0);
            let head = layout.px(9.0);
            for &i in &jumps {
                let (x0, x1) = (c.omega[i], c.omega[i + 1]);
                let (y0, y1) = (c.amplitude[i], c.amplitude[i + 1]);
                if !(ok(x0, y0) && ok(x1, y1)) {
                    continue;
                }
                any_jump = true;
                let xm = 0.5 * (x0 + x1);
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(xm, y0), (xm, y1)],
                        layout.px(8.0),
                        layout.px(6.0),
                        color.stroke_width(w),
                    ))
                    .map_err(|e| e.to_string())?;
                // An open arrowhead (chevron) whose tip is the landing point.
                let s = if y1 < y0 { -1 } else { 1 };
                let chevron = vec![(-head, s * arrow), (0, 0), (head, s * arrow)];
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((xm, y1))
                            + PathElement::new(chevron, color.stroke_width(w + 1)),
                    ))
                    .map_err(|e| e.to_string())?;
            }
            // Markers, hollow where unstable.
            let stable = |i: usize| c.stable.as_ref().is_none_or(|s| s[i]);
            any_unstable |= (0..c.omega.len()).any(|i| !stable(i));
            let dir = c.direction;
            chart
                .draw_series(
                    c.omega
                        .iter()
                        .zip(&c.amplitude)
                        .enumerate()
                        .filter(|(_, (x, y))| ok(**x, **y))
                        .map(|(i, (&x, &y))| marker((x, y), dir, r, color, stable(i), w)),
                )
                .map_err(|e| e.to_string())?
                .label(c.label.as_str())
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(-3 * r, 0), (3 * r, 0)], color.stroke_width(w))
                        + marker((0, 0), dir, r, color, true, w)
                });
        }
        let grey = RGBColor(90, 90, 90);
        if any_unstable {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(|e| e.to_string())?
                .label("unstable (hollow)")
                .legend(move |(x, y)| marker((x, y), None, r, grey, false, w));
        }
        for (spans, dir) in shaded.iter().zip(dirs) {
            if !spans.is_empty() {
                let label = match dir {
                    Some(Direction::Up) => format!("{NON_PERIODIC_LABEL}, up sweep"),
                    Some(Direction::Down) => format!("{NON_PERIODIC_LABEL}, down sweep"),
                    None => NON_PERIODIC_LABEL.to_string(),
                };
                legend_spans(chart, r, &label, colour(dir, 0))?;
            }
        }
        if any_jump {
            let (dash, gap) = (layout.px(5.0), layout.px(4.0));
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(|e| e.to_string())?
                .label("jump")
                .legend(move |(x, y)| {
                    DashedPathElement::new(
                        vec![(x, y - 3 * r), (x, y + 3 * r)],
                        dash,
                        gap,
                        grey.stroke_width(w),
                    )
                });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jumps_are_found_and_smooth_peaks_are_not() {
        // A Duffing-like up sweep: rising branch, then a drop to the low branch.
        let mut a: Vec<f64> = (0..20).map(|i| 0.2 + 0.05 * f64::from(i)).collect();
        a.extend((0..10).map(|i| 0.3 - 0.01 * f64::from(i)));
        assert_eq!(find_jumps(&a), vec![19]);
        // A smooth resonance peak has no jump.
        let peak: Vec<f64> = (0..60)
            .map(|i| {
                let w = 0.5 + f64::from(i) * 0.02;
                1.0 / ((1.0 - w * w).powi(2) + 0.04 * w * w).sqrt()
            })
            .collect();
        assert!(find_jumps(&peak).is_empty(), "{:?}", find_jumps(&peak));
        assert!(find_jumps(&[1.0, 1.0, 1.0, 1.0]).is_empty());
    }

    #[test]
    fn non_periodic_stretches_span_halfway_to_their_neighbours() {
        // An up sweep on a grid of 0.1 with points 3..=5 flagged, and the
        // last point alone.
        let x: Vec<f64> = (0..10).map(|k| 1.0 + 0.1 * f64::from(k)).collect();
        let mut f = vec![false; 10];
        f[3..=5].iter_mut().for_each(|v| *v = true);
        f[9] = true;
        let spans = non_periodic_spans(&x, &f);
        assert_eq!(spans.len(), 2);
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
        assert!(close(spans[0], (1.25, 1.55)), "{spans:?}");
        assert!(close(spans[1], (1.85, 1.95)), "{spans:?}");
        // The same points in down-sweep order give the same spans.
        let xr: Vec<f64> = x.iter().rev().copied().collect();
        let fr: Vec<bool> = f.iter().rev().copied().collect();
        let mut down = non_periodic_spans(&xr, &fr);
        down.reverse();
        assert!(
            close(down[0], spans[0]) && close(down[1], spans[1]),
            "{down:?}"
        );
        assert!(non_periodic_spans(&x, &[false; 10]).is_empty());
    }
}
