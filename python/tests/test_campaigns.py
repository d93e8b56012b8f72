"""fresp, duffing, hb, fourier and read_raw against the command line on the same input."""

import math

import numpy as np
import pytest

import resona
from conftest import read_csv

PAIR = "netlists/duffing_pair.cir"


def same_digits(py_value, cli_text, fmt):
    """The CLI printed `cli_text` with Rust's `fmt`: Python's value printed the same way
    gives the same number (NaN for NaN)."""
    if cli_text.lower() == "nan":
        return math.isnan(py_value)
    return float(format(py_value, fmt)) == float(cli_text)


def test_fresp_equals_cli(repo, cli, tmp_path):
    out = tmp_path / "fresp.csv"
    cli("fresp", repo / PAIR, "--source", "VDRV", "--omega", "1000:1200:3", "--probe", "v(v1),v(v2)",
        "--direction", "both", "-o", out, "-q")
    header, rows = read_csv(out)
    c = resona.load(repo / PAIR)
    r = resona.fresp(c, source="VDRV", omega=np.linspace(1000, 1200, 3), probes=["v(v1)", "v(v2)"])
    assert r.header == header
    assert r.probes == ["v(v1)", "v(v2)"]
    assert [s.direction for s in r.sweeps] == ["up", "down"]
    py_rows = r.up.csv_rows + r.down.csv_rows
    assert py_rows == rows
    col = {h: i for i, h in enumerate(header)}
    for s, cli_rows in ((r.up, rows[:3]), (r.down, rows[3:])):
        assert s.omega.dtype == np.float64 and s.omega.shape == (3,)
        assert s.stable.dtype == np.bool_ and s.periodic.dtype == np.bool_
        for i, row in enumerate(cli_rows):
            assert float(row[col["omega"]]) == s.omega[i]
            for k, p in enumerate(r.probes):
                assert float(row[col[f"A({p})"]]) == s.amplitudes[k][i]
                assert float(row[col[f"phase({p})"]]) == s.phases[k][i]
            assert row[col["stable"]] == str(bool(s.stable[i])).lower()
            assert row[col["periodic"]] == str(bool(s.periodic[i])).lower()
    # Up is by increasing ω, down by decreasing.
    assert list(r.up.omega) == [1000.0, 1100.0, 1200.0]
    assert list(r.down.omega) == [1200.0, 1100.0, 1000.0]


def test_duffing_equals_cli(cli):
    out = cli("duffing", "--n", "2", "--d", "0.1", "--w0sq", "1", "--beta", "1", "--delta", "1", "--f", "0.1",
              "--omega", "0.5:2.6:22", "-q")
    lines = out.splitlines()
    header = lines[0].split(",")
    rows = [l.split(",") for l in lines[1:]]
    r = resona.duffing(n=2, d=0.1, w0sq=1, beta=1, delta=1, f=0.1, omega="0.5:2.6:22")
    assert r.header == header
    got = []
    for s in r.sweeps:
        for i in range(len(s)):
            got.append((s.direction, s, i))
    assert len(got) == len(rows) == 44
    for (d, s, i), row in zip(got, rows):
        assert row[0] == d
        assert float(row[1]) == s.omega[i]
        for k in range(2):
            assert same_digits(s.q[k][i], row[2 + k], ".10f")
            # Q = A/f.
            assert s.q[k][i] == pytest.approx(s.amplitudes[k][i] / 0.1, rel=1e-12) or math.isnan(s.q[k][i])
        assert row[4] == str(bool(s.stable[i])).lower()
        assert row[5] == str(bool(s.periodic[i])).lower()
        assert same_digits(s.floquet_max[i], row[6], ".8f")


def test_hb_equals_cli(cli):
    out = cli("hb", "--d", "0.1", "--w0sq", "1", "--beta", "20", "--delta", "1", "--f", "0.1",
              "--omega", "0.8:2.6:19")
    lines = out.splitlines()
    rows = [l.split(",") for l in lines[1:]]
    t = resona.hb(d=0.1, w0sq=1, beta=20, delta=1, f=0.1, omega=resona.grid(0.8, 2.6, 19))
    assert len(t["omega"]) == len(rows) > 19  # several branches somewhere
    ev = t["eigenvalues"]
    assert ev.dtype == np.complex128 and ev.shape == (len(rows), 4)
    for i, row in enumerate(rows):
        assert float(row[0]) == t["omega"][i]
        assert same_digits(t["a1"][i], row[1], ".10f")
        assert same_digits(t["a2"][i], row[2], ".10f")
        assert same_digits(t["theta1"][i], row[3], ".8f")
        assert same_digits(t["theta2"][i], row[4], ".8f")
        assert row[5] == str(bool(t["stable"][i])).lower()
        for k in range(4):
            assert same_digits(ev[i, k].real, row[6 + 2 * k], ".8f")
            assert same_digits(ev[i, k].imag, row[7 + 2 * k], ".8f")
        assert int(row[14]) == t["branch"][i]


