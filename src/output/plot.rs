//! A SPICE plot: the result of one analysis as a raw file holds it — a scale
//! (time, frequency or the swept value) and named vectors of the same length,
//! real or complex. Measurements ([`crate::measure`]), `.four`, the raw reader
//! and the raw writer all work on it.

use rustfft::num_complex::Complex64;

/// Which analysis a plot holds (what its scale is).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotKind {
    /// `.op`: one point, the scale is a dummy.
    Op,
    /// `.tran`: the scale is time, s.
    Tran,
    /// `.ac`: the scale is frequency, Hz; vectors are complex.
    Ac,
    /// `.dc`: the scale is the swept value (V, A, °C or a parameter).
    Dc,
    /// Anything else a raw file may hold (noise, transfer function, ...).
    Other,
}

impl PlotKind {
    /// The `Plotname:` ngspice writes for it.
    pub fn plot_name(self) -> &'static str {
        match self {
            PlotKind::Op => "Operating Point",
            PlotKind::Tran => "Transient Analysis",
            PlotKind::Ac => "AC Analysis",
            PlotKind::Dc => "DC transfer characteristic",
            PlotKind::Other => "Unknown Analysis",
        }
    }

    /// The kind a `Plotname:` names (ngspice, LTspice and Xyce spellings).
    pub fn from_plot_name(name: &str) -> PlotKind {
        let n = name.to_ascii_lowercase();
        // Xyce's `.step` plots: "Step Analysis: Step 1 of 3 params: ... Transient Analysis".
        if n.contains("transient") {
            PlotKind::Tran
        } else if n.contains("operating point") {
            // Also Xyce's "DC operating point".
            PlotKind::Op
        } else if n.contains("ac analysis") || n.starts_with("ac ") || n == "ac" {
            PlotKind::Ac
        } else if n.contains("dc transfer") || n.starts_with("dc ") || n == "dc" {
            PlotKind::Dc
        } else {
            PlotKind::Other
        }
    }
}

/// The values of a vector.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Real values.
    Real(Vec<f64>),
    /// Complex values (`.ac`).
    Complex(Vec<Complex64>),
}

impl Values {
    /// Number of points.
    pub fn len(&self) -> usize {
        match self {
            Values::Real(v) => v.len(),
            Values::Complex(v) => v.len(),
        }
    }

    /// True when there are no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value at point `i` as a complex number (imaginary part 0 for real data).
    pub fn at(&self, i: usize) -> Complex64 {
        match self {
            Values::Real(v) => Complex64::new(v[i], 0.0),
            Values::Complex(v) => v[i],
        }
    }

    /// The real parts.
    pub fn real(&self) -> Vec<f64> {
        match self {
            Values::Real(v) => v.clone(),
            Values::Complex(v) => v.iter().map(|z| z.re).collect(),
        }
    }

    /// The points `range` only.
    pub fn slice(&self, range: std::ops::Range<usize>) -> Values {
        match self {
            Values::Real(v) => Values::Real(v[range].to_vec()),
            Values::Complex(v) => Values::Complex(v[range].to_vec()),
        }
    }
}

/// One named vector of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Vector {
    /// Its name as written in the file or by Resona (`v(out)`, `i(v1)`, `V(out)`).
    pub name: String,
    /// Its type as a raw file states it: `voltage`, `current`, `time`, `frequency`, ...
    pub unit: String,
    /// The values, one per scale point.
    pub values: Values,
}

/// A scale and the vectors over it.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    /// The circuit's title.
    pub title: String,
    /// What analysis it is.
    pub kind: PlotKind,
    /// The `Plotname:` (e.g. `Transient Analysis`).
    pub name: String,
    /// The scale's name (`time`, `frequency`, `v-sweep`, `v1`, ...).
    pub scale_name: String,
    /// The scale's type (`time`, `frequency`, `voltage`, ...).
    pub scale_unit: String,
    /// The scale values (for `.ac`: frequencies in Hz, the real part of a complex
    /// scale).
    pub scale: Vec<f64>,
    /// The vectors, each as long as the scale.
    pub vectors: Vec<Vector>,
    /// Where each run of a stepped plot (LTspice `.step`, `Flags: stepped`) starts:
    /// indices into the scale, the first 0. Empty for an ordinary plot.
    pub steps: Vec<usize>,
}

