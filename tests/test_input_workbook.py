"""The input workbook: written by the template, filled in, read back as a scenario.

A workbook must describe exactly the scenario its YAML twin describes (the same
summary, to the bit), refuse at entry what the schema refuses (its data
validations are the schema's limits), and name the cell of every problem.
"""

from __future__ import annotations

import copy
from pathlib import Path

import openpyxl
import pandas as pd
import pytest

import roadload
from roadload import models
from roadload.cycles import cycle_from_frame
from roadload.errors import OutputError, ScenarioError
from roadload.fuels import BUILTIN_FUELS
from roadload.limits import FIELD_LIMITS
from roadload.workbooks.input_reader import FORMULA, read_input_workbook
from roadload.workbooks.located import parse_described
from roadload.workbooks.opening import open_workbook, read_source
from roadload.workbooks.template import (
    EXAMPLE,
    KEY_ROW,
    REQUIRED_SHEETS,
    VEHICLES,
    example_cycle,
    write_input_workbook,
)

REF = {
    "id": "ref-1200",
    "name": "Reference car (Table 1)",
    "mass_kg": 1200,
    "drag_coefficient": 0.30,
    "frontal_area_m2": 2.0,
    "rolling_resistance": {"model": "speed_linear"},
    "rotating_masses": {"model": "speed_based"},
    "engine_efficiency": 0.24,
    "driveline_efficiency": 0.92,
    "recovery_efficiency": 0.65,
    "fuel": "E10",
}
EXAMPLE_YAML = {
    "scenario": "paper-example",
    "title": EXAMPLE["Scenario"]["title"],
    "description": EXAMPLE["Scenario"]["description"],
    "cycles": [
        "wltc_class3b",
        "nedc",
        # the example's user cycle, from its sheet
        roadload.cycle_from_frame(example_cycle(), "cycle_example"),
    ],
    "vehicles": [
        REF,
        {"id": "ref-1400", "name": "Heavier variant", "inherits": "ref-1200", "mass_kg": 1400},
    ],
    "studies": [
        {
            "id": "mass-sweep",
            "kind": "sweep",
            "title": "Fuel consumption against mass",
            "field": "mass_kg",
            "values": {"from": 1000, "to": 1600, "step": 200},
            "vehicles": ["ref-1200"],
        }
    ],
}


def described(path: Path):
    """What the input reader finds in ``path`` (as read_workbook reads an input workbook)."""
    wb = open_workbook(path)
    try:
        kind, texts = read_source(wb, path)
        assert kind == "input"
        return read_input_workbook(wb, path, texts)
    finally:
        wb.close()


def read(path: Path) -> roadload.Scenario:
    return parse_described(described(path), path)


def problems(path: Path) -> list[tuple[str | None, str]]:
    with pytest.raises(ScenarioError) as err:
        read(path)
    return err.value.problems


def letter(key: str) -> str:
    from openpyxl.utils import get_column_letter

    return get_column_letter(VEHICLES.keys().index(key) + 1)


def column(ws, key: str) -> int:
    """The 1-based column of ``key`` in a table sheet's row of keys."""
    row = next(ws.iter_rows(min_row=KEY_ROW + 1, max_row=KEY_ROW + 1, values_only=True))
    return row.index(key) + 1


def put(ws, row: int, **values) -> None:
    for key, value in values.items():
        ws.cell(row, column(ws, key), value)


def edited(tmp_path: Path, edit, example: bool = True) -> Path:
    path = write_input_workbook(tmp_path / "in.xlsx", example=example)
    wb = openpyxl.load_workbook(path)
    edit(wb)
    wb.save(path)
    return path


def same_summary(a: roadload.Scenario, b: roadload.Scenario) -> None:
    ra, rb = roadload.run_scenario(a), roadload.run_scenario(b)
    pd.testing.assert_frame_equal(ra.summary, rb.summary)
    assert [s.id for s in ra.studies] == [s.id for s in rb.studies]
    for sa, sb in zip(ra.studies, rb.studies, strict=True):
        pd.testing.assert_frame_equal(sa.table, sb.table)
    assert not ra.failed_studies and not rb.failed_studies


# -- round trips ---------------------------------------------------------------------


def test_the_example_is_the_yaml_scenario_of_the_same_values(tmp_path):
    path = write_input_workbook(tmp_path / "example.xlsx", example=True)
    got = read(path)
    want = roadload.parse_scenario(copy.deepcopy(EXAMPLE_YAML))
    assert got.vehicles == want.vehicles
    assert [c.name for c in got.cycles] == [c.name for c in want.cycles]
    assert [c.name for c in got.cycles] == ["wltc_class3b", "nedc", "cycle_example"]
    same_summary(got, want)


