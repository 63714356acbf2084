"""The report's charts of summary figures: per-phase bars and the studies' figures.

Drawn as :mod:`roadload.exporters.figures` draws the time traces (same style,
same deterministic SVG); :func:`roadload.exporters.figures.draw` dispatches to
them by name. Each declares the summary fields it draws in :data:`DRAWS`.
"""

from __future__ import annotations

import matplotlib
import numpy as np
from matplotlib.patches import Patch

from .figures import (
    COLORS,
    LINE_STYLES,
    RC,
    VEHICLE_COLORS,
    mpl_text,
    new_figure,
    shade_phases,
    time_axis,
    to_svg,
    trace,
    unit_text,
)

DRAWS: dict[str, tuple[str, ...]] = {
    "phase_bars": ("fuel_l_100km", "hybrid_fuel_l_100km"),
    "study_lines": ("fuel_l_100km", "hybrid_fuel_l_100km"),
    "study_sweep": ("fuel_l_100km", "hybrid_fuel_l_100km"),
    "study_series": (),
    "variants_overlay": (),
}
"""Summary fields (:data:`roadload.columns.SUMMARY_FIELDS`) each chart draws; a study
series draws the signals its job names."""


def phase_bars(d: dict) -> str:
    """Consumption per phase and over the whole cycle, one panel per cycle.

    Bars are grouped by phase; each vehicle has a colour, the conventional
    bar is solid and the mild hybrid's hatched beside it.
    """
    with matplotlib.rc_context(RC):
        panels = d["panels"]
        ncols = 1 if len(panels) == 1 else 2
        nrows = (len(panels) + ncols - 1) // ncols
        fig = new_figure(1.65 * nrows + 0.4)
        axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False).ravel())
        vehicles = d["vehicles"]
        nv = len(vehicles)
        width = 0.8 / (2 * nv)
        unit = unit_text("L/100 km")
        for ax, panel in zip(axes, panels, strict=False):
            groups = panel["groups"]
            x = np.arange(len(groups))
            for k in range(nv):
                conv = np.asarray(panel["conventional"][k], dtype=float)
                hyb = np.asarray(panel["hybrid"][k], dtype=float)
                off = (2 * k - nv) * width + width / 2
                color = VEHICLE_COLORS[k % len(VEHICLE_COLORS)]
                ax.bar(x + off, conv, width, color=color, lw=0)
                ax.bar(
                    x + off + width,
                    hyb,
                    width,
                    color="white",
                    edgecolor=color,
                    hatch="/////",
                    lw=0.6,
                )
            ax.set_xticks(x, [mpl_text(g).replace(" ", "\n") for g in groups], fontsize=6.5)
            ax.set_title(mpl_text(panel["title"]), loc="left")
            ax.set_ylabel(f"Consumption [{unit}]")
            ax.grid(axis="x", visible=False)
        for ax in axes[len(panels) :]:
            ax.set_visible(False)
        handles = [
            Patch(color=VEHICLE_COLORS[k % len(VEHICLE_COLORS)], label=v)
            for k, v in enumerate(mpl_text(v) for v in vehicles)
        ]
        handles += [
            Patch(facecolor="#777777", label="conventional"),
            Patch(facecolor="white", edgecolor="#777777", hatch="/////", label="mild hybrid"),
        ]
        fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 3))
        return to_svg(fig)


def study_lines(d: dict) -> str:
    """A study's consumption columns vs its first column, with the solution marked."""
    with matplotlib.rc_context(RC):
        fig = new_figure(2.8)
        ax = fig.subplots()
        x = np.asarray(d["x"], dtype=float)
        for name, label, color in (
            ("fuel_l_100km", "conventional", COLORS["conventional"]),
            ("hybrid_fuel_l_100km", "mild hybrid", COLORS["hybrid"]),
        ):
            if name in d["y"]:
                ax.plot(x, d["y"][name], marker="o", ms=2.5, color=color, label=label)
        for level in d.get("levels", []):
            ax.axhline(level["value"], color="#777777", lw=0.7, ls=":")
            ax.annotate(
                mpl_text(level["label"]),
                (float(x.min()), level["value"]),
                xytext=(2, 2),
                textcoords="offset points",
                fontsize=6.5,
                color="#555555",
            )
        solution = d.get("solution")
        if solution is not None:
            ax.axvline(solution, color="#d62728", lw=1.0, ls="--", label="solution")
            ax.annotate(
                f"{solution:g}",
                (solution, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, -10),
                textcoords="offset points",
                color="#d62728",
                fontsize=7,
            )
        ax.set_xlabel(mpl_text(d["xlabel"]))
        ax.set_ylabel(f"Consumption [{unit_text('L/100 km')}]")
        ax.legend(loc="best")
        return to_svg(fig)


