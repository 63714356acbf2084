"""Plausibility checks: inputs that validation accepts but that look wrong.

Each check gives an :class:`~roadload.problems.InputWarning`; none is silent:
the command prints them, ``summary.json``, the PDF and the workbook keep them,
and ``--strict`` turns them into errors. The limits are defined here, once.
"""

from __future__ import annotations

from .cycles import Cycle, CycleFacts
from .problems import InputWarning

MAX_ACCEL_M_S2 = 5.0
"""Acceleration or deceleration beyond this [m/s2] is more than a road car does (~0.5 g)."""
MAX_GRADE = 0.15
"""Steeper than this [-], the method's small-angle form (sin p ~ p) is off by more than 1 %."""
PERCENT_HINT_GRADE = 0.15
"""A ``grade`` (fraction) column all within +-1 but with values above this looks like percent."""
MASS_RANGE_KG = (300.0, 60_000.0)
"""Lighter than a quadricycle or heavier than a road train is surely a typo."""
MIN_EFFICIENCY = 0.1
"""An efficiency below this is likely a percentage typed as a fraction divided twice."""
SLOW_CYCLE = (15.0, 600.0)
"""A top speed below 15 km/h over more than 10 minutes: a speed in m/s under a km/h header?"""

EFFICIENCY_FIELDS = ("engine_efficiency", "driveline_efficiency", "recovery_efficiency")


def cycle_warnings(cycle: Cycle, facts: CycleFacts, file, where: str) -> list[InputWarning]:
    """Warnings about one cycle's trace."""
    out = []
    # + 0.0: a cycle that never brakes has a deceleration of -0.0 (max(-0.0, 0.0))
    accel, decel = facts.max_accel_m_s2 + 0.0, facts.max_decel_m_s2 + 0.0
    if accel > MAX_ACCEL_M_S2 or decel > MAX_ACCEL_M_S2:
        out.append(
            InputWarning(
                "acceleration",
                file,
                where,
                f"acceleration up to {accel:.2f} m/s2 and deceleration up to "
                f"{decel:.2f} m/s2, beyond +-{MAX_ACCEL_M_S2:g} m/s2: "
                "check the time and speed units",
            )
        )
    steepest = max(abs(facts.grade_min), abs(facts.grade_max))
    if steepest > MAX_GRADE:
        out.append(
            InputWarning(
                "grade",
                file,
                where,
                f"grade reaches {steepest * 100:.1f} %, beyond {MAX_GRADE * 100:g} % where the "
                "method's small-angle form (sin p = p) holds",
            )
        )
    if cycle.grade_column == "grade" and steepest <= 1.0 and steepest > PERCENT_HINT_GRADE:
        out.append(
            InputWarning(
                "grade_percent",
                file,
                where,
                f"the 'grade' column (a fraction) lies within +-1 but reaches {steepest:g}: "
                "is it in percent? Name the column 'grade_pct' for percent",
            )
        )
    slow_kmh, long_s = SLOW_CYCLE
    if facts.top_speed_kmh < slow_kmh and facts.duration_s > long_s:
        out.append(
            InputWarning(
                "slow_cycle",
                file,
                where,
                f"top speed {facts.top_speed_kmh:.1f} km/h over {facts.duration_s / 60:.0f} min: "
                "is the speed in m/s under a km/h header?",
            )
        )
    return out


def vehicle_warnings(vehicle, file, where: str, top_speed_kmh: float = 0.0) -> list[InputWarning]:
    """Warnings about one vehicle's inputs (``vehicle`` is a validated scenario vehicle;
    ``where`` its place in the file, ``vehicles[0]``: the warning names the field below it)."""
    who = f"(vehicle {vehicle.id!r})"
    out = []
    low, high = MASS_RANGE_KG
    if not low <= vehicle.mass_kg <= high:
        out.append(
            InputWarning(
                "mass",
                file,
                f"{where}.mass_kg",
                f"{vehicle.mass_kg:g} kg {who} is outside {low:g} to {high:,.0f} kg",
            )
        )
    for name in EFFICIENCY_FIELDS:
        value = getattr(vehicle, name)
        if value < MIN_EFFICIENCY:
            out.append(
                InputWarning(
                    "efficiency",
                    file,
                    f"{where}.{name}",
                    f"{value:g} {who} is below {MIN_EFFICIENCY:g}: give the efficiency as a "
                    "fraction (0.24, not 24 or 0.0024)",
                )
            )
    if vehicle.payload_kg is not None and vehicle.payload_kg >= vehicle.mass_kg:
        out.append(
            InputWarning(
                "payload",
                file,
                f"{where}.payload_kg",
                f"{vehicle.payload_kg:g} kg {who} is not less than mass_kg "
                f"({vehicle.mass_kg:g} kg), which holds it",
            )
        )
    rl = vehicle.road_load
    if rl is not None and rl.f0_n + rl.f1_n_per_kmh * top_speed_kmh < 0:
        rolling = rl.f0_n + rl.f1_n_per_kmh * top_speed_kmh
        out.append(
            InputWarning(
                "road_load",
                file,
                f"{where}.road_load.f1_n_per_kmh",
                f"the rolling term f0 + f1 V {who} is {rolling:.1f} N at {top_speed_kmh:.1f} "
                "km/h (the cycles' top speed): a negative rolling resistance pushes the car; "
                "a coast-down fit's f1 may be slightly negative, f0 + f1 V should not",
            )
        )
    return out


def scenario_warnings(scenario, facts: dict[str, CycleFacts]) -> list[InputWarning]:
    """Every warning of a scenario: its cycles (with their facts by name), then its vehicles."""
    out: list[InputWarning] = []
    for i, cycle in enumerate(scenario.cycles):
        where = f"cycles[{i}] ({cycle.name})"
        out += cycle_warnings(cycle, facts[cycle.name], scenario.path, where)
    top = max((f.top_speed_kmh for f in facts.values()), default=0.0)
    for i, vehicle in enumerate(scenario.vehicles):
        out += vehicle_warnings(vehicle, scenario.path, f"vehicles[{i}]", top)
    return out


__all__ = ["cycle_warnings", "scenario_warnings", "vehicle_warnings"]
