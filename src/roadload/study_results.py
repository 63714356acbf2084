"""What a study of a scenario gives: one result type per study kind.

A study that ran is a :class:`StudyResult`: its table (studies/<id>.csv), the
time series behind its figures where it has one, and typed details, one
subclass per kind (:data:`RESULT_TYPES`). ``to_json()`` gives the details as
written to studies/<id>.json (the rows are added by the writer); ``data`` is
the same dict, for readers that take the details as a mapping.

This module holds the types only, so that the exporters need not import the
study runners (:mod:`roadload.studies`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import Any, ClassVar

import pandas as pd


@dataclass(frozen=True)
class StudyResult:
    """One study of a scenario (sweep, model comparison, solve, reference comparison)."""

    id: str
    """The study's id in the scenario file."""
    kind: str
    """"sweep", "models", "solve" or "compare" (a key of :data:`RESULT_TYPES`)."""
    title: str
    """The study's title, or one made from what it studies."""
    table: pd.DataFrame
    """Rows as written to studies/<id>.csv."""
    series: pd.DataFrame | None = None
    """Time series behind a study's figures (studies/<id>_series.csv), where it has one."""

    def to_json(self) -> dict[str, Any]:
        """The details as written to studies/<id>.json (without its ``rows``)."""
        raise NotImplementedError(f"{type(self).__name__} has no JSON details")

    @property
    def data(self) -> dict[str, Any]:
        """The details as a dict: :meth:`to_json`."""
        return self.to_json()


@dataclass(frozen=True)
class SkippedVehicle:
    """A vehicle a sweep over every vehicle left out, and why."""

    vehicle: str
    """The vehicle's id."""
    reason: str
    """Why it has no such field ("it gives road_load coefficients instead")."""

    def to_json(self) -> dict[str, str]:
        return {"vehicle": self.vehicle, "reason": self.reason}


@dataclass(frozen=True, kw_only=True)
class SweepResult(StudyResult):
    """A sweep: the summary figures of vehicles on cycles for values of one field."""

    KIND: ClassVar[str] = "sweep"
    kind: str = dc_field(default="sweep", init=False)
    field: str
    """The field swept, as a path of the scenario (``rotating_masses.reference_speed_kmh``)."""
    column: str
    """The table's column of the values: the field's last component (unit in its suffix)."""
    values: tuple[float, ...]
    """The values swept, in the field's unit (kg for ``mass_kg``), in the study's order."""
    vehicles: tuple[str, ...]
    """Ids of the vehicles swept."""
    cycles: tuple[str, ...]
    """Names of the cycles they were driven on."""
    skipped: tuple[SkippedVehicle, ...] = ()
    """Vehicles of a sweep over every vehicle that have no such field."""

    def to_json(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "kind": self.kind,
            "field": self.field,
            "column": self.column,
            "values": list(self.values),
            "vehicles": list(self.vehicles),
            "cycles": list(self.cycles),
            "skipped": [s.to_json() for s in self.skipped],
        }


@dataclass(frozen=True, kw_only=True)
class ModelsResult(StudyResult):
    """A comparison of rolling-resistance and rotating-mass models (Figures 15-16, 18)."""

    KIND: ClassVar[str] = "models"
    kind: str = dc_field(default="models", init=False)
    vehicles: tuple[str, ...]
    """Ids of the vehicles compared."""
    cycles: tuple[str, ...]
    """Names of the cycles they were driven on."""
    rolling_resistance: tuple[str, ...]
    """The rolling-resistance models, in words ("Eq. (4): mu_s = 0.012, mu_k = 8.8e-05")."""
    series_vehicle: str
    """Id of the vehicle whose forces over time are the :attr:`series`."""
    series_cycle: str
    """Name of the cycle of the :attr:`series`."""

    def to_json(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "kind": self.kind,
            "vehicles": list(self.vehicles),
            "cycles": list(self.cycles),
            "rolling_resistance": list(self.rolling_resistance),
            "series_of": {"vehicle": self.series_vehicle, "cycle": self.series_cycle},
        }


@dataclass(frozen=True)
class SolveTarget:
    """What a solve aims at: a number, or another vehicle's figure on the cycle."""

    value: float
    """The target, in the unit of the figure solved for (L/100km for ``fuel_l_100km``)."""
    vehicle: str | None = None
    """Id of the vehicle whose figure is the target, or None for a number."""
    figure: str | None = None
    """That vehicle's figure (a summary field), or None for a number."""

    def to_json(self) -> dict[str, Any]:
        if self.vehicle is None:
            return {"value": self.value}
        return {"vehicle": self.vehicle, "figure": self.figure, "value": self.value}


@dataclass(frozen=True)
class GridBracket:
    """Where the solution falls on the study's grid (its ``step``): the two grid values
    around it and the figure at each, as a study that steps the field would see it."""

    step: float
    """The grid's step, in the field's unit."""
    below: float
    """The largest grid value below the solution (the field's unit)."""
    below_figure: float
    """The figure at ``below`` (the figure's unit)."""
    above: float
    """The smallest grid value above the solution."""
    above_figure: float
    """The figure at ``above``."""

    def to_json(self) -> dict[str, float]:
        return dataclasses.asdict(self)


