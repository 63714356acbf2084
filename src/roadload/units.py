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

KMH_PER_M_S = 3.6
"""km/h in one m/s (exact)."""

KM_PER_MILE = 1.609344
"""Kilometres in one international mile (exact)."""

N_PER_LBF = 4.4482216152605
"""Newtons in one pound-force (exact: 0.45359237 kg x 9.80665 m/s2)."""


def speed_m_s_from_kmh(speed_kmh):
    """Speed [m/s] from speed [km/h]."""
    return speed_kmh / KMH_PER_M_S


def speed_kmh_from_m_s(speed_m_s):
    """Speed [km/h] from speed [m/s]."""
    return speed_m_s * KMH_PER_M_S


def speed_kmh_from_mph(speed_mph):
    """Speed [km/h] from speed [mile/h]."""
    return speed_mph * KM_PER_MILE


SPEED_UNITS_TO_KMH = {
    "kmh": lambda x: x,
    "m_s": speed_kmh_from_m_s,
    "mph": speed_kmh_from_mph,
}
"""Speed column suffixes a cycle file may use, with their conversion to km/h."""


UNIT_SUFFIXES: tuple[tuple[str, str], ...] = (
    ("_l_100km", "L/100 km"),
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
