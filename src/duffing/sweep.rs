//! Frequency sweeps with continuation (up, down, or both in parallel).
//!
//! Within one direction the frequencies are visited in order and the periodic state found at
//! one ω is the starting guess at the next, as in a slow physical sweep; this is what makes the
//! hysteresis of the frequency response appear. The up sweep starts from rest (`z = 0`) at the
//! lowest ω, the down sweep from rest at the highest ω. When the continued orbit loses
//! stability (a fold), the chain is integrated forward from the previous state until it settles
//! on the attractor — the jump.

use super::model::DuffingChain;
use super::shooting::{Shooter, ShootingOptions};
use crate::analysis::Cancel;
use crate::error::SimError;

pub use crate::campaign::sweep::{Direction, Directions};

/// The sweeps to run: the name of [`Directions`] before it was shared with the circuit's
/// frequency responses, kept for one release.
pub type SweepDirection = Directions;

/// One point of a frequency sweep.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// Direction of the sweep this point belongs to.
    pub sweep: Direction,
    /// Drive frequency ω (dimensionless).
    pub omega: f64,
    /// Response amplitudes `Q_i = A_i / f` (NaN when not periodic).
    pub q: Vec<f64>,
    /// Peak amplitudes `A_i` of the drive-frequency harmonic of `x_i` (NaN when not periodic).
    pub amplitudes: Vec<f64>,
    /// All Floquet multipliers inside the unit circle.
    pub stable: bool,
    /// A period-T response was found.
    pub periodic: bool,
    /// Largest Floquet multiplier modulus (NaN if no orbit).
    pub floquet_max: f64,
    /// Periodic state at `t = 0 (mod T)` (positions then velocities); for a non-periodic
    /// point, the last state reached.
    pub state: Vec<f64>,
}

/// One direction: `omegas` in the given order, continuation from rest; stops with
/// [`SimError::Interrupted`] once `cancel` fires.
fn run_one(
    model: &DuffingChain,
    omegas: &[f64],
    dir: Direction,
    opts: &ShootingOptions,
    on_point: &PointCallback<'_>,
    cancel: &Cancel,
) -> Result<Vec<SweepPoint>, SimError> {
    let mut sh = Shooter::new(model, opts.clone());
    sh.set_cancel(cancel.clone());
    let mut z = vec![0.0; model.dim()];
    // Previous periodic point (ω, state) for a secant predictor along the branch.
    let mut prev: Option<(f64, Vec<f64>)> = None;
    let mut last_w = f64::NAN;
    let mut out = Vec::with_capacity(omegas.len());
    for &w in omegas {
        cancel.check()?;
        let guess = match &prev {
            Some((wp, zp)) if last_w.is_finite() && (last_w - wp) != 0.0 => {
                let s = (w - last_w) / (last_w - wp);
                if s.abs() <= 2.0 {
                    z.iter().zip(zp).map(|(a, b)| a + s * (a - b)).collect()
                } else {
                    z.clone()
                }
            }
            _ => z.clone(),
        };
        let mut o = sh.solve(w, &guess, true);
        if !o.periodic || !o.stable {
            // The predictor may have left the basin of the continued branch: retry from the
            // previous state itself.
            let o2 = sh.solve(w, &z, true);
            if o2.periodic && o2.stable {
                o = o2;
            }
        }
        // A solve cut short by the cancel is no answer.
        cancel.check()?;
        // A jump (or failure) breaks the branch: no secant across it.
        let smooth = o.periodic
            && o.state
                .iter()
                .zip(&guess)
                .all(|(a, b)| (a - b).abs() <= 0.05 * (1e-3 + a.abs().max(b.abs())) + 1e-3);
        if o.periodic {
            prev = if smooth || prev.is_none() {
                Some((last_w, std::mem::replace(&mut z, o.state.clone())))
            } else {
                z = o.state.clone();
                None
            };
            last_w = w;
        } else {
            sh.reset_jacobian();
            prev = None;
        }
        let q = o.amplitudes.iter().map(|a| a / model.f).collect();
        let point = SweepPoint {
            sweep: dir,
            omega: w,
            q,
            amplitudes: o.amplitudes,
            stable: o.stable,
            periodic: o.periodic,
            floquet_max: o.floquet_max,
            state: o.state,
        };
        on_point(&point);
        out.push(point);
    }
    Ok(out)
}

/// Called after every computed point, from the thread computing its sweep
/// direction (with `Both` the two directions call it concurrently).
pub type PointCallback<'a> = dyn Fn(&SweepPoint) + Sync + 'a;

