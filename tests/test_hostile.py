"""Hostile scenarios: whatever validation accepts runs to finite numbers, or is a RoadloadError.

A property-based test (hypothesis) draws scenarios with every numeric field
inside, on and beyond its range (:data:`roadload.scenario.LIMITS`), with
studies over those fields, and asserts that each run ends either in a
:class:`~roadload.errors.RoadloadError` or in results whose numbers are all
finite, with no floating-point overflow or invalid operation on the way (an
overflow that ``max(W, 0)`` later hides would give a silently wrong answer).

Cycles are kept within sane ranges (speeds 0 or 0.01 to 400 km/h, steps of
0.1 s or more): the ranges of cycle inputs belong to :mod:`roadload.cycles`
(a speed of 1e-308 km/h makes the saving's division overflow).

``HYPOTHESIS_PROFILE=explore`` runs many more, random, examples.
"""

from __future__ import annotations

import functools
import math
import os

import numpy as np
import pandas as pd
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import roadload
from roadload.columns import SUMMARY_FIELDS
from roadload.errors import RoadloadError
from roadload.exporters.tables import csv_text
from roadload.scenario import LIMITS
from roadload.studies import FIELDS, FIGURES

settings.register_profile(
    "ci",
    max_examples=150,
    deadline=None,  # a run's time varies with the cycle drawn
    derandomize=True,  # the same examples every run: a failure reproduces
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "explore",
    max_examples=3000,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "ci")

EXTREMES = [0, -1, 5e-324, 1e-300, 1e-12, 1e12, 1e200, 1e308, -1e308]


def values_of(path: str, wild: bool = True) -> st.SearchStrategy[float]:
    """Values for a field: inside its range and on its bounds; ``wild``: also beyond them."""
    lim = LIMITS[path]
    lo, hi = float(lim.low), float(lim.high)
    inside = st.floats(
        lo,
        hi,
        exclude_min=not lim.low_inclusive,
        exclude_max=not lim.high_inclusive,
        allow_nan=False,
    )
    if lo > 0:  # across decades, not only near the top
        inside = inside | st.floats(math.log10(lo), math.log10(hi)).map(
            lambda e: min(max(10.0**e, lo), hi)
        ).filter(lambda x: (x > lo or lim.low_inclusive) and (x < hi or lim.high_inclusive))
    bounds = [b for b, ok in ((lo, lim.low_inclusive), (hi, lim.high_inclusive)) if ok]
    tame = st.one_of(inside, inside, inside, st.sampled_from(bounds)) if bounds else inside
    if not wild:
        return tame
    beyond = [math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf), lo, hi, *EXTREMES]
    return st.one_of(tame, st.sampled_from(beyond))


@st.composite
def vehicles(draw, i: int, wild: bool):
    val = functools.partial(values_of, wild=wild)
    v = {"id": f"v{i}", "mass_kg": draw(val("mass_kg"))}
    for name in ("engine_efficiency", "driveline_efficiency", "recovery_efficiency"):
        v[name] = draw(val(name))
    if draw(st.booleans()):
        v["fuel"] = draw(st.sampled_from(["E10", "E5", "diesel"]))
    else:
        v["fuel"] = {
            "density_kg_m3": draw(val("fuel.density_kg_m3")),
            "gcv_mj_kg": draw(val("fuel.gcv_mj_kg")),
        }
    if draw(st.integers(0, 3)) == 0:
        units = draw(
            st.sampled_from(
                [
                    ("f0_n", "f1_n_per_kmh", "f2_n_per_kmh2"),
                    ("f0_lbf", "f1_lbf_per_mph", "f2_lbf_per_mph2"),
                ]
            )
        )
        v["road_load"] = {k: draw(val(f"road_load.{k}")) for k in units}
    else:
        v["drag_coefficient"] = draw(val("drag_coefficient"))
        v["frontal_area_m2"] = draw(val("frontal_area_m2"))
        model = draw(st.sampled_from(["speed_linear", "static_kinetic", "constant"]))
        rr = {"model": model}
        if model == "static_kinetic":
            rr |= {k: draw(val(f"rolling_resistance.{k}")) for k in ("mu_s", "mu_k")}
        elif model == "constant":
            rr["f_r"] = draw(val("rolling_resistance.f_r"))
        v["rolling_resistance"] = rr
    model = draw(st.sampled_from(["speed_based", "gear_ratio", "constant"]))
    leaf = {"speed_based": "reference_speed_kmh", "gear_ratio": "overall_ratio"}.get(model, "gamma")
    v["rotating_masses"] = {"model": model, leaf: draw(val(f"rotating_masses.{leaf}"))}
    recovery = draw(st.sampled_from(["unlimited", "capped", "battery"]))  # issue 12
    if recovery != "unlimited":
        v["recovery_power_kw"] = draw(val("recovery_power_kw"))
    if recovery == "battery":
        keys = ("usable_energy_kwh", "start_soc", "assist_power_kw")
        v["battery"] = {k: draw(val(f"battery.{k}")) for k in keys}
    return v


