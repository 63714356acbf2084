"""A cycle file's header: the columns it may have, and which of them a file uses.

A user cycle names ``time_s``, one speed column with its unit (``speed_kmh``,
``speed_m_s``, ``speed_mph``) and at most one grade source (``grade``,
``grade_pct`` or ``elevation_m``); :func:`header_columns` checks a header
against these and refuses, with a did-you-mean, any column not listed in
``ignore_columns``.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NoReturn

from ..errors import CycleError
from ..inputs import excerpt, quoted
from ..units import SPEED_UNITS_TO_KMH

TIME_COLUMN = "time_s"
SPEED_COLUMNS = {f"speed_{unit}": unit for unit in SPEED_UNITS_TO_KMH}
GRADE_COLUMNS = {"grade": 1.0, "grade_pct": 0.01}
"""Grade columns a cycle file may have, with the factor to a fraction."""
ELEVATION_COLUMN = "elevation_m"
"""A column of elevations [m], the other way to give a grade (see :func:`grade_from_elevation`)."""
GRADE_SOURCES = (*GRADE_COLUMNS, ELEVATION_COLUMN)
"""The columns a grade may come from; a file gives at most one."""
KNOWN_COLUMNS = (TIME_COLUMN, *SPEED_COLUMNS, *GRADE_SOURCES)
"""Every column a cycle file may have; any other is refused unless listed in ignore_columns."""
OUTSIDE = "not shown: the file is outside the scenario's folder"
"""What an error says in place of a file's text when the file is outside the scenario's
folder (``show_content=False``)."""

# Names people give a grade or elevation column, and the column they mean; the
# did-you-mean of difflib does not see that 'slope' is a grade.
_COLUMN_HINTS = {
    "slope": "grade",
    "gradient": "grade",
    "incline": "grade",
    "grade_%": "grade_pct",
    "grade_percent": "grade_pct",
    "slope_pct": "grade_pct",
    "elevation": "elevation_m",
    "altitude": "elevation_m",
    "altitude_m": "elevation_m",
    "height_m": "elevation_m",
    "time": "time_s",
    "speed": "speed_kmh",
}


@dataclass(frozen=True)
class HeaderColumns:
    """Where the used columns are in a header, and which columns may hold nothing."""

    index: dict[str, int]
    """Used column -> its index: time first, then speed, then the grade source (if any)."""
    speed: str
    grade: str | None
    unnamed: tuple[int, ...]
    width: int


SHOWN_COLUMNS = 8
"""Most of a file's column names an error lists."""


def header_columns(
    header: Sequence, path: Path, ignore: Sequence[str], show: bool
) -> HeaderColumns:
    """Check a header: every column used, listed in ``ignore``, or refused."""
    names = ["" if h is None else str(h) for h in header]
    _check_names(names, path, ignore, show)
    used: dict[str, int] = {}
    unnamed = []
    for j, n in enumerate(names):
        if n in ignore:
            continue
        if not n.strip():
            unnamed.append(j)  # refused below if a row holds a value in it
            continue
        if n not in KNOWN_COLUMNS:
            _refuse_unknown(n, j, path, show)
        used[n] = j
    speed, grade = _speed_and_grade(used, path)
    order = [TIME_COLUMN, speed] + ([grade] if grade else [])
    return HeaderColumns(
        index={n: used[n] for n in order},
        speed=speed,
        grade=grade,
        unnamed=tuple(unnamed),
        width=len(names),
    )


def _check_names(names: list[str], path: Path, ignore: Sequence[str], show: bool) -> None:
    """No column named twice, and every column of ``ignore`` in the header."""
    twice = sorted({n for n in names if n and names.count(n) > 1})
    if twice:
        shown = quoted(twice[0]) if show else "(its name is " + OUTSIDE + ")"
        raise CycleError(path, "row 1", f"column {shown} appears more than once")
    missing = [c for c in ignore if c not in names]
    if missing:
        if show:
            shown = [excerpt(n) for n in names if n]
            has = ", ".join(shown[:SHOWN_COLUMNS])
            has += f", ... ({len(shown)} in all)" if len(shown) > SHOWN_COLUMNS else ""
        else:
            has = f"{len(names)} columns ({OUTSIDE})"
        raise CycleError(
            path, "ignore_columns", f"the file has no column {missing[0]!r}; it has {has}"
        )


def _refuse_unknown(n: str, j: int, path: Path, show: bool) -> NoReturn:
    """Refuse the unknown column ``n`` (index ``j``), with a did-you-mean if ``show``."""
    where = "row 1"
    folded = n.strip().casefold().replace(" ", "_")
    if show and folded in KNOWN_COLUMNS:
        raise CycleError(
            path,
            where,
            f"column {quoted(n)}: did you mean '{folded}'? headers are matched exactly "
            "(case and spaces count)",
        )
    if show and n.startswith("speed"):
        raise CycleError(
            path,
            where,
            f"unknown speed unit in column {quoted(n)}; the speed column must be one of "
            + ", ".join(SPEED_COLUMNS),
        )
    if show:
        close = [_COLUMN_HINTS[folded]] if folded in _COLUMN_HINTS else []
        close = close or difflib.get_close_matches(folded, KNOWN_COLUMNS, n=1, cutoff=0.6)
        hint = f"did you mean '{close[0]}'? " if close else ""
        what = f"unknown column {quoted(n)}: {hint}"
    else:
        what = f"column {j + 1} is not a known column (its name is {OUTSIDE}); "
    raise CycleError(
        path,
        where,
        what + "known columns are " + ", ".join(KNOWN_COLUMNS) + "; a column you mean to "
        "leave out goes in the cycle's ignore_columns",
    )


def _speed_and_grade(used: dict[str, int], path: Path) -> tuple[str, str | None]:
    """The speed column and the grade source (or None) of the used columns; time is needed."""
    if TIME_COLUMN not in used:
        has = ", ".join(used) or "none of the known columns"
        raise CycleError(path, "row 1", f"no '{TIME_COLUMN}' column in the header (it has {has})")
    speeds = [n for n in used if n in SPEED_COLUMNS]
    if len(speeds) != 1:
        raise CycleError(
            path,
            "row 1",
            "exactly one speed column is needed (one of " + ", ".join(SPEED_COLUMNS) + "), "
            f"found {len(speeds)}" + (f" ({', '.join(speeds)})" if speeds else ""),
        )
    grades = [n for n in used if n in GRADE_SOURCES]
    if len(grades) > 1:
        raise CycleError(
            path,
            "row 1",
            f"give the grade once: 'grade' (fraction), 'grade_pct' or '{ELEVATION_COLUMN}', "
            f"not {' and '.join(grades)}",
        )
    return speeds[0], grades[0] if grades else None
