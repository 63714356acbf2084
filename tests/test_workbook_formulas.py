"""The workbook's formulas are the engine's method: for every model and shipped scenario.

The formulas of every column (and of the Summary) are evaluated in Python over
the engine's values of the cells they read (tests/_formula_check.py) and
compared with the engine on every row. The export does not check this itself:
it reads the run's result and the registry, and these tests keep the registry's
formulas and functions in step. LibreOffice recalculates real workbooks in
test_workbook.py.
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import pytest
import yaml

import roadload
from _formula_check import column_mismatches, summary_mismatches, unused_parameters
from roadload import models

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))

BASE = {
    "mass_kg": 1350,
    "engine_efficiency": 0.24,
    "driveline_efficiency": 0.92,
    "recovery_efficiency": 0.65,
    "fuel": "E10",
}
TERMS = {
    "drag": {"drag_coefficient": 0.31, "frontal_area_m2": 2.2},
    "road_load": {"f0_n": 120.0, "f1_n_per_kmh": 0.9, "f2_n_per_kmh2": 0.035},
}
"""The road-term models' parameters (they have no range or default in the registry)."""


def valid_value(p: models.Parameter) -> float:
    """A parameter's default, else the middle of the non-negative part of its range.

    (Non-negative: a symmetric range's middle is 0, which would hide the term.)
    """
    if p.default is not None:
        return p.default
    assert p.limit is not None, p.name
    low = max(p.limit.low, 0.0)
    return (low + p.limit.high) / 2


def model_block(model: models.Model) -> dict:
    return {"model": model.name, **{p.name: valid_value(p) for p in model.parameters}}


def every_model_vehicle() -> list[dict]:
    """One vehicle per rolling x rotating model with drag, and per rotating with road load."""
    rotating = models.of_aspect("rotating_masses")
    out = []
    for rr, rm in itertools.product(models.of_aspect("rolling_resistance"), rotating):
        out.append(
            {
                "id": f"{rr.name}-{rm.name}-drag",
                **BASE,
                **TERMS["drag"],
                "rolling_resistance": model_block(rr),
                "rotating_masses": model_block(rm),
            }
        )
    for rm in rotating:
        out.append(
            {
                "id": f"road-load-{rm.name}",
                **BASE,
                "road_load": TERMS["road_load"],
                "rotating_masses": model_block(rm),
            }
        )
    # the recovery models (issue 12), chosen by the fields given: a power cap, and a
    # battery small enough to fill and to empty on these cycles
    hybrid = {**BASE, **TERMS["drag"], "recovery_power_kw": 20.0}
    out.append({"id": "recovery-capped", **hybrid})
    battery = {"usable_energy_kwh": 0.02, "start_soc": 0.3, "assist_power_kw": 5.0}
    out.append({"id": "recovery-battery", **hybrid, "battery": battery})
    return out


@pytest.fixture(scope="module")
def every_model_result():
    text = yaml.safe_dump(
        {
            "scenario": "every-model",
            "cycles": [
                "us06",
                {
                    "file": str(ROOT / "scenarios" / "cycles" / "hill_commute.csv"),
                    "name": "hill_commute",
                },
            ],
            "vehicles": every_model_vehicle(),
        },
        sort_keys=False,
    )
    return roadload.run_scenario(roadload.parse_scenario(text, ROOT / "every_model.yaml"))


def test_every_registered_model_is_in_the_every_model_scenario(every_model_result):
    used = {
        (m.aspect, m.name) for v in every_model_result.vehicles.values() for m in v.models.values()
    }
    assert used == {m.key for m in models.MODELS}


def test_formulas_reproduce_the_engine_for_every_model(every_model_result):
    result = every_model_result
    bad = [b for vid, cycle in result.tables for b in column_mismatches(result, vid, cycle)]
    assert not bad, bad[:10]
    assert not summary_mismatches(result)[:10]
    for vehicle in result.vehicles.values():
        assert not unused_parameters(vehicle), vehicle.id


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_formulas_reproduce_the_engine_for_every_shipped_scenario(path):
    result = roadload.run_scenario(roadload.load_scenario(path))
    bad = [b for vid, cycle in result.tables for b in column_mismatches(result, vid, cycle)]
    assert not bad, bad[:10]
    assert not summary_mismatches(result)[:10]
    for vehicle in result.vehicles.values():
        assert not unused_parameters(vehicle), vehicle.id


# -- the check can fail ----------------------------------------------------------------


def test_a_column_the_engine_computes_otherwise_is_found(every_model_result):
    """The engine computed a column some other way: the check names the column."""
    result = every_model_result
    key = next(iter(result.tables))
    tables = result.tables
    changed = tables[key].copy()
    changed["force_aero_n"] = changed["force_aero_n"] * 1.01
    result.tables = {**tables, key: changed}
    try:
        bad = column_mismatches(result, *key)
    finally:
        result.tables = tables
    assert bad and all("force_aero_n" in b for b in bad), bad


def test_a_summary_figure_the_engine_computes_otherwise_is_found(every_model_result):
    result = every_model_result
    original = result.summary
    result.summary = original.assign(fuel_l_100km=original["fuel_l_100km"] * 1.01)
    try:
        bad = summary_mismatches(result)
    finally:
        result.summary = original
    assert bad and all("fuel_l_100km" in b for b in bad), bad[:3]


def test_a_parameter_no_formula_reads_is_found(every_model_result):
    vehicle = next(iter(every_model_result.vehicles.values()))
    assert "f0_n" not in vehicle.parameters
    extra = dataclasses.replace(vehicle, parameters={**vehicle.parameters, "f0_n": 120.0})
    assert unused_parameters(extra) == ["f0_n"]
