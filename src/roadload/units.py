"""Unit conversions and the unit-suffix grammar used everywhere in roadload.

Every quantity carries its unit as a suffix of its name, the same way in Python
names, DataFrame columns, YAML keys and CSV headers:

==============  =====================  ==============  ======================
suffix          unit                   suffix          unit
==============  =====================  ==============  ======================
``_s``          second                 ``_n``          newton
``_m``          metre                  ``_j``          joule
``_km``         kilometre              ``_mj``         megajoule
``_m_s``        metre per second       ``_l``          litre
``_kmh``        kilometre per hour     ``_l_100km``    litre per 100 km
``_mph``        mile per hour          ``_kg_m3``      kilogram per m^3
``_m_s2``       metre per second^2     ``_mj_kg``      megajoule per kg
``_kg``         kilogram               ``_pct``        percent
``_m2``         square metre           (none)          dimensionless
==============  =====================  ==============  ======================
"""

from __future__ import annotations

import numpy as np

KMH_PER_M_S = 3.6
"""km/h in one m/s (exact)."""

KM_PER_MILE = 1.609344
"""Kilometres in one international mile (exact)."""

KG_PER_LB = 0.45359237
"""Kilograms in one avoirdupois pound (exact, by the international yard and pound agreement
of 1959): the EPA test car lists give the test weight (ETW) in lb."""

N_PER_LBF = 4.4482216152605
"""Newtons in one pound-force (exact: 0.45359237 kg x 9.80665 m/s2)."""

L_PER_US_GALLON = 3.785411784
"""Litres in one US liquid gallon (exact: 231 cubic inches of 2.54 cm)."""

L_PER_UK_GALLON = 4.54609
"""Litres in one imperial (UK) gallon (exact, by the Weights and Measures Act 1985)."""

MPG_US_L_100KM = 100.0 / KM_PER_MILE * L_PER_US_GALLON
"""US mpg x L/100 km: mpg_US = 235.214583... / (L/100 km)."""

MPG_UK_L_100KM = 100.0 / KM_PER_MILE * L_PER_UK_GALLON
"""UK mpg x L/100 km: mpg_UK = 282.480936... / (L/100 km)."""

MJ_PER_KWH = 3.6
"""Megajoules in one kilowatt hour (exact)."""


def speed_m_s_from_kmh(speed_kmh):
    """Speed [m/s] from speed [km/h]."""
    return speed_kmh / KMH_PER_M_S


def speed_kmh_from_m_s(speed_m_s):
    """Speed [km/h] from speed [m/s]."""
    return speed_m_s * KMH_PER_M_S


def speed_kmh_from_mph(speed_mph):
    """Speed [km/h] from speed [mile/h]."""
    return speed_mph * KM_PER_MILE


def mass_kg_from_lb(mass_lb):
    """Mass [kg] from mass [lb]."""
    return mass_lb * KG_PER_LB


def mpg_us_from_l_100km(fuel_l_100km):
    """Fuel economy [US mpg] from a consumption [L/100 km] (NaN where it is not > 0)."""
    return _inverse(MPG_US_L_100KM, fuel_l_100km)


def mpg_uk_from_l_100km(fuel_l_100km):
    """Fuel economy [UK mpg] from a consumption [L/100 km] (NaN where it is not > 0)."""
    return _inverse(MPG_UK_L_100KM, fuel_l_100km)


MPG_CAP = 1.0e300
"""The largest fuel economy a consumption gives [mpg]: one that rounds to nothing (1e-298
L/100 km) would overflow."""


def _inverse(constant, value):
    value = np.asarray(value, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(value > 0, constant / np.maximum(value, constant / MPG_CAP), np.nan)


SPEED_UNITS_TO_KMH = {
    "kmh": lambda x: x,
    "m_s": speed_kmh_from_m_s,
    "mph": speed_kmh_from_mph,
}
"""Speed column suffixes a cycle file may use, with their conversion to km/h."""


UNIT_SUFFIXES: tuple[tuple[str, str], ...] = (
    ("_lbf_per_mph2", "lbf/mph2"),
    ("_lbf_per_mph", "lbf/mph"),
    ("_lbf", "lbf"),
    ("_lb", "lb"),
    ("_kwh_100km", "kWh/100 km"),
    ("_l_100km", "L/100 km"),
    ("_kg_per_l", "kg/L"),
    ("_j_per_t", "J/t"),
    ("_mpg_us", "mpg (US)"),
    ("_mpg_uk", "mpg (UK)"),
    ("_mj_tkm", "MJ/(t km)"),
    ("_g_km", "g/km"),
    ("_l_h", "L/h"),
    ("_kw", "kW"),
    ("_n_per_kmh2", "N/(km/h)2"),
    ("_n_per_kmh", "N/(km/h)"),
    ("_mj_kg", "MJ/kg"),
    ("_kg_m3", "kg/m3"),
    ("_m_s2", "m/s2"),
    ("_m_s", "m/s"),
    ("_kmh", "km/h"),
    ("_mph", "mph"),
    ("_pct", "%"),
    ("_kg", "kg"),
    ("_km", "km"),
    ("_m2", "m2"),
    ("_mj", "MJ"),
    ("_nm", "N m"),
    ("_j", "J"),
    ("_g", "g"),
    ("_n", "N"),
    ("_l", "L"),
    ("_s", "s"),
    ("_m", "m"),
)
"""Name suffix -> unit as printed, the grammar of the table above (longest suffix first)."""


def split_unit(name: str) -> tuple[str, str]:
    """(name without its unit suffix, unit) of a quantity's name; the unit is "" if none.

    ``split_unit("reference_speed_kmh") == ("reference_speed", "km/h")``
    """
    for suffix, unit in UNIT_SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[: -len(suffix)], unit
    return name, ""
