"""The paper's equations, one pure vectorised function per quantity.

Reference: "Backward-Facing Analysis for the Preliminary Estimation of the
Vehicle Fuel Consumption", Sustainability 2023, 15(6), 5344. Equation numbers
below are the paper's.

Every function accepts scalars or numpy arrays (broadcasting as numpy does) and
returns the same; none reads global state. Parameter names carry their units
(see :mod:`roadload.units`); units are also given in brackets in each
docstring.
"""

from __future__ import annotations

import numpy as np

# --------------------------------------------------------------------------
# Rolling resistance coefficient, Eq. (3) and (4)
# --------------------------------------------------------------------------

SPEED_LINEAR_BASE = 0.01
"""Eq. (3): f_r at standstill [-]."""
SPEED_LINEAR_SPEED_KMH = 160.0
"""Eq. (3): speed at which f_r doubles [km/h]."""
MU_S_DEFAULT = 1.2e-2
"""Eq. (4): static coefficient of rolling resistance [-], paper's value."""
MU_K_DEFAULT = 8.8e-5
"""Eq. (4): kinetic coefficient of rolling resistance [s/m], paper's value."""


def rolling_resistance_coefficient_speed_linear(speed_kmh):
    """Rolling resistance coefficient f_r [-], Eq. (3).

    f_r = 0.01 * (1 + V / 160)

    Parameters
    ----------
    speed_kmh : speed V [km/h]
    """
    return SPEED_LINEAR_BASE * (1.0 + speed_kmh / SPEED_LINEAR_SPEED_KMH)


def rolling_resistance_coefficient_static_kinetic(speed_kmh, mu_s=MU_S_DEFAULT, mu_k=MU_K_DEFAULT):
    """Rolling resistance coefficient f_r [-], Eq. (4).

    f_r = mu_s + mu_k * V / 3.6

    Parameters
    ----------
    speed_kmh : speed V [km/h]
    mu_s : static coefficient [-]
    mu_k : kinetic coefficient [s/m] (multiplies the speed in m/s)
    """
    return mu_s + mu_k * speed_kmh / 3.6


def rolling_resistance_coefficient_speed_quadratic(speed_kmh, c0, c1_per_kmh, c2_per_kmh2):
    """Rolling resistance coefficient f_r [-] quadratic in speed (extends Eq. 3).

    f_r = c0 + c1 * V + c2 * V^2

    Eq. (3) is the case c0 = 0.01, c1 = 0.01/160 per km/h, c2 = 0.

    Parameters
    ----------
    speed_kmh : speed V [km/h]
    c0 : f_r at standstill [-]
    c1_per_kmh : linear coefficient [1/(km/h)]
    c2_per_kmh2 : quadratic coefficient [1/(km/h)^2]
    """
    return c0 + c1_per_kmh * speed_kmh + c2_per_kmh2 * speed_kmh**2


# --------------------------------------------------------------------------
# Rotating masses, Eq. (7), (8), (22), (23)
# --------------------------------------------------------------------------

GAMMA_SPEED_A = 1.02
"""Eq. (8): constant term of the denominator [-]."""
GAMMA_SPEED_B_KMH = 5.22
"""Eq. (8): speed term of the denominator [km/h]."""
GAMMA_RATIO_BASE = 1.04
"""Eq. (7): gamma with no gearing [-]."""
GAMMA_RATIO_COEFF = 0.0025
"""Eq. (7): coefficient of the squared overall ratio [-]."""
REFERENCE_SPEED_KMH_DEFAULT = 20.0
"""Eq. (22): the paper's reference speed [km/h]."""


def rotating_mass_factor_at_speed(speed_kmh):
    """Rotating-mass factor gamma [-] at a speed, Eq. (8).

    gamma = 1 / (1.02 - 5.22 / V)

    Only meaningful above 5.22 / 1.02 = 5.12 km/h; use
    :func:`rotating_mass_factor_speed_based` for a drive cycle.

    Parameters
    ----------
    speed_kmh : speed V [km/h]
    """
    return 1.0 / (GAMMA_SPEED_A - GAMMA_SPEED_B_KMH / speed_kmh)


