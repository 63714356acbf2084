"""The mild hybrid's limits (issue 12): the columns and figures of the recovery models.

Every column here is computed by the vehicle's recovery model
(:mod:`roadload.models.recovery`): the paper's ``unlimited`` (Eq. 19-20) gives
the recoverable work itself and zeros, so with no ``recovery_power_kw`` and no
``battery`` every figure of the paper's method is as it was, to the bit.
"""

from __future__ import annotations

import numpy as np

from .records import Column, SummaryField, identity, mj, per_100km, sum_field


def _delta_mj(charge_j, delivery_j):
    """End-minus-start battery energy [MJ]: what it took in less what it gave."""
    return (charge_j - delivery_j) * 1.0e-6


def _add(a, b):
    return a + b


HYBRID_COLUMNS: tuple[Column, ...] = (
    *(
        # the mild hybrid's limits (issue 12): computed by the vehicle's recovery model
        Column(name, unit, symbol, description, equation, model="recovery", number_format=fmt)
        for name, unit, symbol, description, equation, fmt in (
            ("recovered_work_j", "J", "W_rec", "work the machine recovers, min(W_i,s, P_rec dt)",
             "Eq. (19), (RC)", "0.0"),
            ("battery_charge_j", "J", "c", "energy that enters the battery", "Eq. (B)", "0.0"),
            ("battery_delivery_j", "J", "d", "energy the battery delivers", "Eq. (B)", "0.0"),
            ("battery_energy_j", "J", "E", "battery energy at the end of the interval "
             "(its state of charge)", "Eq. (B)", "0.0"),
            ("charge_sustaining_fuel_l", "L", "Q_cs,i", "fuel that balances the energy taken "
             "from the battery, (d - c) as fuel", "Eq. (B2)", "0.000000"),
            ("recovery_capped_s", "s", "t_cap", "time the recovery power limit binds", "(RC)",
             "0.00"),
            ("battery_full_s", "s", "t_full", "time the battery is full (recovery lost)",
             "Eq. (B)", "0.00"),
            ("battery_empty_s", "s", "t_empty", "time the battery is empty (no assist)",
             "Eq. (B)", "0.00"),
            ("assist_limited_s", "s", "t_assist", "time the assist power limit binds",
             "Eq. (B)", "0.00"),
        )
    ),
)  # fmt: skip
"""The per-interval columns of the recovery models, after the paper's and the peers'."""

HYBRID_FIELDS: tuple[SummaryField, ...] = (
    # the mild hybrid's limits (issue 12)
    sum_field("recovered_work_mj", "MJ", "work the machine recovers", "Eq. (RC)",
               "recovered_work_j", mj, "SUM({sum:recovered_work_j})/1000000"),
    SummaryField(
        "battery_delta_mj", "MJ", "battery energy, end minus start", "Eq. (B)", _delta_mj,
        ("sum:battery_charge_j", "sum:battery_delivery_j"),
        "(SUM({sum:battery_charge_j})-SUM({sum:battery_delivery_j}))/1000000",
    ),
    sum_field("charge_sustaining_fuel_l", "L", "fuel that balances the battery's energy",
               "Eq. (B2)", "charge_sustaining_fuel_l", np.asarray,
               "SUM({sum:charge_sustaining_fuel_l})"),
    SummaryField(
        "cs_hybrid_fuel_l", "L", "fuel, mild hybrid, charge-sustaining", "Eq. (B2)", _add,
        ("hybrid_fuel_l", "charge_sustaining_fuel_l"),
        "{hybrid_fuel_l}+{charge_sustaining_fuel_l}",
    ),
    SummaryField(
        "cs_hybrid_fuel_l_100km", "L/100 km", "consumption, mild hybrid, charge-sustaining",
        "Eq. (17)", per_100km, ("cs_hybrid_fuel_l", "distance_km"),
        "IF({distance_km}>0,{cs_hybrid_fuel_l}*100/{distance_km},NA())",
        phrase="charge-sustaining mild-hybrid consumption",
    ),
    *(
        sum_field(name, "s", description, equation, name, identity, f"SUM({{sum:{name}}})")
        for name, description, equation in (
            ("recovery_capped_s", "time the recovery power limit binds", "(RC)"),
            ("battery_full_s", "time the battery is full", "Eq. (B)"),
            ("battery_empty_s", "time the battery is empty", "Eq. (B)"),
            ("assist_limited_s", "time the assist power limit binds", "Eq. (B)"),
        )
    ),
)  # fmt: skip
"""The summary figures of the recovery models."""
