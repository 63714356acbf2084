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
from ...study_results import SolveResult
from .. import figures as figs
from .. import notes
from . import context as c
from . import hybrid
from .combined import combined_table
from .format import FIELD_BY_NAME, capital, fmt, fmt_entered, symbol_html, unit_html
from .numbering import number
from .studies import failed_study_section, solve_headline, study_section
from .variants import parameter_comparison, variants_section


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
    names = ["distance_km", "fuel_l_100km", "hybrid_fuel_l_100km", "fuel_saving_pct"]
    if hybrid.any_battery(result):  # beside the hybrid's: the figure without borrowed energy
        names.insert(3, "cs_hybrid_fuel_l_100km")
    columns = [c.column("Vehicle", numeric=False), c.column("Cycle", numeric=False)]
    for n in names:
        f = FIELD_BY_NAME[n]
        columns.append(c.column(capital(f.description), f.unit))
    rows = []
    for rec in s.to_dict(orient="records"):
        cells = [vehicle_name(result, rec["vehicle"]), rec["cycle"]]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in names]
        rows.append(c.Row(tuple(cells), False))
    return c.table(
        "Fuel consumption per vehicle and cycle, conventional and mild hybrid.",
        columns,
        rows,
        " ".join(filter(None, (phase_note(s), hybrid.summary_note(result)))),
    )


def vehicle_name(result: ScenarioResult, vid: str) -> str:
    """A vehicle's name (its id when it has none): what tables and headings print."""
    v = result.vehicles.get(vid)
    return v.name if v is not None else vid


_COMPARED = (
    ("conventional", "fuel_l_100km", "published_fuel_l_100km", "published_delta_pct",
     "reference_fuel_l_100km", "diff_pct", "published_diff_pct"),
    ("mild hybrid", "hybrid_fuel_l_100km", "published_hybrid_fuel_l_100km",
     "published_hybrid_delta_pct", "reference_hybrid_fuel_l_100km", "hybrid_diff_pct",
     "published_hybrid_diff_pct"),
)  # fmt: skip


def _sources(s: pd.DataFrame, column: str) -> list[str]:
    if column not in s.columns:
        return []
    return sorted({str(x) for x in s[column] if isinstance(x, str) and x})


def comparison_table(result: ScenarioResult) -> tuple[c.Table, ...]:
    """The source's value | this tool | Δ, beside Eq. (18) against the other model."""
    s = result.summary
    if "reference_fuel_l_100km" not in s.columns and "published_fuel_l_100km" not in s.columns:
        return ()
    s = s.reindex(columns=[*s.columns, *(n for row in _COMPARED for n in row[1:] if n not in s)])
    s = s[s["reference_fuel_l_100km"].notna() | s["published_fuel_l_100km"].notna()]
    if s.empty:
        return ()
    u = "L/100 km"
    columns = [
        c.column("Vehicle", numeric=False),
        c.column("Cycle", numeric=False),
        c.column("Consumption", numeric=False),
        c.column("Source's value (this method)", u),
        c.column("This tool", u),
        c.column("Δ this tool vs source", "%"),
        c.column("Other model (reference)", u),
        c.column("Eq. (18), this tool", "%"),
        c.column("Eq. (18), source printed", "%"),
    ]
    rows = []
    for rec in s.to_dict(orient="records"):
        for kind, ours, pub, delta, ref, diff, pdiff in _COMPARED:
            cells = [vehicle_name(result, rec["vehicle"]), rec["cycle"], kind]
            cells += [fmt(rec[pub], u), fmt(rec[ours], u), _signed(rec[delta])]
            cells += [fmt(rec[ref], u), _signed(rec[diff]), _signed(rec[pdiff])]
            rows.append(c.Row(tuple(cells), False))
    notes_ = []
    if src := _sources(s, "published_source"):
        notes_.append("Source's value: " + "; ".join(src) + ".")
    if src := _sources(s, "reference_source"):
        notes_.append("Other model: " + "; ".join(src) + ".")
    notes_.append(
        "Δ = (this tool − source) / source · 100; Eq. (18) = (reference − "
        "estimate) / reference · 100, negative when the estimate is higher. '–': "
        "not given."
    )
    return (
        c.table(
            "This tool against the values its source printed for the same method, and both "
            "against the other model (Eq. (18)).",
            columns,
            rows,
            " ".join(notes_),
            size="small",
        ),
    )


