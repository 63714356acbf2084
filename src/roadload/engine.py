"""The per-interval engine: a drive cycle and a vehicle -> the paper's table.

The discretisation is :data:`DISCRETISATION_RULES` (the same in the workbook's
formulas, see :mod:`columns`; the workbook and the PDF print the rules).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from . import equations as eq
from .columns import NAMES
from .cycles import Cycle
from .parameters import constant_parameters, vehicle_parameters
from .scenario import Constants, Vehicle
from .summary import SUM_COLUMNS
from .units import speed_m_s_from_kmh

DISCRETISATION_RULES: tuple[str, ...] = (
    "row 0 opens the cycle: dt = 0, a = 0, no distance and no work;",
    "for i >= 1: dt_i = t_i - t_(i-1), a_i = (v_i - v_(i-1)) / dt_i and "
    "dd_i = (v_i + v_(i-1)) / 2 * dt_i (trapezoid);",
    "the forces of row i use the speed at its end, v_i (f_r and gamma too);",
    "W_r = R_r dd sgn(v_i) (Eq. 12), W_a = R_a dd (Eq. 13), W_g = R_g dd, "
    "W_i = m gamma a dd (Eq. 14), W = their sum (Eq. 16);",
    "traction work max(W, 0) is what the powertrain supplies and gives the fuel (Eq. 15); "
    "recoverable work max(-W, 0) is what braking could harvest (Eq. 19) and gives the "
    "hybrid's saving (Eq. 20).",
)
"""The discretisation conventions, one sentence each: written once, here, as data;
the workbook's About sheet and the PDF's method section print them."""


def discretisation_rules() -> list[str]:
    """:data:`DISCRETISATION_RULES` as a list."""
    return list(DISCRETISATION_RULES)


def rolling_resistance_coefficient(model: str, speed_kmh, params: dict):
    """f_r [-] over the cycle for the chosen model (Eq. 3, Eq. 4 or constant)."""
    if model == "speed_linear":
        return eq.rolling_resistance_coefficient_speed_linear(speed_kmh)
    if model == "static_kinetic":
        return eq.rolling_resistance_coefficient_static_kinetic(
            speed_kmh, params["mu_s"], params["mu_k"]
        )
    if model == "constant":
        return params["f_r"] + np.zeros_like(np.asarray(speed_kmh, dtype=float))
    raise ValueError(f"unknown rolling-resistance model {model!r}")


def rotating_mass_factor(model: str, speed_kmh, params: dict):
    """gamma [-] over the cycle for the chosen model (Eq. 8 + 22, Eq. 7 or constant)."""
    if model == "speed_based":
        return eq.rotating_mass_factor_speed_based(speed_kmh, params["reference_speed_kmh"])
    zeros = np.zeros_like(np.asarray(speed_kmh, dtype=float))
    if model == "gear_ratio":
        return eq.rotating_mass_factor_gear_ratio(params["overall_ratio"]) + zeros
    if model == "constant":
        return params["gamma"] + zeros
    raise ValueError(f"unknown rotating-mass model {model!r}")


def kinematics(time_s: np.ndarray, speed_kmh: np.ndarray) -> dict[str, np.ndarray]:
    """dt, a, dd and cumulative distance of every row (row 0 opens the cycle)."""
    speed_m_s = speed_m_s_from_kmh(speed_kmh)
    dt_s = np.zeros_like(time_s)
    dt_s[1:] = np.diff(time_s)
    accel = np.zeros_like(time_s)
    accel[1:] = np.diff(speed_m_s) / dt_s[1:]
    dist_m = np.zeros_like(time_s)
    dist_m[1:] = (speed_m_s[1:] + speed_m_s[:-1]) / 2.0 * dt_s[1:]
    return {
        "speed_m_s": speed_m_s,
        "dt_s": dt_s,
        "accel_m_s2": accel,
        "dist_m": dist_m,
        "distance_km": np.cumsum(dist_m) / 1000.0,
    }


def road_loads(
    kin: dict,
    speed_kmh,
    grade,
    p: dict,
    c: dict,
    rolling_model: str,
    gamma_model: str,
    road_load: bool = False,
) -> dict:
    """Forces and work of every interval: the core shared by single runs and sweeps.

    ``p`` holds the vehicle's parameters (:func:`roadload.parameters.vehicle_parameters`);
    a value may be an array of shape (n, 1) to evaluate n variants at once, and the
    results then have shape (n, samples).

    With ``road_load``, the rolling term is f0 + f1 V and the aerodynamic term
    f2 V^2 (coast-down coefficients) in place of Eq. (2)-(5); f_r is then the
    equivalent coefficient (f0 + f1 V) / (m g).
    """
    g, m = c["g_m_s2"], p["mass_kg"]
    v, a, dd = kin["speed_m_s"], kin["accel_m_s2"], kin["dist_m"]
    if road_load:
        r_r = eq.force_road_load_rolling_n(speed_kmh, p["f0_n"], p["f1_n_per_kmh"])
        r_a = eq.force_road_load_aero_n(speed_kmh, p["f2_n_per_kmh2"])
        f_r = r_r / (m * g)
    else:
        f_r = rolling_resistance_coefficient(rolling_model, speed_kmh, p)
        r_r = eq.force_rolling_n(f_r, m, g)
        r_a = eq.force_aero_n(
            v, p["drag_coefficient"], p["frontal_area_m2"], c["air_density_kg_m3"]
        )
    gamma = rotating_mass_factor(gamma_model, speed_kmh, p)
    r_g = eq.force_grade_n(m, grade, g)
    f_i = eq.force_inertia_n(m, gamma, a)
    w_r = eq.work_rolling_j(r_r, dd, v)
    w_a = eq.work_aero_j(r_a, dd)
    w_g = eq.work_grade_j(r_g, dd)
    w_i = eq.work_inertia_j(f_i, dd)
    return {
        "f_r": f_r,
        "gamma": gamma,
        "force_rolling_n": r_r,
        "force_aero_n": r_a,
        "force_grade_n": r_g,
        "force_inertia_n": f_i,
        "work_rolling_j": w_r,
        "work_aero_j": w_a,
        "work_grade_j": w_g,
        "work_inertia_j": w_i,
        "work_j": eq.work_j(w_r, w_a, w_g, w_i),
    }


def fuel_factors(p: dict) -> tuple:
    """The fuel parameters of Eq. (15), in the order :func:`equations.fuel_l` takes them."""
    return (
        p["fuel_density_kg_m3"],
        p["gcv_mj_kg"],
        p["engine_efficiency"],
        p["driveline_efficiency"],
    )


def models_of(vehicle: Vehicle) -> tuple[str, str, bool]:
    """(rolling model, gamma model, uses road-load coefficients) of a vehicle."""
    return (
        vehicle.rolling_resistance.model,
        vehicle.rotating_masses.model,
        vehicle.road_load is not None,
    )


def interval_columns(
    cycle: Cycle, vehicle: Vehicle, constants: Constants | None = None
) -> dict[str, np.ndarray]:
    """The per-interval table as a dict of numpy arrays (see :func:`interval_table`)."""
    constants = constants or Constants()
    p = vehicle_parameters(vehicle)
    c = constant_parameters(constants)
    t, v_kmh, grade = cycle.time_s, cycle.speed_kmh, cycle.grade

    k = kinematics(t, v_kmh)
    loads = road_loads(k, v_kmh, grade, p, c, *models_of(vehicle))
    w = loads["work_j"]
    w_pos = eq.traction_work_j(w)
    w_rec = eq.recoverable_work_j(w)
    q = eq.fuel_l(w_pos, *fuel_factors(p))
    q_s = eq.fuel_saved_l(w_rec, *fuel_factors(p), p["recovery_efficiency"])

    cols = {
        "time_s": t,
        "speed_kmh": v_kmh,
        **k,
        "grade": grade,
        **loads,
        "force_wheel_n": eq.force_wheel_n(
            loads["force_rolling_n"],
            loads["force_aero_n"],
            loads["force_grade_n"],
            loads["force_inertia_n"],
            k["speed_m_s"],
        ),
        "gradeability_required": eq.gradeability_required(
            grade, loads["gamma"], k["accel_m_s2"], c["g_m_s2"]
        ),
        "traction_work_j": w_pos,
        "recoverable_work_j": w_rec,
        "fuel_l": q,
        "fuel_saved_l": q_s,
        "work_rolling_cum_j": np.cumsum(loads["work_rolling_j"]),
        "work_aero_cum_j": np.cumsum(loads["work_aero_j"]),
        "work_grade_cum_j": np.cumsum(loads["work_grade_j"]),
        "work_inertia_cum_j": np.cumsum(loads["work_inertia_j"]),
        "traction_work_cum_j": np.cumsum(w_pos),
        "recoverable_work_cum_j": np.cumsum(w_rec),
        "fuel_cum_l": np.cumsum(q),
        "hybrid_fuel_cum_l": np.cumsum(q - q_s),
    }
    return {name: np.asarray(cols[name], dtype=float) for name in NAMES}


def interval_table(
    cycle: Cycle, vehicle: Vehicle, constants: Constants | None = None
) -> pd.DataFrame:
    """One row per cycle sample with every column of :data:`roadload.columns.COLUMNS`.

    The last column, ``phase``, names the cycle phase each row belongs to.
    """
    cols = interval_columns(cycle, vehicle, constants)
    df = pd.DataFrame(cols, copy=False)
    names = [ph.name for ph in cycle.phases]
    df["phase"] = pd.Categorical.from_codes(cycle.phase_index(), categories=names)
    return df


SWEEP_CHUNK = 32
"""Variants evaluated together: keeps the (chunk, samples) arrays in cache (32 was
fastest of 32-512 for a 10,000-value mass sweep on WLTC: benchmarks/bench_engine.py)."""


def sweep_sums(
    cycle: Cycle,
    vehicle: Vehicle,
    constants: Constants | None,
    parameter: str,
    values,
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Column sums (:data:`roadload.summary.SUM_COLUMNS`) for many values of one parameter.

    ``parameter`` is a key of :func:`vehicle_parameters` or of
    :func:`constant_parameters`. The variants are evaluated together, as
    (chunk, samples) arrays through :func:`road_loads`, the same core as a
    single run. Returns the sums and the largest wheel force of each variant.
    """
    constants = constants or Constants()
    values = np.asarray(values, dtype=float)
    p0 = vehicle_parameters(vehicle)
    c0 = constant_parameters(constants)
    if parameter not in p0 and parameter not in c0:
        raise KeyError(parameter)
    t, v_kmh, grade = cycle.time_s, cycle.speed_kmh, cycle.grade
    k = kinematics(t, v_kmh)
    models = models_of(vehicle)
    n = values.size
    out = {name: np.empty(n) for name in SUM_COLUMNS}
    fmax = np.empty(n)
    for lo in range(0, n, SWEEP_CHUNK):
        x = values[lo : lo + SWEEP_CHUNK, None]
        p, c = dict(p0), dict(c0)
        (p if parameter in p0 else c)[parameter] = x
        loads = road_loads(k, v_kmh, grade, p, c, *models)
        w = np.broadcast_to(loads["work_j"], (x.shape[0], t.size))
        w_pos = eq.traction_work_j(w).sum(axis=1)
        w_net = w.sum(axis=1)
        sl = slice(lo, lo + x.shape[0])
        for name in ("work_rolling_j", "work_aero_j", "work_grade_j", "work_inertia_j"):
            term = loads[name]  # 1-D when the parameter does not enter this term
            out[name][sl] = term.sum(axis=-1) if term.ndim == 2 else term.sum()
        out["traction_work_j"][sl] = w_pos
        out["recoverable_work_j"][sl] = w_pos - w_net
        factors = tuple(np.ravel(f) if np.ndim(f) else f for f in fuel_factors(p))
        out["fuel_l"][sl] = eq.fuel_l(w_pos, *factors)
        out["fuel_saved_l"][sl] = eq.fuel_saved_l(
            w_pos - w_net, *factors, np.ravel(p["recovery_efficiency"])
        )
        force = eq.force_wheel_n(
            loads["force_rolling_n"],
            loads["force_aero_n"],
            loads["force_grade_n"],
            loads["force_inertia_n"],
            k["speed_m_s"],
        )
        fmax[sl] = np.broadcast_to(force, w.shape).max(axis=1)
    out["dt_s"] = np.full(n, float(k["dt_s"].sum()))
    out["dist_m"] = np.full(n, float(k["dist_m"].sum()))
    return out, fmax
