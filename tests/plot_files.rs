//! The plotting library writes valid PNG and SVG files of the requested size,
//! with the axis labels, legends and markers expected.

mod plot_support;

use plot_support::{check_png, has_all, svg_text, tmp_dir};
use resona::plot::{
    self, CurveStyle, Direction, FreqAxis, OverlayCurve, PlotError, PlotOptions, ResponseCurve,
};

fn sine(n: usize, f: f64, a: f64) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-5).collect();
    let y = t
        .iter()
        .map(|t| a * (2.0 * std::f64::consts::PI * f * t).sin())
        .collect();
    (t, y)
}

/// An up sweep that drops off its upper branch and a down sweep that jumps up.
fn duffing_sweeps() -> Vec<ResponseCurve> {
    let w: Vec<f64> = (0..40).map(|i| 600.0 + 25.0 * i as f64).collect();
    let upper = |x: f64| 0.2 + 1.5 * ((x - 600.0) / 700.0).powi(2);
    let lower = |x: f64| 0.3 * 1000.0 / x;
    let up: Vec<f64> = w
        .iter()
        .map(|&x| if x <= 1300.0 { upper(x) } else { lower(x) })
        .collect();
    let wd: Vec<f64> = w.iter().rev().copied().collect();
    let down: Vec<f64> = wd
        .iter()
        .map(|&x| if x >= 1100.0 { lower(x) } else { upper(x) })
        .collect();
    let mut stable = vec![true; w.len()];
    stable[3] = false;
    vec![
        ResponseCurve {
            label: "A(v(x1.v)), up sweep".into(),
            direction: Some(Direction::Up),
            omega: w,
            amplitude: up,
            stable: Some(stable),
            non_periodic: None,
        },
        ResponseCurve {
            label: "A(v(x1.v)), down sweep".into(),
            direction: Some(Direction::Down),
            omega: wd,
            amplitude: down,
            stable: None,
            non_periodic: None,
        },
    ]
}

#[test]
fn waveforms_png_has_the_requested_size() {
    let d = tmp_dir("waveforms_png");
    let (t, y1) = sine(500, 1000.0, 1.0);
    let (_, y2) = sine(500, 2000.0, 0.5);
    let series = [("v(v1)", y1.as_slice()), ("v(v2)", y2.as_slice())];
    let p = d.join("w.png");
    plot::waveforms(
        &p,
        "two sines",
        &t,
        &series,
        None,
        None,
        &PlotOptions::default(),
    )
    .unwrap();
    check_png(&p, 1200, 800);
    let small = PlotOptions {
        width: 640,
        height: 480,
        log_y: false,
    };
    let p = d.join("small.PNG");
    plot::waveforms(&p, "small", &t, &series, None, None, &small).unwrap();
    check_png(&p, 640, 480);
}

#[test]
fn waveforms_svg_names_axes_and_series() {
    let d = tmp_dir("waveforms_svg");
    let (t, y) = sine(300, 1000.0, 2.0);
    let p = d.join("w.svg");
    plot::waveforms(
        &p,
        "drive",
        &t,
        &[("v(drive)", &y)],
        None,
        None,
        &PlotOptions::default(),
    )
    .unwrap();
    let text = svg_text(&p, 1200, 800);
    has_all(&text, &["time (s)", "voltage (V)", "drive", "v(drive)"]);
    let p = d.join("labels.svg");
    plot::waveforms(
        &p,
        "",
        &t,
        &[("i(vdrv)", &y)],
        Some("t (ms)"),
        Some("current (A)"),
        &PlotOptions::default(),
    )
    .unwrap();
    has_all(&svg_text(&p, 1200, 800), &["t (ms)", "current (A)"]);
}

#[test]
fn frequency_response_marks_sweeps_jumps_and_unstable_points() {
    let d = tmp_dir("response");
    let curves = duffing_sweeps();
    assert_eq!(plot::find_jumps(&curves[0].amplitude), vec![28]);
    assert_eq!(plot::find_jumps(&curves[1].amplitude), vec![19]);
    let p = d.join("r.png");
    plot::frequency_response(
        &p,
        "Duffing",
        &curves,
        FreqAxis::Omega,
        None,
        &PlotOptions::default(),
    )
    .unwrap();
    check_png(&p, 1200, 800);
    let p = d.join("r.svg");
    plot::frequency_response(
        &p,
        "Duffing",
        &curves,
        FreqAxis::Omega,
        None,
        &PlotOptions::default(),
    )
    .unwrap();
    has_all(
        &svg_text(&p, 1200, 800),
        &[
            "ω (rad/s)",
            "amplitude (V, peak)",
            "A(v(x1.v)), up sweep",
            "A(v(x1.v)), down sweep",
            "jump",
            "unstable (hollow)",
        ],
    );
    let p = d.join("rc.svg");
    plot::frequency_response(
        &p,
        "",
        &curves,
        FreqAxis::OmegaRc,
        Some(plot::Q_LABEL),
        &PlotOptions::default(),
    )
    .unwrap();
    has_all(
        &svg_text(&p, 1200, 800),
        &["ω·RC (dimensionless)", "Q = A/f"],
    );
    let p = d.join("hz.svg");
    let log = PlotOptions {
        log_y: true,
        ..PlotOptions::default()
    };
    plot::frequency_response(&p, "", &curves, FreqAxis::Hz, None, &log).unwrap();
    has_all(&svg_text(&p, 1200, 800), &["f (Hz)"]);
}

