//! Cooperative cancellation: a deadline or a flag set from another thread
//! stops a long analysis with `SimError::Interrupted`, keeping what it had
//! finished; an analysis interrupted never reports a result in its place.

use resona::analysis::{
    Cancel, HbOptions, PssOptions, Spectrum, System, TransientOptions, harmonic_balance,
    periodic_steady_state, transient,
};
use resona::error::SimError;
use resona::load::load_str;
use std::time::{Duration, Instant};

/// An RC low-pass driven by a sine, 1e10 steps of 1 µs (TSTOP = 1e4 s): hours
/// of work, so only the cancellation can end it within the test.
const LONG_RC: &str = "RC low-pass, a very long transient
V1 in 0 SIN(0 1 1k)
R1 in out 1k
C1 out 0 1u
.tran 1u 1e4 0 1u
.end
";

fn long_rc() -> (System, TransientOptions) {
    let el = load_str(LONG_RC, "long_rc.cir", &[]).unwrap();
    let tran = match &el.analyses[0] {
        resona::elaborate::AnalysisRequest::Tran(t) => t.clone(),
        other => panic!("{other:?}"),
    };
    (System::new(el.circuit, el.options).unwrap(), tran)
}

#[test]
fn a_deadline_stops_a_long_transient_keeping_its_points() {
    let (mut sys, tran) = long_rc();
    sys.set_cancel(Cancel::new().with_deadline(
        Instant::now() + Duration::from_millis(200),
        "timeout: the test's 0.2 s",
    ));
    let mut points = 0usize;
    let mut last_t = 0.0;
    let r = transient(&mut sys, &tran, &mut |t, _| {
        points += 1;
        last_t = t;
        Ok(())
    });
    assert_eq!(
        r.err(),
        Some(SimError::Interrupted {
            reason: "timeout: the test's 0.2 s".into()
        })
    );
    // It returned, with the points before the deadline delivered: some, and
    // far fewer than the 1e10 of the whole run.
    assert!(points > 1 && points < 1_000_000_000, "{points} points");
    assert!(last_t > 0.0 && last_t < 1e4, "stopped at t = {last_t}");
    // The system stays interrupted until a new request is attached.
    assert!(matches!(
        sys.check_cancel(),
        Err(SimError::Interrupted { .. })
    ));
    sys.set_cancel(Cancel::new());
    assert!(sys.check_cancel().is_ok());
}

#[test]
fn a_flag_set_from_another_thread_stops_a_long_transient() {
    let (mut sys, tran) = long_rc();
    let cancel = Cancel::new();
    sys.set_cancel(cancel.clone());
    let setter = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(100));
        cancel.cancel();
    });
    let r = transient(&mut sys, &tran, &mut |_, _| Ok(()));
    setter.join().unwrap();
    assert_eq!(
        r.err(),
        Some(SimError::Interrupted {
            reason: resona::analysis::CANCELLED.into()
        })
    );
}

/// A deadline already past: the periodic steady state (shooting) and
/// harmonic balance return the interruption, not an orbit flagged "not
/// periodic" nor an unconverged solution.
#[test]
fn an_interrupted_steady_state_is_an_error_not_a_result() {
    let past = || Cancel::new().with_deadline(Instant::now(), "timeout: already past");
    let interrupted = Some(SimError::Interrupted {
        reason: "timeout: already past".into(),
    });
    let (mut sys, _) = long_rc();
    sys.set_cancel(past());
    let r = periodic_steady_state(&mut sys, &PssOptions::new(1e-3), None);
    assert_eq!(r.err(), interrupted);
    // From a guess (no operating point to solve first): stopped in the
    // first period.
    sys.set_cancel(Cancel::new());
    let x = vec![0.0; sys.size() + 1];
    let s = sys.state_from(&x);
    sys.set_cancel(past());
    let r = periodic_steady_state(&mut sys, &PssOptions::new(1e-3), Some((&x, &s)));
    assert_eq!(r.err(), interrupted);
    // Harmonic balance from a guess: stopped in its Newton iteration.
    sys.set_cancel(past());
    let guess = Spectrum::constant(&x, 4);
    let r = harmonic_balance(&mut sys, &HbOptions::new(1e-3, 4), Some(&guess));
    assert_eq!(r.err(), interrupted);
}
