"""Formula templates -> cell formulas: the per-interval columns and the Summary figures.

A column's template comes from the model registry through
:func:`roadload.columns.computation` for the models the vehicle used (see
:mod:`roadload.columns` for the template syntax); :func:`compile_template`
turns it into a ``str.format`` string over the row ``{r}`` and the row before
``{p}``, with the vehicle's defined names in place of its parameters.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from xlsxwriter.utility import xl_col_to_name

from ...columns import COLUMNS, REFERENCE_FIELDS, SUMMARY_FIELDS, computation
from ...errors import ExportError
from ...models import CONSTANT_PARAMETERS
from ...resolved import VehicleInputs
from .input_cells import branch_parameters, model_options, switchable
from .layout import index_key

TEMPLATE_FIELD = re.compile(r"\{([^{}]*)\}")
"""A ``{field}`` of a formula template."""

SUMMARY_FORMULAS: dict[str, str] = {
    f.name: f.formula for f in (*SUMMARY_FIELDS, *REFERENCE_FIELDS) if f.formula is not None
}
"""Formula template of every computed summary figure, from the fields' own
(:data:`roadload.columns.SUMMARY_FIELDS`): ``{sum:col}``, ``{max:col}`` and
``{p95:col}`` are the range of the rows of the vehicle x cycle sheet that the row
totals (the template applies SUM, MAX or PERCENTILE), ``{field}`` the cell of
another figure in the same row."""
REFERENCE_INPUTS: frozenset[str] = frozenset(
    f.name for f in REFERENCE_FIELDS if f.formula is None and f.unit
)
"""Figures the scenario gives (written as values): reference and published values."""
TEXT_FIELDS: frozenset[str] = frozenset(f.name for f in REFERENCE_FIELDS if not f.unit)
"""Figures that are text (where a reference comes from)."""
EMPTY_RANGE = {"sum": "0", "max": "NA()", "p95": "NA()"}
"""What ``{sum:...}``, ``{max:...}`` and ``{p95:...}`` become for a phase without samples."""


@dataclass
class CompiledColumn:
    """A per-interval column ready to write: str.format templates over {r} and {p}."""

    index: int
    name: str
    number_format: str
    is_input: bool
    first: str | None
    rest: str | None
    first_template: str | None = None
    """The registry template the first row was compiled from."""
    rest_template: str | None = None
    """The registry template the other rows were compiled from."""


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
    for m in TEMPLATE_FIELD.finditer(template):
        literal = template[pos : m.start()]
        if "{" in literal or "}" in literal:
            raise ExportError(f"{where}: unbalanced brace in formula template {template!r}")
        parts.append(literal)
        pos = m.end()
        parts.append(
            _field(m.group(1), letters, vehicle_names, const_names, own, allow_prev, where)
        )
    rest = template[pos:]
    if "{" in rest or "}" in rest:
        raise ExportError(f"{where}: unbalanced brace in formula template {template!r}")
    parts.append(rest)
    # the literal text holds no brace, so str.format only sees {r} and {p}
    return "".join(parts)


def _field(key, letters, vehicle_names, const_names, own, allow_prev, where) -> str:
    """One ``{field}`` of a template as formula text."""
    if key.startswith("vehicle:"):
        field = key.removeprefix("vehicle:")
        if field not in vehicle_names:
            raise ExportError(
                f"{where}: the formula reads parameter {field!r}, which this vehicle "
                f"does not have (its parameters: {', '.join(vehicle_names)})"
            )
        return vehicle_names[field]
    if key.startswith("const:"):
        field = key.removeprefix("const:")
        if field not in const_names:
            raise ExportError(f"{where}: unknown scenario constant {field!r} in the formula")
        return const_names[field]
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
    return letters[column] + ("{p}" if rel else "{r}")


def _templates(column, vehicle: VehicleInputs) -> tuple[str, str | None]:
    """(formula, first-row formula) of a computed column for the vehicle's models."""
    try:
        how = computation(column.name, vehicle.models)
    except KeyError as exc:
        raise ExportError(
            f"vehicle {vehicle.id!r}: {exc.args[0]}, which gives it no spreadsheet formula "
            "(roadload.models), so the column cannot be written as a formula"
        ) from None
    return how.formula, how.first


