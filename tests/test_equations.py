"""Each equation against the paper's published values or a hand computation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadload import equations as eq


def _truncate(x: float, digits: int) -> float:
    return math.floor(x * 10**digits) / 10**digits


def _digits(printed: float) -> int:
    return len(repr(printed).split(".")[1])


@pytest.mark.parametrize(
    ("reference_speed_kmh", "gamma_printed", "ratio_printed"),
    # The paper's Table 2: gamma by Eq. (8) at the reference speed, and the overall
    # ratio of Eq. (23) that gives the same gamma through Eq. (7).
    [(5.5, 14.102, 72.28), (10, 2.008, 19.677), (20, 1.317, 10.536), (30, 1.182, 7.537)],
)
def test_table2_to_its_printed_digits(reference_speed_kmh, gamma_printed, ratio_printed):
    # The paper's Table 2 truncates rather than rounds: Eq. (8) at 5.5 km/h is
    # 14.10256..., printed 14.102; at 20 km/h 1.31752..., printed 1.317. Every entry
    # of the table equals the exact value cut to the printed digits.
    gamma = eq.rotating_mass_factor_at_speed(reference_speed_kmh)
    assert _truncate(gamma, _digits(gamma_printed)) == gamma_printed
    ratio = float(eq.overall_ratio_from_rotating_mass_factor(gamma))
    assert _truncate(ratio, _digits(ratio_printed)) == ratio_printed
    # and Eq. (7) is the inverse of Eq. (23)
    assert eq.rotating_mass_factor_gear_ratio(ratio) == pytest.approx(gamma, rel=1e-12)


def test_speed_based_gamma_holds_below_reference_speed():
    v = np.array([0.0, 10.0, 20.0, 50.0])
    gamma = eq.rotating_mass_factor_speed_based(v, 20.0)
    g20 = 1 / (1.02 - 5.22 / 20)
    assert gamma[:3] == pytest.approx([g20, g20, g20], rel=1e-15)
    assert gamma[3] == pytest.approx(1 / (1.02 - 5.22 / 50), rel=1e-15)


def test_rolling_resistance_models_by_hand():
    # Eq. (3): 0.01 (1 + 80/160) = 0.015 at 80 km/h
    assert eq.rolling_resistance_coefficient_speed_linear(80.0) == pytest.approx(0.015, rel=1e-15)
    assert eq.rolling_resistance_coefficient_speed_linear(0.0) == 0.01
    # Eq. (4) with the paper's mu_s = 1.2e-2, mu_k = 8.8e-5 at 36 km/h (10 m/s)
    assert eq.rolling_resistance_coefficient_static_kinetic(36.0) == pytest.approx(
        0.012 + 8.8e-5 * 10, rel=1e-15
    )


def test_forces_by_hand():
    # Eq. (5): 0.5 * 1.225 * 0.3 * 2.0 * 20^2 = 147 N
    assert eq.force_aero_n(20.0, 0.3, 2.0, 1.225) == pytest.approx(147.0, rel=1e-15)
    # Eq. (2): 0.015 * 1200 * 9.81 = 176.58 N
    assert eq.force_rolling_n(0.015, 1200.0, 9.81) == pytest.approx(176.58, rel=1e-15)
    # Eq. (6) small angle: 1200 * 9.81 * 0.05
    assert eq.force_grade_n(1200.0, 0.05, 9.81) == pytest.approx(588.6, rel=1e-15)
    assert eq.force_inertia_n(1200.0, 1.1, 0.5) == pytest.approx(660.0, rel=1e-15)
    # rolling resistance vanishes at standstill (sgn term of Eq. 12)
    assert eq.force_wheel_n(100.0, 0.0, 0.0, -50.0, 0.0) == -50.0
    assert eq.force_wheel_n(100.0, 10.0, 5.0, 50.0, 3.0) == 165.0


def test_gradeability_eq10():
    # G - p = gamma / g * a
    assert eq.gradeability_required(0.02, 1.2, 0.981, 9.81) == pytest.approx(0.02 + 0.12)


def test_work_and_its_split():
    w = np.array([5.0, -3.0, 0.0])
    assert list(eq.traction_work_j(w)) == [5.0, 0.0, 0.0]
    assert list(eq.recoverable_work_j(w)) == [0.0, 3.0, 0.0]
    assert eq.work_rolling_j(100.0, 2.0, 0.0) == 0.0
    assert eq.work_rolling_j(100.0, 2.0, 1.0) == 200.0


def test_fuel_eq15_and_eq20_by_hand():
    # 1 MJ at the wheel, Table 1 values: 1000 / (754 * 46.4 * 0.24 * 0.92) L
    litres = 1000.0 / (754 * 46.4 * 0.24 * 0.92)
    assert eq.fuel_l(1.0e6, 754, 46.4, 0.24, 0.92) == pytest.approx(litres, rel=1e-15)
    assert eq.fuel_saved_l(1.0e6, 754, 46.4, 0.24, 0.92, 0.65) == pytest.approx(
        litres * 0.65 * 0.92, rel=1e-15
    )
    assert eq.fuel_consumption_l_100km(1.0, 20.0) == 5.0


def test_difference_eq18_sign():
    # Eq. (18): diff = (Q_s - Q_a) / Q_s; negative when the estimate is above the reference
    assert eq.difference_pct(6.13, 6.18) == pytest.approx((6.13 - 6.18) / 6.13 * 100)
    assert eq.difference_pct(6.13, 6.18) < 0
    assert eq.difference_pct(5.55, 5.25) > 0
    assert math.isclose(eq.difference_pct(2.0, 1.0), 50.0)


def test_functions_are_vectorised():
    v = np.linspace(0, 130, 7)
    for f in (
        eq.rolling_resistance_coefficient_speed_linear,
        eq.rolling_resistance_coefficient_static_kinetic,
        eq.rotating_mass_factor_speed_based,
    ):
        out = f(v)
        assert out.shape == v.shape
        assert out[3] == pytest.approx(f(float(v[3])), rel=1e-15)
