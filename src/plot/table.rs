//! Plots from the CSV files that `resona` writes, and from SPICE raw files (ngspice,
//! LTspice, Xyce, Resona; told from CSV by their header, not their name).
//!
//! A raw file's plot becomes a table whose columns are its scale (`time`, `frequency`,
//! `v(v-sweep)`: the default x) and its vectors, named as in the file (`v(out)`, `V(out)`;
//! columns are found ignoring case); a complex vector `v(out)` gives the columns
//! `real(v(out))` and `imag(v(out))` (so an `.ac` plot draws as a Bode plot). Each run of a
//! stepped plot (LTspice `.step`), and each plot of a file that holds several of one
//! analysis (Resona's `.step` raw files), is a table of its own: drawn as one trace per run.
//!
//! Column names are the contract:
//! - frequency responses: `sweep,omega,freq_hz,A(<probe>)…,stable` (circuit)
//!   or `sweep,omega,Q1…Qn,stable` (ODE), `sweep` being `up` or `down`;
//!   an optional `periodic` column (`false`: no periodic orbit there, drawn
//!   as a shaded stretch without an amplitude) and `error` column (a failed
//!   point, left out);
//! - transients: `time,v(…),…`.

use super::{
    AMPLITUDE_LABEL, CurveStyle, Direction, FreqAxis, OverlayCurve, PlotError, PlotOptions,
    Q_LABEL, ResponseCurve, TIME_LABEL, VOLTAGE_LABEL,
};
use std::path::{Path, PathBuf};

/// A CSV file read whole, or one run of a raw file's plot: header and text cells, column
/// by column.
#[derive(Debug, Clone)]
pub struct Table {
    /// Where it was read from (for messages).
    pub path: PathBuf,
    /// Column names, as in the header (trimmed).
    pub headers: Vec<String>,
    columns: Vec<Vec<String>>,
    /// The default x column when the names do not tell (a raw plot's scale).
    pub scale: Option<String>,
    /// Which run of the file this is, for legends (`run 2`, `r=2e3`); `None` for the
    /// file's only table.
    pub run: Option<String>,
}

/// What a table holds, from its column names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableKind {
    /// `sweep` and `omega` columns: a frequency response.
    FrequencyResponse,
    /// A `time` column: transient waveforms.
    Transient,
    /// Anything else.
    Other,
}