def test_read_workbook_reads_an_input_workbook(tmp_path):
    pytest.importorskip("roadload.workbooks.report_reader")
    from roadload.workbooks import read_workbook

    path = write_input_workbook(tmp_path / "example.xlsx", example=True)
    assert read_workbook(path).vehicles == read(path).vehicles


CYCLE = {
    "time_s": [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0],
    "speed_kmh": [0.0, 30.0, 50.0, 50.0, 40.0, 20.0, 0.0],
    "grade": [0.0, 0.01, 0.02, 0.0, -0.01, 0.0, 0.0],
}
VAN = {
    "id": "van",
    "mass_kg": 2000,
    "road_load": {"f0_n": 150, "f1_n_per_kmh": 0.5, "f2_n_per_kmh2": 0.04},
    "rotating_masses": {"model": "gear_ratio", "overall_ratio": 10},
    "engine_efficiency": 0.3,
    "driveline_efficiency": 0.9,
    "recovery_efficiency": 0.6,
    "fuel": {"name": "custom", "density_kg_m3": 832, "gcv_mj_kg": 45.6},
}


def _filled_yaml(target: float) -> dict:
    phases = [roadload.cycles.Phase("up", 0, 30), roadload.cycles.Phase("down", 30, 60)]
    cycle = cycle_from_frame(CYCLE, "hill", phases=phases, title="A hill")
    return {
        "scenario": "vans",
        "cycles": [cycle, "nedc"],
        "vehicles": [
            VAN,
            {"id": "van-long", "inherits": "van", "rotating_masses": {**VAN["rotating_masses"]}},
        ],
        "references": [{"vehicle": "van", "cycle": "nedc", "fuel_l_100km": 9.5}],
        "studies": [
            {"id": "mass", "kind": "sweep", "field": "mass_kg", "values": [1800, 2200]},
            {
                "id": "which-mass",
                "kind": "solve",
                "vehicle": "van",
                "field": "mass_kg",
                "cycle": "nedc",
                "figure": "fuel_l_100km",
                "target": target,
                "bounds": [1000, 3000],
            },
        ],
    }


def _fill(wb, target: float) -> None:
    wb["Scenario"]["B3"] = "vans"
    ws = wb["Vehicles"]
    put(ws, 6, id="van", mass_kg=2000, f0_n=150, f1_n_per_kmh=0.5, f2_n_per_kmh2=0.04)
    put(ws, 6, rotating_masses="gear_ratio", overall_ratio=10, fuel="custom")
    put(ws, 6, fuel_density_kg_m3=832, gcv_mj_kg=45.6, engine_efficiency=0.3)
    put(ws, 6, driveline_efficiency=0.9, recovery_efficiency=0.6)
    put(ws, 7, id="van-long", inherits="van")
    put(wb["Cycles"], 6, cycle="hill-sheet", name="hill", title="A hill")
    put(wb["Cycles"], 6, phases="up 0-30; down 30-60")
    put(wb["Cycles"], 7, cycle="nedc")
    sheet = wb.create_sheet("hill-sheet")
    sheet.append(list(CYCLE))
    for row in zip(*CYCLE.values(), strict=True):
        sheet.append(list(row))
    put(wb["References"], 6, vehicle="van", cycle="nedc", fuel_l_100km=9.5)
    st = wb["Studies"]
    put(st, 6, id="mass", kind="sweep", field="mass_kg", values="1800; 2200")
    put(st, 7, id="which-mass", kind="solve", vehicle="van", field="mass_kg", cycle="nedc")
    put(st, 7, figure="fuel_l_100km", target=target, low=1000, high=3000)


def test_an_empty_workbook_filled_in_runs_as_its_yaml_twin(tmp_path):
    first = roadload.parse_scenario(_filled_yaml(8.0))
    van = roadload.run_scenario(first).summary
    target = float(van.query("vehicle == 'van' and cycle == 'nedc'")["fuel_l_100km"].iloc[0])
    path = edited(tmp_path, lambda wb: _fill(wb, target), example=False)
    got = read(path)
    want = roadload.parse_scenario(_filled_yaml(target))
    assert got.vehicles == want.vehicles
    assert got.references == want.references
    assert got.cycles[0].title == "A hill" and len(got.cycles[0].phases) == 2
    same_summary(got, want)


