#!/usr/bin/env python3
"""Checks the ngspice goldens of tests/decks against closed forms.

Run after regenerate.sh (needs numpy):  python3 tests/decks/check_closed_forms.py
Each check prints the largest deviation found and the bound it must meet; the
script exits 1 if any check fails. The bounds are the ones README.md gives.
"""
import math
import os
import re
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
FAILED = []
K_B = 1.38064852e-23  # J/K, ngspice 39's CONSTboltz (CODATA 2014)
Q_E = 1.6021766208e-19  # C, ngspice 39's CHARGE
T0 = 273.15  # K, CONSTCtoK
GMIN = 1e-12  # S, ngspice's default gmin, across every junction


def vt(temp_c):
    return K_B * (temp_c + T0) / Q_E


def diode_v(i, is_, n, temp_c=27.0, rs=0.0):
    """Terminal voltage of a SPICE diode (gmin in parallel with the junction) at current i."""
    i = np.asarray(i, dtype=float)
    nvt = n * vt(temp_c)
    vd = nvt * np.log1p(np.maximum(i, 0) / is_)
    for _ in range(100):  # Newton on is (exp(vd/nvt) - 1) + gmin vd = i
        e = np.exp(vd / nvt)
        f = is_ * (e - 1) + GMIN * vd - i
        vd = vd - f / (is_ * e / nvt + GMIN)
    return vd + i * rs


def table(case):
    """A wrdata golden as a dict name -> column (numpy array)."""
    path = os.path.join(HERE, case + ".txt")
    with open(path) as f:
        names = f.readline().split()
        rows = [[float(x) for x in line.split()] for line in f if line.strip()]
    data = np.array(rows)
    return {n: data[:, i] for i, n in enumerate(names)}


def printed(case):
    """A "print" golden (lines "name = value") as a dict."""
    out = {}
    with open(os.path.join(HERE, case + ".txt")) as f:
        for line in f:
            m = re.match(r"\s*(\S+)\s*=\s*(\S+)", line)
            if m:
                out[m.group(1)] = float(m.group(2))
    return out


def read_meas(case, suffix=".out"):
    """The .meas lines of an .out golden: name -> value (None if failed)."""
    out = {}
    with open(os.path.join(HERE, case + suffix)) as f:
        for line in f:
            m = re.match(r"^(\w+)\s+=\s+(\S+)", line)
            if m:
                try:
                    out[m.group(1)] = float(m.group(2))
                except ValueError:
                    out[m.group(1)] = m.group(2)
            m = re.match(r"^\s*\.?meas\w*\s+\w+\s+(\w+)\s.*failed!", line, re.IGNORECASE)
            if m:
                out[m.group(1).lower()] = None
    return out


def check(name, err, bound):
    ok = bool(err <= bound)
    print(f"{'ok ' if ok else 'BAD'} {name:48s} {err:10.3e} <= {bound:.1e}")
    if not ok:
        FAILED.append(name)


def rel(a, b, scale=None):
    a = np.asarray(a, dtype=complex)
    b = np.asarray(b, dtype=complex)
    s = np.max(np.abs(b)) if scale is None else scale
    return float(np.max(np.abs(a - b)) / s)


def cplx(t, node):
    return t[f"vr({node})"] + 1j * t[f"vi({node})"]


# ------------------------------------------------------------------ cases
def op_dc_value():
    p = printed("op/dc_value")
    want = {"v(1)": 0.25, "v(2)": 0.1875, "v(3)": -1.0, "v(4)": 0.5,
            "i(v1)": -0.25 / 4e3, "i(v2)": 1e-3, "i(v3)": -0.5 / 2e3}
    check("op/dc_value", max(abs(p[k] - v) for k, v in want.items()), 1e-12)


def op_dc_value_tran():
    t = table("op/dc_value_tran")
    # starts from the pulse's initial value -1 V, not DC 0.25 V
    check("op/dc_value_tran t=0", abs(t["v(2)"][0] + 1.0), 1e-12)
    tt, v = t["time"], t["v(2)"]
    # after the edge (1..2 us) the RC (1 us) charges towards +1 V
    sel = tt >= 2.5e-6
    # exact response to the ramp from t=1u to 2u then constant, tau = 1 us
    tau = 1e-6
    v2 = -1 + 2 * ((1e-6) - tau * (1 - np.exp(-1e-6 / tau))) / 1e-6  # end of ramp
    want = 1 + (v2 - 1) * np.exp(-(tt[sel] - 2e-6) / tau)
    check("op/dc_value_tran RC charge after the edge", float(np.max(np.abs(v[sel] - want))), 2e-4)


def ac_rc_lowpass():
    t = table("ac/rc_lowpass")
    f = t["frequency"]
    h = 1 / (1 + 1j * f / 1e3)
    check("ac/rc_lowpass vr+j vi", rel(cplx(t, "out"), h), 1e-12)
    check("ac/rc_lowpass vm", rel(t["vm(out)"], np.abs(h)), 1e-12)
    check("ac/rc_lowpass vp (radians)", float(np.max(np.abs(t["vp(out)"] - np.angle(h)))), 1e-12)
    check("ac/rc_lowpass vdb", float(np.max(np.abs(t["vdb(out)"] - 20 * np.log10(np.abs(h))))), 1e-10)
    i = -(1 - h) / 1e3  # current into V1's + terminal through the source
    check("ac/rc_lowpass i(V1)", rel(t["real(i(V1))"] + 1j * t["imag(i(V1))"], i), 1e-12)
    check("ac/rc_lowpass ph(i(V1))", float(np.max(np.abs(t["ph(i(V1))"] - np.angle(i)))), 1e-12)


def ac_rlc_bandpass():
    t = table("ac/rlc_bandpass")
    f = t["frequency"]
    w = 2 * np.pi * f
    R, L, C = 10.0, 10e-3, 2.533029591058444e-6
    z = R + 1j * w * L + 1 / (1j * w * C)
    h = R / z
    check("ac/rlc_bandpass grid 125*2^(k/20)", rel(f, 125 * 2 ** (np.arange(len(f)) / 20)), 1e-13)
    check("ac/rlc_bandpass v(out)", rel(cplx(t, "out"), h), 1e-11)
    check("ac/rlc_bandpass vp", float(np.max(np.abs(t["vp(out)"] - np.angle(h)))), 1e-10)
    i = -1 / z
    check("ac/rlc_bandpass i(V1)", rel(t["real(i(V1))"] + 1j * t["imag(i(V1))"], i), 1e-11)
    check("ac/rlc_bandpass db(i(V1))", float(np.max(np.abs(t["db(i(V1))"] - 20 * np.log10(np.abs(i))))), 1e-9)
    k = int(np.argmin(np.abs(f - 1e3)))
    check("ac/rlc_bandpass peak at f0 = 1 kHz: |H| = 1", abs(t["vm(out)"][k] - 1), 1e-10)


def ac_integrator():
    t = table("ac/integrator")
    f = t["frequency"]
    check("ac/integrator LIN grid", rel(f, np.linspace(100, 5000, 50)), 1e-14)
    w = 2 * np.pi * f
    zr = 1 / (1j * w * 10e-9) / 10e3
    a = 1e6
    h = -zr / (1 + (1 + zr) / a)
    vin = 2 * np.exp(1j * np.pi / 4)
    check("ac/integrator finite-gain closed form", rel(cplx(t, "out"), vin * h), 1e-12)
    check("ac/integrator ideal -1/(jwRC)", rel(cplx(t, "out"), vin * (-zr)), 2e-5)
    check("ac/integrator vp(out) = pi/4 + pi/2 - atan...", float(np.max(np.abs(t["vp(out)"] - np.angle(vin * h)))), 1e-10)


