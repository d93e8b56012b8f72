//! One period of the circuit integrated on a fixed step grid or under
//! truncation-error control.

use super::{PssOptions, System, integration_failed};
use crate::analysis::options::Tolerances;
use crate::analysis::tran::{TransientOptions, TransientStart, transient_with};
use crate::error::SimError;

pub(super) struct PeriodResult {
    pub(super) x_end: Vec<f64>,
    pub(super) state_end: Vec<f64>,
    pub(super) times: Vec<f64>,
    pub(super) samples: Vec<Vec<f64>>,
}

/// Integrates one period from (`x`, `state`) on the steps of `o`.
pub(super) fn one_period(
    sys: &mut System,
    o: &PssOptions,
    x: &[f64],
    state: &[f64],
    record: bool,
) -> Result<PeriodResult, SimError> {
    let h = o.period / o.steps as f64;
    let tr = TransientOptions {
        tstep: h,
        tstop: o.period,
        tstart: 0.0,
        tmax: Some(h),
        uic: false,
        ic: Vec::new(),
        grid: o.grid.clone(),
    };
    let start = TransientStart::State {
        x: x.to_vec(),
        state: state.to_vec(),
    };
    let mut times = Vec::new();
    let mut samples = Vec::new();
    let tol = o.inner_tolerances(sys);
    let res = transient_with(sys, &tr, &start, tol, &mut |t, xx| {
        if record {
            times.push(t);
            samples.push(xx.to_vec());
        }
        Ok(())
    })?;
    // The t = 0 sample is the start guess, not a solution; on a periodic orbit
    // the solution at t = 0 is the one at t = T.
    if let Some(first) = samples.first_mut() {
        first.copy_from_slice(&res.final_x);
    }
    Ok(PeriodResult {
        x_end: res.final_x,
        state_end: sys.accepted_state().to_vec(),
        times,
        samples,
    })
}

/// The step ends of one period integrated from (`x`, `state`) under the
/// netlist's truncation-error control (`netlist`: its tolerances), the
/// largest step T/steps; empty (uniform steps) when that period cannot be
/// integrated.
pub(super) fn error_controlled_grid(
    sys: &mut System,
    o: &PssOptions,
    x: &[f64],
    state: &[f64],
    netlist: Tolerances,
) -> Result<Vec<f64>, SimError> {
    match controlled_period(sys, o, x, state, netlist) {
        Ok(pr) => Ok(pr.times[1..].to_vec()),
        Err(e) if integration_failed(&e) => Ok(Vec::new()),
        Err(e) => Err(e),
    }
}

/// One period from (`x`, `state`) with the steps chosen by the netlist's
/// truncation-error control (its RELTOL and TRTOL; the inner Newton
/// tolerances of the solve), the largest step T/steps.
pub(super) fn controlled_period(
    sys: &mut System,
    o: &PssOptions,
    x: &[f64],
    state: &[f64],
    netlist: Tolerances,
) -> Result<PeriodResult, SimError> {
    let free = PssOptions {
        grid: Vec::new(),
        tolerances: Some(Tolerances {
            trtol: netlist.trtol,
            reltol: netlist.reltol,
            ..o.inner_tolerances(sys)
        }),
        ..o.clone()
    };
    one_period(sys, &free, x, state, true)
}
