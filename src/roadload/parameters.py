"""A validated vehicle -> what the engine reads (:class:`~roadload.resolved.VehicleInputs`).

The parameters and their labels are the model registry's (:mod:`roadload.models`);
this module only reads a schema :class:`~roadload.schema.Vehicle` through it, so
the engine and every exporter see the same numbers.
"""

from __future__ import annotations

from . import models as reg
from .resolved import VehicleInputs
from .schema import Constants, Vehicle


def vehicle_models(vehicle: Vehicle) -> dict[str, reg.Model]:
    """The vehicle's model of each aspect, road terms first (they may replace others)."""
    # a road-terms model with a key of its own (road_load:) is chosen by giving that key
    given = [
        m
        for m in reg.of_aspect("road_terms")
        if m.field_prefix and getattr(vehicle, m.field_prefix.rstrip(".")) is not None
    ]
    road_terms = given[0] if given else reg.default_model("road_terms")
    out = {"road_terms": road_terms}
    for aspect in ("rolling_resistance", "rotating_masses"):
        if aspect not in road_terms.replaces:
            out[aspect] = reg.get(aspect, getattr(vehicle, aspect).model)
    out["recovery"] = reg.get("recovery", recovery_model_name(vehicle))
    return out


def recovery_model_name(vehicle: Vehicle) -> str:
    """The recovery model the vehicle's fields choose: a battery, a power cap, or neither."""
    if vehicle.battery is not None:
        return "battery"
    return "capped" if vehicle.recovery_power_kw is not None else "unlimited"


def _field(vehicle: Vehicle, path: str):
    obj = vehicle
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def field_heads(models: dict[str, reg.Model]) -> dict[str, str]:
    """The top-level YAML key each parameter of a vehicle with ``models`` sits under."""
    heads = {"fuel_density_kg_m3": "fuel", "gcv_mj_kg": "fuel", "co2_kg_per_l": "fuel"}
    for model in models.values():
        heads |= {p.name: model.field_path(p.name).split(".")[0] for p in model.parameters}
    return heads


def resolve_vehicle(
    vehicle: Vehicle, parent: str | None = None, own_keys: frozenset[str] = frozenset()
) -> VehicleInputs:
    """Every number the engine reads from a vehicle, and its models.

    ``parent`` is the vehicle it inherits from and ``own_keys`` the top-level keys
    it gives itself: its other parameters are marked inherited.
    """
    models = vehicle_models(vehicle)
    base = {
        "engine_efficiency": vehicle.engine_efficiency,
        "driveline_efficiency": vehicle.driveline_efficiency,
        "recovery_efficiency": vehicle.recovery_efficiency,
        "fuel_density_kg_m3": vehicle.fuel.density_kg_m3,
        "gcv_mj_kg": vehicle.fuel.gcv_mj_kg,
        **optional_parameters(vehicle),
    }
    out = {"mass_kg": vehicle.mass_kg}
    for aspect, model in models.items():
        out.update((p.name, _field(vehicle, model.field_path(p.name))) for p in model.parameters)
        if aspect == "road_terms":
            out.update(base)
    heads = field_heads(models)
    if vehicle.mass_lb is not None:  # the mass as the vehicle gives it
        heads["mass_kg"] = "mass_lb"
    inherited = (
        frozenset(n for n in out if heads.get(n, n) not in own_keys) if parent else frozenset()
    )
    return VehicleInputs(
        vehicle.id,
        vehicle.name,
        {k: float(v) for k, v in out.items()},
        models,
        vehicle.fuel.name,
        vehicle.fuel.source,
        parent,
        inherited,
        inherited_models(models, parent, own_keys),
        entered_values(vehicle),
        co2_source(vehicle),
    )


def co2_source(vehicle: Vehicle) -> str:
    """Where the fuel's CO2 factor comes from, "" where it gives none."""
    fuel = vehicle.fuel
    if fuel.co2_kg_per_l is None:
        return ""
    return fuel.co2_source or "given in the scenario"


def optional_parameters(vehicle: Vehicle) -> dict[str, float]:
    """The optional loads and figures' inputs; each 0 when not given, which leaves every
    column and figure of the paper's method as it is (a 0 CO2 factor or payload: not
    given, their figures 0)."""
    return {
        "co2_kg_per_l": vehicle.fuel.co2_kg_per_l or 0.0,
        "idle_fuel_l_h": vehicle.idle_fuel_l_h,
        "stop_start": float(vehicle.stop_start),
        "auxiliary_power_kw": vehicle.auxiliary_power_kw,
        "payload_kg": vehicle.payload_kg or 0.0,
    }


def inherited_models(
    models: dict[str, reg.Model], parent: str | None, own_keys: frozenset[str]
) -> frozenset[str]:
    """The aspects chosen by a YAML key (``rolling_resistance:``) the vehicle leaves to its
    parent."""
    if parent is None:
        return frozenset()
    keys = {a: reg.ASPECTS[a].key for a in models}
    return frozenset(a for a, key in keys.items() if key is not None and key not in own_keys)


def entered_values(vehicle: Vehicle) -> dict[str, str]:
    """The mass and the road-load coefficients as entered when the scenario gave the US
    ones (``mass_lb``, ``f0_lbf``, ...)."""
    out = {"mass_kg": f"{vehicle.mass_lb:g} lb"} if vehicle.mass_lb is not None else {}
    rl = vehicle.road_load
    if rl is None or rl.f0_lbf is None:
        return out
    return out | {
        "f0_n": f"{rl.f0_lbf:g} lbf",
        "f1_n_per_kmh": f"{rl.f1_lbf_per_mph:g} lbf/mph",
        "f2_n_per_kmh2": f"{rl.f2_lbf_per_mph2:g} lbf/mph\u00b2",
    }


def vehicle_parameters(vehicle: Vehicle) -> dict[str, float]:
    """Every number the engine reads from a vehicle, by parameter name."""
    return resolve_vehicle(vehicle).parameters


def constant_parameters(constants: Constants) -> dict[str, float]:
    return {p.name: float(getattr(constants, p.name)) for p in reg.CONSTANT_PARAMETERS}
