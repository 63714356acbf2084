"""Data validation of the input cells: the scenario schema's ranges, refused at entry.

Each input cell gets the type and range of its :class:`~roadload.limits.Limit`
(the same record the schema enforces), an input message with the quantity, its
unit and the paper's equation, and an error message that says what is allowed,
so "1650 kg" typed into a mass cell is refused instead of turning every formula
into #VALUE!.
"""

from __future__ import annotations

from xlsxwriter.utility import xl_rowcol_to_cell

from ...limits import Limit

INPUT_TITLE_MAX = 32
MESSAGE_MAX = 255
"""Excel's limits on a validation's title and messages [characters]."""


def _num(x: float) -> str:
    return f"{x:g}"


def range_text(limit: Limit) -> str:
    """``"> 0 and <= 5"`` of a limit, in words a reader of a cell comment knows."""
    low = (">= " if limit.low_inclusive else "> ") + _num(limit.low)
    high = ("<= " if limit.high_inclusive else "< ") + _num(limit.high)
    return f"{low} and {high}"


def _clip(text: str, n: int) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def number_rule(row: int, col: int, limit: Limit, title: str, quantity: str, equation: str) -> dict:
    """The data_validation options of one numeric input cell."""
    unit = limit.unit if limit.unit not in ("", "-") else "no unit"
    allowed = f"a number {range_text(limit)} {'' if unit == 'no unit' else unit}".rstrip()
    message = f"{quantity} [{unit}]. {equation}. Allowed: {allowed} ({limit.reason})."
    if limit.low_inclusive and limit.high_inclusive:
        rule = {
            "validate": "decimal",
            "criteria": "between",
            "minimum": limit.low,
            "maximum": limit.high,
        }
    else:
        cell = xl_rowcol_to_cell(row, col)
        low = (">=" if limit.low_inclusive else ">") + repr(float(limit.low))
        high = ("<=" if limit.high_inclusive else "<") + repr(float(limit.high))
        rule = {"validate": "custom", "value": f"=AND(ISNUMBER({cell}),{cell}{low},{cell}{high})"}
    return {
        **rule,
        "ignore_blank": True,
        "input_title": _clip(title, INPUT_TITLE_MAX),
        "input_message": _clip(message, MESSAGE_MAX),
        "error_title": _clip(f"{title}: not allowed", INPUT_TITLE_MAX),
        "error_message": _clip(
            f"{quantity} must be {allowed}: type the number alone, without its unit "
            f"({limit.reason}).",
            MESSAGE_MAX,
        ),
        "error_type": "stop",
    }


def list_rule(source: str, title: str, message: str) -> dict:
    """The data_validation options of a dropdown cell over the defined name ``source``."""
    return {
        "validate": "list",
        "source": f"={source}",
        "input_title": _clip(title, INPUT_TITLE_MAX),
        "input_message": _clip(message, MESSAGE_MAX),
        "error_title": _clip(f"{title}: not a model", INPUT_TITLE_MAX),
        "error_message": _clip(f"Choose one of the list. {message}", MESSAGE_MAX),
        "error_type": "stop",
    }
