"""The workbook is live (issue 10): a model switched by its dropdown, or a parent
vehicle's value edited, recomputes everything to what the engine gives for that
vehicle; and every input cell refuses what the scenario schema refuses.

The edits change only the cells' XML (every other cell keeps its now stale cached
value), and LibreOffice recalculates every edited workbook in one headless run.
"""

from __future__ import annotations

import re
import zipfile
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np
import openpyxl
import pytest
import yaml

import roadload
from _workbook_helpers import mismatches, sheet_xml_path, values
from lo_recalc import recalculate, require_soffice
from roadload import models
from roadload.exporters.workbook import write_workbook
from roadload.report import report_context

ROOT = Path(__file__).resolve().parents[1]
HILL_CSV = (ROOT / "scenarios" / "cycles" / "hill_commute.csv").as_posix()
CAR = {
    "id": "car",
    "mass_kg": 1350,
    "drag_coefficient": 0.31,
    "frontal_area_m2": 2.2,
    "engine_efficiency": 0.24,
    "driveline_efficiency": 0.92,
    "recovery_efficiency": 0.65,
    "fuel": "E10",
}
SWITCHED = [
    (aspect, m.name) for aspect in ("rolling_resistance", "rotating_masses")
    for m in models.of_aspect(aspect)
]  # fmt: skip
CUMULATIVE_SCALE_TOL = 1e-12
"""As in test_workbook.py: a running sum that returns to ~0 rounds with its column's scale."""


def valid_value(p: models.Parameter) -> float:
    """A parameter's default, else the middle of the non-negative part of its range."""
    if p.default is not None:
        return p.default
    return (max(p.limit.low, 0.0) + p.limit.high) / 2


def _scenario(vehicle: dict) -> str:
    return yaml.safe_dump(
        {
            "scenario": "live-models",
            "title": "One car, whose models the workbook switches",
            "cycles": ["us06", {"file": HILL_CSV, "name": "hill_commute"}],
            "vehicles": [vehicle],
        },
        sort_keys=False,
    )


def _run(text: str, path: Path):
    path.write_text(text, encoding="utf-8")
    return roadload.run_scenario(roadload.load_scenario(path))


def _defined_cells(path: Path, names: list[str]) -> dict[str, str]:
    wb = openpyxl.load_workbook(path, read_only=True)
    try:
        out = {}
        for name in names:
            sheet, coord = wb.defined_names[name].attr_text.split("!")
            assert sheet == "Parameters"
            out[name] = coord.replace("$", "")
        return out
    finally:
        wb.close()


def set_cells(src: Path, dst: Path, edits: dict[str, float | str]) -> None:
    """Copy a workbook, setting the Parameters cells behind defined names (numbers or text)."""
    coords = _defined_cells(src, list(edits))
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        sheet_xml = sheet_xml_path(zin, "Parameters")
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == sheet_xml:
                text = data.decode("utf-8")
                for name, value in edits.items():
                    text = _set_cell(text, coords[name], value)
                data = text.encode("utf-8")
            zout.writestr(info, data)


def _set_cell(xml: str, coord: str, value) -> str:
    pattern = re.compile(rf'<c r="{coord}"((?: [a-z]+="[^"]*")*?)(?:/>|>(?:(?!</c>).)*</c>)')
    match = pattern.search(xml)
    assert match, f"cell {coord} not in the sheet"
    attrs = re.sub(r' t="[^"]*"', "", match.group(1))
    if isinstance(value, str):
        cell = f'<c r="{coord}"{attrs} t="inlineStr"><is><t>{escape(value)}</t></is></c>'
    else:
        cell = f'<c r="{coord}"{attrs}><v>{float(value)!r}</v></c>'
    return xml[: match.start()] + cell + xml[match.end() :]


