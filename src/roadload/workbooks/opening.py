"""Opening a workbook as a scenario: the checks before openpyxl reads a byte of it.

A workbook is read only when it is one of roadload's own: a workbook ``report``
wrote (kind ``report``) or an input workbook from ``report --new-workbook``
(kind ``input``), both marked by their very hidden source sheet
(:data:`~roadload.exporters.workbook.layout.SOURCE_SHEET`). Everything else gets
an error that says what the file is and what was expected: a macro-enabled
workbook, the old ``.xls`` format, a password-protected (encrypted) file, a CSV
or other text renamed ``.xlsx``, a damaged ZIP, somebody else's workbook.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

from ..errors import ScenarioError
from ..exporters.workbook.layout import (
    KIND_INPUT,
    KIND_REPORT,
    SOURCE_FORMAT,
    SOURCE_MARKER,
    SOURCE_ROWS,
    SOURCE_SHEET,
)
from ..inputs import SPREADSHEETS_NOT_READ, check_regular_file, spreadsheet_not_read

WORKBOOK_SUFFIXES = (".xlsx",)
"""Suffixes read as workbooks (anything else goes to the YAML reader)."""
SAVE_AS = "save it as .xlsx (Excel Workbook)"
"""What to do with a scenario in a spreadsheet format that is not read."""
_OLE = b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"
"""The first bytes of an OLE compound file: an encrypted .xlsx or an old .xls."""
EXPECTED = (
    "expected a workbook that 'report' wrote for a scenario, or an input workbook from "
    "'report --new-workbook'"
)


def is_workbook_path(path: str | Path) -> bool:
    """Whether ``path`` is read as a workbook (by its suffix) rather than as YAML."""
    suffix = Path(path).suffix.lower()
    return suffix in WORKBOOK_SUFFIXES or suffix in SPREADSHEETS_NOT_READ


def _fail(path: Path, message: str, where: str | None = None):
    raise ScenarioError(path, [(where, message)])


def check_container(path: str | Path) -> Path:
    """``path`` if it is a readable .xlsx ZIP; else a :class:`ScenarioError` saying what it is."""
    path = Path(path)
    refused = spreadsheet_not_read(path, SAVE_AS)
    if refused:
        _fail(path, refused)
    try:
        check_regular_file(path)
    except Exception as exc:  # an InputFileError: re-raised as a scenario's problem
        _fail(path, getattr(exc, "message", str(exc)))
    with path.open("rb") as fh:
        head = fh.read(8)
    if head.startswith(_OLE):
        _fail(
            path,
            "is an encrypted (password-protected) workbook or an old .xls file, which cannot "
            "be read; save it as .xlsx without a password",
        )
    if not head.startswith(b"PK"):
        kind = "is empty" if not head else "is not a workbook"
        if head and all(32 <= b < 127 or b in (9, 10, 13) for b in head):
            kind = "is text, not a workbook (a CSV or YAML file renamed .xlsx?)"
        _fail(path, f"{kind}; {EXPECTED}")
    try:
        with zipfile.ZipFile(path) as zf:
            names = set(zf.namelist())
            bad = zf.testzip()
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        _fail(path, f"is a damaged ZIP file ({exc}), not a readable workbook; {EXPECTED}")
    if bad is not None:
        _fail(path, f"is damaged (the part {bad} fails its checksum); {EXPECTED}")
    if "xl/workbook.xml" not in names:
        _fail(path, f"is a ZIP file but not an Excel workbook (no xl/workbook.xml); {EXPECTED}")
    return path


def open_workbook(path: str | Path):
    """The workbook (openpyxl, formulas as written, read-only) after :func:`check_container`."""
    import openpyxl

    path = check_container(path)
    try:
        return openpyxl.load_workbook(path, read_only=True, data_only=False, keep_links=False)
    except Exception as exc:  # openpyxl raises many kinds on a damaged part
        _fail(path, f"cannot be read as a workbook ({type(exc).__name__}: {exc}); {EXPECTED}")


def read_source(wb, path: Path) -> tuple[str, dict[str, str]]:
    """The workbook's kind and the texts of its source sheet (label -> text)."""
    if SOURCE_SHEET not in wb.sheetnames:
        sheets = ", ".join(wb.sheetnames[:6]) + (", ..." if len(wb.sheetnames) > 6 else "")
        _fail(
            path,
            f"is not a roadload workbook (it has no '{SOURCE_SHEET}' sheet; its sheets: "
            f"{sheets}); {EXPECTED}. To read a drive cycle from a workbook, name it in a "
            "scenario's cycles: (file: and sheet:)",
        )
    rows = [list(r) for r in wb[SOURCE_SHEET].iter_rows(values_only=True)]
    head = rows[0] if rows else []
    head = (head + [None] * 3)[:3]
    if head[0] != SOURCE_MARKER or head[1] not in (KIND_REPORT, KIND_INPUT):
        _fail(path, f"its '{SOURCE_SHEET}' sheet is not roadload's (A1 is {head[0]!r}); {EXPECTED}")
    if head[2] != SOURCE_FORMAT:
        _fail(
            path,
            f"was written in workbook format {head[2]!r}; this roadload reads format "
            f"{SOURCE_FORMAT}: write the workbook again with this version",
        )
    texts = {}
    for row in rows[1:]:
        if row and row[0] in SOURCE_ROWS:
            texts[row[0]] = "".join(str(c) for c in row[1:] if c is not None)
    return head[1], texts
