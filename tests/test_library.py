"""The library API: scenarios from mappings, typed errors for bad input, results by name."""

from __future__ import annotations

import datetime

import numpy as np
import pandas as pd
import pytest
import yaml

import roadload
from conftest import scenario_yaml
from roadload.errors import CycleError, RoadloadError, ScenarioError, UnknownResultError


def mapping(**changes) -> dict:
    doc = yaml.safe_load(scenario_yaml())
    doc.update(changes)
    return doc


def error_of(source, **kwargs) -> str:
    with pytest.raises(ScenarioError) as err:
        roadload.parse_scenario(source, **kwargs)
    return str(err.value)


# -- parse_scenario(mapping) --------------------------------------------------


def test_a_mapping_gives_the_same_scenario_as_its_yaml():
    from_text = roadload.run_scenario(roadload.parse_scenario(scenario_yaml()))
    s = roadload.parse_scenario(mapping())
    assert s.path is None
    assert yaml.safe_load(s.text) == mapping()  # the PDF attaches this text
    assert s.text.startswith("scenario: test\ntitle: test scenario\n")  # the file's key order
    from_mapping = roadload.run_scenario(s)
    assert from_mapping.summary.equals(from_text.summary)


def test_a_mapping_takes_numpy_numbers_and_tuples():
    doc = mapping(cycles=[{"name": "ramp", "breakpoints": ((0, 0), (10, np.float64(20)))}])
    doc["vehicles"][0]["mass_kg"] = np.int64(1300)
    s = roadload.parse_scenario(doc)
    assert s.vehicles[0].mass_kg == 1300 and s.cycles[0].speed_kmh.max() == 20
    assert "mass_kg: 1300\n" in s.text


def test_relative_cycle_files_resolve_against_base_dir(tmp_path, write):
    write("cyc/route.csv", "time_s,speed_kmh\n0,0\n10,36\n20,0\n")
    s = roadload.parse_scenario(mapping(cycles=["cyc/route.csv"]), base_dir=tmp_path)
    assert s.cycles[0].name == "route"
    assert s.input_files == [tmp_path / "cyc/route.csv"]


def test_relative_cycle_files_default_to_the_current_directory(tmp_path, write, monkeypatch):
    write("route.csv", "time_s,speed_kmh\n0,0\n10,36\n20,0\n")
    monkeypatch.chdir(tmp_path)
    assert roadload.parse_scenario(mapping(cycles=["route.csv"])).cycles[0].name == "route"


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"vehicles": [{"id": "a", 3: "x"}]},
            "<scenario>: vehicles[0]: keys must be strings, got 3 (int)",
        ),
        (
            {"cycles": {"nedc"}},
            "<scenario>: cycles: set {'nedc'} is not a YAML value; use a mapping, a list, a "
            "string, a number, a boolean or null",
        ),
        (
            {"title": object},
            "<scenario>: title: type <class 'object'> is not a YAML value; use a mapping, a "
            "list, a string, a number, a boolean or null",
        ),
    ],
)
def test_non_yaml_mappings_are_refused_with_the_place(change, message):
    assert error_of(mapping(**change)) == message


def test_a_mapping_that_contains_itself_is_refused():
    doc = mapping()
    doc["description"] = {}
    doc["description"]["again"] = doc["description"]
    message = error_of(doc, path="s.yaml")
    assert message == "s.yaml: description" + ".again" * 49 + ": nested deeper than 50 levels"


def test_a_date_in_a_mapping_is_what_a_yaml_timestamp_is():
    text = scenario_yaml().replace("title: test scenario", "title: 2026-01-02")
    assert error_of(mapping(title=datetime.date(2026, 1, 2))) == error_of(text)
    assert error_of(text) == (
        "<scenario>: title: input should be a valid string (got datetime.date(2026, 1, 2))"
    )


def test_a_mapping_is_validated_like_a_file():
    doc = mapping()
    doc["vehicles"][0]["mass_kg"] = -1
    assert error_of(doc, path="built.yaml") == (
        "built.yaml: vehicles[0].mass_kg: input should be greater than or equal to 1 (got -1)"
    )


def test_a_non_mapping_source_is_a_programming_error():
    with pytest.raises(TypeError, match="parse_scenario takes YAML text or a mapping, not int"):
        roadload.parse_scenario(3)
    with pytest.raises(TypeError, match="load_scenario reads a file; pass a mapping"):
        roadload.load_scenario({"scenario": "x"})


