"""The plan of a workbook: every name and formula, decided before a file is opened."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...columns import REFERENCE_FIELDS, SUMMARY_FIELDS
from ...errors import ExportError
from ...run import ScenarioResult
from .formulas import (
    REFERENCE_INPUTS,
    SUMMARY_FORMULAS,
    TEXT_FIELDS,
    CompiledColumn,
    compile_columns,
)
from .layout import defined_names, sheet_names

PhaseRows = tuple[str, float, float, int | None, int | None]
"""(phase, start_s, end_s, first 0-based table row, last row) of one phase."""


@dataclass
class DataSheet:
    """One vehicle x cycle sheet to write."""

    sheet: str
    vehicle_id: str
    vehicle_name: str
    cycle_name: str
    cycle_title: str
    columns: list[CompiledColumn]
    n_rows: int
    phase_rows: list[PhaseRows]
    """(phase, start_s, end_s, first 0-based table row, last row) per phase."""
    end_s: float = 0.0
    """Time of the cycle's last sample [s]: where the charts' time axes end."""
    battery: bool = False
    """The vehicle's mild hybrid has a battery: its energy gets a chart."""


def phase_rows(table, cycle, where: str) -> list[PhaseRows]:
    """The rows of each of the cycle's phases in its table (None, None: no samples)."""
    codes = table["phase"].cat.codes.to_numpy()
    out = []
    for k, ph in enumerate(cycle.phases):
        rows = np.flatnonzero(codes == k)
        if rows.size == 0:
            out.append((ph.name, ph.start_s, ph.end_s, None, None))
            continue
        first, last = int(rows[0]), int(rows[-1])
        if last - first + 1 != rows.size:
            raise ExportError(f"{where}: the rows of phase {ph.name!r} are not contiguous")
        out.append((ph.name, ph.start_s, ph.end_s, first, last))
    return out


def _has_battery(vehicle) -> bool:
    m = vehicle.models.get("recovery")
    return m is not None and m.name == "battery"


def plan_sheets(result: ScenarioResult) -> tuple[dict[str, dict[str, str]], list[DataSheet]]:
    """Defined names and the vehicle x cycle sheets; raises ExportError before writing."""
    vehicles = list(result.vehicles.values())
    cycles = result.scenario.cycles
    names = defined_names([v.id for v in vehicles])
    pairs = [(v, c) for v in vehicles for c in cycles]
    sheets = sheet_names([(v.id, c.name) for v, c in pairs])
    compiled = {v.id: compile_columns(v, names[v.id]) for v in vehicles}
    plans = []
    for (vehicle, cycle), sheet in zip(pairs, sheets, strict=True):
        table = result.table(vehicle.id, cycle.name)
        where = f"vehicle {vehicle.id!r} on cycle {cycle.name!r}"
        plan = DataSheet(
            sheet=sheet,
            vehicle_id=vehicle.id,
            vehicle_name=vehicle.name,
            cycle_name=cycle.name,
            cycle_title=cycle.title,
            columns=compiled[vehicle.id],
            n_rows=len(table),
            phase_rows=phase_rows(table, cycle, where),
            end_s=float(table["time_s"].iloc[-1]) if len(table) else 0.0,
            battery=_has_battery(vehicle),
        )
        plans.append(plan)
    missing = [
        f.name
        for f in (*SUMMARY_FIELDS, *REFERENCE_FIELDS)
        if f.name not in SUMMARY_FORMULAS
        and f.name not in REFERENCE_INPUTS
        and f.name not in TEXT_FIELDS
    ]
    if missing:
        raise ExportError(f"summary field(s) {', '.join(missing)} have no workbook formula")
    return names, plans
