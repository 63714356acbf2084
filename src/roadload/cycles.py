"""Drive cycles: the built-in library, user cycle files and modal cycles.

A :class:`Cycle` is a speed trace (time [s], speed [km/h], grade [-]) with its
phases and metadata. Built-in cycles live in the top-level ``cycles/`` folder
as a CSV trace (or breakpoints, or a composition of other cycles) plus a YAML
sidecar of metadata; user cycles are CSV files or .xlsx sheets whose speed
column names its unit (``speed_kmh``, ``speed_m_s``, ``speed_mph``).
"""

from __future__ import annotations

import contextlib
import csv
import difflib
import hashlib
import itertools
import math
import os
import stat
import warnings
import zipfile
from array import array
from collections import OrderedDict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cache, lru_cache
from pathlib import Path

import numpy as np

from . import resources
from .errors import CycleError, InputFileError
from .inputs import check_regular_file, excerpt, quoted
from .units import SPEED_UNITS_TO_KMH, speed_m_s_from_kmh
from .yamlio import load_yaml_file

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
MAX_GRADE = 0.5
"""Steepest grade a cycle may give [-]; anything steeper is surely a unit mistake."""
MAX_SPEED_KMH = 500.0
"""Fastest speed a cycle may give [km/h], in any unit after conversion; land-speed records
aside, anything faster is a unit or column mistake (and 1e200 would overflow the plots)."""
MAX_TIME_S = 1.0e7
"""Largest time a cycle may give, either sign [s] (about 115 days)."""
MIN_STEP_S = 1.0e-3
"""Shortest resampling step of a breakpoint cycle [s] (1 kHz is finer than any logger's trace)."""
ELEVATION_STANDSTILL_TOLERANCE_M = 0.1
"""Largest elevation change [m] over an interval at standstill that is dropped rather than
refused: a step of the 0.1 m to which elevations are commonly given (barometric drift at a
traffic light is of that order); its grade work, m g 0.1 m, is 1.5 kJ for a 1500 kg car."""
DEFAULT_MAX_SAMPLES = 2_000_000
"""Most samples a cycle may have (rows of a trace file, or samples after resampling
breakpoints) unless the scenario's cycle entry raises it with ``max_samples:``. Two million
samples is 23 days at 1 Hz or 5.5 hours at 100 Hz."""
MAX_SAMPLES_CEILING = 20_000_000
"""Most samples ``max_samples:`` may allow (the engine keeps some 30 columns per sample)."""
CSV_BYTES_PER_SAMPLE = 100
"""Size allowed to a .csv cycle per allowed sample: 200 MB at the default sample limit."""
XLSX_BYTES_PER_SAMPLE = 25
"""Compressed size allowed to an .xlsx cycle per allowed sample: 50 MB at the default."""
MAX_XLSX_PART_BYTES = 20_000_000
"""Largest unpacked size of an .xlsx part other than a sheet (shared strings, styles...):
openpyxl reads those whole, so a small zip must not unpack to gigabytes."""


MIN_FILE_LIMIT_BYTES = 1_000_000
"""The size limit of a cycle file is never below this (an empty .xlsx has some 5 kB)."""


def max_file_bytes(suffix: str, max_samples: int = DEFAULT_MAX_SAMPLES) -> int:
    """Largest cycle file read for ``max_samples`` [bytes]: checked before reading."""
    per = XLSX_BYTES_PER_SAMPLE if suffix.lower() == ".xlsx" else CSV_BYTES_PER_SAMPLE
    return max(per * max_samples, MIN_FILE_LIMIT_BYTES)


@dataclass(frozen=True)
class Phase:
    """A named part of a cycle, from ``start_s`` to ``end_s`` [s].

    An interval (t_{i-1}, t_i] belongs to the phase with start < t_i <= end;
    the cycle's first sample (which carries no work) belongs to the first phase.
    """

    name: str
    start_s: float
    end_s: float


@dataclass(frozen=True, eq=False)
class Cycle:
    """A drive cycle: the trace and what is known of it."""

    name: str
    time_s: np.ndarray
    speed_kmh: np.ndarray
    grade: np.ndarray
    phases: tuple[Phase, ...]
    title: str = ""
    regulation: str = ""
    source: str = ""
    speed_unit: str = "kmh"
    path: Path | None = None
    """The file the trace was read from, or None for breakpoints given inline."""
    builtin: bool = False
    published_distance_km: float | None = None
    input_files: tuple[Path, ...] = field(default=())
    """Every file read to build the cycle (for checksums in reports)."""
    grade_column: str | None = None
    """The column of the file the grade came from (``grade``, ``grade_pct``, ...), or None."""

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def samples(self) -> int:
        return int(self.time_s.size)

    def facts(self) -> CycleFacts:
        """Duration, distance, top speed and extremes of the trace (:class:`CycleFacts`)."""
        return cycle_facts(self.time_s, self.speed_kmh, self.grade)

    def phase_index(self) -> np.ndarray:
        """Index into :attr:`phases` of every sample (see :class:`Phase`)."""
        ends = np.array([p.end_s for p in self.phases[:-1]], dtype=float)
        # side="left": a sample at exactly a phase end belongs to that phase.
        return np.searchsorted(ends, self.time_s, side="left")


