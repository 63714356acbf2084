"""A mild hybrid with limits (issue 12, section 3): a recovery power cap and a battery.

Checked against computations written here: a braking event whose capped recovery is
known by hand, a battery recursion worked out row by row, an independent loop over an
engine table, the charge-sustaining correction from the battery's first and last
energy, and the paper's figures unchanged when nothing is set.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

import roadload
from conftest import SCENARIOS, TABLE1_MAPPING
from roadload import equations as eq
from roadload.engine import sweep_sums
from roadload.fuels import BUILTIN_FUELS
from roadload.parameters import resolve_vehicle

E10 = BUILTIN_FUELS["E10"]
ETA_ICE, ETA_DL, ETA_ME = 0.24, 0.92, 0.65
L_PER_J = 1.0e-6 * 1000.0 / (E10.density_kg_m3 * E10.gcv_mj_kg * ETA_ICE)
"""Litres of fuel per joule the engine delivers at its shaft, (B1)."""

STOP = {"name": "stop", "breakpoints": [[0, 130], [10, 0], [15, 0]]}
"""A stop from 130 km/h in 10 s, then 5 s standing."""
STOP_AND_GO = {
    "name": "stop_and_go",
    "breakpoints": [
        [0, 0], [10, 50], [20, 50], [25, 0], [30, 0], [40, 50], [50, 50], [55, 0], [60, 0],
        [70, 60], [120, 60], [126, 0], [130, 0],
    ],
    "phases": [
        {"name": "hops", "start_s": 0, "end_s": 60},
        {"name": "long", "start_s": 60, "end_s": 126},
        {"name": "stop", "start_s": 126, "end_s": 130},
    ],
}  # fmt: skip
"""Two short hops (the battery fills on their stops) and a long run (it empties)."""


def run(*vehicles: dict, cycles=(STOP,)):
    text = yaml.safe_dump(
        {"scenario": "hybrid", "cycles": list(cycles), "vehicles": list(vehicles)},
        sort_keys=False,
    )
    return roadload.run_scenario(roadload.parse_scenario(text))


def vehicle(vid: str, **fields) -> dict:
    return {**TABLE1_MAPPING, "id": vid, **fields}


BATTERY = {"usable_energy_kwh": 0.02, "start_soc": 0.5, "assist_power_kw": 6.0}


# -- the recovery power cap ------------------------------------------------------------


def test_a_stop_from_130_kmh_recovers_the_cap_per_second_not_the_braking_work():
    result = run(vehicle("paper"), vehicle("capped", recovery_power_kw=10))
    paper, capped = (result.table(v, "stop") for v in ("paper", "capped"))
    braking = slice(1, 11)  # the ten 1 s intervals of the stop
    recoverable = paper["recoverable_work_j"].to_numpy()
    # the car brakes harder than 10 kW all the way down (3.6 m/s2 at 1200 kg)
    assert (recoverable[braking] > 10_000).all()
    assert np.array_equal(capped["recoverable_work_j"], paper["recoverable_work_j"])
    recovered = capped["recovered_work_j"].to_numpy()
    assert np.array_equal(recovered[braking], np.full(10, 10_000.0))
    assert (recovered[11:] == 0).all() and recovered[0] == 0
    assert np.array_equal(paper["recovered_work_j"], paper["recoverable_work_j"])
    # Eq. (20) on the capped work: 100 kJ through eta_ME
    rows = result.summary.set_index("vehicle")
    assert rows.loc["capped", "recovered_work_mj"] == pytest.approx(0.1, rel=1e-12)
    assert rows.loc["paper", "recovered_work_mj"] > 0.5  # about 0.6 MJ of 0.78 MJ kinetic
    assert rows.loc["capped", "fuel_saved_l"] == pytest.approx(100_000 * ETA_ME * L_PER_J, 1e-12)
    assert rows.loc["capped", "recovery_capped_s"] == 10
    assert rows.loc["paper", "recovery_capped_s"] == 0


def test_recovered_work_is_eq19_under_the_cap():
    work = np.array([0.0, 5_000.0, 20_000.0, 30_000.0])
    dt = np.array([0.0, 1.0, 1.0, 2.0])
    got = eq.recovered_work_j(work, dt, 10.0)
    assert np.array_equal(got, [0.0, 5_000.0, 10_000.0, 20_000.0])
    assert np.array_equal(eq.recovery_capped_s(work, dt, 10.0), [0.0, 0.0, 1.0, 2.0])


# -- the battery -----------------------------------------------------------------------


def test_the_battery_recursion_by_hand():
    """E_max 1000 J from 500 J, eta_ME 0.5, eta_DL 0.8, 200 W assist, 1 s rows."""
    e_max_kwh = 1000 / 3.6e6
    dt = np.array([0.0, *[1.0] * 9])
    recovered = np.array([0.0, 600, 600, 0, 0, 0, 0, 0, 0, 0])
    traction = np.array([0.0, 0, 0, 80, 400, 800, 800, 800, 800, 800])
    args = (e_max_kwh, 0.5, 0.2)
    energy = eq.battery_energy_j(recovered, traction, dt, 0.5, 0.8, *args)
    # 300 J in, then 200 J of 300 (full), then 100 J out (the demand, 80 J / 0.8),
    # then 200 J a second (the assist), then the last 100 J, then nothing (empty)
    want = [500, 800, 1000, 900, 700, 500, 300, 100, 0, 0]
    np.testing.assert_allclose(energy, want, rtol=0, atol=1e-9)
    charge = eq.battery_charge_j(recovered, energy, 0.5, e_max_kwh, 0.5)
    delivery = eq.battery_delivery_j(traction, dt, energy, 0.8, *args)
    np.testing.assert_allclose(charge, [0, 300, 200, 0, 0, 0, 0, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(delivery, [0, 0, 0, 100, 200, 200, 200, 200, 100, 0], atol=1e-9)
    assert np.array_equal(eq.battery_full_s(recovered, charge, 0.5, dt), [0, 0, 1, *[0] * 7])
    assert np.array_equal(
        eq.assist_limited_s(traction, dt, energy, 0.8, *args), [0, 0, 0, 0, 1, 1, 1, 1, 0, 0]
    )
    assert np.array_equal(eq.battery_empty_s(traction, dt, energy, 0.8, *args), [*[0] * 8, 1, 1])


def _independent_battery(table, e_max_j, e0_j, p_rec_w, p_as_w):
    """The battery as a plain loop over the table's Eq. (19) and (16) columns."""
    e, out = e0_j, []
    for w_brake, w_trac, dt in zip(
        table["recoverable_work_j"], table["traction_work_j"], table["dt_s"], strict=True
    ):
        c = min(min(w_brake, p_rec_w * dt) * ETA_ME, e_max_j - e)
        d = min(p_as_w * dt, w_trac / ETA_DL, e)
        e = e + c - d
        out.append((c, d, e))
    return np.array(out).T


