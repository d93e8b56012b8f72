"""Shared fixtures: the repository, the `resona` command line to compare against."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _cli() -> Path:
    """The `resona` binary: $RESONA_CLI, else the release build in $CARGO_TARGET_DIR or
    the repository's target/."""
    if os.environ.get("RESONA_CLI"):
        return Path(os.environ["RESONA_CLI"])
    for d in (os.environ.get("CARGO_TARGET_DIR"), REPO / "target"):
        if d and (Path(d) / "release" / "resona").is_file():
            return Path(d) / "release" / "resona"
    found = shutil.which("resona")
    if found:
        return Path(found)
    pytest.fail("no resona binary: build it (cargo build --release) or set RESONA_CLI")


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli_exe() -> Path:
    return _cli()


@pytest.fixture(scope="session")
def cli():
    """Runs the command line with the given arguments; returns its standard output."""
    exe = _cli()

    def run(*args, cwd=None):
        r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, cwd=cwd)
        assert r.returncode == 0, f"resona {' '.join(map(str, args))} failed: {r.stderr}"
        return r.stdout

    return run


def needs(module, ci=True):
    """Imports `module` or skips the test, saying why. With RESONA_REQUIRE_PYTHON_EXTRAS=1
    (set by .ci/run, which installs pandas and matplotlib) a missing module that CI installs
    (`ci`) fails the test instead."""
    try:
        return __import__(module)
    except ImportError:
        why = f"{module} is not installed (pip install {module})"
        if ci and os.environ.get("RESONA_REQUIRE_PYTHON_EXTRAS") == "1":
            pytest.fail(f"{why}, and RESONA_REQUIRE_PYTHON_EXTRAS=1")
        pytest.skip(why)


def read_csv(path):
    """A CSV as (header, rows of strings)."""
    import csv

    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]
