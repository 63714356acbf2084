"""The Parameters sheet: every input of the formulas, one column per vehicle.

Each value is a defined name (``ref_1200_mass_kg``, ``g_m_s2``...), and these
cells are the only inputs the formulas read. The numbers, models and labels
are those the engine used (:attr:`roadload.run.ScenarioResult.vehicles`, with
the labels of :mod:`roadload.models`).

* every numeric input has data validation with the schema's range
  (:mod:`.validation`);
* each vehicle's rolling-resistance and rotating-mass model is a dropdown cell
  (the list of the registry's models, below the constants); the row under it
  holds the chosen model's number, which the model-dependent columns CHOOSE by;
* a vehicle that inherits shows the parameters it takes from its parent as
  formulas of the parent's cells (grey), its own values as inputs (orange edge).
"""

from __future__ import annotations

from xlsxwriter.utility import xl_col_to_name

from ...models import ASPECTS, MODELS, REPORTED_VEHICLE_PARAMETERS, Parameter, of_aspect
from ...resolved import VehicleInputs, constant_rows
from ...run import ScenarioResult
from .formats import Formats, fit_row, print_setup, write_strings
from .input_cells import cell_parameters, model_number, switchable
from .layout import PARAM_FIRST_VEHICLE_COL, index_key, model_key, model_list_name
from .validation import list_rule, number_rule

PARAM_VEHICLE_WIDTH = 24
"""Width of a vehicle's column on the Parameters sheet [characters]."""
HEADINGS = ["Parameter", "Symbol", "Unit", "Equation", "Field"]
LEGEND = (
    "Yellow: an input (typed values are checked against the scenario schema's range). "
    "Orange edge: a variant's own value, overriding its parent. Grey: inherited, a formula "
    "of the parent's cell (change the parent and the variant follows; type a number to "
    "override). Blue: a model choice (dropdown); the formulas follow it."
)


def model_text(vehicle: VehicleInputs, aspect: str) -> str:
    """``name: summary`` of the vehicle's model of ``aspect`` (or of the one replacing it)."""
    model = vehicle.models.get(aspect)
    if model is None:
        model = next(m for m in vehicle.models.values() if aspect in m.replaces)
    return f"{model.name}: {model.summary}"


def _equation_text(p: Parameter) -> str:
    """The paper's equation that reads ``p``, with the model's formula where it has one."""
    owner = next((m for m in MODELS if p in m.parameters), None)
    if owner is not None and owner.aspect != "road_terms":
        return f"{owner.name} model, {owner.summary}"
    return f"Used in {p.equation}" if p.equation else "Input of the method"


class _Cells:
    """Where each vehicle's parameter cells are: {vehicle id: {parameter: A1 cell}}."""

    def __init__(self, vehicles: list[VehicleInputs]):
        self.vehicles = vehicles
        self.cells = {v.id: cell_parameters(v) for v in vehicles}
        self.by_id = {v.id: v for v in vehicles}

    def inherits(self, v: VehicleInputs, name: str) -> bool:
        """Whether the vehicle's cell of ``name`` is a formula of its parent's."""
        parent = self.by_id.get(v.parent) if v.parent else None
        if parent is None or name not in self.cells[parent.id]:
            return False
        return name in v.inherited or name not in v.parameters

    def value(self, v: VehicleInputs, name: str) -> float | None:
        """The cell's value (for an inherited cell: the parent's, followed up the chain)."""
        if name in v.parameters:
            return v.parameters[name]
        if self.inherits(v, name):
            return self.value(self.by_id[v.parent], name)
        return self.cells[v.id][name]


