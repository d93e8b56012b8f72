//! Plots of simulation results, written as PNG or SVG (chosen by the file
//! extension).
//!
//! - [`waveforms`]: node voltages (or other vectors) against time;
//! - [`frequency_response`]: amplitude against drive frequency, up and down
//!   sweeps told apart, jumps marked, unstable points hollow;
//! - [`overlay`]: two or more labelled curves (circuit against ODE);
//! - [`histogram`]: Monte Carlo spreads with the mean and ±σ marked;
//! - [`bode`]: magnitude (dB) and phase of an `.ac` against log frequency.
//!
//! Text is drawn with an embedded Noto Sans face, so PNGs need no system
//! fonts; SVGs name the `sans-serif` family and leave the glyphs to the viewer.
//! [`table`] reads the CSV files that `resona` writes and turns them into
//! these plots.

pub mod bode;
mod chart;
mod envelope;
mod histogram;
mod response;
pub mod table;

use std::path::{Path, PathBuf};

pub use bode::{BodeCurve, bode, bode_curves};
pub use envelope::min_max_envelope;
pub use histogram::{bin_counts, histogram};
pub use response::{
    Direction, FreqAxis, NON_PERIODIC_LABEL, ResponseCurve, find_jumps, frequency_response,
    non_periodic_spans,
};

use chart::{Body, Chart, Layout, Range1, palette};
use plotters::prelude::*;

/// Default x label of waveform plots.
pub const TIME_LABEL: &str = "time (s)";
/// Default y label of waveform plots.
pub const VOLTAGE_LABEL: &str = "voltage (V)";
/// y label for circuit frequency responses (peak amplitude of a probe).
pub const AMPLITUDE_LABEL: &str = "amplitude (V, peak)";
/// y label for normalised ODE frequency responses.
pub const Q_LABEL: &str = "Q = A/f";

/// Errors of the plotting layer.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The output name ends in neither `.png` nor `.svg`.
    #[error("{0}: unknown plot format (the file name must end in .png or .svg)")]
    UnknownFormat(PathBuf),
    /// The data cannot be plotted (empty, mismatched lengths, missing column…).
    #[error("{0}")]
    Data(String),
    /// Drawing or writing the file failed.
    #[error("{path}: cannot draw the plot: {msg}")]
    Draw {
        /// The plot file being written.
        path: PathBuf,
        /// What the drawing backend reported.
        msg: String,
    },
    /// Reading an input file failed.
    #[error("{path}: {msg}")]
    Read {
        /// The input file.
        path: PathBuf,
        /// Why it could not be read.
        msg: String,
    },
}

/// Image size and axis options shared by every plot.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Width in pixels (PNG) or user units (SVG).
    pub width: u32,
    /// Height in pixels (PNG) or user units (SVG).
    pub height: u32,
    /// Logarithmic y axis; values ≤ 0 are left out.
    pub log_y: bool,
}

impl Default for PlotOptions {
    /// 1200×800, linear axes.
    fn default() -> Self {
        PlotOptions {
            width: 1200,
            height: 800,
            log_y: false,
        }
    }
}

/// The output format, from a file name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Portable Network Graphics (bitmap, embedded font).
    Png,
    /// Scalable Vector Graphics (text left to the viewer's fonts).
    Svg,
}

impl Format {
    /// The format named by `path`'s extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Format, PlotError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(PlotError::UnknownFormat(path.to_path_buf())),
        }
    }
}

/// How an [`OverlayCurve`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveStyle {
    /// A solid line through the points.
    Line,
    /// A marker at each point, no line.
    Markers,
    /// Markers joined by a thin line.
    LineMarkers,
}

/// One labelled curve of an [`overlay`].
#[derive(Debug, Clone, PartialEq)]
pub struct OverlayCurve {
    /// Legend text.
    pub label: String,
    /// Abscissae, in the x axis's unit.
    pub x: Vec<f64>,
    /// Ordinates, in the y axis's unit (same length as `x`).
    pub y: Vec<f64>,
    /// Line or markers.
    pub style: CurveStyle,
    /// Points without a periodic orbit (frequency responses), if known: each
    /// stretch of them is shaded (see [`non_periodic_spans`]).
    pub non_periodic: Option<Vec<bool>>,
}

