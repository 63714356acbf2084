"""The figures peers quote and the idle and auxiliary loads (issue 12, sections 1 and 2).

Each figure is checked against a computation of its own (worked numbers, or the
per-interval table's columns summed by hand), on constructed cycles whose
standstill time, speed and distance are known; and with none of the new inputs
given, the paper's figures are those roadload gave before them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import roadload
from _formula_check import column_mismatches, summary_mismatches, unused_parameters
from conftest import TABLE1_MAPPING
from roadload.cycles import load_builtin
from roadload.engine import interval_table, sweep_sums
from roadload.fuels import BUILTIN_FUELS
from roadload.summary import figures_from_sums, totals
from roadload.units import (
    MPG_UK_L_100KM,
    MPG_US_L_100KM,
    mpg_uk_from_l_100km,
    mpg_us_from_l_100km,
)

GOLDEN = Path(__file__).parent / "golden" / "studies" / "paper_mass_study__hybrid-mass.json"


def _trace() -> pd.DataFrame:
    """100 s at standstill, 20 s at 1 m/s2 to 72 km/h, 60 s at 72 km/h, 20 s braking to 0,
    then 30 s at standstill: 130 s standing still in all, 1 s samples."""
    v = np.concatenate(
        [
            np.zeros(100),
            np.arange(0.0, 20.0, 1.0),  # m/s, 0..19 over 100..119 s
            np.full(61, 20.0),  # 120..180 s
            np.arange(19.0, -1.0, -1.0),  # 181..200 s, the last 0
            np.zeros(30),  # 201..230 s
        ]
    )
    t = np.arange(v.size, dtype=float)
    return pd.DataFrame({"time_s": t, "speed_kmh": v * 3.6})


def _run(**extra):
    trip = roadload.cycle_from_frame(_trace(), "trip")
    vehicle = {**TABLE1_MAPPING, **extra}
    scenario = roadload.parse_scenario(
        {"scenario": "peer", "cycles": [trip], "vehicles": [vehicle]}
    )
    result = roadload.run_scenario(scenario)
    return result, result.summary.iloc[0], result.table("ref-1200", "trip")


def test_the_conversions_give_the_worked_numbers():
    # 100 km / 1.609344 km per mile = 62.1371 miles; 5 L = 1.32086 US gal = 1.09985 UK gal
    assert MPG_US_L_100KM == pytest.approx(235.214583, abs=1e-6)
    assert MPG_UK_L_100KM == pytest.approx(282.480936, abs=1e-6)
    assert float(mpg_us_from_l_100km(5.0)) == pytest.approx(47.04, abs=0.005)
    assert float(mpg_uk_from_l_100km(5.0)) == pytest.approx(56.50, abs=0.005)
    assert np.isnan(mpg_us_from_l_100km(0.0))
    # each built-in fuel states its factor's source beside it
    for fuel in BUILTIN_FUELS.values():
        assert 2.0 < fuel.co2_kg_per_l < 3.0 and "EPA" in fuel.co2_source
    assert BUILTIN_FUELS["diesel"].co2_kg_per_l == pytest.approx(10.180 / 3.785411784, abs=5e-4)


def test_co2_mpg_and_energy_per_distance_on_the_paper_car():
    result = roadload.run_scenario(roadload.load_scenario("scenarios/paper_table1.yaml"))
    s = result.summary.set_index("cycle").loc["wltc_class3b"]
    # CO2 [g/km] = L/100 km x kg/L x 10 (E10: 2.264 kg/L)
    assert s["co2_g_km"] == pytest.approx(s["fuel_l_100km"] * 2.264 * 10, rel=1e-12)
    assert s["hybrid_co2_g_km"] == pytest.approx(s["hybrid_fuel_l_100km"] * 22.64, rel=1e-12)
    assert s["fuel_economy_mpg_us"] == pytest.approx(235.2145833 / s["fuel_l_100km"], rel=1e-9)
    assert s["hybrid_fuel_economy_mpg_uk"] == pytest.approx(
        282.4809363 / s["hybrid_fuel_l_100km"], rel=1e-9
    )
    # 6.203 L/100 km x 0.754 kg/L x 46.4 MJ/kg / 3.6 MJ/kWh = 60.28 kWh/100 km
    assert s["fuel_energy_kwh_100km"] == pytest.approx(
        s["fuel_l_100km"] * 0.754 * 46.4 / 3.6, rel=1e-12
    )
    assert s["wheel_energy_kwh_100km"] == pytest.approx(
        s["traction_work_mj"] / 3.6 / s["distance_km"] * 100, rel=1e-12
    )
    # the efficiencies link the two: wheel = fuel x eta_ICE x eta_DL
    assert s["wheel_energy_kwh_100km"] == pytest.approx(
        s["fuel_energy_kwh_100km"] * 0.24 * 0.92, rel=1e-12
    )


def test_kwh_per_100km_on_a_constructed_cycle():
    _, s, table = _run()
    # distance by hand: 20 s at 1 m/s2 to 20 m/s (200 m, trapezoid exact for a ramp), 60 s at
    # 20 m/s (1200 m), 20 s braking (200 m): 1.6 km; the ramps' first/last 0.5 s step (from
    # 19 to 20 m/s) is in the ramps
    assert s["distance_km"] == pytest.approx(1.6, abs=1e-12)
    wheel_kwh = table["traction_work_j"].sum() / 3.6e6
    assert s["wheel_energy_kwh_100km"] == pytest.approx(wheel_kwh / 1.6 * 100, rel=1e-12)


def test_wheel_power_per_interval_its_peak_and_95th_percentile():
    result, s, table = _run()
    power = table["wheel_power_kw"].to_numpy()
    assert power[0] == 0.0  # the first row opens the cycle: no interval, no power
    # cruising at 72 km/h: (f_r m g + rho/2 C_D A v^2) v, f_r = 0.01 (1 + 72/160) (Eq. 3)
    cruise = (0.01 * (1 + 72 / 160) * 1200 * 9.81 + 0.5 * 1.225 * 0.30 * 2.0 * 20.0**2) * 20.0
    assert power[150] == pytest.approx(cruise / 1000, rel=1e-12)
    assert np.all(np.diff(power[101:121]) > 0) and power[120] > cruise / 1000  # accelerating
    assert np.all(power[182:201] == 0.0)  # braking delivers nothing
    want = table["traction_work_j"].to_numpy()[1:] / np.diff(table["time_s"].to_numpy()) / 1000
    np.testing.assert_allclose(power[1:], want, rtol=1e-15)
    assert s["max_wheel_power_kw"] == power.max() == power[120]
    assert s["p95_wheel_power_kw"] == np.percentile(power, 95)
    # per phase the same over its rows (one phase here: the whole cycle)
    assert result.phases.iloc[0]["p95_wheel_power_kw"] == s["p95_wheel_power_kw"]


def test_energy_per_tonne_and_per_payload_tonne():
    _, s, table = _run(payload_kg=400)
    work_mj = table["traction_work_j"].sum() / 1e6
    assert s["wheel_energy_mj_tkm"] == pytest.approx(work_mj / 1.2 / 1.6, rel=1e-12)
    assert s["wheel_energy_payload_mj_tkm"] == pytest.approx(work_mj / 0.4 / 1.6, rel=1e-12)
    _, without, _ = _run()
    assert without["wheel_energy_payload_mj_tkm"] == 0.0  # no payload given
    heavy, _, _ = _run(payload_kg=1200)
    assert [w.where for w in heavy.warnings] == ["vehicles[0].payload_kg"]
    assert without["wheel_energy_mj_tkm"] == s["wheel_energy_mj_tkm"]


def test_idle_fuel_over_the_standstill_time_and_stop_start_removes_it():
    _, s, table = _run(idle_fuel_l_h=0.8)
    # 100 s + 30 s with v = 0 at both ends of the interval; the intervals that start or end
    # moving are not standstill
    assert s["idle_fuel_l"] == pytest.approx(0.8 * 130 / 3600, rel=1e-12)
    idle = table["idle_fuel_l"].to_numpy()
    assert idle[1:101].sum() == pytest.approx(0.8 * 100 / 3600, rel=1e-12)  # 0.0222 L
    assert idle[0] == 0.0 and np.all(idle[101:201] == 0.0)
    assert s["traction_fuel_l"] == table["fuel_l"].sum()
    assert s["fuel_l"] == pytest.approx(s["traction_fuel_l"] + s["idle_fuel_l"], rel=1e-15)
    assert s["fuel_l_100km"] == pytest.approx(s["fuel_l"] * 100 / 1.6, rel=1e-15)
    assert s["traction_fuel_l_100km"] == pytest.approx(s["traction_fuel_l"] * 100 / 1.6)
    assert s["hybrid_fuel_l"] == pytest.approx(s["fuel_l"] - s["fuel_saved_l"], rel=1e-15)
    _, stopped, table = _run(idle_fuel_l_h=0.8, stop_start=True)
    assert stopped["idle_fuel_l"] == 0.0 and not table["idle_fuel_l"].any()
    assert stopped["fuel_l"] == stopped["traction_fuel_l"]
    # a share of the standstill time with the engine off (a real system stays on when cold)
    _, half, _ = _run(idle_fuel_l_h=0.8, stop_start=0.5)
    assert half["idle_fuel_l"] == pytest.approx(0.4 * 130 / 3600, rel=1e-12)


def test_the_idle_rate_can_be_swept_and_solved_for():
    """The idle rate that explains a measured consumption: a solve over idle_fuel_l_h."""
    _, s, _ = _run(idle_fuel_l_h=1.2)
    trip = roadload.cycle_from_frame(_trace(), "trip")
    scenario = roadload.parse_scenario(
        {"scenario": "solve", "cycles": [trip], "vehicles": [TABLE1_MAPPING],
         "studies": [{"id": "idle", "kind": "solve", "vehicle": "ref-1200", "cycle": "trip",
                      "field": "idle_fuel_l_h", "figure": "fuel_l_100km",
                      "target": float(s["fuel_l_100km"]), "bounds": [0.0, 5.0]}]}
    )  # fmt: skip
    result = roadload.run_scenario(scenario)
    assert result.failed_studies == []
    assert result.studies[0].solution == pytest.approx(1.2, rel=1e-6)


def test_auxiliary_fuel_over_the_whole_cycle_through_the_engine_efficiency():
    _, s, table = _run(auxiliary_power_kw=2.0)
    # 2 kW x 230 s = 0.46 MJ at the crankshaft; / (754 kg/m3 x 46.4 MJ/kg x 0.24) in m3
    want_l = 2.0 * 230 / 1000 / (754 * 46.4 * 0.24) * 1000
    assert s["auxiliary_fuel_l"] == pytest.approx(want_l, rel=1e-12)
    assert s["auxiliary_fuel_l"] == pytest.approx(0.054785, abs=5e-6)
    assert table["auxiliary_fuel_l"].iloc[0] == 0.0  # the first row has no interval
    total = s["traction_fuel_l"] + s["idle_fuel_l"] + s["auxiliary_fuel_l"]
    assert s["fuel_l"] == pytest.approx(total, rel=1e-15)
    assert table["total_fuel_cum_l"].iloc[-1] == pytest.approx(s["fuel_l"], rel=1e-12)
    # the paper's figures do not move: the traction fuel is Eq. (15) alone
    _, plain, plain_table = _run()
    assert s["traction_fuel_l"] == plain["fuel_l"]
    pd.testing.assert_series_equal(table["fuel_cum_l"], plain_table["fuel_cum_l"])


def test_a_custom_fuel_gives_its_own_co2_factor_or_none():
    fuel = {"density_kg_m3": 832.0, "gcv_mj_kg": 45.6, "co2_kg_per_l": 2.5}
    result, s, table = _run(fuel=fuel)
    assert result.vehicles["ref-1200"].fuel_co2_source == "given in the scenario"
    assert s["co2_g_km"] == pytest.approx(s["fuel_l_100km"] * 2.5 * 10, rel=1e-12)
    assert table["co2_g"].sum() == pytest.approx(s["fuel_l"] * 2500, rel=1e-12)
    _, none, _ = _run(fuel={"density_kg_m3": 832.0, "gcv_mj_kg": 45.6})
    assert none["co2_g_km"] == 0.0  # no factor given
    builtin, _, _ = _run()
    assert "EPA-420-F-11-041" in builtin.vehicles["ref-1200"].fuel_co2_source


def test_with_nothing_set_the_papers_figures_are_as_before():
    """The paper car on WLTC class 3b: the figures roadload wrote before these fields (the
    golden study file's target vehicle), to the bit; the new fields at 0 change nothing."""
    before = json.loads(GOLDEN.read_text(encoding="utf-8"))["target_vehicle_figures"]
    cycle = load_builtin("wltc_class3b")
    scenario = roadload.parse_scenario({"scenario": "p", "cycles": ["wltc_class3b"],
                                        "vehicles": [TABLE1_MAPPING]})  # fmt: skip
    now = totals(interval_table(cycle, scenario.vehicles[0], scenario.constants))
    for name in ("fuel_l", "fuel_saved_l", "hybrid_fuel_l", "fuel_l_100km",
                 "hybrid_fuel_l_100km", "fuel_saving_pct", "max_force_wheel_n"):  # fmt: skip
        assert now[name] == before[name], name
    assert now["traction_fuel_l"] == now["fuel_l"]
    assert now["idle_fuel_l"] == now["auxiliary_fuel_l"] == 0.0
    zeros = {**TABLE1_MAPPING, "idle_fuel_l_h": 0.0, "auxiliary_power_kw": 0.0}
    given = roadload.parse_scenario({"scenario": "p", "cycles": ["wltc_class3b"],
                                     "vehicles": [zeros]})  # fmt: skip
    table = interval_table(cycle, given.vehicles[0], given.constants)
    plain = interval_table(cycle, scenario.vehicles[0], scenario.constants)
    assert table.to_csv(index=False) == plain.to_csv(index=False)


def test_a_sweep_gives_the_new_figures_of_single_runs():
    trip = roadload.cycle_from_frame(_trace(), "trip")
    vehicle = {**TABLE1_MAPPING, "payload_kg": 300, "idle_fuel_l_h": 1.0,
               "auxiliary_power_kw": 1.5}  # fmt: skip
    scenario = roadload.parse_scenario({"scenario": "s", "cycles": [trip], "vehicles": [vehicle]})
    masses = [1100.0, 1200.0, 1500.0]
    sums, others = sweep_sums(trip, scenario.vehicles[0], scenario.constants, "mass_kg", masses)
    swept = figures_from_sums(sums, others)
    for i, m in enumerate(masses):
        one = roadload.parse_scenario(
            {"scenario": "s", "cycles": [trip], "vehicles": [{**vehicle, "mass_kg": m}]}
        )
        single = totals(interval_table(trip, one.vehicles[0], one.constants))
        for name in ("fuel_l_100km", "p95_wheel_power_kw", "max_wheel_power_kw",
                     "wheel_energy_mj_tkm", "wheel_energy_payload_mj_tkm", "idle_fuel_l",
                     "auxiliary_fuel_l", "co2_g_km"):  # fmt: skip
            assert swept[name][i] == pytest.approx(single[name], rel=1e-13), name


def test_the_workbook_formulas_reproduce_the_new_columns_and_figures():
    trip = roadload.cycle_from_frame(_trace(), "trip")
    vehicles = [
        {**TABLE1_MAPPING, "id": "van", "payload_kg": 400, "idle_fuel_l_h": 0.8,
         "auxiliary_power_kw": 2.0, "recovery_power_kw": 8.0},
        {**TABLE1_MAPPING, "id": "stop-start", "idle_fuel_l_h": 0.8, "stop_start": True,
         "fuel": {"density_kg_m3": 832.0, "gcv_mj_kg": 45.6, "co2_kg_per_l": 2.5}},
        {**TABLE1_MAPPING, "id": "plain"},
    ]  # fmt: skip
    result = roadload.run_scenario(
        roadload.parse_scenario({"scenario": "wb", "cycles": [trip, "us06"], "vehicles": vehicles})
    )
    bad = [b for vid, cycle in result.tables for b in column_mismatches(result, vid, cycle)]
    assert not bad, bad[:10]
    assert not summary_mismatches(result)[:10]
    for vehicle in result.vehicles.values():
        assert not unused_parameters(vehicle), vehicle.id


def test_libreoffice_recalculates_the_new_figures_to_the_engine(tmp_path):
    """The workbook of vehicles with idle, auxiliary, stop-start, payload, a recovery power
    limit and a custom CO2 factor, recalculated by LibreOffice: every formula cell equals
    the engine's (1e-9)."""
    from _workbook_helpers import mismatches, summary_column
    from _workbook_helpers import values as sheet_values
    from lo_recalc import recalculate, require_soffice
    from roadload.exporters.workbook import write_workbook
    from roadload.report import report_context

    require_soffice()
    trip = roadload.cycle_from_frame(_trace(), "trip")
    vehicles = [
        {**TABLE1_MAPPING, "id": "van", "payload_kg": 400, "idle_fuel_l_h": 0.8,
         "auxiliary_power_kw": 2.0, "recovery_power_kw": 8.0},
        {**TABLE1_MAPPING, "id": "stop-start", "idle_fuel_l_h": 0.8, "stop_start": 0.5,
         "fuel": {"density_kg_m3": 832.0, "gcv_mj_kg": 45.6, "co2_kg_per_l": 2.5}},
    ]  # fmt: skip
    scenario = roadload.parse_scenario(
        {"scenario": "lo", "cycles": [trip, "udds"], "vehicles": vehicles}
    )
    result = roadload.run_scenario(scenario)
    (path,) = write_workbook(result, tmp_path / "wb", report_context(result))
    copies = recalculate([path], tmp_path / "recalculated")
    n, bad = mismatches(path, copies[path], result, column_scale_tol=1e-12)
    assert n > 0 and not bad, bad
    summary = sheet_values(copies[path])["Summary"]
    for name in ("fuel_l_100km", "idle_fuel_l", "auxiliary_fuel_l", "co2_g_km",
                 "p95_wheel_power_kw", "wheel_energy_payload_mj_tkm", "recovered_work_mj",
                 "recovery_capped_s", "hybrid_fuel_l_100km"):  # fmt: skip
        got = summary_column(summary, name)
        want = result.summary[name].to_numpy(dtype=float)
        np.testing.assert_allclose(got, want, rtol=1e-9, err_msg=name)


def test_the_recovery_power_limit_caps_a_constructed_braking_event():
    """Braking from 20 m/s at 1 m/s2 (20 s): each interval's recoverable work by hand, Eq.
    (1)-(16) with a constant f_r and gamma; a 48 V machine's 8 kW caps it (W <= P dt)."""
    flat = {"rolling_resistance": {"model": "constant", "f_r": 0.01},
            "rotating_masses": {"model": "constant", "gamma": 1.05}}  # fmt: skip
    _, s, table = _run(**flat, recovery_power_kw=8.0)
    _, free, free_table = _run(**flat)
    v_end = np.arange(19.0, -1.0, -1.0)  # the braking intervals end at 19, 18, ... 0 m/s
    dd = (2 * v_end + 1) / 2  # trapezoid over 1 s
    force = 0.01 * 1200 * 9.81 * np.sign(v_end) + 0.5 * 1.225 * 0.6 * v_end**2 - 1200 * 1.05
    recoverable = -force * dd  # W < 0 while braking: recoverable = -W (Eq. 19)
    rows = slice(181, 201)
    np.testing.assert_allclose(free_table["recoverable_work_j"][rows], recoverable, rtol=1e-12)
    capped = np.minimum(recoverable, 8.0 * 1000 * 1.0)
    np.testing.assert_allclose(table["recovered_work_j"][rows], capped, rtol=1e-12)
    assert s["recovered_work_mj"] == pytest.approx(capped.sum() / 1e6, rel=1e-12)
    assert s["recovery_capped_s"] == float((recoverable > 8000).sum()) > 0
    # Eq. (20) reads the capped work: the saving shrinks in proportion
    assert s["fuel_saved_l"] == pytest.approx(
        free["fuel_saved_l"] * s["recovered_work_mj"] / free["recovered_work_mj"], rel=1e-12
    )
    assert free["recovered_work_mj"] == free["recoverable_work_mj"]
    assert free["recovery_capped_s"] == 0.0
    # the conventional figures do not move
    assert s["fuel_l"] == free["fuel_l"] and s["recoverable_work_mj"] == free["recoverable_work_mj"]
