"""A batch as tasks: each file admitted, its folder locked and its files committed here; its run
and each of its formats built by a task elsewhere (a local process pool here; a Dask cluster
in :mod:`roadload.cluster`)."""

from __future__ import annotations

import contextlib
import functools
import multiprocessing
import os
import shutil
import signal
import tempfile
import threading
import time
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

from .batchplan import BatchOptions, Outcome, Plan, admit, error_lines, written
from .errors import RoadloadError
from .formats import BY_NAME, settle_process
from .report import build_files, commit_files, open_report_folder, scenario_context
from .reportdir import STAGE_PREFIX, ReportFolder
from .run import run_scenario
from .scenario import Scenario


@dataclass(frozen=True)
class Failed:
    """A scenario that failed in a task: its lines (an exception may not unpickle here)."""

    lines: list[tuple[str, str]]


@dataclass(frozen=True)
class Built:
    """One format's files, by relative POSIX name: their bytes (``data``, from a cluster's
    worker) or, with ``data`` None, written into the folder the task was given."""

    names: list[str]
    data: list[bytes] | None
    runs: int
    failures: list[str]
    seconds: float = 0.0
    """How long the task took to build them (its worker's clock)."""


@dataclass
class Flight:
    """A scenario whose files are being built: its locked folder and its tasks."""

    outcome: Outcome
    scenario: Scenario
    folder: ReportFolder
    context: dict
    exits: contextlib.ExitStack
    start: float
    run: object = None
    """The run's task (a future)."""
    exports: list = field(default_factory=list)
    """One task (a future) per format, in the formats' order, once submitted."""
    failed: Failed | None = None
    """The run's failure, where it is known here (no export is then submitted)."""
    attempts: int = 0
    """Times its tasks were lost and submitted again (a worker died)."""
    build: Path | None = None
    """A local pool's folder of per-format folders its export tasks build into."""
    shown: list[str] = field(default_factory=list)
    """The formats still being built, as the progress was last told."""

    def ready(self) -> bool:
        if self.failed is not None:
            return True
        # a task lost with a dead worker is done, but is to be built again, not committed
        exports = self.exports
        return bool(exports) and all(f.done() and not _broken(f) for f in exports)

    def lost_tasks(self) -> bool:
        """Whether a task of the scenario was lost with a dead worker (and it may run again)."""
        tasks = [t for t in (self.run, *self.exports) if t is not None]
        return self.failed is None and any(_broken(t) for t in tasks)


