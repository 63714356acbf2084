"""A batch on a Dask distributed cluster: the workers build the files, this process writes them.

The split, per scenario file:

* here, on the client: the file is loaded and validated, its warnings noted
  and its folder checked (:func:`roadload.batch.admit`, as a local run does);
  the folder is then opened and locked (:func:`roadload.report.open_report_folder`)
  for as long as the scenario is in flight, and the report context, ``stale``
  included, is computed from its manifest;
* on a worker, one task runs the scenario and one task per format runs that
  format's exporter into a temporary folder of the worker
  (:func:`roadload.report.build_files`, as a local run does) and returns the
  files' bytes by relative name;
* here again: the files are staged in the folder and committed
  (:func:`roadload.report.commit_files`): the same manifest, lock and journal
  as a local run, so the folder is the same, byte for byte under
  ``SOURCE_DATE_EPOCH``.

Workers read the inputs (the scenario file, cycle files, reference series)
at the paths the client was given, a relative one in the client's working
folder: the inputs must be on a file system the workers share, at the same
paths; a worker that finds a different file there refuses it (the SHA-256
differs). Outputs come back to the client: they need no shared file system.
A worker process runs one roadload task at a time (the working folder and
matplotlib's settings belong to the process): start workers with
``--nthreads 1`` and as many ``--nworkers`` as cores. A task whose worker dies
is run again on another worker (Dask's rule); nothing reaches the folder before
every file is back.

``dask`` and ``distributed`` are optional: they are imported only here, when a
batch goes to a cluster (``pip install 'roadload[cluster]'``).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

from .batch import (
    BatchOptions,
    Outcome,
    Plan,
    StageCallback,
    admit,
    error_lines,
    run_batch,
    written,
)
from .errors import RoadloadError
from .formats import BY_NAME
from .inputs import sha256_of
from .output import atomic_write_bytes
from .report import build_files, commit_files, open_report_folder, scenario_context
from .reportdir import ReportFolder
from .run import run_scenario
from .scenario import Scenario
from .studies import sweep
from .workbooks import read_scenario

INSTALL_HINT = "pip install 'roadload[cluster]'"
CONNECT_TIMEOUT_S = 10.0
"""How long the client tries to reach the scheduler before giving up."""
TASKS_PER_THREAD = 2
"""Scenarios in flight per worker thread (each holds its folder's lock here)."""


class ClusterError(RoadloadError):
    """The cluster cannot be used (not installed, not reachable) or broke a scenario's run."""


class ClusterUnavailable(ClusterError):
    """dask/distributed are not installed: a usage error of ``--scheduler``."""


def import_distributed():
    """The ``distributed`` module; :class:`ClusterUnavailable` saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise ClusterUnavailable(
            "--scheduler needs the packages dask and distributed, which are not installed; "
            f"install them with: {INSTALL_HINT}"
        ) from None
    return distributed


def connect(address: str, timeout_s: float | None = None):
    """A ``distributed.Client`` of the scheduler at ``address`` (``tcp://host:port``);
    ``timeout_s`` defaults to :data:`CONNECT_TIMEOUT_S` (read at call time)."""
    distributed = import_distributed()
    timeout_s = CONNECT_TIMEOUT_S if timeout_s is None else timeout_s
    try:
        return distributed.Client(address, timeout=timeout_s, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClusterError(
            f"cannot reach the Dask scheduler at {address} within {timeout_s:g} s "
            f"({type(exc).__name__}: {exc}); is `dask scheduler` running there?"
        ) from None


# --------------------------------------------------------------------------
# On a worker
# --------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class _Failed:
    """A scenario that failed on a worker: its lines (exceptions may not unpickle here)."""

    lines: list[tuple[str, str]]


@dataclasses.dataclass(frozen=True)
class _Built:
    """One format's files, by relative POSIX name, and what the client reports."""

    files: dict[str, bytes]
    runs: int
    failures: list[str]


_ONE_TASK = threading.Lock()
"""One task at a time per worker process: the working folder and matplotlib's settings
are the process's."""


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "(not a worker)"


@contextlib.contextmanager
def _in_client_folder(cwd: str, given: str) -> Iterator[None]:
    """Run the body in the client's working folder: a relative path given to the client
    means the same file here, and the reports show it as a local run shows it."""
    with _ONE_TASK:
        before = os.getcwd()
        try:
            os.chdir(cwd)
        except OSError as exc:
            raise ClusterError(
                f"{given}: the worker {_worker_address()} cannot enter the client's working "
                f"folder {cwd} ({exc.strerror}); the inputs must be on a file system the "
                "workers share, at the same paths"
            ) from None
        try:
            yield
        finally:
            os.chdir(before)


def _check_inputs(scenario, given: str, digests: Sequence[str]) -> None:
    """Refuse inputs that are not the client's: the file system must be shared."""
    for f, digest in zip(scenario.input_files, digests, strict=False):
        if sha256_of(f) != digest:
            raise ClusterError(
                f"{given}: the worker {_worker_address()} reads {f} with other content than "
                "the client (its SHA-256 differs); the inputs must be on a file system the "
                "workers share, at the same paths"
            )


SWEEP_CHUNK_VALUES = 100_000
"""A sweep with more values than this is evaluated on the cluster's workers, this many
values per task (a worker's memory then holds one chunk of the sweep at a time)."""


def _cluster_map(function: Callable, args: list[tuple]) -> list:
    """The chunks of a sweep as tasks of the cluster (from within a task: it secedes)."""
    from distributed import worker_client

    # the run task holds this process's one-task lock; while it waits for its chunks,
    # another task may have the process (and its working folder), then it takes it back
    here = os.getcwd()
    _ONE_TASK.release()
    try:
        with worker_client() as client:
            return client.gather(client.map(function, *zip(*args, strict=True), pure=False))
    finally:
        _ONE_TASK.acquire()
        os.chdir(here)


def run_task(
    cwd: str,
    given: str,
    digests: Sequence[str],
    debug: bool,
    sweep_chunk_values: int = SWEEP_CHUNK_VALUES,
):
    """Load and run the scenario file ``given`` (as the client was given it, in the client's
    working folder ``cwd``); its result, or a _Failed. A sweep longer than
    ``sweep_chunk_values`` is spread over the cluster in chunks of that many values."""
    token = sweep.CHUNK_MAPPER.set((_cluster_map, sweep_chunk_values))
    try:
        with _in_client_folder(cwd, given):
            if not Path(given).is_file():
                raise ClusterError(
                    f"{given}: not found on the worker {_worker_address()} (in {cwd}); the "
                    "inputs must be on a file system the workers share, at the same paths"
                )
            scenario = read_scenario(given)
            _check_inputs(scenario, given, digests)
            return run_scenario(scenario)
    except Exception as exc:
        return _Failed(error_lines(given, exc, debug))
    finally:
        sweep.CHUNK_MAPPER.reset(token)


def export_task(result, fmt: str, context: dict, cwd: str, given: str, debug: bool):
    """One format's files of a run (a _Built), or a _Failed (the run's, or this export's)."""
    if isinstance(result, _Failed):
        return result
    try:
        BY_NAME[fmt].run_in_one_process()  # the cluster's workers are the parallelism
        with (
            _in_client_folder(cwd, given),
            tempfile.TemporaryDirectory(prefix="roadload-") as tmp,
        ):
            names = build_files(result, Path(tmp), [fmt], context)[fmt]
            files = {name: (Path(tmp) / name).read_bytes() for name in names}
    except Exception as exc:
        return _Failed(error_lines(given, exc, debug))
    failures = [str(f) for f in result.failed_studies]
    return _Built(files, len(result.tables), failures)


# --------------------------------------------------------------------------
# On the client
# --------------------------------------------------------------------------


@dataclasses.dataclass
class _InFlight:
    """A scenario whose files are being built: its locked folder and its tasks."""

    outcome: Outcome
    scenario: Scenario
    folder: ReportFolder
    context: dict
    exits: contextlib.ExitStack
    run: object
    exports: list
    start: float

    def ready(self) -> bool:
        return all(f.done() for f in self.exports)


class _ClusterBatch:
    def __init__(self, client, paths, options: BatchOptions, on_stage, on_done):
        self.client = client
        self.options = options
        self.plan = Plan(list(paths))
        self.stage = on_stage or (lambda _i, _s: None)
        self.done = on_done or (lambda _o: None)
        self.flying: dict[int, _InFlight] = {}

    def limit(self) -> int:
        try:
            threads = sum(self.client.nthreads().values())
        except (OSError, TimeoutError) as exc:
            raise self._lost(exc) from None
        return max(2, TASKS_PER_THREAD * threads)

    def _lost(self, exc: Exception) -> ClusterError:
        return ClusterError(
            f"lost the Dask scheduler ({type(exc).__name__}: {exc}); "
            f"{len(self.flying)} scenario(s) in flight not written"
        )

    def run(self) -> Iterator[Outcome]:
        try:
            while True:
                self._start_what_may()
                yield from self.plan.ready()
                if not self.flying:
                    if self.plan.waiting:
                        continue
                    break
                self._wait()
                for i in [i for i, f in self.flying.items() if f.ready()]:
                    self._finish(self.flying.pop(i))
            yield from self.plan.ready()
        finally:  # the last opened first: the first may have created the output root
            for flight in reversed(list(self.flying.values())):
                self.client.cancel([flight.run, *flight.exports])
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

    def _start(self, i: int) -> _InFlight | None:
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
        scenario, folder, context = opened
        self.stage(i, "engine")
        given, debug, cwd = str(outcome.path), self.options.debug, os.getcwd()
        digests = [item["sha256"] for item in context["inputs"]]
        run = self.client.submit(
            run_task, cwd, given, digests, debug, SWEEP_CHUNK_VALUES, pure=False
        )
        exports = [
            self.client.submit(export_task, run, fmt, context, cwd, given, debug, pure=False)
            for fmt in self.options.formats
        ]
        return _InFlight(outcome, scenario, folder, context, exits, run, exports, start)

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

    def _end(self, outcome: Outcome, start: float) -> None:
        outcome.seconds = time.perf_counter() - start
        self.plan.record(outcome)
        self.done(outcome)

    def _wait(self) -> None:
        from distributed import wait

        futures = [f for flight in self.flying.values() for f in flight.exports if not f.done()]
        if not futures:
            return
        try:
            with self.client.as_current():
                wait(futures, timeout=0.5, return_when="FIRST_COMPLETED")
        except TimeoutError:
            pass  # nothing finished yet
        except OSError as exc:
            raise self._lost(exc) from None

    def _finish(self, flight: _InFlight) -> None:
        """Stage and commit a scenario whose files are all back; close its folder."""
        outcome = flight.outcome
        try:
            with flight.exits:
                built = self._gather(flight)
                if isinstance(built, _Failed):
                    outcome.lines += built.lines
                else:
                    self._commit(flight, built)
        except Exception as exc:
            outcome.lines += error_lines(outcome.path, exc, self.options.debug)
        self._end(outcome, flight.start)

    def _gather(self, flight: _InFlight) -> dict[str, _Built] | _Failed:
        """The files by format, or the first failure in the formats' order."""
        built = {}
        for fmt, future in zip(self.options.formats, flight.exports, strict=True):
            try:
                item = future.result()
            except Exception as exc:  # a task the cluster gave up on (workers died, ...)
                raise ClusterError(
                    f"{flight.outcome.path}: the cluster did not build its {fmt} files "
                    f"({type(exc).__name__}: {exc}); not written"
                ) from None
            if isinstance(item, _Failed):
                return item
            built[fmt] = item
        return built

    def _commit(self, flight: _InFlight, built: dict[str, _Built]) -> None:
        formats = self.options.formats
        with flight.folder.stage() as stage:
            produced = {fmt: stage_files(stage, b.files) for fmt, b in built.items()}
            commit_files(flight.folder, stage, produced, flight.context, formats)
        first = built[formats[0]]
        written(flight.outcome, flight.scenario, first.runs, flight.folder.target, first.failures)


def stage_files(stage: Path, files: dict[str, bytes]) -> list[str]:
    """Write a worker's files into the staging folder; their names, sorted."""
    for name in files:
        parts = Path(name).parts
        if Path(name).is_absolute() or ".." in parts or not parts:
            raise ClusterError(f"a worker returned the file name {name!r}, outside the folder")
    for name, data in files.items():
        atomic_write_bytes(stage / name, data)
    return sorted(files)


def run_on_cluster(
    address: str,
    paths: Sequence[Path],
    options: BatchOptions,
    on_stage: StageCallback | None = None,
    on_done: Callable[[Outcome], None] | None = None,
) -> Iterator[Outcome]:
    """:func:`roadload.batch.run_batch` on the cluster whose scheduler is at ``address``.

    Connects at once (raising :class:`ClusterError`, or :class:`ClusterUnavailable`
    without dask), then returns the outcomes' iterator, in the order of ``paths``.
    With ``options.check`` nothing is sent to the cluster: checking is cheap.
    """
    if options.check:
        import_distributed()
        return run_batch(paths, options, 1, on_stage, on_done)
    client = connect(address)
    return _closing(client, _ClusterBatch(client, paths, options, on_stage, on_done).run())


def _closing(client, outcomes: Iterator[Outcome]) -> Iterator[Outcome]:
    try:
        yield from outcomes
    finally:
        outcomes.close()
        client.close()


__all__ = ["ClusterError", "ClusterUnavailable", "connect", "run_on_cluster", "stage_files"]
