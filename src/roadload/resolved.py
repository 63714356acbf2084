"""What the engine used for a vehicle: its parameters by name and its models.

A run's result carries one :class:`VehicleInputs` per vehicle, so that the
exporters print exactly what the engine read, without going back to the
scenario's schema (:mod:`roadload.parameters` builds them from it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .models import CONSTANT_PARAMETERS, VEHICLE_PARAMETERS, Model, Parameter


@dataclass(frozen=True)
class VehicleInputs:
    """A vehicle as the engine reads it."""

    id: str
    """The vehicle's id in the scenario."""
    name: str
    """Its name (its id when the scenario gives none)."""
    parameters: dict[str, float]
    """Every number the engine reads, by parameter name (see :data:`PARAMETER_BY_NAME`)."""
    models: dict[str, Model]
    """Its model of each aspect (a road-load model replaces the rolling-resistance one)."""
    fuel_name: str
    fuel_source: str
    parent: str | None = None
    """The id of the vehicle it ``inherits:`` from, or None."""
    inherited: frozenset[str] = frozenset()
    """Its parameters that come from the parent unchanged (the scenario does not give
    them for this vehicle); the others are its own."""
    inherited_models: frozenset[str] = frozenset()
    """The aspects whose model comes from the parent (the vehicle does not choose one)."""
    entered: dict[str, str] = field(default_factory=dict)
    """Parameters the scenario gave in other units, as entered ("27 lbf"), by name; the
    engine reads their SI value (:attr:`parameters`)."""
    fuel_co2_source: str = ""
    """Where the fuel's CO2 factor comes from ("" where the fuel gives none)."""

    def rows(self) -> list[tuple[Parameter, float]]:
        """Its parameters with their labels, in the order the reports list them."""
        labels = {p.name: p for p in VEHICLE_PARAMETERS}
        labels |= {p.name: p for m in self.models.values() for p in m.parameters}
        return [(labels[name], value) for name, value in self.parameters.items()]


def constant_rows(constants: dict[str, float]) -> list[tuple[Parameter, float]]:
    """The scenario's constants with their labels, in the order the reports list them."""
    return [(p, constants[p.name]) for p in CONSTANT_PARAMETERS]