def rotating_mass_factor_speed_based(speed_kmh, reference_speed_kmh=REFERENCE_SPEED_KMH_DEFAULT):
    """Rotating-mass factor gamma [-] over a cycle, Eq. (8) with Eq. (22).

    gamma = 1 / (1.02 - 5.22 / max(V, V_ref))

    Parameters
    ----------
    speed_kmh : speed V [km/h]
    reference_speed_kmh : V_ref of Eq. (22) [km/h], 20 in the paper
    """
    return rotating_mass_factor_at_speed(np.maximum(speed_kmh, reference_speed_kmh))


def rotating_mass_factor_gear_ratio(overall_ratio):
    """Rotating-mass factor gamma [-] from the overall ratio, Eq. (7).

    gamma = 1.04 + 0.0025 * (xi_0 * xi_gb)^2

    Parameters
    ----------
    overall_ratio : product of final-drive and gearbox ratios xi_0 * xi_gb [-]
    """
    return GAMMA_RATIO_BASE + GAMMA_RATIO_COEFF * overall_ratio**2


def rotating_mass_factor_inertias(
    mass_kg, wheels_inertia_kg_m2, engine_inertia_kg_m2, wheel_radius_m, overall_ratio
):
    """Rotating-mass factor gamma [-] from moments of inertia (in place of Eq. 7 or 8).

    gamma = 1 + (J_wheels / r_w^2 + J_engine * (xi_0 xi_gb)^2 / r_w^2) / m

    The equivalent mass of the rotating parts, J / r^2 at the wheel, with the
    engine's inertia seen through the overall ratio, over the vehicle's mass.

    Parameters
    ----------
    mass_kg : vehicle mass m [kg]
    wheels_inertia_kg_m2 : moment of inertia of all wheels together J_wheels [kg m2]
    engine_inertia_kg_m2 : moment of inertia of the engine J_engine [kg m2]
    wheel_radius_m : wheel radius r_w [m]
    overall_ratio : product of final-drive and gearbox ratios xi_0 * xi_gb [-]
    """
    r2 = wheel_radius_m**2
    return (
        1.0 + (wheels_inertia_kg_m2 / r2 + engine_inertia_kg_m2 * overall_ratio**2 / r2) / mass_kg
    )


def overall_ratio_from_rotating_mass_factor(gamma):
    """Overall ratio xi_0 * xi_gb [-] that gives a rotating-mass factor, Eq. (23).

    xi_0 * xi_gb = sqrt((gamma - 1.04) / 0.0025)

    Parameters
    ----------
    gamma : rotating-mass factor [-], at least 1.04
    """
    return np.sqrt((gamma - GAMMA_RATIO_BASE) / GAMMA_RATIO_COEFF)


# --------------------------------------------------------------------------
# Road loads, Eq. (1), (2), (5), (6), (9), (10)
# --------------------------------------------------------------------------


def force_rolling_n(rolling_resistance_coefficient, mass_kg, g_m_s2):
    """Rolling resistance R_r [N], Eq. (2) with the small-angle form of Eq. (6).

    R_r = f_r * m * g * cos(alpha), with cos(alpha) = 1

    Parameters
    ----------
    rolling_resistance_coefficient : f_r [-]
    mass_kg : vehicle mass m [kg]
    g_m_s2 : gravitational acceleration g [m/s2]
    """
    return rolling_resistance_coefficient * (mass_kg * g_m_s2)


