"""A batch of scenario files: each loaded, checked, run and written, serially or in a pool.

The command is a thin layer over :func:`run_batch`: it prints the lines each
:class:`Outcome` carries and the tally. Nothing here prints. A scenario's work
is the same function, :func:`process_scenario`, in the calling process
(``jobs=1``) or in a worker process, so a batch writes the same files, byte for
byte under ``SOURCE_DATE_EPOCH``, whatever the number of workers.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

from .errors import RoadloadError
from .formats import BY_NAME, FORMATS
from .naming import output_key
from .report import preflight, write_report
from .run import run_scenario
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


def process_scenario(
    index: int, path: Path, options: BatchOptions, on_stage: StageCallback | None = None
) -> Outcome:
    """Load, check, run and write one scenario file; every failure becomes lines of the outcome."""
    outcome = Outcome(index, Path(path))
    start = time.perf_counter()
    stage = on_stage or (lambda _i, _s: None)
    try:
        _process(outcome, options, lambda s: stage(index, s))
    except KeyboardInterrupt:
        outcome.interrupted = True
    except Exception as exc:
        outcome.lines += error_lines(outcome.path, exc, options.debug)
    outcome.seconds = time.perf_counter() - start
    return outcome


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


def _process(outcome: Outcome, options: BatchOptions, stage: Callable[[str], None]) -> None:
    stage("load")
    scenario = admit(outcome, options)
    if scenario is None:
        return
    if options.check:
        checked(outcome, [str(f) for f in scenario.study_errors])
        return
    stage("engine")
    result = run_scenario(scenario)
    folder = write_report(result, options.out, options.formats, on_format=stage)
    written(outcome, scenario, len(result.tables), folder, [str(f) for f in result.failed_studies])


# --------------------------------------------------------------------------
# The batch
# --------------------------------------------------------------------------


def _peek(path: Path) -> tuple[str | None, float]:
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


_BUSY = False


def _on_sigint(_signum, _frame):
    # a worker stops the scenario it is writing (its staging folder is removed);
    # between scenarios it ignores Ctrl-C and lets the parent shut the pool down
    if _BUSY:
        raise KeyboardInterrupt


def _worker_init(formats: tuple[str, ...]) -> None:
    signal.signal(signal.SIGINT, _on_sigint)
    for name in formats:  # the pool already uses every core: no second pool inside a worker
        BY_NAME[name].run_in_one_process()


ENVIRONMENT = ("SOURCE_DATE_EPOCH",)
"""Variables roadload reads, passed to each task: a pool's processes start from a server
process whose environment is the one of its first use, not the caller's of now."""


def _environment() -> dict[str, str | None]:
    return {name: os.environ.get(name) for name in ENVIRONMENT}


def _in_worker(index, path, options, queue, environment) -> Outcome:
    global _BUSY
    for name, value in environment.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value
    _BUSY = True
    try:
        on_stage = (lambda i, s: queue.put((i, s))) if queue is not None else None
        return process_scenario(index, path, options, on_stage)
    finally:
        _BUSY = False


def run_batch(
    paths: Sequence[Path],
    options: BatchOptions,
    jobs: int = 1,
    on_stage: StageCallback | None = None,
    on_done: Callable[[Outcome], None] | None = None,
) -> Iterator[Outcome]:
    """Process every scenario file; yields the outcomes in the order of ``paths``.

    With ``jobs > 1`` the scenarios run in a pool of worker processes, the
    largest first; ``on_done`` is told of each outcome as it finishes (in
    finishing order), ``on_stage`` of each stage a scenario starts. Files whose
    scenario ids would write the same folder: the first valid one is run, the
    later ones are refused. Ctrl-C stops the workers (each removes what it was
    staging) and raises KeyboardInterrupt.
    """
    paths = [Path(p) for p in paths]
    plan = Plan(paths)
    done = on_done or (lambda _o: None)
    if jobs <= 1 or len(paths) <= 1:
        for i in range(len(paths)):
            if plan.refused(i):
                done(plan.outcomes[i])
            else:
                o = process_scenario(i, paths[i], options, on_stage)
                if o.interrupted:
                    raise KeyboardInterrupt
                plan.record(o)
                done(o)
            yield from plan.ready()
        return
    yield from _pooled(plan, options, jobs, on_stage, done)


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
            sid, cost = _peek(path)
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


def _pooled(plan: Plan, options, jobs, on_stage, done):
    method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    if method == "forkserver":
        # the exporters' imports (matplotlib, WeasyPrint: about a second) paid once, in the
        # server, rather than in every worker it forks
        preload = ["roadload.batch"]
        preload += [BY_NAME[f].module for f in options.formats if BY_NAME[f].heavy]
        ctx.set_forkserver_preload(preload)
    manager = ctx.Manager() if on_stage is not None else None
    queue = manager.Queue() if manager is not None else None
    pool = ProcessPoolExecutor(
        max_workers=min(jobs, len(plan.paths)),
        mp_context=ctx,
        initializer=_worker_init,
        initargs=(tuple(options.formats),),
    )
    try:
        pending: dict = {}
        while True:
            for i in plan.take():
                if i < 0:
                    done(plan.outcomes[-1 - i])
                else:
                    task = (i, plan.paths[i], options, queue, _environment())
                    pending[pool.submit(_in_worker, *task)] = i
            yield from plan.ready()
            if not pending:
                if plan.waiting:  # only files behind a refused or failed one: go round again
                    continue
                break
            finished, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            while queue is not None and not queue.empty():
                on_stage(*queue.get())
            interrupted = False
            for fut in finished:
                pending.pop(fut)
                o = fut.result()
                interrupted |= o.interrupted
                plan.record(o)
                done(o)
            if interrupted:
                raise KeyboardInterrupt
        yield from plan.ready()
    except BaseException:
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    finally:
        pool.shutdown(wait=True)
        if manager is not None:
            manager.shutdown()


__all__ = [
    "BatchOptions",
    "Outcome",
    "admit",
    "error_lines",
    "process_scenario",
    "run_batch",
    "usable_cores",
    "written",
]
