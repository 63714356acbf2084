"""The comparison of a scenario's vehicles (``result.variants``): one section, one table.

With several vehicles the report compares them with the baseline (the
scenario's ``baseline:`` or its first vehicle): :func:`variants_section` gives
the differences of the key figures on every cycle and an overlay of the main
cycle's cumulative fuel and wheel force, :func:`parameter_comparison` the one
parameter table that marks, per vehicle, the fields that differ from the
baseline (in place of one near-identical table per vehicle).
"""

from __future__ import annotations

import pandas as pd
from markupsafe import Markup

from ...models import ASPECTS, PARAMETER_BY_NAME
from ...resolved import VehicleInputs
from ...run import ScenarioResult
from . import context as c
from .format import FIELD_BY_NAME, capital, fmt, fmt_entered, symbol_html, unit_html
from .hybrid import any_battery

_FIGURES = ("fuel_l_100km", "hybrid_fuel_l_100km", "fuel_saving_pct")


def differs_text(names: tuple[str, ...]) -> str:
    """What a vehicle changes against the baseline, in words."""
    out = []
    for n in names:
        if n.startswith("model:"):
            aspect = n.split(":", 1)[1]
            title = ASPECTS[aspect].title if aspect in ASPECTS else aspect
            out.append(f"{title.lower()} model")
        elif n in PARAMETER_BY_NAME:
            out.append(PARAMETER_BY_NAME[n].label.lower())
        else:
            out.append(n)
    return ", ".join(out) or "nothing: the same inputs as the baseline"


def _delta(value, unit: str) -> str:
    text = fmt(value, unit)
    return text if text.startswith(("-", "\u2013")) or float(text) == 0 else "+" + text


def _with_cs(result: ScenarioResult, table: pd.DataFrame) -> pd.DataFrame:
    """The variants' table with the charge-sustaining consumption and its Δ (a battery's)."""
    cs = "cs_hybrid_fuel_l_100km"
    by = result.summary.set_index(["vehicle", "cycle"])[cs]
    pairs = zip(table["vehicle"], table["cycle"], strict=True)
    table = table.assign(**{cs: [float(by[p]) for p in pairs]})
    base = table[table["vehicle"] == result.variants.baseline].set_index("cycle")[cs]
    ref = table["cycle"].map(base)
    return table.assign(**{f"delta_{cs}_pct": (table[cs] - ref) / ref.abs() * 100.0})


def delta_table(result: ScenarioResult) -> c.Table:
    var = result.variants
    names = {vid: v.name for vid, v in result.vehicles.items()}
    columns = [c.column("Cycle", numeric=False), c.column("Vehicle", numeric=False)]
    shown, table = _FIGURES, var.table
    if any_battery(result):  # beside the hybrid's: the figure without borrowed energy
        shown, table = (
            (*_FIGURES[:2], "cs_hybrid_fuel_l_100km", _FIGURES[2]),
            _with_cs(result, table),
        )
    for n in shown:
        f = FIELD_BY_NAME[n]
        columns.append(c.column(capital(f.description), f.unit))
        columns.append(c.column("\u0394", "%" if f.unit != "%" else "pt"))
    rows = []
    order = {cy.name: k for k, cy in enumerate(result.scenario.cycles)}
    vorder = {vid: k for k, vid in enumerate(result.vehicles)}
    recs = sorted(
        table.to_dict(orient="records"),
        key=lambda r: (order.get(r["cycle"], 0), vorder.get(r["vehicle"], 0)),
    )
    for rec in recs:
        base = rec["vehicle"] == var.baseline
        cells = [rec["cycle"], names.get(rec["vehicle"], rec["vehicle"])]
        for n in shown:
            unit = FIELD_BY_NAME[n].unit
            cells.append(fmt(rec[n], unit))
            key = f"delta_{n}" if unit == "%" else f"delta_{n}_pct"
            cells.append("baseline" if base else _delta(rec[key], "%"))
        rows.append(c.Row(tuple(cells), base))
    return c.table(
        f"Each vehicle against the baseline, {names[var.baseline]}, on every cycle: "
        "consumption and the difference \u0394 from the baseline's on the same cycle.",
        columns,
        rows,
        "\u0394 = (vehicle \u2212 baseline) / baseline \u00b7 100; for the saving, "
        "vehicle \u2212 baseline in percentage points (pt).",
        size="small",
    )