@pytest.fixture(scope="module")
def live(tmp_path_factory):
    """{key: (engine result of the edit, original workbook, edited workbook)}."""
    base = tmp_path_factory.mktemp("live")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", "1700000000")
        car = _run(_scenario(CAR), base / "car.yaml")
        (car_book,) = write_workbook(car, base / "car", report_context(car))
        hill_scenario = roadload.load_scenario(ROOT / "scenarios" / "hill_variants.yaml")
        hill = roadload.run_scenario(hill_scenario)
        (hill_book,) = write_workbook(hill, base / "hill", report_context(hill))
    out = {}
    for aspect, name in SWITCHED:
        model = models.get(aspect, name)
        params = {p.name: valid_value(p) for p in model.parameters}
        vehicle = {**CAR, aspect: {"model": name, **params}}
        result = _run(_scenario(vehicle), base / f"car-{aspect}-{name}.yaml")
        edits = {f"car_{aspect}_model": name, **{f"car_{k}": v for k, v in params.items()}}
        dst = base / f"switch-{aspect}-{name}.xlsx"
        set_cells(car_book, dst, edits)
        out[(aspect, name)] = (result, car_book, dst)
    # the base car's C_D: the variants that inherit it follow, base-low-drag keeps its own
    text = hill_scenario.text
    assert text.count("drag_coefficient: 0.31") == 1
    edited = roadload.parse_scenario(
        text.replace("drag_coefficient: 0.31", "drag_coefficient: 0.36"), hill_scenario.path
    )
    dst = base / "parent-edit.xlsx"
    set_cells(hill_book, dst, {"base_drag_coefficient": 0.36})
    out["parent"] = (roadload.run_scenario(edited), hill_book, dst)
    # the base car's rotating-mass model: the variants, which do not choose one, follow
    assert text.count("    fuel: E10\n") == 1
    switched = roadload.parse_scenario(
        text.replace(
            "    fuel: E10\n",
            "    fuel: E10\n    rotating_masses: {model: gear_ratio, overall_ratio: 10}\n",
        ),
        hill_scenario.path,
    )
    dst = base / "parent-model.xlsx"
    edits = {"base_rotating_masses_model": "gear_ratio", "base_overall_ratio": 10.0}
    set_cells(hill_book, dst, edits)
    out["parent-model"] = (roadload.run_scenario(switched), hill_book, dst)
    out["hill"] = (hill, hill_book, hill_book)
    return out


@pytest.fixture(scope="module")
def recalculated(live, tmp_path_factory):
    require_soffice()
    files = [dst for key, (_, _, dst) in live.items() if key != "hill"]
    copies = recalculate(files, tmp_path_factory.mktemp("live-recalculated"))
    return {key: copies[dst] for key, (_, _, dst) in live.items() if key != "hill"}


@pytest.mark.parametrize("switch", SWITCHED, ids=[f"{a}={n}" for a, n in SWITCHED])
def test_switching_the_model_dropdown_recomputes_to_the_engine(live, recalculated, switch):
    """Every formula cell after the switch equals the engine run of a car with that model."""
    result, original, _ = live[switch]
    n, bad = mismatches(
        original, recalculated[switch], result, column_scale_tol=CUMULATIVE_SCALE_TOL
    )
    assert n > 0
    assert not bad, bad
    aspect, name = switch
    # the switch reaches the columns: the model's column is not the default model's
    column = "f_r" if aspect == "rolling_resistance" else "gamma"
    default = models.default_model(aspect).name
    base_result = live[(aspect, default)][0]
    changed = result.table("car", "us06")[column] != base_result.table("car", "us06")[column]
    assert changed.any() == (name != default)


def test_editing_a_parent_value_carries_to_its_variants(live, recalculated):
    result, original, _ = live["parent"]
    before = live["hill"][0]
    n, bad = mismatches(original, recalculated["parent"], result)
    assert n > 0
    assert not bad, bad
    fuel = before.summary.set_index(["vehicle", "cycle"])["fuel_l"]
    after = result.summary.set_index(["vehicle", "cycle"])["fuel_l"]
    for vid in ("base", "base-heavy", "base-eq4"):
        assert (after[vid] != fuel[vid]).all(), vid  # inherits C_D: follows the edit
    assert (after["base-low-drag"] == fuel["base-low-drag"]).all()  # its own C_D


def test_switching_a_parents_model_carries_to_the_variants_that_do_not_choose_one(
    live, recalculated
):
    result, original, _ = live["parent-model"]
    assert all(v.models["rotating_masses"].name == "gear_ratio" for v in result.vehicles.values())
    n, bad = mismatches(original, recalculated["parent-model"], result)
    assert n > 0
    assert not bad, bad


def _validations(ws) -> dict[str, object]:
    """{cell: its data validation} of a sheet."""
    out = {}
    for dv in ws.data_validations.dataValidation:
        for rng in dv.sqref.ranges:
            for row in ws.iter_rows(
                min_row=rng.min_row, max_row=rng.max_row, min_col=rng.min_col, max_col=rng.max_col
            ):
                for cell in row:
                    out[cell.coordinate] = dv
    return out


