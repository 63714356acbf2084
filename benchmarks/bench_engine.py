"""Engine and report timings (run: python benchmarks/bench_engine.py).

Prints the engine time for one vehicle on WLTC class 3b (target < 5 ms) and the
wall time of a full `report` over the shipped scenarios, per format.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import roadload
from roadload.engine import interval_columns, interval_table
from roadload.studies import sweep_rows

ROOT = Path(__file__).resolve().parent.parent


def best_of(fn, repeat=7, number=50):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t) / number)
    return min(times), statistics.median(times)


def main() -> None:
    scenario = roadload.load_scenario(ROOT / "scenarios" / "paper_table1.yaml")
    vehicle, cycle = scenario.vehicles[0], roadload.load_builtin("wltc_class3b")
    best, median = best_of(lambda: interval_columns(cycle, vehicle, scenario.constants))
    print(f"engine arrays, WLTC 3b: best {best * 1e3:.2f} ms, median {median * 1e3:.2f} ms")
    best, median = best_of(lambda: interval_table(cycle, vehicle, scenario.constants))
    print(f"engine DataFrame, WLTC 3b: best {best * 1e3:.2f} ms, median {median * 1e3:.2f} ms")
    best, median = best_of(lambda: roadload.run_scenario(scenario), repeat=5, number=5)
    print(f"run_scenario paper_table1 (5 cycles + summaries): best {best * 1e3:.1f} ms")

    values = np.linspace(900.0, 2400.0, 10_000)
    best, median = best_of(
        lambda: sweep_rows(cycle, vehicle, scenario.constants, "mass_kg", values),
        repeat=5,
        number=1,
    )
    print(
        f"10,000-value mass sweep, WLTC 3b (target < 1 s): best {best:.3f} s, median {median:.3f} s"
    )

    scenarios = sorted(str(p) for p in (ROOT / "scenarios").glob("*.yaml"))
    for formats in (["csv"], ["csv", "xlsx", "pdf"]):
        with tempfile.TemporaryDirectory() as out:
            args = [sys.executable, "-m", "roadload", *scenarios, "--out", out, "--quiet"]
            for f in formats:
                args += ["--format", f]
            t = time.perf_counter()
            done = subprocess.run(args, capture_output=True, text=True)
            wall = time.perf_counter() - t
            status = "ok" if done.returncode == 0 else f"FAILED: {done.stderr.strip()[:200]}"
            label = "+".join(formats)
            print(f"report {len(scenarios)} shipped scenarios, {label}: {wall:.2f} s ({status})")


if __name__ == "__main__":
    main()
