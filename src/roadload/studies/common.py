"""What every study shares: the fields a study may vary, its errors, its vehicles and cycles."""

from __future__ import annotations

import difflib
from collections.abc import Callable

from pydantic import ValidationError

from .. import models
from ..columns import SUMMARY_FIELDS
from ..cycles import canonical_name
from ..errors import RoadloadError
from ..parameters import vehicle_parameters
from ..problems import StudyFailure
from ..scenario import Scenario
from ..schema import Constants, Vehicle, pydantic_problems
from ..units import KM_PER_MILE, N_PER_LBF, mass_kg_from_lb

FIGURES = tuple(f.name for f in SUMMARY_FIELDS)
MAX_VALUES = 1_000_000
"""Most values a study evaluates (a sweep's range is refused beyond it, likewise here)."""


class StudyError(RoadloadError):
    """A study that cannot run: its :class:`StudyFailure` names the file, study and field."""

    def __init__(self, scenario: Scenario, index: int, study, field: str | None, message: str):
        self.message = message
        self.failure = StudyFailure(
            index, study.id, study.kind, study.title, scenario.path, field, message
        )
        super().__init__(str(self.failure))


# --------------------------------------------------------------------------
# Fields a study may vary
# --------------------------------------------------------------------------


def _fields() -> dict[str, str]:
    by_aspect = {a: models.of_aspect(a) for a in models.ASPECTS}
    out = {"mass_kg": "mass_kg"}
    default_terms = models.default_model("road_terms")
    out |= {default_terms.field_path(p.name): p.name for p in default_terms.parameters}
    out |= {
        "engine_efficiency": "engine_efficiency",
        "driveline_efficiency": "driveline_efficiency",
        "recovery_efficiency": "recovery_efficiency",
        "fuel.density_kg_m3": "fuel_density_kg_m3",
        "fuel.gcv_mj_kg": "gcv_mj_kg",
        # beyond the paper (optional, 0 when not given)
        "fuel.co2_kg_per_l": "co2_kg_per_l",
        "idle_fuel_l_h": "idle_fuel_l_h",
        "stop_start": "stop_start",
        "auxiliary_power_kw": "auxiliary_power_kw",
        "payload_kg": "payload_kg",
    }
    for m in (*by_aspect["rolling_resistance"], *by_aspect["rotating_masses"]):
        out |= {m.field_path(p.name): p.name for p in m.parameters}
    others = [m for m in by_aspect["road_terms"] if m is not default_terms]
    out |= {m.field_path(p.name): p.name for m in others for p in m.parameters}
    out |= {f"constants.{p.name}": p.name for p in models.CONSTANT_PARAMETERS}
    # the mild hybrid's limits (issue 12)
    out |= {m.field_path(p.name): p.name for m in by_aspect["recovery"] for p in m.parameters}
    return out


FIELDS: dict[str, str] = _fields()
"""Field path (as in the scenario) -> engine parameter name."""


US_FIELDS: dict[str, tuple[str, Callable]] = {
    "mass_lb": ("mass_kg", mass_kg_from_lb),
    "road_load.f0_lbf": ("road_load.f0_n", lambda x: x * N_PER_LBF),
    "road_load.f1_lbf_per_mph": ("road_load.f1_n_per_kmh", lambda x: x * N_PER_LBF / KM_PER_MILE),
    "road_load.f2_lbf_per_mph2": (
        "road_load.f2_n_per_kmh2",
        lambda x: x * N_PER_LBF / KM_PER_MILE**2,
    ),
}
"""A US field name a sweep may vary -> (the SI field it sets, its values in SI), converted
as the schema converts a vehicle's (the same operations, so the same bits)."""


def us_field(name: str) -> tuple[str, str, Callable] | None:
    """(US field path, SI field path, conversion) for a US field name (a path or its last
    component: ``mass_lb``, ``f0_lbf``), or None for any other name."""
    for path, (si, convert) in US_FIELDS.items():
        if name in (path, path.rsplit(".", 1)[-1]):
            return path, si, convert
    return None


def resolve_field(name: str) -> str:
    """The full field path for a path or an unambiguous last component."""
    if name in FIELDS:
        return name
    matches = [f for f in FIELDS if f.rsplit(".", 1)[-1] == name]
    if len(matches) == 1:
        return matches[0]
    close = difflib.get_close_matches(name, list(FIELDS), n=1, cutoff=0.6)
    hint = f"did you mean '{close[0]}'? " if close else ""
    raise KeyError(f"unknown field {name!r}: {hint}fields a study can vary: {', '.join(FIELDS)}")


