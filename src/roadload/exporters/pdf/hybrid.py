"""The report's figures of the mild hybrid with limits (issue 12).

Only a vehicle whose recovery model is not the paper's (``capped``: a
``recovery_power_kw``; ``battery``: a battery too) gets any of this: a table of
its hybrid consumption beside the charge-sustaining one with the battery's
balance, one sentence per cycle on what the battery did and which limit was
active for how long, and (with a battery) the battery's energy over the main
cycle. With the paper's ``unlimited`` model nothing here appears.
"""

from __future__ import annotations

from ...cycles import Cycle
from ...resolved import VehicleInputs
from ...run import ScenarioResult
from . import context as c
from .format import FIELD_BY_NAME, capital, fmt

J_PER_KWH = 3.6e6
MJ_PER_KWH = 3.6

LIMITED = ("capped", "battery")
"""The recovery models with a limit: the report states what each limit did."""


def recovery_model(vehicle: VehicleInputs) -> str:
    """The vehicle's recovery model's name (``unlimited``: the paper's)."""
    m = vehicle.models.get("recovery")
    return m.name if m is not None else "unlimited"


def has_limits(vehicle: VehicleInputs) -> bool:
    return recovery_model(vehicle) in LIMITED


def has_battery(vehicle: VehicleInputs) -> bool:
    return recovery_model(vehicle) == "battery"


def any_battery(result: ScenarioResult) -> bool:
    return any(has_battery(v) for v in result.vehicles.values())


def _parameter(vehicle: VehicleInputs, name: str) -> float:
    return float(vehicle.parameters[name])


def _pct(part: float, whole: float) -> str:
    """A share in percent as a reviewer reads it: ``38 %``, ``4.5 %``."""
    p = part / whole * 100.0 if whole > 0 else 0.0
    return (f"{p:.0f}" if p >= 10 or p == 0 else f"{p:.1f}") + " %"


def _seconds(value: float) -> str:
    return f"{fmt(value, 's')} s"


def _listed(items: list[str]) -> str:
    """``a, b and c``."""
    return items[0] if len(items) < 2 else ", ".join(items[:-1]) + " and " + items[-1]


def _durations(result: ScenarioResult, vehicle: VehicleInputs, recs) -> dict[str, list[str]]:
    """Per limit, how long it was active on each cycle: ``13 % of ftp75 (236 s)``."""
    cycles = {cy.name: cy for cy in result.scenario.cycles}
    out: dict[str, list[str]] = {"capped": [], "full": [], "empty": [], "assist": []}
    for rec in recs:
        cy = cycles[rec["cycle"]]
        t = result.table(vehicle.id, cy.name)
        duration = float(cy.time_s[-1] - cy.time_s[0])
        braking = float(t["dt_s"][t["recoverable_work_j"] > 0].sum())
        capped = float(rec["recovery_capped_s"])
        out["capped"].append(
            f"{_pct(capped, braking)} of the braking time on {cy.name} ({_seconds(capped)}, "
            f"{_pct(capped, duration)} of the cycle)"
        )
        for key, name in (("full", "battery_full_s"), ("empty", "battery_empty_s"),
                          ("assist", "assist_limited_s")):  # fmt: skip
            x = float(rec[name])
            out[key].append(f"{_pct(x, duration)} of {cy.name} ({_seconds(x)})")
    return out


def _balance(rec) -> str:
    """The battery's end-minus-start energy on a cycle and the fuel that balances it."""
    delta = float(rec["battery_delta_mj"])
    if abs(delta) < 5e-7:
        return f"where it started on {rec['cycle']}"
    where = "below" if delta < 0 else "above"
    fuel = float(rec["charge_sustaining_fuel_l"])
    return (
        f"{fmt(abs(delta) / MJ_PER_KWH, 'kWh')} kWh ({fmt(abs(delta), 'MJ')} MJ) {where} its "
        f"start on {rec['cycle']}, balanced by {fmt(fuel, 'L')} L of fuel"
    )


def _cs_saving(rec) -> str:
    fuel = float(rec["fuel_l"])
    pct = (fuel - float(rec["cs_hybrid_fuel_l"])) / fuel * 100.0 if fuel > 0 else None
    return fmt(pct, "%")


def _statement(result: ScenarioResult, vehicle: VehicleInputs, recs) -> str:
    """The paragraph on one limited vehicle, over every cycle."""
    u = "L/100 km"
    d = _durations(result, vehicle, recs)
    cap = fmt(_parameter(vehicle, "recovery_power_kw"), "")
    limits = f"The {cap} kW recovery limit capped {_listed(d['capped'])}."
    if not has_battery(vehicle):
        figures = [f"{fmt(r['hybrid_fuel_l_100km'], u)} {u} on {r['cycle']}" for r in recs]
        return (
            f"{vehicle.name}: without a battery its mild-hybrid consumption is "
            f"charge-sustaining as it is: {_listed(figures)}. {limits}"
        )
    figures = [
        f"{fmt(r['cs_hybrid_fuel_l_100km'], u)} {u} on {r['cycle']} "
        f"({fmt(r['hybrid_fuel_l_100km'], u)} before the battery's correction; a saving of "
        f"{_cs_saving(r)} %)"
        for r in recs
    ]
    assist = fmt(_parameter(vehicle, "assist_power_kw"), "")
    return (
        f"{vehicle.name}: the charge-sustaining consumption is the figure to quote, "
        f"{_listed(figures)}. The battery ends {_listed([_balance(r) for r in recs])}. "
        f"{limits} {_battery_states(recs, d)} The {assist} kW assist limit "
        + (
            f"bound for {_listed(d['assist'])}."
            if _any(recs, "assist_limited_s")
            else "never bound."
        )
    )


