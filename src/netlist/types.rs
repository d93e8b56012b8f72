//! The parsed deck: elements, definitions and directives, with unevaluated values.

use crate::diag::Loc;
use crate::expr::Expr;
use std::fmt;
use std::hash::Hasher;
use std::path::PathBuf;

/// A whole netlist after include expansion.
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    /// The first line of the top file, verbatim (trailing whitespace trimmed), or the text
    /// of a `.title` directive.
    pub title: String,
    /// The top-level statements.
    pub body: Body,
    /// Things the reader accepted but the caller should know about (skipped `.control`
    /// blocks, directives Resona does not run, ...).
    pub warnings: Vec<Warning>,
    /// Every file read, in the order read: the top netlist (when read from a file), then
    /// each `.include` and `.lib` (once per statement that read it).
    pub inputs: Vec<InputFile>,
}

/// A file the reader read, and the content it found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputFile {
    /// The path it was opened by.
    pub path: PathBuf,
    /// The 64-bit FNV-1a hash of its bytes.
    pub hash: u64,
}

impl InputFile {
    /// Records the file at `path` that held `bytes`.
    pub fn new(path: PathBuf, bytes: &[u8]) -> InputFile {
        let mut h = fnv::FnvHasher::default();
        h.write(bytes);
        InputFile {
            path,
            hash: h.finish(),
        }
    }
}

impl Deck {
    /// A fingerprint of what this deck was read from, as 16 hex digits: the 64-bit FNV-1a
    /// hash of the Resona version and of the content hash of every file read, in order. It
    /// changes when the netlist, any file it includes, or the simulator's version changes
    /// (file names and places do not count).
    pub fn input_hash(&self) -> String {
        let mut h = fnv::FnvHasher::default();
        h.write(b"resona ");
        h.write(env!("CARGO_PKG_VERSION").as_bytes());
        for f in &self.inputs {
            h.write(&f.hash.to_le_bytes());
        }
        format!("{:016x}", h.finish())
    }
}

/// A non-fatal remark about the netlist.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// Where.
    pub loc: Loc,
    /// What.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: warning: {}", self.loc, self.message)
    }
}

/// The statements of the top level or of one subcircuit, in source order per category.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Body {
    /// Circuit elements.
    pub elements: Vec<Element>,
    /// `.param` definitions.
    pub params: Vec<ParamDef>,
    /// `.model` definitions.
    pub models: Vec<ModelDef>,
    /// `.subckt` definitions (nested ones stay inside their parent).
    pub subckts: Vec<Subckt>,
    /// `.func` definitions.
    pub funcs: Vec<FuncDef>,
    /// Analysis, option and output directives (normally only at top level).
    pub directives: Vec<Directive>,
}

/// A `.subckt` definition.
#[derive(Debug, Clone, PartialEq)]
pub struct Subckt {
    /// Lowercase name.
    pub name: String,
    /// Pin (port) node names, in order.
    pub pins: Vec<String>,
    /// Parameter defaults from the header (`params: k=v ...` or bare `k=v`).
    pub params: Vec<ParamDef>,
    /// The statements inside.
    pub body: Body,
    /// The `.subckt` line.
    pub loc: Loc,
}

/// `name = value` from `.param`, a subcircuit header or an instance.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDef {
    /// Lowercase name.
    pub name: String,
    /// Unevaluated value.
    pub value: Expr,
    /// Where the name appears.
    pub loc: Loc,
}

/// A `.func name(args) {body}` definition.
#[derive(Debug, Clone, PartialEq)]
pub struct FuncDef {
    /// Lowercase name.
    pub name: String,
    /// Lowercase argument names; they appear as `Expr::Ident` in `body`.
    pub args: Vec<String>,
    /// The body.
    pub body: Expr,
    /// The `.func` line.
    pub loc: Loc,
}

/// A `.model` card.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDef {
    /// Lowercase name.
    pub name: String,
    /// Lowercase type: `d`, `npn`, `pnp`, `njf`, `pjf`, `res`, `cap`, ...
    pub kind: String,
    /// Parameters in source order, names lowercase (`level` included).
    pub params: Vec<(String, Expr)>,
    /// The `.model` line.
    pub loc: Loc,
}

