"""The Summary sheet: per cycle and per phase, every figure a formula over the data sheets."""

from __future__ import annotations

import math

from xlsxwriter.utility import xl_col_to_name

from ...columns import COLUMNS, REFERENCE_FIELDS, SUMMARY_FIELDS
from ...errors import ExportError
from ...run import ScenarioResult
from .formats import Formats, cached, print_setup, write_strings
from .formulas import EMPTY_RANGE, REFERENCE_INPUTS, SUMMARY_FORMULAS, TEMPLATE_FIELD, TEXT_FIELDS
from .layout import DATA_FIRST_ROW, quote_sheet
from .plan import DataSheet

SUMMARY_NUMBER_FORMATS = {
    "s": "0.0",
    "km": "0.0000",
    "MJ": "0.0000",
    "L": "0.0000",
    "L/100 km": "0.00",
    "%": "0.00",
    "N": "0.0",
}
"""Number format of a summary figure by its unit."""
COLUMN_INDEX = {c.name: i for i, c in enumerate(COLUMNS)}


def column_range(sheet: str, column: str, first: int, last: int) -> str:
    """``'sheet'!$X$first:$X$last`` of a per-interval column (0-based rows, inclusive)."""
    if column not in COLUMN_INDEX:
        raise ExportError(f"summary formula reads unknown column {column!r}")
    letter = xl_col_to_name(COLUMN_INDEX[column])
    return f"{quote_sheet(sheet)}!${letter}${first + 1}:${letter}${last + 1}"


def summary_formula(
    field: str, sheet: str, rows: tuple[int, int] | None, cells: dict[str, str]
) -> str:
    """Render a SUMMARY_FORMULAS template for a row totalling ``rows`` (0-based, inclusive)."""
    template = SUMMARY_FORMULAS[field]

    def sub(m):
        key = m.group(1)
        kind, _, column = key.partition(":")
        if column:
            if kind not in EMPTY_RANGE:
                raise ExportError(f"summary field {field}: unknown function {kind!r}")
            if rows is None:  # a phase without samples
                return EMPTY_RANGE[kind]
            return column_range(sheet, column, DATA_FIRST_ROW + rows[0], DATA_FIRST_ROW + rows[1])
        if key not in cells:
            raise ExportError(f"summary field {field}: reads {key!r}, which is not in its row")
        return cells[key]

    return TEMPLATE_FIELD.sub(sub, template)


def _write_heads(ws, f: Formats, row: int, lead, fields) -> None:
    heads = [*(name for name, _, _ in lead), *(fl.name for fl in fields)]
    descriptions = [*(d for _, d, _ in lead), *(fl.description for fl in fields)]
    units = [*(u for _, _, u in lead), *(fl.unit for fl in fields)]
    equations = [*("" for _ in lead), *(fl.equation for fl in fields)]
    write_strings(ws, row, 0, heads, f.head)
    write_strings(ws, row + 1, 0, descriptions, f.sub)
    write_strings(ws, row + 2, 0, units, f.sub)
    write_strings(ws, row + 3, 0, equations, f.sub)


def _write_figures(ws, f: Formats, row: int, fields, cols, plan, rows, figures) -> None:
    """The figures of one Summary row: references as values, the rest as formulas."""
    cells = {name: f"{xl_col_to_name(col)}{row + 1}" for name, col in cols.items()}
    for fl in fields:
        col = cols[fl.name]
        value = figures.get(fl.name)
        if fl.name in TEXT_FIELDS:
            ws.write_string(row, col, str(value or ""))
            continue
        if fl.name in REFERENCE_INPUTS:
            if value is not None and math.isfinite(value):
                ws.write_number(row, col, float(value), f.input)
            continue
        given = [figures.get(a) for a in fl.args if a in REFERENCE_INPUTS]
        if any(v is None or not math.isfinite(v) for v in given):
            continue  # a difference from a value the scenario does not give: left empty
        formula = summary_formula(fl.name, plan.sheet, rows, cells)
        fmt = f.number(SUMMARY_NUMBER_FORMATS.get(fl.unit, "0.0000"))
        ws.write_formula(row, col, formula, fmt, cached(float(value), "#N/A"))


def _write_block(ws, f: Formats, row: int, title: str, lead, fields, records) -> int:
    """One table of the Summary sheet; returns the row after it.

    ``lead`` holds (name, description, unit) of the columns before the figures,
    ``records`` (lead values, plan, rows totalled or None, engine figures).
    """
    ws.write_string(row, 0, title, f.bold)
    _write_heads(ws, f, row + 1, lead, fields)
    row += 5
    cols = {fl.name: len(lead) + k for k, fl in enumerate(fields)}
    for lead_values, plan, rows, figures in records:
        for j, value in enumerate(lead_values):
            if j == 2 and lead[j][0] == "sheet":
                ws.write_url(row, j, f"internal:{quote_sheet(value)}!A1", f.link, value)
            elif isinstance(value, str):
                ws.write_string(row, j, value)
            else:
                ws.write_number(row, j, float(value))
        _write_figures(ws, f, row, fields, cols, plan, rows, figures)
        row += 1
    return row + 1


LEAD = [("vehicle", "vehicle id", ""), ("cycle", "cycle", ""), ("sheet", "data sheet", "")]
LEAD_PHASE = [
    *LEAD,
    ("phase", "phase", ""),
    ("start_s", "phase start", "s"),
    ("end_s", "phase end", "s"),
]


def write_summary(ws, f: Formats, result: ScenarioResult, plans: list[DataSheet]) -> None:
    """The Summary sheet: a table per cycle, then one per phase."""
    with_refs = "reference_fuel_l_100km" in result.summary.columns
    fields = [*SUMMARY_FIELDS, *(REFERENCE_FIELDS if with_refs else ())]
    by_pair = {(r["vehicle"], r["cycle"]): r for r in result.summary.to_dict(orient="records")}
    by_phase: dict[tuple, dict] = {
        (r["vehicle"], r["cycle"], r["phase"]): r for r in result.phases.to_dict(orient="records")
    }
    ws.write_string(0, 0, f"Summary of {result.scenario.id}", f.title)
    ws.write_string(
        1,
        0,
        "Every figure is a formula over the vehicle x cycle sheets (per cycle, then per phase); "
        "reference values come from the scenario file.",
        f.sub,
    )
    records = [
        (
            [p.vehicle_id, p.cycle_name, p.sheet],
            p,
            (0, p.n_rows - 1),
            by_pair[(p.vehicle_id, p.cycle_name)],
        )
        for p in plans
    ]
    row = _write_block(ws, f, 3, "Per cycle", LEAD, fields, records)
    records = [
        (
            [p.vehicle_id, p.cycle_name, p.sheet, name, start, end],
            p,
            None if first is None else (first, last),
            by_phase[(p.vehicle_id, p.cycle_name, name)],
        )
        for p in plans
        for name, start, end, first, last in p.phase_rows
    ]
    row = _write_block(ws, f, row, "Per phase", LEAD_PHASE, list(SUMMARY_FIELDS), records)
    width = max(len(LEAD_PHASE) + len(SUMMARY_FIELDS), len(LEAD) + len(fields))
    ws.set_column(0, 2, 16)
    ws.set_column(3, width, 13)
    ws.freeze_panes(0, 3)
    print_setup(ws, row, width - 1)
    ws.set_footer("&L&A&RPage &P of &N")
