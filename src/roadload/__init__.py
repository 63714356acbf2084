"""roadload: backward-facing road-load and fuel-consumption analysis over drive cycles.

The library API, which the ``report`` command is a thin layer over::

    import roadload
    scenario = roadload.load_scenario("scenarios/paper_table1.yaml")
    result = roadload.run_scenario(scenario)
    result.summary                      # one row per vehicle and cycle
    result.table("ref-1200", "wltc_class3b")   # the per-interval table
    roadload.write_report(result, "reports")
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("roadload")
except PackageNotFoundError:  # running from a checkout without installing
    __version__ = "0.0.0+unknown"

from .cycles import Cycle, Phase, cycle_from_breakpoints, load_builtin, read_cycle_file  # noqa: E402
from .engine import interval_table  # noqa: E402
from .errors import CycleError, RoadloadError, ScenarioError  # noqa: E402
from .report import write_report  # noqa: E402
from .run import ScenarioResult, run_scenario  # noqa: E402
from .scenario import Scenario, Vehicle, load_scenario, parse_scenario  # noqa: E402

__all__ = [
    "Cycle",
    "CycleError",
    "Phase",
    "RoadloadError",
    "Scenario",
    "ScenarioError",
    "ScenarioResult",
    "Vehicle",
    "__version__",
    "cycle_from_breakpoints",
    "interval_table",
    "load_builtin",
    "load_scenario",
    "parse_scenario",
    "read_cycle_file",
    "run_scenario",
    "write_report",
]