class Flights:
    """A batch whose scenarios' runs and formats are tasks of an executor.

    Each file is admitted here (read, validated, its warnings noted, its folder
    checked), its folder opened and locked for as long as it is in flight, and
    its report context computed from the folder's manifest; a task runs the
    scenario and a task per format builds that format's files; the files are
    committed here (:func:`roadload.report.commit_files`): the same manifest,
    lock and journal as :func:`roadload.report.write_report`, so the folder is
    the same, byte for byte under ``SOURCE_DATE_EPOCH``. The executor is a local
    process pool (:class:`LocalFlights`) or a Dask cluster
    (:class:`roadload.cluster.ClusterFlights`).
    """

    def __init__(self, paths, options: BatchOptions, on_stage, on_done):
        self.options = options
        self.plan = Plan(list(paths))
        self.stage = on_stage or (lambda _i, _s: None)
        self.done = on_done or (lambda _o: None)
        self.flying: dict[int, Flight] = {}

    # -- what an executor gives ----------------------------------------------

    def limit(self) -> int:
        """Scenarios in flight at most (each holds its folder's lock here)."""
        raise NotImplementedError

    def submit(self, flight: Flight) -> None:
        """Submit the scenario's run (and, where the executor chains tasks, its exports)."""
        raise NotImplementedError

    def wait(self) -> None:
        """Wait a little for a task to finish."""
        raise NotImplementedError

    def place(self, flight: Flight, stage: Path, fmt: str, built: Built) -> list[str]:
        """Put a format's files into the staging folder; their names."""
        raise NotImplementedError

    def cancel(self, flight: Flight) -> None:
        """Cancel the scenario's tasks (the batch is stopping)."""

    def task_error(self, flight: Flight, fmt: str, exc: BaseException) -> Exception:
        """The error of a format's task that raised rather than returning (a lost worker)."""
        return RoadloadError(
            f"{flight.outcome.path}: its {fmt} files were not built ({type(exc).__name__}: "
            f"{exc}); not written"
        )

    @staticmethod
    def _step(flight: Flight, fmt: str) -> str:
        """What the progress shows of a format still being built: its name, or (where the
        executor can see it) the step its task is at."""
        return fmt

    def _show_formats(self, i: int, flight: Flight) -> None:
        """Tell the progress of the formats still being built, once the run is done and
        whenever that changed."""
        if not flight.exports or not flight.run.done():
            return
        exports = zip(self.options.formats, flight.exports, strict=True)
        left = [self._step(flight, fmt) for fmt, export in exports if not export.done()]
        if left and left != flight.shown:
            flight.shown = left
            self.stage(i, ", ".join(left))

    # -- the batch -------------------------------------------------------------

    def run(self) -> Iterator[Outcome]:
        try:
            while True:
                self._start_what_may()
                yield from self.plan.ready()
                if not self.flying:
                    if self.plan.waiting:
                        continue
                    break
                self.wait()
                for i in [i for i, f in self.flying.items() if f.ready()]:
                    self._finish(self.flying.pop(i))
            yield from self.plan.ready()
        finally:
            self.stop()

    def stop(self) -> None:
        """Close what is still in flight: the last opened first (the first may have created
        the output root)."""
        for flight in reversed(list(self.flying.values())):
            self.cancel(flight)
            flight.exits.close()

    def _start_what_may(self) -> None:
        room = self.limit() - len(self.flying)
        if room <= 0:
            return
        for i in self.plan.take():
            if i < 0:
                self.done(self.plan.outcomes[-1 - i])
                continue
            flight = self._start(i)
            if flight is None:
                continue
            self.flying[i] = flight
            room -= 1
            if room <= 0:
                return

    def _start(self, i: int) -> Flight | None:
        """Admit file ``i`` here and submit its tasks; None when it is already an outcome."""
        outcome = Outcome(i, self.plan.paths[i])
        start = time.perf_counter()
        self.stage(i, "load")
        exits = contextlib.ExitStack()
        try:
            opened = self._open(outcome, exits)
        except Exception as exc:
            outcome.lines += error_lines(outcome.path, exc, self.options.debug)
            opened = None
        if opened is None:
            exits.close()
            self._end(outcome, start)
            return None
        flight = Flight(outcome, *opened, exits, start)
        self.stage(i, "engine")
        self.submit(flight)
        return flight

    def _open(self, outcome: Outcome, exits: contextlib.ExitStack):
        """Admit the file and lock its folder (held by ``exits``): (scenario, folder, context
        with ``stale``), or None when ``--strict`` refuses it. Raises for bad input."""
        scenario = admit(outcome, self.options)
        if scenario is None:
            return None
        context = scenario_context(scenario)
        folder = exits.enter_context(open_report_folder(scenario, self.options.out))
        formats = self.options.formats
        context["stale"] = folder.stale(formats, context["inputs"], context["version"])
        return scenario, folder, context

    def _end(self, outcome: Outcome, start: float, work: float | None = None) -> None:
        """Record the outcome; its seconds are its formats' build times where it was built
        (its time in flight includes waiting for a worker), else the time it took here."""
        outcome.seconds = time.perf_counter() - start if work is None else work
        self.plan.record(outcome)
        self.done(outcome)

    def _finish(self, flight: Flight) -> None:
        """Stage and commit a scenario whose files are all back; close its folder."""
        outcome = flight.outcome
        work = None
        try:
            with flight.exits:
                built = self._gather(flight)
                if isinstance(built, Failed):
                    outcome.lines += built.lines
                else:
                    self._commit(flight, built)
                    work = sum(b.seconds for b in built.values())
        except Exception as exc:
            outcome.lines += error_lines(outcome.path, exc, self.options.debug)
        self._end(outcome, flight.start, work)

    def _gather(self, flight: Flight) -> dict[str, Built] | Failed:
        """The files by format, or the first failure in the formats' order."""
        if flight.failed is not None:
            return flight.failed
        built = {}
        for fmt, future in zip(self.options.formats, flight.exports, strict=True):
            try:
                item = future.result()
            except Exception as exc:  # a task the executor gave up on (workers died, ...)
                raise self.task_error(flight, fmt, exc) from None
            if isinstance(item, Failed):
                return item
            built[fmt] = item
        return built

    def _commit(self, flight: Flight, built: dict[str, Built]) -> None:
        formats = self.options.formats
        with flight.folder.stage() as stage:
            produced = {fmt: self.place(flight, stage, fmt, b) for fmt, b in built.items()}
            commit_files(flight.folder, stage, produced, flight.context, formats)
        first = built[formats[0]]
        written(flight.outcome, flight.scenario, first.runs, flight.folder.target, first.failures)


