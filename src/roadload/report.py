"""Write every report of a scenario into ``<out>/<scenario-id>/``, all or nothing."""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections.abc import Callable, Sequence
from datetime import UTC, datetime
from pathlib import Path

from .errors import InputFileError, UsageError
from .formats import BY_NAME, FORMATS
from .inputs import sha256_of
from .naming import safe_name
from .reportdir import ReportFolder, check_target, open_folder
from .run import ScenarioResult
from .scenario import Scenario
from .version import __version__


def build_time() -> datetime:
    """The build date printed in reports: SOURCE_DATE_EPOCH when set (reproducible builds)."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch:
        try:
            return datetime.fromtimestamp(int(epoch), tz=UTC)
        except ValueError:
            raise UsageError(
                f"SOURCE_DATE_EPOCH must be an integer (seconds since 1970), got {epoch!r}"
            ) from None
    return datetime.now(tz=UTC).replace(microsecond=0)


def report_context(result: ScenarioResult) -> dict:
    """What every exporter may print about the run.

    ``version`` (the tool's), ``inputs`` (a list of ``{file, path, sha256}``:
    ``file`` as shown, relative to the scenario's folder; ``path`` to read it)
    and ``build_time`` (an aware datetime, from SOURCE_DATE_EPOCH when set).
    """
    return scenario_context(result.scenario)


def scenario_context(scenario: Scenario) -> dict:
    """:func:`report_context` before the run: it needs only the scenario's files."""
    base = scenario.path.parent if scenario.path else Path.cwd()
    inputs = []
    for f in scenario.input_files:
        try:
            shown = str(Path(f).resolve().relative_to(base.resolve()))
        except ValueError:
            shown = str(f)
        try:
            digest = sha256_of(f)
        except OSError as exc:
            raise InputFileError(
                f, None, f"cannot be read any more ({exc.strerror}); was it moved during the run?"
            ) from None
        inputs.append({"file": shown, "path": str(f), "sha256": digest})
    return {"version": __version__, "inputs": inputs, "build_time": build_time()}


def normalise_formats(formats: str | Sequence[str] | None) -> tuple[str, ...]:
    """Formats as a tuple in :data:`FORMATS` order; a single string is one format."""
    if formats is None:
        return FORMATS
    if isinstance(formats, str):
        formats = [formats]
    formats = list(formats)
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise UsageError(
            f"unknown format(s) {', '.join(map(repr, unknown))}; known: {', '.join(FORMATS)}"
            if unknown
            else "no format given; known: " + ", ".join(FORMATS)
        )
    return tuple(f for f in FORMATS if f in formats)


def target_folder(out_root: str | Path, scenario_id: str) -> Path:
    """The folder a scenario's reports go to: ``out_root/<safe scenario id>``."""
    return Path(out_root) / safe_name(scenario_id)


def preflight(scenario: Scenario, out_root: str | Path, formats=FORMATS) -> None:
    """Checks that need no computation, made before a run's work: the target folder
    may be written, and each format can hold the scenario (a cycle longer than a
    workbook sheet cannot go to xlsx). Raises a :class:`RoadloadError`."""
    formats = normalise_formats(formats)
    check_target(target_folder(out_root, scenario.id), scenario.input_files)
    for name in formats:
        check = BY_NAME[name].check_function()
        if check is not None:
            check(scenario)


def _run_id(context: dict, formats: Sequence[str]) -> str:
    """A run's id: a hash of what it was built from, so equal builds get equal manifests."""
    key = json.dumps(
        [context["version"], context["build_time"].isoformat(), list(formats), context["inputs"]],
        sort_keys=True,
    )
    return hashlib.sha256(key.encode()).hexdigest()[:16]


def _files_below(folder: Path) -> set[str]:
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}


def write_report(
    result: ScenarioResult,
    out_root: str | Path,
    formats: str | Sequence[str] = FORMATS,
    on_format: Callable[[str], None] | None = None,
    on_step: Callable[[str, str], None] | None = None,
) -> Path:
    """Write the chosen formats for a scenario; returns the scenario's folder.

    The folder's rules (:mod:`roadload.reportdir`): roadload replaces only files it
    wrote; the formats not asked for keep their files; everything is built in a
    hidden staging folder and moved into place only when every exporter has
    succeeded, so a failure or a kill leaves the folder as it was or complete.
    ``on_format`` is told of each format as its writing starts, ``on_step`` of each
    step of a format that has steps, as ``(format, step)``: ``("pdf", "figures")``
    (for progress; :attr:`~roadload.formats.OutputFormat.steps`).
    """
    formats = normalise_formats(formats)
    context = report_context(result)
    with open_report_folder(result.scenario, out_root) as folder:
        context["stale"] = folder.stale(formats, context["inputs"], context["version"])
        with folder.stage() as stage:
            produced = build_files(result, stage, formats, context, on_format, on_step)
            commit_files(folder, stage, produced, context, formats)
    return folder.target


def open_report_folder(scenario: Scenario, out_root: str | Path):
    """The scenario's report folder, checked, created if need be and locked (a context
    manager yielding a :class:`~roadload.reportdir.ReportFolder`)."""
    return open_folder(target_folder(out_root, scenario.id), scenario.id, scenario.input_files)


def build_files(
    result: ScenarioResult,
    dest: Path,
    formats: Sequence[str],
    context: dict,
    on_format: Callable[[str], None] | None = None,
    on_step: Callable[[str, str], None] | None = None,
) -> dict[str, list[str]]:
    """Run each format's exporter into the folder ``dest``; the relative names each wrote.

    ``context`` is :func:`report_context`'s, with ``stale`` from the report folder.
    ``on_format`` and ``on_step`` as :func:`write_report`'s.
    """
    produced: dict[str, list[str]] = {}
    for fmt in formats:
        spec = BY_NAME[fmt]
        if on_format is not None:
            on_format(fmt)
        told = {}
        if spec.steps and on_step is not None:
            told["on_step"] = functools.partial(on_step, fmt)
        before = _files_below(dest)
        spec.writer_function()(result, dest, context, **told)
        produced[fmt] = sorted(_files_below(dest) - before)
    return produced


def commit_files(
    folder: ReportFolder,
    stage: Path,
    produced: dict[str, list[str]],
    context: dict,
    formats: Sequence[str],
) -> None:
    """Move the files :func:`build_files` staged into place, as one run of the manifest."""
    run = {
        "built": context["build_time"].isoformat(),
        "tool_version": context["version"],
        "formats": list(formats),
        "inputs": [{"file": i["file"], "sha256": i["sha256"]} for i in context["inputs"]],
    }
    folder.commit(stage, produced, _run_id(context, formats), run)
