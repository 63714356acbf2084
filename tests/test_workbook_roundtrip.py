"""Issue 11: a workbook report wrote, edited (or not) and read back, is the scenario it shows.

Every shipped scenario is written once per module (``-f xlsx``); each test edits a
copy with openpyxl (as a user's spreadsheet would) and compares the run with a
YAML run of the same values. A cell keeps 16 significant digits and every edit
here is a short decimal, so the comparisons are exact (check_exact=True).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import openpyxl
import pandas as pd
import pytest

import roadload
from conftest import SCENARIOS, run
from lo_recalc import recalculate, require_soffice
from roadload.errors import ScenarioError
from roadload.exporters.workbook.layout import DATA_FIRST_ROW, DATA_NAME_ROW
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


# -- 4. re-saved by LibreOffice ------------------------------------------------------


def test_libreoffice_resave_reads_back_the_same(books, tmp_path):
    require_soffice()
    saved = recalculate([books["hill_variants"]], tmp_path / "lo")[books["hill_variants"]]
    # exact: LibreOffice keeps a cell's 15-17 significant digits, and the reader takes a
    # number within 1e-14 of the one written as the one written (report_reader.SAME_REL)
    got = roadload.run_scenario(read_workbook(saved))
    assert_same(got, roadload.run_scenario(roadload.load_scenario(HILL)))


# -- 5. bad input, exact messages ----------------------------------------------------


def problems_of(book: Path) -> list[tuple[str | None, str]]:
    with pytest.raises(ScenarioError) as caught:
        read_workbook(book)
    assert str(caught.value).startswith(f"{book}:")
    return caught.value.problems


def hill_edit(books, tmp_path, values=None, change=None) -> Path:
    return edited(books["hill_variants"], tmp_path / "bad.xlsx", values, change)


def test_unit_typed_in_a_number_cell(books, tmp_path):
    book = hill_edit(books, tmp_path, {"base_mass_kg": "1650 kg"})
    assert str(pytest.raises(ScenarioError, read_workbook, book).value) == (
        f"{book}: Parameters!F13 (base_mass_kg): '1650 kg' is not a number; give kg as a number"
    )


def test_formula_of_its_own_in_an_input_cell(books, tmp_path):
    book = hill_edit(books, tmp_path, {"base_mass_kg": "=1200+100", "base_heavy_mass_kg": "=5*300"})
    assert problems_of(book) == [
        (
            "Parameters!F13 (base_mass_kg)",
            "holds the formula =1200+100: type the value (roadload reads inputs, it does not "
            "evaluate formulas)",
        ),
        (
            "Parameters!G13 (base_heavy_mass_kg)",
            "holds the formula =5*300: type the value or =base_mass_kg to take the parent's "
            "value (roadload reads inputs, it does not evaluate formulas)",
        ),
    ]


def test_overridden_cell_set_to_the_parents_name_follows_the_parent(books, tmp_path):
    # =base_mass_kg in an overridden cell makes the variant follow its parent again
    book = hill_edit(books, tmp_path, {"base_heavy_mass_kg": "=base_mass_kg"})
    mapping = load_yaml_file(HILL)
    del vehicle(mapping, "base-heavy")["mass_kg"]
    assert_same(roadload.run_scenario(read_workbook(book)), yaml_run(mapping))


def test_out_of_range_value_is_placed_on_its_cell(books, tmp_path):
    book = hill_edit(books, tmp_path, {"base_mass_kg": 0})
    # the children that inherit the mass (their cells follow F13) fail with it
    message = "input should be greater than or equal to 1 (got 0.0)"
    assert problems_of(book) == [
        ("Parameters!F13 (base_mass_kg)", message),
        ("Parameters!H13 (base_low_drag_mass_kg)", message),
        ("Parameters!I13 (base_eq4_mass_kg)", message),
    ]


def test_defined_name_deleted(books, tmp_path):
    book = hill_edit(
        books, tmp_path, change=lambda wb: wb.defined_names.__delitem__("base_mass_kg")
    )
    assert problems_of(book) == [
        (
            None,
            "the defined name base_mass_kg is deleted: roadload reads each input by its "
            "defined name; undo the change, or write the workbook again with report",
        )
    ]


def test_user_cycle_sheet_renamed(books, tmp_path):
    book = hill_edit(
        books, tmp_path, change=lambda wb: setattr(wb["base hill_commute"], "title", "x")
    )
    assert problems_of(book) == [
        (
            None,
            "the sheet 'base hill_commute' is missing (renamed or deleted?): it holds a cycle's "
            "samples; give it its name back",
        )
    ]


def trace_cell(wb, sheet: str, column: str, sample: int):
    header = [c.value for c in wb[sheet][DATA_NAME_ROW + 1]]
    return wb[sheet].cell(DATA_FIRST_ROW + 1 + sample, header.index(column) + 1)


def set_speed(sheets, sample=10, value=12.5):
    def change(wb):
        for sheet in sheets:
            trace_cell(wb, sheet, "speed_kmh", sample).value = value

    return change


HILL_SHEETS = [f"{v} hill_commute" for v in ("base", "base-heavy", "base-low-drag", "base-eq4")]


def test_user_cycle_changed_on_one_sheet_only(books, tmp_path):
    book = hill_edit(books, tmp_path, change=set_speed(["base-heavy hill_commute"]))
    sheets = ", ".join(repr(s) for s in HILL_SHEETS)
    assert problems_of(book) == [
        (
            "'base-heavy hill_commute'!B16",
            "the cycle 'hill_commute' differs here from the sheet 'base hill_commute': a cycle "
            "is the same for every vehicle, so edit its samples alike on every sheet of the "
            f"cycle ({sheets})",
        )
    ]


def edited_hill_cycle(sample=10, value=12.5) -> roadload.Cycle:
    """The YAML's hill_commute cycle with one speed sample changed."""
    given = roadload.load_scenario(HILL).cycles[1]
    speed = given.speed_kmh.copy()
    speed[sample] = value
    return roadload.cycle_from_frame(
        {"time_s": given.time_s, "speed_kmh": speed, "grade": given.grade},
        "hill_commute",
        phases=given.phases,
        title=given.title,
    )


