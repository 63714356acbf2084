"""Drive cycles: the built-in library, user cycle files and modal cycles.

A :class:`Cycle` is a speed trace (time [s], speed [km/h], grade [-]) with its
phases and metadata. Built-in cycles live in the top-level ``cycles/`` folder
as a CSV trace (or breakpoints, or a composition of other cycles) plus a YAML
sidecar of metadata; user cycles are CSV files or .xlsx sheets whose speed
column names its unit (``speed_kmh``, ``speed_m_s``, ``speed_mph``).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cache, lru_cache
from pathlib import Path

import numpy as np

from . import resources
from .errors import CycleError, InputFileError
from .inputs import check_regular_file
from .units import SPEED_UNITS_TO_KMH
from .yamlio import load_yaml_file

TIME_COLUMN = "time_s"
SPEED_COLUMNS = {f"speed_{unit}": unit for unit in SPEED_UNITS_TO_KMH}
GRADE_COLUMNS = {"grade": 1.0, "grade_pct": 0.01}
"""Grade columns a cycle file may have, with the factor to a fraction."""
MAX_GRADE = 0.5
"""Steepest grade a cycle may give [-]; anything steeper is surely a unit mistake."""
MAX_SAMPLES = 10_000_000
"""Most samples a breakpoint cycle may resample to."""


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
    v = np.asarray(speed_kmh, dtype=float) / 3.6
    dt = np.diff(t)
    accel = np.diff(v) / dt
    dist_m = float(np.sum((v[1:] + v[:-1]) / 2.0 * dt))
    p = np.asarray(grade, dtype=float)
    return CycleFacts(
        samples=int(t.size),
        duration_s=float(t[-1] - t[0]),
        distance_km=dist_m / 1000.0,
        top_speed_kmh=float(np.max(speed_kmh)),
        max_accel_m_s2=max(float(np.max(accel)), 0.0) if accel.size else 0.0,
        max_decel_m_s2=max(float(-np.min(accel)), 0.0) if accel.size else 0.0,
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
    """Time strictly increasing, speed >= 0, at least two samples."""
    if time_s.size < 2:
        raise CycleError(path, None, f"a cycle needs at least 2 rows, found {time_s.size}")

    def loc(i):
        return f"{what} {rows[i] if rows is not None else i + 1}"

    bad = np.flatnonzero(np.diff(time_s) <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise CycleError(
            path,
            loc(i),
            f"time must increase strictly: {time_s[i]:g} s follows {time_s[i - 1]:g} s",
        )
    neg = np.flatnonzero(speed_kmh < 0)
    if neg.size:
        i = int(neg[0])
        raise CycleError(path, loc(i), f"speed must not be negative, got {speed_kmh[i]:g}")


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
    t = np.asarray(list(time_s) if not isinstance(time_s, np.ndarray) else time_s, dtype=float)
    v = np.asarray(
        list(speed_kmh) if not isinstance(speed_kmh, np.ndarray) else speed_kmh, dtype=float
    )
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
    **meta,
) -> Cycle:
    """A modal cycle: speed linear between breakpoints, resampled every ``step_s`` [s].

    This is how the NEDC is defined (UNECE R83's table of operations) and how a
    user defines any modal cycle.
    """
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(speed_kmh, dtype=float)
    _check_trace(t, v, path, what="breakpoint")
    if not step_s > 0:
        raise CycleError(path, "step_s", f"must be > 0, got {step_s!r}")
    if (t[-1] - t[0]) / step_s > MAX_SAMPLES:
        raise CycleError(
            path,
            None,
            f"{t[-1] - t[0]:g} s in steps of {step_s:g} s is more than {MAX_SAMPLES:,} samples",
        )
    n = int(math.floor((t[-1] - t[0]) / step_s + 1e-9))
    grid = t[0] + step_s * np.arange(n + 1)
    if not math.isclose(grid[-1], t[-1]):
        grid = np.append(grid, t[-1])
    return make_cycle(name, grid, np.interp(grid, t, v), phases=phases, path=path, **meta)


# --------------------------------------------------------------------------
# Reading cycle files
# --------------------------------------------------------------------------


def _parse_table(header: list, rows: list[tuple[int, list]], path: Path):
    """Validate a header and data rows from a CSV or sheet; return arrays."""
    names = [("" if h is None else str(h)).strip() for h in header]
    twice = sorted({n for n in names if n and names.count(n) > 1})
    if twice:
        raise CycleError(path, "row 1", f"column {twice[0]!r} appears more than once")
    if TIME_COLUMN not in names:
        raise CycleError(
            path, "row 1", f"no '{TIME_COLUMN}' column in the header (found: {', '.join(names)})"
        )
    speed_cols = [n for n in names if n.startswith("speed")]
    unknown = [n for n in speed_cols if n not in SPEED_COLUMNS]
    if unknown:
        raise CycleError(
            path,
            "row 1",
            f"unknown speed unit in column '{unknown[0]}'; the speed column must be one of "
            + ", ".join(SPEED_COLUMNS),
        )
    if len(speed_cols) != 1:
        raise CycleError(
            path,
            "row 1",
            "exactly one speed column is needed (one of " + ", ".join(SPEED_COLUMNS) + f"), "
            f"found {len(speed_cols)}",
        )
    grade_cols = [n for n in names if n in GRADE_COLUMNS]
    if len(grade_cols) > 1:
        raise CycleError(path, "row 1", "give the grade once: 'grade' (fraction) or 'grade_pct'")
    wanted = [TIME_COLUMN, speed_cols[0], *grade_cols]
    idx = {n: names.index(n) for n in wanted}
    data = {n: np.empty(len(rows)) for n in wanted}
    for k, (rownum, cells) in enumerate(rows):
        for n in wanted:
            j = idx[n]
            cell = cells[j] if j < len(cells) else None
            if cell is None or (isinstance(cell, str) and not cell.strip()):
                raise CycleError(path, f"row {rownum}", f"missing value in column '{n}'")
            try:
                data[n][k] = parse_number(cell)
            except (TypeError, ValueError):
                raise CycleError(
                    path, f"row {rownum}", f"column '{n}': {cell!r} is not a finite number"
                ) from None
    rownums = [r for r, _ in rows]
    if len(rows) < 2:
        raise CycleError(path, None, f"a cycle needs at least 2 rows of data, found {len(rows)}")
    unit = SPEED_COLUMNS[speed_cols[0]]
    speed_kmh = SPEED_UNITS_TO_KMH[unit](data[speed_cols[0]])
    _check_trace(data[TIME_COLUMN], speed_kmh, path, rows=rownums)
    grade = data[grade_cols[0]] * GRADE_COLUMNS[grade_cols[0]] if grade_cols else None
    if grade is not None:
        steep = np.flatnonzero(np.abs(grade) > MAX_GRADE)
        if steep.size:
            k = int(steep[0])
            raise CycleError(
                path,
                f"row {rownums[k]}",
                f"grade {grade[k]:g} ({grade[k] * 100:g} %) is steeper than {MAX_GRADE:g} "
                f"({MAX_GRADE * 100:g} %): is a percentage in the 'grade' column (a fraction)? "
                "The method's small-angle form holds up to about 15 %",
            )
    return data[TIME_COLUMN], speed_kmh, grade, unit


def parse_number(cell) -> float:
    """A cell as a finite number; ValueError for text, booleans, '1_0' and inf/nan."""
    if isinstance(cell, bool) or (isinstance(cell, str) and "_" in cell):
        raise ValueError(cell)
    value = float(cell)
    if not math.isfinite(value):
        raise ValueError(cell)
    return value


def read_csv_rows(path: Path):
    """A CSV file's header and its non-blank rows as (line number, cells)."""
    opened = check_regular_file(path, CycleError)  # before open: a FIFO would block
    try:
        with opened.open(newline="", encoding="utf-8-sig") as fh:
            reader = csv.reader(fh)
            try:
                header = next(reader)
            except StopIteration:
                raise CycleError(path, None, "the file is empty") from None
            rows = [(reader.line_num, row) for row in reader if any(c.strip() for c in row)]
    except FileNotFoundError:
        raise CycleError(path, None, "file not found") from None
    except UnicodeDecodeError as exc:
        raise CycleError(path, None, f"not UTF-8 text ({exc.reason})") from None
    except OSError as exc:
        raise CycleError(path, None, f"cannot be read ({exc.strerror})") from None
    return header, rows


def _read_xlsx_rows(path: Path, sheet: str | None):
    import openpyxl  # imported here: only .xlsx cycles need it

    opened = check_regular_file(path, CycleError)
    try:
        wb = openpyxl.load_workbook(opened, read_only=True, data_only=True)
    except FileNotFoundError:
        raise CycleError(path, None, "file not found") from None
    except Exception as exc:  # openpyxl raises many kinds for a bad file
        raise CycleError(path, None, f"not a readable .xlsx workbook ({exc})") from None
    try:
        if sheet is None:
            ws = wb.worksheets[0]
        elif sheet in wb.sheetnames:
            ws = wb[sheet]
        else:
            raise CycleError(
                path, "sheet", f"no sheet {sheet!r}; the workbook has {', '.join(wb.sheetnames)}"
            )
        it = ws.iter_rows(values_only=True)
        try:
            header = list(next(it))
        except StopIteration:
            raise CycleError(path, None, "the sheet is empty") from None
        rows = []
        for k, row in enumerate(it, start=2):
            cells = list(row)
            if all(c is None or (isinstance(c, str) and not c.strip()) for c in cells):
                continue
            rows.append((k, cells))
    finally:
        wb.close()
    return header, rows


def read_cycle_file(
    path: str | Path,
    name: str | None = None,
    phases: Sequence[Phase] = (),
    sheet: str | None = None,
    breakpoints: bool = False,
    step_s: float = 1.0,
    **meta,
) -> Cycle:
    """Read a user cycle from a CSV file or an .xlsx sheet.

    The header names ``time_s``, one speed column with its unit
    (``speed_kmh``, ``speed_m_s`` or ``speed_mph``) and optionally ``grade``
    (fraction) or ``grade_pct``. Time steps need not be uniform. With
    ``breakpoints=True`` the rows are a modal cycle's breakpoints, resampled
    every ``step_s`` seconds.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        header, rows = read_csv_rows(path)
    elif suffix in (".xlsx", ".xlsm"):
        header, rows = _read_xlsx_rows(path, sheet)
    else:
        raise CycleError(path, None, f"unknown cycle file type {suffix!r}; use .csv or .xlsx")
    time_s, speed_kmh, grade, unit = _parse_table(header, rows, path)
    grade_col = next((n for n in map(str, header) if n.strip() in GRADE_COLUMNS), None)
    meta.setdefault("speed_unit", unit)
    meta.setdefault("input_files", (path,))
    meta.setdefault("grade_column", grade_col)
    name = name or path.stem
    if breakpoints:
        if grade is not None and np.any(grade != 0):
            raise CycleError(path, None, "a breakpoint cycle cannot carry a grade column")
        return cycle_from_breakpoints(
            name, time_s, speed_kmh, step_s=step_s, phases=phases, path=path, **meta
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