def _signed(value) -> str:
    text = fmt(value, "%")
    return text if text.startswith(("-", "\u2013")) or text == "0.00" else "+" + text


NEGATIVE_NOTE = (
    "A negative mild-hybrid value or a saving above 100 % is not an error: the method credits "
    "the recovered braking energy to the interval where it is recovered (Eq. (20)), so a "
    "phase that recovers more than it burns (a descent, a stop) has a negative hybrid "
    "consumption and the cumulative hybrid fuel falls there. The whole cycle's values, and "
    "the values from the start, are what a hybrid would burn."
)


def phase_note(table: pd.DataFrame) -> str:
    """The note a table of phases needs when a hybrid value is negative or a saving > 100 %."""
    odd = False
    for name in ("hybrid_fuel_l_100km", "hybrid_fuel_l"):
        if name in table.columns:
            odd |= bool((table[name].round(6) < 0).any())
    if "fuel_saving_pct" in table.columns:
        odd |= bool((table["fuel_saving_pct"] > 100.0 + 1e-9).any())
    return NEGATIVE_NOTE if odd else ""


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
    note = " " + NEGATIVE_NOTE if phase_note(ph) else ""
    names = [vehicle_name(result, v) for v in vehicles]
    return c.Figure(
        "Consumption per phase and over the whole cycle, by cycle and vehicle: conventional "
        "(solid) and mild hybrid (hatched)." + note,
        ("phase_bars", {"panels": panels, "vehicles": names}),
    )


def problems(result: ScenarioResult, context: dict) -> c.Problems:
    """The summary page's notes: warnings on the inputs, failed studies, stale files."""
    path = result.scenario.path
    return c.Problems(
        tuple(c.WarningNote(notes.warning_place(w, path), w.message) for w in result.warnings),
        tuple(notes.failure_text(f) for f in result.failed_studies),
        tuple(notes.stale_text(e) for e in context.get("stale", [])),
    )


_PEER_NAMES = ("co2_g_km", "fuel_economy_mpg_us", "fuel_economy_mpg_uk")
"""CO2 and fuel economy: one table (a page's width holds six figures beside the lead)."""
_ENERGY_NAMES = (
    "wheel_energy_kwh_100km",
    "fuel_energy_kwh_100km",
    "max_wheel_power_kw",
    "p95_wheel_power_kw",
    "wheel_energy_mj_tkm",
)
_LOAD_NAMES = (
    "traction_fuel_l",
    "idle_fuel_l",
    "auxiliary_fuel_l",
    "fuel_l",
    "traction_fuel_l_100km",
    "fuel_l_100km",
)


def _figures_table(result: ScenarioResult, names, caption: str, lead: str) -> c.Table:
    """A table of some summary figures, one row per vehicle and cycle."""
    columns = [c.column("Vehicle", numeric=False), c.column("Cycle", numeric=False)]
    columns += [
        c.column(capital(FIELD_BY_NAME[n].description), FIELD_BY_NAME[n].unit) for n in names
    ]
    rows = []
    for rec in result.summary.to_dict(orient="records"):
        cells = [vehicle_name(result, rec["vehicle"]), rec["cycle"]]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in names]
        rows.append(c.Row(tuple(cells), False))
    return c.table(caption, columns, rows, lead=lead)


def peer_tables(result: ScenarioResult) -> tuple[c.Table, ...]:
    """The figures in the units peers quote; the fuel by its use where a vehicle has idle or
    auxiliary loads (none: the paper's traction fuel is the whole)."""
    s = result.summary
    energy = list(_ENERGY_NAMES)
    if (s["wheel_energy_payload_mj_tkm"] > 0).any():
        energy.append("wheel_energy_payload_mj_tkm")
    out = [
        _figures_table(
            result,
            _PEER_NAMES,
            "The conventional vehicle in the units peers quote: tank-to-wheel CO2 from the "
            "fuel's factor, and fuel economy in US and UK miles per gallon.",
            "gives the figures peers quote: CO2 from the fuel's tank-to-wheel factor and fuel "
            "economy in US and UK miles per gallon",
        ),
        _figures_table(
            result,
            energy,
            "Energy per distance at the wheels and in the fuel, the power the powertrain must "
            "deliver (its peak and 95th percentile over the cycle), and energy per tonne-km.",
            "gives the energy per 100 km at the wheels and in the fuel, the peak and 95th "
            "percentile of the wheel power, and the energy per tonne-km",
        ),
    ]
    if ((s["idle_fuel_l"] > 0) | (s["auxiliary_fuel_l"] > 0)).any():
        out.append(
            _figures_table(
                result,
                _LOAD_NAMES,
                "The fuel by its use: traction (the paper's Eq. (15)), idling at standstill "
                "and the auxiliary load; the consumption is their total.",
                "splits the fuel into traction (the paper's Eq. (15)), idling at standstill "
                "and the auxiliary load; the consumption figures above are their total",
            )
        )
    return tuple(out)


