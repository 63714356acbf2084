"""The Summary sheet: the answer first, then every figure, each a formula over the data sheets.

1. **Fuel consumption** (the headline): vehicle | cycle | L/100 km conventional |
   mild hybrid | saving % | reference | Δ (and the source's value with its Δ
   where the scenario gives one), formulas of the figures below, with a native
   bar chart beside it and links to each vehicle x cycle sheet's charts;
2. per cycle: the distance and the work of each road load, the fuel, the
   references; 3. the same per phase.

Every table's header rows give a plain-language label with its unit first, the
paper's equation, and the column id last (the row readers and tests find a
column by). The headline's header rows and the first column are frozen; the
tables are at most :data:`GROUP_MAX` figures wide so that the sheet prints
legibly fitted to the width of A4 landscape, with the headline's header rows
repeated on every page.
"""

from __future__ import annotations

import math

from xlsxwriter.utility import xl_col_to_name

from ...columns import COLUMNS, REFERENCE_FIELDS, SUMMARY_FIELDS
from ...errors import ExportError
from ...limits import FIELD_LIMITS
from ...run import ScenarioResult
from .combined import write_combined
from .formats import Formats, cached, print_setup, text_width, write_strings
from .formulas import EMPTY_RANGE, REFERENCE_INPUTS, SUMMARY_FORMULAS, TEMPLATE_FIELD, TEXT_FIELDS
from .layout import CHART_COL, DATA_FIRST_ROW, quote_sheet
from .plan import DataSheet
from .validation import number_rule

SUMMARY_NUMBER_FORMATS = {
    "s": "0.0",
    "km": "0.000",
    "MJ": "0.000",
    "L": "0.000",
    "L/100 km": "0.00",
    "%": "0.00",
    "N": "0",
    "mpg (US)": "0.00",
    "mpg (UK)": "0.00",
    "g/km": "0.0",
    "kWh/100 km": "0.00",
    "kW": "0.0",
    "MJ/(t km)": "0.0000",
}
"""Number format of a summary figure by its unit."""
COLUMN_INDEX = {c.name: i for i, c in enumerate(COLUMNS)}
FIELDS = {f.name: f for f in (*SUMMARY_FIELDS, *REFERENCE_FIELDS)}
HEADLINE = (
    ("fuel_l_100km", "Fuel, conventional"),
    ("hybrid_fuel_l_100km", "Fuel, mild hybrid"),
    ("fuel_saving_pct", "Saving of the mild hybrid"),
    ("reference_fuel_l_100km", "Reference"),
    ("diff_pct", "\u0394 from the reference, Eq. (18)"),
    ("published_fuel_l_100km", "The source's value"),
    ("published_delta_pct", "\u0394 of this tool from the source"),
)
"""The headline's figures: (field, label); the reference ones only where given."""
CYCLE_GROUPS = (
    (
        "Distance and the work of each road load",
        ("duration_s", "distance_km", "work_rolling_mj", "work_aero_mj", "work_grade_mj",
         "work_inertia_mj"),
    ),
    (
        "Traction work and fuel",
        ("traction_work_mj", "recoverable_work_mj", "fuel_l", "fuel_saved_l", "hybrid_fuel_l"),
    ),
    (
        "Consumption and peak force",
        ("fuel_l_100km", "hybrid_fuel_l_100km", "fuel_saving_pct", "max_force_wheel_n"),
    ),
    (
        "Fuel: the paper's traction fuel, idle and auxiliaries (the totals above)",
        ("traction_fuel_l", "idle_fuel_l", "auxiliary_fuel_l", "traction_fuel_l_100km"),
    ),
    (
        "The mild hybrid's limits: recovery cap and battery balance (charge-sustaining)",
        ("recovered_work_mj", "recovery_capped_s", "battery_delta_mj",
         "charge_sustaining_fuel_l", "cs_hybrid_fuel_l", "cs_hybrid_fuel_l_100km"),
    ),
    (
        "The battery's limits: time each was active",
        ("battery_full_s", "battery_empty_s", "assist_limited_s"),
    ),
    (
        "Fuel economy and CO2",
        ("fuel_economy_mpg_us", "fuel_economy_mpg_uk", "hybrid_fuel_economy_mpg_us",
         "hybrid_fuel_economy_mpg_uk", "co2_g_km", "hybrid_co2_g_km"),
    ),
    (
        "Energy and power",
        ("wheel_energy_kwh_100km", "fuel_energy_kwh_100km", "max_wheel_power_kw",
         "p95_wheel_power_kw", "wheel_energy_mj_tkm", "wheel_energy_payload_mj_tkm"),
    ),
    (
        "References",
        ("reference_fuel_l_100km", "diff_pct", "reference_hybrid_fuel_l_100km",
         "hybrid_diff_pct", "reference_source"),
    ),
    (
        "The source's values for this method",
        ("published_fuel_l_100km", "published_delta_pct", "published_diff_pct",
         "published_hybrid_fuel_l_100km", "published_hybrid_delta_pct",
         "published_hybrid_diff_pct", "published_source"),
    ),
)  # fmt: skip
"""The per-cycle tables, each a group of figures (a figure is in one group only)."""
GROUP_MAX = 7
HEAD_HEIGHT_PT = 60.0
"""Height of a table's label row: four lines of wrapped label [pt]."""
CHART_WIDTH_PX = 430
CHART_ROW = 2
"""The headline chart's first row: below the title and the subtitle, whose text runs on
to the right (the tables below it start once it ends, its label row's extra height the
margin)."""
HEAD_ROWS = 3
"""Header rows of a table: label [unit], equation, column id."""
LEAD = (("vehicle", "Vehicle (id)", ""), ("cycle", "Cycle", ""), ("sheet", "Data and charts", ""))
LEAD_PHASE = (
    *LEAD,
    ("phase", "Phase", ""),
    ("start_s", "Phase start", "s"),
    ("end_s", "Phase end", "s"),
)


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