def force_aero_n(speed_m_s, drag_coefficient, frontal_area_m2, air_density_kg_m3):
    """Aerodynamic resistance R_a [N], Eq. (5), in still air.

    R_a = 1/2 * rho_air * C_D * A_f * v^2

    Parameters
    ----------
    speed_m_s : speed relative to the air v [m/s]
    drag_coefficient : C_D [-]
    frontal_area_m2 : A_f [m2]
    air_density_kg_m3 : rho_air [kg/m3]
    """
    return 0.5 * air_density_kg_m3 * drag_coefficient * frontal_area_m2 * speed_m_s**2


def force_grade_n(mass_kg, grade, g_m_s2):
    """Grade resistance R_g [N], Eq. (6) with sin(alpha) = p.

    R_g = m * g * p

    Parameters
    ----------
    mass_kg : vehicle mass m [kg]
    grade : road grade p as a fraction (0.05 for 5 %) [-]
    g_m_s2 : gravitational acceleration g [m/s2]
    """
    return mass_kg * g_m_s2 * grade


def force_inertia_n(mass_kg, gamma, accel_m_s2):
    """Inertia force [N], the last term of Eq. (1).

    F_i = W / g * gamma * a = m * gamma * a

    Parameters
    ----------
    mass_kg : vehicle mass m [kg]
    gamma : rotating-mass factor [-]
    accel_m_s2 : acceleration a [m/s2]
    """
    return mass_kg * (gamma * accel_m_s2)


def force_wheel_n(force_rolling_n, force_aero_n, force_grade_n, force_inertia_n, speed_m_s):
    """Longitudinal wheel force F_W,X [N], Eq. (1) / (9).

    F_W,X = R_r * sgn(v) + R_a + R_g + m * gamma * a

    The rolling term is multiplied by sgn(v) as in Eq. (12): a car at rest
    has no rolling resistance.
    """
    return force_rolling_n * np.sign(speed_m_s) + force_aero_n + force_grade_n + force_inertia_n


def gradeability_required(grade, gamma, accel_m_s2, g_m_s2):
    """Gradeability G [-] the interval requires, from Eq. (10).

    G = p + gamma / g * a

    Parameters
    ----------
    grade : road grade p [-]
    gamma : rotating-mass factor [-]
    accel_m_s2 : acceleration a [m/s2]
    g_m_s2 : gravitational acceleration g [m/s2]
    """
    return grade + gamma / g_m_s2 * accel_m_s2


def force_road_load_rolling_n(speed_kmh, f0_n, f1_n_per_kmh):
    """Speed-independent and linear road-load terms [N] (coast-down f0 + f1 V).

    Replaces Eq. (2)-(4) when a vehicle gives road-load coefficients.

    Parameters
    ----------
    speed_kmh : speed V [km/h]
    f0_n : constant term f0 [N]
    f1_n_per_kmh : linear term f1 [N/(km/h)]
    """
    return f0_n + f1_n_per_kmh * speed_kmh


def force_road_load_aero_n(speed_kmh, f2_n_per_kmh2):
    """Quadratic road-load term [N] (coast-down f2 V^2); replaces Eq. (5).

    Parameters
    ----------
    speed_kmh : speed V [km/h]
    f2_n_per_kmh2 : quadratic term f2 [N/(km/h)^2]
    """
    return f2_n_per_kmh2 * speed_kmh**2


def road_load_coefficients(
    mass_kg,
    drag_coefficient,
    frontal_area_m2,
    g_m_s2=9.81,
    air_density_kg_m3=1.225,
    f_r0=SPEED_LINEAR_BASE,
    f_r_speed_kmh=SPEED_LINEAR_SPEED_KMH,
):
    """Road-load coefficients (f0 [N], f1 [N/(km/h)], f2 [N/(km/h)^2]) equal to Eq. (3) + (5).

    f0 = f_r0 m g, f1 = f_r0 m g / 160, f2 = 1/2 rho C_D A_f / 3.6^2. Eq. (3) is
    linear in V, so the coefficients reproduce Eq. (2), (3) and (5) exactly (in
    still air, with cos a = 1).
    """
    f0 = f_r0 * mass_kg * g_m_s2
    return (
        f0,
        f0 / f_r_speed_kmh,
        0.5 * air_density_kg_m3 * drag_coefficient * frontal_area_m2 / 3.6**2,
    )


