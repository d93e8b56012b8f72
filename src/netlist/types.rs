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
    /// Things the reader accepted but the caller should know about (`.control` blocks and
    /// directives Resona does not run, ...).
    pub warnings: Vec<Warning>,
    /// Every file read, in the order read: the top netlist (when read from a file), then
    /// each `.include` and `.lib` (once per statement that read it).
    pub inputs: Vec<InputFile>,
    /// The `.control` ... `.endc` blocks, in order (parsed, not run).
    pub control: Vec<ControlBlock>,
    /// The parameters `.if`/`.elseif` conditions read, with the condition's location: the
    /// reader chose the branches with their values, so overriding one later is an error.
    pub condition_params: Vec<(String, Loc)>,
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
    /// `M name nd ng ns nb model [off] [k=v ...] [ic=vds,vgs,vbs]`.
    Mosfet {
        /// `[drain, gate, source, bulk]`
        nodes: [String; 4],
        /// Model name.
        model: String,
        /// `off` flag.
        off: bool,
        /// Initial conditions `vds, vgs, vbs`.
        ic: Vec<Expr>,
        /// Other `k=v` (`l`, `w`, `ad`, `m`, ...).
        params: Vec<(String, Expr)>,
    },
    /// `S name n+ n- nc+ nc- model [on|off]` (voltage-controlled) or
    /// `W name n+ n- vctrl model [on|off]` (current-controlled) switch.
    Switch {
        /// `[n+, n-]`
        nodes: [String; 2],
        /// What controls it.
        control: SwitchInput,
        /// Model name (an `SW` model for S, `CSW` for W).
        model: String,
        /// `on`: the switch starts on (default off).
        on: bool,
    },
    /// `K name L1 L2 [L3 ...] k`: mutual inductance M = k·sqrt(Li·Lj) between every pair
    /// of the inductors named.
    Coupling {
        /// Lowercase inductor names, as written (in the element's scope).
        inductors: Vec<String>,
        /// Coupling coefficient k (dimensionless, |k| <= 1).
        coefficient: Expr,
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
            | Diode { nodes, .. }
            | Switch { nodes, .. } => nodes.iter().map(String::as_str).collect(),
            Jfet { nodes, .. } => nodes.iter().map(String::as_str).collect(),
            Mosfet { nodes, .. } => nodes.iter().map(String::as_str).collect(),
            Bjt {
                nodes, substrate, ..
            } => nodes
                .iter()
                .map(String::as_str)
                .chain(substrate.as_deref())
                .collect(),
            Instance { nodes, .. } => nodes.iter().map(String::as_str).collect(),
            Coupling { .. } => Vec::new(),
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
    /// LTspice's series resistance of a voltage source (`Rser=`), Ω.
    pub rser: Option<Expr>,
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
    /// `AM(VA VO MF FC [TD [PHASEC [PHASES]]])`, 4 to 7 values.
    Am(Vec<Expr>),
    /// `SFFM(VO VA [FC [MDI [FS [PHASEC [PHASES]]]]])`, 2 to 7 values.
    Sffm(Vec<Expr>),
    /// `TRNOISE(NA NT [NALPHA [NAMP [RTSAM [RTSCAPT [RTSEMT]]]]])`, 2 to 7 values.
    Trnoise(Vec<Expr>),
    /// `TRRANDOM(TYPE TS [TD [PARAM1 [PARAM2]]])`, 2 to 5 values.
    Trrandom(Vec<Expr>),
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

/// What controls a switch.
#[derive(Debug, Clone, PartialEq)]
pub enum SwitchInput {
    /// S: the voltage `[nc+, nc-]`.
    Voltage([String; 2]),
    /// W: the current of the voltage source named (lowercase).
    Current(String),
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
// Parse-time values, a few per deck: boxing the larger variants would buy nothing.
#[allow(clippy::large_enum_variant)]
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
    /// `.temp t [t2 ...]` (°C). With more than one value (PSpice), every analysis is to
    /// run at each temperature.
    Temp {
        /// The (first) temperature.
        value: Expr,
        /// Further temperatures, in order.
        more: Vec<Expr>,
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
    /// `.ac DEC|OCT|LIN N FSTART FSTOP` (not run yet).
    Ac {
        /// The frequency sweep.
        sweep: AcSweep,
        /// Where.
        loc: Loc,
    },
    /// `.dc` sweep [sweep2]: `sweeps[0]` is the inner (fastest) sweep, an
    /// optional `sweeps[1]` the outer one, as in SPICE.
    Dc {
        /// One or two sweeps.
        sweeps: Vec<Sweep>,
        /// Where.
        loc: Loc,
    },
    /// `.step` (LTspice): one sweep; several `.step` lines nest (at most
    /// three), the first being the innermost.
    Step {
        /// The sweep.
        sweep: Sweep,
        /// Where.
        loc: Loc,
    },
    /// `.meas` / `.measure` (not run yet).
    Meas(Measure),
    /// `.four FREQ [NHARM [NPERIODS]] ov1 ...` (not run yet).
    Four {
        /// Fundamental frequency, Hz.
        freq: Expr,
        /// Number of harmonics (PSpice/LTspice; ngspice's default is 10 when absent).
        harmonics: Option<Expr>,
        /// Number of periods analysed (LTspice; the last period when absent).
        periods: Option<Expr>,
        /// Output vectors, normalised like `.save`'s (`v(out)`, `i(v1)`).
        vectors: Vec<String>,
        /// Where.
        loc: Loc,
    },
    /// A directive Resona reads but does not run (`.noise`, `.tf`, `.sens`, `.pz`, ...):
    /// its lowercase name with the dot (`.noise`) and the rest of the line verbatim.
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
            | Ac { loc, .. }
            | Dc { loc, .. }
            | Step { loc, .. }
            | Four { loc, .. }
            | Other { loc, .. } => loc,
            Meas(m) => &m.loc,
        }
    }
}

