//! Merging the CSV files of a sharded campaign into the file one machine writes.
//!
//! A shard (`--shard I/N`) writes a normal result CSV holding only its own rows. Merging reads
//! every shard file, checks that they belong together, and writes the rows in the order a
//! single-machine run writes them. The order is a function of each row's key, which the first
//! columns name:
//!
//! | first columns | result of | key | order |
//! |---|---|---|---|
//! | `sweep,omega,…` | `resona fresp` | (sweep, ω) | the `up` rows by increasing ω, then the `down` rows by decreasing ω |
//! | `sample,…` | `resona mc` | sample index | increasing |
//! | `corner,…` | `resona mc --worst-case` | corner index | increasing |
//!
//! Rows are copied byte for byte (quoting, number formatting and line ends are kept), so the
//! merged file is identical to a single-machine run's.
//!
//! Checks, each a clear error naming the files and rows concerned:
//! - every file has the same header, and every row as many fields as the header;
//! - every file ends with a line end (a torn last line marks an incomplete file);
//! - no key appears twice (a *duplicate* when the two rows are identical, a *conflict* when not),
//!   which catches shard files of different campaigns or shard counts mixed together;
//! - missing rows, where the files themselves can tell: sample and corner indices must be
//!   `0..count` without gaps; in a frequency response holding both sweeps, the up and down sweeps
//!   must cover the same frequencies. A missing tail (the last samples, or the same frequencies of
//!   both sweeps) is only seen with an expected row count ([`MergeOptions::expect_rows`]), which
//!   `resona slurm merge` derives from the campaign's command.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// An error while reading or merging shard files; the message names the file and row.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct MergeError(pub String);

fn err(msg: impl Into<String>) -> MergeError {
    MergeError(msg.into())
}

/// Which kind of result a CSV holds, told by its first columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowOrder {
    /// `resona fresp`: key (sweep, ω); up rows by increasing ω, then down rows by decreasing ω.
    Fresp,
    /// `resona mc`: key `sample` (0-based index), increasing.
    Sample,
    /// `resona mc --worst-case`: key `corner` (0-based index), increasing.
    Corner,
}

impl RowOrder {
    /// The order for a header, or an error saying which headers are understood.
    pub fn from_header(header: &[String]) -> Result<RowOrder, String> {
        match header {
            [a, b, ..] if a == "sweep" && b == "omega" => Ok(RowOrder::Fresp),
            [a, ..] if a == "sample" => Ok(RowOrder::Sample),
            [a, ..] if a == "corner" => Ok(RowOrder::Corner),
            _ => Err(format!(
                "cannot tell how to order rows with header '{}': expected a frequency response \
                 (sweep,omega,…) or Monte Carlo result (sample,… or corner,…)",
                header.join(",")
            )),
        }
    }
}

/// The key that orders one row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RowKey {
    /// A frequency-response point: sweep rank (0 = up, 1 = down) and ω in rad/s.
    Fresp {
        /// 0 for the up sweep, 1 for the down sweep.
        sweep: u8,
        /// Drive angular frequency, rad/s.
        omega: f64,
    },
    /// A sample or corner index.
    Index(u64),
}

impl RowKey {
    fn cmp(&self, other: &RowKey) -> std::cmp::Ordering {
        match (self, other) {
            (
                RowKey::Fresp {
                    sweep: s1,
                    omega: w1,
                },
                RowKey::Fresp {
                    sweep: s2,
                    omega: w2,
                },
            ) => s1.cmp(s2).then_with(|| {
                if *s1 == 0 {
                    w1.total_cmp(w2)
                } else {
                    w2.total_cmp(w1)
                }
            }),
            (RowKey::Index(a), RowKey::Index(b)) => a.cmp(b),
            (RowKey::Fresp { .. }, RowKey::Index(_)) => std::cmp::Ordering::Less,
            (RowKey::Index(_), RowKey::Fresp { .. }) => std::cmp::Ordering::Greater,
        }
    }

    /// A hashable identity: ω by its bit pattern (the rows of one grid repeat it exactly).
    fn identity(&self) -> (u8, u64) {
        match self {
            RowKey::Fresp { sweep, omega } => (*sweep, omega.to_bits()),
            RowKey::Index(i) => (2, *i),
        }
    }
}