impl Plot {
    /// An empty plot of `kind` over `scale_name`.
    pub fn new(title: &str, kind: PlotKind, scale_name: &str) -> Plot {
        let scale_unit = match kind {
            PlotKind::Tran => "time",
            PlotKind::Ac => "frequency",
            _ => "voltage",
        };
        Plot {
            title: title.to_string(),
            kind,
            name: kind.plot_name().to_string(),
            scale_name: scale_name.to_string(),
            scale_unit: scale_unit.to_string(),
            scale: Vec::new(),
            vectors: Vec::new(),
            steps: Vec::new(),
        }
    }

    /// Adds a real vector (builder style).
    pub fn with_real(mut self, name: &str, unit: &str, values: Vec<f64>) -> Plot {
        self.vectors.push(Vector {
            name: name.to_string(),
            unit: unit.to_string(),
            values: Values::Real(values),
        });
        self
    }

    /// Adds a complex vector (builder style).
    pub fn with_complex(mut self, name: &str, unit: &str, values: Vec<Complex64>) -> Plot {
        self.vectors.push(Vector {
            name: name.to_string(),
            unit: unit.to_string(),
            values: Values::Complex(values),
        });
        self
    }

    /// True when any vector is complex.
    pub fn is_complex(&self) -> bool {
        self.vectors
            .iter()
            .any(|v| matches!(v.values, Values::Complex(_)))
    }

    /// The vector named `name`: an exact match first, then one ignoring case.
    pub fn vector(&self, name: &str) -> Option<&Vector> {
        self.vectors.iter().find(|v| v.name == name).or_else(|| {
            self.vectors
                .iter()
                .find(|v| v.name.eq_ignore_ascii_case(name))
        })
    }

    /// The index ranges of the runs of a stepped plot (one range, the whole plot, when
    /// it is not stepped).
    #[allow(clippy::single_range_in_vec_init)] // one range: the whole plot
    pub fn step_ranges(&self) -> Vec<std::ops::Range<usize>> {
        if self.steps.is_empty() {
            return vec![0..self.scale.len()];
        }
        let mut out = Vec::with_capacity(self.steps.len());
        for (k, &s) in self.steps.iter().enumerate() {
            let e = self.steps.get(k + 1).copied().unwrap_or(self.scale.len());
            out.push(s..e);
        }
        out
    }

    /// The points `range` of this plot as a plot of its own (one run of a stepped plot).
    pub fn slice(&self, range: std::ops::Range<usize>) -> Plot {
        Plot {
            title: self.title.clone(),
            kind: self.kind,
            name: self.name.clone(),
            scale_name: self.scale_name.clone(),
            scale_unit: self.scale_unit.clone(),
            scale: self.scale[range.clone()].to_vec(),
            vectors: self
                .vectors
                .iter()
                .map(|v| Vector {
                    name: v.name.clone(),
                    unit: v.unit.clone(),
                    values: v.values.slice(range.clone()),
                })
                .collect(),
            steps: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_from_the_plot_names_of_ngspice_ltspice_and_xyce() {
        for (n, k) in [
            ("Transient Analysis", PlotKind::Tran),
            ("AC Analysis", PlotKind::Ac),
            ("DC transfer characteristic", PlotKind::Dc),
            ("Operating Point", PlotKind::Op),
            ("DC operating point", PlotKind::Op),
            (
                "Step Analysis: Step 2 of 3 params:  name = R value = 2000  Transient Analysis",
                PlotKind::Tran,
            ),
            ("Noise Spectral Density Curves", PlotKind::Other),
        ] {
            assert_eq!(PlotKind::from_plot_name(n), k, "{n}");
            if k != PlotKind::Other {
                assert_eq!(PlotKind::from_plot_name(k.plot_name()), k);
            }
        }
    }

    #[test]
    fn steps_split_a_stepped_plot() {
        let mut p = Plot::new("t", PlotKind::Tran, "time").with_real(
            "v(a)",
            "voltage",
            vec![1.0, 2.0, 3.0, 4.0, 5.0],
        );
        p.scale = vec![0.0, 1.0, 0.0, 0.5, 1.0];
        assert_eq!(p.step_ranges(), vec![0..5]);
        p.steps = vec![0, 2];
        assert_eq!(p.step_ranges(), vec![0..2, 2..5]);
        let s = p.slice(2..5);
        assert_eq!(s.scale, vec![0.0, 0.5, 1.0]);
        assert_eq!(
            s.vector("V(A)").unwrap().values,
            Values::Real(vec![3.0, 4.0, 5.0])
        );
    }
}
