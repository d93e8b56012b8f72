"""Resona, a SPICE-compatible circuit simulator, from Python.

Every function runs the same Rust library as the ``resona`` command line and returns its
numbers unchanged (the transient's, AC's and DC's values are the CLI's CSV values, which are
printed with round-trip precision). Units are SI (V, A, s, Hz for ``.ac`` frequencies); drive
frequencies ``omega`` are angular, rad/s, except in the ideal Duffing equations (``duffing``,
``hb``), where ω and time are dimensionless. Amplitudes are peak values, never RMS.

Simulations release the GIL; Ctrl-C (``KeyboardInterrupt``) stops any running call: ``op``,
``tran``, ``ac``, ``dc``, ``fresp``, ``mc`` and ``compare`` at their next Newton iteration,
``duffing`` at its next Newton iteration or integrated period, ``hb`` at its next ω.
"""

from __future__ import annotations

import math
import os
from typing import Dict, Iterable, Iterator, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import NetlistError, SimulationError

__all__ = [
    "Circuit",
    "Comparison",
    "MonteCarlo",
    "FrequencyResponse",
    "NetlistError",
    "RawPlot",
    "SimulationError",
    "Sweep",
    "Table",
    "Waveforms",
    "duffing",
    "fourier",
    "fresp",
    "grid",
    "hb",
    "load",
    "compare",
    "mc",
    "read_raw",
]

__version__ = _native.version()

PathLike = Union[str, "os.PathLike[str]"]