@dataclass(frozen=True)
class CycleFacts:
    """What a cycle's trace holds, shown beside every run so that a unit slip is seen.

    A speed in m/s under a ``speed_kmh`` header shows as a 3 km WLTC.
    """

    samples: int
    duration_s: float
    distance_km: float
    """Trapezoidal distance, as the engine integrates it."""
    top_speed_kmh: float
    max_accel_m_s2: float
    """Largest acceleration of an interval (>= 0)."""
    max_decel_m_s2: float
    """Largest deceleration of an interval, as a positive number (>= 0)."""
    grade_min: float
    grade_max: float
    """Grade range [-] (fractions; 0 and 0 for a flat cycle)."""

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def cycle_facts(time_s: np.ndarray, speed_kmh: np.ndarray, grade: np.ndarray) -> CycleFacts:
    """:class:`CycleFacts` of a trace (time [s], speed [km/h], grade [-])."""
    t = np.asarray(time_s, dtype=float)
    v = speed_m_s_from_kmh(np.asarray(speed_kmh, dtype=float))
    dt = np.diff(t)
    accel = np.diff(v) / dt
    dist_m = float(np.sum((v[1:] + v[:-1]) / 2.0 * dt))
    p = np.asarray(grade, dtype=float)
    return CycleFacts(
        samples=int(t.size),
        duration_s=float(t[-1] - t[0]),
        distance_km=dist_m / 1000.0,
        top_speed_kmh=float(np.max(speed_kmh)),
        max_accel_m_s2=max(0.0, float(np.max(accel))) if accel.size else 0.0,
        max_decel_m_s2=max(0.0, float(-np.min(accel))) if accel.size else 0.0,
        grade_min=float(np.min(p)) if p.size else 0.0,
        grade_max=float(np.max(p)) if p.size else 0.0,
    )


# --------------------------------------------------------------------------
# Checks shared by every way of making a cycle
# --------------------------------------------------------------------------


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


def check_phases(
    phases: Sequence[Phase], time_s: np.ndarray, path, where: str = "phases"
) -> tuple[Phase, ...]:
    """Phases must be contiguous and cover the trace from its first to last time."""
    t0, t1 = float(time_s[0]), float(time_s[-1])
    if not phases:
        return (Phase("cycle", t0, t1),)
    names = [p.name for p in phases]
    if len(set(names)) != len(names):
        raise CycleError(path, where, f"phase names must be unique, got {names}")
    if not math.isclose(phases[0].start_s, t0) or not math.isclose(phases[-1].end_s, t1):
        raise CycleError(
            path,
            where,
            f"phases must cover the cycle from {t0:g} s to {t1:g} s, "
            f"they run from {phases[0].start_s:g} s to {phases[-1].end_s:g} s",
        )
    for i, (a, b) in enumerate(zip(phases, phases[1:], strict=False)):
        if not math.isclose(a.end_s, b.start_s):
            raise CycleError(
                path,
                f"{where}[{i + 1}]",
                f"phase '{b.name}' starts at {b.start_s:g} s but '{a.name}' ends at {a.end_s:g} s;"
                " phases must be contiguous",
            )
    for i, p in enumerate(phases):
        if not p.end_s > p.start_s:
            raise CycleError(path, f"{where}[{i}]", f"phase '{p.name}' must end after it starts")
    return tuple(phases)


