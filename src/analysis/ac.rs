//! Small-signal AC analysis (`.ac`): the circuit linearised at its DC operating
//! point and (G + jωC)·x = b solved at each frequency, ω = 2πf (f in Hz).
//!
//! G and C are the Jacobians of the static and charge parts of the circuit's
//! equations ([`System::evaluate_split`]), on the transient's sparsity pattern;
//! b holds the independent sources' `AC mag phase` phasors (peak values, phase
//! in degrees as written). The solution x is the phasor of every unknown.

use super::{System, operating_point};
use crate::devices::Complex64;
use crate::error::SimError;
use crate::mna::MatrixPattern;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::reborrow::Reborrow;
use faer::sparse::linalg::lu::{LuSymbolicParams, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};

/// How the frequencies of a sweep are spaced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AcSpacing {
    /// `DEC`: points per decade, fstart·10^(k/N).
    Dec,
    /// `OCT`: points per octave, fstart·2^(k/N).
    Oct,
    /// `LIN`: points in all, equally spaced from fstart to fstop.
    Lin,
}

/// The settings of an `.ac` analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct AcOptions {
    /// How the points are spaced.
    pub spacing: AcSpacing,
    /// Points per decade or octave, or in all (LIN); at least 1.
    pub points: usize,
    /// First frequency, Hz.
    pub fstart: f64,
    /// Last frequency, Hz (included when the grid reaches it).
    pub fstop: f64,
}

/// Most frequencies one `.ac` may ask for.
pub const MAX_AC_POINTS: usize = 10_000_000;

impl AcOptions {
    /// Checks the settings: `points` ≥ 1, 0 < fstart ≤ fstop (0 ≤ fstart for
    /// LIN), all finite, at most [`MAX_AC_POINTS`] frequencies.
    pub fn validate(&self) -> Result<(), String> {
        let (a, b) = (self.fstart, self.fstop);
        if self.points == 0 {
            return Err(".ac needs at least 1 point".into());
        }
        if !a.is_finite() || !b.is_finite() || b < a {
            return Err(format!(
                ".ac: FSTART = {a} Hz and FSTOP = {b} Hz must be finite with FSTART ≤ FSTOP"
            ));
        }
        let positive = self.spacing == AcSpacing::Lin || a > 0.0;
        if a < 0.0 || !positive {
            return Err(format!(
                ".ac DEC/OCT needs FSTART > 0 Hz (logarithmic spacing), got {a}"
            ));
        }
        let n = self.count();
        if n > MAX_AC_POINTS as f64 {
            return Err(format!(
                ".ac asks for {n:.3e} frequencies, more than {MAX_AC_POINTS}"
            ));
        }
        Ok(())
    }

    fn count(&self) -> f64 {
        let per = self.points as f64;
        match self.spacing {
            AcSpacing::Lin => per,
            // As SPICE: every grid point up to FSTOP (a round-off's margin).
            AcSpacing::Dec => ((self.fstop / self.fstart).log10() * per + 1e-9).floor() + 1.0,
            AcSpacing::Oct => ((self.fstop / self.fstart).log2() * per + 1e-9).floor() + 1.0,
        }
    }

    /// The frequencies, Hz, in increasing order (call [`AcOptions::validate`] first).
    pub fn frequencies(&self) -> Vec<f64> {
        let n = self.count() as usize;
        let per = self.points as f64;
        (0..n)
            .map(|k| {
                let k = k as f64;
                match self.spacing {
                    AcSpacing::Lin if n == 1 => self.fstart,
                    AcSpacing::Lin => {
                        self.fstart + (self.fstop - self.fstart) * k / (n as f64 - 1.0)
                    }
                    AcSpacing::Dec => self.fstart * 10f64.powf(k / per),
                    AcSpacing::Oct => self.fstart * 2f64.powf(k / per),
                }
            })
            .collect()
    }
}

/// What an `.ac` computed besides the phasors handed to the sink.
#[derive(Clone, Debug, PartialEq)]
pub struct AcSummary {
    /// Frequencies solved.
    pub points: usize,
    /// How the operating point was found ("newton", "gmin stepping", …).
    pub op_method: &'static str,
    /// Newton iterations of the operating point.
    pub op_iterations: usize,
}

/// Receives each frequency (Hz) of an `.ac` and the phasors of every unknown (index 0 =
/// ground); an error stops the sweep.
pub type AcSink<'a> = dyn FnMut(f64, &[Complex64]) -> Result<(), SimError> + 'a;