def test_the_state_of_charge_fills_on_the_stops_and_empties_on_the_long_run():
    small = {**BATTERY, "usable_energy_kwh": 0.01}  # 36 kJ, from 18 kJ
    result = run(vehicle("batt", recovery_power_kw=15, battery=small), cycles=(STOP_AND_GO,))
    table = result.table("batt", "stop_and_go")
    e_max = 0.01 * 3.6e6
    c, d, e = _independent_battery(table, e_max, 0.5 * e_max, 15_000, 6_000)
    np.testing.assert_allclose(table["battery_charge_j"], c, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(table["battery_delivery_j"], d, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(table["battery_energy_j"], e, rtol=1e-12, atol=1e-6)
    energy = table["battery_energy_j"].to_numpy()
    assert energy.max() == pytest.approx(e_max) and energy.min() == pytest.approx(0, abs=1e-6)
    offered = table["recovered_work_j"].to_numpy() * ETA_ME
    full = table["battery_full_s"].to_numpy() > 0
    assert full.any() and (table["battery_charge_j"].to_numpy()[full] < offered[full]).all()
    empty = table["battery_empty_s"].to_numpy() > 0
    assert empty.any()
    # once empty, the assist stops: only what the last braking put back is delivered
    assert (table["battery_delivery_j"].to_numpy()[empty] < 6_000 * 1.0).all()
    # fuel saved is what the delivery displaces, (B1)
    np.testing.assert_allclose(table["fuel_saved_l"], d * L_PER_J, rtol=1e-12, atol=0)
    row = result.summary.iloc[0]
    for name in ("recovery_capped_s", "battery_full_s", "battery_empty_s", "assist_limited_s"):
        assert row[name] == pytest.approx(table[name].sum())
        assert row[name] > 0, name


def test_the_charge_sustaining_correction_books_the_energy_borrowed():
    result = run(
        vehicle("batt", recovery_power_kw=15, battery={**BATTERY, "start_soc": 1.0}),
        cycles=(STOP_AND_GO,),
    )
    table = result.table("batt", "stop_and_go")
    row = result.summary.iloc[0]
    e_start, e_end = 0.02 * 3.6e6, float(table["battery_energy_j"].iloc[-1])
    assert e_end < e_start  # this cycle borrows from a full battery
    assert row["battery_delta_mj"] == pytest.approx((e_end - e_start) / 1e6, rel=1e-9)
    # (B2): (E_start - E_end) [MJ] 1000 / (rho GCV eta_ICE)
    correction = (e_start - e_end) * L_PER_J
    assert row["charge_sustaining_fuel_l"] == pytest.approx(correction, rel=1e-9)
    assert row["cs_hybrid_fuel_l"] == pytest.approx(row["hybrid_fuel_l"] + correction, 1e-12)
    # the same as crediting only the energy braking put into the battery
    charged = table["battery_charge_j"].sum()
    assert row["cs_hybrid_fuel_l"] == pytest.approx(row["fuel_l"] - charged * L_PER_J, 1e-9)
    assert row["cs_hybrid_fuel_l_100km"] == pytest.approx(
        row["cs_hybrid_fuel_l"] * 100 / row["distance_km"], rel=1e-12
    )


def test_with_the_battery_the_hybrid_figures_are_never_negative():
    """A phase that only brakes: the paper's hybrid burns less than nothing in it."""
    phases = [
        {"name": "brake", "start_s": 0, "end_s": 10},
        {"name": "stand", "start_s": 10, "end_s": 15},
    ]
    braking = {**STOP, "phases": phases}
    vehicles = (
        vehicle("paper"),
        vehicle("batt", recovery_power_kw=50, battery={**BATTERY, "assist_power_kw": 50}),
    )
    result = run(*vehicles, cycles=(braking, STOP_AND_GO))
    phases = result.phases.set_index(["vehicle", "cycle", "phase"])
    assert phases.loc[("paper", "stop", "brake"), "hybrid_fuel_l"] < 0
    batt = phases.loc["batt"]
    assert (batt["hybrid_fuel_l"] >= 0).all() and (batt["hybrid_fuel_l_100km"].dropna() >= 0).all()
    for cycle in ("stop", "stop_and_go"):
        table = result.table("batt", cycle)
        assert (table["fuel_l"] - table["fuel_saved_l"] >= 0).all()
        assert (table["hybrid_fuel_cum_l"].diff().fillna(0) >= -1e-18).all()


def test_a_sweep_of_the_cap_through_the_battery_equals_single_runs():
    """The recursion runs on (variants, samples) arrays: a sweep's rows are single runs."""
    batt = vehicle("batt", recovery_power_kw=15, battery=BATTERY)
    scenario = roadload.parse_scenario(
        yaml.safe_dump({"scenario": "s", "cycles": [STOP_AND_GO], "vehicles": [batt]})
    )
    cycle = scenario.cycles[0]
    for field, values in (
        ("recovery_power_kw", (5.0, 15.0)),
        ("usable_energy_kwh", (0.005, 0.05)),
        ("start_soc", (0.0, 1.0)),
        ("assist_power_kw", (2.0, 20.0)),
    ):
        sums, _ = sweep_sums(cycle, scenario.vehicles[0], None, field, values)
        for k, value in enumerate(values):
            fields = {"recovery_power_kw": 15, "battery": dict(BATTERY)}
            (fields if field == "recovery_power_kw" else fields["battery"])[field] = value
            single = run(vehicle("batt", **fields), cycles=(STOP_AND_GO,))
            table = single.table("batt", "stop_and_go")
            for name in ("fuel_saved_l", "battery_charge_j", "battery_empty_s", "battery_full_s"):
                assert sums[name][k] == pytest.approx(table[name].sum(), rel=1e-12, abs=1e-12)


# -- the schema and the paper's figures ----------------------------------------------


def test_the_fields_choose_the_recovery_model():
    scenario = roadload.parse_scenario(
        yaml.safe_dump(
            {
                "scenario": "s",
                "cycles": ["nedc"],
                "vehicles": [
                    vehicle("paper"),
                    vehicle("capped", recovery_power_kw=10),
                    vehicle("batt", recovery_power_kw=10, battery={"usable_energy_kwh": 0.5,
                                                                   "assist_power_kw": 10}),
                ],
            }
        )
    )  # fmt: skip
    chosen = [resolve_vehicle(v).models["recovery"].name for v in scenario.vehicles]
    assert chosen == ["unlimited", "capped", "battery"]
    batt = resolve_vehicle(scenario.vehicles[2]).parameters
    assert batt["start_soc"] == 0.5 and batt["recovery_power_kw"] == 10
    with pytest.raises(roadload.ScenarioError) as err:
        run(vehicle("b", battery={"usable_energy_kwh": 0.5, "assist_power_kw": 10}))
    assert "a battery needs recovery_power_kw" in str(err.value)
    with pytest.raises(roadload.ScenarioError) as err:
        run(
            vehicle(
                "b",
                recovery_power_kw=10,
                battery={"usable_energy_kwh": 0.5, "assist_power_kw": 10, "start_soc": 1.5},
            )
        )
    assert "battery.start_soc" in str(err.value)  # fmt: skip


def test_with_nothing_set_the_papers_figures_are_unchanged():
    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_table1.yaml"))
    row = result.summary.set_index("cycle").loc["wltc_class3b"]
    # the values tests/test_engine.py and tests/test_published.py assert
    assert row["fuel_l_100km"] == pytest.approx(6.2032, abs=5e-5)
    assert row["hybrid_fuel_l_100km"] == pytest.approx(5.2784, abs=5e-5)
    assert row["published_hybrid_delta_pct"] == pytest.approx(0.542, abs=0.005)
    table = result.table("ref-1200", "wltc_class3b")
    saved = eq.fuel_saved_l(table["recoverable_work_j"].to_numpy(), E10.density_kg_m3,
                            E10.gcv_mj_kg, ETA_ICE, ETA_DL, ETA_ME)  # fmt: skip
    assert np.array_equal(table["fuel_saved_l"].to_numpy(), saved)  # Eq. (20), bit for bit
    for name in ("battery_charge_j", "battery_delivery_j", "battery_energy_j",
                 "charge_sustaining_fuel_l", "recovery_capped_s", "battery_full_s",
                 "battery_empty_s", "assist_limited_s"):  # fmt: skip
        assert (table[name] == 0).all(), name
    assert (result.summary["cs_hybrid_fuel_l"] == result.summary["hybrid_fuel_l"]).all()
    assert (result.summary["battery_delta_mj"] == 0).all()


def test_a_battery_that_never_fills_sustains_charge_at_the_capped_models_figure():
    """Corrected for what it borrowed, a battery that takes in every recovered joule
    saves what Eq. (20) credits for them at once: the capped model's fuel."""
    big = {"usable_energy_kwh": 0.5, "start_soc": 0.5, "assist_power_kw": 10.0}
    result = run(
        vehicle("capped", recovery_power_kw=12),
        vehicle("batt", recovery_power_kw=12, battery=big),
        cycles=("ftp75",),
    )
    rows = result.summary.set_index("vehicle")
    assert rows.loc["batt", "battery_full_s"] == 0
    assert rows.loc["batt", "battery_delta_mj"] < 0  # it borrowed: the raw saving flatters
    assert rows.loc["batt", "hybrid_fuel_l"] < rows.loc["capped", "hybrid_fuel_l"]
    assert rows.loc["batt", "cs_hybrid_fuel_l"] == pytest.approx(
        rows.loc["capped", "hybrid_fuel_l"], rel=1e-12
    )


def test_libreoffice_recalculates_the_cap_and_the_battery_to_the_engine(tmp_path):
    """The workbook's live formulas (the recursion through the row before included),
    recalculated by LibreOffice, give the engine's numbers on every formula cell."""
    from _workbook_helpers import mismatches
    from lo_recalc import recalculate, require_soffice
    from roadload.exporters.workbook import write_workbook
    from roadload.report import report_context

    require_soffice()
    small = {**BATTERY, "usable_energy_kwh": 0.01}
    result = run(
        vehicle("paper"),
        vehicle("capped", recovery_power_kw=10),
        vehicle("batt", recovery_power_kw=15, battery=small),
        cycles=(STOP, STOP_AND_GO),
    )
    assert (result.summary.set_index("vehicle").loc["batt", "battery_full_s"] > 0).all()
    (path,) = write_workbook(result, tmp_path / "written", report_context(result))
    copy = recalculate([path], tmp_path / "recalculated")[path]
    checked, bad = mismatches(path, copy, result)
    assert checked > 1000 and not bad, bad
