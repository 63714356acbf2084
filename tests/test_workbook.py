"""The Excel workbook (issue 4): live formulas that are the method, cached values that
every reader shows, text that stays text, deterministic bytes.

The LibreOffice tests recalculate every workbook of this module in one headless
run (module-scoped fixture), with a profile that forces recalculation on load.
"""

from __future__ import annotations

import dataclasses
import math
import re
import zipfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import openpyxl
import pandas as pd
import pytest
import xlsxwriter
from xlsxwriter.utility import xl_col_to_name

import roadload
from _problem_scenario import ONLY_FAILING, STALE, problem_result
from _workbook_helpers import (
    close,
    formula_cells,
    mismatches,
    sheet_xml_path,
    summary_column,
    values,
)
from lo_recalc import recalculate, require_soffice
from roadload import columns, models
from roadload.errors import ExportError
from roadload.exporters import workbook as wbmod
from roadload.exporters.workbook import (
    DATA_FIRST_ROW,
    defined_names,
    layout,
    sheet_names,
    write_workbook,
)
from roadload.exporters.workbook.formats import cached
from roadload.exporters.workbook.layout import CHART_COL
from roadload.report import report_context, write_report
from roadload.study_results import SweepResult

ROOT = Path(__file__).resolve().parents[1]
EPOCH = "1700000000"  # 2023-11-14T22:13:20Z
EPOCH_ISO = "2023-11-14T22:13:20Z"

WEIRD_YAML = r"""
scenario: "weird="
title: '=HYPERLINK("http://example.invalid","click")'
description: "+1+2"
cycles:
  - name: "x=cmd|' /C calc'!A0"
    title: "@SUM(1,2)"
    breakpoints: [[0, 0], [10, 36], [25, 36], [40, 0], [45, 0]]
    phases:
      - {name: "p-2+3", start_s: 0, end_s: 25}
      - {name: "p+A1", start_s: 25, end_s: 45}
  - name: "hill[1]"
    breakpoints: [[0, 0], [20, 50], [30, 50], [50, 0]]
# (ids that would write the same report files, such as "x/y" and "x:y" or "Car" and
# "car", are refused by the scenario loader; sheet-name collisions after shortening
# are tested here with the long ids, and in isolation in test_sheet_names_collide...)
vehicles:
  - id: a-very-long-vehicle-identifier-number-one
    name: "=1+1"
    mass_kg: 1100
    drag_coefficient: 0.30
    frontal_area_m2: 2.0
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: {name: "@fuel", density_kg_m3: 750, gcv_mj_kg: 46, source: '=WEBSERVICE("x")'}
  - id: a-very-long-vehicle-identifier-number-two
    inherits: a-very-long-vehicle-identifier-number-one
    name: "-A1"
    mass_kg: 1150
    rolling_resistance: {model: constant, f_r: 0.011}
  - id: "x/y"
    inherits: a-very-long-vehicle-identifier-number-one
    mass_kg: 1200
    rotating_masses: {model: gear_ratio, overall_ratio: 12}
  - id: "x:z"
    inherits: a-very-long-vehicle-identifier-number-one
    mass_kg: 1250
    rotating_masses: {model: constant, gamma: 1.1}
  - id: Car2
    inherits: a-very-long-vehicle-identifier-number-one
    mass_kg: 1300
    drag_coefficient: 0.33
    rolling_resistance: {model: static_kinetic, mu_s: 0.012, mu_k: 8.8e-5}
  - id: car
    inherits: a-very-long-vehicle-identifier-number-one
    mass_kg: 1350
  - id: "o'neil"
    inherits: a-very-long-vehicle-identifier-number-one
    mass_kg: 1400
  - id: "1200"
    inherits: a-very-long-vehicle-identifier-number-one
    mass_kg: 1450
  - id: "R1C1"
    inherits: a-very-long-vehicle-identifier-number-one
    mass_kg: 1500
  - id: coast-down
    inherits: a-very-long-vehicle-identifier-number-one
    road_load: {f0_lbf: 30.0, f1_lbf_per_mph: 0.2, f2_lbf_per_mph2: 0.02}
references:
  - {vehicle: car, cycle: "hill[1]", fuel_l_100km: 5.0, source: "=evil()"}
"""
NEW_MODELS_YAML = """
scenario: new-models
title: The rolling-resistance model quadratic in speed and gamma from inertias
cycles:
  - us06
  - file: {hill}
    name: hill_commute
    phases:
      - {{name: out, start_s: 0, end_s: 155}}
      - {{name: back, start_s: 155, end_s: 320}}
vehicles:
  - id: quadratic
    mass_kg: 1350
    drag_coefficient: 0.31
    frontal_area_m2: 2.2
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
    rolling_resistance:
      {{model: speed_quadratic, c0: 0.009, c1_per_kmh: 4.0e-5, c2_per_kmh2: 2.0e-7}}
  - id: inertias
    inherits: quadratic
    rolling_resistance: {{model: speed_linear}}
    rotating_masses:
      model: inertias
      wheels_inertia_kg_m2: 3.2
      engine_inertia_kg_m2: 0.18
      wheel_radius_m: 0.31
      overall_ratio: 11.5
  - id: both
    inherits: inertias
    mass_kg: 1500
    rolling_resistance:
      {{model: speed_quadratic, c0: 0.011, c1_per_kmh: 2.0e-5, c2_per_kmh2: 5.0e-7}}
"""
"""A scenario with the models added after the paper (speed_quadratic, inertias)."""

