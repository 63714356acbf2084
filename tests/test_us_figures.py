"""US figures (issue 12, section 1): the city/highway/55-45 and EPA label values, a
scenario's combined: weighting, and inputs in US units (mass_lb, petrol/gasoline)."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

import roadload
from conftest import TABLE1_VEHICLE, scenario_yaml
from roadload import combined as comb
from roadload.errors import ScenarioError
from roadload.exporters.tables import write_tables
from roadload.fuels import BUILTIN_FUELS
from roadload.report import report_context

MPG_US = 100 / 1.609344 * 3.785411784  # mpg (US) x L/100 km, from the exact definitions
LB = 0.45359237  # kg per lb, exact


def run(text: str):
    return roadload.run_scenario(roadload.parse_scenario(text, "s.yaml"))


def run_file(path, text: str):
    path.write_text(text, encoding="utf-8")
    return roadload.run_scenario(roadload.load_scenario(path))


def error_of(text: str) -> str:
    with pytest.raises(ScenarioError) as err:
        roadload.parse_scenario(text, "s.yaml")
    return str(err.value)


US = scenario_yaml("[ftp75, hwfet]")


# -- the formulas against worked numbers ----------------------------------------------


def test_label_formulas_against_worked_numbers():
    # 1 / (0.003259 + 1.1805 / 30) = 1 / 0.042609 = 23.4692...
    assert comb.label_city(30.0) == pytest.approx(23.469220, abs=1e-6)
    assert comb.label_city(30.0) == 1 / (0.003259 + 1.1805 / 30)
    # 1 / (0.001376 + 1.3466 / 40) = 1 / 0.035041 = 28.5380...
    assert comb.label_highway(40.0) == pytest.approx(28.538, abs=1e-3)
    assert comb.label_highway(40.0) == 1 / (0.001376 + 1.3466 / 40)


def test_55_45_is_harmonic():
    # 1 / (0.55 / 30 + 0.45 / 40) = 1 / 0.02958333 = 33.8028...
    assert comb.harmonic_55_45(30.0, 40.0) == pytest.approx(33.802817, abs=1e-6)
    assert comb.harmonic_55_45(30.0, 40.0) < 0.55 * 30 + 0.45 * 40  # not the arithmetic mean


def test_a_run_on_ftp75_and_hwfet_gives_the_us_figures_per_vehicle():
    result = run(US)
    s = result.summary.set_index("cycle")
    row = result.combined.iloc[0]
    assert row["vehicle"] == "ref-1200" and len(result.combined) == 1
    for prefix in ("", "hybrid_"):
        city = MPG_US / s.loc["ftp75", f"{prefix}fuel_l_100km"]
        hwy = MPG_US / s.loc["hwfet", f"{prefix}fuel_l_100km"]
        label_c = 1 / (0.003259 + 1.1805 / city)
        label_h = 1 / (0.001376 + 1.3466 / hwy)
        expected = {
            "city_mpg_us": city,
            "highway_mpg_us": hwy,
            "combined_mpg_us": 1 / (0.55 / city + 0.45 / hwy),
            "label_city_mpg_us": label_c,
            "label_highway_mpg_us": label_h,
            "label_combined_mpg_us": 1 / (0.55 / label_c + 0.45 / label_h),
        }
        for name, value in expected.items():
            assert row[prefix + name] == pytest.approx(value, rel=1e-12), prefix + name
    assert "combined_fuel_l_100km" not in result.combined  # no combined: given


def test_an_alias_of_a_cycle_is_its_canonical_name():
    result = run(scenario_yaml("[ftp75, hwfet, wltp]", extra="\ncombined: {wltc: 1}\n"))
    assert list(result.summary["cycle"]) == ["ftp75", "hwfet", "wltc_class3b"]
    row = result.summary.set_index("cycle").loc["wltc_class3b"]
    assert result.combined["combined_fuel_l_100km"].iloc[0] == row["fuel_l_100km"]
    assert "label_city_mpg_us" in result.combined


# -- combined: ----------------------------------------------------------------------


def test_a_combined_weighting_weights_the_consumption_per_distance():
    result = run(
        scenario_yaml("[ftp75, hwfet, wltc]", extra="\ncombined: {wltc: 0.2, ftp75: 0.8}\n")
    )
    s = result.summary.set_index("cycle")
    row = result.combined.iloc[0]
    for prefix in ("", "hybrid_"):
        l100 = 0.2 * s.loc["wltc_class3b", f"{prefix}fuel_l_100km"]
        l100 += 0.8 * s.loc["ftp75", f"{prefix}fuel_l_100km"]
        assert row[f"{prefix}combined_fuel_l_100km"] == pytest.approx(l100, rel=1e-14)
        mpg = row[f"{prefix}combined_fuel_economy_mpg_us"]
        assert mpg == pytest.approx(MPG_US / l100, rel=1e-14)


def test_combined_55_45_is_the_epa_harmonic_combination():
    result = run(scenario_yaml("[ftp75, hwfet]", extra="\ncombined: {ftp75: 0.55, hwfet: 0.45}\n"))
    row = result.combined.iloc[0]
    for prefix in ("", "hybrid_"):
        assert row[f"{prefix}combined_fuel_economy_mpg_us"] == pytest.approx(
            row[f"{prefix}combined_mpg_us"], rel=1e-13
        )


def test_a_combined_weighting_without_the_us_cycles_gives_only_its_columns():
    result = run(scenario_yaml("[wltc, nedc]", extra="\ncombined: {wltc: 0.5, nedc: 0.5}\n"))
    assert list(result.combined.columns) == [
        "vehicle",
        "combined_fuel_l_100km",
        "combined_fuel_economy_mpg_us",
        "hybrid_combined_fuel_l_100km",
        "hybrid_combined_fuel_economy_mpg_us",
    ]


@pytest.mark.parametrize(
    ("combined", "message"),
    [
        (
            "{ftp75: 0.5, hwfet: 0.4}",
            "s.yaml: combined: the weights must sum to 1, got 0.5 + 0.4 = 0.9",
        ),
        (
            "{ftp75: 1.2, hwfet: -0.2}",
            "s.yaml: combined: the weight of hwfet must be > 0, got -0.2",
        ),
        ("{}", "s.yaml: combined: name at least one cycle with its weight"),
        (
            "{ftp76: 0.55, hwfet: 0.45}",
            "s.yaml: combined.ftp76: unknown cycle 'ftp76'; the scenario's cycles are ftp75, hwfet",
        ),
        (
            "{ftp75: 0.5, us06: 0.5}",
            "s.yaml: combined.us06: cycle 'us06' is not in the scenario; its cycles are ftp75, "
            "hwfet",
        ),
    ],
)
def test_combined_is_validated_with_messages_naming_the_field(combined, message):
    assert error_of(scenario_yaml("[ftp75, hwfet]", extra=f"\ncombined: {combined}\n")) == message


def test_weights_may_miss_1_by_rounding_only():
    third = 1 / 3
    text = scenario_yaml(
        "[ftp75, hwfet, us06]",
        extra=f"\ncombined: {{ftp75: {third!r}, hwfet: {third!r}, us06: {third!r}}}\n",
    )
    assert not run(text).combined.empty
    assert "must sum to 1" in error_of(
        scenario_yaml("[ftp75, hwfet]", extra="\ncombined: {ftp75: 0.55, hwfet: 0.450000001}\n")
    )


# -- written where a reader looks ---------------------------------------------------


def test_combined_csv_and_summary_json(tmp_path):
    result = run_file(tmp_path / "s.yaml", US)
    write_tables(result, tmp_path, report_context(result))
    csv = pd.read_csv(tmp_path / "combined.csv")
    assert list(csv.columns) == list(result.combined.columns)
    assert csv["label_city_mpg_us"].iloc[0] == pytest.approx(
        result.combined["label_city_mpg_us"].iloc[0], rel=1e-15
    )
    doc = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert doc["combined"][0]["vehicle"] == "ref-1200"
    assert doc["combined"][0]["city_mpg_us"] == pytest.approx(csv["city_mpg_us"].iloc[0])


def test_without_the_us_cycles_or_combined_nothing_changes(tmp_path):
    result = run_file(tmp_path / "s.yaml", scenario_yaml("[ftp75, wltc]"))
    assert result.combined.empty
    write_tables(result, tmp_path, report_context(result))
    assert not (tmp_path / "combined.csv").exists()
    doc = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert "combined" not in doc


# -- inputs in US units ---------------------------------------------------------------


def test_mass_lb_converts_exactly():
    text = scenario_yaml(vehicles=TABLE1_VEHICLE.replace("mass_kg: 1200", "mass_lb: 3500"))
    result = run(text)
    v = result.vehicles["ref-1200"]
    assert v.parameters["mass_kg"] == 3500 * LB == 1587.5732950000001
    assert v.entered == {"mass_kg": "3500 lb"}
    kg = TABLE1_VEHICLE.replace("mass_kg: 1200", f"mass_kg: {3500 * LB!r}")
    in_kg = run(scenario_yaml(vehicles=kg))
    assert in_kg.vehicles["ref-1200"].entered == {}
    pd.testing.assert_frame_equal(result.summary, in_kg.summary, check_exact=True)


def test_mass_lb_and_mass_kg_together_are_refused():
    text = scenario_yaml(
        vehicles=TABLE1_VEHICLE.replace("mass_kg: 1200", "mass_kg: 1200\n    mass_lb: 3500")
    )
    assert error_of(text) == (
        "s.yaml: vehicles[0]: give mass_kg or mass_lb (the test weight in lb), not both"
    )


def test_mass_lb_out_of_range_names_mass_lb():
    text = scenario_yaml(vehicles=TABLE1_VEHICLE.replace("mass_kg: 1200", "mass_lb: 1"))
    assert error_of(text) == (
        "s.yaml: vehicles[0]: mass_lb: 1 lb is 0.453592 kg, outside mass_kg's range 1 to 1e+06 kg"
    )


def test_a_child_in_lb_replaces_its_parents_kg():
    child = "\n  - {id: child, inherits: ref-1200, mass_lb: 3000}\n"
    result = run(scenario_yaml(vehicles=TABLE1_VEHICLE + child))
    assert result.vehicles["child"].parameters["mass_kg"] == 3000 * LB
    assert "mass_kg" not in result.vehicles["child"].inherited  # its own, given in lb
    assert result.vehicles["child"].entered == {"mass_kg": "3000 lb"}
    grandchild = "\n  - {id: grandchild, inherits: child, payload_kg: 100}\n"
    again = run(scenario_yaml(vehicles=TABLE1_VEHICLE + child + grandchild))
    assert again.vehicles["grandchild"].parameters["mass_kg"] == 3000 * LB
    assert "mass_kg" in again.vehicles["grandchild"].inherited
    assert result.vehicles["ref-1200"].parameters["mass_kg"] == 1200


@pytest.mark.parametrize(
    ("alias", "fuel"), [("petrol", "E5"), ("gasoline", "E10"), ("Gasoline", "E10")]
)
def test_petrol_and_gasoline_are_aliases_of_built_in_fuels(alias, fuel):
    text = scenario_yaml(vehicles=TABLE1_VEHICLE.replace("fuel: E10", f"fuel: {alias}"))
    spec = roadload.parse_scenario(text).vehicles[0].fuel
    builtin = BUILTIN_FUELS[fuel]
    assert (spec.name, spec.density_kg_m3, spec.gcv_mj_kg, spec.co2_kg_per_l) == (
        fuel,
        builtin.density_kg_m3,
        builtin.gcv_mj_kg,
        builtin.co2_kg_per_l,
    )
    assert spec.source.startswith(f"'{alias.lower()}' read as {fuel}")
    assert spec.source.endswith(builtin.source)


def test_a_fuel_by_its_own_name_keeps_its_source():
    spec = roadload.parse_scenario(scenario_yaml()).vehicles[0].fuel
    assert spec.source == BUILTIN_FUELS["E10"].source


def test_a_sweep_over_mass_lb_equals_the_sweep_over_mass_kg():
    lbs = [3000.0, 3500.0, 4000.0]
    kgs = ", ".join(repr(x * LB) for x in lbs)
    text = scenario_yaml(
        "[ftp75]",
        extra="\nstudies:\n"
        "  - {id: lb, kind: sweep, field: mass_lb, values: [3000, 3500, 4000]}\n"
        f"  - {{id: kg, kind: sweep, field: mass_kg, values: [{kgs}]}}\n",
    )
    result = run(text)
    assert not result.failed_studies
    by_lb, by_kg = result.studies
    assert (by_lb.field, by_lb.column, by_lb.values) == ("mass_lb", "mass_lb", tuple(lbs))
    assert list(by_lb.table["mass_lb"]) == lbs  # the table shows the values as given
    pd.testing.assert_frame_equal(
        by_lb.table.drop(columns="mass_lb"), by_kg.table.drop(columns="mass_kg"), check_exact=True
    )


def test_a_sweep_over_f0_lbf_equals_a_vehicle_given_in_lbf():
    road_load = "road_load: {f0_lbf: 30, f1_lbf_per_mph: 0.2, f2_lbf_per_mph2: 0.02}"
    vehicle = TABLE1_VEHICLE.replace("    drag_coefficient: 0.30\n", "").replace(
        "frontal_area_m2: 2.0", road_load
    )
    sweep = "\nstudies:\n  - {id: s, kind: sweep, field: f0_lbf, values: [30]}\n"
    result = run(scenario_yaml("[hwfet]", vehicles=vehicle, extra=sweep))
    assert not result.failed_studies
    row = result.studies[0].table.iloc[0]
    assert row["f0_lbf"] == 30
    assert row["fuel_l"] == result.summary["fuel_l"].iloc[0]


def test_the_pdf_combined_table(tmp_path):
    from roadload.exporters.pdf.combined import combined_table

    result = run(scenario_yaml("[ftp75, hwfet]", extra="\ncombined: {ftp75: 0.55, hwfet: 0.45}\n"))
    (table,) = combined_table(result)
    assert [r.cells[1] for r in table.rows] == ["conventional", "mild hybrid"]
    assert "1 / (0.003259 + 1.1805 / city)" in table.caption
    assert "0.55 \u00d7 ftp75 + 0.45 \u00d7 hwfet" in table.caption
    assert combined_table(run(scenario_yaml())) == ()
    assert math.isfinite(float(table.rows[0].cells[2]))


# -- the workbook's Summary sheet ------------------------------------------------------


def _combined_cells(path, data_only=False):
    """{(vehicle, column id): formula (or value)} of the Summary sheet's combined tables."""
    import openpyxl

    ws = openpyxl.load_workbook(path, data_only=data_only)["Summary"]
    out, ids = {}, None
    for row in ws.iter_rows(values_only=True):
        if row and row[0] == "vehicle":
            ids = row
        elif (
            ids is not None
            and row[0] not in (None, "vehicle")
            and ids[1]
            and ("mpg_us" in ids[1] or "combined" in ids[1])
        ):
            out |= {(row[0], i): v for i, v in zip(ids[1:], row[1:], strict=False) if i}
        else:
            ids = None if row[0] is None else ids
    return out


