"""The files of a batch: what became of each (:class:`Outcome`), which runs when (:class:`Plan`),
and the steps every way of running a batch shares (admitting a file, reporting its failure,
marking it written). Nothing here prints."""

from __future__ import annotations

import os
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from .errors import RoadloadError
from .formats import FORMATS
from .naming import output_key
from .report import preflight
from .scenario import Scenario
from .workbooks import is_workbook_path, peek_id, read_scenario
from .yamlio import load_yaml_file

StageCallback = Callable[[int, str], None]
"""Called with (the scenario's index in the batch, the stage it starts)."""


@dataclass(frozen=True)
class BatchOptions:
    out: Path = Path("reports")
    formats: tuple[str, ...] = FORMATS
    check: bool = False
    """Validate and describe only; write nothing."""
    strict: bool = False
    """Warnings are errors."""
    debug: bool = False
    """Internal errors carry their traceback."""


@dataclass
class Outcome:
    """What became of one scenario file: its lines to print and its status."""

    index: int
    path: Path
    ok: bool = False
    """Written (with ``check``: valid)."""
    failed_studies: int = 0
    scenario_id: str | None = None
    """The scenario's id once the file was read and validated."""
    interrupted: bool = False
    lines: list[tuple[str, str]] = field(default_factory=list)
    """(stream, text): ``"err"`` lines are errors and warnings, ``"out"`` the --check facts."""
    done: str = ""
    """What was written (scenario, runs, folder), when something was."""
    facts: list[str] = field(default_factory=list)
    """One line per cycle: what was read (duration, distance, top speed, extremes)."""
    files: int = 0
    """Files in the scenario's folder after the run (roadload's own hidden ones aside)."""
    seconds: float = 0.0
    """Its time: in a serial run from reading to written; built by tasks, the sum of its
    formats' build times (not the time it waited for a worker)."""


def usable_cores() -> int:
    """The cores this process may run on (its affinity mask, where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def format_facts(name: str, facts) -> str:
    """One line of a cycle's facts, as ``--check`` prints them."""
    return (
        f"  {name:22s} {facts.samples:8d} samples {facts.duration_s:8.0f} s "
        f"{facts.distance_km:9.3f} km  top {facts.top_speed_kmh:6.1f} km/h  "
        f"accel +{facts.max_accel_m_s2:.2f}/-{facts.max_decel_m_s2:.2f} m/s2  "
        f"grade {facts.grade_min * 100:.1f} to {facts.grade_max * 100:.1f} %"
    )


def error_lines(path: Path | str, exc: Exception, debug: bool) -> list[tuple[str, str]]:
    """The lines a scenario's failure prints: a RoadloadError as it is, anything else as a
    bug (with its traceback under ``debug``; call it in the ``except`` block)."""
    if isinstance(exc, RoadloadError):
        return [("err", f"error: {exc}")]
    lines = [
        (
            "err",
            f"error: {path}: internal error {type(exc).__name__}: {exc} (a bug in roadload: "
            "please report it with the scenario"
            + ("" if debug else "; --debug prints the traceback")
            + ")",
        )
    ]
    if debug:
        lines.append(("err", traceback.format_exc().rstrip()))
    return lines


def admit(outcome: Outcome, options: BatchOptions) -> Scenario | None:
    """Load and validate the outcome's file, note its warnings and check its folder (cheap,
    before any work); the scenario, or None when ``--strict`` refuses it. Raises a
    :class:`RoadloadError` for bad input."""
    path = outcome.path
    scenario = read_scenario(path)
    outcome.scenario_id = scenario.id
    outcome.facts = [format_facts(name, f) for name, f in scenario.cycle_facts.items()]
    warnings = scenario.warnings
    for w in warnings:
        outcome.lines.append(("err", f"{'error' if options.strict else 'warning'}: {w}"))
    if options.strict and warnings:
        outcome.lines.append(
            ("err", f"error: {path}: {len(warnings)} warning(s) and --strict; not written")
        )
        return None
    preflight(scenario, options.out, options.formats)
    if options.check:
        n = len(scenario.studies)
        outcome.lines.append(
            (
                "out",
                f"{scenario.id} ({path}): {len(scenario.vehicles)} vehicle(s) x "
                f"{len(scenario.cycles)} cycle(s), {n} valid stud{'y' if n == 1 else 'ies'}, "
                f"{len(warnings)} warning(s)",
            )
        )
        outcome.lines += [("out", line) for line in outcome.facts]
    return scenario


