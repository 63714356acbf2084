"""The vehicle models, defined once: one :class:`Model` record per model.

A model is a choice a vehicle makes for one *aspect* of the method: how its
rolling resistance coefficient f_r depends on speed, how its rotating masses
enter through gamma, whether its rolling and aerodynamic terms come from
Eq. (2)-(5) or from coast-down road-load coefficients, and how its mild hybrid
recovers braking work (:mod:`.recovery`: the paper's unlimited Eq. (19)-(20), a
power cap, a battery). Each record carries

- its parameters, with label, symbol, unit, range (:class:`~roadload.limits.Limit`)
  and default, from which :mod:`roadload.schema` builds the pydantic class;
- the columns of the per-interval table it computes, each as a numpy function
  of other columns and parameters (from :mod:`roadload.equations`) beside the
  spreadsheet formula that computes the same thing in the workbook;
- its equations, with their numbers and LaTeX, which the PDF prints;
- a one-line summary and a description.

Every consumer reads this module: the schema's unions, the engine's dispatch
(:mod:`roadload.columns`), the parameters tables, the models study, the
workbook and the PDF. Adding a model takes its function in
:mod:`roadload.equations` and a record in :data:`MODELS`.

The parameters the method reads that belong to no model (mass, efficiencies,
fuel, constants) are :data:`VEHICLE_PARAMETERS` and :data:`CONSTANT_PARAMETERS`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import equations as eq
from ..limits import FIELD_LIMITS, Limit


@dataclass(frozen=True)
class Equation:
    """One of the method's equations as the report prints it."""

    number: str
    """The paper's number ("4"), or a label for an equation the paper does not number."""
    tex: str
    """The equation in LaTeX (matplotlib mathtext)."""
    where: str
    """What it gives and what its symbols are, one sentence."""


@dataclass(frozen=True)
class Parameter:
    """A number the method reads, with how reports label it."""

    name: str
    """Its name with its unit suffix, as in YAML, the engine and the workbook."""
    label: str
    symbol: str
    """Plain-text symbol ("mu_s"); reports typeset subscripts after the underscore."""
    unit: str
    """Unit as printed, "-" for a dimensionless number."""
    equation: str = ""
    """Where the method uses it ("Eq. (4)")."""
    limit: Limit | None = None
    """Its range (:mod:`roadload.limits`): the schema enforces it, the workbook's data
    validation repeats it."""
    default: float | None = None
    """Its value when the scenario leaves it out; None: required."""


@dataclass(frozen=True)
class Computation:
    """How one column is computed: ``function(*args)`` in numpy, ``formula`` in a sheet.

    ``args`` name other columns, parameters or constants. The formula is a
    template of :mod:`roadload.columns` (``{speed_kmh}``, ``{vehicle:mu_s}``,
    ``{const:g_m_s2}``). Values may be arrays of shape (n, 1) for n variants.
    """

    function: Callable
    args: tuple[str, ...]
    formula: str
    first: str | None = None
    """Formula of the cycle's first row, where it differs."""


@dataclass(frozen=True)
class Aspect:
    """What a vehicle chooses a model for."""

    name: str
    title: str
    key: str | None
    """The vehicle's YAML key holding ``model:`` and its parameters; None: not chosen in YAML."""


ASPECTS: dict[str, Aspect] = {
    a.name: a
    for a in (
        Aspect("rolling_resistance", "Rolling resistance", "rolling_resistance"),
        Aspect("rotating_masses", "Rotating masses", "rotating_masses"),
        Aspect("road_terms", "Rolling and aerodynamic terms", None),
        Aspect("recovery", "Braking recovery", None),
    )
}


@dataclass(frozen=True)
class Model:
    """One model of one aspect (see the module's docstring)."""

    aspect: str
    name: str
    summary: str
    """One line: the equation in words ("Eq. (4): f_r = mu_s + mu_k V/3.6")."""
    description: str
    parameters: tuple[Parameter, ...]
    computations: dict[str, Computation]
    """The columns this model computes, by column name."""
    equations: tuple[Equation, ...] = ()
    default: bool = False
    """The model a vehicle gets when it does not choose one."""
    field_prefix: str = ""
    """Where its parameters sit in a vehicle's YAML ("rolling_resistance.")."""
    replaces: tuple[str, ...] = field(default=())
    """Aspects whose models this one replaces (their columns come from it)."""
    check: Callable[[dict], str | None] | None = None
    """A check of its parameters together (each one's range aside): the problem in words,
    or None. The schema runs it on every vehicle that chooses the model."""
    paths: dict[str, str] = field(default_factory=dict)
    """Field paths of parameters that are not under :attr:`field_prefix`, by name."""

    @property
    def key(self) -> tuple[str, str]:
        return (self.aspect, self.name)

    def field_path(self, parameter: str) -> str:
        """The field path of one of its parameters ("rolling_resistance.mu_s")."""
        return self.paths.get(parameter, f"{self.field_prefix}{parameter}")