def test_every_input_cell_has_the_schemas_range_as_validation(live):
    result, path, _ = live["hill"]
    wb = openpyxl.load_workbook(path)
    ws = wb["Parameters"]
    rules = _validations(ws)
    checked = 0
    for row in ws.iter_rows(min_row=5):
        field = row[4].value
        if field not in models.PARAMETER_BY_NAME:
            continue
        limit = models.PARAMETER_BY_NAME[field].limit
        for cell in row[5:]:
            if cell.value is None and cell.fill.fgColor.rgb in (None, "00000000"):
                continue  # no cell for this vehicle
            dv = rules.get(cell.coordinate)
            assert dv is not None, (field, cell.coordinate)
            assert dv.showErrorMessage and dv.errorStyle in (None, "stop")
            assert field in dv.promptTitle or models.PARAMETER_BY_NAME[field].symbol in (
                dv.promptTitle
            )
            assert models.PARAMETER_BY_NAME[field].label in dv.prompt
            if dv.type == "decimal":  # text such as "1650 kg" is not a decimal: refused
                assert (float(dv.formula1), float(dv.formula2)) == (limit.low, limit.high)
            else:
                assert dv.type == "custom" and "ISNUMBER" in dv.formula1, dv.formula1
            checked += 1
    assert checked >= 4 * 10
    # the mass cell: a number between the schema's bounds
    mass = next(r for r in ws.iter_rows(min_row=5) if r[4].value == "mass_kg")[5]
    dv = rules[mass.coordinate]
    assert dv.type == "decimal" and float(dv.formula1) == 1 and float(dv.formula2) == 1e6
    assert "kg" in dv.prompt and "Eq." in dv.prompt
    # the model choices are dropdowns over the registry's models
    choice = next(r for r in ws.iter_rows(min_row=5) if r[4].value == "rolling_resistance_model")
    dv = rules[choice[5].coordinate]
    assert dv.type == "list" and dv.formula1 == "models_rolling_resistance"
    wb.close()


def test_inherited_parameters_are_formulas_of_the_parents_cells(live):
    result, path, _ = live["hill"]
    sheet = values(path)["Parameters"]
    wb = openpyxl.load_workbook(path)
    ws = wb["Parameters"]
    ids = [c.value for c in ws[4]][5:]
    for row in ws.iter_rows(min_row=5):
        field = row[4].value
        if field not in models.PARAMETER_BY_NAME:
            continue
        for vid, cell in zip(ids, row[5:], strict=False):
            vehicle = result.vehicles[vid]
            if vehicle.parent is None or cell.value is None:
                continue
            if field in vehicle.inherited:
                assert cell.value == f"=base_{field}", (vid, field)
            elif field in vehicle.parameters:
                assert not str(cell.value).startswith("="), (vid, field)
                assert cell.border.left.style == "medium"  # marked: its own value
    wb.close()
    # the cached values are the engine's (the variants show the base's value)
    fields = [row[4] for row in sheet]
    cd = sheet[fields.index("drag_coefficient")][5:9]
    assert cd == [0.31, 0.31, 0.26, 0.31]


def test_the_summary_answers_first_and_prints_legibly(live):
    result, path, _ = live["hill"]
    wb = openpyxl.load_workbook(path)
    ws = wb["Summary"]
    ids = [c.value for c in ws[7]]
    # the headline: vehicle | cycle | conventional | mild hybrid | saving (| references)
    assert ids[:5] == ["vehicle", "cycle", "fuel_l_100km", "hybrid_fuel_l_100km", "fuel_saving_pct"]
    labels = [c.value for c in ws[5]]
    assert labels[2] == "Fuel, conventional [L/100 km]"  # a label with its unit first
    assert ws.freeze_panes == "B8"  # the headline's header rows and the first column
    assert ws.print_title_rows == "$5:$7"
    assert ws.page_setup.orientation == "landscape" and ws.page_setup.paperSize == 9
    assert ws.page_setup.fitToWidth in (None, 1) and ws.page_setup.fitToHeight == 0
    assert ws.sheet_properties.pageSetUpPr.fitToPage
    # its figures are formulas of the tables below, one row per vehicle x cycle
    rows = list(ws.iter_rows(min_row=8, max_row=7 + len(result.summary), values_only=True))
    assert [(r[0], r[1]) for r in rows] == list(
        zip(result.summary["vehicle"], result.summary["cycle"], strict=True)
    )
    assert all(str(r[2]).startswith("=") for r in rows)
    # no table is wider than the lead columns and GROUP_MAX figures
    for row in ws.iter_rows(values_only=True):
        if row and row[0] == "vehicle":
            assert sum(v is not None for v in row) <= 6 + 7, row
    wb.close()
    cached = values(path)["Summary"]
    np.testing.assert_allclose(
        [r[2] for r in cached[7 : 7 + len(result.summary)]], result.summary["fuel_l_100km"]
    )


