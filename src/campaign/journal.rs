//! The journal of a frequency-response run (`FILE.partial` next to `-o FILE`).
//!
//! Plain text, one record per line, appended and synced as each point
//! finishes so that a run killed at any moment keeps every finished point:
//!
//! ```text
//! resona-fresp-journal v1<TAB>netlist=<hash><TAB><options>
//! p<TAB><unit><TAB><index><TAB><csv row><TAB><x0><TAB><state0><TAB><checksum>
//! ```
//!
//! `<hash>` is [`Deck::input_hash`](resona::netlist::Deck::input_hash): the
//! content of the netlist and of every file it includes, and the version of
//! resona. `<options>` is every setting that decides the rows. A point
//! record holds the work unit, the point's sweep-order index, its output row
//! (fields joined by `,`; no field contains a comma) and the start of the
//! next point — the orbit's solution and device state at t = 0, each f64 as
//! the 16 hex digits of its bits so that it reads back exactly; both empty
//! when the next point starts from the operating point (a failed first
//! point). `<checksum>` is the FNV-1a hash
//! of the line before it. A last line without its newline or with a wrong
//! checksum is a torn write: resuming drops it and continues from the record
//! before.

use resona::analysis::Spectrum;
use resona::fresp::OrbitStart;
use std::hash::Hasher;
use std::io::Write;
use std::path::{Path, PathBuf};

const MAGIC: &str = "resona-fresp-journal v1";

/// FNV-1a (64-bit) of `bytes`, as 16 hex digits.
pub fn hash_hex(bytes: &[u8]) -> String {
    let mut h = fnv::FnvHasher::default();
    h.write(bytes);
    format!("{:016x}", h.finish())
}

/// What identifies a run: the netlist's content and the options.
#[derive(Clone, Debug, PartialEq)]
pub struct RunIdentity {
    /// [`Deck::input_hash`](resona::netlist::Deck::input_hash) of the netlist.
    pub netlist_hash: String,
    /// Settings that decide the rows, one line without tabs.
    pub options: String,
}

impl RunIdentity {
    fn header(&self) -> String {
        format!("{MAGIC}\tnetlist={}\t{}\n", self.netlist_hash, self.options)
    }
}

/// One finished point.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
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

impl Entry {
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
    fn parse(line: &str) -> Option<Entry> {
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
        Some(Entry {
            unit: f[1].parse().ok()?,
            index: f[2].parse().ok()?,
            row: f[3].split(',').map(String::from).collect(),
            start,
        })
    }
}

/// An open journal, appended to as points finish.
pub struct Journal {
    path: PathBuf,
    file: std::fs::File,
}

impl Journal {
    /// Starts a new journal at `path` (replacing any old one).
    pub fn create(path: &Path, id: &RunIdentity) -> Result<Journal, String> {
        let mut file = std::fs::File::create(path)
            .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        file.write_all(id.header().as_bytes())
            .and_then(|_| file.sync_data())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(Journal {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Opens the journal at `path` of the run `id` to continue it: returns
    /// it with its intact records. A torn last record is cut off; a journal of
    /// another run (other netlist or options) is an error saying what differs.
    pub fn resume(path: &Path, id: &RunIdentity) -> Result<(Journal, Vec<Entry>), String> {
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
        if magic != Some(MAGIC) {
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
        let mut entries = Vec::new();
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
            match Entry::parse(line) {
                Some(e) => {
                    if entries
                        .iter()
                        .any(|o: &Entry| o.unit == e.unit && o.index == e.index)
                    {
                        return Err(bad(&format!(
                            "line {line_no} repeats point {} of unit {}",
                            e.index, e.unit
                        )));
                    }
                    entries.push(e);
                    keep += end + 1;
                }
                // A damaged last record is a torn write; one in the middle is corruption.
                None if after.is_empty() => break,
                None => return Err(bad(&format!("line {line_no} is damaged"))),
            }
            rest = after;
        }
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        file.set_len(keep as u64)
            .map_err(|e| format!("cannot truncate {}: {e}", path.display()))?;
        let mut j = Journal {
            path: path.to_path_buf(),
            file,
        };
        use std::io::Seek;
        j.file
            .seek(std::io::SeekFrom::End(0))
            .map_err(|e| format!("cannot seek {}: {e}", path.display()))?;
        Ok((j, entries))
    }

    /// Appends a finished point and syncs it to disk.
    pub fn append(&mut self, e: &Entry) -> Result<(), String> {
        self.file
            .write_all(e.line().as_bytes())
            .and_then(|_| self.file.sync_data())
            .map_err(|err| format!("cannot write the journal {}: {err}", self.path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(unit: usize, index: usize) -> Entry {
        Entry {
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
        let id = RunIdentity {
            netlist_hash: hash_hex(b"netlist"),
            options: "steps=10".into(),
        };
        let mut j = Journal::create(&path, &id).unwrap();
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
        let (mut j, got) = Journal::resume(&path, &id).unwrap();
        assert_eq!(got, [entry(0, 0), entry(1, 4), entry(2, 0)]);
        let x0 = |e: &Entry| e.start.as_ref().unwrap().x0.clone();
        for (a, b) in x0(&got[0]).iter().zip(&x0(&entry(0, 0))) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(got[2].start, None);
        j.append(&entry(0, 1)).unwrap();
        drop(j);
        let (_, got) = Journal::resume(&path, &id).unwrap();
        assert_eq!(got, [entry(0, 0), entry(1, 4), entry(2, 0), entry(0, 1)]);
        // Another run's options or netlist: refused, saying what differs.
        let other = RunIdentity {
            options: "steps=20".into(),
            ..id.clone()
        };
        let e = Journal::resume(&path, &other).err().unwrap();
        assert!(e.contains("other options") && e.contains("steps=20"), "{e}");
        let other = RunIdentity {
            netlist_hash: hash_hex(b"changed"),
            ..id
        };
        let e = Journal::resume(&path, &other).err().unwrap();
        assert!(e.contains("different netlist"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
