"""Scenario files: YAML -> validated, resolved :class:`Scenario`.

Reading goes in three steps, each of which reports problems with the file
name, the path of the field, the bad value and what is allowed:

1. YAML is parsed with a safe loader that refuses duplicate keys
   (:mod:`roadload.yamlio`);
2. ``inherits:`` between vehicles is resolved on the raw mappings (a child
   takes every top-level field of its parent, then its own; nested mappings
   such as ``rolling_resistance`` are replaced whole, not merged);
3. pydantic models check types, ranges and unknown keys; cycles are loaded
   (built-in names or files relative to the scenario file).
"""

from __future__ import annotations

import dataclasses
import datetime
import difflib
import functools
import itertools
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    TypeAdapter,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from . import cycles as cyc
from . import equations as eq
from .errors import InputFileError, ScenarioError, UnknownResultError
from .fuels import BUILTIN_FUELS
from .inputs import is_inside, read_text
from .output import safe_name
from .plausibility import scenario_warnings
from .problems import InputWarning, StudyFailure
from .units import KM_PER_MILE, N_PER_LBF, SPEED_UNITS_TO_KMH
from .yamlio import MAX_YAML_BYTES, load_yaml_file, load_yaml_text

# strict: a YAML `true` or "1200" is not a number here (ints are accepted)
Positive = Annotated[float, Field(gt=0, strict=True)]
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")
"""First characters that make a spreadsheet read a CSV cell as a formula (CSV injection):
an id, which the CSV tables carry, must not start with one."""


def formula_start_problem(text: str) -> str | None:
    """Why ``text`` cannot be an id (it starts like a spreadsheet formula), or None."""
    if text.startswith(FORMULA_STARTS):
        return (
            f"{text!r} starts with {text[0]!r}, which a spreadsheet opening the CSV tables would "
            "run as a formula; start the id with a letter or a digit"
        )
    return None


def _not_formula(text: str) -> str:
    problem = formula_start_problem(text)
    if problem:
        raise PydanticCustomError("formula_start", problem)
    return text


Id = Annotated[str, Field(min_length=1, max_length=80), AfterValidator(_not_formula)]


