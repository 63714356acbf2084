"""The Excel workbook: the paper's method written into the cells as formulas.

One ``<scenario>.xlsx`` per scenario, written with XlsxWriter in
constant-memory mode (rows are streamed to disk in order, so memory stays
flat on large scenarios). Sheets, in order:

* ``About``: title, scenario, tool version, input files with SHA-256, the
  method with its equation numbers, the discretisation conventions and a
  legend of the per-interval columns;
* ``Parameters``: one column per vehicle with every engine input
  (:data:`roadload.parameters.VEHICLE_PARAMETERS`) and the scenario constants
  (:data:`roadload.parameters.CONSTANT_PARAMETERS`). Each value is a defined
  name (``ref_1200_mass_kg``, ``g_m_s2``...), and these cells are the only
  inputs the formulas read;
* ``Summary``: per cycle and per phase, every figure a formula over the
  vehicle x cycle sheets (Eq. 17, 18, 20);
* one sheet per vehicle x cycle: time, speed and grade as values, every other
  column of :data:`roadload.columns.COLUMNS` a formula rendered from its
  template (and from :data:`roadload.columns.MODEL_FORMULAS` for the model the
  vehicle chose), with three native charts beside the table;
* ``Studies`` (only when the scenario has studies): their tables, as values,
  and the studies that could not run with the reason, in the file's order.

The About sheet also lists the run's warnings, the files of other formats
that are older than this run's inputs, and the facts of every cycle's trace
(duration, distance, top speed, extremes), so that a unit slip is seen.

A sheet holds :data:`SHEET_MAX_ROWS` rows: :func:`check_limits` refuses, before
any engine work, a cycle too long for its sheet. The file is written with
ZIP64 allowed, which changes no byte of a workbook that does not need it
(Python's zipfile adds ZIP64 records only to members near 2 GiB and archives
beyond 4 GiB), so builds stay byte-identical.

Every formula cell stores the engine's value as its cached result, so readers
that do not recalculate (pandas, previewers, LibreOffice by default) show the
right numbers. A column whose formula cannot be rendered raises
:class:`~roadload.errors.ExportError`: the workbook never freezes values in
place of the method.
"""

from __future__ import annotations

import ast
import json
import math
import numbers
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xlsxwriter
from xlsxwriter.utility import xl_col_to_name

from .. import engine
from ..columns import (
    COLUMNS,
    MODEL_FORMULAS,
    PHASE_COLUMN,
    REFERENCE_FIELDS,
    SUMMARY_FIELDS,
    model_key,
)
from ..errors import ExportError
from ..naming import safe_name
from ..output import staged_file
from ..parameters import (
    CONSTANT_PARAMETERS,
    GAMMA_MODELS,
    ROLLING_MODELS,
    VEHICLE_PARAMETERS,
    constant_parameters,
    vehicle_parameters,
)
from ..problems import StudyFailure
from ..run import ScenarioResult
from ..study_results import StudyResult
from . import notes

# -- layout -----------------------------------------------------------------

FIXED_SHEETS = ("About", "Parameters", "Summary", "Studies")
"""Sheet names the exporter uses itself; vehicle x cycle sheets never take them."""
SHEET_NAME_MAX = 31
_SHEET_BAD = re.compile(r"[\[\]:*?/\\\x00-\x1f\x7f]")

DATA_TITLE_ROW = 0
DATA_NAME_ROW = 1
DATA_SYMBOL_ROW = 2
DATA_UNIT_ROW = 3
DATA_EQUATION_ROW = 4
DATA_FIRST_ROW = 5
"""0-based row of a vehicle x cycle sheet's first data row (the cycle's row 0)."""
PHASE_COL = len(COLUMNS)
"""0-based column of the phase names, after the numeric columns."""
CHART_COL = PHASE_COL + 2
CHART_ROWS = 16
"""Rows each chart spans (at the default row height)."""

SHEET_MAX_ROWS = 1_048_576
"""Rows of a worksheet (Excel's limit, header rows included)."""
MAX_CYCLE_SAMPLES = SHEET_MAX_ROWS - DATA_FIRST_ROW
"""Most samples a cycle may have to fit its vehicle x cycle sheet below the header rows."""

PARAM_FIRST_VEHICLE_COL = 5
"""0-based column of the first vehicle on the Parameters sheet (F)."""

VALUE_NOTE = "values, not formulas"

_FIELD = re.compile(r"\{([^{}]*)\}")
_NAME_PART = re.compile(r"[^A-Za-z0-9]+")

# Summary figures as formulas. ``{sum:col}`` is SUM over the rows of the
# vehicle x cycle sheet that the row totals (the whole cycle or one phase),
# ``{max:col}`` the MAX over them, ``{field}`` the cell of another figure in
# the same row. They mirror :func:`roadload.summary.totals` and
# :func:`roadload.summary.reference_figures`.
SUMMARY_FORMULAS: dict[str, str] = {
    "duration_s": "SUM({sum:dt_s})",
    "distance_km": "SUM({sum:dist_m})/1000",
    "work_rolling_mj": "SUM({sum:work_rolling_j})/1000000",
    "work_aero_mj": "SUM({sum:work_aero_j})/1000000",
    "work_grade_mj": "SUM({sum:work_grade_j})/1000000",
    "work_inertia_mj": "SUM({sum:work_inertia_j})/1000000",
    "traction_work_mj": "SUM({sum:traction_work_j})/1000000",
    "recoverable_work_mj": "SUM({sum:recoverable_work_j})/1000000",
    "fuel_l": "SUM({sum:fuel_l})",
    "fuel_saved_l": "SUM({sum:fuel_saved_l})",
    "hybrid_fuel_l": "{fuel_l}-{fuel_saved_l}",
    "fuel_l_100km": "IF({distance_km}>0,{fuel_l}*100/{distance_km},NA())",
    "hybrid_fuel_l_100km": "IF({distance_km}>0,{hybrid_fuel_l}*100/{distance_km},NA())",
    "fuel_saving_pct": "IF({fuel_l}>0,{fuel_saved_l}/{fuel_l}*100,NA())",
    "max_force_wheel_n": "MAX({max:force_wheel_n})",
    # Eq. (18), only where the scenario gives the reference value
    "diff_pct": "({reference_fuel_l_100km}-{fuel_l_100km})/{reference_fuel_l_100km}*100",
    "hybrid_diff_pct": "({reference_hybrid_fuel_l_100km}-{hybrid_fuel_l_100km})"
    "/{reference_hybrid_fuel_l_100km}*100",
}
"""Formula template of every computed summary figure."""
REFERENCE_INPUTS = {
    "reference_fuel_l_100km": "fuel_l_100km",
    "reference_hybrid_fuel_l_100km": "hybrid_fuel_l_100km",
}
"""Reference figures given by the scenario (values), by the Reference attribute."""
_EMPTY_RANGE = {"sum": "0", "max": "NA()"}
"""What ``{sum:...}`` and ``{max:...}`` become for a phase without samples."""
SUMMARY_NUMBER_FORMATS = {
    "s": "0.0",
    "km": "0.0000",
    "MJ": "0.0000",
    "L": "0.0000",
    "L/100 km": "0.00",
    "%": "0.00",
    "N": "0.0",
}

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


