#!/usr/bin/env python3
"""Writes LTspice-format binary raw files for the raw reader's tests.

LTspice does not run here, so these files are built byte by byte after the format as
LTspice writes it (and as spicelib/PyLTspice read it):

- The header is UTF-16LE text without a byte-order mark, one `Key: value` line per
  item, each ended by "\\n" (two bytes, 0x0A 0x00): Title, Date, Plotname, Flags,
  No. Variables, No. Points, Offset, Command, Backannotation, then `Variables:` and
  one line `\\t<index>\\t<name>\\t<type>` per variable, then `Binary:`.
- The binary part follows at once, little-endian, point by point (not fastaccess):
  - real plots (`Flags: real forward`): the scale (time) as an 8-byte float64, then
    every other variable as a 4-byte float32;
  - with `double` among the flags every value is a float64;
  - complex plots (`Flags: complex forward log`, .ac): every value, the frequency too,
    is two float64 (real, imaginary).
- A transient's time may be stored negated: LTspice's waveform compression sets the
  sign bit on some points; the time is the magnitude.
- `stepped` (a `.step` run): the runs follow one another in the one plot, each
  starting again at the first scale value; No. Points counts all of them.

Files (values from closed forms, so the tests can recompute them):

  ltspice_tran_stepped.raw  RC step response v(out) = 1 - exp(-t/(R C)), C = 1u,
                            two runs R = 1k and 2k (`.step param R list 1k 2k`),
                            t = 0, 0.25m, 0.5m, 1m, 2m; I(C1) = (1 - v(out))/R.
                            The second run's points 1 and 3 have their time negated.
  ltspice_ac.raw            RC low-pass H = 1/(1 + j f/fc), fc = 1 kHz, at
                            f = 10, 100, 1k, 10k, 100k Hz.
  ltspice_dc_double.raw     `Flags: real forward double`: a divider v(out) = v1/2,
                            v1 = -1, -0.5, 0, 0.5, 1 (all float64).

Usage: ltspice_gen.py [OUTPUT_DIR]   (default: this script's folder)
"""

import cmath
import math
import os
import struct
import sys

HEADER_TAIL = (
    "Offset:   0.0000000000000000e+000\n"
    "Command: Linear Technology Corporation LTspice XVII\n"
    "Backannotation: u1 1 2\n"
)


def header(title, plotname, flags, variables, points):
    lines = [
        f"Title: * {title}\n",
        "Date: Mon Dec 21 14:07:06 2026\n",
        f"Plotname: {plotname}\n",
        f"Flags: {flags}\n",
        f"No. Variables: {len(variables)}\n",
        f"No. Points: {points:>12}\n",
        HEADER_TAIL,
        "Variables:\n",
    ]
    for i, (name, kind) in enumerate(variables):
        lines.append(f"\t{i}\t{name}\t{kind}\n")
    lines.append("Binary:\n")
    return "".join(lines).encode("utf-16-le")


def tran_stepped():
    c = 1e-6
    times = [0.0, 0.25e-3, 0.5e-3, 1e-3, 2e-3]
    body = b""
    points = 0
    for run, r in enumerate([1e3, 2e3]):
        for k, t in enumerate(times):
            v = 1.0 - math.exp(-t / (r * c))
            i = (1.0 - v) / r
            stored = -t if run == 1 and k in (1, 3) else t
            body += struct.pack("<d", stored) + struct.pack("<ff", v, i)
            points += 1
    head = header(
        "C:\\sim\\rc_step.asc",
        "Transient Analysis",
        "real forward stepped",
        [("time", "time"), ("V(out)", "voltage"), ("I(C1)", "device_current")],
        points,
    )
    return head + body


def ac():
    fc = 1e3
    freqs = [10.0, 100.0, 1e3, 1e4, 1e5]
    body = b""
    for f in freqs:
        h = 1.0 / complex(1.0, f / fc)
        body += struct.pack("<dd", f, 0.0) + struct.pack("<dd", h.real, h.imag)
    head = header(
        "C:\\sim\\rc_ac.asc",
        "AC Analysis",
        "complex forward log",
        [("frequency", "frequency"), ("V(out)", "voltage")],
        len(freqs),
    )
    assert cmath.isclose(1.0 / complex(1.0, 1.0), complex(0.5, -0.5))
    return head + body


def dc_double():
    sweep = [-1.0, -0.5, 0.0, 0.5, 1.0]
    body = b""
    for v in sweep:
        body += struct.pack("<dd", v, v / 2.0)
    head = header(
        "C:\\sim\\divider.asc",
        "DC transfer characteristic",
        "real forward double",
        [("v1", "voltage"), ("V(out)", "voltage")],
        len(sweep),
    )
    return head + body


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    for name, data in [
        ("ltspice_tran_stepped.raw", tran_stepped()),
        ("ltspice_ac.raw", ac()),
        ("ltspice_dc_double.raw", dc_double()),
    ]:
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
