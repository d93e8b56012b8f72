//! The journals of resumable campaigns: finished units written next to the output file
//! (`FILE.partial` next to `-o FILE`) as they finish, so that a run killed at any moment keeps
//! them, and read back by a resumed run. The final file is written atomically at the end and
//! the journal removed ([`write_output`]).
//!
//! Two record formats, each unchanged since it was introduced:
//!
//! **Frequency responses** ([`SweepJournal`]): plain text, one record per line, each synced to
//! disk as it is written:
//!
//! ```text
//! resona-fresp-journal v1<TAB>netlist=<hash><TAB><options>
//! p<TAB><unit><TAB><index><TAB><csv row><TAB><x0><TAB><state0>[<TAB><spectrum>]<TAB><checksum>
//! ```
//!
//! `<hash>` is [`Deck::input_hash`](crate::netlist::Deck::input_hash): the content of the
//! netlist and of every file it includes, and the version of resona. `<options>` is every
//! setting that decides the rows. A point record holds the work unit, the point's sweep-order
//! index, its output row (fields joined by `,`; no field contains a comma) and the start of the
//! next point — the orbit's solution and device state at t = 0, each f64 as the 16 hex digits of
//! its bits so that it reads back exactly; both empty when the next point starts from the
//! operating point (a failed first point); harmonic balance adds the spectrum as `K n
//! coefficients…`. `<checksum>` is the FNV-1a hash of the line before it. A last line without
//! its newline or with a wrong checksum is a torn write: resuming drops it and continues from
//! the record before; a damaged record before the last is an error.
//!
//! **Monte Carlo** ([`UnitJournal`]): CSV lines, flushed as each unit finishes: the
//! campaign's fingerprint (`# resona mc`, `netlist=…`, `inputs=<hash>`, `resona=<version>`, the
//! settings), the output's header, then one output row per finished unit, in the order they
//! finished. A last line without its newline is dropped on resuming; the journal is then
//! rewritten with the intact rows of the units this run owns, sorted by unit.

use crate::analysis::Spectrum;
use crate::campaign::fresp::OrbitStart;
use std::hash::Hasher;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

/// The journal of finished units next to the output file `out`: `out` with `.partial`
/// appended (`fresp.csv` → `fresp.csv.partial`).
pub fn journal_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".partial");
    PathBuf::from(s)
}

/// Writes the finished output `out` atomically (a temporary file `out.tmp` synced, then
/// renamed over `out`) and removes its journal.
pub fn write_output(out: &Path, bytes: &[u8]) -> Result<(), String> {
    let mut tmp = out.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let mut f = std::fs::File::create(&tmp)
            .map_err(|e| format!("cannot create {}: {e}", tmp.display()))?;
        f.write_all(bytes)
            .and_then(|_| f.sync_all())
            .map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    }
    crate::output::replace_file(&tmp, out)
        .map_err(|e| format!("cannot rename {} to {}: {e}", tmp.display(), out.display()))?;
    std::fs::remove_file(journal_path(out)).ok();
    Ok(())
}

/// FNV-1a (64-bit) of `bytes`, as 16 hex digits.
pub fn hash_hex(bytes: &[u8]) -> String {
    let mut h = fnv::FnvHasher::default();
    h.write(bytes);
    format!("{:016x}", h.finish())
}

/// An open journal file, appended to as units finish.
#[derive(Debug)]
struct Appender {
    path: PathBuf,
    file: std::fs::File,
    /// Sync every record to disk (else flush it to the operating system only).
    sync: bool,
}

impl Appender {
    /// Starts the journal `path` with `head` (replacing any old one).
    fn create(path: &Path, head: &str, sync: bool) -> Result<Appender, String> {
        let mut file = std::fs::File::create(path)
            .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        file.write_all(head.as_bytes())
            .and_then(|_| if sync { file.sync_data() } else { file.flush() })
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(Appender {
            path: path.to_path_buf(),
            file,
            sync,
        })
    }

    /// Reopens the journal `path`, cut to its first `keep` bytes, to append to it.
    fn reopen(path: &Path, keep: u64, sync: bool) -> Result<Appender, String> {
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        file.set_len(keep)
            .map_err(|e| format!("cannot truncate {}: {e}", path.display()))?;
        file.seek(std::io::SeekFrom::End(0))
            .map_err(|e| format!("cannot seek {}: {e}", path.display()))?;
        Ok(Appender {
            path: path.to_path_buf(),
            file,
            sync,
        })
    }

