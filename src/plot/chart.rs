//! The frame shared by every plot: backend choice, fonts, axes, grid and
//! legend. Each plot supplies a [`Body`] that draws its series.

use super::{Format, PlotError, PlotOptions};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// The font family every text element asks for.
pub(crate) const FONT: &str = "sans-serif";

/// Registers the embedded Noto Sans face as `sans-serif` (once).
pub(crate) fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let ok =
            plotters::style::register_font(FONT, FontStyle::Normal, ttf_noto_sans::REGULAR).is_ok();
        debug_assert!(ok, "the embedded font must parse");
    });
}

/// A y coordinate: linear or logarithmic over `f64`.
pub(crate) trait YCoord: Ranged<ValueType = f64> + ValueFormatter<f64> {}
impl<T: Ranged<ValueType = f64> + ValueFormatter<f64>> YCoord for T {}

/// The chart context a [`Body`] draws on.
pub(crate) type Ctx<'a, DB, Y> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>;

/// Draws a plot's series (and their legend entries) on the prepared axes.
pub(crate) trait Body {
    fn draw<'a, DB: DrawingBackend + 'a, Y: YCoord>(
        &self,
        chart: &mut Ctx<'a, DB, Y>,
        layout: &Layout,
        log_y: bool,
    ) -> Result<(), String>;
}

/// Sizes scaled to the image: fonts in pixels, line width, marker radius.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    scale: f64,
    /// Series line width (pixels).
    pub line_width: u32,
    /// Marker radius (pixels).
    pub marker: i32,
}

impl Layout {
    fn new(w: u32, h: u32) -> Layout {
        let scale = (f64::from(w) / 1200.0)
            .min(f64::from(h) / 800.0)
            .clamp(0.4, 4.0);
        Layout {
            scale,
            line_width: ((2.0 * scale).round() as u32).max(1),
            marker: ((5.0 * scale).round() as i32).max(2),
        }
    }
    /// A size in pixels for a nominal 1200×800 size `px`.
    pub fn px(&self, px: f64) -> i32 {
        (px * self.scale).round().max(1.0) as i32
    }
    fn font(&self, px: f64) -> f64 {
        (px * self.scale).max(8.0)
    }
}

/// The extent of some values along one axis.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Range1 {
    lo: f64,
    hi: f64,
}

impl Default for Range1 {
    fn default() -> Self {
        Range1 {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }
}

impl Range1 {
    /// Widens the range to hold `v` (non-finite values are ignored).
    pub fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }
    /// The range of the finite values in `v`.
    pub fn of(v: &[f64]) -> Range1 {
        let mut r = Range1::default();
        v.iter().for_each(|&x| r.add(x));
        r
    }
    /// The smallest and largest value seen.
    pub fn bounds(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }
    pub fn is_empty(&self) -> bool {
        self.lo > self.hi
    }
    /// The range widened by `frac` of its span at each end; a single value
    /// gets a span of its own.
    fn padded(&self, frac: f64) -> (f64, f64) {
        let (lo, hi) = (self.lo, self.hi);
        if hi > lo {
            let pad = (hi - lo) * frac;
            (lo - pad, hi + pad)
        } else {
            let half = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
            (lo - half, hi + half)
        }
    }
    /// The same for a logarithmic axis (the range must be positive).
    fn padded_log(&self, frac: f64) -> (f64, f64) {
        let (lo, hi) = (self.lo.log10(), self.hi.log10());
        let pad = if hi > lo { (hi - lo) * frac } else { 0.5 };
        (10f64.powf(lo - pad), 10f64.powf(hi + pad))
    }
}

/// One plot's frame: file, texts, data extent and options.
pub(crate) struct Chart<'a> {
    pub path: &'a Path,
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_range: Range1,
    pub y_range: Range1,
    pub opts: &'a PlotOptions,
    /// Leave a margin at the ends of the x axis (not for time axes).
    pub x_margin: bool,
    /// The data points (or a sample), to keep the legend off them.
    pub points: Vec<(f64, f64)>,
}

