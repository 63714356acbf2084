"""A workbook's cells as a reader of a scenario sees them: by defined name, by sheet.

openpyxl's read-only mode streams rows and has no random access, so each sheet
a reader asks for is read once, whole, into a grid. A cell is then one of four
kinds (:func:`kind_of`): blank, a number, text, or a formula (its text, as the
workbook holds it: roadload never evaluates a formula, nor trusts its cached
value).
"""

from __future__ import annotations

import re
from pathlib import Path

from openpyxl.utils.cell import column_index_from_string as col_index
from openpyxl.utils.cell import coordinate_from_string, get_column_letter

BLANK, NUMBER, TEXT, FORMULA, OTHER = "blank", "number", "text", "formula", "other"

_ABSOLUTE = re.compile(r"\$")


def kind_of(value) -> str:
    """What a cell holds (see the module docstring); a date or a bool is ``other``."""
    if value is None or value == "":
        return BLANK
    if isinstance(value, bool):
        return OTHER
    if isinstance(value, int | float):
        return NUMBER
    if isinstance(value, str):
        return FORMULA if value.startswith("=") else TEXT
    return OTHER


def formula_target(value: str) -> str:
    """A formula's text without ``=``, ``$`` and spaces, folded: ``=$F$9`` -> ``f9``."""
    return _ABSOLUTE.sub("", value[1:]).replace(" ", "").casefold()


class Cells:
    """The cells of one workbook, read sheet by sheet on demand."""

    def __init__(self, wb, path: Path):
        self.wb = wb
        self.path = path
        self._grids: dict[str, list[tuple]] = {}

    def has_sheet(self, sheet: str) -> bool:
        return sheet in self.wb.sheetnames

    def rows(self, sheet: str) -> list[tuple]:
        """Every row of ``sheet`` (values as written, formulas as text)."""
        if sheet not in self._grids:
            self._grids[sheet] = list(self.wb[sheet].iter_rows(values_only=True))
        return self._grids[sheet]

    def at(self, sheet: str, row: int, col: int):
        """The value of the 0-based (row, col) of ``sheet`` (None outside its used range)."""
        rows = self.rows(sheet)
        if row >= len(rows) or col >= len(rows[row]):
            return None
        return rows[row][col]

    def locate(self, name: str) -> tuple[str, int, int] | None:
        """(sheet, 0-based row, col) of a defined name that points at one cell, else None."""
        dn = self.wb.defined_names.get(name)
        if dn is None:
            return None
        try:
            destinations = list(dn.destinations)
        except Exception:  # a name whose reference is #REF! (its sheet deleted)
            return None
        if len(destinations) != 1:
            return None
        sheet, ref = destinations[0]
        ref = ref.replace("$", "")
        if ":" in ref or not self.has_sheet(sheet):
            return None
        letters, number = coordinate_from_string(ref)
        return sheet, number - 1, col_index(letters) - 1

    def why_missing(self, name: str) -> str:
        """Why :meth:`locate` finds no cell for ``name``, in words for a message."""
        dn = self.wb.defined_names.get(name)
        if dn is None:
            return "deleted"
        try:
            sheets = {sheet for sheet, _ in dn.destinations}
        except Exception:
            return f"pointing at {dn.attr_text} (its sheet deleted?)"
        gone = sorted(sheets - set(self.wb.sheetnames))
        if gone:
            return f"pointing at the sheet {gone[0]!r}, which is missing (renamed or deleted?)"
        return f"pointing at {dn.attr_text}, not at one cell"

    def value_of(self, name: str):
        """(value, where) of a defined name's cell; where is ``Sheet!A1 (name)``."""
        place = self.locate(name)
        if place is None:
            return None, None
        sheet, row, col = place
        return self.at(sheet, row, col), cell_text(sheet, row, col, name)


def cell_text(sheet: str, row: int, col: int, name: str | None = None) -> str:
    """``Sheet!F9 (name)`` of a 0-based (row, col): how messages name a cell."""
    quoted = sheet if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", sheet) else f"'{sheet}'"
    text = f"{quoted}!{get_column_letter(col + 1)}{row + 1}"
    return f"{text} ({name})" if name else text