def over_cycle(value, speed_kmh):
    """A value that does not change along the cycle, as one per interval."""
    return value + np.zeros_like(np.asarray(speed_kmh, dtype=float))


# -- the parameters' ranges ---------------------------------------------------------

_F_R = Limit(0, 1, "-", "f_r of 1 or more is dragging, not rolling", high_inclusive=False)
_GAMMA_POLE_KMH = eq.GAMMA_SPEED_B_KMH / eq.GAMMA_SPEED_A  # Eq. (8) diverges at 5.118 km/h
_RATIO = Limit(
    0, 100, "-", "Table 2 reaches 72; Eq. (7) gives gamma 26 at 100", low_inclusive=False
)


# -- rolling resistance --------------------------------------------------------------

_FR_EQ = "Eq. (2)"


def _one_column(aspect: str, column: str):
    """A record maker for the models of ``aspect``, each computing the one ``column``."""

    def make(name, summary, description, parameters, function, args, formula, equations, **kw):
        computations = {column: Computation(function, args, formula)}
        return Model(
            aspect,
            name,
            summary,
            description,
            parameters,
            computations,
            equations,
            field_prefix=f"{aspect}.",
            **kw,
        )

    return make


_rolling = _one_column("rolling_resistance", "f_r")
_rotating = _one_column("rotating_masses", "gamma")


CHECK_SPEED_KMH = 250.0
"""The speeds a speed-dependent f_r is checked over: 0 to this [km/h] (see the limits)."""


def _quadratic_f_r_problem(p: dict) -> str | None:
    """f_r of speed_quadratic out of [0, 1) somewhere from 0 to :data:`CHECK_SPEED_KMH`."""
    c0, c1, c2 = p["c0"], p["c1_per_kmh"], p["c2_per_kmh2"]
    speeds = [0.0, CHECK_SPEED_KMH]
    if c2 != 0 and 0 < -c1 / (2 * c2) < CHECK_SPEED_KMH:
        speeds.append(-c1 / (2 * c2))  # the parabola's vertex
    for v in speeds:
        f_r = eq.rolling_resistance_coefficient_speed_quadratic(v, c0, c1, c2)
        if not 0 <= f_r < 1:
            return (
                f"f_r = c0 + c1 V + c2 V^2 is {f_r:.4g} at {v:.4g} km/h; it must stay in "
                f"[0, 1) from 0 to {CHECK_SPEED_KMH:g} km/h (below 0 the tyres would push "
                "the car, 1 or more is dragging)"
            )
    return None


