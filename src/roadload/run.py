"""Run a scenario: every vehicle on every cycle, with summaries."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field

import pandas as pd

from .combined import combined_figures
from .comparison import Variants, compare_variants
from .cycles import CycleFacts, canonical_name
from .engine import frame, interval_arrays
from .errors import UnknownResultError
from .parameters import constant_parameters, resolve_vehicle
from .problems import InputWarning, StudyFailure
from .resolved import VehicleInputs
from .scenario import Scenario
from .studies import run_studies
from .study_results import StudyResult
from .summary import (
    PHASE_COLUMNS,
    REFERENCE_COLUMNS,
    SUMMARY_COLUMNS,
    phase_totals,
    reference_figures,
    totals,
)


class Tables(Mapping):
    """The per-interval tables of a run by (vehicle id, cycle name), computed when read.

    The engine takes about a millisecond per vehicle and cycle, while a table of
    WLTC holds half a megabyte: a run keeps the few tables read last (:data:`KEEP`)
    rather than all of them, so its memory does not grow with the number of
    vehicles. The same engine computes them as for the summaries, so a table
    read twice is the same to the bit.
    """

    KEEP = 4

    def __init__(self, cycles, vehicles: dict[str, VehicleInputs], constants: dict[str, float]):
        self._cycles = {c.name: c for c in cycles}
        self._vehicles = vehicles
        self._constants = constants
        self._keys = [(v, c) for v in vehicles for c in self._cycles]
        self._known = set(self._keys)
        self._kept: OrderedDict[tuple[str, str], pd.DataFrame] = OrderedDict()

    def __getitem__(self, key: tuple[str, str]) -> pd.DataFrame:
        if key not in self._known:
            raise KeyError(key)
        if key in self._kept:
            self._kept.move_to_end(key)
            return self._kept[key].copy(deep=False)  # a reader's change stays its own
        vehicle_id, cycle_name = key
        cycle = self._cycles[cycle_name]
        table = frame(cycle, interval_arrays(cycle, self._vehicles[vehicle_id], self._constants))
        self._kept[key] = table
        while len(self._kept) > self.KEEP:
            self._kept.popitem(last=False)
        return table.copy(deep=False)

    def __iter__(self) -> Iterator[tuple[str, str]]:
        return iter(self._keys)

    def __len__(self) -> int:
        return len(self._keys)

    def __contains__(self, key) -> bool:
        return key in self._known

    def __getstate__(self):
        return {**self.__dict__, "_kept": OrderedDict()}  # recomputed, not sent


@dataclass
class ScenarioResult:
    """What a run produces; exporters write it, nothing here touches files."""

    scenario: Scenario
    tables: Mapping[tuple[str, str], pd.DataFrame]
    """Per-interval table by (vehicle id, cycle name) (:class:`Tables`: computed when read)."""
    summary: pd.DataFrame
    """One row per vehicle and cycle (:data:`SUMMARY_COLUMNS` + references)."""
    phases: pd.DataFrame
    """One row per vehicle, cycle and phase (:data:`PHASE_COLUMNS`)."""
    studies: list[StudyResult] = field(default_factory=list)
    """The scenario's studies that ran, in the order the file lists them."""
    failed_studies: list[StudyFailure] = field(default_factory=list)
    """The studies that could not run, in the file's order (the rest of the results stand)."""
    cycle_facts: dict[str, CycleFacts] = field(default_factory=dict)
    """What each cycle's trace holds (duration, distance, top speed, extremes), by name."""
    warnings: list[InputWarning] = field(default_factory=list)
    """Inputs accepted but implausible (see :mod:`roadload.plausibility`)."""
    vehicles: dict[str, VehicleInputs] = field(default_factory=dict)
    """What the engine read of each vehicle (parameters and models), by id, in file order."""
    constants: dict[str, float] = field(default_factory=dict)
    """The constants the engine used (g, air density), by parameter name."""
    variants: Variants | None = None
    """Every vehicle against the scenario's baseline, when it has several vehicles."""

    @property
    def combined(self) -> pd.DataFrame:
        """One row per vehicle: the US city, highway, 55/45 and label figures when the
        scenario has FTP-75 and HWFET, and its ``combined:`` weighting when it names one
        (:mod:`roadload.combined`); an empty frame when neither."""
        return combined_figures(self.summary, self.scenario.spec.combined)

    def table(self, vehicle_id: str, cycle_name: str) -> pd.DataFrame:
        """The per-interval table of a vehicle on a cycle (a built-in cycle's alias will do).

        Raises :class:`~roadload.errors.UnknownResultError` (a ``KeyError``) naming
        the (vehicle, cycle) pairs there are.
        """
        key = (vehicle_id, canonical_name(cycle_name) or cycle_name)
        if key in self.tables:
            return self.tables[key]
        if (vehicle_id, cycle_name) in self.tables:  # a user cycle named like an alias
            return self.tables[(vehicle_id, cycle_name)]
        pairs = ", ".join(f"({v}, {c})" for v, c in self.tables) or "none"
        raise UnknownResultError(
            f"no table for vehicle {vehicle_id!r} on cycle {cycle_name!r}; "
            f"the run has (vehicle, cycle): {pairs}"
        )

    def __repr__(self) -> str:
        vehicles = len(self.scenario.vehicles)
        cycles = len(self.scenario.cycles)

        def ids(items) -> str:
            return ", ".join(items) if items else "none"

        return "\n".join(
            [
                f"<ScenarioResult {self.scenario.id!r}: {vehicles} vehicle(s) x {cycles} cycle(s)",
                f"  studies: {ids([f'{s.id} ({s.kind})' for s in self.studies])}",
                f"  failed studies: {ids([f.label for f in self.failed_studies])}",
                f"  warnings: {len(self.warnings)}>",
            ]
        )


def run_scenario(
    scenario: Scenario, on_stage: Callable[[str], None] | None = None
) -> ScenarioResult:
    """Compute the per-interval table and the summaries of every vehicle x cycle, then the
    studies (``on_stage`` is told ``"studies"`` as they start, for progress)."""
    vehicles = {
        v.id: resolve_vehicle(v, *scenario.inheritance.get(v.id, ())) for v in scenario.vehicles
    }
    constants = constant_parameters(scenario.constants)
    tables = Tables(scenario.cycles, vehicles, constants)
    summary_rows, phase_rows = [], []
    for vehicle in vehicles.values():
        for cycle in scenario.cycles:
            table = tables[(vehicle.id, cycle.name)]
            head = {"scenario": scenario.id, "vehicle": vehicle.id, "cycle": cycle.name}
            figures = totals(table)
            ref = reference_figures(figures, scenario.reference(vehicle.id, cycle.name))
            summary_rows.append({**head, **figures, **ref})
            for row in phase_totals(table, cycle.phases):
                phase_rows.append({**head, **row})
    summary = pd.DataFrame(summary_rows, columns=[*SUMMARY_COLUMNS, *REFERENCE_COLUMNS])
    if not any(scenario.references):
        summary = summary[list(SUMMARY_COLUMNS)]
    phases = pd.DataFrame(phase_rows, columns=list(PHASE_COLUMNS))
    if on_stage is not None and scenario.studies:
        on_stage("studies")
    studies, failures = run_studies(scenario)
    return ScenarioResult(
        scenario,
        tables,
        summary,
        phases,
        studies,
        failures,
        scenario.cycle_facts,
        scenario.warnings,
        vehicles,
        constants,
        compare_variants(summary, vehicles, scenario.baseline),
    )
