//! Deterministic sharding of campaigns (sweeps, Monte Carlo samples, corners).
//!
//! A campaign is a numbered list of independent work units `0..total`. Shard `I/N` (1-based `I`)
//! owns the units `u` with `u % N == I - 1`: the shards are disjoint, together cover every unit,
//! and which units a shard owns depends only on `(I, N)` — never on timing or thread count.

use std::fmt;
use std::str::FromStr;

/// Shard `index` of `count` (1-based, `1 <= index <= count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub index: usize,
    /// Number of shards the campaign is split into.
    pub count: usize,
}

impl Shard {
    /// The whole campaign as one shard (`1/1`).
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Whether this shard computes work unit `unit` (0-based).
    pub fn owns(&self, unit: usize) -> bool {
        unit % self.count == self.index - 1
    }

    /// The units of `0..total` this shard owns, in increasing order.
    pub fn units(&self, total: usize) -> impl Iterator<Item = usize> {
        (self.index - 1..total).step_by(self.count)
    }

    /// Whether this is the whole campaign.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `I/N`, e.g. `3/16`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("bad shard '{s}': expected I/N with 1 <= I <= N, e.g. 3/16");
        let (i, n) = s.trim().split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_units() {
        let total = 23;
        let n = 5;
        let mut seen = vec![0; total];
        for i in 1..=n {
            let s = Shard { index: i, count: n };
            for u in s.units(total) {
                assert!(s.owns(u));
                seen[u] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
    }

    #[test]
    fn parse_and_reject() {
        assert_eq!(
            "3/16".parse::<Shard>().unwrap(),
            Shard {
                index: 3,
                count: 16
            }
        );
        for bad in ["0/4", "5/4", "3", "a/b", "1/0", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert_eq!(Shard::WHOLE.to_string(), "1/1");
    }
}
