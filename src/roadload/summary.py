"""Totals of the per-interval table: per cycle and per phase (Eq. 17, 18)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from . import equations as eq
from .columns import REFERENCE_FIELDS, SUMMARY_FIELDS
from .scenario import Reference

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


def totals(table: pd.DataFrame) -> dict[str, float]:
    """Summary figures of a per-interval table (or of a slice of its rows)."""
    mj = 1.0e-6
    distance_km = float(table["dist_m"].sum()) / 1000.0
    fuel = float(table["fuel_l"].sum())
    saved = float(table["fuel_saved_l"].sum())
    hybrid = fuel - saved
    with np.errstate(divide="ignore", invalid="ignore"):
        per100 = eq.fuel_consumption_l_100km(fuel, distance_km) if distance_km > 0 else np.nan
        hyb100 = eq.fuel_consumption_l_100km(hybrid, distance_km) if distance_km > 0 else np.nan
    return {
        "duration_s": float(table["dt_s"].sum()),
        "distance_km": distance_km,
        "work_rolling_mj": float(table["work_rolling_j"].sum()) * mj,
        "work_aero_mj": float(table["work_aero_j"].sum()) * mj,
        "work_grade_mj": float(table["work_grade_j"].sum()) * mj,
        "work_inertia_mj": float(table["work_inertia_j"].sum()) * mj,
        "traction_work_mj": float(table["traction_work_j"].sum()) * mj,
        "recoverable_work_mj": float(table["recoverable_work_j"].sum()) * mj,
        "fuel_l": fuel,
        "fuel_saved_l": saved,
        "hybrid_fuel_l": hybrid,
        "fuel_l_100km": float(per100),
        "hybrid_fuel_l_100km": float(hyb100),
        "fuel_saving_pct": saved / fuel * 100.0 if fuel > 0 else float("nan"),
        "max_force_wheel_n": float(table["force_wheel_n"].max()),
    }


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