@dataclass(frozen=True, kw_only=True)
class SolveResult(StudyResult):
    """The inverse problem (Section 6): the field's value at which a figure meets a target."""

    KIND: ClassVar[str] = "solve"
    kind: str = dc_field(default="solve", init=False)
    field: str
    """The field solved for, as a path of the scenario (``mass_kg``)."""
    column: str
    """The table's column of the field's values: its last component (unit in its suffix)."""
    vehicle: str
    """Id of the vehicle whose field is solved for."""
    cycle: str
    """Name of the cycle it is driven on."""
    figure: str
    """The summary figure that meets the target (``hybrid_fuel_l_100km``)."""
    target: SolveTarget
    """The target the figure meets."""
    bounds: tuple[float, float]
    """The interval searched, in the field's unit."""
    solution: float
    """The field's value at which the figure meets the target, in the field's unit."""
    figures_at_solution: dict[str, float]
    """Every summary figure of the vehicle with the solution (summary.csv's units)."""
    target_vehicle_figures: dict[str, float] | None = None
    """Every summary figure of the target's vehicle, or None for a number as target."""
    published_value: float | None = None
    """A published value of the field to compare the solution with, in its unit, or None."""
    published_source: str = ""
    """Where the published value comes from ("" when the scenario does not say)."""
    difference: float | None = None
    """Solution - published value, in the field's unit (None without a published value)."""
    difference_pct: float | None = None
    """Eq. (18) of the solution against the published value, in %; None without one or for 0."""
    delta_pct: float | None = None
    """(solution - published) / published, in %: the sign of ``difference`` (the same
    convention as a reference's ``published_delta_pct``); None without one or for 0."""
    condition: str = ""
    """The condition solved, as a sentence ("the mild-hybrid consumption of ... equals ...")."""
    grid: GridBracket | None = None
    """The grid values around the solution, when the study names a step; else None."""

    def to_json(self) -> dict[str, Any]:
        out = {
            "id": self.id,
            "kind": self.kind,
            "condition": self.condition,
            "field": self.field,
            "column": self.column,
            "vehicle": self.vehicle,
            "cycle": self.cycle,
            "figure": self.figure,
            "target": self.target.to_json(),
            "bounds": list(self.bounds),
            "solution": self.solution,
            "figures_at_solution": self.figures_at_solution,
            "target_vehicle_figures": self.target_vehicle_figures,
        }
        if self.published_value is not None:
            out["published_value"] = self.published_value
            out["published_source"] = self.published_source
            out["difference"] = self.difference
            out["difference_pct"] = self.difference_pct
            out["delta_pct"] = self.delta_pct
        if self.grid is not None:
            out["grid"] = self.grid.to_json()
        return out


@dataclass(frozen=True)
class SignalStatistics:
    """How a signal of the engine differs from the reference's (engine - reference)."""

    mean_difference: float
    """Mean of the differences, in the signal's unit (N, km/h, L)."""
    rms_difference: float
    """Root mean square of the differences, in the signal's unit."""
    max_abs_difference: float
    """Largest absolute difference, in the signal's unit."""
    max_abs_difference_time_s: float
    """When it occurs, in s."""
    total: str
    """What is compared as the total: "mean", or "final value" for a cumulative signal."""
    engine_total: float
    """The engine's total, in the signal's unit."""
    reference_total: float
    """The reference's total, in the signal's unit."""
    diff_pct: float | None
    """Eq. (18) of the totals, in % (None for a reference total of 0)."""

    @classmethod
    def from_dict(cls, stats: dict[str, Any]) -> SignalStatistics:
        """From :func:`roadload.studies.comparison_statistics`'s dict."""
        return cls(**stats)

    def to_json(self) -> dict[str, Any]:
        return {
            "mean_difference": self.mean_difference,
            "rms_difference": self.rms_difference,
            "max_abs_difference": self.max_abs_difference,
            "max_abs_difference_time_s": self.max_abs_difference_time_s,
            "total": self.total,
            "engine_total": self.engine_total,
            "reference_total": self.reference_total,
            "diff_pct": self.diff_pct,
        }


@dataclass(frozen=True, kw_only=True)
class CompareResult(StudyResult):
    """A comparison of the engine's signals with a reference time series."""

    KIND: ClassVar[str] = "compare"
    kind: str = dc_field(default="compare", init=False)
    vehicle: str
    """Id of the vehicle compared."""
    cycle: str
    """Name of the cycle it is driven on."""
    file: str
    """The reference file, as the scenario names it (relative to the scenario's folder)."""
    source: str
    """Where the reference comes from ("" when the scenario does not say)."""
    signals: tuple[str, ...]
    """The signals compared (keys of :data:`roadload.studies.REFERENCE_SIGNALS`)."""
    smoothing_samples: int | None
    """Samples of the moving average shown beside the signals, or None for none."""
    statistics: dict[str, SignalStatistics]
    """Signal -> how the engine's differs from the reference's."""

    def to_json(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "kind": self.kind,
            "vehicle": self.vehicle,
            "cycle": self.cycle,
            "file": self.file,
            "source": self.source,
            "signals": list(self.signals),
            "smoothing_samples": self.smoothing_samples,
            "statistics": {s: v.to_json() for s, v in self.statistics.items()},
        }


RESULT_TYPES: dict[str, type[StudyResult]] = {
    t.KIND: t for t in (SweepResult, ModelsResult, SolveResult, CompareResult)
}
"""Study kind -> the type of its result (every kind of :data:`roadload.scenario.STUDY_KINDS`)."""

__all__ = [
    "RESULT_TYPES",
    "CompareResult",
    "ModelsResult",
    "SignalStatistics",
    "SkippedVehicle",
    "SolveResult",
    "SolveTarget",
    "StudyResult",
    "SweepResult",
]
