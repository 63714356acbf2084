"""The Studies sheet, for people: one table per study, in the file's order.

Each study has its title, what it did in a sentence or two, a native chart (a
sweep's consumption against the swept value; a solve's figure against the
field with its target), then its table with the quantity and unit of every
column above its id, each number formatted to the digits that tell its values
apart. A solve also says how to redo it in Excel: Goal Seek on the Summary
cell of its figure by changing the vehicle's named Parameters cell. No cell
holds JSON or a Python list. The studies that could not run are listed with
their reason.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ...columns import REFERENCE_FIELDS, SUMMARY_FIELDS
from ...models import PARAMETER_BY_NAME
from ...problems import StudyFailure
from ...study_results import ModelsResult, SolveResult, StudyResult, SweepResult
from .. import notes
from .formats import Formats, fit_row, print_setup, write_strings, write_value
from .layout import VALUE_NOTE

DETAIL_MAX_CHARS = 32000
"""Longest text a cell holds (Excel's cell limit is 32,767 characters)."""
TEXT_COLUMNS = 10
TEXT_WIDTH = 14 * TEXT_COLUMNS
"""Characters of a sentence line (merged over TEXT_COLUMNS columns)."""
CHART_ROWS = 16
SIGNIFICANT = 4
"""Significant digits a number keeps at least."""
EXTRA_DIGITS = 4
"""Digits beyond SIGNIFICANT that a column may take to tell its values apart."""
FIELDS = {f.name: f for f in (*SUMMARY_FIELDS, *REFERENCE_FIELDS)}
COLUMN_LABELS = {
    "vehicle": ("Vehicle (id)", ""),
    "cycle": ("Cycle", ""),
    "target": ("Target", ""),
    "difference": ("Figure minus target", ""),
    "is_solution": ("The solution", ""),
    "rolling_resistance_model": ("Rolling-resistance model", ""),
    "rolling_resistance": ("Rolling resistance, in words", ""),
    "rotating_masses_model": ("Rotating-mass model", ""),
    "rotating_masses": ("Rotating masses, in words", ""),
    "gamma_at_reference_speed": ("Rotating-mass factor at V_ref", "-"),
    "overall_ratio": ("Overall ratio with that gamma, Eq. (7)", "-"),
}


def column_label(name: str, study=None) -> str:
    """The quantity and unit of a study table's column ("Vehicle mass [kg]")."""
    if name in FIELDS:
        label, unit = FIELDS[name].description, FIELDS[name].unit
    elif name in PARAMETER_BY_NAME:
        p = PARAMETER_BY_NAME[name]
        label, unit = p.label, p.unit
    elif name in COLUMN_LABELS:
        label, unit = COLUMN_LABELS[name]
    else:
        label, unit = name.replace("_", " "), ""
    if isinstance(study, SolveResult) and name in ("target", "difference"):
        unit = FIELDS[study.figure].unit if study.figure in FIELDS else unit
    label = label[:1].upper() + label[1:]
    return f"{label} [{unit}]" if unit and unit != "-" else label


def decimals_for(values: Sequence[float]) -> int:
    """Decimals that keep SIGNIFICANT digits of the largest value and tell the values apart."""
    x = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
    if x.size == 0:
        return 2
    top = float(np.max(np.abs(x)))
    base = SIGNIFICANT - 1 - (math.floor(math.log10(top)) if top > 0 else 0)
    # values within rounding noise of each other (1e-16 against 0) count as one
    finest = min(10, max(0, base) + EXTRA_DIGITS)
    distinct = len(set(np.round(x, finest).tolist()))
    for d in range(max(0, base), finest + 1):
        if len(set(np.round(x, d).tolist())) == distinct:
            return d
    return finest


def number_format(values: Sequence[float]) -> str:
    d = decimals_for(values)
    return "0" if d == 0 else "0." + "0" * d


def write_studies(ws, f: Formats, studies, goal_cells: dict | None = None, wb=None) -> None:
    """Every study in the file's order: its sentences, chart and table, or why it failed."""
    ws.write_string(0, 0, "Studies", f.title)
    ws.write_string(
        1,
        0,
        f"These tables are {VALUE_NOTE}: roadload computed them when the report was built; "
        "they do not follow edits to the Parameters sheet (a solve says how to redo it live).",
        f.sub,
    )
    row = 3
    width = 8
    for study in studies:
        if isinstance(study, StudyFailure):
            row = _write_failed_study(ws, f, row, study)
            continue
        row, columns = _write_study(ws, f, row, study, goal_cells or {}, wb)
        width = max(width, columns)
    ws.set_column(0, width, 14)
    print_setup(ws, row, width)


def _sentences(study: StudyResult, goal_cells: dict) -> list[str]:
    """What the study did and found, as sentences (no JSON, no lists)."""
    if isinstance(study, SweepResult):
        p = PARAMETER_BY_NAME.get(study.column)
        unit = f" {p.unit}" if p and p.unit not in ("", "-") else ""
        vals = study.values
        lines = [
            f"Sweep of {study.field} over {len(vals)} values from {min(vals):g} to "
            f"{max(vals):g}{unit}, for {', '.join(study.vehicles)} on {', '.join(study.cycles)}."
        ]
        lines += [f"Skipped {s.vehicle}: {s.reason}" for s in study.skipped]
        return lines
    if isinstance(study, SolveResult):
        return _solve_sentences(study, goal_cells)
    if isinstance(study, ModelsResult):
        return [
            f"Models compared for {', '.join(study.vehicles)} on {', '.join(study.cycles)}: "
            f"rolling resistance {'; '.join(study.rolling_resistance)}. The force series over "
            f"time ({study.series_vehicle} on {study.series_cycle}) are in the study's CSV file."
        ]
    scalars = [
        f"{k}: {v}"
        for k, v in study.to_json().items()
        if isinstance(v, str | int | float) and k not in ("id", "kind")
    ]
    return ["; ".join(scalars)[:DETAIL_MAX_CHARS]] if scalars else []


def _solve_sentences(study: SolveResult, goal_cells: dict) -> list[str]:
    p = PARAMETER_BY_NAME.get(study.column)
    unit = f" {p.unit}" if p and p.unit not in ("", "-") else ""
    fig = FIELDS.get(study.figure)
    fig_unit = f" {fig.unit}" if fig else ""
    lines = [
        f"Condition: {study.condition or study.figure + ' meets its target'}.",
        f"Answer: {study.field} = {study.solution:.6g}{unit} for {study.vehicle} on "
        f"{study.cycle} (searched {study.bounds[0]:g} to {study.bounds[1]:g}{unit}).",
    ]
    if study.published_value is not None:
        pct = "" if study.difference_pct is None else f" ({study.difference_pct:+.2f} %)"
        source = f" ({study.published_source})" if study.published_source else ""
        lines.append(
            f"Published: {study.published_value:g}{unit}{source}; this solve differs by "
            f"{study.difference:+.4g}{unit}{pct}."
        )
    if study.grid is not None:
        g = study.grid
        lines.append(
            f"On the study's {g.step:g}{unit} grid: {g.below:g}{unit} gives {g.below_figure:.4g}"
            f"{fig_unit}, {g.above:g}{unit} gives {g.above_figure:.4g}{fig_unit}."
        )
    where = goal_cells.get((study.vehicle, study.cycle, study.figure))
    name = goal_cells.get((study.vehicle, study.column))
    if where and name:
        lines.append(
            f"Redo it in Excel: Data > What-If Analysis > Goal Seek; Set cell: {where} "
            f"({study.figure} of {study.vehicle} on {study.cycle}); To value: "
            f"{study.target.value:.6g}; By changing cell: {name} (the named Parameters cell "
            f"of {study.field})."
        )
    return lines


def _write_study(ws, f: Formats, row: int, study: StudyResult, goal_cells, wb):
    """One study's title, sentences, chart and table; returns (next row, table width)."""
    ws.write_string(row, 0, study.title or study.id, f.bold)
    row += 1
    ws.write_string(row, 0, f"id: {study.id} (kind: {study.kind}; {VALUE_NOTE})", f.sub)
    row += 1
    table, same = _split_constant(study)
    for line in [*_sentences(study, goal_cells), *same]:
        fit_row(ws, row, [(line, TEXT_WIDTH)])
        ws.merge_range(row, 0, row, TEXT_COLUMNS - 1, line, f.wrap)
        row += 1
    columns = [str(c) for c in table.columns]
    chart_at = row + 1
    has_chart = wb is not None and isinstance(study, SweepResult | SolveResult)
    if has_chart:
        row += CHART_ROWS + 1
    head = row + 1
    ws.set_row(row, 45)
    write_strings(ws, row, 0, [column_label(c, study) for c in columns], f.head)
    write_strings(ws, head, 0, columns, f.ids)
    formats = {}
    for c in columns:
        if table[c].dtype.kind == "f":
            formats[c] = f.number(number_format(table[c].tolist()))
    row = head + 1
    for record in table.itertuples(index=False, name=None):
        for j, value in enumerate(record):
            fmt = formats.get(columns[j])
            if fmt is not None and isinstance(value, float) and math.isfinite(value):
                ws.write_number(row, j, value, fmt)
            else:
                write_value(ws, row, j, value)
        row += 1
    if has_chart:
        _study_chart(wb, ws, study, columns, head + 1, row - 1, chart_at, formats)
    return row + 1, len(columns)


KEPT = ("fuel_l_100km", "hybrid_fuel_l_100km", "target")
"""Columns a study's table keeps even when they do not change (its chart draws them)."""


def _split_constant(study: StudyResult):
    """(the table without the columns that hold one value in every row, a sentence
    giving those values): a 13-row sweep need not repeat its vehicle 13 times."""
    table = study.table
    if len(table) < 3:
        return table, []
    keep = {getattr(study, "column", None), getattr(study, "figure", None), *KEPT}
    same = []
    for c in table.columns:
        values = table[c].tolist()
        if str(c) in keep or len({repr(v) for v in values}) != 1:
            continue
        value = values[0]
        if isinstance(value, float):
            text = f"{value:.6g}" if math.isfinite(value) else "none"
        else:
            text = str(value)
        same.append((c, f"{column_label(str(c), study)} {text}"))
    if not same:
        return table, []
    sentence = "The same in every row: " + "; ".join(t for _, t in same) + "."
    return table.drop(columns=[c for c, _ in same]), [sentence]


def _runs(table, first: int) -> list[tuple[str, int, int]]:
    """(label, first row, last row) of each contiguous vehicle x cycle run of a table."""
    if "vehicle" not in table.columns:
        return [("", first, first + len(table) - 1)]
    keys = list(zip(table["vehicle"], table.get("cycle", table["vehicle"]), strict=True))
    out, start = [], 0
    for i in range(1, len(keys) + 1):
        if i == len(keys) or keys[i] != keys[start]:
            out.append((f"{keys[start][0]} / {keys[start][1]}", first + start, first + i - 1))
            start = i
    return out


def _study_chart(wb, ws, study, columns, first, last, at_row, formats) -> None:
    """A sweep's consumption, or a solve's figure and target, against the field's value."""
    from ..figures import COLORS, VEHICLE_COLORS

    x = columns.index(study.column)
    chart = wb.add_chart({"type": "scatter", "subtype": "straight_with_markers"})
    title = ws.name
    if isinstance(study, SolveResult):
        wanted = [
            (study.figure, COLORS["hybrid"], "solid"),
            ("target", COLORS["conventional"], "dash"),
        ]
    else:
        wanted = [
            ("fuel_l_100km", COLORS["conventional"], "solid"),
            ("hybrid_fuel_l_100km", COLORS["hybrid"], "dash"),
        ]
    runs = _runs(study.table, first)[: len(VEHICLE_COLORS)]
    for k, (label, r0, r1) in enumerate(runs):
        for name, color, dash in wanted:
            if name not in columns:
                continue
            j = columns.index(name)
            color = color if len(runs) == 1 else VEHICLE_COLORS[k]
            chart.add_series(
                {
                    "name": f"{column_label(name, study)}{' ' + label if len(runs) > 1 else ''}",
                    "categories": [title, r0, x, r1, x],
                    "values": [title, r0, j, r1, j],
                    "line": {"color": color, "width": 1.75, "dash_type": dash},
                    "marker": {"type": "circle", "size": 4, "fill": {"color": color}},
                }
            )
    chart.set_title({"name": study.title or study.id, "name_font": {"size": 11}})
    xs = [v for v in study.table[study.column].tolist() if math.isfinite(v)]
    chart.set_x_axis(
        {
            "name": column_label(study.column),
            "num_format": "General",
            "min": min(xs, default=0),
            "max": max(xs, default=1),
        }
    )
    y_unit = FIELDS[wanted[0][0]].unit if wanted[0][0] in FIELDS else ""
    ys = [
        v
        for name, *_ in wanted
        if name in columns
        for v in study.table[name].tolist()
        if isinstance(v, float) and math.isfinite(v)
    ]
    y_axis = {"name": y_unit, "num_format": "0.00", "major_gridlines": {"visible": True}}
    if ys:  # the values' own range, not from 0: a sweep's change is what it shows
        span = (max(ys) - min(ys)) or abs(max(ys)) or 1.0
        y_axis |= {"min": min(ys) - 0.1 * span, "max": max(ys) + 0.1 * span}
    chart.set_y_axis(y_axis)
    chart.set_legend({"position": "bottom"})
    chart.set_size({"width": 720, "height": CHART_ROWS * 20})
    ws.insert_chart(at_row, 0, chart, {"x_offset": 5, "y_offset": 0})


def _write_failed_study(ws, f: Formats, row: int, failure: StudyFailure) -> int:
    """A study that could not run, in its place: title, id and kind, the reason."""
    name = failure.title or failure.id or failure.label
    ws.write_string(row, 0, f"{name} (could not run)", f.bold)
    row += 1
    write_strings(
        ws, row, 0, ["id", failure.id or failure.label, "kind", failure.kind or ""], f.sub
    )
    row += 1
    ws.write_string(row, 0, "could not run", f.warn)
    ws.write_string(row, 1, notes.failure_text(failure))
    return row + 2