ROLLING_RESISTANCE: tuple[Model, ...] = (
    _rolling(
        "speed_linear",
        "Eq. (3): f_r = 0.01 (1 + V/160)",
        "The rolling resistance coefficient grows linearly with speed from 0.01 at standstill.",
        (),
        eq.rolling_resistance_coefficient_speed_linear,
        ("speed_kmh",),
        "0.01*(1+{speed_kmh}/160)",
        (
            Equation(
                "3",
                r"f_r = 0.01\,\left(1 + \dfrac{V}{160}\right)",
                "rolling resistance coefficient from the speed V in km/h.",
            ),
        ),
        default=True,
    ),
    _rolling(
        "static_kinetic",
        "Eq. (4): f_r = mu_s + mu_k V/3.6",
        "A static coefficient plus a kinetic one that multiplies the speed in m/s.",
        (
            Parameter(
                "mu_s",
                "Static rolling resistance coefficient",
                "mu_s",
                "-",
                "Eq. (4)",
                Limit(
                    0, 1, "-", "as f_r: 1 or more is dragging, not rolling", high_inclusive=False
                ),
                eq.MU_S_DEFAULT,
            ),
            Parameter(
                "mu_k",
                "Kinetic rolling resistance coefficient",
                "mu_k",
                "s/m",
                "Eq. (4)",
                Limit(0, 0.01, "s/m", "0.01 s/m adds 0.28 to f_r at 100 km/h (the paper: 8.8e-5)"),
                eq.MU_K_DEFAULT,
            ),
        ),
        eq.rolling_resistance_coefficient_static_kinetic,
        ("speed_kmh", "vehicle:mu_s", "vehicle:mu_k"),
        "{vehicle:mu_s}+{vehicle:mu_k}*{speed_kmh}/3.6",
        (
            Equation(
                "4",
                r"f_r = \mu_s + \mu_k\,\dfrac{V}{3.6}",
                "rolling resistance coefficient from static and kinetic coefficients (V in km/h).",
            ),
        ),
    ),
    _rolling(
        "speed_quadratic",
        "f_r = c0 + c1 V + c2 V^2",
        "The rolling resistance coefficient quadratic in the speed in km/h: the general "
        "form of Eq. (3), which is c0 = 0.01, c1 = 0.01/160 per km/h, c2 = 0 (the defaults).",
        (
            Parameter(
                "c0",
                "Rolling resistance at standstill",
                "c_0",
                "-",
                "Eq. (RQ)",
                Limit(
                    0, 1, "-", "as f_r: 1 or more is dragging, not rolling", high_inclusive=False
                ),
                eq.SPEED_LINEAR_BASE,
            ),
            Parameter(
                "c1_per_kmh",
                "Rolling resistance linear coefficient",
                "c_1",
                "1/(km/h)",
                "Eq. (RQ)",
                Limit(0, 0.001, "1/(km/h)", "0.001 adds 0.25 to f_r at 250 km/h (Eq. 3: 6.25e-5)"),
                eq.SPEED_LINEAR_BASE / eq.SPEED_LINEAR_SPEED_KMH,
            ),
            Parameter(
                "c2_per_kmh2",
                "Rolling resistance quadratic coefficient",
                "c_2",
                "1/(km/h)2",
                "Eq. (RQ)",
                Limit(0, 1e-5, "1/(km/h)2", "1e-5 adds 0.625 to f_r at 250 km/h"),
                0.0,
            ),
        ),
        eq.rolling_resistance_coefficient_speed_quadratic,
        ("speed_kmh", "vehicle:c0", "vehicle:c1_per_kmh", "vehicle:c2_per_kmh2"),
        "{vehicle:c0}+{vehicle:c1_per_kmh}*{speed_kmh}+{vehicle:c2_per_kmh2}*{speed_kmh}^2",
        (
            Equation(
                "RQ",
                r"f_r = c_0 + c_1\,V + c_2\,V^2",
                "rolling resistance coefficient quadratic in the speed V in km/h; "
                "Eq. (3) is c_0 = 0.01, c_1 = 0.01/160, c_2 = 0.",
            ),
        ),
        check=_quadratic_f_r_problem,
    ),
    _rolling(
        "constant",
        "constant f_r",
        "The same rolling resistance coefficient at every speed.",
        (Parameter("f_r", "Rolling resistance coefficient", "f_r", "-", _FR_EQ, _F_R),),
        over_cycle,
        ("vehicle:f_r", "speed_kmh"),
        "{vehicle:f_r}",
        (),
    ),
)

# -- rotating masses -----------------------------------------------------------------


def _gamma_gear_ratio(overall_ratio, speed_kmh):
    return over_cycle(eq.rotating_mass_factor_gear_ratio(overall_ratio), speed_kmh)


def _gamma_inertias(mass_kg, wheels_inertia_kg_m2, engine_inertia_kg_m2, wheel_radius_m, ratio, v):
    gamma = eq.rotating_mass_factor_inertias(
        mass_kg, wheels_inertia_kg_m2, engine_inertia_kg_m2, wheel_radius_m, ratio
    )
    return over_cycle(gamma, v)


