"""The inverse problem (Section 6): the value of a field at which a figure meets a target."""

from __future__ import annotations

import numpy as np
import pandas as pd
from pydantic import ValidationError

from .. import equations as eq
from ..columns import FIGURE_BY_NAME, delta_pct
from ..engine import interval_table
from ..models import PARAMETER_BY_NAME
from ..parameters import resolve_vehicle
from ..scenario import Scenario
from ..schema import SolveStudy, pydantic_problems
from ..study_results import GridBracket, SolveResult, SolveTarget
from ..summary import totals
from ..units import split_unit
from .common import (
    FIGURES,
    MAX_VALUES,
    StudyError,
    check_field,
    column_of,
    short_number,
    study_cycles,
    study_vehicles,
    validated,
    with_field,
)
from .sweep import sweep_rows


def _brentq():
    """scipy's Brent root finder, imported only when a solve study runs (0.3 s, 36 MiB)."""
    from scipy.optimize import brentq

    return brentq


def _check_study(scenario, index, study: SolveStudy, vehicle, field: str) -> None:
    """A StudyError for a figure, a bound or a published value the solve cannot use."""
    if study.figure not in FIGURES:
        raise StudyError(
            scenario,
            index,
            study,
            "figure",
            f"unknown figure {study.figure!r}; figures: {', '.join(FIGURES)}",
        )
    for value in study.bounds:
        validated(scenario, index, study, vehicle, field, value)
    if study.published_value is not None:  # compared with the solution by Eq. (18)
        try:
            with_field(vehicle, scenario.constants, field, study.published_value)
        except ValidationError as err:
            raise StudyError(
                scenario,
                index,
                study,
                "published_value",
                f"{short_number(study.published_value)} is not a value of {field}: "
                + pydantic_problems(err)[0][1],
            ) from None


def _target(scenario, index, study: SolveStudy, cycle) -> tuple[SolveTarget, dict | None]:
    """The target, and the figures of the target's vehicle (None for a number)."""
    if isinstance(study.target, float | int):
        return SolveTarget(float(study.target)), None
    tv = study.target
    if tv.figure not in FIGURES:
        raise StudyError(
            scenario,
            index,
            study,
            "target.figure",
            f"unknown figure {tv.figure!r}; figures: {', '.join(FIGURES)}",
        )
    (other,) = study_vehicles(scenario, index, study, [tv.vehicle])
    target_vehicle_figures = totals(interval_table(cycle, other, scenario.constants))
    target = SolveTarget(target_vehicle_figures[tv.figure], other.id, tv.figure)
    return target, target_vehicle_figures


def _solution(scenario, index, study: SolveStudy, field: str, figure_at, target_value) -> float:
    """The field's value in the bounds at which the figure meets the target (Brent)."""
    lo, hi = study.bounds

    def residual(x: float) -> float:
        return figure_at(x)[study.figure] - target_value

    f_lo, f_hi = figure_at(lo)[study.figure], figure_at(hi)[study.figure]
    r_lo, r_hi = f_lo - target_value, f_hi - target_value
    unit = _unit(field)
    at_bounds = f"{study.figure} is {f_lo:.6g} at {lo:g}{unit} and {f_hi:.6g} at {hi:g}{unit}"
    if not (np.isfinite(r_lo) and np.isfinite(r_hi) and np.isfinite(target_value)):
        # a figure undefined at a bound (no distance, no fuel) has no crossing to find
        raise StudyError(
            scenario,
            index,
            study,
            "figure",
            f"{at_bounds}, the target {target_value:.6g}: a solve needs the figure and the "
            "target defined at both bounds (per 100 km needs a distance, a saving needs fuel)",
        )
    if np.sign(r_lo) * np.sign(r_hi) > 0:
        raise StudyError(
            scenario,
            index,
            study,
            f"field {field!r}",
            f"no crossing in [{lo:g}, {hi:g}]{unit}: {at_bounds}, the target is "
            f"{target_value:.6g} (both {'above' if r_lo > 0 else 'below'} it); widen the bounds",
        )
    # The figures are piecewise linear in the field (max(W, 0) switches interval by
    # interval), so Brent's bracketing method converges in a few steps; xtol far
    # below the 0.1 kg the issue asks for.
    try:
        return (
            lo
            if r_lo == 0
            else hi
            if r_hi == 0
            else _brentq()(residual, lo, hi, xtol=1e-9 * max(1.0, abs(hi)))
        )
    except (ValueError, RuntimeError) as exc:  # no convergence: the figure jumps or is undefined
        raise StudyError(
            scenario, index, study, f"field {field!r}", f"{at_bounds}: no solution found ({exc})"
        ) from None


