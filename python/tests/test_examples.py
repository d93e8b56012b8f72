"""examples/python/paper_fig1.py and its notebook, run end to end (about 10 s each: 33
circuit steady states, the equations' sweep and harmonic balance)."""

import os
import re
import subprocess
import sys

import pytest

from conftest import needs

# Bound on |Q_circuit − Q_equations| / Q_equations over the 33 circuit points: 1.64e-4 at
# 1000 trapezoidal steps per period is measured (docs/paper.md gives 1.63e-4 on the compare
# grid); the bound leaves room for the interpolation of the equations' grid, nothing more.
WORST_DEVIATION = 2e-4


def test_paper_fig1_script_draws_the_figure(repo, tmp_path):
    needs("matplotlib")
    out = tmp_path / "fig1.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run(
        [sys.executable, str(repo / "examples/python/paper_fig1.py"), "-o", str(out)],
        capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600,
    )
    assert r.returncode == 0, r.stderr
    # A PNG of a 7 × 7 in figure at 120 dpi: the signature and its size in the header.
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (840, 840)
    m = re.search(r"circuit (\d+) points", r.stdout)
    assert m and int(m.group(1)) == 33, r.stdout
    m = re.search(r"largest \|Q_circuit - Q_equations\| / Q_equations: (\S+)", r.stdout)
    assert m, r.stdout
    worst = float(m.group(1))
    # Positive (the circuit is not the equations exactly) and small.
    assert 0 < worst < WORST_DEVIATION, r.stdout


def test_paper_fig1_notebook_runs(repo):
    # Not installed by .ci/run (Jupyter is large): run where nbclient and ipykernel are.
    needs("nbclient", ci=False)
    needs("ipykernel", ci=False)
    needs("matplotlib")
    import nbformat
    from nbclient import NotebookClient

    path = repo / "examples/python/paper_fig1.ipynb"
    nb = nbformat.read(path, as_version=4)
    # The committed notebook carries no outputs (it stays small in the repository).
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")
    NotebookClient(nb, timeout=600, resources={"metadata": {"path": str(path.parent)}}).execute()
    images = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if "image/png" in o.get("data", {})]
    assert len(images) == 1
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    devs = [float(x) for x in re.findall(r"largest relative deviation (\S+)", text)]
    assert len(devs) == 2 and all(0 < d < WORST_DEVIATION for d in devs), text