def test_user_cycle_changed_alike_on_every_sheet(books, tmp_path):
    book = hill_edit(books, tmp_path, change=set_speed(HILL_SHEETS))
    mapping = load_yaml_file(HILL)
    mapping["cycles"][1] = edited_hill_cycle()
    assert_same(roadload.run_scenario(read_workbook(book)), yaml_run(mapping))


def test_builtin_cycle_changed(books, tmp_path):
    sheets = [f"{v} wltc_class3b" for v in ("base", "base-heavy", "base-low-drag", "base-eq4")]
    book = hill_edit(books, tmp_path, change=set_speed(sheets))
    assert problems_of(book) == [
        (
            "sheet 'base wltc_class3b'",
            "the samples of the built-in cycle 'wltc_class3b' were changed (speed_kmh): a "
            "built-in cycle is not an input; to run an edited trace, give it as a user cycle "
            "(a CSV or .xlsx file named in the scenario's cycles)",
        )
    ]


def test_fuel_text_changed(books, tmp_path):
    book = hill_edit(books, tmp_path, {"base_fuel": "E5"})
    assert problems_of(book) == [
        (
            "Parameters!F11 (base_fuel)",
            "was changed to 'E5', but it is not an input: it says the fuel (to change it, "
            "change its density and gross calorific value below), as the scenario gives it "
            "(was 'E10'); change it in the scenario (report --to-yaml writes the workbook's "
            "scenario as YAML)",
        )
    ]


