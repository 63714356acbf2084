"""A small scenario with every kind of problem a report must show, for the exporter tests.

A 10 s cycle that jumps to 20 km/h in one second (acceleration warning), a
100 kg vehicle (mass warning), and three studies: the first and the third
cannot run (an unknown field, a solve without a crossing), the second runs.
:func:`problem_result` adds an internal failure as a fourth study.
"""

from __future__ import annotations

from dataclasses import replace

import roadload
from conftest import TABLE1_VEHICLE, scenario_yaml
from roadload.problems import StudyFailure

STUDIES = """
studies:
  - {id: mass-sweep, kind: sweep, title: Broken sweep, field: x, values: [1000, 1200]}
  - {id: ok-sweep, kind: sweep, title: Working sweep, field: mass_kg, values: [1000, 1200]}
  - {id: bad-solve, kind: solve, title: Unsolvable, vehicle: ref-1200, field: mass_kg,
     cycle: jump, figure: fuel_l_100km, target: 0.01, bounds: [500, 3000]}
"""
ONLY_FAILING = """
studies:
  - {id: mass-sweep, kind: sweep, title: Broken sweep, field: x, values: [1000, 1200]}
"""
CYCLES = "[{name: jump, breakpoints: [[0, 0], [1, 20], [5, 20], [10, 0]]}]"
LIGHT = TABLE1_VEHICLE.replace("mass_kg: 1200", "mass_kg: 100")
STALE = [
    {
        "format": "pdf",
        "files": ["problems.pdf"],
        "built": "2026-12-15T14:00:00+00:00",
        "reason": "built from other inputs (problems.yaml changed)",
    }
]
INTERNAL = StudyFailure(
    3, "exploder", "models", "Exploding models", None, None, "internal error KeyError: 'x'", True
)


def problem_text(studies: str = STUDIES) -> str:
    return scenario_yaml(cycles=CYCLES, vehicles=LIGHT, extra=studies).replace(
        "scenario: test", "scenario: problems"
    )


def problem_result(path=None, studies: str = STUDIES, internal: bool = True):
    """The run of the problem scenario (from ``path`` when given, else from text)."""
    if path is not None:
        path.write_text(problem_text(studies), encoding="utf-8")
        scenario = roadload.load_scenario(path)
    else:
        scenario = roadload.parse_scenario(problem_text(studies), None)
    result = roadload.run_scenario(scenario)
    if internal:
        result.failed_studies.append(replace(INTERNAL, file=scenario.path))
    return result
