"""The About sheet: what the workbook is, what it was built from, and the method."""

from __future__ import annotations

import math

from xlsxwriter.utility import xl_col_to_name

from ...columns import COLUMNS, PHASE_COLUMN
from ...method import DISCRETISATION_RULES
from ...models import MODELS, of_aspect
from ...run import ScenarioResult
from .. import notes
from .formats import Formats, fit_row, print_setup, text_width, write_strings
from .formulas import example_formula
from .layout import CHART_COL, DATA_FIRST_ROW, VALUE_NOTE, quote_sheet

SCENARIO_ID_CELL = "About!$B$3"
"""The scenario id's cell (the first fact, row 3): an input, defined name ``scenario_id``."""
ABOUT_WIDTHS = (24, 90, 68)
"""Widths of the About sheet's columns A to C [characters]."""
FACT_FORMATS = {"": "0", "s": "0.0", "km": "0.000", "km/h": "0.0", "m/s2": "0.00", "%": "0.00"}
"""Number formats of the cycle facts by unit (the cells hold the full values)."""
FACT_WIDTH = 13
"""Width of a cycle-facts column right of the About text [characters]."""

PAPER = (
    "Backward-Facing Analysis for the Preliminary Estimation of the Vehicle Fuel "
    "Consumption, Sustainability 2023, 15(6), 5344"
)
METHOD_LINES = (
    "Backward-facing method of Sustainability 2023, 15(6), 5344: the drive cycle imposes the "
    "speed, and the road loads give the work the powertrain must supply.",
    "Forces at the wheel: rolling resistance R_r = f_r m g (Eq. 2) with f_r from Eq. (3) or "
    "(4); aerodynamic R_a = 1/2 rho_air C_D A_f v^2 (Eq. 5); grade R_g = m g p (Eq. 6); "
    "inertia m gamma a with gamma from Eq. (7) or (8) with (22); their sum F_W,X (Eq. 1, 9).",
    "Work over each interval: W_r (Eq. 12), W_a (Eq. 13), W_g, W_i (Eq. 14), W their sum "
    "(Eq. 16); the powertrain supplies max(W, 0).",
    "Fuel: Q = W+ [MJ] 1000 / (rho_fuel GCV eta_ICE eta_DL) (Eq. 15); consumption "
    "Q 100 / d (Eq. 17); difference from a reference (Q_ref - Q) / Q_ref 100 (Eq. 18).",
    "Mild hybrid: braking could recover max(-W, 0) (Eq. 19), which saves "
    "Q_s = W_s 1000 / (rho_fuel GCV eta_ICE eta_DL) eta_ME eta_DL (Eq. 20).",
)
HOW_TO_USE = (
    "Where things are. Summary: the answer first (L/100 km conventional and mild hybrid, "
    "the saving, the references and their differences) with a bar chart beside it, then "
    "every figure per cycle and per phase; its last headline column links to each sheet's "
    "charts. Parameters: the inputs. One sheet per vehicle x cycle: the cycle's time, speed "
    "and grade, every other column a formula, and its charts from column "
    + xl_col_to_name(CHART_COL)
    + ". Studies (when the scenario has studies): their tables and charts.",
    "The yellow cells of the Parameters sheet are the only numeric inputs: change a mass or "
    "a drag coefficient there and every interval, total and chart follows. A typed value "
    'outside the scenario schema\'s range (or with its unit, "1650 kg") is refused; the '
    "cell's message gives the quantity, its unit and the paper's equation.",
    "Each vehicle's rolling-resistance and rotating-mass model is a dropdown (blue) on the "
    "Parameters sheet: choose Eq. (4) instead of Eq. (3) and the columns f_r and gamma "
    "switch formula (CHOOSE by the model's number), so everything recomputes. Each model's "
    "parameters have a cell for every vehicle: the registry's default, or empty where the "
    "model needs a value the scenario does not give (fill it before choosing that model).",
    "A variant that inherits from another vehicle shows the parameters it takes from it "
    "as formulas of the parent's cells (grey): change the base car's C_D and its variants "
    "follow. Its own values (orange edge) are inputs.",
    "To get the reports (PDF, CSV, a new workbook) of what you changed: save the workbook "
    "under a new name outside its report folder and run 'report edited.xlsx'; the reports go "
    "to the folder of the scenario id (B3 of this sheet: give a new id to keep the original's "
    "reports beside the edited one's). roadload reads "
    "back the yellow and blue cells of the Parameters sheet, the reference values of the "
    "Summary and the samples of the user cycles' sheets (change them alike on every sheet of "
    "the cycle), checks them as it checks a scenario file, and names the cell of anything it "
    "cannot read. 'report --to-yaml edited.xlsx' writes the edited scenario as YAML.",
    "Every formula cell also stores the value roadload computed, for readers that do not "
    "recalculate. The Studies sheet, when present, holds " + VALUE_NOTE + ".",
    "Printing gives the Summary fitted to the width of A4 landscape with its header rows "
    "repeated, and the charts of each vehicle x cycle sheet on one page, not the data.",
)


