"""The PDF design-review report: ``<scenario>.pdf``, PDF/A-3b with its inputs attached.

The report reproduces the paper's figures (Sustainability 2023, 15(6), 5344:
Figures 2-6, 10-12 and A1-A4) for the scenario's vehicles and cycles. It is
built in three steps, which :func:`build_pdf` times separately:

1. **figures**: :func:`document` assembles the report's content (numbered
   sections, tables and figures) and lists the figures to draw as jobs;
   :func:`roadload.exporters.figures.draw_all` draws them to SVG, in
   parallel processes when ``workers > 1``;
2. **templating**: the jinja2 templates in the top-level ``templates/``
   folder (``report.html``, which includes ``report.css``; autoescape on,
   undefined variables are errors) turn the content into HTML. The
   template context is documented at the top of ``report.html``;
3. **WeasyPrint** lays the HTML out on A4 pages and writes PDF/A-3b with
   the scenario YAML, every user cycle file and ``summary.csv`` /
   ``summary_phases.csv`` embedded.

The same inputs give the same bytes: every date in the file (the document's
and the attachments') is ``context["build_time"]``, which comes from
``SOURCE_DATE_EPOCH`` when it is set; the figures' SVG is deterministic and
the PDF identifier is a hash of the content.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import math
import numbers
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import jinja2
import numpy as np
import pandas as pd
from markupsafe import Markup, escape

from .. import engine, resources
from ..columns import BY_NAME as COLUMN_BY_NAME
from ..columns import REFERENCE_FIELDS, SUMMARY_FIELDS, model_key
from ..cycles import Cycle, CycleFacts, Phase
from ..naming import safe_name
from ..output import atomic_write_bytes
from ..parameters import (
    BY_NAME as PARAMETER_BY_NAME,
)
from ..parameters import (
    CONSTANT_PARAMETERS,
    GAMMA_MODELS,
    ROLLING_MODELS,
    VEHICLE_PARAMETERS,
    constant_parameters,
    vehicle_parameters,
)
from ..problems import StudyFailure
from ..run import ScenarioResult, StudyResult
from ..units import split_unit
from . import figures as figs
from . import notes
from .tables import csv_text

PDF_VARIANT = "pdf/a-3b"
WORKERS = 2
"""Processes drawing the figures (see benchmarks/bench_pdf.py for the measurement)."""

FIELD_BY_NAME = {f.name: f for f in (*SUMMARY_FIELDS, *REFERENCE_FIELDS)}
DECIMALS = {"L/100 km": 2, "%": 2, "km": 3, "s": 0, "L": 3, "MJ": 3, "N": 0, "kg": 0}
"""Decimals printed for a value by its unit; other numbers get 4 significant digits."""


# -- formatting --------------------------------------------------------------------


def unit_html(unit: str) -> str:
    """A registry unit for print (``m/s2`` -> ``m/s²``); ``-`` stays for dimensionless."""
    return figs.unit_text(unit)


def symbol_html(symbol: str) -> Markup:
    """A registry symbol as HTML: ``F_W,X`` -> F<sub>W,X</sub>, ``eta_ICE`` -> η<sub>ICE</sub>."""
    out = []
    for kind, base, sub, sup in figs.symbol_tokens(symbol):
        if kind == "text":
            out.append(escape(base.replace("-", "\u2212")))
            continue
        if base in figs._GREEK_HTML:
            word = Markup(figs._GREEK_HTML[base])
        elif base in figs._DELTA:
            word = Markup("\u0394<i>{}</i>").format(figs._DELTA[base])
        elif len(base) == 1:
            word = Markup("<i>{}</i>").format(base)
        else:
            word = escape(base)
        if sub:
            word += Markup("<sub>{}</sub>").format(sub)
        if sup:
            word += Markup("<sup>{}</sup>").format(sup)
        out.append(word)
    return Markup('<span class="sym">{}</span>').format(Markup("").join(out))


def fmt(value, unit: str = "") -> str:
    """A number as printed in the report's tables (decimals by unit, '–' for none)."""
    if value is None:
        return "\u2013"
    if isinstance(value, str):
        return value
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if not isinstance(value, numbers.Real):
        return str(value)
    v = float(value)
    if not math.isfinite(v):
        return "\u2013"
    if unit in DECIMALS:
        out = f"{v:.{DECIMALS[unit]}f}"
        return out.lstrip("-") if float(out) == 0 else out
    return f"{v:.4g}"


def fmt_parameter(value: float) -> Markup:
    """A parameter value as in the paper's Table 1: ``1200``, ``0.3``, ``8.8 × 10⁻⁵``."""
    v = float(value)
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e6):
        mant, exp = f"{v:.4e}".split("e")
        mant = mant.rstrip("0").rstrip(".")
        return Markup("{} \u00d7 10<sup>{}</sup>").format(mant, int(exp))
    return Markup(escape(f"{v:.6g}"))


def field_label(name: str) -> tuple[str, str, str]:
    """(label, symbol, unit) of a result column: registry first, else from its name."""
    if name in FIELD_BY_NAME:
        f = FIELD_BY_NAME[name]
        return f.description, "", f.unit
    if name in COLUMN_BY_NAME:
        c = COLUMN_BY_NAME[name]
        return c.description, c.symbol, c.unit
    if name in PARAMETER_BY_NAME:
        p = PARAMETER_BY_NAME[name]
        return p.label, p.symbol, p.unit
    base, unit = split_unit(name)  # a study column in no registry: its name's suffix
    return base.replace("_", " "), "", unit


def _capital(text: str) -> str:
    return text[:1].upper() + text[1:]


# -- the document's content --------------------------------------------------------


@dataclass
class Column:
    """A table column: header label, symbol (registry notation) and unit."""

    label: str
    unit: str = ""
    symbol: str = ""
    numeric: bool = True

    @property
    def symbol_html(self) -> Markup:
        return symbol_html(self.symbol) if self.symbol else Markup("")

    @property
    def unit_html(self) -> str:
        return unit_html(self.unit)


@dataclass
class Table:
    number: int
    anchor: str
    caption: str
    columns: list[Column]
    rows: list[dict]
    """Each ``{"cells": [...], "strong": bool}``; a cell is text or Markup."""
    note: str = ""
    size: str = ""
    """CSS classes: "small" (font size), "keep" (not split across pages)."""


@dataclass
class FigureRef:
    number: int
    anchor: str
    caption: str
    job: tuple[str, dict]
    uri: str = ""
    """Filled once drawn: a data: URI of the SVG."""


@dataclass
class Section:
    number: str
    anchor: str
    title: str
    children: list[Section] = field(default_factory=list)