# --------------------------------------------------------------------------
# Work over an interval, Eq. (12)-(14), (16), (19)
# --------------------------------------------------------------------------


def work_rolling_j(force_rolling_n, dist_m, speed_m_s):
    """Work of the rolling resistance W_r [J] over an interval, Eq. (12).

    W_r,i = R_r,i * delta_d * sgn(v_i)
    """
    return force_rolling_n * (dist_m * np.sign(speed_m_s))


def work_aero_j(force_aero_n, dist_m):
    """Work of the aerodynamic resistance W_a [J] over an interval, Eq. (13).

    W_a,i = R_a,i * delta_d
    """
    return force_aero_n * dist_m


def work_grade_j(force_grade_n, dist_m):
    """Work of the grade resistance W_g [J] over an interval (Eq. 6 times distance).

    W_g,i = R_g,i * delta_d
    """
    return force_grade_n * dist_m


def work_inertia_j(force_inertia_n, dist_m):
    """Work of the inertia force W_i [J] over an interval, Eq. (14).

    W_i,i = m * gamma * a * delta_d
    """
    return force_inertia_n * dist_m


def work_j(work_rolling_j, work_aero_j, work_grade_j, work_inertia_j):
    """Total work at the wheel W [J] over an interval, Eq. (16) (with grade).

    W_i = W_r + W_a + W_g + W_i
    """
    return work_rolling_j + work_aero_j + work_grade_j + work_inertia_j


def traction_work_j(work_j):
    """Work the powertrain must supply [J]: the positive part of Eq. (16).

    max(W, 0)
    """
    return np.maximum(work_j, 0.0)


def recoverable_work_j(work_j):
    """Work braking could harvest [J], Eq. (19).

    W_i,s = -(W_i + W_r + W_a + W_g) where that is positive: max(-W, 0).
    """
    return np.maximum(-work_j, 0.0)


# --------------------------------------------------------------------------
# Fuel, Eq. (15), (17), (18), (20)
# --------------------------------------------------------------------------


def fuel_per_work_l_mj(fuel_density_kg_m3, gcv_mj_kg, engine_efficiency, driveline_efficiency):
    """Fuel burnt per unit of wheel work [L/MJ], the factor of Eq. (15).

    1000 / (rho_fuel * GCV * eta_ICE * eta_DL)
    """
    return 1000.0 / (fuel_density_kg_m3 * gcv_mj_kg * engine_efficiency * driveline_efficiency)


def fuel_l(traction_work_j, fuel_density_kg_m3, gcv_mj_kg, engine_efficiency, driveline_efficiency):
    """Fuel volume Q [L] burnt to supply a work, Eq. (15).

    Q_i = W_i [MJ] * 1000 / (rho_fuel * GCV * eta_ICE * eta_DL)

    Parameters
    ----------
    traction_work_j : work supplied at the wheel [J]
    fuel_density_kg_m3 : rho_fuel [kg/m3]
    gcv_mj_kg : gross calorific value [MJ/kg]
    engine_efficiency : eta_ICE [-]
    driveline_efficiency : eta_DL [-]
    """
    factor = fuel_per_work_l_mj(
        fuel_density_kg_m3, gcv_mj_kg, engine_efficiency, driveline_efficiency
    )
    return traction_work_j / 1.0e6 * factor