# -- limits: what a workbook cannot hold, known before the engine runs -----------


def check_limits(scenario) -> None:
    """Raise :class:`ExportError` if a cycle of ``scenario`` is too long for a sheet.

    Cheap (it reads ``cycle.samples`` only), so the caller can refuse the
    workbook before any engine work. Each sample is a row of a vehicle x cycle
    sheet, below its :data:`DATA_FIRST_ROW` header rows.
    """
    for cycle in scenario.cycles:
        samples = int(cycle.samples)
        if samples > MAX_CYCLE_SAMPLES:
            where = str(scenario.path) if getattr(scenario, "path", None) else "<scenario>"
            raise ExportError(
                f"{where}: cycle {cycle.name!r} has {samples:,} samples, but a workbook sheet "
                f"holds {SHEET_MAX_ROWS:,} rows, {MAX_CYCLE_SAMPLES:,} samples below its "
                f"{DATA_FIRST_ROW} header rows: the workbook cannot be written; write the "
                "other formats only (-f csv -f pdf)"
            )


# -- plan: every name and formula, decided before a file is opened ---------------


@dataclass
class _CompiledColumn:
    """A per-interval column ready to write: str.format templates over {r} and {p}."""

    index: int
    name: str
    number_format: str
    is_input: bool
    first: str | None
    rest: str | None
    first_template: str | None = None
    """The registry template of the first row (for the export check)."""
    rest_template: str | None = None


@dataclass
class _DataSheet:
    sheet: str
    vehicle_id: str
    vehicle_name: str
    cycle_name: str
    cycle_title: str
    columns: list[_CompiledColumn]
    n_rows: int
    phase_rows: list[tuple[str, float, float, int | None, int | None]]
    """(phase, start_s, end_s, first 0-based table row, last row) per phase."""


def quote_sheet(name: str) -> str:
    """A sheet name as a formula reference prefix: ``'name'``, apostrophes doubled."""
    return "'" + name.replace("'", "''") + "'"


def sheet_names(pairs: Sequence[tuple[str, str]], taken: Sequence[str] = FIXED_SHEETS) -> list[str]:
    """A valid, unique sheet name for every (vehicle id, cycle name).

    Excel allows 31 characters, none of ``[]:*?/\\``, no apostrophe first or
    last, and compares names without regard to case. Names that collide
    (after shortening, say) get a ``~2``, ``~3``... suffix.
    """
    used = {t.casefold() for t in taken}
    out = []
    for vehicle_id, cycle_name in pairs:
        base = _SHEET_BAD.sub("_", f"{vehicle_id} {cycle_name}").strip().strip("'") or "sheet"
        name = base[:SHEET_NAME_MAX].rstrip().rstrip("'")
        k = 1
        while name.casefold() in used:
            k += 1
            suffix = f"~{k}"
            name = base[: SHEET_NAME_MAX - len(suffix)].rstrip().rstrip("'") + suffix
        used.add(name.casefold())
        out.append(name)
    return out


def _name_prefix(vehicle_id: str) -> str:
    prefix = _NAME_PART.sub("_", vehicle_id).strip("_").lower()
    if not prefix:
        return "vehicle"
    if not prefix[0].isalpha():
        prefix = "v_" + prefix
    return prefix


def defined_names(vehicle_ids: Sequence[str]) -> dict[str, dict[str, str]]:
    """The defined name of every vehicle parameter, by vehicle id and parameter name.

    Names are ``<prefix>_<parameter>`` with the prefix built from the vehicle
    id (ASCII letters, digits and underscores, starting with a letter); Excel
    names ignore case, so two ids that give the same prefix, or a name equal
    to a constant's, get ``_2``, ``_3``... on the prefix. A name with an
    underscore cannot be read as a cell reference (``AB12``, ``R1C1``).
    """
    used = {p.name.casefold() for p in CONSTANT_PARAMETERS}
    out: dict[str, dict[str, str]] = {}
    for vid in vehicle_ids:
        base = _name_prefix(vid)
        prefix, k = base, 1
        while True:
            names = {p.name: f"{prefix}_{p.name}" for p in VEHICLE_PARAMETERS}
            if not any(n.casefold() in used for n in names.values()):
                break
            k += 1
            prefix = f"{base}_{k}"
        used.update(n.casefold() for n in names.values())
        out[vid] = names
    return out


