"""Workbooks as scenarios: the cases a second read of the change found (each was a bug)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import openpyxl
import pytest

import roadload
from conftest import SCENARIOS, run
from roadload.errors import ScenarioError
from roadload.workbooks import read_workbook
from roadload.workbooks.template import write_input_workbook
from roadload.yamlio import load_yaml_text

COAST = """scenario: coast
cycles: [nedc]
vehicles:
  - id: coast
    mass_kg: 1400
    road_load: {f0_lbf: 30.1, f1_lbf_per_mph: 0.171, f2_lbf_per_mph2: 0.0193}
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
  - id: coast-heavy
    inherits: coast
    mass_kg: 1600
"""


def cell(wb, name: str):
    sheet, ref = next(iter(wb.defined_names[name].destinations))
    return wb[sheet][ref.replace("$", "")]


def workbook_of(text: str, folder: Path, name: str = "s.yaml") -> Path:
    """The workbook report writes for the scenario ``text`` (saved in ``folder``)."""
    scenario = folder / name
    scenario.write_text(text, encoding="utf-8")
    result = run(scenario, "-o", folder / "out", "-f", "xlsx", "-q")
    assert result.exit_code == 0, result.output
    sid = load_yaml_text(text)["scenario"]
    return folder / "out" / sid / f"{sid}.xlsx"


def edited(src: Path, dst: Path, values: dict, change=None) -> Path:
    wb = openpyxl.load_workbook(src)
    for name, value in values.items():
        cell(wb, name).value = value
    if change is not None:
        change(wb)
    wb.save(dst)
    return dst


def problems(book: Path) -> list:
    with pytest.raises(ScenarioError) as caught:
        read_workbook(book)
    return caught.value.problems


@pytest.fixture(scope="module")
def hill(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("hill")
    result = run(SCENARIOS / "hill_variants.yaml", "-o", out, "-f", "xlsx", "-q")
    assert result.exit_code == 0, result.output
    return out / "hill-variants" / "hill-variants.xlsx"


def test_an_edit_keeps_the_other_values_of_its_block_to_the_last_digit(tmp_path):
    """US road-load inputs are converted to SI with 17 digits; a cell keeps 16 (15 after a
    re-save). Editing f1 must leave f0 and f2 (and the variant's, through inheritance) at
    the converted values, as the same edit of the YAML does."""
    book = edited(workbook_of(COAST, tmp_path), tmp_path / "e.xlsx", {"coast_f1_n_per_kmh": 0.35})
    got = roadload.run_scenario(read_workbook(book))
    want_text = COAST.replace(
        "road_load: {f0_lbf: 30.1, f1_lbf_per_mph: 0.171, f2_lbf_per_mph2: 0.0193}",
        "road_load: {f0_n: %r, f1_n_per_kmh: 0.35, f2_n_per_kmh2: %r}",
    )
    si = roadload.parse_scenario(COAST).vehicles[0].road_load
    want_text = want_text % (si.f0_n, si.f2_n_per_kmh2)
    want = roadload.run_scenario(roadload.parse_scenario(want_text))
    assert got.summary.equals(want.summary)


def test_a_number_typed_in_a_name_is_its_digits(hill, tmp_path):
    book = edited(hill, tmp_path / "e.xlsx", {"base_name": 1234567, "scenario_id": 2024})
    scenario = read_workbook(book)
    assert scenario.vehicles[0].name == "1234567"
    assert scenario.id == "2024"


def test_a_changed_parameter_of_a_model_the_vehicle_does_not_use_is_an_error(hill, tmp_path):
    book = edited(hill, tmp_path / "e.xlsx", {"base_heavy_c0": 0.5})
    ((where, message),) = problems(book)
    assert where.endswith("(base_heavy_c0)")
    assert message == (
        "was changed, but base-heavy does not read it: its rolling resistance model is "
        "speed_linear (it is read by speed_quadratic); choose that model in the dropdown, or "
        "undo the change"
    )


def test_a_reference_problem_names_a_cell_of_the_reference(tmp_path):
    out = tmp_path / "out"
    assert run(SCENARIOS / "paper_table1.yaml", "-o", out, "-f", "xlsx", "-q").exit_code == 0
    book = edited(out / "paper-table1" / "paper-table1.xlsx", tmp_path / "e.xlsx",
                  {"reference_1_fuel_l_100km": None})  # fmt: skip
    ((where, message),) = problems(book)
    assert where.startswith("Summary!") and "(reference_1_" in where
    assert message == "published_diff_pct compares with fuel_l_100km: give it too"


def test_a_broken_source_sheet_is_an_error_not_a_crash(hill, tmp_path):
    def break_state(wb):
        ws = wb["roadload"]
        ws["B3"] = json.dumps({"version": 1})
        for col in range(3, ws.max_column + 1):
            ws.cell(row=3, column=col).value = None

    book = edited(hill, tmp_path / "e.xlsx", {}, break_state)
    assert problems(book) == [
        (
            None,
            "its source sheet is not one this roadload wrote; write the workbook again with report",
        )
    ]


def test_stop_start_as_true_or_false_in_both_kinds_of_workbook(tmp_path):
    text = COAST.replace("    mass_kg: 1600\n", "    mass_kg: 1600\n    idle_fuel_l_h: 0.8\n")
    book = edited(workbook_of(text, tmp_path), tmp_path / "e.xlsx",
                  {"coast_heavy_stop_start": True})  # fmt: skip
    assert read_workbook(book).vehicles[1].stop_start == 1.0
    new = write_input_workbook(tmp_path / "in.xlsx", example=True)
    wb = openpyxl.load_workbook(new)
    ws = wb["Vehicles"]
    keys = [c.value for c in ws[5]]
    ws.cell(row=6, column=keys.index("stop_start") + 1).value = True
    wb.save(new)
    assert read_workbook(new).vehicles[0].stop_start == 1.0


def test_an_edited_id_is_known_to_the_batch_before_the_run(hill, tmp_path):
    a = shutil.copy(hill, tmp_path / "a.xlsx")
    b = edited(hill, tmp_path / "b.xlsx", {"scenario_id": "hill-edited"})
    result = run(a, b, "-o", tmp_path / "out", "-f", "csv", "-q")
    assert result.exit_code == 0, result.output
    assert {p.name for p in (tmp_path / "out").iterdir()} == {"hill-variants", "hill-edited"}


def test_a_compare_study_s_series_is_found_where_the_scenario_was(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    t = [0.0, 1.0, 2.0, 3.0]
    (src / "ramp.csv").write_text(
        "time_s,speed_kmh\n" + "".join(f"{a},{a * 10}\n" for a in t), encoding="utf-8"
    )
    (src / "ref.csv").write_text(
        "time_s,speed_kmh\n" + "".join(f"{a},{a * 10}\n" for a in t), encoding="utf-8"
    )
    text = (
        "scenario: cmp\ncycles: [{file: ramp.csv, name: ramp}]\nvehicles:\n"
        "  - {id: car, mass_kg: 1200, drag_coefficient: 0.3, frontal_area_m2: 2.0,\n"
        "     engine_efficiency: 0.24, driveline_efficiency: 0.92, recovery_efficiency: 0.65,\n"
        "     fuel: E10}\n"
        "studies:\n  - {id: c, kind: compare, vehicle: car, cycle: ramp, file: ref.csv}\n"
    )
    book = workbook_of(text, src)
    moved = shutil.copy(book, tmp_path / "moved.xlsx")
    scenario = read_workbook(moved)
    assert scenario.study_errors == ()
    result = roadload.run_scenario(scenario)
    assert not result.failed_studies


def test_to_yaml_keeps_cycle_files_in_its_folder_and_never_replaces_one_it_did_not_write(
    tmp_path,
):
    book = write_input_workbook(tmp_path / "a.xlsx", example=True)
    wb = openpyxl.load_workbook(book)
    ws = wb["Cycles"]
    keys = [c.value for c in ws[5]]
    ws.cell(row=8, column=keys.index("name") + 1).value = "../../escaped"
    wb.save(book)
    result = run("--to-yaml", book)
    assert result.exit_code == 0, result.output
    assert not (tmp_path.parent / "escaped.csv").exists()
    written = sorted(p.name for p in (tmp_path / "a.cycles").iterdir())
    assert len(written) == 1 and "/" not in written[0]
    mine = tmp_path / "a.cycles" / written[0]
    mine.write_text("time_s,speed_kmh\n0,0\n1,1\n", encoding="utf-8")  # a user's edit
    again = run("--to-yaml", book)
    assert again.exit_code == 1
    assert f"error: {mine}: exists, and roadload did not write it or it was edited since" in (
        again.output
    )
    assert mine.read_text(encoding="utf-8") == "time_s,speed_kmh\n0,0\n1,1\n"


def test_new_workbook_wants_an_xlsx_name(tmp_path):
    result = run("--new-workbook", tmp_path / "cars.yaml")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {tmp_path / 'cars.yaml'}: an input workbook is an .xlsx file; name it FILE.xlsx\n"
    )
    assert not (tmp_path / "cars.yaml").exists()


def test_a_cycle_sheet_no_row_names_is_an_error(tmp_path):
    book = write_input_workbook(tmp_path / "a.xlsx", example=True)
    wb = openpyxl.load_workbook(book)
    ws = wb["Cycles"]
    for c in ws[8]:  # the example's row naming cycle_example
        c.value = None
    wb.save(book)
    assert problems(book) == [
        (
            "cycle_example!A1",
            "holds a cycle (time_s), but no row of the Cycles sheet names it: add a row with "
            "'cycle_example' in its cycle column, or delete the sheet",
        )
    ]


def test_a_mass_given_in_lb_edited_in_its_kg_cell(tmp_path):
    text = COAST.replace("    mass_kg: 1400\n", "    mass_lb: 3500\n", 1)
    book = workbook_of(text, tmp_path)
    assert read_workbook(book).vehicles[0].mass_kg == 3500 * 0.45359237  # unedited: as given
    edited_book = edited(book, tmp_path / "e.xlsx", {"coast_mass_kg": 1600})
    got = read_workbook(edited_book)
    assert [v.mass_kg for v in got.vehicles] == [1600.0, 1600.0]  # the variant gives its own
    want = roadload.parse_scenario(COAST.replace("    mass_kg: 1400\n", "    mass_kg: 1600\n", 1))
    assert roadload.run_scenario(got).summary.equals(roadload.run_scenario(want).summary)


def _widths(ws) -> dict[int, float]:
    """Column index (1-based) -> width, as the file states it (ranges expanded)."""
    out = {}
    for dim in ws.column_dimensions.values():
        if dim.width:
            for col in range(dim.min, dim.max + 1):
                out[col] = dim.width
    return out


def test_every_sheet_link_is_shown_whole(tmp_path):
    """A link's text is cut where the cell to its right is filled: a vehicle x cycle
    sheet's name (up to 31 characters) must fit its column on Summary and About."""
    long_id = "coast-heavy-with-a-long-id"
    book = workbook_of(COAST.replace("id: coast-heavy", f"id: {long_id}"), tmp_path)
    wb = openpyxl.load_workbook(book)
    seen = 0
    for sheet in ("Summary", "About"):
        ws = wb[sheet]
        widths = _widths(ws)
        for row in ws.iter_rows():
            for c in row:
                if c.hyperlink is None or c.value == "charts":
                    continue
                seen += 1
                # Excel's width unit is one digit of the default font; the sheet names'
                # letters are no wider on average, so n characters need n units plus padding
                assert widths.get(c.column, 8.43) >= len(str(c.value)) + 1, (sheet, c.coordinate)
    assert seen >= 4  # both sheets list the long id's sheet
    assert any(long_id in str(c.value) for c in wb["Summary"]["C"] if c.hyperlink)


def test_the_summary_chart_covers_no_text(tmp_path):
    """The headline's bar chart sits beside the tables: no text of the rows it spans may
    run on under it (the sheet's subtitle did, cut at the chart's left edge)."""
    book = workbook_of(COAST, tmp_path)
    ws = openpyxl.load_workbook(book)["Summary"]
    (chart,) = ws._charts
    first, last, left = chart.anchor._from.row, chart.anchor.to.row, chart.anchor._from.col
    widths = _widths(ws)
    for row in ws.iter_rows(min_row=first + 1, max_row=last + 1, max_col=left):
        for c in row:
            if not isinstance(c.value, str) or c.alignment.wrap_text:
                continue
            # the room to the chart: this column and those between it and the chart
            room = sum(widths.get(col, 8.43) for col in range(c.column, left + 1))
            assert len(c.value) <= room, (c.coordinate, c.value)