def ac_linear_pair():
    t = table("ac/linear_pair")
    wp = 2 * np.pi * t["frequency"] * 10e3 * 96.4e-9
    d, s, delta, f = 0.1, 2.0, 1.0, 0.1
    z = s - wp**2 + 1j * d * wp
    v1 = f * z / (z**2 - delta**2)
    v2 = f * delta / (z**2 - delta**2)
    # the paper's Eq. 9, magnitudes only
    up = (s - wp**2) ** 2 + d**2 * wp**2
    um = (s - wp**2) ** 2 - d**2 * wp**2
    a1 = np.sqrt(f**2 * up / (up**2 + delta**4 - 2 * delta**2 * um))
    a2 = delta * a1 / np.sqrt(up)
    check("ac/linear_pair Eq. 9 is |V1| (closed forms agree)", rel(a1, np.abs(v1)), 1e-13)
    # ideal op-amps vs gain 1e6: the bound is the measured gain effect
    check("ac/linear_pair |V1| vs Eq. 9", rel(t["vm(v1)"], a1), 1e-4)
    check("ac/linear_pair |V2| vs Eq. 9", rel(t["vm(v2)"], a2), 1e-4)
    check("ac/linear_pair V1 complex", rel(cplx(t, "v1"), v1), 1e-4)
    check("ac/linear_pair V2 complex", rel(cplx(t, "v2"), v2), 1e-4)


def dc_vsweep():
    t = table("dc/vsweep")
    v = t["v-sweep"]
    check("dc/vsweep grid 2 ... -2 step -0.05", rel(v, 2 - 0.05 * np.arange(81)), 1e-14)
    check("dc/vsweep v(2) = 0.4 V1", rel(t["v(2)"], 0.4 * v), 1e-13)
    check("dc/vsweep v(3) = 0.2 V1", rel(t["v(3)"], 0.2 * v), 1e-13)
    check("dc/vsweep i(V1) = -V1/1875", rel(t["i(V1)"], -v / 1875), 1e-13)


def dc_isweep_diode():
    t = table("dc/isweep_diode")
    check("dc/isweep_diode v = N Vt ln(1 + I/IS)", float(np.max(np.abs(t["v(a)"] - diode_v(t["i-sweep"], 1e-14, 1.5)))), 2e-9)


def dc_nested():
    t = table("dc/nested")
    v1 = np.tile(np.arange(51) * 0.1, 3)
    v2 = np.repeat([0.0, 0.5, 1.0], 51)
    check("dc/nested scale is V1, repeated per V2", rel(t["v-sweep"], v1), 1e-14)
    want = (v1 / 1e3 + v2 / 2e3) / (1 / 1e3 + 1 / 2e3 + 1 / 4e3)
    check("dc/nested v(out)", rel(t["v(out)"], want), 1e-13)


def dc_temp_diode():
    t = table("dc/temp_diode")
    temp = t["temp-sweep"]
    tk, tn = temp + T0, 27 + T0
    n, eg, xti = 1.05, 1.11, 3.0
    is_t = 1e-14 * np.exp((tk / tn - 1) * eg / (n * vt(temp)) + xti / n * np.log(tk / tn))
    want = np.array([diode_v(100e-6, i, n, tc) for i, tc in zip(is_t, temp)])
    check("dc/temp_diode IS(T) closed form", float(np.max(np.abs(t["v(a)"] - want))), 1e-9)


def dc_resistor_sweep():
    t = table("dc/resistor_sweep")
    r = t["res-sweep"]
    check("dc/resistor_sweep", rel(t["v(2)"], 5e3 / (r + 1e3)), 1e-13)


def dc_dec_diode():
    t = table("dc/dec_diode")
    i = t["i-sweep"]
    check("dc/dec_diode 5 points/decade 1n..10m", rel(i, 1e-9 * 10 ** (np.arange(36) / 5)), 1e-13)
    check("dc/dec_diode with RS", float(np.max(np.abs(t["v(a)"] - diode_v(i, 2.52e-9, 1.752, rs=0.568)))), 1e-9)


def dc_oct():
    t = table("dc/oct")
    v = t["v-sweep"]
    check("dc/oct grid", rel(v, 0.125 * 2 ** (np.arange(13) / 2)), 1e-14)
    check("dc/oct v(2) = V1/4", rel(t["v(2)"], v / 4), 1e-13)


def dc_list():
    t = table("dc/list")
    check("dc/list v(1) = 750 I1", rel(t["v(1)"], 750 * t["i-sweep"]), 1e-13)


def bisect(f, a, b, n=200):
    fa = f(a)
    for _ in range(n):
        m = 0.5 * (a + b)
        fm = f(m)
        if (fm > 0) == (fa > 0):
            a, fa = m, fm
        else:
            b = m
    return 0.5 * (a + b)


def meas_tran():
    m = read_meas("meas/tran")
    tau, tr = 1e-3, 1e-9

    def vout(t):  # response to the 1 ns ramp, exact for t > tr
        return 1 - np.exp(-t / tau) * (tau / tr) * np.expm1(tr / tau)

    def vs(t):
        return 0.5 + np.sin(2 * np.pi * 1e3 * t)

    t10 = bisect(lambda t: vout(t) - 0.1, 1e-6, 1e-3)
    t90 = bisect(lambda t: vout(t) - 0.9, 1e-6, 4e-3)
    t50 = bisect(lambda t: vout(t) - 0.5, 1e-6, 4e-3)
    t3 = 1e-3 + np.arcsin(0.7) / (2 * np.pi * 1e3)
    tmeet = bisect(lambda t: vout(t) - vs(t), 0.8e-3, 1.2e-3)
    want = {
        "trise": t90 - t10, "tau_est": (t90 - t10) / math.log(9), "thalf": t50,
        "v_at_tau": vout(1e-3), "v_cross3": vout(t3),
        "t_rise2": 1e-3 + 1e-3 / 12, "t_fall_last": 4e-3 + 5e-3 / 12, "t_cross3": 1e-3 + 1e-3 / 12,
        "t_td": 3e-3, "t_neg": t50 - 1e-3,
        "s_avg": 0.5, "s_rms": math.sqrt(0.75), "s_min": -0.5, "s_max": 1.5, "s_pp": 2.0,
        "s_integ": 0.125e-3 + 1 / (2 * np.pi * 1e3), "t_meet": tmeet, "pp_over_rms": 2 / math.sqrt(0.75),
    }
    # ngspice prints 6 or 7 significant digits; 1e-5 relative covers the
    # rounding and the sampling at TMAX = 0.1 us
    err = max(abs(m[k] - v) / abs(v) for k, v in want.items())
    check("meas/tran every measure vs closed form (rel)", err, 1e-5)
    check("meas/tran DERIV fails in ngspice 39", 0.0 if m.get("slope", 1) is None else 1.0, 0.0)


def meas_ac():
    m = read_meas("meas/ac")
    R, L, C = 10.0, 10e-3, 2.533029591058444e-6

    def h(f):
        w = 2 * np.pi * f
        return R / (R + 1j * w * L + 1 / (1j * w * C))

    q = 2 * np.pi * 1e3 * L / R
    flo = 1e3 * (math.sqrt(1 + 1 / (4 * q * q)) - 1 / (2 * q))
    fhi = 1e3 * (math.sqrt(1 + 1 / (4 * q * q)) + 1 / (2 * q))
    grid = np.linspace(900, 1100, 401)  # the samples 900 <= f <= 1100 of the 0.5 Hz grid
    hm = np.abs(h(grid))
    avg = float(np.sum(0.5 * (hm[1:] + hm[:-1]) * np.diff(grid)) / (grid[-1] - grid[0]))
    want = {"f_pk": 1e3, "f_lo": flo, "f_hi": fhi, "bw": fhi - flo, "q_est": 1e3 / (fhi - flo),
            "m_500": abs(h(500)), "p_2k": np.angle(h(2e3)), "db_1k5": 20 * math.log10(abs(h(1.5e3))),
            "m_45": math.sqrt(0.5), "re_2k": h(2e3).real, "im_2k": h(2e3).imag, "avg_m": avg}
    err = max(abs(m[k] - v) / abs(v) for k, v in want.items())
    check("meas/ac every measure vs closed form (rel)", err, 1e-5)
    check("meas/ac MAX vdb = 0 dB", abs(m["pk"]), 1e-12)