impl Directive {
    /// The directive's name as written in a deck, lowercase with the dot (`.tran`,
    /// `.meas`, `.noise`).
    pub fn name(&self) -> &str {
        use Directive::*;
        match self {
            Tran { .. } => ".tran",
            Op { .. } => ".op",
            Options { .. } => ".options",
            Ic { .. } => ".ic",
            Nodeset { .. } => ".nodeset",
            Save { .. } => ".save",
            Temp { .. } => ".temp",
            Global { .. } => ".global",
            Ac { .. } => ".ac",
            Dc { .. } => ".dc",
            Step { .. } => ".step",
            Meas(_) => ".meas",
            Four { .. } => ".four",
            Other { name, .. } => name,
        }
    }
}

/// Point spacing of an `.ac` sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AcSpacing {
    /// `DEC`: `points` per decade.
    Dec,
    /// `OCT`: `points` per octave.
    Oct,
    /// `LIN`: `points` in all, equally spaced.
    Lin,
}

/// The frequency sweep of `.ac` (and of the `ac` control command).
#[derive(Debug, Clone, PartialEq)]
pub struct AcSweep {
    /// How points are spaced.
    pub spacing: AcSpacing,
    /// Points per decade / per octave / in all.
    pub points: Expr,
    /// First frequency, Hz.
    pub fstart: Expr,
    /// Last frequency, Hz.
    pub fstop: Expr,
}

/// What a `.dc` or `.step` sweep varies.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepVar {
    /// The DC value of an independent `V` or `I` source (lowercase name).
    Source(String),
    /// A global parameter (`param NAME`, lowercase).
    Param(String),
    /// The circuit temperature, °C (`TEMP`).
    Temp,
    /// The value of a resistor (lowercase name, ngspice's `.dc R1 …`), Ω.
    Element(String),
    /// A model parameter (LTspice's `.step D DMOD(N) …`): the model's type as written
    /// (`d`, `npn`, …), its name and the parameter, all lowercase.
    ModelParam {
        /// The model type as written on the `.step` line.
        kind: String,
        /// The model's name.
        model: String,
        /// The parameter.
        param: String,
    },
}

/// The values a sweep takes.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepValues {
    /// `[LIN] start stop step`: start, start + step, ... up to stop (both ends included
    /// when the steps reach it).
    Linear {
        /// First value.
        start: Expr,
        /// Last value.
        stop: Expr,
        /// Increment (its sign follows stop − start in SPICE).
        step: Expr,
    },
    /// `DEC start stop points`: `points` per decade.
    Dec {
        /// First value.
        start: Expr,
        /// Last value.
        stop: Expr,
        /// Points per decade.
        points: Expr,
    },
    /// `OCT start stop points`: `points` per octave.
    Oct {
        /// First value.
        start: Expr,
        /// Last value.
        stop: Expr,
        /// Points per octave.
        points: Expr,
    },
    /// `LIST v1 v2 ...`: the values as written.
    List(Vec<Expr>),
}

/// One sweep of `.dc` or `.step`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// What is swept.
    pub var: SweepVar,
    /// The values.
    pub values: SweepValues,
    /// Where the sweep's first word is.
    pub loc: Loc,
}

/// The analysis a `.meas` applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeasAnalysis {
    /// `TRAN`: the abscissa is time, s.
    Tran,
    /// `AC`: the abscissa is frequency, Hz.
    Ac,
    /// `DC`: the abscissa is the (first) swept value.
    Dc,
}