class _Numbers:
    """Running numbers of the figures and tables, in document order."""

    def __init__(self):
        self.figures: list[FigureRef] = []
        self.tables = 0

    def figure(self, caption: str, name: str, data: dict) -> FigureRef:
        n = len(self.figures) + 1
        ref = FigureRef(n, f"fig-{n}", caption, (name, data))
        self.figures.append(ref)
        return ref

    def table(self, caption: str, columns, rows, note: str = "", size: str = "") -> Table:
        self.tables += 1
        n = self.tables
        # a short table stays on one page; a long one breaks, repeating its header
        keep = "keep" if len(rows) <= 25 else ""
        return Table(n, f"tab-{n}", caption, columns, rows, note, f"{size} {keep}".strip())


def _svg_uri(svg: str) -> str:
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode("utf-8")).decode("ascii")


def _series(table: pd.DataFrame, names, cycle: Cycle) -> dict:
    d = {n: table[n].to_numpy(dtype=float) for n in names}
    d["phases"] = [(p.name, p.start_s, p.end_s) for p in cycle.phases]
    return d


_CYCLE_SERIES = ("time_s", "speed_kmh", "accel_m_s2", "distance_km")
_WORK_SERIES = (
    "time_s",
    "work_rolling_j",
    "work_aero_j",
    "work_grade_j",
    "work_inertia_j",
    "traction_work_j",
    "recoverable_work_j",
)
_CUM_SERIES = (
    "time_s",
    "work_rolling_cum_j",
    "work_aero_cum_j",
    "work_grade_cum_j",
    "work_inertia_cum_j",
    "traction_work_cum_j",
    "recoverable_work_cum_j",
)
_FUEL_SERIES = ("time_s", "distance_km", "fuel_cum_l", "hybrid_fuel_cum_l")


# -- equations ---------------------------------------------------------------------


@dataclass(frozen=True)
class Equation:
    number: str
    tex: str
    where: str
    applies: str = "always"
    """"always", a model name ("speed_linear", ...) or "references"."""


EQUATIONS: tuple[Equation, ...] = (
    Equation(
        "1",
        r"F_{W,X} = R_r + R_a + R_g + \dfrac{W}{g}\,\gamma\,a",
        "longitudinal wheel force; W = m g is the weight, so the inertia term is m \u03b3 a.",
    ),
    Equation(
        "2",
        r"R_r = f_r\,W\,\cos\alpha \approx f_r\,m\,g",
        "rolling resistance; cos \u03b1 = 1 for grades up to 15 %.",
    ),
    Equation(
        "3",
        r"f_r = 0.01\,\left(1 + \dfrac{V}{160}\right)",
        "rolling resistance coefficient from the speed V in km/h.",
        "speed_linear",
    ),
    Equation(
        "4",
        r"f_r = \mu_s + \mu_k\,\dfrac{V}{3.6}",
        "rolling resistance coefficient from static and kinetic coefficients (V in km/h).",
        "static_kinetic",
    ),
    Equation(
        "5",
        r"R_a = \dfrac{1}{2}\,\rho_{air}\,C_D\,A_f\,v^2",
        "aerodynamic resistance in still air, v in m/s.",
        "drag",
    ),
    Equation(
        "RL",
        r"R_r + R_a = f_0 + f_1\,V + f_2\,V^2",
        "road-load (coast-down) coefficients, V in km/h, in place of Eq. (2)-(5); the "
        "rolling resistance is f_0 + f_1 V.",
        "road_load",
    ),
    Equation(
        "6",
        r"R_g = W\,\sin\alpha \approx m\,g\,p",
        "grade resistance; sin \u03b1 = tan \u03b1 = p, the grade as a fraction.",
    ),
    Equation(
        "7",
        r"\gamma = 1.04 + 0.0025\,\left(\xi_0\,\xi_{gb}\right)^2",
        "rotating-mass factor from the overall ratio (final drive \u00d7 gearbox).",
        "gear_ratio",
    ),
    Equation(
        "8",
        r"\gamma = \dfrac{1}{1.02 - \dfrac{5.22}{V}}",
        "rotating-mass factor from the speed V in km/h (used with Eq. (22)).",
        "speed_based",
    ),
    Equation(
        "9",
        r"F_{W,X} = f_r\,W + \dfrac{1}{2}\,\rho_{air}\,C_D\,A_f\,v^2 + p\,W"
        r" + \dfrac{W}{g}\,\gamma\,\dfrac{\mathrm{d}v}{\mathrm{d}t}",
        "Eq. (1) with Eq. (2), (5) and (6); the rolling term is multiplied by sgn(v), "
        "as in Eq. (12).",
    ),
    Equation(
        "10",
        r"G - p = \dfrac{\gamma}{g}\,\dfrac{\mathrm{d}v}{\mathrm{d}t}",
        "the gradeability G each interval requires (column gradeability_required).",
    ),
    Equation(
        "11",
        r"G = \dfrac{F_T - R_a - R_r}{W}",
        "gradeability from the tractive force F_T.",
    ),
    Equation(
        "12",
        r"W_{r,i} = R_{r,i}\,\Delta d_{i,i-1}\,\mathrm{sgn}(v_i)",
        "work of the rolling resistance over interval i; none while the car stands.",
    ),
    Equation(
        "13",
        r"W_{a,i} = R_{a,i}\,\Delta d_{i,i-1}",
        "work of the aerodynamic resistance over interval i.",
    ),
    Equation(
        "14",
        r"W_{i,i} = \dfrac{W}{g}\,\gamma\,\dfrac{\mathrm{d}v}{\mathrm{d}t}\,\Delta d_{i,i-1}",
        "work of the inertia force over interval i (negative while braking).",
    ),
    Equation(
        "6\u00b7\u0394d",
        r"W_{g,i} = R_{g,i}\,\Delta d_{i,i-1}",
        "work of the grade resistance over interval i (zero on a flat cycle).",
    ),
    Equation(
        "15",
        r"Q_i = \dfrac{W_i^{+}\,[\mathrm{MJ}]\cdot 1000}"
        r"{\rho_{fuel}\,\mathrm{GCV}\,\eta_{ICE}\,\eta_{DL}}",
        "fuel [L] burnt over interval i from the work the powertrain supplies, "
        "W\u207a = max(W, 0); \u03c1 in kg/m\u00b3, GCV in MJ/kg.",
    ),
    Equation(
        "16",
        r"W_i = W_{r,i} + W_{a,i} + W_{g,i} + W_{i,i},\qquad W_i^{+} = \max(W_i,\,0)",
        "total work at the wheel over interval i (the paper's Eq. (16) with the grade term).",
    ),
    Equation(
        "17",
        r"Q_{l/100\,km} = Q\cdot\dfrac{100\ [\mathrm{km}]}{d_{cycle}\ [\mathrm{km}]}",
        "consumption over a cycle or phase, Q the fuel summed over its intervals.",
    ),
    Equation(
        "18",
        r"\mathrm{diff} = \dfrac{Q_s - Q_a}{Q_s}\cdot 100\ \%",
        "difference of the estimate Q_a from the reference Q_s; negative when the "
        "estimate is higher.",
        "references",
    ),
    Equation(
        "19",
        r"W_{i,s} = \max\left(-\left(W_{i,i} + W_{r,i} + W_{a,i} + W_{g,i}\right),\,0\right)",
        "work braking could recover over interval i: the inertia work the road loads "
        "do not absorb.",
    ),
    Equation(
        "20",
        r"Q_{i,s} = \dfrac{W_{i,s}\,[\mathrm{MJ}]\cdot 1000}"
        r"{\rho_{fuel}\,\mathrm{GCV}\,\eta_{ICE}\,\eta_{DL}}\,\eta_{ME}\,\eta_{DL}",
        "fuel a mild hybrid saves by reusing the recovered work; hybrid fuel = Q \u2212 Q_s.",
    ),
    Equation(
        "22",
        r"V = \max\left(V_i,\,V_{ref}\right)",
        "the speed Eq. (8) is evaluated at, so \u03b3 stays finite near standstill.",
        "speed_based",
    ),
)
"""The method's equations (the paper's numbers) and when each applies."""