INJECTED = [
    '=HYPERLINK("http://example.invalid","click")',
    "+1+2",
    "@SUM(1,2)",
    "=1+1",
    "-A1",
    "@fuel",
    '=WEBSERVICE("x")',
    "=evil()",
]
"""Text from WEIRD_YAML that a careless writer would turn into formulas. (Ids that start
like a formula are refused by the scenario loader, since the CSV tables carry them; see
test_scenario.py. Free text, as here, may start so and stays text.)"""


@pytest.fixture(scope="module")
def epoch():
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", EPOCH)
        yield


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    weird_file = tmp_path_factory.mktemp("scenario") / "weird.yaml"
    weird_file.write_text(WEIRD_YAML, encoding="utf-8")
    paper = roadload.load_scenario(ROOT / "scenarios" / "paper_table1.yaml")
    hill = roadload.load_scenario(ROOT / "scenarios" / "hill_variants.yaml")
    weird = roadload.load_scenario(weird_file)
    new_file = weird_file.with_name("new_models.yaml")
    hill_csv = (ROOT / "scenarios" / "cycles" / "hill_commute.csv").as_posix()
    new_file.write_text(NEW_MODELS_YAML.format(hill=hill_csv), encoding="utf-8")
    return {
        "paper": roadload.run_scenario(paper),
        "hill": roadload.run_scenario(hill),
        "weird": roadload.run_scenario(weird),
        "new_models": roadload.run_scenario(roadload.load_scenario(new_file)),
        # every extension at once: idle, auxiliaries, payload, a capped hybrid with a
        # battery, FTP-75 and HWFET (the US combinations), a user cycle
        "van": roadload.run_scenario(
            roadload.load_scenario(ROOT / "scenarios" / "delivery_van.yaml")
        ),
    }


def _edited_result(result, old: str, new: str):
    scenario = result.scenario
    assert old in scenario.text
    return roadload.run_scenario(
        roadload.parse_scenario(scenario.text.replace(old, new), scenario.path)
    )


def _set_parameter(src: Path, dst: Path, name: str, value: float) -> None:
    """Copy a workbook, changing the Parameters cell behind a defined name.

    Only that cell's XML changes: every other cell keeps its (now stale) cached
    value, so only a real recalculation can give the new figures.
    """
    wb = openpyxl.load_workbook(src, read_only=True)
    dest = wb.defined_names[name].attr_text  # e.g. Parameters!$F$9
    wb.close()
    sheet, coord = dest.split("!")
    assert sheet == "Parameters"
    coord = coord.replace("$", "")
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        sheet_xml = sheet_xml_path(zin, "Parameters")
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == sheet_xml:
                text = data.decode("utf-8")
                pattern = re.compile(rf'(<c r="{coord}"[^>]*><v>)[^<]*(</v></c>)')
                text, n = pattern.subn(rf"\g<1>{value!r}\g<2>", text)
                assert n == 1, f"cell {coord} not found in {sheet_xml}"
                data = text.encode("utf-8")
            zout.writestr(info, data)


