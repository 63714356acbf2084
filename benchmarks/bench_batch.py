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


def one_run(jobs: int) -> tuple[float, float]:
    """Wall time [s] and the largest process's peak RSS [MiB] of one batch."""
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "roadload", str(ROOT / "scenarios"), "-o", out, "-q"]
        env = {**os.environ, "PYTHONWARNINGS": "ignore"}
        start = time.perf_counter()
        pid = subprocess.Popen([*cmd, "-j", str(jobs)], env=env).pid
        _, status, usage = os.wait4(pid, 0)
        wall = time.perf_counter() - start
        if os.waitstatus_to_exitcode(status) != 0:
            raise SystemExit(f"report -j {jobs} failed")
        # children of the child (the workers) are not in wait4's usage: ask the kernel
        # for the largest grandchild through RUSAGE_CHILDREN after the fact
        children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        return wall, max(usage.ru_maxrss / 1024, children)


def main(rounds: int = 3) -> None:
    times: dict[int, list[float]] = {1: [], 2: []}
    rss: dict[int, list[float]] = {1: [], 2: []}
    for r in range(rounds):
        for jobs in (1, 2) if r % 2 == 0 else (2, 1):
            wall, peak = one_run(jobs)
            times[jobs].append(wall)
            rss[jobs].append(peak)
            print(f"round {r + 1}: -j {jobs}: {wall:6.1f} s, peak RSS {peak:5.0f} MiB", flush=True)
    m1, m2 = statistics.median(times[1]), statistics.median(times[2])
    print(f"median -j 1: {m1:.1f} s, -j 2: {m2:.1f} s, speed-up {m1 / m2:.2f}x (target 1.8x)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
