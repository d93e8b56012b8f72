//! Summary statistics of a measure over the samples, and `--assert` bounds.

/// Mean, spread and percentiles of the finite values of one measure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Number of finite values.
    pub count: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator; 0 for one value).
    pub std_dev: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
}

/// The `q`-quantile (0 ≤ q ≤ 1) of sorted values, linear between order statistics
/// (position `q·(n − 1)`, the usual "type 7" definition).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let f = pos - i as f64;
    if i + 1 < sorted.len() {
        sorted[i] + f * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

/// The summary of the finite values in `values`; `None` when there are none.
pub fn summarize(values: &[f64]) -> Option<Summary> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let std_dev = if v.len() > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    Some(Summary {
        count: v.len(),
        mean,
        std_dev,
        min: v[0],
        max: v[v.len() - 1],
        p5: quantile(&v, 0.05),
        p50: quantile(&v, 0.5),
        p95: quantile(&v, 0.95),
    })
}

/// A regression bound `NAME in [LO, HI]` on a measure.
#[derive(Debug, Clone, PartialEq)]
pub struct Assertion {
    /// The measure's name (lower case).
    pub name: String,
    /// Lower bound (inclusive).
    pub lo: f64,
    /// Upper bound (inclusive).
    pub hi: f64,
}

impl Assertion {
    /// Parses `NAME in [LO, HI]` (LO, HI are SPICE numbers, LO ≤ HI).
    pub fn parse(text: &str) -> Result<Assertion, String> {
        let bad =
            |why: &str| format!("bad assertion '{text}': {why} (expected 'NAME in [LO, HI]')");
        let lower = text.trim().to_ascii_lowercase();
        let (name, range) = lower
            .split_once(" in ")
            .ok_or_else(|| bad("missing ' in '"))?;
        let name = name.trim().to_string();
        if name.is_empty() {
            return Err(bad("missing NAME"));
        }
        let range = range.trim();
        let inner = range
            .strip_prefix('[')
            .and_then(|r| r.strip_suffix(']'))
            .ok_or_else(|| bad("the range must be in square brackets"))?;
        let (lo, hi) = inner
            .split_once(',')
            .ok_or_else(|| bad("the range needs two bounds separated by a comma"))?;
        let num = |s: &str| {
            crate::netlist::parse_number(s.trim())
                .filter(|v| !v.is_nan())
                .ok_or_else(|| bad(&format!("'{}' is not a number", s.trim())))
        };
        let (lo, hi) = (num(lo)?, num(hi)?);
        if lo > hi {
            return Err(bad("LO > HI"));
        }
        Ok(Assertion { name, lo, hi })
    }

    /// True if `v` lies within the bounds (a missing value does not).
    pub fn holds(&self, v: Option<f64>) -> bool {
        v.is_some_and(|v| v >= self.lo && v <= self.hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_known_list() {
        let v: Vec<f64> = (0..=100).map(f64::from).collect();
        let s = summarize(&v).unwrap();
        assert_eq!(
            (s.min, s.max, s.p5, s.p50, s.p95),
            (0.0, 100.0, 5.0, 50.0, 95.0)
        );
        assert_eq!(s.mean, 50.0);
        // Sample std of 0..=100: sqrt(101·102/12) = 29.3001…
        assert!((s.std_dev - (101.0f64 * 102.0 / 12.0).sqrt()).abs() < 1e-12);
        assert!(summarize(&[f64::NAN]).is_none());
    }

    #[test]
    fn assertions() {
        let a = Assertion::parse("F1 in [1.1k, 1.2k]").unwrap();
        assert_eq!((a.name.as_str(), a.lo, a.hi), ("f1", 1100.0, 1200.0));
        assert!(a.holds(Some(1150.0)) && !a.holds(Some(1000.0)) && !a.holds(None));
        for bad in [
            "f1 [1, 2]",
            "f1 in 1, 2",
            "f1 in [2, 1]",
            "f1 in [a, 2]",
            " in [1,2]",
        ] {
            assert!(Assertion::parse(bad).is_err(), "{bad}");
        }
    }
}
