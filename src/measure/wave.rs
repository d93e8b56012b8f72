//! Numerical kernels of the measurements on a sampled waveform `y(x)`: linear
//! interpolation, windows, level crossings, integrals and derivatives. `x` is the
//! plot's scale in its own unit (s, Hz, or the swept value); it is monotonic,
//! ascending or descending (a `.dc` sweep may run downwards). Between samples the
//! waveform is the straight line through them, as in SPICE.

/// Direction of a monotonic scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Order {
    /// Non-decreasing.
    Ascending,
    /// Non-increasing (and not constant).
    Descending,
}

/// The direction of `x`, or the index of the first sample that breaks monotonicity
/// (or is not finite).
pub(crate) fn order(x: &[f64]) -> Result<Order, usize> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(i);
    }
    let desc = x.len() >= 2 && x[x.len() - 1] < x[0];
    for i in 1..x.len() {
        let bad = if desc {
            x[i] > x[i - 1]
        } else {
            x[i] < x[i - 1]
        };
        if bad {
            return Err(i);
        }
    }
    Ok(if desc {
        Order::Descending
    } else {
        Order::Ascending
    })
}

/// The smallest and largest abscissa.
pub(crate) fn span(x: &[f64]) -> Option<(f64, f64)> {
    let (a, b) = (*x.first()?, *x.last()?);
    Some((a.min(b), a.max(b)))
}

/// Linear interpolation of `y(x)` at `at` (ascending `x`); `None` outside
/// `[x₀, x_last]`. A sample exactly at `at` is returned as it is.
pub(crate) fn interpolate_ascending(x: &[f64], y: &[f64], at: f64) -> Option<f64> {
    if x.is_empty() || !at.is_finite() || at < x[0] || at > x[x.len() - 1] {
        return None;
    }
    let i = x.partition_point(|&v| v < at);
    if i < x.len() && x[i] == at {
        return Some(y[i]);
    }
    let (x0, x1, y0, y1) = (x[i - 1], x[i], y[i - 1], y[i]);
    if x1 == x0 {
        return Some(y1);
    }
    Some(y0 + (y1 - y0) * (at - x0) / (x1 - x0))
}

/// Linear interpolation at `at` on a monotonic scale of either direction.
pub(crate) fn interpolate(x: &[f64], y: &[f64], order: Order, at: f64) -> Option<f64> {
    match order {
        Order::Ascending => interpolate_ascending(x, y, at),
        Order::Descending => {
            let xr: Vec<f64> = x.iter().rev().copied().collect();
            let yr: Vec<f64> = y.iter().rev().copied().collect();
            interpolate_ascending(&xr, &yr, at)
        }
    }
}

/// The samples of ascending `x` strictly inside `[from, to]`, with the interpolated
/// values at both ends added (one end when `from == to`); `None` when an end lies
/// outside the data.
pub(crate) fn window_ascending(
    x: &[f64],
    y: &[f64],
    from: f64,
    to: f64,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let ya = interpolate_ascending(x, y, from)?;
    let yb = interpolate_ascending(x, y, to)?;
    let mut xx = vec![from];
    let mut yy = vec![ya];
    let lo = x.partition_point(|&v| v <= from);
    for i in lo..x.len() {
        if x[i] >= to {
            break;
        }
        xx.push(x[i]);
        yy.push(y[i]);
    }
    if to > from {
        xx.push(to);
        yy.push(yb);
    }
    Some((xx, yy))
}

/// [`window_ascending`] on a scale of either direction; the result keeps the data's
/// order (descending for a descending scale). `from ≤ to` are abscissa values.
pub(crate) fn window(
    x: &[f64],
    y: &[f64],
    order: Order,
    from: f64,
    to: f64,
) -> Option<(Vec<f64>, Vec<f64>)> {
    match order {
        Order::Ascending => window_ascending(x, y, from, to),
        Order::Descending => {
            let xr: Vec<f64> = x.iter().rev().copied().collect();
            let yr: Vec<f64> = y.iter().rev().copied().collect();
            let (mut a, mut b) = window_ascending(&xr, &yr, from, to)?;
            a.reverse();
            b.reverse();
            Some((a, b))
        }
    }
}

