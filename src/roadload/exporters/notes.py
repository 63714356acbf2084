"""What every exporter says about a run's problems, worded once.

The PDF, the workbook and ``summary.json`` show the same cycle facts,
warnings, failed studies and stale files; the sentences and the order live
here so that the three never disagree.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import UNNAMED_SCENARIO
from ..problems import InputWarning, StudyFailure
from ..run import ScenarioResult
from ..study_results import StudyResult

REPORT_BUGS = "this is a bug in roadload: please report it with the scenario file"


def shown_file(file, scenario_path) -> str:
    """A file as a reader finds it: relative to the scenario's folder when inside it."""
    if file is None:
        return UNNAMED_SCENARIO
    base = Path(scenario_path).parent if scenario_path is not None else Path.cwd()
    try:
        return str(Path(file).resolve().relative_to(base.resolve()))
    except ValueError:
        return str(file)


def warning_place(warning: InputWarning, scenario_path) -> str:
    """Where a warning is: its file (relative) and the field or cycle in it."""
    parts = [shown_file(warning.file, scenario_path)]
    if warning.where:
        parts.append(warning.where)
    return ": ".join(parts)


def failure_where(failure: StudyFailure) -> str:
    """``studies[0] field 'x'``: the study's place in the file and the field at fault.

    Validation names the key at fault (``field``), a run the field it varies
    (``field 'mass_kg'``); a bare key is quoted the same way.
    """
    where = f"studies[{failure.index}]"
    if not failure.field:
        return where
    bare = failure.field.isidentifier()
    return f"{where} field '{failure.field}'" if bare else f"{where} {failure.field}"


def failure_name(failure: StudyFailure) -> str:
    """``mass-sweep (sweep)``, or its place when the study has no id."""
    name = failure.id or failure.label
    return f"{name} ({failure.kind})" if failure.kind else name


def failure_text(failure: StudyFailure) -> str:
    """The sentence a report prints for a study that could not run."""
    head = f"Study {failure_name(failure)} could not run"
    if failure.internal:
        return (
            f"{head} because of an internal error ({REPORT_BUGS}): "
            f"{failure_where(failure)}: {failure.message}"
        )
    return f"{head}: {failure_where(failure)}: {failure.message}"


def ordered_studies(result: ScenarioResult) -> list[StudyResult | StudyFailure]:
    """The studies that ran and those that failed, in the scenario file's order.

    A :class:`StudyResult` carries no index: the studies that ran are those of
    ``scenario.studies`` that did not fail, in that order. A result beyond them
    (added by a caller) goes last.
    """
    failed = {f.index for f in result.failed_studies}
    indices = [i for i, _ in getattr(result.scenario, "studies", []) if i not in failed]
    keyed: list[tuple[float, int, StudyResult | StudyFailure]] = []
    for k, study in enumerate(result.studies):
        index = indices[k] if k < len(indices) else float("inf")
        keyed.append((index, 1, study))
    keyed += [(f.index, 0, f) for f in result.failed_studies]
    keyed.sort(key=lambda item: (item[0], item[1]))
    return [item[2] for item in keyed]


def stale_text(entry: dict) -> str:
    """One stale entry of the context: which files of another format are out of date."""
    files = ", ".join(str(f) for f in entry.get("files", [])) or "its files"
    fmt = str(entry.get("format", "")).upper() or "another format"
    built = entry.get("built")
    when = f", built {built}" if built else ""
    reason = entry.get("reason")
    why = f": {reason}" if reason else ""
    return f"The {fmt} beside this report ({files}{when}) is older than this run's inputs{why}."


def cycle_record(result: ScenarioResult, name: str) -> dict:
    """A cycle's facts with what is known of it (summary.json's ``cycles`` entries)."""
    cycle = next((c for c in result.scenario.cycles if c.name == name), None)
    facts = {k: _no_negative_zero(v) for k, v in result.cycle_facts[name].as_dict().items()}
    if cycle is None:
        return facts
    return {
        "title": cycle.title or cycle.name,
        "regulation": cycle.regulation,
        "source": cycle.source,
        "builtin": cycle.builtin,
        # a built-in cycle is known by its name: no install path in a reproducible file
        "file": None
        if cycle.builtin or cycle.path is None
        else shown_file(cycle.path, result.scenario.path),
        "speed_unit": cycle.speed_unit,
        "grade_column": cycle.grade_column,
        "published_distance_km": cycle.published_distance_km,
        **facts,
    }


FACT_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("samples", "samples", ""),
    ("duration_s", "duration", "s"),
    ("distance_km", "distance", "km"),
    ("top_speed_kmh", "top speed", "km/h"),
    ("max_accel_m_s2", "largest acceleration", "m/s2"),
    ("max_decel_m_s2", "largest deceleration", "m/s2"),
    ("grade_min", "lowest grade", "%"),
    ("grade_max", "highest grade", "%"),
)
"""The cycle facts as a table shows them: (attribute, label, unit); grades in percent."""


def _no_negative_zero(value):
    """-0.0 as 0.0 (a cycle that never brakes has a largest deceleration of -0.0)."""
    return value + 0.0 if isinstance(value, float) else value


def fact_value(facts, name: str) -> float | int:
    """A fact in the unit of :data:`FACT_COLUMNS` (grades as percent)."""
    value = _no_negative_zero(getattr(facts, name))
    return value * 100.0 + 0.0 if name.startswith("grade_") else value


__all__ = [
    "FACT_COLUMNS",
    "cycle_record",
    "fact_value",
    "failure_text",
    "ordered_studies",
    "stale_text",
    "warning_place",
]