def write_about(ws, f: Formats, result: ScenarioResult, context: dict, plans, names=None) -> None:
    """Title, facts, inputs, problems, cycle facts, the method, sheets and columns."""
    # the sheet links of the first column are shown whole
    widths = (text_width([p.sheet for p in plans], ABOUT_WIDTHS[0]), *ABOUT_WIDTHS[1:])
    for k, width in enumerate(widths):
        ws.set_column(k, k, width)
    # the cycle-facts table runs on past the text columns
    ws.set_column(len(ABOUT_WIDTHS), len(notes.FACT_COLUMNS), FACT_WIDTH)
    ws.write_string(0, 0, result.scenario.title, f.title)
    row = _write_facts(ws, f, 2, result, context)
    row = _write_inputs(ws, f, row, context)
    row = _write_problems(ws, f, row, result, context)
    row = _write_cycle_facts(ws, f, row, result)
    row = _paragraphs(ws, row, f, "Method", METHOD_LINES)
    row = _paragraphs(ws, row, f, "Discretisation", list(DISCRETISATION_RULES))
    row = _paragraphs(ws, row, f, "How to use", HOW_TO_USE)
    ws.write_string(row, 0, "Sheets", f.head)
    ws.write_string(row, 1, "vehicle / cycle", f.head)
    row += 1
    for p in plans:
        ws.write_url(row, 0, f"internal:{quote_sheet(p.sheet)}!A1", f.link, p.sheet)
        ws.write_string(row, 1, f"{p.vehicle_id} / {p.cycle_name}")
        row += 1
    first = plans[0] if plans else None
    vehicle_names = names.get(first.vehicle_id) if first is not None and names else None
    row = _write_columns(ws, f, row + 1, first, vehicle_names)
    print_setup(ws, row, max(2, len(notes.FACT_COLUMNS)))


def _write_facts(ws, f: Formats, row: int, result: ScenarioResult, context: dict) -> int:
    scenario = result.scenario
    facts = [
        ("Scenario", scenario.id),
        ("Description", scenario.description),
        ("Tool", f"roadload {context['version']}"),
        ("Built", context["build_time"].isoformat()),
        ("Paper", PAPER),
    ]
    for label, text in facts:
        fit_row(ws, row, [(str(text), ABOUT_WIDTHS[1])])
        ws.write_string(row, 0, label, f.bold)
        # the scenario's id is an input: the reports of an edited copy go to its folder
        ws.write_string(row, 1, str(text), f.input_text if label == "Scenario" else f.wrap)
        row += 1
    return row + 1


def _write_inputs(ws, f: Formats, row: int, context: dict) -> int:
    ws.write_string(row, 0, "Input files", f.head)
    ws.write_string(row, 1, "file", f.head)
    ws.write_string(row, 2, "SHA-256", f.head)
    row += 1
    for item in context.get("inputs", []):
        ws.write_string(row, 1, str(item["file"]))
        ws.write_string(row, 2, str(item["sha256"]))
        row += 1
    if not context.get("inputs"):
        ws.write_string(row, 1, "(none: the scenario was given as text and uses built-in cycles)")
        row += 1
    return row + 1


def _paragraphs(ws, row: int, f: Formats, heading: str, lines) -> int:
    """A heading, then one wrapped paragraph a row in column B; returns the row after a gap."""
    ws.write_string(row, 0, heading, f.head)
    row += 1
    for line in lines:
        fit_row(ws, row, [(line, ABOUT_WIDTHS[1])])
        ws.write_string(row, 1, line, f.wrap)
        row += 1
    return row + 1


def _write_problems(ws, f: Formats, row: int, result: ScenarioResult, context: dict) -> int:
    """Warnings (with their place), stale files and failed studies; returns the next row."""
    path = result.scenario.path
    ws.write_string(row, 0, "Warnings", f.head)
    write_strings(ws, row, 1, ["warning", "where (file: field or cycle)"], f.head)
    row += 1
    if not result.warnings:
        ws.write_string(row, 1, "none: every input is within the plausibility checks")
        row += 1
    for w in result.warnings:
        place = notes.warning_place(w, path)
        fit_row(ws, row, [(w.message, ABOUT_WIDTHS[1]), (place, ABOUT_WIDTHS[2])])
        ws.write_string(row, 0, w.code, f.warn)
        ws.write_string(row, 1, w.message, f.wrap)
        ws.write_string(row, 2, place, f.wrap)
        row += 1
    lines = [notes.stale_text(e) for e in context.get("stale", [])]
    n = len(result.failed_studies)
    if n:
        lines.append(
            f"{n} stud{'ies' if n != 1 else 'y'} could not run; the Studies sheet gives the "
            f"reason{'s' if n != 1 else ''} in the file's order. The other results stand."
        )
    for line in lines:
        fit_row(ws, row, [(line, ABOUT_WIDTHS[1])])
        ws.write_string(row, 0, "note", f.warn)
        ws.write_string(row, 1, line, f.wrap)
        row += 1
    return row + 1