impl fmt::Display for RowKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RowKey::Fresp { sweep, omega } => write!(
                f,
                "sweep {} at omega {omega:e} rad/s",
                if *sweep == 0 { "up" } else { "down" }
            ),
            RowKey::Index(i) => write!(f, "index {i}"),
        }
    }
}

/// One data row: its key, its bytes as read (with the line end), and where it came from.
#[derive(Debug, Clone)]
pub struct Row {
    /// The ordering key.
    pub key: RowKey,
    /// The row's bytes, including its line end.
    pub raw: Vec<u8>,
    /// 1-based line number in its file.
    pub line: u64,
}

/// A parsed result CSV.
#[derive(Debug, Clone)]
pub struct Table {
    /// Where it was read from.
    pub path: PathBuf,
    /// Column names.
    pub header: Vec<String>,
    /// The header line's bytes, including its line end.
    pub header_raw: Vec<u8>,
    /// The kind of result, from the header.
    pub order: RowOrder,
    /// Data rows in file order.
    pub rows: Vec<Row>,
}

/// Reads one result CSV, checking it is complete (every row has the header's field count, the
/// last line is terminated) and that every row has a valid key.
pub fn read_table(path: &Path) -> Result<Table, MergeError> {
    let bytes =
        std::fs::read(path).map_err(|e| err(format!("cannot read {}: {e}", path.display())))?;
    parse_table(path, &bytes)
}

/// [`read_table`] on bytes already read; `path` is used in messages.
pub fn parse_table(path: &Path, bytes: &[u8]) -> Result<Table, MergeError> {
    let p = path.display();
    if bytes.is_empty() {
        return Err(err(format!("{p}: empty file (no header)")));
    }
    if !bytes.ends_with(b"\n") {
        return Err(err(format!(
            "{p}: the last line has no line end: the file is incomplete (torn write)"
        )));
    }
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(bytes);
    let mut rec = csv::ByteRecord::new();
    let raw_of = |rdr: &mut csv::Reader<&[u8]>,
                  rec: &mut csv::ByteRecord|
     -> Result<Option<(Vec<u8>, u64)>, MergeError> {
        let start = rdr.position().byte() as usize;
        let more = rdr.read_byte_record(rec).map_err(|e| {
            let line = e.position().map(|q| q.line()).unwrap_or(0);
            err(format!("{p}:{line}: {e}"))
        })?;
        if !more {
            return Ok(None);
        }
        let line = rec.position().map(|q| q.line()).unwrap_or(0);
        let mut end = rdr.position().byte() as usize;
        // The reader stops after the '\r' of a "\r\n" line end; keep the whole line end.
        if end > 0 && bytes[end - 1] == b'\r' && bytes.get(end) == Some(&b'\n') {
            end += 1;
        }
        let mut raw = &bytes[start..end];
        while let [b'\r' | b'\n', rest @ ..] = raw {
            raw = rest;
        }
        Ok(Some((raw.to_vec(), line)))
    };
    let (header_raw, _) =
        raw_of(&mut rdr, &mut rec)?.ok_or_else(|| err(format!("{p}: no header")))?;
    let header: Vec<String> = rec
        .iter()
        .map(|f| String::from_utf8_lossy(f).into_owned())
        .collect();
    let order = RowOrder::from_header(&header).map_err(|e| err(format!("{p}: {e}")))?;
    let mut rows = Vec::new();
    while let Some((raw, line)) = raw_of(&mut rdr, &mut rec)? {
        let field = |k: usize| std::str::from_utf8(&rec[k]).unwrap_or("").trim();
        let key = match order {
            RowOrder::Fresp => {
                let sweep = match field(0) {
                    "up" => 0,
                    "down" => 1,
                    s => {
                        return Err(err(format!(
                            "{p}:{line}: sweep '{s}' is neither 'up' nor 'down'"
                        )));
                    }
                };
                let omega: f64 = field(1).parse().map_err(|_| {
                    err(format!("{p}:{line}: omega '{}' is not a number", field(1)))
                })?;
                if !omega.is_finite() {
                    return Err(err(format!(
                        "{p}:{line}: omega '{}' is not finite",
                        field(1)
                    )));
                }
                RowKey::Fresp { sweep, omega }
            }
            RowOrder::Sample | RowOrder::Corner => {
                let i: u64 = field(0).parse().map_err(|_| {
                    err(format!(
                        "{p}:{line}: {} '{}' is not a non-negative integer",
                        header[0],
                        field(0)
                    ))
                })?;
                RowKey::Index(i)
            }
        };
        rows.push(Row { key, raw, line });
    }
    Ok(Table {
        path: path.to_path_buf(),
        header,
        header_raw,
        order,
        rows,
    })
}

