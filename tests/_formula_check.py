"""The workbook's formulas evaluated in Python and compared with the engine, cell by cell.

Each formula template (the registry's, as the workbook compiles it) is
evaluated over the engine's values of the cells it reads, with numpy, on every
row of a vehicle x cycle table: so a formula is compared with the engine's
number one cell at a time, without the rounding a recalculation accumulates
along a cumulative column. The Summary figures' templates are evaluated the
same way over the engine's per-interval tables and figures.

Only arithmetic, numbers, comparisons and the few spreadsheet functions of
:data:`FUNCTIONS` are accepted, so evaluating a template runs nothing else.
(This was an export-time check; it is a test now, run on every model of the
registry and every shipped scenario, so the export reads the result only.)
"""

from __future__ import annotations

import ast
import functools
import re

import numpy as np

from roadload import columns
from roadload.exporters.workbook import SUMMARY_FORMULAS, compile_columns, defined_names
from roadload.exporters.workbook.formulas import MODEL_FIELD
from roadload.exporters.workbook.input_cells import cell_parameters, model_number, switchable
from roadload.resolved import VehicleInputs
from roadload.run import ScenarioResult

REL_TOL = 1e-9
"""Relative tolerance: the engine (numpy) and the template may order the same
operations differently ((a*b)*c against a*(b*c), x^2 against x*x), which costs a few
ulp, ~1e-15 relative; a difference in the method (a wrong term, factor, parameter or
row) is larger than 1e-6 relative."""
ABS_TOL = 1e-9
"""Absolute tolerance near 0, where a relative one is meaningless (a work that cancels
to ~1e-12 J, say)."""

_FIELD = re.compile(r"\{([^{}]*)\}")


def _extreme(pick, *xs):
    """MAX or MIN: of the cells of a range (one array), or elementwise of its arguments."""
    if len(xs) == 1:
        x = np.asarray(xs[0], dtype=float)
        return (np.max(x) if pick is np.maximum else np.min(x)) if x.size else np.nan
    return functools.reduce(pick, xs)


def _max(*xs):
    return _extreme(np.maximum, *xs)


def _min(*xs):
    return _extreme(np.minimum, *xs)


def _sum(x):
    return np.sum(x)


def _if(condition, yes, no):
    return np.where(condition, yes, no)


def _choose(index, *branches):
    """CHOOSE(n, a, b, ...): the n-th branch (n is one cell, the vehicle's model number)."""
    return branches[int(np.asarray(index).flat[0]) - 1]


def _percentile(x, k):
    """PERCENTILE(range, k): linear interpolation between the cells, as numpy's default."""
    x = np.asarray(x, dtype=float)
    return np.percentile(x, float(k) * 100.0) if x.size else np.nan


FUNCTIONS = {
    "AND": np.logical_and,
    "PERCENTILE": _percentile,
    "CHOOSE": _choose,
    "SIGN": np.sign,
    "MAX": _max,
    "MIN": _min,
    "ABS": np.abs,
    "SUM": _sum,
    "IF": _if,
    "NA": lambda: np.nan,
}
"""The spreadsheet functions the templates use, over numpy arrays."""
_NODES = (
    ast.Expression,
    ast.BinOp,
    ast.UnaryOp,
    ast.Name,
    ast.Load,
    ast.Call,
    ast.Compare,
    ast.Add,
    ast.Sub,
    ast.Mult,
    ast.Div,
    ast.Pow,
    ast.USub,
    ast.UAdd,
    ast.Gt,
    ast.GtE,
    ast.Lt,
    ast.LtE,
)


def expression(template: str, name) -> object:
    """A template as compiled Python over the names ``name(field)`` gives its fields."""
    text = _FIELD.sub(lambda m: name(m.group(1)), template).replace("^", "**")
    tree = ast.parse(text, mode="eval")
    for node in ast.walk(tree):
        ok = isinstance(node, _NODES)
        if isinstance(node, ast.Constant):
            ok = isinstance(node.value, int | float) and not isinstance(node.value, bool)
        if isinstance(node, ast.Call):
            ok = isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS
            ok = ok and not node.keywords
        if isinstance(node, ast.Compare):
            ok = len(node.ops) == 1
        assert ok, f"template {template!r} uses {type(node).__name__}, which is not arithmetic"
    return compile(tree, "<formula>", "eval")


def _column_name(key: str) -> str:
    if key.startswith("vehicle:"):
        return "v_" + key.removeprefix("vehicle:")
    if key.startswith("const:"):
        return "k_" + key.removeprefix("const:")
    if key.startswith(MODEL_FIELD):
        return "m_" + key.removeprefix(MODEL_FIELD)
    column, _, rel = key.partition("@")
    return ("p_" if rel else "c_") + column


def evaluate(template: str, env: dict) -> np.ndarray:
    """A template's value over ``env`` (names as :func:`_column_name` gives them)."""
    code = expression(template, _column_name)
    with np.errstate(all="ignore"):
        return np.asarray(eval(code, {"__builtins__": {}, **FUNCTIONS}, env), dtype=float)