def _label(text: str, unit: str) -> str:
    return f"{text} [{unit}]" if unit else text


def _write_heads(ws, f: Formats, row: int, heads) -> None:
    """Label [unit], equation, then the column id: ``heads`` is (id, label, unit, equation)."""
    ws.set_row(row, HEAD_HEIGHT_PT)
    write_strings(ws, row, 0, [_label(lab, unit) for _, lab, unit, _ in heads], f.head)
    write_strings(ws, row + 1, 0, [eq for *_, eq in heads], f.sub)
    write_strings(ws, row + 2, 0, [name for name, *_ in heads], f.ids)


def _field_heads(names) -> list[tuple[str, str, str, str]]:
    return [(n, FIELDS[n].description, FIELDS[n].unit, FIELDS[n].equation or "") for n in names]


def _reference_rule(name: str, row: int, col: int):
    """Data validation of a reference value the scenario gives (an input cell)."""
    limit = FIELD_LIMITS.get("references." + name.removeprefix("reference_"))
    if limit is None:
        return None
    fl = FIELDS[name]
    return number_rule(row, col, limit, name, fl.description, "Used in Eq. (18)")


class _Placed:
    """Where every figure of every record sits: {(record, field): A1 cell}."""

    def __init__(self):
        self.cells: dict[tuple[int, str], str] = {}

    def place(self, start: int, n_lead: int, names, n_records: int) -> int:
        """Lay a table out from row ``start``; returns the row after it and its gap."""
        first = start + 1 + HEAD_ROWS
        for i in range(n_records):
            for k, name in enumerate(names):
                self.cells[(i, name)] = f"{xl_col_to_name(n_lead + k)}{first + i + 1}"
        return first + n_records + 1


def _write_figures(ws, f: Formats, row: int, names, n_lead, record, placed, i, on_ref) -> None:
    """The figures of one row of a table: references as values, the rest as formulas."""
    lead_values, plan, rows, figures = record
    cells = {n: c for (k, n), c in placed.cells.items() if k == i}
    for k, name in enumerate(names):
        col = n_lead + k
        value = figures.get(name)
        fl = FIELDS[name]
        if name in TEXT_FIELDS:
            ws.write_string(row, col, str(value or ""))
            continue
        if name in REFERENCE_INPUTS:
            if value is not None and math.isfinite(value):
                ws.write_number(row, col, float(value), f.input)
                if on_ref is not None:
                    on_ref(plan, name, row, col, value)
                rule = _reference_rule(name, row, col)
                if rule:
                    ws.data_validation(row, col, row, col, rule)
            continue
        given = [figures.get(a) for a in fl.args if a in REFERENCE_INPUTS]
        if any(v is None or not math.isfinite(v) for v in given):
            continue  # a difference from a value the scenario does not give: left empty
        formula = summary_formula(name, plan.sheet, rows, cells)
        fmt = f.number(SUMMARY_NUMBER_FORMATS.get(fl.unit, "0.0000"))
        ws.write_formula(row, col, formula, fmt, cached(float(value), "#N/A"))


