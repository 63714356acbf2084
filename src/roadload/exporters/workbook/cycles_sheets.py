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
    ("work_rolling_cum_j", "rolling, Eq. (12)", "rolling"),
    ("work_aero_cum_j", "aerodynamic, Eq. (13)", "aero"),
    ("work_grade_cum_j", "grade", "grade"),
    ("work_inertia_cum_j", "inertia, Eq. (14)", "inertia"),
)
"""The cumulative work chart's series: (column, legend, colour key of figures.COLORS)."""
MARK_COL = CHART_COL + 14
"""First column of the phase marks' points (right of the charts, outside the print area):
x in the symbol row, each chart's y in a header row of its own, three cells a phase
(start, start, gap)."""
MARK_Y_ROWS = (DATA_TITLE_ROW, DATA_NAME_ROW, DATA_UNIT_ROW, DATA_EQUATION_ROW)
"""The header row holding the marks' y (bottom, top) of each chart, in chart order."""
CHART_COLUMNS = (
    ("speed_kmh",),
    ("accel_m_s2",),
    tuple(c for c, _, _ in WORK_SERIES),
    ("fuel_cum_l", "hybrid_fuel_cum_l"),
)
"""The columns each chart draws (the marks span their range)."""
CHART_WIDTH_PX = 760


def phase_marks(plan: DataSheet) -> list[tuple[str, float]]:
    """(phase, start [s]) of each phase that starts inside the cycle."""
    return [(name, start) for name, start, _end, first, _ in plan.phase_rows if first is not None]


def mark_cells(plan: DataSheet, table) -> dict[int, list[float]]:
    """{header row: the values from MARK_COL on}: the marks' x, and each chart's y."""
    marks = phase_marks(plan)
    if not marks:
        return {}
    out = {DATA_SYMBOL_ROW: [v for _, t in marks for v in (t, t, None)]}
    for row, names in zip(MARK_Y_ROWS, CHART_COLUMNS, strict=True):
        values = np.concatenate([table[n].to_numpy(dtype=float) for n in names])
        values = values[np.isfinite(values)]
        low, high = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
        out[row] = [v for _ in marks for v in (min(low, 0.0), high, None)]
    return out


def _write_marks(ws, row: int, cells: dict[int, list[float]]) -> None:
    for k, value in enumerate(cells.get(row, ())):
        if value is not None:
            ws.write_number(row, MARK_COL + k, value)


def _mark_series(sheet: str, plan: DataSheet, y_row: int) -> dict:
    """A vertical line at each phase's start, labelled with the phase's name."""
    marks = phase_marks(plan)
    n = 3 * len(marks)
    labels = []
    for name, _ in marks:
        labels += [{"delete": True}, {"value": name}, {"delete": True}]
    return {
        "name": "phase starts",
        "categories": [sheet, DATA_SYMBOL_ROW, MARK_COL, DATA_SYMBOL_ROW, MARK_COL + n - 1],
        "values": [sheet, y_row, MARK_COL, y_row, MARK_COL + n - 1],
        "line": {"color": "#999999", "width": 0.75, "dash_type": "dash"},
        "marker": {"type": "none"},
        "data_labels": {"custom": labels, "position": "right", "font": {"size": 8}},
    }


