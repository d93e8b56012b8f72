//! The words of a frequency sweep, one type each: the direction of one sweep ([`Direction`]),
//! which sweeps a run computes ([`Directions`]) and the linear frequency grid `LO:HI:N`
//! ([`LinearGrid`]). The circuit's frequency response ([`super::fresp`]), the ideal equations'
//! ([`crate::duffing::sweep`]), their comparison, the Monte Carlo measures and the plots all
//! use these.

use std::fmt;
use std::str::FromStr;

/// The direction of one sweep: the order in which its frequencies are visited, each point
/// starting from the previous one's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, clap::ValueEnum)]
pub enum Direction {
    /// Increasing frequency.
    Up,
    /// Decreasing frequency.
    Down,
}

impl Direction {
    /// `up` or `down`, as in the CSV `sweep` column and the `--direction` flag.
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
        }
    }

    /// Reads `up` or `down` (the CSV `sweep` column).
    pub fn parse(s: &str) -> Option<Direction> {
        match s {
            "up" => Some(Direction::Up),
            "down" => Some(Direction::Down),
            _ => None,
        }
    }
}

impl fmt::Display for Direction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which sweeps a run computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Directions {
    /// Increasing frequency only.
    Up,
    /// Decreasing frequency only.
    Down,
    /// Both, in parallel (the up sweep's rows first).
    Both,
}

impl Directions {
    /// The sweeps, up before down.
    pub fn list(self) -> &'static [Direction] {
        match self {
            Directions::Up => &[Direction::Up],
            Directions::Down => &[Direction::Down],
            Directions::Both => &[Direction::Up, Direction::Down],
        }
    }

    /// `up`, `down` or `both`, as the `--direction` flag takes it.
    pub fn as_str(self) -> &'static str {
        match self {
            Directions::Up => "up",
            Directions::Down => "down",
            Directions::Both => "both",
        }
    }
}

/// A sweep's direction equals the selection of that sweep alone (`Up == Directions::Up`;
/// nothing equals `Both`).
impl PartialEq<Directions> for Direction {
    fn eq(&self, other: &Directions) -> bool {
        Directions::from(*self) == *other
    }
}

impl From<Direction> for Directions {
    fn from(d: Direction) -> Directions {
        match d {
            Direction::Up => Directions::Up,
            Direction::Down => Directions::Down,
        }
    }
}

/// A linear grid `LO:HI:N`: `N` values from `LO` to `HI`, both ends included (`N = 1`: `LO`
/// alone). `LO` and `HI` are SPICE numbers (`1k`, `2.5e3`); the unit is the caller's (rad/s,
/// Hz, or the dimensionless ω of the ideal equations).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearGrid {
    /// First value, > 0.
    pub lo: f64,
    /// Last value, > `lo` when `n > 1`.
    pub hi: f64,
    /// Number of values, ≥ 1.
    pub n: usize,
    /// The text it was read from, as given.
    pub text: String,
}

impl LinearGrid {
    /// Reads `LO:HI:N`; an error says what is wrong.
    pub fn parse(s: &str) -> Result<LinearGrid, String> {
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 3 {
            return Err(format!("expected LO:HI:N, got '{s}'"));
        }
        let num = |t: &str| {
            crate::netlist::parse_number(t.trim())
                .ok_or_else(|| format!("'{t}' is not a number in '{s}'"))
        };
        let (lo, hi) = (num(parts[0])?, num(parts[1])?);
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| format!("'{}' is not a point count in '{s}'", parts[2]))?;
        if n == 0 || !(lo.is_finite() && hi.is_finite()) || (n > 1 && hi <= lo) || lo <= 0.0 {
            return Err(format!("'{s}': need 0 < LO < HI and N ≥ 1"));
        }
        Ok(LinearGrid {
            lo,
            hi,
            n,
            text: s.to_string(),
        })
    }

    /// The values, increasing: `LO + (HI − LO)·k/(N − 1)` for `k = 0..N`.
    pub fn values(&self) -> Vec<f64> {
        if self.n == 1 {
            return vec![self.lo];
        }
        (0..self.n)
            .map(|k| self.lo + (self.hi - self.lo) * k as f64 / (self.n - 1) as f64)
            .collect()
    }
}

impl FromStr for LinearGrid {
    type Err = String;

    fn from_str(s: &str) -> Result<LinearGrid, String> {
        LinearGrid::parse(s)
    }
}

/// Parses `LO:HI:N` into its values ([`LinearGrid::parse`], [`LinearGrid::values`]).
pub fn parse_range(s: &str) -> Result<Vec<f64>, String> {
    LinearGrid::parse(s).map(|g| g.values())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_read_spice_numbers_and_include_both_ends() {
        let g = LinearGrid::parse("1k:2k:3").unwrap();
        assert_eq!(g.values(), [1000.0, 1500.0, 2000.0]);
        assert_eq!(g.text, "1k:2k:3");
        // The same values as the plain decimal grid, bit for bit.
        assert_eq!(
            parse_range("0.8:2.4:161").unwrap(),
            (0..161)
                .map(|k| 0.8 + (2.4 - 0.8) * k as f64 / 160.0)
                .collect::<Vec<_>>()
        );
        assert_eq!(parse_range("2.015:2.015:1").unwrap(), [2.015]);
        for bad in [
            "1:2", "0:1:5", "2:1:5", "1:1:2", "1:2:0", "a:2:3", "1:2:x", "1:inf:3",
        ] {
            assert!(LinearGrid::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn directions_list_up_before_down() {
        assert_eq!(Directions::Both.list(), [Direction::Up, Direction::Down]);
        assert_eq!(Directions::Down.list(), [Direction::Down]);
        assert_eq!(Directions::from(Direction::Up), Directions::Up);
        assert_eq!(
            Direction::parse(Direction::Down.as_str()),
            Some(Direction::Down)
        );
        assert_eq!(Direction::parse("both"), None);
    }
}
