"""CPU time of the PDF reports of the shipped scenarios, split into their steps.

    python benchmarks/bench_pdf.py [--repeat N] [--baseline SRC] [--workers N] [SCENARIO ...]

Each repeat builds every scenario's PDF in a fresh process, one after the
other, as ``report scenarios/ -j 1`` does (so what a process keeps from one
scenario to the next counts, and nothing is kept from a previous repeat).
The measure is CPU time, user + system, of the process and of the figure
workers it forks (the machine is shared: wall time would measure the
neighbours). The steps are those of :func:`roadload.exporters.pdf.build_pdf`:
``figures`` (assembling the content and drawing it with matplotlib),
``templating`` (jinja2) and ``weasyprint`` (layout and PDF writing); the
engine's run is not counted.

``--baseline SRC`` runs the same measurement with another checkout's
``src`` folder first on ``PYTHONPATH`` (e.g. a worktree of the starting
commit), the two interleaved repeat by repeat, and prints both side by
side with the median of the repeats, then the spread of the ratio from one
repeat to the next (on a shared machine it is wide: one run's median is not
the figure). Give the scenarios both versions can read, e.g. the baseline
checkout's own ``scenarios/*.yaml``: a newer scenario file may use keys an
older version refuses.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import resource
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STEPS = ("figures", "templating", "weasyprint", "total")


def _cpu() -> float:
    """User + system CPU seconds of this process and of its waited-for children."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _child(paths: list[str], workers: int | None) -> None:
    """Build each scenario's PDF in this process; print one JSON line per scenario.

    The steps are :func:`build_pdf`'s own, so they cannot drift from what the
    report does; its clock (``time.perf_counter`` as its module sees it) is
    replaced by :func:`_cpu`, so each step is CPU seconds, its figure workers'
    included (they are waited for before the step ends), not wall seconds.

    Where the version has :func:`roadload.formats.settle_process`, the child calls it
    first, as ``report -j 1`` does; its CPU time (WeasyPrint's import, which the
    baseline pays in its first PDF's step, and a full collection) is added to the
    first scenario's ``weasyprint`` step.
    """
    import time
    import types

    import roadload
    from roadload.exporters import pdf
    from roadload.report import report_context

    # build_pdf (the baseline's too) reads pdf.time.perf_counter at each step
    pdf.time = types.SimpleNamespace(**{**vars(time), "perf_counter": _cpu})

    workers = pdf.WORKERS if workers is None else workers
    try:
        settle = importlib.import_module("roadload.formats").settle_process
    except (ImportError, AttributeError):  # a version from before it
        settle = None
    t0 = _cpu()
    if settle is not None:
        settle(("pdf",))
    setup = _cpu() - t0
    for i, path in enumerate(paths):
        result = roadload.run_scenario(roadload.load_scenario(path))
        context = report_context(result)
        row: dict = {}
        data = pdf.build_pdf(result, context, workers=workers, timings=row)
        if i == 0:
            row["weasyprint"] += setup
            row["total"] += setup
        print(json.dumps({"scenario": result.scenario.id, "size": len(data), **row}), flush=True)


def _run(src: Path, paths: list[Path], workers: int | None) -> dict[str, dict]:
    """One repeat: a fresh process with ``src`` first on PYTHONPATH."""
    env = {**os.environ, "PYTHONPATH": str(src), "SOURCE_DATE_EPOCH": "1700000000"}
    env.setdefault("PYTHONWARNINGS", "ignore")
    cmd = [sys.executable, __file__, "--child", *map(str, paths)]
    if workers is not None:
        cmd += ["--workers", str(workers)]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode:
        # the version's own error (a scenario it cannot read, say), not only the exit status
        sys.exit(f"{src}: the PDF child failed (exit {done.returncode}):\n{done.stderr}")
    out = done.stdout
    rows = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    return {r.pop("scenario"): r for r in rows}


def _table(results: dict[str, list[dict[str, dict]]]) -> None:
    """Median CPU seconds per scenario and step, as a Markdown table, a column per version."""
    labels = list(results)
    scenarios = list(results[labels[0]][0])
    med = {
        label: {
            s: {k: statistics.median(rep[s][k] for rep in reps) for k in STEPS} for s in scenarios
        }
        for label, reps in results.items()
    }
    for label in labels:
        med[label]["total"] = {k: sum(med[label][s][k] for s in scenarios) for k in STEPS}
    head = [f"{label} {k}" for label in labels for k in STEPS]
    if len(labels) == 2:
        head.append(f"{labels[0]} / {labels[1]}")
    print("| scenario | " + " | ".join(head) + " |")
    print("|---" * (len(head) + 1) + "|")
    for s in [*scenarios, "total"]:
        cells = [f"{med[label][s][k]:.2f}" for label in labels for k in STEPS]
        if len(labels) == 2:
            cells.append(f"{med[labels[0]][s]['total'] / med[labels[1]][s]['total']:.2f}x")
        print(f"| {s} | " + " | ".join(cells) + " |")


def _spread(base: list[float], new: list[float]) -> None:
    """The ratio of the two versions' totals repeat by repeat (each pair ran back to back),
    and pooled over every repeat: how far one run's median can be from the next's."""
    ratios = sorted(b / n for b, n in zip(base, new, strict=True))
    print(
        f"base / new repeat by repeat: min {ratios[0]:.2f}x, median "
        f"{statistics.median(ratios):.2f}x, max {ratios[-1]:.2f}x; "
        f"pooled (sum / sum) {sum(base) / sum(new):.2f}x"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--baseline", type=Path, help="another checkout's src folder")
    parser.add_argument("--workers", type=int, help="figure processes (default pdf.WORKERS)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    paths = args.scenarios or sorted((ROOT / "scenarios").glob("*.yaml"))
    if args.child:
        _child([str(p) for p in paths], args.workers)
        return

    versions = {"new": ROOT / "src"}
    if args.baseline:
        versions = {"base": args.baseline.resolve(), **versions}
    results: dict[str, list] = {label: [] for label in versions}
    totals: dict[str, list[float]] = {label: [] for label in versions}
    sizes: dict[str, set] = {label: set() for label in versions}
    for r in range(args.repeat):
        order = list(versions) if r % 2 == 0 else list(reversed(versions))
        for label in order:
            rows = _run(versions[label], paths, args.workers)
            results[label].append(rows)
            sizes[label].add(tuple(row["size"] for row in rows.values()))
            total = sum(row["total"] for row in rows.values())
            totals[label].append(total)
            print(f"repeat {r + 1} {label}: {total:.1f} CPU s", flush=True)
    print(f"CPU seconds, median of {args.repeat} (figures: matplotlib; templating: jinja2):")
    _table(results)
    if len(versions) == 2:
        _spread(*totals.values())
    for label, s in sizes.items():
        print(f"{label}: PDF sizes the same every repeat: {len(s) == 1}")


if __name__ == "__main__":
    main()