def column_of(field: str) -> str:
    """The CSV column named after a field: its last component (``reference_speed_kmh``)."""
    return field.rsplit(".", 1)[-1]


def _vehicle_dict(vehicle: Vehicle) -> dict:
    data = vehicle.model_dump(exclude_none=True)
    if vehicle.road_load is not None:
        for k in ("drag_coefficient", "frontal_area_m2", "rolling_resistance"):
            data.pop(k, None)
        rl = vehicle.road_load
        data["road_load"] = {
            "f0_n": rl.f0_n,
            "f1_n_per_kmh": rl.f1_n_per_kmh,
            "f2_n_per_kmh2": rl.f2_n_per_kmh2,
        }
    return data


def with_field(
    vehicle: Vehicle, constants: Constants, field: str, value: float
) -> tuple[Vehicle, Constants]:
    """A copy of the vehicle (or the constants) with one field set, validated as in a file."""
    head, _, leaf = field.rpartition(".")
    if head == "constants":
        data = constants.model_dump()
        data[leaf] = value
        return vehicle, Constants.model_validate(data)
    data = _vehicle_dict(vehicle)
    target = data.setdefault(head, {}) if head else data
    target[leaf] = value
    return Vehicle.model_validate(data), constants


def cannot_vary(vehicle: Vehicle, field: str) -> str | None:
    """Why a vehicle has no such field to vary (a field path of :data:`FIELDS`), or None."""
    if field.startswith("constants.") or FIELDS[field] in vehicle_parameters(vehicle):
        return None
    head = field.split(".")[0]
    if vehicle.road_load is not None and head in ("rolling_resistance", "drag_coefficient"):
        return "it gives road_load coefficients instead"
    if head in ("rolling_resistance", "rotating_masses"):
        model = getattr(vehicle, head).model
        return f"its {head} model is '{model}', which has no {column_of(field)}"
    if head == "road_load":
        return "it has no road_load coefficients"
    return "it gives road_load coefficients instead"


def resolved_field(scenario, index, study, field_name: str) -> str:
    """The full field path of a study's field name, or a StudyError naming the fields."""
    try:
        return resolve_field(field_name)
    except KeyError as exc:
        raise StudyError(scenario, index, study, "field", exc.args[0]) from None


def check_field(scenario, index, study, vehicle: Vehicle, field_name: str) -> tuple[str, str]:
    """(field path, parameter) for a study's field, or a StudyError saying why not."""
    field = resolved_field(scenario, index, study, field_name)
    why = cannot_vary(vehicle, field)
    if why is not None:
        usable = [f for f, p in FIELDS.items() if p in vehicle_parameters(vehicle)]
        raise StudyError(
            scenario,
            index,
            study,
            f"field {field_name!r}",
            f"vehicle '{vehicle.id}' cannot vary it: {why}; fields it can vary: "
            + ", ".join(usable),
        )
    return field, FIELDS[field]


def validated(scenario, index, study, vehicle, field, value):
    """The vehicle and constants with the field set (:func:`with_field`), or a StudyError."""
    try:
        return with_field(vehicle, scenario.constants, field, value)
    except ValidationError as err:
        where, msg = pydantic_problems(err)[0]
        raise StudyError(
            scenario,
            index,
            study,
            f"field {field!r}",
            f"value {short_number(value)} is not allowed: {msg}",
        ) from None


def short_number(x: float) -> str:
    """A number as short as it reads (1200, 0.3), but whole where short would round it."""
    short = f"{x:g}"
    return short if float(short) == x else repr(float(x))


def study_vehicles(scenario, index, study, ids) -> list[Vehicle]:
    """The vehicles a study names (every vehicle for None), or a StudyError for an unknown id."""
    if ids is None:
        return list(scenario.vehicles)
    known = {v.id: v for v in scenario.vehicles}
    out = []
    for vid in ids:
        if vid not in known:
            raise StudyError(
                scenario,
                index,
                study,
                "vehicles",
                f"unknown vehicle {vid!r}; vehicles: {', '.join(known)}",
            )
        out.append(known[vid])
    return out


def study_cycles(scenario, index, study, names, field="cycles"):
    """The cycles a study names (every cycle for None), or a StudyError naming ``field``."""
    by_name = {c.name: c for c in scenario.cycles}
    if names is None:
        return list(scenario.cycles)
    out = []
    for name in names:
        key = canonical_name(name) or name
        if key not in by_name:
            raise StudyError(
                scenario,
                index,
                study,
                field,
                f"cycle {name!r} is not in this scenario's cycles: {', '.join(by_name)}",
            )
        out.append(by_name[key])
    return out