def _write_lead(ws, f: Formats, row: int, lead, lead_values) -> None:
    for j, value in enumerate(lead_values):
        if lead[j][0] == "sheet":
            ws.write_url(row, j, f"internal:{quote_sheet(value)}!A1", f.link, value)
        elif isinstance(value, str):
            ws.write_string(row, j, value)
        else:
            ws.write_number(row, j, float(value))


def _write_table(ws, f: Formats, row, title, lead, names, records, placed, on_ref=None) -> int:
    """One table of the Summary sheet (laid out by ``placed``); returns the row after it."""
    ws.write_string(row, 0, title, f.bold)
    _write_heads(ws, f, row + 1, [(n, lab, u, "") for n, lab, u in lead] + _field_heads(names))
    row += 1 + HEAD_ROWS
    for i, record in enumerate(records):
        _write_lead(ws, f, row, lead, record[0])
        _write_figures(ws, f, row, names, len(lead), record, placed, i, on_ref)
        row += 1
    return row + 1


def _headline(result, with_refs: bool) -> list[tuple[str, str]]:
    given = set(result.summary.columns) if with_refs else set()
    out = []
    for name, label in HEADLINE:
        if (
            name in REFERENCE_INPUTS
            or FIELDS[name].args
            and set(FIELDS[name].args) & REFERENCE_INPUTS
        ):
            refs = {name} if name in REFERENCE_INPUTS else set(FIELDS[name].args) & REFERENCE_INPUTS
            if not refs <= given or result.summary[list(refs)].isna().all().all():
                continue
        out.append((name, label))
    return out


def _write_headline(ws, f: Formats, row: int, headline, records, placed) -> int:
    """The answer first: formulas of the per-cycle figures; returns the row after it."""
    heads = [
        ("vehicle", "Vehicle (id)", "", ""),
        ("cycle", "Cycle", "", ""),
        *((n, label, FIELDS[n].unit, FIELDS[n].equation or "") for n, label in headline),
        ("charts", "Charts of the cycle", "", ""),
    ]
    ws.write_string(row, 0, "Fuel consumption", f.bold)
    _write_heads(ws, f, row + 1, heads)
    row += 1 + HEAD_ROWS
    for i, (lead_values, plan, _, figures) in enumerate(records):
        ws.write_string(row, 0, lead_values[0])
        ws.write_string(row, 1, lead_values[1])
        for k, (name, _) in enumerate(headline):
            value = figures.get(name)
            if value is None or not math.isfinite(value):
                continue
            fmt = f.number(SUMMARY_NUMBER_FORMATS.get(FIELDS[name].unit, "0.00"))
            ws.write_formula(row, 2 + k, f"={placed.cells[(i, name)]}", fmt, float(value))
        target = f"internal:{quote_sheet(plan.sheet)}!{xl_col_to_name(CHART_COL)}1"
        ws.write_url(row, 2 + len(headline), target, f.link, "charts")
        row += 1
    return row + 1


def _chart_height(n: int) -> int:
    """Height of the headline's bar chart for ``n`` vehicle x cycle rows [px]."""
    return max(260, 36 * n + 120)


def _add_chart(wb, ws, first: int, n: int, headline, at_col: int) -> None:
    """A clustered bar chart of L/100 km, conventional and mild hybrid, beside the headline."""
    from ..figures import COLORS

    chart = wb.add_chart({"type": "bar"})
    for k, (key, label) in enumerate((("conventional", "conventional"), ("hybrid", "mild hybrid"))):
        chart.add_series(
            {
                "name": label,
                "categories": ["Summary", first, 0, first + n - 1, 1],
                "values": ["Summary", first, 2 + k, first + n - 1, 2 + k],
                "fill": {"color": COLORS[key]},
                "data_labels": {"value": True, "num_format": "0.00", "font": {"size": 8}},
            }
        )
    chart.set_title({"name": "Fuel consumption [L/100 km]", "name_font": {"size": 11}})
    chart.set_x_axis({"name": "L/100 km", "num_format": "0.0", "min": 0})
    chart.set_y_axis({"reverse": True})
    chart.set_legend({"position": "bottom"})
    chart.set_size({"width": CHART_WIDTH_PX, "height": _chart_height(n)})
    ws.insert_chart(CHART_ROW, at_col, chart, {"x_offset": 10, "y_offset": 0})