    fn append(&mut self, line: &str) -> Result<(), String> {
        let sync = self.sync;
        let f = &mut self.file;
        f.write_all(line.as_bytes())
            .and_then(|_| if sync { f.sync_data() } else { f.flush() })
            .map_err(|err| format!("cannot write the journal {}: {err}", self.path.display()))
    }
}

const SWEEP_MAGIC: &str = "resona-fresp-journal v1";

/// What identifies a frequency-response run: the netlist's content and the options.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepIdentity {
    /// [`Deck::input_hash`](crate::netlist::Deck::input_hash) of the netlist.
    pub netlist_hash: String,
    /// Settings that decide the rows, one line without tabs.
    pub options: String,
}

impl SweepIdentity {
    fn header(&self) -> String {
        format!(
            "{SWEEP_MAGIC}\tnetlist={}\t{}\n",
            self.netlist_hash, self.options
        )
    }
}

/// One finished frequency point.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRecord {
    /// Work-unit number.
    pub unit: usize,
    /// Sweep-order index of the point.
    pub index: usize,
    /// The point's CSV row.
    pub row: Vec<String>,
    /// The guess of the sweep's next point (`None`: the operating point).
    pub start: Option<OrbitStart>,
}

fn hex_list(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| format!("{:016x}", x.to_bits())).collect();
    s.join(" ")
}

fn parse_hex_list(s: &str) -> Option<Vec<f64>> {
    if s.is_empty() {
        return Some(Vec::new());
    }
    s.split(' ')
        .map(|t| {
            (t.len() == 16)
                .then(|| u64::from_str_radix(t, 16).ok().map(f64::from_bits))
                .flatten()
        })
        .collect()
}

impl SweepRecord {
    fn line(&self) -> String {
        let (x0, state0) = match &self.start {
            Some(s) => (hex_list(&s.x0), hex_list(&s.state0)),
            None => (String::new(), String::new()),
        };
        let mut body = format!(
            "p\t{}\t{}\t{}\t{x0}\t{state0}",
            self.unit,
            self.index,
            self.row.join(","),
        );
        // Harmonic balance: the spectrum as "K n coefficients…".
        if let Some(sp) = self.start.as_ref().and_then(|s| s.spectrum.as_ref()) {
            body.push_str(&format!(
                "\t{} {} {}",
                sp.harmonics(),
                sp.unknowns(),
                hex_list(sp.coefficients())
            ));
        }
        let sum = hash_hex(body.as_bytes());
        format!("{body}\t{sum}\n")
    }

    /// Parses one line (without its newline); `None` if it is not a whole,
    /// intact record.
    fn parse(line: &str) -> Option<SweepRecord> {
        let (body, sum) = line.rsplit_once('\t')?;
        if hash_hex(body.as_bytes()) != sum {
            return None;
        }
        let f: Vec<&str> = body.split('\t').collect();
        if !(f.len() == 6 || f.len() == 7) || f[0] != "p" {
            return None;
        }
        let spectrum = match f.get(6) {
            None => None,
            Some(t) => {
                let mut it = t.splitn(3, ' ');
                let k: usize = it.next()?.parse().ok()?;
                let n: usize = it.next()?.parse().ok()?;
                let coef = parse_hex_list(it.next().unwrap_or(""))?;
                Some(Spectrum::from_coefficients(k, n, coef)?)
            }
        };
        let (x0, state0) = (parse_hex_list(f[4])?, parse_hex_list(f[5])?);
        // A solution always holds the ground: none means no start.
        let start = (!x0.is_empty()).then_some(OrbitStart {
            x0,
            state0,
            spectrum,
        });
        Some(SweepRecord {
            unit: f[1].parse().ok()?,
            index: f[2].parse().ok()?,
            row: f[3].split(',').map(String::from).collect(),
            start,
        })
    }
}

/// The open journal of a frequency-response run, appended to as points finish.
#[derive(Debug)]
pub struct SweepJournal(Appender);