/// Runs the `.ac` analysis `opts` on `sys`: the operating point (sources at
/// their DC values, as `.op`), the linearisation there, then one complex
/// solve per frequency. `sink` gets each frequency (Hz) and the phasors of
/// every unknown (index 0 = ground); an error from it stops the sweep. A
/// singular matrix names the frequency.
pub fn ac_analysis(
    sys: &mut System,
    opts: &AcOptions,
    sink: &mut AcSink<'_>,
) -> Result<AcSummary, SimError> {
    opts.validate().map_err(SimError::Analysis)?;
    sys.set_dc_values(true);
    let op = operating_point(sys, None);
    sys.set_dc_values(false);
    let op = op.map_err(|e| SimError::Analysis(format!(".ac: operating point: {e}")))?;
    let mut state = sys.accepted_state().to_vec();
    let mut split = sys.new_split_evaluation();
    sys.evaluate_split(&op.x, 0.0, &mut state, &mut split)
        .map_err(|f| {
            SimError::Analysis(format!(
                ".ac: linearising at the operating point: {}",
                sys.describe_failure(&f)
            ))
        })?;
    let n = sys.size();
    let mut b = vec![Complex64::new(0.0, 0.0); n + 1];
    for d in sys.circuit().devices() {
        d.ac_excitation(&mut b);
    }
    b[0] = Complex64::new(0.0, 0.0);
    let mut lu = ComplexLu::new(sys.pattern())?;
    let nnz = sys.pattern().nnz();
    let mut values = vec![Complex64::new(0.0, 0.0); nnz];
    let mut x = vec![Complex64::new(0.0, 0.0); n + 1];
    let freqs = opts.frequencies();
    for (k, &f) in freqs.iter().enumerate() {
        if k % 64 == 0 {
            sys.check_cancel()?;
        }
        let w = 2.0 * std::f64::consts::PI * f;
        for (v, (g, c)) in values.iter_mut().zip(split.g.iter().zip(&split.c)) {
            *v = Complex64::new(*g, w * c);
        }
        x.copy_from_slice(&b);
        if let Err(unknown) = lu.solve(&values, &mut x) {
            let what = match unknown {
                Some(u) => format!("; cannot determine {}", sys.describe_unknown(u)),
                None => String::new(),
            };
            return Err(SimError::Analysis(format!(
                ".ac: singular matrix at f = {f:e} Hz{what}"
            )));
        }
        sink(f, &x)?;
    }
    Ok(AcSummary {
        points: freqs.len(),
        op_method: op.method,
        op_iterations: op.iterations,
    })
}

/// faer's sparse LU over complex values on a [`MatrixPattern`]: analysed once,
/// factored per frequency, with up to two steps of iterative refinement (as
/// the real solver: macromodels mix conductances of 1e-12 to 1e6 S).
struct ComplexLu {
    n: usize,
    symbolic: SymbolicSparseColMat<usize>,
    lu: SymbolicLu<usize>,
    numeric: NumericLu<usize, Complex64>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
    residual: Vec<Complex64>,
    scale: Vec<f64>,
}

impl ComplexLu {
    fn new(pattern: &MatrixPattern) -> Result<Self, SimError> {
        let n = pattern.size();
        let symbolic = SymbolicSparseColMat::<usize>::new_checked(
            n,
            n,
            pattern.col_ptr().to_vec(),
            None,
            pattern.row_idx().to_vec(),
        );
        let lu =
            factorize_symbolic_lu(symbolic.rb(), LuSymbolicParams::default()).map_err(|e| {
                SimError::Analysis(format!(".ac: cannot analyse the MNA matrix: {e:?}"))
            })?;
        let factor_mem = MemBuffer::new(
            lu.factorize_numeric_lu_scratch::<Complex64>(Par::Seq, Default::default()),
        );
        let solve_mem = MemBuffer::new(lu.solve_in_place_scratch::<Complex64>(1, Par::Seq));
        Ok(ComplexLu {
            n,
            symbolic,
            lu,
            numeric: NumericLu::new(),
            factor_mem,
            solve_mem,
            residual: vec![Complex64::new(0.0, 0.0); n],
            scale: vec![0.0; n],
        })
    }