class Table(Mapping[str, np.ndarray]):
    """Columns of equal length, by name (case-insensitive), as numpy float64 arrays.

    ``t["v(v1)"]`` is one column; ``t.columns`` their names in order; ``t.to_pandas()`` a
    ``pandas.DataFrame`` (when pandas is installed).
    """

    def __init__(self, columns: Mapping[str, np.ndarray]):
        self._cols: Dict[str, np.ndarray] = dict(columns)
        self._lower = {k.lower(): k for k in self._cols}

    @property
    def columns(self) -> List[str]:
        """Column names, in the CLI's CSV order."""
        return list(self._cols)

    def __getitem__(self, name: str) -> np.ndarray:
        key = self._lower.get(name.lower()) if name not in self._cols else name
        if key is None:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self._cols)}")
        return self._cols[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._cols)

    def __len__(self) -> int:
        return len(self._cols)

    def __repr__(self) -> str:
        rows = len(next(iter(self._cols.values()))) if self._cols else 0
        return f"{type(self).__name__}({rows} rows × {len(self._cols)} columns: {', '.join(self._cols)})"

    def to_pandas(self):
        """The columns as a ``pandas.DataFrame`` (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame(self._cols)


class Waveforms(Table):
    """A transient's waveforms: ``.time`` (s) and one column per saved vector
    (``w["v(v1)"]``, V; ``w["i(v1)"]``, A), one row per accepted time point."""

    @property
    def time(self) -> np.ndarray:
        """Accepted time points, s."""
        return self["time"]


class Circuit:
    """A netlist read by :func:`load`. Each analysis reads the netlist again (with the same
    parameters and include directories) and runs it as ``resona run`` would."""

    def __init__(self, path: str, text: Optional[str], include: List[str], params: Dict[str, float]):
        self._path = path
        self._text = text
        self._include = include
        self._params = params
        self.title, self.unknowns, self.analyses = _native.check(path, text, include, params)

    @property
    def path(self) -> str:
        """The netlist file, or ``"<text>"`` for a netlist given as text."""
        return self._path

    def _args(self):
        return (self._path, self._text, self._include, self._params)

    def __repr__(self) -> str:
        return f"Circuit({self._path!r}, title={self.title!r}, analyses={self.analyses})"

    def op(self) -> Dict[str, float]:
        """The DC operating point: every unknown's vector name (``v(node)``, V;
        ``i(vsource)``, A) and its value. Sources take their written DC values."""
        return dict(_native.op(*self._args()))

    def tran(
        self,
        tstop: Optional[float] = None,
        tmax: Optional[float] = None,
        tstep: Optional[float] = None,
        tstart: Optional[float] = None,
        uic: Optional[bool] = None,
    ) -> Waveforms:
        """The deck's ``.tran``, each setting given overriding the deck's (all in s):
        ``tstop`` final time, ``tmax`` largest step, ``tstep`` printing increment, ``tstart``
        start of output, ``uic`` skip the operating point. A deck without ``.tran`` needs
        ``tstep`` and ``tstop``. Raises :class:`SimulationError` naming the time point when
        the transient fails."""
        return Waveforms(_native.tran(*self._args(), tstep=tstep, tstop=tstop, tstart=tstart, tmax=tmax, uic=uic))

    def ac(
        self,
        variation: Optional[str] = None,
        points: Optional[int] = None,
        fstart: Optional[float] = None,
        fstop: Optional[float] = None,
    ) -> Table:
        """The deck's ``.ac`` (or ``.ac variation points fstart fstop`` when it has none):
        small-signal response at the operating point. Columns: ``frequency`` (Hz), then per
        vector ``vm(...)`` (magnitude, V or A, of the complex phasor of the AC source's
        amplitude) and ``vp(...)`` (phase, radians), as ``resona run`` writes them."""
        return Table(_native.ac(*self._args(), variation=variation, points=points, fstart=fstart, fstop=fstop))

    def dc(self, values: Optional[Sequence[float]] = None) -> Table:
        """The deck's ``.dc`` sweep; ``values`` (V, A or °C) replaces its first sweep's
        values. Columns: ``v-sweep`` (``i-sweep``, ``temp-sweep``), then the saved vectors."""
        vals = None if values is None else [float(v) for v in np.asarray(values, dtype=float).ravel()]
        return Table(_native.dc(*self._args(), values=vals))


def load(
    path_or_text: Union[PathLike, str],
    params: Optional[Mapping[str, float]] = None,
    include: Optional[Iterable[PathLike]] = None,
) -> Circuit:
    """Reads a netlist: a file path, or netlist text (anything with a newline in it).

    ``params`` override the netlist's top-level ``.param`` values (numbers); ``include`` are
    directories searched for ``.include``/``.lib`` files after the netlist's own (then
    ``$RESONA_VENDOR_MODELS``). Raises :class:`NetlistError` (``file:line:col``, the line and
    a caret under the offending name) when it cannot be read or asks for something Resona
    does not run.
    """
    inc = [os.fspath(p) for p in (include or [])]
    prm = {str(k): float(v) for k, v in (params or {}).items()}
    s = os.fspath(path_or_text)
    if "\n" in s:
        return Circuit("<text>", s, inc, prm)
    if not os.path.exists(s):
        raise NetlistError(f"{s}: no such netlist file")
    return Circuit(s, None, inc, prm)


class Sweep:
    """One sweep direction of a frequency response: arrays in sweep order.

    ``omega`` (rad/s; dimensionless for :func:`duffing`), ``amplitudes[i]`` (peak, V or A, of
    probe i's drive-frequency harmonic), ``phases[i]`` (degrees, cosine phase; fresp only),
    ``stable``, ``periodic`` (bool), ``floquet_max`` (largest |Floquet multiplier|, NaN when
    not computed)."""

    def __init__(self, direction: str, d: Mapping[str, object]):
        self.direction = direction
        self.omega: np.ndarray = d["omega"]
        self.amplitudes: List[np.ndarray] = list(d["amplitudes"])
        self.phases: List[np.ndarray] = list(d.get("phases", []))
        self.stable: np.ndarray = d["stable"]
        self.periodic: np.ndarray = d["periodic"]
        self.floquet_max: np.ndarray = d["floquet_max"]
        self.q: List[np.ndarray] = list(d.get("q", []))
        self.periods: Optional[np.ndarray] = d.get("periods")
        self.error: List[Optional[str]] = list(d.get("error", [None] * len(self.omega)))
        self.csv_rows: List[List[str]] = list(d.get("csv_rows", []))

    def __len__(self) -> int:
        return len(self.omega)

    def __repr__(self) -> str:
        return f"Sweep({self.direction!r}, {len(self)} points)"


class FrequencyResponse:
    """The result of :func:`fresp` (or :func:`duffing`): ``.up`` and ``.down`` sweeps
    (``None`` when not asked for), ``.probes``, and ``.header`` (the CLI's CSV header)."""

    def __init__(self, probes: List[str], sweeps: Mapping[str, Mapping[str, object]], header: List[str]):
        self.probes = probes
        self.header = header
        self.up: Optional[Sweep] = Sweep("up", sweeps["up"]) if "up" in sweeps else None
        self.down: Optional[Sweep] = Sweep("down", sweeps["down"]) if "down" in sweeps else None

    @property
    def sweeps(self) -> List[Sweep]:
        """The sweeps computed, up before down."""
        return [s for s in (self.up, self.down) if s is not None]

    def __repr__(self) -> str:
        return f"FrequencyResponse(probes={self.probes}, sweeps={self.sweeps})"


def grid(lo: float, hi: float, n: int) -> np.ndarray:
    """``n`` equally spaced values from ``lo`` to ``hi``, computed exactly as the command
    line computes ``--omega LO:HI:N`` (``numpy.linspace`` may differ in the last bit)."""
    return _native.grid(f"{float(lo)!r}:{float(hi)!r}:{int(n)}")


def _omega_array(omega) -> List[float]:
    if isinstance(omega, str):
        omega = _native.grid(omega)
    arr = np.asarray(omega, dtype=float).ravel()
    return [float(w) for w in arr]


def fresp(
    circuit: Circuit,
    source: str,
    omega,
    probes: Sequence[str],
    direction: str = "both",
    hb: bool = False,
    steps: int = 1000,
    tol: float = 1e-9,
    hz: bool = False,
    error_controlled_steps: bool = False,
    harmonics: int = 8,
    max_harmonics: int = 64,
    truncation: float = 1e-8,
    stability_steps: int = 200,
) -> FrequencyResponse:
    """``resona fresp``: the periodic steady state of ``circuit`` at each drive frequency.

    ``source`` is the driving SIN source; ``omega`` equally spaced angular frequencies,
    rad/s (Hz with ``hz=True``), e.g. ``np.linspace(500, 2800, 47)`` or the CLI's text
    ``"500:2800:47"`` (the points solved are the CLI's grid from its first to its last
    value, see :func:`grid`); ``probes`` the vectors
    whose drive-frequency harmonic is measured (``"v(v1)"``). ``direction`` is ``"up"``,
    ``"down"`` or ``"both"`` (hysteresis shows as the two disagree). ``hb=True`` solves each
    point by harmonic balance. Raises :class:`SimulationError` when points fail.
    """
    d = _native.fresp(
        circuit._path, circuit._text, circuit._include, circuit._params,
        source=source, omega=_omega_array(omega), probes=list(probes), direction=direction,
        hb=hb, steps=steps, tol=tol, hz=hz, error_controlled_steps=error_controlled_steps,
        harmonics=harmonics, max_harmonics=max_harmonics, truncation=truncation,
        stability_steps=stability_steps,
    )
    return FrequencyResponse(list(d["probes"]), d["sweeps"], list(d["header"]))


def duffing(
    n: int = 2,
    d: float = 0.1,
    w0sq: float = 1.0,
    beta: float = 1.0,
    delta: float = 1.0,
    f: float = 0.1,
    omega=None,
    direction: str = "both",
    coupling: str = "position",
    all_driven: bool = False,
    sine: bool = False,
) -> FrequencyResponse:
    """``resona duffing``: the ideal n coupled Duffing equations (paper Eq. 1) swept over
    ``omega`` (dimensionless: any values, in the order of the up sweep; or the CLI's
    ``"LO:HI:N"`` text) by shooting.

    ``x_i'' + d x_i' + w0sq x_i + beta x_i³ + delta·(coupling) = f cos(ω t)`` (oscillator 1
    driven, or all with ``all_driven``; ``sine`` drives with sin). Each sweep has
    ``amplitudes[i]`` (peak A_i of x_i's drive-frequency harmonic), ``q[i] = A_i/f``,
    ``stable``, ``periodic``, ``floquet_max``.
    """
    if omega is None:
        raise TypeError("duffing() needs omega (dimensionless drive frequencies)")
    out = _native.duffing(n, d, w0sq, beta, delta, f, _omega_array(omega), direction, coupling, all_driven, sine)
    header = ["sweep", "omega"] + [f"Q{i + 1}" for i in range(n)] + ["stable", "periodic", "floquet_max"]
    return FrequencyResponse([f"x{i + 1}" for i in range(n)], out, header)


def hb(d: float = 0.1, w0sq: float = 1.0, beta: float = 1.0, delta: float = 1.0, f: float = 0.1, omega=None) -> Table:
    """``resona hb``: every harmonic-balance solution of the two-oscillator equations at each
    ω of ``omega`` (dimensionless; values, or ``"LO:HI:N"``), stable or not. One row per solution: ``omega``, ``a1``, ``a2`` (peak
    amplitudes), ``theta1``, ``theta2`` (phase lags, radians; ``x1 ≈ a1 cos(ωt − θ1)``),
    ``stable``, ``branch`` (0 = lowest a2 at that ω), ``residual``, and ``eigenvalues``
    (complex, shape (rows, 4), the slow-flow Jacobian's, by descending real part)."""
    if omega is None:
        raise TypeError("hb() needs omega (dimensionless drive frequencies)")
    return Table(_native.hb(d, w0sq, beta, delta, f, _omega_array(omega)))


class Harmonics:
    """Fourier harmonics ``k = 0..K`` of a signal: ``k``, ``amplitude`` (peak; k = 0 the
    mean), ``phase`` (cosine phase, radians, relative to t = 0: ``y ≈ Σ A_k cos(kωt + φ_k)``),
    ``omega`` (kω, rad/s), ``freq_hz`` (kω/2π), and ``thd`` = sqrt(Σ_{k≥2} A_k²)/A_1
    (a ratio)."""

    def __init__(self, k, amplitude, phase, thd, omega):
        self.k: np.ndarray = k
        self.amplitude: np.ndarray = amplitude
        self.phase: np.ndarray = phase
        self.thd: float = thd
        self.omega: np.ndarray = k * omega
        self.freq_hz: np.ndarray = self.omega / (2 * math.pi)

    @property
    def phase_deg(self) -> np.ndarray:
        """The phases in degrees (the CLI's ``phase_deg``)."""
        return np.degrees(self.phase)

    def __repr__(self) -> str:
        return f"Harmonics(k=0..{len(self.k) - 1}, thd={self.thd:.4g})"


def fourier(
    time,
    values,
    omega: float,
    periods: int = 1,
    t_start: Optional[float] = None,
    harmonics: int = 9,
) -> Harmonics:
    """``resona fourier``: harmonics of ``values`` sampled at ``time`` (s, possibly
    non-uniform) at the fundamental ``omega`` (rad/s), over ``periods`` whole periods from
    ``t_start`` (default: the last periods of the data), by exact integration of a cubic
    spline through the samples."""
    t = np.ascontiguousarray(time, dtype=float)
    v = np.ascontiguousarray(values, dtype=float)
    if t.ndim != 1 or v.ndim != 1:
        raise ValueError("time and values must be one-dimensional")
    if len(t) == 0:
        raise ValueError("no samples")
    if t_start is None:
        t_start = float(t[-1]) - periods * 2 * math.pi / omega
    k, a, p, d = _native.fourier(t.tolist(), v.tolist(), float(omega), int(periods), float(t_start), int(harmonics))
    return Harmonics(k, a, p, d, float(omega))


class RawPlot(Table):
    """One plot of a raw file: ``.title``, ``.name`` (``"Transient Analysis"``, …),
    ``.scale`` (the scale's name, e.g. ``time``, ``frequency``), ``.units`` by column (the
    file's types: ``time``, ``voltage``, …), and the columns: the scale first (float64; an
    AC plot's frequencies in Hz), then the vectors (complex128 for AC plots, float64
    otherwise)."""

    def __init__(self, d: Mapping[str, object]):
        vecs = d["vectors"]
        super().__init__({name: values for name, _unit, values in vecs})
        self.units: Dict[str, str] = {name: unit for name, unit, _ in vecs}
        self.title: str = d["title"]
        self.name: str = d["name"]
        self.scale: Optional[str] = d["scale"]


def read_raw(path: PathLike) -> List[RawPlot]:
    """Every plot of a SPICE raw file (ngspice, LTspice or Resona; ASCII or binary)."""
    return [RawPlot(d) for d in _native.read_raw(os.fspath(path))]


class MonteCarlo:
    """The result of :func:`mc`: ``.table`` (columns ``sample`` or ``corner``, each
    toleranced element's value in Ω/F/H, each measure; NaN where a unit could not compute
    it), ``.errors`` (unit → why it failed), ``.header`` and ``.csv`` (the CLI's CSV, text),
    ``.summary`` (the CLI's statistics lines)."""

    def __init__(self, header, rows, summary, csv):
        self.header: List[str] = list(header)
        self.csv: str = csv
        self.summary: List[str] = list(summary)
        self.errors: Dict[int, str] = {u: e for u, _, _, e in rows if e}
        names = self.header[:-1]  # the last column is `error`
        nan = float("nan")
        cols = [[] for _ in names]
        for u, values, measures, _ in rows:
            cells = [float(u)] + [nan if v is None else v for v in values] + [nan if m is None else m for m in measures]
            for c, v in zip(cols, cells):
                c.append(v)
        table = {n: np.array(c, dtype=float) for n, c in zip(names, cols)}
        table[names[0]] = table[names[0]].astype(np.int64)
        self.table = Table(table)

    def __repr__(self) -> str:
        return f"MonteCarlo({len(self.table[self.header[0]])} units, columns={self.header[:-1]}, {len(self.errors)} failed)"


def mc(
    circuit: Circuit,
    runs: Optional[int] = None,
    seed: int = 0,
    tol: Optional[Mapping[str, float]] = None,
    analysis: str = "tran",
    measures: Optional[Mapping[str, str]] = None,
    dist: Optional[str] = None,
    worst_case: bool = False,
    asserts: Sequence[str] = (),
    source: Optional[str] = None,
    omega=None,
    hz: bool = False,
    direction: str = "up",
    steps: int = 1000,
    pss_tol: float = 1e-9,
) -> MonteCarlo:
    """``resona mc``: ``runs`` Monte Carlo samples (or, with ``worst_case``, the corners) of
    the netlist's toleranced elements (its ``DEV``/``LOT`` model tolerances, and ``tol``:
    relative tolerance of every element of a kind, ``{"R": 0.01, "C": 0.05}`` = 1 %, 5 %,
    uniform, or Gaussian with ``dist="gauss:3sigma"``). Sample k depends only on
    (``seed``, k). Each unit runs ``analysis``: ``"tran"`` (the deck's ``.tran``) or
    ``"fresp"`` (``source``, ``omega`` in rad/s, ``direction``, ``steps``), and is measured
    by ``measures``: name → ``FUNC(VECTOR, …)`` as the CLI's ``--measure NAME=FUNC(…)``
    (``max``, ``min``, ``pp``, ``rms``, ``avg``, ``at``, ``when``; fresp: ``res``,
    ``antires``, ``resamp``, …)."""
    if not measures:
        raise ValueError("mc() needs measures, e.g. {'vmax': 'max(v(v1))'}")
    if runs is None and not worst_case:
        raise ValueError("mc() needs runs (or worst_case=True)")
    tol_text = None
    if tol:
        parts = [f"{k}={float(v)!r}" for k, v in tol.items()]
        if dist:
            parts.append(f"dist={dist}")
        tol_text = ",".join(parts)
    elif dist:
        raise ValueError("dist needs tol")
    header, rows, summary, csv = _native.mc(
        circuit._path, circuit._text, circuit._include, circuit._params,
        runs=runs, seed=int(seed), tol=tol_text, worst_case=worst_case, asserts=list(asserts),
        analysis=analysis, measures=[f"{k}={v}" for k, v in measures.items()],
        source=source, omega=None if omega is None else _omega_array(omega), hz=hz,
        direction=direction, steps=steps, pss_tol=pss_tol,
    )
    return MonteCarlo(header, rows, summary, csv)


class Comparison:
    """The result of :func:`compare`: ``.rc`` (the time scale, s) and per sweep (``.up``,
    ``.down``) a :class:`Table` with ``omega`` (dimensionless ω·RC), ``Q{i}_circuit``
    (A_i/f of the circuit), ``Q{i}_ode`` (the equations'), ``rel_dev_{i}``
    (|Q_circuit − Q_ode|/Q_ode), ``stable_circuit``, ``stable_ode`` — the CLI's CSV columns,
    by increasing ω."""

    def __init__(self, rc: float, points, n: int):
        self.rc = rc
        self.up: Optional[Table] = None
        self.down: Optional[Table] = None
        for d in ("up", "down"):
            pts = [p for p in points if p[0] == d]
            if not pts:
                continue
            cols: Dict[str, np.ndarray] = {"omega": np.array([p[1] for p in pts])}
            for i in range(n):
                qc = np.array([p[2][i] for p in pts])
                qo = np.array([p[3][i] for p in pts])
                cols[f"Q{i + 1}_circuit"] = qc
                cols[f"Q{i + 1}_ode"] = qo
                cols[f"rel_dev_{i + 1}"] = np.abs(qc - qo) / np.abs(qo)
            cols["stable_circuit"] = np.array([p[4] for p in pts], dtype=bool)
            cols["stable_ode"] = np.array([p[5] for p in pts], dtype=bool)
            setattr(self, d, Table(cols))

    def __repr__(self) -> str:
        return f"Comparison(rc={self.rc:g} s, up={self.up}, down={self.down})"


def compare(
    circuit: Circuit,
    source: str = "VDRV",
    probes: Optional[Sequence[str]] = None,
    omega=None,
    n: int = 2,
    d: float = 0.1,
    w0sq: float = 1.0,
    beta: float = 1.0,
    delta: float = 1.0,
    f: float = 0.1,
    rc: Optional[float] = None,
    direction: str = "both",
    steps: int = 1000,
    tol: float = 1e-9,
) -> Comparison:
    """``resona compare``: the circuit's frequency response against the ideal equations
    (paper Eq. 1 with these ``n``, ``d``, ``w0sq``, ``beta``, ``delta``, ``f``; ``f`` is also
    the drive's peak amplitude in V) on the dimensionless grid ``omega`` (ω·RC, increasing;
    or ``"LO:HI:N"``). The circuit runs at ω/RC rad/s, ``rc`` in s (default: r·c from the
    netlist's parameters, after the circuit's ``params``). ``probes`` default to
    ``v(v1)``…``v(vn)``. An unknown probe or source raises :class:`NetlistError`."""
    if omega is None:
        raise TypeError("compare() needs omega (dimensionless ω·RC)")
    probes = list(probes) if probes is not None else [f"v(v{i + 1})" for i in range(n)]
    r, pts = _native.compare(
        circuit._path, circuit._text, circuit._include, circuit._params, source, probes, n, d, w0sq, beta, delta, f,
        _omega_array(omega), rc=rc, direction=direction, steps=steps, tol=tol,
    )
    return Comparison(r, pts, n)
