//! The statistical (tolerance) functions of parameter expressions:
//! ngspice's `agauss`, `aunif`, `gauss`, `unif` and LTspice's `mc`.
//!
//! Each call is described by a nominal value, an absolute tolerance `tol` and a
//! [`Spread`]; a sampled value is `nominal + tol · t` where `t` is a standardised variate:
//! uniform on [−1, 1], or Gaussian with standard deviation `1/k` when the tolerance is k σ.
//! `t = ±1` is the tolerance's corner (used by worst-case analysis).
//!
//! | call | distribution |
//! |---|---|
//! | `agauss(nom, abs, k)` | Gaussian, mean `nom`, σ = `abs/k` |
//! | `gauss(nom, rel[, k])` | Gaussian, mean `nom`, σ = `|nom|·rel/k` (k defaults to 1) |
//! | `aunif(nom, abs)` | uniform on `[nom − abs, nom + abs]` |
//! | `unif(nom, rel)` | uniform on `[nom·(1 − rel), nom·(1 + rel)]` |
//! | `mc(nom, rel)` | uniform on `[nom·(1 − rel), nom·(1 + rel)]` |
//!
//! Outside a Monte Carlo or worst-case analysis every call evaluates to its nominal value.

use super::Builtin;

/// The shape of a tolerance's distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spread {
    /// Uniform on [−tol, +tol].
    Uniform,
    /// Gaussian with the tolerance equal to `sigmas` standard deviations.
    Gauss {
        /// How many σ the tolerance spans (> 0).
        sigmas: f64,
    },
}

/// One tolerance-function call, its arguments evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToleranceCall {
    /// The nominal value (first argument).
    pub nominal: f64,
    /// The absolute tolerance (same unit as the nominal value, ≥ 0).
    pub tol: f64,
    /// Its distribution.
    pub spread: Spread,
}

impl ToleranceCall {
    /// Reads a call of the tolerance function `b` with evaluated arguments `args`; `None`
    /// if `b` is not a tolerance function or the arguments are invalid (wrong count,
    /// negative tolerance, non-positive σ count, non-finite values).
    pub fn new(b: Builtin, args: &[f64]) -> Option<ToleranceCall> {
        let (lo, hi) = b.arity();
        if !b.is_tolerance() || args.len() < lo || args.len() > hi {
            return None;
        }
        if args.iter().any(|a| !a.is_finite()) {
            return None;
        }
        let nominal = args[0];
        let (tol, spread) = match b {
            Builtin::Agauss => (args[1], Spread::Gauss { sigmas: args[2] }),
            Builtin::Gauss => (
                nominal.abs() * args[1],
                Spread::Gauss {
                    sigmas: args.get(2).copied().unwrap_or(1.0),
                },
            ),
            Builtin::Aunif => (args[1], Spread::Uniform),
            Builtin::Unif | Builtin::Mc => (nominal.abs() * args[1], Spread::Uniform),
            _ => return None,
        };
        if tol < 0.0 {
            return None;
        }
        if let Spread::Gauss { sigmas } = spread
            && sigmas <= 0.0
        {
            return None;
        }
        Some(ToleranceCall {
            nominal,
            tol,
            spread,
        })
    }

    /// The value for the standardised variate `t` (see the module documentation).
    pub fn value(&self, t: f64) -> f64 {
        self.nominal + self.tol * t
    }

    /// Standard deviation of the sampled value.
    pub fn std_dev(&self) -> f64 {
        self.tol * self.spread.t_std_dev()
    }
}

impl Spread {
    /// Standard deviation of the standardised variate `t`: 1/√3 (uniform) or 1/k.
    pub fn t_std_dev(&self) -> f64 {
        match self {
            Spread::Uniform => 1.0 / 3f64.sqrt(),
            Spread::Gauss { sigmas } => 1.0 / sigmas,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_each_function() {
        let a = ToleranceCall::new(Builtin::Agauss, &[1e3, 30.0, 3.0]).unwrap();
        assert_eq!((a.tol, a.value(1.0)), (30.0, 1030.0));
        assert!((a.std_dev() - 10.0).abs() < 1e-12);
        let g = ToleranceCall::new(Builtin::Gauss, &[2e3, 0.01]).unwrap();
        assert!((g.std_dev() - 20.0).abs() < 1e-12);
        let u = ToleranceCall::new(Builtin::Unif, &[100.0, 0.05]).unwrap();
        assert_eq!(u.value(-1.0), 95.0);
        let m = ToleranceCall::new(Builtin::Mc, &[-100.0, 0.05]).unwrap();
        assert_eq!(m.value(1.0), -95.0);
        let au = ToleranceCall::new(Builtin::Aunif, &[1.0, 0.5]).unwrap();
        assert_eq!(au.value(-1.0), 0.5);
        assert!(ToleranceCall::new(Builtin::Agauss, &[1.0, 0.1, 0.0]).is_none());
        assert!(ToleranceCall::new(Builtin::Unif, &[1.0, -0.1]).is_none());
        assert!(ToleranceCall::new(Builtin::Sin, &[1.0]).is_none());
    }
}