def add_charts(wb, ws, plan: DataSheet) -> int:
    """Speed, acceleration, cumulative work per load [MJ] and cumulative fuel, each over
    the cycle's time with its phase marks, and the battery's energy [MJ] where the vehicle
    has one; returns the last row they cover."""
    from ..figures import COLORS

    sheet = plan.sheet
    first, last = DATA_FIRST_ROW, DATA_FIRST_ROW + plan.n_rows - 1
    idx = {c.name: i for i, c in enumerate(COLUMNS)}
    has_marks = bool(phase_marks(plan))

    def series(column: str, name: str, color: str, **extra):
        j = idx[column]
        return {
            "name": name,
            "categories": [sheet, first, idx["time_s"], last, idx["time_s"]],
            "values": [sheet, first, j, last, j],
            "line": {"width": 1.25, "color": color},
            "marker": {"type": "none"},
            **extra,
        }

    def scatter(title: str, y_title: str, num_format: str):
        chart = wb.add_chart({"type": "scatter", "subtype": "straight"})
        chart.set_title({"name": title, "name_font": {"size": 11}})
        chart.set_x_axis({"name": "time [s]", "min": 0, "max": plan.end_s, "num_format": "0"})
        chart.set_y_axis(
            {
                "name": y_title,
                "num_format": num_format,
                "major_gridlines": {"visible": True},
                "crossing": "min",
            }
        )
        chart.set_legend({"position": "bottom"})
        chart.set_size({"width": CHART_WIDTH_PX, "height": CHART_ROWS * 20})
        return chart

    starts = ", ".join(f"{name} {start:g} s" for name, start in phase_marks(plan)[:8])
    speed = scatter(
        f"Speed (dashed: phase starts, {starts})" if starts else "Speed", "speed [km/h]", "0"
    )
    speed.add_series(series("speed_kmh", "speed [km/h]", COLORS["speed"]))
    accel = scatter("Acceleration", "acceleration [m/s2]", "0.0")
    accel.add_series(series("accel_m_s2", "acceleration [m/s2]", COLORS["accel"]))
    work = scatter("Cumulative work of each road load", "work [MJ]", "0.0,,")
    for column, label, key in WORK_SERIES:
        work.add_series(series(column, label, COLORS[key]))
    fuel = scatter("Cumulative fuel", "fuel [L]", "0.00")
    fuel.add_series(series("fuel_cum_l", "conventional, Eq. (15)", COLORS["conventional"]))
    fuel.add_series(series("hybrid_fuel_cum_l", "mild hybrid, Eq. (20)", COLORS["hybrid"]))
    charts = (speed, accel, work, fuel)
    if plan.battery:  # the state of charge, the recursion (B), after the paper's charts
        battery = scatter("Battery energy (state of charge)", "energy [MJ]", "0.00,,")
        battery.add_series(series("battery_energy_j", "battery energy E", COLORS["hybrid"]))
        charts = (*charts, battery)
    for k, chart in enumerate(charts):
        if has_marks and k < len(MARK_Y_ROWS):
            chart.add_series(_mark_series(sheet, plan, MARK_Y_ROWS[k]))
        ws.insert_chart(k * CHART_ROWS, CHART_COL, chart, {"x_offset": 5, "y_offset": 5})
    return len(charts) * CHART_ROWS


def _write_heads(ws, f: Formats, plan: DataSheet, marks: dict[int, list[float]]) -> None:
    ws.write_string(DATA_TITLE_ROW, 0, "vehicle", f.bold)
    ws.write_string(DATA_TITLE_ROW, 1, plan.vehicle_id)
    ws.write_string(DATA_TITLE_ROW, 2, plan.vehicle_name)
    ws.write_string(DATA_TITLE_ROW, 4, "cycle", f.bold)
    ws.write_string(DATA_TITLE_ROW, 5, plan.cycle_name)
    ws.write_string(DATA_TITLE_ROW, 6, plan.cycle_title)
    _write_marks(ws, DATA_TITLE_ROW, marks)  # (constant-memory mode: with their row)
    for row, attr in (
        (DATA_NAME_ROW, "name"),
        (DATA_SYMBOL_ROW, "symbol"),
        (DATA_UNIT_ROW, "unit"),
        (DATA_EQUATION_ROW, "equation"),
    ):
        texts = [getattr(c, attr) for c in (*COLUMNS, PHASE_COLUMN)]
        write_strings(ws, row, 0, texts, f.head if row == DATA_NAME_ROW else f.sub)
        _write_marks(ws, row, marks)
    ws.set_column(0, PHASE_COL - 1, 12)
    ws.set_column(PHASE_COL, PHASE_COL, 14)


def write_data_sheet(wb, ws, f: Formats, plan: DataSheet, table) -> None:
    """One vehicle x cycle sheet: header rows, one row per sample, then its charts."""
    _write_heads(ws, f, plan, mark_cells(plan, table))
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
