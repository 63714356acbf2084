"""Benchmark of the workbook exporter (issue 4).

1. Export time of scenarios/paper_table1.yaml against XlsxWriter alone writing
   the same cells (same formulas, same cached values, same strings and numbers,
   same number formats, same constant-memory mode), without the exporter's own
   work: reading the registry, rendering formulas, charts, sheet setup and the
   export-time formula check. Target: ratio <= 1.3. The same baseline without
   number formats is printed too (XlsxWriter then writes no style attribute).
2. Peak RSS of a 10-vehicle x 9-cycle scenario built in code, exported in
   constant-memory mode, against the engine run alone (each in a fresh process).

Run: python benchmarks/bench_workbook.py [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CYCLES_9 = [
    "wltc_class3b",
    "nedc",
    "us06",
    "udds",
    "artemis_urban",
    "artemis_rural",
    "artemis_motorway_130",
    "hwfet",
    "ftp75",
]


def _cells_of(path: Path) -> list[tuple[str, list]]:
    """Every cell of a workbook as (sheet, [(row, col, kind, payload, value)])."""
    import openpyxl

    formulas = openpyxl.load_workbook(path, read_only=True)
    cached = openpyxl.load_workbook(path, read_only=True, data_only=True)
    out = []
    for ws_f, ws_v in zip(formulas.worksheets, cached.worksheets, strict=True):
        cells = []
        for row_f, row_v in zip(ws_f.iter_rows(), ws_v.iter_rows(), strict=True):
            for cf, cv in zip(row_f, row_v, strict=True):
                if cf.value is None:
                    continue
                r, c = cf.row - 1, cf.column - 1
                fmt = cf.number_format if cf.number_format != "General" else None
                if cf.data_type == "f":
                    cells.append((r, c, "f", cf.value, cv.value, fmt))
                elif isinstance(cf.value, str):
                    cells.append((r, c, "s", cf.value, None, None))
                else:
                    cells.append((r, c, "n", cf.value, None, fmt))
        out.append((ws_f.title, cells))
    formulas.close()
    cached.close()
    return out


def _baseline(sheets, path: Path, with_formats: bool = True) -> None:
    """XlsxWriter alone: the same cells, values, number formats and mode, nothing else."""
    import xlsxwriter

    wb = xlsxwriter.Workbook(str(path), {"constant_memory": True})
    formats = {}
    for _, cells in sheets:
        for *_, fmt in cells:
            if with_formats and fmt and fmt not in formats:
                formats[fmt] = wb.add_format({"num_format": fmt})
    for title, cells in sheets:
        ws = wb.add_worksheet(title)
        for r, c, kind, payload, value, fmt in cells:
            style = formats.get(fmt)
            if kind == "f":
                ws.write_formula(r, c, payload, style, value)
            elif kind == "s":
                ws.write_string(r, c, payload)
            else:
                ws.write_number(r, c, payload, style)
    wb.close()


def bench_time(repeat: int) -> dict:
    import roadload
    from roadload.exporters.workbook import write_workbook
    from roadload.report import report_context

    result = roadload.run_scenario(roadload.load_scenario(ROOT / "scenarios/paper_table1.yaml"))
    context = report_context(result)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (path,) = write_workbook(result, tmp / "export", context)
        sheets = _cells_of(path)  # outside the timing
        n_cells = sum(len(c) for _, c in sheets)
        export, base, bare = [], [], []
        for _ in range(repeat):  # interleaved, so load changes hit all three alike
            t0 = time.perf_counter()
            write_workbook(result, tmp / "export", context)
            export.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            _baseline(sheets, tmp / "baseline.xlsx")
            base.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            _baseline(sheets, tmp / "bare.xlsx", with_formats=False)
            bare.append(time.perf_counter() - t0)
    e, b, n = (statistics.median(x) for x in (export, base, bare))
    return {
        "cells": n_cells,
        "export_s": e,
        "xlsxwriter_alone_s": b,
        "ratio": e / b,
        "bare_s": n,
        "bare_ratio": e / n,
    }


def _big_scenario_yaml() -> str:
    lines = ["scenario: big-10x9", f"cycles: [{', '.join(CYCLES_9)}]", "vehicles:"]
    for k in range(10):
        lines += [
            f"  - id: car-{k}",
            f"    mass_kg: {1000 + 100 * k}",
            f"    drag_coefficient: {0.26 + 0.01 * k:.2f}",
            "    frontal_area_m2: 2.1",
            "    engine_efficiency: 0.24",
            "    driveline_efficiency: 0.92",
            "    recovery_efficiency: 0.65",
            "    fuel: E10",
        ]
    return "\n".join(lines) + "\n"


def _child(mode: str) -> None:
    """Run in a fresh process: engine only, or engine + export; prints JSON."""
    import resource

    import roadload
    from roadload.exporters.workbook import write_workbook
    from roadload.report import report_context

    result = roadload.run_scenario(roadload.parse_scenario(_big_scenario_yaml()))
    rows = sum(len(t) for t in result.tables.values())
    seconds = 0.0
    size = 0
    if mode == "export":
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            (path,) = write_workbook(result, Path(tmp), report_context(result))
            seconds = time.perf_counter() - t0
            size = path.stat().st_size
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"rows": rows, "peak_mib": peak_kib / 1024, "s": seconds, "bytes": size}))


def bench_memory() -> dict:
    out = {}
    for mode in ("engine", "export"):
        proc = subprocess.run(
            [sys.executable, __file__, "--child", mode],
            capture_output=True,
            text=True,
            check=True,
        )
        out[mode] = json.loads(proc.stdout.strip().splitlines()[-1])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--child", choices=["engine", "export"])
    args = parser.parse_args()
    if args.child:
        _child(args.child)
        return
    t = bench_time(args.repeat)
    print(f"paper_table1: {t['cells']} cells, median of {args.repeat} runs")
    print(f"  write_workbook        {t['export_s']:.3f} s")
    print(f"  XlsxWriter alone      {t['xlsxwriter_alone_s']:.3f} s")
    verdict = "ok" if t["ratio"] <= 1.3 else "ABOVE TARGET"
    print(f"  ratio                 {t['ratio']:.2f} (target <= 1.3: {verdict})")
    print(f"  XlsxWriter, no number formats {t['bare_s']:.3f} s (ratio {t['bare_ratio']:.2f})")
    m = bench_memory()
    e, x = m["engine"], m["export"]
    print(f"10 vehicles x 9 cycles: {x['rows']} rows, workbook {x['bytes'] / 1e6:.1f} MB")
    print(f"  peak RSS, engine only       {e['peak_mib']:.0f} MiB")
    print(f"  peak RSS, engine + export   {x['peak_mib']:.0f} MiB (export {x['s']:.1f} s)")
    print(f"  export's extra peak         {x['peak_mib'] - e['peak_mib']:.0f} MiB")


if __name__ == "__main__":
    main()