def export_files(
    result, fmt: str, context: dict, dest: Path, debug: bool, label: str, on_step=None
):
    """One format's files of a run built into ``dest`` (a :class:`Built` naming them, without
    their bytes), or a :class:`Failed` (the run's, or this export's); ``on_step`` as
    :func:`~roadload.report.write_report`'s."""
    if isinstance(result, Failed):
        return result
    start = time.perf_counter()
    try:
        BY_NAME[fmt].run_in_one_process()  # the pool's (or cluster's) workers are the parallelism
        names = build_files(result, dest, [fmt], context, on_step=on_step)[fmt]
    except Exception as exc:
        return Failed(error_lines(label, exc, debug))
    failures = [str(f) for f in result.failed_studies]
    return Built(names, None, len(result.tables), failures, time.perf_counter() - start)


# -- on one machine: a process pool ------------------------------------------


ENVIRONMENT = ("SOURCE_DATE_EPOCH",)
"""Variables roadload reads, passed to each task: a pool's processes start from a server
process whose environment is the one of its first use, not the caller's of now."""


def _environment() -> dict[str, str | None]:
    return {name: os.environ.get(name) for name in ENVIRONMENT}


_BUSY = False


def _on_sigint(_signum, _frame):
    # Ctrl-C reaches the workers too (the terminal's process group): a task stops with a
    # KeyboardInterrupt; between tasks a worker ignores it and lets the parent, which has
    # it too, shut the pool down
    if _BUSY:
        raise KeyboardInterrupt


def _worker_init(formats: tuple[str, ...]) -> None:
    signal.signal(signal.SIGINT, _on_sigint)
    settle_process(formats)


@contextlib.contextmanager
def _task(environment: dict[str, str | None]) -> Iterator[None]:
    """A pool task's body: roadload's variables as the caller's, Ctrl-C stopping it."""
    global _BUSY
    for name, value in environment.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value
    _BUSY = True
    try:
        yield
    finally:
        _BUSY = False


def _run_task(scenario: Scenario, label: str, environment: dict, debug: bool):
    """A pool's task: the scenario (as this process admitted it: not read again) run; its
    result, or a Failed."""
    with _task(environment):
        try:
            return run_scenario(scenario)
        except Exception as exc:
            return Failed(error_lines(label, exc, debug))


def _export_task(result, fmt: str, context: dict, dest: str, environment: dict, debug, label):
    """A pool's task: one format's files built into ``dest``, a folder of their own inside
    the scenario's staging folder (formats built at once must not mix their files); the
    step it is at in the file :func:`step_file` names, for the progress."""
    dest_path = Path(dest)
    tell = functools.partial(_write_step, step_file(dest_path))
    with _task(environment):
        return export_files(result, fmt, context, dest_path, debug, label, tell)


def step_file(dest: Path) -> Path:
    """Where a pool's task building into ``dest`` writes the step it is at (``pdf:
    figures``): beside its folder, in the scenario's build folder. A file, not a queue: a
    worker killed while writing it leaves no lock held."""
    return dest.with_name(f"{dest.name}.step")


