"""The Parameters sheet: every input of the formulas, one column per vehicle.

Each value is a defined name (``ref_1200_mass_kg``, ``g_m_s2``...), and these
cells are the only inputs the formulas read. The numbers, models and labels
are those the engine used (:attr:`roadload.run.ScenarioResult.vehicles`, with
the labels of :mod:`roadload.models`).
"""

from __future__ import annotations

from xlsxwriter.utility import xl_col_to_name

from ...models import ALL_VEHICLE_PARAMETERS
from ...resolved import VehicleInputs, constant_rows
from ...run import ScenarioResult
from .formats import Formats, fit_row, print_setup, write_strings
from .layout import PARAM_FIRST_VEHICLE_COL

PARAM_VEHICLE_WIDTH = 24
"""Width of a vehicle's column on the Parameters sheet [characters]."""
HEADINGS = ["Parameter", "Symbol", "Unit", "Equation", "Field"]


def model_text(vehicle: VehicleInputs, aspect: str) -> str:
    """``name: summary`` of the vehicle's model of ``aspect`` (or of the one replacing it)."""
    model = vehicle.models.get(aspect)
    if model is None:
        model = next(m for m in vehicle.models.values() if aspect in m.replaces)
    return f"{model.name}: {model.summary}"


def _text_rows(vehicles: list[VehicleInputs]):
    """(label, symbol, unit, equation, field, one text per vehicle) of the text rows."""
    return [
        ("Vehicle name", "", "", "", "name", [v.name for v in vehicles]),
        (
            "Rolling-resistance model",
            "f_r",
            "",
            "Eq. (3)/(4)",
            "rolling_resistance",
            [model_text(v, "rolling_resistance") for v in vehicles],
        ),
        (
            "Rotating-mass model",
            "gamma",
            "",
            "Eq. (7)/(8), (22)",
            "rotating_masses",
            [model_text(v, "rotating_masses") for v in vehicles],
        ),
        ("Fuel", "", "", "", "fuel", [v.fuel_name for v in vehicles]),
        ("Fuel data source", "", "", "", "fuel.source", [v.fuel_source for v in vehicles]),
    ]


def write_parameters(wb, ws, f: Formats, result: ScenarioResult, names) -> None:
    """The vehicles' parameters, the scenario constants and the defined-name prefixes."""
    vehicles = list(result.vehicles.values())
    last_col = PARAM_FIRST_VEHICLE_COL + len(vehicles) - 1
    ws.set_column(0, 0, 36)
    ws.set_column(1, 2, 10)
    ws.set_column(3, 3, 16)
    ws.set_column(4, 4, 22)
    ws.set_column(PARAM_FIRST_VEHICLE_COL, last_col, PARAM_VEHICLE_WIDTH)
    ws.write_string(0, 0, "Parameters: the inputs of every formula", f.title)
    ws.write_string(
        1,
        0,
        "Change a yellow cell and the workbook follows. Each value is a defined name "
        "(column 'defined name' = <vehicle prefix>_<field>).",
        f.sub,
    )
    row = 3
    write_strings(ws, row, 0, HEADINGS, f.head)
    for j, v in enumerate(vehicles):
        ws.write_string(row, PARAM_FIRST_VEHICLE_COL + j, v.id, f.head)
    row += 1
    for label, sym, unit, eq, field, texts in _text_rows(vehicles):
        fit_row(ws, row, [(t, PARAM_VEHICLE_WIDTH) for t in texts])
        write_strings(ws, row, 0, [label, sym, unit, eq, field])
        write_strings(ws, row, PARAM_FIRST_VEHICLE_COL, texts, f.wrap)
        row += 1
    for p in ALL_VEHICLE_PARAMETERS:
        write_strings(ws, row, 0, [p.label, p.symbol, p.unit, p.equation, p.name])
        for j, v in enumerate(vehicles):
            if p.name not in v.parameters:
                continue
            col = PARAM_FIRST_VEHICLE_COL + j
            ws.write_number(row, col, v.parameters[p.name], f.input)
            wb.define_name(names[v.id][p.name], f"=Parameters!${xl_col_to_name(col)}${row + 1}")
        row += 1
    row = _write_constants(wb, ws, f, row + 1, result.constants)
    ws.write_string(row, 0, "Defined names", f.head)
    row += 1
    for v in vehicles:
        ws.write_string(row, 0, v.id)
        ws.write_string(row, 1, f"{names[v.id]['mass_kg'].removesuffix('_mass_kg')}_<field>")
        row += 1
    ws.freeze_panes(4, PARAM_FIRST_VEHICLE_COL)
    print_setup(ws, row, max(last_col, PARAM_FIRST_VEHICLE_COL), pages_tall=1)


def _write_constants(wb, ws, f: Formats, row: int, constants: dict[str, float]) -> int:
    """The scenario constants, each a defined name of its own; returns the row after a gap."""
    ws.write_string(row, 0, "Scenario constants", f.head)
    ws.write_string(row, PARAM_FIRST_VEHICLE_COL, "value", f.head)
    row += 1
    letter = xl_col_to_name(PARAM_FIRST_VEHICLE_COL)
    for p, value in constant_rows(constants):
        write_strings(ws, row, 0, [p.label, p.symbol, p.unit, p.equation, p.name])
        ws.write_number(row, PARAM_FIRST_VEHICLE_COL, value, f.input)
        wb.define_name(p.name, f"=Parameters!${letter}${row + 1}")
        row += 1
    return row + 1
