//! `resona plot` on what a newcomer plots first: a dense waveform is drawn as
//! its per-pixel-column envelope, a time window selects its steady state, and
//! a frequency response marks where a sweep found no periodic orbit. The
//! SVG output is read back as XML.

use crate::common::plot as plot_support;

use plot_support::tmp_dir;
use std::path::Path;
use std::process::Output;

fn resona(args: &[&str], dir: &Path) -> Output {
    crate::common::resona()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("resona runs")
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The points of every `<polyline>` stroked in `colour` with more than two
/// points (the data; a legend sample has two), as pixel pairs.
fn polylines(svg: &Path, colour: &str) -> Vec<Vec<(i64, i64)>> {
    let text = std::fs::read_to_string(svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.tag_name().name() == "polyline" && n.attribute("stroke") == Some(colour))
        .map(|n| {
            n.attribute("points")
                .unwrap()
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect::<Vec<_>>()
        })
        .filter(|p| p.len() > 2)
        .collect()
}

/// The first curve's colour.
const BLUE: &str = "#1F77B4";

/// 100 periods of a 1 kHz sine over 0.1 s in 100 000 points, the steps
/// alternating between 0.5 and 1.5 µs (as error control makes them uneven).
fn write_dense(path: &Path) {
    let mut s = String::from("time,v(x)\n");
    let mut t = 0.0f64;
    let mut k = 0;
    while t <= 0.1 {
        s += &format!("{t:e},{:e}\n", (2.0 * std::f64::consts::PI * 1e3 * t).sin());
        t += if k % 2 == 0 { 0.5e-6 } else { 1.5e-6 };
        k += 1;
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn a_dense_waveform_is_drawn_as_its_envelope() {
    let dir = tmp_dir("envelope");
    write_dense(&dir.join("dense.csv"));
    ok(&resona(
        &["plot", "dense.csv", "-o", "dense.svg", "-q"],
        &dir,
    ));
    let lines = polylines(&dir.join("dense.svg"), BLUE);
    assert_eq!(lines.len(), 1);
    let line = &lines[0];
    // At most two points per pixel column of a 1200-pixel-wide image, and
    // both extremes of the sine in (nearly) every column: 100 periods in
    // about 1 000 columns, each column holding a tenth of a period.
    assert!(line.len() <= 2 * 1200, "{} points", line.len());
    let (ymin, ymax) = line
        .iter()
        .fold((i64::MAX, i64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let xs: std::collections::BTreeSet<i64> = line.iter().map(|p| p.0).collect();
    assert!(xs.len() > 900, "{} columns", xs.len());
    // Every 12 columns (more than a period) reach both crests.
    let first = *xs.first().unwrap();
    for c in (first..first + 900).step_by(12) {
        let ys: Vec<i64> = line
            .iter()
            .filter(|p| p.0 >= c && p.0 < c + 12)
            .map(|p| p.1)
            .collect();
        assert!(
            ys.contains(&ymin) || ys.iter().any(|y| (y - ymin).abs() <= 1),
            "columns {c}..: {ys:?}"
        );
        assert!(
            ys.contains(&ymax) || ys.iter().any(|y| (y - ymax).abs() <= 1),
            "columns {c}..: {ys:?}"
        );
    }
}

/// y = ⌊t⌋ for t in [0, 10) s: a staircase of ten levels, one per second.
fn write_stairs(path: &Path) {
    let mut s = String::from("time,v(x)\n");
    for k in 0..10_000 {
        let t = k as f64 * 1e-3;
        s += &format!("{t:e},{}\n", t.floor());
    }
    std::fs::write(path, s).unwrap();
}

/// The distinct levels (pixel rows) of the staircase plotted with `window`.
fn levels(dir: &Path, name: &str, window: &[&str]) -> usize {
    let out = format!("{name}.svg");
    let mut args = vec!["plot", "stairs.csv", "-o", &out, "-q"];
    args.extend(window);
    ok(&resona(&args, dir));
    let lines = polylines(&dir.join(&out), BLUE);
    let ys: std::collections::BTreeSet<i64> = lines.iter().flatten().map(|p| p.1).collect();
    ys.len()
}

#[test]
fn time_windows_select_a_stretch_of_the_waveform() {
    let dir = tmp_dir("window");
    write_stairs(&dir.join("stairs.csv"));
    assert_eq!(levels(&dir, "whole", &[]), 10);
    // 7.5 s to 8.5 s: levels 7 and 8.
    assert_eq!(
        levels(&dir, "from-to", &["--from", "7.5", "--to", "8.5"]),
        2
    );
    assert_eq!(levels(&dir, "from", &["--from", "8.5"]), 2);
    // The last half period of T = 1 s (from 9.499 s): level 9 alone; the last
    // 1.5 periods of ω = 2π rad/s (T = 1 s, from 8.499 s): 8 and 9.
    assert_eq!(
        levels(&dir, "last", &["--last-periods", "0.5", "--period", "1"]),
        1
    );
    let omega = format!("{}", 2.0 * std::f64::consts::PI);
    assert_eq!(
        levels(
            &dir,
            "last-omega",
            &["--last-periods", "1.5", "--omega", &omega]
        ),
        2
    );
    // A window with no rows, and a window asked of a frequency response.
    let o = resona(
        &["plot", "stairs.csv", "-o", "none.svg", "--from", "20"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no rows between 2e1 s and inf s (its time runs from 0e0 to 9.99"),
        "{err}"
    );
    std::fs::write(
        dir.join("sweep.csv"),
        "sweep,omega,Q1,stable\nup,1,1,true\nup,2,2,true\n",
    )
    .unwrap();
    let o = resona(&["plot", "sweep.csv", "-o", "sweep.svg", "--to", "1"], &dir);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("a time window (--from, --to, --last-periods) applies to waveforms"),
        "{err}"
    );
}

/// An ODE-style sweep (as `resona duffing` writes it) whose up sweep has no
/// periodic orbit at ω = 1.3, 1.4, 1.5 (Q NaN there, as written), and a
/// point at 1.8 that failed (an `error`).
fn write_sweep(path: &Path, with_stretch: bool) {
    let mut s = String::from("sweep,omega,Q1,stable,periodic,floquet_max,error\n");
    for k in 0..11 {
        let w = 1.0 + 0.1 * f64::from(k);
        let stretch = with_stretch && (3..=5).contains(&k);
        let failed = k == 8;
        let q = if stretch || failed {
            f64::NAN
        } else {
            1.0 / (w - 0.5)
        };
        let err = if failed {
            "timeout: the point exceeded --unit-timeout of 1 s"
        } else {
            ""
        };
        let periodic = !stretch && !failed;
        s += &format!("up,{w},{q},{periodic},{periodic},0.5,{err}\n");
    }
    std::fs::write(path, s).unwrap();
}

/// The shaded rectangles (opacity 0.15) of an SVG, with their fill.
fn shading(svg: &Path) -> Vec<(String, f64, f64)> {
    let text = std::fs::read_to_string(svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.tag_name().name() == "rect" && n.attribute("opacity") == Some("0.15"))
        .map(|n| {
            let num = |a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
            (
                n.attribute("fill").unwrap().to_string(),
                num("x"),
                num("width"),
            )
        })
        .collect()
}

fn texts(svg: &Path) -> String {
    let text = std::fs::read_to_string(svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.is_text())
        .filter_map(|n| n.text())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_non_periodic_stretch_is_shaded_and_in_the_legend() {
    let dir = tmp_dir("non-periodic");
    write_sweep(&dir.join("np.csv"), true);
    write_sweep(&dir.join("all.csv"), false);
    ok(&resona(&["plot", "np.csv", "-o", "np.svg", "-q"], &dir));
    ok(&resona(&["plot", "all.csv", "-o", "all.svg", "-q"], &dir));
    let np = shading(&dir.join("np.svg"));
    // One band, in the up sweep's colour, over 0.3 of the 1.0 ω span: from
    // 1.25 to 1.55, halfway to the neighbouring points. The plot area of a
    // 1200-pixel image is about 1000 pixels wide (with 3 % margins at each
    // end of the axis), so the band is about 280 pixels wide.
    assert_eq!(np.len(), 1, "{np:?}");
    let (fill, _, width) = &np[0];
    assert_eq!(fill, BLUE);
    assert!((250.0..330.0).contains(width), "{np:?}");
    assert!(texts(&dir.join("np.svg")).contains("not periodic, up sweep"));
    // Every point periodic (the failed one only left out): no band, no entry.
    assert!(shading(&dir.join("all.svg")).is_empty());
    assert!(!texts(&dir.join("all.svg")).contains("not periodic"));
    // In an overlay too (one entry for the file's stretch).
    ok(&resona(
        &["plot", "np.csv", "all.csv", "-o", "overlay.svg", "-q"],
        &dir,
    ));
    assert_eq!(shading(&dir.join("overlay.svg")).len(), 1);
    assert!(texts(&dir.join("overlay.svg")).contains("not periodic"));
}
