"""The records of the column and summary registries (:mod:`roadload.columns`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import equations as eq
from ..models import Computation


@dataclass(frozen=True)
class Column:
    name: str
    unit: str
    symbol: str
    description: str
    equation: str = ""
    computation: Computation | None = None
    """How the engine and the workbook compute it; None: an input (from the cycle), or
    a column that the vehicle's model computes (``model``)."""
    number_format: str = "0.000"
    model: str | None = None
    """The aspect (:data:`roadload.models.ASPECTS`) whose model computes this column."""

    @property
    def formula(self) -> str | None:
        """Spreadsheet formula template; None for an input or a model's column."""
        return self.computation.formula if self.computation else None

    @property
    def first(self) -> str | None:
        """Formula template of the first row, if it differs from ``formula``."""
        return self.computation.first if self.computation else None


def computed(function, args, formula, first=None) -> Computation:
    """A column's :class:`~roadload.models.Computation` from its parts."""
    return Computation(function, tuple(args), formula, first)


def per_100km(litres, distance_km):
    """Eq. (17) where the cycle covers a distance, else NaN."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(distance_km > 0, eq.fuel_consumption_l_100km(litres, distance_km), np.nan)


@dataclass(frozen=True)
class SummaryField:
    """A figure of a cycle or phase, computed from aggregates of the per-interval table.

    ``args`` name its inputs: ``sum:col`` the sum of a column over the rows,
    ``max:col`` their largest value, ``p95:col`` their 95th percentile (linear
    interpolation between the rows, numpy's default and the spreadsheet's
    PERCENTILE), or another figure; ``formula`` computes the same in the
    workbook, where ``{sum:col}``, ``{max:col}`` and ``{p95:col}`` are the rows'
    range of the column and ``{figure}`` the cell of another figure in the row.
    """

    name: str
    unit: str
    description: str
    equation: str = ""
    function: Callable | None = None
    args: tuple[str, ...] = ()
    formula: str | None = None
    """Workbook formula template; None: a value the scenario gives (a reference)."""
    phrase: str = ""
    """The figure in a sentence ("mild-hybrid consumption"); the description if empty."""

    def __post_init__(self):
        if not self.phrase:
            object.__setattr__(self, "phrase", self.description)


def _p95(values, axis=None):
    return np.percentile(values, 95.0, axis=axis)


AGGREGATES: dict[str, Callable] = {"sum": np.sum, "max": np.max, "p95": _p95}
"""What a summary field's ``kind:col`` argument takes of a column's rows, by kind:
``function(rows, axis=...)``; :mod:`roadload.summary` and the engine's sweeps call
these, the workbook writes SUM, MAX and PERCENTILE(..., 0.95)."""


def identity(value):
    return value


def mj(joules):
    """Joules to megajoules."""
    return joules * 1.0e-6


def sum_field(name, unit, description, equation, column, function, formula) -> SummaryField:
    """A figure computed from the sum of one column over the rows (``sum:column``)."""
    return SummaryField(name, unit, description, equation, function, (f"sum:{column}",), formula)