/// Plots `series` (label, values) against `x` (seconds by default).
///
/// Labels default to [`TIME_LABEL`] and [`VOLTAGE_LABEL`]. Every series must
/// have `x.len()` values; non-finite values are skipped. A series with more
/// points than two per pixel column is drawn as its min/max envelope
/// ([`min_max_envelope`]).
pub fn waveforms(
    path: &Path,
    title: &str,
    x: &[f64],
    series: &[(&str, &[f64])],
    x_label: Option<&str>,
    y_label: Option<&str>,
    opts: &PlotOptions,
) -> Result<(), PlotError> {
    if series.is_empty() {
        return Err(PlotError::Data(format!(
            "{}: no series to plot",
            path.display()
        )));
    }
    let curves = series
        .iter()
        .map(|(label, y)| {
            if y.len() != x.len() {
                return Err(PlotError::Data(format!(
                    "series '{label}' has {} values for {} time points",
                    y.len(),
                    x.len()
                )));
            }
            Ok(OverlayCurve {
                label: (*label).to_string(),
                x: x.to_vec(),
                y: y.to_vec(),
                style: CurveStyle::Line,
                non_periodic: None,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    overlay(
        path,
        title,
        &curves,
        Some(x_label.unwrap_or(TIME_LABEL)),
        Some(y_label.unwrap_or(VOLTAGE_LABEL)),
        opts,
    )
}

/// Plots two or more labelled curves on shared axes, e.g. the circuit as a
/// line and the ODE as markers.
///
/// Labels default to [`TIME_LABEL`] and [`VOLTAGE_LABEL`]. Lines through more
/// points than two per pixel column are drawn as their min/max envelope
/// ([`min_max_envelope`]); non-periodic stretches are shaded.
pub fn overlay(
    path: &Path,
    title: &str,
    curves: &[OverlayCurve],
    x_label: Option<&str>,
    y_label: Option<&str>,
    opts: &PlotOptions,
) -> Result<(), PlotError> {
    if curves.is_empty() {
        return Err(PlotError::Data(format!(
            "{}: no curves to plot",
            path.display()
        )));
    }
    for c in curves {
        if c.x.len() != c.y.len() {
            return Err(PlotError::Data(format!(
                "curve '{}' has {} x values and {} y values",
                c.label,
                c.x.len(),
                c.y.len()
            )));
        }
    }
    let mut xr = Range1::default();
    let mut yr = Range1::default();
    let mut points = Vec::new();
    for c in curves {
        for (&x, &y) in c.x.iter().zip(&c.y) {
            if x.is_finite() && y.is_finite() && (!opts.log_y || y > 0.0) {
                xr.add(x);
                yr.add(y);
                points.push((x, y));
            }
        }
    }
    let chart = Chart {
        path,
        title,
        x_label: x_label.unwrap_or(TIME_LABEL),
        y_label: y_label.unwrap_or(VOLTAGE_LABEL),
        x_range: xr,
        y_range: yr,
        opts,
        x_margin: false,
        points,
    };
    chart.render(&OverlayBody { curves })
}

struct OverlayBody<'a> {
    curves: &'a [OverlayCurve],
}

impl Body for OverlayBody<'_> {
    fn draw<'a, DB: DrawingBackend + 'a, Y: chart::YCoord>(
        &self,
        chart: &mut chart::Ctx<'a, DB, Y>,
        layout: &Layout,
        log_y: bool,
    ) -> Result<(), String> {
        let w = layout.line_width;
        let r = layout.marker;
        // Shading under the curves, each stretch once (curves of one sweep
        // share it), in the colour of the first curve that has it.
        let mut shaded: Vec<(f64, f64)> = Vec::new();
        for (i, c) in self.curves.iter().enumerate() {
            if let Some(flags) = &c.non_periodic {
                let spans: Vec<(f64, f64)> = non_periodic_spans(&c.x, flags)
                    .into_iter()
                    .filter(|s| !shaded.contains(s))
                    .collect();
                response::draw_spans(chart, &spans, palette(i))?;
                shaded.extend(spans);
            }
        }
        // Dense lines are drawn through their envelope over the pixel columns.
        let columns = chart.plotting_area().dim_in_pixel().0 as usize;
        let x_range = chart.x_range();
        for (i, c) in self.curves.iter().enumerate() {
            let color = palette(i);
            let ok = |y: f64| y.is_finite() && (!log_y || y > 0.0);
            // Break the line at points that cannot be drawn.
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for (&x, &y) in c.x.iter().zip(&c.y) {
                if x.is_finite() && ok(y) {
                    runs.last_mut().expect("non-empty").push((x, y));
                } else if !runs.last().expect("non-empty").is_empty() {
                    runs.push(Vec::new());
                }
            }
            let line = matches!(c.style, CurveStyle::Line | CurveStyle::LineMarkers);
            let markers = matches!(c.style, CurveStyle::Markers | CurveStyle::LineMarkers);
            let line_w = if c.style == CurveStyle::LineMarkers {
                (w / 2).max(1)
            } else {
                w
            };
            let mut labelled = false;
            if line {
                for run in &runs {
                    let (xs, ys): (Vec<f64>, Vec<f64>) = run.iter().copied().unzip();
                    let drawn = min_max_envelope(&xs, &ys, (x_range.start, x_range.end), columns);
                    let ann = chart
                        .draw_series(LineSeries::new(drawn, color.stroke_width(line_w)))
                        .map_err(|e| e.to_string())?;
                    if !labelled {
                        labelled = true;
                        let style = color.stroke_width(w);
                        ann.label(c.label.as_str()).legend(move |(x, y)| {
                            let dot = if markers { r } else { 0 };
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(-r * 2, 0), (r * 2, 0)], style)
                                + Circle::new((0, 0), dot, color.stroke_width(w))
                        });
                    }
                }
            }
            if markers {
                let ann = chart
                    .draw_series(
                        runs.iter()
                            .flatten()
                            .map(|&p| Circle::new(p, r, color.stroke_width(w))),
                    )
                    .map_err(|e| e.to_string())?;
                if !labelled {
                    ann.label(c.label.as_str())
                        .legend(move |(x, y)| Circle::new((x, y), r, color.stroke_width(w)));
                }
            }
        }
        if !shaded.is_empty() {
            response::legend_spans(chart, r, NON_PERIODIC_LABEL, RGBColor(90, 90, 90))?;
        }
        Ok(())
    }
}
