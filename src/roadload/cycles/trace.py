"""A drive cycle's trace and its checks: :class:`Cycle`, :class:`Phase`, :class:`CycleFacts`.

Every way of making a cycle (arrays, breakpoints, a file, the built-in library)
ends in :func:`make_cycle`, which applies the limits below.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import CycleError
from ..units import speed_m_s_from_kmh

MAX_GRADE = 0.5
"""Steepest grade a cycle may give [-]; anything steeper is surely a unit mistake."""
MAX_SPEED_KMH = 500.0
"""Fastest speed a cycle may give [km/h], in any unit after conversion; land-speed records
aside, anything faster is a unit or column mistake (and 1e200 would overflow the plots)."""
MAX_TIME_S = 1.0e7
"""Largest time a cycle may give, either sign [s] (about 115 days)."""
MIN_STEP_S = 1.0e-3
"""Shortest resampling step of a breakpoint cycle [s] (1 kHz is finer than any logger's trace)."""
DEFAULT_MAX_SAMPLES = 2_000_000
"""Most samples a cycle may have (rows of a trace file, or samples after resampling
breakpoints) unless the scenario's cycle entry raises it with ``max_samples:``. Two million
samples is 23 days at 1 Hz or 5.5 hours at 100 Hz."""
MAX_SAMPLES_CEILING = 20_000_000
"""Most samples ``max_samples:`` may allow (the engine keeps some 30 columns per sample)."""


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


def check_trace(time_s, speed_kmh, path, rows: Sequence[int] | None = None, what="row"):
    """At least two samples; finite time within MAX_TIME_S, strictly increasing;
    speed from 0 to MAX_SPEED_KMH.

    An error names the sample as ``{what} {n}``: ``rows[i]`` if given (a file's line
    numbers), else the sample's position counted from 1.
    """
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
    check_trace(t, v, path)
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
    check_trace(t, v, path, what="breakpoint")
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