def written(
    outcome: Outcome, scenario: Scenario, runs: int, folder: Path, failures: Sequence[str]
) -> None:
    """Mark the outcome written: what went where, and the studies that failed."""
    outcome.files = sum(1 for p in folder.rglob("*") if p.is_file() and not p.name.startswith("."))
    outcome.done = (
        f"{scenario.id}: {len(scenario.vehicles)} vehicle(s) x {len(scenario.cycles)} "
        f"cycle(s) = {runs} run(s) -> {folder}"
    )
    checked(outcome, failures)


def checked(outcome: Outcome, failures: Sequence[str]) -> None:
    """Mark the outcome done (written, or with ``--check`` valid), with its failed studies."""
    outcome.lines += [("err", f"error: {failure}") for failure in failures]
    outcome.failed_studies = len(failures)
    outcome.ok = True


# --------------------------------------------------------------------------
# The batch's order
# --------------------------------------------------------------------------


def peek(path: Path) -> tuple[str | None, float]:
    """A scenario file's id and a guess of its cost (vehicles x cycles), read cheaply."""
    if is_workbook_path(path):  # the id from its source sheet; its size is the guess of cost
        try:
            return peek_id(path), path.stat().st_size / 100_000
        except OSError:
            return None, 0.0
    try:
        raw = load_yaml_file(path)
    except Exception:  # a guess only: the scenario's own run reports what is wrong
        return None, 0.0
    if not isinstance(raw, dict):
        return None, 0.0
    sid = raw.get("scenario")

    def count(key: str) -> int:
        return len(raw[key]) if isinstance(raw.get(key), list) else 0

    cost = max(count("vehicles"), 1) * max(count("cycles"), 1) + 2 * count("studies")
    return (sid if isinstance(sid, str) else None), cost


class Plan:
    """Which file runs when: the largest first, one file at a time per output folder."""

    def __init__(self, paths: list[Path]):
        self.paths = paths
        self.outcomes: dict[int, Outcome] = {}
        self.next_index = 0
        self.claimed: dict[str, Path] = {}  # output key -> the valid file that writes it
        self.keys: dict[int, str | None] = {}
        self.ids: dict[int, str | None] = {}
        self.cost: dict[int, float] = {}
        self.groups: dict[str, list[int]] = {}  # output key -> its files, in the batch's order
        for i, path in enumerate(paths):
            sid, cost = peek(path)
            self.ids[i], self.cost[i] = sid, cost
            self.keys[i] = output_key(sid) if sid is not None else None
            if self.keys[i] is not None:
                self.groups.setdefault(self.keys[i], []).append(i)
        self.waiting: list[int] = sorted(range(len(paths)), key=lambda i: (-self.cost[i], i))

    def refused(self, i: int) -> bool:
        """Refuse file ``i`` (as an outcome) if a valid earlier file writes its folder."""
        key = self.keys[i]
        if key is None or key not in self.claimed:
            return False
        o = Outcome(i, self.paths[i])
        o.lines.append(
            (
                "err",
                f"error: {self.paths[i]}: scenario: id {self.ids[i]!r} writes the same folder as "
                f"{self.claimed[key]} in this run; not written",
            )
        )
        self.outcomes[i] = o
        return True

    def record(self, o: Outcome) -> None:
        self.outcomes[o.index] = o
        key = self.keys[o.index]
        if key is not None and o.scenario_id is not None:
            self.claimed.setdefault(key, o.path)

    def take(self) -> Iterator[int]:
        """Files that may start now: not refused, and no earlier file of theirs still open."""
        for i in list(self.waiting):
            key = self.keys[i]
            earlier_open = key is not None and any(
                j < i and j not in self.outcomes for j in self.groups[key]
            )
            if earlier_open:
                continue
            self.waiting.remove(i)
            if self.refused(i):
                yield -1 - i  # a refusal: already an outcome
                continue
            yield i

    def ready(self) -> Iterator[Outcome]:
        while self.next_index in self.outcomes:
            yield self.outcomes.pop(self.next_index)
            self.next_index += 1