def _applies(eq: Equation, models: set[str], has_references: bool) -> bool:
    if eq.applies == "always":
        return True
    if eq.applies == "references":
        return has_references
    return eq.applies in models


def _conventions() -> list[str]:
    """The discretisation bullets of :mod:`roadload.engine`'s docstring, plus phases."""
    bullets = engine.discretisation_rules()
    phase_doc = " ".join((Phase.__doc__ or "").split("\n\n", 1)[-1].split())
    if phase_doc:
        bullets.append(phase_doc)
    return [b.rstrip(";.") + "." for b in bullets]


# -- assembling the document -------------------------------------------------------


def _vehicle_label(vehicle) -> str:
    return vehicle.name if vehicle.name == vehicle.id else f"{vehicle.name} ({vehicle.id})"


def _summary_table(result: ScenarioResult, num: _Numbers) -> Table:
    s = result.summary
    has_refs = "reference_fuel_l_100km" in s.columns
    names = ["distance_km", "fuel_l_100km", "hybrid_fuel_l_100km", "fuel_saving_pct"]
    if has_refs:
        names += [
            "reference_fuel_l_100km",
            "diff_pct",
            "reference_hybrid_fuel_l_100km",
            "hybrid_diff_pct",
        ]
    columns = [Column("Vehicle", numeric=False), Column("Cycle", numeric=False)]
    for n in names:
        f = FIELD_BY_NAME[n]
        label = _capital(f.description) + (f", {f.equation}" if n.endswith("diff_pct") else "")
        columns.append(Column(label, f.unit))
    rows = []
    for rec in s.to_dict(orient="records"):
        cells = [rec["vehicle"], rec["cycle"]]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in names]
        rows.append({"cells": cells, "strong": False})
    note = ""
    if has_refs:
        sources = sorted({str(x) for x in s["reference_source"] if isinstance(x, str) and x})
        if sources:
            note = "References: " + "; ".join(sources) + "."
    return num.table(
        "Fuel consumption per vehicle and cycle, conventional and mild hybrid.",
        columns,
        rows,
        note,
        size="small" if has_refs else "",
    )


def _phase_table(result: ScenarioResult, vehicle, cycle: Cycle, num: _Numbers) -> Table:
    ph = result.phases
    part = ph[(ph["vehicle"] == vehicle.id) & (ph["cycle"] == cycle.name)]
    whole = result.summary[
        (result.summary["vehicle"] == vehicle.id) & (result.summary["cycle"] == cycle.name)
    ]
    names = [
        "duration_s",
        "distance_km",
        "fuel_l",
        "hybrid_fuel_l",
        "fuel_l_100km",
        "hybrid_fuel_l_100km",
        "fuel_saving_pct",
        "max_force_wheel_n",
    ]
    columns = [Column("Phase", numeric=False), Column("From\u2013to", "s")]
    columns += [
        Column(_capital(FIELD_BY_NAME[n].description), FIELD_BY_NAME[n].unit) for n in names
    ]
    rows = []
    for rec in part.to_dict(orient="records"):
        cells = [rec["phase"], f"{rec['start_s']:g}\u2013{rec['end_s']:g}"]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in names]
        rows.append({"cells": cells, "strong": False})
    for rec in whole.to_dict(orient="records"):
        t0, t1 = float(cycle.time_s[0]), float(cycle.time_s[-1])
        cells = ["whole cycle", f"{t0:g}\u2013{t1:g}"]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in names]
        rows.append({"cells": cells, "strong": True})
    return num.table(
        f"{vehicle.id} on {cycle.name}: consumption per phase and over the whole cycle.",
        columns,
        rows,
        size="small",
    )


def _vehicle_section(result: ScenarioResult, vehicle, num: _Numbers, eq_uris: dict) -> dict:
    params = vehicle_parameters(vehicle)
    fuel = vehicle.fuel
    rows = []
    for p in VEHICLE_PARAMETERS:
        if p.name not in params:
            continue
        label = p.label
        if p.name in ("fuel_density_kg_m3", "gcv_mj_kg"):
            label += f" ({fuel.name})"
        rows.append(
            {
                "cells": [
                    label,
                    symbol_html(p.symbol),
                    unit_html(p.unit),
                    fmt_parameter(params[p.name]),
                    p.equation,
                ],
                "strong": False,
            }
        )
    columns = [
        Column("Parameter", numeric=False),
        Column("Symbol", numeric=False),
        Column("Unit", numeric=False),
        Column("Value"),
        Column("Used in", numeric=False),
    ]
    table = num.table(f"Parameters of {vehicle.id}.", columns, rows)
    rr, rm = model_key(vehicle, "rolling_resistance"), model_key(vehicle, "rotating_masses")
    models = [
        {
            "what": "Rolling resistance",
            "model": rr,
            "description": ROLLING_MODELS[rr],
            "equations": [
                eq_uris[n]
                for n in {"speed_linear": ["3"], "static_kinetic": ["4"], "road_load": ["RL"]}.get(
                    rr, []
                )
            ],
        },
        {
            "what": "Rotating masses",
            "model": rm,
            "description": GAMMA_MODELS[rm],
            "equations": [
                eq_uris[n] for n in {"speed_based": ["8", "22"], "gear_ratio": ["7"]}.get(rm, [])
            ],
        },
    ]
    return {
        "id": vehicle.id,
        "name": vehicle.name,
        "table": table,
        "models": models,
        "fuel": {"name": fuel.name, "source": fuel.source},
    }


