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


def test_compare_refuses_params_it_would_ignore(repo):
    c = resona.load(repo / "netlists/duffing_pair.cir", params={"F": 0.2})
    with pytest.raises(ValueError, match="params"):
        resona.compare(c, omega=[1.0])
