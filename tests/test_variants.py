"""A variants scenario compares its vehicles with a baseline (the first, or ``baseline:``)."""

from __future__ import annotations

import pytest

import roadload
from conftest import SCENARIOS, scenario_yaml


@pytest.fixture(scope="module")
def hill():
    return roadload.run_scenario(roadload.load_scenario(SCENARIOS / "hill_variants.yaml"))


def test_each_variant_lists_what_it_changes_from_the_base_car(hill):
    assert hill.variants.baseline == "base"
    assert hill.variants.differs == {
        "base": (),
        "base-heavy": ("mass_kg",),
        "base-low-drag": ("drag_coefficient",),
        "base-eq4": ("model:rolling_resistance", "mu_s", "mu_k"),
    }


def test_the_deltas_are_the_summarys_differences(hill):
    table = hill.variants.table.set_index(["vehicle", "cycle"])
    summary = hill.summary.set_index(["vehicle", "cycle"])
    for (vehicle, cycle), row in table.iterrows():
        base = summary.loc[("base", cycle)]
        mine = summary.loc[(vehicle, cycle)]
        for name in ("fuel_l_100km", "hybrid_fuel_l_100km", "max_force_wheel_n"):
            # the same subtraction: exact
            assert row[f"delta_{name}"] == mine[name] - base[name]
            assert row[f"delta_{name}_pct"] == pytest.approx(
                (mine[name] - base[name]) / abs(base[name]) * 100, rel=1e-12
            )
    # +250 kg costs fuel on both cycles; the low-drag body saves it
    assert (table.loc["base-heavy", "delta_fuel_l_100km"] > 0).all()
    assert (table.loc["base-low-drag", "delta_fuel_l_100km"] < 0).all()


SECOND = """
  - id: light
    inherits: ref-1200
    mass_kg: 1000
"""


def test_a_scenario_may_name_its_baseline():
    from conftest import TABLE1_VEHICLE

    text = scenario_yaml(vehicles=TABLE1_VEHICLE + SECOND, extra="baseline: light\n")
    result = roadload.run_scenario(roadload.parse_scenario(text))
    assert result.variants.baseline == "light"
    row = result.variants.table.set_index("vehicle").loc["ref-1200"]
    assert row["delta_fuel_l_100km"] > 0  # the 1200 kg car burns more than the 1000 kg one


def test_an_unknown_baseline_is_an_error_naming_the_vehicles():
    from conftest import TABLE1_VEHICLE

    text = scenario_yaml(vehicles=TABLE1_VEHICLE + SECOND, extra="baseline: lite\n")
    with pytest.raises(roadload.ScenarioError) as err:
        roadload.parse_scenario(text, "s.yaml")
    assert str(err.value) == "s.yaml: baseline: unknown vehicle 'lite'; vehicles: ref-1200, light"


def test_one_vehicle_has_nothing_to_compare():
    result = roadload.run_scenario(roadload.parse_scenario(scenario_yaml()))
    assert result.variants is None


def test_what_a_variant_inherits_is_recorded_for_the_workbook(hill):
    own = {vid: set(v.parameters) - v.inherited for vid, v in hill.vehicles.items()}
    assert hill.vehicles["base"].parent is None and hill.vehicles["base"].inherited == frozenset()
    assert {vid: v.parent for vid, v in hill.vehicles.items() if v.parent} == {
        "base-heavy": "base",
        "base-low-drag": "base",
        "base-eq4": "base",
    }
    assert own["base-heavy"] == {"mass_kg"}
    assert own["base-low-drag"] == {"drag_coefficient"}
    assert own["base-eq4"] == {"mu_s", "mu_k"}  # its rolling-resistance model is its own
    # an inherited parameter has the parent's value
    for v in hill.vehicles.values():
        for name in v.inherited:
            assert v.parameters[name] == hill.vehicles[v.parent].parameters[name]


def test_every_parameter_carries_its_range():
    from roadload import models

    for p in (*models.ALL_VEHICLE_PARAMETERS, *models.CONSTANT_PARAMETERS):
        assert p.limit is not None and p.limit.reason, p.name
