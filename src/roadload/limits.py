"""The range of a numeric input, and why it is that: one record per range.

The scenario schema (:mod:`roadload.schema`) enforces these ranges, the model
registry (:mod:`roadload.models`) gives one to every model parameter, and the
workbook's data validation and the documentation print them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydantic import Field


@dataclass(frozen=True)
class Limit:
    """The physically meaningful range of one numeric input, and why it is that."""

    low: float
    high: float
    unit: str
    reason: str
    low_inclusive: bool = True
    high_inclusive: bool = True

    def field(self, **extra) -> Any:
        """The pydantic ``Field`` that enforces this range (strict: no bools, no strings)."""
        bounds = {
            ("ge" if self.low_inclusive else "gt"): self.low,
            ("le" if self.high_inclusive else "lt"): self.high,
        }
        return Field(strict=True, **bounds, **extra)


_DIVISOR_EFFICIENCY = Limit(
    0.01, 1, "-", "a fraction; below 1 % Eq. (15)'s divisor nears 0 (a percentage typed?)"
)


FIELD_LIMITS: dict[str, Limit] = {
    "mass_kg": Limit(1, 1_000_000, "kg", "a 1 kg model car to a 1000 t train"),
    "drag_coefficient": Limit(
        0, 5, "-", "a flat plate is about 2; beyond 5 is a typo", low_inclusive=False
    ),
    "frontal_area_m2": Limit(
        0, 100, "m2", "a large truck is about 10 m2; beyond 100 is a typo", low_inclusive=False
    ),
    "engine_efficiency": _DIVISOR_EFFICIENCY,
    "driveline_efficiency": _DIVISOR_EFFICIENCY,
    "recovery_efficiency": Limit(
        0, 1, "-", "a fraction; it only scales the saving of Eq. (20)", low_inclusive=False
    ),
    "fuel.density_kg_m3": Limit(
        10, 2000, "kg/m3", "compressed hydrogen (~40 kg/m3) to beyond any liquid fuel"
    ),
    "fuel.gcv_mj_kg": Limit(1, 150, "MJ/kg", "wood (~15) to hydrogen (~142)"),
    "fuel.co2_kg_per_l": Limit(
        0,
        10,
        "kg/L",
        "petrol is about 2.3, diesel 2.65; a fuel without carbon leaves it out",
        low_inclusive=False,
    ),
    "idle_fuel_l_h": Limit(
        0, 100, "L/h", "a car idles at about 0.5-1 L/h, a heavy truck 2-4; beyond 100 is a typo"
    ),
    "auxiliary_power_kw": Limit(
        0, 1000, "kW", "a car's alternator and air conditioning take 0.3-3 kW, a bus's 10-30"
    ),
    "stop_start": Limit(
        0, 1, "-", "true (1) or false (0), or the share of the standstill time the engine is off"
    ),
    "payload_kg": Limit(
        0, 1_000_000, "kg", "a van carries about 1 t, a truck 25 t", low_inclusive=False
    ),
    "road_load.f0_n": Limit(0, 1_000_000, "N", "a car is about 100 N; 1e6 N is f_r 0.1 at 1000 t"),
    "road_load.f1_n_per_kmh": Limit(
        -10_000, 10_000, "N/(km/h)", "coast-down fits may give a small negative f1"
    ),
    "road_load.f2_n_per_kmh2": Limit(0, 100, "N/(km/h)2", "a car is about 0.03, a truck 0.5"),
    "road_load.f0_lbf": Limit(0, 200_000, "lbf", "as f0_n (200,000 lbf = 0.89 MN)"),
    "road_load.f1_lbf_per_mph": Limit(
        -3_000, 3_000, "lbf/mph", "as f1_n_per_kmh (3000 lbf/mph = 8300 N/(km/h))"
    ),
    "road_load.f2_lbf_per_mph2": Limit(
        0, 50, "lbf/mph2", "as f2_n_per_kmh2 (50 lbf/mph2 = 86 N/(km/h)2)"
    ),
    "constants.g_m_s2": Limit(
        0.1, 100, "m/s2", "small moons (0.1) to beyond Jupiter (24.8); Earth is 9.81"
    ),
    "constants.air_density_kg_m3": Limit(
        0.01, 10, "kg/m3", "Mars (0.02) to a dense gas; Earth at sea level is 1.225"
    ),
    "references.fuel_l_100km": Limit(
        0.01, 1000, "L/100 km", "Eq. (18) divides by it; 1000 L/100 km is a heavy truck x 20"
    ),
    "references.hybrid_fuel_l_100km": Limit(
        0.01, 1000, "L/100 km", "Eq. (18) divides by it; 1000 L/100 km is a heavy truck x 20"
    ),
    "references.published_fuel_l_100km": Limit(
        0.01, 1000, "L/100 km", "the source's value; 1000 L/100 km is a heavy truck x 20"
    ),
    "references.published_hybrid_fuel_l_100km": Limit(
        0.01, 1000, "L/100 km", "the source's value; 1000 L/100 km is a heavy truck x 20"
    ),
    "references.published_diff_pct": Limit(
        -1000, 1000, "%", "Eq. (18) as the source printed it; beyond 1000 % is a typo"
    ),
    "references.published_hybrid_diff_pct": Limit(
        -1000, 1000, "%", "Eq. (18) as the source printed it; beyond 1000 % is a typo"
    ),
    "compare.wheel_radius_m": Limit(
        0.05, 5, "m", "Eq. (21) divides by it; a mining truck's wheel is about 2 m"
    ),
}
"""The range of every numeric input that no model owns, by field path (a vehicle's
fields without the ``vehicles[i].`` prefix). Each model parameter's range is in its
record (:mod:`roadload.models`); :data:`roadload.schema.LIMITS` holds both."""
