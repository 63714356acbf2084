"""Combined figures per vehicle: the US city/highway/55-45 and label values, and a
scenario's own weighting of its cycles (``combined:``).

US figures (when the scenario has both ``ftp75`` and ``hwfet``), from each cycle's
unadjusted fuel economy [mpg US] (the summary's ``fuel_economy_mpg_us``):

- city = FTP-75, highway = HWFET, combined = 1 / (0.55 / city + 0.45 / highway), the
  harmonic 55/45 weighting of 40 CFR 600.210;
- the label values by the EPA's derived 5-cycle equations (40 CFR 600.210-12,
  "vehicle-specific 5-cycle" replaced by the derived form): city_label = 1 / (0.003259 +
  1.1805 / city), highway_label = 1 / (0.001376 + 1.3466 / highway), and their 55/45
  harmonic combination;

likewise for the mild hybrid (``hybrid_`` columns).

A scenario's ``combined: {cycle: weight, ...}`` weights the cycles' consumption per
distance: combined L/100 km = sum of w_c x L/100 km_c, and its mpg = 235.214583 / that.
The weights are of fuel per distance, not of distance: this is the EPA's harmonic form
for mpg (1 / sum(w_c / mpg_c)), the same number, so ``{ftp75: 0.55, hwfet: 0.45}``
gives ``combined_mpg_us`` again.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from .cycles import canonical_name
from .units import mpg_us_from_l_100km

CITY, HIGHWAY = "ftp75", "hwfet"
CITY_SHARE, HIGHWAY_SHARE = 0.55, 0.45
LABEL_CITY = (0.003259, 1.1805)
"""The derived 5-cycle city equation's intercept and slope: 1 / (a + b / mpg_FTP)."""
LABEL_HIGHWAY = (0.001376, 1.3466)
"""The derived 5-cycle highway equation's: 1 / (a + b / mpg_HWFET)."""

US_FORMULAS: dict[str, str] = {
    "city_mpg_us": "FTP-75 fuel economy (unadjusted)",
    "highway_mpg_us": "HWFET fuel economy (unadjusted)",
    "combined_mpg_us": "1 / (0.55 / city + 0.45 / highway)",
    "label_city_mpg_us": "1 / (0.003259 + 1.1805 / city)",
    "label_highway_mpg_us": "1 / (0.001376 + 1.3466 / highway)",
    "label_combined_mpg_us": "1 / (0.55 / label city + 0.45 / label highway)",
}
"""Each US column (the conventional vehicle's; ``hybrid_`` ones alike) with its formula."""

WEIGHTED_FORMULAS: dict[str, str] = {
    "combined_fuel_l_100km": "sum of weight x L/100 km over the cycles of combined:",
    "combined_fuel_economy_mpg_us": "235.214583 / combined L/100 km",
}
"""The ``combined:`` columns (``hybrid_`` ones alike) with their formulas."""


def label_city(mpg):
    """EPA label city fuel economy [mpg US] from the unadjusted FTP-75 one."""
    a, b = LABEL_CITY
    return 1.0 / (a + b / mpg)


def label_highway(mpg):
    """EPA label highway fuel economy [mpg US] from the unadjusted HWFET one."""
    a, b = LABEL_HIGHWAY
    return 1.0 / (a + b / mpg)


def harmonic_55_45(city, highway):
    """The 55/45 combination of a city and a highway fuel economy (harmonic)."""
    return 1.0 / (CITY_SHARE / city + HIGHWAY_SHARE / highway)


def weights_by_cycle(combined: Mapping[str, float], cycles) -> dict[str, float]:
    """A ``combined:`` mapping by the cycles' names as the results have them (canonical)."""
    return {(k if k in cycles else canonical_name(k) or k): float(w) for k, w in combined.items()}


def _by_cycle(summary: pd.DataFrame, column: str) -> pd.DataFrame:
    """A summary column as vehicle x cycle, the vehicles in the summary's (file) order."""
    vehicles = list(dict.fromkeys(summary["vehicle"]))
    return summary.pivot(index="vehicle", columns="cycle", values=column).reindex(vehicles)


def _us_columns(summary: pd.DataFrame, prefix: str) -> dict[str, np.ndarray]:
    mpg = _by_cycle(summary, f"{prefix}fuel_economy_mpg_us")
    city, highway = mpg[CITY].to_numpy(float), mpg[HIGHWAY].to_numpy(float)
    label_c, label_h = label_city(city), label_highway(highway)
    values = (
        city,
        highway,
        harmonic_55_45(city, highway),
        label_c,
        label_h,
        harmonic_55_45(label_c, label_h),
    )
    return {f"{prefix}{name}": v for name, v in zip(US_FORMULAS, values, strict=True)}


def _weighted_columns(summary: pd.DataFrame, weights: dict, prefix: str) -> dict:
    l100 = _by_cycle(summary, f"{prefix}fuel_l_100km")
    total = sum(w * l100[c].to_numpy(float) for c, w in weights.items())
    return {
        f"{prefix}combined_fuel_l_100km": total,
        f"{prefix}combined_fuel_economy_mpg_us": mpg_us_from_l_100km(total),
    }


def has_us_cycles(cycles) -> bool:
    """Whether the US combinations apply: both FTP-75 and HWFET are among the cycles."""
    return CITY in cycles and HIGHWAY in cycles


def combined_figures(summary: pd.DataFrame, combined: Mapping[str, float] | None) -> pd.DataFrame:
    """One row per vehicle: the US combinations where the scenario has both FTP-75 and
    HWFET, a ``combined:`` weighting where it names one; an empty frame where neither."""
    cycles = list(dict.fromkeys(summary["cycle"]))
    us = has_us_cycles(cycles)
    if not (us or combined):
        return pd.DataFrame()
    out: dict[str, object] = {"vehicle": list(dict.fromkeys(summary["vehicle"]))}
    for prefix in ("", "hybrid_"):
        if us:
            out |= _us_columns(summary, prefix)
    for prefix in ("", "hybrid_"):
        if combined:
            out |= _weighted_columns(summary, weights_by_cycle(combined, cycles), prefix)
    return pd.DataFrame(out)