@st.composite
def breakpoint_cycles(draw, i: int):
    """A short modal cycle: extreme but sane speeds and times (see the module docstring)."""
    n = draw(st.integers(2, 6))
    steps = draw(st.lists(st.floats(0.1, 500.0), min_size=n - 1, max_size=n - 1))
    times = np.cumsum([0.0, *steps]).tolist()
    unit = draw(st.sampled_from(["kmh", "m_s", "mph"]))
    top = {"kmh": 400.0, "m_s": 110.0, "mph": 250.0}[unit]
    speeds = draw(
        st.lists(st.sampled_from([0.0, top]) | st.floats(0.01, top), min_size=n, max_size=n)
    )
    return {
        "name": f"c{i}",
        "breakpoints": [[t, v] for t, v in zip(times, speeds, strict=True)],
        "speed_unit": unit,
        "step_s": draw(st.sampled_from([0.1, 0.5, 1.0, 2.0])),
    }


def fields_of(vehicle: dict) -> list[str]:
    """The fields a study can vary on a drawn vehicle (as roadload.studies.FIELDS names them)."""
    out = [f for f in FIELDS if f.split(".")[0] in ("constants", "fuel")]
    out += ["mass_kg", "engine_efficiency", "driveline_efficiency", "recovery_efficiency"]
    if "road_load" in vehicle:
        out += ["road_load.f0_n", "road_load.f1_n_per_kmh", "road_load.f2_n_per_kmh2"]
    else:
        out += ["drag_coefficient", "frontal_area_m2"]
        out += [f"rolling_resistance.{k}" for k in vehicle["rolling_resistance"] if k != "model"]
    out += [f"rotating_masses.{k}" for k in vehicle["rotating_masses"] if k != "model"]
    out += ["recovery_power_kw"] if "recovery_power_kw" in vehicle else []
    out += [f"battery.{k}" for k in vehicle.get("battery", ())]
    return out


@st.composite
def studies(draw, fleet: list[dict], cycle_names: list[str]):
    out = []
    vehicle_ids = [v["id"] for v in fleet]
    for k in range(draw(st.integers(0, 3))):
        wild = draw(st.integers(0, 3)) == 0
        val = functools.partial(values_of, wild=wild)
        kind = draw(st.sampled_from(["sweep", "sweep", "solve", "solve", "models"]))
        vehicle = draw(st.sampled_from(fleet))
        # mostly a field the vehicle has; sometimes any (then skipped, or the study fails)
        field = draw(st.sampled_from(fields_of(vehicle)) | st.sampled_from(list(FIELDS)))
        if kind == "sweep":
            if draw(st.booleans()):
                values = draw(st.lists(val(field), min_size=1, max_size=3))
            else:
                start = draw(val(field))
                step = draw(st.floats(1e-3, 1e3) | st.sampled_from([5e-324, 1e308]))
                values = {"from": start, "to": start + step * draw(st.integers(0, 8)), "step": step}
            out.append({"id": f"s{k}", "kind": "sweep", "field": field, "values": values})
        elif kind == "solve":
            lo, hi = sorted([draw(val(field)), draw(val(field))])
            figure = draw(st.sampled_from(FIGURES))
            target = draw(
                st.floats(-10, 50)
                | st.sampled_from([1e308, -1e308, 0])
                | st.sampled_from(vehicle_ids).map(lambda v, f=figure: {"vehicle": v, "figure": f})
            )
            out.append(
                {
                    "id": f"s{k}",
                    "kind": "solve",
                    "vehicle": vehicle["id"],
                    "field": field,
                    "cycle": draw(st.sampled_from(cycle_names)),
                    "figure": figure,
                    "target": target,
                    "bounds": [lo, hi],
                }
            )
        else:
            out.append({"id": f"s{k}", "kind": "models"})
    return out