@pytest.fixture(scope="module")
def written(tmp_path_factory, results, epoch):
    """Every workbook of the module, as written: {key: (result, path)}."""
    base = tmp_path_factory.mktemp("written")
    out = {}
    for key, result in results.items():
        (path,) = write_workbook(result, base / key, report_context(result))
        out[key] = (result, path)
    paper_result, paper_path = out["paper"]
    for key, name, old, new, value in (
        ("paper_mass", "ref_1200_mass_kg", "mass_kg: 1200", "mass_kg: 1500", 1500.0),
        (
            "paper_cd",
            "ref_1200_drag_coefficient",
            "drag_coefficient: 0.30",
            "drag_coefficient: 0.25",
            0.25,
        ),
    ):
        dst = base / f"{key}.xlsx"
        _set_parameter(paper_path, dst, name, value)
        out[key] = (_edited_result(paper_result, old, new), dst)
    # a control: a formula whose cached value is wrong; recalculation must fix it
    sentinel = base / "sentinel.xlsx"
    wb = xlsxwriter.Workbook(str(sentinel))
    wb.add_worksheet().write_formula(0, 0, "=1+1", None, 5)
    wb.close()
    out["sentinel"] = (None, sentinel)
    return out


@pytest.fixture(scope="module")
def recalculated(written, tmp_path_factory):
    """Every workbook recalculated by LibreOffice (one run): {key: path}."""
    require_soffice()
    files = [path for _, path in written.values()]
    copies = recalculate(files, tmp_path_factory.mktemp("recalculated"))
    return {key: copies[path] for key, (_, path) in written.items()}


# -- LibreOffice: the formulas are the method ------------------------------------------


def test_profile_forces_recalculation(recalculated):
    # without the profile LibreOffice would keep the stored 5
    wb = openpyxl.load_workbook(recalculated["sentinel"], data_only=True)
    assert wb.active["A1"].value == 2


@pytest.mark.parametrize("key", ["paper", "hill", "weird", "van"])
def test_every_formula_recalculates_to_the_engine(written, recalculated, key):
    result, path = written[key]
    n, bad = mismatches(path, recalculated[key], result)
    expected_min = sum(len(t) for t in result.tables.values()) * 30  # 30 formula columns
    assert n >= expected_min
    assert not bad, bad


CUMULATIVE_SCALE_TOL = 1e-12
"""Absolute tolerance of a cell, as a fraction of its column's largest magnitude: a
running sum (cumulative inertia work, say) adds ~600 terms, each addition rounding by
up to 1.1e-16 of the partial sum, so LibreOffice and numpy may differ by ~1e-13 of the
column's scale where the sum comes back to ~0 J (seen: 1.6e-9 J in a column reaching
~1e6 J, above the 1e-9 J ABS_TOL); a wrong term moves the column by far more than 1e-12
of its scale."""
TOTAL_REL_TOL = 1e-9
"""Relative tolerance of a recalculated Summary total: LibreOffice's SUM over a column
(compensated) and numpy's (pairwise) differ by ~1e-14 relative over a few thousand rows;
a wrong model term moves a total by more than 1e-6 relative."""
TOTAL_ABS_TOL_MJ = 1e-12
"""Absolute tolerance of a total [MJ]: the net inertia work of a cycle that starts and
ends at rest is 0, which both give only to rounding (seen: 8e-17 MJ against 0)."""


def test_new_models_recalculate_to_the_engine(written, recalculated):
    """speed_quadratic and inertias: every interval and every total, recalculated."""
    result, path = written["new_models"]
    chosen = {(a, m.name) for v in result.vehicles.values() for a, m in v.models.items()}
    assert {("rolling_resistance", "speed_quadratic"), ("rotating_masses", "inertias")} <= chosen
    # the models change the numbers the test compares (otherwise it could not fail)
    gamma = result.table("inertias", "us06")["gamma"].to_numpy()
    by_hand = 1 + (3.2 / 0.31**2 + 0.18 * 11.5**2 / 0.31**2) / 1350  # 1.208, from the YAML
    np.testing.assert_allclose(gamma, by_hand, rtol=1e-12)
    f_r = result.table("quadratic", "us06")["f_r"].to_numpy()
    v = result.table("quadratic", "us06")["speed_kmh"].to_numpy()
    np.testing.assert_allclose(f_r, 0.009 + 4.0e-5 * v + 2.0e-7 * v**2, rtol=1e-12)
    # every formula cell, per interval and Summary (tolerances in _workbook_helpers.py),
    # and CUMULATIVE_SCALE_TOL for the running sums
    n, bad = mismatches(
        path, recalculated["new_models"], result, column_scale_tol=CUMULATIVE_SCALE_TOL
    )
    assert n >= sum(len(t) for t in result.tables.values()) * 30
    assert not bad, bad
    # the per-cycle totals, by name, against the engine's summary
    summary = values(recalculated["new_models"])["Summary"]
    for name in ("work_rolling_mj", "work_inertia_mj", "traction_work_mj", "fuel_l_100km"):
        got = summary_column(summary, name)
        want = result.summary[name].to_numpy(dtype=float)
        np.testing.assert_allclose(
            got, want, rtol=TOTAL_REL_TOL, atol=TOTAL_ABS_TOL_MJ, err_msg=name
        )