def fuel_saved_l(
    recoverable_work_j,
    fuel_density_kg_m3,
    gcv_mj_kg,
    engine_efficiency,
    driveline_efficiency,
    recovery_efficiency,
):
    """Fuel volume Q_s [L] a mild hybrid saves by reusing braking work, Eq. (20).

    Q_i,s = W_i,s [MJ] * 1000 / (rho_fuel * GCV * eta_ICE * eta_DL) * eta_ME * eta_DL

    Parameters
    ----------
    recoverable_work_j : recoverable work, Eq. (19) [J]
    recovery_efficiency : eta_ME, energy conversion efficiency [-]
    (others as :func:`fuel_l`)
    """
    burnt = fuel_l(
        recoverable_work_j, fuel_density_kg_m3, gcv_mj_kg, engine_efficiency, driveline_efficiency
    )
    return burnt * recovery_efficiency * driveline_efficiency


def fuel_consumption_l_100km(fuel_l, distance_km):
    """Fuel consumption Q [L/100 km] over a distance, Eq. (17).

    Q_l/100km = Q * 100 / d_cycle
    """
    return fuel_l * 100.0 / distance_km


def difference_pct(reference_value, estimated_value):
    """Relative difference diff [%] of an estimate from a reference, Eq. (18).

    diff = (Q_s - Q_a) / Q_s * 100, Q_s the reference (forward-facing model
    or test), Q_a the estimate; negative when the estimate is higher.
    """
    return (reference_value - estimated_value) / reference_value * 100.0


# --------------------------------------------------------------------------
# The discretisation of a drive cycle into intervals (roadload.method)
# --------------------------------------------------------------------------


def interval_length_s(time_s):
    """Length dt [s] of the interval that ends at each sample; 0 for the first.

    dt_i = t_i - t_(i-1)
    """
    time_s = np.asarray(time_s, dtype=float)
    dt_s = np.zeros_like(time_s)
    dt_s[..., 1:] = np.diff(time_s, axis=-1)
    return dt_s


def acceleration_m_s2(speed_m_s, dt_s):
    """Mean acceleration a [m/s2] over each interval; 0 for the first.

    a_i = (v_i - v_(i-1)) / dt_i
    """
    speed_m_s = np.asarray(speed_m_s, dtype=float)
    accel = np.zeros_like(speed_m_s)
    accel[..., 1:] = np.diff(speed_m_s, axis=-1) / dt_s[..., 1:]
    return accel


def interval_distance_m(speed_m_s, dt_s):
    """Distance dd [m] covered over each interval (trapezoid); 0 for the first.

    dd_i = (v_i + v_(i-1)) / 2 * dt_i
    """
    speed_m_s = np.asarray(speed_m_s, dtype=float)
    dist_m = np.zeros_like(speed_m_s)
    dist_m[..., 1:] = (speed_m_s[..., 1:] + speed_m_s[..., :-1]) / 2.0 * dt_s[..., 1:]
    return dist_m


def distance_km(dist_m):
    """Distance d [km] from the start of the cycle to the end of each interval."""
    return np.cumsum(dist_m, axis=-1) / 1000.0


def cumulative(per_interval):
    """Running total of a per-interval quantity along the cycle (same unit)."""
    return np.cumsum(per_interval, axis=-1)


def hybrid_fuel_l(fuel_l, fuel_saved_l):
    """Fuel [L] the mild hybrid burns: Q - Q_s, Eq. (15) less Eq. (20)."""
    return fuel_l - fuel_saved_l


def rolling_resistance_coefficient_road_load(force_rolling_n, mass_kg, g_m_s2):
    """Equivalent rolling resistance coefficient f_r [-] of a road-load rolling term.

    f_r = (f0 + f1 V) / (m g), the inverse of Eq. (2) (see :func:`force_road_load_rolling_n`).
    """
    return force_rolling_n / (mass_kg * g_m_s2)


# --------------------------------------------------------------------------
# Beyond the paper: power, idle and auxiliary loads, CO2, energy (issue 12).
# Each is zero, or absent from the paper's figures, when its input is not given.
# --------------------------------------------------------------------------


