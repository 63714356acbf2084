"""Issue 11: a workbook report wrote, edited (or not) and read back, is the scenario it shows.

Every shipped scenario is written once per module (``-f xlsx``); each test edits a
copy with openpyxl (as a user's spreadsheet would) and compares the run with a
YAML run of the same values. A cell keeps 16 significant digits and every edit
here is a short decimal, so the comparisons are exact (check_exact=True).
"""

from __future__ import annotations

from pathlib import Path

import openpyxl
import pandas as pd
import pytest

import roadload
from conftest import SCENARIOS, run
from roadload.workbooks import read_workbook
from roadload.yamlio import load_yaml_file

SCENARIO_FILES = sorted(SCENARIOS.glob("*.yaml"))
HILL = SCENARIOS / "hill_variants.yaml"
TABLE1 = SCENARIOS / "paper_table1.yaml"


@pytest.fixture(scope="module")
def books(tmp_path_factory) -> dict[str, Path]:
    """{scenario file stem: the workbook report wrote for it}, written once in one batch."""
    out = tmp_path_factory.mktemp("books")
    result = run(*SCENARIO_FILES, "-o", out, "-f", "xlsx", "-q")
    assert result.exit_code == 0, result.output
    found = {}
    for path in SCENARIO_FILES:
        sid = load_yaml_file(path)["scenario"]
        found[path.stem] = out / sid / f"{sid}.xlsx"
        assert found[path.stem].is_file()
    return found


def name_of(vehicle_id: str, field: str) -> str:
    return f"{vehicle_id.replace('-', '_')}_{field}"


def cell(wb, name: str):
    sheet, ref = next(iter(wb.defined_names[name].destinations))
    return wb[sheet][ref.replace("$", "")]


def edited(src: Path, dst: Path, values: dict | None = None, change=None) -> Path:
    """A copy of workbook ``src`` at ``dst`` with named cells set (and ``change(wb)`` done)."""
    wb = openpyxl.load_workbook(src)
    for name, value in (values or {}).items():
        cell(wb, name).value = value
    if change is not None:
        change(wb)
    wb.save(dst)
    return dst


def yaml_run(mapping: dict) -> roadload.ScenarioResult:
    return roadload.run_scenario(roadload.parse_scenario(mapping, base_dir=SCENARIOS))


def assert_same(got: roadload.ScenarioResult, want: roadload.ScenarioResult) -> None:
    pd.testing.assert_frame_equal(got.summary, want.summary, check_exact=True)
    pd.testing.assert_frame_equal(got.phases, want.phases, check_exact=True)


def vehicle(mapping: dict, vid: str) -> dict:
    return next(v for v in mapping["vehicles"] if v["id"] == vid)


# -- 1. round trip on every shipped scenario -----------------------------------------

CHILD_EDITS = {
    # scenario stem: (child id, {field: value}); the
    # first field is inherited (its cell a formula of the parent's), the second overridden
    "hill_variants": ("base-heavy", {"drag_coefficient": 0.295, "mass_kg": 1612.5}),
    "paper_rolling_resistance": ("ref-1200-eq4", {"mass_kg": 1250.5, "mu_s": 0.0115}),
}


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=lambda p: p.stem)
def test_unedited_workbook_runs_as_its_yaml(books, path):
    got = roadload.run_scenario(read_workbook(books[path.stem]))
    assert_same(got, roadload.run_scenario(roadload.load_scenario(path)))


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=lambda p: p.stem)
def test_edited_inputs_run_as_the_yaml_with_those_values(books, path, tmp_path):
    mapping = load_yaml_file(path)
    first = mapping["vehicles"][0]
    assert "road_load" not in first  # no shipped scenario has one (else: f2_n_per_kmh2)
    values = {
        name_of(first["id"], "mass_kg"): 1234.5,
        name_of(first["id"], "drag_coefficient"): 0.287,
    }
    first["mass_kg"], first["drag_coefficient"] = 1234.5, 0.287
    if path.stem in CHILD_EDITS:
        vid, fields = CHILD_EDITS[path.stem]
        child = vehicle(mapping, vid)
        (inherited, a), (overridden, b) = fields.items()
        wb = openpyxl.load_workbook(books[path.stem], read_only=False)
        assert str(cell(wb, name_of(vid, inherited)).value).startswith("=")
        assert isinstance(cell(wb, name_of(vid, overridden)).value, int | float)
        wb.close()
        values[name_of(vid, inherited)] = a
        values[name_of(vid, overridden)] = b
        child[inherited] = a
        if overridden == "mu_s":
            child["rolling_resistance"]["mu_s"] = b
        else:
            child[overridden] = b
    book = edited(books[path.stem], tmp_path / "edited.xlsx", values)
    # exact: a cell keeps 16 significant digits and the edits are short decimals
    assert_same(roadload.run_scenario(read_workbook(book)), yaml_run(mapping))


# -- 2. a model dropdown switched ----------------------------------------------------


def test_model_dropdown_switched(books, tmp_path):
    book = edited(
        books["hill_variants"],
        tmp_path / "switched.xlsx",
        {"base_low_drag_rolling_resistance_model": "speed_quadratic"},
    )
    mapping = load_yaml_file(HILL)
    vehicle(mapping, "base-low-drag")["rolling_resistance"] = {"model": "speed_quadratic"}
    assert_same(roadload.run_scenario(read_workbook(book)), yaml_run(mapping))


# -- 3. a constant and a reference value ---------------------------------------------


def test_constant_and_reference_changed(books, tmp_path):
    book = edited(
        books["paper_table1"],
        tmp_path / "constants.xlsx",
        {"air_density_kg_m3": 1.2, "reference_1_fuel_l_100km": 6.25},
    )
    mapping = load_yaml_file(TABLE1)
    mapping["constants"]["air_density_kg_m3"] = 1.2
    mapping["references"][0]["fuel_l_100km"] = 6.25
    scenario = read_workbook(book)
    want = roadload.parse_scenario(mapping, base_dir=SCENARIOS)
    assert scenario.references == want.references
    assert_same(roadload.run_scenario(scenario), roadload.run_scenario(want))
