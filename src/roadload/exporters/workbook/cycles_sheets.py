"""The vehicle x cycle sheets: the cycle's values, every other column a formula, charts."""

from __future__ import annotations

import math

import numpy as np

from ...columns import COLUMNS, PHASE_COLUMN
from ...errors import ExportError
from .formats import Formats, print_setup, write_strings
from .layout import (
    CHART_COL,
    CHART_ROWS,
    DATA_EQUATION_ROW,
    DATA_FIRST_ROW,
    DATA_NAME_ROW,
    DATA_SYMBOL_ROW,
    DATA_TITLE_ROW,
    DATA_UNIT_ROW,
    PHASE_COL,
)
from .plan import DataSheet

WORK_SERIES = (
    ("work_rolling_cum_j", "rolling, Eq. (12)"),
    ("work_aero_cum_j", "aerodynamic, Eq. (13)"),
    ("work_grade_cum_j", "grade"),
    ("work_inertia_cum_j", "inertia, Eq. (14)"),
)
"""The cumulative work chart's series: (column, legend)."""


def add_charts(wb, ws, plan: DataSheet) -> int:
    """Speed/acceleration, cumulative work per load and cumulative fuel; returns the last row."""
    sheet = plan.sheet
    first, last = DATA_FIRST_ROW, DATA_FIRST_ROW + plan.n_rows - 1
    idx = {c.name: i for i, c in enumerate(COLUMNS)}

    def series(column: str, name: str, **extra):
        j = idx[column]
        return {
            "name": name,
            "categories": [sheet, first, idx["time_s"], last, idx["time_s"]],
            "values": [sheet, first, j, last, j],
            "line": {"width": 1.25},
            **extra,
        }

    def scatter(title: str, y_title: str):
        chart = wb.add_chart({"type": "scatter", "subtype": "straight"})
        chart.set_title({"name": title, "name_font": {"size": 11}})
        chart.set_x_axis({"name": "time [s]", "min": 0})
        chart.set_y_axis({"name": y_title, "major_gridlines": {"visible": True}})
        chart.set_legend({"position": "bottom"})
        chart.set_size({"width": 760, "height": CHART_ROWS * 20})
        return chart

    speed = scatter("Speed and acceleration", "speed [km/h]")
    speed.add_series(series("speed_kmh", "speed [km/h]"))
    speed.add_series(series("accel_m_s2", "acceleration [m/s2]", y2_axis=True))
    speed.set_y2_axis({"name": "acceleration [m/s2]"})
    work = scatter("Cumulative work of each road load", "work [J]")
    for column, label in WORK_SERIES:
        work.add_series(series(column, label))
    fuel = scatter("Cumulative fuel", "fuel [L]")
    fuel.add_series(series("fuel_cum_l", "conventional, Eq. (15)"))
    fuel.add_series(series("hybrid_fuel_cum_l", "mild hybrid, Eq. (20)"))
    for k, chart in enumerate((speed, work, fuel)):
        ws.insert_chart(k * CHART_ROWS, CHART_COL, chart, {"x_offset": 5, "y_offset": 5})
    return 3 * CHART_ROWS


def _write_heads(ws, f: Formats, plan: DataSheet) -> None:
    ws.write_string(DATA_TITLE_ROW, 0, "vehicle", f.bold)
    ws.write_string(DATA_TITLE_ROW, 1, plan.vehicle_id)
    ws.write_string(DATA_TITLE_ROW, 2, plan.vehicle_name)
    ws.write_string(DATA_TITLE_ROW, 4, "cycle", f.bold)
    ws.write_string(DATA_TITLE_ROW, 5, plan.cycle_name)
    ws.write_string(DATA_TITLE_ROW, 6, plan.cycle_title)
    for row, attr in (
        (DATA_NAME_ROW, "name"),
        (DATA_SYMBOL_ROW, "symbol"),
        (DATA_UNIT_ROW, "unit"),
        (DATA_EQUATION_ROW, "equation"),
    ):
        texts = [getattr(c, attr) for c in (*COLUMNS, PHASE_COLUMN)]
        write_strings(ws, row, 0, texts, f.head if row == DATA_NAME_ROW else f.sub)
    ws.set_column(0, PHASE_COL - 1, 12)
    ws.set_column(PHASE_COL, PHASE_COL, 14)


def write_data_sheet(wb, ws, f: Formats, plan: DataSheet, table) -> None:
    """One vehicle x cycle sheet: header rows, one row per sample, then its charts."""
    _write_heads(ws, f, plan)
    columns = []
    for c in plan.columns:
        values = table[c.name].to_numpy(dtype=float)
        if c.is_input and not np.isfinite(values).all():
            raise ExportError(f"sheet {plan.sheet!r}: column {c.name} has non-finite values")
        columns.append(
            (c.index, c.is_input, c.first, c.rest, f.number(c.number_format), values.tolist())
        )
    phases = [str(x) for x in table["phase"].tolist()]
    write_number, write_formula, write_string = ws.write_number, ws.write_formula, ws.write_string
    isfinite = math.isfinite
    # the hot loop: ~30 formula cells a row; a row's {r}/{p} mapping is built once
    for i in range(plan.n_rows):
        row = DATA_FIRST_ROW + i
        refs = {"r": row + 1, "p": row}
        for j, is_input, first, rest, fmt, vals in columns:
            v = vals[i]
            if is_input:
                write_number(row, j, v, fmt)
            else:
                formula = (rest if i else first).format_map(refs)
                write_formula(row, j, formula, fmt, v if isfinite(v) else "#NUM!")
        write_string(row, PHASE_COL, phases[i])
    ws.freeze_panes(DATA_FIRST_ROW, 1)
    last_chart_row = add_charts(wb, ws, plan)
    print_setup(ws, last_chart_row, CHART_COL + 12, pages_tall=1, first_col=CHART_COL)
    ws.set_footer("&L&A&RPage &P of &N")
