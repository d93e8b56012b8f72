"""Ctrl-C during a long run: KeyboardInterrupt arrives promptly, the interpreter stays
usable, and other Python threads run while a simulation does (the GIL is released)."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import resona

PAIR = "netlists/duffing_pair.cir"


@pytest.mark.skipif(not hasattr(signal, "SIGINT") or os.name != "posix", reason="needs POSIX signals")
def test_sigint_interrupts_a_long_transient(repo):
    c = resona.load(repo / PAIR)
    # 100 times the deck's 100 periods: about a minute or more of work uninterrupted.
    tstop = 100 * 100 * 2 * 3.141592653589793 * 10e3 * 96.4e-9 / 1.08
    sent = []

    def fire():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, fire)
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        c.tran(tstop=tstop)
    stopped = time.monotonic()
    timer.join()
    assert sent, "the timer did not fire"
    # Promptly: the 50 ms signal poll plus one Newton iteration; 2 s leaves room for a
    # loaded machine.
    assert stopped - sent[0] < 2.0, f"KeyboardInterrupt came {stopped - sent[0]:.2f} s after SIGINT"
    assert stopped - started < 5.0
    # The interpreter and the library are still usable.
    w = c.tran(tstop=1e-4)
    assert w.time[-1] == pytest.approx(1e-4)


@pytest.mark.skipif(os.name != "posix", reason="needs POSIX signals")
def test_sigint_interrupts_a_monte_carlo_run(repo):
    deck = repo / "netlists/duffing_pair_mc.cir"
    # 400 transient units: minutes of work uninterrupted.
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        resona.mc(resona.load(deck), runs=400, seed=1, tol={"R": 0.01},
                  measures={"vmax": "max(v(v1))"})
    elapsed = time.monotonic() - started
    timer.join()
    assert elapsed < 3.0, f"KeyboardInterrupt came {elapsed:.2f} s after the start (SIGINT at 0.5 s)"
    r = resona.mc(resona.load(deck), runs=1, seed=1, tol={"R": 0.01},
                  measures={"vmax": "max(v(v1))"})
    assert not r.errors


@pytest.mark.skipif(os.name != "posix", reason="needs POSIX signals")
def test_sigint_interrupts_a_frequency_response(repo):
    c = resona.load(repo / PAIR)
    # 400 points in each direction: a minute or more of work uninterrupted.
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        resona.fresp(c, source="VDRV", omega=np.linspace(800, 2200, 400), probes=["v(v1)"])
    elapsed = time.monotonic() - started
    timer.join()
    assert elapsed < 2.5, f"KeyboardInterrupt came {elapsed:.2f} s after the start (SIGINT at 0.5 s)"
    r = resona.fresp(c, source="VDRV", omega=[1100.0], probes=["v(v1)"], direction="up")
    assert r.up.periodic[0]


def test_other_threads_run_during_a_simulation(repo):
    c = resona.load(repo / PAIR)
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.01)

    t = threading.Thread(target=count)
    t.start()
    try:
        c.tran(tstop=0.2)  # about 0.4 s of work
    finally:
        done.set()
        t.join()
    # With the GIL held the counter could not tick during the call.
    assert len(ticks) >= 5


def _interrupted(call, after=0.5):
    """Runs `call` with a SIGINT sent `after` s in; returns the seconds from the SIGINT to
    the KeyboardInterrupt."""
    sent = []

    def fire():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(after, fire)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
        timer.join()
    assert sent, "the call ended before the SIGINT: make it longer"
    return time.monotonic() - sent[0]


@pytest.mark.skipif(os.name != "posix", reason="needs POSIX signals")
def test_sigint_interrupts_duffing_hb_and_compare(repo):
    # Each call below runs for tens of seconds uninterrupted on this machine (duffing: about
    # 0.1 ms of shooting per point and direction, hb: about 0.2 ms per ω, compare: 400
    # circuit steady states per direction). The bound: the 50 ms signal poll plus one
    # Newton iteration, integrated period or ω; 2 s leaves room for a loaded machine.
    late = _interrupted(lambda: resona.duffing(omega=np.linspace(0.5, 2.5, 1_000_000)))
    assert late < 2.0, f"duffing: KeyboardInterrupt {late:.2f} s after SIGINT"
    late = _interrupted(lambda: resona.hb(omega=np.linspace(0.5, 2.5, 1_000_000)))
    assert late < 2.0, f"hb: KeyboardInterrupt {late:.2f} s after SIGINT"
    c = resona.load(repo / PAIR)
    late = _interrupted(lambda: resona.compare(c, omega=np.linspace(0.8, 2.2, 400)))
    assert late < 2.0, f"compare: KeyboardInterrupt {late:.2f} s after SIGINT"
    # Each still works afterwards.
    assert resona.duffing(omega=[1.0], direction="up").up.periodic[0]
    assert len(resona.hb(omega=[1.0])["a1"]) >= 1
    assert resona.compare(c, omega=[1.0], direction="up").up["stable_circuit"][0]
