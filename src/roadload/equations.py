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
# A mild hybrid with limits (issue 12): a recovery power cap and a battery
# --------------------------------------------------------------------------
#
# The paper's Eq. (19)-(20) credit every joule of braking work at once: no power
# limit, no storage. With a cap P_rec the machine recovers at most P_rec dt per
# interval. With a battery (usable energy E_max, start energy E_0 = SOC_0 E_max,
# assist power P_as) the saving is credited when the battery gives the energy back:
#
#   c_i = min(W_rec,i eta_ME, E_max - E_(i-1))               charge (what enters)
#   d_i = min(P_as dt_i, W+_i / eta_DL, E_(i-1))             delivery
#   E_i = E_(i-1) + c_i - d_i                                (E_(0) = E_0, the first row)
#
# (an interval brakes or drives, W < 0 or W > 0, never both, so c_i d_i = 0).
# The delivery d_i reaches the wheels as d_i eta_DL (the driveline's path) and
# displaces that much of the interval's traction work W+_i: by Eq. (15) the
# engine's fuel for it, d_i eta_DL [MJ] 1000 / (rho GCV eta_ICE eta_DL), i.e.
#
#   Q_i,s = d_i [MJ] 1000 / (rho_fuel GCV eta_ICE)                            (B1)
#
# which is never more than Q_i (d_i eta_DL <= W+_i): the hybrid's fuel per
# interval, Q_i - Q_i,s, is never negative. Eq. (20) is the special case of a
# battery that gives back at once all it takes in, d = W_rec eta_ME:
# W_rec eta_ME 1000 / (rho GCV eta_ICE) = Eq. (20)'s W_rec 1000 /
# (rho GCV eta_ICE eta_DL) eta_ME eta_DL. The energy the cycle borrows from the
# battery, E_0 - E_end = sum(d - c), is charged back at the same rate (B1):
#
#   Q_cs = (E_0 - E_end) [MJ] 1000 / (rho_fuel GCV eta_ICE)                   (B2)
#
# so the charge-sustaining hybrid fuel Q - Q_s + Q_cs = Q - sum(c) [MJ] 1000 /
# (rho GCV eta_ICE): it is credited for the energy the battery took in from
# braking, never for energy it started with (and a battery that ends fuller is
# credited for what it gained, at the same rate).

J_PER_KWH = 3.6e6
"""Joules in a kilowatt-hour."""


def recovery_cap_j(dt_s, recovery_power_kw):
    """Most work [J] the machine recovers over an interval: P_rec [kW] * 1000 * dt."""
    return recovery_power_kw * 1000.0 * dt_s


def recovered_work_j(recoverable_work_j, dt_s, recovery_power_kw):
    """Work [J] the machine recovers: min(W_i,s, P_rec 1000 dt), Eq. (19) under a power cap.

    Parameters
    ----------
    recoverable_work_j : W_i,s, Eq. (19) [J]
    dt_s : interval length [s]
    recovery_power_kw : P_rec, the machine's recovery power [kW]
    """
    return np.minimum(recoverable_work_j, recovery_cap_j(dt_s, recovery_power_kw))


def recovery_capped_s(recoverable_work_j, dt_s, recovery_power_kw):
    """The interval's length [s] where the cap binds (W_i,s > P_rec dt), else 0."""
    capped = recoverable_work_j > recovery_cap_j(dt_s, recovery_power_kw)
    return np.where(capped, dt_s, 0.0)


def battery_start_energy_j(usable_energy_kwh, start_soc):
    """E_0 [J]: the battery's energy at the start of the cycle, SOC_0 * E_max."""
    return start_soc * (usable_energy_kwh * J_PER_KWH)


def _before(energy_j, start_j):
    """E_(i-1) of every row: the start energy on the first, the row before on the others."""
    energy_j = np.asarray(energy_j, dtype=float)
    prev = np.empty_like(energy_j)
    prev[..., 0] = np.broadcast_to(start_j, energy_j.shape)[..., 0]
    prev[..., 1:] = energy_j[..., :-1]
    return prev


def battery_energy_j(
    recovered_work_j,
    traction_work_j,
    dt_s,
    recovery_efficiency,
    driveline_efficiency,
    usable_energy_kwh,
    start_soc,
    assist_power_kw,
):
    """The battery's energy E_i [J] at the end of each interval: the row recursion (B).

    E_i = E_(i-1) + min(W_rec eta_ME, E_max - E_(i-1)) - min(P_as dt, W+ / eta_DL, E_(i-1)),
    E_(0) = SOC_0 E_max. A loop over the rows, vectorised over variants (a sweep's
    (n, 1) parameters); the charge and delivery columns repeat the same operations
    from E_(i-1), so they are the same numbers.
    """
    into = np.asarray(recovered_work_j * recovery_efficiency, dtype=float)
    demand = traction_work_j / driveline_efficiency
    assist = assist_power_kw * 1000.0 * dt_s
    full = usable_energy_kwh * J_PER_KWH
    start = battery_start_energy_j(usable_energy_kwh, start_soc)
    into, demand, assist, full, start = np.broadcast_arrays(into, demand, assist, full, start)
    out = np.empty(into.shape)
    prev = np.array(start[..., 0], dtype=float)
    for i in range(into.shape[-1]):
        charge = np.minimum(into[..., i], full[..., i] - prev)
        delivery = np.minimum(np.minimum(assist[..., i], demand[..., i]), prev)
        prev = prev + charge - delivery
        out[..., i] = prev
    return out