/// Which crossing of a level counts: `RISE=n`, `FALL=n`, `CROSS=n` (n from 1) or `=LAST`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crossing {
    /// The n-th (or last) rising crossing.
    Rise(CrossingCount),
    /// The n-th (or last) falling crossing.
    Fall(CrossingCount),
    /// The n-th (or last) crossing either way.
    Cross(CrossingCount),
}

/// The count of a [`Crossing`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrossingCount {
    /// The n-th, n ≥ 1.
    Nth(u32),
    /// The last one.
    Last,
}

/// A point found on a waveform: `signal = level` at the chosen crossing, after `td`, or
/// simply the abscissa `at`.
// Parse-time values, a few per deck: boxing the larger variants would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum MeasPoint {
    /// `signal VAL=level` (ngspice) or `signal=level` (LTspice; `level` may be another
    /// signal), with `TD=`, `RISE/FALL/CROSS=` and, for `WHEN`, `FROM=`/`TO=`.
    Cross {
        /// The signal (`v(out)`, `vdb(out)`, `v(a)-v(b)`, ...).
        signal: Expr,
        /// The level it crosses (a value or another signal).
        level: Expr,
        /// Delay before crossings count (abscissa units).
        td: Option<Expr>,
        /// Which crossing; `None`: the first crossing either way.
        crossing: Option<Crossing>,
        /// Start of the search window.
        from: Option<Expr>,
        /// End of the search window.
        to: Option<Expr>,
    },
    /// `AT=x`: the abscissa value x itself.
    At(Expr),
}

/// Statistics a `.meas` computes over a window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeasStat {
    /// `AVG`: the mean (integral over the window / its width).
    Avg,
    /// `RMS`: root mean square over the window.
    Rms,
    /// `MIN`
    Min,
    /// `MAX`
    Max,
    /// `PP`: maximum − minimum.
    Pp,
    /// `INTEG` / `INTEGRAL`: the integral over the window (trapezoidal).
    Integ,
    /// `MIN_AT`: the abscissa of the minimum.
    MinAt,
    /// `MAX_AT`: the abscissa of the maximum.
    MaxAt,
    /// The k-th local maximum (k ≥ 1, counted from the start of the scale), refined by
    /// the parabola through it and its neighbours. No `.meas` spelling: `resona mc
    /// --measure` writes it `resamp(V, K)`.
    LocalMax(u32),
    /// The abscissa of [`MeasStat::LocalMax`] (`res(V, K)`).
    LocalMaxAt(u32),
    /// The k-th local minimum (`antiresamp(V, K)`).
    LocalMin(u32),
    /// The abscissa of [`MeasStat::LocalMin`] (`antires(V, K)`).
    LocalMinAt(u32),
}

/// The window a statistic is taken over: `FROM=`/`TO=` (and `TD=`), or LTspice's
/// `TRIG ... TARG ...`. Absent bounds are the analysis' ends.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeasWindow {
    /// Start (abscissa units).
    pub from: Option<Expr>,
    /// End.
    pub to: Option<Expr>,
    /// Delay added to the start (ngspice `TD=`).
    pub td: Option<Expr>,
    /// Start at this point (LTspice `TRIG`).
    pub trig: Option<MeasPoint>,
    /// End at this point (LTspice `TARG`).
    pub targ: Option<MeasPoint>,
}

/// What a `.meas` computes.
// Parse-time values, a few per deck: boxing the larger variants would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum MeasKind {
    /// `TRIG ... TARG ...`: abscissa of the target point minus that of the trigger point.
    TrigTarg {
        /// The trigger.
        trig: MeasPoint,
        /// The target.
        targ: MeasPoint,
    },
    /// `WHEN signal=level ...`: the abscissa where the condition is met.
    When(MeasPoint),
    /// `FIND expr WHEN ...` / `FIND expr AT=x`: the value of `expr` at that point.
    Find {
        /// The value found.
        expr: Expr,
        /// Where (a [`MeasPoint::Cross`] or [`MeasPoint::At`]).
        at: MeasPoint,
    },
    /// `DERIV expr AT=x` / `DERIV expr WHEN ...`: d(expr)/d(abscissa) at that point.
    Deriv {
        /// The differentiated signal.
        expr: Expr,
        /// Where.
        at: MeasPoint,
    },
    /// `AVG|RMS|MIN|MAX|PP|INTEG|MIN_AT|MAX_AT expr` over a window.
    Stat {
        /// Which statistic.
        stat: MeasStat,
        /// The signal.
        expr: Expr,
        /// The window.
        window: MeasWindow,
    },
    /// `PARAM='expr'` (ngspice) / `PARAM expr` (LTspice): an expression of earlier
    /// measurements and parameters.
    Param(Expr),
}

/// A `.meas` / `.measure` (also the `meas` control command).
#[derive(Debug, Clone, PartialEq)]
pub struct Measure {
    /// The analysis; `None` (LTspice, analysis word omitted) means every analysis run.
    pub analysis: Option<MeasAnalysis>,
    /// The result's lowercase name.
    pub name: String,
    /// What is measured.
    pub kind: MeasKind,
    /// Where.
    pub loc: Loc,
}

