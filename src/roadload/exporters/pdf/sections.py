"""One builder per section of the report: each returns its part of the context.

:func:`document` calls them in reading order and has :mod:`.numbering` number
the result; no builder numbers anything. Vehicles are read from the run's
result (:class:`~roadload.resolved.VehicleInputs`), models and their equations
from the registry (:mod:`roadload.models`), the method's own equations and
rules from :mod:`roadload.method`.
"""

from __future__ import annotations

from datetime import UTC, datetime

import pandas as pd

from ... import method as method_
from ...cycles import Cycle, CycleFacts
from ...models import ASPECTS, Equation, Model
from ...problems import StudyFailure
from ...resolved import VehicleInputs, constant_rows
from ...run import ScenarioResult
from .. import figures as figs
from .. import notes
from . import context as c
from .format import FIELD_BY_NAME, capital, fmt, fmt_parameter, symbol_html, unit_html
from .numbering import number
from .studies import failed_study_section, study_section


def _vehicle_label(vehicle: VehicleInputs) -> str:
    return vehicle.name if vehicle.name == vehicle.id else f"{vehicle.name} ({vehicle.id})"


def _series(name: str, table: pd.DataFrame, cycle: Cycle, **extra) -> tuple[str, dict]:
    """The job of a time-trace figure: the columns it declares it draws, and the phases."""
    d = {n: table[n].to_numpy(dtype=float) for n in figs.DRAWS[name]}
    d["phases"] = [(p.name, p.start_s, p.end_s) for p in cycle.phases]
    return name, {**d, **extra}


# -- equations ----------------------------------------------------------------------


class Equations:
    """The equation images of a report, one per equation, shared by every place showing it."""

    def __init__(self):
        self.images: dict[str, c.EquationImage] = {}

    def image(self, eq: Equation) -> c.EquationImage:
        if eq.number not in self.images:
            self.images[eq.number] = c.EquationImage(("equation", {"tex": eq.tex}))
        return self.images[eq.number]


def used_models(result: ScenarioResult) -> list[Model]:
    """Every model some vehicle uses, in registry order (by aspect)."""
    used = {id(m): m for v in result.vehicles.values() for m in v.models.values()}
    order = {a: k for k, a in enumerate(ASPECTS)}
    return sorted(used.values(), key=lambda m: order[m.aspect])


def equation_list(models: list[Model], has_references: bool) -> list[Equation]:
    """The method's equations, each aspect's model equations after the one they refine."""
    out: list[Equation] = []
    for eq in method_.EQUATIONS:
        if eq.number in method_.REFERENCE_EQUATIONS and not has_references:
            continue
        out.append(eq)
        for aspect, after in method_.MODEL_EQUATIONS_AFTER.items():
            if after == eq.number:
                for m in models:
                    if m.aspect == aspect:
                        out.extend(e for e in m.equations if e not in out)
    return out


def method_section(result: ScenarioResult, eqs: Equations, has_refs: bool) -> c.MethodSection:
    entries = tuple(
        c.EquationEntry(e.number, eqs.image(e), e.where)
        for e in equation_list(used_models(result), has_refs)
    )
    return c.MethodSection(
        c.Heading("Method", 1),
        c.Heading("Equations", 2),
        entries,
        c.Heading("Discretisation", 2),
        tuple(method_.conventions()),
    )


# -- summary ------------------------------------------------------------------------


def _summary_table(result: ScenarioResult) -> c.Table:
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
    columns = [c.column("Vehicle", numeric=False), c.column("Cycle", numeric=False)]
    for n in names:
        f = FIELD_BY_NAME[n]
        label = capital(f.description) + (f", {f.equation}" if n.endswith("diff_pct") else "")
        columns.append(c.column(label, f.unit))
    rows = []
    for rec in s.to_dict(orient="records"):
        cells = [rec["vehicle"], rec["cycle"]]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in names]
        rows.append(c.Row(tuple(cells), False))
    note = ""
    if has_refs:
        sources = sorted({str(x) for x in s["reference_source"] if isinstance(x, str) and x})
        if sources:
            note = "References: " + "; ".join(sources) + "."
    return c.table(
        "Fuel consumption per vehicle and cycle, conventional and mild hybrid.",
        columns,
        rows,
        note,
        size="small" if has_refs else "",
    )