/// `∫ y dx` over the polyline (trapezoidal, i.e. exact for the straight lines between
/// samples), with `dx` taken positive whichever way the scale runs.
pub(crate) fn integral(x: &[f64], y: &[f64]) -> f64 {
    x.windows(2)
        .zip(y.windows(2))
        .map(|(a, b)| 0.5 * (a[1] - a[0]).abs() * (b[0] + b[1]))
        .sum()
}

/// Which way a crossing goes, along the data's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Edge {
    /// From below the level to above.
    Rise,
    /// From above to below.
    Fall,
}

/// A crossing of a level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cross {
    /// The abscissa, linearly interpolated.
    pub x: f64,
    /// Its direction.
    pub edge: Edge,
}

/// Every crossing of zero by `d` (a signal minus its level), in the data's order.
///
/// Each sample is above (`d > 0`) or below (`d < 0`) the level; a sample exactly on it
/// takes no side. A crossing is a change of side from the last sample that had one:
/// it lies in the segment that ends at the first sample on the new side, at
/// `x₀ + (x₁ − x₀)·d₀/(d₀ − d₁)` (at `x₀` itself when `d₀ = 0`). A waveform that
/// touches the level and returns is not crossing it, but one that *starts* on the level
/// crosses it where it leaves it (at the last sample on it), as ngspice counts a sine
/// starting on its level. NaN samples take no side.
pub(crate) fn crossings(x: &[f64], d: &[f64]) -> Vec<Cross> {
    let mut out = Vec::new();
    let mut side: Option<bool> = None; // Some(true): above.
    for i in 0..x.len() {
        let s = if d[i] > 0.0 {
            Some(true)
        } else if d[i] < 0.0 {
            Some(false)
        } else {
            None
        };
        // A start on the level counts as leaving it (ngspice: a sine that starts on the
        // level rises through it there).
        let left_start = side.is_none() && s.is_some() && i > 0 && d[i - 1] == 0.0;
        if let (Some(now), Some(before)) =
            (s, side.or(if left_start { s.map(|b| !b) } else { None }))
            && now != before
        {
            let (a, b) = (d[i - 1], d[i]);
            let x0 = x[i - 1];
            let at = if a.is_nan() {
                x0
            } else {
                x0 + (x[i] - x0) * a / (a - b)
            };
            out.push(Cross {
                x: at,
                edge: if now { Edge::Rise } else { Edge::Fall },
            });
        }
        if s.is_some() {
            side = s;
        }
    }
    out
}

