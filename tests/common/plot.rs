//! Checks shared by the plot tests: PNG header, SVG structure, temp paths.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// A fresh directory for one test's files.
pub fn tmp_dir(test: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("plot_tests")
        .join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Checks the PNG signature and returns the IHDR width and height.
pub fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(b.len() > 33, "{}: too short for a PNG", path.display());
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: no PNG signature",
        path.display()
    );
    assert_eq!(
        &b[12..16],
        b"IHDR",
        "{}: first chunk is not IHDR",
        path.display()
    );
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    (w, h)
}

/// Checks a PNG of `w`×`h` with real content (a blank image compresses to
/// a few kilobytes; one with axes, text and curves does not).
pub fn check_png(path: &Path, w: u32, h: u32) {
    assert_eq!(png_size(path), (w, h), "{}", path.display());
    let len = std::fs::metadata(path).unwrap().len();
    assert!(len > 10_000, "{}: only {len} bytes", path.display());
}

/// Parses an SVG, checks its `<svg>` root and size, and returns all its text.
pub fn svg_text(path: &Path, w: u32, h: u32) -> String {
    let s = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let doc = roxmltree::Document::parse(&s)
        .unwrap_or_else(|e| panic!("{}: not XML: {e}", path.display()));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg", "{}", path.display());
    assert_eq!(root.attribute("width"), Some(w.to_string().as_str()));
    assert_eq!(root.attribute("height"), Some(h.to_string().as_str()));
    let shapes = root
        .descendants()
        .filter(|n| {
            matches!(
                n.tag_name().name(),
                "polyline" | "path" | "line" | "rect" | "circle" | "polygon"
            )
        })
        .count();
    assert!(shapes > 20, "{}: only {shapes} shapes", path.display());
    root.descendants()
        .filter(|n| n.is_text())
        .filter_map(|n| n.text())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Asserts that `text` holds every one of `want`.
pub fn has_all(text: &str, want: &[&str]) {
    for w in want {
        assert!(text.contains(w), "'{w}' not found in the SVG text:\n{text}");
    }
}
