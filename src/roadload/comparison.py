"""Variants side by side: each vehicle against the scenario's baseline vehicle.

A scenario with several vehicles is usually a base car and its variants; a
reviewer asks first what each variant changes (its parameters and models) and
what that does to the figures. This module answers both from the run's
results, for every exporter to print.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from .resolved import VehicleInputs

COMPARED: tuple[str, ...] = (
    "fuel_l_100km",
    "hybrid_fuel_l_100km",
    "fuel_saving_pct",
    "traction_work_mj",
    "recoverable_work_mj",
    "max_force_wheel_n",
)
"""The summary figures compared with the baseline (summary.csv's names and units)."""


@dataclass(frozen=True)
class Variants:
    """Every vehicle of a scenario against its baseline."""

    baseline: str
    """Id of the vehicle the others are compared with."""
    table: pd.DataFrame
    """One row per vehicle and cycle: ``vehicle``, ``cycle``, each figure of
    :data:`COMPARED`, its difference from the baseline on the same cycle
    (``delta_<figure>``, the figure's unit) and that difference as a percentage of
    the baseline's (``delta_<figure>_pct``)."""
    differs: dict[str, tuple[str, ...]]
    """By vehicle id, the parameters (names) and model aspects (``model:<aspect>``)
    in which it differs from the baseline; the baseline's entry is empty."""


def differences(vehicle: VehicleInputs, baseline: VehicleInputs) -> tuple[str, ...]:
    """The parameters and models in which ``vehicle`` differs from ``baseline``."""
    names = dict.fromkeys([*baseline.parameters, *vehicle.parameters])
    out = [
        f"model:{aspect}"
        for aspect in dict.fromkeys([*baseline.models, *vehicle.models])
        if getattr(vehicle.models.get(aspect), "name", None)
        != getattr(baseline.models.get(aspect), "name", None)
    ]
    out += [n for n in names if vehicle.parameters.get(n) != baseline.parameters.get(n)]
    return tuple(out)


def compare_variants(
    summary: pd.DataFrame, vehicles: dict[str, VehicleInputs], baseline: str
) -> Variants | None:
    """The vehicles against ``baseline`` on every cycle; None for a single vehicle."""
    if len(vehicles) < 2:
        return None
    table = summary[["vehicle", "cycle", *COMPARED]].copy()
    base = table[table["vehicle"] == baseline].set_index("cycle")
    for name in COMPARED:
        ref = table["cycle"].map(base[name])
        table[f"delta_{name}"] = table[name] - ref
        table[f"delta_{name}_pct"] = (table[name] - ref) / ref.abs() * 100.0
    differs = {vid: differences(v, vehicles[baseline]) for vid, v in vehicles.items()}
    return Variants(baseline, table.reset_index(drop=True), differs)