def meas_dc():
    m = read_meas("meas/dc")
    is_, r = 1e-14, 1e3

    def vd(v1):  # Newton on (v1 - v)/r = is (exp(v/vt) - 1) + gmin v
        v = 0.5 * v1 if v1 < 0.6 else 0.6
        for _ in range(200):
            e = math.exp(v / vt(27))
            f = (v1 - v) / r - is_ * (e - 1) - GMIN * v
            v -= f / (-1 / r - is_ * e / vt(27) - GMIN)
        return v

    grid = np.linspace(1, 2, 1001)
    vg = np.array([vd(x) for x in grid])
    v15 = vd(1.5)
    v_on = bisect(lambda x: vd(x) - 0.6, 0.6, 1.0)
    vin1 = bisect(lambda x: (x - vd(x)) / r - 1e-3, 1.0, 2.0)
    want = {"v_on": v_on, "vd_1v5": v15, "i_1v5": -(1.5 - v15) / r, "vd_max": vd(2.0),
            "i_min": -(1.5 - v15) / r, "vd_avg": float(np.sum(0.5 * (vg[1:] + vg[:-1])) / 1000),
            "vd_pp": vd(2.0) - vd(1.0), "r_on": 1e3, "vin_1ma": vin1}
    err = max(abs(m[k] - v) / abs(v) for k, v in want.items())
    check("meas/dc every measure vs closed form (rel)", err, 1e-5)


def meas_failing():
    m = read_meas("meas/failing")
    failed = [k for k in ("never", "rise9", "late", "no_targ") if m.get(k, 0) is not None]
    check("meas/failing four measures failed", float(len(failed)), 0)
    check("meas/failing PARAM on a failed measure prints 'failed'", 0.0 if m["from_param"] == "failed" else 1.0, 0)
    check("meas/failing good1 = tau ln 2", abs(m["good1"] - 1e-3 * math.log(2)) / 1e-3, 1e-5)


def meas_dc_isweep():
    m = read_meas("meas/dc_isweep")
    check("meas/dc_isweep MAX/AVG fail on i-sweep", 0.0 if m["v_max"] is None and m["v_avg"] is None else 1.0, 0)
    check("meas/dc_isweep FIND/WHEN work", abs(m["v_half"] - 0.5) + abs(m["i_quarter"] - 2.5e-4) * 1e3, 1e-6)


def read_four(case):
    """The .four tables of an .out golden: node -> (thd %, rows [h, f, mag, phase, nmag, nphase])."""
    out, node = {}, None
    with open(os.path.join(HERE, case + ".out")) as f:
        for line in f:
            m = re.match(r"Fourier analysis for (\S+):", line)
            if m:
                node = m.group(1)
                out[node] = [None, []]
                continue
            m = re.search(r"THD: (\S+) %", line)
            if m and node:
                out[node][0] = float(m.group(1))
                continue
            parts = line.split()
            if node and len(parts) == 6 and parts[0].isdigit():
                out[node][1].append([float(x) for x in parts])
    return {k: (v[0], np.array(v[1])) for k, v in out.items()}


def fourier_like_ngspice(t, v, f0, n=10, grid=200):
    """ngspice 39's .four: the last period on a 200-point grid, linear
    interpolation, a direct DFT; sine-referenced phases in degrees."""
    period = 1 / f0
    t0 = t[-1] - period
    tg = t0 + np.arange(grid) * (t[-1] - t0) / grid
    vg = np.interp(tg, t, v)
    k = np.arange(grid)
    mags, phases = [np.mean(vg)], [0.0]
    for j in range(1, n):
        s = 2 / grid * np.sum(vg * np.sin(2 * np.pi * j * k / grid))
        c = 2 / grid * np.sum(vg * np.cos(2 * np.pi * j * k / grid))
        mags.append(math.hypot(s, c))
        phases.append(math.degrees(math.atan2(c, s)))
    mags = np.array(mags)
    thd = 100 * math.sqrt(np.sum((mags[2:] / mags[1]) ** 2))
    return mags, np.array(phases), thd


def four_pure_sine():
    thd, rows = read_four("four/pure_sine")["v(a)"]
    want = np.array([0.2, 1, 0, 0.1, 0, 0, 0, 0, 0, 0])
    # the 200-point chord interpolation of 1 us samples lowers each amplitude by
    # about (w h)^2/12 (3.3e-6 at 1 kHz, 3e-5 at 3 kHz)
    check("four/pure_sine magnitudes vs closed form", float(np.max(np.abs(rows[:, 2] - want))), 1e-5)
    check("four/pure_sine phase of harmonic 3 = 30 deg", abs(rows[3, 3] - 30), 1e-4)
    check("four/pure_sine THD = 10 %", abs(thd - 10), 1e-3)


def four_clipped_sine():
    tabs = read_four("four/clipped_sine")
    t = table("four/clipped_sine")
    for node in ("v(out)", "v(in)"):
        thd, rows = tabs[node]
        mags, ph, thd_py = fourier_like_ngspice(t["time"], t[node], 1e3)
        # the printed table has 6 significant digits
        check(f"four/clipped_sine {node}: algorithm reproduces magnitudes",
              float(np.max(np.abs(rows[:, 2] - mags)) / mags[1]), 5e-6)
        big = mags > 1e-9 * mags[1]
        check(f"four/clipped_sine {node}: phases of non-zero harmonics",
              float(np.max(np.abs(rows[big, 3] - ph[big]))), 1e-4)
        check(f"four/clipped_sine {node}: THD", abs(thd - thd_py) / max(thd, 1e-9) if thd > 1e-6 else abs(thd - thd_py), 1e-5)


def steps_table(case):
    """A steps golden: header names, then rows of numbers (or 'failed')."""
    with open(os.path.join(HERE, case + ".txt")) as f:
        names = f.readline().split()
        rows = [line.split() for line in f if line.strip()]
    def num(x):
        try:
            return float(x)
        except ValueError:
            return None if x == "failed" else x

    return {n: [num(r[i]) for r in rows] for i, n in enumerate(names)}


def diode_is_t(is_, n, temp_c, eg=1.11, xti=3.0):
    tk, tn = temp_c + T0, 27 + T0
    return is_ * math.exp((tk / tn - 1) * eg / (n * vt(temp_c)) + xti / n * math.log(tk / tn))


def temp_temp_list():
    t = steps_table("temp/temp_list.temps")
    for k, tc in enumerate(t["temp"]):
        check(f"temp/temp_list at {tc:g} C: v(1) = 1 + 2e-3 (T - 27)", abs(t["v(1)"][k] - (1 + 2e-3 * (tc - 27))), 1e-12)
        check(f"temp/temp_list at {tc:g} C: diode at 100 uA",
              abs(t["v(2)"][k] - float(diode_v(100e-6, diode_is_t(1e-14, 1, tc), 1, tc))), 1e-12)


def temp_tc_resistor():
    p = printed("temp/tc_resistor")
    want = {"v(1)": 1.16896, "v(2)": 1.16896, "v(3)": 1.128, "v(4)": 0.936}
    check("temp/tc_resistor R (1 + tc1 dT + tc2 dT^2)", max(abs(p[k] - v) for k, v in want.items()), 1e-12)


def diode_r(v1, r, is_, n=1.0, temp_c=27.0):
    """Junction voltage of a diode fed from v1 through r (gmin included)."""
    nvt = n * vt(temp_c)
    v = min(0.5 * v1, 0.6)
    for _ in range(200):
        e = math.exp(v / nvt)
        f = (v1 - v) / r - is_ * (e - 1) - GMIN * v
        v -= f / (-1 / r - is_ * e / nvt - GMIN)
    return v


def step_param_lin():
    t = steps_table("step/param_lin")
    tr = 1e-9
    err = 0.0
    for r, t50, v1m in zip(t["R"], t["t50"], t["v1m"]):
        tau = r * 100e-9
        k = (tau / tr) * math.expm1(tr / tau)  # the 1 ns edge
        err = max(err, abs(t50 - tau * math.log(2 * k)) / t50, abs(v1m - (1 - k * math.exp(-1e-3 / tau))) / v1m)
    check("step/param_lin t50 = tau ln 2, v1m (rel)", err, 1e-5)


def step_param_dec():
    t = steps_table("step/param_dec")
    f = np.array(t["f"])
    check("step/param_dec f = 10^(k/10)", rel(f, 10 ** (np.arange(31) / 10)), 1e-14)
    want = 2 / np.sqrt(1 + (f / 100) ** 2)
    check("step/param_dec pp = 2 |H| (rel)", float(np.max(np.abs(np.array(t["pp"]) - want) / want)), 2e-5)


