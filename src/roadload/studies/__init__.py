"""Studies: sweeps, model comparisons, the inverse problem (Section 6), reference series.

Each study of a scenario becomes a :class:`roadload.study_results.StudyResult`
of its kind (a table and typed details). A study that cannot run raises
:class:`StudyError`, whose message names the scenario file, the study and the
field; the scenario's other results and studies are unaffected.

One module per kind: :mod:`.sweep`, :mod:`.model_study`, :mod:`.solve` and
:mod:`.compare`; what they share (the fields a study may vary, the errors) is
in :mod:`.common`.
"""

from __future__ import annotations

from ..parameters import constant_parameters
from ..problems import StudyFailure
from ..scenario import Scenario
from ..study_results import StudyResult
from .common import (
    FIELDS,
    FIGURES,
    MAX_VALUES,
    StudyError,
    column_of,
    resolve_field,
    with_field,
)
from .compare import (
    REFERENCE_SIGNALS,
    TORQUE_COLUMN,
    comparison_statistics,
    moving_average,
    read_reference_series,
    run_compare,
)
from .model_study import describe_model, run_models
from .solve import run_solve
from .sweep import run_sweep, sweep_rows

RUNNERS = {"sweep": run_sweep, "models": run_models, "solve": run_solve, "compare": run_compare}


def run_studies(scenario: Scenario) -> tuple[list[StudyResult], list[StudyFailure]]:
    """Every valid study of the scenario, and the failures (validation's first)."""
    results, failures = [], list(scenario.study_errors)
    for index, study in scenario.studies:
        try:
            results.append(RUNNERS[study.kind](scenario, index, study))
        except StudyError as exc:
            failures.append(exc.failure)
        except Exception as exc:  # a bug: say which study, keep the others
            failures.append(
                StudyFailure(
                    index,
                    study.id,
                    study.kind,
                    study.title,
                    scenario.path,
                    None,
                    f"internal error {type(exc).__name__}: {exc}",
                    internal=True,
                )
            )
    failures.sort(key=lambda f: f.index)
    return results, failures


__all__ = [
    "FIELDS",
    "FIGURES",
    "MAX_VALUES",
    "REFERENCE_SIGNALS",
    "RUNNERS",
    "TORQUE_COLUMN",
    "StudyError",
    "StudyResult",
    "column_of",
    "comparison_statistics",
    "constant_parameters",
    "describe_model",
    "moving_average",
    "read_reference_series",
    "resolve_field",
    "run_compare",
    "run_models",
    "run_solve",
    "run_studies",
    "run_sweep",
    "sweep_rows",
    "with_field",
]