def test_unknown_model_in_a_dropdown(books, tmp_path):
    # was a bug: the unknown name dropped the vehicle's rolling_resistance block and the
    # default model ran in silence
    book = hill_edit(books, tmp_path, {"base_rolling_resistance_model": "magic"})
    message = (
        "unknown model 'magic'; allowed: 'speed_linear', 'static_kinetic', 'speed_quadratic', "
        "'constant'"
    )
    # base-heavy and base-low-drag follow the base's dropdown (base-eq4 has its own)
    assert problems_of(book) == [
        ("Parameters!F7 (base_rolling_resistance_model)", message),
        ("Parameters!G7 (base_heavy_rolling_resistance_model)", message),
        ("Parameters!H7 (base_low_drag_rolling_resistance_model)", message),
    ]


def test_source_sheet_deleted(books, tmp_path):
    book = hill_edit(books, tmp_path, change=lambda wb: wb.__delitem__("roadload"))
    assert problems_of(book) == [
        (
            None,
            "is not a roadload workbook (it has no 'roadload' sheet; its sheets: Summary, "
            "Parameters, About, base wltc_class3b, base hill_commute, base-heavy wltc_class3b, "
            "...); expected a workbook that 'report' wrote for a scenario, or an input workbook "
            "from 'report --new-workbook'. To read a drive cycle from a workbook, name it in a "
            "scenario's cycles: (file: and sheet:)",
        )
    ]