/// A `.control` ... `.endc` block (ngspice).
#[derive(Debug, Clone, PartialEq)]
pub struct ControlBlock {
    /// The commands, in order.
    pub commands: Vec<ControlCommand>,
    /// The `.control` line.
    pub loc: Loc,
}

/// One command of a `.control` block.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlCommand {
    /// What it is.
    pub kind: ControlKind,
    /// Its first word.
    pub loc: Loc,
    /// The text of each expression of `print`, `wrdata`, `write` and `plot`, as written
    /// (lower case): the names ngspice prints and writes.
    pub texts: Vec<String>,
}

/// What `alter` changes.
#[derive(Debug, Clone, PartialEq)]
pub enum AlterTarget {
    /// `alter NAME = v` / `alter NAME PARAM = v` / `alter @NAME[PARAM] = v`: an element's
    /// value or named parameter (`param` `None`: its principal value).
    Element {
        /// Lowercase element name.
        element: String,
        /// Lowercase parameter name.
        param: Option<String>,
    },
}

/// The ngspice `.control` commands Resona parses (the subset it is to run).
// Parse-time values, a few per deck: boxing the larger variants would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum ControlKind {
    /// `op`
    Op,
    /// `tran tstep tstop [tstart [tmax]] [uic]`
    Tran {
        /// Printing / suggested step, s.
        tstep: Expr,
        /// Stop time, s.
        tstop: Expr,
        /// Start of output, s.
        tstart: Option<Expr>,
        /// Largest step, s.
        tmax: Option<Expr>,
        /// Use initial conditions.
        uic: bool,
    },
    /// `ac dec|oct|lin n fstart fstop`
    Ac(AcSweep),
    /// `dc sweep [sweep2]` (as `.dc`)
    Dc(Vec<Sweep>),
    /// `run`: the analyses of the deck's dot directives.
    Run,
    /// `ic v(node)=value ...`
    Ic(Vec<(String, Expr)>),
    /// `save vectors...` (normalised like `.save`)
    Save(Vec<String>),
    /// `set name[=value] ...`: value text as written (quotes removed), `None` for a flag.
    Set(Vec<(String, Option<String>)>),
    /// `option`/`options k=v flag ...` (as `.options`)
    Option(Vec<(String, OptionValue)>),
    /// `wrdata FILE expr ...`: columns of values.
    Wrdata {
        /// The file, as written.
        file: String,
        /// The vectors.
        vectors: Vec<Expr>,
    },
    /// `write [FILE [expr ...]]`: a raw file.
    Write {
        /// The file, as written (ngspice's default `rawspice.raw` when absent).
        file: Option<String>,
        /// The vectors (every vector when empty).
        vectors: Vec<Expr>,
    },
    /// `print expr ...` (`all` is `Ident("all")`).
    Print(Vec<Expr>),
    /// `meas ...` (as `.meas`)
    Meas(Measure),
    /// `let NAME = expr`: vector arithmetic with `mag db ph real imag` (and `v(..)`,
    /// `i(..)`, vector names).
    Let {
        /// Lowercase vector name.
        name: String,
        /// Its definition.
        value: Expr,
    },
    /// `linearize [vector ...]`
    Linearize(Vec<String>),
    /// `fft vector ...`
    Fft(Vec<String>),
    /// `plot expr ... [vs expr]`, or `hardcopy FILE expr ...` (a plot written to FILE).
    Plot {
        /// The file for `hardcopy`; `None` for `plot`.
        file: Option<String>,
        /// The curves.
        vectors: Vec<Expr>,
        /// The abscissa given by `vs`.
        vs: Option<Expr>,
    },
    /// `echo text`: the rest of the line as written.
    Echo(String),
    /// `rusage [keyword ...]`
    Rusage(Vec<String>),
    /// `quit` / `exit`
    Quit,
    /// `alter ... = value`
    Alter {
        /// What changes.
        target: AlterTarget,
        /// The new value.
        value: Expr,
    },
    /// `unset name ...`
    Unset(Vec<String>),
    /// `setplot NAME`: makes the plot NAME (`tran1`, `ac2`, ...) the current one.
    Setplot(String),
    /// `show ELEMENT [: PARAM ...]`: an element's parameters.
    Show {
        /// Lowercase element name.
        element: String,
        /// The parameters asked for (all when empty).
        params: Vec<String>,
    },
    /// `altermod MODEL p1=v1 ...` or `altermod @MODEL[p]=v`
    Altermod {
        /// Lowercase model name.
        model: String,
        /// Lowercase parameter names and new values.
        params: Vec<(String, Expr)>,
    },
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