def _phase_figure(result: ScenarioResult) -> c.Figure:
    panels = []
    vehicles = list(result.vehicles)
    ph, sm = result.phases, result.summary
    for cycle in result.scenario.cycles:
        groups = [p.name for p in cycle.phases]
        multi = len(groups) > 1
        conv, hyb = [], []
        for vid in vehicles:
            p = ph[(ph["vehicle"] == vid) & (ph["cycle"] == cycle.name)]
            s = sm[(sm["vehicle"] == vid) & (sm["cycle"] == cycle.name)]
            conv.append(list(p["fuel_l_100km"]) + (list(s["fuel_l_100km"]) if multi else []))
            hyb.append(
                list(p["hybrid_fuel_l_100km"]) + (list(s["hybrid_fuel_l_100km"]) if multi else [])
            )
        panels.append(
            {
                "title": cycle.name,
                "groups": groups + (["whole cycle"] if multi else []),
                "conventional": conv,
                "hybrid": hyb,
            }
        )
    return c.Figure(
        "Consumption per phase and over the whole cycle, by cycle and vehicle: conventional "
        "(solid) and mild hybrid (hatched).",
        ("phase_bars", {"panels": panels, "vehicles": vehicles}),
    )


def problems(result: ScenarioResult, context: dict) -> c.Problems:
    """The summary page's notes: warnings on the inputs, failed studies, stale files."""
    path = result.scenario.path
    return c.Problems(
        tuple(c.WarningNote(notes.warning_place(w, path), w.message) for w in result.warnings),
        tuple(notes.failure_text(f) for f in result.failed_studies),
        tuple(notes.stale_text(e) for e in context.get("stale", [])),
    )


def summary_section(result: ScenarioResult, context: dict) -> c.SummarySection:
    return c.SummarySection(
        c.Heading("Summary", 1),
        problems(result, context),
        _summary_table(result),
        _phase_figure(result),
        "reference_fuel_l_100km" in result.summary.columns,
        len(result.vehicles),
        len(result.scenario.cycles),
    )


# -- vehicles -----------------------------------------------------------------------

_PARAMETER_COLUMNS = (
    c.column("Parameter", numeric=False),
    c.column("Symbol", numeric=False),
    c.column("Unit", numeric=False),
    c.column("Value"),
    c.column("Used in", numeric=False),
)


def _parameter_row(label: str, p, value: float) -> c.Row:
    cells = (label, symbol_html(p.symbol), unit_html(p.unit), fmt_parameter(value), p.equation)
    return c.Row(cells, False)


def vehicle_section(vehicle: VehicleInputs, eqs: Equations) -> c.VehicleSection:
    rows = []
    for p, value in vehicle.rows():
        label = p.label
        if p.name in ("fuel_density_kg_m3", "gcv_mj_kg"):
            label += f" ({vehicle.fuel_name})"
        rows.append(_parameter_row(label, p, value))
    table = c.table(f"Parameters of {vehicle.id}.", _PARAMETER_COLUMNS, rows)
    models, seen = [], set()
    for aspect in ASPECTS:  # every model the vehicle uses, with its equations
        m = vehicle.models.get(aspect)
        if m is None or id(m) in seen:
            continue
        seen.add(id(m))
        images = tuple(eqs.image(e) for e in m.equations)
        models.append(c.ModelInfo(ASPECTS[m.aspect].title, m.name, m.summary, images))
    return c.VehicleSection(
        c.Heading(_vehicle_label(vehicle), 2),
        vehicle.id,
        vehicle.name,
        table,
        tuple(models),
        c.Fuel(vehicle.fuel_name, vehicle.fuel_source),
    )


def vehicles_section(result: ScenarioResult, eqs: Equations) -> c.VehiclesSection:
    constants = c.table(
        "Constants of the scenario.",
        (
            c.column("Constant", numeric=False),
            *_PARAMETER_COLUMNS[1:],
        ),
        [_parameter_row(p.label, p, v) for p, v in constant_rows(result.constants)],
    )
    return c.VehiclesSection(
        c.Heading("Vehicles", 1),
        tuple(vehicle_section(v, eqs) for v in result.vehicles.values()),
        c.ConstantsSection(c.Heading("Constants", 2), constants),
    )


# -- cycles -------------------------------------------------------------------------