def test_a_variant_keeping_its_bases_model_takes_its_parameters(tmp_path):
    def edit(wb):
        put(wb["Vehicles"], 6, rolling_resistance="static_kinetic", mu_s=0.012, mu_k=0.0001)
        put(wb["Vehicles"], 7, mu_s=0.02)

    got = read(edited(tmp_path, edit)).vehicles[1].rolling_resistance
    assert (got.model, got.mu_s, got.mu_k) == ("static_kinetic", 0.02, 0.0001)


# -- data validation: the schema's limits ---------------------------------------------


def _validation(ws, key: str):
    cell = f"{letter(key)}6"
    return next(dv for dv in ws.data_validations.dataValidation if cell in dv.sqref)


def _list_of(wb, name: str) -> list[str]:
    (sheet, ref), *_ = wb.defined_names[name].destinations
    return [c.value for (c,) in wb[sheet][ref.replace("$", "")]]


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    path = write_input_workbook(tmp_path_factory.mktemp("t") / "t.xlsx")
    return openpyxl.load_workbook(path)


def test_an_inclusive_range_is_a_decimal_between_its_limits(template):
    dv = _validation(template["Vehicles"], "mass_kg")
    limit = FIELD_LIMITS["mass_kg"]
    assert dv.type == "decimal"
    assert dv.operator in (None, "between")  # the file leaves out the default operator
    assert (float(dv.formula1), float(dv.formula2)) == (limit.low, limit.high)


def test_an_exclusive_bound_is_a_custom_rule(template):
    dv = _validation(template["Vehicles"], "drag_coefficient")
    assert dv.type == "custom"
    assert dv.formula1 == "AND(ISNUMBER(E6),E6>0.0,E6<=5.0)"


def test_the_model_dropdowns_list_every_registry_model(template):
    for aspect in ("rolling_resistance", "rotating_masses"):
        dv = _validation(template["Vehicles"], aspect)
        assert dv.type == "list"
        names = _list_of(template, dv.formula1)
        assert names == [m.name for m in models.of_aspect(aspect)]


def test_the_fuel_dropdown_lists_every_builtin_fuel_and_custom(template):
    dv = _validation(template["Vehicles"], "fuel")
    assert _list_of(template, dv.formula1) == [*BUILTIN_FUELS, "custom"]


def test_every_model_parameter_has_its_column():
    keys = set(VEHICLES.keys())
    assert {p.name for m in models.MODELS for p in m.parameters} <= keys
    assert {p.name for p in models.RECOVERY_PARAMETERS} <= keys  # the battery's too


# -- bad input, each named by its cell ---------------------------------------------


def test_a_unit_typed_into_a_number_cell(tmp_path):
    path = edited(tmp_path, lambda wb: wb["Vehicles"].cell(6, 4, "1650 kg"))
    assert problems(path) == [
        ("Vehicles!D6 (mass_kg)", "'1650 kg' is not a number; give kg as a number")
    ]


def test_a_parameter_of_a_model_not_chosen(tmp_path):
    path = edited(tmp_path, lambda wb: put(wb["Vehicles"], 6, mu_s=0.012))
    assert problems(path) == [
        (
            f"Vehicles!{letter('mu_s')}6 (mu_s)",
            "given, but the vehicle's rolling-resistance model is speed_linear, which does not "
            "read it; choose static_kinetic in column rolling_resistance, or clear the cell",
        )
    ]


def test_a_density_given_with_a_builtin_fuel(tmp_path):
    path = edited(tmp_path, lambda wb: put(wb["Vehicles"], 7, fuel_density_kg_m3=800))
    assert problems(path) == [
        (
            f"Vehicles!{letter('fuel_density_kg_m3')}7 (fuel_density_kg_m3)",
            "given, but the vehicle's fuel is E10, a built-in fuel with its own density and "
            "GCV; choose custom in column fuel to give them, or clear the cell",
        )
    ]


def test_a_missing_sheet(tmp_path):
    path = edited(tmp_path, lambda wb: wb.remove(wb["Constants"]))
    sheets = ", ".join(REQUIRED_SHEETS)
    assert problems(path) == [
        (
            None,
            "the sheet 'Constants' is missing (renamed or deleted?); an input workbook has "
            f"the sheets {sheets}",
        )
    ]


def test_a_deleted_column(tmp_path):
    path = edited(tmp_path, lambda wb: wb["Vehicles"].delete_cols(column(wb["Vehicles"], "mu_k")))
    assert problems(path) == [
        (
            "Vehicles!5:5",
            "the column 'mu_k' is missing (its key is not in row 5): put the column back, or "
            "write a new input workbook and copy the values over",
        )
    ]