def _grade_range(facts: CycleFacts) -> str:
    """The grade range in percent, ``\u22122.00 to 4.00 %``, or ``flat (0 %)``."""
    if facts.grade_min == 0 and facts.grade_max == 0:
        return "flat (0 %)"
    minus = "\u2212"
    low, high = (fmt(g * 100, "%").replace("-", minus) for g in (facts.grade_min, facts.grade_max))
    return f"{low} to {high} %"


def _cycle_info(cycle: Cycle, facts: CycleFacts | None = None) -> dict:
    """A cycle as the report describes it, with the facts of its trace (all text)."""
    facts = facts if facts is not None else cycle.facts()
    return {
        "name": cycle.name,
        "title": cycle.title or cycle.name,
        "regulation": cycle.regulation,
        "source": cycle.source,
        "duration_s": fmt(facts.duration_s, "s"),
        "max_speed": fmt(facts.top_speed_kmh, "") + " " + unit_html("km/h"),
        "samples": facts.samples,
        "distance_km": fmt(facts.distance_km, "km"),
        # + 0.0: a cycle that never brakes has a largest deceleration of -0.0
        "accel": f"{facts.max_accel_m_s2 + 0.0:.2f} {unit_html('m/s2')}",
        "decel": f"{facts.max_decel_m_s2 + 0.0:.2f} {unit_html('m/s2')}",
        "grade": _grade_range(facts),
        "phases": ", ".join(f"{p.name} ({p.start_s:g}\u2013{p.end_s:g} s)" for p in cycle.phases),
        "published_distance_km": (
            fmt(cycle.published_distance_km, "km") if cycle.published_distance_km else ""
        ),
    }


def _problems(result: ScenarioResult, context: dict) -> dict:
    """The summary page's notes: warnings on the inputs, failed studies, stale files."""
    path = result.scenario.path
    return {
        "warnings": [
            {"place": notes.warning_place(w, path), "message": w.message, "code": w.code}
            for w in result.warnings
        ],
        "failed_studies": [notes.failure_text(f) for f in result.failed_studies],
        "stale": [notes.stale_text(e) for e in context.get("stale", [])],
    }


def _fuel_caption(vehicle, cycle: Cycle, paper: str) -> str:
    phases = "phase ends" if len(cycle.phases) > 1 else "end of the cycle"
    detail = (
        f" Left: detail of the first phase ({cycle.phases[0].name}); right: the whole cycle."
        if len(cycle.phases) > 1
        else ""
    )
    return (
        f"Cumulative fuel of {vehicle.id} on {cycle.name}, conventional and mild hybrid, "
        f"with the cumulative fuel and the consumption from the start marked at the "
        f"{phases} ({paper}).{detail}"
    )


def _rows_table(
    df: pd.DataFrame,
    names: list[str],
    caption: str,
    num: _Numbers,
    strong=None,
    units: dict | None = None,
    formats: dict | None = None,
):
    """A table of some columns of a study's rows; ``strong`` marks rows (a boolean array).

    ``units`` gives a column a unit the registry does not know (a solve's target has
    its figure's unit); ``formats`` a column its own formatting function.
    """
    names = [n for n in names if n in df.columns]
    units, formats = units or {}, formats or {}
    columns, units_ = [], []
    for name in names:
        label, symbol, unit = field_label(str(name))
        unit = units.get(name, unit)
        columns.append(
            Column(_capital(label), unit, symbol, pd.api.types.is_numeric_dtype(df[name]))
        )
        units_.append(unit)
    rows = []
    for k, rec in enumerate(df[names].itertuples(index=False)):
        cells = [
            formats[n](v) if n in formats else fmt(v, u)
            for n, v, u in zip(names, rec, units_, strict=True)
        ]
        rows.append({"cells": cells, "strong": bool(strong[k]) if strong is not None else False})
    return num.table(caption, columns, rows, size="small")


_STUDY_FIGURES = (
    "traction_work_mj",
    "recoverable_work_mj",
    "fuel_l_100km",
    "hybrid_fuel_l_100km",
    "fuel_saving_pct",
)
"""Summary columns a study table prints (the CSV beside the report has them all)."""


def _lower(label: str) -> str:
    """A registry label inside a sentence: 'Vehicle mass' -> 'vehicle mass' (not 'GCV')."""
    return label[:1].lower() + label[1:] if label[1:2].islower() else label


def _fact(name: str, value) -> dict:
    return {"name": name, "value": value}


def _sweep_section(study: StudyResult, num: _Numbers) -> dict:
    df, data = study.table, study.data
    column = data["column"]
    label, _, unit = field_label(column)
    xlabel = _capital(label) + (f" [{figs.unit_text(unit)}]" if unit else "")
    derived = [c for c in ("gamma_at_reference_speed", "overall_ratio") if c in df.columns]
    groups = []
    for (vehicle, cycle), part in df.groupby(["vehicle", "cycle"], sort=False):
        groups.append(
            {
                "label": f"{vehicle} / {cycle}",
                "x": part[column].to_numpy(dtype=float),
                "conventional": part["fuel_l_100km"].to_numpy(dtype=float),
                "hybrid": part["hybrid_fuel_l_100km"].to_numpy(dtype=float),
            }
        )
    figure = None
    if len(df[column].unique()) > 1:
        figure = num.figure(
            f"{study.title}: consumption, conventional and mild hybrid, against {_lower(label)}.",
            "study_sweep",
            {"groups": groups, "xlabel": xlabel},
        )
    table = _rows_table(
        df,
        [column, *derived, "vehicle", "cycle", *_STUDY_FIGURES],
        f"{study.title}: figures at each value of {_lower(label)}.",
        num,
        formats={c: (lambda v: f"{v:.3f}") for c in derived},  # Table 2's digits
    )
    vals = data["values"]
    facts = [
        _fact("Field", Markup("<code>{}</code>").format(data["field"])),
        _fact(
            "Values",
            f"{len(vals)}, from {fmt(min(vals), unit)} to {fmt(max(vals), unit)} "
            f"{figs.unit_text(unit)}".strip(),
        ),
        _fact("Vehicles", ", ".join(data["vehicles"])),
        _fact("Cycles", ", ".join(data["cycles"])),
    ]
    skipped = data.get("skipped") or []
    if skipped:  # a field only some vehicles have: the others are left out, and said
        facts.append(_fact("Skipped", "; ".join(f"{s['vehicle']}: {s['reason']}" for s in skipped)))
    if derived:
        facts.append(
            _fact(
                "Extra columns",
                "gamma at the reference speed (Eq. 8) and the "
                "overall ratio that gives it (Eq. 23), as in the paper's Table 2",
            )
        )
    return {"figures": [figure] if figure else [], "tables": [table], "facts": facts}


