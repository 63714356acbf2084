"""What a reviewer compares first: the source's printed values beside this tool's.

The paper (Section 5) prints 6.18 / 5.25 L/100 km for this backward-facing
method on WLTC 3b and 6.13 / 5.55 for its forward-facing model, with Eq. (18)
differences -0.69 % / 5.45 %; Section 6 reports 1650 kg from a 50 kg iteration.
"""

from __future__ import annotations

import pytest

import roadload
from conftest import SCENARIOS, scenario_yaml


@pytest.fixture(scope="module")
def table1():
    return roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_table1.yaml"))


def test_the_paper_scenario_carries_the_sources_values_beside_the_tools(table1):
    row = table1.summary.set_index("cycle").loc["wltc_class3b"]
    assert (row["published_fuel_l_100km"], row["published_hybrid_fuel_l_100km"]) == (6.18, 5.25)
    assert (row["published_diff_pct"], row["published_hybrid_diff_pct"]) == (-0.69, 5.45)
    assert row["published_source"] == "the paper's backward-facing estimate (Section 5)"
    # delta = (this tool - source) / source, computed here from the summary's own figures
    assert row["published_delta_pct"] == pytest.approx(
        (row["fuel_l_100km"] - 6.18) / 6.18 * 100, rel=1e-12
    )
    assert row["published_hybrid_delta_pct"] == pytest.approx(
        (row["hybrid_fuel_l_100km"] - 5.25) / 5.25 * 100, rel=1e-12
    )
    # and what they are: +0.38 % and +0.54 % (two printed decimals of the paper's values)
    assert row["published_delta_pct"] == pytest.approx(0.375, abs=0.005)
    assert row["published_hybrid_delta_pct"] == pytest.approx(0.542, abs=0.005)
    # Eq. (18) against the forward-facing model, as before
    assert row["diff_pct"] == pytest.approx((6.13 - row["fuel_l_100km"]) / 6.13 * 100, rel=1e-12)
    # a cycle without a reference has no published values
    other = table1.summary.set_index("cycle").loc["nedc"]
    assert other.isna()[["published_fuel_l_100km", "published_delta_pct"]].all()


def test_a_reference_may_give_only_the_sources_value_for_this_method():
    text = scenario_yaml(
        extra="references:\n  - {vehicle: ref-1200, cycle: wltc_class3b, "
        "published_fuel_l_100km: 6.18}\n"
    )
    row = roadload.run_scenario(roadload.parse_scenario(text)).summary.iloc[0]
    assert row["published_fuel_l_100km"] == 6.18
    assert row["diff_pct"] != row["diff_pct"]  # NaN: no reference model value


def test_a_printed_difference_needs_the_value_it_compares_with():
    text = scenario_yaml(
        extra="references:\n  - {vehicle: ref-1200, cycle: wltc_class3b, "
        "published_fuel_l_100km: 6.18, published_diff_pct: -0.69}\n"
    )
    with pytest.raises(roadload.ScenarioError) as err:
        roadload.parse_scenario(text, "s.yaml")
    assert str(err.value) == (
        "s.yaml: references[0]: published_diff_pct compares with fuel_l_100km: give it too"
    )


def test_the_section_6_solve_says_where_it_falls_on_the_papers_50_kg_grid():
    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_mass_study.yaml"))
    solve = next(s for s in result.studies if s.kind == "solve")
    assert solve.solution == pytest.approx(1578.63, abs=0.01)
    grid = solve.grid
    assert (grid.step, grid.below, grid.above) == (50.0, 1550.0, 1600.0)
    # the target (the conventional car's consumption) lies between the grid's figures
    assert grid.below_figure < solve.target.value < grid.above_figure
    assert solve.condition == (
        "the mild-hybrid consumption equals the conventional consumption at the scenario's "
        "vehicle mass of 1200 kg: 6.20 L/100 km"
    )


def test_a_solve_without_a_step_has_no_grid():
    study = (
        "studies:\n  - {id: s, kind: solve, vehicle: ref-1200, field: mass_kg, "
        "cycle: wltc_class3b, figure: fuel_l_100km, target: 6.5, bounds: [1000, 2000]}\n"
    )
    result = roadload.run_scenario(roadload.parse_scenario(scenario_yaml(extra=study)))
    (solve,) = result.studies
    assert solve.grid is None
    assert solve.condition == (
        "the conventional consumption of Reference car (Table 1) equals 6.50 L/100 km"
    )


def test_the_solve_states_its_difference_from_the_published_mass_in_one_sign():
    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_mass_study.yaml"))
    solve = next(s for s in result.studies if s.kind == "solve")
    assert solve.difference == pytest.approx(1578.63 - 1650, abs=0.01)
    # the same sign as the difference: this tool's mass is 4.3 % below the paper's
    assert solve.delta_pct == pytest.approx((solve.solution - 1650) / 1650 * 100, rel=1e-12)
    assert solve.delta_pct < 0 < solve.difference_pct  # Eq. (18) is reference minus estimate
