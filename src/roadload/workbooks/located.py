"""A scenario described by a workbook's cells, validated as a YAML scenario is.

A reader (:mod:`.report_reader`, :mod:`.input_reader`) turns cells into the
mapping a YAML file would load as, with the cell of every field it read
(:attr:`Described.locations`). :func:`parse_described` validates that mapping
with :func:`roadload.scenario.parse_scenario` and puts each problem back on its
cell: ``Parameters!F9 (ref_1200_mass_kg): ...`` rather than ``vehicles[0].mass_kg``.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import CycleError, ScenarioError
from ..scenario import Scenario, parse_scenario


@dataclass
class Described:
    """What a reader found in a workbook."""

    mapping: dict
    """The scenario as YAML would load it (user cycles as :class:`~roadload.cycles.Cycle`)."""
    locations: dict[str, str] = field(default_factory=dict)
    """Field path as messages print it (``vehicles[0].mass_kg``) -> its cell, as
    ``Sheet!A1 (defined name)``."""
    problems: list[tuple[str | None, str]] = field(default_factory=list)
    """Problems found while reading the cells (a unit typed into a number cell...)."""


_INDEX = re.compile(r"\[\d+\]$|\.[^.\[\]]+$")


def _place(where: str | None, locations: dict[str, str]) -> str | None:
    """The cell of a field path, or of its closest enclosing field that has one."""
    if not where:
        return where
    probe = where
    while probe:
        if probe in locations:
            rest = where[len(probe) :].lstrip(".")
            return locations[probe] + (f" [{rest}]" if rest else "")
        shorter = _INDEX.sub("", probe)
        if shorter == probe:
            break
        probe = shorter
    return where


def relocated(err: ScenarioError, path: Path, locations: dict[str, str]) -> ScenarioError:
    """``err`` with each problem's field path replaced by its cell."""
    return ScenarioError(path, [(_place(w, locations), m) for w, m in err.problems])


def parse_described(described: Described, path: str | Path) -> Scenario:
    """Validate what a reader found; every problem names its cell."""
    path = Path(path)
    if described.problems:
        raise ScenarioError(path, described.problems)
    try:
        scenario = parse_scenario(described.mapping, path=path, base_dir=path.parent)
    except ScenarioError as err:
        raise relocated(err, path, described.locations) from None
    except CycleError as err:
        raise ScenarioError(path, [(err.where, err.message)]) from None
    if not scenario.study_errors:
        return scenario
    # a study that fails validation does not stop the scenario: its failure names its cell
    failures = [
        dataclasses.replace(
            f,
            field=_place(
                f"studies[{f.index}]" + (f".{f.field}" if f.field else ""), described.locations
            ),  # fmt: skip
        )
        for f in scenario.study_errors
    ]
    s = scenario
    return Scenario(
        s.spec, list(s.cycles), s.path, s.text, s.base_dir, s.studies, failures, s.inheritance
    )


def number_problem(value, unit: str) -> str | None:
    """Why a cell's value is not a number in ``unit`` (None: it is one)."""
    if isinstance(value, bool):
        return f"{'TRUE' if value else 'FALSE'} is not a number; give {unit} as a number"
    if isinstance(value, int | float):
        if not math.isfinite(float(value)):
            return f"{value!r} is not a finite number"
        return None
    if isinstance(value, str) and value.startswith("#"):
        return f"holds the error {value}; give {unit} as a number"
    text = str(value)
    shown = text if len(text) <= 40 else text[:37] + "..."
    return f"{shown!r} is not a number; give {unit} as a number"


SWITCHES = frozenset({"stop_start"})
"""Number fields the schema also takes as ``true``/``false``: a TRUE or FALSE cell is 1 or 0."""


def switch_value(name: str | None, value):
    """A TRUE/FALSE cell of a switch as the schema's 1.0/0.0; any other value as it is."""
    return float(value) if name in SWITCHES and isinstance(value, bool) else value


def unit_words(unit: str) -> str:
    """A unit as a message says it: ``kg``, or ``a plain number`` for ``-``."""
    return "a plain number (no unit)" if unit in ("", "-") else unit
