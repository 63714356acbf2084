"""The Studies sheet: the studies' tables as values, and those that could not run."""

from __future__ import annotations

import json
from collections.abc import Sequence

from ...problems import StudyFailure
from ...study_results import StudyResult
from .. import notes
from .formats import Formats, print_setup, write_strings, write_value
from .layout import VALUE_NOTE

DETAIL_MAX_CHARS = 32000
"""Longest text a details cell holds (Excel's cell limit is 32,767 characters)."""


def write_studies(ws, f: Formats, studies: Sequence[StudyResult | StudyFailure]) -> None:
    """Every study in the file's order: its table and details, or why it could not run."""
    ws.write_string(0, 0, "Studies", f.title)
    ws.write_string(
        1,
        0,
        f"These tables are {VALUE_NOTE}: roadload computed them when the report was built; "
        "they do not follow edits to the Parameters sheet.",
        f.sub,
    )
    row = 3
    width = 2
    for study in studies:
        if isinstance(study, StudyFailure):
            row = _write_failed_study(ws, f, row, study)
            continue
        row, columns = _write_study(ws, f, row, study)
        width = max(width, columns)
    ws.set_column(0, width, 16)
    print_setup(ws, row, width)


def _write_study(ws, f: Formats, row: int, study: StudyResult) -> tuple[int, int]:
    """One study's title, table and details; returns (the next row, its table's width)."""
    ws.write_string(row, 0, study.title or study.id, f.bold)
    row += 1
    write_strings(ws, row, 0, ["id", study.id, "kind", study.kind, VALUE_NOTE], f.sub)
    row += 1
    columns = [str(c) for c in study.table.columns]
    write_strings(ws, row, 0, columns, f.head)
    row += 1
    for record in study.table.itertuples(index=False, name=None):
        for j, value in enumerate(record):
            write_value(ws, row, j, value)
        row += 1
    details = study.to_json()
    if details:
        ws.write_string(row, 0, "details", f.bold)
        row += 1
        for key, value in details.items():
            ws.write_string(row, 0, str(key))
            if isinstance(value, dict | list | tuple):
                text = json.dumps(value, ensure_ascii=False, default=str)
                if len(text) > DETAIL_MAX_CHARS:
                    text = text[:DETAIL_MAX_CHARS] + " ... (see the study's JSON file)"
                ws.write_string(row, 1, text)
            else:
                write_value(ws, row, 1, value)
            row += 1
    return row + 1, len(columns)


def _write_failed_study(ws, f: Formats, row: int, failure: StudyFailure) -> int:
    """A study that could not run, in its place: title, id and kind, the reason."""
    name = failure.title or failure.id or failure.label
    ws.write_string(row, 0, f"{name} (could not run)", f.bold)
    row += 1
    write_strings(
        ws, row, 0, ["id", failure.id or failure.label, "kind", failure.kind or ""], f.sub
    )
    row += 1
    ws.write_string(row, 0, "could not run", f.warn)
    ws.write_string(row, 1, notes.failure_text(failure))
    return row + 2