def summary_section(result: ScenarioResult, context: dict) -> c.SummarySection:
    headlines = tuple(solve_headline(s) for s in result.studies if isinstance(s, SolveResult))
    return c.SummarySection(
        c.Heading("Summary", 1),
        problems(result, context),
        _summary_table(result),
        hybrid.hybrid_limits(result),
        comparison_table(result),
        peer_tables(result),
        headlines,
        _phase_figure(result),
        "reference_fuel_l_100km" in result.summary.columns,
        len(result.vehicles),
        len(result.scenario.cycles),
        combined_table(result),
    )


# -- vehicles -----------------------------------------------------------------------

_PARAMETER_COLUMNS = (
    c.column("Parameter", numeric=False),
    c.column("Symbol", numeric=False),
    c.column("Unit", numeric=False),
    c.column("Value"),
    c.column("Used in", numeric=False),
)


def _parameter_row(label: str, p, value: float, entered: str | None = None) -> c.Row:
    cells = (label, symbol_html(p.symbol), unit_html(p.unit), fmt_entered(value, entered))
    return c.Row((*cells, p.equation), False)


def vehicle_section(vehicle: VehicleInputs, eqs: Equations) -> c.VehicleSection:
    rows = []
    for p, value in vehicle.rows():
        label = p.label
        if p.name in ("fuel_density_kg_m3", "gcv_mj_kg"):
            label += f" ({vehicle.fuel_name})"
        rows.append(_parameter_row(label, p, value, vehicle.entered.get(p.name)))
    table = c.table(f"Parameters of {vehicle.name}.", _PARAMETER_COLUMNS, rows)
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
        c.Fuel(vehicle.fuel_name, vehicle.fuel_source, vehicle.fuel_co2_source),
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
    comparison = parameter_comparison(result)
    return c.VehiclesSection(
        c.Heading("Vehicles", 1),
        () if comparison else tuple(vehicle_section(v, eqs) for v in result.vehicles.values()),
        comparison,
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


_PHASE_FIELDS = (  # the duration is in the From-to column: the table fits the page width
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
    names = list(_PHASE_FIELDS)
    if hybrid.has_battery(vehicle):  # beside the hybrid's; each phase books its own balance
        names.insert(5, "cs_hybrid_fuel_l_100km")
    columns += [
        c.column(capital(FIELD_BY_NAME[n].description), FIELD_BY_NAME[n].unit) for n in names
    ]
    columns.append(c.column("Mild hybrid from the start", "L/100 km"))
    rows = []
    fuel = part["hybrid_fuel_l"].cumsum().to_numpy(dtype=float)
    dist = part["distance_km"].cumsum().to_numpy(dtype=float)
    for k, rec in enumerate(part.to_dict(orient="records")):
        cells = [rec["phase"], f"{rec['start_s']:g}\u2013{rec['end_s']:g}"]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in names]
        cells.append(fmt(fuel[k] / dist[k] * 100.0 if dist[k] > 0 else None, "L/100 km"))
        rows.append(c.Row(tuple(cells), False))
    for rec in whole.to_dict(orient="records"):
        t0, t1 = float(cycle.time_s[0]), float(cycle.time_s[-1])
        cells = ["whole cycle", f"{t0:g}\u2013{t1:g}"]
        cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in names]
        cells.append(fmt(rec["hybrid_fuel_l_100km"], "L/100 km"))
        rows.append(c.Row(tuple(cells), True))
    return c.table(
        f"{vehicle.name} on {cycle.name}: consumption per phase and over the whole cycle.",
        columns,
        rows,
        " ".join(filter(None, (phase_note(part), hybrid.phase_note(vehicle)))),
        size="small",
    )