/// Sweep the drive frequency over `omegas` (any order; sorted internally).
///
/// Returns the up-sweep points (increasing ω) followed by the down-sweep points (decreasing ω,
/// the order in which they were computed). With `Both` the two directions run in parallel.
pub fn sweep(model: &DuffingChain, omegas: &[f64], direction: Directions) -> Vec<SweepPoint> {
    sweep_with(model, omegas, direction, &ShootingOptions::default())
}

/// [`sweep`] with explicit solver options.
pub fn sweep_with(
    model: &DuffingChain,
    omegas: &[f64],
    direction: Directions,
    opts: &ShootingOptions,
) -> Vec<SweepPoint> {
    sweep_with_callback(model, omegas, direction, opts, &|_| {})
}

/// [`sweep_with`], calling `on_point` after each point (for progress
/// reporting).
pub fn sweep_with_callback(
    model: &DuffingChain,
    omegas: &[f64],
    direction: Directions,
    opts: &ShootingOptions,
    on_point: &PointCallback<'_>,
) -> Vec<SweepPoint> {
    match sweep_cancellable(model, omegas, direction, opts, on_point, &Cancel::new()) {
        Ok(points) => points,
        Err(e) => unreachable!("a cancel nobody holds fired: {e}"),
    }
}

/// [`sweep_with_callback`] that stops once `cancel` fires (checked before each point, at
/// every Newton iteration and every period of the shooting's transient fallback) with
/// [`SimError::Interrupted`]; the points finished before are dropped.
pub fn sweep_cancellable(
    model: &DuffingChain,
    omegas: &[f64],
    direction: Directions,
    opts: &ShootingOptions,
    on_point: &PointCallback<'_>,
    cancel: &Cancel,
) -> Result<Vec<SweepPoint>, SimError> {
    let mut up: Vec<f64> = omegas.to_vec();
    up.sort_by(|a, b| a.total_cmp(b));
    let down: Vec<f64> = up.iter().rev().copied().collect();
    match direction {
        Directions::Up => run_one(model, &up, Direction::Up, opts, on_point, cancel),
        Directions::Down => run_one(model, &down, Direction::Down, opts, on_point, cancel),
        Directions::Both => {
            let (a, b) = rayon::join(
                || run_one(model, &up, Direction::Up, opts, on_point, cancel),
                || run_one(model, &down, Direction::Down, opts, on_point, cancel),
            );
            let mut a = a?;
            a.extend(b?);
            Ok(a)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn a_cancel_stops_the_sweep_at_the_next_point() {
        let model = DuffingChain::new(2, 0.1, 1.0, 1.0, 1.0, 0.1);
        let omegas: Vec<f64> = (0..50).map(|k| 0.8 + 0.02 * k as f64).collect();
        let opts = ShootingOptions::default();
        // Not fired: the same points as the sweep without a cancel.
        let plain = sweep(&model, &omegas, Directions::Up);
        let with = sweep_cancellable(
            &model,
            &omegas,
            Directions::Up,
            &opts,
            &|_| {},
            &Cancel::new(),
        )
        .expect("not cancelled");
        assert_eq!(with.len(), plain.len());
        for (a, b) in with.iter().zip(&plain) {
            assert_eq!(a.q, b.q);
        }
        // Fired from the third point's callback (both directions): no point after it is
        // computed, and the sweep returns the interruption.
        let cancel = Cancel::new();
        let seen = AtomicUsize::new(0);
        let r = sweep_cancellable(
            &model,
            &omegas,
            Directions::Both,
            &opts,
            &|_| {
                if seen.fetch_add(1, Ordering::SeqCst) + 1 == 3 {
                    cancel.cancel();
                }
            },
            &cancel,
        );
        assert!(matches!(r, Err(SimError::Interrupted { .. })), "{r:?}");
        // The two directions run concurrently: each may finish the point it was on.
        assert!(
            seen.load(Ordering::SeqCst) <= 4,
            "{} points",
            seen.load(Ordering::SeqCst)
        );
    }

    #[test]
    fn a_fired_cancel_makes_the_shooting_give_up_at_once() {
        let model = DuffingChain::new(2, 0.1, 1.0, 1.0, 1.0, 0.1);
        let mut sh = Shooter::new(&model, ShootingOptions::default());
        let cancel = Cancel::new();
        cancel.cancel();
        sh.set_cancel(cancel);
        let o = sh.solve(1.0, &[0.0; 4], true);
        assert!(!o.periodic);
        // At most the one period map before Newton's first check, and no monodromy.
        assert!(sh.maps <= 2, "{} period maps", sh.maps);
        assert_eq!(sh.monodromies, 0);
    }
}