def _solve_section(study: StudyResult, num: _Numbers) -> dict:
    df, data = study.table, study.data
    column, figure_name = data["column"], data["figure"]
    label, _, unit = field_label(column)
    flabel, _, funit = field_label(figure_name)
    target = data["target"]
    target_text = (
        f"{flabel} of {target['vehicle']} ({field_label(target['figure'])[0]}) = "
        f"{fmt(target['value'], funit)} {funit}"
        if "vehicle" in target
        else f"{fmt(target['value'], funit)} {funit}"
    )
    solution = float(data["solution"])
    xlabel = _capital(label) + (f" [{figs.unit_text(unit)}]" if unit else "")
    figure = num.figure(
        f"{study.title}: {flabel} of {data['vehicle']} against {_lower(label)}, the target and the "
        f"solution {column} = {solution:.1f} {unit}.",
        "study_lines",
        {
            "x": df[column].to_numpy(dtype=float),
            "y": {figure_name: df[figure_name].to_numpy(dtype=float)},
            "xlabel": xlabel,
            "solution": round(solution, 1),
            "levels": [{"label": "target", "value": float(target["value"])}],
        },
    )
    facts = [
        _fact("Field", Markup("<code>{}</code> of {}").format(data["field"], data["vehicle"])),
        _fact("Cycle", data["cycle"]),
        _fact("Condition", f"{flabel} = {target_text}"),
        _fact("Bounds", f"{fmt(data['bounds'][0], unit)} to {fmt(data['bounds'][1], unit)} {unit}"),
        _fact("Solution", Markup("<strong>{} {}</strong>").format(f"{solution:.1f}", unit)),
    ]
    if "published_value" in data:
        facts += [
            _fact(
                "Published value",
                f"{data['published_value']:g} {unit} "
                f"({data.get('published_source') or 'as quoted by the scenario'})",
            ),
            _fact(
                "Difference",
                f"{data['difference']:+.1f} {unit} "
                f"({data['difference_pct']:+.2f} % by Eq. (18), the published value as reference)",
            ),
        ]
    compare = []
    at = data["figures_at_solution"]
    other = data.get("target_vehicle_figures")
    names = [
        "fuel_l_100km",
        "hybrid_fuel_l_100km",
        "traction_work_mj",
        "recoverable_work_mj",
        "fuel_saving_pct",
    ]
    cols = [
        Column("Figure", numeric=False),
        Column("Unit", numeric=False),
        Column(f"{data['vehicle']} at {solution:.1f} {unit}"),
    ]
    if other:
        cols.append(Column(f"{target['vehicle']} (target)"))
    rows = []
    for n in names:
        lab, _, u = field_label(n)
        cells = [_capital(lab), figs.unit_text(u), fmt(at[n], u)]
        if other:
            cells.append(fmt(other[n], u))
        rows.append({"cells": cells, "strong": n == figure_name})
    compare = num.table(f"{study.title}: figures at the solution.", cols, rows, size="small")
    table = _rows_table(
        df,
        [column, figure_name, "target", "difference"],
        f"{study.title}: {flabel} around the solution (bold).",
        num,
        strong=df["is_solution"].to_numpy() if "is_solution" in df else None,
        units={"target": funit, "difference": funit},
        formats={
            column: lambda v: f"{v:.1f}",
            figure_name: lambda v: f"{v:.4f}",
            "target": lambda v: f"{v:.4f}",
            "difference": lambda v: f"{v:+.4f}",
        },
    )
    return {"figures": [figure], "tables": [compare, table], "facts": facts}


def _models_section(study: StudyResult, num: _Numbers) -> dict:
    df = study.table
    table = _rows_table(
        df,
        [
            "vehicle",
            "cycle",
            "rolling_resistance",
            "rotating_masses",
            "work_rolling_mj",
            *_STUDY_FIGURES,
        ],
        f"{study.title}: the same vehicle under each model.",
        num,
    )
    facts = [
        _fact("Vehicles", ", ".join(study.data["vehicles"])),
        _fact("Cycles", ", ".join(study.data["cycles"])),
    ]
    figures_ = []
    series, of = study.series, study.data.get("series_of")
    if series is not None and of:
        # one figure per model family that varies: Figures 15-16 (rolling), 18 (inertia)
        for family, column, paper in (
            ("rolling_resistance", "force_rolling_n", "Figures 15-16"),
            ("rotating_masses", "force_inertia_n", "Figure 18"),
        ):
            variants = list(dict.fromkeys(series[family]))
            if len(variants) < 2:
                continue
            other = "rotating_masses" if family == "rolling_resistance" else "rolling_resistance"
            keep = series[other] == series[other].iloc[0]
            label, _, _ = field_label(column)
            lines = [
                {"label": v, "y": series.loc[keep & (series[family] == v), column].to_numpy()}
                for v in variants
            ]
            t = series.loc[keep & (series[family] == variants[0]), "time_s"].to_numpy()
            figures_.append(
                num.figure(
                    f"{study.title}: {_lower(label)} of {of['vehicle']} on {of['cycle']} under "
                    f"each model (as the paper's {paper}).",
                    "study_series",
                    {"t": t, "lines": lines, "ylabel": figs.axis_label(column, _capital(label))},
                )
            )
    return {"figures": figures_, "tables": [table], "facts": facts}