def _any(recs, name: str) -> bool:
    return any(float(r[name]) > 0 for r in recs)


def _battery_states(recs, d: dict[str, list[str]]) -> str:
    """How long the battery was full and empty, in words ("never" where it was not)."""
    full = f"full for {_listed(d['full'])}" if _any(recs, "battery_full_s") else "never full"
    empty = f"empty for {_listed(d['empty'])}" if _any(recs, "battery_empty_s") else "never empty"
    return f"The battery was {full}, and {empty}."


def summary_note(result: ScenarioResult) -> str:
    """The summary table's note where a vehicle has a battery ('' otherwise)."""
    if not any_battery(result):
        return ""
    return (
        "With a battery, the mild hybrid's consumption and saving are before the battery's "
        "correction; the charge-sustaining consumption (the hybrid's fuel with the fuel that "
        "balances the battery's energy end minus start) is the one to quote."
    )


def statements(result: ScenarioResult) -> tuple[str, ...]:
    """One paragraph per limited vehicle: its charge-sustaining consumption, the battery's
    balance and how long each limit was active, on every cycle."""
    recs = result.summary.to_dict(orient="records")
    return tuple(
        _statement(result, v, [r for r in recs if r["vehicle"] == vid])
        for vid, v in result.vehicles.items()
        if has_limits(v)
    )


_TABLE_FIELDS = (
    "hybrid_fuel_l_100km",
    "cs_hybrid_fuel_l_100km",
    "recovered_work_mj",
    "battery_delta_mj",
    "charge_sustaining_fuel_l",
    "recovery_capped_s",
    "battery_full_s",
    "battery_empty_s",
    "assist_limited_s",
)


def limits_table(result: ScenarioResult) -> c.Table:
    columns = [c.column("Vehicle", numeric=False), c.column("Cycle", numeric=False)]
    columns += [
        c.column(capital(FIELD_BY_NAME[n].description), FIELD_BY_NAME[n].unit)
        for n in _TABLE_FIELDS
    ]
    rows = []
    for rec in result.summary.to_dict(orient="records"):
        v = result.vehicles[rec["vehicle"]]
        if has_limits(v):
            cells = [v.name, rec["cycle"]]
            cells += [fmt(rec[n], FIELD_BY_NAME[n].unit) for n in _TABLE_FIELDS]
            rows.append(c.Row(tuple(cells), False))
    return c.table(
        "The mild hybrid with limits: its consumption and the charge-sustaining one (never "
        "credited for energy borrowed from the battery), the work it recovers, the battery's "
        "energy end minus start and the fuel that balances it, and how long each limit was "
        "active.",
        columns,
        rows,
        "Charge-sustaining = the hybrid's fuel + (E_start − E_end) / (ρ GCV η_ICE). Without "
        "a battery the two consumptions are equal and the battery's figures are 0.",
        size="small",
    )


def hybrid_limits(result: ScenarioResult) -> tuple[c.HybridLimits, ...]:
    """The summary's part on the hybrid's limits, or none (the paper's unlimited hybrid)."""
    if not any(has_limits(v) for v in result.vehicles.values()):
        return ()
    return (c.HybridLimits(limits_table(result), statements(result)),)


def phase_note(vehicle: VehicleInputs) -> str:
    """The note of a phase table with a charge-sustaining column ('' without a battery)."""
    if not has_battery(vehicle):
        return ""
    return (
        "Charge-sustaining: the hybrid's fuel with the fuel that balances the battery's energy "
        "end minus start. Each phase books its own balance, so a phase that charges the "
        "battery may read low (or negative) and the next high: quote the whole cycle's."
    )


def battery_figure(vehicle: VehicleInputs, cycle: Cycle, job) -> tuple[c.Figure, ...]:
    """The battery's energy over the main cycle, or none without a battery."""
    if not has_battery(vehicle):
        return ()
    full = _parameter(vehicle, "usable_energy_kwh")
    job = (job[0], {**job[1], "usable_kwh": full})
    return (
        c.Figure(
            f"{vehicle.name} on {cycle.name}: battery energy (state of charge) vs time, of its "
            f"{fmt(full, '')} kWh usable, with the speed for context (dashed: full). It rises "
            "where the machine recovers braking work and falls where the battery assists traction.",
            job,
        ),
    )
