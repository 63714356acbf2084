"""The method in words: the discretisation's conventions, written once, as data.

The engine follows these rules (:mod:`roadload.engine`, :mod:`roadload.columns`);
the workbook's About sheet and the PDF's method section print them. The
equations each model brings are in :mod:`roadload.models`; the method's own are
:data:`EQUATIONS`.
"""

from __future__ import annotations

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