def test_the_studies_sheet_is_for_people(tmp_path):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", "1700000000")
        result = roadload.run_scenario(
            roadload.load_scenario(ROOT / "scenarios" / "paper_mass_study.yaml")
        )
        (path,) = write_workbook(result, tmp_path, report_context(result))
    rows = values(path)["Studies"]
    cells = [v for row in rows for v in row if isinstance(v, str)]
    assert not [c for c in cells if c.lstrip().startswith(("{", "["))]  # no JSON, no lists
    text = "\n".join(cells)
    assert "Vehicle mass [kg]" in text  # units in the headers
    solve = next(s for s in result.studies if s.kind == "solve")
    assert "Goal Seek" in text and "ref_1200_mass_kg" in text
    goal = next(c for c in cells if "Goal Seek" in c)
    # the Set cell is the Summary cell of the solved figure, and it holds that figure
    where = re.search(r"Set cell: Summary!\$?([A-Z]+)\$?(\d+)", goal)
    summary = values(path)["Summary"]
    col = openpyxl.utils.column_index_from_string(where.group(1)) - 1
    row = int(where.group(2)) - 1
    wanted = result.summary.set_index(["vehicle", "cycle"]).loc[(solve.vehicle, solve.cycle)]
    assert summary[row][col] == pytest.approx(wanted[solve.figure], rel=1e-12)
    assert solve.condition in text
    # numbers by significance: the solution row of the solve tells 1578.6 from 1550
    wb = openpyxl.load_workbook(path)
    ws = wb["Studies"]
    formats = {c.number_format for r in ws.iter_rows() for c in r if isinstance(c.value, float)}
    assert "General" not in formats
    wb.close()
    with zipfile.ZipFile(path) as z:
        drawing = [n for n in z.namelist() if n.startswith("xl/drawings/drawing")]
        charts = sum(z.read(n).decode().count("<c:chart ") for n in drawing if n.endswith(".xml"))
    sweeps = sum(s.kind in ("sweep", "solve") for s in result.studies)
    assert charts >= 1 + 3 * len(result.tables) + sweeps


def test_the_about_sheet_shows_real_formulas_and_where_things_are(live):
    result, path, _ = live["hill"]
    rows = values(path)["About"]
    cells = [str(v) for row in rows for v in row if v is not None]
    legend = [c for c in cells if "row 7 of" in c]
    assert len(legend) >= 25
    for text in legend:
        assert "{" not in text and "@prev" not in text and "vehicle:" not in text, text
    text = "\n".join(cells)
    assert "=CHOOSE(base_rolling_resistance_model_no," in text
    assert "base_mu_s+base_mu_k*B7/3.6" in text  # Eq. (4) with the defined names
    assert "air_density_kg_m3" in text and "base_drag_coefficient" in text
    assert "Where things are" in text and "dropdown" in text and "Goal Seek" not in text


def test_the_summarys_reference_values_are_validated_inputs(tmp_path):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", "1700000000")
        result = roadload.run_scenario(
            roadload.load_scenario(ROOT / "scenarios" / "paper_table1.yaml")
        )
        (path,) = write_workbook(result, tmp_path, report_context(result))
    wb = openpyxl.load_workbook(path)
    ws = wb["Summary"]
    rules = _validations(ws)
    inputs = [
        c
        for row in ws.iter_rows()
        for c in row
        if isinstance(c.value, float) and c.fill.fgColor.rgb not in (None, "00000000")
    ]
    assert len(inputs) >= 2  # the paper's reference and published values
    for c in inputs:
        dv = rules.get(c.coordinate)
        assert dv is not None and dv.type == "decimal", c.coordinate
        assert "L/100 km" in dv.prompt or "%" in dv.prompt
    wb.close()
