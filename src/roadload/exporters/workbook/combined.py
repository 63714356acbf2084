"""The Summary sheet's combined figures per vehicle (:mod:`roadload.combined`): each a
formula of the per-cycle fuel economy or consumption cells above it, so that an edited
input changes them too.

US city and highway are the FTP-75 and HWFET rows' ``fuel_economy_mpg_us``; the 55/45
combination and the EPA label values are formulas of those (``1/(0.003259+1.1805/city)``);
a scenario's ``combined:`` is the weighted sum of the cycles' ``fuel_l_100km`` cells.
"""

from __future__ import annotations

from xlsxwriter.utility import xl_col_to_name

from ...combined import (
    CITY,
    CITY_SHARE,
    HIGHWAY,
    HIGHWAY_SHARE,
    LABEL_CITY,
    LABEL_HIGHWAY,
    US_FORMULAS,
    WEIGHTED_FORMULAS,
    weights_by_cycle,
)
from ...run import ScenarioResult
from ...units import MPG_US_L_100KM
from .formats import Formats, cached, write_strings

LABELS = {
    "city_mpg_us": "City (FTP-75), unadjusted",
    "highway_mpg_us": "Highway (HWFET), unadjusted",
    "combined_mpg_us": "Combined 55/45",
    "label_city_mpg_us": "Label city (derived 5-cycle)",
    "label_highway_mpg_us": "Label highway (derived 5-cycle)",
    "label_combined_mpg_us": "Label combined 55/45",
    "combined_fuel_l_100km": "Weighted consumption (combined:)",
    "combined_fuel_economy_mpg_us": "Weighted fuel economy (combined:)",
}
UNITS = {"combined_fuel_l_100km": ("L/100 km", "0.00")}


def _harmonic(a: str, b: str) -> str:
    return f"=1/({CITY_SHARE!r}/{a}+{HIGHWAY_SHARE!r}/{b})"


def _us_formulas(prefix: str, vehicle: str, cells: dict, at: dict) -> dict[str, str]:
    """The US figures' formulas of one vehicle; ``at`` is where its figures sit."""
    mpg = f"{prefix}fuel_economy_mpg_us"
    (ac, bc), (ah, bh) = LABEL_CITY, LABEL_HIGHWAY
    city, hwy = at[f"{prefix}city_mpg_us"], at[f"{prefix}highway_mpg_us"]
    lc, lh = at[f"{prefix}label_city_mpg_us"], at[f"{prefix}label_highway_mpg_us"]
    return {
        f"{prefix}city_mpg_us": f"={cells[(vehicle, CITY, mpg)]}",
        f"{prefix}highway_mpg_us": f"={cells[(vehicle, HIGHWAY, mpg)]}",
        f"{prefix}combined_mpg_us": _harmonic(city, hwy),
        f"{prefix}label_city_mpg_us": f"=1/({ac!r}+{bc!r}/{city})",
        f"{prefix}label_highway_mpg_us": f"=1/({ah!r}+{bh!r}/{hwy})",
        f"{prefix}label_combined_mpg_us": _harmonic(lc, lh),
    }


def _weighted_formulas(prefix: str, vehicle: str, cells, at, weights) -> dict[str, str]:
    l100 = f"{prefix}fuel_l_100km"
    terms = "+".join(f"{w!r}*{cells[(vehicle, c, l100)]}" for c, w in weights.items())
    total = at[f"{prefix}combined_fuel_l_100km"]
    return {
        f"{prefix}combined_fuel_l_100km": f"={terms}",
        f"{prefix}combined_fuel_economy_mpg_us": f"={MPG_US_L_100KM!r}/{total}",
    }


def _tables(result: ScenarioResult) -> list[tuple[str, str | None, list[str]]]:
    """(title, prefix, figures) of each table: the US ones per powertrain (its prefix),
    the weighting's (prefix None)."""
    frame = result.combined
    out = []
    for prefix, powertrain in (("", "conventional"), ("hybrid_", "mild hybrid")):
        if f"{prefix}city_mpg_us" in frame:
            out.append((f"US figures, {powertrain}", prefix, [prefix + n for n in US_FORMULAS]))
    if "combined_fuel_l_100km" in frame:
        names = [p + n for p in ("", "hybrid_") for n in WEIGHTED_FORMULAS]
        out.append(("the scenario's combined: weighting", None, names))
    return out


def write_combined(ws, f: Formats, row: int, result: ScenarioResult, cells: dict) -> int:
    """The combined tables from ``row`` (none where the run has no combined figures);
    ``cells`` is every per-cycle figure's cell by (vehicle, cycle, field). Returns the
    row after them."""
    frame = result.combined
    if frame.empty:
        return row
    cells = {k: v.removeprefix("Summary!") for k, v in cells.items()}
    weights = weights_by_cycle(result.scenario.spec.combined or {}, list(result.cycle_facts))
    for title, prefix, names in _tables(result):
        ws.write_string(row, 0, f"Combined per vehicle: {title}", f.bold)
        heads = [("vehicle", "Vehicle (id)", "", "")]
        for n in names:
            base = n.removeprefix("hybrid_")
            unit = UNITS.get(base, ("mpg (US)",))[0]
            formula = {**US_FORMULAS, **WEIGHTED_FORMULAS}[base]
            heads.append((n, LABELS[base], unit, formula))
        labels = [f"{lab} [{u}]" if u else lab for _, lab, u, _ in heads]
        write_strings(ws, row + 1, 0, labels, f.head)
        write_strings(ws, row + 2, 0, [eq for *_, eq in heads], f.sub)
        write_strings(ws, row + 3, 0, [n for n, *_ in heads], f.ids)
        row += 4
        for i, rec in enumerate(frame.to_dict(orient="records")):
            at = {n: f"{xl_col_to_name(1 + k)}{row + i + 1}" for k, n in enumerate(names)}
            vehicle = rec["vehicle"]
            if prefix is not None:
                formulas = _us_formulas(prefix, vehicle, cells, at)
            else:
                formulas = {}
                for p in ("", "hybrid_"):
                    formulas |= _weighted_formulas(p, vehicle, cells, at, weights)
            ws.write_string(row + i, 0, vehicle)
            for k, n in enumerate(names):
                fmt = f.number(UNITS.get(n.removeprefix("hybrid_"), ("", "0.00"))[1])
                ws.write_formula(row + i, 1 + k, formulas[n], fmt, cached(float(rec[n]), "#N/A"))
        row += len(frame) + 1
    return row