def _write_cycle_facts(ws, f: Formats, row: int, result: ScenarioResult) -> int:
    """One row per cycle: what its trace holds (values, with units); returns the next row.

    The cycle's name is in column A, its facts from column B on, left-aligned so
    that they read as a table beside the wide text columns of the sheet.
    """
    columns = notes.FACT_COLUMNS
    ws.write_string(row, 0, "Cycle facts", f.head)
    ws.write_string(
        row,
        1,
        "What each cycle's trace holds, as values: distance by the trapezoidal rule, as the "
        "engine integrates it; accelerations between samples; grades in percent.",
        f.sub,
    )
    row += 1
    heads = [f"{label} [{unit}]" if unit else label for _, label, unit in columns]
    widths = [ABOUT_WIDTHS[1], ABOUT_WIDTHS[2]] + [FACT_WIDTH] * len(heads)
    fit_row(ws, row, list(zip(heads, widths, strict=False)))
    ws.write_string(row, 0, "cycle", f.head)
    write_strings(ws, row, 1, heads, f.head)
    row += 1
    for cycle in result.scenario.cycles:
        facts = result.cycle_facts.get(cycle.name) or cycle.facts()
        ws.write_string(row, 0, cycle.name)
        for k, (name, _, unit) in enumerate(columns):
            value = float(notes.fact_value(facts, name))
            if math.isfinite(value):
                ws.write_number(row, 1 + k, value, f.fact(FACT_FORMATS.get(unit, "General")))
        row += 1
    return row + 1


def column_templates(column, plan=None, vehicle_names=None) -> str:
    """The formula(s) of a column as the legend shows them: in spreadsheet syntax, with
    the first vehicle's defined names and the cells of its sheet's second data row."""
    row = DATA_FIRST_ROW + 2  # 1-based: the second data row
    if plan is None or vehicle_names is None:
        return _templates_as_written(column)
    compiled = next((c for c in plan.columns if c.name == column.name), None)
    if compiled is None or compiled.is_input:
        return "value from the cycle"
    where = f"row {row} of '{plan.sheet}'"
    chosen = compiled.rest.format(r=row, p=row - 1)
    if chosen.startswith("CHOOSE("):
        branches = [
            f"{m.name}: {example_formula(m.computations[column.name].formula, vehicle_names, row)}"
            for m in of_aspect(column.model)
            if column.name in m.computations
        ]
        return f"{where}: ={chosen}\nthe models it chooses from:\n" + "\n".join(branches)
    text = f"{where}: ={compiled.rest.format(r=row, p=row - 1)}"
    if column.first:
        text += f"\nfirst row ({DATA_FIRST_ROW + 1}): ={compiled.first.format(r=row - 1, p=0)}"
    return text


def _templates_as_written(column) -> str:
    if column.model:
        return "\n".join(
            f"{m.name}: ={m.computations[column.name].formula}"
            for m in MODELS
            if column.name in m.computations
        )
    if column.formula:
        first = f"  (first row: ={column.first})" if column.first else ""
        return f"={column.formula}{first}"
    return "value from the cycle"


def _write_columns(ws, f: Formats, row: int, plan=None, vehicle_names=None) -> int:
    """The legend of the per-interval columns; returns the row after it."""
    ws.write_string(row, 0, "Columns", f.head)
    heads = ["name [unit]: description (equation)", "formula, as in the first vehicle's sheet"]
    write_strings(ws, row, 1, heads, f.head)
    row += 1
    for col in (*COLUMNS, PHASE_COLUMN):
        unit = f" [{col.unit}]" if col.unit else ""
        eq = f" ({col.equation})" if col.equation else ""
        described = f"{col.symbol}{unit}: {col.description}{eq}"
        template = column_templates(col, plan, vehicle_names)
        fit_row(ws, row, [(described, ABOUT_WIDTHS[1]), (template, ABOUT_WIDTHS[2])])
        ws.write_string(row, 0, col.name)
        ws.write_string(row, 1, described, f.wrap)
        ws.write_string(row, 2, template, f.wrap)
        row += 1
    return row