@pytest.mark.parametrize("key", ["paper_mass", "paper_cd"])
def test_live_edit_of_a_parameter(written, recalculated, key):
    """Mass (or C_D) changed in the Parameters sheet: everything follows, the Summary too."""
    edited_result, edited_path = written[key]
    original_result, original_path = written["paper"]
    # the edit changes the answer (otherwise this test could not fail)
    before = original_result.summary["fuel_l"].to_numpy()
    after = edited_result.summary["fuel_l"].to_numpy()
    assert np.all(np.abs(after / before - 1) > 1e-3)
    # every formula cell, the Summary's included, equals the engine run with the edit
    n, bad = mismatches(original_path, recalculated[key], edited_result)
    assert n > 0
    assert not bad, bad
    summary = values(recalculated[key])["Summary"]
    got = summary_column(summary, "fuel_l")
    assert all(close(g, w) for g, w in zip(got, after, strict=True))


# -- readers that do not recalculate ------------------------------------------------


def test_cached_values_are_the_engine(written):
    """openpyxl data_only: every formula cell's stored value is the engine's (never 0)."""
    for key in ("paper", "hill", "weird"):
        result, path = written[key]
        n, bad = mismatches(path, path, result)
        assert n > 0
        assert not bad, (key, bad)


@pytest.mark.parametrize("engine", ["openpyxl", "calamine"])
def test_pandas_reads_the_engine_numbers(written, engine):
    result, path = written["paper"]
    # the headline: its column ids are the last of its header rows (row 7)
    df = pd.read_excel(path, sheet_name="Summary", header=6, engine=engine, nrows=5)
    for name in ("fuel_l_100km", "hybrid_fuel_l_100km", "fuel_saving_pct", "diff_pct"):
        got = df[name].astype(float).to_numpy()
        want = result.summary[name].to_numpy(dtype=float)
        # as written, cached values are repr-exact; NaN (no reference) is an empty cell
        np.testing.assert_allclose(got, want, rtol=1e-12, equal_nan=True)
    sheet = "ref-1200 wltc_class3b"
    table = pd.read_excel(path, sheet_name=sheet, header=1, engine=engine).iloc[3:]
    want = result.table("ref-1200", "wltc_class3b")
    assert len(table) == len(want)
    for name in columns.NAMES:
        np.testing.assert_allclose(
            table[name].astype(float).to_numpy(), want[name].to_numpy(), rtol=1e-12, atol=0
        )
    assert list(table["phase"]) == list(want["phase"].astype(str))


def test_calamine_reads_the_engine_numbers(written):
    from python_calamine import CalamineWorkbook

    result, path = written["hill"]
    book = CalamineWorkbook.from_path(str(path))
    for (vehicle, cycle), want in result.tables.items():
        rows = None
        for name in book.sheet_names:
            candidate = book.get_sheet_by_name(name).to_python()
            if candidate[0][1] == vehicle and candidate[0][5] == cycle:
                rows = candidate
                break
        assert rows is not None, (vehicle, cycle)
        names = rows[1]
        data = rows[DATA_FIRST_ROW:]
        for j, name in enumerate(names):
            if name in columns.NAMES:
                got = np.array([r[j] for r in data], dtype=float)
                np.testing.assert_allclose(got, want[name].to_numpy(), rtol=1e-12)


# -- text stays text ------------------------------------------------------------