def _write_model_rows(wb, ws, f: Formats, row: int, vehicles, names, state) -> int:
    """Per aspect: the dropdown row and the chosen model's number; returns the next row.

    (Constant-memory mode: each row is written whole before the next one.)
    """
    for aspect in ("rolling_resistance", "rotating_masses"):
        title = f"{ASPECTS[aspect].title} model"
        eq = "Eq. (3)/(4)" if aspect == "rolling_resistance" else "Eq. (7)/(8), (22)"
        write_strings(ws, row, 0, [title, "", "", eq, model_key(aspect)])
        live = [(j, v) for j, v in enumerate(vehicles) if aspect in switchable(v)]
        for j, v in enumerate(vehicles):
            if aspect not in switchable(v):
                ws.write_string(row, PARAM_FIRST_VEHICLE_COL + j, model_text(v, aspect), f.wrap)
        live_ids = {v.id for _, v in live}
        for j, v in live:
            col = PARAM_FIRST_VEHICLE_COL + j
            name = names[v.id][model_key(aspect)]
            chosen = v.models[aspect].name
            if aspect in v.inherited_models and v.parent in live_ids:
                # the parent's choice until the variant picks its own from the list
                parent_cell = names[v.parent][model_key(aspect)]
                ws.write_formula(row, col, f"={parent_cell}", f.choice, chosen)
                state.add(name, "model", "inherited", chosen, vehicle=v.id, aspect=aspect,
                          parent=parent_cell)  # fmt: skip
            else:
                ws.write_string(row, col, chosen, f.choice)
                # a variant may follow its parent's choice again (=parent's cell)
                parent = names[v.parent][model_key(aspect)] if v.parent in live_ids else None
                state.add(name, "model", "value", chosen, vehicle=v.id, aspect=aspect,
                          parent=parent)  # fmt: skip
            wb.define_name(name, f"=Parameters!${xl_col_to_name(col)}${row + 1}")
            message = (
                f"The {ASPECTS[aspect].title.lower()} model of {v.id}; the list below the "
                "constants gives each model's equation. Every column that depends on it "
                "recomputes."
            )
            rule = list_rule(model_list_name(aspect), title, message)
            ws.data_validation(row, col, row, col, rule)
        row += 1
        write_strings(ws, row, 0, [f"{title}: its number in the list"], f.sub)
        ws.write_string(row, 4, index_key(aspect), f.sub)
        for j, v in live:
            col = PARAM_FIRST_VEHICLE_COL + j
            letter = xl_col_to_name(col)
            formula = f"=MATCH({letter}{row},{model_list_name(aspect)},0)"
            ws.write_formula(row, col, formula, f.sub, model_number(v, aspect))
            wb.define_name(names[v.id][index_key(aspect)], f"=Parameters!${letter}${row + 1}")
        row += 1
    return row


def _write_parameter_row(wb, ws, f: Formats, row: int, p: Parameter, cells: _Cells, names, state):
    write_strings(ws, row, 0, [p.label, p.symbol, p.unit, p.equation, p.name])
    quantity = f"{p.label} {p.symbol}"
    for j, v in enumerate(cells.vehicles):
        if p.name not in cells.cells[v.id]:
            continue
        col = PARAM_FIRST_VEHICLE_COL + j
        value = cells.value(v, p.name)
        name = names[v.id][p.name]
        if cells.inherits(v, p.name):
            parent_cell = names[v.parent][p.name]
            # a parent's empty cell reads as 0
            fmt = f.inherited if value is not None else f.inherited_empty
            ws.write_formula(row, col, f"={parent_cell}", fmt, 0 if value is None else value)
            title = f"{p.symbol} (from {v.parent})"
            state.add(name, "parameter", "inherited", value, vehicle=v.id, parameter=p.name,
                      parent=parent_cell)  # fmt: skip
        else:
            fmt = f.override if v.parent and p.name in v.parameters else f.input
            if value is None:
                ws.write_blank(row, col, None, fmt)
            else:
                ws.write_number(row, col, value, fmt)
            title = f"{p.symbol} of {v.id}"
            kind = "blank" if value is None else "value"
            # a variant's own value may be replaced by =<parent's cell> to follow it again
            parent = v.parent and p.name in cells.cells.get(v.parent, {})
            state.add(name, "parameter", kind, value, vehicle=v.id, parameter=p.name,
                      parent=names[v.parent][p.name] if parent else None)  # fmt: skip
        equation = _equation_text(p)
        if value is None:
            equation += "; required by that model: give it before choosing the model"
        ws.data_validation(
            row, col, row, col, number_rule(row, col, p.limit, title, quantity, equation)
        )
        wb.define_name(name, f"=Parameters!${xl_col_to_name(col)}${row + 1}")


_TEXT_ROLES = {"name": "vehicle_name"}
"""The role of a text row's cells in the source state: the name is an input, the rest
say what the scenario gave (read back unchanged)."""