# -- load_scenario: every bad file is a ScenarioError -------------------------


def test_load_scenario_bad_files(tmp_path):
    (tmp_path / "latin1.yaml").write_bytes(b"scenario: caf\xe9\n")
    cases = {
        tmp_path / "missing.yaml": "file not found",
        tmp_path: "is a folder, not a regular file; only regular files are read",
        tmp_path / "latin1.yaml": "not UTF-8 text (invalid continuation byte)",
    }
    for path, message in cases.items():
        with pytest.raises(ScenarioError) as err:
            roadload.load_scenario(path)
        assert str(err.value) == f"{path}: {message}"
        with pytest.raises(ScenarioError):
            roadload.load_scenario(str(path))  # a str path too


def test_public_functions_raise_roadload_errors_on_bad_input(tmp_path):
    with pytest.raises(CycleError):
        roadload.load_builtin("no-such-cycle")
    with pytest.raises(CycleError):
        roadload.read_cycle_file(tmp_path / "missing.csv")
    with pytest.raises(CycleError):
        roadload.cycle_from_breakpoints("c", [0, 10], [0, -5])
    with pytest.raises(RoadloadError):
        roadload.parse_scenario("scenario: [")


# -- results --------------------------------------------------------------------


@pytest.fixture(scope="module")
def result():
    text = scenario_yaml(cycles="[wltc, nedc]") + (
        "\nstudies:\n"
        "  - {id: m, kind: sweep, field: mass_kg, values: [1000, 1100]}\n"
        "  - {id: bad, kind: sweep, field: wings_m2, values: [1]}\n"
    )
    return roadload.run_scenario(roadload.parse_scenario(text, "s.yaml"))


def test_result_table_takes_aliases(result):
    # each read is a reader's own (shallow) copy of the same table
    pd.testing.assert_frame_equal(
        result.table("ref-1200", "wltc"), result.table("ref-1200", "wltc_class3b")
    )
    pd.testing.assert_frame_equal(
        result.table("ref-1200", "NEDC"), result.tables[("ref-1200", "nedc")]
    )


def test_result_table_error_lists_what_there_is(result):
    with pytest.raises(UnknownResultError) as err:
        result.table("ref-1300", "us06")
    assert isinstance(err.value, KeyError) and isinstance(err.value, RoadloadError)
    assert str(err.value) == (
        "no table for vehicle 'ref-1300' on cycle 'us06'; the run has (vehicle, cycle): "
        "(ref-1200, wltc_class3b), (ref-1200, nedc)"
    )


def test_result_repr_is_a_summary_not_a_dump(result):
    assert repr(result) == (
        "<ScenarioResult 'test': 1 vehicle(s) x 2 cycle(s)\n"
        "  studies: m (sweep)\n"
        "  failed studies: studies[1] (bad)\n"
        "  warnings: 0>"
    )


def test_the_public_names():
    for name in ("field_limits", "UnknownResultError", "parse_scenario", "load_scenario"):
        assert name in roadload.__all__


def test_scenario_vehicle_error_lists_the_vehicles(result):
    assert result.scenario.vehicle("ref-1200").mass_kg == 1200
    with pytest.raises(UnknownResultError) as err:
        result.scenario.vehicle("ref-1300")
    assert isinstance(err.value, KeyError)
    assert str(err.value) == "no vehicle 'ref-1300' in scenario 'test'; vehicles: ref-1200"


def test_the_readmes_python_examples_run_as_written(tmp_path, monkeypatch):
    """Each ```python block of the README, run in order in a folder holding the shipped
    scenarios: an example a reader copies must work (and says what it shows)."""
    import re
    import subprocess
    import sys

    from conftest import SCENARIOS

    readme = (SCENARIOS.parent / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", readme, re.S | re.M)
    assert len(blocks) >= 2
    (tmp_path / "scenarios").symlink_to(SCENARIOS)
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        namespace: dict = {}
        exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102 - the README's own code
        assert "result" in namespace and not namespace["result"].summary.empty
        # as ruff formats the project's code
        check = subprocess.run(
            [sys.executable, "-m", "ruff", "format", "--check", "--line-length", "100", "-"],
            input=block,
            capture_output=True,
            text=True,
        )
        assert check.returncode == 0, block
    assert (tmp_path / "reports" / "paper-table1" / "summary.csv").is_file()