def test_yaml_text_is_never_a_formula(written, recalculated):
    result, path = written["weird"]
    formulas = formula_cells(path)
    # no formula is the text, and none carries the text's functions
    for text in INJECTED:
        assert not any(f.lstrip("=") == text.lstrip("=") for f in formulas.values()), text
    # (a sheet name in a formula is quoted text: 'car x=cmd|'' /C calc''!A0'!A6)
    code = [re.sub(r"'(?:[^']|'')*'!", "", f) for f in formulas.values()]
    assert any("SUM(" in f for f in code)
    for word in ("HYPERLINK", "WEBSERVICE", "evil", "cmd"):
        assert not any(word in f for f in code), word
    for p in (path, recalculated["weird"]):
        found = set()
        wb = openpyxl.load_workbook(p, read_only=True)
        for ws in wb.worksheets:
            for row in ws.iter_rows():
                for c in row:
                    if c.value in INJECTED:
                        assert c.data_type == "s", (p.name, ws.title, c.coordinate, c.value)
                        found.add(c.value)
        wb.close()
        # the cycle name is sanitised in sheet names but kept as text in the cells
        assert found == set(INJECTED), set(INJECTED) - found


# -- names ----------------------------------------------------------------------

EXCEL_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")


def test_sheet_names_valid_and_unique(written):
    result, path = written["weird"]
    wb = openpyxl.load_workbook(path, read_only=True)
    titles = wb.sheetnames
    wb.close()
    # Summary, Parameters, About, a sheet per table, and the (very hidden) source sheet last
    assert len(titles) == 3 + len(result.tables) + 1 and titles[-1] == "roadload"
    assert len({t.casefold() for t in titles}) == len(titles)
    for t in titles:
        assert 0 < len(t) <= 31 and not re.search(r"[\[\]:*?/\\]", t), t
        assert not t.startswith("'") and not t.endswith("'"), t


def test_sheet_names_collide_after_shortening():
    long = "v" * 40
    names = sheet_names([(long + "1", "c"), (long + "2", "c"), ("Car", "x"), ("car", "x")])
    assert names == ["v" * 31, "v" * 29 + "~2", "Car x", "car x~2"]
    assert sheet_names([("a/b", "c"), ("a:b", "c")]) == ["a_b c", "a_b c~2"]


def test_defined_names_valid_and_unique(written):
    ids = ["ref-1200", "1200", "AB12", "R1C1", "x/y", "x:y", "Car", "car", "===", "g"]
    names = defined_names(ids)
    flat = [n for per in names.values() for n in per.values()]
    assert len({n.casefold() for n in flat}) == len(flat)
    assert all(EXCEL_NAME.match(n) and "_" in n for n in flat)
    assert not {n.casefold() for n in flat} & {"g_m_s2", "air_density_kg_m3"}
    assert names["ref-1200"]["mass_kg"] == "ref_1200_mass_kg"
    # the workbook's names point at the Parameters sheet and the formulas read them
    result, path = written["paper"]
    wb = openpyxl.load_workbook(path, read_only=True)
    assert wb.defined_names["ref_1200_mass_kg"].attr_text.startswith("Parameters!$F$")
    assert wb.defined_names["g_m_s2"].attr_text.startswith("Parameters!$F$")
    ws = wb["ref-1200 wltc_class3b"]
    head = [c.value for c in next(ws.iter_rows(min_row=2, max_row=2))]
    row = [c.value for c in next(ws.iter_rows(min_row=8, max_row=8))]
    wb.close()
    aero = row[head.index("force_aero_n")]
    assert aero == (
        "=0.5*air_density_kg_m3*ref_1200_drag_coefficient*ref_1200_frontal_area_m2*C8^2"
    )


# -- layout, print setup, charts -------------------------------------------------