class _Strict(BaseModel):
    """Refuses unknown keys with a did-you-mean, forbids coercion surprises."""

    # allow_inf_nan: a YAML .inf or .nan is never a valid input of the method
    model_config = ConfigDict(extra="forbid", frozen=True, strict=False, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _unknown_keys(cls, data: Any):
        if isinstance(data, dict):
            allowed = [f.alias or name for name, f in cls.model_fields.items()]
            for key in data:
                if key not in allowed:
                    close = difflib.get_close_matches(str(key), allowed, n=1, cutoff=0.6)
                    hint = f"did you mean '{close[0]}'? " if close else ""
                    raise PydanticCustomError(
                        "unknown_key",
                        "unknown key {key}: {hint}allowed keys are {allowed}",
                        {"key": repr(key), "hint": hint, "allowed": ", ".join(allowed)},
                    )
        return data


# -- the range of every numeric input -----------------------------------------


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


_GAMMA_POLE_KMH = eq.GAMMA_SPEED_B_KMH / eq.GAMMA_SPEED_A  # Eq. (8) diverges at 5.118 km/h

_DIVISOR_EFFICIENCY = Limit(
    0.01, 1, "-", "a fraction; below 1 % Eq. (15)'s divisor nears 0 (a percentage typed?)"
)

LIMITS: dict[str, Limit] = {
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
    "rolling_resistance.f_r": Limit(
        0, 1, "-", "f_r of 1 or more is dragging, not rolling", high_inclusive=False
    ),
    "rolling_resistance.mu_s": Limit(
        0, 1, "-", "as f_r: 1 or more is dragging, not rolling", high_inclusive=False
    ),
    "rolling_resistance.mu_k": Limit(
        0, 0.01, "s/m", "0.01 s/m adds 0.28 to f_r at 100 km/h (the paper: 8.8e-5)"
    ),
    "rotating_masses.reference_speed_kmh": Limit(
        _GAMMA_POLE_KMH,
        250,
        "km/h",
        "Eq. (8) diverges at 5.22/1.02 km/h and falls below 1 (no rotating mass) at 261 km/h",
        low_inclusive=False,
    ),
    "rotating_masses.overall_ratio": Limit(
        0, 100, "-", "Table 2 reaches 72; Eq. (7) gives gamma 26 at 100", low_inclusive=False
    ),
    "rotating_masses.gamma": Limit(1, 30, "-", "at least 1 (Eq. 1); Eq. (7) at ratio 100 is 26"),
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
    "compare.wheel_radius_m": Limit(
        0.05, 5, "m", "Eq. (21) divides by it; a mining truck's wheel is about 2 m"
    ),
}
"""Every numeric input's range, by field path (a vehicle's fields without the
``vehicles[i].`` prefix). The schema's types below are built from this table;
the workbook's data validation and the documentation read it too."""


def field_limits() -> dict[str, tuple[float, float, str]]:
    """``{field path: (low, high, unit)}`` of every bounded numeric input.

    Whether a bound is itself allowed, and the reason for it, are in :data:`LIMITS`.
    """
    return {path: (lim.low, lim.high, lim.unit) for path, lim in LIMITS.items()}


def _bounded(path: str) -> Any:
    return Annotated[float, LIMITS[path].field()]


# -- rolling resistance -----------------------------------------------------


class SpeedLinearRolling(_Strict):
    """Eq. (3): f_r = 0.01 (1 + V/160)."""

    model: Literal["speed_linear"] = "speed_linear"


class StaticKineticRolling(_Strict):
    """Eq. (4): f_r = mu_s + mu_k V/3.6."""

    model: Literal["static_kinetic"]
    mu_s: _bounded("rolling_resistance.mu_s") = eq.MU_S_DEFAULT
    mu_k: _bounded("rolling_resistance.mu_k") = eq.MU_K_DEFAULT


class ConstantRolling(_Strict):
    """A constant f_r."""

    model: Literal["constant"]
    f_r: _bounded("rolling_resistance.f_r")


RollingResistance = Annotated[
    SpeedLinearRolling | StaticKineticRolling | ConstantRolling, Field(discriminator="model")
]

# -- rotating masses --------------------------------------------------------


class SpeedBasedGamma(_Strict):
    """Eq. (8) with the reference speed of Eq. (22)."""

    model: Literal["speed_based"] = "speed_based"
    reference_speed_kmh: _bounded("rotating_masses.reference_speed_kmh") = (
        eq.REFERENCE_SPEED_KMH_DEFAULT
    )


class GearRatioGamma(_Strict):
    """Eq. (7) from the overall ratio xi_0 * xi_gb."""

    model: Literal["gear_ratio"]
    overall_ratio: _bounded("rotating_masses.overall_ratio")


class ConstantGamma(_Strict):
    """A constant gamma."""

    model: Literal["constant"]
    gamma: _bounded("rotating_masses.gamma")


RotatingMasses = Annotated[
    SpeedBasedGamma | GearRatioGamma | ConstantGamma, Field(discriminator="model")
]

# -- fuel, constants, vehicles ---------------------------------------------


class FuelSpec(_Strict):
    name: str = "custom"
    density_kg_m3: _bounded("fuel.density_kg_m3")
    gcv_mj_kg: _bounded("fuel.gcv_mj_kg")
    source: str = "given in the scenario"


class Constants(_Strict):
    g_m_s2: _bounded("constants.g_m_s2") = 9.81
    air_density_kg_m3: _bounded("constants.air_density_kg_m3") = 1.225


class RoadLoad(_Strict):
    """Coast-down road-load coefficients: F = f0 + f1 V + f2 V^2 (replaces Eq. 2-5).

    SI (N, N/(km/h), N/(km/h)^2) or the US target coefficients (lbf, lbf/mph,
    lbf/mph^2), converted to SI on reading.
    """

    f0_n: _bounded("road_load.f0_n") | None = None
    f1_n_per_kmh: _bounded("road_load.f1_n_per_kmh") | None = None
    f2_n_per_kmh2: _bounded("road_load.f2_n_per_kmh2") | None = None
    f0_lbf: _bounded("road_load.f0_lbf") | None = None
    f1_lbf_per_mph: _bounded("road_load.f1_lbf_per_mph") | None = None
    f2_lbf_per_mph2: _bounded("road_load.f2_lbf_per_mph2") | None = None

    @model_validator(mode="after")
    def _one_complete_set(self):
        si = [self.f0_n, self.f1_n_per_kmh, self.f2_n_per_kmh2]
        us = [self.f0_lbf, self.f1_lbf_per_mph, self.f2_lbf_per_mph2]
        if any(x is not None for x in si) and any(x is not None for x in us):
            raise ValueError(
                "give the SI coefficients (f0_n, f1_n_per_kmh, f2_n_per_kmh2) or "
                "the US ones (f0_lbf, f1_lbf_per_mph, f2_lbf_per_mph2), not both"
            )
        if any(x is not None for x in us):
            if any(x is None for x in us):
                raise ValueError("needs all of f0_lbf, f1_lbf_per_mph, f2_lbf_per_mph2")
            n, mi = N_PER_LBF, KM_PER_MILE
            object.__setattr__(self, "f0_n", self.f0_lbf * n)
            object.__setattr__(self, "f1_n_per_kmh", self.f1_lbf_per_mph * n / mi)
            object.__setattr__(self, "f2_n_per_kmh2", self.f2_lbf_per_mph2 * n / mi**2)
        elif any(x is None for x in si):
            raise ValueError(
                "needs all of f0_n, f1_n_per_kmh, f2_n_per_kmh2 "
                "(or f0_lbf, f1_lbf_per_mph, f2_lbf_per_mph2)"
            )
        return self


ROAD_LOAD_REPLACES = ("drag_coefficient", "frontal_area_m2", "rolling_resistance")
"""Fields a road-load description replaces (giving both is an error)."""


class Vehicle(_Strict):
    id: Id
    name: str = ""
    mass_kg: _bounded("mass_kg")
    drag_coefficient: _bounded("drag_coefficient") | None = None
    frontal_area_m2: _bounded("frontal_area_m2") | None = None
    road_load: RoadLoad | None = None
    rolling_resistance: RollingResistance = SpeedLinearRolling()
    rotating_masses: RotatingMasses = SpeedBasedGamma()
    engine_efficiency: _bounded("engine_efficiency")
    driveline_efficiency: _bounded("driveline_efficiency")
    recovery_efficiency: _bounded("recovery_efficiency")
    fuel: FuelSpec

    @field_validator("fuel", mode="before")
    @classmethod
    def _builtin_fuel(cls, value):
        if isinstance(value, str):
            fuel = BUILTIN_FUELS.get(value) or {k.lower(): f for k, f in BUILTIN_FUELS.items()}.get(
                value.lower()
            )
            if fuel is None:
                raise PydanticCustomError(
                    "unknown_fuel",
                    "unknown fuel {value}; built-in fuels are {known}, or give a mapping "
                    "with density_kg_m3 and gcv_mj_kg",
                    {"value": repr(value), "known": ", ".join(BUILTIN_FUELS)},
                )
            return FuelSpec(
                name=fuel.name,
                density_kg_m3=fuel.density_kg_m3,
                gcv_mj_kg=fuel.gcv_mj_kg,
                source=fuel.source,
            )
        return value

    @model_validator(mode="after")
    def _default_name(self):
        if not self.name:
            object.__setattr__(self, "name", self.id)
        if self.road_load is not None:
            clash = [f for f in ROAD_LOAD_REPLACES if f in self.model_fields_set]
            if clash:
                raise ValueError(
                    "road_load replaces "
                    + ", ".join(ROAD_LOAD_REPLACES)
                    + "; this vehicle also gives "
                    + ", ".join(clash)
                )
        else:
            missing = [
                f for f in ("drag_coefficient", "frontal_area_m2") if getattr(self, f) is None
            ]
            if missing:
                raise ValueError("needs " + " and ".join(missing) + " (or road_load coefficients)")
        return self


Number = Annotated[float, Field(strict=True)]


class PhaseSpec(_Strict):
    name: Id
    start_s: Number
    end_s: Number


class CycleSpec(_Strict):
    """A cycle given as a mapping: a file, inline breakpoints, or a built-in name."""

    name: Id | None = None
    file: str | None = None
    sheet: str | None = None
    breakpoints: bool | list[tuple[float, float]] = False
    speed_unit: Literal["kmh", "m_s", "mph"] = "kmh"
    step_s: Positive = 1.0
    phases: list[PhaseSpec] = []
    title: str = ""
    ignore_columns: list[Annotated[str, Field(min_length=1)]] = []
    """Columns of the file left out on purpose (any other unknown column is refused)."""
    max_samples: Annotated[int, Field(ge=2, le=cyc.MAX_SAMPLES_CEILING, strict=True)] | None = None
    """Most samples of this cycle; None: :data:`roadload.cycles.DEFAULT_MAX_SAMPLES`."""

    @model_validator(mode="after")
    def _one_source(self):
        inline = isinstance(self.breakpoints, list)
        if inline and self.file:
            raise ValueError("give either 'file' or a list of 'breakpoints', not both")
        if not inline and not self.file:
            raise ValueError("needs 'file' (a CSV or .xlsx path) or 'breakpoints' [[t_s, v], ...]")
        if inline and not self.name:
            raise ValueError("a cycle given by inline breakpoints needs a 'name'")
        if self.ignore_columns and not self.file:
            raise ValueError("'ignore_columns' applies to a cycle file only")
        if len(set(self.ignore_columns)) != len(self.ignore_columns):
            raise ValueError("'ignore_columns' names a column twice")
        if self.sheet and not str(self.file or "").lower().endswith(".xlsx"):
            raise ValueError("'sheet' applies to an .xlsx file only")
        if "speed_unit" in self.model_fields_set and not inline:
            raise ValueError(
                "'speed_unit' applies to inline breakpoints only; a file names its unit in "
                "its speed column (speed_kmh, speed_m_s or speed_mph)"
            )
        if "step_s" in self.model_fields_set and self.breakpoints is False:
            raise ValueError("'step_s' applies to breakpoints only (a trace keeps its own times)")
        return self


class Reference(_Strict):
    vehicle: Id
    cycle: Id
    fuel_l_100km: _bounded("references.fuel_l_100km") | None = None
    hybrid_fuel_l_100km: _bounded("references.hybrid_fuel_l_100km") | None = None
    source: str = ""

    @model_validator(mode="after")
    def _some_value(self):
        if self.fuel_l_100km is None and self.hybrid_fuel_l_100km is None:
            raise ValueError("give fuel_l_100km, hybrid_fuel_l_100km or both")
        return self


# -- studies (validated one by one: a bad study does not stop the scenario) ---


class RangeSpec(_Strict):
    """Values from ``from`` to ``to`` (inclusive when a step lands on it) by ``step``."""

    from_: Annotated[float, Field(alias="from", strict=True)]
    to: Annotated[float, Field(strict=True)]
    step: Positive

    @model_validator(mode="after")
    def _not_empty(self):
        if self.to < self.from_:
            raise ValueError(f"empty range: 'to' ({self.to:g}) is below 'from' ({self.from_:g})")
        if (self.to - self.from_) / self.step > 1_000_000:
            raise ValueError("more than 1,000,000 values; use a larger step")
        return self

    def values(self) -> list[float]:
        n = int(np.floor((self.to - self.from_) / self.step + 1e-9))
        return [self.from_ + k * self.step for k in range(n + 1)]


class _Study(_Strict):
    id: Id
    title: str = ""


class SweepStudy(_Study):
    """Vary one numeric field of the vehicles over values; one row per value and cycle."""

    kind: Literal["sweep"]
    field: str
    values: Annotated[list[Annotated[float, Field(strict=True)]], Field(min_length=1)] | RangeSpec
    vehicles: Annotated[list[Id], Field(min_length=1)] | None = None
    cycles: Annotated[list[str], Field(min_length=1)] | None = None

    def value_list(self) -> list[float]:
        return self.values.values() if isinstance(self.values, RangeSpec) else list(self.values)


class ModelsStudy(_Study):
    """The same vehicles under each rolling-resistance and each rotating-mass model."""

    kind: Literal["models"]
    vehicles: Annotated[list[Id], Field(min_length=1)] | None = None
    cycles: Annotated[list[str], Field(min_length=1)] | None = None
    rolling_resistance: Annotated[list[RollingResistance], Field(min_length=1)] = [
        SpeedLinearRolling(),
        StaticKineticRolling(model="static_kinetic"),
    ]
    rotating_masses: Annotated[list[RotatingMasses], Field(min_length=1)] | None = None
    """None: each vehicle's own model."""


class TargetFigure(_Strict):
    vehicle: Id
    figure: str = "fuel_l_100km"


class SolveStudy(_Study):
    """The value of one field at which a summary figure equals a target (Section 6)."""

    kind: Literal["solve"]
    vehicle: Id
    field: str
    cycle: str
    figure: str = "hybrid_fuel_l_100km"
    target: Annotated[float, Field(strict=True)] | TargetFigure
    bounds: tuple[Number, Number]
    step: Positive | None = None
    """Step of the sweep written beside the solution; default: 12 steps over the bounds."""
    published_value: Annotated[float, Field(strict=True)] | None = None
    published_source: str = ""

    @model_validator(mode="after")
    def _bounds(self):
        if not self.bounds[1] > self.bounds[0]:
            raise ValueError(f"bounds must be [low, high] with low < high, got {list(self.bounds)}")
        return self


class CompareStudy(_Study):
    """Compare the engine's signals with a reference time series (Figures 10, 15-18)."""

    kind: Literal["compare"]
    vehicle: Id
    cycle: str
    file: str
    wheel_radius_m: _bounded("compare.wheel_radius_m") | None = None
    """r_r of Eq. (21), needed when the file gives transmission_torque_nm."""
    smoothing_samples: Annotated[int, Field(ge=1, strict=True)] | None = None
    source: str = ""


Study = Annotated[SweepStudy | ModelsStudy | SolveStudy | CompareStudy, Field(discriminator="kind")]
STUDY_KINDS = ("sweep", "models", "solve", "compare")


class ScenarioFile(_Strict):
    """The scenario file as written (vehicles already resolved for ``inherits``)."""

    scenario: Id
    title: str = ""
    description: str = ""
    cycles: Annotated[list[str | CycleSpec], Field(min_length=1)]
    constants: Constants = Constants()
    vehicles: Annotated[list[Vehicle], Field(min_length=1)]
    references: list[Reference] = []
    studies: list[Any] = []
    """Validated one by one (see :func:`parse_scenario`)."""


# --------------------------------------------------------------------------
# The resolved scenario
# --------------------------------------------------------------------------


class Scenario:
    """A validated scenario with its cycles loaded; what the engine runs."""

    def __init__(
        self,
        spec: ScenarioFile,
        cycles: list[cyc.Cycle],
        path: Path | None,
        text: str,
        base_dir: Path | None = None,
        studies: Sequence[tuple[int, Study]] = (),
        study_errors: Sequence[StudyFailure] = (),
    ):
        self.spec = spec
        self.id = spec.scenario
        self.title = spec.title or spec.scenario
        self.vehicles: list[Vehicle] = list(spec.vehicles)
        self.cycles = cycles
        self.constants = spec.constants
        self.references = list(spec.references)
        self.path = path
        self.text = text
        """The scenario as YAML text (a mapping's YAML dump): the PDF attaches it."""
        self.base_dir = base_dir or (path.parent if path else Path.cwd())
        """Where relative cycle and reference files are found."""
        self.studies: tuple[tuple[int, Study], ...] = tuple(studies)
        """Valid studies with their index in the file."""
        self.study_errors: tuple[StudyFailure, ...] = tuple(study_errors)
        """The studies that failed validation (the rest still runs)."""

    @functools.cached_property
    def cycle_facts(self) -> dict[str, cyc.CycleFacts]:
        """What each cycle's trace holds (duration, distance, extremes), by name."""
        return {c.name: c.facts() for c in self.cycles}

    @functools.cached_property
    def warnings(self) -> list[InputWarning]:
        """Inputs accepted but implausible (:mod:`roadload.plausibility`), found once."""
        return scenario_warnings(self, self.cycle_facts)

    @property
    def input_files(self) -> list[Path]:
        """The scenario file, every user cycle file and every reference series it reads."""
        files = [self.path] if self.path else []
        for c in self.cycles:
            if not c.builtin:
                files.extend(c.input_files)
        base = self.base_dir
        for _, study in self.studies:
            if study.kind == "compare" and (base / study.file).is_file():
                files.append(base / study.file)
        return list(dict.fromkeys(files))

    def vehicle(self, vehicle_id: str) -> Vehicle:
        """A vehicle by id; :class:`~roadload.errors.UnknownResultError` (a KeyError) if none."""
        for v in self.vehicles:
            if v.id == vehicle_id:
                return v
        raise UnknownResultError(
            f"no vehicle {vehicle_id!r} in scenario {self.id!r}; vehicles: "
            + ", ".join(v.id for v in self.vehicles)
        )

    def reference(self, vehicle_id: str, cycle_name: str) -> Reference | None:
        for r in self.references:
            if r.vehicle == vehicle_id and _cycle_key(r.cycle) == cycle_name:
                return r
        return None

    def __repr__(self):
        return f"Scenario({self.id!r}, vehicles={len(self.vehicles)}, cycles={len(self.cycles)})"


def _cycle_key(name: str) -> str:
    return cyc.canonical_name(name) or name


# --------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------


def _loc(parts: Sequence) -> str:
    out = ""
    for p in parts:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out


_UNION_TAGS = {
    "rolling_resistance": {"speed_linear", "static_kinetic", "constant"},
    "rotating_masses": {"speed_based", "gear_ratio", "constant"},
}


def pydantic_problems(err: ValidationError) -> list[tuple[str | None, str]]:
    problems = []
    errors = err.errors()
    # A list item may be a string or a mapping (cycles): when it is a mapping, the
    # "not a string" alternative is noise next to the mapping's own problems.
    errors = [
        e
        for e in errors
        if not (
            e["type"] in ("string_type", "list_type", "float_type") and isinstance(e["input"], dict)
        )
    ] or errors
    for e in errors:
        loc = list(e["loc"])
        clean = []
        for k, part in enumerate(loc):
            prev = loc[k - 1] if k else None
            if isinstance(prev, str) and part in _UNION_TAGS.get(prev, ()):
                continue  # pydantic puts the union member's tag in the path
            if isinstance(part, str) and (
                part in ("str", "float", "int", "CycleSpec", "RangeSpec", "TargetFigure")
                or "[" in part
            ):
                continue  # the member of a union pydantic tried
            clean.append(part)
        msg = e["msg"]
        if e["type"] == "unknown_key":
            clean.append(e["ctx"]["key"].strip("'\""))
            msg = msg.replace(f"unknown key {e['ctx']['key']}: ", "unknown key: ")
        elif e["type"] == "union_tag_invalid":
            msg = f"unknown model {e['input'].get('model')!r}; allowed: {e['ctx']['expected_tags']}"
        elif e["type"] == "union_tag_not_found":
            tags = sorted(_UNION_TAGS.get(str(clean[-1]), []))
            msg = f"needs a 'model' key, one of {', '.join(tags)}"
        elif e["type"] not in ("unknown_fuel", "missing", "value_error", "formula_start"):
            msg = f"{msg[0].lower()}{msg[1:]} (got {e['input']!r})"
        elif e["type"] == "value_error":
            msg = msg.removeprefix("Value error, ")
        elif e["type"] == "missing":
            msg = "required field is missing"
        problems.append((_loc(clean) or None, msg))
    # a union over str/CycleSpec reports each alternative: keep one per place
    return list(dict.fromkeys(problems))


def _resolve_inheritance(raw_vehicles: list, path: Path | None) -> list:
    problems: list[tuple[str, str]] = []
    by_id: dict[str, tuple[int, dict]] = {}
    for i, v in enumerate(raw_vehicles):
        if not isinstance(v, dict):
            problems.append((f"vehicles[{i}]", f"must be a mapping, got {v!r}"))
            continue
        vid = v.get("id")
        if isinstance(vid, str):
            if vid in by_id:
                problems.append((f"vehicles[{i}].id", f"duplicate vehicle id {vid!r}"))
            by_id[vid] = (i, v)
    if problems:
        raise ScenarioError(path, problems)

    resolved: dict[int, dict] = {}

    def resolve(i: int, v: dict, chain: tuple[str, ...]) -> dict:
        if i in resolved:
            return resolved[i]
        parent_id = v.get("inherits")
        if parent_id is None:
            out = dict(v)
        else:
            if not isinstance(parent_id, str) or parent_id not in by_id:
                known = ", ".join(k for k in by_id if k != v.get("id")) or "none"
                raise ScenarioError(
                    path,
                    [
                        (
                            f"vehicles[{i}].inherits",
                            f"unknown vehicle {parent_id!r}; vehicles in this file: {known}",
                        )
                    ],
                )
            if parent_id in chain:
                raise ScenarioError(
                    path,
                    [
                        (
                            f"vehicles[{i}].inherits",
                            "inheritance loops: " + " -> ".join((*chain, parent_id)),
                        )
                    ],
                )
            pi, pv = by_id[parent_id]
            parent = resolve(pi, pv, (*chain, parent_id))
            # a road-load description and C_D/A_f/f_r replace each other whole
            if "road_load" in v:
                drop = {"id", "name", *ROAD_LOAD_REPLACES}
            elif any(k in v for k in ROAD_LOAD_REPLACES):
                drop = {"id", "name", "road_load"}
            else:
                drop = {"id", "name"}
            out = {
                **{k: val for k, val in parent.items() if k not in drop},
                **{k: val for k, val in v.items() if k != "inherits"},
            }
        resolved[i] = out
        return out

    return [resolve(i, v, (str(v.get("id")),)) for i, v in enumerate(raw_vehicles)]


CYCLE_FILE_SUFFIXES = (".csv", ".xlsx", ".xlsm", ".xls")
"""Names a cycle entry reads as a file (the reader refuses .xlsm and .xls with a hint)."""


def _load_cycle(entry, index: int, base: Path, path: Path | None) -> cyc.Cycle:
    where = f"cycles[{index}]"
    try:
        if isinstance(entry, str):
            if cyc.canonical_name(entry):
                return cyc.load_builtin(entry)
            candidate = (base / entry) if not Path(entry).is_absolute() else Path(entry)
            if candidate.suffix.lower() in CYCLE_FILE_SUFFIXES:
                # the reader says if it is missing
                return cyc.read_cycle_file(candidate, show_content=is_inside(candidate, base))
            close = difflib.get_close_matches(
                entry.lower(), cyc.builtin_names() + list(cyc.aliases()), n=1
            )
            hint = f"did you mean '{close[0]}'? " if close else ""
            raise ScenarioError(
                path,
                [
                    (
                        where,
                        f"unknown cycle {entry!r}: {hint}built-in cycles are "
                        f"{', '.join(cyc.builtin_names())} (aliases "
                        f"{', '.join(sorted(cyc.aliases()))}); a file needs a .csv or .xlsx "
                        "name relative to the scenario file",
                    )
                ],
            )
        phases = [cyc.Phase(p.name, p.start_s, p.end_s) for p in entry.phases]
        meta = {"title": entry.title} if entry.title else {}
        max_samples = entry.max_samples or cyc.DEFAULT_MAX_SAMPLES
        if isinstance(entry.breakpoints, list):
            ts = [b[0] for b in entry.breakpoints]
            vs = SPEED_UNITS_TO_KMH[entry.speed_unit](
                np.asarray([b[1] for b in entry.breakpoints], dtype=float)
            )
            return cyc.cycle_from_breakpoints(
                entry.name,
                ts,
                vs,
                step_s=entry.step_s,
                phases=phases,
                path=None,
                max_samples=max_samples,
                **meta,
            )
        candidate = base / entry.file
        return cyc.read_cycle_file(
            candidate,
            name=entry.name,
            phases=phases,
            sheet=entry.sheet,
            breakpoints=bool(entry.breakpoints),
            step_s=entry.step_s,
            ignore_columns=entry.ignore_columns,
            max_samples=max_samples,
            show_content=is_inside(candidate, base),
            **meta,
        )
    except ScenarioError:
        raise
    except InputFileError as exc:
        raise ScenarioError(path, [(where, str(exc))]) from None


def _source(entry, cycle: cyc.Cycle):
    """What a cycle was read from: two entries with the same source are one cycle twice."""
    if cycle.builtin or cycle.path is None:
        return ("name", cycle.name)
    sheet = entry.sheet if isinstance(entry, CycleSpec) else None
    return ("file", Path(cycle.path).resolve(), sheet)


def _path_tail(parts: tuple[str, ...], depth: int, keep_suffix: bool) -> str:
    """The last ``depth`` parts of a path, joined with '/', the file's suffix kept or not."""
    tail = list(parts[-depth:])
    if not keep_suffix:
        tail[-1] = Path(tail[-1]).stem
    return "/".join(tail)


def _tell_apart(entries: list, loaded: list[cyc.Cycle], base: Path) -> list[cyc.Cycle]:
    """Files of the same name in different folders: name each by the end of its path.

    A file cycle without a ``name:`` is named by its file's stem (``route`` for
    ``a/route.csv``). When another cycle has that name too, each such file
    cycle is named by the shortest end of its path (relative to the scenario's
    folder, or resolved when outside it), without the suffix, that tells them
    apart: ``a/route`` and ``b/route``; with the suffix when only that differs
    (``route.csv``, ``route.xlsx``). The same file listed twice stays one name
    (and is refused as listed twice).
    """
    root = base.resolve()
    out = list(loaded)
    groups: dict[str, list[int]] = {}
    for i, c in enumerate(loaded):
        groups.setdefault(c.name, []).append(i)
    for name, idx in groups.items():
        sources = {i: _source(entries[i], loaded[i]) for i in idx}
        if len(set(sources.values())) < 2:
            continue  # one cycle, or one source listed twice
        movable = [
            i
            for i in idx
            if sources[i][0] == "file"
            and not (isinstance(entries[i], CycleSpec) and entries[i].name)
        ]
        parts = {}
        for i in movable:
            full = sources[i][1]
            parts[i] = full.relative_to(root).parts if full.is_relative_to(root) else full.parts
        fixed = {output_key(loaded[i].name) for i in idx if i not in movable}
        taken = {output_key(n) for n in groups if n != name} | fixed
        deepest = max(map(len, parts.values()), default=0)
        for keep_suffix, depth in itertools.product((False, True), range(1, deepest + 1)):
            tails = {i: _path_tail(p, depth, keep_suffix) for i, p in parts.items()}
            keys = {sources[i]: output_key(t) for i, t in tails.items()}
            if len(set(keys.values())) == len(keys) and not set(keys.values()) & taken:
                for i in movable:
                    out[i] = dataclasses.replace(loaded[i], name=tails[i])
                break
    return out


def output_key(name: str) -> str:
    """Ids with the same key write the same files: ``a`` and ``a/``, ``Car`` and ``car``."""
    return safe_name(name).casefold()


def _name_collisions(what: str, ids: list[str], suffix: str) -> list[tuple[str, str]]:
    problems, first = [], {}
    for i, name in enumerate(ids):
        key = output_key(name)
        if key in first and ids[first[key]] != name:
            problems.append(
                (
                    f"{what}[{i}]{suffix}",
                    f"{name!r} and {ids[first[key]]!r} ({what}[{first[key]}]) would write the "
                    f"same files ({key!r}); make them differ in more than case or punctuation",
                )
            )
        first.setdefault(key, i)
    return problems


_MAX_DEPTH = 50


def _plain(value, where: list, problems: list) -> Any:
    """A mapping's value as YAML would give it (dicts, lists and scalars), or a problem."""
    if len(where) > _MAX_DEPTH:  # a mapping that contains itself, or nearly
        problems.append((_loc(where[:_MAX_DEPTH]), f"nested deeper than {_MAX_DEPTH} levels"))
        return None
    if isinstance(value, Mapping):
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                problems.append(
                    (
                        _loc(where) or None,
                        f"keys must be strings, got {key!r} ({type(key).__name__})",
                    )
                )
                continue
            out[key] = _plain(item, [*where, key], problems)
        return out
    if isinstance(value, list | tuple):
        return [_plain(item, [*where, i], problems) for i, item in enumerate(value)]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, str | None | datetime.date):  # a YAML timestamp is a date
        return value
    if isinstance(value, numbers.Integral):  # numpy's integers too
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    problems.append(
        (
            _loc(where) or None,
            f"{type(value).__name__} {value!r} is not a YAML value; use a mapping, a list, "
            "a string, a number, a boolean or null",
        )
    )
    return None


