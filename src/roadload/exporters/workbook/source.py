"""What a workbook was written from, kept in it so that ``report`` can read it back.

The exporter records every input cell as it writes it (:class:`SourceState`):
its defined name, what it holds (a value, a formula of the parent's cell, nothing)
and the exact value (JSON keeps a float's every digit, where a cell keeps 16).
:func:`write_source` then writes the very hidden source sheet
(:data:`~.layout.SOURCE_SHEET`): the scenario's YAML text as given, that record,
and the exact samples of every user cycle (the data sheets hold them too, to 16
digits). :mod:`roadload.workbooks.report_reader` reads a workbook back by
comparing each input cell with its record: what a user changed is an edit of the
scenario, the rest is the scenario as it was, to the last digit.
"""

from __future__ import annotations

import base64
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from xlsxwriter.utility import xl_col_to_name

from ...run import ScenarioResult
from .layout import KIND_REPORT, SOURCE_SHEET, write_source_sheet

STATE_VERSION = 1


def encode_samples(values) -> str:
    """A float64 array as base64 of its little-endian bytes (exact, compact)."""
    return base64.b64encode(np.asarray(values, dtype="<f8").tobytes()).decode("ascii")


def decode_samples(text: str) -> np.ndarray:
    """The array :func:`encode_samples` wrote."""
    return np.frombuffer(base64.b64decode(text), dtype="<f8").copy()


def reference_name(index: int, field_name: str) -> str:
    """The defined name of references[index]'s ``field_name`` cell on the Summary sheet."""
    return f"reference_{index + 1}_{field_name}"


@dataclass
class SourceState:
    """The input cells as written, in the order written (see the module docstring)."""

    cells: list[dict] = field(default_factory=list)
    references: list[tuple[str, int, int]] = field(default_factory=list)
    """(defined name, row, col) of each reference value on the Summary sheet."""

    def add(self, name: str, role: str, kind: str, value=None, **where) -> None:
        """One input cell: ``role`` says what it is (parameter, model, constant...),
        ``kind`` what it holds (value, inherited, blank, text)."""
        self.cells.append({"name": name, "role": role, "kind": kind, "value": value, **where})

    def reference(self, result: ScenarioResult, plan, field_name: str, row, col, value) -> None:
        """A reference value written on the Summary sheet (a figure of ``plan``'s pair)."""
        ref = result.scenario.reference(plan.vehicle_id, plan.cycle_name)
        if ref is None:
            return
        index = next(i for i, r in enumerate(result.scenario.references) if r is ref)
        attr = field_name.removeprefix("reference_")
        name = reference_name(index, attr)
        self.references.append((name, row, col))
        self.add(name, "reference", "value", float(value), reference=index, field=attr)


def _cycles(result: ScenarioResult, plans) -> list[dict]:
    """Every cycle's sheets, and a user cycle's exact samples, title and phases."""
    out = []
    for index, cycle in enumerate(result.scenario.cycles):
        sheets = [p.sheet for p in plans if p.cycle_name == cycle.name]
        if cycle.builtin:
            out.append({"index": index, "name": cycle.name, "builtin": True, "sheets": sheets})
            continue
        out.append(
            {
                "index": index,
                "name": cycle.name,
                "builtin": False,
                "title": cycle.title,
                "phases": [[p.name, p.start_s, p.end_s] for p in cycle.phases],
                "sheets": sheets,
                "time_s": encode_samples(cycle.time_s),
                "speed_kmh": encode_samples(cycle.speed_kmh),
                "grade": encode_samples(cycle.grade),
            }
        )
    return out


def write_source(wb, result: ScenarioResult, state: SourceState, plans) -> None:
    """The reference cells' defined names and the source sheet (added last, very hidden)."""
    for name, row, col in state.references:
        wb.define_name(name, f"=Summary!${xl_col_to_name(col)}${row + 1}")
    texts = {
        "scenario": result.scenario.text,
        "state": json.dumps(
            {
                "version": STATE_VERSION,
                "cells": state.cells,
                # where the scenario's relative files (a compare study's series) were found
                "base_dir": str(Path(result.scenario.base_dir).resolve()),
            }
        ),
        "cycles": json.dumps(_cycles(result, plans)),
    }
    write_source_sheet(wb.add_worksheet(SOURCE_SHEET), KIND_REPORT, texts)


__all__ = ["SourceState", "decode_samples", "encode_samples", "reference_name"]
