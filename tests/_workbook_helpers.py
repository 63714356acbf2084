"""Reading the workbook back: which engine value every formula cell must show.

Reads are cached by path (the files of a test module do not change once written),
since parsing a 250 000-cell workbook with openpyxl takes seconds.
"""

from __future__ import annotations

import functools
import math
import re
import zipfile
from pathlib import Path

import openpyxl

from roadload.exporters.workbook import DATA_FIRST_ROW, DATA_NAME_ROW, FIXED_SHEETS
from roadload.exporters.workbook.input_cells import cell_parameters, model_number, switchable
from roadload.exporters.workbook.layout import PARAM_FIRST_VEHICLE_COL, index_key, model_key
from roadload.run import ScenarioResult

PARAM_HEAD_ROW = 3
"""0-based row of the Parameters sheet's heading (vehicle ids from column F)."""

REL_TOL = 1e-9
"""Relative tolerance: LibreOffice and numpy both compute in IEEE doubles, but may
order a sum differently (numpy's pairwise sum, LibreOffice's compensated SUM) or
snap a near-cancelling difference to 0; that costs ~1e-13 relative, far below
1e-9, while any difference in the method (a wrong term, row or parameter) is
larger than 1e-6 relative."""
ABS_TOL = 1e-9
"""Absolute tolerance near 0 (e.g. cumulative inertia work back at ~0 J when the car
stops, where a relative tolerance is meaningless)."""


def close(got, want: float | str) -> bool:
    """A cell's value equals the engine's: within the tolerances, NaN shown as #N/A; a
    text (a model's name) exactly."""
    if isinstance(want, str):
        return got == want
    if not math.isfinite(want):
        return got in ("#N/A", "#NUM!", "#DIV/0!")
    if isinstance(got, bool) or not isinstance(got, int | float):
        return False
    return math.isclose(float(got), want, rel_tol=REL_TOL, abs_tol=ABS_TOL)


@functools.lru_cache(maxsize=16)
def formula_cells(path: Path) -> dict[tuple[str, str], str]:
    """{(sheet, coordinate): formula} of every formula cell of a workbook."""
    wb = openpyxl.load_workbook(path, read_only=True)
    out = {}
    try:
        for ws in wb.worksheets:
            for row in ws.iter_rows():
                for cell in row:
                    if cell.data_type == "f":
                        out[(ws.title, cell.coordinate)] = cell.value
    finally:
        wb.close()
    return out


@functools.lru_cache(maxsize=16)
def values(path: Path) -> dict[str, list[list]]:
    """Every sheet's cell values as openpyxl data_only reads them (cached values)."""
    wb = openpyxl.load_workbook(path, read_only=True, data_only=True)
    try:
        return {ws.title: [list(r) for r in ws.iter_rows(values_only=True)] for ws in wb.worksheets}
    finally:
        wb.close()


def _coord(row: int, col: int) -> str:
    return f"{openpyxl.utils.get_column_letter(col + 1)}{row + 1}"


def expected_values(sheets: dict[str, list[list]], result: ScenarioResult) -> dict:
    """{(sheet, coordinate): engine value} of every computed cell, found from the labels.

    Data sheets are recognised by their title row (vehicle id in B1, cycle in
    F1) and their column names; the Summary by its 'vehicle' header rows.
    """
    out = {}
    summary = {(r["vehicle"], r["cycle"]): r for r in result.summary.to_dict(orient="records")}
    phases = {
        (r["vehicle"], r["cycle"], r["phase"]): r for r in result.phases.to_dict(orient="records")
    }
    combined = {r["vehicle"]: r for r in result.combined.to_dict(orient="records")}
    for title, rows in sheets.items():
        if title == "Parameters":
            out |= _parameter_values(rows, result)
            continue
        if title in FIXED_SHEETS and title != "Summary":
            continue
        if title == "Summary":
            r = 0
            while r < len(rows):
                head = rows[r]
                if head and head[0] == "vehicle":  # a table's id row, the last header row
                    names = [str(x) if x is not None else "" for x in head]
                    r += 1
                    while r < len(rows) and rows[r] and rows[r][0] is not None:
                        rec = dict(zip(names, rows[r], strict=False))
                        if "phase" in names:
                            figures = phases[(rec["vehicle"], rec["cycle"], rec["phase"])]
                        elif "cycle" in names:
                            figures = summary[(rec["vehicle"], rec["cycle"])]
                        else:  # a combined-figures table: one row per vehicle
                            figures = combined[rec["vehicle"]]
                        for j, name in enumerate(names):
                            if name in figures and name not in ("vehicle", "cycle", "phase"):
                                want = figures[name]
                                if isinstance(want, float):
                                    out[(title, _coord(r, j))] = want
                        r += 1
                r += 1
            continue
        vehicle, cycle = rows[0][1], rows[0][5]
        table = result.table(vehicle, cycle)
        names = rows[DATA_NAME_ROW]
        for j, name in enumerate(names):
            if name not in table.columns or name == "phase":
                continue
            col = table[name].to_numpy(dtype=float)
            for i, v in enumerate(col):
                out[(title, _coord(DATA_FIRST_ROW + i, j))] = float(v)
    return out


