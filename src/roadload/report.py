"""Write every report of a scenario into ``<out>/<scenario-id>/``, all or nothing."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from . import __version__
from .exporters.tables import write_tables
from .output import safe_name, staged_directory
from .run import ScenarioResult
from .scenario import sha256_of

Exporter = Callable[[ScenarioResult, Path, dict], list[Path]]


def _exporters() -> dict[str, Exporter]:
    out: dict[str, Exporter] = {"csv": write_tables}
    return out


FORMATS = ("csv",)
"""Output formats ``report`` knows, in the order they are written."""


def report_context(result: ScenarioResult) -> dict:
    """What every exporter may print about the run: tool version, inputs and checksums."""
    scenario = result.scenario
    base = scenario.path.parent if scenario.path else Path.cwd()
    inputs = []
    for f in scenario.input_files:
        try:
            shown = str(Path(f).resolve().relative_to(base.resolve()))
        except ValueError:
            shown = str(f)
        inputs.append({"file": shown, "sha256": sha256_of(f)})
    return {"version": __version__, "inputs": inputs}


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
