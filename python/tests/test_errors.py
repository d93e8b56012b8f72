"""Exceptions and their messages."""

import pytest

import resona


def test_netlist_error_has_location_and_caret(tmp_path):
    p = tmp_path / "bad.cir"
    p.write_text("t\nR1 a 0 1k\nV1 a 0 DC 1\nX1 a b nosuch\n.end\n")
    with pytest.raises(resona.NetlistError) as e:
        resona.load(p)
    msg = str(e.value)
    assert f"{p}:4:1:" in msg
    assert "unknown subcircuit 'nosuch'" in msg
    assert "X1 a b nosuch" in msg and "^^" in msg


def test_netlist_error_from_text():
    with pytest.raises(resona.NetlistError, match=r"<text>:3:\d+:.*\n.*R2 b"):
        resona.load("t\nV1 a 0 DC 1\nR2 b\n.end\n")


def test_unsupported_directive_is_a_netlist_error():
    with pytest.raises(resona.NetlistError, match=r"\.step"):
        resona.load("t\nR1 a 0 1k\nV1 a 0 DC 1\n.tran 1u 1m\n.step param x 1 2 1\n.end\n")


def test_missing_file():
    with pytest.raises(resona.NetlistError, match="no such netlist file"):
        resona.load("/nonexistent/deck.cir")


def test_simulation_error_names_time_and_element():
    deck = "t\nV1 a 0 PULSE(0 1 0 1u 1u 1m 2m)\nR1 a b 1k\nB1 b 0 V={sqrt(0.5-V(a))}\n.tran 1u 1m\n.end\n"
    c = resona.load(deck)
    with pytest.raises(resona.SimulationError) as e:
        c.tran()
    msg = str(e.value)
    assert "t = 5.000000e-7 s" in msg and "b1" in msg


def test_errors_are_exceptions():
    assert issubclass(resona.NetlistError, Exception)
    assert issubclass(resona.SimulationError, Exception)
    assert not issubclass(resona.NetlistError, resona.SimulationError)


def test_bad_arguments_raise_value_error(repo):
    c = resona.load(repo / "netlists/duffing_pair.cir")
    with pytest.raises(ValueError, match="variation"):
        c.ac(variation="log")
    with pytest.raises(ValueError, match="no .dc"):
        c.dc()
    with pytest.raises(ValueError, match="equally spaced"):
        resona.fresp(c, source="VDRV", omega=[1000.0, 1001.0, 1500.0], probes=["v(v1)"])
    with pytest.raises(ValueError, match="direction"):
        resona.duffing(omega=[1.0], direction="sideways")


def _cli_error(cli_exe, deck):
    """The command line's error message for `resona run deck` (it must fail)."""
    import subprocess

    r = subprocess.run([str(cli_exe), "run", str(deck), "-q"], capture_output=True, text=True)
    assert r.returncode != 0, r.stdout
    return r.stderr.strip()


@pytest.mark.parametrize(
    "save, analysis",
    [
        (".save v(nope)", ".tran 1u 10u"),  # an unknown node: file:line:col and a caret
        (".save i(r1)", ".tran 1u 10u"),  # an element without a branch current
        (".print ac vm(nope)", ".ac dec 1 1 10"),  # an unknown node in an .ac column
    ],
)
def test_unknown_saved_vector_is_a_netlist_error_with_the_cli_message(tmp_path, cli_exe, save, analysis):
    p = tmp_path / "save.cir"
    p.write_text(f"t\nV1 a 0 DC 1 AC 1\nR1 a 0 1k\n{save}\n{analysis}\n.end\n")
    expected = _cli_error(cli_exe, p)
    with pytest.raises(resona.NetlistError) as e:
        c = resona.load(p)
        c.tran() if analysis.startswith(".tran") else c.ac()
    # The command line's message, whole (after the file name when it has none).
    assert expected in str(e.value), (expected, str(e.value))
    assert str(p) in str(e.value)


def test_bad_param_name_is_a_netlist_error(repo):
    with pytest.raises(resona.NetlistError, match=r"duffing_pair\.cir: .*no top-level \.param 'nosuch' \(its top-level \.params are r, c,"):
        resona.load(repo / "netlists/duffing_pair.cir", params={"NoSuch": 1.0})
    with pytest.raises(resona.NetlistError, match="the deck has no top-level .param"):
        resona.load("t\nV1 a 0 DC 1\nR1 a 0 1k\n.op\n.end\n", params={"r": 1.0})


def test_unknown_probe_or_source_is_a_netlist_error(repo):
    deck = repo / "netlists/duffing_pair.cir"
    c = resona.load(deck)
    unknown = rf"{deck}: unknown node 'nope' in output vector 'v\(nope\)'"
    with pytest.raises(resona.NetlistError, match=unknown):
        resona.fresp(c, source="VDRV", omega=[1000.0], probes=["v(nope)"])
    with pytest.raises(resona.NetlistError, match=unknown):
        resona.compare(c, omega=[1.0], probes=["v(v1)", "v(nope)"])
    with pytest.raises(resona.NetlistError, match=rf"{deck}: unknown node 'nope'"):
        resona.mc(c, runs=1, tol={"R": 0.01}, measures={"x": "max(v(nope))"})
    with pytest.raises(resona.NetlistError, match=rf"{deck}: no source named 'VNOPE'"):
        resona.fresp(c, source="VNOPE", omega=[1000.0], probes=["v(v1)"])
    with pytest.raises(resona.NetlistError, match=rf"{deck}: no source named 'VNOPE'"):
        resona.compare(c, omega=[1.0], source="VNOPE")
    with pytest.raises(resona.NetlistError, match=rf"{deck}: 'X1.XA1.E1' is not a SIN source"):
        resona.fresp(c, source="X1.XA1.E1", omega=[1000.0], probes=["v(v1)"])


def test_bad_hb_arguments_raise_value_error():
    # Without the check the library's preconditions would stop the worker thread.
    with pytest.raises(ValueError, match="d > 0"):
        resona.hb(d=0.0, omega=[1.0])
    with pytest.raises(ValueError, match="omega"):
        resona.hb(omega=[-1.0])