def step_temp():
    t = steps_table("step/temp")
    err = 0.0
    for tc, va, vr in zip(t["temp"], t["v(a)"], t["v(r)"]):
        want = float(diode_v(100e-6, diode_is_t(1e-14, 1.05, tc), 1.05, tc))
        err = max(err, abs(va - want), abs(vr - (1 + 3e-3 * (tc - 27))))
    check("step/temp diode and TC1 resistor", err, 1e-9)


def step_source():
    t = steps_table("step/source")
    err = max(abs(va - diode_r(v1, 1e3, 1e-14)) for v1, va in zip(t["V1"], t["v(a)"]))
    check("step/source diode behind 1k", err, 1e-9)
    err = max(abs(i + (v1 - va) / 1e3) for v1, va, i in zip(t["V1"], t["v(a)"], t["i(v1)"]))
    check("step/source i(V1) = -(V1 - v)/R", err, 1e-15)


def step_nested():
    t = steps_table("step/nested")
    want = [1 / (2 * math.pi * r * c) for r, c in zip(t["R"], t["C"])]
    check("step/nested 15 runs", abs(len(want) - 15), 0)
    check("step/nested f3db = 1/(2 pi R C) (rel)", max(abs(a - b) / b for a, b in zip(t["f3db"], want)), 1e-5)


def step_model_param():
    t = steps_table("step/model_param")
    err = max(abs(v - float(diode_v(1e-3, 1e-14, n))) for n, v in zip(t["N"], t["v(a)"]))
    check("step/model_param N Vt ln(1 + I/IS)", err, 1e-9)


def scalars(case, occurrence=0):
    """Lines "name = value" of an .out golden (print of scalars): the value of
    each name's occurrence-th line (0: the first)."""
    out, seen = {}, {}
    with open(os.path.join(HERE, case + ".out")) as f:
        for line in f:
            m = re.match(r"^(\S+) = (\S+)$", line.strip())
            if m:
                k = seen.get(m.group(1), 0)
                seen[m.group(1)] = k + 1
                if k == occurrence or (k < occurrence and m.group(1) not in out):
                    try:
                        out[m.group(1)] = float(m.group(2))
                    except ValueError:
                        pass
    return out


def print_tables(case):
    """The tables "Index scale col ..." that print writes to an .out golden:
    name -> values (the first table holding a name; a table may span pages)."""
    cols, names, cur = {}, None, None
    with open(os.path.join(HERE, case + ".out")) as f:
        for line in f:
            parts = line.split()
            if parts[:1] == ["Index"]:
                for n, v in (cur or {}).items():
                    cols.setdefault(n, v)
                names = parts[1:]
                cur = {n: [] for n in names}
                continue
            if names and parts and parts[0].isdigit() and len(parts) == len(names) + 1:
                for n, x in zip(names, parts[1:]):
                    cur[n].append(float(x.rstrip(",")))
    for n, v in (cur or {}).items():
        cols.setdefault(n, v)
    return {k: np.array(v) for k, v in cols.items()}


def control_analog_computer():
    t = table("control/analog_computer")
    w = 1e3
    tt = t["time"]
    # trapezoidal phase error at h = 10 us over 2 periods: (w h)^2/12 w t = 1e-4
    check("control/analog_computer x = cos(w t)", float(np.max(np.abs(t["v(x)"] - np.cos(w * tt)))), 3e-4)
    check("control/analog_computer y = -sin(w t)", float(np.max(np.abs(t["v(y)"] + np.sin(w * tt)))), 3e-4)
    check("control/analog_computer first stored point is t = TSTEP/100, not 0", abs(tt[0] - 1e-7), 1e-20)


def control_vectors():
    t = print_tables("control/vectors")
    f = t["frequency"]
    h = 1 / (1 + 1j * f / 1e3)
    # print writes 7 significant digits (6 for negative numbers)
    for name, want in (("m", np.abs(h)), ("d", 20 * np.log10(np.abs(h))), ("p", np.angle(h)),
                       ("re", h.real), ("im", h.imag), ("pdeg", np.degrees(np.angle(h)))):
        check(f"control/vectors {name}", float(np.max(np.abs(t[name] - want) / np.abs(want))), 1e-5)
    sc = scalars("control/vectors")
    check("control/vectors mean(m)", abs(sc["mean_m"] - np.mean(np.abs(h))) / sc["mean_m"], 1e-6)


def control_linearize_fft():
    sc = scalars("control/linearize_fft")
    n, dt = 512, 15.625e-6
    tt = np.arange(n) * dt
    v = np.sin(2 * np.pi * 1e3 * tt) + 0.25 * np.sin(2 * np.pi * 3e3 * tt)
    span = tt[-1]
    win = 1 - np.cos(2 * np.pi * (tt - span) / span)
    spec_h = np.abs(np.fft.rfft(v * win)) / (n / 2)
    spec_n = np.abs(np.fft.rfft(v)) / (n / 2)
    check("control/linearize_fft frequency[8] = 8/span", abs(sc["frequency[8]"] - 8 / span) / 1e3, 1e-9)
    # linearize interpolates the transient's 1 us points: 1e-5 of the amplitude
    err = max(abs(sc[f"mg[{k}]"] - spec_h[k]) for k in (7, 8, 9, 23, 24, 25, 16))
    check("control/linearize_fft hanning spectrum", err, 2e-5)
    sc2 = scalars("control/linearize_fft", occurrence=1)
    err = max(abs(sc2[f"mg[{k}]"] - spec_n[k]) for k in (0, 8, 16, 24, 256))
    check("control/linearize_fft specwindow=none: 1 and 0.25", err, 2e-5)


def control_meas_control():
    sc = scalars("control/meas_control")
    check("control/meas_control tau = thalf/ln 2", abs(sc["tau"] - 1e-3) / 1e-3, 5e-6)
    check("control/meas_control ratio = ln 9/ln 2", abs(sc["ratio"] - math.log(9) / math.log(2)), 1e-5)


def control_alter_runs():
    sc = []
    with open(os.path.join(HERE, "control/alter_runs.out")) as f:
        for line in f:
            m = re.match(r"^v\((a|b)\) = (\S+)$", line.strip())
            if m:
                sc.append(float(m.group(2)))
    runs = [(1e-3, 100, 1e-14), (1e-3, 200, 1e-14), (1e-3, 200, 1e-12), (2e-3, 200, 1e-12)]
    err = 0.0
    for k, (i1, r2, is_) in enumerate(runs):
        va = bisect(lambda va: va / 1e3 + (va - diode_r(va, r2, is_)) / r2 - i1, 0.0, 2.0)
        err = max(err, abs(sc[2 * k] - va), abs(sc[2 * k + 1] - diode_r(va, r2, is_)))
    check("control/alter_runs four operating points", err, 1e-9)


def mos1_ids(vgs, vds, beta, vto, lam):
    """Shichman-Hodges drain current at VBS = 0 (NMOS, vds >= 0)."""
    vov = vgs - vto
    if vov <= 0:
        return 0.0
    if vds < vov:
        return beta * (vov - vds / 2) * vds * (1 + lam * vds)
    return beta / 2 * vov * vov * (1 + lam * vds)


def mos_l1_outchar():
    t = table("mos/l1_outchar")
    vds = t["v-sweep"]
    vgs = np.repeat(np.arange(6.0), 101)
    beta = 2e-5 * 10 / 1.8 * 2
    ich = np.array([mos1_ids(g, d, beta, 0.7, 0.02) for g, d in zip(vgs, vds)])
    # the drain-bulk junction (IS = 1e-14 per device, times M) and gmin leak
    want = ich + 2 * 1e-14 * (1 - np.exp(-vds / vt(27))) + GMIN * vds
    check("mos/l1_outchar Shichman-Hodges with M and LD (A)", float(np.max(np.abs(-t["i(VDS)"] - want))), 1e-13)


def newton2(f, x, n=100):
    """Newton with a finite-difference Jacobian for a small system f(x) = 0."""
    x = np.array(x, dtype=float)
    for _ in range(n):
        fx = np.array(f(x))
        jac = np.empty((len(x), len(x)))
        for k in range(len(x)):
            dx = np.zeros(len(x))
            dx[k] = 1e-7 * max(1.0, abs(x[k]))
            jac[:, k] = (np.array(f(x + dx)) - fx) / dx[k]
        x = x - np.linalg.solve(jac, fx)
    return x