ROTATING_MASSES: tuple[Model, ...] = (
    _rotating(
        "speed_based",
        "Eq. (8) with Eq. (22): gamma = 1/(1.02 - 5.22/max(V, V_ref))",
        "The rotating-mass factor from the speed, held at its value at V_ref below it.",
        (
            Parameter(
                "reference_speed_kmh",
                "Reference speed",
                "V_ref",
                "km/h",
                "Eq. (22)",
                Limit(
                    _GAMMA_POLE_KMH,
                    250,
                    "km/h",
                    "Eq. (8) diverges at 5.22/1.02 km/h and falls below 1 (no rotating mass) "
                    "at 261 km/h",
                    low_inclusive=False,
                ),
                eq.REFERENCE_SPEED_KMH_DEFAULT,
            ),
        ),
        eq.rotating_mass_factor_speed_based,
        ("speed_kmh", "vehicle:reference_speed_kmh"),
        "1/(1.02-5.22/MAX({speed_kmh},{vehicle:reference_speed_kmh}))",
        (
            Equation(
                "8",
                r"\gamma = \dfrac{1}{1.02 - \dfrac{5.22}{V}}",
                "rotating-mass factor from the speed V in km/h (used with Eq. (22)).",
            ),
            Equation(
                "22",
                r"V = \max\left(V_i,\,V_{ref}\right)",
                "the speed Eq. (8) is evaluated at, so \u03b3 stays finite near standstill.",
            ),
        ),
        default=True,
    ),
    _rotating(
        "gear_ratio",
        "Eq. (7): gamma = 1.04 + 0.0025 (xi_0 xi_gb)^2",
        "The rotating-mass factor from the overall ratio of final drive and gearbox.",
        (Parameter("overall_ratio", "Overall ratio", "xi_0 xi_gb", "-", "Eq. (7)", _RATIO),),
        _gamma_gear_ratio,
        ("vehicle:overall_ratio", "speed_kmh"),
        "1.04+0.0025*{vehicle:overall_ratio}^2",
        (
            Equation(
                "7",
                r"\gamma = 1.04 + 0.0025\,\left(\xi_0\,\xi_{gb}\right)^2",
                "rotating-mass factor from the overall ratio (final drive \u00d7 gearbox).",
            ),
        ),
    ),
    _rotating(
        "inertias",
        "gamma = 1 + (J_w + J_e (xi_0 xi_gb)^2) / (r_w^2 m)",
        "The rotating-mass factor from the moments of inertia of the wheels and of the "
        "engine (seen through the overall ratio), in place of the empirical Eq. (7) or (8).",
        (
            Parameter(
                "wheels_inertia_kg_m2",
                "Moment of inertia of all wheels",
                "J_w",
                "kg m2",
                "Eq. (GJ)",
                Limit(0, 1000, "kg m2", "a car's four wheels are about 3 kg m2, a truck's 100"),
            ),
            Parameter(
                "engine_inertia_kg_m2",
                "Moment of inertia of the engine",
                "J_e",
                "kg m2",
                "Eq. (GJ)",
                Limit(0, 100, "kg m2", "a car's engine and flywheel are about 0.1-0.3 kg m2"),
            ),
            Parameter(
                "wheel_radius_m",
                "Wheel radius",
                "r_w",
                "m",
                "Eq. (GJ)",
                Limit(0.05, 5, "m", "gamma divides by its square; a mining truck's is about 2 m"),
            ),
            Parameter("overall_ratio", "Overall ratio", "xi_0 xi_gb", "-", "Eq. (GJ)", _RATIO),
        ),
        _gamma_inertias,
        (
            "vehicle:mass_kg",
            "vehicle:wheels_inertia_kg_m2",
            "vehicle:engine_inertia_kg_m2",
            "vehicle:wheel_radius_m",
            "vehicle:overall_ratio",
            "speed_kmh",
        ),
        "1+({vehicle:wheels_inertia_kg_m2}/{vehicle:wheel_radius_m}^2"
        "+{vehicle:engine_inertia_kg_m2}*{vehicle:overall_ratio}^2/{vehicle:wheel_radius_m}^2)"
        "/{vehicle:mass_kg}",
        (
            Equation(
                "GJ",
                r"\gamma = 1 + \dfrac{J_w / r_w^2 + J_e\,(\xi_0\,\xi_{gb})^2 / r_w^2}{m}",
                "rotating-mass factor from the moments of inertia of the wheels J_w and the "
                "engine J_e [kg m\u00b2], the wheel radius r_w [m] and the overall ratio.",
            ),
        ),
    ),
    _rotating(
        "constant",
        "constant gamma",
        "The same rotating-mass factor at every speed.",
        (
            Parameter(
                "gamma",
                "Rotating-mass factor",
                "gamma",
                "-",
                "Eq. (1)",
                Limit(1, 30, "-", "at least 1 (Eq. 1); Eq. (7) at ratio 100 is 26"),
            ),
        ),
        over_cycle,
        ("vehicle:gamma", "speed_kmh"),
        "{vehicle:gamma}",
        (),
    ),
)

# -- rolling and aerodynamic terms ---------------------------------------------------

