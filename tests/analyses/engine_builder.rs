//! Transient engine on circuits built in Rust, against closed forms.

use resona::analysis::{Method, SimOptions, System, TransientOptions, transient};
use resona::circuit::CircuitBuilder;
use resona::devices::{Capacitor, Inductor, Resistor, VoltageSource, Waveform};

/// RC charging from a step: v(t) = 1 − exp(−t/RC). RC = 1 ms.
#[test]
fn rc_step_response() {
    let mut b = CircuitBuilder::new("rc");
    let (a, o) = (b.node("a"), b.node("o"));
    let k = b.branch("v1");
    let step = Waveform::Pulse {
        v1: 0.0,
        v2: 1.0,
        td: 0.0,
        tr: 1e-9,
        tf: 1e-9,
        pw: 1.0,
        per: 0.0,
        np: 0,
    };
    b.add(VoltageSource::new("v1", a, 0, k, 0.0, Some(step)));
    b.add(Resistor::new("r1", a, o, 1e3));
    b.add(Capacitor::new("c1", o, 0, 1e-6, None));
    let opts = SimOptions {
        reltol: 1e-6,
        ..Default::default()
    };
    let mut sys = System::new(b.finish(), opts).unwrap();
    let mut worst: f64 = 0.0;
    let mut n = 0;
    transient(&mut sys, &TransientOptions::new(1e-5, 5e-3), &mut |t, x| {
        let want = if t <= 1e-9 {
            0.0
        } else {
            1.0 - (-(t - 0.5e-9) / 1e-3).exp()
        };
        if t > 1e-6 {
            worst = worst.max((x[o] - want).abs());
        }
        n += 1;
        Ok(())
    })
    .unwrap();
    eprintln!("points {n} worst {worst:e} stats {:?}", sys.stats);
    assert!(worst < 1e-4, "worst error {worst}");
}

/// Series RLC ringing from an initial capacitor voltage: frequency and decay.
#[test]
fn rlc_ringing() {
    for method in [Method::Trapezoidal, Method::Gear] {
        let mut b = CircuitBuilder::new("rlc");
        let (a, m) = (b.node("a"), b.node("m"));
        let kl = b.branch("l1");
        let (r, l, c) = (10.0, 1e-3, 1e-6);
        b.add(Capacitor::new("c1", a, 0, c, Some(1.0)));
        b.add(Resistor::new("r1", a, m, r));
        b.add(Inductor::new("l1", m, 0, kl, l, Some(0.0)));
        let opts = SimOptions {
            reltol: 1e-6,
            method,
            ..Default::default()
        };
        let mut sys = System::new(b.finish(), opts).unwrap();
        let alpha = r / (2.0 * l);
        let w0 = 1.0 / (l * c).sqrt();
        let wd = (w0 * w0 - alpha * alpha).sqrt();
        let mut worst: f64 = 0.0;
        let mut tr = TransientOptions::new(1e-6, 1e-3);
        tr.uic = true;
        transient(&mut sys, &tr, &mut |t, x| {
            let want = (-alpha * t).exp() * ((wd * t).cos() + alpha / wd * (wd * t).sin());
            if t > 2e-5 {
                worst = worst.max((x[a] - want).abs());
            }
            Ok(())
        })
        .unwrap();
        eprintln!("{method:?} worst {worst:e} stats {:?}", sys.stats);
        assert!(worst < 2e-3, "{method:?}: worst error {worst}");
    }
}