#[test]
fn overlay_draws_lines_and_markers() {
    let d = tmp_dir("overlay");
    let (t, y) = sine(200, 1000.0, 1.0);
    let ode: Vec<f64> = y.iter().map(|v| v * 0.98).collect();
    let curves = vec![
        OverlayCurve {
            label: "circuit".into(),
            x: t.clone(),
            y,
            style: CurveStyle::Line,
            non_periodic: None,
        },
        OverlayCurve {
            label: "ODE".into(),
            x: t.iter().step_by(5).copied().collect(),
            y: ode.iter().step_by(5).copied().collect(),
            style: CurveStyle::Markers,
            non_periodic: None,
        },
    ];
    let p = d.join("o.svg");
    plot::overlay(
        &p,
        "circuit against ODE",
        &curves,
        None,
        None,
        &PlotOptions::default(),
    )
    .unwrap();
    let s = std::fs::read_to_string(&p).unwrap();
    assert!(
        s.matches("<circle").count() >= 40,
        "markers drawn as circles"
    );
    has_all(
        &svg_text(&p, 1200, 800),
        &["circuit", "ODE", "circuit against ODE"],
    );
    let p = d.join("o.png");
    plot::overlay(
        &p,
        "circuit against ODE",
        &curves,
        None,
        None,
        &PlotOptions::default(),
    )
    .unwrap();
    check_png(&p, 1200, 800);
}

#[test]
fn histogram_marks_mean_and_sigma() {
    let d = tmp_dir("histogram");
    // A deterministic bell-ish sample: sums of a low-discrepancy sequence.
    let values: Vec<f64> = (0..2000)
        .map(|i| {
            let u = |k: f64| ((i as f64 + 1.0) * k).fract();
            1.0 + 0.05 * (u(0.618_034) + u(0.414_214) + u(0.732_051) - 1.5)
        })
        .collect();
    let p = d.join("h.png");
    plot::histogram(
        &p,
        "resonance frequency",
        &values,
        30,
        "ω0 (rad/s)",
        &PlotOptions::default(),
    )
    .unwrap();
    check_png(&p, 1200, 800);
    let p = d.join("h.svg");
    plot::histogram(
        &p,
        "resonance frequency",
        &values,
        30,
        "f0 (Hz)",
        &PlotOptions::default(),
    )
    .unwrap();
    has_all(
        &svg_text(&p, 1200, 800),
        &["f0 (Hz)", "count", "mean = ", "mean ± σ", "2000 values"],
    );
    let (edges, counts) = plot::bin_counts(&values, 30);
    assert_eq!(edges.len(), 31);
    assert_eq!(counts.iter().sum::<usize>(), 2000);
}

#[test]
fn unknown_extension_is_an_error_and_writes_nothing() {
    let d = tmp_dir("unknown_ext");
    let (t, y) = sine(10, 1000.0, 1.0);
    for name in ["w.pdf", "w", "w.png.txt"] {
        let p = d.join(name);
        let e = plot::waveforms(
            &p,
            "",
            &t,
            &[("v(a)", &y)],
            None,
            None,
            &PlotOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(e, PlotError::UnknownFormat(_)), "{e:?}");
        let msg = e.to_string();
        assert!(
            msg.contains("unknown plot format") && msg.contains(".png or .svg"),
            "{msg}"
        );
        assert!(!p.exists());
    }
}

#[test]
fn bad_data_is_reported() {
    let d = tmp_dir("bad_data");
    let p = d.join("x.png");
    let o = PlotOptions::default();
    let e = plot::waveforms(&p, "", &[0.0, 1.0], &[("v(a)", &[1.0])], None, None, &o).unwrap_err();
    assert!(
        e.to_string()
            .contains("'v(a)' has 1 values for 2 time points"),
        "{e}"
    );
    let e = plot::waveforms(&p, "", &[0.0, 1.0], &[], None, None, &o).unwrap_err();
    assert!(e.to_string().contains("no series"), "{e}");
    let log = PlotOptions {
        log_y: true,
        ..PlotOptions::default()
    };
    let e = plot::waveforms(
        &p,
        "",
        &[0.0, 1.0],
        &[("v(a)", &[-1.0, 0.0])],
        None,
        None,
        &log,
    )
    .unwrap_err();
    assert!(e.to_string().contains("logarithmic"), "{e}");
    let e = plot::histogram(&p, "", &[f64::NAN], 10, "x", &o).unwrap_err();
    assert!(e.to_string().contains("no finite values"), "{e}");
    // A single point and NaNs still plot.
    plot::waveforms(
        &p,
        "",
        &[0.0, 1.0, 2.0],
        &[("v(a)", &[f64::NAN, 1.0, f64::NAN])],
        None,
        None,
        &o,
    )
    .unwrap();
    check_png(&p, 1200, 800);
}