ROAD_TERMS: tuple[Model, ...] = (
    Model(
        "road_terms",
        "drag",
        "Eq. (2) and (5): R_r = f_r m g, R_a = rho_air C_D A_f v^2 / 2",
        "The rolling resistance from f_r and the weight, the aerodynamic drag in still air.",
        (
            Parameter(
                "drag_coefficient",
                "Drag coefficient",
                "C_D",
                "-",
                "Eq. (5)",
                FIELD_LIMITS["drag_coefficient"],
            ),
            Parameter(
                "frontal_area_m2",
                "Frontal area",
                "A_f",
                "m2",
                "Eq. (5)",
                FIELD_LIMITS["frontal_area_m2"],
            ),
        ),
        {
            "force_aero_n": Computation(
                eq.force_aero_n,
                (
                    "speed_m_s",
                    "vehicle:drag_coefficient",
                    "vehicle:frontal_area_m2",
                    "const:air_density_kg_m3",
                ),
                "0.5*{const:air_density_kg_m3}*{vehicle:drag_coefficient}"
                "*{vehicle:frontal_area_m2}*{speed_m_s}^2",
            ),
        },
        (
            Equation(
                "5",
                r"R_a = \dfrac{1}{2}\,\rho_{air}\,C_D\,A_f\,v^2",
                "aerodynamic resistance in still air, v in m/s.",
            ),
        ),
        default=True,
    ),
    Model(
        "road_terms",
        "road_load",
        "road-load coefficients: R_r + R_a = f0 + f1 V + f2 V^2, in place of Eq. (2)-(5)",
        "Coast-down coefficients: the rolling term is f0 + f1 V, the aerodynamic term f2 V^2 "
        "(V in km/h); f_r is the equivalent coefficient (f0 + f1 V) / (m g).",
        (
            Parameter(
                "f0_n",
                "Road-load constant term",
                "f_0",
                "N",
                "road load",
                FIELD_LIMITS["road_load.f0_n"],
            ),
            Parameter(
                "f1_n_per_kmh",
                "Road-load linear term",
                "f_1",
                "N/(km/h)",
                "road load",
                FIELD_LIMITS["road_load.f1_n_per_kmh"],
            ),
            Parameter(
                "f2_n_per_kmh2",
                "Road-load quadratic term",
                "f_2",
                "N/(km/h)2",
                "road load",
                FIELD_LIMITS["road_load.f2_n_per_kmh2"],
            ),
        ),
        {
            "force_rolling_n": Computation(
                eq.force_road_load_rolling_n,
                ("speed_kmh", "vehicle:f0_n", "vehicle:f1_n_per_kmh"),
                "{f_r}*{vehicle:mass_kg}*{const:g_m_s2}",
            ),
            "f_r": Computation(
                eq.rolling_resistance_coefficient_road_load,
                ("force_rolling_n", "vehicle:mass_kg", "const:g_m_s2"),
                "({vehicle:f0_n}+{vehicle:f1_n_per_kmh}*{speed_kmh})"
                "/({vehicle:mass_kg}*{const:g_m_s2})",
            ),
            "force_aero_n": Computation(
                eq.force_road_load_aero_n,
                ("speed_kmh", "vehicle:f2_n_per_kmh2"),
                "{vehicle:f2_n_per_kmh2}*{speed_kmh}^2",
            ),
        },
        (
            Equation(
                "RL",
                r"R_r + R_a = f_0 + f_1\,V + f_2\,V^2",
                "road-load (coast-down) coefficients, V in km/h, in place of Eq. (2)-(5); the "
                "rolling resistance is f_0 + f_1 V.",
            ),
        ),
        field_prefix="road_load.",
        replaces=("rolling_resistance",),
    ),
)

# the recovery models (issue 12): their own module, which reads the records above
from .recovery import RECOVERY  # noqa: E402

MODELS: tuple[Model, ...] = (*ROLLING_RESISTANCE, *ROTATING_MASSES, *ROAD_TERMS, *RECOVERY)
"""Every model, by aspect in the order reports list them."""

BY_KEY: dict[tuple[str, str], Model] = {m.key: m for m in MODELS}


def of_aspect(aspect: str) -> tuple[Model, ...]:
    """The models of one aspect, in registry order."""
    return tuple(m for m in MODELS if m.aspect == aspect)


def default_model(aspect: str) -> Model:
    """The model a vehicle gets when it does not choose one for ``aspect``."""
    return next(m for m in of_aspect(aspect) if m.default)


def get(aspect: str, name: str) -> Model:
    """The model ``name`` of ``aspect``; KeyError naming the ones there are."""
    try:
        return BY_KEY[(aspect, name)]
    except KeyError:
        names = ", ".join(m.name for m in of_aspect(aspect))
        raise KeyError(f"no {aspect} model {name!r}; there are {names}") from None