def _us_workbook(tmp_path):
    from roadload.exporters.workbook import write_workbook

    text = scenario_yaml("[ftp75, hwfet]", extra="\ncombined: {ftp75: 0.55, hwfet: 0.45}\n")
    result = run_file(tmp_path / "s.yaml", text)
    (path,) = [p for p in write_workbook(result, tmp_path / "out", report_context(result))
               if p.suffix == ".xlsx"]  # fmt: skip
    return result, path


def test_the_workbook_gives_the_combined_figures_as_formulas(tmp_path):
    result, path = _us_workbook(tmp_path)
    cells = _combined_cells(path)
    assert cells[("ref-1200", "label_city_mpg_us")].startswith("=1/(0.003259+1.1805/B")
    assert cells[("ref-1200", "combined_fuel_l_100km")].startswith("=0.55*")
    assert {k for _, k in cells} == set(result.combined.columns) - {"vehicle"}


def test_libreoffice_recalculates_the_combined_figures_to_the_engine(tmp_path):
    from lo_recalc import recalculate, require_soffice

    require_soffice()
    result, path = _us_workbook(tmp_path)
    copy = recalculate([path], tmp_path / "recalculated")[path]
    values = _combined_cells(copy, data_only=True)
    engine = result.combined.set_index("vehicle")
    assert len(values) == engine.size
    for (vehicle, name), value in values.items():
        assert value == pytest.approx(engine.loc[vehicle, name], rel=1e-9), name
