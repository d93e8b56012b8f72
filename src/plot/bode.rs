//! Bode plots of an `.ac` CSV (`frequency,vm(out),vp(out),…`): magnitude in dB (above) and
//! phase in degrees (below) against frequency in Hz on a logarithmic axis.
//!
//! The columns of one vector are grouped by its name (`vm(out)`, `vdb(out)`, `vp(out)`,
//! `vr(out)`, `vi(out)` are all `v(out)`; `mag(i(v1))` and `ip(v1)` are `i(v1)`): the
//! magnitude comes from its dB column, else its magnitude column, else its real and
//! imaginary parts; the phase (radians in the CSV) from its phase column, else the parts.

use super::PlotError;
use super::chart::{FONT, palette, register_fonts};
use super::table::Table;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One vector of a Bode plot.
#[derive(Clone, Debug, PartialEq)]
pub struct BodeCurve {
    /// Its name, e.g. `v(out)`.
    pub label: String,
    /// Magnitude at each frequency, dB (20·log10 |z|).
    pub db: Vec<f64>,
    /// Phase at each frequency, degrees (NaN where the CSV has none).
    pub phase_deg: Vec<f64>,
}

/// What a column of an `.ac` CSV is: the vector it belongs to and which part.
fn split_column(name: &str) -> Option<(String, char)> {
    let l = name.trim().to_ascii_lowercase();
    let (head, rest) = l.split_once('(')?;
    let inner = rest.strip_suffix(')')?;
    let part = match head {
        "vm" | "im" | "mag" => 'm',
        "vp" | "ip" | "ph" => 'p',
        "vdb" | "idb" | "db" => 'd',
        "vr" | "ir" | "real" => 'r',
        "vi" | "ii" | "imag" => 'i',
        _ => return None,
    };
    let vector = match head {
        "mag" | "ph" | "db" | "real" | "imag" => inner.to_string(),
        _ => format!("{}({inner})", &head[..1]),
    };
    Some((vector, part))
}

/// The Bode curves of an `.ac` table: every vector with a magnitude (its phase is NaN
/// without a phase column or both parts), or only the vectors and columns named in `only` (a vector `v(out)` or one of
/// its columns `vdb(out)`).
pub fn bode_curves(t: &Table, only: &[String]) -> Result<Vec<BodeCurve>, PlotError> {
    let mut vectors: Vec<(String, Vec<(char, String)>)> = Vec::new();
    for h in &t.headers {
        if let Some((v, part)) = split_column(h) {
            match vectors.iter_mut().find(|(n, _)| *n == v) {
                Some((_, cols)) => cols.push((part, h.clone())),
                None => vectors.push((v, vec![(part, h.clone())])),
            }
        }
    }
    if !only.is_empty() {
        let wanted = |v: &str, cols: &[(char, String)]| {
            only.iter().any(|o| {
                o.eq_ignore_ascii_case(v) || cols.iter().any(|(_, c)| c.eq_ignore_ascii_case(o))
            })
        };
        for o in only {
            if !vectors.iter().any(|(v, c)| {
                o.eq_ignore_ascii_case(v) || c.iter().any(|(_, h)| h.eq_ignore_ascii_case(o))
            }) {
                return Err(PlotError::Data(format!(
                    "{}: no vector or column '{o}' (the columns are: {})",
                    t.path.display(),
                    t.headers.join(", ")
                )));
            }
        }
        vectors.retain(|(v, c)| wanted(v, c));
    }
    let mut curves = Vec::new();
    for (label, cols) in vectors {
        let col = |p: char| cols.iter().find(|(q, _)| *q == p).map(|(_, h)| h.as_str());
        let parts = match (col('r'), col('i')) {
            (Some(r), Some(i)) => Some((t.numbers(r)?, t.numbers(i)?)),
            _ => None,
        };
        let db = match (col('d'), col('m'), &parts) {
            (Some(d), _, _) => t.numbers(d)?,
            (None, Some(m), _) => t.numbers(m)?.iter().map(|m| 20.0 * m.log10()).collect(),
            (None, None, Some((r, i))) => (r.iter().zip(i))
                .map(|(r, i)| 20.0 * r.hypot(*i).log10())
                .collect(),
            _ => continue,
        };
        let phase_deg = match (col('p'), &parts) {
            (Some(p), _) => t.numbers(p)?.iter().map(|p| p.to_degrees()).collect(),
            (None, Some((r, i))) => (r.iter().zip(i))
                .map(|(r, i)| i.atan2(*r).to_degrees())
                .collect(),
            // A magnitude alone: the phase panel has no curve of it.
            _ => vec![f64::NAN; db.len()],
        };
        curves.push(BodeCurve {
            label,
            db,
            phase_deg,
        });
    }
    if curves.is_empty() {
        return Err(PlotError::Data(format!(
            "{}: no vector with a magnitude (vm, vdb, or vr and vi) to draw a Bode plot of (the columns are: {})",
            t.path.display(),
            t.headers.join(", ")
        )));
    }
    Ok(curves)
}