def mos_l1_geometry():
    t = table("mos/l1_geometry")
    m, beta = 3, 5e-5 * 20 / 0.9 * 3
    rd, rs = 100 * 4 / m, 100 * 5 / m
    vt27 = vt(27)

    def junction(v):  # bulk-junction current (IS = 1e-14 per device, times M) and gmin
        return m * 1e-14 * (math.exp(v / vt27) - 1) + GMIN * v

    err = 0.0
    for vgs, i in zip(t["v-sweep"], -t["i(VDS)"]):
        def f(x):  # x = (internal drain, internal source); bulk at 0
            vd, vs = x
            ich = mos1_ids(vgs - vs, vd - vs, beta, 0.8, 0.01)
            return [(5 - vd) / rd - ich + junction(-vd), ich + junction(-vs) - vs / rs]
        vd, _vs = newton2(f, [5.0, 0.0])
        want = (5 - vd) / rd
        err = max(err, abs(i - want) / max(want, 1e-9))
    check("mos/l1_geometry RD = RSH NRD/M, RS = RSH NRS/M (rel)", err, 1e-8)


def mos_l1_temp():
    t = table("mos/l1_temp")
    reft, tnom = 300.15, 300.15
    kp, vto, gamma, phi, lam = 2e-5, 0.7, 0.5, 0.65, 0.02

    def eg(tk):
        return 1.16 - 7.02e-4 * tk * tk / (tk + 1108)

    def pbfact(tk):
        arg = -eg(tk) / (2 * K_B * tk) + 1.1150877 / (K_B * 2 * reft)
        return -2 * (K_B * tk / Q_E) * (1.5 * math.log(tk / reft) + Q_E * arg)

    err = 0.0
    for tc, i in zip(t["temp-sweep"], -t["i(VDS)"]):
        tk = tc + T0
        ratio = tk / tnom
        tkp = kp / (ratio * math.sqrt(ratio))
        phio = (phi - pbfact(tnom)) / (tnom / reft)
        tphi = tk / reft * phio + pbfact(tk)
        tvbi = vto - gamma * math.sqrt(phi) + 0.5 * (eg(tnom) - eg(tk)) + 0.5 * (tphi - phi)
        tvto = tvbi + gamma * math.sqrt(tphi)
        ich = mos1_ids(2.0, 3.0, tkp * 10 / 2, tvto, lam)
        isat = 1e-14 * math.exp(-eg(tk) / (K_B * tk / Q_E) + eg(tnom) / (K_B * tnom / Q_E))
        want = ich + isat * (1 - math.exp(-3 / (K_B * tk / Q_E))) + GMIN * 3
        err = max(err, abs(i - want) / want)
    check("mos/l1_temp KP(T), VTO(T) (SPICE level-1 equations, rel)", err, 1e-8)


def mos_inverters():
    for lv in (1, 2, 3):
        t = table(f"mos/l{lv}_inverter")
        tt, vout = t["time"], t["v(out)"]
        ok = (vout[0] > 4.99 and np.max(vout[(tt > 5e-9) & (tt < 10e-9)]) < 0.01
              and np.min(vout[(tt > 15e-9) & (tt < 21e-9)]) > 4.99)
        # propagation delay: input at 2.5 V (rising at 2.5 ns) to output at 2.5 V
        tpd = bisect(lambda x: np.interp(x, tt, vout) - 2.5, 2.0e-9, 6e-9) - 2.5e-9
        check(f"mos/l{lv}_inverter switches (rail to rail)", 0.0 if ok else 1.0, 0)
        check(f"mos/l{lv}_inverter falling delay in (0, 1 ns) [{tpd * 1e12:.1f} ps]", 0.0 if 0 < tpd < 1e-9 else 1.0, 0)


def switch_s_relaxation():
    m = read_meas("switch/s_relaxation")
    r, c, ron, roff = 10e3, 100e-9, 100.0, 1e9

    def par(a, b):
        return a * b / (a + b)

    v1, tau1 = 5 * roff / (r + roff), c * par(r, roff)
    v2, tau2 = 5 * ron / (r + ron), c * par(r, ron)
    t1 = tau1 * math.log((v1 - 1.5) / (v1 - 3.5))
    t2 = tau2 * math.log((3.5 - v2) / (1.5 - v2))
    # a switch changes state at a time point: its instant is resolved to about
    # one step (TMAX = 50 ns) of the 8.6 us discharge
    check("switch/s_relaxation period t1 + t2 (rel)", abs(m["period"] - (t1 + t2)) / (t1 + t2), 1e-3)
    check("switch/s_relaxation first rise to 3.4 V (rel)",
          abs(m["t_first"] - tau1 * math.log(v1 / (v1 - 3.4))) / m["t_first"], 1e-5)
    check("switch/s_relaxation swings between VT -+ VH", max(abs(m["v_max"] - 3.5), abs(m["v_min"] - 1.5)), 5e-3)


def switch_w_modes():
    m = read_meas("switch/w_modes")
    # switching instants resolved to one 1 us step of a 1 V/ms ramp: 1 mV
    check("switch/w_modes HOLD at -2 V", abs(m["v_hold"] + 2), 1e-3)
    check("switch/w_modes end at -2.98 V (bump inside the hysteresis ignored)", abs(m["v_end"] + 2.98), 1e-3)
    check("switch/w_modes OPERATE starts at 1.02 ms", abs(m["t_start"] - 1.03e-3), 2e-6)
    check("switch/w_modes HOLD starts at 3.02 ms", abs(m["t_hold"] - 3.01e-3), 2e-6)


def coupled_transformer():
    t = table("coupled/transformer")
    w = 2 * np.pi * t["frequency"]
    l1, l2, k = 1e-3, 4e-3, 0.98
    mu = k * math.sqrt(l1 * l2)
    vs = []
    for wk in w:
        a = np.array([[50 + 1j * wk * l1, -1j * wk * mu], [-1j * wk * mu, 1e3 + 1j * wk * l2]])
        _i1, i2 = np.linalg.solve(a, [1, 0])
        vs.append(1e3 * i2)
    check("coupled/transformer v(s) (two-port closed form)", rel(cplx(t, "s"), np.array(vs)), 1e-10)


def coupled_transformer_tran():
    t = table("coupled/transformer_tran")
    w = 2 * np.pi * 1e3
    l1, l2, k = 1e-3, 4e-3, 0.98
    mu = k * math.sqrt(l1 * l2)
    a = np.array([[50 + 1j * w * l1, -1j * w * mu], [-1j * w * mu, 1e3 + 1j * w * l2]])
    h = 1e3 * np.linalg.solve(a, [1, 0])[1]
    want = abs(h) * np.sin(w * t["time"] + np.angle(h))
    # steady state after 200 time constants; trapezoidal error at 1 us steps ~ 1e-5
    check("coupled/transformer_tran steady state = phasor", float(np.max(np.abs(t["v(s)"] - want))) / abs(h), 1e-4)
    m = read_meas("coupled/transformer_tran")
    check("coupled/transformer_tran PP = 2|H| (rel)", abs(m["pp"] - 2 * abs(h)) / (2 * abs(h)), 1e-5)


def inductance_matrix(ks):
    l = np.array([1e-3, 2e-3, 3e-3])
    m = np.diag(l).astype(complex)
    for (i, j), k in ks.items():
        m[i, j] = m[j, i] = k * math.sqrt(l[i] * l[j])
    return m


def three_inductors(case, ks):
    t = table(case)
    w = 2 * np.pi * t["frequency"]
    lm = inductance_matrix(ks)
    vb, vc = [], []
    for wk in w:
        # branch currents i1 (into L1 from node a), i2, i3 (into L2, L3 from b, c):
        # v = jw Lm i; node a: (1 - va)/10 = i1; node b: -vb/100 = i2; node c: -jwC vc = i3
        z = 1j * wk * lm
        a = z + np.diag([10.0, 100.0, 1 / (1j * wk * 1e-9)])
        i = np.linalg.solve(a, [1, 0, 0])
        vb.append(-100 * i[1])
        vc.append(-i[2] / (1j * wk * 1e-9))
    check(f"{case} v(b)", rel(cplx(t, "b"), np.array(vb)), 1e-9)
    check(f"{case} v(c)", rel(cplx(t, "c"), np.array(vc)), 1e-9)


def coupled_three_coupled():
    three_inductors("coupled/three_coupled", {(0, 1): 0.9, (1, 2): 0.8, (0, 2): 0.7})