def test_an_unknown_column(tmp_path):
    def edit(wb):
        ws = wb["Vehicles"]
        col = len(VEHICLES.columns) + 1
        ws.cell(5, col, "colour")
        ws.cell(6, col, "red")

    (where, message), *more = problems(edited(tmp_path, edit))
    assert not more
    from openpyxl.utils import get_column_letter

    assert where == f"Vehicles!{get_column_letter(len(VEHICLES.columns) + 1)}5"
    assert message.startswith(
        "unknown column key 'colour': roadload reads every column of this sheet, and its keys "
        "are id, name, inherits, mass_kg,"
    )


def test_a_formula_in_an_input_cell(tmp_path):
    path = edited(tmp_path, lambda wb: wb["Vehicles"].cell(6, 4, "=1000+200"))
    assert problems(path) == [("Vehicles!D6 (mass_kg)", FORMULA)]
    assert FORMULA == "holds a formula; type the value: roadload does not evaluate formulas"


def test_a_user_cycle_whose_times_do_not_increase(tmp_path):
    def edit(wb):
        ws = wb.create_sheet("my_cycle")
        for row in (("time_s", "speed_kmh", "grade"), (0, 0, 0), (2, 10, 0), (1, 0, 0)):
            ws.append(row)
        put(wb["Cycles"], 9, cycle="my_cycle")

    assert problems(edited(tmp_path, edit)) == [
        ("sheet 'my_cycle', row 4", "time must increase strictly: 1 s follows 2 s")
    ]


def test_a_text_in_a_user_cycle(tmp_path):
    def edit(wb):
        ws = wb["cycle_example"]
        ws["B3"] = "fast"
        put(wb["Cycles"], 8, cycle="cycle_example")

    assert problems(edited(tmp_path, edit)) == [
        ("cycle_example!B3 (speed_kmh)", "'fast' is not a number; give km/h as a number")
    ]


def test_an_out_of_range_value_is_put_on_its_cell(tmp_path):
    path = edited(tmp_path, lambda wb: wb["Vehicles"].cell(6, 4, 0.5))
    with pytest.raises(ScenarioError) as err:
        read(path)
    assert "Vehicles!D6 (mass_kg)" in str(err.value)
    assert err.value.problems[0][0] == "Vehicles!D6 (mass_kg)"


def test_a_workbook_without_vehicles(tmp_path):
    path = write_input_workbook(tmp_path / "empty.xlsx")
    assert ("Vehicles", "no vehicle: describe at least one, a row from row 6 on") in problems(path)


def test_a_compare_study_is_refused(tmp_path):
    path = edited(tmp_path, lambda wb: put(wb["Studies"], 7, id="c", kind="compare"))
    assert problems(path) == [
        (
            "Studies!B7 (kind)",
            "compare studies are not read from a workbook: give compare studies in YAML",
        )
    ]


def test_a_cell_a_study_kind_does_not_read(tmp_path):
    path = edited(tmp_path, lambda wb: put(wb["Studies"], 6, target=5))
    (where, message), *more = problems(path)
    assert not more and where == "Studies!N6 (target)"
    assert message.startswith("does not apply to a sweep study")


# -- writing -------------------------------------------------------------------------


def test_an_existing_file_is_not_overwritten(tmp_path):
    path = tmp_path / "mine.xlsx"
    path.write_bytes(b"my own work")
    with pytest.raises(OutputError, match="mine.xlsx"):
        write_input_workbook(path)
    assert path.read_bytes() == b"my own work"
    assert [p.name for p in tmp_path.iterdir()] == ["mine.xlsx"]


def test_the_source_sheet_marks_an_input_workbook(tmp_path):
    path = write_input_workbook(tmp_path / "t.xlsx")
    wb = openpyxl.load_workbook(path)
    assert wb["roadload"].sheet_state == "veryHidden"
    assert wb["Lists"].sheet_state == "hidden"
    assert wb.active.title == "About"


def test_a_required_value_left_out_is_put_on_its_empty_cell(tmp_path):
    def edit(wb):
        wb["Vehicles"]["G6"] = None  # engine_efficiency
        put(wb["Vehicles"], 6, fuel="custom", fuel_density_kg_m3=800)

    missing = "required field is missing"
    assert problems(edited(tmp_path, edit)) == [
        ("Vehicles!G6 (engine_efficiency)", missing),
        ("Vehicles!L6 (gcv_mj_kg)", missing),
        # the variant based on it lacks them too: on its own (empty) cells
        ("Vehicles!G7 (engine_efficiency)", missing),
        ("Vehicles!L7 (gcv_mj_kg)", missing),
    ]