impl SweepJournal {
    /// Starts a new journal at `path` (replacing any old one).
    pub fn create(path: &Path, id: &SweepIdentity) -> Result<SweepJournal, String> {
        Appender::create(path, &id.header(), true).map(SweepJournal)
    }

    /// Opens the journal at `path` of the run `id` to continue it: returns
    /// it with its intact records. A torn last record is cut off; a journal of
    /// another run (other netlist or options) is an error saying what differs.
    pub fn resume(
        path: &Path,
        id: &SweepIdentity,
    ) -> Result<(SweepJournal, Vec<SweepRecord>), String> {
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let text = String::from_utf8_lossy(&bytes);
        let bad = |what: &str| {
            format!(
                "cannot resume from {}: {what}; delete it (or drop --resume) to start over",
                path.display()
            )
        };
        let Some(first_end) = text.find('\n') else {
            return Err(bad("it has no header (not a resona fresp journal)"));
        };
        let header = &text[..first_end];
        let mut parts = header.splitn(3, '\t');
        let (magic, hash, options) = (parts.next(), parts.next(), parts.next());
        if magic != Some(SWEEP_MAGIC) {
            return Err(bad("it is not a resona fresp journal (v1)"));
        }
        if hash != Some(format!("netlist={}", id.netlist_hash).as_str()) {
            return Err(bad(
                "it was written for a different netlist (the netlist, a file it includes, or the version of resona has changed)",
            ));
        }
        if options != Some(id.options.as_str()) {
            return Err(bad(&format!(
                "it was written with other options:\n  journal: {}\n  now:     {}",
                options.unwrap_or(""),
                id.options
            )));
        }
        let mut records = Vec::new();
        let mut keep = first_end + 1;
        let mut rest = &text[first_end + 1..];
        let mut line_no = 1;
        while !rest.is_empty() {
            line_no += 1;
            let Some(end) = rest.find('\n') else {
                break; // torn: no newline
            };
            let line = &rest[..end];
            let after = &rest[end + 1..];
            match SweepRecord::parse(line) {
                Some(e) => {
                    if records
                        .iter()
                        .any(|o: &SweepRecord| o.unit == e.unit && o.index == e.index)
                    {
                        return Err(bad(&format!(
                            "line {line_no} repeats point {} of unit {}",
                            e.index, e.unit
                        )));
                    }
                    records.push(e);
                    keep += end + 1;
                }
                // A damaged last record is a torn write; one in the middle is corruption.
                None if after.is_empty() => break,
                None => return Err(bad(&format!("line {line_no} is damaged"))),
            }
            rest = after;
        }
        let j = Appender::reopen(path, keep as u64, true)?;
        Ok((SweepJournal(j), records))
    }

    /// Appends a finished point and syncs it to disk.
    pub fn append(&mut self, e: &SweepRecord) -> Result<(), String> {
        self.0.append(&e.line())
    }
}

/// One CSV line (`\n`-terminated) of `fields`, quoted as the csv crate quotes.
pub fn csv_line(fields: &[String]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing to memory cannot fail, and the csv crate writes UTF-8 for UTF-8 fields.
    w.write_record(fields).expect("CSV to memory");
    String::from_utf8(w.into_inner().expect("CSV to memory")).expect("UTF-8 fields")
}

/// The open journal of a Monte Carlo campaign: its fingerprint, the output's header, then
/// one output row per finished unit.
#[derive(Debug)]
pub struct UnitJournal(Appender);

/// What a resumed [`UnitJournal`] holds.
#[derive(Debug, Clone, PartialEq)]
pub enum UnitJournalContent {
    /// The fingerprint and header match: the rows (fields) after them, in file order.
    Rows(Vec<Vec<String>>),
    /// Another campaign's journal: its complete lines (fingerprint, header, rows).
    Other(Vec<Vec<String>>),
}

impl UnitJournal {
    /// Starts a new journal at `path`: `fingerprint` and `header` as its first two lines.
    pub fn create(
        path: &Path,
        fingerprint: &[String],
        header: &[String],
    ) -> Result<UnitJournal, String> {
        let head = csv_line(fingerprint) + &csv_line(header);
        Appender::create(path, &head, false).map(UnitJournal)
    }