/// Draws `curves` against the frequencies `freq` (Hz, positive) to `path` (.png or .svg).
pub fn bode(
    path: &Path,
    title: &str,
    freq: &[f64],
    curves: &[BodeCurve],
    opts: &super::PlotOptions,
) -> Result<(), PlotError> {
    let format = super::Format::from_path(path)?;
    let keep: Vec<usize> = (0..freq.len())
        .filter(|&k| freq[k] > 0.0 && freq[k].is_finite())
        .collect();
    if keep.len() < 2 || curves.iter().any(|c| c.db.len() != freq.len()) {
        return Err(PlotError::Data(format!(
            "{}: a Bode plot needs at least two positive frequencies and one value per frequency",
            path.display()
        )));
    }
    if opts.width < 100 || opts.height < 200 {
        return Err(PlotError::Data(format!(
            "{}: a Bode plot needs at least 100×200 pixels, not {}×{}",
            path.display(),
            opts.width,
            opts.height
        )));
    }
    register_fonts();
    let size = (opts.width, opts.height);
    let drawn = match format {
        super::Format::Png => draw(
            BitMapBackend::new(path, size).into_drawing_area(),
            title,
            freq,
            &keep,
            curves,
            opts,
        ),
        super::Format::Svg => draw(
            SVGBackend::new(path, size).into_drawing_area(),
            title,
            freq,
            &keep,
            curves,
            opts,
        ),
    };
    drawn.map_err(|msg| PlotError::Draw {
        path: path.to_path_buf(),
        msg,
    })
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    freq: &[f64],
    keep: &[usize],
    curves: &[BodeCurve],
    opts: &super::PlotOptions,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let scale = (f64::from(opts.width) / 1200.0)
        .min(f64::from(opts.height) / 800.0)
        .clamp(0.4, 4.0);
    let px = |v: f64| (v * scale).round().max(1.0) as i32;
    let font = |v: f64| (v * scale).max(8.0);
    root.fill(&WHITE).map_err(e)?;
    let root = if title.is_empty() {
        root
    } else {
        root.titled(title, (FONT, font(30.0))).map_err(e)?
    };
    let (upper, lower) = root.split_vertically(root.dim_in_pixel().1 / 2);
    let (f0, f1) = (freq[keep[0]], freq[keep[keep.len() - 1]]);
    let range = |sel: &dyn Fn(&BodeCurve) -> &Vec<f64>| {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for c in curves {
            for &k in keep {
                let v = sel(c)[k];
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
        if lo > hi {
            (-1.0, 1.0)
        } else if hi - lo < 1e-9 {
            (lo - 1.0, hi + 1.0)
        } else {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        }
    };
    let panels = [
        (&upper, "magnitude (dB)", range(&|c| &c.db), true),
        (&lower, "phase (°)", range(&|c| &c.phase_deg), false),
    ];
    for (area, y_label, (y0, y1), is_db) in panels {
        let mut chart = ChartBuilder::on(area)
            .margin(px(16.0))
            .x_label_area_size(px(60.0))
            .y_label_area_size(px(90.0))
            .build_cartesian_2d((f0..f1).log_scale(), y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v: &f64| hertz(*v))
            .x_desc("frequency (Hz)")
            .y_desc(y_label)
            .label_style((FONT, font(18.0)))
            .axis_desc_style((FONT, font(22.0)))
            .bold_line_style(RGBColor(200, 200, 200).stroke_width(1))
            .light_line_style(RGBColor(235, 235, 235).stroke_width(1))
            .draw()
            .map_err(e)?;
        for (i, c) in curves.iter().enumerate() {
            let color = palette(i);
            let ys = if is_db { &c.db } else { &c.phase_deg };
            let pts = keep
                .iter()
                .filter(|&&k| ys[k].is_finite())
                .map(|&k| (freq[k], ys[k]));
            let width = px(2.0) as u32;
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(width)))
                .map_err(e)?
                .label(c.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(width))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(120, 120, 120))
            .label_font((FONT, font(18.0)))
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)
}

