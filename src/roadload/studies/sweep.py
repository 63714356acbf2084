"""Sweeps: the summary figures of vehicles on cycles for every value of one field."""

from __future__ import annotations

from collections.abc import Callable
from contextvars import ContextVar

import numpy as np
import pandas as pd

from .. import equations as eq
from ..engine import sweep_sums
from ..scenario import Scenario
from ..schema import SweepStudy
from ..study_results import SkippedVehicle, SweepResult
from ..summary import figures_from_sums
from .common import (
    cannot_vary,
    check_field,
    column_of,
    resolved_field,
    study_cycles,
    study_vehicles,
    us_field,
    validated,
)


def _figures_frame(figures: dict, n: int) -> dict:
    return {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)) for k, v in figures.items()}


ChunkMapper = Callable[[Callable, list[tuple]], list]
"""``mapper(function, [args, ...])`` -> ``[function(*args), ...]``, in order, anywhere."""

CHUNK_MAPPER: ContextVar[tuple[ChunkMapper, int] | None] = ContextVar("chunk_mapper", default=None)
"""Where a large sweep's values are evaluated: (a mapper, the values per chunk), or None
for here. A cluster's run task sets it so that a sweep of millions of variants is
spread over the cluster's workers, each holding one chunk at a time."""


def sweep_chunk(cycle, vehicle, constants, parameter, values) -> tuple[dict, dict]:
    """The column sums and other aggregates of some of a sweep's values (a chunk)."""
    return sweep_sums(cycle, vehicle, constants, parameter, values)


def sweep_rows(cycle, vehicle, constants, parameter, values) -> dict[str, np.ndarray]:
    """Summary figures of a vehicle on a cycle for every value of a parameter (vectorised).

    Each variant is computed on its own, so a sweep split into chunks (where
    :data:`CHUNK_MAPPER` says) gives the same bits as one evaluated whole.
    """
    values = np.asarray(values, dtype=float)
    where = CHUNK_MAPPER.get()
    if where is None or values.size <= where[1]:
        sums, fmax = sweep_sums(cycle, vehicle, constants, parameter, values)
        return figures_from_sums(sums, fmax)
    mapper, per_chunk = where
    args = [
        (cycle, vehicle, constants, parameter, values[lo : lo + per_chunk])
        for lo in range(0, values.size, per_chunk)
    ]
    parts = mapper(sweep_chunk, args)
    sums = {name: np.concatenate([p[0][name] for p in parts]) for name in parts[0][0]}
    others = {key: np.concatenate([p[1][key] for p in parts]) for key in parts[0][1]}
    return figures_from_sums(sums, others)


def _derived(field: str, values: np.ndarray) -> dict[str, np.ndarray]:
    """Extra columns a field calls for: Table 2 for the reference speed of Eq. (22)."""
    if field == "rotating_masses.reference_speed_kmh":
        gamma = eq.rotating_mass_factor_at_speed(values)
        # Eq. (23) has no real ratio for a gamma below 1.04 (V_ref above 89 km/h): left
        # empty (NaN) there, not taken as the square root of a negative number
        reachable = gamma >= eq.GAMMA_RATIO_BASE
        ratio = np.full(values.shape, np.nan)
        ratio[reachable] = eq.overall_ratio_from_rotating_mass_factor(gamma[reachable])
        return {"gamma_at_reference_speed": gamma, "overall_ratio": ratio}  # Eq. (8), (23)
    return {}


def run_sweep(scenario: Scenario, index: int, study: SweepStudy):
    given = np.asarray(study.value_list(), dtype=float)
    vehicles = study_vehicles(scenario, index, study, study.vehicles)
    cycles = study_cycles(scenario, index, study, study.cycles)
    us = us_field(study.field)  # a US field (mass_lb): set in SI, its table shows lb
    if us is not None:
        shown, field, values = us[0], us[1], us[2](given)
    else:
        field = resolved_field(scenario, index, study, study.field)
        shown, values = field, given
    if study.vehicles is None:  # every vehicle: those without the field are skipped, and said
        skipped = [
            {"vehicle": v.id, "reason": why}
            for v in vehicles
            if (why := cannot_vary(v, field)) is not None
        ]
        if len(skipped) < len(vehicles):  # none has it: the first one says why, below
            names = {s["vehicle"] for s in skipped}
            vehicles = [v for v in vehicles if v.id not in names]
    else:
        skipped = []  # a vehicle the study names must have the field
    frames = []
    for vehicle in vehicles:
        name = study.field if us is None else field  # as the study gives it, or in SI
        field, parameter = check_field(scenario, index, study, vehicle, name)
        for value in {values.min(), values.max()}:  # the ranges allowed are intervals
            validated(scenario, index, study, vehicle, field, float(value))
        column = column_of(shown)
        for cycle in cycles:
            figures = sweep_rows(cycle, vehicle, scenario.constants, parameter, values)
            frames.append(
                pd.DataFrame(
                    {
                        column: given,
                        **_derived(field, values),
                        "vehicle": vehicle.id,
                        "cycle": cycle.name,
                        **_figures_frame(figures, values.size),
                    }
                )
            )
    table = pd.concat(frames, ignore_index=True)
    return SweepResult(
        id=study.id,
        title=study.title or f"Sweep of {shown}",
        table=table,
        field=shown,
        column=column_of(shown),
        values=tuple(given.tolist()),
        vehicles=tuple(v.id for v in vehicles),
        cycles=tuple(c.name for c in cycles),
        skipped=tuple(SkippedVehicle(**s) for s in skipped),
    )
