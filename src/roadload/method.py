"""The method in words: the discretisation's conventions, written once, as data.

The engine follows these rules (:mod:`roadload.engine`, :mod:`roadload.columns`);
the workbook's About sheet and the PDF's method section print them. The
equations each model brings are in :mod:`roadload.models`; the method's own are
:data:`EQUATIONS`.
"""

from __future__ import annotations

from .models import Equation

DISCRETISATION_RULES: tuple[str, ...] = (
    "row 0 opens the cycle: dt = 0, a = 0, no distance and no work;",
    "for i >= 1: dt_i = t_i - t_(i-1), a_i = (v_i - v_(i-1)) / dt_i and "
    "dd_i = (v_i + v_(i-1)) / 2 * dt_i (trapezoid);",
    "the forces of row i use the speed at its end, v_i (f_r and gamma too);",
    "W_r = R_r dd sgn(v_i) (Eq. 12), W_a = R_a dd (Eq. 13), W_g = R_g dd, "
    "W_i = m gamma a dd (Eq. 14), W = their sum (Eq. 16);",
    "traction work max(W, 0) is what the powertrain supplies and gives the fuel (Eq. 15); "
    "recoverable work max(-W, 0) is what braking could harvest (Eq. 19) and gives the "
    "hybrid's saving (Eq. 20).",
)
"""The discretisation conventions, one sentence each: written once, here, as data;
the workbook's About sheet and the PDF's method section print them."""


PHASE_RULE = (
    "an interval (t_(i-1), t_i] belongs to the phase with start < t_i <= end; "
    "the cycle's first sample (which carries no work) belongs to the first phase."
)
"""How intervals are assigned to phases (:meth:`roadload.cycles.Cycle.phase_index`)."""


def conventions() -> list[str]:
    """Every rule of the discretisation, phases included, as sentences."""
    return [b.rstrip(";.") + "." for b in (*DISCRETISATION_RULES, PHASE_RULE)]


EQUATIONS: tuple[Equation, ...] = (
    Equation(
        "1",
        r"F_{W,X} = R_r + R_a + R_g + \dfrac{W}{g}\,\gamma\,a",
        "longitudinal wheel force; W = m g is the weight, so the inertia term is m \u03b3 a.",
    ),
    Equation(
        "2",
        r"R_r = f_r\,W\,\cos\alpha \approx f_r\,m\,g",
        "rolling resistance; cos \u03b1 = 1 for grades up to 15 %.",
    ),
    Equation(
        "6",
        r"R_g = W\,\sin\alpha \approx m\,g\,p",
        "grade resistance; sin \u03b1 = tan \u03b1 = p, the grade as a fraction.",
    ),
    Equation(
        "9",
        r"F_{W,X} = f_r\,W + \dfrac{1}{2}\,\rho_{air}\,C_D\,A_f\,v^2 + p\,W"
        r" + \dfrac{W}{g}\,\gamma\,\dfrac{\mathrm{d}v}{\mathrm{d}t}",
        "Eq. (1) with Eq. (2), (5) and (6); the rolling term is multiplied by sgn(v), "
        "as in Eq. (12).",
    ),
    Equation(
        "10",
        r"G - p = \dfrac{\gamma}{g}\,\dfrac{\mathrm{d}v}{\mathrm{d}t}",
        "the gradeability G each interval requires (column gradeability_required).",
    ),
    Equation(
        "11",
        r"G = \dfrac{F_T - R_a - R_r}{W}",
        "gradeability from the tractive force F_T.",
    ),
    Equation(
        "12",
        r"W_{r,i} = R_{r,i}\,\Delta d_{i,i-1}\,\mathrm{sgn}(v_i)",
        "work of the rolling resistance over interval i; none while the car stands.",
    ),
    Equation(
        "13",
        r"W_{a,i} = R_{a,i}\,\Delta d_{i,i-1}",
        "work of the aerodynamic resistance over interval i.",
    ),
    Equation(
        "14",
        r"W_{i,i} = \dfrac{W}{g}\,\gamma\,\dfrac{\mathrm{d}v}{\mathrm{d}t}\,\Delta d_{i,i-1}",
        "work of the inertia force over interval i (negative while braking).",
    ),
    Equation(
        "6\u00b7\u0394d",
        r"W_{g,i} = R_{g,i}\,\Delta d_{i,i-1}",
        "work of the grade resistance over interval i (zero on a flat cycle).",
    ),
    Equation(
        "15",
        r"Q_i = \dfrac{W_i^{+}\,[\mathrm{MJ}]\cdot 1000}"
        r"{\rho_{fuel}\,\mathrm{GCV}\,\eta_{ICE}\,\eta_{DL}}",
        "fuel [L] burnt over interval i from the work the powertrain supplies, "
        "W\u207a = max(W, 0); \u03c1 in kg/m\u00b3, GCV in MJ/kg.",
    ),
    Equation(
        "16",
        r"W_i = W_{r,i} + W_{a,i} + W_{g,i} + W_{i,i},\qquad W_i^{+} = \max(W_i,\,0)",
        "total work at the wheel over interval i (the paper's Eq. (16) with the grade term).",
    ),
    Equation(
        "17",
        r"Q_{l/100\,km} = Q\cdot\dfrac{100\ [\mathrm{km}]}{d_{cycle}\ [\mathrm{km}]}",
        "consumption over a cycle or phase, Q the fuel summed over its intervals.",
    ),
    Equation(
        "18",
        r"\mathrm{diff} = \dfrac{Q_s - Q_a}{Q_s}\cdot 100\ \%",
        "difference of the estimate Q_a from the reference Q_s; negative when the "
        "estimate is higher.",
    ),
    Equation(
        "19",
        r"W_{i,s} = \max\left(-\left(W_{i,i} + W_{r,i} + W_{a,i} + W_{g,i}\right),\,0\right)",
        "work braking could recover over interval i: the inertia work the road loads "
        "do not absorb.",
    ),
    Equation(
        "20",
        r"Q_{i,s} = \dfrac{W_{i,s}\,[\mathrm{MJ}]\cdot 1000}"
        r"{\rho_{fuel}\,\mathrm{GCV}\,\eta_{ICE}\,\eta_{DL}}\,\eta_{ME}\,\eta_{DL}",
        "fuel a mild hybrid saves by reusing the recovered work; hybrid fuel = Q \u2212 Q_s.",
    ),
)
"""The method's own equations (the paper's numbers), in the order the report prints
them; each model brings its own (:attr:`roadload.models.Model.equations`)."""

REFERENCE_EQUATIONS: frozenset[str] = frozenset({"18"})
"""Equations printed only when the scenario gives reference values."""

MODEL_EQUATIONS_AFTER: dict[str, str] = {
    "rolling_resistance": "2",
    "road_terms": "2",
    "rotating_masses": "6",
    "recovery": "20",
}
"""Aspect -> the method's equation its models' equations follow in the report, in this
order (Eq. (3)-(5) refine Eq. (2); Eq. (7), (8) give the gamma of Eq. (1); the
recovery limits refine Eq. (19)-(20))."""
