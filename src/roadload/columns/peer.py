"""The columns and figures beyond the paper's: the units peers quote, idle and auxiliaries.

Every one is optional in effect: with none of the vehicle's ``idle_fuel_l_h``,
``auxiliary_power_kw``, ``payload_kg`` (nor a fuel's CO2 factor) given, the idle
and auxiliary fuels are 0 and every column and figure of the paper's method is
as it was, to the bit; the new columns follow the paper's ones in the table.

- Wheel power ``wheel_power_kw`` = W+ / dt / 1000 per interval, 0 for the first
  row and wherever dt = 0; its peak and 95th percentile (over the rows, first
  row and braking rows included) per cycle and phase.
- Idle fuel: ``idle_fuel_l_h`` over the intervals with v = 0 at both ends,
  none with ``stop_start``. Auxiliary fuel: ``auxiliary_power_kw`` over the
  whole cycle through eta_ICE only (an engine-driven load does not pass the
  driveline: Eq. (15) without eta_DL).
- The mild hybrid's limits (a recovery power cap, a battery) are the recovery
  models' (:mod:`roadload.models.recovery`, :mod:`roadload.columns.hybrid`).
- ``total_fuel_l`` = Eq. (15)'s traction fuel + idle + auxiliary; the summary's
  ``fuel_l`` and ``fuel_l_100km`` (and so the hybrid's) are the totals, the
  paper's traction-only figures are ``traction_fuel_l`` and ``traction_fuel_l_100km``.
- CO2 [g/km] = fuel [L/100 km] x factor [kg/L] x 10; 0 where the fuel gives no
  factor (a custom fuel without ``co2_kg_per_l``: read it as "not given").
- Energy per distance [kWh/100 km] at the wheels (W+) and in the fuel (volume x
  density x GCV). Energy at the wheels per tonne-km [MJ/(t km)] of the
  vehicle's mass and of its payload (0 without ``payload_kg``: "not given"). A
  figure of a cycle without distance is NaN, as its L/100 km is.
"""

from __future__ import annotations

import numpy as np

from .. import equations as eq
from ..units import (
    MJ_PER_KWH,
    MPG_UK_L_100KM,
    MPG_US_L_100KM,
    mpg_uk_from_l_100km,
    mpg_us_from_l_100km,
)
from .records import Column, SummaryField, per_100km
from .records import computed as _c

_FUEL_PARAMETERS = ("vehicle:fuel_density_kg_m3", "vehicle:gcv_mj_kg")