/// One circuit element.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Full lowercase name, e.g. `r1`, `egnd`.
    pub name: String,
    /// What it is and how it connects.
    pub kind: ElementKind,
    /// The element's name on its (first) line.
    pub loc: Loc,
}

/// Element kinds. Node names are lowercase; `nodes` lists them in SPICE order.
#[derive(Debug, Clone, PartialEq)]
pub enum ElementKind {
    /// `R name n+ n- [value] [model] [r=..] [k=v ...]`. `value` holds a positional value or
    /// `r=`; at least one of `value` and `model` is present.
    Resistor {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// Resistance.
        value: Option<Expr>,
        /// Model name.
        model: Option<String>,
        /// Other `k=v` (`tc1`, `tc2`, `m`, `ac`, ...).
        params: Vec<(String, Expr)>,
    },
    /// `C name n+ n- value [model] [ic=..] [k=v ...]` (`c=` may give the value).
    Capacitor {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// Capacitance.
        value: Expr,
        /// Model name.
        model: Option<String>,
        /// Initial voltage.
        ic: Option<Expr>,
        /// Other `k=v` (`m`, `tc1`, ...).
        params: Vec<(String, Expr)>,
    },
    /// `L name n+ n- value [model] [ic=..] [k=v ...]` (`l=` may give the value).
    Inductor {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// Inductance.
        value: Expr,
        /// Model name.
        model: Option<String>,
        /// Initial current.
        ic: Option<Expr>,
        /// Other `k=v`.
        params: Vec<(String, Expr)>,
    },
    /// Independent voltage source `V`.
    VoltageSource {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// DC / AC / transient specification.
        source: SourceSpec,
    },
    /// Independent current source `I` (current flows from n+ through the source to n-).
    CurrentSource {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// DC / AC / transient specification.
        source: SourceSpec,
    },
    /// `E`: voltage-controlled voltage source (linear, POLY, VALUE or TABLE).
    Vcvs {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// The controlling law.
        control: VoltageControl,
    },
    /// `G`: voltage-controlled current source (linear, POLY, VALUE or TABLE).
    Vccs {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// The controlling law.
        control: VoltageControl,
    },
    /// `F`: current-controlled current source.
    Cccs {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// The controlling law.
        control: CurrentControl,
    },
    /// `H`: current-controlled voltage source.
    Ccvs {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// The controlling law.
        control: CurrentControl,
    },
    /// `B name n+ n- V={expr}` or `I={expr}`: behavioural source.
    Behavioral {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// Voltage or current output.
        output: BehavioralOutput,
        /// The runtime expression (`V(..)`, `I(..)`, `time`, params, functions).
        expr: Expr,
        /// Extra `k=v` after a braced expression.
        params: Vec<(String, Expr)>,
    },
    /// `D name n+ n- model [area] [off] [ic=..] [k=v ...]`.
    Diode {
        /// `[anode, cathode]`
        nodes: [String; 2],
        /// Model name.
        model: String,
        /// Area factor.
        area: Option<Expr>,
        /// `off` flag.
        off: bool,
        /// Initial junction voltage.
        ic: Option<Expr>,
        /// Other `k=v` (`m`, `temp`, ...).
        params: Vec<(String, Expr)>,
    },
    /// `J name nd ng ns model [area] [off] [ic=vds,vgs] [k=v ...]`.
    Jfet {
        /// `[drain, gate, source]`
        nodes: [String; 3],
        /// Model name.
        model: String,
        /// Area factor.
        area: Option<Expr>,
        /// `off` flag.
        off: bool,
        /// Initial conditions `vds, vgs`.
        ic: Vec<Expr>,
        /// Other `k=v`.
        params: Vec<(String, Expr)>,
    },
    /// `Q name nc nb ne [ns] model [area] [off] [ic=vbe,vce] [k=v ...]`.
    Bjt {
        /// `[collector, base, emitter]`
        nodes: [String; 3],
        /// Substrate node, if given.
        substrate: Option<String>,
        /// Model name.
        model: String,
        /// Area factor.
        area: Option<Expr>,
        /// `off` flag.
        off: bool,
        /// Initial conditions `vbe, vce`.
        ic: Vec<Expr>,
        /// Other `k=v`.
        params: Vec<(String, Expr)>,
    },
    /// `X name n1 ... nk subckt [params:] [k=v ...]`.
    Instance {
        /// Connection nodes, in pin order.
        nodes: Vec<String>,
        /// Lowercase subcircuit name.
        subckt: String,
        /// Parameter overrides.
        params: Vec<(String, Expr)>,
    },
}

