"""Scale: many vehicles on WLTC, and one very long cycle, through the whole command.

    .venv/bin/python benchmarks/bench_scale.py [--vehicles 1000] [--samples 1000000] [-f csv]

Each case runs ``report`` in a fresh process (start-up included) and prints its
wall time and the peak resident memory of that process (``ru_maxrss`` of the
child), as a Markdown table. Issue 13's targets: 1,000 vehicles x WLTC ``-f csv``
under 20 s and 400 MiB; a 1,000,000-sample cycle under 8 s and 500 MiB; 200 small
scenario files under 1 s of overhead each.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

VEHICLE = """  - id: car-{i:04d}
    mass_kg: {mass}
    drag_coefficient: 0.30
    frontal_area_m2: 2.0
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
"""


def many_vehicles(folder: Path, n: int) -> Path:
    path = folder / "many.yaml"
    vehicles = "".join(VEHICLE.format(i=i, mass=1000 + i) for i in range(n))
    path.write_text(f"scenario: many\ncycles: [wltc_class3b]\nvehicles:\n{vehicles}")
    return path


def long_cycle(folder: Path, samples: int) -> Path:
    t = np.arange(samples, dtype=float)
    v = 50.0 + 40.0 * np.sin(t / 300.0)  # km/h, smooth: a long motorway-ish trace
    lines = ["time_s,speed_kmh", *(f"{a:g},{b:.3f}" for a, b in zip(t, v, strict=True))]
    (folder / "long.csv").write_text("\n".join(lines) + "\n")
    path = folder / "long.yaml"
    path.write_text(
        "scenario: long\ncycles:\n  - file: long.csv\n    name: long\n"
        "vehicles:\n" + VEHICLE.format(i=0, mass=1200)
    )
    return path


def many_files(folder: Path, n: int) -> Path:
    """``n`` small scenario files (one vehicle on NEDC) in one folder."""
    files = folder / "many_files"
    files.mkdir()
    for i in range(n):
        text = f"scenario: small-{i:03d}\ncycles: [nedc]\nvehicles:\n" + VEHICLE.format(
            i=i, mass=1200
        )
        (files / f"s{i:03d}.yaml").write_text(text)
    return files


def run(scenario: Path, out: Path, formats: list[str]) -> tuple[float, float]:
    """Wall seconds and peak RSS [MiB] of one ``report`` process."""
    argv = ["report", "-q", "-j", "1", "-o", str(out), str(scenario)]
    for f in formats:
        argv += ["-f", f]
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", CHILD, *argv],
        check=True,
        env={**os.environ, "SOURCE_DATE_EPOCH": "1700000000"},
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - start
    return wall, int(done.stderr.strip().splitlines()[-1]) / 1024


CHILD = """
import resource, sys
from roadload.cli import main
sys.argv = sys.argv[1:]
try:
    main()
except SystemExit as exc:
    if exc.code:
        raise
finally:
    print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)
"""
"""The command in a child that prints its own peak RSS [KiB] last on stderr."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, default=1000)
    parser.add_argument("--samples", type=int, default=1_000_000)
    parser.add_argument("--files", type=int, default=200)
    parser.add_argument("-f", "--format", action="append", default=None)
    args = parser.parse_args()
    formats = args.format or ["csv"]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        cases = [
            (f"{args.vehicles} vehicles x WLTC", many_vehicles(folder, args.vehicles)),
            (f"{args.samples:,}-sample cycle", long_cycle(folder, args.samples)),
            (f"{args.files} small scenario files", many_files(folder, args.files)),
        ]
        print(f"| case (-f {' -f '.join(formats)}) | wall [s] | peak RSS [MiB] |")
        print("|---|---|---|")
        for i, (label, scenario) in enumerate(cases):
            wall, peak = run(scenario, folder / f"out{i}", formats)
            print(f"| {label} | {wall:.1f} | {peak:.0f} |", flush=True)


if __name__ == "__main__":
    main()