def _differ(got, want) -> np.ndarray:
    got, want = np.broadcast_arrays(np.asarray(got, dtype=float), np.asarray(want, dtype=float))
    both_missing = ~np.isfinite(got) & ~np.isfinite(want)
    with np.errstate(all="ignore"):
        same = np.isclose(got, want, rtol=REL_TOL, atol=ABS_TOL)
    return ~(both_missing | same)


def compiled_columns(vehicle: VehicleInputs):
    """The vehicle's columns as the workbook compiles them."""
    return compile_columns(vehicle, defined_names([vehicle.id])[vehicle.id])


def column_mismatches(result: ScenarioResult, vehicle_id: str, cycle: str) -> list[str]:
    """Every formula column of one table evaluated on every row; the cells that differ."""
    vehicle = result.vehicles[vehicle_id]
    table = result.table(vehicle_id, cycle)
    values = {c.name: table[c.name].to_numpy(dtype=float) for c in columns.COLUMNS}
    # every parameter cell the sheet has (another model's: its default, or empty = NaN),
    # and the number of each model choice
    fixed = {f"v_{k}": np.nan if v is None else v for k, v in cell_parameters(vehicle).items()}
    fixed |= {f"v_{k}": v for k, v in vehicle.parameters.items()}
    fixed |= {f"m_{a}": model_number(vehicle, a) for a in switchable(vehicle)}
    fixed |= {f"k_{k}": v for k, v in result.constants.items()}
    first = fixed | {f"c_{k}": v[:1] for k, v in values.items()}
    rest = fixed | {f"c_{k}": v[1:] for k, v in values.items()}
    rest |= {f"p_{k}": v[:-1] for k, v in values.items()}
    bad = []
    for c in compiled_columns(vehicle):
        if c.is_input:
            continue
        want = values[c.name]
        for rows, template, env in (
            (slice(0, 1), c.first_template, first),
            (slice(1, None), c.rest_template, rest),
        ):
            got = evaluate(template, env)
            wrong = np.flatnonzero(_differ(got, want[rows]))
            if wrong.size:
                i = int(wrong[0]) + (rows.start or 0)
                got_i = np.broadcast_to(got, want[rows].shape)[wrong[0]]
                bad.append(
                    f"{vehicle_id} on {cycle}, column {c.name}, cycle row {i} "
                    f"({wrong.size} rows): ={template} gives {got_i!r}, the engine {want[i]!r}"
                )
    return bad


def unused_parameters(vehicle: VehicleInputs) -> list[str]:
    """The vehicle's parameters that the engine reads but no formula of its sheet does."""
    used = set()
    for c in compiled_columns(vehicle):
        for template in (c.first_template, c.rest_template):
            used |= {
                m.group(1).removeprefix("vehicle:")
                for m in _FIELD.finditer(template or "")
                if m.group(1).startswith("vehicle:")
            }
    return [k for k in vehicle.parameters if k not in used]


def _figure_name(key: str) -> str:
    kind, _, column = key.partition(":")
    return f"{kind}_{column}" if column else f"f_{key}"


def _summary_row(result, figures: dict, rows: slice, where: str) -> list[str]:
    table = result.table(figures["vehicle"], figures["cycle"])
    env = {f"f_{k}": v for k, v in figures.items() if isinstance(v, float)}
    for c in columns.COLUMNS:
        rows_of = table[c.name].to_numpy(dtype=float)[rows]
        env[f"sum_{c.name}"] = env[f"max_{c.name}"] = env[f"p95_{c.name}"] = rows_of
    bad = []
    for field, template in SUMMARY_FORMULAS.items():
        want = figures.get(field)
        if want is None or any(
            f"f_{k}" not in env for k in _FIELD.findall(template) if ":" not in k
        ):
            continue  # not in this row (a reference the scenario does not give)
        code = expression(template, _figure_name)
        with np.errstate(all="ignore"):
            got = eval(code, {"__builtins__": {}, **FUNCTIONS}, env)
        if _differ(got, want).any():
            bad.append(f"{where}, {field}: ={template} gives {float(got)!r}, the engine {want!r}")
    return bad


def summary_mismatches(result: ScenarioResult) -> list[str]:
    """Every Summary formula of every cycle and phase row, compared with the engine."""
    bad = []
    for figures in result.summary.to_dict(orient="records"):
        where = f"{figures['vehicle']} on {figures['cycle']}"
        bad += _summary_row(result, figures, slice(None), where)
    for figures in result.phases.to_dict(orient="records"):
        table = result.table(figures["vehicle"], figures["cycle"])
        codes = table["phase"].astype(str).to_numpy()
        rows = np.flatnonzero(codes == str(figures["phase"]))
        span = slice(int(rows[0]), int(rows[-1]) + 1) if rows.size else slice(0, 0)
        where = f"{figures['vehicle']} on {figures['cycle']}, phase {figures['phase']}"
        bad += _summary_row(result, figures, span, where)
    return bad
