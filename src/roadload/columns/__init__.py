"""The per-interval table's columns and the summary's figures, defined once.

Each :class:`Column` gives the name (with its unit suffix), the unit as
printed, the paper's symbol and equation, a description, and how it is
computed: a :class:`~roadload.models.Computation`, the numpy function the
engine calls beside the spreadsheet formula the workbook writes. The engine
(:func:`roadload.engine.evaluate`) is one loop over this registry; the CSV,
the workbook and the PDF read it too, so a column cannot mean one thing in the
CSV and another in the workbook. Each :class:`SummaryField` likewise carries
its computation from the column sums and its workbook formula.

The paper's columns and figures are here; those beyond the paper (the units peers
quote, idle and auxiliary loads, the recovery power limit) in :mod:`.peer`, after
them; the records' classes in :mod:`.records`.

Formula templates
-----------------
``{col}`` is the cell of column ``col`` in the same row, ``{col@prev}`` the
cell in the row before; ``{vehicle:field}`` is the vehicle's parameter cell
(a defined name such as ``ref_1200_mass_kg``) and ``{const:field}`` a
scenario constant (``g_m_s2``, ``air_density_kg_m3``). ``first`` is the
formula of the cycle's first row where it differs (the first row opens the
cycle: dt = 0, no acceleration, no distance, no work). A column the vehicle's
model computes (``model`` names the aspect) takes its computation from the
model's record (:mod:`roadload.models`): :func:`computation` finds it.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .. import equations as eq
from ..models import Computation, Model
from ..units import speed_m_s_from_kmh
from .hybrid import HYBRID_COLUMNS, HYBRID_FIELDS
from .peer import PEER_COLUMNS, PEER_FIELDS
from .records import AGGREGATES, Column, SummaryField
from .records import computed as _c
from .records import identity as _identity
from .records import mj as _mj
from .records import per_100km as _per_100km
from .records import sum_field as _sum_field


def _hybrid_fuel_cum_l(fuel_l, fuel_saved_l):
    return eq.cumulative(eq.hybrid_fuel_l(fuel_l, fuel_saved_l))


COLUMNS: tuple[Column, ...] = (
    Column(
        "time_s",
        "s",
        "t",
        "time at the end of the interval",
        number_format="0.0",
    ),
    Column(
        "speed_kmh",
        "km/h",
        "V",
        "speed at the end of the interval",
        number_format="0.00",
    ),
    Column(
        "speed_m_s",
        "m/s",
        "v",
        "speed at the end of the interval",
        computation=_c(speed_m_s_from_kmh, ("speed_kmh",), "{speed_kmh}/3.6"),
        number_format="0.0000",
    ),
    Column(
        "dt_s",
        "s",
        "dt",
        "length of the interval",
        computation=_c(eq.interval_length_s, ("time_s",), "{time_s}-{time_s@prev}", first="0"),
        number_format="0.00",
    ),
    Column(
        "accel_m_s2",
        "m/s2",
        "a",
        "mean acceleration over the interval, dv/dt",
        computation=_c(
            eq.acceleration_m_s2,
            ("speed_m_s", "dt_s"),
            "({speed_m_s}-{speed_m_s@prev})/{dt_s}",
            first="0",
        ),
        number_format="0.0000",
    ),
    Column(
        "dist_m",
        "m",
        "dd",
        "distance over the interval (trapezoid)",
        computation=_c(
            eq.interval_distance_m,
            ("speed_m_s", "dt_s"),
            "({speed_m_s}+{speed_m_s@prev})/2*{dt_s}",
            first="0",
        ),
        number_format="0.000",
    ),
    Column(
        "distance_km",
        "km",
        "d",
        "distance from the start of the cycle",
        computation=_c(
            eq.distance_km, ("dist_m",), "{distance_km@prev}+{dist_m}/1000", first="{dist_m}/1000"
        ),
        number_format="0.0000",
    ),
    Column(
        "grade",
        "-",
        "p",
        "road grade (fraction; sin a = tan a = p)",
        number_format="0.0000",
    ),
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
        computation=_c(
            eq.force_rolling_n,
            ("f_r", "vehicle:mass_kg", "const:g_m_s2"),
            "{f_r}*{vehicle:mass_kg}*{const:g_m_s2}",
        ),
        number_format="0.00",
    ),
    Column(
        "force_aero_n",
        "N",
        "R_a",
        "aerodynamic resistance",
        equation="Eq. (5)",
        model="road_terms",
        number_format="0.00",
    ),
    Column(
        "force_grade_n",
        "N",
        "R_g",
        "grade resistance",
        equation="Eq. (6)",
        computation=_c(
            eq.force_grade_n,
            ("vehicle:mass_kg", "grade", "const:g_m_s2"),
            "{vehicle:mass_kg}*{const:g_m_s2}*{grade}",
        ),
        number_format="0.00",
    ),
    Column(
        "force_inertia_n",
        "N",
        "m gamma a",
        "inertia force, rotating masses included",
        equation="Eq. (1)",
        computation=_c(
            eq.force_inertia_n,
            ("vehicle:mass_kg", "gamma", "accel_m_s2"),
            "{vehicle:mass_kg}*{gamma}*{accel_m_s2}",
        ),
        number_format="0.00",
    ),
    Column(
        "force_wheel_n",
        "N",
        "F_W,X",
        "longitudinal wheel force",
        equation="Eq. (1)/(9)",
        computation=_c(
            eq.force_wheel_n,
            ("force_rolling_n", "force_aero_n", "force_grade_n", "force_inertia_n", "speed_m_s"),
            "{force_rolling_n}*SIGN({speed_m_s})+{force_aero_n}+{force_grade_n}+{force_inertia_n}",
        ),
        number_format="0.00",
    ),
    Column(
        "gradeability_required",
        "-",
        "G",
        "gradeability the interval requires",
        equation="Eq. (10)",
        computation=_c(
            eq.gradeability_required,
            ("grade", "gamma", "accel_m_s2", "const:g_m_s2"),
            "{grade}+{gamma}/{const:g_m_s2}*{accel_m_s2}",
        ),
        number_format="0.0000",
    ),
    Column(
        "work_rolling_j",
        "J",
        "W_r",
        "work of the rolling resistance",
        equation="Eq. (12)",
        computation=_c(
            eq.work_rolling_j,
            ("force_rolling_n", "dist_m", "speed_m_s"),
            "{force_rolling_n}*{dist_m}*SIGN({speed_m_s})",
        ),
        number_format="0.0",
    ),
    Column(
        "work_aero_j",
        "J",
        "W_a",
        "work of the aerodynamic resistance",
        equation="Eq. (13)",
        computation=_c(eq.work_aero_j, ("force_aero_n", "dist_m"), "{force_aero_n}*{dist_m}"),
        number_format="0.0",
    ),
    Column(
        "work_grade_j",
        "J",
        "W_g",
        "work of the grade resistance",
        equation="Eq. (6) x dd",
        computation=_c(eq.work_grade_j, ("force_grade_n", "dist_m"), "{force_grade_n}*{dist_m}"),
        number_format="0.0",
    ),
    Column(
        "work_inertia_j",
        "J",
        "W_i",
        "work of the inertia force",
        equation="Eq. (14)",
        computation=_c(
            eq.work_inertia_j, ("force_inertia_n", "dist_m"), "{force_inertia_n}*{dist_m}"
        ),
        number_format="0.0",
    ),
    Column(
        "work_j",
        "J",
        "W",
        "total work at the wheel",
        equation="Eq. (16)",
        computation=_c(
            eq.work_j,
            ("work_rolling_j", "work_aero_j", "work_grade_j", "work_inertia_j"),
            "{work_rolling_j}+{work_aero_j}+{work_grade_j}+{work_inertia_j}",
        ),
        number_format="0.0",
    ),
    Column(
        "traction_work_j",
        "J",
        "W+",
        "work the powertrain supplies, max(W, 0)",
        equation="Eq. (16)",
        computation=_c(eq.traction_work_j, ("work_j",), "MAX({work_j},0)"),
        number_format="0.0",
    ),
    Column(
        "recoverable_work_j",
        "J",
        "W_i,s",
        "work braking could recover, max(-W, 0)",
        equation="Eq. (19)",
        computation=_c(eq.recoverable_work_j, ("work_j",), "MAX(-{work_j},0)"),
        number_format="0.0",
    ),
    Column(
        "fuel_l",
        "L",
        "Q_i",
        "fuel burnt over the interval",
        equation="Eq. (15)",
        computation=_c(
            eq.fuel_l,
            (
                "traction_work_j",
                "vehicle:fuel_density_kg_m3",
                "vehicle:gcv_mj_kg",
                "vehicle:engine_efficiency",
                "vehicle:driveline_efficiency",
            ),
            "{traction_work_j}/1000000*1000/({vehicle:fuel_density_kg_m3}*{vehicle:gcv_mj_kg}*{vehicle:engine_efficiency}*{vehicle:driveline_efficiency})",
        ),
        number_format="0.000000",
    ),
    Column(
        "fuel_saved_l",
        "L",
        "Q_i,s",
        "fuel a mild hybrid saves over the interval",
        equation="Eq. (20)/(B1)",
        model="recovery",
        number_format="0.000000",
    ),
    Column(
        "work_rolling_cum_j",
        "J",
        "sum W_r",
        "cumulative work of the rolling resistance",
        computation=_c(
            eq.cumulative,
            ("work_rolling_j",),
            "{work_rolling_cum_j@prev}+{work_rolling_j}",
            first="{work_rolling_j}",
        ),
        number_format="0",
    ),
    Column(
        "work_aero_cum_j",
        "J",
        "sum W_a",
        "cumulative work of the aerodynamic resistance",
        computation=_c(
            eq.cumulative,
            ("work_aero_j",),
            "{work_aero_cum_j@prev}+{work_aero_j}",
            first="{work_aero_j}",
        ),
        number_format="0",
    ),
    Column(
        "work_grade_cum_j",
        "J",
        "sum W_g",
        "cumulative work of the grade resistance",
        computation=_c(
            eq.cumulative,
            ("work_grade_j",),
            "{work_grade_cum_j@prev}+{work_grade_j}",
            first="{work_grade_j}",
        ),
        number_format="0",
    ),
    Column(
        "work_inertia_cum_j",
        "J",
        "sum W_i",
        "cumulative work of the inertia force",
        computation=_c(
            eq.cumulative,
            ("work_inertia_j",),
            "{work_inertia_cum_j@prev}+{work_inertia_j}",
            first="{work_inertia_j}",
        ),
        number_format="0",
    ),
    Column(
        "traction_work_cum_j",
        "J",
        "sum W+",
        "cumulative traction work",
        computation=_c(
            eq.cumulative,
            ("traction_work_j",),
            "{traction_work_cum_j@prev}+{traction_work_j}",
            first="{traction_work_j}",
        ),
        number_format="0",
    ),
    Column(
        "recoverable_work_cum_j",
        "J",
        "sum W_i,s",
        "cumulative recoverable work",
        computation=_c(
            eq.cumulative,
            ("recoverable_work_j",),
            "{recoverable_work_cum_j@prev}+{recoverable_work_j}",
            first="{recoverable_work_j}",
        ),
        number_format="0",
    ),
    Column(
        "fuel_cum_l",
        "L",
        "sum Q",
        "cumulative fuel, conventional",
        equation="Eq. (15)",
        computation=_c(eq.cumulative, ("fuel_l",), "{fuel_cum_l@prev}+{fuel_l}", first="{fuel_l}"),
        number_format="0.0000",
    ),
    Column(
        "hybrid_fuel_cum_l",
        "L",
        "sum (Q - Q_s)",
        "cumulative fuel, mild hybrid",
        equation="Eq. (15), (20)",
        computation=_c(
            _hybrid_fuel_cum_l,
            ("fuel_l", "fuel_saved_l"),
            "{hybrid_fuel_cum_l@prev}+{fuel_l}-{fuel_saved_l}",
            first="{fuel_l}-{fuel_saved_l}",
        ),
        number_format="0.0000",
    ),
    *PEER_COLUMNS,
    *HYBRID_COLUMNS,
)
"""Every numeric column of the per-interval table, in order: the paper's, then the
figures peers quote and the idle and auxiliary loads (:mod:`roadload.columns.peer`), then
the mild hybrid's limits (:mod:`roadload.columns.hybrid`)."""

