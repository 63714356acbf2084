"""Studies: sweeps equal single runs, the Section 6 solve, model comparisons, reference series."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

import roadload
from conftest import SCENARIOS, scenario_yaml
from roadload.cli import main
from roadload.cycles import load_builtin
from roadload.engine import interval_table
from roadload.errors import InputFileError
from roadload.studies import read_reference_series, with_field
from roadload.study_results import SkippedVehicle
from roadload.summary import totals


def errors(result) -> list[str]:
    """The failed studies as the CLI prints them (file, study, field, message)."""
    return [str(f) for f in result.failed_studies]


def run_text(text: str, path="s.yaml"):
    return roadload.run_scenario(roadload.parse_scenario(text, path))


def study(result, study_id):
    (s,) = [s for s in result.studies if s.id == study_id]
    return s


def single_run(scenario, vehicle, cycle, field, value):
    v, c = with_field(vehicle, scenario.constants, field, value)
    return totals(interval_table(load_builtin(cycle), v, c))


@pytest.mark.parametrize(
    ("field", "values"),
    [
        ("mass_kg", [900, 1200.5, 1650, 2400]),
        ("drag_coefficient", [0.22, 0.3, 0.41]),
        ("rotating_masses.reference_speed_kmh", [5.5, 10, 20, 30]),
        ("engine_efficiency", [0.2, 0.35]),
        ("recovery_efficiency", [0.3, 0.9]),
        ("fuel.gcv_mj_kg", [42.0, 46.4]),
        ("constants.air_density_kg_m3", [1.0, 1.3]),
        ("constants.g_m_s2", [9.78, 9.83]),
    ],
)
def test_a_vectorised_sweep_equals_single_runs(field, values):
    text = scenario_yaml(cycles="[wltc, us06]") + (
        f"\nstudies:\n  - {{id: s, kind: sweep, field: {field}, values: {values}}}\n"
    )
    result = run_text(text)
    assert errors(result) == []
    table = study(result, "s").table
    column = field.rsplit(".", 1)[-1]
    assert list(table.columns[:1]) == [column]
    assert len(table) == 2 * len(values)
    scenario = result.scenario
    for _, row in table.iterrows():
        expected = single_run(scenario, scenario.vehicles[0], row["cycle"], field, row[column])
        for name, value in expected.items():
            # the sweep sums (chunk, samples) arrays, a single run sums a column; the
            # same terms in another order differ by a few ulps
            assert row[name] == pytest.approx(value, rel=1e-12, abs=1e-12), name


def test_sweep_range_is_inclusive_and_named_after_the_field():
    text = scenario_yaml() + (
        "\nstudies:\n  - {id: m, kind: sweep, field: mass_kg,"
        " values: {from: 1200, to: 1800, step: 50}}\n"
    )
    table = study(run_text(text), "m").table
    assert table["mass_kg"].tolist() == list(range(1200, 1801, 50))
    assert list(table.columns[:3]) == ["mass_kg", "vehicle", "cycle"]


def test_reference_speed_sweep_carries_table2():
    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_reference_speed.yaml"))
    table = study(result, "reference-speed").table
    # Table 2 prints these values truncated to its digits (see test_equations)
    gamma = np.floor(table["gamma_at_reference_speed"] * 1000) / 1000
    assert gamma.tolist() == [14.102, 2.008, 1.317, 1.182]
    ratio = table["overall_ratio"].to_numpy()
    assert np.floor(ratio[1:] * 1000) / 1000 == pytest.approx([19.677, 10.536, 7.537], abs=1e-12)
    assert np.floor(ratio[0] * 100) / 100 == 72.28
    # V_ref = 20 km/h is the backbone's default: the same figure as the main run
    main_row = result.summary.iloc[0]
    assert table.loc[2, "fuel_l_100km"] == pytest.approx(main_row["fuel_l_100km"], rel=1e-12)


def test_paper_mass_study_solution():
    """Section 6: the hybrid mass whose hybrid L/100 km equals the 1200 kg car's conventional.

    The method gives 1578.6 kg; the paper reports 1650 kg from a 50 kg iteration, a
    difference of -71.4 kg (4.3 % by Eq. 18 with the paper's value as reference).
    The backbone's conventions are fixed by the paper's WLTC figures (6.18 / 5.25
    L/100 km, reproduced to 0.4 % and 0.5 %), so this is not tuned towards 1650 kg.
    """
    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_mass_study.yaml"))
    assert errors(result) == []
    data = study(result, "hybrid-mass")
    assert data.solution == pytest.approx(1578.63, abs=0.01)
    assert data.published_value == 1650
    assert data.difference == pytest.approx(1578.63 - 1650, abs=0.01)
    # the solution is exact to 0.1 kg: the residual changes sign within +-0.05 kg
    scenario = result.scenario
    target = data.target.value
    below, above = (
        single_run(scenario, scenario.vehicles[0], "wltc_class3b", "mass_kg", data.solution + d)[
            "hybrid_fuel_l_100km"
        ]
        for d in (-0.05, 0.05)
    )
    assert below < target < above
    assert data.figures_at_solution["hybrid_fuel_l_100km"] == pytest.approx(target, rel=1e-9)
    assert target == pytest.approx(result.summary.iloc[0]["fuel_l_100km"], rel=1e-15)
    sweep = study(result, "hybrid-mass").table
    assert sweep["is_solution"].sum() == 1 and len(sweep) == 14  # 13 steps of 50 kg + solution


def test_solve_against_a_number_and_with_no_crossing():
    text = scenario_yaml() + (
        "\nstudies:\n"
        "  - {id: ok, kind: solve, vehicle: ref-1200, field: drag_coefficient, cycle: wltc_class3b,"
        " figure: fuel_l_100km, target: 6.0, bounds: [0.1, 0.5]}\n"
        "  - {id: none, kind: solve, vehicle: ref-1200, field: mass_kg, cycle: wltc_class3b,"
        " figure: fuel_l_100km, target: 20.0, bounds: [1000, 1300]}\n"
    )
    result = run_text(text)
    ok = study(result, "ok")
    v, c = with_field(
        result.scenario.vehicles[0], result.scenario.constants, "drag_coefficient", ok.solution
    )
    assert totals(interval_table(load_builtin("wltc"), v, c))["fuel_l_100km"] == pytest.approx(
        6.0, rel=1e-9
    )
    (message,) = errors(result)
    scenario = result.scenario
    at = [
        single_run(scenario, scenario.vehicles[0], "wltc", "mass_kg", m)["fuel_l_100km"]
        for m in (1000, 1300)
    ]
    assert message == (
        "s.yaml: studies[1] (none): field 'mass_kg': no crossing in [1000, 1300] kg: "
        f"fuel_l_100km is {at[0]:.6g} at 1000 kg and {at[1]:.6g} at 1300 kg, the target is 20 "
        "(both below it); widen the bounds"
    )
    assert f"{at[0]:.6g} {at[1]:.6g}" == "5.53937 6.53638"  # the message's numbers, by hand


def test_models_study_rows_equal_the_models_run_as_vehicles():
    result = roadload.run_scenario(
        roadload.load_scenario(SCENARIOS / "paper_rolling_resistance.yaml")
    )
    table = study(result, "rolling-models").table
    assert table["rolling_resistance_model"].tolist() == [
        "speed_linear",
        "static_kinetic",
        "constant",
    ]
    summary = result.summary.set_index("vehicle")
    for model, vehicle in (("speed_linear", "ref-1200-eq3"), ("static_kinetic", "ref-1200-eq4")):
        row = table.set_index("rolling_resistance_model").loc[model]
        assert row["fuel_l_100km"] == summary.loc[vehicle, "fuel_l_100km"]
    assert table.loc[1, "rolling_resistance"] == "Eq. (4): mu_s = 0.012, mu_k = 8.8e-05"
    # the forces over time behind Figures 15-16: the Eq. (4) car's own table
    series = study(result, "rolling-models").series
    eq4 = series[series["rolling_resistance"] == table.loc[1, "rolling_resistance"]]
    np.testing.assert_array_equal(
        eq4["force_rolling_n"].to_numpy(),
        result.table("ref-1200-eq4", "wltc_class3b")["force_rolling_n"].to_numpy(),
    )
    # Figure 16: Eq. (4) gives less rolling resistance than Eq. (3) on WLTC
    assert table.loc[1, "work_rolling_mj"] < table.loc[0, "work_rolling_mj"]


@pytest.mark.parametrize(
    ("field", "message"),
    [
        (
            "mass_kgs",
            "studies[0] (s): field: unknown field 'mass_kgs': did you mean 'mass_kg'? fields a "
            "study can vary: ",
        ),
        (
            "rolling_resistance.f_r",
            "studies[0] (s): field 'rolling_resistance.f_r': vehicle 'ref-1200' cannot vary it: "
            "its rolling_resistance model is 'speed_linear', which has no f_r; "
            "fields it can vary: ",
        ),
    ],
)
def test_study_errors_name_file_study_and_field(field, message):
    text = (
        scenario_yaml() + f"\nstudies:\n  - {{id: s, kind: sweep, field: {field}, values: [1]}}\n"
    )
    result = run_text(text)
    (error,) = errors(result)
    assert error.startswith("s.yaml: " + message)
    assert len(result.summary) == 1  # the rest of the scenario ran


def test_invalid_study_specs_are_reported_one_by_one():
    text = scenario_yaml() + (
        "\nstudies:\n"
        "  - {id: empty, kind: sweep, field: mass_kg, values: {from: 1800, to: 1200, step: 50}}\n"
        "  - {id: neg, kind: sweep, field: mass_kg, values: [1000, -5]}\n"
        "  - {id: odd, kind: wobble}\n"
        "  - {id: good, kind: sweep, field: mass_kg, values: [1000]}\n"
    )
    result = run_text(text)
    # specs are checked when the file is read, values when the study runs; the failures
    # are listed in the file's order either way
    assert errors(result) == [
        "s.yaml: studies[0] (empty): values: empty range: 'to' (1200) is below 'from' (1800)",
        "s.yaml: studies[1] (neg): field 'mass_kg': value -5 is not allowed: input should be "
        "greater than or equal to 1 (got -5.0)",
        "s.yaml: studies[2] (odd): kind: unknown study kind 'wobble'; allowed: sweep, models, "
        "solve, compare",
    ]
    assert [(f.index, f.id, f.kind) for f in result.failed_studies] == [
        (0, "empty", "sweep"),
        (1, "neg", "sweep"),
        (2, "odd", "wobble"),
    ]
    assert [s.id for s in result.studies] == ["good"]


# -- reference time series --------------------------------------------------


@pytest.fixture
def engine_table():
    s = roadload.parse_scenario(scenario_yaml())
    return interval_table(load_builtin("wltc"), s.vehicles[0], s.constants)


def compare_scenario(write, ref: pd.DataFrame, extra: str = ""):
    write("ref.csv", ref.to_csv(index=False))
    return write(
        "s.yaml",
        scenario_yaml()
        + "\nstudies:\n  - {id: cmp, kind: compare, vehicle: ref-1200, cycle: wltc, "
        + f"file: ref.csv{extra}}}\n",
    )


def test_comparison_with_a_known_perturbation(write, engine_table):
    t = engine_table["time_s"].to_numpy()
    offset = np.full(t.size, 5.0)
    offset[100] += 50.0  # one spike at t = 100 s
    ref = pd.DataFrame(
        {
            "time_s": t,
            "force_wheel_n": engine_table["force_wheel_n"] + offset,
            "fuel_l": engine_table["fuel_cum_l"] * 1.02,  # 2 % more fuel, cumulative
        }
    )
    result = roadload.run_scenario(
        roadload.load_scenario(compare_scenario(write, ref, ", smoothing_samples: 10"))
    )
    assert errors(result) == []
    stats = study(result, "cmp").statistics
    fw = stats["force_wheel_n"]
    assert fw.mean_difference == pytest.approx(-(5.0 + 50.0 / t.size), rel=1e-12)
    assert fw.rms_difference == pytest.approx(
        np.sqrt((5.0**2 * (t.size - 1) + 55.0**2) / t.size), rel=1e-12
    )
    assert fw.max_abs_difference == pytest.approx(55.0, rel=1e-12)
    assert fw.max_abs_difference_time_s == 100.0
    fuel = stats["fuel_l"]
    assert fuel.total == "final value"
    # Eq. (18): (Q_ref - Q) / Q_ref = (1.02 - 1) / 1.02
    assert fuel.diff_pct == pytest.approx(0.02 / 1.02 * 100, rel=1e-12)
    table = study(result, "cmp").table
    assert {"force_wheel_n_engine_smoothed", "force_wheel_n_reference_smoothed"} <= set(
        table.columns
    )
    assert table["force_wheel_n_engine_smoothed"].iloc[20] == pytest.approx(
        engine_table["force_wheel_n"].iloc[11:21].mean(), rel=1e-12
    )


def test_reference_is_interpolated_on_the_cycle_time(write, engine_table):
    # a reference at 0.5 s steps, linear in time: interpolation is exact at the cycle's times
    t = np.arange(0, 1800.5, 0.5)
    ref = pd.DataFrame(
        {"time_s": t, "speed_kmh": np.interp(t, engine_table["time_s"], engine_table["speed_kmh"])}
    )
    result = roadload.run_scenario(roadload.load_scenario(compare_scenario(write, ref)))
    speed = study(result, "cmp").statistics["speed_kmh"]
    assert speed.max_abs_difference == pytest.approx(0, abs=1e-12)


def test_eq21_rolling_resistance_from_transmission_torque(write, engine_table):
    r = 0.30
    ref = pd.DataFrame(
        {
            "time_s": engine_table["time_s"],
            "force_wheel_n": engine_table["force_wheel_n"],
            # Eq. (21): R_r = TransTrq / r_r - FwX, so TransTrq = (R_r + FwX) r_r
            "transmission_torque_nm": (
                engine_table["force_rolling_n"] + engine_table["force_wheel_n"]
            )
            * r,
        }
    )
    result = roadload.run_scenario(
        roadload.load_scenario(compare_scenario(write, ref, ", wheel_radius_m: 0.30"))
    )
    stats = study(result, "cmp").statistics["force_rolling_n"]
    assert stats.max_abs_difference == pytest.approx(0, abs=1e-9)


def test_reference_not_covering_the_cycle(write, engine_table):
    ref = pd.DataFrame({"time_s": [0.0, 1000.0], "force_wheel_n": [0.0, 0.0]})
    path = compare_scenario(write, ref)
    result = roadload.run_scenario(roadload.load_scenario(path))
    assert errors(result) == [
        f"{path}: studies[0] (cmp): file: {path.parent / 'ref.csv'} covers 0-1000 s, the cycle "
        "wltc_class3b runs 0-1800 s"
    ]


def test_report_writes_studies_and_exits_3_on_a_study_error(tmp_path, write):
    text = scenario_yaml() + (
        "\nstudies:\n"
        "  - {id: m, kind: sweep, field: mass_kg, values: [1000, 1100]}\n"
        "  - {id: bad, kind: sweep, field: wings_m2, values: [1]}\n"
    )
    path = write("s.yaml", text)
    out = tmp_path / "out"
    result = CliRunner().invoke(main, [str(path), "-o", str(out), "-f", "csv"])
    assert result.exit_code == 3  # written, but a study failed
    assert f"error: {path}: studies[1] (bad): field: unknown field 'wings_m2'" in result.stderr
    folder = out / "test" / "studies"
    assert pd.read_csv(folder / "m.csv")["mass_kg"].tolist() == [1000, 1100]
    assert json.loads((folder / "m.json").read_text())["field"] == "mass_kg"
    assert (out / "test" / "summary.csv").is_file()


# -- robustness -------------------------------------------------------------


def test_study_files_keep_dotted_ids_and_json_has_the_rows(tmp_path, write):
    text = scenario_yaml() + (
        "\nstudies:\n"
        "  - {id: mass.v1, kind: sweep, field: mass_kg, values: [1000, 1100]}\n"
        "  - {id: mass.v2, kind: sweep, field: mass_kg, values: [1300]}\n"
    )
    out = tmp_path / "out"
    result = CliRunner().invoke(main, [str(write("s.yaml", text)), "-o", str(out), "-f", "csv"])
    assert result.exit_code == 0, result.stderr
    folder = out / "test" / "studies"
    assert sorted(p.name for p in folder.iterdir()) == [
        "mass.v1.csv",
        "mass.v1.json",
        "mass.v2.csv",
        "mass.v2.json",
    ]
    doc = json.loads((folder / "mass.v1.json").read_text())
    assert [r["mass_kg"] for r in doc["rows"]] == [1000, 1100]
    csv_rows = pd.read_csv(folder / "mass.v1.csv")
    assert doc["rows"][1]["fuel_l_100km"] == pytest.approx(csv_rows["fuel_l_100km"][1], rel=1e-15)


def test_a_bug_in_one_study_does_not_stop_the_others(monkeypatch):
    from roadload import studies as studies_mod

    def broken(scenario, index, study):
        raise ZeroDivisionError("boom")

    monkeypatch.setitem(studies_mod.RUNNERS, "models", broken)
    text = scenario_yaml() + (
        "\nstudies:\n"
        "  - {id: m, kind: models}\n"
        "  - {id: s, kind: sweep, field: mass_kg, values: [1000]}\n"
    )
    result = run_text(text)
    assert errors(result) == ["s.yaml: studies[0] (m): internal error ZeroDivisionError: boom"]
    assert [s.id for s in result.studies] == ["s"]


def test_solve_step_too_small_is_refused():
    text = scenario_yaml() + (
        "\nstudies:\n  - {id: s, kind: solve, vehicle: ref-1200, field: mass_kg, cycle: wltc,"
        " figure: fuel_l_100km, target: 6.5, bounds: [1000, 2000], step: 1.0e-6}\n"
    )
    (error,) = errors(run_text(text))
    assert error == (
        "s.yaml: studies[0] (s): step: 1e-06 gives more than 1,000,000 values over the bounds; "
        "use a larger step"
    )


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (
            b"time_s,force_wheel_n,force_wheel_n\n0,1,1\n",
            "row 1: column 'force_wheel_n' appears more than once",
        ),
        (b"time_s,force_wheel_n\n0,\xff\n", "not UTF-8 text (invalid start byte)"),
        (
            b"time_s,force_wheels_n\n0,1\n",
            "row 1: unknown column 'force_wheels_n': did you mean 'force_wheel_n'?",
        ),
    ],
)
def test_bad_reference_files(tmp_path, content, message):
    (tmp_path / "ref.csv").write_bytes(content)
    path = tmp_path / "s.yaml"
    path.write_text(
        scenario_yaml()
        + "\nstudies:\n  - {id: c, kind: compare, vehicle: ref-1200, cycle: wltc, file: ref.csv}\n"
    )
    (error,) = errors(roadload.run_scenario(roadload.load_scenario(path)))
    assert error.startswith(f"{path}: studies[0] (c): file: {tmp_path / 'ref.csv'}: {message}")


def test_reference_file_with_blank_lines(write, engine_table):
    rows = "\n".join(
        f"{t:g},{f!r}"
        for t, f in zip(engine_table["time_s"], engine_table["force_wheel_n"], strict=True)
    )
    write("ref.csv", "time_s,force_wheel_n\n" + rows + "\n\n\n")
    path = write(
        "s.yaml",
        scenario_yaml()
        + "\nstudies:\n  - {id: c, kind: compare, vehicle: ref-1200, cycle: wltc, file: ref.csv}\n",
    )
    result = roadload.run_scenario(roadload.load_scenario(path))
    assert errors(result) == []
    assert study(result, "c").statistics["force_wheel_n"].max_abs_difference == 0


HILL_CYCLE = """time_s,speed_kmh,grade_pct
0,0,0
1,5,1
3,20,2
4,24,6
7,40,-3
8,40,-3
10.5,28,0
12,0,2
"""


@pytest.mark.parametrize(
    ("vehicle_extra", "field", "values"),
    [
        ("", "mass_kg", [800, 1900]),
        ("rolling_resistance: {model: static_kinetic}", "rolling_resistance.mu_k", [0.0, 2e-4]),
        (
            "rolling_resistance: {model: constant, f_r: 0.01}",
            "rolling_resistance.f_r",
            [0.008, 0.02],
        ),
        (
            "rotating_masses: {model: gear_ratio, overall_ratio: 12}",
            "rotating_masses.overall_ratio",
            [8, 14],
        ),
        ("rotating_masses: {model: constant, gamma: 1.1}", "rotating_masses.gamma", [1.0, 1.3]),
        (
            "road_load: {f0_n: 120, f1_n_per_kmh: 0.6, f2_n_per_kmh2: 0.03}",
            "road_load.f2_n_per_kmh2",
            [0.02, 0.05],
        ),
        ("road_load: {f0_n: 120, f1_n_per_kmh: 0.6, f2_n_per_kmh2: 0.03}", "mass_kg", [900, 1600]),
    ],
)
def test_sweeps_equal_single_runs_with_grade_uneven_steps_and_every_model(
    write, vehicle_extra, field, values
):
    write("hill.csv", HILL_CYCLE)
    text = scenario_yaml(cycles="[hill.csv]")
    if vehicle_extra.startswith("road_load"):
        text = text.replace("    drag_coefficient: 0.30\n    frontal_area_m2: 2.0\n", "")
    text = text.replace("fuel: E10", f"fuel: E10\n    {vehicle_extra}") + (
        f"\nstudies:\n  - {{id: s, kind: sweep, field: {field}, values: {values}}}\n"
    )
    result = roadload.run_scenario(roadload.load_scenario(write("s.yaml", text)))
    assert errors(result) == []
    table = study(result, "s").table
    column = field.rsplit(".", 1)[-1]
    scenario = result.scenario
    for _, row in table.iterrows():
        v, c = with_field(scenario.vehicles[0], scenario.constants, field, row[column])
        expected = totals(interval_table(scenario.cycles[0], v, c))
        for name, value in expected.items():
            assert row[name] == pytest.approx(value, rel=1e-12, abs=1e-12), name


def test_solve_of_a_figure_undefined_at_the_bounds_says_so():
    # a cycle that stands still has no distance: L/100 km is not defined (NaN), and a
    # bracketing solver given NaN failed with an internal error
    text = scenario_yaml(cycles="[{name: idle, breakpoints: [[0, 0], [10, 0]]}]") + (
        "\nstudies:\n  - {id: s, kind: solve, vehicle: ref-1200, field: mass_kg, cycle: idle,"
        " figure: fuel_l_100km, target: 6.0, bounds: [1000, 2000]}\n"
    )
    result = run_text(text)
    assert errors(result) == [
        "s.yaml: studies[0] (s): figure: fuel_l_100km is nan at 1000 kg and nan at 2000 kg, "
        "the target 6: a solve needs the figure and the target defined at both bounds "
        "(per 100 km needs a distance, a saving needs fuel)"
    ]
    assert not result.failed_studies[0].internal


def test_solve_published_value_is_checked_like_the_field():
    text = scenario_yaml() + (
        "\nstudies:\n  - {id: s, kind: solve, vehicle: ref-1200, field: mass_kg, cycle: wltc,"
        " figure: fuel_l_100km, target: 6.0, bounds: [1000, 1300], published_value: 1.0e-300}\n"
    )
    assert errors(run_text(text)) == [
        "s.yaml: studies[0] (s): published_value: 1e-300 is not a value of mass_kg: input "
        "should be greater than or equal to 1 (got 1e-300)"
    ]


TWO_MODELS = (
    "\n  - {id: eq4, inherits: ref-1200, rolling_resistance: {model: static_kinetic}}"
    "\n  - {id: rl, inherits: ref-1200, road_load: {f0_n: 120, f1_n_per_kmh: 0.6,"
    " f2_n_per_kmh2: 0.03}}"
)


def test_a_sweep_skips_the_vehicles_without_the_field_and_says_so():
    text = scenario_yaml(extra=TWO_MODELS) + (
        "\nstudies:\n  - {id: s, kind: sweep, field: mu_s, values: [0.01, 0.014]}\n"
    )
    result = run_text(text)
    assert errors(result) == []
    s = study(result, "s")
    assert s.vehicles == ("eq4",)
    assert s.skipped == (
        SkippedVehicle(
            "ref-1200", "its rolling_resistance model is 'speed_linear', which has no mu_s"
        ),
        SkippedVehicle("rl", "it gives road_load coefficients instead"),
    )
    assert set(s.table["vehicle"]) == {"eq4"} and len(s.table) == 2
    json.dumps(s.to_json())  # studies/<id>.json carries it


def test_a_sweep_of_drag_skips_the_road_load_vehicle():
    text = scenario_yaml(extra=TWO_MODELS) + (
        "\nstudies:\n  - {id: s, kind: sweep, field: drag_coefficient, values: [0.3]}\n"
    )
    s = study(run_text(text), "s")
    assert s.vehicles == ("ref-1200", "eq4")
    assert s.skipped == (SkippedVehicle("rl", "it gives road_load coefficients instead"),)


def test_a_sweep_no_vehicle_can_take_fails_and_a_named_vehicle_must_have_the_field():
    text = scenario_yaml(extra=TWO_MODELS) + (
        "\nstudies:\n"
        "  - {id: none, kind: sweep, field: gamma, values: [1.1]}\n"
        "  - {id: named, kind: sweep, field: mu_s, values: [0.01], vehicles: [eq4, rl]}\n"
    )
    result = run_text(text)
    assert [e.split("; fields it can vary")[0] for e in errors(result)] == [
        "s.yaml: studies[0] (none): field 'gamma': vehicle 'ref-1200' cannot vary it: its "
        "rotating_masses model is 'speed_based', which has no gamma",
        "s.yaml: studies[1] (named): field 'mu_s': vehicle 'rl' cannot vary it: it gives "
        "road_load coefficients instead",
    ]
    assert study(run_text(text.replace("eq4, rl", "eq4")), "named").skipped == ()


def test_reference_speeds_beyond_eq23_leave_the_overall_ratio_empty():
    # gamma = 1.04 (the least Eq. 7 gives) at V_ref = 5.22 / (1.02 - 1/1.04) = 89.2 km/h
    text = scenario_yaml() + (
        "\nstudies:\n  - {id: s, kind: sweep, field: reference_speed_kmh, values: [80, 100, 250]}\n"
    )
    with np.errstate(invalid="raise"):  # no square root of a negative number on the way
        table = study(run_text(text), "s").table
    assert np.isfinite(table["overall_ratio"][0]) and table["overall_ratio"][1:].isna().all()
    assert (table["gamma_at_reference_speed"] >= 1).all()


def test_a_value_just_beyond_a_bound_is_shown_whole():
    # 9.999999999999998 printed as "10" beside "greater than or equal to 10" would read wrong
    text = scenario_yaml().replace("fuel: E10", "fuel: {density_kg_m3: 754, gcv_mj_kg: 46.4}") + (
        "\nstudies:\n  - {id: s, kind: sweep, field: fuel.density_kg_m3,"
        " values: [9.999999999999998, 754]}\n"
    )
    assert errors(run_text(text)) == [
        "s.yaml: studies[0] (s): field 'fuel.density_kg_m3': value 9.999999999999998 is not "
        "allowed: input should be greater than or equal to 10 (got 9.999999999999998)"
    ]


def test_a_compare_study_wheel_radius_has_a_range():
    text = scenario_yaml() + (
        "\nstudies:\n  - {id: c, kind: compare, vehicle: ref-1200, cycle: wltc, file: ref.csv,"
        " wheel_radius_m: 1.0e-300}\n"
    )
    assert errors(run_text(text)) == [
        "s.yaml: studies[0] (c): wheel_radius_m: input should be greater than or equal to 0.05 "
        "(got 1e-300)"
    ]


def test_a_reference_series_error_quotes_only_an_excerpt(tmp_path):
    # a scenario from someone else must not make roadload print a whole line of a file
    path = tmp_path / "ref.csv"
    path.write_text("time_s," + "s" * 500 + "\n0,1\n1,2\n")
    with pytest.raises(InputFileError) as err:
        read_reference_series(path)
    assert str(err.value) == (
        f"{path}: row 1: unknown column '{'s' * 37}...': allowed: time_s, force_wheel_n, "
        "force_rolling_n, force_aero_n, force_inertia_n, speed_kmh, fuel_l, "
        "transmission_torque_nm"
    )