def coupled_k_multi():
    three_inductors("coupled/k_multi.pairs", {(0, 1): 0.9, (1, 2): 0.9, (0, 2): 0.9})
    with open(os.path.join(HERE, "coupled/k_multi.out")) as f:
        rejected = "unknown parameter (l3)" in f.read()
    check("coupled/k_multi ngspice rejects a K over three inductors", 0.0 if rejected else 1.0, 0)


def passive_r_model():
    p = printed("passive/r_model")
    want = [1.023529, 1.023529, 1.2552, 0.5115, 1.0, 1.034089, 1.44, 2e-3]
    check("passive/r_model eight resistors", max(abs(p[f"v(r{k + 1})"] - v) for k, v in enumerate(want)), 1e-12)


def passive_cl_model():
    t = table("passive/cl_model")
    w = 2 * np.pi * t["frequency"][0]
    cs = {"c1": 1.023529e-9, "c2": 1e-4 * 99.8e-6 * 49.9e-6 + 2e-10 * (99.8e-6 + 49.9e-6),
          "c3": 2e-9, "c4": 3.099e-9}
    ls = {"l5": 1.046e-3, "l6": 3e-3, "l7": 0.525e-3}
    err = max(abs((1 / complex(t[f"vr({n})"][0], t[f"vi({n})"][0])).imag / w - c) / c for n, c in cs.items())
    check("passive/cl_model capacitances (rel)", err, 1e-12)
    err = max(abs(t[f"vi({n})"][0] / w - v) / v for n, v in ls.items())
    check("passive/cl_model inductances (rel)", err, 1e-12)


def passive_pspice_forms():
    t = table("passive/pspice_forms")
    w = 2 * np.pi * 1e3
    got = (t["vr(r1)"][0] / 1e-3, (1 / complex(t["vr(c1)"][0], t["vi(c1)"][0])).imag / w, t["vi(l1)"][0] / w)
    check("passive/pspice_forms ngspice: 1k, 1n, 1m (PSpice: 2k, 2n, 3m)",
          max(abs(g - v) / v for g, v in zip(got, (1e3, 1e-9, 1e-3))), 1e-12)


def bjt_ccs():
    t = table("bjt/ccs")
    f = t["frequency"]
    ratio = cplx(t, "c1") / cplx(t, "c2")
    fp = 1 / (2 * np.pi * 4.7e3 * 2e-12)
    # gmin across Q1's reverse-biased substrate junction (5 pA of 1 mA) shifts
    # its bias, so the stages' gains differ by about 5e-9
    check("bjt/ccs v(c1)/v(c2) = 1/(1 + j f/fp)", rel(ratio, 1 / (1 + 1j * f / fp)), 1e-8)
    check("bjt/ccs stage 2 flat (no CCS)", float(np.ptp(t["vdb(c2)"])), 1e-6)


def bjt_amp_tran():
    tabs = read_four("bjt/amp_tran")
    t = table("bjt/amp_tran")
    thd, rows = tabs["v(out)"]
    mags, _ph, thd_py = fourier_like_ngspice(t["time"], t["v(out)"], 1e3)
    check("bjt/amp_tran .four table from the waveform", float(np.max(np.abs(rows[:, 2] - mags)) / mags[1]), 5e-6)
    check("bjt/amp_tran THD from the waveform (rel)", abs(thd - thd_py) / thd, 1e-5)


def sources_am():
    t = table("sources/am")
    tt = t["time"]
    w1, w10 = 2 * np.pi * 1e3, 2 * np.pi * 1e4
    va = 2 * (0.5 + np.sin(w1 * tt)) * np.sin(w10 * tt)
    check("sources/am V1 = VA (VO + sin wm t) sin wc t", float(np.max(np.abs(t["v(a)"] - va))), 1e-12)
    tp = tt - 0.1e-3
    ph = np.radians(30)
    vb = np.where(tp > 0, (1 + np.sin(w1 * tp + ph)) * np.sin(w10 * tp + ph), 0)
    check("sources/am V2: PHASES on both, PHASEC ignored (ngspice 39)", float(np.max(np.abs(t["v(b)"] - vb))), 1e-12)


def sources_sffm():
    t = table("sources/sffm")
    tt = t["time"]
    w1, w10 = 2 * np.pi * 1e3, 2 * np.pi * 1e4
    va = 0.5 + np.sin(w10 * tt + 5 * np.sin(w1 * tt))
    vb = 2 * np.sin(w10 * tt + np.radians(45) + 2 * np.sin(w1 * tt + np.radians(-30)))
    check("sources/sffm V1", float(np.max(np.abs(t["v(a)"] - va))), 1e-12)
    check("sources/sffm V2 with phases", float(np.max(np.abs(t["v(b)"] - vb))), 1e-12)


def sources_trrandom():
    m = read_meas("sources/trrandom")
    n = 2000
    # 4 standard errors of the mean / of the RMS over N = 2000 held values
    check("sources/trrandom uniform mean 0.5", abs(m["u_avg"] - 0.5), 4 * math.sqrt(1 / 3) / math.sqrt(n))
    check("sources/trrandom uniform in [-0.5, 1.5)", max(-0.5 - m["u_min"], m["u_max"] - 1.5, 0), 0)
    check("sources/trrandom Gaussian mean 0.5", abs(m["g_avg"] - 0.5), 4 * 0.1 / math.sqrt(n))
    check("sources/trrandom Gaussian RMS", abs(m["g_rms"] - math.sqrt(0.26)), 4 * 0.1 / math.sqrt(n))
    check("sources/trrandom exponential mean 0.2", abs(m["e_avg"] - 0.2), 4 * 0.2 / math.sqrt(n))
    check("sources/trrandom exponential RMS", abs(m["e_rms"] - math.sqrt(2) * 0.2), 4 * 0.2 * math.sqrt(5) / math.sqrt(n) / 2)


def expr_bfunc_dc():
    t = table("expr/bfunc_dc")
    x = t["v-sweep"]
    sg = np.sign(x)
    want = {
        "o01": (x > 0) * 1.0, "o02": np.clip(x, 0, 1), "o03": np.maximum(x, 0),
        # pwl extrapolates its end segments (slopes +1 and -1 here)
        "o04": np.where(x < -1, x + 1, np.where(x > 1, 1 - x, np.interp(x, [-1, 0, 1], [0, 1, 0]))),
        "o05": 2.0 * (x != 0) + 1.0 * (x == 0), "o06": 1.0 * (x > 0) + 2.0 * (x < 0),
        "o07": 1.0 * (x >= 0) + 2.0 * (x <= 0), "o08": sg, "o09": np.rint(x),
        "o10": np.floor(x) + 10 * np.ceil(x),
        "o11": np.sinh(x) + np.cosh(x) + np.tanh(x),
        "o12": np.arcsinh(x) + np.arccosh(x + 3.5) + np.arctanh(x / 2.5),
        "o13": np.arcsin(x / 2.5) + np.arccos(x / 2.5) + np.arctan(x),
        "o14": np.sin(x) + np.cos(x) + np.tan(x / 2),
        "o15": np.exp(x) + 2 * np.log(x + 3) + np.log10(x + 3),
        "o16": np.sqrt(np.abs(x)) + np.abs(x),
        "o17": x**3,
        "o18": np.minimum(x, 0.5) + np.maximum(x, -0.5),
        "o19": np.where(x > 0.5, 1.0, -1.0), "o20": 1.0 * ((x > -1) & (x < 1)),
        "o21": 1.0 * ((x < -1) | (x > 1)), "o22": 1.0 * ~(x > 0),
        "o23": 1.0 * (x >= 0) + 2.0 * (x <= 0) + 4.0 * (x == 0) + 8.0 * (x != 0),
        "o24": -x + 2 * x * x - x / 4 + 0.5,
        "o25": np.abs(x) ** 3, "o26": np.abs(x) ** 3, "o27": np.abs(x) ** 3, "o28": 3 * x**2,
    }
    for k, v in want.items():
        check(f"expr/bfunc_dc {k}", float(np.max(np.abs(t[f"v({k})"] - v))), 1e-12)