def compile_template(
    template: str,
    letters: dict[str, str],
    vehicle_names: dict[str, str],
    const_names: dict[str, str],
    *,
    own: str,
    allow_prev: bool,
    where: str,
) -> str:
    """A column's formula template -> a ``str.format`` string over ``{r}`` and ``{p}``.

    ``{r}`` is the cell's 1-based row and ``{p}`` the row before. ``vehicle_names``
    holds only the parameters the vehicle has, so a template that reads a
    parameter of another model fails here.
    """
    parts = []
    pos = 0
    for m in _FIELD.finditer(template):
        literal = template[pos : m.start()]
        if "{" in literal or "}" in literal:
            raise ExportError(f"{where}: unbalanced brace in formula template {template!r}")
        parts.append(literal)
        key = m.group(1)
        pos = m.end()
        if key.startswith("vehicle:"):
            field = key.removeprefix("vehicle:")
            if field not in vehicle_names:
                raise ExportError(
                    f"{where}: the formula reads parameter {field!r}, which this vehicle "
                    f"does not have (its parameters: {', '.join(vehicle_names)})"
                )
            parts.append(vehicle_names[field])
            continue
        if key.startswith("const:"):
            field = key.removeprefix("const:")
            if field not in const_names:
                raise ExportError(f"{where}: unknown scenario constant {field!r} in the formula")
            parts.append(const_names[field])
            continue
        column, _, rel = key.partition("@")
        if column not in letters:
            raise ExportError(f"{where}: the formula reads unknown column {column!r}")
        if rel not in ("", "prev"):
            raise ExportError(f"{where}: unknown row reference {key!r} (only '@prev')")
        if rel and not allow_prev:
            raise ExportError(
                f"{where}: the first row's formula reads the row before it ({key!r}); "
                "give the column a 'first' template"
            )
        if not rel and column == own:
            raise ExportError(f"{where}: the formula reads its own cell")
        parts.append(letters[column] + ("{p}" if rel else "{r}"))
    rest = template[pos:]
    if "{" in rest or "}" in rest:
        raise ExportError(f"{where}: unbalanced brace in formula template {template!r}")
    parts.append(rest)
    # the literal text holds no brace, so str.format only sees {r} and {p}
    return "".join(parts)


def _model_template(column, vehicle) -> str:
    model = model_key(vehicle, column.model)
    table = MODEL_FORMULAS.get(column.model, {})
    if model not in table:
        raise ExportError(
            f"vehicle {vehicle.id!r}: the {column.model} model {model!r} has no spreadsheet "
            f"formula (roadload.columns.MODEL_FORMULAS), so column {column.name} cannot be "
            "written as a formula"
        )
    return table[model]


def compile_columns(vehicle, vehicle_names: dict[str, str]) -> list[_CompiledColumn]:
    """Every per-interval column of a vehicle, compiled from the registry."""
    present = vehicle_parameters(vehicle)
    names = {k: v for k, v in vehicle_names.items() if k in present}
    consts = {p.name: p.name for p in CONSTANT_PARAMETERS}
    letters = {c.name: xl_col_to_name(i) for i, c in enumerate(COLUMNS)}
    out = []
    for i, col in enumerate(COLUMNS):
        where = f"vehicle {vehicle.id!r}, column {col.name}"
        if col.model is not None:
            rest_t = _model_template(col, vehicle)
            first_t = col.first
        elif col.formula is not None:
            rest_t, first_t = col.formula, col.first
        else:
            out.append(_CompiledColumn(i, col.name, col.number_format, True, None, None))
            continue
        rest = compile_template(
            rest_t, letters, names, consts, own=col.name, allow_prev=True, where=where
        )
        first = compile_template(
            first_t if first_t is not None else rest_t,
            letters,
            names,
            consts,
            own=col.name,
            allow_prev=False,
            where=where + " (first row)",
        )
        out.append(
            _CompiledColumn(
                i,
                col.name,
                col.number_format,
                False,
                first,
                rest,
                first_t if first_t is not None else rest_t,
                rest_t,
            )
        )
    return out


# -- the formulas checked against the engine -------------------------------------

_CHECK_FUNCTIONS = {
    "SIGN": lambda x: float((x > 0) - (x < 0)),
    "MAX": lambda *xs: float(max(xs)),
    "MIN": lambda *xs: float(min(xs)),
    "ABS": lambda x: float(abs(x)),
}
_CHECK_OPERATORS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.USub, ast.UAdd)
CHECK_REL_TOL = 1e-9
"""Relative tolerance of the export-time check (double rounding, not method, differs)."""


def _check_expression(template: str, where: str):
    """A column template as a compiled Python expression over ``c_``/``p_``/``v_``/``k_`` names.

    Only arithmetic, numbers and the functions of :data:`_CHECK_FUNCTIONS`
    are accepted, so evaluating it runs nothing but arithmetic.
    """

    def sub(m):
        key = m.group(1)
        if key.startswith("vehicle:"):
            return "v_" + key.removeprefix("vehicle:")
        if key.startswith("const:"):
            return "k_" + key.removeprefix("const:")
        column, _, rel = key.partition("@")
        return ("p_" if rel else "c_") + column

    text = _FIELD.sub(sub, template).replace("^", "**")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise ExportError(f"{where}: formula template {template!r} does not parse") from exc
    for node in ast.walk(tree):
        ok = isinstance(
            node, ast.Expression | ast.BinOp | ast.UnaryOp | ast.Name | ast.Load | ast.Call
        ) or isinstance(node, _CHECK_OPERATORS)
        if isinstance(node, ast.Constant):
            ok = isinstance(node.value, int | float) and not isinstance(node.value, bool)
        if isinstance(node, ast.Call):
            ok = isinstance(node.func, ast.Name) and node.func.id in _CHECK_FUNCTIONS
            ok = ok and not node.keywords
        if not ok:
            raise ExportError(
                f"{where}: formula template {template!r} uses {type(node).__name__}, which the "
                "export check cannot evaluate"
            )
    return compile(tree, "<formula>", "eval")


