//! Decimation of dense waveforms for drawing: per pixel column, the samples
//! holding the column's smallest and largest value (a min/max envelope, as
//! waveform viewers draw), so that a line through them covers every value
//! the waveform takes in that column, and nothing aliases.

/// The points of (`x`, `y`) to draw over `columns` pixel columns spanning
/// `x_range` (x increasing, steps of any size): for each column, the points
/// with the smallest and the largest `y` among those whose `x` falls in it,
/// in their original order (one point where both are the same). The result
/// is a subsequence of the input, at most 2 × `columns` points long;
/// waveforms that already have at most that many points are returned whole.
/// Points outside `x_range` are dropped, and non-finite ones are skipped.
pub fn min_max_envelope(
    x: &[f64],
    y: &[f64],
    x_range: (f64, f64),
    columns: usize,
) -> Vec<(f64, f64)> {
    let (lo, hi) = x_range;
    let inside: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(x, y)| x.is_finite() && y.is_finite() && (lo..=hi).contains(*x))
        .map(|(&x, &y)| (x, y))
        .collect();
    let columns = columns.max(1);
    if inside.len() <= 2 * columns || hi <= lo {
        return inside;
    }
    let column = |x: f64| (((x - lo) / (hi - lo) * columns as f64) as usize).min(columns - 1);
    let mut out = Vec::with_capacity(2 * columns);
    let mut start = 0;
    while start < inside.len() {
        let c = column(inside[start].0);
        let mut end = start + 1;
        while end < inside.len() && column(inside[end].0) == c {
            end += 1;
        }
        let (mut imin, mut imax) = (start, start);
        for i in start..end {
            if inside[i].1 < inside[imin].1 {
                imin = i;
            }
            if inside[i].1 > inside[imax].1 {
                imax = i;
            }
        }
        let (a, b) = (imin.min(imax), imin.max(imax));
        out.push(inside[a]);
        if b != a {
            out.push(inside[b]);
        }
        start = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 100 periods of a sine on non-uniform steps (denser near the crests),
    /// 100 000 points: the envelope over 1 200 columns keeps each column's
    /// extremes exactly and no more than 2 points per column.
    #[test]
    fn envelope_keeps_each_columns_extremes_of_a_dense_non_uniform_waveform() {
        let n = 100_000;
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let u = k as f64 / (n - 1) as f64;
                u + 0.002 * (2.0 * std::f64::consts::PI * 37.0 * u).sin()
            })
            .collect();
        assert!(x.windows(2).all(|w| w[1] > w[0]));
        let y: Vec<f64> = x
            .iter()
            .map(|t| (2.0 * std::f64::consts::PI * 100.0 * t).sin() + 0.1 * t)
            .collect();
        let range = (x[0], x[n - 1]);
        let cols = 1200;
        let env = min_max_envelope(&x, &y, range, cols);
        assert!(env.len() <= 2 * cols, "{} points", env.len());
        assert!(env.len() > cols, "every column holds points: {}", env.len());
        // A subsequence of the input, in order.
        assert!(env.windows(2).all(|w| w[1].0 > w[0].0));
        for p in &env {
            let k = x.partition_point(|v| *v < p.0);
            assert_eq!((x[k], y[k]), *p);
        }
        // Each column's min and max over the input are in the output.
        let col =
            |t: f64| (((t - range.0) / (range.1 - range.0) * cols as f64) as usize).min(cols - 1);
        let mut want = vec![(f64::INFINITY, f64::NEG_INFINITY); cols];
        for (&t, &v) in x.iter().zip(&y) {
            let w = &mut want[col(t)];
            *w = (w.0.min(v), w.1.max(v));
        }
        let mut got = vec![(f64::INFINITY, f64::NEG_INFINITY); cols];
        for &(t, v) in &env {
            let g = &mut got[col(t)];
            *g = (g.0.min(v), g.1.max(v));
        }
        assert_eq!(got, want);
    }

    #[test]
    fn short_waveforms_and_windows() {
        let x = [0.0, 1.0, 2.0, 3.0, f64::NAN, 5.0];
        let y = [1.0, 2.0, 3.0, 4.0, 5.0, f64::INFINITY];
        // Few points: all the finite ones inside the range, unchanged.
        assert_eq!(
            min_max_envelope(&x, &y, (1.0, 5.0), 100),
            vec![(1.0, 2.0), (2.0, 3.0), (3.0, 4.0)]
        );
        // One column: its first minimum and its maximum.
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let y = [0.0, -1.0, 5.0, 5.0, -1.0, 2.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(
            min_max_envelope(&x, &y, (0.0, 9.0), 1),
            vec![(1.0, -1.0), (2.0, 5.0)]
        );
        // A constant column gives one point.
        assert_eq!(
            min_max_envelope(&x, &[3.0; 10], (0.0, 9.0), 1),
            vec![(0.0, 3.0)]
        );
    }
}
