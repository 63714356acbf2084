"""roadload: backward-facing road-load and fuel-consumption analysis over drive cycles.

The library API, which the ``report`` command is a thin layer over::

    import roadload
    scenario = roadload.load_scenario("scenarios/paper_table1.yaml")
    result = roadload.run_scenario(scenario)
    result.summary                      # one row per vehicle and cycle
    result.table("ref-1200", "wltc")    # the per-interval table (aliases will do)
    scenario = roadload.parse_scenario({"scenario": "s", ...}, base_dir=".")  # a mapping
    scenario = roadload.read_scenario("edited.xlsx")  # any scenario file: YAML or a workbook
    roadload.write_report(result, "reports")
"""

from .cycles import (
    Cycle,
    Phase,
    cycle_from_breakpoints,
    cycle_from_frame,
    load_builtin,
    read_cycle_file,
)
from .engine import interval_table
from .errors import CycleError, RoadloadError, ScenarioError, UnknownResultError
from .report import write_report
from .run import ScenarioResult, run_scenario
from .scenario import (
    Scenario,
    Vehicle,
    field_limits,
    load_scenario,
    parse_scenario,
)
from .version import __version__
from .workbooks import read_scenario

__all__ = [
    "Cycle",
    "CycleError",
    "Phase",
    "RoadloadError",
    "Scenario",
    "ScenarioError",
    "ScenarioResult",
    "UnknownResultError",
    "Vehicle",
    "__version__",
    "cycle_from_breakpoints",
    "cycle_from_frame",
    "field_limits",
    "interval_table",
    "load_builtin",
    "load_scenario",
    "parse_scenario",
    "read_scenario",
    "read_cycle_file",
    "run_scenario",
    "write_report",
]
