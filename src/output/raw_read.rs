//! Reading SPICE raw files: ngspice's, LTspice's, Xyce's (`-r`, ngspice's format; its
//! second and later plots have no `Title:`/`Date:` and take the first plot's title) and
//! Resona's own, ASCII (`Values:`) or binary (`Binary:`), one or several plots per file.
//!
//! - **Header**: text lines `Key: value` up to `Values:` or `Binary:`, in UTF-8
//!   (ngspice, Xyce, Resona) or UTF-16LE (LTspice, found from the byte after the first
//!   letter being 0); `Variables:` is followed by one line per variable,
//!   `index name type`. Unknown keys (`Command:`, `Offset:`, `Option:`, `Backannotation:`)
//!   are kept out of the way.
//! - **Values** per point, scale first: ASCII `index value` then one value a line,
//!   `re,im` for complex; binary little-endian: ngspice/Xyce/Resona write 8-byte doubles
//!   (complex: two), LTspice an 8-byte double for the scale and 4-byte floats for the
//!   rest of a real plot (all doubles with `Flags: double`; complex plots all double
//!   pairs). The dialect is LTspice's when the header is UTF-16 or `Command:` names
//!   LTspice. `Flags: fastaccess` (LTspice: vector by vector) is read too.
//! - **Steps**: with `Flags: stepped` (LTspice `.step`), a new run starts wherever the
//!   scale returns to its first value ([`Plot::steps`]). LTspice's transient scale
//!   may hold negated times (its compression marks points so): their magnitude is the
//!   time.
//!
//! A file that ends early (also inside an ASCII number: a text file ends with an end of
//! line), a count that is not a number, or a value that does not parse is an error naming
//! the plot, the point and the variable.

use super::{Plot, PlotKind, Values, Vector};
use rustfft::num_complex::Complex64;