def test_fourier_equals_cli(repo, cli, tmp_path):
    csv_path = tmp_path / "pair.csv"
    cli("run", repo / PAIR, "-o", csv_path, "-q")
    w0 = 1.08 / (10e3 * 96.4e-9)
    out = tmp_path / "four.csv"
    cli("fourier", csv_path, "--vector", "v(v1)", "--omega", repr(w0), "--periods", "10", "-o", out)
    header, rows = read_csv(out)
    w = resona.load(repo / PAIR).tran()
    h = resona.fourier(w.time, w["v(v1)"], omega=w0, periods=10)
    assert h.k.tolist() == list(range(10))
    assert h.amplitude.dtype == np.float64 and h.amplitude.shape == (10,)
    for i, row in enumerate(rows):
        assert int(row[1]) == h.k[i]
        assert same_digits(h.freq_hz[i], row[2], ".9e")
        assert same_digits(h.omega[i], row[3], ".9e")
        assert same_digits(h.amplitude[i], row[4], ".9e")
        assert same_digits(h.phase_deg[i], row[5], ".6f")
        assert same_digits(h.thd, row[6], ".6e")


def test_fourier_of_a_known_signal():
    # y = 0.5 + 2 cos(3t + 0.3) + 0.1 cos(6t): amplitudes (peak) and phase exact to the
    # spline's error on 4000 samples per period (1e-9 relative is well above it).
    t = np.linspace(0, 4 * 2 * np.pi / 3, 16001)
    y = 0.5 + 2 * np.cos(3 * t + 0.3) + 0.1 * np.cos(6 * t)
    h = resona.fourier(t, y, omega=3.0, periods=4, harmonics=3)
    np.testing.assert_allclose(h.amplitude[:3], [0.5, 2.0, 0.1], rtol=1e-9)
    assert h.phase[1] == pytest.approx(0.3, abs=1e-9)
    assert h.thd == pytest.approx(0.05, rel=1e-8)


def test_read_raw_of_resona_output_equals_waveforms(repo, cli, tmp_path):
    raw = tmp_path / "pair.raw"
    cli("run", repo / PAIR, "-o", tmp_path / "pair.csv", "-r", raw, "-q")
    plots = resona.read_raw(raw)
    assert len(plots) == 1
    p = plots[0]
    assert p.name == "Transient Analysis" and p.scale == "time"
    w = resona.load(repo / PAIR).tran()
    # Binary raw holds the doubles themselves.
    for name in w.columns:
        assert np.array_equal(p[name], w[name]), name
    assert p["time"].dtype == np.float64


def test_read_raw_of_ngspice_files(repo):
    d = repo / "tests/data/raw"
    ac = resona.read_raw(d / "ac_binary.raw")
    assert ac[0].name == "AC Analysis"
    assert ac[0].scale == "frequency" and ac[0]["frequency"].dtype == np.float64
    assert ac[0].columns[0] == "frequency"
    assert all(ac[0][c].dtype == np.complex128 for c in ac[0].columns[1:])
    ac_ascii = resona.read_raw(d / "ac_ascii.raw")
    for name in ac[0].columns:
        # ngspice's ASCII has 15 significant digits.
        np.testing.assert_allclose(ac_ascii[0][name], ac[0][name], rtol=1e-14)
    tran = resona.read_raw(d / "tran_binary.raw")[0]
    assert tran.scale == "time" and tran.units["time"] == "time"
    assert len(resona.read_raw(d / "multi.raw")) > 1
    with pytest.raises(ValueError, match="rc.cir"):
        resona.read_raw(d / "rc.cir")


def test_mc_equals_cli(repo, cli, tmp_path):
    deck = repo / "netlists/duffing_pair_mc.cir"
    out = tmp_path / "mc.csv"
    cli("mc", deck, "--runs", "3", "--seed", "7", "--tol", "R=1%,C=5%", "-o", out, "-q",
        "run", "--measure", "vmax=max(v(v1))", "--measure", "vpp=pp(v(v2))")
    header, rows = read_csv(out)
    r = resona.mc(resona.load(deck), runs=3, seed=7, tol={"R": 0.01, "C": 0.05},
                  analysis="tran", measures={"vmax": "max(v(v1))", "vpp": "pp(v(v2))"})
    assert r.header == header
    assert r.csv == out.read_text()
    t = r.table
    assert t["sample"].tolist() == [0, 1, 2]
    for j, name in enumerate(header[1:-1], start=1):
        assert np.array_equal(t[name], [float(row[j]) for row in rows]), name
    assert not r.errors
    # The samples differ (tolerances applied) and the same seed repeats them.
    assert len(set(t["vmax"].tolist())) == 3
    again = resona.mc(resona.load(deck), runs=1, seed=7, tol={"R": 0.01, "C": 0.05},
                      measures={"vmax": "max(v(v1))"})
    assert again.table["vmax"][0] == t["vmax"][0]