def battery_charge_j(recovered_work_j, battery_energy_j, recovery_efficiency, usable_energy_kwh,
                     start_soc):  # fmt: skip
    """Energy c_i [J] that enters the battery: min(W_rec eta_ME, E_max - E_(i-1))."""
    prev = _before(battery_energy_j, battery_start_energy_j(usable_energy_kwh, start_soc))
    return np.minimum(recovered_work_j * recovery_efficiency,
                      usable_energy_kwh * J_PER_KWH - prev)  # fmt: skip


def battery_delivery_j(traction_work_j, dt_s, battery_energy_j, driveline_efficiency,
                       usable_energy_kwh, start_soc, assist_power_kw):  # fmt: skip
    """Energy d_i [J] the battery delivers: min(P_as 1000 dt, W+ / eta_DL, E_(i-1))."""
    prev = _before(battery_energy_j, battery_start_energy_j(usable_energy_kwh, start_soc))
    assist = assist_power_kw * 1000.0 * dt_s
    return np.minimum(np.minimum(assist, traction_work_j / driveline_efficiency), prev)


def battery_fuel_saved_l(battery_delivery_j, fuel_l, fuel_density_kg_m3, gcv_mj_kg,
                         engine_efficiency):  # fmt: skip
    """Fuel Q_i,s [L] the battery's delivery displaces, (B1): d [MJ] 1000 / (rho GCV eta_ICE).

    At most the interval's fuel Q_i, Eq. (15): d eta_DL <= W+ makes it so but for the
    rounding of the two expressions, which the MIN removes (Q_i - Q_i,s >= 0 exactly).
    """
    return np.minimum(_fuel_equivalent_l(battery_delivery_j, fuel_density_kg_m3, gcv_mj_kg,
                                         engine_efficiency), fuel_l)  # fmt: skip


def _fuel_equivalent_l(energy_j, fuel_density_kg_m3, gcv_mj_kg, engine_efficiency):
    """Fuel [L] the engine burns for ``energy_j`` at its shaft: E [MJ] 1000 / (rho GCV eta)."""
    per_mj = fuel_density_kg_m3 * gcv_mj_kg * engine_efficiency
    return energy_j / 1.0e6 * 1000.0 / per_mj


def charge_sustaining_fuel_l(battery_delivery_j, battery_charge_j, fuel_density_kg_m3, gcv_mj_kg,
                             engine_efficiency):  # fmt: skip
    """Fuel [L] that balances the energy an interval takes from the battery, (B2).

    (d_i - c_i) [MJ] 1000 / (rho GCV eta_ICE); its sum over the cycle is
    (E_0 - E_end) [MJ] 1000 / (rho GCV eta_ICE).
    """
    return _fuel_equivalent_l(
        battery_delivery_j - battery_charge_j, fuel_density_kg_m3, gcv_mj_kg, engine_efficiency
    )


def battery_full_s(recovered_work_j, battery_charge_j, recovery_efficiency, dt_s):
    """The interval's length [s] where the battery is full (it takes in less than offered)."""
    return np.where(battery_charge_j < recovered_work_j * recovery_efficiency, dt_s, 0.0)


def battery_empty_s(traction_work_j, dt_s, battery_energy_j, driveline_efficiency,
                    usable_energy_kwh, start_soc, assist_power_kw):  # fmt: skip
    """The interval's length [s] where the battery is empty: E_(i-1) < min(P_as dt, W+/eta_DL)."""
    prev = _before(battery_energy_j, battery_start_energy_j(usable_energy_kwh, start_soc))
    assist = assist_power_kw * 1000.0 * dt_s
    wanted = np.minimum(assist, traction_work_j / driveline_efficiency)
    return np.where(prev < wanted, dt_s, 0.0)


def assist_limited_s(traction_work_j, dt_s, battery_energy_j, driveline_efficiency,
                     usable_energy_kwh, start_soc, assist_power_kw):  # fmt: skip
    """The interval's length [s] where the assist power binds.

    P_as dt < W+ / eta_DL (the demand exceeds it) and P_as dt <= E_(i-1) (the battery
    could give it).
    """
    prev = _before(battery_energy_j, battery_start_energy_j(usable_energy_kwh, start_soc))
    assist = assist_power_kw * 1000.0 * dt_s
    binds = (assist < traction_work_j / driveline_efficiency) & (assist <= prev)
    return np.where(binds, dt_s, 0.0)