def check_formulas(plan: _DataSheet, table, vehicle, constants, rows: Sequence[int]) -> None:
    """Evaluate every formula column on some rows and compare it with the engine.

    Each formula is fed the engine's values of the cells it reads, so the
    check compares the method cell by cell, not accumulated rounding. A
    column the engine computes some other way (a model without a spreadsheet
    formula) fails here with :class:`ExportError`.
    """
    params = vehicle_parameters(vehicle)
    consts = constant_parameters(constants)
    env_fixed = {"__builtins__": {}, **_CHECK_FUNCTIONS}
    env_fixed.update({f"v_{k}": v for k, v in params.items()})
    env_fixed.update({f"k_{k}": v for k, v in consts.items()})
    values = {c.name: table[c.name].to_numpy(dtype=float) for c in COLUMNS}
    compiled: dict[str, object] = {}
    for i in rows:
        env = dict(env_fixed)
        env.update({f"c_{k}": float(v[i]) for k, v in values.items()})
        if i > 0:
            env.update({f"p_{k}": float(v[i - 1]) for k, v in values.items()})
        for c in plan.columns:
            if c.is_input:
                continue
            template = c.first_template if i == 0 else c.rest_template
            where = f"sheet {plan.sheet!r}, column {c.name}, cycle row {i}"
            if template not in compiled:
                compiled[template] = _check_expression(template, where)
            try:
                got = float(eval(compiled[template], env))  # evaluates arithmetic only
            except (ZeroDivisionError, OverflowError, ValueError):
                got = math.nan
            except NameError as exc:
                raise ExportError(f"{where}: the formula reads {exc.name!r}") from None
            want = float(values[c.name][i])
            same = (math.isnan(got) and not math.isfinite(want)) or math.isclose(
                got, want, rel_tol=CHECK_REL_TOL, abs_tol=CHECK_REL_TOL
            )
            if not same:
                raise ExportError(
                    f"{where}: the workbook's formula ={template} gives {got!r} but the engine "
                    f"computed {want!r}; the engine uses a model the workbook cannot express "
                    "as this formula"
                )


def check_parameters_used(vehicle, columns: list[_CompiledColumn]) -> None:
    """Every parameter the engine reads from the vehicle must be read by a formula."""
    used = set()
    for c in columns:
        for template in (c.first_template, c.rest_template):
            for m in _FIELD.finditer(template or ""):
                if m.group(1).startswith("vehicle:"):
                    used.add(m.group(1).removeprefix("vehicle:"))
    unused = [k for k in vehicle_parameters(vehicle) if k not in used]
    if unused:
        raise ExportError(
            f"vehicle {vehicle.id!r}: the engine uses parameter(s) {', '.join(unused)}, which no "
            "formula of roadload.columns reads; the workbook cannot express this model"
        )