PEER_COLUMNS: tuple[Column, ...] = (
    Column(
        "wheel_power_kw", "kW", "P_W", "mean power at the wheels over the interval, W+/dt",
        "W+ / dt",
        _c(eq.wheel_power_kw, ("traction_work_j", "dt_s"),
           "IF({dt_s}>0,{traction_work_j}/{dt_s},0)/1000", first="0"),
        number_format="0.000",
    ),
    Column(
        "idle_fuel_l", "L", "Q_idle", "fuel idling at standstill (v = 0 at both ends)",
        "q_idle (1 - s) dt / 3600",
        _c(eq.idle_fuel_l, ("speed_kmh", "dt_s", "vehicle:idle_fuel_l_h", "vehicle:stop_start"),
           "IF(MAX({speed_kmh},{speed_kmh@prev})<=0,"
           "{vehicle:idle_fuel_l_h}*(1-{vehicle:stop_start})*{dt_s}/3600,0)", first="0"),
        number_format="0.000000",
    ),
    Column(
        "auxiliary_fuel_l", "L", "Q_aux", "fuel for the auxiliary load over the interval",
        "Eq. (15) without eta_DL",
        _c(eq.auxiliary_fuel_l,
           ("dt_s", "vehicle:auxiliary_power_kw", *_FUEL_PARAMETERS, "vehicle:engine_efficiency"),
           "{vehicle:auxiliary_power_kw}*{dt_s}/1000*1000/({vehicle:fuel_density_kg_m3}"
           "*{vehicle:gcv_mj_kg}*{vehicle:engine_efficiency})"),
        number_format="0.000000",
    ),
    Column(
        "total_fuel_l", "L", "Q_tot", "fuel over the interval: traction, idle and auxiliaries",
        "Eq. (15) + idle + aux",
        _c(eq.total_fuel_l, ("fuel_l", "idle_fuel_l", "auxiliary_fuel_l"),
           "{fuel_l}+{idle_fuel_l}+{auxiliary_fuel_l}"),
        number_format="0.000000",
    ),
    Column(
        "total_fuel_cum_l", "L", "sum Q_tot", "cumulative fuel: traction, idle and auxiliaries",
        "",
        _c(eq.cumulative, ("total_fuel_l",), "{total_fuel_cum_l@prev}+{total_fuel_l}",
           first="{total_fuel_l}"),
        number_format="0.0000",
    ),
    Column(
        "co2_g", "g", "CO2", "tank-to-wheel CO2 of the interval's fuel (0: no factor given)",
        "Q_tot k_CO2 1000",
        _c(eq.co2_g, ("total_fuel_l", "vehicle:co2_kg_per_l"),
           "{total_fuel_l}*{vehicle:co2_kg_per_l}*1000"),
        number_format="0.000",
    ),
    Column(
        "fuel_energy_j", "J", "E_fuel", "energy in the interval's fuel, Q_tot rho_fuel GCV",
        "Q_tot rho GCV",
        _c(eq.fuel_energy_j, ("total_fuel_l", *_FUEL_PARAMETERS),
           "{total_fuel_l}*{vehicle:fuel_density_kg_m3}*{vehicle:gcv_mj_kg}*1000"),
        number_format="0.0",
    ),
    Column(
        "traction_work_j_per_t", "J/t", "W+/m", "traction work per tonne of vehicle mass",
        "W+ / (m/1000)",
        _c(eq.work_per_tonne_j, ("traction_work_j", "vehicle:mass_kg"),
           "IF({vehicle:mass_kg}>0,{traction_work_j}*1000/{vehicle:mass_kg},0)"),
        number_format="0.0",
    ),
    Column(
        "traction_work_payload_j_per_t", "J/t", "W+/m_pl",
        "traction work per tonne of payload (0: no payload given)", "W+ / (m_pl/1000)",
        _c(eq.work_per_tonne_j, ("traction_work_j", "vehicle:payload_kg"),
           "IF({vehicle:payload_kg}>0,{traction_work_j}*1000/{vehicle:payload_kg},0)"),
        number_format="0.0",
    ),
)  # fmt: skip
"""The per-interval columns after the paper's, in order."""


def _where(condition, value):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(condition, value, np.nan)


def _co2_g_km(co2_g, distance_km):
    """CO2 [g/km]; NaN where the cycle covers no distance (0 where the fuel gives no
    factor: its co2_g are 0)."""
    return per_100km(co2_g, distance_km) / 100.0


