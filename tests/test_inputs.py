"""Hostile inputs: only regular files are read, and errors quote little of any file."""

from __future__ import annotations

import os

import pytest

import roadload
from conftest import scenario_yaml
from roadload import cycles as cyc
from roadload import studies
from roadload.errors import CycleError, InputFileError, ScenarioError
from roadload.inputs import check_regular_file, excerpt
from roadload.yamlio import load_yaml_file


@pytest.fixture(params=["fifo", "dev_zero", "folder"])
def not_regular(request, tmp_path):
    """A path that is not a regular file, and what the error says it is."""
    path = tmp_path / "input.csv"
    if request.param == "fifo":
        os.mkfifo(path)
        return path, "is a FIFO (named pipe)"
    if request.param == "dev_zero":
        path.symlink_to("/dev/zero")
        return path, "resolves to /dev/zero, which is a character device"
    path.mkdir()
    return path, "is a folder"


def test_check_regular_file_refuses_before_opening(not_regular):
    path, kind = not_regular
    # opening a FIFO would block this test: the check must come first
    with pytest.raises(InputFileError) as err:
        check_regular_file(path)
    assert str(err.value) == f"{path}: {kind}, not a regular file; only regular files are read"


def test_check_regular_file_returns_the_resolved_path(write):
    target = write("real.csv", "time_s,speed_kmh\n")
    link = target.parent / "link.csv"
    link.symlink_to(target)
    assert check_regular_file(link) == target.resolve()


def test_every_reader_refuses_what_is_not_a_regular_file(not_regular):
    path, kind = not_regular
    expected = f"{path}: {kind}, not a regular file; only regular files are read"
    with pytest.raises(CycleError) as err:
        cyc.read_cycle_file(path)
    assert str(err.value) == expected
    with pytest.raises(InputFileError) as err:
        studies.read_reference_series(path)
    assert str(err.value) == expected
    with pytest.raises(InputFileError) as err:
        load_yaml_file(path)
    assert str(err.value) == expected
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    assert str(err.value) == expected


def test_a_cycle_entry_that_is_a_fifo_is_refused(tmp_path, write):
    os.mkfifo(tmp_path / "pipe.csv")
    path = write("s.yaml", scenario_yaml(cycles="[pipe.csv]"))
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    pipe = tmp_path / "pipe.csv"
    assert str(err.value) == (
        f"{path}: cycles[0]: {pipe}: is a FIFO (named pipe), not a regular file; "
        "only regular files are read"
    )


def test_excerpt_is_short_and_printable():
    assert excerpt("speed") == "speed"
    assert excerpt("a\x1b[31mb\nc\td") == "a?[31mb?c?d"
    long = "x" * 100
    assert excerpt(long) == "x" * 37 + "..."
    assert len(excerpt(long)) == 40


def test_a_bad_cell_is_quoted_short_and_sanitised(write):
    path = write("bad.csv", "time_s,speed_kmh\n0,0\n1,\x1b[2J" + "y" * 500 + "\n")
    with pytest.raises(CycleError) as err:
        cyc.read_cycle_file(path)
    assert str(err.value) == (
        f"{path}: row 3: column 'speed_kmh': '?[2J{'y' * 33}...' is not a finite number"
    )


# -- files outside the scenario's folder: no content in messages ------------------


@pytest.fixture
def outside(tmp_path):
    """A scenario folder and a secret-looking file beside (not in) it."""
    (tmp_path / "scen").mkdir()
    (tmp_path / "secret.csv").write_text("s3cr3t:x:0:0,/home/s3cr3t:/bin/bash\n1,2\n3,4\n")
    return tmp_path / "scen"


@pytest.mark.parametrize("entry", ["../secret.csv", "{file: ../secret.csv}", "ABSOLUTE"])
def test_a_file_outside_the_scenarios_folder_is_not_quoted(outside, entry):
    secret = outside.parent / "secret.csv"
    entry = entry.replace("ABSOLUTE", str(secret))
    path = outside / "s.yaml"
    path.write_text(scenario_yaml(cycles=f"[{entry}]"))
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    message = str(err.value)
    assert "s3cr3t" not in message and "bash" not in message
    shown = secret if entry == str(secret) else outside / "../secret.csv"
    assert message == (
        f"{path}: cycles[0]: {shown}: "
        "row 1: column 1 is not a known column (its name is not shown: the file is outside "
        "the scenario's folder); known columns are time_s, speed_kmh, speed_m_s, speed_mph, "
        "grade, grade_pct, elevation_m; a column you mean to leave out goes in the cycle's "
        "ignore_columns"
    )


def test_a_bad_cell_outside_the_scenarios_folder_is_not_quoted(outside):
    (outside.parent / "data.csv").write_text("time_s,speed_kmh\n0,0\n1,hunter2\n")
    path = outside / "s.yaml"
    path.write_text(scenario_yaml(cycles="[../data.csv]"))
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    assert str(err.value) == (
        f"{path}: cycles[0]: {outside / '../data.csv'}: row 3: column 'speed_kmh': the cell "
        "(not shown: the file is outside the scenario's folder) is not a finite number"
    )


def test_a_symlink_out_of_the_folder_counts_as_outside(outside):
    (outside / "inside.csv").symlink_to(outside.parent / "secret.csv")
    path = outside / "s.yaml"
    path.write_text(scenario_yaml(cycles="[inside.csv]"))
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    assert "s3cr3t" not in str(err.value)
    assert "its name is not shown" in str(err.value)


def test_a_file_in_the_scenarios_folder_is_quoted(outside):
    (outside / "log.csv").write_text("time_s,speed_kmh,rpm\n0,0,800\n1,1,900\n")
    path = outside / "s.yaml"
    path.write_text(scenario_yaml(cycles="[log.csv]"))
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    assert str(err.value) == (
        f"{path}: cycles[0]: {outside / 'log.csv'}: row 1: unknown column 'rpm': known columns "
        "are time_s, speed_kmh, speed_m_s, speed_mph, grade, grade_pct, elevation_m; a column "
        "you mean to leave out goes in the cycle's ignore_columns"
    )


def test_a_scenario_nested_too_deeply_is_a_named_error(write):
    # PyYAML's own parser recursed into a RecursionError that stopped the whole batch;
    # libyaml (used where PyYAML has it) stops at its nesting limit
    path = write("deep.yaml", "scenario: [" + "[" * 5000 + "]" * 5000 + "]\n")
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    assert str(err.value) in (
        f"{path}: line 1, column 1010: not valid YAML: exceeded maximum nesting depth",
        f"{path}: not valid YAML here: nested too deeply (hundreds of levels)",
    )


def test_a_scenario_file_too_large_is_refused_unread(write, monkeypatch):
    from roadload import yamlio

    monkeypatch.setattr(yamlio, "MAX_YAML_BYTES", 100)
    monkeypatch.setattr(roadload.scenario, "MAX_YAML_BYTES", 100)
    path = write("big.yaml", "scenario: x\ndescription: '" + "y" * 200 + "'\n")
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    assert str(err.value) == (
        f"{path}: the file has 228 bytes, more than the 100 a YAML file may have"
    )
    with pytest.raises(InputFileError):
        yamlio.load_yaml_file(path)