PHASE_COLUMN = Column("phase", "", "", "the cycle phase the interval belongs to", number_format="@")

BY_NAME = {c.name: c for c in (*COLUMNS, PHASE_COLUMN)}
NAMES: tuple[str, ...] = tuple(c.name for c in COLUMNS)


def computation(name: str, models: Mapping[str, Model]) -> Computation:
    """How column ``name`` is computed for a vehicle with ``models`` (by aspect).

    A model's computation of the column comes first (a road-load model computes
    the rolling and aerodynamic terms); otherwise the column's own.
    """
    for model in models.values():
        if name in model.computations:
            return model.computations[name]
    column = BY_NAME[name]
    if column.computation is None:
        chosen = ", ".join(f"{a} {m.name}" for a, m in models.items())
        raise KeyError(
            f"column {name} is computed by a {column.model} model; the vehicle has {chosen}"
        )
    return column.computation


def _saving_pct(fuel_saved_l, fuel_l):
    """The hybrid's saving as a share of the fuel [%], NaN where no fuel is burnt."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(fuel_l > 0, fuel_saved_l / fuel_l * 100.0, np.nan)


def delta_pct(published_value, value):
    """How far this tool's value is from a published one [%]: (value - published) / published.

    Positive when this tool gives more; the opposite sign of Eq. (18), which compares
    an estimate with a reference model.
    """
    return (value - published_value) / published_value * 100.0


def _km(metres):
    return np.asarray(metres, dtype=float) / 1000.0


SUMMARY_FIELDS: tuple[SummaryField, ...] = (
    _sum_field("duration_s", "s", "duration", "", "dt_s", _identity, "SUM({sum:dt_s})"),
    _sum_field(
        "distance_km", "km", "distance driven", "trapezoid", "dist_m", _km,
        "SUM({sum:dist_m})/1000",
    ),
    *(
        _sum_field(
            f"{term}_mj", "MJ", description, equation, f"{term}_j", _mj,
            f"SUM({{sum:{term}_j}})/1000000",
        )
        for term, description, equation in (
            ("work_rolling", "work of the rolling resistance", "Eq. (12)"),
            ("work_aero", "work of the aerodynamic resistance", "Eq. (13)"),
            ("work_grade", "work of the grade resistance", "Eq. (6)"),
            ("work_inertia", "net work of the inertia force", "Eq. (14)"),
            ("traction_work", "work the powertrain supplies", "Eq. (16)"),
            ("recoverable_work", "work braking could recover", "Eq. (19)"),
        )
    ),
    # the total: Eq. (15)'s traction fuel (traction_fuel_l) + idle + auxiliaries, which
    # are 0 when not given, leaving the paper's figure to the bit
    _sum_field("fuel_l", "L", "fuel, conventional", "Eq. (15) + idle + aux", "total_fuel_l",
               np.asarray, "SUM({sum:total_fuel_l})"),
    _sum_field("fuel_saved_l", "L", "fuel a mild hybrid saves", "Eq. (20)", "fuel_saved_l",
               np.asarray, "SUM({sum:fuel_saved_l})"),
    SummaryField(
        "hybrid_fuel_l", "L", "fuel, mild hybrid", "Eq. (15), (20)", eq.hybrid_fuel_l,
        ("fuel_l", "fuel_saved_l"), "{fuel_l}-{fuel_saved_l}",
    ),
    SummaryField(
        "fuel_l_100km", "L/100 km", "consumption, conventional", "Eq. (17)", _per_100km,
        ("fuel_l", "distance_km"), "IF({distance_km}>0,{fuel_l}*100/{distance_km},NA())",
        phrase="conventional consumption",
    ),
    SummaryField(
        "hybrid_fuel_l_100km", "L/100 km", "consumption, mild hybrid", "Eq. (17)", _per_100km,
        ("hybrid_fuel_l", "distance_km"),
        "IF({distance_km}>0,{hybrid_fuel_l}*100/{distance_km},NA())",
        phrase="mild-hybrid consumption",
    ),
    SummaryField(
        "fuel_saving_pct", "%", "fuel the hybrid saves", "Eq. (20)", _saving_pct,
        ("fuel_saved_l", "fuel_l"), "IF({fuel_l}>0,{fuel_saved_l}/{fuel_l}*100,NA())",
        phrase="mild hybrid's fuel saving",
    ),
    SummaryField(
        "max_force_wheel_n", "N", "largest longitudinal wheel force", "Eq. (1)", _identity,
        ("max:force_wheel_n",), "MAX({max:force_wheel_n})",
    ),
    *PEER_FIELDS,
    *HYBRID_FIELDS,
)  # fmt: skip
"""The figures of a cycle or phase, in the order the tables print them."""

REFERENCE_FIELDS: tuple[SummaryField, ...] = (
    SummaryField("reference_fuel_l_100km", "L/100 km", "reference consumption, conventional"),
    SummaryField(
        "diff_pct", "%", "difference from the reference", "Eq. (18)", eq.difference_pct,
        ("reference_fuel_l_100km", "fuel_l_100km"),
        "({reference_fuel_l_100km}-{fuel_l_100km})/{reference_fuel_l_100km}*100",
    ),
    SummaryField("reference_hybrid_fuel_l_100km", "L/100 km", "reference consumption, hybrid"),
    SummaryField(
        "hybrid_diff_pct", "%", "difference from the hybrid reference", "Eq. (18)",
        eq.difference_pct, ("reference_hybrid_fuel_l_100km", "hybrid_fuel_l_100km"),
        "({reference_hybrid_fuel_l_100km}-{hybrid_fuel_l_100km})"
        "/{reference_hybrid_fuel_l_100km}*100",
    ),
    SummaryField("reference_source", "", "where the reference value comes from"),
    SummaryField(
        "published_fuel_l_100km", "L/100 km", "the source's value for this method, conventional"
    ),
    SummaryField(
        "published_delta_pct", "%", "this tool against the source's value for this method",
        "", delta_pct, ("published_fuel_l_100km", "fuel_l_100km"),
        "({fuel_l_100km}-{published_fuel_l_100km})/{published_fuel_l_100km}*100",
    ),
    SummaryField("published_diff_pct", "%", "the difference from the reference the source printed",
                 "Eq. (18)"),
    SummaryField(
        "published_hybrid_fuel_l_100km", "L/100 km", "the source's value for this method, hybrid"
    ),
    SummaryField(
        "published_hybrid_delta_pct", "%", "this tool against the source's value, hybrid",
        "", delta_pct, ("published_hybrid_fuel_l_100km", "hybrid_fuel_l_100km"),
        "({hybrid_fuel_l_100km}-{published_hybrid_fuel_l_100km})"
        "/{published_hybrid_fuel_l_100km}*100",
    ),
    SummaryField("published_hybrid_diff_pct", "%",
                 "the difference from the hybrid reference the source printed", "Eq. (18)"),
    SummaryField("published_source", "", "where the source printed its values for this method"),
)  # fmt: skip
"""Eq. (18) against the values a scenario gives; the workbook's formulas compute the
differences, the references are values."""

FIGURE_BY_NAME: dict[str, SummaryField] = {f.name: f for f in (*SUMMARY_FIELDS, *REFERENCE_FIELDS)}

SUM_COLUMNS: tuple[str, ...] = tuple(
    dict.fromkeys(
        a.partition(":")[2] for f in SUMMARY_FIELDS for a in f.args if a.startswith("sum:")
    )
)
"""Per-interval columns whose sums make the summary."""

ROW_AGGREGATES: tuple[str, ...] = tuple(
    dict.fromkeys(
        a
        for f in SUMMARY_FIELDS
        for a in f.args
        if a.partition(":")[0] in AGGREGATES and not a.startswith("sum:")
    )
)
"""The other aggregates of the rows the summary reads (``max:col``, ``p95:col``): the
largest wheel force, the peak and 95th percentile of the wheel power."""


ROW_COLUMNS: tuple[str, ...] = tuple(
    dict.fromkeys((*SUM_COLUMNS, *(a.partition(":")[2] for a in ROW_AGGREGATES)))
)
"""Every per-interval column the summary reads (summed, or its largest or 95th percentile)."""


def aggregate(key: str, rows, axis=None):
    """``kind:col``'s value over ``rows`` of the column (``axis`` -1: of each variant of
    a sweep); NaN for no rows, where a sum is 0."""
    kind = key.partition(":")[0]
    rows = np.asarray(rows, dtype=float)
    if rows.shape[-1] == 0:
        return np.zeros(rows.shape[:-1]) if kind == "sum" else np.full(rows.shape[:-1], np.nan)
    return AGGREGATES[kind](rows, axis=axis)