/// Reads every plot of a raw file.
pub fn read_raw_file(path: &std::path::Path) -> Result<Vec<Plot>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    read_raw(&bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// True when `bytes` start like a raw file (`Title:` in UTF-8 or UTF-16LE, or another
/// header key), for telling raw files from CSV.
pub fn looks_like_raw(bytes: &[u8]) -> bool {
    let text: String = if bytes.len() >= 2 && bytes[1] == 0 {
        bytes.chunks(2).take(16).map(|c| c[0] as char).collect()
    } else {
        bytes.iter().take(16).map(|&b| b as char).collect()
    };
    let t = text.trim_start();
    ["Title:", "Date:", "Plotname:"]
        .iter()
        .any(|k| t.starts_with(k))
}

/// Reads every plot of raw-file bytes.
pub fn read_raw(bytes: &[u8]) -> Result<Vec<Plot>, String> {
    let utf16 = bytes.len() >= 2 && bytes[1] == 0 && bytes[0] != 0;
    let mut r = Reader {
        bytes,
        pos: 0,
        utf16,
    };
    let mut plots: Vec<Plot> = Vec::new();
    // Bounded: every plot consumes at least its header line.
    loop {
        r.skip_blank();
        if r.pos >= bytes.len() {
            break;
        }
        let n = plots.len() + 1;
        let mut p = r.plot().map_err(|e| format!("plot {n}: {e}"))?;
        // Xyce writes `Title:` and `Date:` before the first plot only.
        if p.title.is_empty()
            && let Some(prev) = plots.last()
        {
            p.title = prev.title.clone();
        }
        plots.push(p);
    }
    if plots.is_empty() {
        return Err("no plot in the file (no 'Title:' header)".into());
    }
    Ok(plots)
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    utf16: bool,
}

#[derive(Default)]
struct Header {
    title: String,
    plotname: String,
    flags: Vec<String>,
    command: String,
    nvars: Option<usize>,
    npoints: Option<usize>,
    vars: Vec<(String, String)>,
}

impl Reader<'_> {
    fn unit(&self) -> usize {
        if self.utf16 { 2 } else { 1 }
    }

    fn skip_blank(&mut self) {
        let u = self.unit();
        while self.pos + u <= self.bytes.len() {
            let c = self.bytes[self.pos];
            let hi = if self.utf16 {
                self.bytes[self.pos + 1]
            } else {
                0
            };
            if hi == 0 && (c == b'\n' || c == b'\r' || c == b' ' || c == b'\t' || c == 0) {
                self.pos += u;
            } else {
                break;
            }
        }
    }

    /// The next header line (without its end of line), `None` at the end of the file.
    fn line(&mut self) -> Option<String> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let mut s = String::new();
        if self.utf16 {
            if self.pos + 1 >= self.bytes.len() {
                // Half a UTF-16 unit left: the file was cut.
                self.pos = self.bytes.len();
                return None;
            }
            let mut units = Vec::new();
            while self.pos + 1 < self.bytes.len() {
                let u = u16::from_le_bytes([self.bytes[self.pos], self.bytes[self.pos + 1]]);
                self.pos += 2;
                if u == u16::from(b'\n') {
                    break;
                }
                units.push(u);
            }
            s = String::from_utf16_lossy(&units);
        } else {
            let end = self.bytes[self.pos..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(self.bytes.len(), |i| self.pos + i);
            s.push_str(&String::from_utf8_lossy(&self.bytes[self.pos..end]));
            self.pos = (end + 1).min(self.bytes.len());
        }
        Some(s.trim_end_matches('\r').to_string())
    }

    fn header(&mut self) -> Result<(Header, bool), String> {
        let mut h = Header::default();
        let mut in_vars = false;
        loop {
            let Some(line) = self.line() else {
                return Err("the header ends without 'Values:' or 'Binary:'".into());
            };
            let trimmed = line.trim();
            let lower = trimmed.to_ascii_lowercase();
            if lower == "values:" {
                return Ok((h, false));
            }
            if lower == "binary:" {
                return Ok((h, true));
            }
            if in_vars && (line.starts_with('\t') || line.starts_with(' ')) {
                let f: Vec<&str> = trimmed.split_whitespace().collect();
                if f.len() < 3 {
                    return Err(format!("bad variable line '{trimmed}'"));
                }
                h.vars.push((f[1].to_string(), f[2].to_string()));
                continue;
            }
            let Some((key, value)) = trimmed.split_once(':') else {
                if trimmed.is_empty() {
                    continue;
                }
                return Err(format!("bad header line '{trimmed}'"));
            };
            let value = value.trim();
            in_vars = false;
            match key.trim().to_ascii_lowercase().as_str() {
                "title" => h.title = value.to_string(),
                "plotname" => h.plotname = value.to_string(),
                "flags" => {
                    h.flags = value
                        .split_whitespace()
                        .map(|f| f.to_ascii_lowercase())
                        .collect()
                }
                "command" => h.command = value.to_string(),
                "no. variables" => h.nvars = Some(count(value, "No. Variables")?),
                "no. points" => h.npoints = Some(count(value, "No. Points")?),
                "variables" => {
                    in_vars = true;
                    // Old SPICE writes the first variable on the same line.
                    let f: Vec<&str> = value.split_whitespace().collect();
                    if f.len() >= 3 {
                        h.vars.push((f[1].to_string(), f[2].to_string()));
                    }
                }
                _ => {}
            }
        }
    }

    fn plot(&mut self) -> Result<Plot, String> {
        let (h, binary) = self.header()?;
        let nvars = h.nvars.ok_or("no 'No. Variables:' line")?;
        let npoints = h.npoints.ok_or("no 'No. Points:' line")?;
        if h.vars.len() != nvars {
            return Err(format!(
                "'No. Variables: {nvars}' but {} variable lines",
                h.vars.len()
            ));
        }
        if nvars == 0 {
            return Err("no variables".into());
        }
        let complex = h.flags.iter().any(|f| f == "complex");
        let ltspice = self.utf16 || h.command.to_ascii_lowercase().contains("ltspice");
        let double = h.flags.iter().any(|f| f == "double");
        let fast = h.flags.iter().any(|f| f == "fastaccess");
        // Reserved for no more points than the bytes left could hold (a point takes at
        // least 4 bytes), so a wrong `No. Points:` is an error below, not an allocation.
        let room = (self.bytes.len() - self.pos) / (4 * nvars);
        let mut data: Vec<Vec<Complex64>> = vec![Vec::with_capacity(npoints.min(room)); nvars];
        if binary {
            // Bytes per value of variable `v`.
            let size = |v: usize| -> usize {
                if complex {
                    16
                } else if !ltspice || double || v == 0 {
                    8
                } else {
                    4
                }
            };
            let record: usize = (0..nvars).map(size).sum();
            let need = record
                .checked_mul(npoints)
                .ok_or("the point count is too large")?;
            let have = self.bytes.len() - self.pos;
            if have < need {
                let whole = have / record;
                return Err(format!(
                    "the binary data ends after {whole} of {npoints} points ({have} of {need} bytes)"
                ));
            }
            let at = |off: usize, sz: usize| -> f64 {
                let b = &self.bytes[self.pos + off..self.pos + off + sz];
                match sz {
                    4 => f64::from(f32::from_le_bytes(b.try_into().expect("4 bytes"))),
                    _ => f64::from_le_bytes(b.try_into().expect("8 bytes")),
                }
            };
            let value = |off: usize, v: usize| -> Complex64 {
                if complex {
                    Complex64::new(at(off, 8), at(off + 8, 8))
                } else {
                    Complex64::new(at(off, size(v)), 0.0)
                }
            };
            if fast {
                let mut off = 0;
                for (v, col) in data.iter_mut().enumerate() {
                    for _ in 0..npoints {
                        col.push(value(off, v));
                        off += size(v);
                    }
                }
            } else {
                for p in 0..npoints {
                    let mut off = p * record;
                    for (v, col) in data.iter_mut().enumerate() {
                        col.push(value(off, v));
                        off += size(v);
                    }
                }
            }
            self.pos += need;
        } else {
            for p in 0..npoints {
                for (v, col) in data.iter_mut().enumerate() {
                    let tok = self.token().ok_or_else(|| {
                        format!("the values end at point {p} of {npoints} (variable {v})")
                    })?;
                    let tok = if v == 0 {
                        // Each point starts with its index.
                        if tok.parse::<usize>().is_err() {
                            return Err(format!(
                                "point {p}: expected the point's index, found '{tok}'"
                            ));
                        }
                        self.token()
                            .ok_or_else(|| format!("the values end at point {p} of {npoints}"))?
                    } else {
                        tok
                    };
                    if self.pos >= self.bytes.len() {
                        // Text files end with an end of line: a number running into the
                        // end of the file may have lost digits.
                        return Err(format!(
                            "the file ends inside point {p}'s value of variable {v} ({}): '{tok}'",
                            h.vars[v].0
                        ));
                    }
                    col.push(parse_value(&tok).ok_or_else(|| {
                        format!(
                            "point {p}, variable {} ({}): bad value '{tok}'",
                            v, h.vars[v].0
                        )
                    })?);
                }
            }
        }
        let kind = PlotKind::from_plot_name(&h.plotname);
        let scale_c = data.remove(0);
        let mut scale: Vec<f64> = scale_c.iter().map(|z| z.re).collect();
        if ltspice && kind == PlotKind::Tran {
            for t in &mut scale {
                *t = t.abs();
            }
        }
        let (scale_name, scale_unit) = h.vars[0].clone();
        let vectors = h.vars[1..]
            .iter()
            .zip(data)
            .map(|((name, unit), col)| Vector {
                name: name.clone(),
                unit: unit.clone(),
                values: if complex {
                    Values::Complex(col)
                } else {
                    Values::Real(col.into_iter().map(|z| z.re).collect())
                },
            })
            .collect();
        let steps = if h.flags.iter().any(|f| f == "stepped") && !scale.is_empty() {
            let first = scale[0];
            (0..scale.len())
                .filter(|&i| i == 0 || (scale[i] == first && scale[i - 1] != first))
                .collect()
        } else {
            Vec::new()
        };
        Ok(Plot {
            title: h.title,
            kind,
            name: h.plotname,
            scale_name,
            scale_unit,
            scale,
            vectors,
            steps,
        })
    }

    /// The next whitespace-separated token of an ASCII value section.
    fn token(&mut self) -> Option<String> {
        self.skip_blank();
        let u = self.unit();
        let start = self.pos;
        let mut s = String::new();
        while self.pos + u <= self.bytes.len() {
            let c = self.bytes[self.pos];
            let hi = if self.utf16 {
                self.bytes[self.pos + 1]
            } else {
                0
            };
            if hi == 0 && c.is_ascii_whitespace() {
                break;
            }
            s.push(c as char);
            self.pos += u;
        }
        (self.pos > start).then_some(s)
    }
}

fn count(s: &str, what: &str) -> Result<usize, String> {
    s.trim()
        .parse::<usize>()
        .map_err(|_| format!("'{what}: {s}' is not a count"))
}

fn parse_value(s: &str) -> Option<Complex64> {
    match s.split_once(',') {
        Some((re, im)) => Some(Complex64::new(
            re.trim().parse().ok()?,
            im.trim().parse().ok()?,
        )),
        None => Some(Complex64::new(s.trim().parse().ok()?, 0.0)),
    }
}
