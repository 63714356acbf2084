"""Time the PDF report of the paper's Table 1 scenario, split into its three steps.

    python benchmarks/bench_pdf.py [--repeat N] [--scenario PATH]

Prints the seconds spent drawing the figures (serial and with 2 worker
processes), rendering the templates and laying out / writing the PDF with
WeasyPrint, the best of N runs each (the machine is shared: the minimum is
the least disturbed measurement). The target is under 15 s in total.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import roadload
from roadload.exporters import figures, pdf
from roadload.report import report_context

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 15.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "paper_table1.yaml")
    args = parser.parse_args()
    os.environ.setdefault("SOURCE_DATE_EPOCH", "1700000000")

    start = time.perf_counter()
    result = roadload.run_scenario(roadload.load_scenario(args.scenario))
    context = report_context(result)
    print(f"scenario {result.scenario.id}: engine {time.perf_counter() - start:.2f} s")

    _, refs = pdf.document(result, context)
    jobs = [r.job for r in refs]
    print(f"{len(jobs)} figures and equations to draw")
    draw = {}
    for workers in (1, 2):
        runs = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            figures.draw_all(jobs, workers=workers)
            runs.append(time.perf_counter() - t0)
        draw[workers] = min(runs)
        print(
            f"figures, {workers} process(es): best {min(runs):.2f} s, "
            f"median {statistics.median(runs):.2f} s"
        )
    print(f"parallel speed-up of the figures: {draw[1] / draw[2]:.2f}x")

    steps = {"figures": [], "templating": [], "weasyprint": [], "total": []}
    sizes = set()
    for _ in range(args.repeat):
        timings: dict = {}
        data = pdf.build_pdf(result, context, timings=timings)
        sizes.add(len(data))
        for k in steps:
            steps[k].append(timings[k])
    print(f"whole report (workers={pdf.WORKERS}), best of {args.repeat}:")
    for k, runs in steps.items():
        print(f"  {k:10s} {min(runs):6.2f} s   (median {statistics.median(runs):.2f} s)")
    print(f"  PDF size {sorted(sizes)} bytes; identical every run: {len(sizes) == 1}")
    best = min(steps["total"])
    verdict = "within" if best < TARGET_S else "OVER"
    print(f"total {best:.2f} s: {verdict} the {TARGET_S:.0f} s target")


if __name__ == "__main__":
    main()
