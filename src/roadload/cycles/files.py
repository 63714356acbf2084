"""Reading a user cycle from a CSV file or an .xlsx sheet: :func:`read_cycle_file`.

The file's type and size are checked before it is read, its table is read by
:mod:`roadload.cycles.tables`, the grade comes from a grade column or from
elevations (:func:`grade_from_elevation`), and the trace is checked as every
cycle's is (:func:`~roadload.cycles.trace.make_cycle`). A file read before and
unchanged since is not read again (the cache of :func:`read_cycle_file`).
"""

from __future__ import annotations

import hashlib
import os
import stat
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CycleError
from ..inputs import check_regular_file, spreadsheet_not_read
from ..units import SPEED_UNITS_TO_KMH, speed_m_s_from_kmh
from .header import ELEVATION_COLUMN, GRADE_COLUMNS, SPEED_COLUMNS, TIME_COLUMN, header_columns
from .tables import Table, read_table
from .trace import (
    DEFAULT_MAX_SAMPLES,
    MAX_GRADE,
    MAX_SAMPLES_CEILING,
    Cycle,
    Phase,
    check_trace,
    cycle_from_breakpoints,
    make_cycle,
)

ELEVATION_STANDSTILL_TOLERANCE_M = 0.1
"""Largest elevation change [m] over an interval at standstill that is dropped rather than
refused: a step of the 0.1 m to which elevations are commonly given (barometric drift at a
traffic light is of that order); its grade work, m g 0.1 m, is 1.5 kJ for a 1500 kg car."""
CSV_BYTES_PER_SAMPLE = 100
"""Size allowed to a .csv cycle per allowed sample: 200 MB at the default sample limit."""
XLSX_BYTES_PER_SAMPLE = 25
"""Compressed size allowed to an .xlsx cycle per allowed sample: 50 MB at the default."""
MIN_FILE_LIMIT_BYTES = 1_000_000
"""The size limit of a cycle file is never below this (an empty .xlsx has some 5 kB)."""


def max_file_bytes(suffix: str, max_samples: int = DEFAULT_MAX_SAMPLES) -> int:
    """Largest cycle file read for ``max_samples`` [bytes]: checked before reading."""
    per = XLSX_BYTES_PER_SAMPLE if suffix.lower() == ".xlsx" else CSV_BYTES_PER_SAMPLE
    return max(per * max_samples, MIN_FILE_LIMIT_BYTES)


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


CACHE_SAMPLES = 4_000_000
"""Samples the cycle-file cache keeps at most (about 100 MB): a batch of scenarios that
name the same file reads it once."""
CACHE_FILE_BYTES = 64 * 2**20
"""Files larger than this are not cached (hashing them would cost a read of their own)."""
_CACHE: OrderedDict[tuple, Cycle] = OrderedDict()


@dataclass(frozen=True)
class _Request:
    """The arguments of :func:`read_cycle_file` but ``meta``: what the reader and the cache take."""

    path: Path
    name: str | None
    phases: tuple[Phase, ...]
    sheet: str | None
    breakpoints: bool
    step_s: float
    ignore_columns: tuple[str, ...]
    max_samples: int
    show_content: bool


