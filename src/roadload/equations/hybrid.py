"""A mild hybrid with limits (issue 12): a recovery power cap and a battery.

Beyond the paper; the derivation is in the comment below. Every function is pure
and vectorised (the battery's recursion loops over rows, vectorised over variants).
"""

from __future__ import annotations

import numpy as np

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
