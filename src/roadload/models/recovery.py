"""The braking-recovery models: the paper's unlimited mild hybrid, a power cap, a battery.

The aspect ``recovery`` is chosen by the fields a vehicle gives (as the road-load
coefficients choose the road terms), not by a ``model:`` key:

- ``unlimited`` (nothing given, the paper's): Eq. (19)-(20), every joule of braking
  work recovered and credited at once;
- ``capped`` (``recovery_power_kw``): the machine recovers at most P_rec dt per
  interval, credited at once by Eq. (20);
- ``battery`` (``recovery_power_kw`` and ``battery:``): what the machine recovers
  charges a battery through eta_ME; traction intervals draw on it up to the assist
  power and the traction demand; the fuel saved is what its delivery displaces
  (:mod:`roadload.equations`, (B1)), and the charge-sustaining correction (B2) books
  the energy the cycle borrowed from the battery.

Every recovery model computes the same columns (:data:`RECOVERY_COLUMNS`); the models
without a battery give its columns as 0, so the unlimited model's figures are the
paper's, bit for bit.
"""

from __future__ import annotations

from string import Template

from .. import equations as eq
from ..limits import Limit
from . import Computation, Equation, Model, Parameter, over_cycle

RECOVERY_COLUMNS = (
    "recovered_work_j",
    "fuel_saved_l",
    "battery_charge_j",
    "battery_delivery_j",
    "battery_energy_j",
    "charge_sustaining_fuel_l",
    "recovery_capped_s",
    "battery_full_s",
    "battery_empty_s",
    "assist_limited_s",
)
"""The per-interval columns a recovery model computes."""

_POWER = Limit(0, 10_000, "kW", "a 48 V machine is 10-25 kW; 10 MW is a locomotive's",
               low_inclusive=False)  # fmt: skip
P_REC = Parameter("recovery_power_kw", "Recovery power limit", "P_rec", "kW", "Eq. (B)", _POWER)
BATTERY_PARAMETERS = (
    Parameter("usable_energy_kwh", "Battery usable energy", "E_max", "kWh", "Eq. (B)",
              Limit(0, 1000, "kWh", "a 48 V mild hybrid has about 0.5 kWh; a truck's "
                    "battery 1000 kWh", low_inclusive=False)),
    Parameter("start_soc", "Battery state of charge at the start", "SOC_0", "-", "Eq. (B)",
              Limit(0, 1, "-", "a fraction of the usable energy"), 0.5),
    Parameter("assist_power_kw", "Battery assist power limit", "P_as", "kW", "Eq. (B)", _POWER),
)  # fmt: skip

_FUEL = ("vehicle:fuel_density_kg_m3", "vehicle:gcv_mj_kg", "vehicle:engine_efficiency")
_EQ20 = (
    "{$work}/1000000*1000/({vehicle:fuel_density_kg_m3}*{vehicle:gcv_mj_kg}"
    "*{vehicle:engine_efficiency}*{vehicle:driveline_efficiency})"
    "*{vehicle:recovery_efficiency}*{vehicle:driveline_efficiency}"
)
_ETA = "{vehicle:fuel_density_kg_m3}*{vehicle:gcv_mj_kg}*{vehicle:engine_efficiency}"
_CAP = "{vehicle:recovery_power_kw}*1000*{dt_s}"
_ASSIST = "{vehicle:assist_power_kw}*1000*{dt_s}"
_FULL = "{vehicle:usable_energy_kwh}*3600000"
_START = "{vehicle:start_soc}*(" + _FULL + ")"
_WANTED = "MIN(" + _ASSIST + ",{traction_work_j}/{vehicle:driveline_efficiency})"
_PREV = "{battery_energy_j@prev}"


def _t(template: str) -> str:
    """A formula template with the pieces above in place of $cap, $assist, $full, $start,
    $wanted, $prev and $eta (the spreadsheet templates' own fields are in braces)."""
    return Template(template).substitute(
        cap=_CAP, assist=_ASSIST, full=_FULL, start=_START, wanted=_WANTED, prev=_PREV, eta=_ETA
    )


def _zero(speed_kmh):
    return over_cycle(0.0, speed_kmh)


def _same(value):
    return value


def _eq20(work: str) -> Computation:
    args = (work, *_FUEL, "vehicle:driveline_efficiency", "vehicle:recovery_efficiency")
    return Computation(eq.fuel_saved_l, args, Template(_EQ20).substitute(work=work))


def _zeros(*names) -> dict[str, Computation]:
    return {n: Computation(_zero, ("speed_kmh",), "0") for n in names}


_NO_BATTERY = RECOVERY_COLUMNS[2:6] + RECOVERY_COLUMNS[7:]
_BATTERY_ARGS = ("vehicle:usable_energy_kwh", "vehicle:start_soc", "vehicle:assist_power_kw")
_DELIVERY_ARGS = ("traction_work_j", "dt_s", "battery_energy_j", "vehicle:driveline_efficiency",
                  *_BATTERY_ARGS)  # fmt: skip
_CAPPED = {
    "recovered_work_j": Computation(
        eq.recovered_work_j, ("recoverable_work_j", "dt_s", "vehicle:recovery_power_kw"),
        _t("MIN({recoverable_work_j},$cap)"),
    ),
    "recovery_capped_s": Computation(
        eq.recovery_capped_s, ("recoverable_work_j", "dt_s", "vehicle:recovery_power_kw"),
        _t("IF({recoverable_work_j}>$cap,{dt_s},0)"),
    ),
}  # fmt: skip