def _grade_range(facts: CycleFacts) -> str:
    """The grade range in percent, ``\u22122.00 to 4.00 %``, or ``flat (0 %)``."""
    if facts.grade_min == 0 and facts.grade_max == 0:
        return "flat (0 %)"
    minus = "\u2212"
    low, high = (fmt(g * 100, "%").replace("-", minus) for g in (facts.grade_min, facts.grade_max))
    return f"{low} to {high} %"


def cycle_info(cycle: Cycle, facts: CycleFacts | None = None) -> c.CycleInfo:
    """A cycle as the report describes it, with the facts of its trace (all text)."""
    facts = facts if facts is not None else cycle.facts()
    return c.CycleInfo(
        name=cycle.name,
        title=cycle.title or cycle.name,
        regulation=cycle.regulation,
        source=cycle.source,
        duration_s=fmt(facts.duration_s, "s"),
        samples=facts.samples,
        distance_km=fmt(facts.distance_km, "km"),
        published_distance_km=(
            fmt(cycle.published_distance_km, "km") if cycle.published_distance_km else ""
        ),
        max_speed=fmt(facts.top_speed_kmh, "") + " " + unit_html("km/h"),
        # + 0.0: a cycle that never brakes has a largest deceleration of -0.0
        accel=f"{facts.max_accel_m_s2 + 0.0:.2f} {unit_html('m/s2')}",
        decel=f"{facts.max_decel_m_s2 + 0.0:.2f} {unit_html('m/s2')}",
        grade=_grade_range(facts),
        phases=", ".join(f"{p.name} ({p.start_s:g}\u2013{p.end_s:g} s)" for p in cycle.phases),
    )


_PHASE_FIELDS = (
    "duration_s",
    "distance_km",
    "fuel_l",
    "hybrid_fuel_l",
    "fuel_l_100km",
    "hybrid_fuel_l_100km",
    "fuel_saving_pct",
    "max_force_wheel_n",
)


def phase_table(result: ScenarioResult, vehicle: VehicleInputs, cycle: Cycle) -> c.Table:
    ph, sm = result.phases, result.summary
    part = ph[(ph["vehicle"] == vehicle.id) & (ph["cycle"] == cycle.name)]
    whole = sm[(sm["vehicle"] == vehicle.id) & (sm["cycle"] == cycle.name)]
    columns = [c.column("Phase", numeric=False), c.column("From\u2013to", "s")]
    columns += [
        c.column(capital(FIELD_BY_NAME[n].description), FIELD_BY_NAME[n].unit)
        for n in _PHASE_FIELDS
    ]
    rows = []
    for rec in part.to_dict(orient="records"):
        cells = [rec["phase"], f"{rec['start_s']:g}\u2013{rec['end_s']:g}"]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in _PHASE_FIELDS]
        rows.append(c.Row(tuple(cells), False))
    for rec in whole.to_dict(orient="records"):
        t0, t1 = float(cycle.time_s[0]), float(cycle.time_s[-1])
        cells = ["whole cycle", f"{t0:g}\u2013{t1:g}"]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in _PHASE_FIELDS]
        rows.append(c.Row(tuple(cells), True))
    return c.table(
        f"{vehicle.id} on {cycle.name}: consumption per phase and over the whole cycle.",
        columns,
        rows,
        size="small",
    )


def _fuel_caption(vehicle: VehicleInputs, cycle: Cycle, paper: str) -> str:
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


def _main_vehicle(result: ScenarioResult, v: VehicleInputs, main: Cycle) -> c.MainVehicle:
    t = result.table(v.id, main.name)
    on = f"{v.id} on {main.name}"
    return c.MainVehicle(
        c.Heading(_vehicle_label(v), 2),
        v.id,
        v.name,
        phase_table(result, v, main),
        c.Figure(
            f"{on}: work of each road load per interval (the paper's Figure 4). Top: inertia; "
            "bottom: rolling resistance, aerodynamic drag and grade.",
            _series("work_loads", t, main),
        ),
        c.Figure(
            f"{on}: unrecoverable (traction) vs potentially recoverable work per interval "
            "(the paper's Figure 5).",
            _series("work_split", t, main),
        ),
        c.Figure(
            f"{on}: cumulative work, traction and recoverable, with each road load's share "
            "(the paper's Figure 6).",
            _series("work_cumulative", t, main),
        ),
        c.Figure(
            f"{on}: longitudinal wheel force (the paper's Figure 10).",
            _series("wheel_force", t, main),
        ),
        c.Figure(
            _fuel_caption(v, main, "the paper's Figures 11 and 12"),
            _series("fuel_cumulative", t, main),
        ),
    )


