//! Worst-case corners: every tolerance variable at one end of its range (`t = ±1`).
//!
//! With m variables and m ≤ [`MAX_EXHAUSTIVE`], all 2^m corners are evaluated: corner `c` has
//! variable `i` (in [`super::Campaign::variables`] order) at +1 if bit `i` of `c` is set, else
//! at −1.
//!
//! With more variables the search is sensitivity-guided: unit 0 is the nominal circuit, unit
//! `i` (1 ≤ i ≤ m) has variable `i − 1` alone at +1; then, for measure `j`, unit `m + 1 + 2j` is
//! the corner predicted to maximise it (each variable at the sign of its one-at-a-time change;
//! +1 where the change is zero or unknown) and unit `m + 2 + 2j` the opposite corner, predicted
//! to minimise it. This is exact for measures monotonic in each variable; the extremes reported
//! are the ones actually evaluated.

use super::Outcome;
use std::collections::HashMap;

/// Most variables for which every corner is evaluated.
pub const MAX_EXHAUSTIVE: usize = 10;

/// The plan of a worst-case analysis of `m` variables and `measures` measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plan {
    /// All 2^m corners.
    Exhaustive {
        /// Number of variables.
        m: usize,
    },
    /// Nominal, m one-at-a-time runs, then two predicted corners per measure.
    Sensitivity {
        /// Number of variables.
        m: usize,
        /// Number of measures.
        measures: usize,
    },
}

impl Plan {
    /// The plan for `m` variables and `measures` measures.
    pub fn new(m: usize, measures: usize) -> Plan {
        if m <= MAX_EXHAUSTIVE {
            Plan::Exhaustive { m }
        } else {
            Plan::Sensitivity { m, measures }
        }
    }

    /// Number of units.
    pub fn units(&self) -> usize {
        match *self {
            Plan::Exhaustive { m } => 1 << m,
            Plan::Sensitivity { m, measures } => m + 1 + 2 * measures,
        }
    }

    /// Units that must be known before the others can be set up (the sensitivity runs).
    pub fn first_phase(&self) -> usize {
        match *self {
            Plan::Exhaustive { .. } => 0,
            Plan::Sensitivity { m, .. } => m + 1,
        }
    }

    /// Variates of unit `u` for variables `keys`; units of the second phase need the
    /// outcomes of the first (`first[i]` for unit `i`).
    pub fn variates(&self, u: usize, keys: &[String], first: &[Outcome]) -> HashMap<String, f64> {
        match *self {
            Plan::Exhaustive { .. } => keys
                .iter()
                .enumerate()
                .map(|(i, k)| (k.clone(), if u >> i & 1 == 1 { 1.0 } else { -1.0 }))
                .collect(),
            Plan::Sensitivity { m, .. } => {
                if u == 0 {
                    HashMap::new()
                } else if u <= m {
                    HashMap::from([(keys[u - 1].clone(), 1.0)])
                } else {
                    let j = (u - m - 1) / 2;
                    let toward_max = (u - m - 1).is_multiple_of(2);
                    let base = first[0].measures[j];
                    keys.iter()
                        .enumerate()
                        .map(|(i, k)| {
                            let d = match (base, first[i + 1].measures[j]) {
                                (Some(b), Some(v)) => v - b,
                                _ => 0.0,
                            };
                            let s = if d < 0.0 { -1.0 } else { 1.0 };
                            (k.clone(), if toward_max { s } else { -s })
                        })
                        .collect()
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exhaustive_corners_cover_every_sign_pattern() {
        let keys: Vec<String> = ["a", "b", "c"].map(String::from).to_vec();
        let p = Plan::new(3, 1);
        assert_eq!(p.units(), 8);
        let mut seen = std::collections::HashSet::new();
        for u in 0..8 {
            let v = p.variates(u, &keys, &[]);
            let pattern: Vec<i8> = keys.iter().map(|k| v[k] as i8).collect();
            assert!(pattern.iter().all(|s| s.abs() == 1));
            seen.insert(pattern);
        }
        assert_eq!(seen.len(), 8);
    }

    #[test]
    fn sensitivity_corners_follow_the_signs() {
        let keys: Vec<String> = (0..11).map(|i| format!("k{i}")).collect();
        let p = Plan::new(11, 1);
        assert_eq!(p.units(), 11 + 1 + 2);
        let out = |v: f64| Outcome {
            values: vec![],
            measures: vec![Some(v)],
            error: None,
        };
        // Odd variables decrease the measure.
        let mut first = vec![out(1.0)];
        for i in 0..11 {
            first.push(out(if i % 2 == 1 { 0.5 } else { 1.5 }));
        }
        let hi = p.variates(12, &keys, &first);
        let lo = p.variates(13, &keys, &first);
        for (i, k) in keys.iter().enumerate() {
            let want = if i % 2 == 1 { -1.0 } else { 1.0 };
            assert_eq!((hi[k], lo[k]), (want, -want));
        }
    }
}