def _share(value, part, whole):
    """``value`` x part / whole where whole > 0, else NaN (the hybrid's CO2)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return _where(whole > 0, value * (part / whole))


def _kwh_100km_of_mj(energy_mj, distance_km):
    return per_100km(energy_mj / MJ_PER_KWH, distance_km)


def _kwh_100km_of_j(energy_j, distance_km):
    return per_100km(energy_j / 1.0e6 / MJ_PER_KWH, distance_km)


def _mj_tkm(work_j_per_t, distance_km):
    """A work per tonne summed over the rows [J/t] -> per tonne-km [MJ/(t km)]; NaN where
    the cycle covers no distance (0 without a payload: its column is 0)."""
    return per_100km(work_j_per_t / 1.0e6, distance_km) / 100.0


def _identity(value):
    return value


def _mj(joules):
    return joules * 1.0e-6


def _mpg(name, unit, description, figure, function, constant) -> SummaryField:
    return SummaryField(
        name, unit, description, "from L/100 km", function, (figure,),
        f"IF({{{figure}}}>0,{constant!r}/{{{figure}}},NA())",
    )  # fmt: skip


def _per_distance(name, unit, description, equation, function, energy, formula) -> SummaryField:
    return SummaryField(name, unit, description, equation, function, (energy, "distance_km"),
                        formula)  # fmt: skip


PEER_FIELDS: tuple[SummaryField, ...] = (
    SummaryField("traction_fuel_l", "L", "fuel for traction (the paper's Eq. 15)", "Eq. (15)",
                 np.asarray, ("sum:fuel_l",), "SUM({sum:fuel_l})"),
    SummaryField("idle_fuel_l", "L", "fuel idling at standstill", "q_idle", np.asarray,
                 ("sum:idle_fuel_l",), "SUM({sum:idle_fuel_l})"),
    SummaryField("auxiliary_fuel_l", "L", "fuel for the auxiliary load", "P_aux / eta_ICE",
                 np.asarray, ("sum:auxiliary_fuel_l",), "SUM({sum:auxiliary_fuel_l})"),
    SummaryField(
        "traction_fuel_l_100km", "L/100 km", "consumption for traction (the paper's)",
        "Eq. (17)", per_100km, ("traction_fuel_l", "distance_km"),
        "IF({distance_km}>0,{traction_fuel_l}*100/{distance_km},NA())",
        phrase="the paper's (traction-only) consumption",
    ),
    _mpg("fuel_economy_mpg_us", "mpg (US)", "fuel economy, conventional (US)", "fuel_l_100km",
         mpg_us_from_l_100km, MPG_US_L_100KM),
    _mpg("fuel_economy_mpg_uk", "mpg (UK)", "fuel economy, conventional (UK)", "fuel_l_100km",
         mpg_uk_from_l_100km, MPG_UK_L_100KM),
    _mpg("hybrid_fuel_economy_mpg_us", "mpg (US)", "fuel economy, mild hybrid (US)",
         "hybrid_fuel_l_100km", mpg_us_from_l_100km, MPG_US_L_100KM),
    _mpg("hybrid_fuel_economy_mpg_uk", "mpg (UK)", "fuel economy, mild hybrid (UK)",
         "hybrid_fuel_l_100km", mpg_uk_from_l_100km, MPG_UK_L_100KM),
    _per_distance("co2_g_km", "g/km", "CO2, conventional (tank to wheel)", "L/100 km x k_CO2 x 10",
                  _co2_g_km, "sum:co2_g",
                  "IF({distance_km}>0,SUM({sum:co2_g})*100/{distance_km},NA())/100"),
    SummaryField("hybrid_co2_g_km", "g/km", "CO2, mild hybrid (tank to wheel)",
                 "L/100 km x k_CO2 x 10", _share, ("co2_g_km", "hybrid_fuel_l", "fuel_l"),
                 "IF({fuel_l}>0,{co2_g_km}*{hybrid_fuel_l}/{fuel_l},NA())"),
    _per_distance("wheel_energy_kwh_100km", "kWh/100 km", "energy at the wheels (W+)",
                  "W+ / d", _kwh_100km_of_mj, "traction_work_mj",
                  "IF({distance_km}>0,{traction_work_mj}/3.6*100/{distance_km},NA())"),
    _per_distance("fuel_energy_kwh_100km", "kWh/100 km", "energy in the fuel, conventional",
                  "Q rho GCV / d", _kwh_100km_of_j, "sum:fuel_energy_j",
                  "IF({distance_km}>0,SUM({sum:fuel_energy_j})/1000000/3.6*100/{distance_km},"
                  "NA())"),
    SummaryField("max_wheel_power_kw", "kW", "peak power at the wheels", "max W+/dt",
                 _identity, ("max:wheel_power_kw",), "MAX({max:wheel_power_kw})"),
    SummaryField("p95_wheel_power_kw", "kW", "95th percentile of the power at the wheels",
                 "P95 W+/dt", _identity, ("p95:wheel_power_kw",),
                 "PERCENTILE({p95:wheel_power_kw},0.95)"),
    _per_distance("wheel_energy_mj_tkm", "MJ/(t km)", "energy at the wheels per tonne-km",
                  "W+ / (m d)", _mj_tkm, "sum:traction_work_j_per_t",
                  "IF({distance_km}>0,SUM({sum:traction_work_j_per_t})/1000000*100/{distance_km},"
                  "NA())/100"),
    _per_distance("wheel_energy_payload_mj_tkm", "MJ/(t km)",
                  "energy at the wheels per payload tonne-km", "W+ / (m_pl d)", _mj_tkm,
                  "sum:traction_work_payload_j_per_t",
                  "IF({distance_km}>0,"
                  "SUM({sum:traction_work_payload_j_per_t})/1000000*100/{distance_km},NA())/100"),
)  # fmt: skip
"""The summary figures after the paper's, in order."""
