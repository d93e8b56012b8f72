//! DC sweep (`.dc`): the operating point at every value of a swept source's DC
//! value or of the temperature, optionally nested in a second (outer) sweep.
//!
//! Every point starts Newton from the previous point's solution; when that
//! fails it falls back to gmin and source stepping ([`operating_point`], whose
//! loops are bounded). Sources take their written DC values, as in `.op`.
//! The swept source's value and the temperature are restored afterwards.

use super::{System, operating_point};
use crate::error::SimError;

/// What a sweep varies.
#[derive(Clone, Debug, PartialEq)]
pub enum DcVariable {
    /// The DC value (V or A) of the independent V or I source of this (lower-case) name.
    Source(String),
    /// The circuit temperature, °C.
    Temp,
    /// A top-level `.param` (lowercase name): the deck is elaborated again at each value
    /// (`crate::run` does it; [`dc_sweep`] refuses it).
    Param(String),
    /// The resistance (Ω) of the top-level resistor of this lowercase name, set by
    /// elaborating again like [`DcVariable::Param`].
    Resistor(String),
}

impl DcVariable {
    /// The name of the sweep's column, as ngspice writes it: `v-sweep`,
    /// `i-sweep`, `temp-sweep` or `res-sweep`; a parameter's column is its name (ngspice
    /// 39 has no parameter sweep; LTspice names the column so).
    pub fn column(&self) -> &str {
        match self {
            DcVariable::Source(n) if n.starts_with('i') => "i-sweep",
            DcVariable::Source(_) => "v-sweep",
            DcVariable::Temp => "temp-sweep",
            DcVariable::Resistor(_) => "res-sweep",
            DcVariable::Param(p) => p,
        }
    }

    /// Whether each value needs the deck elaborated again: a parameter, a resistor, and the
    /// temperature (R, C, L temperature coefficients and values that read `temper` are
    /// evaluated at elaboration).
    pub fn needs_elaboration(&self) -> bool {
        matches!(
            self,
            DcVariable::Param(_) | DcVariable::Resistor(_) | DcVariable::Temp
        )
    }

    /// For messages: `V1`, `I1`, `R1`, `TEMP` or the parameter's name.
    pub fn label(&self) -> String {
        match self {
            DcVariable::Source(n) | DcVariable::Resistor(n) => n.to_uppercase(),
            DcVariable::Temp => "TEMP".into(),
            DcVariable::Param(p) => p.clone(),
        }
    }

    /// The unit of the values, for messages (empty for a parameter).
    pub fn unit(&self) -> &'static str {
        match self {
            DcVariable::Source(n) if n.starts_with('i') => "A",
            DcVariable::Source(_) => "V",
            DcVariable::Temp => "°C",
            DcVariable::Resistor(_) => "Ω",
            DcVariable::Param(_) => "",
        }
    }
}

/// One sweep: a variable and the values it takes, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct DcSweep {
    /// What is swept.
    pub var: DcVariable,
    /// Its values (V, A or °C).
    pub values: Vec<f64>,
}

/// Most points a `.dc` may ask for (all sweeps together).
pub const MAX_DC_POINTS: usize = 10_000_000;

/// Which sweep spacing a value list is made with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DcSpacing {
    /// `[LIN] start stop step`: start + k·step while within stop.
    Lin,
    /// `DEC start stop n`: n points per decade, start·10^(k/n).
    Dec,
    /// `OCT start stop n`: n points per octave, start·2^(k/n).
    Oct,
}