# -- the parameters no model owns ---------------------------------------------------


def _base(name, label, symbol, unit, equation, path=None) -> Parameter:
    return Parameter(name, label, symbol, unit, equation, FIELD_LIMITS[path or name])


VEHICLE_PARAMETERS: tuple[Parameter, ...] = (
    _base("mass_kg", "Vehicle mass", "m", "kg", "Eq. (1), (2), (6)"),
    _base("engine_efficiency", "Engine efficiency", "eta_ICE", "-", "Eq. (15)"),
    _base("driveline_efficiency", "Driveline efficiency", "eta_DL", "-", "Eq. (15), (20)"),
    _base("recovery_efficiency", "Energy conversion efficiency", "eta_ME", "-", "Eq. (20)"),
    _base("fuel_density_kg_m3", "Fuel density", "rho_fuel", "kg/m3", "Eq. (15)",
          "fuel.density_kg_m3"),
    _base("gcv_mj_kg", "Fuel gross calorific value", "GCV", "MJ/kg", "Eq. (15)",
          "fuel.gcv_mj_kg"),
    *(
        Parameter(name, label, symbol, unit, where, FIELD_LIMITS[path], 0.0)
        for name, label, symbol, unit, where, path in (
            ("co2_kg_per_l", "Fuel CO2 factor (tank to wheel; 0: not given)", "k_CO2",
             "kg/L", "CO2 [g/km]", "fuel.co2_kg_per_l"),
            ("idle_fuel_l_h", "Idle fuel rate", "q_idle", "L/h", "idle fuel", "idle_fuel_l_h"),
            ("auxiliary_power_kw", "Auxiliary power", "P_aux", "kW", "auxiliary fuel",
             "auxiliary_power_kw"),
            ("payload_kg", "Payload (0: not given)", "m_pl", "kg", "energy per payload tonne",
             "payload_kg"),
        )
    ),
    Parameter("stop_start", "Stop-start: share of the standstill the engine is off", "s", "-",
              "idle fuel", FIELD_LIMITS["stop_start"], 0.0),
)  # fmt: skip
"""A vehicle's parameters that every vehicle has, whatever its models (the last five
are optional: their default 0 leaves every figure of the paper's method as it is)."""

CONSTANT_PARAMETERS: tuple[Parameter, ...] = (
    _base("g_m_s2", "Gravitational acceleration", "g", "m/s2", "Eq. (1), (2), (6)",
          "constants.g_m_s2"),
    _base("air_density_kg_m3", "Air density", "rho_air", "kg/m3", "Eq. (5)",
          "constants.air_density_kg_m3"),
)  # fmt: skip
"""The scenario's constants (their defaults are the schema's)."""


def _parameters_in_order() -> dict[str, Parameter]:
    """Mass, the drag terms, the rest of the base, road load, then the f_r and gamma models."""
    base = {p.name: p for p in VEHICLE_PARAMETERS}
    drag, road_load = (BY_KEY[("road_terms", n)] for n in ("drag", "road_load"))
    out: dict[str, Parameter] = {"mass_kg": base.pop("mass_kg")}
    out.update((p.name, p) for p in drag.parameters)
    out.update(base)
    out.update((p.name, p) for p in road_load.parameters)
    for m in (*ROLLING_RESISTANCE, *ROTATING_MASSES):
        for p in m.parameters:
            out.setdefault(p.name, p)
    return out


ALL_VEHICLE_PARAMETERS: tuple[Parameter, ...] = tuple(_parameters_in_order().values())
"""Every vehicle parameter in the order reports list them (a vehicle has a subset)."""


RECOVERY_PARAMETERS: tuple[Parameter, ...] = tuple(
    {p.name: p for m in RECOVERY for p in m.parameters}.values()
)
"""The recovery models' parameters (issue 12): the recovery power limit and the battery's.
Not in :data:`ALL_VEHICLE_PARAMETERS` yet: the input workbook (:mod:`roadload.workbooks`)
has a column for each of those and takes no battery yet."""

REPORTED_VEHICLE_PARAMETERS: tuple[Parameter, ...] = (*ALL_VEHICLE_PARAMETERS,
                                                      *RECOVERY_PARAMETERS)  # fmt: skip
"""Every vehicle parameter the reports list (the report workbook has a cell for each)."""

PARAMETER_BY_NAME: dict[str, Parameter] = {
    p.name: p for p in (*REPORTED_VEHICLE_PARAMETERS, *CONSTANT_PARAMETERS)
}
