"""load/op/tran/ac/dc against `resona run` on the same decks: the same numbers, bit for bit
(the CLI's CSV prints shortest round-trip numbers, so parsing them gives the exact doubles)."""

import numpy as np
import pytest

import resona
from conftest import needs, read_csv

PAIR = "netlists/duffing_pair.cir"


@pytest.fixture(scope="module")
def pair_cli(repo, cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("pair") / "pair.csv"
    cli("run", repo / PAIR, "-o", out, "-q")
    return read_csv(out)


def test_tran_equals_cli_bit_for_bit(repo, pair_cli):
    header, rows = pair_cli
    w = resona.load(repo / PAIR).tran()
    assert w.columns == header == ["time", "v(v1)", "v(v2)", "v(drive)"]
    assert isinstance(w, resona.Waveforms)
    assert w.time.dtype == np.float64 and w.time.shape == (len(rows),)
    for j, name in enumerate(header):
        cli_col = np.array([float(r[j]) for r in rows])
        assert np.array_equal(w[name], cli_col), name
    assert w.time is w["time"] or np.array_equal(w.time, w["time"])
    # Case-insensitive names, as in the CLI's --vector.
    assert np.array_equal(w["V(V1)"], w["v(v1)"])
    with pytest.raises(KeyError, match="columns: time"):
        w["v(nope)"]


def test_tran_overrides(repo):
    c = resona.load(repo / PAIR)
    w = c.tran(tstop=1e-3, tmax=1e-6)
    assert w.time[-1] == pytest.approx(1e-3, rel=0, abs=1e-15)
    # tmax bounds every step (1e-6 s, relative round-off 1e-9 of the time).
    assert np.max(np.diff(w.time)) <= 1e-6 * (1 + 1e-9)
    with pytest.raises(ValueError, match="tstep > 0"):
        c.tran(tstop=-1.0)


def test_op_equals_cli(repo, cli, tmp_path):
    deck = repo / "tests/decks/dc/vsweep.cir"
    text = deck.read_text().replace(".dc V1 2 -2 -0.05", ".op").replace(".print dc", "*")
    p = tmp_path / "op.cir"
    p.write_text(text.replace("V1 1 0 DC 0", "V1 1 0 DC 1.5"))
    out = cli("run", p, "-q")
    printed = dict(
        (k.strip(), v.strip()) for k, v in (l.split("=") for l in out.splitlines() if "=" in l)
    )
    values = resona.load(p).op()
    assert set(values) == set(printed)
    for k, v in values.items():
        # The CLI prints {:.9e}: the same digits.
        assert float(f"{v:.9e}") == float(printed[k]), k
    # v(2) = 0.4 V1 (the deck's comment), to the solver's tolerance.
    assert values["v(2)"] == pytest.approx(0.6, rel=1e-9)


def test_dc_equals_cli(repo, cli, tmp_path):
    deck = repo / "tests/decks/dc/vsweep.cir"
    out = tmp_path / "dc.csv"
    cli("run", deck, "-o", out, "-q")
    header, rows = read_csv(out)
    t = resona.load(deck).dc()
    assert t.columns == header
    for j, name in enumerate(header):
        assert np.array_equal(t[name], np.array([float(r[j]) for r in rows])), name
    # values= replaces the sweep: v(2) = 0.4 V1.
    t2 = resona.load(deck).dc(values=np.array([1.0, 2.0]))
    assert np.array_equal(t2["v-sweep"], [1.0, 2.0])
    np.testing.assert_allclose(t2["v(2)"], [0.4, 0.8], rtol=1e-9)


def test_ac_equals_cli(repo, cli, tmp_path):
    deck = repo / "tests/decks/bjt/amp_ac.cir"
    out = tmp_path / "ac.csv"
    cli("run", deck, "-o", out, "-q")
    header, rows = read_csv(out)
    t = resona.load(deck).ac()
    assert t.columns == header and header[0] == "frequency"
    for j, name in enumerate(header):
        assert np.array_equal(t[name], np.array([float(r[j]) for r in rows])), name
    # An .ac given in the call on a deck without one.
    rc = "rc\nV1 in 0 DC 0 AC 1\nR1 in out 1k\nC1 out 0 1u\n.end\n"
    a = resona.load(rc).ac(variation="dec", points=10, fstart=1.0, fstop=1e4)
    f = a["frequency"]
    assert f[0] == 1.0 and f[-1] == pytest.approx(1e4) and len(f) == 41
    # |H| = 1/sqrt(1 + (ωRC)²) of the RC low-pass (RC = 1 ms).
    np.testing.assert_allclose(a["vm(out)"], 1 / np.sqrt(1 + (2 * np.pi * f * 1e-3) ** 2), rtol=1e-9)


def test_params_and_text(repo):
    rc = "divider\n.param RB=1k\nV1 a 0 DC 1\nR1 a b 1k\nR2 b 0 {RB}\n.op\n.end\n"
    assert resona.load(rc).op()["v(b)"] == pytest.approx(0.5, rel=1e-12)
    assert resona.load(rc, params={"RB": 3e3}).op()["v(b)"] == pytest.approx(0.75, rel=1e-12)


def test_include_dirs(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "r.inc").write_text("R2 b 0 1k\n")
    rc = "divider\n.include r.inc\nV1 a 0 DC 1\nR1 a b 3k\n.op\n.end\n"
    with pytest.raises(resona.NetlistError, match="r.inc"):
        resona.load(rc)
    assert resona.load(rc, include=[tmp_path / "lib"]).op()["v(b)"] == pytest.approx(0.25, rel=1e-12)


def test_to_pandas(repo):
    pd = needs("pandas")
    w = resona.load(repo / PAIR).tran(tstop=1e-4)
    df = w.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == w.columns
    assert len(df) == len(w.time)
    for name in w.columns:
        assert df[name].dtype == np.float64 and np.array_equal(df[name].to_numpy(), w[name]), name
