"""Fig. 1 of the reference paper from Python: Q1 and Q2 of the two coupled Duffing
oscillators (d = 0.1, ω0² = 1, β = 1, δ = 1, f = 0.1) against the drive frequency ω —
harmonic balance (curves), the ideal equations by shooting (dots), and the analog-computer
circuit netlists/duffing_pair.cir (rings), side by side.

    python -m venv v && v/bin/pip install ./python matplotlib
    v/bin/python examples/python/paper_fig1.py            # writes fig1.png

ω is dimensionless (time in units of RC); the circuit runs at ω/RC rad/s with
RC = 10 kΩ · 96.4 nF (the netlist's .param R and C) and its drive is f = 0.1 V peak, so
Q_i = A_i / f with A_i the peak amplitude of v(v_i) at the drive frequency.
"""

import argparse
import os
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import resona  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PAIR = os.path.join(HERE, "..", "..", "netlists", "duffing_pair.cir")
RC = 10e3 * 96.4e-9  # s
F = 0.1  # V, peak
EQ = dict(d=0.1, w0sq=1.0, beta=1.0, delta=1.0, f=F)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="fig1.png", help="the figure (PNG or SVG)")
    ap.add_argument("--circuit-points", type=int, default=33, help="circuit frequencies (each ~1 s)")
    args = ap.parse_args()

    t0 = time.monotonic()
    w_hb = resona.grid(0.8, 2.4, 321)
    hb = resona.hb(omega=w_hb, **EQ)
    ode = resona.duffing(n=2, omega=resona.grid(0.8, 2.4, 161), **EQ)
    t_ode = time.monotonic() - t0

    t0 = time.monotonic()
    circuit = resona.load(PAIR)
    w_c = resona.grid(0.8, 2.4, args.circuit_points)
    fr = resona.fresp(circuit, source="VDRV", omega=w_c / RC, probes=["v(v1)", "v(v2)"], direction="up")
    t_circuit = time.monotonic() - t0

    fig, axes = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    for i, ax in enumerate(axes):
        a = hb["a1"] if i == 0 else hb["a2"]
        for stable, style in ((True, "-"), (False, ":")):
            q = np.where(hb["stable"] == stable, a / F, np.nan)
            # One curve per branch so the branches are not joined across ω.
            for b in np.unique(hb["branch"]):
                m = hb["branch"] == b
                ax.plot(hb["omega"][m], q[m], "k" + style, lw=1,
                        label=("HB, stable" if stable else "HB, unstable") if b == 0 else None)
        up = ode.up
        ax.plot(up.omega, up.q[i], "o", ms=3, color="tab:blue", label="equations (shooting)")
        s = fr.up
        ax.plot(s.omega * RC, s.amplitudes[i] / F, "o", ms=7, mfc="none", color="tab:red",
                label="circuit (duffing_pair.cir)")
        ax.set_ylabel(f"$Q_{i + 1}$")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[1].set_xlabel(r"$\omega$ (dimensionless; circuit at $\omega/RC$ rad/s)")
    fig.suptitle("Two coupled Duffing oscillators: d = 0.1, ω0² = 1, β = 1, δ = 1, f = 0.1")
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)

    # Circuit against the equations at the circuit's frequencies (the ODE grid contains them).
    worst = 0.0
    for i in range(2):
        q_ode = np.interp(fr.up.omega * RC, ode.up.omega, ode.up.q[i])
        rel = np.abs(fr.up.amplitudes[i] / F - q_ode) / q_ode
        worst = max(worst, float(np.nanmax(rel)))
    print(f"wrote {args.output}: HB and equations {t_ode:.1f} s, circuit {len(w_c)} points {t_circuit:.1f} s")
    print(f"largest |Q_circuit - Q_equations| / Q_equations: {worst:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