    /// Factors `values` (CSC order of the pattern, `nnz` of them) and solves in
    /// place: `x[1..=n]` is b on entry, the solution on exit. `Err` on a
    /// singular matrix, with an unknown (1-based) left undetermined if known.
    fn solve(&mut self, values: &[Complex64], x: &mut [Complex64]) -> Result<(), Option<usize>> {
        let n = self.n;
        if n == 0 {
            return Ok(());
        }
        let a = SparseColMatRef::new(self.symbolic.rb(), values);
        let stack = MemStack::new(&mut self.factor_mem);
        self.lu
            .factorize_numeric_lu(&mut self.numeric, a, Par::Seq, stack, Default::default())
            .map_err(|_| None)?;
        let lu = faer::sparse::linalg::lu::LuRef::new_unchecked(&self.lu, &self.numeric);
        let b: Vec<Complex64> = x[1..=n].to_vec();
        let rhs = MatMut::from_column_major_slice_mut(&mut x[1..=n], n, 1);
        lu.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut self.solve_mem));
        let (cp, ri) = (self.symbolic.col_ptr(), self.symbolic.row_idx());
        for _ in 0..2 {
            // r = b − A·x; refine while a row's residual exceeds 64 ε of |b| + |A|·|x|.
            self.residual.copy_from_slice(&b);
            for (s, b) in self.scale.iter_mut().zip(&b) {
                *s = b.norm();
            }
            for c in 0..n {
                let xc = x[c + 1];
                for k in cp[c]..cp[c + 1] {
                    let t = values[k] * xc;
                    self.residual[ri[k]] -= t;
                    self.scale[ri[k]] += t.norm();
                }
            }
            let tol = 64.0 * f64::EPSILON;
            let refine = (self.residual.iter().zip(&self.scale)).any(|(r, s)| r.norm() > tol * s);
            if !refine {
                break;
            }
            let d = MatMut::from_column_major_slice_mut(&mut self.residual, n, 1);
            lu.solve_in_place_with_conj(Conj::No, d, Par::Seq, MemStack::new(&mut self.solve_mem));
            for (x, d) in x[1..=n].iter_mut().zip(&self.residual) {
                *x += d;
            }
        }
        match x[1..=n]
            .iter()
            .position(|v| !v.re.is_finite() || !v.im.is_finite())
        {
            Some(k) => Err(Some(k + 1)),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(spacing: AcSpacing, points: usize, fstart: f64, fstop: f64) -> AcOptions {
        AcOptions {
            spacing,
            points,
            fstart,
            fstop,
        }
    }

    /// The grids SPICE makes: DEC 10 over 10 Hz..100 kHz is 41 points, OCT 20
    /// over 125 Hz..8 kHz is 121 (six octaves), LIN 50 is 50 points with both ends.
    #[test]
    fn frequency_grids_match_spice() {
        let d = opts(AcSpacing::Dec, 10, 10.0, 100e3).frequencies();
        assert_eq!(d.len(), 41);
        assert!((d[40] / 100e3 - 1.0).abs() < 1e-13);
        assert!((d[1] / (10.0 * 10f64.powf(0.1)) - 1.0).abs() < 1e-15);
        let o = opts(AcSpacing::Oct, 20, 125.0, 8e3).frequencies();
        assert_eq!(o.len(), 121);
        assert!((o[120] / 8e3 - 1.0).abs() < 1e-13);
        let l = opts(AcSpacing::Lin, 50, 100.0, 5e3).frequencies();
        assert_eq!(l.len(), 50);
        assert_eq!((l[0], l[49]), (100.0, 5e3));
        assert!((l[1] - 200.0).abs() < 1e-12);
        // FSTOP off the grid: the last point is the last one below it.
        let d = opts(AcSpacing::Dec, 10, 1.0, 15.0).frequencies();
        assert_eq!(d.len(), 12);
        assert!(*d.last().unwrap() < 15.0);
        assert_eq!(opts(AcSpacing::Lin, 1, 5.0, 5.0).frequencies(), vec![5.0]);
    }

    #[test]
    fn bad_settings_are_refused() {
        assert!(opts(AcSpacing::Dec, 0, 1.0, 10.0).validate().is_err());
        assert!(opts(AcSpacing::Dec, 10, 0.0, 10.0).validate().is_err());
        assert!(opts(AcSpacing::Lin, 10, 0.0, 10.0).validate().is_ok());
        assert!(opts(AcSpacing::Oct, 10, 10.0, 1.0).validate().is_err());
        assert!(opts(AcSpacing::Lin, 10, 1.0, f64::NAN).validate().is_err());
        assert!(
            opts(AcSpacing::Dec, 1_000_000, 1e-300, 1e300)
                .validate()
                .is_err()
        );
    }
}