def _chosen(column, vehicle: VehicleInputs) -> str | None:
    """The aspect whose dropdown chooses the column's formula, or None (a fixed one)."""
    aspect = column.model
    if aspect not in switchable(vehicle):
        return None
    return aspect if column.name in vehicle.models[aspect].computations else None


def _compile_choice(col, vehicle, vehicle_names, consts, letters, aspect):
    """CHOOSE(model no., formula of each model of ``aspect``): (first, rest, templates)."""
    raw_first, raw_rest, first, rest = [], [], [], []
    for model in model_options(vehicle, aspect):
        where = f"vehicle {vehicle.id!r}, column {col.name}, model {model.name}"
        how = model.computations.get(col.name)
        if how is None:
            raise ExportError(
                f"{where}: the {aspect} model {model.name} gives no spreadsheet formula "
                f"for column {col.name} (roadload.models), so the column cannot be written "
                "as a formula"
            )
        allowed = branch_parameters(vehicle, aspect, model)
        names = {k: v for k, v in vehicle_names.items() if k in allowed}
        first_t = how.first if how.first is not None else how.formula
        raw_first.append(first_t)
        raw_rest.append(how.formula)
        kw = {"own": col.name, "where": where}
        rest.append(compile_template(how.formula, letters, names, consts, allow_prev=True, **kw))
        kw["where"] = where + " (first row)"
        first.append(compile_template(first_t, letters, names, consts, allow_prev=False, **kw))
    index = vehicle_names[index_key(aspect)]

    def choose(index_text, branches):
        return f"CHOOSE({index_text},{','.join(branches)})"

    field = "{" + MODEL_FIELD + aspect + "}"
    return (
        choose(index, first),
        choose(index, rest),
        choose(field, raw_first),
        choose(field, raw_rest),
    )


MODEL_FIELD = "model:"
"""Prefix of the template field of a vehicle's model number (``{model:rotating_masses}``),
in the templates a CompiledColumn records for a dropdown-chosen column."""


def compile_columns(vehicle: VehicleInputs, vehicle_names: dict[str, str]) -> list[CompiledColumn]:
    """Every per-interval column of a vehicle, compiled from the registry.

    A column of a dropdown aspect (:data:`~.layout.SWITCHABLE_ASPECTS`) is
    ``CHOOSE(<vehicle>_<aspect>_model_no, <each model's formula>)``.
    """
    names = {k: v for k, v in vehicle_names.items() if k in vehicle.parameters}
    consts = {p.name: p.name for p in CONSTANT_PARAMETERS}
    letters = {c.name: xl_col_to_name(i) for i, c in enumerate(COLUMNS)}
    out = []
    for i, col in enumerate(COLUMNS):
        where = f"vehicle {vehicle.id!r}, column {col.name}"
        if col.model is None and col.formula is None:
            out.append(CompiledColumn(i, col.name, col.number_format, True, None, None))
            continue
        aspect = _chosen(col, vehicle)
        if aspect is not None:
            first, rest, first_t, rest_t = _compile_choice(
                col, vehicle, vehicle_names, consts, letters, aspect
            )
            out.append(
                CompiledColumn(i, col.name, col.number_format, False, first, rest, first_t, rest_t)
            )
            continue
        rest_t, first_t = _templates(col, vehicle)
        first_t = first_t if first_t is not None else rest_t
        rest = compile_template(
            rest_t, letters, names, consts, own=col.name, allow_prev=True, where=where
        )
        first = compile_template(
            first_t,
            letters,
            names,
            consts,
            own=col.name,
            allow_prev=False,
            where=where + " (first row)",
        )
        out.append(
            CompiledColumn(i, col.name, col.number_format, False, first, rest, first_t, rest_t)
        )
    return out


def example_formula(template: str, vehicle_names: dict[str, str], row: int) -> str:
    """A registry template as a cell formula of 1-based ``row`` (the About sheet's legend),
    with a vehicle's defined names, the constants' names and the row's cells."""
    letters = {c.name: xl_col_to_name(i) for i, c in enumerate(COLUMNS)}
    consts = {p.name: p.name for p in CONSTANT_PARAMETERS}
    text = compile_template(
        template, letters, vehicle_names, consts, own="", allow_prev=row > 1, where="legend"
    )
    return "=" + text.format(r=row, p=row - 1)