def test_params_on_campaigns_equal_cli_param(repo, cli, tmp_path):
    """``params=`` on a circuit reaches fresp and mc as the CLI's ``--param`` does: the
    same rows, to the last digit, and different from the deck's own F."""
    out = tmp_path / "fresp.csv"
    cli("fresp", repo / PAIR, "--source", "VDRV", "--omega", "1000:1100:2", "--probe", "v(v1)",
        "--direction", "up", "--param", "F=0.2", "-o", out, "-q")
    header, rows = read_csv(out)
    c = resona.load(repo / PAIR, params={"F": 0.2})
    r = resona.fresp(c, source="VDRV", omega=np.linspace(1000, 1100, 2), probes=["v(v1)"],
                     direction="up")
    assert r.header == header
    assert r.up.csv_rows == rows
    plain = resona.fresp(resona.load(repo / PAIR), source="VDRV", omega=[1000.0],
                         probes=["v(v1)"], direction="up")
    assert plain.up.amplitudes[0][0] != r.up.amplitudes[0][0]
    deck = repo / "netlists/duffing_pair_mc.cir"
    out = tmp_path / "mc.csv"
    cli("mc", deck, "--runs", "2", "--seed", "3", "--tol", "R=1%", "--param", "F=0.2", "-o", out,
        "-q", "run", "--measure", "vmax=max(v(v1))")
    m = resona.mc(resona.load(deck, params={"F": 0.2}), runs=2, seed=3, tol={"R": 0.01},
                  analysis="tran", measures={"vmax": "max(v(v1))"})
    assert m.csv == out.read_text()


def test_compare_equals_cli(repo, cli, tmp_path):
    out = tmp_path / "cmp.csv"
    cli("compare", repo / PAIR, "--source", "VDRV", "--omega", "0.9:2.0:3", "--probe", "v(v1),v(v2)",
        "--n", "2", "--d", "0.1", "--w0sq", "1", "--beta", "1", "--delta", "1", "--f", "0.1",
        "--direction", "up", "-o", out)
    header, rows = read_csv(out)
    c = resona.compare(resona.load(repo / PAIR), omega="0.9:2.0:3", direction="up")
    assert c.down is None
    assert c.rc == pytest.approx(10e3 * 96.4e-9, rel=1e-15)
    up = c.up
    assert ["sweep"] + up.columns == header
    for i, row in enumerate(rows):
        for j, name in enumerate(header[1:], start=1):
            v = up[name][i]
            if name.startswith("stable"):
                assert row[j] == str(bool(v)).lower()
            elif name == "omega":
                assert float(row[j]) == v
            else:
                # The CLI prints {:.10}.
                assert same_digits(v, row[j], ".10f"), name
    # Circuit against the equations: within 2e-4 at 1000 steps per period (docs/paper.md:
    # 1.63e-4 at most on this grid).
    assert np.nanmax(up["rel_dev_1"]) < 2e-4


def test_compare_with_params_equals_cli_on_the_edited_deck(repo, cli, tmp_path):
    """``params=`` reach compare as if the deck's ``.param`` lines said so: the CLI on a copy
    of the deck with C = 1e-7 and F = 0.2 written in gives the same rows, the time scale
    follows C (r·c = 1e-3 s), and the response differs from the deck's own F = 0.1."""
    text = (repo / PAIR).read_text()
    edited = text.replace(".param R=10k C=96.4n", ".param R=10k C=1e-7").replace(".param F=0.1", ".param F=0.2")
    assert edited.count("C=1e-7") == 1 and edited.count("F=0.2") == 1
    deck = tmp_path / "pair_edited.cir"
    deck.write_text(edited)
    out = tmp_path / "cmp.csv"
    cli("compare", deck, "--source", "VDRV", "--omega", "0.9:2.0:3", "--probe", "v(v1),v(v2)",
        "--f", "0.2", "--direction", "up", "-o", out, "-q")
    header, rows = read_csv(out)
    c = resona.compare(resona.load(repo / PAIR, params={"C": 1e-7, "F": 0.2}), omega="0.9:2.0:3",
                       f=0.2, direction="up")
    assert c.rc == pytest.approx(1e-3, rel=1e-15)
    for i, row in enumerate(rows):
        for j, name in enumerate(header[1:], start=1):
            v = c.up[name][i]
            if name.startswith("stable"):
                assert row[j] == str(bool(v)).lower()
            elif name == "omega":
                assert float(row[j]) == v
            else:
                assert same_digits(v, row[j], ".10f"), name
    plain = resona.compare(resona.load(repo / PAIR), omega="0.9:2.0:3", direction="up")
    assert not np.allclose(plain.up["Q1_circuit"], c.up["Q1_circuit"], rtol=1e-3)
