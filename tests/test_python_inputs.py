"""A notebook user needs no files: a scenario as a mapping, its cycles as DataFrames."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import roadload
from roadload.errors import CycleError

CAR = {
    "id": "car",
    "mass_kg": 1200,
    "drag_coefficient": 0.30,
    "frontal_area_m2": 2.0,
    "engine_efficiency": 0.24,
    "driveline_efficiency": 0.92,
    "recovery_efficiency": 0.65,
    "fuel": "E10",
}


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