def _compare_section(study: StudyResult, num: _Numbers) -> dict:
    df, data = study.table, study.data
    figures_ = []
    for sig in data["signals"]:
        label, symbol, unit = field_label("fuel_cum_l" if sig == "fuel_l" else sig)
        suffix = "_smoothed" if f"{sig}_engine_smoothed" in df else ""
        smooth = f", moving average over {data['smoothing_samples']} samples" if suffix else ""
        figures_.append(
            num.figure(
                f"{study.title}: {label} of {data['vehicle']} on {data['cycle']}, backward-facing "
                f"against the reference{smooth}.",
                "study_series",
                {
                    "t": df["time_s"].to_numpy(dtype=float),
                    "lines": [
                        {
                            "label": "backward-facing (roadload)",
                            "y": df[f"{sig}_engine{suffix}"].to_numpy(dtype=float),
                        },
                        {
                            "label": data.get("source") or "reference",
                            "y": df[f"{sig}_reference{suffix}"].to_numpy(dtype=float),
                        },
                    ],
                    "ylabel": figs.axis_label(
                        sig if sig != "fuel_l" else "fuel_cum_l", _capital(label)
                    ),
                },
            )
        )
    cols = [
        Column("Signal", numeric=False),
        Column("Unit", numeric=False),
        Column("Mean difference"),
        Column("RMS difference"),
        Column("Largest |difference|"),
        Column("at", "s"),
        Column("Total", numeric=False),
        Column("Engine"),
        Column("Reference"),
        Column("Difference", "%", "diff"),
    ]
    rows = []
    for sig, st in data["statistics"].items():
        label, _, unit = field_label("fuel_cum_l" if sig == "fuel_l" else sig)
        rows.append(
            {
                "cells": [
                    _capital(label),
                    figs.unit_text(unit),
                    fmt(st["mean_difference"]),
                    fmt(st["rms_difference"]),
                    fmt(st["max_abs_difference"]),
                    fmt(st["max_abs_difference_time_s"], "s"),
                    st["total"],
                    fmt(st["engine_total"]),
                    fmt(st["reference_total"]),
                    fmt(st["diff_pct"], "%"),
                ],
                "strong": False,
            }
        )
    table = num.table(
        f"{study.title}: differences, backward-facing minus reference, and Eq. (18) for "
        "the totals.",
        cols,
        rows,
        size="small",
    )
    facts = [
        _fact("Vehicle", data["vehicle"]),
        _fact("Cycle", data["cycle"]),
        _fact("Reference file", Markup("<code>{}</code>").format(data["file"])),
    ]
    if data.get("source"):
        facts.append(_fact("Source", data["source"]))
    return {"figures": figures_, "tables": [table], "facts": facts}


_STUDY_SECTIONS = {
    "sweep": _sweep_section,
    "solve": _solve_section,
    "models": _models_section,
    "compare": _compare_section,
}


def _study_section(study: StudyResult, index: int, num: _Numbers) -> dict:
    """The report's section of one study, by its kind; other kinds get a generic one."""
    build = _STUDY_SECTIONS.get(study.kind)
    if build is not None and _has_expected_data(study):
        parts = build(study, num)
    else:
        parts = _generic_study(study, num)
    return {
        "id": study.id,
        "title": study.title,
        "kind": study.kind,
        "failed": False,
        "internal": False,
        "reason": "",
        **parts,
    }


def _failed_study_section(failure: StudyFailure) -> dict:
    """A study that could not run: its place in the Studies section, with the reason."""
    name = failure.title or failure.id or failure.label
    return {
        "id": failure.id or failure.label,
        "title": f"{name} (could not run)",
        "kind": failure.kind or "",
        "failed": True,
        "internal": failure.internal,
        "reason": notes.failure_text(failure),
        "facts": [],
        "figures": [],
        "tables": [],
    }


def _has_expected_data(study: StudyResult) -> bool:
    needed = {
        "sweep": ("column", "values", "vehicles", "cycles"),
        "solve": ("column", "figure", "target", "solution", "figures_at_solution", "bounds"),
        "models": ("vehicles", "cycles"),
        "compare": ("signals", "statistics", "vehicle", "cycle", "file"),
    }[study.kind]
    return all(k in study.data for k in needed)


def _generic_study(study: StudyResult, num: _Numbers) -> dict:
    """A study of unknown shape: its rows (at most 60) and its scalar details."""
    df = study.table
    solution = _solution_value(study)
    first = df.columns[0] if len(df.columns) else None
    strong = None
    if solution is not None and first is not None and pd.api.types.is_numeric_dtype(df[first]):
        strong = np.isclose(df[first].to_numpy(dtype=float), solution, rtol=1e-9, atol=1e-12)
    table = _rows_table(
        df.head(60), list(df.columns), f"{study.title}: the study's rows.", num, strong=strong
    )
    figure = None
    ys = [c for c in ("fuel_l_100km", "hybrid_fuel_l_100km") if c in df.columns]
    if first is not None and ys and pd.api.types.is_numeric_dtype(df[first]) and len(df) > 1:
        label, _, unit = field_label(str(first))
        xlabel = _capital(label) + (f" [{figs.unit_text(unit)}]" if unit else "")
        figure = num.figure(
            f"{study.title}: consumption against {label}."
            + (
                f" The dashed line marks the solution, {solution:g} {unit}.".replace(" .", ".")
                if solution is not None
                else ""
            ),
            "study_lines",
            {
                "x": df[first].to_numpy(dtype=float),
                "y": {c: df[c].to_numpy(dtype=float) for c in ys},
                "xlabel": xlabel,
                "solution": solution,
                "levels": [],
            },
        )
    facts = [_fact(d["name"], d["value"]) for d in _details(study.data)]
    return {"figures": [figure] if figure else [], "tables": [table], "facts": facts}


def _solution_value(study: StudyResult) -> float | None:
    """The study's solution as a number on its first column (kind "solve")."""
    if study.kind != "solve":
        return None
    sol = study.data.get("solution")
    if isinstance(sol, numbers.Real) and not isinstance(sol, bool):
        return float(sol)
    if isinstance(sol, dict):
        first = str(study.table.columns[0]) if len(study.table.columns) else ""
        if isinstance(sol.get(first), numbers.Real):
            return float(sol[first])
        for v in sol.values():
            if isinstance(v, numbers.Real) and not isinstance(v, bool):
                return float(v)
    return None


def _details(data: dict) -> list[dict]:
    """The scalar entries of a study's data (nested mappings one level deep)."""
    out = []
    for key, value in data.items():
        items = value.items() if isinstance(value, dict) else [("", value)]
        for sub, v in items:
            name = f"{key}.{sub}" if sub else str(key)
            if isinstance(v, list | tuple | dict):
                text = f"({len(v)} entries)" if len(v) > 8 else json.dumps(v, default=str)
            else:
                text = fmt(v, field_label(name.rsplit(".", 1)[-1])[2])
            out.append({"name": name, "value": text})
    return out


