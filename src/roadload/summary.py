"""Totals of the per-interval table: per cycle and per phase (Eq. 17, 18)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from . import equations as eq
from .columns import REFERENCE_FIELDS, SUMMARY_FIELDS
from .schema import Reference

SUMMARY_COLUMNS = ("scenario", "vehicle", "cycle", *(f.name for f in SUMMARY_FIELDS))
PHASE_COLUMNS = (
    "scenario",
    "vehicle",
    "cycle",
    "phase",
    "start_s",
    "end_s",
    *(f.name for f in SUMMARY_FIELDS),
)
REFERENCE_COLUMNS = tuple(f.name for f in REFERENCE_FIELDS)


SUM_COLUMNS = (
    "dt_s",
    "dist_m",
    "work_rolling_j",
    "work_aero_j",
    "work_grade_j",
    "work_inertia_j",
    "traction_work_j",
    "recoverable_work_j",
    "fuel_l",
    "fuel_saved_l",
)
"""Per-interval columns whose sums make the summary (with the largest wheel force)."""


def figures_from_sums(sums: dict, max_force_wheel_n) -> dict:
    """Summary figures from the column sums of :data:`SUM_COLUMNS`.

    Values may be floats (one run) or arrays (a sweep): the same arithmetic
    serves both, so a sweep's rows equal single runs.
    """
    mj = 1.0e-6
    distance_km = np.asarray(sums["dist_m"], dtype=float) / 1000.0
    fuel = np.asarray(sums["fuel_l"], dtype=float)
    saved = np.asarray(sums["fuel_saved_l"], dtype=float)
    hybrid = fuel - saved
    with np.errstate(divide="ignore", invalid="ignore"):
        on_road = distance_km > 0
        per100 = np.where(on_road, eq.fuel_consumption_l_100km(fuel, distance_km), np.nan)
        hyb100 = np.where(on_road, eq.fuel_consumption_l_100km(hybrid, distance_km), np.nan)
        saving = np.where(fuel > 0, saved / fuel * 100.0, np.nan)
    out = {
        "duration_s": sums["dt_s"],
        "distance_km": distance_km,
        "work_rolling_mj": sums["work_rolling_j"] * mj,
        "work_aero_mj": sums["work_aero_j"] * mj,
        "work_grade_mj": sums["work_grade_j"] * mj,
        "work_inertia_mj": sums["work_inertia_j"] * mj,
        "traction_work_mj": sums["traction_work_j"] * mj,
        "recoverable_work_mj": sums["recoverable_work_j"] * mj,
        "fuel_l": fuel,
        "fuel_saved_l": saved,
        "hybrid_fuel_l": hybrid,
        "fuel_l_100km": per100,
        "hybrid_fuel_l_100km": hyb100,
        "fuel_saving_pct": saving,
        "max_force_wheel_n": max_force_wheel_n,
    }
    if np.ndim(fuel) == 0:
        return {k: float(v) for k, v in out.items()}
    return {k: np.broadcast_to(np.asarray(v, dtype=float), fuel.shape) for k, v in out.items()}


def totals(table: pd.DataFrame) -> dict[str, float]:
    """Summary figures of a per-interval table (or of a slice of its rows)."""
    sums = {c: float(table[c].sum()) for c in SUM_COLUMNS}
    return figures_from_sums(sums, float(table["force_wheel_n"].max()))


def reference_figures(figures: dict, reference: Reference | None) -> dict:
    """Eq. (18) against a reference value, where the scenario gives one."""
    out = dict.fromkeys(REFERENCE_COLUMNS, float("nan"))
    out["reference_source"] = ""
    if reference is None:
        return out
    if reference.fuel_l_100km is not None:
        out["reference_fuel_l_100km"] = reference.fuel_l_100km
        out["diff_pct"] = eq.difference_pct(reference.fuel_l_100km, figures["fuel_l_100km"])
    if reference.hybrid_fuel_l_100km is not None:
        out["reference_hybrid_fuel_l_100km"] = reference.hybrid_fuel_l_100km
        out["hybrid_diff_pct"] = eq.difference_pct(
            reference.hybrid_fuel_l_100km, figures["hybrid_fuel_l_100km"]
        )
    out["reference_source"] = reference.source
    return out


def phase_totals(table: pd.DataFrame, phases) -> list[dict]:
    """Summary figures per phase; the phases' distances and fuels add to the cycle's."""
    rows = []
    for ph in phases:
        part = table[table["phase"] == ph.name]
        rows.append({"phase": ph.name, "start_s": ph.start_s, "end_s": ph.end_s, **totals(part)})
    return rows