def _table(scenario, index, study: SolveStudy, vehicle, cycle, field, parameter, solution, target):
    """The figure over the bounds in steps, with the solution among the values."""
    lo, hi = study.bounds
    step = study.step or (hi - lo) / 12
    if (hi - lo) / step > MAX_VALUES:
        raise StudyError(
            scenario,
            index,
            study,
            "step",
            f"{step:g} gives more than {MAX_VALUES:,} values over the bounds; use a larger step",
        )
    values = np.unique(np.r_[np.arange(lo, hi + step * 1e-9, step), solution])
    rows = sweep_rows(cycle, vehicle, scenario.constants, parameter, values)
    return pd.DataFrame(
        {
            column_of(field): values,
            "vehicle": vehicle.id,
            "cycle": cycle.name,
            study.figure: rows[study.figure],
            "target": target,
            "difference": rows[study.figure] - target,
            "is_solution": values == solution,
        }
    )


def _grid(study: SolveStudy, table: pd.DataFrame, column: str, solution: float):
    """The grid values on each side of the solution, when the study names a step."""
    if study.step is None:
        return None
    grid = table[~table["is_solution"]]
    below, above = grid[grid[column] < solution], grid[grid[column] > solution]
    if below.empty or above.empty:
        return None
    lo, hi = below.iloc[-1], above.iloc[0]
    return GridBracket(
        float(study.step),
        float(lo[column]),
        float(lo[study.figure]),
        float(hi[column]),
        float(hi[study.figure]),
    )


def _amount(value: float, unit: str) -> str:
    text = f"{value:.2f}" if abs(value) >= 1 else f"{value:.4g}"
    return f"{text} {unit}".strip()


def _condition(scenario, study: SolveStudy, vehicle, parameter: str, target: SolveTarget) -> str:
    """The condition solved, as a sentence."""
    figure = FIGURE_BY_NAME[study.figure]
    if target.vehicle is None:
        return f"the {figure.phrase} of {vehicle.name} equals {_amount(target.value, figure.unit)}"
    other = FIGURE_BY_NAME[target.figure]
    value = _amount(target.value, other.unit)
    if target.vehicle == vehicle.id:
        p = PARAMETER_BY_NAME.get(parameter)
        given = resolve_vehicle(vehicle).parameters.get(parameter)
        if p is not None and given is not None:
            unit = "" if p.unit == "-" else f" {p.unit}"
            at = f"at the scenario's {p.label.lower()} of {given:g}{unit}"
            return f"the {figure.phrase} equals the {other.phrase} {at}: {value}"
        return f"the {figure.phrase} equals the {other.phrase} of the vehicle as given: {value}"
    name = next(v.name for v in scenario.vehicles if v.id == target.vehicle)
    return f"the {figure.phrase} of {vehicle.name} equals the {other.phrase} of {name}: {value}"


def _published(study: SolveStudy, solution: float) -> dict:
    """The published value and how the solution differs from it, or {} without one."""
    if study.published_value is None:
        return {}
    return {
        "published_value": study.published_value,
        "published_source": study.published_source,
        "difference": float(solution) - study.published_value,
        "delta_pct": (
            delta_pct(study.published_value, float(solution)) if study.published_value else None
        ),
        "difference_pct": (
            eq.difference_pct(study.published_value, float(solution))
            if study.published_value
            else None
        ),
    }


def run_solve(scenario: Scenario, index: int, study: SolveStudy) -> SolveResult:
    """The value of a field at which a figure of a vehicle on a cycle meets a target."""
    (vehicle,) = study_vehicles(scenario, index, study, [study.vehicle])
    (cycle,) = study_cycles(scenario, index, study, [study.cycle], field="cycle")
    field, parameter = check_field(scenario, index, study, vehicle, study.field)
    _check_study(scenario, index, study, vehicle, field)
    target, target_vehicle_figures = _target(scenario, index, study, cycle)

    def figure_at(x: float) -> dict:
        v, c = with_field(vehicle, scenario.constants, field, x)
        return totals(interval_table(cycle, v, c))

    solution = _solution(scenario, index, study, field, figure_at, target.value)
    at_solution = figure_at(solution)
    table = _table(scenario, index, study, vehicle, cycle, field, parameter, solution, target.value)
    column = column_of(field)
    return SolveResult(
        id=study.id,
        title=study.title or f"{column} at which {study.figure} meets the target",
        table=table,
        field=field,
        column=column,
        vehicle=vehicle.id,
        cycle=cycle.name,
        figure=study.figure,
        target=target,
        bounds=tuple(study.bounds),
        solution=float(solution),
        figures_at_solution=at_solution,
        target_vehicle_figures=target_vehicle_figures,
        condition=_condition(scenario, study, vehicle, parameter, target),
        grid=_grid(study, table, column, solution),
        **_published(study, solution),
    )


def _unit(field: str) -> str:
    """The field's unit with a leading space, for a message ("1200 kg"), or ""."""
    unit = split_unit(column_of(field))[1]
    return f" {unit}" if unit else ""