EXPECTED = (
    "expected a workbook that 'report' wrote for a scenario, or an input workbook from "
    "'report --new-workbook'"
)


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        (
            "old.xls",
            "book",
            "the old Excel format .xls is not read; save it as .xlsx (Excel Workbook)",
        ),
        (
            "macro.xlsm",
            "book",
            "a macro-enabled workbook (.xlsm) is not read; save it as .xlsx (Excel Workbook)",
        ),
        (
            "sheet.ods",
            "book",
            "an OpenDocument spreadsheet (.ods) is not read; save it as .xlsx (Excel Workbook)",
        ),
        (
            "table.xlsx",
            b"time_s,speed_kmh\n0,0\n1,2\n",
            f"is text, not a workbook (a CSV or YAML file renamed .xlsx?); {EXPECTED}",
        ),
        (
            "locked.xlsx",
            b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1" + bytes(504),
            "is an encrypted (password-protected) workbook or an old .xls file, which cannot "
            "be read; save it as .xlsx without a password",
        ),
        (
            "cut.xlsx",
            "half",
            f"is a damaged ZIP file (File is not a zip file), not a readable workbook; {EXPECTED}",
        ),
    ],
    ids=["xls", "xlsm", "ods", "csv-renamed", "ole-encrypted", "truncated-zip"],
)
def test_files_that_are_not_workbooks_roadload_reads(books, tmp_path, name, content, message):
    data = books["hill_variants"].read_bytes()
    content = {"book": data, "half": data[: len(data) // 2]}.get(content, content)
    path = tmp_path / name
    path.write_bytes(content)
    assert problems_of(path) == [(None, message)]


def test_bad_workbook_in_a_batch(books, tmp_path):
    bad = hill_edit(books, tmp_path, {"base_mass_kg": "1650 kg"})
    out = tmp_path / "out"
    result = run(bad, TABLE1, "-o", out, "-f", "csv")
    assert result.exit_code == 1, result.output
    assert (
        f"{bad}: Parameters!F13 (base_mass_kg): '1650 kg' is not a number; give kg as a number"
        in result.output
    )
    assert not (out / "hill-variants").exists()
    assert list((out / "paper-table1").glob("*.csv"))


# -- 6. provenance -------------------------------------------------------------------


def test_pdf_of_an_edited_workbook_records_and_carries_it(books, tmp_path):
    from pypdf import PdfReader

    (tmp_path / "in").mkdir()
    book = edited(
        books["paper_table1"], tmp_path / "in" / "edited.xlsx", {"ref_1200_mass_kg": 1250}
    )
    out = tmp_path / "out"
    result = run(book, "-o", out, "-f", "pdf", "-q")
    assert result.exit_code == 0, result.output
    folder = out / "paper-table1"
    manifest = json.loads((folder / "roadload-manifest.json").read_text(encoding="utf-8"))
    digest = hashlib.sha256(book.read_bytes()).hexdigest()
    (only_run,) = manifest["runs"].values()
    assert {"file": "edited.xlsx", "sha256": digest} in only_run["inputs"]
    attached = PdfReader(folder / "paper-table1.pdf").attachments
    assert attached["edited.xlsx"] == [book.read_bytes()]
    as_read = attached["edited.as-read.yaml"][0].decode("utf-8")
    assert roadload.parse_scenario(as_read).vehicles[0].mass_kg == 1250


# -- 7. report --to-yaml -------------------------------------------------------------


def test_to_yaml_runs_to_the_same_numbers_and_replaces_only_its_own(books, tmp_path):
    book = hill_edit(books, tmp_path, {"base_mass_kg": 1375.25}, change=set_speed(HILL_SHEETS))
    book = book.rename(tmp_path / "edited.xlsx")
    from_book = roadload.run_scenario(read_workbook(book))
    result = run("--to-yaml", book)
    assert result.exit_code == 0, result.output
    written = tmp_path / "edited.yaml"
    assert [p.name for p in (tmp_path / "edited.cycles").iterdir()] == ["hill_commute.csv"]
    assert_same(roadload.run_scenario(roadload.load_scenario(written)), from_book)
    first = written.read_bytes()
    result = run("--to-yaml", book)  # a second one replaces it
    assert result.exit_code == 0, result.output
    assert written.read_bytes() == first

    theirs = tmp_path / "theirs"
    theirs.mkdir()
    other = book.rename(theirs / "edited.xlsx")
    (theirs / "edited.yaml").write_text("scenario: mine\n", encoding="utf-8")
    result = run("--to-yaml", other)
    assert result.exit_code == 1
    assert (
        f"error: {theirs / 'edited.yaml'}: exists, and roadload did not write it or it was "
        "edited since; move it away, or copy the workbook to another name first"
    ) in result.output
    assert (theirs / "edited.yaml").read_text(encoding="utf-8") == "scenario: mine\n"


def test_parameters_sheet_renamed_names_the_sheet(books, tmp_path):
    """openpyxl (unlike Excel) leaves the names pointing at the old sheet name."""
    book = hill_edit(books, tmp_path, change=lambda wb: setattr(wb["Parameters"], "title", "P"))
    (problem,) = problems_of(book)
    assert problem[0] is None
    assert problem[1].endswith(
        "are pointing at the sheet 'Parameters', which is missing (renamed or deleted?): "
        "roadload reads each input by its defined name; undo the change, or write the "
        "workbook again with report"
    )


def test_a_variant_s_own_model_set_to_the_parent_s_follows_it(books, tmp_path):
    book = hill_edit(
        books,
        tmp_path,
        {
            "base_eq4_rolling_resistance_model": "=base_rolling_resistance_model",
            "base_eq4_mu_s": "=base_mu_s",
            "base_eq4_mu_k": "=base_mu_k",
        },
    )
    mapping = load_yaml_file(SCENARIOS / "hill_variants.yaml")
    del vehicle(mapping, "base-eq4")["rolling_resistance"]
    assert_same(roadload.run_scenario(read_workbook(book)), yaml_run(mapping))
    assert "rolling_resistance" not in read_workbook(book).inheritance["base-eq4"][1]


def test_a_new_scenario_id_sends_the_reports_to_a_folder_of_their_own(books, tmp_path):
    book = hill_edit(books, tmp_path, {"scenario_id": "hill-heavier"})
    result = run(book, "-o", tmp_path / "out", "-f", "csv", "-q")
    assert result.exit_code == 0, result.stderr
    assert (tmp_path / "out" / "hill-heavier" / "summary.csv").is_file()
    assert not (tmp_path / "out" / "hill-variants").exists()
    empty = hill_edit(books, tmp_path, {"scenario_id": None})
    assert problems_of(empty) == [
        ("About!B3 (scenario_id)", "string should have at least 1 character (got '')")
    ]