impl Table {
    /// Reads a CSV file with a header row; `#` lines are comments.
    pub fn read(path: &Path) -> Result<Table, PlotError> {
        let err = |msg: String| PlotError::Read {
            path: path.to_path_buf(),
            msg,
        };
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_path(path)
            .map_err(|e| err(format!("cannot read: {e}")))?;
        let headers: Vec<String> = rdr
            .headers()
            .map_err(|e| err(e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        if headers.is_empty() || headers.iter().all(String::is_empty) {
            return Err(err("no header row".to_string()));
        }
        let mut columns = vec![Vec::new(); headers.len()];
        for rec in rdr.records() {
            let rec = rec.map_err(|e| err(e.to_string()))?;
            for (col, cell) in columns.iter_mut().zip(rec.iter()) {
                col.push(cell.to_string());
            }
        }
        Ok(Table {
            path: path.to_path_buf(),
            headers,
            columns,
            scale: None,
            run: None,
        })
    }

    /// The tables of a file: a CSV gives one; a raw file one per run of the plots chosen
    /// by [`choose_plots`] (plot `raw_plot`, 1-based, when given).
    pub fn read_any(path: &Path, raw_plot: Option<usize>) -> Result<Vec<Table>, PlotError> {
        let err = |msg: String| PlotError::Read {
            path: path.to_path_buf(),
            msg,
        };
        let bytes = std::fs::read(path).map_err(|e| err(format!("cannot read: {e}")))?;
        if !crate::output::looks_like_raw(&bytes) {
            if raw_plot.is_some() {
                return Err(err(
                    "--raw-plot chooses a plot of a raw file; this file is not one (no 'Title:' header)".into(),
                ));
            }
            return Ok(vec![Table::read(path)?]);
        }
        let plots = crate::output::read_raw(&bytes).map_err(err)?;
        let chosen = choose_plots(&plots, raw_plot).map_err(err)?;
        let mut tables = Vec::new();
        for p in chosen {
            for r in p.step_ranges() {
                tables.push(Table::from_plot(path, &p.slice(r)));
            }
        }
        if tables.len() > 1 {
            for (k, t) in tables.iter_mut().enumerate() {
                t.run = Some(format!("run {}", k + 1));
            }
        }
        Ok(tables)
    }

    /// A raw file's plot (one run) as a table: the scale, then each vector (a complex one
    /// as `real(NAME)` and `imag(NAME)`), numbers written to round-trip.
    pub fn from_plot(path: &Path, plot: &crate::output::Plot) -> Table {
        use crate::output::Values;
        let text = |v: &[f64]| -> Vec<String> { v.iter().map(|x| format!("{x:e}")).collect() };
        let mut headers = vec![plot.scale_name.clone()];
        let mut columns = vec![text(&plot.scale)];
        for v in &plot.vectors {
            match &v.values {
                Values::Real(r) => {
                    headers.push(v.name.clone());
                    columns.push(text(r));
                }
                Values::Complex(c) => {
                    headers.push(format!("real({})", v.name));
                    columns.push(text(&c.iter().map(|z| z.re).collect::<Vec<_>>()));
                    headers.push(format!("imag({})", v.name));
                    columns.push(text(&c.iter().map(|z| z.im).collect::<Vec<_>>()));
                }
            }
        }
        Table {
            path: path.to_path_buf(),
            headers,
            columns,
            scale: Some(plot.scale_name.clone()),
            run: None,
        }
    }

    /// The name of this table in legends: the file's stem, and the run.
    pub fn legend_name(&self) -> String {
        match &self.run {
            Some(r) => format!("{} {r}", stem(&self.path)),
            None => stem(&self.path),
        }
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The index of column `name` (exact match, else case-insensitive).
    pub fn find(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == name).or_else(|| {
            self.headers
                .iter()
                .position(|h| h.eq_ignore_ascii_case(name))
        })
    }

    fn index(&self, name: &str) -> Result<usize, PlotError> {
        self.find(name).ok_or_else(|| PlotError::Read {
            path: self.path.clone(),
            msg: format!(
                "no column '{name}' (the columns are: {})",
                self.headers.join(", ")
            ),
        })
    }

    /// The text cells of column `name`.
    pub fn text(&self, name: &str) -> Result<&[String], PlotError> {
        Ok(&self.columns[self.index(name)?])
    }

    /// Column `name` as numbers; empty cells are NaN.
    pub fn numbers(&self, name: &str) -> Result<Vec<f64>, PlotError> {
        let k = self.index(name)?;
        self.columns[k]
            .iter()
            .enumerate()
            .map(|(row, cell)| {
                if cell.is_empty() {
                    return Ok(f64::NAN);
                }
                cell.parse::<f64>().map_err(|_| PlotError::Read {
                    path: self.path.clone(),
                    msg: format!(
                        "data row {}: column '{}': '{cell}' is not a number",
                        row + 1,
                        self.headers[k]
                    ),
                })
            })
            .collect()
    }

    /// Column `name` as stability flags (`1`/`0`, `true`/`false`, `yes`/`no`,
    /// `stable`/`unstable`; empty cells count as stable).
    pub fn flags(&self, name: &str) -> Result<Vec<bool>, PlotError> {
        let k = self.index(name)?;
        self.columns[k]
            .iter()
            .enumerate()
            .map(|(row, cell)| match cell.to_ascii_lowercase().as_str() {
                "" | "1" | "true" | "t" | "yes" | "y" | "stable" => Ok(true),
                "0" | "false" | "f" | "no" | "n" | "unstable" => Ok(false),
                _ => Err(PlotError::Read {
                    path: self.path.clone(),
                    msg: format!(
                        "data row {}: column '{}': '{cell}' is not a stability flag",
                        row + 1,
                        self.headers[k]
                    ),
                }),
            })
            .collect()
    }

    /// The kind of plot this table asks for.
    pub fn kind(&self) -> TableKind {
        if self.find("sweep").is_some() && self.find("omega").is_some() {
            TableKind::FrequencyResponse
        } else if self.find("time").is_some() {
            TableKind::Transient
        } else {
            TableKind::Other
        }
    }

    /// The default amplitude columns of a frequency response: every `A(…)`
    /// or `Q…` column.
    pub fn response_columns(&self) -> Vec<String> {
        self.headers
            .iter()
            .filter(|h| {
                let l = h.to_ascii_lowercase();
                l.starts_with("a(") || l.starts_with('q')
            })
            .cloned()
            .collect()
    }

    /// The frequency-response curves of columns `ys` against `x`: one per
    /// column and sweep, in row order within each sweep.
    pub fn response_curves(&self, x: &str, ys: &[String]) -> Result<Vec<ResponseCurve>, PlotError> {
        let omega = self.numbers(x)?;
        let sweep = self.text("sweep")?;
        let stable = match self.find("stable") {
            Some(_) => Some(self.flags("stable")?),
            None => None,
        };
        // Not periodic, and not failed (a failed point is only left out).
        let non_periodic: Option<Vec<bool>> = match self.find("periodic") {
            Some(_) => {
                let periodic = self.flags("periodic")?;
                let failed: Vec<bool> = match self.find("error") {
                    Some(_) => self.text("error")?.iter().map(|e| !e.is_empty()).collect(),
                    None => vec![false; self.rows()],
                };
                Some(
                    periodic
                        .iter()
                        .zip(&failed)
                        .map(|(p, f)| !p && !f)
                        .collect(),
                )
            }
            None => None,
        };
        // Sweep names in order of first appearance.
        let mut names: Vec<&str> = Vec::new();
        for s in sweep {
            if !names.iter().any(|n| n.eq_ignore_ascii_case(s)) {
                names.push(s);
            }
        }
        let mut curves = Vec::new();
        for y in ys {
            let amp = self.numbers(y)?;
            let col = &self.headers[self.index(y)?];
            for name in &names {
                let rows: Vec<usize> = (0..self.rows())
                    .filter(|&r| sweep[r].eq_ignore_ascii_case(name))
                    .collect();
                let direction = Direction::parse(&name.to_ascii_lowercase());
                let label = match direction {
                    Some(Direction::Up) => format!("{col}, up sweep"),
                    Some(Direction::Down) => format!("{col}, down sweep"),
                    None if name.is_empty() => col.clone(),
                    None => format!("{col}, {name}"),
                };
                let flagged = |r: usize| non_periodic.as_ref().is_some_and(|f| f[r]);
                curves.push(ResponseCurve {
                    label,
                    direction,
                    omega: rows.iter().map(|&r| omega[r]).collect(),
                    // A non-periodic response has no steady-state amplitude.
                    amplitude: rows
                        .iter()
                        .map(|&r| if flagged(r) { f64::NAN } else { amp[r] })
                        .collect(),
                    stable: stable
                        .as_ref()
                        .map(|s| rows.iter().map(|&r| s[r]).collect()),
                    non_periodic: non_periodic
                        .as_ref()
                        .map(|f| rows.iter().map(|&r| f[r]).collect()),
                });
            }
        }
        Ok(curves)
    }

    /// The frequency axis that column `x` holds: `freq_hz` is in Hz; `omega`
    /// is ω·RC in ODE tables (`Q…` columns, no `freq_hz`), else rad/s.
    pub fn freq_axis(&self, x: &str) -> FreqAxis {
        let l = x.to_ascii_lowercase();
        if l == "freq_hz" || l.ends_with("hz") || l == "f" {
            FreqAxis::Hz
        } else if self.find("freq_hz").is_none()
            && self
                .headers
                .iter()
                .any(|h| h.to_ascii_lowercase().starts_with('q'))
        {
            FreqAxis::OmegaRc
        } else {
            FreqAxis::Omega
        }
    }
}

/// The plots of a raw file to draw: plot `raw_plot` (1-based) when given; else every plot
/// when they are all of one analysis (several runs), else every plot but the operating
/// points when the rest are of one analysis; else an error listing them.
pub fn choose_plots(
    plots: &[crate::output::Plot],
    raw_plot: Option<usize>,
) -> Result<Vec<crate::output::Plot>, String> {
    use crate::output::PlotKind;
    let list = || {
        (plots.iter().enumerate())
            .map(|(k, p)| format!("{}: {} ({} points)", k + 1, p.name, p.scale.len()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(k) = raw_plot {
        return match plots.get(k.wrapping_sub(1)) {
            Some(p) => Ok(vec![p.clone()]),
            None => Err(format!(
                "--raw-plot {k}: the file has {} plot(s): {}",
                plots.len(),
                list()
            )),
        };
    }
    // One analysis: the same kind (Xyce names each `.step` plot after its step).
    let same = |ps: &[&crate::output::Plot]| ps.windows(2).all(|w| w[0].kind == w[1].kind);
    let all: Vec<&crate::output::Plot> = plots.iter().collect();
    let not_op: Vec<&crate::output::Plot> =
        plots.iter().filter(|p| p.kind != PlotKind::Op).collect();
    if same(&all) {
        return Ok(plots.to_vec());
    }
    if !not_op.is_empty() && same(&not_op) {
        return Ok(not_op.into_iter().cloned().collect());
    }
    Err(format!(
        "the file holds plots of different analyses ({}); choose one with --raw-plot N",
        list()
    ))
}

/// The y label for a set of frequency-response columns: [`Q_LABEL`] for
/// `Q…` columns, [`AMPLITUDE_LABEL`] for `A(…)` columns.
pub fn response_label(columns: &[String]) -> &'static str {
    let lower: Vec<String> = columns.iter().map(|c| c.to_ascii_lowercase()).collect();
    if !lower.is_empty() && lower.iter().all(|c| c.starts_with('q')) {
        Q_LABEL
    } else if !lower.is_empty() && lower.iter().all(|c| c.starts_with("a(")) {
        AMPLITUDE_LABEL
    } else {
        "amplitude"
    }
}

/// The y label for SPICE vectors: [`VOLTAGE_LABEL`] for `v(…)`, "current
/// (A)" for `i(…)`, "value" for a mixture.
pub fn vector_label<S: AsRef<str>>(names: &[S]) -> &'static str {
    let all = |p: &str| {
        !names.is_empty()
            && names
                .iter()
                .all(|n| n.as_ref().to_ascii_lowercase().starts_with(p))
    };
    if all("v(") {
        VOLTAGE_LABEL
    } else if all("i(") {
        "current (A)"
    } else {
        "value"
    }
}

/// The stretch of waveforms to plot, in seconds of their `time` column.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TimeWindow {
    /// Rows from this time on, s.
    pub from: Option<f64>,
    /// Rows up to this time, s.
    pub to: Option<f64>,
    /// Only the last this many seconds of each file (its largest time minus
    /// this, on); not with `from`/`to`.
    pub last: Option<f64>,
}

impl TimeWindow {
    /// Whether it selects anything less than the whole file.
    pub fn is_whole(&self) -> bool {
        *self == TimeWindow::default()
    }

    /// The rows of `t` (times, s) it keeps: a range of times, low end first.
    fn bounds(&self, t: &[f64]) -> (f64, f64) {
        let end = t
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        match self.last {
            Some(d) => (end - d, f64::INFINITY),
            None => (
                self.from.unwrap_or(f64::NEG_INFINITY),
                self.to.unwrap_or(f64::INFINITY),
            ),
        }
    }
}

/// The rows of `t` whose x (column `x`, seconds) lies in `w`; an error when
/// there are none.
fn window_rows(t: &Table, x: &str, w: &TimeWindow) -> Result<Vec<usize>, PlotError> {
    let xs = t.numbers(x)?;
    let (lo, hi) = w.bounds(&xs);
    let rows: Vec<usize> = (0..xs.len())
        .filter(|&r| xs[r] >= lo && xs[r] <= hi)
        .collect();
    if rows.is_empty() {
        let span = super::chart::Range1::of(&xs);
        let (a, b) = span.bounds();
        return Err(PlotError::Data(format!(
            "{}: no rows between {lo:e} s and {hi:e} s (its {x} runs from {a:e} to {b:e} s)",
            t.path.display()
        )));
    }
    Ok(rows)
}

/// What to plot from CSV files (the options of `resona plot`).
#[derive(Debug, Clone, Default)]
pub struct CsvPlot {
    /// The x column (default `omega` for frequency responses, `time` for
    /// transients).
    pub x: Option<String>,
    /// The y columns (default: every `A(…)`/`Q…` column of a frequency
    /// response, every other column of a transient).
    pub y: Vec<String>,
    /// The title (default: the file names).
    pub title: Option<String>,
    /// Size and axis options.
    pub opts: PlotOptions,
    /// The stretch of time to plot (waveforms only).
    pub window: TimeWindow,
    /// Of a raw file holding several plots, draw this one (1-based).
    pub raw_plot: Option<usize>,
}

/// The default plot file for a CSV: the same path ending in `.png`.
pub fn default_output(csv: &Path) -> PathBuf {
    csv.with_extension("png")
}

fn stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// The x column and y columns of `t` under `req`.
fn columns(t: &Table, req: &CsvPlot) -> Result<(String, Vec<String>), PlotError> {
    let kind = t.kind();
    let x = match (&req.x, kind) {
        (Some(x), _) => x.clone(),
        (None, TableKind::FrequencyResponse) => "omega".to_string(),
        (None, TableKind::Transient) => "time".to_string(),
        (None, TableKind::Other) if t.scale.is_some() => t.scale.clone().unwrap_or_default(),
        (None, TableKind::Other) => {
            return Err(PlotError::Read {
                path: t.path.clone(),
                msg: format!(
                    "cannot tell what to plot: no 'time' column, nor 'sweep' and 'omega' columns \
                     (the columns are: {}; choose the x column with --x)",
                    t.headers.join(", ")
                ),
            });
        }
    };
    let xi = t.index(&x)?;
    let ys = if !req.y.is_empty() {
        // Named as in the file (the match ignores case).
        (req.y.iter())
            .map(|y| Ok(t.headers[t.index(y)?].clone()))
            .collect::<Result<Vec<_>, PlotError>>()?
    } else if kind == TableKind::FrequencyResponse {
        let ys = t.response_columns();
        if ys.is_empty() {
            return Err(PlotError::Read {
                path: t.path.clone(),
                msg: format!(
                    "no A(...) or Q... columns to plot (the columns are: {}; choose them with --y)",
                    t.headers.join(", ")
                ),
            });
        }
        ys
    } else {
        let skip = ["sweep", "stable"];
        let ys: Vec<String> = t
            .headers
            .iter()
            .enumerate()
            .filter(|(k, h)| *k != xi && !skip.iter().any(|s| h.eq_ignore_ascii_case(s)))
            .map(|(_, h)| h.clone())
            .collect();
        if ys.is_empty() {
            return Err(PlotError::Read {
                path: t.path.clone(),
                msg: format!("no column to plot against '{x}'"),
            });
        }
        ys
    };
    Ok((t.headers[xi].clone(), ys))
}

/// Plots CSV or raw files to `out` (`.png` or `.svg`): one file gives a frequency
/// response (with `sweep` and `omega` columns), a Bode plot (a `frequency` column) or
/// waveforms (with `time`); a raw file's runs give one trace per run; two or more files
/// give an overlay, the first file as lines and the others as markers.
pub fn plot_csv(files: &[PathBuf], out: &Path, req: &CsvPlot) -> Result<(), PlotError> {
    super::Format::from_path(out)?;
    let sets = files
        .iter()
        .map(|f| Table::read_any(f, req.raw_plot))
        .collect::<Result<Vec<_>, _>>()?;
    let title = req.title.clone().unwrap_or_else(|| {
        files
            .iter()
            .map(|f| stem(f))
            .collect::<Vec<_>>()
            .join(" vs ")
    });
    plot_tables(&sets, out, &title, req)
}

/// Plots tables to `out`: each set is one file's tables (its runs, drawn as lines, one
/// trace per run, named by [`Table::legend_name`]); with several sets, the first set's as
/// lines and the others' as markers. `req.title` is not used: `title` is.
pub fn plot_tables(
    sets: &[Vec<Table>],
    out: &Path,
    title: &str,
    req: &CsvPlot,
) -> Result<(), PlotError> {
    super::Format::from_path(out)?;
    let tables: Vec<(&Table, CurveStyle)> = (sets.iter().enumerate())
        .flat_map(|(k, set)| {
            let style = if k == 0 {
                CurveStyle::Line
            } else {
                CurveStyle::Markers
            };
            set.iter().map(move |t| (t, style))
        })
        .collect();
    let Some(&(first, _)) = tables.first() else {
        return Err(PlotError::Data("no file to plot".to_string()));
    };
    let title = title.to_string();
    if !req.window.is_whole() {
        for (t, _) in &tables {
            if t.kind() != TableKind::Transient {
                return Err(PlotError::Data(format!(
                    "{}: a time window (--from, --to, --last-periods) applies to waveforms (a 'time' column), not to this file",
                    t.path.display()
                )));
            }
        }
    }
    // The rows of a table in the window (all of them without one).
    let select = |t: &Table, x: &str, v: Vec<f64>| -> Result<Vec<f64>, PlotError> {
        if req.window.is_whole() {
            return Ok(v);
        }
        Ok(window_rows(t, x, &req.window)?
            .into_iter()
            .map(|r| v[r])
            .collect())
    };
    // An `.ac` CSV or raw plot (a `frequency` column): a Bode plot, one trace per run.
    if sets.len() == 1 && req.x.is_none() && first.find("frequency").is_some() {
        let freq = first.numbers("frequency")?;
        let mut curves = Vec::new();
        for (t, _) in &tables {
            if t.numbers("frequency")? != freq {
                return Err(PlotError::Data(format!(
                    "{}: its runs are at different frequencies; draw one with --raw-plot N",
                    t.path.display()
                )));
            }
            for mut c in super::bode_curves(t, &req.y)? {
                if let Some(r) = &t.run {
                    c.label = format!("{}, {r}", c.label);
                }
                curves.push(c);
            }
        }
        return super::bode(out, &title, &freq, &curves, &req.opts);
    }
    if tables.len() == 1 {
        let (x, ys) = columns(first, req)?;
        return match first.kind() {
            TableKind::FrequencyResponse if first.find("sweep").is_some() => {
                let curves = first.response_curves(&x, &ys)?;
                super::frequency_response(
                    out,
                    &title,
                    &curves,
                    first.freq_axis(&x),
                    Some(response_label(&ys)),
                    &req.opts,
                )
            }
            kind => {
                let xs = select(first, &x, first.numbers(&x)?)?;
                let data = ys
                    .iter()
                    .map(|y| select(first, &x, first.numbers(y)?))
                    .collect::<Result<Vec<_>, _>>()?;
                let series: Vec<(&str, &[f64])> = ys
                    .iter()
                    .zip(&data)
                    .map(|(n, d)| (n.as_str(), d.as_slice()))
                    .collect();
                let x_label = if kind == TableKind::Transient && x.eq_ignore_ascii_case("time") {
                    TIME_LABEL
                } else {
                    x.as_str()
                };
                super::waveforms(
                    out,
                    &title,
                    &xs,
                    &series,
                    Some(x_label),
                    Some(vector_label(&ys)),
                    &req.opts,
                )
            }
        };
    }
    // Overlay: every file's curves on one pair of axes.
    let kind = first.kind();
    let mut curves = Vec::new();
    let mut all_ys = Vec::new();
    let mut x_label = String::new();
    for (k, &(t, style)) in tables.iter().enumerate() {
        if (t.kind() == TableKind::FrequencyResponse) != (kind == TableKind::FrequencyResponse) {
            return Err(PlotError::Data(format!(
                "cannot overlay {} on {}: one is a frequency response and the other is not",
                t.path.display(),
                first.path.display()
            )));
        }
        let (x, ys) = columns(t, req)?;
        let name = t.legend_name();
        if k == 0 {
            x_label = match kind {
                TableKind::FrequencyResponse => t.freq_axis(&x).label().to_string(),
                TableKind::Transient if x.eq_ignore_ascii_case("time") => TIME_LABEL.to_string(),
                _ => x.clone(),
            };
        }
        if kind == TableKind::FrequencyResponse {
            for c in t.response_curves(&x, &ys)? {
                curves.push(OverlayCurve {
                    label: format!("{name}: {}", c.label),
                    x: c.omega,
                    y: c.amplitude,
                    style,
                    non_periodic: c.non_periodic,
                });
            }
        } else {
            let xs = select(t, &x, t.numbers(&x)?)?;
            for y in &ys {
                curves.push(OverlayCurve {
                    label: format!("{name}: {y}"),
                    x: xs.clone(),
                    y: select(t, &x, t.numbers(y)?)?,
                    style,
                    non_periodic: None,
                });
            }
        }
        all_ys.extend(ys);
    }
    let y_label = if kind == TableKind::FrequencyResponse {
        response_label(&all_ys)
    } else {
        vector_label(&all_ys)
    };
    super::overlay(
        out,
        &title,
        &curves,
        Some(&x_label),
        Some(y_label),
        &req.opts,
    )
}