def _sample_rows(n: int) -> list[int]:
    return sorted({i for i in (0, 1, 2, n // 4, n // 2, 3 * n // 4, n - 2, n - 1) if 0 <= i < n})


def _phase_rows(table, cycle, where: str) -> list[tuple[str, float, float, int | None, int | None]]:
    codes = table["phase"].cat.codes.to_numpy()
    out = []
    for k, ph in enumerate(cycle.phases):
        rows = np.flatnonzero(codes == k)
        if rows.size == 0:
            out.append((ph.name, ph.start_s, ph.end_s, None, None))
            continue
        first, last = int(rows[0]), int(rows[-1])
        if last - first + 1 != rows.size:
            raise ExportError(f"{where}: the rows of phase {ph.name!r} are not contiguous")
        out.append((ph.name, ph.start_s, ph.end_s, first, last))
    return out


def plan_sheets(result: ScenarioResult) -> tuple[dict[str, dict[str, str]], list[_DataSheet]]:
    """Defined names and the vehicle x cycle sheets; raises ExportError before writing."""
    scenario = result.scenario
    names = defined_names([v.id for v in scenario.vehicles])
    pairs = [(v, c) for v in scenario.vehicles for c in scenario.cycles]
    sheets = sheet_names([(v.id, c.name) for v, c in pairs])
    compiled = {v.id: compile_columns(v, names[v.id]) for v in scenario.vehicles}
    for v in scenario.vehicles:
        check_parameters_used(v, compiled[v.id])
    plans = []
    for (vehicle, cycle), sheet in zip(pairs, sheets, strict=True):
        table = result.table(vehicle.id, cycle.name)
        where = f"vehicle {vehicle.id!r} on cycle {cycle.name!r}"
        plan = _DataSheet(
            sheet=sheet,
            vehicle_id=vehicle.id,
            vehicle_name=vehicle.name,
            cycle_name=cycle.name,
            cycle_title=cycle.title,
            columns=compiled[vehicle.id],
            n_rows=len(table),
            phase_rows=_phase_rows(table, cycle, where),
        )
        check_formulas(plan, table, vehicle, scenario.constants, _sample_rows(len(table)))
        plans.append(plan)
    missing = [
        f.name
        for f in (*SUMMARY_FIELDS, *REFERENCE_FIELDS)
        if f.name not in SUMMARY_FORMULAS
        and f.name not in REFERENCE_INPUTS
        and f.name != "reference_source"
    ]
    if missing:
        raise ExportError(f"summary field(s) {', '.join(missing)} have no workbook formula")
    return names, plans


# -- writing ------------------------------------------------------------------


def _cached(value: float, error: str = "#NUM!"):
    """A formula's cached result: the engine's number, or an error code for NaN/inf."""
    return value if math.isfinite(value) else error


class _Formats:
    """The workbook's cell formats, one object per distinct look."""

    def __init__(self, wb: xlsxwriter.Workbook):
        self.title = wb.add_format({"bold": True, "font_size": 14})
        self.bold = wb.add_format({"bold": True})
        self.head = wb.add_format({"bold": True, "bottom": 1, "text_wrap": True, "valign": "top"})
        self.sub = wb.add_format({"italic": True, "font_color": "#555555"})
        self.wrap = wb.add_format({"text_wrap": True, "valign": "top"})
        self.input = wb.add_format({"bg_color": "#FFF2CC", "border": 1, "num_format": "General"})
        self.link = wb.add_format({"font_color": "blue", "underline": 1})
        self._facts: dict[str, object] = {}
        self.warn = wb.add_format({"bold": True, "font_color": "#9C0006", "bg_color": "#FFC7CE"})
        self._wb = wb
        self._num: dict[str, object] = {}

    def fact(self, num_format: str):
        """A left-aligned number (the About sheet's cycle facts)."""
        if num_format not in self._facts:
            self._facts[num_format] = self._wb.add_format(
                {"num_format": num_format, "align": "left"}
            )
        return self._facts[num_format]

    def number(self, num_format: str):
        if num_format not in self._num:
            self._num[num_format] = self._wb.add_format({"num_format": num_format})
        return self._num[num_format]


def _write_strings(ws, row: int, col: int, texts: Sequence[str], fmt=None) -> None:
    for j, text in enumerate(texts):
        if text:
            ws.write_string(row, col + j, str(text), fmt)


PARAM_VEHICLE_WIDTH = 24
"""Width of a vehicle's column on the Parameters sheet [characters]."""
LINE_HEIGHT_PT = 15.0
"""Height of one line of the default 11 pt font [pt]."""


def _fit_row(ws, row: int, cells: Sequence[tuple[str, float]]) -> None:
    """Set a row tall enough for its wrapped text: ``cells`` are (text, column width).

    Neither XlsxWriter nor LibreOffice (when it loads an .xlsx) sizes a row to
    its wrapped text, so long text would overlap the next row. The estimate
    takes a column width in characters, with a margin for proportional fonts.
    """
    lines = 1
    for text, width in cells:
        per_line = max(1.0, width * 1.1)
        lines = max(lines, sum(max(1, math.ceil(len(p) / per_line)) for p in str(text).split("\n")))
    if lines > 1:
        ws.set_row(row, LINE_HEIGHT_PT * lines)


ABOUT_WIDTHS = (24, 90, 68)


def _paragraphs(ws, row: int, f: _Formats, heading: str, lines) -> int:
    """A heading, then one wrapped paragraph a row in column B; returns the row after a gap."""
    ws.write_string(row, 0, heading, f.head)
    row += 1
    for line in lines:
        _fit_row(ws, row, [(line, ABOUT_WIDTHS[1])])
        ws.write_string(row, 1, line, f.wrap)
        row += 1
    return row + 1


def _write_problems(ws, f: _Formats, row: int, result: ScenarioResult, context: dict) -> int:
    """Warnings (with their place), stale files and failed studies; returns the next row."""
    path = result.scenario.path
    ws.write_string(row, 0, "Warnings", f.head)
    _write_strings(ws, row, 1, ["warning", "where (file: field or cycle)"], f.head)
    row += 1
    if not result.warnings:
        ws.write_string(row, 1, "none: every input is within the plausibility checks")
        row += 1
    for w in result.warnings:
        place = notes.warning_place(w, path)
        _fit_row(ws, row, [(w.message, ABOUT_WIDTHS[1]), (place, ABOUT_WIDTHS[2])])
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
        _fit_row(ws, row, [(line, ABOUT_WIDTHS[1])])
        ws.write_string(row, 0, "note", f.warn)
        ws.write_string(row, 1, line, f.wrap)
        row += 1
    return row + 1


FACT_FORMATS = {"": "0", "s": "0.0", "km": "0.000", "km/h": "0.0", "m/s2": "0.00", "%": "0.00"}
"""Number formats of the cycle facts by unit (the cells hold the full values)."""
FACT_WIDTH = 13
"""Width of a cycle-facts column right of the About text [characters]."""


def _write_cycle_facts(ws, f: _Formats, row: int, result: ScenarioResult) -> int:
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
    _fit_row(ws, row, list(zip(heads, widths, strict=False)))
    ws.write_string(row, 0, "cycle", f.head)
    _write_strings(ws, row, 1, heads, f.head)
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


def _write_about(wb, ws, f: _Formats, result: ScenarioResult, context: dict, plans) -> None:
    scenario = result.scenario
    for k, width in enumerate(ABOUT_WIDTHS):
        ws.set_column(k, k, width)
    # the cycle-facts table runs on past the text columns
    ws.set_column(len(ABOUT_WIDTHS), len(notes.FACT_COLUMNS), FACT_WIDTH)
    row = 0
    ws.write_string(row, 0, scenario.title, f.title)
    row += 2
    facts = [
        ("Scenario", scenario.id),
        ("Description", scenario.spec.description),
        ("Tool", f"roadload {context['version']}"),
        ("Built", context["build_time"].isoformat()),
        (
            "Paper",
            "Backward-Facing Analysis for the Preliminary Estimation of the Vehicle Fuel "
            "Consumption, Sustainability 2023, 15(6), 5344",
        ),
    ]
    for label, text in facts:
        _fit_row(ws, row, [(str(text), ABOUT_WIDTHS[1])])
        ws.write_string(row, 0, label, f.bold)
        ws.write_string(row, 1, str(text), f.wrap)
        row += 1
    row += 1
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
    row += 1
    row = _write_problems(ws, f, row, result, context)
    row = _write_cycle_facts(ws, f, row, result)
    row = _paragraphs(ws, row, f, "Method", METHOD_LINES)
    row = _paragraphs(ws, row, f, "Discretisation", engine.discretisation_rules())
    how_to_use = (
        "The yellow cells of the Parameters sheet are the only inputs of the formulas: change "
        "a mass or a drag coefficient there and every interval, total and chart follows.",
        "Each vehicle x cycle sheet holds the cycle's time, speed and grade as values and every "
        "other column as a formula of the row (and the row before); the Summary sheet totals "
        "them per cycle and per phase.",
        "Every formula cell also stores the value roadload computed, for readers that do not "
        "recalculate. The Studies sheet, when present, holds " + VALUE_NOTE + ".",
        "Printing gives the charts of each vehicle x cycle sheet on one page, not the data.",
    )
    row = _paragraphs(ws, row, f, "How to use", how_to_use)
    ws.write_string(row, 0, "Sheets", f.head)
    ws.write_string(row, 1, "vehicle / cycle", f.head)
    row += 1
    for p in plans:
        ws.write_url(row, 0, f"internal:{quote_sheet(p.sheet)}!A1", f.link, p.sheet)
        ws.write_string(row, 1, f"{p.vehicle_id} / {p.cycle_name}")
        row += 1
    row += 1
    ws.write_string(row, 0, "Columns", f.head)
    _write_strings(ws, row, 1, ["name [unit]: description (equation)", "formula template"], f.head)
    row += 1
    for col in (*COLUMNS, PHASE_COLUMN):
        unit = f" [{col.unit}]" if col.unit else ""
        eq = f" ({col.equation})" if col.equation else ""
        described = f"{col.symbol}{unit}: {col.description}{eq}"
        if col.model:
            template = "\n".join(f"{k}: ={v}" for k, v in MODEL_FORMULAS[col.model].items())
        elif col.formula:
            template = f"={col.formula}" + (f"  (first row: ={col.first})" if col.first else "")
        else:
            template = "value from the cycle"
        _fit_row(ws, row, [(described, ABOUT_WIDTHS[1]), (template, ABOUT_WIDTHS[2])])
        ws.write_string(row, 0, col.name)
        ws.write_string(row, 1, described, f.wrap)
        ws.write_string(row, 2, template, f.wrap)
        row += 1
    ws.set_landscape()
    ws.set_paper(9)
    ws.fit_to_pages(1, 0)
    ws.print_area(0, 0, row, max(2, len(notes.FACT_COLUMNS)))


def _write_parameters(wb, ws, f: _Formats, result: ScenarioResult, names) -> None:
    scenario = result.scenario
    vehicles = scenario.vehicles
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
    _write_strings(ws, row, 0, ["Parameter", "Symbol", "Unit", "Equation", "Field"], f.head)
    for j, v in enumerate(vehicles):
        ws.write_string(row, PARAM_FIRST_VEHICLE_COL + j, v.id, f.head)
    row += 1
    text_rows = [
        ("Vehicle name", "", "", "", "name", [v.name for v in vehicles]),
        (
            "Rolling-resistance model",
            "f_r",
            "",
            "Eq. (3)/(4)",
            "rolling_resistance",
            [
                "road_load: f0 + f1 V + f2 V^2 in place of Eq. (2)-(5)"
                if v.road_load is not None
                else f"{v.rolling_resistance.model}: "
                f"{ROLLING_MODELS.get(v.rolling_resistance.model, '')}"
                for v in vehicles
            ],
        ),
        (
            "Rotating-mass model",
            "gamma",
            "",
            "Eq. (7)/(8), (22)",
            "rotating_masses",
            [
                f"{v.rotating_masses.model}: {GAMMA_MODELS.get(v.rotating_masses.model, '')}"
                for v in vehicles
            ],
        ),
        ("Fuel", "", "", "", "fuel", [v.fuel.name for v in vehicles]),
        ("Fuel data source", "", "", "", "fuel.source", [v.fuel.source for v in vehicles]),
    ]
    for label, sym, unit, eq, field, texts in text_rows:
        _fit_row(ws, row, [(t, PARAM_VEHICLE_WIDTH) for t in texts])
        _write_strings(ws, row, 0, [label, sym, unit, eq, field])
        _write_strings(ws, row, PARAM_FIRST_VEHICLE_COL, texts, f.wrap)
        row += 1
    values = [vehicle_parameters(v) for v in vehicles]
    for p in VEHICLE_PARAMETERS:
        _write_strings(ws, row, 0, [p.label, p.symbol, p.unit, p.equation, p.name])
        for j, v in enumerate(vehicles):
            if p.name not in values[j]:
                continue
            col = PARAM_FIRST_VEHICLE_COL + j
            ws.write_number(row, col, values[j][p.name], f.input)
            ref = f"=Parameters!${xl_col_to_name(col)}${row + 1}"
            wb.define_name(names[v.id][p.name], ref)
        row += 1
    row += 1
    ws.write_string(row, 0, "Scenario constants", f.head)
    ws.write_string(row, PARAM_FIRST_VEHICLE_COL, "value", f.head)
    row += 1
    consts = constant_parameters(scenario.constants)
    for p in CONSTANT_PARAMETERS:
        _write_strings(ws, row, 0, [p.label, p.symbol, p.unit, p.equation, p.name])
        ws.write_number(row, PARAM_FIRST_VEHICLE_COL, consts[p.name], f.input)
        wb.define_name(p.name, f"=Parameters!${xl_col_to_name(PARAM_FIRST_VEHICLE_COL)}${row + 1}")
        row += 1
    row += 1
    ws.write_string(row, 0, "Defined names", f.head)
    row += 1
    for v in vehicles:
        ws.write_string(row, 0, v.id)
        ws.write_string(row, 1, f"{names[v.id]['mass_kg'].removesuffix('_mass_kg')}_<field>")
        row += 1
    ws.freeze_panes(4, PARAM_FIRST_VEHICLE_COL)
    ws.set_landscape()
    ws.set_paper(9)
    ws.fit_to_pages(1, 1)
    ws.print_area(0, 0, row, max(last_col, PARAM_FIRST_VEHICLE_COL))


def _add_charts(wb, ws, plan: _DataSheet) -> int:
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
    for column, label in (
        ("work_rolling_cum_j", "rolling, Eq. (12)"),
        ("work_aero_cum_j", "aerodynamic, Eq. (13)"),
        ("work_grade_cum_j", "grade"),
        ("work_inertia_cum_j", "inertia, Eq. (14)"),
    ):
        work.add_series(series(column, label))
    fuel = scatter("Cumulative fuel", "fuel [L]")
    fuel.add_series(series("fuel_cum_l", "conventional, Eq. (15)"))
    fuel.add_series(series("hybrid_fuel_cum_l", "mild hybrid, Eq. (20)"))
    for k, chart in enumerate((speed, work, fuel)):
        ws.insert_chart(k * CHART_ROWS, CHART_COL, chart, {"x_offset": 5, "y_offset": 5})
    return 3 * CHART_ROWS


def _write_data_sheet(wb, ws, f: _Formats, plan: _DataSheet, table) -> None:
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
        _write_strings(ws, row, 0, texts, f.head if row == DATA_NAME_ROW else f.sub)
    ws.set_column(0, PHASE_COL - 1, 12)
    ws.set_column(PHASE_COL, PHASE_COL, 14)

    specs = []
    for c in plan.columns:
        values = table[c.name].to_numpy(dtype=float)
        if c.is_input and not np.isfinite(values).all():
            raise ExportError(f"sheet {plan.sheet!r}: column {c.name} has non-finite values")
        specs.append((c.index, c.is_input, c.first, c.rest, f.number(c.number_format), values))
    phases = [str(x) for x in table["phase"].tolist()]
    columns = [
        (j, is_input, first, rest, fmt, vals.tolist())
        for j, is_input, first, rest, fmt, vals in specs
    ]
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
    last_chart_row = _add_charts(wb, ws, plan)
    ws.set_landscape()
    ws.set_paper(9)
    ws.fit_to_pages(1, 1)
    ws.print_area(0, CHART_COL, last_chart_row, CHART_COL + 12)
    ws.set_footer("&L&A&RPage &P of &N")


def _range(sheet: str, column: str, first: int, last: int) -> str:
    letter = xl_col_to_name(COLUMNS.index(_column(column)))
    return f"{quote_sheet(sheet)}!${letter}${first + 1}:${letter}${last + 1}"


def _column(name: str):
    for c in COLUMNS:
        if c.name == name:
            return c
    raise ExportError(f"summary formula reads unknown column {name!r}")


def _summary_formula(
    field: str, sheet: str, rows: tuple[int, int] | None, cells: dict[str, str]
) -> str:
    """Render a SUMMARY_FORMULAS template for a row totalling ``rows`` (0-based, inclusive)."""
    template = SUMMARY_FORMULAS[field]

    def sub(m):
        key = m.group(1)
        kind, _, column = key.partition(":")
        if column:
            if kind not in _EMPTY_RANGE:
                raise ExportError(f"summary field {field}: unknown function {kind!r}")
            if rows is None:  # a phase without samples
                return _EMPTY_RANGE[kind]
            return _range(sheet, column, DATA_FIRST_ROW + rows[0], DATA_FIRST_ROW + rows[1])
        if key not in cells:
            raise ExportError(f"summary field {field}: reads {key!r}, which is not in its row")
        return cells[key]

    return _FIELD.sub(sub, template)


def _write_summary_block(
    ws,
    f: _Formats,
    row: int,
    title: str,
    lead: list[tuple[str, str, str]],
    fields: list,
    records: list[tuple[list, _DataSheet, tuple[int, int] | None, dict]],
) -> int:
    """One table of the Summary sheet; returns the row after it."""
    ws.write_string(row, 0, title, f.bold)
    row += 1
    heads = [*(name for name, _, _ in lead), *(fl.name for fl in fields)]
    descriptions = [*(d for _, d, _ in lead), *(fl.description for fl in fields)]
    units = [*(u for _, _, u in lead), *(fl.unit for fl in fields)]
    equations = [*("" for _ in lead), *(fl.equation for fl in fields)]
    _write_strings(ws, row, 0, heads, f.head)
    _write_strings(ws, row + 1, 0, descriptions, f.sub)
    _write_strings(ws, row + 2, 0, units, f.sub)
    _write_strings(ws, row + 3, 0, equations, f.sub)
    row += 4
    n_lead = len(lead)
    field_cols = {fl.name: n_lead + k for k, fl in enumerate(fields)}
    for lead_values, plan, rows, figures in records:
        for j, value in enumerate(lead_values):
            if j == 2 and lead[j][0] == "sheet":
                ws.write_url(row, j, f"internal:{quote_sheet(value)}!A1", f.link, value)
            elif isinstance(value, str):
                ws.write_string(row, j, value)
            else:
                ws.write_number(row, j, float(value))
        cells = {name: f"{xl_col_to_name(col)}{row + 1}" for name, col in field_cols.items()}
        for fl in fields:
            col = field_cols[fl.name]
            value = figures.get(fl.name)
            if fl.name == "reference_source":
                ws.write_string(row, col, str(value or ""))
                continue
            if fl.name in REFERENCE_INPUTS:
                if value is not None and math.isfinite(value):
                    ws.write_number(row, col, float(value), f.input)
                continue
            reference_of = {
                "diff_pct": "reference_fuel_l_100km",
                "hybrid_diff_pct": "reference_hybrid_fuel_l_100km",
            }.get(fl.name)
            if reference_of is not None:
                ref = figures.get(reference_of)
                if ref is None or not math.isfinite(ref):
                    continue
            formula = _summary_formula(fl.name, plan.sheet, rows, cells)
            fmt = f.number(SUMMARY_NUMBER_FORMATS.get(fl.unit, "0.0000"))
            ws.write_formula(row, col, formula, fmt, _cached(float(value), "#N/A"))
        row += 1
    return row + 1


def _write_summary(ws, f: _Formats, result: ScenarioResult, plans: list[_DataSheet]) -> None:
    with_refs = "reference_fuel_l_100km" in result.summary.columns
    fields = [*SUMMARY_FIELDS, *(REFERENCE_FIELDS if with_refs else ())]
    by_pair = {(r["vehicle"], r["cycle"]): r for r in result.summary.to_dict(orient="records")}
    phase_rows: dict[tuple, dict] = {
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
    lead = [("vehicle", "vehicle id", ""), ("cycle", "cycle", ""), ("sheet", "data sheet", "")]
    records = []
    for p in plans:
        figures = by_pair[(p.vehicle_id, p.cycle_name)]
        rows = (0, p.n_rows - 1)
        records.append(([p.vehicle_id, p.cycle_name, p.sheet], p, rows, figures))
    row = _write_summary_block(ws, f, 3, "Per cycle", lead, fields, records)
    lead_ph = [
        *lead,
        ("phase", "phase", ""),
        ("start_s", "phase start", "s"),
        ("end_s", "phase end", "s"),
    ]
    records = []
    for p in plans:
        for name, start, end, first, last in p.phase_rows:
            figures = phase_rows[(p.vehicle_id, p.cycle_name, name)]
            rows = None if first is None else (first, last)
            records.append(
                ([p.vehicle_id, p.cycle_name, p.sheet, name, start, end], p, rows, figures)
            )
    row = _write_summary_block(ws, f, row, "Per phase", lead_ph, list(SUMMARY_FIELDS), records)
    n_cols = len(lead_ph) + len(SUMMARY_FIELDS)
    ws.set_column(0, 2, 16)
    ws.set_column(3, max(n_cols, len(lead) + len(fields)), 13)
    ws.freeze_panes(0, 3)
    ws.set_landscape()
    ws.set_paper(9)
    ws.fit_to_pages(1, 0)
    ws.print_area(0, 0, row, max(n_cols, len(lead) + len(fields)) - 1)
    ws.set_footer("&L&A&RPage &P of &N")


def _write_value(ws, row: int, col: int, value) -> None:
    if value is None:
        return
    if isinstance(value, bool | np.bool_):
        ws.write_boolean(row, col, bool(value))
    elif isinstance(value, numbers.Real):
        number = float(value)
        if math.isfinite(number):
            ws.write_number(row, col, number)
    elif isinstance(value, str):
        ws.write_string(row, col, value)
    else:
        try:
            missing = bool(value != value)  # pandas NA / NaT
        except (TypeError, ValueError):
            missing = False
        if not missing:
            ws.write_string(row, col, str(value))


def _write_studies(ws, f: _Formats, studies: Sequence[StudyResult | StudyFailure]) -> None:
    ws.write_string(0, 0, "Studies", f.title)
    ws.write_string(
        1,
        0,
        f"These tables are {VALUE_NOTE}: roadload computed them when the report was built; "
        "they do not follow edits to the Parameters sheet.",
        f.sub,
    )
    row = 3
    width = 2
    for study in studies:
        if isinstance(study, StudyFailure):
            row = _write_failed_study(ws, f, row, study)
            continue
        ws.write_string(row, 0, study.title or study.id, f.bold)
        row += 1
        _write_strings(ws, row, 0, ["id", study.id, "kind", study.kind, VALUE_NOTE], f.sub)
        row += 1
        columns = [str(c) for c in study.table.columns]
        width = max(width, len(columns))
        _write_strings(ws, row, 0, columns, f.head)
        row += 1
        for record in study.table.itertuples(index=False, name=None):
            for j, value in enumerate(record):
                _write_value(ws, row, j, value)
            row += 1
        details = study.to_json()
        if details:
            ws.write_string(row, 0, "details", f.bold)
            row += 1
            for key, value in details.items():
                ws.write_string(row, 0, str(key))
                if isinstance(value, dict | list | tuple):
                    text = json.dumps(value, ensure_ascii=False, default=str)
                    if len(text) > 32000:
                        text = text[:32000] + " ... (see the study's JSON file)"
                    ws.write_string(row, 1, text)
                else:
                    _write_value(ws, row, 1, value)
                row += 1
        row += 1
    ws.set_column(0, width, 16)
    ws.set_landscape()
    ws.set_paper(9)
    ws.fit_to_pages(1, 0)
    ws.print_area(0, 0, row, width)


def _write_failed_study(ws, f: _Formats, row: int, failure: StudyFailure) -> int:
    """A study that could not run, in its place: title, id and kind, the reason."""
    name = failure.title or failure.id or failure.label
    ws.write_string(row, 0, f"{name} (could not run)", f.bold)
    row += 1
    _write_strings(
        ws, row, 0, ["id", failure.id or failure.label, "kind", failure.kind or ""], f.sub
    )
    row += 1
    ws.write_string(row, 0, "could not run", f.warn)
    ws.write_string(row, 1, notes.failure_text(failure))
    return row + 2


def write_workbook(result: ScenarioResult, folder: Path, context: dict) -> list[Path]:
    """Write ``folder/<scenario>.xlsx``; returns ``[path]``.

    ``context`` is :func:`roadload.report.report_context`'s: ``version``,
    ``inputs`` and ``build_time`` (the document's fixed creation date, so the
    same inputs give the same bytes). Raises :class:`ExportError`, before any
    file is created, when a column cannot be written as a formula.
    """
    check_limits(result.scenario)
    names, plans = plan_sheets(result)
    path = Path(folder) / f"{safe_name(result.scenario.id)}.xlsx"
    with staged_file(path) as tmp:
        wb = xlsxwriter.Workbook(
            str(tmp),
            {
                "constant_memory": True,
                "strings_to_formulas": False,
                "strings_to_urls": False,
                "strings_to_numbers": False,
                # a long cycle's sheet can pass 2 GiB; no byte changes below that
                "use_zip64": True,
            },
        )
        try:
            _write_all(wb, result, context, names, plans)
        finally:
            wb.close()
    return [path]


def _write_all(wb, result: ScenarioResult, context: dict, names, plans) -> None:
    scenario = result.scenario
    wb.set_properties(
        {
            "title": scenario.title,
            "subject": f"roadload scenario {scenario.id}",
            "author": "roadload",
            "comments": f"written by roadload {context['version']}",
            "created": context["build_time"],
        }
    )
    f = _Formats(wb)
    about = wb.add_worksheet("About")
    params = wb.add_worksheet("Parameters")
    summary = wb.add_worksheet("Summary")
    data_sheets = [wb.add_worksheet(p.sheet) for p in plans]
    has_studies = bool(result.studies or result.failed_studies)
    studies = wb.add_worksheet("Studies") if has_studies else None
    _write_about(wb, about, f, result, context, plans)
    _write_parameters(wb, params, f, result, names)
    _write_summary(summary, f, result, plans)
    for ws, plan in zip(data_sheets, plans, strict=True):
        _write_data_sheet(wb, ws, f, plan, result.table(plan.vehicle_id, plan.cycle_name))
    if studies is not None:
        _write_studies(studies, f, notes.ordered_studies(result))