@st.composite
def scenarios(draw):
    cycles = [draw(breakpoint_cycles(i)) for i in range(draw(st.integers(1, 2)))]
    if draw(st.integers(0, 4)) == 0:
        cycles.append(draw(st.sampled_from(["nedc", "hwfet", "us06"])))
    wild = draw(st.integers(0, 2)) == 0  # a third of the scenarios go beyond the ranges
    fleet = [draw(vehicles(i, wild)) for i in range(draw(st.integers(1, 2)))]
    doc = {"scenario": "hostile", "cycles": cycles, "vehicles": fleet}
    if draw(st.booleans()):
        doc["constants"] = {
            "g_m_s2": draw(values_of("constants.g_m_s2", wild)),
            "air_density_kg_m3": draw(values_of("constants.air_density_kg_m3", wild)),
        }
    first_cycle = cycles[0] if isinstance(cycles[0], str) else cycles[0]["name"]
    if draw(st.booleans()):
        doc["references"] = [
            {
                "vehicle": "v0",
                "cycle": first_cycle,
                "fuel_l_100km": draw(values_of("references.fuel_l_100km", wild)),
            }
        ]
    names = [c if isinstance(c, str) else c["name"] for c in cycles]
    doc["studies"] = draw(studies(fleet, names))
    return doc


FIGURE_NAMES = [f.name for f in SUMMARY_FIELDS]
PER_DISTANCE = ("fuel_l_100km", "hybrid_fuel_l_100km", "traction_fuel_l_100km", "co2_g_km",
                "cs_hybrid_fuel_l_100km",
                "wheel_energy_kwh_100km", "fuel_energy_kwh_100km", "wheel_energy_mj_tkm",
                "wheel_energy_payload_mj_tkm")  # fmt: skip
"""Figures per distance: undefined (NaN) on a cycle that covers none."""
PER_FUEL = {
    "fuel_saving_pct": "fuel_l",
    "hybrid_co2_g_km": "fuel_l",
    "fuel_economy_mpg_us": "fuel_l_100km",
    "fuel_economy_mpg_uk": "fuel_l_100km",
    "hybrid_fuel_economy_mpg_us": "hybrid_fuel_l_100km",
    "hybrid_fuel_economy_mpg_uk": "hybrid_fuel_l_100km",
}
"""Figures of the fuel burnt: undefined where none is (miles per gallon: where the
consumption is not > 0)."""


def assert_figures_finite(frame: pd.DataFrame, what: str) -> None:
    """Every figure finite, but where the method leaves it undefined (NaN, by definition):

    per 100 km on a cycle with no distance, and the saving in % when no fuel is burnt.
    """
    for name in FIGURE_NAMES:
        if name not in frame:
            continue
        values = frame[name].to_numpy(dtype=float)
        undefined = np.zeros(values.size, dtype=bool)
        if name in PER_DISTANCE and "distance_km" in frame:
            undefined = frame["distance_km"].to_numpy() == 0
        elif name in PER_FUEL and PER_FUEL[name] in frame:
            # a share of the fuel, or miles per gallon, of a cycle that burns none
            undefined = ~(frame[PER_FUEL[name]].to_numpy(dtype=float) > 0)
        elif name in (*PER_DISTANCE, *PER_FUEL):
            continue  # a solve's table holds the figure without what defines it
        bad = ~np.isfinite(values) & ~undefined
        assert not bad.any(), f"{what}: {name} = {values[bad][:3]}"
    for name in ("diff_pct", "hybrid_diff_pct"):
        if name in frame:
            given = frame["reference_" + name.replace("diff_pct", "fuel_l_100km")].notna()
            given &= frame["distance_km"] > 0
            assert np.isfinite(frame.loc[given, name]).all(), f"{what}: {name}"


def run_hostile(doc: dict) -> None:
    try:
        scenario = roadload.parse_scenario(doc)
    except RoadloadError:
        return
    # overflow or an invalid operation anywhere is a bug, even one a later max() hides
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        try:
            result = roadload.run_scenario(scenario)
        except RoadloadError:
            return
    assert_figures_finite(result.summary, "summary")
    assert_figures_finite(result.phases, "phases")
    assert csv_text(result.summary).count("\n") == len(result.summary) + 1
    internal = [str(f) for f in result.failed_studies if f.internal]
    assert not internal, internal
    for s in result.studies:
        assert_figures_finite(s.table, f"study {s.id}")


@settings(settings.get_profile(PROFILE))
@given(scenarios())
def test_hostile_scenarios_end_in_finite_results_or_a_roadload_error(doc):
    run_hostile(doc)