def main_section(result: ScenarioResult) -> c.MainSection:
    main = result.scenario.cycles[0]
    title = main.title or main.name
    any_table = result.table(next(iter(result.vehicles)), main.name)
    return c.MainSection(
        c.Heading(f"Main cycle: {title}", 1),
        c.Heading("The cycle", 2),
        cycle_info(main, result.cycle_facts.get(main.name)),
        c.Figure(
            f"{title}: speed and acceleration vs time (the paper's Figure 2).",
            _series("speed_accel", any_table, main),
        ),
        c.Figure(
            f"{title}: speed and distance travelled vs time (the paper's Figure 3).",
            _series("speed_distance", any_table, main),
        ),
        tuple(_main_vehicle(result, v, main) for v in result.vehicles.values()),
    )


def _appendix_cycle(result: ScenarioResult, k: int, cycle: Cycle) -> c.AppendixCycle:
    # an appendix cycle's table and two figures fit on one page; the first cycle
    # shares its page with the section's introduction, so its figures are lower
    fuel_in, force_in = (2.2, 1.45) if k == 0 else (2.75, 1.9)
    paper = f"as the paper's Figure A{k + 1}" if k < 4 else "as the paper's Figures A1-A4"
    entries = []
    for v in result.vehicles.values():
        t = result.table(v.id, cycle.name)
        entries.append(
            c.AppendixVehicle(
                v.id,
                v.name,
                phase_table(result, v, cycle),
                c.Figure(
                    _fuel_caption(v, cycle, paper),
                    _series("fuel_cumulative", t, cycle, height_in=fuel_in),
                ),
                c.Figure(
                    f"{v.id} on {cycle.name}: longitudinal wheel force.",
                    _series("wheel_force", t, cycle, height_in=force_in),
                ),
            )
        )
    info = cycle_info(cycle, result.cycle_facts.get(cycle.name))
    return c.AppendixCycle(c.Heading(info.title, 2), info, tuple(entries))


def appendix_section(result: ScenarioResult) -> c.AppendixSection:
    others = result.scenario.cycles[1:]
    return c.AppendixSection(
        c.Heading("Appendix: other cycles", 1),
        tuple(_appendix_cycle(result, k, cycle) for k, cycle in enumerate(others)),
    )


def studies_section(result: ScenarioResult) -> c.StudiesSection:
    studies = tuple(
        failed_study_section(s) if isinstance(s, StudyFailure) else study_section(s)
        for s in notes.ordered_studies(result)
    )
    return c.StudiesSection(c.Heading("Studies", 1), studies, bool(result.failed_studies))


def inputs_section(context: dict, attachments=()) -> c.InputsSection:
    inputs = tuple(c.InputFile(i["file"], i["sha256"]) for i in context["inputs"])
    return c.InputsSection(c.Heading("Report and inputs", 1), inputs, tuple(attachments))


# -- the document -------------------------------------------------------------------


def document(
    result: ScenarioResult, context: dict, attachments=()
) -> tuple[c.Report, list[c.Figure | c.EquationImage]]:
    """The template's context, numbered, and the figures and equations it shows (not drawn)."""
    from .numbering import drawables

    sc = result.scenario
    built: datetime = context["build_time"].astimezone(UTC)
    has_refs = "reference_fuel_l_100km" in result.summary.columns
    eqs = Equations()
    report = c.Report(
        scenario=c.ScenarioInfo(sc.id, sc.title, sc.description),
        tool=c.Tool("roadload", context["version"]),
        built=built.strftime("%Y-%m-%d %H:%M:%S UTC"),
        built_iso=built.strftime("%Y-%m-%dT%H:%M:%SZ"),
        contents=(),
        inputs=inputs_section(context, attachments),
        summary=summary_section(result, context),
        vehicles=vehicles_section(result, eqs),
        method=method_section(result, eqs, has_refs),
        main=main_section(result),
        studies=studies_section(result),
        appendix=appendix_section(result),
    )
    report = number(report)
    return report, drawables(report)