def overlay_figure(result: ScenarioResult) -> c.Figure:
    var = result.variants
    main = result.scenario.cycles[0]
    lines = []
    for vid, v in result.vehicles.items():
        t = result.table(vid, main.name)
        lines.append(
            {
                "label": v.name,
                "baseline": vid == var.baseline,
                "fuel_cum_l": t["fuel_cum_l"].to_numpy(dtype=float),
                "hybrid_fuel_cum_l": t["hybrid_fuel_cum_l"].to_numpy(dtype=float),
                "force_wheel_n": t["force_wheel_n"].to_numpy(dtype=float),
            }
        )
    t = result.table(var.baseline, main.name)["time_s"].to_numpy(dtype=float)
    title = main.title or main.name
    return c.Figure(
        f"Every vehicle on {title}: cumulative fuel, conventional (solid) and mild hybrid "
        "(dashed); the baseline's longitudinal wheel force; each vehicle's wheel force minus "
        "the baseline's (curves that would coincide are told apart there).",
        (
            "variants_overlay",
            {"t": t, "lines": lines, "phases": [(p.name, p.start_s, p.end_s) for p in main.phases]},
        ),
    )


def variants_section(result: ScenarioResult) -> tuple[c.VariantsSection, ...]:
    """The comparison section, or none for a single vehicle."""
    var = result.variants
    if var is None:
        return ()
    base = result.vehicles[var.baseline]
    return (
        c.VariantsSection(
            c.Heading("Variants compared", 1),
            base.name,
            base.id,
            tuple(
                c.Fact(v.name, differs_text(var.differs.get(vid, ())))
                for vid, v in result.vehicles.items()
                if vid != var.baseline
            ),
            delta_table(result),
            overlay_figure(result),
        ),
    )


_COLUMNS = (
    c.column("Parameter", numeric=False),
    c.column("Symbol", numeric=False),
    c.column("Unit", numeric=False),
)


def _model_rows(vehicles: list[VehicleInputs], base: VehicleInputs) -> list[c.Row]:
    rows = []
    for aspect in ASPECTS:
        if not any(aspect in v.models for v in vehicles):
            continue
        cells: list = [capital(ASPECTS[aspect].title.lower()) + " model", "", ""]
        for v in vehicles:
            m = v.models.get(aspect)
            name = m.name if m is not None else "\u2013"
            other = getattr(base.models.get(aspect), "name", None)
            cells.append(
                _marked(Markup("<code>{}</code>").format(name), v is not base and name != other)
            )
        rows.append(c.Row(tuple(cells), False))
    fuel = ["Fuel", "", ""]
    fuel += [
        _marked(v.fuel_name, v is not base and v.fuel_name != base.fuel_name) for v in vehicles
    ]
    rows.append(c.Row(tuple(fuel), False))
    return rows


def _marked(text, differs: bool) -> Markup:
    if differs:
        return Markup('<span class="differs">{}\u00a0\u25c6</span>').format(text)
    return Markup("{}").format(text)


def parameter_comparison(result: ScenarioResult) -> tuple[c.Table, ...]:
    """One table of every vehicle's parameters, the values that differ from the baseline marked."""
    var = result.variants
    if var is None:
        return ()
    vehicles = list(result.vehicles.values())
    base = result.vehicles[var.baseline]
    labels = {}
    for v in vehicles:
        for p, _ in v.rows():
            labels.setdefault(p.name, p)
    columns = [*_COLUMNS]
    for v in vehicles:
        columns.append(c.column(v.name + (" (baseline)" if v is base else "")))
    rows = []
    for name, p in labels.items():
        cells: list = [p.label, symbol_html(p.symbol), unit_html(p.unit)]
        for v in vehicles:
            value = v.parameters.get(name)
            text = fmt_entered(value, v.entered.get(name)) if value is not None else "\u2013"
            cells.append(_marked(text, v is not base and name in var.differs.get(v.id, ())))
        rows.append(c.Row(tuple(cells), False))
    rows += _model_rows(vehicles, base)
    return (
        c.table(
            f"Parameters of every vehicle; \u25c6 marks a value that differs from the "
            f"baseline, {base.name}.",
            columns,
            rows,
            "Ids: " + ", ".join(f"{v.name} = {v.id}" for v in vehicles) + ".",
            size="small",
        ),
    )
