"""The Python layer's overhead on the pair's 100-period transient
(netlists/duffing_pair.cir): `Circuit.tran()` (load, run, CSV rows read back into numpy)
against `resona run … -o FILE.csv` (the same library call writing the same CSV to a file).
Prints the best of N wall times of each and their ratio, and the same for CPU time (user +
system: the process's for the call, the child's for the CLI), which a loaded machine
disturbs less; target: under 1.05.

    v/bin/python examples/python/bench_overhead.py [--repeat 5] [--cli target/release/resona]

Run it niced on a quiet machine and quote the load (`uptime`) with the numbers.
"""

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import resona

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
PAIR = os.path.join(REPO, "netlists", "duffing_pair.cir")


def find_cli(given):
    if given:
        return given
    for d in (os.environ.get("CARGO_TARGET_DIR"), os.path.join(REPO, "target")):
        if d and os.path.isfile(os.path.join(d, "release", "resona")):
            return os.path.join(d, "release", "resona")
    return shutil.which("resona")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cli", help="the resona binary (default: the release build)")
    args = ap.parse_args()
    cli = find_cli(args.cli)
    if not cli:
        print("no resona binary: cargo build --release, or --cli PATH", file=sys.stderr)
        return 1
    c = resona.load(PAIR)
    def cpu(who):
        r = resource.getrusage(who)
        return r.ru_utime + r.ru_stime

    cli_times, py_times, cli_cpu, py_cpu = [], [], [], []
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "pair.csv")
        for _ in range(args.repeat):
            t, u = time.perf_counter(), cpu(resource.RUSAGE_CHILDREN)
            subprocess.run([cli, "run", PAIR, "-o", out, "-q"], check=True)
            cli_times.append(time.perf_counter() - t)
            cli_cpu.append(cpu(resource.RUSAGE_CHILDREN) - u)
            t, u = time.perf_counter(), cpu(resource.RUSAGE_SELF)
            w = c.tran()
            py_times.append(time.perf_counter() - t)
            py_cpu.append(cpu(resource.RUSAGE_SELF) - u)
    rows = len(w.time)
    best_cli, best_py = min(cli_times), min(py_times)
    print(f"duffing_pair.cir, 100 periods, {rows} rows × {len(w)} columns, best of {args.repeat}:")
    print(f"  resona run -o FILE.csv : {best_cli:.3f} s wall, {min(cli_cpu):.3f} s CPU")
    print(f"  Circuit.tran()         : {best_py:.3f} s wall, {min(py_cpu):.3f} s CPU")
    print(f"  ratio Python / CLI     : {best_py / best_cli:.3f} wall, {min(py_cpu) / min(cli_cpu):.3f} CPU  (target < 1.05)")
    print(f"  load: {os.getloadavg()[0]:.2f} (1-min average)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