def _records(result: ScenarioResult, plans: list[DataSheet]):
    """The rows of the per-cycle and the per-phase tables: (lead, plan, rows, figures)."""
    by_pair = {(r["vehicle"], r["cycle"]): r for r in result.summary.to_dict(orient="records")}
    by_phase: dict[tuple, dict] = {
        (r["vehicle"], r["cycle"], r["phase"]): r for r in result.phases.to_dict(orient="records")
    }
    records = [
        (
            [p.vehicle_id, p.cycle_name, p.sheet],
            p,
            (0, p.n_rows - 1),
            by_pair[(p.vehicle_id, p.cycle_name)],
        )
        for p in plans
    ]
    phase_records = [
        (
            [p.vehicle_id, p.cycle_name, p.sheet, name, start, end],
            p,
            None if first is None else (first, last),
            by_phase[(p.vehicle_id, p.cycle_name, name)],
        )
        for p in plans
        for name, start, end, first, last in p.phase_rows
    ]
    return records, phase_records


def write_summary(
    wb, ws, f: Formats, result: ScenarioResult, plans: list[DataSheet], on_ref=None
) -> dict:
    """The Summary sheet: the headline and its chart, then a table per group and phase.

    Returns the cell of every per-cycle figure, {(vehicle, cycle, field): "Summary!$X$n"}.
    """
    with_refs = "reference_fuel_l_100km" in result.summary.columns
    records, phase_records = _records(result, plans)
    headline = _headline(result, with_refs)
    present = set(result.summary.columns)
    groups = [
        (title, [n for n in names if n in FIELDS and (n in present or n in SUMMARY_FORMULAS)])
        for title, names in CYCLE_GROUPS
    ]
    groups = [
        (t, n)
        for t, n in groups
        if n and (with_refs or not set(n) & {x.name for x in REFERENCE_FIELDS})
    ]
    phase_groups = [
        (t, [n for n in names if n in {x.name for x in SUMMARY_FIELDS}]) for t, names in groups
    ]
    phase_groups = [(t, n) for t, n in phase_groups if n]
    # lay out every table first: a figure's formula may read one of another table
    # below the headline and its chart (20 px a row)
    chart_rows = _chart_height(len(records)) // 20
    start = max(3 + 1 + HEAD_ROWS + len(records) + 1, CHART_ROW + chart_rows + 1)
    placed, phase_placed = _Placed(), _Placed()
    row = start
    for _, names in groups:
        row = placed.place(row, len(LEAD), names, len(records))
    for _, names in phase_groups:
        row = phase_placed.place(row, len(LEAD_PHASE), names, len(phase_records))
    ws.write_string(0, 0, f"Summary of {result.scenario.id}", f.title)
    ws.write_string(
        1,
        0,
        "The answer first; below it every figure per cycle and per phase, each a formula "
        "over the vehicle x cycle sheets (their charts: the links of the last column).",
        f.sub,
    )
    row = _write_headline(ws, f, 3, headline, records, placed)
    chart_col = len(headline) + 3
    _add_chart(wb, ws, 3 + 1 + HEAD_ROWS, len(records), headline, chart_col)
    row = start
    for title, names in groups:
        title = f"Per cycle: {title.lower()}"
        row = _write_table(ws, f, row, title, LEAD, names, records, placed, on_ref)
    for title, names in phase_groups:
        row = _write_table(
            ws,
            f,
            row,
            f"Per phase: {title.lower()}",
            LEAD_PHASE,
            names,
            phase_records,
            phase_placed,
        )
    cells = {
        (records[i][0][0], records[i][0][1], name): f"Summary!{cell}"
        for (i, name), cell in placed.cells.items()
    }
    row = write_combined(ws, f, row, result, cells)
    width = max(
        [len(LEAD_PHASE) + len(n) for _, n in phase_groups]
        + [len(LEAD) + len(n) for _, n in groups]
    )
    # the lead columns fit their texts: a link's text is cut where the next cell is filled
    ws.set_column(0, 0, text_width([p.vehicle_id for p in plans], 16))
    ws.set_column(1, 1, text_width([p.cycle_name for p in plans], 16))
    ws.set_column(2, 2, text_width([p.sheet for p in plans], 12))
    ws.set_column(3, max(width, chart_col + 5), 12)
    ws.freeze_panes(3 + 1 + HEAD_ROWS, 1)
    ws.repeat_rows(4, 3 + HEAD_ROWS)
    # the chart spans about CHART_WIDTH_PX / 89 px columns of width 12
    print_setup(ws, row, max(width - 1, chart_col + CHART_WIDTH_PX // 89))
    ws.set_footer("&L&A&RPage &P of &N")
    return cells