def _check_trace(time_s, speed_kmh, path, rows: Sequence[int] | None = None, what="row"):
    """At least two samples; finite time within MAX_TIME_S, strictly increasing;
    speed from 0 to MAX_SPEED_KMH."""
    if time_s.size < 2:
        raise CycleError(path, None, f"a cycle needs at least 2 rows, found {time_s.size}")

    def loc(i):
        return f"{what} {rows[i] if rows is not None else i + 1}"

    far = np.flatnonzero(~(np.abs(time_s) <= MAX_TIME_S))  # ~(<=) also catches nan
    if far.size:
        i = int(far[0])
        raise CycleError(
            path,
            loc(i),
            f"time {time_s[i]:g} s is beyond {MAX_TIME_S:g} s (about 115 days), "
            "the longest a cycle may span",
        )
    bad = np.flatnonzero(np.diff(time_s) <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise CycleError(
            path,
            loc(i),
            f"time must increase strictly: {time_s[i]:g} s follows {time_s[i - 1]:g} s",
        )
    # (a grid of 1 ms steps has steps a rounding below 1 ms: a relative tolerance)
    short = np.flatnonzero(np.diff(time_s) < MIN_STEP_S * (1 - 1e-9))
    if short.size:  # accelerations over shorter steps mean nothing (and can overflow)
        i = int(short[0]) + 1
        raise CycleError(
            path,
            loc(i),
            f"time step {time_s[i] - time_s[i - 1]:g} s (from {time_s[i - 1]:g} s) is shorter "
            f"than {MIN_STEP_S:g} s, the shortest a cycle may have",
        )
    neg = np.flatnonzero(speed_kmh < 0)
    if neg.size:
        i = int(neg[0])
        raise CycleError(path, loc(i), f"speed must not be negative, got {speed_kmh[i]:g}")
    fast = np.flatnonzero(~(speed_kmh <= MAX_SPEED_KMH))
    if fast.size:
        i = int(fast[0])
        raise CycleError(
            path,
            loc(i),
            f"speed {speed_kmh[i]:g} km/h is above {MAX_SPEED_KMH:g} km/h, the fastest a cycle "
            "may give: is the unit in the speed column's name right?",
        )


def _numbers(values, path, what: str) -> np.ndarray:
    """Values as a float array, or a CycleError naming what they were meant to be."""
    try:
        return np.asarray(values if isinstance(values, np.ndarray) else list(values), dtype=float)
    except (TypeError, ValueError):
        raise CycleError(path, None, f"{what} values must be numbers") from None


def make_cycle(
    name: str,
    time_s: Iterable[float],
    speed_kmh: Iterable[float],
    grade: Iterable[float] | None = None,
    phases: Sequence[Phase] = (),
    path: Path | None = None,
    **meta,
) -> Cycle:
    """Build a validated :class:`Cycle` from arrays (speed in km/h, grade as a fraction)."""
    t, v = _numbers(time_s, path, "time"), _numbers(speed_kmh, path, "speed")
    if t.shape != v.shape:
        raise CycleError(path, None, "time and speed must have the same length")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise CycleError(path, None, "time and speed must be finite numbers")
    _check_trace(t, v, path)
    p = np.zeros_like(t) if grade is None else np.asarray(grade, dtype=float)
    if p.shape != t.shape or not np.all(np.isfinite(p)):
        raise CycleError(path, None, "grade must be finite and as long as the time column")
    checked = check_phases(phases, t, path)
    return Cycle(
        name=name,
        time_s=_readonly(t),
        speed_kmh=_readonly(v),
        grade=_readonly(p),
        phases=checked,
        path=path,
        **meta,
    )


def cycle_from_breakpoints(
    name: str,
    time_s: Sequence[float],
    speed_kmh: Sequence[float],
    step_s: float = 1.0,
    phases: Sequence[Phase] = (),
    path: Path | None = None,
    max_samples: int = DEFAULT_MAX_SAMPLES,
    **meta,
) -> Cycle:
    """A modal cycle: speed linear between breakpoints, resampled every ``step_s`` [s].

    This is how the NEDC is defined (UNECE R83's table of operations) and how a
    user defines any modal cycle.
    """
    t, v = _numbers(time_s, path, "time"), _numbers(speed_kmh, path, "speed")
    if t.shape != v.shape or t.ndim != 1:
        raise CycleError(path, None, "breakpoint times and speeds must be two lists of one length")
    _check_trace(t, v, path, what="breakpoint")
    if not step_s >= MIN_STEP_S:
        raise CycleError(path, "step_s", f"must be at least {MIN_STEP_S:g} s, got {step_s!r}")
    # counted before the grid is allocated: 1e7 s in steps of 1 ms would take 80 GB
    samples = math.floor((t[-1] - t[0]) / step_s + 1e-9) + 1
    if samples > max_samples:
        raise CycleError(
            path,
            "step_s",
            f"{t[-1] - t[0]:g} s in steps of {step_s:g} s is {samples:,} samples, more than "
            f"{max_samples:,}; use a larger step, or raise the limit with max_samples: on the "
            f"cycle (up to {MAX_SAMPLES_CEILING:,})",
        )
    grid = t[0] + step_s * np.arange(samples)
    if t[-1] - grid[-1] >= MIN_STEP_S * (1 - 1e-9):
        grid = np.append(grid, t[-1])
    else:  # the last step would be shorter than a cycle's shortest: end the grid there
        grid[-1] = t[-1] if samples > 1 else grid[-1]
    return make_cycle(name, grid, np.interp(grid, t, v), phases=phases, path=path, **meta)


# --------------------------------------------------------------------------
# Reading cycle files
# --------------------------------------------------------------------------

_OUTSIDE = "not shown: the file is outside the scenario's folder"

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


def _blank(cell) -> bool:
    return cell is None or (isinstance(cell, str) and not cell.strip())


@dataclass(frozen=True)
class _Columns:
    """Where the used columns are in a header, and which columns may hold nothing."""

    index: dict[str, int]
    """Used column -> its index: time first, then speed, then the grade source (if any)."""
    speed: str
    grade: str | None
    unnamed: tuple[int, ...]
    width: int


SHOWN_COLUMNS = 8
"""Most of a file's column names an error lists."""


def _columns(header: Sequence, path: Path, ignore: Sequence[str], show: bool) -> _Columns:
    """Check a header: every column used, listed in ``ignore``, or refused."""
    names = ["" if h is None else str(h) for h in header]

    def name(n: str) -> str:
        return quoted(n) if show else "(its name is " + _OUTSIDE + ")"

    twice = sorted({n for n in names if n and names.count(n) > 1})
    if twice:
        raise CycleError(path, "row 1", f"column {name(twice[0])} appears more than once")
    missing = [c for c in ignore if c not in names]
    if missing:
        if show:
            shown = [excerpt(n) for n in names if n]
            has = ", ".join(shown[:SHOWN_COLUMNS])
            has += f", ... ({len(shown)} in all)" if len(shown) > SHOWN_COLUMNS else ""
        else:
            has = f"{len(names)} columns ({_OUTSIDE})"
        raise CycleError(
            path, "ignore_columns", f"the file has no column {missing[0]!r}; it has {has}"
        )
    used: dict[str, int] = {}
    unnamed = []
    for j, n in enumerate(names):
        if n in ignore:
            continue
        if not n.strip():
            unnamed.append(j)  # refused below if a row holds a value in it
            continue
        if n in KNOWN_COLUMNS:
            used[n] = j
            continue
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
            what = f"column {j + 1} is not a known column (its name is {_OUTSIDE}); "
        raise CycleError(
            path,
            where,
            what + "known columns are " + ", ".join(KNOWN_COLUMNS) + "; a column you mean to "
            "leave out goes in the cycle's ignore_columns",
        )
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
    order = [TIME_COLUMN, speeds[0], *grades]
    return _Columns(
        index={n: used[n] for n in order},
        speed=speeds[0],
        grade=grades[0] if grades else None,
        unnamed=tuple(unnamed),
        width=len(names),
    )


def _parse_rows(
    rows: Iterable[tuple[int, Sequence]],
    cols: _Columns,
    path: Path,
    max_samples: int,
    decimal_comma: bool,
    show: bool,
):
    """The used columns of the data rows as float arrays, and the rows' line numbers.

    Only the numbers are kept (8 bytes a cell), and reading stops at
    ``max_samples`` rows: memory follows what is kept, not the file's size.
    """
    names = list(cols.index)
    index = list(cols.index.values())
    data = [array("d") for _ in names]
    rownums = array("q")
    width = cols.width
    for rownum, cells in rows:
        if len(rownums) >= max_samples:
            raise CycleError(
                path,
                f"row {rownum}",
                f"more than {max_samples:,} samples, the most a cycle may have; a scenario "
                f"may raise the limit with max_samples: on the cycle (up to "
                f"{MAX_SAMPLES_CEILING:,})",
            )
        for k, j in enumerate(index):
            cell = cells[j] if j < len(cells) else None
            if _blank(cell):
                raise CycleError(path, f"row {rownum}", f"missing value in column '{names[k]}'")
            try:
                if decimal_comma and isinstance(cell, str) and "," in cell:
                    if "." in cell or cell.count(",") > 1:
                        raise ValueError(cell)
                    cell = cell.replace(",", ".")
                data[k].append(parse_number(cell))
            except (TypeError, ValueError):
                shown = quoted(cells[j]) if show else f"the cell ({_OUTSIDE})"
                raise CycleError(
                    path, f"row {rownum}", f"column '{names[k]}': {shown} is not a finite number"
                ) from None
        if len(cells) > width and not all(_blank(c) for c in cells[width:]):
            raise CycleError(
                path,
                f"row {rownum}",
                f"a value beyond the header's {width} columns; give it a name in the header "
                "(and list it in ignore_columns if it is not a cycle column)",
            )
        for j in cols.unnamed:
            if j < len(cells) and not _blank(cells[j]):
                raise CycleError(
                    path,
                    f"row {rownum}",
                    f"column {j + 1} has no name in the header but holds a value; name it "
                    "(and list it in ignore_columns if it is not a cycle column)",
                )
        rownums.append(rownum)
    arrays = {
        n: np.frombuffer(d, dtype=float) if len(d) else np.empty(0)
        for n, d in zip(names, data, strict=True)
    }
    return arrays, np.frombuffer(rownums, dtype=np.int64) if len(rownums) else np.empty(0, int)


def _check_grade(grade: np.ndarray, rownums, path: Path, column: str) -> None:
    steep = np.flatnonzero(np.abs(grade) > MAX_GRADE)
    if steep.size:
        k = int(steep[0])
        hint = (
            "is a percentage in the 'grade' column (a fraction)? "
            if column == "grade"
            else "is the unit right? "
        )
        raise CycleError(
            path,
            f"row {rownums[k]}",
            f"grade {grade[k]:g} ({grade[k] * 100:g} %) is steeper than {MAX_GRADE:g} "
            f"({MAX_GRADE * 100:g} %): {hint}"
            "The method's small-angle form holds up to about 15 %",
        )


def grade_from_elevation(
    time_s: np.ndarray,
    speed_kmh: np.ndarray,
    elevation_m: np.ndarray,
    path: Path | None = None,
    rows: Sequence[int] | None = None,
) -> np.ndarray:
    """The grade of every sample from elevations [m] (see :data:`ELEVATION_COLUMN`).

    The grade of sample i applies to the interval (t_(i-1), t_i], as the engine
    uses it: grade_i = (h_i - h_(i-1)) / dd_i with the interval's trapezoidal
    distance dd_i [m]. Grade work m g grade_i dd_i is then m g (h_i - h_(i-1)),
    and over any stretch m g times its elevation change. Sample 0 gets grade 0.
    An interval at standstill (dd_i = 0) gets grade 0; an elevation change
    there of more than :data:`ELEVATION_STANDSTILL_TOLERANCE_M` is refused,
    as its grade work would be lost.
    """

    def row(i: int) -> str:
        return f"row {rows[i] if rows is not None else i + 1}"

    t = np.asarray(time_s, dtype=float)
    v = speed_m_s_from_kmh(np.asarray(speed_kmh, dtype=float))
    h = np.asarray(elevation_m, dtype=float)
    dh = np.diff(h)
    dd = (v[1:] + v[:-1]) / 2.0 * np.diff(t)
    still = dd == 0
    lost = np.flatnonzero(still & (np.abs(dh) > ELEVATION_STANDSTILL_TOLERANCE_M))
    if lost.size:
        i = int(lost[0]) + 1
        raise CycleError(
            path,
            row(i),
            f"the elevation changes by {dh[i - 1]:g} m (from {h[i - 1]:g} m to {h[i]:g} m) "
            "while the vehicle stands still: with no distance there is no grade to carry it; "
            f"more than {ELEVATION_STANDSTILL_TOLERANCE_M:g} m is refused",
        )
    grade = np.zeros_like(t)
    grade[1:] = np.divide(dh, dd, out=np.zeros_like(dh), where=~still)
    steep = np.flatnonzero(np.abs(grade) > MAX_GRADE)
    if steep.size:
        i = int(steep[0])
        raise CycleError(
            path,
            row(i),
            f"the elevation step of {dh[i - 1]:g} m over {dd[i - 1]:g} m gives a grade of "
            f"{grade[i]:g} ({grade[i] * 100:g} %), steeper than {MAX_GRADE:g} "
            f"({MAX_GRADE * 100:g} %)",
        )
    return grade


def parse_number(cell) -> float:
    """A cell as a finite number; ValueError for text, booleans, '1_0' and inf/nan."""
    if isinstance(cell, bool) or (isinstance(cell, str) and "_" in cell):
        raise ValueError(cell)
    value = float(cell)
    if not math.isfinite(value):
        raise ValueError(cell)
    return value


_DELIMITERS = {",": "comma", ";": "semicolon", "\t": "tab"}
MAX_HEADER_CHARS = 1 << 20
"""Longest header line a CSV cycle may have [characters]."""


def _sniff_delimiter(first_line: str, path: Path) -> str:
    """The delimiter of a CSV file: the one of comma, semicolon and tab in its header line.

    A header naming its columns holds exactly one of them (or none: one column,
    read as comma-separated); a header with two kinds is refused, naming them.
    """
    found = [d for d in _DELIMITERS if d in first_line]
    if len(found) > 1:
        raise CycleError(
            path,
            "row 1",
            "the header holds more than one kind of delimiter ("
            + " and ".join(_DELIMITERS[d] for d in found)
            + "); use one of comma, semicolon or tab between the columns",
        )
    return found[0] if found else ","


def _open_text_error(path: Path, exc: Exception, line: int | None) -> CycleError:
    where = f"line {line}" if line else None
    if isinstance(exc, UnicodeDecodeError):
        return CycleError(path, where, f"not UTF-8 text ({exc.reason})")
    if isinstance(exc, csv.Error):
        return CycleError(path, where, f"not readable as CSV ({exc})")
    return CycleError(path, where, f"cannot be read ({getattr(exc, 'strerror', None) or exc})")


def _csv_rows(path: Path, opened: Path):
    """Yield (line number, cells) of a CSV file's header and non-blank rows; then close it.

    The first item is the header with the delimiter (see :func:`_sniff_delimiter`).
    """
    reader = None
    try:
        with opened.open(newline="", encoding="utf-8-sig") as fh:
            first = fh.readline(MAX_HEADER_CHARS)
            if not first:
                raise CycleError(path, None, "the file is empty")
            if len(first) >= MAX_HEADER_CHARS and not first.endswith("\n"):
                raise CycleError(
                    path, "row 1", f"the header line is longer than {MAX_HEADER_CHARS:,} characters"
                )
            delimiter = _sniff_delimiter(first.rstrip("\r\n"), path)
            reader = csv.reader(itertools.chain([first], fh), delimiter=delimiter)
            yield delimiter, next(reader)
            for row in reader:
                if any(c.strip() for c in row):
                    yield reader.line_num, row
    except UnicodeDecodeError as exc:  # decoded in chunks: the line is not known
        raise _open_text_error(path, exc, None) from None
    except (csv.Error, OSError) as exc:
        raise _open_text_error(path, exc, reader.line_num if reader else 1) from None


def read_csv_rows(path: Path):
    """A CSV file's header and its non-blank rows as (line number, cells).

    Only a regular file is read (:func:`roadload.inputs.check_regular_file`);
    the delimiter is found as :func:`_sniff_delimiter` says.
    """
    path = Path(path)
    rows = _csv_rows(path, check_regular_file(path, CycleError))
    _, header = next(rows)
    return header, list(rows)


FAST_CSV = True
"""Read plain numeric CSV files with numpy (:func:`_fast_csv`); False: always cell by cell."""
FAST_CSV_MAX_CELLS = 16_000_000
"""Most cells (rows times columns, ignored ones too) the fast reader holds at once (128 MB)."""


def _scan_lines(opened: Path) -> tuple[int, int] | None:
    """Lines of a file and its longest line [bytes]; None if it holds a NUL byte."""
    newlines, longest, last, pos, last_byte = 0, 0, -1, 0, 10
    with opened.open("rb") as fh:
        while chunk := fh.read(1 << 24):
            a = np.frombuffer(chunk, dtype=np.uint8)
            if not a.all():
                return None
            nl = np.flatnonzero(a == 10) + pos
            if nl.size:
                longest = max(longest, int(np.diff(nl, prepend=last).max()))
                last = int(nl[-1])
            newlines += nl.size
            pos += len(chunk)
            last_byte = chunk[-1]
    longest = max(longest, pos - 1 - last)
    return newlines + (last_byte != 10), longest


def _fast_csv(opened: Path, delimiter: str, cols: _Columns, max_samples: int):
    """The used columns and row numbers of a plain numeric CSV file, read by numpy; or None.

    A fast path only: it accepts a file only when the cell-by-cell reader
    (:func:`_parse_rows`) would read the same numbers from it, and otherwise
    returns None so that reader runs and reports the exact row and cell.
    "Plain" is: one record per line, no blank lines (then the data row k is
    line k + 2), every row as wide as the header, every cell a number
    (ignored columns too) with a dot as the decimal mark, no unnamed column,
    no line longer than the csv module's field limit, at most
    ``max_samples`` rows and :data:`FAST_CSV_MAX_CELLS` cells. numpy's
    parser rounds as ``float()`` does.
    """
    if not FAST_CSV or cols.unnamed:
        return None
    scan = _scan_lines(opened)
    if scan is None or scan[1] > csv.field_size_limit():
        return None
    rows = scan[0] - 1
    if not 0 < rows <= max_samples or rows * cols.width > FAST_CSV_MAX_CELLS:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # e.g. a blank line: the slow path reads it
            table = np.loadtxt(
                opened,
                delimiter=delimiter,
                skiprows=1,
                max_rows=rows,
                dtype=float,
                comments=None,
                quotechar='"',
                encoding="utf-8-sig",
                ndmin=2,
            )
    except (ValueError, UnicodeDecodeError, OSError, Warning):
        return None
    if table.shape != (rows, cols.width):
        return None  # blank lines skipped, or a record over several lines
    data = {n: np.ascontiguousarray(table[:, j]) for n, j in cols.index.items()}
    del table
    if not all(np.isfinite(a).all() for a in data.values()):
        return None
    return data, np.arange(2, rows + 2)


def _check_xlsx_archive(path: Path, opened: Path, show: bool = True) -> None:
    """An .xlsx file is a zip archive whose parts openpyxl reads whole stay small."""
    if not zipfile.is_zipfile(opened):
        raise CycleError(
            path,
            None,
            "not an .xlsx workbook (it is not a zip archive; if it is a CSV file, name it .csv)",
        )
    try:
        with zipfile.ZipFile(opened) as z:
            for info in z.infolist():
                if not info.filename.startswith("xl/worksheets/") and (
                    info.file_size > MAX_XLSX_PART_BYTES
                ):
                    part = quoted(info.filename) if show else f"(its name {_OUTSIDE})"
                    raise CycleError(
                        path,
                        None,
                        f"the workbook part {part} unpacks to "
                        f"{info.file_size:,} bytes, more than the {MAX_XLSX_PART_BYTES:,} "
                        "allowed for a part other than a sheet",
                    )
    except (zipfile.BadZipFile, OSError) as exc:
        raise CycleError(path, None, f"not a readable .xlsx workbook ({exc})") from None


def _xlsx_rows(path: Path, opened: Path, sheet: str | None, show: bool):
    """Yield (row number, cells) of a sheet's header and non-blank rows, streaming."""
    import openpyxl  # imported here: only .xlsx cycles need it

    _check_xlsx_archive(path, opened, show)
    try:
        wb = openpyxl.load_workbook(opened, read_only=True, data_only=True)
    except Exception as exc:  # openpyxl raises many kinds for a bad file
        raise CycleError(path, None, f"not a readable .xlsx workbook ({excerpt(exc)})") from None
    try:
        n = len(wb.sheetnames)
        if show:
            sheets = f"{n} sheets: " + ", ".join(map(quoted, wb.sheetnames))
        else:
            sheets = f"{n} sheets (their names are {_OUTSIDE})"
        if sheet is None:
            if n > 1:
                raise CycleError(
                    path, "sheet", f"the workbook has {sheets}; name the one to read with sheet:"
                )
            ws = wb.worksheets[0]
        elif sheet in wb.sheetnames:
            ws = wb[sheet]
        else:
            raise CycleError(path, "sheet", f"no sheet {sheet!r}; the workbook has {sheets}")
        it = ws.iter_rows(values_only=True)
        try:
            yield None, list(next(it))
        except StopIteration:
            raise CycleError(path, None, "the sheet is empty") from None
        for k, row in enumerate(it, start=2):
            if not all(_blank(c) for c in row):
                yield k, row
    finally:
        wb.close()


CACHE_SAMPLES = 4_000_000
"""Samples the cycle-file cache keeps at most (about 100 MB): a batch of scenarios that
name the same file reads it once."""
CACHE_FILE_BYTES = 64 * 2**20
"""Files larger than this are not cached (hashing them would cost a read of their own)."""
_CACHE: OrderedDict[tuple, Cycle] = OrderedDict()


def _cache_key(path: Path, args: tuple, meta: dict) -> tuple | None:
    """What a cycle read from a file depends on: the arguments and the file's content.

    The content is identified by a BLAKE2 digest (a fraction of parsing's cost), so
    a file edited between two scenarios of a batch is read again however quickly it
    was edited. None: not cacheable (not a regular file, or unhashable arguments).
    """
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode) or st.st_size > CACHE_FILE_BYTES:
            return None  # the reader refuses it, or reads it once: no digest of a huge file
        digest = hashlib.blake2b()
        with open(path, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                digest.update(chunk)
        key = (str(path), st.st_size, digest.hexdigest(), args, tuple(sorted(meta.items())))
        hash(key)
    except (OSError, TypeError):
        return None
    return key


def clear_cycle_cache() -> None:
    """Forget every cycle read from a file (the next read goes to the file again)."""
    _CACHE.clear()


def read_cycle_file(
    path: str | Path,
    name: str | None = None,
    phases: Sequence[Phase] = (),
    sheet: str | None = None,
    breakpoints: bool = False,
    step_s: float = 1.0,
    ignore_columns: Sequence[str] = (),
    max_samples: int = DEFAULT_MAX_SAMPLES,
    show_content: bool = True,
    **meta,
) -> Cycle:
    """Read a user cycle from a CSV file or an .xlsx sheet (see :func:`_read_cycle_file`).

    A file read before with the same arguments, and unchanged since, is not read
    again: the :class:`Cycle` is immutable, so scenarios may share it. Errors are
    never cached.
    """
    args = (name, tuple(phases), sheet, breakpoints, step_s, tuple(ignore_columns))
    args += (max_samples, show_content)
    key = _cache_key(Path(path), args, meta)
    if key is not None and key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    cycle = _read_cycle_file(
        path, name, phases, sheet, breakpoints, step_s, ignore_columns, max_samples,
        show_content, **meta,
    )  # fmt: skip
    if key is not None and cycle.samples <= CACHE_SAMPLES:
        _CACHE[key] = cycle
        while sum(c.samples for c in _CACHE.values()) > CACHE_SAMPLES:
            _CACHE.popitem(last=False)
    return cycle


def _read_cycle_file(
    path: str | Path,
    name: str | None = None,
    phases: Sequence[Phase] = (),
    sheet: str | None = None,
    breakpoints: bool = False,
    step_s: float = 1.0,
    ignore_columns: Sequence[str] = (),
    max_samples: int = DEFAULT_MAX_SAMPLES,
    show_content: bool = True,
    **meta,
) -> Cycle:
    """Read a user cycle from a CSV file or an .xlsx sheet.

    The header names ``time_s``, one speed column with its unit
    (``speed_kmh``, ``speed_m_s`` or ``speed_mph``) and optionally the grade as
    ``grade`` (fraction), ``grade_pct`` or ``elevation_m`` (see
    :func:`grade_from_elevation`). Any other column is refused unless listed in
    ``ignore_columns``. Time steps need not be uniform. With
    ``breakpoints=True`` the rows are a modal cycle's breakpoints, resampled
    every ``step_s`` seconds. At most ``max_samples`` rows (and samples after
    resampling) are read, and the file may be at most :func:`max_file_bytes`.
    With ``show_content=False`` (a file outside the scenario's folder) no
    error quotes the file's text.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".xlsm", ".xltm"):
        raise CycleError(
            path, None, "macro-enabled workbooks are not read; save the sheet as .xlsx or .csv"
        )
    if suffix == ".xls":
        raise CycleError(
            path, None, "the old Excel format .xls is not read; save the workbook as .xlsx"
        )
    if suffix not in (".csv", ".xlsx"):
        raise CycleError(path, None, f"unknown cycle file type {suffix!r}; use .csv or .xlsx")
    if not 2 <= max_samples <= MAX_SAMPLES_CEILING:
        raise CycleError(
            path, "max_samples", f"must be from 2 to {MAX_SAMPLES_CEILING:,}, got {max_samples!r}"
        )
    opened = check_regular_file(path, CycleError)
    size, limit = opened.stat().st_size, max_file_bytes(suffix, max_samples)
    if size > limit:
        raise CycleError(
            path,
            None,
            f"the file has {size:,} bytes, more than the {limit:,} a {suffix} cycle of at most "
            f"{max_samples:,} samples may have; a scenario may raise the limit with max_samples:",
        )
    if suffix == ".csv":
        rows = _csv_rows(path, opened)
    else:
        rows = _xlsx_rows(path, opened, sheet, show_content)
    with contextlib.closing(rows):
        delimiter, header = next(rows)
        cols = _columns(header, path, list(ignore_columns), show_content)
        fast = _fast_csv(opened, delimiter, cols, max_samples) if suffix == ".csv" else None
        if fast is not None:
            data, rownums = fast
        else:
            data, rownums = _parse_rows(
                rows, cols, path, max_samples, delimiter not in (",", None), show_content
            )
    if rownums.size < 2:
        raise CycleError(path, None, f"a cycle needs at least 2 rows of data, found {rownums.size}")
    unit = SPEED_COLUMNS[cols.speed]
    time_s = data[TIME_COLUMN]
    speed_kmh = SPEED_UNITS_TO_KMH[unit](data[cols.speed])
    _check_trace(time_s, speed_kmh, path, rows=rownums)
    grade = None
    if cols.grade == ELEVATION_COLUMN:
        grade = grade_from_elevation(time_s, speed_kmh, data[ELEVATION_COLUMN], path, rownums)
    elif cols.grade is not None:
        grade = data[cols.grade] * GRADE_COLUMNS[cols.grade]
        _check_grade(grade, rownums, path, cols.grade)
    meta.setdefault("speed_unit", unit)
    meta.setdefault("input_files", (path,))
    meta.setdefault("grade_column", cols.grade)
    name = name or path.stem
    if breakpoints:
        if grade is not None and np.any(grade != 0):
            raise CycleError(path, None, "a breakpoint cycle cannot carry a grade column")
        return cycle_from_breakpoints(
            name,
            time_s,
            speed_kmh,
            step_s=step_s,
            phases=phases,
            path=path,
            max_samples=max_samples,
            **meta,
        )
    return make_cycle(name, time_s, speed_kmh, grade, phases=phases, path=path, **meta)


# --------------------------------------------------------------------------
# The built-in library
# --------------------------------------------------------------------------


def cycles_dir() -> Path:
    """The folder of built-in cycles (the top-level ``cycles/`` of the project)."""
    return resources.data_dir("cycles")


@lru_cache(maxsize=1)
def _catalog() -> dict[str, dict]:
    out = {}
    for sidecar in sorted(cycles_dir().glob("*.yaml")):
        meta = load_yaml_file(sidecar)
        if not isinstance(meta, dict) or meta.get("name") != sidecar.stem:
            raise InputFileError(sidecar, "name", "must equal the file's stem")
        meta["_sidecar"] = sidecar
        out[sidecar.stem] = meta
    return out


def builtin_names() -> list[str]:
    """Canonical names of the built-in cycles."""
    return sorted(_catalog())


def aliases() -> dict[str, str]:
    """Alias -> canonical name, for the names users type (``wltc``, ``la4``, ...)."""
    return {a: name for name, meta in _catalog().items() for a in meta.get("aliases") or []}


def canonical_name(name: str) -> str | None:
    """The canonical built-in name for a name or alias (case-insensitive), else None."""
    key = name.strip().lower()
    if key in _catalog():
        return key
    return aliases().get(key)


@cache
def load_builtin(name: str) -> Cycle:
    """A built-in cycle by canonical name or alias."""
    canon = canonical_name(name)
    if canon is None:
        raise CycleError(
            None,
            None,
            f"unknown cycle {name!r}; built-in cycles are {', '.join(builtin_names())} "
            f"(aliases: {', '.join(sorted(aliases()))})",
        )
    meta = _catalog()[canon]
    sidecar: Path = meta["_sidecar"]
    phases = [
        Phase(str(p["name"]), float(p["start_s"]), float(p["end_s"]))
        for p in meta.get("phases") or []
    ]
    info = dict(
        title=meta.get("title", canon),
        regulation=meta.get("regulation", ""),
        source=meta.get("source", ""),
        builtin=True,
        published_distance_km=meta.get("published_distance_km"),
    )
    if "data" in meta:
        return read_cycle_file(sidecar.parent / meta["data"], name=canon, phases=phases, **info)
    if "breakpoints" in meta:
        return read_cycle_file(
            sidecar.parent / meta["breakpoints"],
            name=canon,
            phases=phases,
            breakpoints=True,
            **info,
        )
    if "compose" in meta:
        info["speed_unit"] = meta.get("speed_unit", "kmh")
        return _compose(canon, meta["compose"], phases, sidecar, info)
    raise InputFileError(sidecar, None, "needs one of 'data', 'breakpoints' or 'compose'")


def _compose(name, parts, phases, sidecar, info) -> Cycle:
    """Concatenate cycles (each optionally cut at ``until_s``), end to start."""
    times, speeds, grades, files = [], [], [], []
    offset = 0.0
    for k, part in enumerate(parts):
        c = load_builtin(part["cycle"])
        keep = c.time_s <= float(part.get("until_s", c.time_s[-1])) + 1e-9
        t, v, p = c.time_s[keep] - c.time_s[0] + offset, c.speed_kmh[keep], c.grade[keep]
        if k:  # the first sample of a part is the last of the one before
            if not math.isclose(v[0], speeds[-1][-1]):
                raise InputFileError(sidecar, f"compose[{k}]", "parts must join at equal speeds")
            t, v, p = t[1:], v[1:], p[1:]
        times.append(t)
        speeds.append(v)
        grades.append(p)
        files.extend(c.input_files)
        offset = float(t[-1])
    return make_cycle(
        name,
        np.concatenate(times),
        np.concatenate(speeds),
        np.concatenate(grades),
        phases=phases,
        path=sidecar,
        input_files=tuple(dict.fromkeys(files)),
        **info,
    )