    /// Reads the complete lines of the journal at `path` (a line cut by a kill is dropped)
    /// and tells whether they belong to the campaign of `fingerprint` and `header`.
    pub fn read(
        path: &Path,
        fingerprint: &[String],
        header: &[String],
    ) -> Result<UnitJournalContent, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read the journal {}: {e}", path.display()))?;
        let complete = match text.rfind('\n') {
            Some(i) => &text[..=i],
            None => "",
        };
        let mut lines = Vec::new();
        for line in complete.lines() {
            let mut r = csv::ReaderBuilder::new()
                .has_headers(false)
                .flexible(true)
                .from_reader(line.as_bytes());
            if let Some(rec) = r.records().next() {
                let rec = rec.map_err(|e| format!("{}: {e}", path.display()))?;
                lines.push(rec.iter().map(String::from).collect::<Vec<String>>());
            }
        }
        if lines.len() < 2 || lines[0] != fingerprint || lines[1] != header {
            return Ok(UnitJournalContent::Other(lines));
        }
        Ok(UnitJournalContent::Rows(lines.split_off(2)))
    }

    /// Rewrites the journal at `path` with `fingerprint`, `header` and `rows`, and opens it to
    /// append to.
    pub fn rewrite(
        path: &Path,
        fingerprint: &[String],
        header: &[String],
        rows: &[Vec<String>],
    ) -> Result<UnitJournal, String> {
        let mut text = csv_line(fingerprint) + &csv_line(header);
        for r in rows {
            text += &csv_line(r);
        }
        std::fs::write(path, &text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Appender::reopen(path, text.len() as u64, false).map(UnitJournal)
    }

    /// Appends a finished unit's row.
    pub fn append(&mut self, row: &[String]) -> Result<(), String> {
        self.0.append(&csv_line(row))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(unit: usize, index: usize) -> SweepRecord {
        SweepRecord {
            unit,
            index,
            row: vec!["up".into(), "1.5e3".into(), "true".into()],
            // No start (a failed first point) on unit 2.
            start: (unit != 2).then(|| OrbitStart {
                x0: vec![0.0, -1.0 / 3.0, 1e-300, f64::MIN_POSITIVE],
                state0: vec![std::f64::consts::PI, -0.0],
                // Harmonic balance's spectrum on one unit, none on the other.
                spectrum: (unit == 1)
                    .then(|| Spectrum::from_coefficients(1, 1, vec![0.5, -1e-300, 3.0]).unwrap()),
            }),
        }
    }

    #[test]
    fn records_round_trip_exactly_and_torn_tails_are_dropped() {
        let dir = std::env::temp_dir().join(format!("resona-journal-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("j.partial");
        let id = SweepIdentity {
            netlist_hash: hash_hex(b"netlist"),
            options: "steps=10".into(),
        };
        let mut j = SweepJournal::create(&path, &id).unwrap();
        j.append(&entry(0, 0)).unwrap();
        j.append(&entry(1, 4)).unwrap();
        j.append(&entry(2, 0)).unwrap();
        drop(j);
        // A torn third record: half a line, no newline.
        let third = entry(0, 1).line();
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(&third.as_bytes()[..third.len() / 2]).unwrap();
        drop(f);
        let (mut j, got) = SweepJournal::resume(&path, &id).unwrap();
        assert_eq!(got, [entry(0, 0), entry(1, 4), entry(2, 0)]);
        let x0 = |e: &SweepRecord| e.start.as_ref().unwrap().x0.clone();
        for (a, b) in x0(&got[0]).iter().zip(&x0(&entry(0, 0))) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(got[2].start, None);
        j.append(&entry(0, 1)).unwrap();
        drop(j);
        let (_, got) = SweepJournal::resume(&path, &id).unwrap();
        assert_eq!(got, [entry(0, 0), entry(1, 4), entry(2, 0), entry(0, 1)]);
        // Another run's options or netlist: refused, saying what differs.
        let other = SweepIdentity {
            options: "steps=20".into(),
            ..id.clone()
        };
        let e = SweepJournal::resume(&path, &other).err().unwrap();
        assert!(e.contains("other options") && e.contains("steps=20"), "{e}");
        let other = SweepIdentity {
            netlist_hash: hash_hex(b"changed"),
            ..id
        };
        let e = SweepJournal::resume(&path, &other).err().unwrap();
        assert!(e.contains("different netlist"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
