"""The workbook's cell formats and the small writing helpers every sheet uses."""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence

import numpy as np
import xlsxwriter

LINE_HEIGHT_PT = 15.0
"""Height of one line of the default 11 pt font [pt]."""


def cached(value: float, error: str = "#NUM!"):
    """A formula's cached result: the engine's number, or an error code for NaN/inf."""
    return value if math.isfinite(value) else error


class Formats:
    """The workbook's cell formats, one object per distinct look."""

    def __init__(self, wb: xlsxwriter.Workbook):
        self.title = wb.add_format({"bold": True, "font_size": 14})
        self.bold = wb.add_format({"bold": True})
        self.head = wb.add_format({"bold": True, "bottom": 1, "text_wrap": True, "valign": "top"})
        self.sub = wb.add_format({"italic": True, "font_color": "#555555"})
        self.wrap = wb.add_format({"text_wrap": True, "valign": "top"})
        self.input = wb.add_format({"bg_color": "#FFF2CC", "border": 1, "num_format": "General"})
        self.input_text = wb.add_format(
            {"bg_color": "#FFF2CC", "border": 1, "text_wrap": True, "valign": "top"}
        )
        self.inherited = wb.add_format(
            {"bg_color": "#EDEDED", "font_color": "#555555", "italic": True, "border": 1}
        )
        # a parent's empty cell (a model's parameter the scenario does not give) reads as
        # 0 through the formula: shown empty, as the parent's
        self.inherited_empty = wb.add_format(
            {"bg_color": "#EDEDED", "border": 1, "num_format": 'General;-General;""'}
        )
        self.override = wb.add_format(
            {"bg_color": "#FFF2CC", "border": 2, "border_color": "#E07B00", "bold": True}
        )
        self.choice = wb.add_format({"bg_color": "#DDEBF7", "border": 1, "bold": True})
        self.ids = wb.add_format({"font_color": "#777777", "font_size": 8, "bottom": 1})
        self.link = wb.add_format({"font_color": "blue", "underline": 1})
        self._facts: dict[str, object] = {}
        self.warn = wb.add_format({"bold": True, "font_color": "#9C0006", "bg_color": "#FFC7CE"})
        self._wb = wb
        self._num: dict[str, object] = {}

    def fact(self, num_format: str):
        """A left-aligned number (the About sheet's cycle facts)."""
        if num_format not in self._facts:
            self._facts[num_format] = self._wb.add_format(
                {"num_format": num_format, "align": "left"}
            )
        return self._facts[num_format]

    def number(self, num_format: str):
        if num_format not in self._num:
            self._num[num_format] = self._wb.add_format({"num_format": num_format})
        return self._num[num_format]


def write_strings(ws, row: int, col: int, texts: Sequence[str], fmt=None) -> None:
    """Non-empty texts along a row from ``col``, as strings (never formulas)."""
    for j, text in enumerate(texts):
        if text:
            ws.write_string(row, col + j, str(text), fmt)


def fit_row(ws, row: int, cells: Sequence[tuple[str, float]]) -> None:
    """Set a row tall enough for its wrapped text: ``cells`` are (text, column width).

    Neither XlsxWriter nor LibreOffice (when it loads an .xlsx) sizes a row to
    its wrapped text, so long text would overlap the next row. The estimate
    takes a column width in characters, with a margin for proportional fonts.
    """
    lines = 1
    for text, width in cells:
        per_line = max(1.0, width * 1.1)
        lines = max(lines, sum(max(1, math.ceil(len(p) / per_line)) for p in str(text).split("\n")))
    if lines > 1:
        ws.set_row(row, LINE_HEIGHT_PT * lines)


TEXT_WIDTH_MAX = 40
"""The widest a column is made to fit its texts [characters]: past it, a text is cut."""


def text_width(texts, least: float, most: float = TEXT_WIDTH_MAX) -> float:
    """A column width that shows the longest of ``texts`` whole [characters].

    The inverse of :func:`fit_row`'s estimate, for a text that must not wrap or be
    cut (a link): Excel's width unit is one digit of the default font, and a text
    of n characters needs about n + 2 of them (the padding, and letters wider
    than a digit).
    """
    longest = max((len(str(t)) for t in texts), default=0)
    return float(min(max(least, longest + 2), most))


def write_value(ws, row: int, col: int, value) -> None:
    """A table value as its type: boolean, finite number or text; nothing for a missing one."""
    if value is None:
        return
    if isinstance(value, bool | np.bool_):
        ws.write_boolean(row, col, bool(value))
    elif isinstance(value, numbers.Real):
        number = float(value)
        if math.isfinite(number):
            ws.write_number(row, col, number)
    elif isinstance(value, str):
        ws.write_string(row, col, value)
    else:
        try:
            missing = bool(value != value)  # pandas NA / NaT
        except (TypeError, ValueError):
            missing = False
        if not missing:
            ws.write_string(row, col, str(value))


def print_setup(ws, last_row: int, last_col: int, *, pages_tall: int = 0, first_col=0) -> None:
    """Landscape A4, fitted to one page wide (and ``pages_tall`` tall, 0: as needed)."""
    ws.set_landscape()
    ws.set_paper(9)
    ws.fit_to_pages(1, pages_tall)
    ws.print_area(0, first_col, last_row, last_col)