def parse_scenario(
    source: str | Mapping[str, Any],
    path: str | Path | None = None,
    base_dir: str | Path | None = None,
) -> Scenario:
    """Validate a scenario given as YAML text or as a mapping (as YAML would load it).

    ``path`` names the scenario in messages (and in the report); relative cycle
    and reference files resolve against ``base_dir``, by default ``path``'s folder,
    else the current directory. A mapping's :attr:`Scenario.text` is its YAML dump.
    To read a file, use :func:`load_scenario`.
    """
    path = Path(path) if path is not None else None
    if base_dir is not None:
        base = Path(base_dir)
    else:
        base = path.parent if path is not None else Path.cwd()
    if isinstance(source, Mapping):
        problems: list[tuple[str | None, str]] = []
        raw = _plain(source, [], problems)
        if problems:
            raise ScenarioError(path, problems)
        text = yaml.safe_dump(raw, sort_keys=False, allow_unicode=True)
    elif isinstance(source, str):
        text = source
        try:
            raw = load_yaml_text(text, path)
        except InputFileError as exc:
            raise ScenarioError(path, [(exc.where, exc.message)]) from None
    else:
        raise TypeError(
            f"parse_scenario takes YAML text or a mapping, not {type(source).__name__}; "
            "load_scenario reads a file"
        )
    if not isinstance(raw, dict):
        raise ScenarioError(path, [(None, "a scenario file must be a YAML mapping")])
    if isinstance(raw.get("vehicles"), list):
        raw = {**raw, "vehicles": _resolve_inheritance(raw["vehicles"], path)}
    try:
        spec = ScenarioFile.model_validate(raw)
    except ValidationError as err:
        raise ScenarioError(path, pydantic_problems(err)) from None

    loaded = [_load_cycle(entry, i, base, path) for i, entry in enumerate(spec.cycles)]
    loaded = _tell_apart(list(spec.cycles), loaded, base)
    problems = []
    names = [c.name for c in loaded]
    sources = [_source(e, c) for e, c in zip(spec.cycles, loaded, strict=True)]
    for i, n in enumerate(names):
        if n in names[:i]:
            j = names.index(n)
            if sources[j] == sources[i]:
                problems.append((f"cycles[{i}]", f"cycle {n!r} is listed twice"))
            else:
                problems.append(
                    (
                        f"cycles[{i}]",
                        f"cycle {n!r} has the name of cycles[{j}], a different cycle; "
                        "give them different names with name:",
                    )
                )
    problems += _name_collisions("vehicles", [v.id for v in spec.vehicles], ".id")
    problems += _name_collisions("cycles", names, "")
    problems += [
        (f"cycles[{i}]", f"cycle name {problem}; give the cycle a 'name:'")
        for i, n in enumerate(names)
        if (problem := formula_start_problem(n))
        and not (isinstance(spec.cycles[i], CycleSpec) and spec.cycles[i].name)
    ]
    seen_refs: dict[tuple[str, str], int] = {}
    for i, r in enumerate(spec.references):
        key = (r.vehicle, _cycle_key(r.cycle))
        if key in seen_refs:
            problems.append(
                (
                    f"references[{i}]",
                    f"a second reference for vehicle {r.vehicle!r} on {r.cycle!r} "
                    f"(the first is references[{seen_refs[key]}]); give one per vehicle and cycle",
                )
            )
        seen_refs.setdefault(key, i)
    vids = {v.id for v in spec.vehicles}
    for i, r in enumerate(spec.references):
        if r.vehicle not in vids:
            problems.append(
                (
                    f"references[{i}].vehicle",
                    f"unknown vehicle {r.vehicle!r}; vehicles: {', '.join(sorted(vids))}",
                )
            )
        if _cycle_key(r.cycle) not in names:
            problems.append(
                (
                    f"references[{i}].cycle",
                    f"cycle {r.cycle!r} is not in this scenario's cycles: {', '.join(names)}",
                )
            )
    if problems:
        raise ScenarioError(path, problems)
    studies, failures = _validate_studies(spec.studies, path)
    return Scenario(spec, loaded, path, text, base, studies, failures)


