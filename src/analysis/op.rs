//! DC operating point: Newton–Raphson, then gmin stepping, then source
//! stepping, as SPICE does.

use super::{NewtonParams, System, Tolerances};
use crate::devices::{AnalysisMode, Integration};
use crate::error::SimError;

/// A DC solution.
#[derive(Clone, Debug, PartialEq)]
pub struct OperatingPoint {
    /// Unknown values, index 0 = ground (0 V).
    pub x: Vec<f64>,
    /// Newton iterations used in total.
    pub iterations: usize,
    /// How it was found: "newton", "gmin stepping" or "source stepping".
    pub method: &'static str,
}

fn params(
    tolerances: Tolerances,
    source_factor: f64,
    gshunt: f64,
    max_iter: usize,
    init: bool,
) -> NewtonParams {
    NewtonParams {
        mode: AnalysisMode::Dc,
        time: 0.0,
        integration: Integration::default(),
        source_factor,
        gshunt,
        max_iter,
        init_junctions: init,
        modified: false,
        tolerances,
    }
}

/// Solves the DC operating point, starting from `guess` (or zero). On success
/// the system's accepted state holds the devices' DC states (charges).
pub fn operating_point(
    sys: &mut System,
    guess: Option<&[f64]>,
) -> Result<OperatingPoint, SimError> {
    let tol = sys.options.tolerances();
    operating_point_with(sys, guess, tol)
}

/// [`operating_point`] to the tolerances `tol` instead of the netlist's.
pub fn operating_point_with(
    sys: &mut System,
    guess: Option<&[f64]>,
    tol: Tolerances,
) -> Result<OperatingPoint, SimError> {
    let n = sys.size();
    let start = |g: Option<&[f64]>| -> Vec<f64> {
        match g {
            Some(g) if g.len() == n + 1 => g.to_vec(),
            _ => vec![0.0; n + 1],
        }
    };
    let itl1 = sys.options.itl1;
    let itl2 = sys.options.itl2;
    let before = sys.stats.newton_iterations;
    let finish = |sys: &mut System, x: Vec<f64>, method| {
        sys.present_state_as_accepted();
        sys.duplicate_accepted_state();
        Ok(OperatingPoint {
            x,
            iterations: sys.stats.newton_iterations - before,
            method,
        })
    };

    // 1. Plain Newton.
    let mut x = start(guess);
    let first = match sys.newton(&mut x, &params(tol, 1.0, 0.0, itl1, guess.is_none())) {
        Ok(_) => return finish(sys, x, "newton"),
        Err(f) => f,
    };
    if first == super::NewtonFailure::Interrupted {
        return Err(sys.interruption());
    }
    if !sys.is_nonlinear() {
        // A linear circuit's single solve is exact: stepping cannot help.
        return Err(match first {
            super::NewtonFailure::Singular { .. } => SimError::Singular {
                time: None,
                detail: sys.describe_failure(&first),
            },
            _ => SimError::OperatingPoint(sys.describe_failure(&first)),
        });
    }

    // 2. gmin stepping: shunt every node with gshunt, decade by decade.
    let mut x = start(guess);
    let mut g = 1e-2;
    let mut ok = sys.newton(&mut x, &params(tol, 1.0, g, itl1, true)).is_ok();
    if ok {
        let mut factor = 10.0;
        let gmin = sys.options.gmin.max(1e-15);
        let mut steps = 0;
        while g > gmin && steps < 200 {
            steps += 1;
            let g_try = (g / factor).max(gmin * 0.999);
            let mut xt = x.clone();
            if sys
                .newton(&mut xt, &params(tol, 1.0, g_try, itl2, false))
                .is_ok()
            {
                x = xt;
                g = g_try;
                factor = (factor * 2.0).min(10.0);
            } else {
                factor = factor.sqrt();
                if factor < 1.0001 {
                    ok = false;
                    break;
                }
            }
        }
        if ok
            && sys
                .newton(&mut x, &params(tol, 1.0, 0.0, itl1, false))
                .is_ok()
        {
            return finish(sys, x, "gmin stepping");
        }
    }

    // 3. Source stepping: ramp every independent source from 0 to 1.
    let mut x = vec![0.0; n + 1];
    let mut lambda: f64 = 0.0;
    let mut step: f64 = 0.1;
    let mut steps = 0;
    let mut ok = sys
        .newton(&mut x, &params(tol, 0.0, 0.0, itl1, true))
        .is_ok();
    while ok && lambda < 1.0 && steps < 1000 {
        steps += 1;
        let l_try = (lambda + step).min(1.0);
        let mut xt = x.clone();
        match sys.newton(&mut xt, &params(tol, l_try, 0.0, itl2, false)) {
            Ok(it) => {
                x = xt;
                lambda = l_try;
                if it < itl2 / 4 {
                    step = (step * 2.0).min(0.5);
                }
            }
            Err(_) => {
                step /= 4.0;
                if step < 1e-7 {
                    ok = false;
                }
            }
        }
    }
    if ok && lambda >= 1.0 {
        return finish(sys, x, "source stepping");
    }
    // Stepping stops at once when the system was interrupted.
    sys.check_cancel()?;
    Err(SimError::OperatingPoint(format!(
        "{} (gmin stepping and source stepping also failed)",
        sys.describe_failure(&first)
    )))
}
