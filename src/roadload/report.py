"""Write every report of a scenario into ``<out>/<scenario-id>/``, all or nothing."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from datetime import UTC, datetime
from pathlib import Path

from . import __version__
from .exporters.tables import write_tables
from .output import safe_name, staged_directory
from .run import ScenarioResult
from .scenario import sha256_of

Exporter = Callable[[ScenarioResult, Path, dict], list[Path]]


def _write_workbook(result, folder, context):
    from .exporters.workbook import write_workbook  # heavy import, only when asked for

    return write_workbook(result, folder, context)


def _write_pdf(result, folder, context):
    from .exporters.pdf import write_pdf  # heavy import, only when asked for

    return write_pdf(result, folder, context)


def _exporters() -> dict[str, Exporter]:
    return {"csv": write_tables, "xlsx": _write_workbook, "pdf": _write_pdf}


FORMATS = ("csv", "xlsx", "pdf")
"""Output formats ``report`` knows, in the order they are written (csv also writes JSON)."""


def build_time() -> datetime:
    """The build date printed in reports: SOURCE_DATE_EPOCH when set (reproducible builds)."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch:
        try:
            return datetime.fromtimestamp(int(epoch), tz=UTC)
        except ValueError:
            raise ValueError(f"SOURCE_DATE_EPOCH must be an integer, got {epoch!r}") from None
    return datetime.now(tz=UTC).replace(microsecond=0)


def report_context(result: ScenarioResult) -> dict:
    """What every exporter may print about the run.

    ``version`` (the tool's), ``inputs`` (a list of ``{file, path, sha256}``:
    ``file`` as shown, relative to the scenario's folder; ``path`` to read it)
    and ``build_time`` (an aware datetime, from SOURCE_DATE_EPOCH when set).
    """
    scenario = result.scenario
    base = scenario.path.parent if scenario.path else Path.cwd()
    inputs = []
    for f in scenario.input_files:
        try:
            shown = str(Path(f).resolve().relative_to(base.resolve()))
        except ValueError:
            shown = str(f)
        inputs.append({"file": shown, "path": str(f), "sha256": sha256_of(f)})
    return {"version": __version__, "inputs": inputs, "build_time": build_time()}


def write_report(result: ScenarioResult, out_root: Path, formats: Sequence[str] = FORMATS) -> Path:
    """Write the chosen formats for a scenario; returns the scenario's folder.

    Everything is built in a hidden staging folder that replaces
    ``out_root/<scenario-id>`` only when all exporters have succeeded.
    """
    exporters = _exporters()
    unknown = [f for f in formats if f not in exporters]
    if unknown:
        raise ValueError(f"unknown format(s) {unknown}; known: {', '.join(exporters)}")
    target = Path(out_root) / safe_name(result.scenario.id)
    context = report_context(result)
    with staged_directory(target) as stage:
        for fmt in formats:
            exporters[fmt](result, stage, context)
    return target
