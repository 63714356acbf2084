"""A batch on a Dask distributed cluster: the workers build the files, this process writes them.

The split, per scenario file (:class:`roadload.flights.Flights`, the same as a local pool's):

* here, on the client: the file is loaded and validated, its warnings noted
  and its folder checked (:func:`roadload.batchplan.admit`, as a local run does);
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
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

from .batch import run_batch
from .batchplan import BatchOptions, Outcome, StageCallback, error_lines
from .errors import RoadloadError
from .flights import Built, Failed, Flight, Flights, export_files
from .inputs import sha256_of
from .output import atomic_write_bytes
from .run import run_scenario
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
    working folder ``cwd``); its result, or a Failed. A sweep longer than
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
        return Failed(error_lines(given, exc, debug))
    finally:
        sweep.CHUNK_MAPPER.reset(token)


def export_task(result, fmt: str, context: dict, cwd: str, given: str, debug: bool):
    """One format's files of a run, with their bytes (a Built), or a Failed (the run's, or this
    export's)."""
    if isinstance(result, Failed):
        return result
    try:
        with (
            _in_client_folder(cwd, given),
            tempfile.TemporaryDirectory(prefix="roadload-") as tmp,
        ):
            built = export_files(result, fmt, context, Path(tmp), debug, given)
            if isinstance(built, Failed):
                return built
            data = [(Path(tmp) / name).read_bytes() for name in built.names]
    except Exception as exc:
        return Failed(error_lines(given, exc, debug))
    return dataclasses.replace(built, data=data)


# --------------------------------------------------------------------------
# On the client
# --------------------------------------------------------------------------


class ClusterFlights(Flights):
    """:class:`~roadload.flights.Flights` on a Dask cluster: the run and the formats are the
    cluster's tasks (each format's task depends on the run's), the files come back as bytes."""

    def __init__(self, client, paths, options: BatchOptions, on_stage, on_done):
        super().__init__(paths, options, on_stage, on_done)
        self.client = client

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

    def submit(self, flight: Flight) -> None:
        given, debug, cwd = str(flight.outcome.path), self.options.debug, os.getcwd()
        digests = [item["sha256"] for item in flight.context["inputs"]]
        flight.run = self.client.submit(
            run_task, cwd, given, digests, debug, SWEEP_CHUNK_VALUES, pure=False
        )
        flight.exports = [
            self.client.submit(
                export_task, flight.run, fmt, flight.context, cwd, given, debug, pure=False
            )
            for fmt in self.options.formats
        ]

    def wait(self) -> None:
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
        for i, flight in self.flying.items():
            self._show_formats(i, flight)  # past the engine: the formats still being built

    def task_error(self, flight: Flight, fmt: str, exc: BaseException) -> Exception:
        return ClusterError(
            f"{flight.outcome.path}: the cluster did not build its {fmt} files "
            f"({type(exc).__name__}: {exc}); not written"
        )

    def place(self, flight: Flight, stage: Path, fmt: str, built: Built) -> list[str]:
        return stage_files(stage, dict(zip(built.names, built.data, strict=True)))

    def cancel(self, flight: Flight) -> None:
        self.client.cancel([flight.run, *flight.exports])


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
    return _closing(client, ClusterFlights(client, paths, options, on_stage, on_done).run())


def _closing(client, outcomes: Iterator[Outcome]) -> Iterator[Outcome]:
    try:
        yield from outcomes
    finally:
        outcomes.close()
        client.close()


__all__ = ["ClusterError", "ClusterUnavailable", "connect", "run_on_cluster", "stage_files"]
