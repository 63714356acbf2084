"""Plausibility checks (roadload.plausibility): each one warns just beyond its limit,
stays silent at it, and says exactly what looks wrong and where."""

from __future__ import annotations

import numpy as np
import pytest

import roadload
from conftest import TABLE1_VEHICLE, scenario_yaml
from roadload.cycles import make_cycle
from roadload.plausibility import cycle_warnings, scenario_warnings, vehicle_warnings

WHERE = "cycles[0] (c)"


def _warn(cycle) -> list[tuple[str, str]]:
    """(code, message) of every warning about a cycle."""
    return [(w.code, w.message) for w in cycle_warnings(cycle, cycle.facts(), None, WHERE)]


def _vehicle(**change):
    text = TABLE1_VEHICLE
    for key, value in change.items():
        old = next(line for line in text.splitlines() if line.strip().startswith(f"{key}:"))
        text = text.replace(old, f"    {key}: {value}")
    return roadload.parse_scenario(scenario_yaml(vehicles=text), None)


def _vehicle_warn(**change) -> list[tuple[str, str | None, str]]:
    scenario = _vehicle(**change)
    out = vehicle_warnings(scenario.vehicles[0], scenario.path, "vehicles[0]")
    return [(w.code, w.where, w.message) for w in out]


# -- acceleration beyond +-5 m/s2 ------------------------------------------------------


def test_acceleration_beyond_the_limit_warns():
    # 0 to 20 km/h in 1 s: 5.56 m/s2
    assert _warn(make_cycle("c", [0, 1, 2], [0, 20, 20])) == [
        (
            "acceleration",
            "acceleration up to 5.56 m/s2 and deceleration up to 0.00 m/s2, beyond +-5 m/s2: "
            "check the time and speed units",
        )
    ]


def test_deceleration_beyond_the_limit_warns():
    assert _warn(make_cycle("c", [0, 10, 11], [0, 20, 0])) == [
        (
            "acceleration",
            "acceleration up to 0.56 m/s2 and deceleration up to 5.56 m/s2, beyond +-5 m/s2: "
            "check the time and speed units",
        )
    ]


def test_acceleration_at_the_limit_is_silent():
    # 18 km/h in 1 s is 5 m/s2 exactly, and back down
    assert _warn(make_cycle("c", [0, 1, 2], [0, 18, 0])) == []


# -- grade beyond 15 % ------------------------------------------------------------------


def test_grade_beyond_15_percent_warns_uphill_and_downhill():
    t, v = [0, 10, 20], [0, 20, 20]
    expected = [
        (
            "grade",
            "grade reaches 16.0 %, beyond 15 % where the method's small-angle form "
            "(sin p = p) holds",
        )
    ]
    assert _warn(make_cycle("c", t, v, grade=[0, 0.16, 0.16])) == expected
    assert _warn(make_cycle("c", t, v, grade=[0, -0.16, 0.02])) == expected


def test_grade_at_15_percent_is_silent():
    assert _warn(make_cycle("c", [0, 10, 20], [0, 20, 20], grade=[-0.15, 0.15, 0.1])) == []


# -- a 'grade' (fraction) column that looks like percent --------------------------------


def test_grade_column_within_one_but_above_015_looks_like_percent():
    cycle = make_cycle("c", [0, 10, 20], [0, 20, 20], grade=[0, 0.3, 0.3], grade_column="grade")
    assert _warn(cycle) == [
        (
            "grade",
            "grade reaches 30.0 %, beyond 15 % where the method's small-angle form "
            "(sin p = p) holds",
        ),
        (
            "grade_percent",
            "the 'grade' column (a fraction) lies within +-1 but reaches 0.3: is it in percent? "
            "Name the column 'grade_pct' for percent",
        ),
    ]


def test_percent_hint_only_for_a_grade_column_within_one():
    t, v, p = [0, 10, 20], [0, 20, 20], [0, 0.3, 0.3]
    # the same grades from a grade_pct column, or given inline: steep, not a unit slip
    for meta in ({"grade_column": "grade_pct"}, {}):
        codes = [code for code, _ in _warn(make_cycle("c", t, v, grade=p, **meta))]
        assert codes == ["grade"], meta
    # beyond 1 it cannot be percent of a plausible grade either way: only "grade"
    steep = make_cycle("c", t, v, grade=[0, 1.5, 1.5], grade_column="grade")
    assert [code for code, _ in _warn(steep)] == ["grade"]
    # within 0.15 nothing at all
    flat = make_cycle("c", t, v, grade=[0, 0.15, -0.1], grade_column="grade")
    assert _warn(flat) == []


def test_grade_column_read_from_a_csv_file_warns_with_its_place(write):
    write(
        "hill.csv",
        "time_s,speed_kmh,grade\n0,0,0\n10,20,0.3\n20,20,0.3\n30,0,0\n",
    )
    path = write("s.yaml", scenario_yaml(cycles="[{file: hill.csv, name: hill}]"))
    result = roadload.run_scenario(roadload.load_scenario(path))
    assert [(w.code, w.file, w.where) for w in result.warnings] == [
        ("grade", path, "cycles[0] (hill)"),
        ("grade_percent", path, "cycles[0] (hill)"),
    ]
    assert str(result.warnings[1]) == (
        f"{path}: cycles[0] (hill): the 'grade' column (a fraction) lies within +-1 but "
        "reaches 0.3: is it in percent? Name the column 'grade_pct' for percent"
    )