/// Options of [`merge_tables`].
#[derive(Debug, Clone, Default)]
pub struct MergeOptions {
    /// The number of rows the merged file must have (e.g. points × sweeps, or Monte Carlo runs);
    /// `None` checks only what the files themselves tell.
    pub expect_rows: Option<usize>,
}

/// The merged result: the bytes of the single-machine file and what it holds.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The whole CSV file.
    pub bytes: Vec<u8>,
    /// Data rows written.
    pub rows: usize,
    /// The kind of result.
    pub order: RowOrder,
}

/// Lists of numbers in messages stop after this many.
const LIST_MAX: usize = 10;

fn list<T: fmt::Display>(items: &[T]) -> String {
    let mut s: Vec<String> = items.iter().take(LIST_MAX).map(|x| x.to_string()).collect();
    if items.len() > LIST_MAX {
        s.push(format!("… ({} in all)", items.len()));
    }
    s.join(", ")
}

/// Merges parsed shard tables into the single-machine file (see the module documentation for the
/// order and the checks).
pub fn merge_tables(tables: &[Table], opts: &MergeOptions) -> Result<Merged, MergeError> {
    let first = tables
        .first()
        .ok_or_else(|| err("no shard files to merge"))?;
    for t in &tables[1..] {
        if t.header != first.header {
            let k = first
                .header
                .iter()
                .zip(&t.header)
                .position(|(a, b)| a != b)
                .unwrap_or(first.header.len().min(t.header.len()));
            return Err(err(format!(
                "{} and {} have different headers (column {}: '{}' vs '{}'); \
                 they are not shards of one campaign",
                first.path.display(),
                t.path.display(),
                k + 1,
                first.header.get(k).map(String::as_str).unwrap_or("(none)"),
                t.header.get(k).map(String::as_str).unwrap_or("(none)"),
            )));
        }
    }
    // Duplicates and conflicts.
    let mut seen: HashMap<(u8, u64), (usize, usize)> = HashMap::new();
    let mut all: Vec<&Row> = Vec::new();
    for (ti, t) in tables.iter().enumerate() {
        for (ri, r) in t.rows.iter().enumerate() {
            if let Some(&(tj, rj)) = seen.get(&r.key.identity()) {
                let (u, q) = (&tables[tj], &tables[tj].rows[rj]);
                let what = if q.raw == r.raw {
                    "duplicate row"
                } else {
                    "conflicting rows"
                };
                return Err(err(format!(
                    "{what} for {}: {}:{} and {}:{} (shard files of one campaign are disjoint; \
                     were files of different runs or shard counts mixed?)",
                    r.key,
                    u.path.display(),
                    q.line,
                    t.path.display(),
                    r.line
                )));
            }
            seen.insert(r.key.identity(), (ti, ri));
            all.push(r);
        }
    }
    all.sort_by(|a, b| a.key.cmp(&b.key));
    // Missing rows the files can tell.
    match first.order {
        RowOrder::Sample | RowOrder::Corner => {
            let present: Vec<u64> = all
                .iter()
                .map(|r| match r.key {
                    RowKey::Index(i) => i,
                    RowKey::Fresp { .. } => unreachable!("index rows only"),
                })
                .collect();
            let count = opts
                .expect_rows
                .map(|n| n as u64)
                .unwrap_or_else(|| present.last().map_or(0, |l| l + 1));
            if let Some(&beyond) = present.iter().find(|&&i| i >= count) {
                return Err(err(format!(
                    "{} {beyond} is beyond the expected {count} rows (0..{count})",
                    first.header[0]
                )));
            }
            if present.len() as u64 != count {
                let mut missing = Vec::new();
                let mut it = present.iter().peekable();
                for i in 0..count {
                    if it.peek() == Some(&&i) {
                        it.next();
                    } else {
                        missing.push(i);
                    }
                }
                return Err(err(format!(
                    "missing {} {}s: {} (expected 0..{count}); a shard file is missing or incomplete",
                    missing.len(),
                    first.header[0],
                    list(&missing)
                )));
            }
        }
        RowOrder::Fresp => {
            let omegas = |s: u8| -> Vec<f64> {
                all.iter()
                    .filter_map(|r| match r.key {
                        RowKey::Fresp { sweep, omega } if sweep == s => Some(omega),
                        _ => None,
                    })
                    .collect()
            };
            let (up, down) = (omegas(0), omegas(1));
            if !up.is_empty() && !down.is_empty() {
                let bits = |v: &[f64]| -> std::collections::HashSet<u64> {
                    v.iter().map(|w| w.to_bits()).collect()
                };
                let (bu, bd) = (bits(&up), bits(&down));
                let only_up: Vec<String> = up
                    .iter()
                    .filter(|w| !bd.contains(&w.to_bits()))
                    .map(|w| format!("{w:e}"))
                    .collect();
                let only_down: Vec<String> = down
                    .iter()
                    .rev()
                    .filter(|w| !bu.contains(&w.to_bits()))
                    .map(|w| format!("{w:e}"))
                    .collect();
                if !only_up.is_empty() {
                    return Err(err(format!(
                        "the down sweep is missing omega = {} rad/s (present in the up sweep); \
                         a shard file is missing or incomplete",
                        list(&only_up)
                    )));
                }
                if !only_down.is_empty() {
                    return Err(err(format!(
                        "the up sweep is missing omega = {} rad/s (present in the down sweep); \
                         a shard file is missing or incomplete",
                        list(&only_down)
                    )));
                }
            }
            if let Some(n) = opts.expect_rows
                && all.len() != n
            {
                return Err(err(format!(
                    "{} rows in the shard files, expected {n}; a shard file is missing or incomplete",
                    all.len()
                )));
            }
        }
    }
    let mut bytes = first.header_raw.clone();
    for r in &all {
        bytes.extend_from_slice(&r.raw);
    }
    Ok(Merged {
        bytes,
        rows: all.len(),
        order: first.order,
    })
}

