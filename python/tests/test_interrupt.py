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
