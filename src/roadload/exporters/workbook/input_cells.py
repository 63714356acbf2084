"""The input cells of a vehicle: which parameters it has a cell for, and which model
list each of its model choices offers.

Every vehicle gets a cell for every parameter of every model of the aspects whose
model is a dropdown (:data:`~.layout.SWITCHABLE_ASPECTS`), so that switching the
dropdown finds the new model's parameters: the vehicle's value where it has one,
else the registry's default, else an empty cell (required, unknown).
"""

from __future__ import annotations

from ...models import REPORTED_VEHICLE_PARAMETERS, Model, of_aspect
from ...resolved import VehicleInputs
from .layout import SWITCHABLE_ASPECTS


def switchable(vehicle: VehicleInputs) -> tuple[str, ...]:
    """The vehicle's aspects with a model dropdown (a road-load vehicle has no f_r model)."""
    return tuple(a for a in SWITCHABLE_ASPECTS if a in vehicle.models)


def model_options(vehicle: VehicleInputs, aspect: str) -> tuple[Model, ...]:
    """The models of ``aspect`` in registry order, the vehicle's own record in its place."""
    own = vehicle.models[aspect]
    return tuple(own if m.name == own.name else m for m in of_aspect(aspect))


def model_number(vehicle: VehicleInputs, aspect: str) -> int:
    """1-based number of the vehicle's model in :func:`model_options` (what MATCH gives)."""
    names = [m.name for m in of_aspect(aspect)]
    return names.index(vehicle.models[aspect].name) + 1


def cell_parameters(vehicle: VehicleInputs) -> dict[str, float | None]:
    """Every parameter the vehicle has a cell for, with its value (None: left empty)."""
    values: dict[str, float | None] = dict(vehicle.parameters)
    for aspect in switchable(vehicle):
        for model in of_aspect(aspect):
            for p in model.parameters:
                values.setdefault(p.name, p.default)
    order = [p.name for p in REPORTED_VEHICLE_PARAMETERS]
    return dict(sorted(values.items(), key=lambda kv: order.index(kv[0])))


def branch_parameters(vehicle: VehicleInputs, aspect: str, model: Model) -> set[str]:
    """The parameters a formula of ``model`` may read: the vehicle's that belong to no
    model of ``aspect``, and the model's own (reading another model's is an error)."""
    others = {p.name for m in of_aspect(aspect) for p in m.parameters}
    return {k for k in vehicle.parameters if k not in others} | {p.name for p in model.parameters}