# -- a slow, long cycle: m/s under a km/h header? ----------------------------------------


def test_slow_long_cycle_warns():
    t = np.arange(0, 701.0)
    v = np.where((t > 0) & (t < 700), 10.0, 0.0)
    assert _warn(make_cycle("c", t, v)) == [
        (
            "slow_cycle",
            "top speed 10.0 km/h over 12 min: is the speed in m/s under a km/h header?",
        )
    ]


def test_slow_cycle_of_ten_minutes_or_fast_cycle_is_silent():
    t = np.arange(0, 601.0)
    v = np.where((t > 0) & (t < 600), 10.0, 0.0)
    assert _warn(make_cycle("c", t, v)) == []  # 600 s is not more than 10 minutes
    t = np.arange(0, 1201.0)
    v = np.where((t > 0) & (t < 1200), 15.0, 0.0)
    assert _warn(make_cycle("c", t, v)) == []  # 15 km/h is not below 15 km/h


# -- vehicle mass outside 300 to 60,000 kg ------------------------------------------------


@pytest.mark.parametrize("mass", ["299", "60001"])
def test_mass_outside_the_range_warns(mass):
    assert _vehicle_warn(mass_kg=mass) == [
        (
            "mass",
            "vehicles[0].mass_kg",
            f"{mass} kg (vehicle 'ref-1200') is outside 300 to 60,000 kg",
        )
    ]


@pytest.mark.parametrize("mass", ["300", "1200", "60000"])
def test_mass_within_the_range_is_silent(mass):
    assert _vehicle_warn(mass_kg=mass) == []


# -- efficiencies below 0.1 ----------------------------------------------------------------


@pytest.mark.parametrize(
    "name", ["engine_efficiency", "driveline_efficiency", "recovery_efficiency"]
)
def test_efficiency_below_01_warns(name):
    assert _vehicle_warn(**{name: "0.09"}) == [
        (
            "efficiency",
            f"vehicles[0].{name}",
            "0.09 (vehicle 'ref-1200') is below 0.1: give the efficiency as a fraction (0.24, "
            "not 24 or 0.0024)",
        )
    ]


@pytest.mark.parametrize(
    "name", ["engine_efficiency", "driveline_efficiency", "recovery_efficiency"]
)
def test_efficiency_of_01_is_silent(name):
    assert _vehicle_warn(**{name: "0.1"}) == []


# -- the whole scenario ----------------------------------------------------------------------


def test_scenario_warnings_cycles_first_then_vehicles_and_run_keeps_them():
    text = scenario_yaml(
        cycles="[{name: jump, breakpoints: [[0, 0], [1, 20], [5, 20], [10, 0]]}]",
        vehicles=TABLE1_VEHICLE.replace("mass_kg: 1200", "mass_kg: 100"),
    )
    scenario = roadload.parse_scenario(text, None)
    result = roadload.run_scenario(scenario)
    assert [(w.code, w.where) for w in result.warnings] == [
        ("acceleration", "cycles[0] (jump)"),
        ("mass", "vehicles[0].mass_kg"),
    ]
    assert result.warnings == scenario_warnings(scenario, result.cycle_facts)
    assert str(result.warnings[1]) == (
        "<scenario>: vehicles[0].mass_kg: 100 kg (vehicle 'ref-1200') is outside 300 to 60,000 kg"
    )
    assert result.warnings[1].as_dict() == {
        "code": "mass",
        "file": None,
        "where": "vehicles[0].mass_kg",
        "message": "100 kg (vehicle 'ref-1200') is outside 300 to 60,000 kg",
    }


def test_a_plausible_scenario_has_no_warnings():
    result = roadload.run_scenario(roadload.parse_scenario(scenario_yaml(), None))
    assert result.warnings == []


# -- a road-load rolling term that turns negative within the cycles' speeds ---------------

COAST_DOWN = """
  - id: cd
    mass_kg: 1200
    road_load: {{f0_n: 100, f1_n_per_kmh: {f1}, f2_n_per_kmh2: 0.03}}
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
"""


def test_a_rolling_term_negative_at_the_top_speed_warns():
    # WLTC 3b tops at 131.3 km/h: 100 - 1.0 x 131.3 = -31.3 N
    scenario = roadload.parse_scenario(scenario_yaml(vehicles=COAST_DOWN.format(f1=-1.0)))
    (w,) = scenario.warnings
    assert (w.code, w.where) == ("road_load", "vehicles[0].road_load.f1_n_per_kmh")
    assert w.message == (
        "the rolling term f0 + f1 V (vehicle 'cd') is -31.3 N at 131.3 km/h (the cycles' top "
        "speed): a negative rolling resistance pushes the car; a coast-down fit's f1 may be "
        "slightly negative, f0 + f1 V should not"
    )


def test_a_slightly_negative_f1_that_keeps_the_term_positive_is_silent():
    # 100 - 0.7 x 131.3 = 8.1 N: still a resistance
    scenario = roadload.parse_scenario(scenario_yaml(vehicles=COAST_DOWN.format(f1=-0.7)))
    assert scenario.warnings == []
