"""Road-load (coast-down) coefficients in place of C_D, A_f and f_r."""

from __future__ import annotations

import numpy as np
import pytest

import roadload
from conftest import scenario_yaml
from roadload import equations as eq
from roadload.cycles import load_builtin
from roadload.engine import interval_table
from roadload.errors import ScenarioError


def test_coefficients_from_cd_and_eq3_reproduce_the_method_exactly():
    f0, f1, f2 = eq.road_load_coefficients(1200, 0.30, 2.0)
    # by hand: f0 = 0.01 m g, f1 = f0 / 160, f2 = 1/2 rho C_D A / 3.6^2
    assert (f0, f1) == pytest.approx((117.72, 117.72 / 160), rel=1e-15)
    assert f2 == pytest.approx(0.5 * 1.225 * 0.6 / 12.96, rel=1e-15)
    rl = f"road_load: {{f0_n: {f0!r}, f1_n_per_kmh: {f1!r}, f2_n_per_kmh2: {f2!r}}}"
    text = scenario_yaml(extra=f"\n  - {{id: coast, inherits: ref-1200, {rl}}}")
    s = roadload.parse_scenario(text)
    cd, coast = s.vehicles
    assert coast.drag_coefficient is None and coast.road_load is not None
    for name in ("wltc_class3b", "us06"):
        a = interval_table(load_builtin(name), cd)
        b = interval_table(load_builtin(name), coast)
        for col in ("f_r", "force_rolling_n", "force_aero_n", "work_j", "fuel_l", "fuel_saved_l"):
            # the same sums in a different order: a few ulps
            np.testing.assert_allclose(b[col], a[col], rtol=1e-12, atol=1e-12)


def test_us_target_coefficients_are_converted():
    text = scenario_yaml().replace(
        "    drag_coefficient: 0.30\n    frontal_area_m2: 2.0\n",
        "    road_load: {f0_lbf: 30.0, f1_lbf_per_mph: 0.2, f2_lbf_per_mph2: 0.02}\n",
    )
    rl = roadload.parse_scenario(text).vehicles[0].road_load
    lbf, mile = 4.4482216152605, 1.609344
    assert rl.f0_n == pytest.approx(30 * lbf, rel=1e-15)
    assert rl.f1_n_per_kmh == pytest.approx(0.2 * lbf / mile, rel=1e-15)
    assert rl.f2_n_per_kmh2 == pytest.approx(0.02 * lbf / mile**2, rel=1e-15)


def test_both_descriptions_clash_with_a_message_naming_the_fields():
    text = scenario_yaml().replace(
        "    frontal_area_m2: 2.0\n",
        "    frontal_area_m2: 2.0\n"
        "    road_load: {f0_n: 100, f1_n_per_kmh: 0.5, f2_n_per_kmh2: 0.03}\n",
    )
    with pytest.raises(ScenarioError) as err:
        roadload.parse_scenario(text, "s.yaml")
    assert str(err.value) == (
        "s.yaml: vehicles[0]: road_load replaces drag_coefficient, frontal_area_m2, "
        "rolling_resistance; this vehicle also gives drag_coefficient, frontal_area_m2"
    )


def test_incomplete_coefficients():
    text = scenario_yaml().replace(
        "    drag_coefficient: 0.30\n    frontal_area_m2: 2.0\n",
        "    road_load: {f0_n: 100, f2_n_per_kmh2: 0.03}\n",
    )
    with pytest.raises(ScenarioError, match=r"vehicles\[0\].road_load: needs all of f0_n"):
        roadload.parse_scenario(text, "s.yaml")