def document(result: ScenarioResult, context: dict) -> tuple[dict, list[FigureRef]]:
    """The template context of ``report.html`` and the figures it shows (not yet drawn)."""
    sc = result.scenario
    num = _Numbers()
    main, others = sc.cycles[0], sc.cycles[1:]
    built: datetime = context["build_time"].astimezone(UTC)
    has_refs = "reference_fuel_l_100km" in result.summary.columns
    models = {model_key(v, "rolling_resistance") for v in sc.vehicles}
    models |= {model_key(v, "rotating_masses") for v in sc.vehicles}
    models |= {model_key(v, "road_terms") for v in sc.vehicles}

    # 4. method: the equation images (drawn with the other figures)
    equations = []
    eq_refs: dict[str, FigureRef] = {}
    for eq in EQUATIONS:
        if not _applies(eq, models, has_refs):
            continue
        ref = FigureRef(0, "", "", ("equation", {"tex": eq.tex}))
        eq_refs[eq.number] = ref
        equations.append({"number": eq.number, "image": ref, "where": eq.where})

    # 2. summary
    summary_table = _summary_table(result, num)
    panels = []
    vehicles = [v.id for v in sc.vehicles]
    for cycle in sc.cycles:
        groups = [p.name for p in cycle.phases]
        multi = len(groups) > 1
        conv, hyb = [], []
        for vid in vehicles:
            ph = result.phases[
                (result.phases["vehicle"] == vid) & (result.phases["cycle"] == cycle.name)
            ]
            sm = result.summary[
                (result.summary["vehicle"] == vid) & (result.summary["cycle"] == cycle.name)
            ]
            c = list(ph["fuel_l_100km"]) + (list(sm["fuel_l_100km"]) if multi else [])
            h = list(ph["hybrid_fuel_l_100km"]) + (list(sm["hybrid_fuel_l_100km"]) if multi else [])
            conv.append(c)
            hyb.append(h)
        panels.append(
            {
                "title": cycle.name,
                "groups": groups + (["whole cycle"] if multi else []),
                "conventional": conv,
                "hybrid": hyb,
            }
        )
    phase_figure = num.figure(
        "Consumption per phase and over the whole cycle, by cycle and vehicle: conventional "
        "(solid) and mild hybrid (hatched).",
        "phase_bars",
        {"panels": panels, "vehicles": vehicles},
    )

    # 3. vehicles
    eq_by_number = {n: r for n, r in eq_refs.items()}
    vehicle_sections = [_vehicle_section(result, v, num, eq_by_number) for v in sc.vehicles]
    constants = constant_parameters(sc.constants)
    constants_table = num.table(
        "Constants of the scenario.",
        [
            Column("Constant", numeric=False),
            Column("Symbol", numeric=False),
            Column("Unit", numeric=False),
            Column("Value"),
            Column("Used in", numeric=False),
        ],
        [
            {
                "cells": [
                    p.label,
                    symbol_html(p.symbol),
                    unit_html(p.unit),
                    fmt_parameter(constants[p.name]),
                    p.equation,
                ],
                "strong": False,
            }
            for p in CONSTANT_PARAMETERS
        ],
    )

    # 5. the main cycle
    any_table = result.table(sc.vehicles[0].id, main.name)
    main_cycle_figs = {
        "speed_accel": num.figure(
            f"{main.title or main.name}: speed and acceleration vs time (the paper's Figure 2).",
            "speed_accel",
            _series(any_table, _CYCLE_SERIES, main),
        ),
        "speed_distance": num.figure(
            f"{main.title or main.name}: speed and distance travelled vs time "
            "(the paper's Figure 3).",
            "speed_distance",
            _series(any_table, _CYCLE_SERIES, main),
        ),
    }
    main_vehicles = []
    for v in sc.vehicles:
        t = result.table(v.id, main.name)
        main_vehicles.append(
            {
                "id": v.id,
                "name": v.name,
                "phase_table": _phase_table(result, v, main, num),
                "work_loads": num.figure(
                    f"{v.id} on {main.name}: work of each road load per interval "
                    "(the paper's Figure 4). Top: inertia; bottom: rolling resistance, "
                    "aerodynamic drag and grade.",
                    "work_loads",
                    _series(t, _WORK_SERIES, main),
                ),
                "work_split": num.figure(
                    f"{v.id} on {main.name}: unrecoverable (traction) vs potentially "
                    "recoverable work per interval (the paper's Figure 5).",
                    "work_split",
                    _series(t, _WORK_SERIES, main),
                ),
                "work_cumulative": num.figure(
                    f"{v.id} on {main.name}: cumulative work, traction and recoverable, "
                    "with each road load's share (the paper's Figure 6).",
                    "work_cumulative",
                    _series(t, _CUM_SERIES, main),
                ),
                "wheel_force": num.figure(
                    f"{v.id} on {main.name}: longitudinal wheel force (the paper's Figure 10).",
                    "wheel_force",
                    _series(t, ("time_s", "force_wheel_n"), main),
                ),
                "fuel": num.figure(
                    _fuel_caption(v, main, "the paper's Figures 11 and 12"),
                    "fuel_cumulative",
                    _series(t, _FUEL_SERIES, main),
                ),
            }
        )

    # 6. studies
    studies = [
        _failed_study_section(s) if isinstance(s, StudyFailure) else _study_section(s, i, num)
        for i, s in enumerate(notes.ordered_studies(result))
    ]

    # 7. appendix: the other cycles
    appendix = []
    for k, cycle in enumerate(others):
        entries = []
        # an appendix cycle's table and two figures fit on one page; the first cycle
        # shares its page with the section's introduction, so its figures are lower
        fuel_in, force_in = (2.2, 1.45) if k == 0 else (2.75, 1.9)
        for v in sc.vehicles:
            t = result.table(v.id, cycle.name)
            entries.append(
                {
                    "id": v.id,
                    "name": v.name,
                    "phase_table": _phase_table(result, v, cycle, num),
                    "fuel": num.figure(
                        _fuel_caption(v, cycle, f"as the paper's Figure A{k + 1}")
                        if k < 4
                        else _fuel_caption(v, cycle, "as the paper's Figures A1-A4"),
                        "fuel_cumulative",
                        {**_series(t, _FUEL_SERIES, cycle), "height_in": fuel_in},
                    ),
                    "wheel_force": num.figure(
                        f"{v.id} on {cycle.name}: longitudinal wheel force.",
                        "wheel_force",
                        {**_series(t, ("time_s", "force_wheel_n"), cycle), "height_in": force_in},
                    ),
                }
            )
        appendix.append(
            {"cycle": _cycle_info(cycle, result.cycle_facts.get(cycle.name)), "vehicles": entries}
        )

    # table of contents
    sections = [
        Section("1", "sec-1", "Report and inputs"),
        Section("2", "sec-2", "Summary"),
        Section(
            "3",
            "sec-3",
            "Vehicles",
            [
                Section(f"3.{i + 1}", f"sec-3-{i + 1}", _vehicle_label(v))
                for i, v in enumerate(sc.vehicles)
            ]
            + [Section(f"3.{len(sc.vehicles) + 1}", "sec-3-c", "Constants")],
        ),
        Section(
            "4",
            "sec-4",
            "Method",
            [
                Section("4.1", "sec-4-1", "Equations"),
                Section("4.2", "sec-4-2", "Discretisation"),
            ],
        ),
        Section(
            "5",
            "sec-5",
            f"Main cycle: {main.title or main.name}",
            [Section("5.1", "sec-5-1", "The cycle")]
            + [
                Section(f"5.{i + 2}", f"sec-5-{i + 2}", _vehicle_label(v))
                for i, v in enumerate(sc.vehicles)
            ],
        ),
        Section(
            "6",
            "sec-6",
            "Studies",
            [Section(f"6.{i + 1}", f"sec-6-{i + 1}", s["title"]) for i, s in enumerate(studies)],
        ),
        Section(
            "7",
            "sec-7",
            "Appendix: other cycles",
            [
                Section(f"7.{i + 1}", f"sec-7-{i + 1}", a["cycle"]["title"])
                for i, a in enumerate(appendix)
            ],
        ),
    ]

    ctx = {
        "scenario": {"id": sc.id, "title": sc.title, "description": sc.spec.description},
        "tool": {"name": "roadload", "version": context["version"]},
        "built": built.strftime("%Y-%m-%d %H:%M:%S UTC"),
        "built_iso": built.strftime("%Y-%m-%dT%H:%M:%SZ"),
        "inputs": [{"file": i["file"], "sha256": i["sha256"]} for i in context["inputs"]],
        "attachments": [],
        "sections": sections,
        "summary": {
            "table": summary_table,
            "phase_figure": phase_figure,
            "has_references": has_refs,
            "n_vehicles": len(sc.vehicles),
            "n_cycles": len(sc.cycles),
        },
        "vehicles": vehicle_sections,
        "constants_table": constants_table,
        "method": {"equations": equations, "conventions": _conventions()},
        "main": {
            "cycle": _cycle_info(main, result.cycle_facts.get(main.name)),
            "figures": main_cycle_figs,
            "vehicles": main_vehicles,
        },
        "studies": studies,
        "appendix": appendix,
        "problems": _problems(result, context),
    }
    return ctx, [*num.figures, *eq_refs.values()]


