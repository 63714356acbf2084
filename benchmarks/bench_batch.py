"""The shipped batch at -j 2 against -j 1 (run: python benchmarks/bench_batch.py [ROUNDS]).

Runs ``report scenarios/`` (every format) alternately with ``-j 1`` (one
process does everything) and ``-j 2`` (a pool of two workers), interleaved so
that a change in the machine's load hits both alike, and prints the wall times,
their medians and the speed-up (target: at least 1.8x on 2 cores). Peak RSS:
the largest single process of each run (the parent, or a worker).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _tree_rss(root) -> dict[int, int]:
    """RSS [bytes] of a process and of all its descendants now, by pid."""
    import psutil  # with distributed, in the test extra

    rss = {}
    for p in [root, *root.children(recursive=True)]:
        try:
            rss[p.pid] = p.memory_info().rss
        except psutil.Error:  # ended meanwhile
            pass
    return rss


def one_run(jobs: int) -> tuple[float, float]:
    """Wall time [s] and the largest process's peak RSS [MiB] of one batch, the peak sampled
    every 0.1 s over the process tree (the pool's workers are the forkserver's children,
    which no getrusage of ours sees)."""
    import psutil

    with tempfile.TemporaryDirectory() as out:
        args = [str(ROOT / "scenarios"), "-o", out, "-q", "-j", str(jobs)]
        env = {**os.environ, "PYTHONWARNINGS": "ignore"}
        start = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "roadload", *args], env=env)
        root, peak = psutil.Process(proc.pid), {}
        while proc.poll() is None:
            for pid, rss in _tree_rss(root).items():
                peak[pid] = max(peak.get(pid, 0), rss)
            time.sleep(0.1)
        wall = time.perf_counter() - start
        if proc.returncode != 0:
            raise SystemExit(f"report -j {jobs} failed")
        return wall, max(peak.values(), default=0) / 2**20


CASES = {"-j 1": 1, "-j 2": 2}


def main(rounds: int = 3) -> None:
    times: dict[str, list[float]] = {k: [] for k in CASES}
    for r in range(rounds):
        order = list(CASES) if r % 2 == 0 else list(reversed(CASES))
        for case in order:
            wall, peak = one_run(CASES[case])
            times[case].append(wall)
            print(f"round {r + 1}: {case}: {wall:6.1f} s, peak RSS {peak:5.0f} MiB", flush=True)
    m = {k: statistics.median(v) for k, v in times.items()}
    print(
        f"median -j 1: {m['-j 1']:.1f} s, -j 2: {m['-j 2']:.1f} s, speed-up "
        f"{m['-j 1'] / m['-j 2']:.2f}x (target 1.8x)"
    )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
