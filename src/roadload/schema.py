"""The scenario schema: pydantic models of what a scenario file may say.

Types, ranges (:data:`LIMITS`) and unknown keys are checked here; the classes
of the rolling-resistance and rotating-mass models are built from the model
registry (:mod:`roadload.models`). Reading a file, ``inherits:`` and loading
cycles are :mod:`roadload.scenario`'s; :func:`pydantic_problems` turns
pydantic's errors into (field path, message) pairs for both.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    create_model,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from . import models
from .cycles import MAX_SAMPLES_CEILING, canonical_name
from .fuels import BUILTIN_FUELS, builtin_fuel
from .limits import FIELD_LIMITS, Limit
from .units import KM_PER_MILE, N_PER_LBF, mass_kg_from_lb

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


def _switch(value: Any) -> Any:
    """A boolean switch as the number it stands for (true: 1, false: 0)."""
    return float(value) if isinstance(value, bool) else value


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


_MODEL_LIMITS: dict[str, Limit] = {
    m.field_path(p.name): p.limit
    for m in (*models.of_aspect("rolling_resistance"), *models.of_aspect("rotating_masses"))
    for p in m.parameters
}

LIMITS: dict[str, Limit] = {}
for _path, _limit in FIELD_LIMITS.items():
    LIMITS[_path] = _limit
    if _path == "fuel.gcv_mj_kg":  # the models' parameters after the fuel's
        LIMITS.update(_MODEL_LIMITS)
# the mild hybrid's limits (issue 12): the recovery models' parameters
LIMITS.update(
    (m.field_path(p.name), p.limit) for m in models.of_aspect("recovery") for p in m.parameters
)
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


def _model_class(model: models.Model) -> type[BaseModel]:
    """The pydantic class of one registered model: ``model:`` and its parameters."""
    tag = Literal[model.name]  # type: ignore[valid-type]
    fields: dict[str, Any] = {"model": (tag, model.name) if model.default else (tag, ...)}
    for p in model.parameters:
        bounded = Annotated[float, p.limit.field()]
        fields[p.name] = (bounded, ... if p.default is None else p.default)
    name = "".join(w.capitalize() for w in model.name.split("_")) + "".join(
        w.capitalize() for w in model.aspect.split("_")
    )
    validators = {}
    if model.check is not None:

        def _together(self, check=model.check):
            problem = check(self.model_dump())
            if problem:
                raise ValueError(problem)
            return self

        validators["_check_together"] = model_validator(mode="after")(_together)
    cls = create_model(
        name, __base__=_Strict, __module__=__name__, __validators__=validators, **fields
    )
    cls.__doc__ = model.summary
    cls.__qualname__ = name
    globals()[name] = cls  # found by name, so that a vehicle pickles (a cluster's results)
    return cls


MODEL_CLASSES: dict[tuple[str, str], type[BaseModel]] = {
    m.key: _model_class(m)
    for m in models.MODELS
    if m.aspect in ("rolling_resistance", "rotating_masses")
}
"""The schema class of each model a vehicle chooses by ``model:``, by (aspect, name)."""


def model_union(aspect: str) -> Any:
    """The discriminated union of an aspect's models (what a vehicle's key accepts)."""
    members = tuple(MODEL_CLASSES[m.key] for m in models.of_aspect(aspect))
    return Annotated[Union[members], Field(discriminator="model")]  # noqa: UP007


def default_of(aspect: str) -> BaseModel:
    """The model a vehicle gets when it leaves ``aspect`` out."""
    return MODEL_CLASSES[models.default_model(aspect).key]()


RollingResistance = model_union("rolling_resistance")
RotatingMasses = model_union("rotating_masses")


def _battery_class() -> type[BaseModel]:
    """``battery:``, the battery model's parameters under it (issue 12)."""
    model = models.get("recovery", "battery")
    fields: dict[str, Any] = {
        p.name: (Annotated[float, p.limit.field()], ... if p.default is None else p.default)
        for p in model.parameters
        if model.field_path(p.name).startswith(model.field_prefix)
    }
    cls = create_model("Battery", __base__=_Strict, __module__=__name__, **fields)
    cls.__doc__ = "A mild hybrid's battery: " + model.summary
    return cls


Battery = _battery_class()

# -- fuel, constants, vehicles ---------------------------------------------