def study_sweep(d: dict) -> str:
    """Consumption against a swept field, one pair of lines per vehicle and cycle."""
    with matplotlib.rc_context(RC):
        fig = new_figure(2.8)
        ax = fig.subplots()
        for k, group in enumerate(d["groups"]):
            color = VEHICLE_COLORS[k % len(VEHICLE_COLORS)]
            x = np.asarray(group["x"], dtype=float)
            label = mpl_text(group["label"]) if len(d["groups"]) > 1 else ""
            ax.plot(
                x,
                group["conventional"],
                marker="o",
                ms=2.5,
                color=color,
                label=(label + " conventional").strip(),
            )
            ax.plot(
                x,
                group["hybrid"],
                marker="s",
                ms=2.5,
                ls="--",
                color=color,
                label=(label + " mild hybrid").strip(),
            )
        ax.set_xlabel(mpl_text(d["xlabel"]))
        ax.set_ylabel(f"Consumption [{unit_text('L/100 km')}]")
        fig.legend(loc="outside lower center", ncols=2, fontsize=6.5)
        return to_svg(fig)


def study_series(d: dict) -> str:
    """Signals over time, one line each (the paper's Figures 10 and 15-18).

    With two lines or more, a lower panel draws each line minus the first: lines
    that coincide above are told apart there.
    """
    with matplotlib.rc_context(RC):
        lines = d["lines"]
        diff = len(lines) > 1
        fig = new_figure(3.3 if diff else 2.4)
        if diff:
            ax, axd = fig.subplots(2, 1, sharex=True, height_ratios=(2.2, 1.0))
        else:
            ax, axd = fig.subplots(), None
        t = np.asarray(d["t"], dtype=float)
        first = np.asarray(lines[0]["y"], dtype=float)
        for k, line in enumerate(lines):
            color = VEHICLE_COLORS[k % len(VEHICLE_COLORS)]
            ls = LINE_STYLES[k % len(LINE_STYLES)]
            trace(ax, t, line["y"], lw=0.8, ls=ls, color=color, label=mpl_text(line["label"]))
            if axd is not None and k:
                y = np.asarray(line["y"], dtype=float) - first
                trace(axd, t, y, lw=0.8, ls=ls, color=color)
        # built by axis_label: mathtext on purpose, not user text; a long one on two lines
        ax.set_ylabel(wrap_label(d["ylabel"]))
        if axd is not None:
            axd.axhline(0, color="#888888", lw=0.5)
            axd.set_ylabel(f"minus first\n{d['ylabel'][d['ylabel'].rfind('[') :]}")
        time_axis(axd if axd is not None else ax, t)
        fig.legend(loc="outside lower center", ncols=min(len(lines), 3), fontsize=6.5)
        return to_svg(fig)


def wrap_label(label: str, width: int = 28) -> str:
    """An axis label on two lines when it is longer than the axis can hold."""
    if len(label) <= width or ", " not in label:
        return label
    head, _, tail = label.partition(", ")
    return f"{head},\n{tail}"


def variants_overlay(d: dict) -> str:
    """Every vehicle on the main cycle: cumulative fuel, wheel force, force minus baseline's."""
    with matplotlib.rc_context(RC):
        fig = new_figure(5.2)
        ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True, height_ratios=(1.3, 1.0, 0.8))
        t = np.asarray(d["t"], dtype=float)
        base = next((ln for ln in d["lines"] if ln.get("baseline")), d["lines"][0])
        for k, line in enumerate(d["lines"]):
            color = VEHICLE_COLORS[k % len(VEHICLE_COLORS)]
            label = mpl_text(line["label"])
            trace(ax1, t, line["fuel_cum_l"], color=color, lw=1.1, label=label)
            trace(ax1, t, line["hybrid_fuel_cum_l"], color=color, lw=1.1, ls="--")
            ls = LINE_STYLES[k % len(LINE_STYLES)]
            if line is base:
                trace(ax2, t, line["force_wheel_n"], color=color, lw=0.6)
            diff = np.asarray(line["force_wheel_n"]) - np.asarray(base["force_wheel_n"])
            trace(ax3, t, diff, color=color, lw=0.7, ls=ls)
        ax1.set_ylabel(f"Cumulative fuel [{unit_text('L')}]")
        ax2.set_ylabel("Baseline's wheel force\n" + f"[{unit_text('N')}]")
        ax3.set_ylabel(f"Minus baseline [{unit_text('N')}]")
        ax2.axhline(0, color="#888888", lw=0.5)
        ax3.axhline(0, color="#888888", lw=0.5)
        shade_phases((ax1, ax2, ax3), d["phases"])
        time_axis(ax3, t)
        handles, labels = ax1.get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 2))
        return to_svg(fig)