impl ElementKind {
    /// All nodes the element connects, in SPICE order (controlling nodes of linear and POLY
    /// E/G sources excluded).
    pub fn nodes(&self) -> Vec<&str> {
        use ElementKind::*;
        match self {
            Resistor { nodes, .. }
            | Capacitor { nodes, .. }
            | Inductor { nodes, .. }
            | VoltageSource { nodes, .. }
            | CurrentSource { nodes, .. }
            | Vcvs { nodes, .. }
            | Vccs { nodes, .. }
            | Cccs { nodes, .. }
            | Ccvs { nodes, .. }
            | Behavioral { nodes, .. }
            | Diode { nodes, .. } => nodes.iter().map(String::as_str).collect(),
            Jfet { nodes, .. } => nodes.iter().map(String::as_str).collect(),
            Bjt {
                nodes, substrate, ..
            } => nodes
                .iter()
                .map(String::as_str)
                .chain(substrate.as_deref())
                .collect(),
            Instance { nodes, .. } => nodes.iter().map(String::as_str).collect(),
        }
    }
}

/// An independent source's specification. Absent parts are `None`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SourceSpec {
    /// DC value (`DC v` or a bare leading value).
    pub dc: Option<Expr>,
    /// AC magnitude and optional phase in degrees (`AC` alone gives magnitude 1).
    pub ac: Option<(Expr, Option<Expr>)>,
    /// Transient waveform.
    pub transient: Option<TransientSource>,
}

/// Transient waveforms; the argument lists are as written (trailing defaults omitted).
#[derive(Debug, Clone, PartialEq)]
pub enum TransientSource {
    /// `SIN(VO VA [FREQ [TD [THETA [PHASE]]]])`, 2 to 6 values.
    Sin(Vec<Expr>),
    /// `PULSE(V1 V2 [TD [TR [TF [PW [PER [NP]]]]]])`, 2 to 8 values.
    Pulse(Vec<Expr>),
    /// `PWL(t1 v1 t2 v2 ...) [r=..] [td=..]`.
    Pwl {
        /// `(time, value)` points.
        points: Vec<(Expr, Expr)>,
        /// `r` (repeat time) and `td` (delay), lowercase names.
        options: Vec<(String, Expr)>,
    },
    /// `EXP(V1 V2 [TD1 [TAU1 [TD2 [TAU2]]]])`, 2 to 6 values.
    Exp(Vec<Expr>),
}

/// Control law of an `E` or `G` source.
#[derive(Debug, Clone, PartialEq)]
pub enum VoltageControl {
    /// `nc+ nc- gain`: output = gain · V(nc+, nc-).
    Linear {
        /// `[nc+, nc-]`
        control: [String; 2],
        /// Gain (V/V for E, A/V for G).
        gain: Expr,
    },
    /// `POLY(k) (p1+,p1-) ... (pk+,pk-) c0 c1 ...`: SPICE polynomial in the k control
    /// voltages, coefficients in SPICE order.
    Poly {
        /// The k control node pairs.
        control: Vec<[String; 2]>,
        /// Polynomial coefficients.
        coeffs: Vec<Expr>,
    },
    /// `VALUE = {expr}` (PSpice ABM): output = expr.
    Value(Expr),
    /// `TABLE {expr} = (x1,y1) (x2,y2) ...`: piecewise-linear in expr.
    Table {
        /// The table's input expression.
        input: Expr,
        /// `(x, y)` points as written.
        points: Vec<(Expr, Expr)>,
    },
}

/// Control law of an `F` or `H` source.
#[derive(Debug, Clone, PartialEq)]
pub enum CurrentControl {
    /// `vsrc gain`: output = gain · I(vsrc).
    Linear {
        /// Lowercase name of the controlling voltage source.
        source: String,
        /// Gain (A/A for F, V/A for H).
        gain: Expr,
    },
    /// `POLY(k) v1 ... vk c0 c1 ...`: polynomial in the k source currents.
    Poly {
        /// The k controlling voltage sources.
        sources: Vec<String>,
        /// Polynomial coefficients.
        coeffs: Vec<Expr>,
    },
}

