//! Histograms of Monte Carlo results, with the mean and ±σ marked.

use super::chart::{Body, Chart, Ctx, Layout, Range1, YCoord};
use super::{PlotError, PlotOptions};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;

/// Counts of `values` in `bins` equal bins over their range; returns the bin
/// edges (`bins + 1` values, in the values' unit) and the counts. Non-finite
/// values are left out.
pub fn bin_counts(values: &[f64], bins: usize) -> (Vec<f64>, Vec<usize>) {
    let bins = bins.max(1);
    let mut r = Range1::default();
    values.iter().for_each(|&v| r.add(v));
    if r.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let (mut lo, mut hi) = r.bounds();
    if hi <= lo {
        let half = if lo == 0.0 { 0.5 } else { lo.abs() * 0.01 };
        lo -= half;
        hi += half;
    }
    let width = (hi - lo) / bins as f64;
    let edges: Vec<f64> = (0..=bins).map(|k| lo + width * k as f64).collect();
    let mut counts = vec![0usize; bins];
    for &v in values.iter().filter(|v| v.is_finite()) {
        let k = (((v - lo) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    (edges, counts)
}

/// Plots a histogram of `values` in `bins` equal bins, with a solid line at
/// the mean and dashed lines at mean ± σ (sample standard deviation); the
/// legend gives both. The y axis counts values per bin.
pub fn histogram(
    path: &Path,
    title: &str,
    values: &[f64],
    bins: usize,
    x_label: &str,
    opts: &PlotOptions,
) -> Result<(), PlotError> {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return Err(PlotError::Data(format!(
            "{}: no finite values for a histogram",
            path.display()
        )));
    }
    if bins == 0 {
        return Err(PlotError::Data(format!(
            "{}: a histogram needs at least one bin",
            path.display()
        )));
    }
    let n = finite.len() as f64;
    let mean = finite.iter().sum::<f64>() / n;
    let sigma = if finite.len() > 1 {
        (finite.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    let (edges, counts) = bin_counts(&finite, bins);
    let mut xr = Range1::default();
    xr.add(edges[0]);
    xr.add(edges[edges.len() - 1]);
    xr.add(mean - sigma);
    xr.add(mean + sigma);
    let mut yr = Range1::default();
    let top = *counts.iter().max().unwrap_or(&1) as f64;
    if opts.log_y {
        yr.add(0.8);
    } else {
        yr.add(0.0);
    }
    yr.add(top * 1.1);
    // Points over the bars, for placing the legend.
    let points = counts
        .iter()
        .enumerate()
        .filter(|(_, c)| **c > 0)
        .flat_map(|(k, &c)| {
            let c = c as f64;
            let (a, b) = (edges[k], edges[k + 1]);
            [
                (a, c),
                (b, c),
                (a, c / 2.0),
                (b, c / 2.0),
                (a, 0.0),
                (b, 0.0),
            ]
        })
        .collect();
    Chart {
        path,
        title,
        x_label,
        y_label: "count",
        x_range: xr,
        y_range: yr,
        opts,
        x_margin: true,
        points,
    }
    .render(&HistBody {
        edges,
        counts,
        mean,
        sigma,
        top: top * 1.1,
    })
}

struct HistBody {
    edges: Vec<f64>,
    counts: Vec<usize>,
    mean: f64,
    sigma: f64,
    top: f64,
}

impl Body for HistBody {
    fn draw<'a, DB: DrawingBackend + 'a, Y: YCoord>(
        &self,
        chart: &mut Ctx<'a, DB, Y>,
        layout: &Layout,
        log_y: bool,
    ) -> Result<(), String> {
        let fill = RGBColor(31, 119, 180);
        let base = if log_y { 0.8 } else { 0.0 };
        chart
            .draw_series(
                self.counts
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| **c > 0)
                    .map(|(k, &c)| {
                        Rectangle::new(
                            [(self.edges[k], base), (self.edges[k + 1], c as f64)],
                            fill.mix(0.6).filled(),
                        )
                    }),
            )
            .map_err(|e| e.to_string())?
            .label(format!("{} values", self.counts.iter().sum::<usize>()))
            .legend(move |(x, y)| {
                Rectangle::new([(x - 10, y - 6), (x + 10, y + 6)], fill.mix(0.6).filled())
            });
        chart
            .draw_series(
                self.counts
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| **c > 0)
                    .map(|(k, &c)| {
                        Rectangle::new(
                            [(self.edges[k], base), (self.edges[k + 1], c as f64)],
                            fill.stroke_width(1),
                        )
                    }),
            )
            .map_err(|e| e.to_string())?;
        let w = layout.line_width;
        let red = RGBColor(214, 39, 40);
        let (m, s, top) = (self.mean, self.sigma, self.top);
        chart
            .draw_series(LineSeries::new(
                vec![(m, base), (m, top)],
                red.stroke_width(w + 1),
            ))
            .map_err(|e| e.to_string())?
            .label(format!("mean = {}", short(m)))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x - 12, y), (x + 12, y)], red.stroke_width(w + 1))
            });
        let orange = RGBColor(255, 127, 14);
        let (dash, gap) = (layout.px(10.0), layout.px(6.0));
        for (k, x) in [m - s, m + s].into_iter().enumerate() {
            let ann = chart
                .draw_series(DashedLineSeries::new(
                    vec![(x, base), (x, top)],
                    dash,
                    gap,
                    orange.stroke_width(w),
                ))
                .map_err(|e| e.to_string())?;
            if k == 0 {
                let (d, g) = (layout.px(5.0), layout.px(4.0));
                ann.label(format!("mean ± σ (σ = {})", short(s)))
                    .legend(move |(x, y)| {
                        DashedPathElement::new(
                            vec![(x - 12, y), (x + 12, y)],
                            d,
                            g,
                            orange.stroke_width(w),
                        )
                    });
            }
        }
        Ok(())
    }
}

/// Four significant digits.
fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let dec = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.dec$}")
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_hold_every_value() {
        let v = [0.0, 0.1, 0.5, 0.9, 1.0, f64::NAN];
        let (edges, counts) = bin_counts(&v, 2);
        assert_eq!(edges, vec![0.0, 0.5, 1.0]);
        assert_eq!(counts, vec![2, 3]);
        let (edges, counts) = bin_counts(&[2.0, 2.0], 4);
        assert_eq!(edges.len(), 5);
        assert_eq!(counts.iter().sum::<usize>(), 2);
    }
}