def _falls(table: pd.DataFrame) -> bool:
    """The cumulative hybrid fuel falls somewhere (recovered energy credited, Eq. (20))."""
    y = table["hybrid_fuel_cum_l"].to_numpy(dtype=float)
    return bool(y.size > 1 and (y[1:] - y[:-1]).min() < -1e-6)


def _fuel_caption(vehicle: VehicleInputs, cycle: Cycle, paper: str, table: pd.DataFrame) -> str:
    phases = "phase ends" if len(cycle.phases) > 1 else "end of the cycle"
    detail = (
        f" Left: detail of the first phase ({cycle.phases[0].name}); right: the whole cycle."
        if len(cycle.phases) > 1
        else ""
    )
    falls = (
        " The mild hybrid's curve falls where more braking energy is recovered than fuel "
        "burnt: the method credits the recovered energy to the interval where it is "
        "recovered (Eq. (20))."
        if _falls(table)
        else ""
    )
    return (
        f"Cumulative fuel of {vehicle.name} on {cycle.name}, conventional and mild hybrid, "
        f"with the cumulative fuel and the consumption from the start marked at the "
        f"{phases} ({paper}).{detail}{falls}"
    )


def _main_vehicle(result: ScenarioResult, v: VehicleInputs, main: Cycle) -> c.MainVehicle:
    t = result.table(v.id, main.name)
    on = f"{v.name} on {main.name}"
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
            _fuel_caption(v, main, "the paper's Figures 11 and 12", t),
            _series("fuel_cumulative", t, main),
        ),
        hybrid.battery_figure(v, main, _series("battery_energy", t, main)),
    )


def _trace_words(table: pd.DataFrame) -> str:
    """What a cycle's speed figure draws: the grade only where the cycle has one."""
    graded = bool((table["grade"] != 0).any())
    return "speed, acceleration and grade" if graded else "speed and acceleration"


def main_section(result: ScenarioResult) -> c.MainSection:
    main = result.scenario.cycles[0]
    title = main.title or main.name
    any_table = result.table(next(iter(result.vehicles)), main.name)
    return c.MainSection(
        c.Heading(f"Main cycle: {title}", 1),
        c.Heading("The cycle", 2),
        cycle_info(main, result.cycle_facts.get(main.name)),
        c.Figure(
            f"{title}: {_trace_words(any_table)} vs time (the paper's Figure 2).",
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
                    _fuel_caption(v, cycle, paper, t),
                    _series("fuel_cumulative", t, cycle, height_in=fuel_in),
                ),
                c.Figure(
                    f"{v.name} on {cycle.name}: longitudinal wheel force.",
                    _series("wheel_force", t, cycle, height_in=force_in),
                ),
            )
        )
    info = cycle_info(cycle, result.cycle_facts.get(cycle.name))
    t = result.table(next(iter(result.vehicles)), cycle.name)
    speed = c.Figure(
        f"{info.title}: {_trace_words(t)} vs time.",
        _series("speed_accel", t, cycle, height_in=2.4),
    )
    return c.AppendixCycle(c.Heading(info.title, 2), info, speed, tuple(entries))


def appendix_section(result: ScenarioResult) -> tuple[c.AppendixSection, ...]:
    """The appendix of the other cycles, or none for a single cycle."""
    others = result.scenario.cycles[1:]
    if not others:
        return ()
    return (
        c.AppendixSection(
            c.Heading("Appendix: other cycles", 1),
            tuple(_appendix_cycle(result, k, cycle) for k, cycle in enumerate(others)),
        ),
    )


def studies_section(result: ScenarioResult) -> tuple[c.StudiesSection, ...]:
    """The Studies section, or none: a scenario without studies has no page for them."""
    names = {vid: v.name for vid, v in result.vehicles.items()}
    studies = tuple(
        failed_study_section(s) if isinstance(s, StudyFailure) else study_section(s, names)
        for s in notes.ordered_studies(result)
    )
    if not studies:
        return ()
    return (c.StudiesSection(c.Heading("Studies", 1), studies, bool(result.failed_studies)),)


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
        variants=variants_section(result),
        vehicles=vehicles_section(result, eqs),
        method=method_section(result, eqs, has_refs),
        main=main_section(result),
        studies=studies_section(result),
        appendix=appendix_section(result),
    )
    report = number(report)
    return report, drawables(report)