/// The corner of the plot (x over `x`, y over `y`) with the fewest of
/// `points` under a legend-sized box; upper right on ties.
fn legend_corner(
    points: &[(f64, f64)],
    x: (f64, f64),
    y: (f64, f64),
    log_y: bool,
) -> SeriesLabelPosition {
    let ty = |v: f64| {
        if log_y {
            v.max(f64::MIN_POSITIVE).log10()
        } else {
            v
        }
    };
    let (y0, y1) = (ty(y.0), ty(y.1));
    let (wx, wy) = (
        (x.1 - x.0).max(f64::MIN_POSITIVE),
        (y1 - y0).max(f64::MIN_POSITIVE),
    );
    let mut counts = [0usize; 4];
    for &(px, py) in points {
        let u = (px - x.0) / wx;
        let v = (ty(py) - y0) / wy;
        let (left, right, top, bottom) = (u < 0.45, u > 0.55, v > 0.62, v < 0.38);
        counts[0] += usize::from(right && top);
        counts[1] += usize::from(left && top);
        counts[2] += usize::from(right && bottom);
        counts[3] += usize::from(left && bottom);
    }
    let best = (0..4).min_by_key(|&k| (counts[k], k)).unwrap_or(0);
    match best {
        1 => SeriesLabelPosition::UpperLeft,
        2 => SeriesLabelPosition::LowerRight,
        3 => SeriesLabelPosition::LowerLeft,
        _ => SeriesLabelPosition::UpperRight,
    }
}

impl Chart<'_> {
    /// Draws the frame and `body` and writes the file.
    pub fn render<B: Body>(&self, body: &B) -> Result<(), PlotError> {
        let format = Format::from_path(self.path)?;
        if self.x_range.is_empty() || self.y_range.is_empty() {
            return Err(PlotError::Data(format!(
                "{}: no finite points to plot{}",
                self.path.display(),
                if self.opts.log_y {
                    " (a logarithmic y axis needs positive values)"
                } else {
                    ""
                }
            )));
        }
        if self.opts.width < 100 || self.opts.height < 100 {
            return Err(PlotError::Data(format!(
                "{}: a plot needs at least 100×100 pixels, not {}×{}",
                self.path.display(),
                self.opts.width,
                self.opts.height
            )));
        }
        register_fonts();
        let size = (self.opts.width, self.opts.height);
        let drawn = match format {
            Format::Png => self.draw_on(
                BitMapBackend::new(self.path, size).into_drawing_area(),
                body,
            ),
            Format::Svg => self.draw_on(SVGBackend::new(self.path, size).into_drawing_area(), body),
        };
        drawn.map_err(|msg| PlotError::Draw {
            path: self.path.to_path_buf(),
            msg,
        })
    }

    fn draw_on<DB: DrawingBackend, B: Body>(
        &self,
        root: DrawingArea<DB, Shift>,
        body: &B,
    ) -> Result<(), String> {
        let layout = Layout::new(self.opts.width, self.opts.height);
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut builder = ChartBuilder::on(&root);
        if !self.title.is_empty() {
            builder.caption(self.title, (FONT, layout.font(34.0)));
        }
        builder
            .margin(layout.px(24.0))
            .x_label_area_size(layout.px(80.0))
            .y_label_area_size(layout.px(100.0));
        let (x0, x1) = self.x_range.padded(if self.x_margin { 0.03 } else { 0.0 });
        if self.opts.log_y {
            let (y0, y1) = self.y_range.padded_log(0.05);
            let mut chart = builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(|e| e.to_string())?;
            let corner = legend_corner(&self.points, (x0, x1), (y0, y1), true);
            self.frame_and_body(&mut chart, body, &layout, (x0, x1), None, corner)?;
        } else {
            let (y0, y1) = self.y_range.padded(0.05);
            let mut chart = builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| e.to_string())?;
            let corner = legend_corner(&self.points, (x0, x1), (y0, y1), false);
            self.frame_and_body(&mut chart, body, &layout, (x0, x1), Some((y0, y1)), corner)?;
        }
        root.present().map_err(|e| e.to_string())
    }

    fn frame_and_body<'a, DB: DrawingBackend + 'a, Y: YCoord, B: Body>(
        &self,
        chart: &mut Ctx<'a, DB, Y>,
        body: &B,
        layout: &Layout,
        x: (f64, f64),
        y_linear: Option<(f64, f64)>,
        corner: SeriesLabelPosition,
    ) -> Result<(), String> {
        let x_fmt = tick_formatter(x.0, x.1);
        let y_fmt: Box<dyn Fn(&f64) -> String> = match y_linear {
            Some((lo, hi)) => tick_formatter(lo, hi),
            None => Box::new(|v: &f64| general(*v)),
        };
        let tick_font = (FONT, layout.font(20.0)).into_font().color(&BLACK);
        chart
            .configure_mesh()
            // Light lines between log-axis ticks crowd into bands.
            .y_max_light_lines(if y_linear.is_some() { 5 } else { 1 })
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .x_labels(10)
            .y_labels(10)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style(tick_font)
            .axis_desc_style((FONT, layout.font(26.0)))
            .bold_line_style(RGBColor(200, 200, 200).stroke_width(1))
            .light_line_style(RGBColor(235, 235, 235).stroke_width(1))
            .axis_style(BLACK.stroke_width(layout.px(1.5) as u32))
            .draw()
            .map_err(|e| e.to_string())?;
        body.draw(chart, layout, self.opts.log_y)?;
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(120, 120, 120))
            .label_font((FONT, layout.font(20.0)))
            .margin(layout.px(12.0))
            .legend_area_size(layout.px(40.0))
            .draw()
            .map_err(|e| e.to_string())
    }
}