def _write_text_row(wb, ws, f: Formats, row: int, label_key, vehicles, names, state) -> int:
    """One row of text cells, a vehicle's each a defined name; returns the next row."""
    label, key = label_key
    texts = [
        {"name": v.name, "inherits": v.parent or "", "fuel": v.fuel_name,
         "fuel_source": v.fuel_source}[key]
        for v in vehicles
    ]  # fmt: skip
    field = "fuel.source" if key == "fuel_source" else key
    fit_row(ws, row, [(t, PARAM_VEHICLE_WIDTH) for t in texts])
    write_strings(ws, row, 0, [label, "", "", "", field], f.wrap)
    for j, (v, text) in enumerate(zip(vehicles, texts, strict=True)):
        col = PARAM_FIRST_VEHICLE_COL + j
        if text:
            ws.write_string(row, col, text, f.input_text if key == "name" else f.wrap)
        elif key == "name":
            ws.write_blank(row, col, None, f.input_text)
        name = names[v.id][key]
        wb.define_name(name, f"=Parameters!${xl_col_to_name(col)}${row + 1}")
        state.add(name, _TEXT_ROLES.get(key, "text"), "text", text, vehicle=v.id, field=key)
    return row + 1


def write_parameters(wb, ws, f: Formats, result: ScenarioResult, names, state) -> None:
    """The vehicles' parameters and models, the constants, the model lists and the names."""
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
    ws.write_string(2, 0, LEGEND, f.sub)
    row = 3
    write_strings(ws, row, 0, HEADINGS, f.head)
    for j, v in enumerate(vehicles):
        ws.write_string(row, PARAM_FIRST_VEHICLE_COL + j, v.id, f.head)
    row += 1
    row = _write_text_row(wb, ws, f, row, ("Vehicle name", "name"), vehicles, names, state)
    row = _write_text_row(wb, ws, f, row, ("Inherits from", "inherits"), vehicles, names, state)
    row = _write_model_rows(wb, ws, f, row, vehicles, names, state)
    row = _write_text_row(wb, ws, f, row, ("Fuel", "fuel"), vehicles, names, state)
    row = _write_text_row(wb, ws, f, row, ("Fuel data source", "fuel_source"), vehicles, names,
                          state)  # fmt: skip
    cells = _Cells(vehicles)
    for p in REPORTED_VEHICLE_PARAMETERS:
        _write_parameter_row(wb, ws, f, row, p, cells, names, state)
        row += 1
    row = _write_constants(wb, ws, f, row + 1, result.constants, state)
    row = _write_model_lists(wb, ws, f, row)
    ws.write_string(row, 0, "Defined names", f.head)
    row += 1
    for v in vehicles:
        ws.write_string(row, 0, v.id)
        ws.write_string(row, 1, f"{names[v.id]['mass_kg'].removesuffix('_mass_kg')}_<field>")
        row += 1
    ws.freeze_panes(4, PARAM_FIRST_VEHICLE_COL)
    ws.repeat_rows(3)
    print_setup(ws, row, max(last_col, PARAM_FIRST_VEHICLE_COL))


def _write_constants(wb, ws, f: Formats, row: int, constants: dict[str, float], state) -> int:
    """The scenario constants, each a defined name of its own; returns the row after a gap."""
    ws.write_string(row, 0, "Scenario constants", f.head)
    ws.write_string(row, PARAM_FIRST_VEHICLE_COL, "value", f.head)
    row += 1
    col = PARAM_FIRST_VEHICLE_COL
    letter = xl_col_to_name(col)
    for p, value in constant_rows(constants):
        write_strings(ws, row, 0, [p.label, p.symbol, p.unit, p.equation, p.name])
        ws.write_number(row, col, value, f.input)
        rule = number_rule(row, col, p.limit, p.symbol, f"{p.label} {p.symbol}", _equation_text(p))
        ws.data_validation(row, col, row, col, rule)
        wb.define_name(p.name, f"=Parameters!${letter}${row + 1}")
        state.add(p.name, "constant", "value", value, parameter=p.name)
        row += 1
    return row + 1


def _write_model_lists(wb, ws, f: Formats, row: int) -> int:
    """The models each dropdown offers (its source), with their equations."""
    for aspect in ("rolling_resistance", "rotating_masses"):
        ws.write_string(row, 0, f"{ASPECTS[aspect].title} models (the dropdown's list)", f.bold)
        ws.write_string(row, PARAM_FIRST_VEHICLE_COL, "model", f.bold)
        row += 1
        options = of_aspect(aspect)
        for k, m in enumerate(options):
            params = ", ".join(p.name for p in m.parameters) or "none"
            ws.write_string(row + k, 0, m.summary)
            ws.write_string(row + k, 1, f"parameters: {params}", f.sub)
            ws.write_string(row + k, PARAM_FIRST_VEHICLE_COL, m.name)
        letter = xl_col_to_name(PARAM_FIRST_VEHICLE_COL)
        wb.define_name(
            model_list_name(aspect),
            f"=Parameters!${letter}${row + 1}:${letter}${row + len(options)}",
        )
        row += len(options) + 1
    return row
