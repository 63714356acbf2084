"""The per-interval engine: a drive cycle and a vehicle -> the paper's table.

The engine is one loop over the column registry (:func:`evaluate`); the
discretisation it follows is :data:`roadload.method.DISCRETISATION_RULES`,
the same in the workbook's formulas.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from .columns import NAMES, ROW_AGGREGATES, ROW_COLUMNS, SUM_COLUMNS, aggregate, computation
from .cycles import Cycle
from .models import Model
from .parameters import constant_parameters, resolve_vehicle
from .resolved import VehicleInputs
from .schema import Constants, Vehicle


def evaluate(
    inputs: Mapping[str, np.ndarray],
    parameters: Mapping[str, Any],
    constants: Mapping[str, Any],
    models: Mapping[str, Model],
    names: Sequence[str] = NAMES,
) -> dict[str, np.ndarray]:
    """The columns ``names`` of the per-interval table: one loop over the column registry.

    ``inputs`` holds the cycle's columns (``time_s``, ``speed_kmh``, ``grade``);
    each other column is computed, once, by its :class:`~roadload.models.Computation`
    (:func:`roadload.columns.computation`: the vehicle's model's, else the
    column's own) from the columns, parameters (``vehicle:``) and constants
    (``const:``) it names. A parameter may be an array of shape (n, 1): the
    columns it enters then have shape (n, samples), n variants at once (a
    sweep); a single run is the same code with plain numbers.
    """
    values: dict[str, Any] = dict(inputs)
    scopes = {"vehicle": parameters, "const": constants}

    def value(ref: str):
        scope, _, name = ref.rpartition(":")
        if scope:
            return scopes[scope][name]
        if name not in values:
            comp = computation(name, models)
            values[name] = compact(comp.function(*(value(a) for a in comp.args)))
        return values[name]

    return {name: value(name) for name in names}


def cycle_inputs(cycle: Cycle) -> dict[str, np.ndarray]:
    """The columns a cycle gives: time, speed and grade of every sample."""
    return {"time_s": cycle.time_s, "speed_kmh": cycle.speed_kmh, "grade": cycle.grade}


def compact(values: np.ndarray) -> np.ndarray:
    """A column whose values are all one number as a read-only view of that number (8 bytes
    rather than 8 per row: a feature that is off, such as the battery's columns of a car
    without one, gives columns of zeros); the same values, bit for bit."""
    if isinstance(values, np.ndarray) and values.ndim == 1 and values.size > 1:
        if values.dtype.kind == "f" and (values == values[0]).all():
            return np.broadcast_to(values[:1].copy(), values.shape)  # not a view: frees the rest
    return values


def interval_arrays(
    cycle: Cycle, vehicle: VehicleInputs, constants: Mapping[str, float]
) -> dict[str, np.ndarray]:
    """The per-interval table of a resolved vehicle as a dict of numpy arrays (a computed
    column of one value :func:`compact`, by :func:`evaluate`)."""
    cols = evaluate(cycle_inputs(cycle), vehicle.parameters, constants, vehicle.models)
    return {name: np.asarray(cols[name], dtype=float) for name in NAMES}


def interval_columns(
    cycle: Cycle, vehicle: Vehicle, constants: Constants | None = None
) -> dict[str, np.ndarray]:
    """The per-interval table as a dict of numpy arrays (see :func:`interval_table`)."""
    return interval_arrays(
        cycle, resolve_vehicle(vehicle), constant_parameters(constants or Constants())
    )


def frame(cycle: Cycle, columns: Mapping[str, np.ndarray]) -> pd.DataFrame:
    """The per-interval columns as a DataFrame, with the ``phase`` of each row last."""
    df = pd.DataFrame(columns, copy=False)
    names = [ph.name for ph in cycle.phases]
    df["phase"] = pd.Categorical.from_codes(cycle.phase_index(), categories=names)
    return df


def interval_table(
    cycle: Cycle, vehicle: Vehicle, constants: Constants | None = None
) -> pd.DataFrame:
    """One row per cycle sample with every column of :data:`roadload.columns.COLUMNS`.

    The last column, ``phase``, names the cycle phase each row belongs to.
    """
    return frame(cycle, interval_columns(cycle, vehicle, constants))


SWEEP_CHUNK = 32
"""Variants evaluated together: keeps the (chunk, samples) arrays in cache (32 was
fastest of 32-512 for a 10,000-value mass sweep on WLTC: benchmarks/bench_engine.py)."""


def sweep_sums(
    cycle: Cycle,
    vehicle: Vehicle,
    constants: Constants | None,
    parameter: str,
    values,
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Column sums (:data:`roadload.summary.SUM_COLUMNS`) for many values of one parameter.

    ``parameter`` is a key of the vehicle's parameters or of the constants. The
    variants are evaluated together, :data:`SWEEP_CHUNK` at a time, by
    :func:`evaluate` with the parameter an array of shape (chunk, 1): the code
    of a single run. Returns the sums and the other aggregates of the rows
    (:data:`roadload.columns.ROW_AGGREGATES`: the largest wheel force, ...) of
    each variant, for :func:`roadload.summary.figures_from_sums`.
    """
    resolved = resolve_vehicle(vehicle)
    p0 = resolved.parameters
    c0 = constant_parameters(constants or Constants())
    if parameter not in p0 and parameter not in c0:
        raise KeyError(parameter)
    values = np.asarray(values, dtype=float)
    inputs = cycle_inputs(cycle)
    names = ROW_COLUMNS
    n = values.size
    out = {name: np.empty(n) for name in SUM_COLUMNS}
    others = {key: np.empty(n) for key in ROW_AGGREGATES}
    for lo in range(0, n, SWEEP_CHUNK):
        x = values[lo : lo + SWEEP_CHUNK, None]
        p, c = dict(p0), dict(c0)
        (p if parameter in p0 else c)[parameter] = x
        cols = evaluate(inputs, p, c, resolved.models, names)
        sl = slice(lo, lo + x.shape[0])
        shape = (x.shape[0], cycle.time_s.size)
        for name in SUM_COLUMNS:
            out[name][sl] = np.broadcast_to(cols[name], shape).sum(axis=1)
        for key in ROW_AGGREGATES:
            rows = np.broadcast_to(cols[key.partition(":")[2]], shape)
            others[key][sl] = aggregate(key, rows, axis=-1)
    return out, others
