"""The summary's "Combined figures" table: the US city, highway, 55/45 and label values,
and a scenario's ``combined:`` weighting (:mod:`roadload.combined`), per vehicle."""

from __future__ import annotations

from ...combined import US_FORMULAS, WEIGHTED_FORMULAS
from ...run import ScenarioResult
from . import context as c
from .format import fmt

_HEADS = {
    "city_mpg_us": ("City (FTP-75)", "mpg (US)"),
    "highway_mpg_us": ("Highway (HWFET)", "mpg (US)"),
    "combined_mpg_us": ("Combined 55/45", "mpg (US)"),
    "label_city_mpg_us": ("Label city", "mpg (US)"),
    "label_highway_mpg_us": ("Label highway", "mpg (US)"),
    "label_combined_mpg_us": ("Label combined", "mpg (US)"),
    "combined_fuel_l_100km": ("Weighted consumption", "L/100 km"),
    "combined_fuel_economy_mpg_us": ("Weighted fuel economy", "mpg (US)"),
}
_POWERTRAINS = (("", "conventional"), ("hybrid_", "mild hybrid"))


def _caption(result: ScenarioResult, names: list[str]) -> str:
    parts = ["Combined figures per vehicle."]
    if "city_mpg_us" in names:
        parts.append(
            "City and highway are the unadjusted FTP-75 and HWFET fuel economies, combined "
            "55/45 harmonically: 1 / (0.55 / city + 0.45 / highway); the label values are "
            "the EPA's derived 5-cycle equations, city 1 / (0.003259 + 1.1805 / city) and "
            "highway 1 / (0.001376 + 1.3466 / highway), combined alike."
        )
    weights = result.scenario.spec.combined
    if weights:
        terms = " + ".join(f"{w:g} \u00d7 {cycle}" for cycle, w in weights.items())
        parts.append(
            f"The weighted consumption is the scenario's combined: {terms} of the cycles' "
            "L/100 km (weights of fuel per distance, the EPA's harmonic form for mpg); its "
            "fuel economy is 235.214583 / that."
        )
    return " ".join(parts)


def combined_table(result: ScenarioResult) -> tuple[c.Table, ...]:
    """The table, or none where the run has no combined figures."""
    frame = result.combined
    if frame.empty:
        return ()
    names = [n for n in (*US_FORMULAS, *WEIGHTED_FORMULAS) if n in frame.columns]
    columns = [c.column("Vehicle", numeric=False), c.column("Powertrain", numeric=False)]
    columns += [c.column(*_HEADS[n]) for n in names]
    rows = []
    for rec in frame.to_dict(orient="records"):
        vehicle = result.vehicles.get(rec["vehicle"])
        label = vehicle.name if vehicle is not None else rec["vehicle"]
        for prefix, powertrain in _POWERTRAINS:
            cells = [label, powertrain]
            cells += [fmt(rec[prefix + n], _HEADS[n][1]) for n in names]
            rows.append(c.Row(tuple(cells), False))
    return (c.table(_caption(result, names), columns, rows, size="small"),)