/// The CSV files to merge from command-line inputs: a file as given, a directory as its `*.csv`
/// files in name order (journals `*.partial` and temporaries are not `*.csv`).
pub fn collect_inputs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, MergeError> {
    let mut files = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let mut v: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| err(format!("cannot list {}: {e}", p.display())))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && f.extension().is_some_and(|x| x == "csv"))
                .collect();
            if v.is_empty() {
                return Err(err(format!(
                    "{}: no .csv files in the directory",
                    p.display()
                )));
            }
            v.sort_by(|a, b| natural_cmp(&a.to_string_lossy(), &b.to_string_lossy()));
            files.extend(v);
        } else if p.is_file() {
            files.push(p.clone());
        } else {
            return Err(err(format!("{}: no such file or directory", p.display())));
        }
    }
    Ok(files)
}

/// Compares names with digit runs as numbers, so `shard-2.csv` comes before `shard-10.csv`.
fn natural_cmp(a: &str, b: &str) -> std::cmp::Ordering {
    let split = |s: &str| -> Vec<(bool, String)> {
        let mut out: Vec<(bool, String)> = Vec::new();
        for c in s.chars() {
            let d = c.is_ascii_digit();
            match out.last_mut() {
                Some((ld, t)) if *ld == d => t.push(c),
                _ => out.push((d, c.to_string())),
            }
        }
        out
    };
    let (x, y) = (split(a), split(b));
    for ((dx, tx), (dy, ty)) in x.iter().zip(&y) {
        let o = if *dx && *dy {
            let (tx, ty) = (tx.trim_start_matches('0'), ty.trim_start_matches('0'));
            tx.len().cmp(&ty.len()).then_with(|| tx.cmp(ty))
        } else {
            tx.cmp(ty)
        };
        if o.is_ne() {
            return o;
        }
    }
    x.len().cmp(&y.len())
}