def _parameter_value(result: ScenarioResult, vehicle_id: str, field: str):
    """What a Parameters cell must show: the vehicle's value, or its parent's."""
    vehicle = result.vehicles[vehicle_id]
    for aspect in switchable(vehicle):
        if field == index_key(aspect):
            return float(model_number(vehicle, aspect))
        if field == model_key(aspect):  # a variant's inherited model choice: a formula
            return vehicle.models[aspect].name
    if field in vehicle.parameters:
        return float(vehicle.parameters[field])
    if vehicle.parent is not None:
        return _parameter_value(result, vehicle.parent, field)
    value = cell_parameters(vehicle).get(field)
    return None if value is None else float(value)


def _parameter_values(rows, result: ScenarioResult) -> dict:
    """{(Parameters, coordinate): value} of every vehicle cell of the Parameters sheet."""
    out = {}
    ids = rows[PARAM_HEAD_ROW][PARAM_FIRST_VEHICLE_COL:]
    for r, row in enumerate(rows):
        if r <= PARAM_HEAD_ROW or len(row) <= 4 or not isinstance(row[4], str):
            continue
        for j, vid in enumerate(ids):
            if vid not in result.vehicles:
                continue
            want = _parameter_value(result, vid, row[4])
            # (None: an empty cell; a formula of it, an inherited one, shows 0)
            key = ("Parameters", _coord(r, PARAM_FIRST_VEHICLE_COL + j))
            out[key] = want if isinstance(want, str) else (want or 0.0)
    return out


def summary_column(rows: list[list], name: str, phase: bool = False) -> list:
    """The values of column id ``name`` of the Summary's first per-cycle (or per-phase)
    table holding it, read from the table's id row down to its first empty row."""
    for r, head in enumerate(rows):
        if not head or head[0] != "vehicle" or name not in head or ("phase" in head) != phase:
            continue
        out = []
        j = head.index(name)
        for row in rows[r + 1 :]:
            if not row or row[0] is None:
                break
            out.append(row[j])
        return out
    raise KeyError(name)


def cell(sheets: dict[str, list[list]], sheet: str, coord: str):
    """The value at ``coord`` of a sheet read by :func:`values`."""
    col_letters = "".join(ch for ch in coord if ch.isalpha())
    row = int(coord[len(col_letters) :]) - 1
    col = openpyxl.utils.column_index_from_string(col_letters) - 1
    rows = sheets[sheet]
    if row >= len(rows) or col >= len(rows[row]):
        return None
    return rows[row][col]


def _column_scales(want: dict) -> dict[tuple[str, str], float]:
    """Largest engine magnitude of each (sheet, column letter)."""
    scales: dict[tuple[str, str], float] = {}
    for (sheet, coord), value in want.items():
        key = (sheet, coord.rstrip("0123456789"))
        if isinstance(value, float) and math.isfinite(value):
            scales[key] = max(scales.get(key, 0.0), abs(value))
    return scales


def mismatches(
    path_formulas: Path,
    path_values: Path,
    result: ScenarioResult,
    limit=10,
    column_scale_tol: float = 0.0,
):
    """Formula cells of ``path_formulas`` whose value in ``path_values`` is not the engine's.

    Returns (number of formula cells checked, list of mismatches); a formula cell
    without a known engine value is a mismatch too. ``column_scale_tol`` > 0 also
    accepts a cell within that fraction of its column's largest magnitude (for a
    running sum that returns to ~0, whose rounding scales with the column, not the cell).
    """
    formulas = formula_cells(path_formulas)
    sheets = values(path_values)
    want = expected_values(values(path_formulas), result)
    scales = _column_scales(want) if column_scale_tol else {}
    bad = []
    for key, formula in formulas.items():
        got = cell(sheets, *key)
        if key not in want:
            # an empty phase's SUM(0) or a literal formula would land here
            bad.append((key, formula, got, "no engine value known for this cell"))
        elif not close(got, want[key]):
            scale = scales.get((key[0], key[1].rstrip("0123456789")), 0.0)
            if not (
                scale
                and isinstance(got, int | float)
                and abs(float(got) - want[key]) <= column_scale_tol * scale
            ):
                bad.append((key, formula, got, want[key]))
    return len(formulas), bad[:limit] + (
        [f"... {len(bad) - limit} more"] if len(bad) > limit else []
    )


def sheet_xml_path(z: zipfile.ZipFile, title: str) -> str:
    """The part of an .xlsx archive that holds the sheet named ``title``."""
    book = z.read("xl/workbook.xml").decode()
    rels = z.read("xl/_rels/workbook.xml.rels").decode()
    rid = re.search(rf'<sheet name="{title}" sheetId="\d+" r:id="(rId\d+)"', book).group(1)
    target = re.search(rf'<Relationship Id="{rid}" Type="[^"]+" Target="([^"]+)"', rels).group(1)
    return "xl/" + target
