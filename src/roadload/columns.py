"""The per-interval table's columns, defined once.

Each :class:`Column` gives the name (with its unit suffix), the unit as
printed, the paper's symbol and equation, a description, and the spreadsheet
formula that computes it. The pandas engine, the workbook exporter and the
report tables all read this registry, so a column cannot mean one thing in
the CSV and another in the workbook.

Formula templates
-----------------
``{col}`` is the cell of column ``col`` in the same row, ``{col@prev}`` the
cell in the row before; ``{vehicle:field}`` is the vehicle's parameter cell
(a defined name such as ``ref_1200_mass_kg``) and ``{const:field}`` a
scenario constant (``g_m_s2``, ``air_density_kg_m3``). ``first`` is the
formula of the cycle's first row where it differs (the first row opens the
cycle: dt = 0, no acceleration, no distance, no work). Columns whose formula
depends on the model the vehicle chose take it from :data:`MODEL_FORMULAS`.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Column:
    name: str
    unit: str
    symbol: str
    description: str
    equation: str = ""
    formula: str | None = None
    """Spreadsheet formula template; None for an input (a value from the cycle)."""
    first: str | None = None
    """Formula template of the first row, if it differs from ``formula``."""
    number_format: str = "0.000"
    model: str | None = None
    """If set, the formula comes from MODEL_FORMULAS[name][vehicle's model]."""


COLUMNS: tuple[Column, ...] = (
    Column("time_s", "s", "t", "time at the end of the interval", number_format="0.0"),
    Column("speed_kmh", "km/h", "V", "speed at the end of the interval", number_format="0.00"),
    Column(
        "speed_m_s",
        "m/s",
        "v",
        "speed at the end of the interval",
        formula="{speed_kmh}/3.6",
        number_format="0.0000",
    ),
    Column(
        "dt_s",
        "s",
        "dt",
        "length of the interval",
        formula="{time_s}-{time_s@prev}",
        first="0",
        number_format="0.00",
    ),
    Column(
        "accel_m_s2",
        "m/s2",
        "a",
        "mean acceleration over the interval, dv/dt",
        formula="({speed_m_s}-{speed_m_s@prev})/{dt_s}",
        first="0",
        number_format="0.0000",
    ),
    Column(
        "dist_m",
        "m",
        "dd",
        "distance over the interval (trapezoid)",
        formula="({speed_m_s}+{speed_m_s@prev})/2*{dt_s}",
        first="0",
        number_format="0.000",
    ),
    Column(
        "distance_km",
        "km",
        "d",
        "distance from the start of the cycle",
        formula="{distance_km@prev}+{dist_m}/1000",
        first="{dist_m}/1000",
        number_format="0.0000",
    ),
    Column("grade", "-", "p", "road grade (fraction; sin a = tan a = p)", number_format="0.0000"),
    Column(
        "f_r",
        "-",
        "f_r",
        "rolling resistance coefficient",
        equation="Eq. (3)/(4)",
        model="rolling_resistance",
        number_format="0.000000",
    ),
    Column(
        "gamma",
        "-",
        "gamma",
        "rotating-mass factor",
        equation="Eq. (7)/(8), (22)",
        model="rotating_masses",
        number_format="0.0000",
    ),
    Column(
        "force_rolling_n",
        "N",
        "R_r",
        "rolling resistance",
        equation="Eq. (2)",
        formula="{f_r}*{vehicle:mass_kg}*{const:g_m_s2}",
        number_format="0.00",
    ),
    Column(
        "force_aero_n",
        "N",
        "R_a",
        "aerodynamic resistance",
        equation="Eq. (5)",
        model="aero",
        number_format="0.00",
    ),
    Column(
        "force_grade_n",
        "N",
        "R_g",
        "grade resistance",
        equation="Eq. (6)",
        formula="{vehicle:mass_kg}*{const:g_m_s2}*{grade}",
        number_format="0.00",
    ),
    Column(
        "force_inertia_n",
        "N",
        "m gamma a",
        "inertia force, rotating masses included",
        equation="Eq. (1)",
        formula="{vehicle:mass_kg}*{gamma}*{accel_m_s2}",
        number_format="0.00",
    ),
    Column(
        "force_wheel_n",
        "N",
        "F_W,X",
        "longitudinal wheel force",
        equation="Eq. (1)/(9)",
        formula="{force_rolling_n}*SIGN({speed_m_s})+{force_aero_n}+{force_grade_n}"
        "+{force_inertia_n}",
        number_format="0.00",
    ),
    Column(
        "gradeability_required",
        "-",
        "G",
        "gradeability the interval requires",
        equation="Eq. (10)",
        formula="{grade}+{gamma}/{const:g_m_s2}*{accel_m_s2}",
        number_format="0.0000",
    ),
    Column(
        "work_rolling_j",
        "J",
        "W_r",
        "work of the rolling resistance",
        equation="Eq. (12)",
        formula="{force_rolling_n}*{dist_m}*SIGN({speed_m_s})",
        number_format="0.0",
    ),
    Column(
        "work_aero_j",
        "J",
        "W_a",
        "work of the aerodynamic resistance",
        equation="Eq. (13)",
        formula="{force_aero_n}*{dist_m}",
        number_format="0.0",
    ),
    Column(
        "work_grade_j",
        "J",
        "W_g",
        "work of the grade resistance",
        equation="Eq. (6) x dd",
        formula="{force_grade_n}*{dist_m}",
        number_format="0.0",
    ),
    Column(
        "work_inertia_j",
        "J",
        "W_i",
        "work of the inertia force",
        equation="Eq. (14)",
        formula="{force_inertia_n}*{dist_m}",
        number_format="0.0",
    ),
    Column(
        "work_j",
        "J",
        "W",
        "total work at the wheel",
        equation="Eq. (16)",
        formula="{work_rolling_j}+{work_aero_j}+{work_grade_j}+{work_inertia_j}",
        number_format="0.0",
    ),
    Column(
        "traction_work_j",
        "J",
        "W+",
        "work the powertrain supplies, max(W, 0)",
        equation="Eq. (16)",
        formula="MAX({work_j},0)",
        number_format="0.0",
    ),
    Column(
        "recoverable_work_j",
        "J",
        "W_i,s",
        "work braking could recover, max(-W, 0)",
        equation="Eq. (19)",
        formula="MAX(-{work_j},0)",
        number_format="0.0",
    ),
    Column(
        "fuel_l",
        "L",
        "Q_i",
        "fuel burnt over the interval",
        equation="Eq. (15)",
        formula="{traction_work_j}/1000000*1000/({vehicle:fuel_density_kg_m3}"
        "*{vehicle:gcv_mj_kg}*{vehicle:engine_efficiency}*{vehicle:driveline_efficiency})",
        number_format="0.000000",
    ),
    Column(
        "fuel_saved_l",
        "L",
        "Q_i,s",
        "fuel a mild hybrid saves over the interval",
        equation="Eq. (20)",
        formula="{recoverable_work_j}/1000000*1000/({vehicle:fuel_density_kg_m3}"
        "*{vehicle:gcv_mj_kg}*{vehicle:engine_efficiency}*{vehicle:driveline_efficiency})"
        "*{vehicle:recovery_efficiency}*{vehicle:driveline_efficiency}",
        number_format="0.000000",
    ),
    Column(
        "work_rolling_cum_j",
        "J",
        "sum W_r",
        "cumulative work of the rolling resistance",
        formula="{work_rolling_cum_j@prev}+{work_rolling_j}",
        first="{work_rolling_j}",
        number_format="0",
    ),
    Column(
        "work_aero_cum_j",
        "J",
        "sum W_a",
        "cumulative work of the aerodynamic resistance",
        formula="{work_aero_cum_j@prev}+{work_aero_j}",
        first="{work_aero_j}",
        number_format="0",
    ),
    Column(
        "work_grade_cum_j",
        "J",
        "sum W_g",
        "cumulative work of the grade resistance",
        formula="{work_grade_cum_j@prev}+{work_grade_j}",
        first="{work_grade_j}",
        number_format="0",
    ),
    Column(
        "work_inertia_cum_j",
        "J",
        "sum W_i",
        "cumulative work of the inertia force",
        formula="{work_inertia_cum_j@prev}+{work_inertia_j}",
        first="{work_inertia_j}",
        number_format="0",
    ),
    Column(
        "traction_work_cum_j",
        "J",
        "sum W+",
        "cumulative traction work",
        formula="{traction_work_cum_j@prev}+{traction_work_j}",
        first="{traction_work_j}",
        number_format="0",
    ),
    Column(
        "recoverable_work_cum_j",
        "J",
        "sum W_i,s",
        "cumulative recoverable work",
        formula="{recoverable_work_cum_j@prev}+{recoverable_work_j}",
        first="{recoverable_work_j}",
        number_format="0",
    ),
    Column(
        "fuel_cum_l",
        "L",
        "sum Q",
        "cumulative fuel, conventional",
        equation="Eq. (15)",
        formula="{fuel_cum_l@prev}+{fuel_l}",
        first="{fuel_l}",
        number_format="0.0000",
    ),
    Column(
        "hybrid_fuel_cum_l",
        "L",
        "sum (Q - Q_s)",
        "cumulative fuel, mild hybrid",
        equation="Eq. (15), (20)",
        formula="{hybrid_fuel_cum_l@prev}+{fuel_l}-{fuel_saved_l}",
        first="{fuel_l}-{fuel_saved_l}",
        number_format="0.0000",
    ),
)
"""Every numeric column of the per-interval table, in order."""

PHASE_COLUMN = Column("phase", "", "", "the cycle phase the interval belongs to", number_format="@")

BY_NAME = {c.name: c for c in (*COLUMNS, PHASE_COLUMN)}
NAMES: tuple[str, ...] = tuple(c.name for c in COLUMNS)

MODEL_FORMULAS: dict[str, dict[str, str]] = {
    "rolling_resistance": {
        # Eq. (3)
        "speed_linear": "0.01*(1+{speed_kmh}/160)",
        # Eq. (4)
        "static_kinetic": "{vehicle:mu_s}+{vehicle:mu_k}*{speed_kmh}/3.6",
        "constant": "{vehicle:f_r}",
        # coast-down f0 + f1 V in place of Eq. (2)-(4), as the equivalent coefficient
        "road_load": "({vehicle:f0_n}+{vehicle:f1_n_per_kmh}*{speed_kmh})"
        "/({vehicle:mass_kg}*{const:g_m_s2})",
    },
    "aero": {
        # Eq. (5)
        "drag": "0.5*{const:air_density_kg_m3}*{vehicle:drag_coefficient}"
        "*{vehicle:frontal_area_m2}*{speed_m_s}^2",
        # coast-down f2 V^2 in place of Eq. (5)
        "road_load": "{vehicle:f2_n_per_kmh2}*{speed_kmh}^2",
    },
    "rotating_masses": {
        # Eq. (8) with Eq. (22)
        "speed_based": "1/(1.02-5.22/MAX({speed_kmh},{vehicle:reference_speed_kmh}))",
        # Eq. (7)
        "gear_ratio": "1.04+0.0025*{vehicle:overall_ratio}^2",
        "constant": "{vehicle:gamma}",
    },
}
"""Formula of each model-dependent column, by the model the vehicle chose (:func:`model_key`)."""


def model_key(vehicle, aspect: str) -> str:
    """The key of MODEL_FORMULAS[aspect] that applies to a vehicle.

    A vehicle with road-load coefficients uses "road_load" for its rolling and
    aerodynamic terms, whatever rolling-resistance model it would otherwise have.
    """
    road_load = getattr(vehicle, "road_load", None) is not None
    if aspect == "aero":
        return "road_load" if road_load else "drag"
    if aspect == "rolling_resistance" and road_load:
        return "road_load"
    return getattr(vehicle, aspect).model


@dataclass(frozen=True)
class SummaryField:
    name: str
    unit: str
    description: str
    equation: str = ""


SUMMARY_FIELDS: tuple[SummaryField, ...] = (
    SummaryField("duration_s", "s", "duration"),
    SummaryField("distance_km", "km", "distance driven", "trapezoid"),
    SummaryField("work_rolling_mj", "MJ", "work of the rolling resistance", "Eq. (12)"),
    SummaryField("work_aero_mj", "MJ", "work of the aerodynamic resistance", "Eq. (13)"),
    SummaryField("work_grade_mj", "MJ", "work of the grade resistance", "Eq. (6)"),
    SummaryField("work_inertia_mj", "MJ", "net work of the inertia force", "Eq. (14)"),
    SummaryField("traction_work_mj", "MJ", "work the powertrain supplies", "Eq. (16)"),
    SummaryField("recoverable_work_mj", "MJ", "work braking could recover", "Eq. (19)"),
    SummaryField("fuel_l", "L", "fuel, conventional", "Eq. (15)"),
    SummaryField("fuel_saved_l", "L", "fuel a mild hybrid saves", "Eq. (20)"),
    SummaryField("hybrid_fuel_l", "L", "fuel, mild hybrid", "Eq. (15), (20)"),
    SummaryField("fuel_l_100km", "L/100 km", "consumption, conventional", "Eq. (17)"),
    SummaryField("hybrid_fuel_l_100km", "L/100 km", "consumption, mild hybrid", "Eq. (17)"),
    SummaryField("fuel_saving_pct", "%", "fuel the hybrid saves", "Eq. (20)"),
    SummaryField("max_force_wheel_n", "N", "largest longitudinal wheel force", "Eq. (1)"),
)
REFERENCE_FIELDS: tuple[SummaryField, ...] = (
    SummaryField("reference_fuel_l_100km", "L/100 km", "reference consumption, conventional"),
    SummaryField("diff_pct", "%", "difference from the reference", "Eq. (18)"),
    SummaryField("reference_hybrid_fuel_l_100km", "L/100 km", "reference consumption, hybrid"),
    SummaryField("hybrid_diff_pct", "%", "difference from the hybrid reference", "Eq. (18)"),
    SummaryField("reference_source", "", "where the reference value comes from"),
)
