"""Type stubs of the compiled module `resona._native` (the Rust library's entry points;
use the wrappers in `resona` instead)."""

from typing import Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

class NetlistError(Exception): ...
class SimulationError(Exception): ...

def version() -> str: ...
def grid(text: str) -> npt.NDArray[np.float64]: ...
def check(
    path: str, text: Optional[str], include: List[str], params: Dict[str, float]
) -> Tuple[str, List[str], List[str]]: ...
def op(path: str, text: Optional[str], include: List[str], params: Dict[str, float]) -> Dict[str, float]: ...
def tran(
    path: str,
    text: Optional[str],
    include: List[str],
    params: Dict[str, float],
    tstep: Optional[float] = ...,
    tstop: Optional[float] = ...,
    tstart: Optional[float] = ...,
    tmax: Optional[float] = ...,
    uic: Optional[bool] = ...,
) -> Dict[str, npt.NDArray[np.float64]]: ...
def ac(
    path: str,
    text: Optional[str],
    include: List[str],
    params: Dict[str, float],
    variation: Optional[str] = ...,
    points: Optional[int] = ...,
    fstart: Optional[float] = ...,
    fstop: Optional[float] = ...,
) -> Dict[str, npt.NDArray[np.float64]]: ...
def dc(
    path: str,
    text: Optional[str],
    include: List[str],
    params: Dict[str, float],
    values: Optional[List[float]] = ...,
) -> Dict[str, npt.NDArray[np.float64]]: ...
def fresp(
    path: str,
    text: Optional[str],
    include: List[str],
    params: Dict[str, float],
    source: str,
    omega: List[float],
    probes: List[str],
    direction: str = ...,
    hb: bool = ...,
    steps: int = ...,
    tol: float = ...,
    hz: bool = ...,
    error_controlled_steps: bool = ...,
    harmonics: int = ...,
    max_harmonics: int = ...,
    truncation: float = ...,
    stability_steps: int = ...,
) -> Dict[str, object]: ...
def duffing(
    n: int,
    d: float,
    w0sq: float,
    beta: float,
    delta: float,
    f: float,
    omega: List[float],
    direction: str = ...,
    coupling: str = ...,
    all_driven: bool = ...,
    sine: bool = ...,
) -> Dict[str, Dict[str, object]]: ...
def hb(d: float, w0sq: float, beta: float, delta: float, f: float, omega: List[float]) -> Dict[str, np.ndarray]: ...
def fourier(
    time: List[float], values: List[float], omega: float, periods: int, t_start: float, harmonics: int
) -> Tuple[npt.NDArray[np.uint64], npt.NDArray[np.float64], npt.NDArray[np.float64], float]: ...
def read_raw(path: str) -> List[Dict[str, object]]: ...
def mc(
    path: str,
    text: Optional[str],
    include: List[str],
    params: Dict[str, float],
    runs: Optional[int],
    seed: int,
    tol: Optional[str],
    worst_case: bool,
    asserts: List[str],
    analysis: str,
    measures: List[str],
    source: Optional[str] = ...,
    omega: Optional[List[float]] = ...,
    hz: bool = ...,
    direction: str = ...,
    steps: int = ...,
    pss_tol: float = ...,
) -> Tuple[
    List[str], List[Tuple[int, List[Optional[float]], List[Optional[float]], Optional[str]]], List[str], str
]: ...
def compare(
    path: str,
    text: Optional[str],
    include: List[str],
    params: Dict[str, float],
    source: str,
    probes: List[str],
    n: int,
    d: float,
    w0sq: float,
    beta: float,
    delta: float,
    f: float,
    omega: List[float],
    rc: Optional[float] = ...,
    direction: str = ...,
    steps: int = ...,
    tol: float = ...,
) -> Tuple[float, List[Tuple[str, float, List[float], List[float], bool, bool]]]: ...
