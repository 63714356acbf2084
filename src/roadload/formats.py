"""The output formats ``report`` writes, one record each.

A format names the module of its exporter and the functions in it, so that a
heavy exporter (the workbook's, the PDF's) is imported only when a run asks for
its format; the CLI's ``--format``, the batch, the pool's preloading and the
cluster read this table.
"""

from __future__ import annotations

import contextlib
import importlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from . import heap


@dataclass(frozen=True)
class OutputFormat:
    name: str
    """What ``--format`` takes."""
    description: str
    module: str
    """The exporter's module (imported when the format is written or checked)."""
    writer: str
    """Its function ``(result, folder, context) -> list[Path]`` writing the format's files."""
    check: str | None = None
    """Its function ``(scenario) -> None`` that raises a RoadloadError, before any work,
    when the format cannot hold the scenario; None: it can hold any."""
    heavy: bool = False
    """Whether importing the exporter is slow (a process pool preloads it once)."""
    own_processes: bool = False
    """Whether the exporter starts processes of its own, as many as its module's
    ``WORKERS``: set to 1 inside a pool's worker or a cluster's task, which are the
    parallelism, and at ``-j 1`` (:meth:`run_in_one_process`, :func:`in_one_process`)."""
    steps: tuple[str, ...] = ()
    """The steps its writer tells, in order, for progress: a writer with steps takes an
    ``on_step`` callable, called with each as it starts."""
    imports: tuple[str, ...] = ()
    """Modules its exporter imports only when it first writes (WeasyPrint, the PDF's last
    step), which :func:`settle_process` imports before the process writes anything."""
    cost: float = 1.0
    """CPU time relative to the others (on the shipped scenarios: csv 0.02-0.14 s,
    xlsx 1-7 s, PDF 4-11 s): a process pool starts a scenario's costliest format first."""

    def _function(self, name: str) -> Callable:
        return getattr(importlib.import_module(self.module), name)

    def writer_function(self) -> Callable:
        return self._function(self.writer)

    def check_function(self) -> Callable | None:
        return self._function(self.check) if self.check else None

    def run_in_one_process(self) -> None:
        """Keep the exporter in this process (call in a pool's worker or a cluster task)."""
        if self.own_processes:
            importlib.import_module(self.module).WORKERS = 1


OUTPUT_FORMATS: tuple[OutputFormat, ...] = (
    OutputFormat(
        "csv",
        "per-interval tables, summaries and studies as CSV, with summary.json",
        "roadload.exporters.tables",
        "write_tables",
        own_processes=True,
        cost=0.02,
    ),
    OutputFormat(
        "xlsx",
        "the live workbook: formulas that follow an edited input",
        "roadload.exporters.workbook",
        "write_workbook",
        check="check_limits",
        heavy=True,
        cost=0.5,
    ),
    OutputFormat(
        "pdf",
        "the design-review report, PDF/A-3b with the inputs attached",
        "roadload.exporters.pdf",
        "write_pdf",
        heavy=True,
        own_processes=True,
        steps=("figures", "layout"),
        imports=("weasyprint",),
    ),
)
"""Every format, in the order a run writes them."""

FORMATS: tuple[str, ...] = tuple(f.name for f in OUTPUT_FORMATS)
BY_NAME: dict[str, OutputFormat] = {f.name: f for f in OUTPUT_FORMATS}


@contextlib.contextmanager
def in_one_process(formats) -> Iterator[None]:
    """The formats' exporters start no process of their own in the body (``-j 1``: one
    process does everything); their module's ``WORKERS`` is put back after."""
    modules = [
        importlib.import_module(BY_NAME[f].module) for f in formats if BY_NAME[f].own_processes
    ]
    saved = [m.WORKERS for m in modules]
    for f in formats:
        BY_NAME[f].run_in_one_process()
    try:
        yield
    finally:
        for module, workers in zip(modules, saved, strict=True):
            module.WORKERS = workers


def settle_process(formats) -> None:
    """Import what the formats' exporters use, then :func:`roadload.heap.settle` this
    process (once): for a process that is about to write reports (the CLI's, a pool's
    worker), not for a library's caller.

    An exporter that cannot be imported here (WeasyPrint without Pango, say) is left
    to fail where it is used, as before: each scenario that asks for its format gets
    the error, and the other formats are written.
    """
    for f in formats:
        for name in (BY_NAME[f].module, *BY_NAME[f].imports):
            with contextlib.suppress(ImportError, OSError):
                importlib.import_module(name)
    heap.settle()