class FuelSpec(_Strict):
    name: str = "custom"
    density_kg_m3: _bounded("fuel.density_kg_m3")
    gcv_mj_kg: _bounded("fuel.gcv_mj_kg")
    source: str = "given in the scenario"
    co2_kg_per_l: _bounded("fuel.co2_kg_per_l") | None = None
    """Tank-to-wheel CO2 [kg/L]; None: not given (the CO2 figures are then 0)."""
    co2_source: str = ""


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
    mass_lb: Positive | None = Field(default=None, exclude=True)
    """The test weight as entered in lb (the EPA test car lists' ETW), or None; read as
    ``mass_kg`` (and left out of a dump, which gives ``mass_kg``)."""
    drag_coefficient: _bounded("drag_coefficient") | None = None
    frontal_area_m2: _bounded("frontal_area_m2") | None = None
    road_load: RoadLoad | None = None
    rolling_resistance: RollingResistance = default_of("rolling_resistance")
    rotating_masses: RotatingMasses = default_of("rotating_masses")
    engine_efficiency: _bounded("engine_efficiency")
    driveline_efficiency: _bounded("driveline_efficiency")
    recovery_efficiency: _bounded("recovery_efficiency")
    fuel: FuelSpec
    idle_fuel_l_h: _bounded("idle_fuel_l_h") = 0.0
    """Fuel the engine burns idling [L/h], over the intervals the vehicle stands still."""
    stop_start: Annotated[_bounded("stop_start"), BeforeValidator(_switch)] = 0.0
    """true (1): the engine stops whenever the vehicle stands still, no idle fuel; false
    (0), the default: it idles; a number between: the share of the standstill time it is
    off (a real system stays on when cold, or for the air conditioning)."""
    auxiliary_power_kw: _bounded("auxiliary_power_kw") = 0.0
    """A constant load the engine supplies over the whole cycle [kW]."""
    payload_kg: _bounded("payload_kg") | None = None
    """The payload [kg] within ``mass_kg``, for the energy per payload tonne."""
    # the mild hybrid's limits (issue 12); none given: the paper's unlimited recovery
    recovery_power_kw: _bounded("recovery_power_kw") | None = None
    battery: Battery | None = None  # type: ignore[valid-type]

    @model_validator(mode="before")
    @classmethod
    def _mass_in_lb(cls, data: Any):
        if not isinstance(data, dict) or "mass_lb" not in data:
            return data
        if "mass_kg" in data:
            raise ValueError("give mass_kg or mass_lb (the test weight in lb), not both")
        lb = data["mass_lb"]
        if not isinstance(lb, int | float) or isinstance(lb, bool) or not lb > 0:
            return data  # the field's own check says what is wrong
        kg, limit = mass_kg_from_lb(float(lb)), LIMITS["mass_kg"]
        if not limit.low <= kg <= limit.high:
            raise ValueError(
                f"mass_lb: {lb:g} lb is {kg:g} kg, outside mass_kg's range "
                f"{limit.low:g} to {limit.high:g} kg"
            )
        return {**data, "mass_kg": kg}

    @field_validator("fuel", mode="before")
    @classmethod
    def _builtin_fuel(cls, value):
        if isinstance(value, str):
            found = builtin_fuel(value)
            if found is None:
                raise PydanticCustomError(
                    "unknown_fuel",
                    "unknown fuel {value}; built-in fuels are {known}, or give a mapping "
                    "with density_kg_m3 and gcv_mj_kg",
                    {"value": repr(value), "known": ", ".join(BUILTIN_FUELS)},
                )
            fuel, choice = found
            return FuelSpec(
                name=fuel.name,
                density_kg_m3=fuel.density_kg_m3,
                gcv_mj_kg=fuel.gcv_mj_kg,
                source=f"{choice}; {fuel.source}" if choice else fuel.source,
                co2_kg_per_l=fuel.co2_kg_per_l,
                co2_source=fuel.co2_source,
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
        if self.battery is not None and self.recovery_power_kw is None:
            raise ValueError(
                "a battery needs recovery_power_kw, the power of the machine that charges it"
            )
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
    max_samples: Annotated[int, Field(ge=2, le=MAX_SAMPLES_CEILING, strict=True)] | None = None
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
    """Values to compare a vehicle on a cycle with.

    ``fuel_l_100km`` and ``hybrid_fuel_l_100km`` come from another model or a
    test (the paper's forward-facing model): Eq. (18) compares with them. The
    ``published_*`` values are what the source printed for this same method (and
    the Eq. 18 differences it printed), so a report shows the source's value
    beside this tool's.
    """

    vehicle: Id
    cycle: Id
    fuel_l_100km: _bounded("references.fuel_l_100km") | None = None
    hybrid_fuel_l_100km: _bounded("references.hybrid_fuel_l_100km") | None = None
    source: str = ""
    published_fuel_l_100km: _bounded("references.published_fuel_l_100km") | None = None
    published_hybrid_fuel_l_100km: _bounded("references.published_hybrid_fuel_l_100km") | None = (
        None
    )
    published_diff_pct: _bounded("references.published_diff_pct") | None = None
    published_hybrid_diff_pct: _bounded("references.published_hybrid_diff_pct") | None = None
    published_source: str = ""
    """Where the source printed its values for this method ("the paper, Section 5")."""

    @model_validator(mode="after")
    def _some_value(self):
        values = (
            self.fuel_l_100km,
            self.hybrid_fuel_l_100km,
            self.published_fuel_l_100km,
            self.published_hybrid_fuel_l_100km,
        )
        if all(v is None for v in values):
            raise ValueError(
                "give fuel_l_100km, hybrid_fuel_l_100km, published_fuel_l_100km or "
                "published_hybrid_fuel_l_100km"
            )
        if self.published_diff_pct is not None and self.fuel_l_100km is None:
            raise ValueError("published_diff_pct compares with fuel_l_100km: give it too")
        if self.published_hybrid_diff_pct is not None and self.hybrid_fuel_l_100km is None:
            raise ValueError(
                "published_hybrid_diff_pct compares with hybrid_fuel_l_100km: give it too"
            )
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
        MODEL_CLASSES[("rolling_resistance", "speed_linear")](),
        MODEL_CLASSES[("rolling_resistance", "static_kinetic")](model="static_kinetic"),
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
    baseline: Id | None = None
    """The vehicle the others are compared with (default: the first listed)."""
    studies: list[Any] = []
    """Validated one by one (see :func:`parse_scenario`)."""
    combined: dict[str, Annotated[float, Field(strict=True)]] | None = None
    """A weighting of the scenario's cycles (``{ftp75: 0.55, hwfet: 0.45}``) for a combined
    consumption per vehicle (:mod:`roadload.combined`); the cycles are checked against the
    scenario's once they are loaded (:func:`combined_problems`)."""

    @field_validator("combined")
    @classmethod
    def _weights(cls, value):
        if value is None:
            return value
        if not value:
            raise ValueError("name at least one cycle with its weight")
        for cycle, weight in value.items():
            if not weight > 0:
                raise ValueError(f"the weight of {cycle} must be > 0, got {weight:g}")
        total = sum(value.values())
        if abs(total - 1.0) > COMBINED_TOLERANCE:
            terms = " + ".join(f"{w:g}" for w in value.values())
            raise ValueError(f"the weights must sum to 1, got {terms} = {total:.12g}")
        return value


COMBINED_TOLERANCE = 1e-9
"""How far the weights of ``combined:`` may sum from 1."""


def combined_problems(combined: dict[str, float] | None, names: list[str]):
    """(field, message) for each cycle of ``combined:`` the scenario does not have."""
    problems: list[tuple[str, str]] = []
    seen: dict[str, str] = {}
    for key in combined or {}:
        name = key if key in names else canonical_name(key)
        where = f"combined.{key}"
        if name is None:
            problems.append((where, f"unknown cycle {key!r}; the scenario's cycles are "
                                    + ", ".join(names)))  # fmt: skip
        elif name not in names:
            problems.append((where, f"cycle {key!r} is not in the scenario; its cycles are "
                                    + ", ".join(names)))  # fmt: skip
        elif name in seen:
            problems.append((where, f"names cycle {name!r} twice (as {seen[name]!r} too)"))
        seen.setdefault(name or key, key)
    return problems


def loc(parts: Sequence) -> str:
    """A field path as messages print it: ``vehicles[0].rolling_resistance.mu_s``."""
    out = ""
    for p in parts:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out


_UNION_TAGS = {
    aspect: {m.name for m in models.of_aspect(aspect)}
    for aspect in ("rolling_resistance", "rotating_masses")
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
        path = list(e["loc"])
        clean = []
        for k, part in enumerate(path):
            prev = path[k - 1] if k else None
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
        problems.append((loc(clean) or None, msg))
    # a union over str/CycleSpec reports each alternative: keep one per place
    return list(dict.fromkeys(problems))