/// A frequency tick: up to three significant digits with an SI prefix (`2k`, `150`, `1.5M`).
fn hertz(v: f64) -> String {
    let (scaled, prefix) = match v.abs() {
        a if a >= 1e9 => (v / 1e9, "G"),
        a if a >= 1e6 => (v / 1e6, "M"),
        a if a >= 1e3 => (v / 1e3, "k"),
        a if a >= 1.0 || a == 0.0 => (v, ""),
        a if a >= 1e-3 => (v * 1e3, "m"),
        _ => (v * 1e6, "µ"),
    };
    let s = format!("{scaled:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{s}{prefix}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_group_by_vector() {
        assert_eq!(split_column("vm(out)"), Some(("v(out)".into(), 'm')));
        assert_eq!(split_column("VDB(a,b)"), Some(("v(a,b)".into(), 'd')));
        assert_eq!(split_column("ip(v1)"), Some(("i(v1)".into(), 'p')));
        assert_eq!(split_column("mag(i(v1))"), Some(("i(v1)".into(), 'm')));
        assert_eq!(split_column("frequency"), None);
        assert_eq!(split_column("v(out)"), None);
        assert_eq!(
            (hertz(2000.0), hertz(150.0), hertz(1.5e6)),
            ("2k".into(), "150".into(), "1.5M".into())
        );
    }

    #[test]
    fn bode_of_a_csv() {
        let dir = std::env::temp_dir().join(format!("resona-bode-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv = dir.join("ac.csv");
        // H = 1/(1 + j f/1k) at 10 Hz, 1 kHz, 100 kHz, as magnitude/phase and as parts.
        let mut text = String::from("frequency,vm(out),vp(out),vr(b),vi(b)\n");
        for f in [10.0f64, 1e3, 1e5] {
            let x = f / 1e3;
            let (re, im) = (1.0 / (1.0 + x * x), -x / (1.0 + x * x));
            text.push_str(&format!(
                "{f},{},{},{re},{im}\n",
                re.hypot(im),
                im.atan2(re)
            ));
        }
        std::fs::write(&csv, text).unwrap();
        let t = Table::read(&csv).unwrap();
        let curves = bode_curves(&t, &[]).unwrap();
        assert_eq!(curves.len(), 2);
        for c in &curves {
            assert!((c.db[1] + 10.0 * 2f64.log10()).abs() < 1e-12, "{}", c.label);
            assert!((c.phase_deg[1] + 45.0).abs() < 1e-12, "{}", c.label);
        }
        let only = bode_curves(&t, &["vm(out)".into()]).unwrap();
        assert_eq!(only.len(), 1);
        assert!(bode_curves(&t, &["v(zz)".into()]).is_err());
        let out = dir.join("bode.svg");
        let freq = t.numbers("frequency").unwrap();
        bode(&out, "rc", &freq, &curves, &Default::default()).unwrap();
        let svg = std::fs::read_to_string(&out).unwrap();
        assert!(svg.contains("magnitude (dB)") && svg.contains("v(out)"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