_STUDY_ADAPTER = TypeAdapter(Study)


def study_label(index: int, raw) -> str:
    sid = raw.get("id") if isinstance(raw, dict) else None
    return f"studies[{index}]" + (f" ({sid})" if isinstance(sid, str) else "")


def _validate_studies(
    raws: list, path: Path | None
) -> tuple[list[tuple[int, Study]], list[StudyFailure]]:
    """The valid studies (with their index in the file) and the failures, one by one."""
    seen: set[str] = set()
    studies: list[tuple[int, Study]] = []
    failures: list[StudyFailure] = []

    def fail(i, raw, field, message):
        get = raw.get if isinstance(raw, dict) else (lambda _k, _d=None: None)
        sid, kind = get("id"), get("kind")
        failures.append(
            StudyFailure(
                index=i,
                id=sid if isinstance(sid, str) else None,
                kind=kind if isinstance(kind, str) else None,
                title=str(get("title") or ""),
                file=path,
                field=field,
                message=message,
            )
        )

    for i, raw in enumerate(raws):
        if isinstance(raw, dict) and raw.get("kind") not in STUDY_KINDS:
            fail(
                i,
                raw,
                "kind",
                f"unknown study kind {raw.get('kind')!r}; allowed: {', '.join(STUDY_KINDS)}",
            )
            continue
        try:
            study = _STUDY_ADAPTER.validate_python(raw)
        except ValidationError as err:
            for where, msg in pydantic_problems(err):
                if where and where.split(".")[0] in STUDY_KINDS:
                    where = where.partition(".")[2]  # drop the union's tag from the path
                fail(i, raw, where or None, msg)
            continue
        if output_key(study.id) in seen:
            fail(i, raw, "id", "another study has this id, or one that writes the same files")
            continue
        seen.add(output_key(study.id))
        studies.append((i, study))
    return studies, failures


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file (see the module docstring).

    Cycle and reference files named in it resolve against its folder. For YAML
    text or a mapping built in Python, use :func:`parse_scenario`.
    """
    if isinstance(path, Mapping):
        raise TypeError("load_scenario reads a file; pass a mapping to parse_scenario")
    path = Path(path)
    try:
        text = read_text(path, MAX_YAML_BYTES)
    except InputFileError as exc:
        raise ScenarioError(path, [(exc.where, exc.message)]) from None
    except FileNotFoundError:
        raise ScenarioError(path, [(None, "file not found")]) from None
    except IsADirectoryError:
        raise ScenarioError(path, [(None, "is a folder, not a scenario file")]) from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(path, [(None, f"not UTF-8 text ({exc.reason})")]) from None
    except OSError as exc:
        raise ScenarioError(path, [(None, f"cannot be read ({exc.strerror or exc})")]) from None
    return parse_scenario(text, path)


__all__ = [
    "LIMITS",
    "Constants",
    "FuelSpec",
    "Limit",
    "Reference",
    "Scenario",
    "ScenarioFile",
    "Vehicle",
    "field_limits",
    "load_scenario",
    "load_yaml_file",
    "parse_scenario",
]
