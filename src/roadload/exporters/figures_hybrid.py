"""The mild hybrid's figure (issue 12): the battery's energy over the main cycle.

Drawn as the paper's time traces are (:mod:`roadload.exporters.figures`): a job's
data holds the columns :data:`roadload.exporters.figures.DRAWS` declares for it
and the cycle's phases.
"""

from __future__ import annotations

import matplotlib

from .figures import COLORS, RC, axis_label, new_figure, shade_phases, time_axis, to_svg
from .traces import trace

J_PER_KWH = 3.6e6


def battery_energy(d: dict) -> str:
    """The speed (for context) above the battery's energy E_i [kWh] at each sample, with its
    state of charge [%] of ``d["usable_kwh"]`` on the right axis."""
    with matplotlib.rc_context(RC):
        fig = new_figure(d.get("height_in", 3.0))
        ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=(1, 1.4))
        t = d["time_s"]
        trace(ax1, t, d["speed_kmh"], color=COLORS["speed"], lw=0.7)
        ax1.set_ylabel(axis_label("speed_kmh", "Speed"))
        ax1.set_ylim(bottom=0)
        trace(ax2, t, d["battery_energy_j"] / J_PER_KWH, color=COLORS["hybrid"], lw=1.1)
        ax2.set_ylabel("Battery energy $E$ [kWh]")
        full = float(d["usable_kwh"])
        ax2.axhline(full, color="#888888", lw=0.6, ls="--")
        ax2.set_ylim(0, full * 1.05)
        soc = ax2.secondary_yaxis("right", functions=(lambda e: e / full * 100.0,
                                                      lambda p: p * full / 100.0))  # fmt: skip
        soc.set_ylabel("State of charge [%]")
        shade_phases((ax1, ax2), d["phases"])
        time_axis(ax2, t)
        return to_svg(fig)