/// `dy/dx` at `at` from the parabola through the three samples nearest to it
/// (second-order accurate; the straight line when there are only two). `None` outside
/// the data or on a degenerate (repeated-abscissa) stencil.
pub(crate) fn derivative(x: &[f64], y: &[f64], order: Order, at: f64) -> Option<f64> {
    let n = x.len();
    let (lo, hi) = span(x)?;
    if n < 2 || !(lo..=hi).contains(&at) {
        return None;
    }
    // The segment holding `at`, in data order.
    let seg = (1..n)
        .find(|&i| {
            let (a, b) = (x[i - 1], x[i]);
            match order {
                Order::Ascending => a <= at && at <= b,
                Order::Descending => b <= at && at <= a,
            }
        })
        .unwrap_or(n - 1);
    if n == 2 {
        let h = x[1] - x[0];
        return (h != 0.0).then(|| (y[1] - y[0]) / h);
    }
    // Centre: the nearer end of the segment, kept off the data's ends.
    let near = if (at - x[seg - 1]).abs() <= (x[seg] - at).abs() {
        seg - 1
    } else {
        seg
    };
    let c = near.clamp(1, n - 2);
    let (x0, x1, x2) = (x[c - 1], x[c], x[c + 1]);
    let (y0, y1, y2) = (y[c - 1], y[c], y[c + 1]);
    if x0 == x1 || x1 == x2 || x0 == x2 {
        return None;
    }
    // Derivative of the Lagrange parabola at `at`.
    let l0 = (2.0 * at - x1 - x2) / ((x0 - x1) * (x0 - x2));
    let l1 = (2.0 * at - x0 - x2) / ((x1 - x0) * (x1 - x2));
    let l2 = (2.0 * at - x0 - x1) / ((x2 - x0) * (x2 - x1));
    let v = y0 * l0 + y1 * l1 + y2 * l2;
    v.is_finite().then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_of_scales() {
        assert_eq!(order(&[0.0, 1.0, 1.0, 2.0]), Ok(Order::Ascending));
        assert_eq!(order(&[2.0, 1.0, 0.0]), Ok(Order::Descending));
        assert_eq!(order(&[0.0, 1.0, 0.5]), Err(2));
        assert_eq!(order(&[0.0, f64::NAN]), Err(1));
        assert_eq!(order(&[3.0]), Ok(Order::Ascending));
    }

    #[test]
    fn interpolation_and_windows_either_way() {
        let x = [0.0, 1.0, 2.0, 4.0];
        let y = [0.0, 10.0, 20.0, 0.0];
        assert_eq!(interpolate_ascending(&x, &y, 3.0), Some(10.0));
        assert_eq!(interpolate_ascending(&x, &y, 1.0), Some(10.0));
        assert_eq!(interpolate_ascending(&x, &y, 4.5), None);
        assert_eq!(interpolate_ascending(&x, &y, -0.1), None);
        let (xd, yd): (Vec<f64>, Vec<f64>) = (
            x.iter().rev().copied().collect(),
            y.iter().rev().copied().collect(),
        );
        assert_eq!(interpolate(&xd, &yd, Order::Descending, 3.0), Some(10.0));
        let (wx, wy) = window_ascending(&x, &y, 0.5, 3.0).unwrap();
        assert_eq!(wx, vec![0.5, 1.0, 2.0, 3.0]);
        assert_eq!(wy, vec![5.0, 10.0, 20.0, 10.0]);
        let (wx, wy) = window(&xd, &yd, Order::Descending, 0.5, 3.0).unwrap();
        assert_eq!(wx, vec![3.0, 2.0, 1.0, 0.5]);
        assert_eq!(wy, vec![10.0, 20.0, 10.0, 5.0]);
        assert!(window_ascending(&x, &y, 0.5, 5.0).is_none());
        // The integral of the polyline: 5 + 15 + 20 = 40, positive either way.
        assert_eq!(integral(&x, &y), 40.0);
        assert_eq!(integral(&xd, &yd), 40.0);
    }

    #[test]
    fn crossings_count_changes_of_side_not_touches() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        // Below, touch, below, through zero exactly, above, down across at 5.5.
        let d = [-1.0, 0.0, -1.0, 0.0, 1.0, 1.0, -1.0];
        let c = crossings(&x, &d);
        assert_eq!(
            c,
            vec![
                Cross {
                    x: 3.0,
                    edge: Edge::Rise
                },
                Cross {
                    x: 5.5,
                    edge: Edge::Fall
                }
            ]
        );
        // A start on the level is left there: a rise at the last sample on it.
        assert_eq!(
            crossings(&[0.0, 1.0, 2.0, 3.0], &[0.0, 0.0, 1.0, 2.0]),
            vec![Cross {
                x: 1.0,
                edge: Edge::Rise
            }]
        );
        assert!(crossings(&[0.0, 1.0], &[0.5, 1.0]).is_empty());
    }

    #[test]
    fn derivative_of_a_parabola_is_exact() {
        // y = x² on an uneven grid: the three-point parabola is exact.
        let x = [0.0, 0.3, 1.0, 1.2, 2.5];
        let y: Vec<f64> = x.iter().map(|v| v * v).collect();
        for at in [0.0, 0.1, 0.7, 1.1, 2.5] {
            let d = derivative(&x, &y, Order::Ascending, at).unwrap();
            assert!((d - 2.0 * at).abs() < 1e-12, "{at}: {d}");
        }
        assert_eq!(derivative(&x, &y, Order::Ascending, 3.0), None);
        let xr: Vec<f64> = x.iter().rev().copied().collect();
        let yr: Vec<f64> = y.iter().rev().copied().collect();
        let d = derivative(&xr, &yr, Order::Descending, 0.7).unwrap();
        assert!((d - 1.4).abs() < 1e-12);
    }
}
