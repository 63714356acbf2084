"""The per-interval engine against the paper's headline figures and an independent loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

import roadload
from conftest import SCENARIOS, scenario_yaml
from roadload import cycles as cyc
from roadload.columns import NAMES
from roadload.engine import interval_table

REQUIRED = (
    "time_s, speed_kmh, speed_m_s, dt_s, accel_m_s2, dist_m, distance_km, grade, f_r, gamma, "
    "force_rolling_n, force_aero_n, force_grade_n, force_inertia_n, force_wheel_n, "
    "gradeability_required, work_rolling_j, work_aero_j, work_grade_j, work_inertia_j, work_j, "
    "traction_work_j, recoverable_work_j, fuel_l, fuel_saved_l"
).split(", ")


@pytest.fixture(scope="module")
def table1():
    return roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_table1.yaml"))


def test_table_has_the_required_columns_in_order(table1):
    df = table1.table("ref-1200", "wltc_class3b")
    assert list(df.columns[: len(REQUIRED)]) == REQUIRED
    assert list(df.columns) == [*NAMES, "phase"]
    assert len(df) == 1801


def test_paper_headline_wltc_figures(table1):
    """Section 5: 6.18 L/100 km conventional and 5.25 L/100 km hybrid on WLTC class 3b.

    The engine gives 6.2032 and 5.2784 L/100 km (+0.37 % and +0.54 %). The paper's
    spreadsheet figures are not reproducible to more digits than it prints, so the
    acceptance band is the issue's 1 %.
    """
    row = table1.summary.set_index("cycle").loc["wltc_class3b"]
    assert row["fuel_l_100km"] == pytest.approx(6.2032, abs=5e-5)
    assert row["hybrid_fuel_l_100km"] == pytest.approx(5.2784, abs=5e-5)
    assert row["fuel_l_100km"] == pytest.approx(6.18, rel=0.01)
    assert row["hybrid_fuel_l_100km"] == pytest.approx(5.25, rel=0.01)
    # Eq. (18) against the forward-facing 6.13 / 5.55 L/100 km the scenario quotes
    assert row["diff_pct"] == pytest.approx((6.13 - row["fuel_l_100km"]) / 6.13 * 100, rel=1e-12)
    assert row["hybrid_diff_pct"] == pytest.approx(
        (5.55 - row["hybrid_fuel_l_100km"]) / 5.55 * 100, rel=1e-12
    )


def _loop_reference(time_s, speed_kmh, grade, m=1200.0, cd=0.3, af=2.0, g=9.81, rho=1.225):
    """The method written as a plain loop, sharing no code with the engine."""
    k = 1000.0 / (754 * 46.4 * 0.24 * 0.92)
    fuel = saved = dist = 0.0
    for i in range(1, len(time_s)):
        dt = time_s[i] - time_s[i - 1]
        v, v0 = speed_kmh[i] / 3.6, speed_kmh[i - 1] / 3.6
        dd = (v + v0) / 2 * dt
        a = (v - v0) / dt
        fr = 0.01 * (1 + speed_kmh[i] / 160)
        gamma = 1 / (1.02 - 5.22 / max(speed_kmh[i], 20.0))
        w = (
            fr * m * g * dd * (1 if v > 0 else 0)
            + 0.5 * rho * cd * af * v * v * dd
            + m * g * grade[i] * dd
            + m * gamma * a * dd
        )
        fuel += max(w, 0) / 1e6 * k
        saved += max(-w, 0) / 1e6 * k * 0.65 * 0.92
        dist += dd
    return fuel, saved, dist


@pytest.mark.parametrize("name", ["wltc_class3b", "nedc", "us06", "udds", "artemis_urban"])
def test_engine_equals_an_independent_loop(table1, name):
    c = cyc.load_builtin(name)
    fuel, saved, dist = _loop_reference(list(c.time_s), list(c.speed_kmh), list(c.grade))
    df = table1.table("ref-1200", name)
    # summation order differs (numpy pairwise vs the loop): 1e-12 relative
    assert df["fuel_l"].sum() == pytest.approx(fuel, rel=1e-12)
    assert df["fuel_saved_l"].sum() == pytest.approx(saved, rel=1e-12)
    assert df["dist_m"].sum() == pytest.approx(dist, rel=1e-12)


def test_engine_equals_the_loop_with_grade_and_uneven_steps():
    # the built-in cycles are flat and at 1 Hz: this one exercises grade and each own dt
    c = cyc.make_cycle(
        "hill",
        [0, 1, 3, 4, 7, 8, 10.5, 12, 20],
        [0, 5, 20, 24, 40, 40, 28, 0, 0],
        grade=[0, 0.01, 0.02, 0.06, -0.03, -0.03, 0, 0.02, 0.02],
    )
    v = roadload.parse_scenario(scenario_yaml()).vehicles[0]
    df = interval_table(c, v)
    fuel, saved, dist = _loop_reference(list(c.time_s), list(c.speed_kmh), list(c.grade))
    assert df["fuel_l"].sum() == pytest.approx(fuel, rel=1e-12)
    assert df["fuel_saved_l"].sum() == pytest.approx(saved, rel=1e-12)
    assert df["dist_m"].sum() == pytest.approx(dist, rel=1e-12)
    assert df["work_grade_j"].abs().sum() > 0 and df["fuel_saved_l"].sum() > 0


def test_first_row_opens_the_cycle(table1):
    first = table1.table("ref-1200", "wltc_class3b").iloc[0]
    for col in ("dt_s", "accel_m_s2", "dist_m", "work_j", "fuel_l", "fuel_saved_l"):
        assert first[col] == 0.0


def test_standing_still_costs_nothing(table1):
    df = table1.table("ref-1200", "wltc_class3b")
    idle = df[(df["speed_kmh"] == 0) & (df["speed_kmh"].shift() == 0)]
    assert len(idle) > 100
    assert (idle["work_j"] == 0).all() and (idle["force_wheel_n"] == 0).all()


def test_grade_work_on_a_constant_speed_climb():
    # 1 km at 36 km/h up 5 %: W_g = m g p d exactly, and no inertia work
    c = cyc.make_cycle("climb", [0, 100], [36, 36], grade=[0.05, 0.05])
    v = roadload.parse_scenario(scenario_yaml()).vehicles[0]
    df = interval_table(c, v)
    assert df["work_grade_j"].sum() == pytest.approx(1200 * 9.81 * 0.05 * 1000, rel=1e-12)
    assert df["work_inertia_j"].sum() == 0
    assert df["gradeability_required"].iloc[1] == 0.05


def test_downhill_energy_is_recoverable():
    c = cyc.make_cycle("descent", [0, 100], [36, 36], grade=[-0.08, -0.08])
    v = roadload.parse_scenario(scenario_yaml()).vehicles[0]
    df = interval_table(c, v)
    w = df["work_j"].iloc[1]
    assert w < 0
    assert df["recoverable_work_j"].iloc[1] == -w and df["traction_work_j"].iloc[1] == 0


def test_nonuniform_steps_use_their_own_dt():
    # the same ramp sampled at 1 s and at uneven steps gives the same distance
    uniform = cyc.cycle_from_breakpoints("u", [0, 10], [0, 36])
    uneven = cyc.make_cycle("n", [0, 1, 4, 10], [0, 3.6, 14.4, 36])
    v = roadload.parse_scenario(scenario_yaml()).vehicles[0]
    a, b = interval_table(uniform, v), interval_table(uneven, v)
    assert b["dt_s"].tolist() == [0, 1, 3, 6]
    assert b["accel_m_s2"].iloc[1:].tolist() == pytest.approx([1.0, 1.0, 1.0])
    assert a["dist_m"].sum() == pytest.approx(b["dist_m"].sum(), rel=1e-12) == 50.0


@pytest.mark.parametrize(
    ("rolling", "expected"),
    [
        ("{model: speed_linear}", lambda v: 0.01 * (1 + v / 160)),
        ("{model: static_kinetic}", lambda v: 1.2e-2 + 8.8e-5 * v / 3.6),
        ("{model: constant, f_r: 0.013}", lambda v: 0.013 + 0 * v),
    ],
)
def test_rolling_resistance_models(rolling, expected):
    text = scenario_yaml(extra="").replace(
        "fuel: E10", f"fuel: E10\n    rolling_resistance: {rolling}"
    )
    s = roadload.parse_scenario(text)
    df = interval_table(cyc.load_builtin("wltc"), s.vehicles[0])
    assert df["f_r"].to_numpy() == pytest.approx(expected(df["speed_kmh"].to_numpy()), rel=1e-15)


@pytest.mark.parametrize(
    ("gamma", "expected"),
    [
        (
            "{model: speed_based, reference_speed_kmh: 30}",
            lambda v: 1 / (1.02 - 5.22 / np.maximum(v, 30)),
        ),
        ("{model: gear_ratio, overall_ratio: 12}", lambda v: 1.04 + 0.0025 * 144 + 0 * v),
        ("{model: constant, gamma: 1.1}", lambda v: 1.1 + 0 * v),
    ],
)
def test_rotating_mass_models(gamma, expected):
    text = scenario_yaml().replace("fuel: E10", f"fuel: E10\n    rotating_masses: {gamma}")
    s = roadload.parse_scenario(text)
    df = interval_table(cyc.load_builtin("wltc"), s.vehicles[0])
    assert df["gamma"].to_numpy() == pytest.approx(expected(df["speed_kmh"].to_numpy()), rel=1e-15)


def test_phases_add_up_to_the_cycle(table1):
    for vehicle, cycle in table1.tables:
        s, p = table1.summary, table1.phases
        whole = s[(s["vehicle"] == vehicle) & (s["cycle"] == cycle)].iloc[0]
        parts = p[(p["vehicle"] == vehicle) & (p["cycle"] == cycle)]
        assert len(parts) >= 1
        for col in ("duration_s", "distance_km", "fuel_l", "fuel_saved_l", "traction_work_mj"):
            assert parts[col].sum() == pytest.approx(whole[col], rel=1e-12)


def test_wltc_phase_fuel_is_the_cumulative_fuel_at_the_phase_ends(table1):
    df = table1.table("ref-1200", "wltc_class3b")
    phases = table1.phases.query("cycle == 'wltc_class3b'")
    ends = df.set_index("time_s")["fuel_cum_l"].loc[[589, 1022, 1477, 1800]].to_numpy()
    assert np.diff(np.r_[0, ends]) == pytest.approx(phases["fuel_l"].to_numpy(), rel=1e-12)


def test_constants_can_be_overridden():
    base = roadload.run_scenario(roadload.parse_scenario(scenario_yaml()))
    thin = roadload.run_scenario(
        roadload.parse_scenario(scenario_yaml(extra="\nconstants: {air_density_kg_m3: 1.0}"))
    )
    ratio = thin.summary["work_aero_mj"].iloc[0] / base.summary["work_aero_mj"].iloc[0]
    assert ratio == pytest.approx(1.0 / 1.225, rel=1e-12)
    assert math.isclose(
        thin.summary["work_rolling_mj"].iloc[0], base.summary["work_rolling_mj"].iloc[0]
    )


def test_a_column_of_one_value_is_held_in_one_number_with_the_same_bits():
    """A feature that is off gives columns of zeros (the battery's, idle fuel...): they are
    held as a view of one number, so a 1,000,000-row table does not hold 8 MB of zeros per
    such column; every value is the one the full column had."""
    from roadload.engine import compact

    full = np.zeros(1000)
    held = compact(full)
    assert held.strides == (0,) and held.base.nbytes == 8 and not held.flags.writeable
    assert np.array_equal(held, full) and held.shape == full.shape
    signed = np.full(5, -0.0)  # -0.0 == 0.0 in numpy: the first value's bits are kept
    assert np.signbit(compact(signed)).all()
    varied = np.array([0.0, 0.0, 1e-300])
    assert compact(varied) is varied
    sweep = np.zeros((3, 4))  # a sweep's (variants, samples) columns stay as they are
    assert compact(sweep) is sweep
    car = roadload.parse_scenario(scenario_yaml()).vehicles[0]  # no battery
    table = interval_table(cyc.load_builtin("nedc"), car)
    zero = table["battery_energy_j"].to_numpy()
    assert zero.strides == (0,) and (zero == 0).all()
    # arithmetic on a held column gives full arrays, as before
    assert (table["battery_energy_j"] + table["time_s"]).to_numpy().strides == (8,)