/// The values of a sweep from `start` to `stop` (both included when the grid
/// reaches `stop`, to a round-off's margin). For LIN `third` is the step (its
/// sign must follow stop − start; zero only when start = stop); for DEC/OCT it
/// is the number of points per decade/octave (start and stop > 0).
pub fn sweep_values(
    spacing: DcSpacing,
    start: f64,
    stop: f64,
    third: f64,
) -> Result<Vec<f64>, String> {
    if ![start, stop, third].iter().all(|v| v.is_finite()) {
        return Err(format!(
            "sweep values must be finite: {start}, {stop}, {third}"
        ));
    }
    let count = match spacing {
        DcSpacing::Lin => {
            if start == stop {
                1.0
            } else if third == 0.0 || (stop - start).signum() != third.signum() {
                return Err(format!(
                    "the step {third} does not lead from {start} to {stop}"
                ));
            } else {
                ((stop - start) / third + 1e-9).floor() + 1.0
            }
        }
        DcSpacing::Dec | DcSpacing::Oct => {
            if start <= 0.0 || stop <= 0.0 || third < 1.0 {
                return Err(format!(
                    "DEC/OCT needs start and stop > 0 and at least 1 point per decade/octave, got {start}, {stop}, {third}"
                ));
            }
            let ratio = stop / start;
            let span = if spacing == DcSpacing::Dec {
                ratio.log10()
            } else {
                ratio.log2()
            };
            (span.abs() * third.floor() + 1e-9).floor() + 1.0
        }
    };
    if count > MAX_DC_POINTS as f64 {
        return Err(format!(
            "{count:.3e} sweep points, more than {MAX_DC_POINTS}"
        ));
    }
    let n = count as usize;
    let per = third.floor();
    let sign = if stop >= start { 1.0 } else { -1.0 };
    Ok((0..n)
        .map(|k| {
            let k = k as f64;
            match spacing {
                DcSpacing::Lin => start + k * third,
                DcSpacing::Dec => start * 10f64.powf(sign * k / per),
                DcSpacing::Oct => start * 2f64.powf(sign * k / per),
            }
        })
        .collect())
}

/// What a `.dc` computed besides the points handed to the sink.
#[derive(Clone, Debug, PartialEq)]
pub struct DcSummary {
    /// Points solved (inner × outer).
    pub points: usize,
    /// Newton iterations in all.
    pub iterations: usize,
    /// Points that needed gmin or source stepping.
    pub stepped: usize,
}

/// Receives each `.dc` point: the inner variable's value and the solution (index 0 =
/// ground); an error stops the sweep.
pub type DcSink<'a> = dyn FnMut(f64, &[f64]) -> Result<(), SimError> + 'a;

/// Runs the `.dc` sweeps `sweeps` (one, or two: `sweeps[0]` inner, `sweeps[1]`
/// outer) on `sys`. `sink` gets the inner variable's value and the solution
/// (index 0 = ground) at every point, in sweep order; an error from it stops
/// the sweep. A point without a solution is an error naming the variables'
/// values; the points before it have been handed to the sink.
pub fn dc_sweep(
    sys: &mut System,
    sweeps: &[DcSweep],
    sink: &mut DcSink<'_>,
) -> Result<DcSummary, SimError> {
    if sweeps.is_empty() || sweeps.len() > 2 {
        return Err(SimError::Analysis(format!(
            ".dc takes one or two sweeps, got {}",
            sweeps.len()
        )));
    }
    // The sources' devices, and what to restore.
    let mut targets = Vec::new();
    for s in sweeps {
        let target = match &s.var {
            DcVariable::Source(name) => {
                let k = (sys.circuit().devices().iter())
                    .position(|d| d.name() == name)
                    .ok_or_else(|| SimError::Analysis(format!(".dc: no source named '{name}'")))?;
                let saved = sys.circuit_mut().devices_mut()[k]
                    .dc_source()
                    .map(|f| (f.dc, f.dc_given))
                    .ok_or_else(|| {
                        SimError::Analysis(format!(
                            ".dc: '{name}' is not an independent V or I source"
                        ))
                    })?;
                Some((k, saved))
            }
            DcVariable::Temp => None,
            DcVariable::Param(_) | DcVariable::Resistor(_) => {
                return Err(SimError::Analysis(format!(
                    ".dc of {}: the circuit must be elaborated again at each value (run the deck)",
                    s.var.label()
                )));
            }
        };
        targets.push(target);
    }
    let saved_temp = sys.options.temp;
    sys.set_dc_values(true);
    let result = run_points(sys, sweeps, &targets, sink);
    sys.set_dc_values(false);
    sys.options.temp = saved_temp;
    for (k, (dc, given)) in targets.iter().flatten() {
        if let Some(f) = sys.circuit_mut().devices_mut()[*k].dc_source() {
            f.dc = *dc;
            f.dc_given = *given;
        }
    }
    result
}

