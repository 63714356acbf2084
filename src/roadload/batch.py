"""A batch of scenario files: each loaded, checked, run and written, serially or in a pool.

The command is a thin layer over :func:`run_batch`: it prints the lines each
:class:`Outcome` carries and the tally. Nothing here prints. Serially
(``jobs=1``) a scenario's work is :func:`process_scenario`; in a pool its
run and its formats are tasks (:mod:`roadload.flights`), admitted and committed
through the same steps (:mod:`roadload.batchplan`, :mod:`roadload.report`), so a
batch writes the same files, byte for byte under ``SOURCE_DATE_EPOCH``,
whatever the number of workers.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

from .batchplan import (
    BatchOptions,
    Outcome,
    Plan,
    StageCallback,
    admit,
    checked,
    error_lines,
    format_facts,
    usable_cores,
    written,
)
from .flights import LocalFlights
from .formats import in_one_process, settle_process
from .report import write_report
from .run import run_scenario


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


def _process(outcome: Outcome, options: BatchOptions, stage: Callable[[str], None]) -> None:
    stage("load")
    scenario = admit(outcome, options)
    if scenario is None:
        return
    if options.check:
        checked(outcome, [str(f) for f in scenario.study_errors])
        return
    stage("engine")
    result = run_scenario(scenario, on_stage=stage)
    folder = write_report(
        result, options.out, options.formats, on_format=stage, on_step=_step_told(stage)
    )
    written(outcome, scenario, len(result.tables), folder, [str(f) for f in result.failed_studies])


def _step_told(stage: Callable[[str], None]) -> Callable[[str, str], None]:
    """A format's step, as the progress shows it: ``pdf: figures``."""
    return lambda fmt, step: stage(f"{fmt}: {step}")


def run_batch(
    paths: Sequence[Path],
    options: BatchOptions,
    jobs: int = 1,
    on_stage: StageCallback | None = None,
    on_done: Callable[[Outcome], None] | None = None,
    settle: bool = False,
) -> Iterator[Outcome]:
    """Process every scenario file; yields the outcomes in the order of ``paths``.

    With ``jobs > 1`` the scenarios run in a pool of worker processes, the
    largest first, each format of a scenario a task of its own
    (:class:`~roadload.flights.LocalFlights`); ``on_done`` is told of each
    outcome as it finishes (in finishing order), ``on_stage`` of each stage a
    scenario starts. Files whose
    scenario ids would write the same folder: the first valid one is run, the
    later ones are refused. Ctrl-C stops the workers (each removes what it was
    staging) and raises KeyboardInterrupt. ``settle``: this process is the batch's
    own (the CLI's), to be prepared as a pool's workers are
    (:func:`~roadload.formats.settle_process`) when it writes the reports itself.
    """
    paths = [Path(p) for p in paths]
    one_task = len(paths) <= 1 and len(options.formats) <= 1  # nothing to share out
    if jobs > 1 and not one_task and not options.check:
        yield from LocalFlights(paths, options, jobs, on_stage, on_done).run()
        return
    plan = Plan(paths)
    done = on_done or (lambda _o: None)
    # -j 1 is one process; a single task at -j N keeps its exporters' own processes (the
    # PDF's figures, a large CSV's tables)
    serial = jobs <= 1 and not options.check
    if settle and not options.check:
        settle_process(options.formats)
    with in_one_process(options.formats) if serial else contextlib.nullcontext():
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


__all__ = [
    "BatchOptions",
    "Outcome",
    "admit",
    "error_lines",
    "format_facts",
    "process_scenario",
    "run_batch",
    "usable_cores",
    "written",
]
