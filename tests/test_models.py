"""The model registry: every registered model works in every consumer that reads it.

A model is one record of :mod:`roadload.models`; these tests iterate over the
registry, so a model added there is tested here without a new test. The
workbook's formulas of every model are recalculated by LibreOffice in
``test_workbook.py``; the PDF's equations in ``test_pdf.py``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import roadload
from conftest import TABLE1_MAPPING
from roadload import equations as eq
from roadload import models
from roadload.columns import COLUMNS, computation
from roadload.cycles import load_builtin
from roadload.engine import interval_table, sweep_sums
from roadload.parameters import resolve_vehicle
from roadload.schema import LIMITS, MODEL_CLASSES
from roadload.summary import SUM_COLUMNS, figures_from_sums, totals

CHOSEN = ("rolling_resistance", "rotating_masses")
CHOSEN_MODELS = [m for m in models.MODELS if m.aspect in CHOSEN]

BASE = {**TABLE1_MAPPING, "id": "car"}
ROAD_LOAD = {"f0_n": 120.0, "f1_n_per_kmh": 0.6, "f2_n_per_kmh2": 0.03}

# Plausible values of every model parameter, inside its range (the range is tested in
# test_scenario.py and test_hostile.py): the examples for the new models.
VALUES = {
    "mu_s": 0.012,
    "mu_k": 8.8e-5,
    "f_r": 0.011,
    "c0": 0.008,
    "c1_per_kmh": 5.0e-05,
    "c2_per_kmh2": 2.0e-07,
    "reference_speed_kmh": 20.0,
    "overall_ratio": 10.0,
    "gamma": 1.1,
    "wheels_inertia_kg_m2": 3.28,
    "engine_inertia_kg_m2": 0.15,
    "wheel_radius_m": 0.326,
}


def model_spec(model: models.Model) -> dict:
    return {"model": model.name, **{p.name: VALUES[p.name] for p in model.parameters}}


def vehicle_with(*chosen: models.Model, road_load: bool = False) -> dict:
    vehicle = dict(BASE)
    for m in chosen:
        vehicle[m.aspect] = model_spec(m)
    if road_load:
        del vehicle["drag_coefficient"], vehicle["frontal_area_m2"]
        vehicle.pop("rolling_resistance", None)
        vehicle["road_load"] = dict(ROAD_LOAD)
    return vehicle


def scenario_of(*vehicles: dict, cycles=("wltc_class3b",), studies=()):
    return roadload.parse_scenario(
        {
            "scenario": "t",
            "cycles": list(cycles),
            "vehicles": list(vehicles),
            "studies": list(studies),
        }
    )


WLTC = load_builtin("wltc_class3b")
V_KMH = WLTC.speed_kmh


def test_the_registry_is_consistent():
    keys = [m.key for m in models.MODELS]
    assert len(keys) == len(set(keys))
    for aspect in models.ASPECTS:
        assert sum(m.default for m in models.of_aspect(aspect)) == 1, aspect
    # a parameter name means one thing: the same label, unit and range in every model
    seen: dict[str, models.Parameter] = {}
    for m in models.MODELS:
        for p in m.parameters:
            first = seen.setdefault(p.name, p)
            assert (first.label, first.unit, first.limit) == (p.label, p.unit, p.limit), p.name
            assert p.unit and p.symbol and p.label
            if m.aspect in CHOSEN:
                assert p.limit is not None, f"{m.name}.{p.name} has no range"
                assert LIMITS[m.field_path(p.name)] == p.limit
        assert m.summary and m.description
        for e in m.equations:
            assert e.number and e.tex and e.where
    # the schema has a class per chosen model, built from the record
    assert {k for k in MODEL_CLASSES} == {m.key for m in CHOSEN_MODELS}


@pytest.mark.parametrize(
    ("rolling", "rotating", "road_load"),
    [
        (r, g, rl)
        for r, g in itertools.product(
            models.of_aspect("rolling_resistance"), models.of_aspect("rotating_masses")
        )
        for rl in (False, True)
        if not (rl and r.name != models.default_model("rolling_resistance").name)
    ],
    ids=lambda x: x.name if isinstance(x, models.Model) else ("road_load" if x else "drag"),
)
def test_every_combination_of_models_computes_every_column(rolling, rotating, road_load):
    chosen = (rotating,) if road_load else (rolling, rotating)
    scenario = scenario_of(vehicle_with(*chosen, road_load=road_load))
    inputs = resolve_vehicle(scenario.vehicles[0])
    expected = {"rotating_masses": rotating.name, "recovery": "unlimited"}
    if road_load:
        expected["road_terms"] = "road_load"
    else:
        expected |= {"rolling_resistance": rolling.name, "road_terms": "drag"}
    assert {a: m.name for a, m in inputs.models.items()} == expected
    for column in COLUMNS:
        if column.name in ("time_s", "speed_kmh", "grade"):
            continue
        # exactly one formula per column for this vehicle, and no model computes a column
        # of another model's aspect
        suppliers = [m for m in inputs.models.values() if column.name in m.computations]
        assert len(suppliers) <= 1, column.name
        comp = computation(column.name, inputs.models)
        refs = {
            r
            for r in comp.args
            if not r.startswith(("vehicle:", "const:"))
            and r not in ("time_s", "speed_kmh", "grade")
        }
        assert refs <= {c.name for c in COLUMNS}, column.name
        for ref in comp.args:
            if ref.startswith("vehicle:"):
                assert ref.partition(":")[2] in inputs.parameters, (column.name, ref)
    table = interval_table(scenario.cycles[0], scenario.vehicles[0], scenario.constants)
    assert table.notna().all().all()
    assert np.isfinite(table.drop(columns="phase").to_numpy()).all()


@pytest.mark.parametrize("model", models.of_aspect("rolling_resistance"), ids=lambda m: m.name)
def test_every_rolling_model_gives_its_equation(model):
    scenario = scenario_of(vehicle_with(model))
    f_r = interval_table(scenario.cycles[0], scenario.vehicles[0])["f_r"].to_numpy()
    v = V_KMH
    # the equations written out again here, independently of the registry
    by_hand = {
        "speed_linear": 0.01 * (1 + v / 160),
        "static_kinetic": 0.012 + 8.8e-5 * v / 3.6,
        "speed_quadratic": 0.008 + 5.0e-05 * v + 2.0e-07 * v * v,
        "constant": np.full_like(v, 0.011),
    }[model.name]
    # 1e-15: the same arithmetic in another order; one rounding step apart at most
    np.testing.assert_allclose(f_r, by_hand, rtol=1e-15, atol=0)


@pytest.mark.parametrize("model", models.of_aspect("rotating_masses"), ids=lambda m: m.name)
def test_every_rotating_model_gives_its_equation(model):
    scenario = scenario_of(vehicle_with(model))
    gamma = interval_table(scenario.cycles[0], scenario.vehicles[0])["gamma"].to_numpy()
    v = V_KMH
    r2 = 0.326**2
    by_hand = {
        "speed_based": 1 / (1.02 - 5.22 / np.maximum(v, 20.0)),
        "gear_ratio": np.full_like(v, 1.04 + 0.0025 * 100.0),
        "inertias": np.full_like(v, 1 + (3.28 / r2 + 0.15 * 100.0 / r2) / 1200),
        "constant": np.full_like(v, 1.1),
    }[model.name]
    # 1e-15: the same arithmetic in another order; one rounding step apart at most
    np.testing.assert_allclose(gamma, by_hand, rtol=1e-15, atol=0)


def test_speed_quadratic_with_eq3s_coefficients_is_eq3():
    """Eq. (3) is the special case c0 = 0.01, c1 = 0.01/160, c2 = 0 (the issue's check)."""
    v = V_KMH
    quadratic = eq.rolling_resistance_coefficient_speed_quadratic(v, 0.01, 0.01 / 160, 0.0)
    # 0.01 (1 + v/160) against 0.01 + (0.01/160) v: two roundings apart at most
    np.testing.assert_allclose(
        quadratic, eq.rolling_resistance_coefficient_speed_linear(v), rtol=4e-16, atol=0
    )
    linear = dict(BASE)
    eq3 = {"model": "speed_quadratic", "c0": 0.01, "c1_per_kmh": 0.01 / 160, "c2_per_kmh2": 0.0}
    quad = {**BASE, "rolling_resistance": eq3}
    a = totals(interval_table(WLTC, scenario_of(linear).vehicles[0]))
    b = totals(interval_table(WLTC, scenario_of(quad).vehicles[0]))
    for name, value in a.items():
        assert b[name] == pytest.approx(value, rel=1e-13, abs=1e-12), name  # summed roundings


def test_inertias_gamma_against_the_example_car():
    """The issue's example: J_w 3.28 kg m2, J_e 0.15 kg m2, r_w 0.326 m, ratio 10, m 1200 kg.

    By hand: 3.28 / 0.326^2 = 30.863 kg, 0.15 * 10^2 / 0.326^2 = 141.142 kg, so
    gamma = 1 + 172.005 / 1200 = 1.143337.
    """
    gamma = eq.rotating_mass_factor_inertias(1200.0, 3.28, 0.15, 0.326, 10.0)
    assert gamma == pytest.approx(1.143337, abs=5e-7)  # the 7 digits worked out by hand
    # a heavier car: the same rotating parts matter less
    assert eq.rotating_mass_factor_inertias(2400.0, 3.28, 0.15, 0.326, 10.0) == pytest.approx(
        1 + (gamma - 1) / 2, rel=1e-15
    )


@pytest.mark.parametrize(
    "model", [m for m in CHOSEN_MODELS if m.parameters], ids=lambda m: f"{m.aspect}.{m.name}"
)
def test_every_model_parameter_can_be_swept_like_a_single_run(model):
    p = model.parameters[0]
    scenario = scenario_of(vehicle_with(model))
    vehicle = scenario.vehicles[0]
    values = [VALUES[p.name], VALUES[p.name] * 1.05, VALUES[p.name] * 1.1]
    sums, fmax = sweep_sums(WLTC, vehicle, scenario.constants, p.name, values)
    swept = figures_from_sums(sums, fmax)
    for i, x in enumerate(values):
        spec = {**model_spec(model), p.name: x}
        single = totals(interval_table(WLTC, scenario_of({**BASE, model.aspect: spec}).vehicles[0]))
        for name in ("fuel_l_100km", "hybrid_fuel_l_100km", "recoverable_work_mj"):
            # the same columns, summed over a (1, n) row instead of a Series: the sums
            # may differ by the last bit of pairwise summation
            assert swept[name][i] == pytest.approx(single[name], rel=1e-13), name
    assert set(sums) == set(SUM_COLUMNS)


def test_a_models_study_compares_the_new_models():
    rolling = [model_spec(m) for m in models.of_aspect("rolling_resistance")]
    rotating = [model_spec(m) for m in models.of_aspect("rotating_masses")]
    study = {
        "id": "all-models",
        "kind": "models",
        "rolling_resistance": rolling,
        "rotating_masses": rotating,
    }
    result = roadload.run_scenario(scenario_of(dict(BASE), studies=[study]))
    assert not result.failed_studies, result.failed_studies
    (models_result,) = result.studies
    assert len(models_result.table) == len(rolling) * len(rotating)
    assert not models_result.table.isna().any().any()


def test_every_chosen_model_is_validated_with_its_own_messages():
    for model in CHOSEN_MODELS:
        for p in model.parameters:
            if p.default is not None:
                continue
            spec = {k: v for k, v in model_spec(model).items() if k != p.name}
            with pytest.raises(roadload.ScenarioError) as err:
                scenario_of({**BASE, model.aspect: spec})
            assert f"vehicles[0].{model.aspect}.{p.name}: required field is missing" in str(
                err.value
            )


def test_the_fuel_saving_of_the_new_models_is_a_fraction_of_the_fuel():
    quad, inertias = (
        models.get("rolling_resistance", "speed_quadratic"),
        models.get("rotating_masses", "inertias"),
    )
    result = roadload.run_scenario(scenario_of(vehicle_with(quad, inertias)))
    row = result.summary.iloc[0]
    assert 0 < row["fuel_saving_pct"] < 100
    assert math.isfinite(row["fuel_l_100km"])


def test_the_pdf_shows_every_models_equations_and_parameters():
    """The PDF's consumer of the registry: each vehicle's models with their equations,
    and each equation in the method's list (the context, rendered to HTML; no figure
    is drawn: the figures do not depend on the model)."""
    from roadload.exporters.pdf import document, render_html
    from roadload.report import report_context

    rolling = models.of_aspect("rolling_resistance")
    rotating = models.of_aspect("rotating_masses")
    vehicles = [
        {**vehicle_with(r, g), "id": f"v{i}"}
        for i, (r, g) in enumerate(itertools.zip_longest(rolling, rotating, fillvalue=rotating[0]))
    ]
    vehicles.append({**vehicle_with(rotating[0], road_load=True), "id": "coast"})
    # the recovery models: chosen by the fields a vehicle gives (issue 12)
    vehicles.append({**vehicle_with(rotating[0]), "id": "capped", "recovery_power_kw": 10})
    battery = {"usable_energy_kwh": 0.5, "assist_power_kw": 10}
    vehicles.append(
        {**vehicle_with(rotating[0]), "id": "battery", "recovery_power_kw": 10, "battery": battery}
    )
    result = roadload.run_scenario(scenario_of(*vehicles))
    report, _ = document(result, report_context(result))
    html = render_html(report)
    for model in models.MODELS:
        for e in model.equations:
            assert f"({e.number})" in html, (model.name, e.number)
        for p in model.parameters:
            assert p.label in html, (model.name, p.name)
        assert model.summary.split(":")[0] in html or model.name in html, model.name


def test_speed_quadratic_by_default_is_eq3_and_refuses_an_f_r_out_of_range():
    scenario = scenario_of({**BASE, "rolling_resistance": {"model": "speed_quadratic"}})
    f_r = interval_table(WLTC, scenario.vehicles[0])["f_r"].to_numpy()
    # c0 + (0.01/160) V against 0.01 (1 + V/160): two roundings apart at most
    np.testing.assert_allclose(f_r, 0.01 * (1 + V_KMH / 160), rtol=4e-16, atol=0)
    steep = {"model": "speed_quadratic", "c0": 0.5, "c1_per_kmh": 0.001, "c2_per_kmh2": 1e-5}
    with pytest.raises(roadload.ScenarioError) as err:
        scenario_of({**BASE, "rolling_resistance": steep})
    # at 250 km/h: 0.5 + 0.25 + 0.625 = 1.375
    assert str(err.value) == (
        "<scenario>: vehicles[0].rolling_resistance: f_r = c0 + c1 V + c2 V^2 is 1.375 at "
        "250 km/h; it must stay in [0, 1) from 0 to 250 km/h (below 0 the tyres would push "
        "the car, 1 or more is dragging)"
    )