type Target = Option<(usize, (f64, bool))>;

fn set_value(sys: &mut System, target: &Target, v: f64) {
    match target {
        Some((k, _)) => {
            if let Some(f) = sys.circuit_mut().devices_mut()[*k].dc_source() {
                f.dc = v;
                f.dc_given = true;
            }
        }
        None => sys.options.temp = v,
    }
}

fn run_points(
    sys: &mut System,
    sweeps: &[DcSweep],
    targets: &[Target],
    sink: &mut DcSink<'_>,
) -> Result<DcSummary, SimError> {
    let outer: Vec<Option<f64>> = match sweeps.get(1) {
        Some(s) => s.values.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let inner = &sweeps[0];
    let mut last: Option<Vec<f64>> = None;
    let mut summary = DcSummary {
        points: 0,
        iterations: 0,
        stepped: 0,
    };
    for o in outer {
        if let Some(v) = o {
            set_value(sys, &targets[1], v);
        }
        for &v in &inner.values {
            sys.check_cancel()?;
            set_value(sys, &targets[0], v);
            let op = operating_point(sys, last.as_deref()).map_err(|e| {
                let mut at = format!("{} = {v:e} {}", inner.var.label(), inner.var.unit());
                if let (Some(s), Some(ov)) = (sweeps.get(1), o) {
                    at.push_str(&format!(", {} = {ov:e} {}", s.var.label(), s.var.unit()));
                }
                SimError::Analysis(format!(".dc at {at}: {e}"))
            })?;
            summary.points += 1;
            summary.iterations += op.iterations;
            if op.method != "newton" {
                summary.stepped += 1;
            }
            sink(v, &op.x)?;
            last = Some(op.x);
        }
    }
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_values_go_either_way_and_include_the_end() {
        let v = sweep_values(DcSpacing::Lin, 2.0, -2.0, -0.05).unwrap();
        assert_eq!(v.len(), 81);
        assert!((v[80] + 2.0).abs() < 1e-12 && (v[1] - 1.95).abs() < 1e-15);
        let v = sweep_values(DcSpacing::Lin, 0.0, 1e-3, 1e-5).unwrap();
        assert_eq!(v.len(), 101);
        assert_eq!(
            sweep_values(DcSpacing::Lin, 1.0, 1.0, 0.0).unwrap(),
            vec![1.0]
        );
        // A step that does not reach the stop, or none at all.
        assert!(sweep_values(DcSpacing::Lin, 0.0, 1.0, -0.1).is_err());
        assert!(sweep_values(DcSpacing::Lin, 0.0, 1.0, 0.0).is_err());
        assert!(sweep_values(DcSpacing::Lin, 0.0, 1.0, 1e-300).is_err());
    }

    #[test]
    fn logarithmic_values() {
        // PSpice's .DC DEC I1 1n 10m 5: 36 points.
        let v = sweep_values(DcSpacing::Dec, 1e-9, 10e-3, 5.0).unwrap();
        assert_eq!(v.len(), 36);
        assert!((v[35] / 10e-3 - 1.0).abs() < 1e-13);
        // LTspice's .dc oct V1 0.125 8 2: 13 points.
        let v = sweep_values(DcSpacing::Oct, 0.125, 8.0, 2.0).unwrap();
        assert_eq!(v.len(), 13);
        assert!((v[1] - 0.125 * 2f64.sqrt()).abs() < 1e-15);
        assert!(sweep_values(DcSpacing::Dec, 0.0, 1.0, 5.0).is_err());
    }

    #[test]
    fn column_names_are_ngspice_s() {
        assert_eq!(DcVariable::Source("v1".into()).column(), "v-sweep");
        assert_eq!(DcVariable::Source("iin".into()).column(), "i-sweep");
        assert_eq!(DcVariable::Temp.column(), "temp-sweep");
    }
}