def _write_step(path: Path, fmt: str, step: str) -> None:
    """Progress only: a step that cannot be written fails nothing (the files are what count)."""
    tmp = path.with_name(f".{path.name}.tmp")
    with contextlib.suppress(OSError):
        tmp.write_text(f"{fmt}: {step}", encoding="utf-8")
        os.replace(tmp, path)  # the reader sees the last step whole, or none


def _broken(future) -> bool:
    """Whether a task was lost because its pool broke (a worker process died): it ended with
    BrokenProcessPool, or was cancelled when the broken pool was shut down. A cluster's
    futures (not a local pool's) are never: its tasks are retried by the scheduler."""
    if not isinstance(future, Future) or not future.done():
        return False
    return future.cancelled() or isinstance(future.exception(), BrokenProcessPool)


class LocalFlights(Flights):
    """:class:`Flights` in a pool of worker processes on this machine: a scenario's run is a
    task, then each of its formats is a task (the workbook and the PDF of one scenario are
    built at once, and the pool's last seconds are not one large PDF's alone)."""

    PER_WORKER = 2
    """Scenarios in flight per worker (more than one: a worker never waits for work)."""

    def __init__(self, paths, options, jobs: int, on_stage, on_done):
        super().__init__(paths, options, on_stage, on_done)
        self.jobs = jobs
        method = (
            "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
        )
        ctx = self.context = multiprocessing.get_context(method)
        if method == "forkserver":
            # the exporters' imports (matplotlib, xlsxwriter: about a second) paid once, in
            # the server, rather than in every worker it forks; what an exporter imports only
            # when it writes (WeasyPrint) each worker imports as it starts (settle_process),
            # where a library that cannot load fails that format, not the server
            preload = ["roadload.flights"]
            preload += [BY_NAME[f].module for f in options.formats if BY_NAME[f].heavy]
            ctx.set_forkserver_preload(preload)
        self.pool = self._new_pool()
        self.environment = _environment()
        self.interrupted = False

    def limit(self) -> int:
        return self.PER_WORKER * self.jobs

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(
            max_workers=self.jobs,
            mp_context=self.context,
            initializer=_worker_init,
            initargs=(tuple(self.options.formats),),
        )

    def run(self) -> Iterator[Outcome]:
        """:meth:`Flights.run`, Ctrl-C taken at a safe point: a KeyboardInterrupt raised
        inside the pool's own calls can leave it unable to shut down (its manager thread
        then waits for ever for a worker that never got its sentinel)."""
        if threading.current_thread() is not threading.main_thread():
            yield from super().run()  # signals reach the main thread only
            return
        previous = signal.signal(signal.SIGINT, self._on_sigint)
        try:
            yield from super().run()
        finally:
            signal.signal(signal.SIGINT, previous)

    def _on_sigint(self, _signum, _frame) -> None:
        self.interrupted = True

    def submit(self, flight: Flight) -> None:
        label = str(flight.outcome.path)
        args = (flight.scenario, label, self.environment, self.options.debug)
        flight.run = self._submit(_run_task, *args)
        flight.exports = []

    def _submit(self, fn, *args) -> Future:
        """``pool.submit``; a pool that broke since the last look (a worker died just now)
        gives a task that failed as the broken pool's others did, so the next wait
        replaces the pool and submits it again, as any task lost with the worker."""
        try:
            return self.pool.submit(fn, *args)
        except BrokenProcessPool as exc:
            lost: Future = Future()
            lost.set_exception(exc)
            return lost

    def wait(self) -> None:
        if self.interrupted:
            raise KeyboardInterrupt
        self._wait()
        if self.interrupted:
            raise KeyboardInterrupt

    def _wait(self) -> None:
        running = [f.run for f in self.flying.values() if not f.exports and f.failed is None]
        futures = running + [e for f in self.flying.values() for e in f.exports if not e.done()]
        if futures:
            wait(futures, timeout=0.2, return_when=FIRST_COMPLETED)
        if self._pool_broke():
            self._restart()
            return
        for i, flight in self.flying.items():
            # a run that ended since the look above may have ended with the pool: lost, not
            # exported (the look below replaces the pool and runs it again)
            done = flight.run.done() and not _broken(flight.run)
            if done and not flight.exports and flight.failed is None:
                self._export(i, flight)
            self._show_formats(i, flight)
        if self._pool_broke():
            self._restart()  # a submit just now found the pool broken (_submit)

    def _pool_broke(self) -> bool:
        """Whether a worker died: a task was lost with it, or the pool says it is broken.
        The second alone can be true: a task submitted in the instant the pool breaks can
        be left neither failed nor run (CPython 3.11's manager thread marks the pool broken
        and fails its pending tasks without the lock that ``submit`` holds), and a batch
        whose only task in flight is that one would wait for it for ever (seen in CI: a
        worker killed mid-batch, the command still running 300 s later). ``_broken`` is the
        executor's own flag (a message once broken), in every CPython since 3.3."""
        if any(f.lost_tasks() for f in self.flying.values()):
            return True
        return bool(getattr(self.pool, "_broken", False))

    def _restart(self) -> None:
        """A worker died (killed, or out of memory) and the pool with it: a new pool, and
        the tasks in flight run again there, once; a scenario in flight at a second death
        is reported by name, not written."""
        self.pool.shutdown(wait=True, cancel_futures=True)
        self._fail_orphans()
        self.pool = self._new_pool()
        for i, flight in self.flying.items():
            tasks = [flight.run, *flight.exports]
            if flight.failed is not None or not any(_broken(t) for t in tasks):
                continue  # done before the death, or not started: nothing lost
            flight.attempts += 1
            lost = (
                f"{flight.outcome.path}: a worker process of the pool ended (killed, or out of "
                "memory?) while this scenario was in flight"
            )
            if flight.attempts > self.RETRIES:
                times = f"{flight.attempts} times"
                flight.failed = Failed([("err", f"error: {lost}, {times}; not written")])
                continue
            flight.outcome.lines.append(("err", f"warning: {lost}; built again"))
            if _broken(flight.run):
                self.submit(flight)
            else:
                self._export(i, flight)

    def _fail_orphans(self) -> None:
        """The tasks the broken pool, now shut down, left unresolved (see :meth:`_pool_broke`)
        end as its others did: lost with the worker, so that they run again."""
        for flight in self.flying.values():
            for task in (flight.run, *flight.exports):
                if isinstance(task, Future) and not task.done() and not task.cancel():
                    task.set_exception(BrokenProcessPool("left unresolved by a broken pool"))

    RETRIES = 1
    """Runs again of a scenario whose worker died before it was built."""

    @staticmethod
    def _step(flight: Flight, fmt: str) -> str:
        """The step a format's task last wrote (``pdf: layout``); the format before any."""
        if flight.build is None:
            return fmt
        try:
            return step_file(flight.build / fmt).read_text(encoding="utf-8")
        except OSError:  # none written yet
            return fmt

    def _export(self, i: int, flight: Flight) -> None:
        result = flight.run.result()
        if isinstance(result, Failed):
            flight.failed = result
            return
        if flight.build is None:
            flight.build = Path(tempfile.mkdtemp(dir=flight.folder.target, prefix=STAGE_PREFIX))
            flight.exits.callback(shutil.rmtree, flight.build, ignore_errors=True)
        formats = self.options.formats
        self.stage(i, ", ".join(formats))
        label, debug = str(flight.outcome.path), self.options.debug
        submitted = {}
        # the costliest format first: a worker free now takes the PDF
        for fmt in sorted(formats, key=lambda f: -BY_NAME[f].cost):
            dest = flight.build / fmt
            shutil.rmtree(dest, ignore_errors=True)  # what a dead worker left of it
            step_file(dest).unlink(missing_ok=True)
            dest.mkdir()
            args = (result, fmt, flight.context, str(dest), self.environment, debug, label)
            submitted[fmt] = self._submit(_export_task, *args)
        flight.exports = [submitted[fmt] for fmt in formats]

    def place(self, flight: Flight, stage: Path, fmt: str, built: Built) -> list[str]:
        source = flight.build / fmt
        for name in built.names:
            target = stage / name
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(source / name, target)
        return sorted(built.names)

    def stop(self) -> None:
        # the workers first: none may still write into a folder about to be removed
        self.pool.shutdown(wait=True, cancel_futures=True)
        super().stop()