def test_layout_formats_and_print_setup(written):
    result, path = written["paper"]
    wb = openpyxl.load_workbook(path)  # full mode: page setup and number formats
    assert wb.sheetnames[:3] == ["Summary", "Parameters", "About"]  # the answer first
    assert wb.active.title == "Summary"
    ws = wb["ref-1200 us06"]
    assert ws.freeze_panes == f"B{DATA_FIRST_ROW + 1}"
    for j, col in enumerate(columns.COLUMNS):
        c = ws.cell(row=DATA_FIRST_ROW + 2, column=j + 1)
        assert c.number_format == col.number_format, col.name
        assert ws.cell(row=2, column=j + 1).value == col.name
        assert ws.cell(row=4, column=j + 1).value == (col.unit or None)
        assert ws.cell(row=5, column=j + 1).value == (col.equation or None)
        is_formula = isinstance(c.value, str) and c.value.startswith("=")
        assert is_formula == (col.formula is not None or col.model is not None), col.name
    assert wb["roadload"].sheet_state == "veryHidden"  # the source sheet: not for people
    for title in wb.sheetnames[:-1]:
        sheet = wb[title]
        assert sheet.page_setup.orientation == "landscape", title
        assert sheet.sheet_properties.pageSetUpPr.fitToPage, title
        assert sheet.print_area, title
    # the data sheets print their charts, not 1800 rows
    # (after the numeric columns and the phase: AJ before the peer figures' columns)
    assert f"!${xl_col_to_name(CHART_COL)}$1:" in ws.print_area
    wb.close()
    with zipfile.ZipFile(path) as z:
        charts = [n for n in z.namelist() if re.match(r"xl/charts/chart\d+\.xml$", n)]
        # the Summary's bar chart, then each vehicle x cycle sheet's
        assert len(charts) == 1 + 4 * len(result.tables)
        xml = z.read(charts[-1]).decode()
    # the last chart is cumulative fuel on the formula columns of the last sheet
    assert "'ref-1200 artemis_urban'!$AF$6" in xml and "$AG$6" in xml


def test_parameters_sheet_lists_every_engine_input(written):
    result, path = written["hill"]
    sheet = values(path)["Parameters"]
    fields = [row[4] for row in sheet]
    for p in (*models.ALL_VEHICLE_PARAMETERS, *models.CONSTANT_PARAMETERS):
        assert p.name in fields
    row = sheet[fields.index("mu_s")]
    # every vehicle has a cell for every model's parameters, so that its model dropdown
    # can switch: the registry's default (base, and its variants by inheritance), and
    # base-eq4's own value
    default = models.PARAMETER_BY_NAME["mu_s"].default
    assert row[5:9] == [default, default, default, 0.012]
    formulas = formula_cells(path)
    r = fields.index("mu_s") + 1
    assert ("Parameters", f"F{r}") not in formulas  # base: an input
    assert formulas[("Parameters", f"G{r}")] == "=base_mu_s"  # a variant: its parent's cell
    assert ("Parameters", f"I{r}") not in formulas  # base-eq4's own value
    row = sheet[fields.index("g_m_s2")]
    assert row[5] == 9.81


def test_about_sheet(written):
    result, path = written["hill"]
    text = "\n".join(str(c) for row in values(path)["About"] for c in row if c is not None)
    ctx = report_context(result)
    for item in ctx["inputs"]:
        assert item["sha256"] in text and item["file"] in text
    assert roadload.__version__ in text
    for eq in ("Eq. 12", "Eq. 15", "Eq. 17", "Eq. 18", "Eq. 20"):
        assert eq in text
    assert "trapezoid" in text


# -- studies --------------------------------------------------------------------


def test_studies_sheet_holds_values(tmp_path, results, epoch):
    result = results["weird"]
    study = SweepResult(
        id="mass-sweep",
        title="=Mass sweep",
        field="mass_kg",
        column="mass_kg",
        values=(1000.0, 1200.0, 1400.0),
        vehicles=("odd",),
        cycles=("nedc",),
        table=pd.DataFrame(
            {
                "mass_kg": [1000.0, 1200.0, 1400.0],
                "fuel_l_100km": [5.5, float("nan"), 6.5],
                "label": ["light", "=2+2", "heavy"],
                "converged": [True, False, True],
            }
        ),
    )
    result.studies = [study]
    try:
        (path,) = write_workbook(result, tmp_path, report_context(result))
    finally:
        result.studies = []
    (plain,) = write_workbook(result, tmp_path / "plain", report_context(result))
    assert "Studies" not in openpyxl.load_workbook(plain, read_only=True).sheetnames
    wb = openpyxl.load_workbook(path)
    ws = wb["Studies"]
    rows = [[c.value for c in row] for row in ws.iter_rows()]
    cells = [c for row in ws.iter_rows() for c in row if c.value is not None]
    assert not [c for c in cells if c.data_type == "f"]
    assert any("values, not formulas" in str(v) for row in rows for v in row)
    head = next(i for i, r in enumerate(rows) if r[:2] == ["mass_kg", "fuel_l_100km"])
    assert rows[head + 1][:4] == [1000, 5.5, "light", True]
    assert rows[head + 2][:4] == [1200, None, "=2+2", False]
    assert ws.cell(row=head + 3, column=3).data_type == "s"
    assert any(r[0] == "=Mass sweep" for r in rows)


