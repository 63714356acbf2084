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
        return path, f"{path} is a FIFO (named pipe)"
    if request.param == "dev_zero":
        path.symlink_to("/dev/zero")
        return path, "/dev/zero is a character device"
    path.mkdir()
    return path, f"{path} is a folder"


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
        f"{path}: cycles[0]: {pipe}: {pipe} is a FIFO (named pipe), not a regular file; "
        "only regular files are read"
    )


def test_excerpt_is_short_and_printable():
    assert excerpt("speed") == "speed"
    assert excerpt("a\x1b[31mb\nc\td") == "a?[31mb?c?d"
    long = "x" * 100
    assert excerpt(long) == "x" * 37 + "..."
    assert len(excerpt(long)) == 40