def expr_bfunc_edges():
    p = printed("expr/bfunc_edges")
    want = [0.5, 0, 2, 2, 0, -2, 30, -30, 7, -3.375, -2.25, -2 + 10 * -1]
    check("expr/bfunc_edges u/u2/sgn at 0, nint halves to even, pwl ends, pwr",
          max(abs(p[f"v(e{k + 1:02d})"] - v) for k, v in enumerate(want)), 1e-12)


def expr_ddt_time():
    t = table("expr/ddt_time")
    tt = t["time"]
    w = 2 * np.pi * 1e3
    # ngspice 39's ddt at t_n is (x[n-1] - x[n-2])/(t[n-1] - t[n-2]): the
    # backward difference of the two previous points, a step and a half late
    n = np.where(tt > 20e-6)[0]
    for node, out, scale in (("v(s)", "v(o1)", w), ("v(c)", "v(o4)", 1e4)):
        x = t[node]
        lag = (x[n - 1] - x[n - 2]) / (tt[n - 1] - tt[n - 2])
        check(f"expr/ddt_time ddt({node}) = lagged backward difference (rel)",
              float(np.max(np.abs(t[out][n] - lag))) / scale, 1e-11)
    # so against the true derivative it is first order: error ~ 1.5 w h = 2e-2
    check("expr/ddt_time ddt(sin) vs 2 pi f cos (rel)",
          float(np.max(np.abs(t["v(o1)"][n] - w * np.cos(w * tt[n])))) / w, 2e-2)
    check("expr/ddt_time time", float(np.max(np.abs(t["v(o2)"] - tt))), 1e-15)
    check("expr/ddt_time expression of time", float(np.max(np.abs(t["v(o3)"] - 0.5 * (1 - np.exp(-tt / 0.2e-3))))), 1e-12)
    tau = 1e-4
    check("expr/ddt_time ddt of an RC node vs exp(-t/tau)/tau (rel)",
          float(np.max(np.abs(t["v(o4)"][n] - np.exp(-tt[n] / tau) / tau))) * tau, 3e-2)


def expr_temper():
    t = table("expr/temper")
    tc = t["temp-sweep"]
    check("expr/temper B source temper", float(np.max(np.abs(t["v(o1)"] - tc))), 1e-12)
    check("expr/temper resistor expression with temper", float(np.max(np.abs(t["v(t)"] - (1 + 0.004 * (tc - 27))))), 1e-12)


def expr_nonlinear_rc():
    t = table("expr/nonlinear_rc")
    vb = bisect(lambda v: (2 - v) / (1 + 0.5 * (2 - v) ** 2) - v, 0.0, 2.0)
    check("expr/nonlinear_rc R(v) divider", float(np.max(np.abs(t["v(b)"] - vb))), 1e-9)
    # C(v) dv/dt = 1m - v/1Meg: RK4 on a fine grid
    tt = t["time"]
    h = 1e-8
    n = int(round(tt[-1] / h))
    v, tv, vv = 0.0, [0.0], [0.0]

    def f(vc):
        return (1e-3 - vc / 1e6) / (1e-6 * (1 + 0.5 * vc))

    for k in range(n):
        k1 = f(v)
        k2 = f(v + h / 2 * k1)
        k3 = f(v + h / 2 * k2)
        k4 = f(v + h * k3)
        v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if k % 10 == 9:
            tv.append((k + 1) * h)
            vv.append(v)
    want = np.interp(tt, tv, vv)
    # trapezoidal steps of 1 us on the 1 ns source edge and the charge curve
    check("expr/nonlinear_rc C(v) charge vs RK4", float(np.max(np.abs(t["v(c)"] - want))), 1e-4)


def expr_params():
    p = printed("expr/params")
    want = {"v(b)": 2, "v(c)": 3, "v(d)": 0.8, "v(e)": 3}
    check("expr/params subcircuit parameters", max(abs(p[k] - v) for k, v in want.items()), 1e-12)
    idiv = 4 / 2e3 + 4 / 4e3 + 4 / 2.5e3 + 4 / 2e3
    check("expr/params micro sign: 1 uohm", abs(p["i(v1)"] + 4e6 + idiv) / 4e6, 1e-12)


def out_has(case, *needles):
    with open(os.path.join(HERE, case + ".out")) as f:
        text = f.read()
    return all(n in text for n in needles)


def expr_ltspice_functions():
    check("expr/ltspice_functions: atan2, table, hypot, int, idt unknown in ngspice 39",
          0.0 if out_has("expr/ltspice_functions", *(f"no such function '{n}'" for n in
                                                      ("atan2", "table", "hypot", "int", "idt"))) else 1.0, 0)


def expr_logic_ops():
    check("expr/logic_ops: ~ unknown in ngspice 39", 0.0 if out_has("expr/logic_ops", "no such function '~'") else 1.0, 0)


def cond_if_netlist():
    check("cond/if_netlist MODE = 2: 3 V", abs(printed("cond/if_netlist")["v(out)"] - 3), 1e-12)
    t = steps_table("cond/if_netlist.modes")
    r3 = 9e3 * 1e6 / (9e3 + 1e6)
    want = [2.0, 3.0, 3.6, 4 * r3 / (1e3 + r3)]
    check("cond/if_netlist .elseif/.else/nested .if", max(abs(a - b) for a, b in zip(t["v(out)"], want)), 1e-12)


def cond_if_lib():
    t = {"typ": (1e-14, 1.0), "slow0": (1e-13, 1.05), "slow1": (1e-12, 1.1)}
    check("cond/if_lib slow, HOT = 1", abs(printed("cond/if_lib")["v(a)"] - float(diode_v(1e-3, *t["slow1"]))), 1e-9)
    c = steps_table("cond/if_lib.corners")
    got = c["v(a)"]
    want = [float(diode_v(1e-3, *t[k])) for k in ("typ", "slow0", "slow1")]
    check("cond/if_lib corners typ, slow HOT=0, slow HOT=1", max(abs(a - b) for a, b in zip(got, want)), 1e-9)


def digital_gates_e():
    t = table("digital/gates_e")
    a = t["v-sweep"]
    lo, hi = np.minimum(a, 0.3), np.maximum(a, 0.3)
    want = {"o1": np.interp(lo, [0, 1], [0, 5]), "o2": np.interp(hi, [0, 1], [0, 5]),
            "o3": np.interp(lo, [0, 1], [5, 0]), "o4": np.interp(hi, [0, 1], [5, 0]),
            "o5": np.interp(np.minimum(lo, 0.6), [0.2, 0.4], [0, 1])}
    for k, v in want.items():
        check(f"digital/gates_e {k}", float(np.max(np.abs(t[f"v({k})"] - v))), 1e-9)


def digital_gates_g():
    check("digital/gates_g: ngspice 39 rejects G AND(2)",
          0.0 if out_has("digital/gates_g", "MIF-ERROR") else 1.0, 0)


def digital_gates_table():
    check("digital/gates_table: ngspice 39 rejects a three-point table",
          0.0 if out_has("digital/gates_table", "not the same size") else 1.0, 0)


def conv_opamp_chain_uic():
    t = table("conv/opamp_chain_uic")
    x = t["time"] / 1e-3
    # measured against the ideal chain: the uic start kicks o1 by +49 uV at
    # the first step (the op-amps come up with their supplies), which the
    # chain integrates: 5e-5, 2.2e-4 and 6e-4 V at 5 ms
    check("conv/opamp_chain_uic o1 = -0.1 t/RC (V)", float(np.max(np.abs(t["v(o1)"] + 0.1 * x))), 1e-4)
    check("conv/opamp_chain_uic o2 = 0.05 (t/RC)^2 (V)", float(np.max(np.abs(t["v(o2)"] - 0.05 * x**2))), 5e-4)
    check("conv/opamp_chain_uic o3 = -(0.1/6)(t/RC)^3 (V)", float(np.max(np.abs(t["v(o3)"] + 0.1 / 6 * x**3))), 1e-3)
    check("conv/opamp_chain_uic supplies on from the first stored point", abs(t["v(vcc)"][0] - 15), 1e-12)