/// What a `B` source drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BehavioralOutput {
    /// `V=`: a voltage between n+ and n-.
    Voltage,
    /// `I=`: a current from n+ through the source to n-.
    Current,
}

/// Value of an `.options` item.
#[derive(Debug, Clone, PartialEq)]
pub enum OptionValue {
    /// A numeric value (possibly an expression).
    Number(Expr),
    /// A word, lowercase (`method=gear`).
    Word(String),
    /// A bare flag (`noopiter`).
    Flag,
}

/// Directives other than definitions and includes.
#[derive(Debug, Clone, PartialEq)]
pub enum Directive {
    /// `.tran tstep tstop [tstart [tmax]] [uic]`.
    Tran {
        /// Printing / suggested step.
        tstep: Expr,
        /// Stop time.
        tstop: Expr,
        /// Start of output.
        tstart: Option<Expr>,
        /// Largest step.
        tmax: Option<Expr>,
        /// Use initial conditions (skip the operating point).
        uic: bool,
        /// Where.
        loc: Loc,
    },
    /// `.op`.
    Op {
        /// Where.
        loc: Loc,
    },
    /// `.options` / `.option` / `.opt`: names lowercase.
    Options {
        /// `name` → value, in order.
        items: Vec<(String, OptionValue)>,
        /// Where.
        loc: Loc,
    },
    /// `.ic v(node)=value ...`.
    Ic {
        /// `(node, value)`.
        items: Vec<(String, Expr)>,
        /// Where.
        loc: Loc,
    },
    /// `.nodeset v(node)=value ...`.
    Nodeset {
        /// `(node, value)`.
        items: Vec<(String, Expr)>,
        /// Where.
        loc: Loc,
    },
    /// `.save`, `.print`, `.probe`: output vectors normalised to lowercase `v(a)`,
    /// `v(a,b)`, `i(vsrc)`, `all` (bare node names become `v(name)`).
    Save {
        /// The vectors.
        vectors: Vec<String>,
        /// Where.
        loc: Loc,
    },
    /// `.temp t` (°C).
    Temp {
        /// The temperature.
        value: Expr,
        /// Where.
        loc: Loc,
    },
    /// `.global n ...`.
    Global {
        /// Global node names.
        nodes: Vec<String>,
        /// Where.
        loc: Loc,
    },
    /// A directive Resona reads but does not run (`.four`, `.meas`, `.ac`, `.dc`, `.step`,
    /// ...): its lowercase name with the dot (`.four`) and the rest of the line verbatim.
    Other {
        /// Lowercase name including the dot.
        name: String,
        /// The arguments as written.
        args: String,
        /// Where.
        loc: Loc,
    },
}

impl Directive {
    /// Where the directive appears.
    pub fn loc(&self) -> &Loc {
        use Directive::*;
        match self {
            Tran { loc, .. }
            | Op { loc }
            | Options { loc, .. }
            | Ic { loc, .. }
            | Nodeset { loc, .. }
            | Save { loc, .. }
            | Temp { loc, .. }
            | Global { loc, .. }
            | Other { loc, .. } => loc,
        }
    }
}

impl Body {
    /// Total number of elements including those inside (nested) subcircuit definitions.
    pub fn element_count_deep(&self) -> usize {
        self.elements.len()
            + self
                .subckts
                .iter()
                .map(|s| s.body.element_count_deep())
                .sum::<usize>()
    }

    /// The subcircuit definition named `name` (lowercase) directly in this body.
    pub fn subckt(&self, name: &str) -> Option<&Subckt> {
        self.subckts.iter().find(|s| s.name == name)
    }

    /// The model named `name` (lowercase) directly in this body.
    pub fn model(&self, name: &str) -> Option<&ModelDef> {
        self.models.iter().find(|m| m.name == name)
    }

    /// The element named `name` (lowercase) directly in this body.
    pub fn element(&self, name: &str) -> Option<&Element> {
        self.elements.iter().find(|e| e.name == name)
    }
}
