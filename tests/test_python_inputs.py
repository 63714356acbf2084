"""A notebook user needs no files: a scenario as a mapping, its cycles as DataFrames."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import roadload
from conftest import TABLE1_MAPPING
from roadload.errors import CycleError

CAR = {**TABLE1_MAPPING, "id": "car"}


def test_a_cycle_from_a_dataframe_runs_like_the_same_cycle_from_a_file(tmp_path):
    t = np.arange(0.0, 61.0)
    v = np.concatenate([np.linspace(0, 50, 21), np.full(20, 50.0), np.linspace(50, 0, 20)])
    frame = pd.DataFrame({"time_s": t, "speed_kmh": v, "grade_pct": np.full(t.size, 2.0)})
    cycle = roadload.cycle_from_frame(frame, "ramp")
    path = tmp_path / "ramp.csv"
    frame.to_csv(path, index=False)
    in_memory = roadload.parse_scenario({"scenario": "m", "cycles": [cycle], "vehicles": [CAR]})
    on_disk = roadload.parse_scenario(
        {"scenario": "m", "cycles": ["ramp.csv"], "vehicles": [CAR]}, base_dir=tmp_path
    )
    a = roadload.run_scenario(in_memory).summary
    b = roadload.run_scenario(on_disk).summary
    pd.testing.assert_frame_equal(a, b)  # the same numbers, to the bit
    assert in_memory.cycles[0].title == "User cycle ramp (given in Python)"
    assert in_memory.text.startswith("# cycles[0] (ramp): given in Python, 61 samples\n")
    assert in_memory.input_files == []


def test_a_frames_columns_are_checked_as_a_files():
    with pytest.raises(CycleError) as err:
        roadload.cycle_from_frame({"time_s": [0, 1, 2], "speed": [0, 5, 0]}, "x")
    assert "speed" in str(err.value) and "<frame x>" in str(err.value)
    with pytest.raises(CycleError) as err:
        roadload.cycle_from_frame({"time_s": [0, 1, 1], "speed_kmh": [0, 5, 0]}, "y")
    assert "<frame y>" in str(err.value)
    cycle = roadload.cycle_from_frame(
        {"time_s": [0, 1, 2], "speed_m_s": [0, 5, 0], "rpm": [800, 900, 800]},
        "z",
        ignore_columns=["rpm"],
    )
    assert cycle.speed_kmh.tolist() == [0.0, 18.0, 0.0]


def test_a_mapping_may_mix_python_cycles_with_built_in_ones():
    frame = pd.DataFrame({"time_s": [0.0, 10.0, 20.0], "speed_kmh": [0.0, 36.0, 0.0]})
    scenario = roadload.parse_scenario(
        {
            "scenario": "mixed",
            "cycles": ["nedc", roadload.cycle_from_frame(frame, "hop")],
            "vehicles": [CAR],
        }
    )
    assert [c.name for c in scenario.cycles] == ["nedc", "hop"]
    result = roadload.run_scenario(scenario)
    assert result.table("car", "hop")["distance_km"].iloc[-1] == pytest.approx(0.1)


@pytest.mark.parametrize(
    ("columns", "message"),
    [
        (
            {"time_s": [0, 1, 2], "speed_kmh": [0, float("nan"), 0]},
            "<frame x>: speed_kmh: row 2: nan is not a finite number",
        ),
        (
            {"time_s": [0, 1, 2], "speed_kmh": [0, 1]},
            "<frame x>: the columns must be of one length, they have time_s 3, speed_kmh 2",
        ),
        (
            {"time_s": [0, 1, 2], "speed_kmh": [True, False, True]},
            "<frame x>: speed_kmh: holds true/false values, not numbers",
        ),
        (
            {"time_s": [0, 1], 1: [0, 1], "1": [2, 3]},
            "<frame x>: two columns have the same name once written as text",
        ),
    ],
)
def test_a_bad_frame_is_refused_naming_the_column_and_row(columns, message):
    with pytest.raises(CycleError) as err:
        roadload.cycle_from_frame(columns, "x")
    assert str(err.value) == message


def test_a_run_pickles_without_its_tables_and_a_reader_cannot_change_them():
    """A cluster sends results between processes (plain pickle, the schema's model classes
    found by name); a table read and changed stays the reader's."""
    import pickle

    result = roadload.run_scenario(roadload.parse_scenario({"scenario": "p", "cycles": ["nedc"],
                                                            "vehicles": [CAR]}))  # fmt: skip
    copy = pickle.loads(pickle.dumps(result))
    assert type(copy.scenario.vehicles[0].rolling_resistance) is type(
        result.scenario.vehicles[0].rolling_resistance
    )
    pd.testing.assert_frame_equal(copy.table("car", "nedc"), result.table("car", "nedc"))
    table = result.table("car", "nedc")
    table["fuel_l"] = table["fuel_l"] * 2
    assert result.table("car", "nedc")["fuel_l"].sum() == pytest.approx(
        result.summary["fuel_l"].iloc[0], rel=1e-12
    )


def test_a_reference_names_a_user_cycle_called_like_a_built_in_alias():
    frame = pd.DataFrame({"time_s": [0.0, 10.0, 20.0], "speed_kmh": [0.0, 36.0, 0.0]})
    scenario = roadload.parse_scenario(
        {
            "scenario": "alias",
            "cycles": [roadload.cycle_from_frame(frame, "wltc")],
            "vehicles": [CAR],
            "references": [{"vehicle": "car", "cycle": "wltc", "fuel_l_100km": 5.0}],
        }
    )
    row = roadload.run_scenario(scenario).summary.iloc[0]
    assert (row["cycle"], row["reference_fuel_l_100km"]) == ("wltc", 5.0)