def conv_jfet_opamp_uic():
    t = table("conv/jfet_opamp_uic")
    tt = t["time"]
    w = 2 * np.pi * 1e3
    gm1 = 2 * math.sqrt(136.7e-6 * 65e-6)
    a0 = gm1 * 5305 * 188.5e-6 * 1e5 * 141.5 * 75
    gbw = gm1 / (2 * np.pi * 10e-12)
    aw = a0 / (1 + 1j * 1e3 * a0 / gbw)
    h = -10 / (1 + 11 / aw)
    want = 0.1 * abs(h) * np.sin(w * tt + np.angle(h))
    # the macromodel's single-pole open loop (A0, GBW) predicts the inverting
    # stage to 1e-4 of its 1 V swing (lambda and the pair's exact split aside)
    check("conv/jfet_opamp_uic inverting stage = closed loop of A0, GBW (V)",
          float(np.max(np.abs(t["v(a)"][tt > 0.1e-3] - want[tt > 0.1e-3]))), 2e-4)
    ideal_b = -np.concatenate([[0], np.cumsum(0.5 * (t["v(a)"][1:] + t["v(a)"][:-1]) * np.diff(tt))]) / 1e-3
    check("conv/jfet_opamp_uic integrator stage (V)", float(np.max(np.abs(t["v(b)"] - ideal_b))), 1e-3)


def conv_rossler_uic():
    t = table("conv/rossler_uic")
    a = b = 0.2
    c = 5.7

    def f(s):
        x, y, z = s
        return np.array([-y - z, x + a * y, b + z * (x - c)])

    h, s = 1e-4, np.array([1.0, 1.0, 0.0])
    ts, ss = [0.0], [s.copy()]
    for k in range(int(round(20 / h))):
        k1 = f(s)
        k2 = f(s + h / 2 * k1)
        k3 = f(s + h / 2 * k2)
        k4 = f(s + h * k3)
        s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if k % 10 == 9:
            ts.append((k + 1) * h)
            ss.append(s.copy())
    ts, ss = np.array(ts), np.array(ss)
    tt = t["time"]
    for tmax, bound in ((5, 2e-4), (10, 6e-4), (20, 4e-3)):
        m = tt <= tmax
        err = max(float(np.max(np.abs(t[f"v({n})"][m] - np.interp(tt[m], ts, ss[:, i])))) for i, n in enumerate("xyz"))
        check(f"conv/rossler_uic vs RK4 for t <= {tmax} s", err, bound)


def conv_negative_cap():
    t = table("conv/negative_cap")
    tt = t["time"]
    tau, tr = 1e3 * 0.25e-9, 1e-9
    m = tt > tr
    want = 1 - np.exp(-tt[m] / tau) * (tau / tr) * np.expm1(tr / tau)
    # TMAX = 1 ns = tau/250: trapezoidal error (h/tau)^2/12 ~ 1e-6
    check("conv/negative_cap step with 40n - 39.75n", float(np.max(np.abs(t["v(n)"][m] - want))), 1e-5)


def conv_negative_cap_ac():
    t = table("conv/negative_cap_ac")
    h = 1 / (1 + 1j * 2 * np.pi * t["frequency"] * 1e3 * 0.25e-9)
    check("conv/negative_cap_ac 1/(1 + j w R (C3 + C4))", rel(cplx(t, "n"), h), 1e-9)


def conv_ln_nan():
    rows = print_tables("conv/ln_nan")
    got = [rows["v(o)"][0], rows["v(p)"][0], rows["v(q)"][0]]
    check("conv/ln_nan ln(1), ln(1.5), sqrt(1)", max(abs(g - w) for g, w in zip(got, [0, math.log(1.5), 1])), 1e-6)


def conv_pow_half():
    check("conv/pow_half: ngspice 39 fails the operating point",
          0.0 if out_has("conv/pow_half", "out of range for pwr", "run simulation(s) aborted") else 1.0, 0)


def real_sallen_key():
    r, c1, c2, a = 10e3, 22e-9, 10e-9, 1e5
    w0 = 1 / math.sqrt(r * r * c1 * c2)
    q = math.sqrt(c1 / c2) / 2
    k = 1 - 1 / (2 * q * q)
    f3 = w0 / (2 * math.pi) * math.sqrt(k + math.sqrt(k * k + 1))
    peak = q / math.sqrt(1 - 1 / (4 * q * q))
    ac = steps_table("real/sallen_key.ac")
    # the op-amp gain 1e5 moves the ideal figures by ~1e-5
    s10 = 2j * math.pi * 10
    h10 = abs(w0 * w0 / (s10 * s10 + s10 * w0 / q + w0 * w0)) * a / (1 + a)
    check("real/sallen_key |H| at 10 Hz", abs(ac["dc_gain"][0] - h10), 1e-6)
    check("real/sallen_key f3db (rel)", abs(ac["f3db"][0] - f3) / f3, 1e-4)
    check("real/sallen_key peak Q/sqrt(1 - 1/4Q^2) (rel)", abs(ac["peak"][0] - peak) / peak, 1e-4)
    m = read_meas("real/sallen_key")
    zeta = 1 / (2 * q)
    wd = w0 * math.sqrt(1 - zeta * zeta)

    def step(t):
        return 1 - math.exp(-zeta * w0 * t) * (math.cos(wd * t) + zeta / math.sqrt(1 - zeta * zeta) * math.sin(wd * t))

    over = 1 + math.exp(-math.pi * zeta / math.sqrt(1 - zeta * zeta))
    check("real/sallen_key step overshoot (rel)", abs(m["overshoot"] - over) / over, 1e-4)
    t50 = 0.1e-3 + 0.5e-6 + bisect(lambda t: step(t) - 0.5, 1e-6, 1e-3)
    check("real/sallen_key t50 (rel)", abs(m["t50"] - t50) / t50, 1e-4)
    check("real/sallen_key .op v(out) = 0.5 A/(1 + A)", abs(print_tables("real/sallen_key")["v(out)"][0] - 0.5 * a / (1 + a)), 1e-6)
    check("real/sallen_key: ngspice 39 drops the .meas ac lines",
          0.0 if "dc_gain" not in read_meas("real/sallen_key") else 1.0, 0)


def real_duffing_pair():
    m = read_meas("real/duffing_pair")
    d, w, f, delta, beta = 0.1, 1.5, 0.1, 1.0, 1.0

    def u(amp):
        return 2 - w * w + 0.75 * beta * amp * amp

    def eq7(x):  # the paper's Eq. (7a, b) for (A1, A2)
        a1, a2 = x
        u1, u2 = u(a1), u(a2)
        return [a1**2 * (u1**2 + d**2 * w**2) + (2 * d**2 * w**2 + delta**2) * a2**2 - 2 * u1 * u2 * a2**2 - f**2,
                a2**2 * (u2**2 + d**2 * w**2) - delta**2 * a1**2]

    z = 2 - w * w + 1j * d * w
    lin = [abs(f * z / (z * z - 1)), abs(f / (z * z - 1))]
    a1, a2 = newton2(eq7, lin)
    # first-harmonic balance against the circuit (op-amp gain 1e6, T/400 steps):
    # the 3rd harmonic is 3e-5 of the fundamental here, so 1e-3 covers both
    check("real/duffing_pair A1 = v1_pp/2 vs Eq. 7 (rel)", abs(m["v1_pp"] / 2 - a1) / a1, 1e-3)
    check("real/duffing_pair A2 = v2_pp/2 vs Eq. 7 (rel)", abs(m["v2_pp"] / 2 - a2) / a2, 1e-3)
    check("real/duffing_pair five periods of the drive (rel)",
          abs(m["period"] - 5 * 2 * math.pi * 1e4 * 96.4e-9 / w) / m["period"], 1e-5)
    tabs = read_four("real/duffing_pair")
    _thd, rows = tabs["v(v1)"]
    check("real/duffing_pair .four fundamental = A1 (rel)", abs(rows[1, 2] - a1) / a1, 1e-3)


def main():
    # one function per case, named <folder>_<case> after the deck
    folders = {d for d in os.listdir(HERE) if os.path.isdir(os.path.join(HERE, d))}
    cases = [v for k, v in sorted(globals().items()) if callable(v) and k.split("_")[0] in folders]
    only = sys.argv[1:]
    for c in cases:
        if only and not any(c.__name__.startswith(o) for o in only):
            continue
        try:
            c()
        except (OSError, KeyError, IndexError, ValueError) as e:
            print(f"BAD {c.__name__}: {e!r}")
            FAILED.append(c.__name__)
    if FAILED:
        print("failed:", " ".join(FAILED))
        sys.exit(1)


if __name__ == "__main__":
    main()