# -- attachments -------------------------------------------------------------------


@dataclass(frozen=True)
class Embedded:
    name: str
    data: bytes
    description: str
    relationship: str

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.data).hexdigest()


def attachments(result: ScenarioResult, context: dict) -> list[Embedded]:
    """The files the PDF carries: the scenario YAML, user cycle files, the two summaries."""
    out = []
    for item in context["inputs"]:
        data = Path(item["path"]).read_bytes()
        what = "scenario file" if len(out) == 0 else "user cycle file"
        out.append(Embedded(item["file"], data, f"{what} (SHA-256 {item['sha256']})", "Source"))
    if not out:  # a scenario parsed from text, not read from a file
        name = f"{safe_name(result.scenario.id)}.yaml"
        out.append(Embedded(name, result.scenario.text.encode("utf-8"), "scenario file", "Source"))
    for name, df, what in (
        ("summary.csv", result.summary, "summary per vehicle and cycle"),
        ("summary_phases.csv", result.phases, "summary per vehicle, cycle and phase"),
    ):
        out.append(Embedded(name, csv_text(df).encode("utf-8"), what, "Data"))
    return out


# -- rendering ---------------------------------------------------------------------


def environment() -> jinja2.Environment:
    """The jinja2 environment of the report templates (autoescape, StrictUndefined)."""
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(resources.data_dir("templates"))),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )


def render_html(ctx: dict) -> str:
    """The report's HTML from its template context (see ``templates/report.html``)."""
    return environment().get_template("report.html").render(ctx)


def html_to_pdf(html: str, embedded: list[Embedded], build_time: datetime) -> bytes:
    """Lay out the HTML with WeasyPrint and write PDF/A-3b with the files embedded."""
    import weasyprint

    when = build_time.astimezone(UTC).replace(tzinfo=None)
    files = [
        weasyprint.Attachment(
            file_obj=io.BytesIO(e.data),
            name=e.name,
            description=e.description,
            created=when,
            modified=when,
            relationship=e.relationship,
        )
        for e in embedded
    ]
    doc = weasyprint.HTML(string=html, base_url=str(resources.data_dir("templates")))
    return doc.write_pdf(pdf_variant=PDF_VARIANT, attachments=files, finisher=_unique_af)


def _unique_af(document, pdf) -> None:
    """List each attachment once in the catalog's /AF (WeasyPrint 70 adds each twice)."""
    af = pdf.catalog.get("AF")
    if af:
        unique = list(dict.fromkeys(af))
        af.clear()
        af.extend(unique)


def build_pdf(
    result: ScenarioResult,
    context: dict,
    workers: int | None = None,
    timings: dict | None = None,
) -> bytes:
    """The report's PDF bytes; ``timings`` (if given) receives the seconds of each step.

    ``workers``: processes drawing the figures (default :data:`WORKERS`, read at call
    time, so that a batch's worker processes can set it to 1).
    """
    workers = WORKERS if workers is None else workers
    t0 = time.perf_counter()
    ctx, refs = document(result, context)
    svgs = figs.draw_all([r.job for r in refs], workers=workers)
    for ref, svg in zip(refs, svgs, strict=True):
        ref.uri = _svg_uri(svg)
    t1 = time.perf_counter()
    embedded = attachments(result, context)
    ctx["attachments"] = [
        {"name": e.name, "description": e.description, "size": len(e.data), "sha256": e.sha256}
        for e in embedded
    ]
    html = render_html(ctx)
    t2 = time.perf_counter()
    pdf = html_to_pdf(html, embedded, context["build_time"])
    t3 = time.perf_counter()
    if timings is not None:
        timings.update(figures=t1 - t0, templating=t2 - t1, weasyprint=t3 - t2, total=t3 - t0)
    return pdf


def write_pdf(result: ScenarioResult, folder: Path, context: dict) -> list[Path]:
    """Write ``folder/<scenario id>.pdf`` (temporary file, then renamed into place)."""
    path = Path(folder) / f"{safe_name(result.scenario.id)}.pdf"
    atomic_write_bytes(path, build_pdf(result, context))
    return [path]
