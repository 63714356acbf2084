"""The About sheet: what the workbook is, what it was built from, and the method."""

from __future__ import annotations

import math

from ...columns import COLUMNS, PHASE_COLUMN
from ...method import DISCRETISATION_RULES
from ...models import MODELS
from ...run import ScenarioResult
from .. import notes
from .formats import Formats, fit_row, print_setup, write_strings
from .layout import VALUE_NOTE, quote_sheet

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
    "The yellow cells of the Parameters sheet are the only inputs of the formulas: change "
    "a mass or a drag coefficient there and every interval, total and chart follows.",
    "Each vehicle x cycle sheet holds the cycle's time, speed and grade as values and every "
    "other column as a formula of the row (and the row before); the Summary sheet totals "
    "them per cycle and per phase.",
    "Every formula cell also stores the value roadload computed, for readers that do not "
    "recalculate. The Studies sheet, when present, holds " + VALUE_NOTE + ".",
    "Printing gives the charts of each vehicle x cycle sheet on one page, not the data.",
)


def write_about(ws, f: Formats, result: ScenarioResult, context: dict, plans) -> None:
    """Title, facts, inputs, problems, cycle facts, the method, sheets and columns."""
    for k, width in enumerate(ABOUT_WIDTHS):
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
    row = _write_columns(ws, f, row + 1)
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
        ws.write_string(row, 1, str(text), f.wrap)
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


def column_templates(column) -> str:
    """The formula template(s) of a column as the legend shows them."""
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


def _write_columns(ws, f: Formats, row: int) -> int:
    """The legend of the per-interval columns; returns the row after it."""
    ws.write_string(row, 0, "Columns", f.head)
    write_strings(ws, row, 1, ["name [unit]: description (equation)", "formula template"], f.head)
    row += 1
    for col in (*COLUMNS, PHASE_COLUMN):
        unit = f" [{col.unit}]" if col.unit else ""
        eq = f" ({col.equation})" if col.equation else ""
        described = f"{col.symbol}{unit}: {col.description}{eq}"
        template = column_templates(col)
        fit_row(ws, row, [(described, ABOUT_WIDTHS[1]), (template, ABOUT_WIDTHS[2])])
        ws.write_string(row, 0, col.name)
        ws.write_string(row, 1, described, f.wrap)
        ws.write_string(row, 2, template, f.wrap)
        row += 1
    return row