def test_a_variant_keeps_its_bases_custom_fuel(tmp_path):
    def edit(wb):
        put(wb["Vehicles"], 6, fuel="custom", fuel_density_kg_m3=800, gcv_mj_kg=44)
        put(wb["Vehicles"], 7, gcv_mj_kg=43)

    fuel = read(edited(tmp_path, edit)).vehicles[1].fuel
    assert (fuel.name, fuel.density_kg_m3, fuel.gcv_mj_kg) == ("custom", 800, 43)


def test_schema_problems_of_cycles_constants_and_the_scenario_are_put_on_cells(tmp_path):
    def edit(wb):
        wb["Scenario"]["B3"] = None
        wb["Constants"]["B3"] = 1000
        put(wb["Cycles"], 9, cycle="nedc")

    got = problems(edited(tmp_path, edit))
    where = [w for w, _ in got]
    assert where[:2] == ["Scenario!B3 (scenario_id)", "Constants!B3 (g_m_s2)"]
    assert got[0][1] == "required field is missing"
    with pytest.raises(ScenarioError) as err:
        read(edited(tmp_path / "b", lambda wb: put(wb["Cycles"], 9, cycle="nedc")))
    assert err.value.problems[0][0].startswith("Cycles!A9 (cycle)")


def test_cycle_rows_that_cannot_be_read(tmp_path):
    def edit(wb):
        put(wb["Cycles"], 6, title="my title")
        put(wb["Cycles"], 8, cycle="cycle_example", phases="town 0 to 30")
        put(wb["Cycles"], 9, cycle="nowhere")

    names = "artemis_motorway_130, artemis_motorway_150, artemis_rural, artemis_urban, ftp75, "
    assert problems(edited(tmp_path, edit)) == [
        (
            "Cycles!C6 (title)",
            "applies to a user cycle (a sheet) only; a built-in cycle has its own",
        ),
        (
            "Cycles!D8 (phases)",
            "phase 'town 0 to 30' is not NAME START-END in seconds; give e.g. "
            "'town 0-300; road 300-600'",
        ),
        (
            "Cycles!A9 (cycle)",
            f"'nowhere' is neither a built-in cycle ({names}hwfet, nedc, udds, us06, "
            "wltc_class3b) nor a sheet of this workbook",
        ),
    ]


def test_the_example_user_cycle_runs_with_its_phases(tmp_path):
    def edit(wb):
        put(wb["Cycles"], 8, cycle="cycle_example", name="demo", phases="up 0-20; on 20-60")

    cycle = read(edited(tmp_path, edit)).cycles[2]
    assert cycle.name == "demo" and [p.name for p in cycle.phases] == ["up", "on"]
    assert cycle.source == "workbook in.xlsx, sheet 'cycle_example'"
    assert cycle.title == "User cycle from in.xlsx, sheet cycle_example"


def test_the_baseline_is_chosen_among_the_vehicles(tmp_path, template):
    dv = next(d for d in template["Scenario"].data_validations.dataValidation if "B6" in d.sqref)
    assert (dv.type, dv.formula1) == ("list", "vehicle_ids")
    path = edited(tmp_path, lambda wb: wb["Scenario"].cell(6, 2, "ref-1400"))
    assert read(path).baseline == "ref-1400"


def test_a_battery_hybrid_described_in_the_workbook_is_the_yaml_s(tmp_path):
    """The battery's columns are a plain mapping (``battery:``), like the road load's."""
    import openpyxl

    import roadload
    from roadload.workbooks import read_workbook

    path = write_input_workbook(tmp_path / "van.xlsx", example=True)
    wb = openpyxl.load_workbook(path)
    ws = wb["Vehicles"]
    keys = [c.value for c in ws[5]]
    for key, value in (("recovery_power_kw", 12), ("usable_energy_kwh", 0.5),
                       ("assist_power_kw", 10)):  # fmt: skip
        ws.cell(row=7, column=keys.index(key) + 1).value = value
    wb.save(path)
    got = read_workbook(path).vehicles[1]
    assert got.recovery_power_kw == 12.0
    assert (got.battery.usable_energy_kwh, got.battery.start_soc, got.battery.assist_power_kw) == (
        0.5, 0.5, 10.0,
    )  # fmt: skip
    assert (
        roadload.run_scenario(read_workbook(path)).summary["cs_hybrid_fuel_l_100km"].notna().all()
    )