def _battery_computations() -> dict[str, Computation]:
    return {
        **_CAPPED,
        "battery_energy_j": Computation(
            eq.battery_energy_j,
            ("recovered_work_j", "traction_work_j", "dt_s", "vehicle:recovery_efficiency",
             "vehicle:driveline_efficiency", *_BATTERY_ARGS),
            _t("$prev+{battery_charge_j}-{battery_delivery_j}"),
            _t("$start+{battery_charge_j}-{battery_delivery_j}"),
        ),
        "battery_charge_j": Computation(
            eq.battery_charge_j,
            ("recovered_work_j", "battery_energy_j", "vehicle:recovery_efficiency",
             "vehicle:usable_energy_kwh", "vehicle:start_soc"),
            _t("MIN({recovered_work_j}*{vehicle:recovery_efficiency},$full-$prev)"),
            _t("MIN({recovered_work_j}*{vehicle:recovery_efficiency},$full-$start)"),
        ),
        "battery_delivery_j": Computation(
            eq.battery_delivery_j, _DELIVERY_ARGS, _t("MIN($wanted,$prev)"),
            _t("MIN($wanted,$start)"),
        ),
        "fuel_saved_l": Computation(
            eq.battery_fuel_saved_l, ("battery_delivery_j", "fuel_l", *_FUEL),
            _t("MIN({battery_delivery_j}/1000000*1000/($eta),{fuel_l})"),
        ),
        "charge_sustaining_fuel_l": Computation(
            eq.charge_sustaining_fuel_l, ("battery_delivery_j", "battery_charge_j", *_FUEL),
            _t("({battery_delivery_j}-{battery_charge_j})/1000000*1000/($eta)"),
        ),
        "battery_full_s": Computation(
            eq.battery_full_s,
            ("recovered_work_j", "battery_charge_j", "vehicle:recovery_efficiency", "dt_s"),
            "IF({battery_charge_j}<{recovered_work_j}*{vehicle:recovery_efficiency},{dt_s},0)",
        ),
        "battery_empty_s": Computation(
            eq.battery_empty_s, _DELIVERY_ARGS, _t("IF($prev<$wanted,{dt_s},0)"), "0",
        ),
        "assist_limited_s": Computation(
            eq.assist_limited_s, _DELIVERY_ARGS,
            _t("IF($assist<{traction_work_j}/{vehicle:driveline_efficiency},"
               "IF($assist<=$prev,{dt_s},0),0)"),
            "0",
        ),
    }  # fmt: skip


_B = (
    Equation(
        "B",
        r"E_i = E_{i-1} + \min(W_{rec,i}\,\eta_{ME},\,E_{max} - E_{i-1})"
        r" - \min(P_{as}\,dt_i,\,W^+_i/\eta_{DL},\,E_{i-1})",
        "the battery's energy after each interval, from E_0 = SOC_0 E_max: it takes in the "
        "recovered work through the conversion efficiency up to its room, and delivers up "
        "to the assist power and the traction demand.",
    ),
    Equation(
        "B1",
        r"Q_{i,s} = \dfrac{d_i\,[MJ]\cdot 1000}{\rho_{fuel}\,GCV\,\eta_{ICE}}",
        "the fuel the battery's delivery d_i displaces (it reaches the wheels as "
        "d_i \u03b7_DL, in place of the engine's work by Eq. (15)).",
    ),
    Equation(
        "B2",
        r"Q_{cs} = \dfrac{(E_0 - E_{end})\,[MJ]\cdot 1000}{\rho_{fuel}\,GCV\,\eta_{ICE}}",
        "the fuel that balances the energy the cycle borrowed from the battery "
        "(charge-sustaining correction).",
    ),
)
_CAP_EQ = Equation(
    "RC",
    r"W_{rec,i} = \min(W_{i,s},\,P_{rec}\,dt_i)",
    "the work the machine recovers: Eq. (19)'s braking work up to its power limit.",
)

RECOVERY: tuple[Model, ...] = (
    Model(
        "recovery", "unlimited", "Eq. (19)-(20): all braking work recovered, credited at once",
        "The paper's mild hybrid: no power limit and no battery.", (),
        {"recovered_work_j": Computation(_same, ("recoverable_work_j",), "{recoverable_work_j}"),
         "fuel_saved_l": _eq20("recoverable_work_j"),
         **_zeros(*_NO_BATTERY, "recovery_capped_s")},
        default=True,
    ),
    Model(
        "recovery", "capped", "W_rec = min(W_i,s, P_rec dt), credited by Eq. (20)",
        "The machine recovers at most its power limit times the interval's length.", (P_REC,),
        {**_CAPPED, "fuel_saved_l": _eq20("recovered_work_j"), **_zeros(*_NO_BATTERY)},
        (_CAP_EQ,),
    ),
    Model(
        "recovery", "battery",
        "W_rec capped by P_rec charges a battery (eta_ME); its delivery saves fuel (B1)",
        "The recovered work charges a battery up to its usable energy; traction intervals "
        "draw on it up to the assist power and the traction demand. The fuel saved is what "
        "the delivery displaces; the charge-sustaining correction books the energy borrowed.",
        (P_REC, *BATTERY_PARAMETERS), _battery_computations(), (_CAP_EQ, *_B),
        field_prefix="battery.", paths={"recovery_power_kw": "recovery_power_kw"},
    ),
)  # fmt: skip
"""The recovery models, the paper's first."""