/// Tick labels for a linear axis over `lo..hi`: fixed decimals suited to the
/// tick spacing (more where a tick needs them), or scientific notation for
/// very large or small magnitudes.
fn tick_formatter(lo: f64, hi: f64) -> Box<dyn Fn(&f64) -> String> {
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let step_exp = (span / 5.0).log10().floor() as i32;
    let mag = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let mag_exp = mag.log10().floor() as i32;
    // The fewest decimals from `dec` on that show `v` to 1e-6 of the span.
    let exact = move |v: f64, dec: usize, unit: f64| {
        (dec..dec + 3)
            .find(|&d| {
                let q = 10f64.powi(d as i32) / unit;
                ((v * q).round() / q - v).abs() <= span * 1e-6
            })
            .unwrap_or(dec + 3)
    };
    if mag_exp >= 5 || mag_exp <= -4 {
        let dec = (mag_exp - step_exp).clamp(0, 8) as usize;
        Box::new(move |v: &f64| {
            if v.abs() < span * 1e-9 {
                "0".to_string()
            } else {
                let unit = 10f64.powi(v.abs().log10().floor() as i32);
                let d = exact(*v, dec, unit);
                format!("{v:.d$e}")
            }
        })
    } else {
        let dec = (-step_exp).clamp(0, 10) as usize;
        Box::new(move |v: &f64| {
            let d = exact(*v, dec, 1.0);
            no_negative_zero(format!("{v:.d$}"))
        })
    }
}

/// A value with up to four significant digits (log-axis ticks).
fn general(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".to_string()
    } else if (1e-3..1e5).contains(&a) {
        let dec = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.dec$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.2e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}

fn no_negative_zero(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// Distinct colours for curves (Tableau 10).
pub(crate) fn palette(i: usize) -> RGBColor {
    const C: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels() {
        let f = tick_formatter(0.0, 1.0);
        assert_eq!(f(&0.2), "0.2");
        assert_eq!(f(&0.25), "0.25");
        assert_eq!(f(&-0.0000001), "0.0");
        let f = tick_formatter(0.0, 7.0);
        assert_eq!(f(&3.0), "3");
        let f = tick_formatter(0.0, 2e-6);
        assert_eq!(f(&1.2e-6), "1.2e-6");
        assert_eq!(f(&0.0), "0");
        assert_eq!(general(0.001), "0.001");
        assert_eq!(general(20.0), "20");
        assert_eq!(general(1e-6), "1e-6");
    }
}
