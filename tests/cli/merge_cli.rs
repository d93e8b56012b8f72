//! `resona merge` on Monte-Carlo-shaped and worst-case-shaped CSVs (first column `sample` or
//! `corner`), split the way `--shard I/N` splits them (unit u to shard u mod N + 1), and its
//! refusals.

use std::path::{Path, PathBuf};
use std::process::Output;

fn merge(args: &[&Path]) -> Output {
    let mut c = crate::common::resona();
    c.arg("merge");
    for a in args {
        c.arg(a);
    }
    c.output().unwrap()
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("resona-merge-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A single-machine file: header, then rows 0..n with a quoted error cell in one row.
fn single(first: &str, n: usize) -> String {
    let mut s = format!("{first},r1,x1.c2,f1\n");
    for k in 0..n {
        if k == 7 {
            s.push_str(&format!(
                "{k},1.01e3,9.9e-9,\"error: no convergence, at t = 1e-3\"\n"
            ));
        } else {
            s.push_str(&format!(
                "{k},{}e2,1e-8,{}\n",
                10.0 + k as f64 * 0.01,
                1.0 / (k + 1) as f64
            ));
        }
    }
    s
}

/// Splits `text` into `n` shard files as `--shard I/N` would.
fn split(text: &str, n: usize, d: &Path) -> Vec<PathBuf> {
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let mut parts: Vec<String> = vec![format!("{header}\n"); n];
    for (u, l) in lines.enumerate() {
        parts[u % n].push_str(l);
        parts[u % n].push('\n');
    }
    parts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let f = d.join(format!("shard-{}.csv", i + 1));
            std::fs::write(&f, p).unwrap();
            f
        })
        .collect()
}

#[test]
fn samples_and_corners_merge_to_the_single_file() {
    for first in ["sample", "corner"] {
        let d = dir(first);
        let want = single(first, 23);
        let files = split(&want, 4, &d.join("."));
        let out = d.join("merged.csv");
        // Files in any order, or the directory.
        let mut args: Vec<&Path> = vec![Path::new("-o"), &out];
        args.extend(files.iter().rev().map(PathBuf::as_path));
        let o = merge(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(std::fs::read_to_string(&out).unwrap(), want);
        let sub = d.join("shards");
        std::fs::create_dir_all(&sub).unwrap();
        for f in &files {
            std::fs::rename(f, sub.join(f.file_name().unwrap())).unwrap();
        }
        std::fs::remove_file(&out).unwrap();
        let o = merge(&[Path::new("-o"), &out, &sub]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(std::fs::read_to_string(&out).unwrap(), want);
        std::fs::remove_dir_all(&d).ok();
    }
}

#[test]
fn refuses_missing_duplicate_torn_and_mismatched_shards() {
    let d = dir("refuse");
    let files = split(&single("sample", 12), 3, &d);
    let out = d.join("merged.csv");
    let o_ = Path::new("-o");
    let stderr = |o: &Output| String::from_utf8_lossy(&o.stderr).into_owned();

    // Shard 2 of 3 missing: samples 1, 4, 7, 10 are gaps below the largest index present.
    let o = merge(&[o_, &out, &files[0], &files[2]]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("missing 4 samples: 1, 4, 7, 10 "),
        "{}",
        stderr(&o)
    );
    // Shard 3 missing: its last sample 11 is a missing tail, seen only with --expect-rows.
    let o = merge(&[
        o_,
        &out,
        &files[0],
        &files[1],
        Path::new("--expect-rows"),
        Path::new("12"),
    ]);
    assert!(
        stderr(&o).contains("missing 4 samples: 2, 5, 8, 11"),
        "{}",
        stderr(&o)
    );
    // The same file twice.
    let o = merge(&[o_, &out, &files[0], &files[1], &files[2], &files[1]]);
    assert!(
        stderr(&o).contains("duplicate row for index 1"),
        "{}",
        stderr(&o)
    );
    // A row of another run.
    let other = d.join("other.csv");
    std::fs::write(&other, "sample,r1,x1.c2,f1\n4,1,1,1\n").unwrap();
    let o = merge(&[o_, &out, &files[0], &files[1], &files[2], &other]);
    assert!(
        stderr(&o).contains("conflicting rows for index 4"),
        "{}",
        stderr(&o)
    );
    // Another header.
    std::fs::write(&other, "sample,r2,x1.c2,f1\n").unwrap();
    let o = merge(&[o_, &out, &files[0], &other]);
    assert!(
        stderr(&o).contains("different headers (column 2: 'r1' vs 'r2')"),
        "{}",
        stderr(&o)
    );
    // A torn last line.
    let text = std::fs::read_to_string(&files[2]).unwrap();
    std::fs::write(&files[2], &text[..text.len() - 3]).unwrap();
    let o = merge(&[o_, &out, &files[0], &files[1], &files[2]]);
    assert!(
        stderr(&o).contains("incomplete (torn write)"),
        "{}",
        stderr(&o)
    );
    // Writing over an input.
    let o = merge(&[o_, &files[0], &files[0], &files[1]]);
    assert!(stderr(&o).contains("is also an input"), "{}", stderr(&o));
    assert!(!out.exists(), "no output after a refusal");
    std::fs::remove_dir_all(&d).ok();
}