/// Reads and merges shard files (see [`merge_tables`]).
pub fn merge_files(files: &[PathBuf], opts: &MergeOptions) -> Result<Merged, MergeError> {
    let tables = files
        .iter()
        .map(|f| read_table(f))
        .collect::<Result<Vec<_>, _>>()?;
    merge_tables(&tables, opts)
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, flushed to disk,
/// then renamed over `path`, so readers see the old file or the whole new one, never a part.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other(format!("{}: not a file name", path.display())))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        crate::output::replace_file(&tmp, path)
    })();
    if result.is_err() {
        std::fs::remove_file(&tmp).ok();
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(name: &str, text: &str) -> Table {
        parse_table(Path::new(name), text.as_bytes()).unwrap()
    }

    const H: &str = "sweep,omega,freq_hz,A(v(c))\n";

    #[test]
    fn fresp_rows_in_sweep_order_bytes_kept() {
        let a = table("a", &format!("{H}up,1,0.16,\"2\"\ndown,3,0.48,4\n"));
        let b = table("b", &format!("{H}down,1,0.16,5\nup,3,0.48,6\r\n"));
        let m = merge_tables(&[a, b], &MergeOptions::default()).unwrap();
        assert_eq!(
            String::from_utf8(m.bytes).unwrap(),
            format!("{H}up,1,0.16,\"2\"\nup,3,0.48,6\r\ndown,3,0.48,4\ndown,1,0.16,5\n")
        );
    }

    #[test]
    fn rejects_duplicates_conflicts_and_gaps() {
        let a = table("a", "sample,x\n0,1\n1,2\n");
        let b = table("b", "sample,x\n1,2\n");
        let e = merge_tables(&[a.clone(), b], &MergeOptions::default()).unwrap_err();
        assert!(
            e.0.starts_with("duplicate row for index 1: a:3 and b:2"),
            "{e}"
        );
        let c = table("c", "sample,x\n1,9\n");
        let e = merge_tables(&[a.clone(), c], &MergeOptions::default()).unwrap_err();
        assert!(e.0.starts_with("conflicting rows for index 1"), "{e}");
        let d = table("d", "sample,x\n3,4\n");
        let e = merge_tables(&[a.clone(), d.clone()], &MergeOptions::default()).unwrap_err();
        assert!(
            e.0.starts_with("missing 1 samples: 2 (expected 0..4)"),
            "{e}"
        );
        let opts = MergeOptions {
            expect_rows: Some(6),
        };
        let e = merge_tables(&[a, d], &opts).unwrap_err();
        assert!(e.0.starts_with("missing 3 samples: 2, 4, 5"), "{e}");
    }

    #[test]
    fn rejects_bad_files() {
        let p = Path::new("s.csv");
        let torn = parse_table(p, b"sample,x\n0,1\n1,2").unwrap_err();
        assert!(torn.0.contains("incomplete"), "{torn}");
        let short = parse_table(p, b"sample,x\n0,1\n1\n").unwrap_err();
        assert!(short.0.starts_with("s.csv:3:"), "{short}");
        let unknown = parse_table(p, b"time,v(a)\n0,1\n").unwrap_err();
        assert!(unknown.0.contains("cannot tell how to order"), "{unknown}");
        let sweep = parse_table(p, b"sweep,omega\nsideways,1\n").unwrap_err();
        assert!(sweep.0.contains("neither 'up' nor 'down'"), "{sweep}");
        let a = table("a", "sample,x\n0,1\n");
        let b = table("b", "sample,y\n1,1\n");
        let e = merge_tables(&[a, b], &MergeOptions::default()).unwrap_err();
        assert!(
            e.0.contains("different headers (column 2: 'x' vs 'y')"),
            "{e}"
        );
    }

    #[test]
    fn fresp_sweeps_must_cover_the_same_grid() {
        let a = table("a", &format!("{H}up,1,0,0\nup,2,0,0\ndown,2,0,0\n"));
        let e = merge_tables(&[a], &MergeOptions::default()).unwrap_err();
        assert!(
            e.0.starts_with("the down sweep is missing omega = 1e0"),
            "{e}"
        );
    }

    #[test]
    fn natural_order_of_names() {
        let mut v = vec!["shard-10.csv", "shard-2.csv", "shard-1.csv"];
        v.sort_by(|a, b| natural_cmp(a, b));
        assert_eq!(v, ["shard-1.csv", "shard-2.csv", "shard-10.csv"]);
    }
}
