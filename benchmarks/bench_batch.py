"""The shipped batch at -j 2 against -j 1 (run: python benchmarks/bench_batch.py [ROUNDS]).

Runs ``report scenarios/`` (every format) alternately with one and two workers,
interleaved so that a change in the machine's load hits both alike, and prints
the wall times, their medians and the speed-up (target: at least 1.8x on 2
cores). Peak RSS: the largest single process of each run (the parent, or a
worker), from getrusage of the waited-for children.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


ONE_CORE = """
import sys
from roadload.cli import main
from roadload.exporters import pdf
pdf.single_process()
sys.argv = ["report", *sys.argv[1:]]
main()
"""
"""``report`` with the PDF's figures drawn in this process too: a one-core baseline
(``-j 1`` alone draws a PDF's figures in two processes)."""


def one_run(jobs: int, one_core: bool = False) -> tuple[float, float]:
    """Wall time [s] and the largest process's peak RSS [MiB] of one batch."""
    with tempfile.TemporaryDirectory() as out:
        args = [str(ROOT / "scenarios"), "-o", out, "-q", "-j", str(jobs)]
        cmd = [sys.executable, "-c", ONE_CORE] if one_core else [sys.executable, "-m", "roadload"]
        env = {**os.environ, "PYTHONWARNINGS": "ignore"}
        start = time.perf_counter()
        pid = subprocess.Popen([*cmd, *args], env=env).pid
        _, status, usage = os.wait4(pid, 0)
        wall = time.perf_counter() - start
        if os.waitstatus_to_exitcode(status) != 0:
            raise SystemExit(f"report -j {jobs} failed")
        # children of the child (the workers) are not in wait4's usage: ask the kernel
        # for the largest grandchild through RUSAGE_CHILDREN after the fact
        children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        return wall, max(usage.ru_maxrss / 1024, children)


CASES = {"-j 1": (1, False), "-j 2": (2, False), "-j 1, one core": (1, True)}


def main(rounds: int = 3) -> None:
    times: dict[str, list[float]] = {k: [] for k in CASES}
    for r in range(rounds):
        order = list(CASES) if r % 2 == 0 else list(reversed(CASES))
        for case in order:
            wall, peak = one_run(*CASES[case])
            times[case].append(wall)
            print(f"round {r + 1}: {case}: {wall:6.1f} s, peak RSS {peak:5.0f} MiB", flush=True)
    m = {k: statistics.median(v) for k, v in times.items()}
    print(
        f"median -j 1: {m['-j 1']:.1f} s, -j 2: {m['-j 2']:.1f} s, speed-up "
        f"{m['-j 1'] / m['-j 2']:.2f}x (target 1.8x); against one core "
        f"({m['-j 1, one core']:.1f} s): {m['-j 1, one core'] / m['-j 2']:.2f}x"
    )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