def _cache_key(request: _Request, meta: dict) -> tuple | None:
    """What a cycle read from a file depends on: the arguments and the file's content.

    The content is identified by a BLAKE2 digest (a fraction of parsing's cost), so
    a file edited between two scenarios of a batch is read again however quickly it
    was edited. None: not cacheable (not a regular file, or unhashable arguments).
    """
    path = request.path
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode) or st.st_size > CACHE_FILE_BYTES:
            return None  # the reader refuses it, or reads it once: no digest of a huge file
        digest = hashlib.blake2b()
        with open(path, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                digest.update(chunk)
        key = (str(path), st.st_size, digest.hexdigest(), request, tuple(sorted(meta.items())))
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

    A file read before with the same arguments, and unchanged since, is not read
    again: the :class:`Cycle` is immutable, so scenarios may share it. Errors are
    never cached.
    """
    request = _Request(
        path=Path(path),
        name=name,
        phases=tuple(phases),
        sheet=sheet,
        breakpoints=breakpoints,
        step_s=step_s,
        ignore_columns=tuple(ignore_columns),
        max_samples=max_samples,
        show_content=show_content,
    )
    key = _cache_key(request, meta)
    if key is not None and key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    cycle = _read_cycle_file(request, **meta)
    if key is not None and cycle.samples <= CACHE_SAMPLES:
        _CACHE[key] = cycle
        while sum(c.samples for c in _CACHE.values()) > CACHE_SAMPLES:
            _CACHE.popitem(last=False)
    return cycle


def _check_file(path: Path, max_samples: int) -> Path:
    """The file to read, once its type, ``max_samples`` and its size are found right."""
    suffix = path.suffix.lower()
    refused = spreadsheet_not_read(path, "save the sheet as .xlsx or .csv")
    if refused:
        raise CycleError(path, None, refused)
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
    return opened


def _read_cycle_file(request: _Request, **meta) -> Cycle:
    """The cycle of ``request``'s file, read as :func:`read_cycle_file` says (not cached)."""
    path, max_samples = request.path, request.max_samples
    opened = _check_file(path, max_samples)
    table = read_table(
        path, opened, request.sheet, request.ignore_columns, max_samples, request.show_content
    )
    meta.setdefault("input_files", (path,))
    return cycle_from_table(table, request.name or path.stem, path, request, **meta)


def cycle_from_table(table: Table, name: str, path: Path, request: _Request, **meta) -> Cycle:
    """The cycle of a file's (or a DataFrame's) used columns: speed to km/h, the grade
    from its column or the elevations, breakpoints resampled; ``path`` names it in errors."""
    cols, data, rownums = table.columns, table.data, table.rownums
    max_samples = request.max_samples
    if rownums.size < 2:
        raise CycleError(path, None, f"a cycle needs at least 2 rows of data, found {rownums.size}")
    unit = SPEED_COLUMNS[cols.speed]
    time_s = data[TIME_COLUMN]
    speed_kmh = SPEED_UNITS_TO_KMH[unit](data[cols.speed])
    check_trace(time_s, speed_kmh, path, rows=rownums)
    grade = None
    if cols.grade == ELEVATION_COLUMN:
        grade = grade_from_elevation(time_s, speed_kmh, data[ELEVATION_COLUMN], path, rownums)
    elif cols.grade is not None:
        grade = data[cols.grade] * GRADE_COLUMNS[cols.grade]
        _check_grade(grade, rownums, path, cols.grade)
    meta.setdefault("speed_unit", unit)
    meta.setdefault("grade_column", cols.grade)
    if request.breakpoints:
        if grade is not None and np.any(grade != 0):
            raise CycleError(path, None, "a breakpoint cycle cannot carry a grade column")
        return cycle_from_breakpoints(
            name,
            time_s,
            speed_kmh,
            step_s=request.step_s,
            phases=request.phases,
            path=path,
            max_samples=max_samples,
            **meta,
        )
    return make_cycle(name, time_s, speed_kmh, grade, phases=request.phases, path=path, **meta)


def cycle_from_frame(
    frame,
    name: str,
    phases: Sequence[Phase] = (),
    ignore_columns: Sequence[str] = (),
    max_samples: int = DEFAULT_MAX_SAMPLES,
    **meta,
) -> Cycle:
    """A cycle from a pandas DataFrame (or a mapping of columns) in a notebook, no file.

    The columns are a cycle file's (``time_s``; one of ``speed_kmh``, ``speed_m_s``,
    ``speed_mph``; optionally ``grade``, ``grade_pct`` or ``elevation_m``), checked as
    a file's are: every column used, listed in ``ignore_columns``, or refused; rows
    are numbered from 1 in messages, which name the cycle ``<frame NAME>``.
    """
    path = Path(f"<frame {name}>")
    given = dict(frame)
    columns = {str(k): v for k, v in given.items()}
    if len(columns) != len(given):
        raise CycleError(path, None, "two columns have the same name once written as text")
    header = list(columns)
    cols = header_columns(header, path, list(ignore_columns), True)
    data = {}
    for n in cols.index:
        raw = np.asarray(columns[n])
        if raw.dtype.kind == "b":
            raise CycleError(path, n, "holds true/false values, not numbers")
        try:
            values = raw.astype(float)
        except (TypeError, ValueError) as exc:
            raise CycleError(path, n, f"must hold numbers ({exc})") from None
        bad = np.flatnonzero(~np.isfinite(values)) if values.ndim == 1 else []
        if len(bad):
            raise CycleError(
                path, n, f"row {bad[0] + 1}: {float(values[bad[0]])!r} is not a finite number"
            )
        if values.ndim != 1:
            raise CycleError(path, n, "must be one column of numbers")
        if values.size > max_samples:
            raise CycleError(path, n, f"has {values.size:,} rows, more than {max_samples:,}")
        data[n] = values
    lengths = {n: v.size for n, v in data.items()}
    if len(set(lengths.values())) > 1:
        shown = ", ".join(f"{n} {k}" for n, k in lengths.items())
        raise CycleError(path, None, f"the columns must be of one length, they have {shown}")
    size = next(iter(data.values())).size
    table = Table(cols, data, np.arange(1, size + 1))
    request = _Request(
        path, name, tuple(phases), None, False, 1.0, tuple(ignore_columns), max_samples, True
    )
    meta.setdefault("title", f"User cycle {name} (given in Python)")
    return cycle_from_table(table, name, path, request, **meta)