# -- reproducible, atomic, loud on what it cannot write ----------------------------------


def test_byte_identical_with_source_date_epoch(tmp_path, results, monkeypatch):
    result = results["weird"]
    monkeypatch.setenv("SOURCE_DATE_EPOCH", EPOCH)
    (a,) = write_workbook(result, tmp_path / "a", report_context(result))
    (b,) = write_workbook(result, tmp_path / "b", report_context(result))
    assert a.read_bytes() == b.read_bytes()
    with zipfile.ZipFile(a) as z:
        core = z.read("docProps/core.xml").decode()
    assert EPOCH_ISO in core
    monkeypatch.setenv("SOURCE_DATE_EPOCH", str(int(EPOCH) + 86400))
    (c,) = write_workbook(result, tmp_path / "c", report_context(result))
    assert c.read_bytes() != a.read_bytes()


def test_report_writes_the_workbook(tmp_path, results, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", EPOCH)
    folder = write_report(results["weird"], tmp_path, formats=("xlsx",))
    # the workbook, and roadload's own manifest and lock (see test_reportdir.py)
    assert sorted(p.name for p in folder.iterdir()) == [
        ".roadload.lock",
        "roadload-manifest.json",
        "weird.xlsx",
    ]


def _with_rolling_model(result, vehicle_id: str, model):
    """``result`` with one vehicle's rolling-resistance model replaced (undo with the return)."""
    original = result.vehicles[vehicle_id]
    chosen = {**original.models, "rolling_resistance": model}
    result.vehicles[vehicle_id] = dataclasses.replace(original, models=chosen)
    return original


def test_model_without_formula_is_an_error(tmp_path, results):
    result = results["paper"]
    vid = next(iter(result.vehicles))
    speed_linear = result.vehicles[vid].models["rolling_resistance"]
    assert speed_linear.name == "speed_linear"
    original = _with_rolling_model(result, vid, dataclasses.replace(speed_linear, computations={}))
    try:
        with pytest.raises(ExportError, match="speed_linear"):
            write_workbook(result, tmp_path, report_context(result))
    finally:
        result.vehicles[vid] = original
    assert list(tmp_path.iterdir()) == []


def test_template_reading_another_models_parameter_is_an_error(tmp_path, results):
    result = results["paper"]
    vid = next(iter(result.vehicles))
    speed_linear = result.vehicles[vid].models["rolling_resistance"]
    wrong = dataclasses.replace(speed_linear.computations["f_r"], formula="{vehicle:mu_s}")
    model = dataclasses.replace(speed_linear, computations={"f_r": wrong})
    original = _with_rolling_model(result, vid, model)
    try:
        with pytest.raises(ExportError, match="mu_s"):
            write_workbook(result, tmp_path, report_context(result))
    finally:
        result.vehicles[vid] = original


# (that the formulas give the engine's numbers, and read every parameter, for every model
# and shipped scenario, is test_workbook_formulas.py's: the export no longer evaluates them)


def test_cached_error_for_non_finite():
    assert cached(1.5) == 1.5
    assert cached(math.nan, "#N/A") == "#N/A"
    assert cached(math.inf) == "#NUM!"


# -- problems: warnings, stale files, cycle facts, failed studies, limits -----------------


def _rows(path, sheet) -> list[list]:
    wb = openpyxl.load_workbook(path, read_only=True)
    try:
        return [list(r) for r in wb[sheet].iter_rows(values_only=True)]
    finally:
        wb.close()


@pytest.fixture(scope="module")
def problem_book(tmp_path_factory, epoch):
    folder = tmp_path_factory.mktemp("problems")
    result = problem_result(folder / "problems.yaml")
    context = {**report_context(result), "stale": STALE}
    (path,) = write_workbook(result, folder / "out", context)
    return result, path


def test_about_lists_warnings_with_their_place_and_the_stale_file(problem_book):
    result, path = problem_book
    rows = _rows(path, "About")
    warned = [r[:3] for r in rows if r[0] in {w.code for w in result.warnings}]
    assert warned == [[w.code, w.message, f"problems.yaml: {w.where}"] for w in result.warnings]
    notes_ = [r[1] for r in rows if r[0] == "note"]
    assert notes_ == [
        "The PDF beside this report (problems.pdf, built 2026-12-15T14:00:00+00:00) is older "
        "than this run's inputs: built from other inputs (problems.yaml changed).",
        "3 studies could not run; the Studies sheet gives the reasons in the file's order. "
        "The other results stand.",
    ]


def test_about_has_a_cycle_facts_table_of_values_with_units(problem_book, written):
    result, path = problem_book
    rows = _rows(path, "About")
    head = next(i for i, r in enumerate(rows) if r[0] == "cycle")
    assert rows[head][:9] == [
        "cycle",
        "samples",
        "duration [s]",
        "distance [km]",
        "top speed [km/h]",
        "largest acceleration [m/s2]",
        "largest deceleration [m/s2]",
        "lowest grade [%]",
        "highest grade [%]",
    ]
    f = result.cycle_facts["jump"]
    assert rows[head + 1][:9] == [
        "jump",
        11,
        10,
        pytest.approx(f.distance_km),
        20,
        pytest.approx(20 / 3.6),
        pytest.approx(f.max_decel_m_s2),
        0,
        0,
    ]
    hill_result, hill_path = written["hill"]
    rows = _rows(hill_path, "About")
    head = next(i for i, r in enumerate(rows) if r[0] == "cycle")
    by_cycle = {r[0]: r for r in rows[head + 1 : head + 3]}
    assert by_cycle["hill_commute"][7:9] == [pytest.approx(-2.0), pytest.approx(4.0)]
    assert any(r[1] and str(r[1]).startswith("none: every input") for r in rows)


def test_studies_sheet_shows_failed_studies_in_the_files_order(problem_book):
    _, path = problem_book
    rows = _rows(path, "Studies")
    titles = [r[0] for r in rows if r[0] and str(r[0]).endswith(("(could not run)", "sweep"))]
    assert titles == [
        "Broken sweep (could not run)",
        "Working sweep",
        "Unsolvable (could not run)",
        "Exploding models (could not run)",
    ]
    reasons = [r[1] for r in rows if r[0] == "could not run"]
    assert reasons[0].startswith(
        "Study mass-sweep (sweep) could not run: studies[0] field 'field': unknown field 'x'"
    )
    assert reasons[1].startswith(
        "Study bad-solve (solve) could not run: studies[2] field 'mass_kg': no crossing in"
    )
    assert reasons[2] == (
        "Study exploder (models) could not run because of an internal error (this is a bug in "
        "roadload: please report it with the scenario file): studies[3]: internal error "
        "KeyError: 'x'"
    )


def test_a_scenario_whose_only_studies_failed_gets_a_studies_sheet(tmp_path, epoch):
    result = problem_result(studies=ONLY_FAILING, internal=False)
    assert result.studies == []
    (path,) = write_workbook(result, tmp_path, report_context(result))
    rows = _rows(path, "Studies")
    titles = [r[0] for r in rows if r[0] and r[0].endswith("(could not run)")]
    assert titles == ["Broken sweep (could not run)"]


def _fake_scenario(samples: int):
    cycle = SimpleNamespace(name="huge", samples=samples)
    return SimpleNamespace(
        path=Path("big.yaml"), cycles=[SimpleNamespace(name="ok", samples=10), cycle]
    )


def test_check_limits_refuses_a_cycle_longer_than_a_sheet():
    with pytest.raises(ExportError) as exc:
        wbmod.check_limits(_fake_scenario(1_048_576))
    assert str(exc.value) == (
        "big.yaml: cycle 'huge' has 1,048,576 samples, but a workbook sheet holds 1,048,576 "
        "rows, 1,048,571 samples below its 5 header rows: the workbook cannot be written; "
        "write the other formats only (-f csv -f pdf)"
    )
    wbmod.check_limits(_fake_scenario(1_048_576 - DATA_FIRST_ROW))  # the last that fits
    scenario = _fake_scenario(2_000_000)
    scenario.path = None
    with pytest.raises(ExportError, match=r"^<scenario>: cycle 'huge' has 2,000,000 samples"):
        wbmod.check_limits(scenario)


def test_write_workbook_checks_the_limits_before_any_file(tmp_path, results, monkeypatch):
    monkeypatch.setattr(layout, "MAX_CYCLE_SAMPLES", 100)
    with pytest.raises(ExportError, match="cycle 'wltc_class3b' has 1,801 samples"):
        write_workbook(results["paper"], tmp_path / "out", report_context(results["paper"]))
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