def wheel_power_kw(traction_work_j, dt_s):
    """Mean power P_W [kW] the powertrain delivers at the wheels over each interval.

    P_W,i = W+_i / dt_i / 1000; 0 where dt_i = 0 (the cycle's first row, which
    opens the cycle and holds no work). Braking intervals give 0 (W+ = 0).
    """
    dt_s = np.asarray(dt_s, dtype=float)
    positive = dt_s > 0
    return np.where(positive, traction_work_j / np.where(positive, dt_s, 1.0), 0.0) / 1000.0


def standstill(speed_kmh):
    """1 for an interval the vehicle stands still over (v = 0 at both ends), else 0.

    The first row opens the cycle (no interval): 0.
    """
    speed_kmh = np.asarray(speed_kmh, dtype=float)
    still = np.zeros_like(speed_kmh)
    still[..., 1:] = (np.maximum(speed_kmh[..., 1:], speed_kmh[..., :-1]) <= 0).astype(float)
    return still


def idle_fuel_l(speed_kmh, dt_s, idle_fuel_l_h, stop_start):
    """Fuel Q_idle [L] the engine burns idling over each interval the vehicle stands still.

    Q_idle,i = q_idle [L/h] * (1 - s) * dt_i / 3600 where v_(i-1) = v_i = 0, else 0;
    s = 1 with stop-start (the engine is off at standstill), else 0.
    """
    return idle_fuel_l_h * (1.0 - stop_start) * dt_s / 3600.0 * standstill(speed_kmh)


def auxiliary_fuel_l(dt_s, auxiliary_power_kw, fuel_density_kg_m3, gcv_mj_kg, engine_efficiency):
    """Fuel Q_aux [L] the engine burns to supply a constant auxiliary load over an interval.

    Q_aux,i = P_aux [kW] dt_i / 1000 [MJ] * 1000 / (rho_fuel GCV eta_ICE): Eq. (15)
    without eta_DL, because an engine-driven load (alternator, compressor) takes
    its power at the crankshaft, not through the driveline to the wheels. The
    load runs over the whole cycle, standstill included, stop-start or not.
    """
    work_mj = auxiliary_power_kw * dt_s / 1000.0
    return work_mj * 1000.0 / (fuel_density_kg_m3 * gcv_mj_kg * engine_efficiency)


def total_fuel_l(fuel_l, idle_fuel_l, auxiliary_fuel_l):
    """Fuel [L] over an interval: traction (Eq. 15), idle and auxiliaries."""
    return fuel_l + idle_fuel_l + auxiliary_fuel_l


def co2_g(fuel_l, co2_kg_per_l):
    """Tank-to-wheel CO2 [g] of a fuel volume: Q [L] * factor [kg CO2/L] * 1000."""
    return fuel_l * co2_kg_per_l * 1000.0


def fuel_energy_j(fuel_l, fuel_density_kg_m3, gcv_mj_kg):
    """Energy [J] in a fuel volume: Q [L] / 1000 * rho_fuel * GCV [MJ/kg] * 1e6."""
    return fuel_l * fuel_density_kg_m3 * gcv_mj_kg * 1000.0


def work_per_tonne_j(work_j, mass_kg):
    """A work per tonne [J/t]: W / (m / 1000); 0 where the mass is 0 (not given)."""
    mass_kg = np.asarray(mass_kg, dtype=float)
    given = mass_kg > 0
    return np.where(given, work_j * 1000.0 / np.where(given, mass_kg, 1.0), 0.0)


# the mild hybrid's limits live in their own module; every equation is read as eq.<name>
from .hybrid import (  # noqa: E402, F401
    J_PER_KWH,
    assist_limited_s,
    battery_charge_j,
    battery_delivery_j,
    battery_empty_s,
    battery_energy_j,
    battery_fuel_saved_l,
    battery_full_s,
    battery_start_energy_j,
    charge_sustaining_fuel_l,
    recovered_work_j,
    recovery_cap_j,
    recovery_capped_s,
)
