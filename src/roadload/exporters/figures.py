"""The PDF report's figures: matplotlib (Agg) drawn to deterministic SVG.

One function per figure. Each takes a plain ``dict`` of numpy arrays and
labels (so a figure can be drawn in a worker process: the dict pickles
cheaply) and returns the SVG text. The figures follow the paper
(Sustainability 2023, 15(6), 5344):

=====================  ===========================================================
function               paper
=====================  ===========================================================
speed_accel            Figure 2: speed and acceleration vs time
speed_distance         Figure 3: speed and distance travelled vs time
work_loads             Figure 4: work of each road load per interval
work_split             Figure 5: unrecoverable vs recoverable work per interval
work_cumulative        Figure 6: cumulative work
wheel_force            Figure 10 / A1-A4: longitudinal wheel force
fuel_cumulative        Figures 11-12 / A1-A4: cumulative fuel, conventional vs hybrid
battery_energy         the mild hybrid's battery energy vs time (figures_hybrid.py)
phase_bars             the summary's per-phase consumption
study_lines            a study's fuel consumption vs its first column (Figure 20)
equation               a formula typeset with mathtext (equation_drawings.py)
=====================  ===========================================================

Axis labels take the symbol and unit of every quantity from
:data:`roadload.columns.COLUMNS` (:func:`axis_label`), so a unit is written
once. The SVG is byte-identical between runs: ``svg.hashsalt`` is fixed,
the ``Date`` metadata is left out. Text stays text (``svg.fonttype`` "none"),
in the equations too (DejaVu Serif, a system font of the report).

What makes the PDF slow is kept small here, without changing what a reader
sees: mathtext layouts and text extents are shared by every figure of the
process (:mod:`roadload.exporters.text_caches`), the equations ship drawn
(:mod:`roadload.exporters.equation_drawings`), a figure is laid out once
(:func:`to_svg`), a time trace keeps only the points its page can
show (:func:`decimate`), the white backgrounds, which paint nothing on a
white page, are left out, and so is what WeasyPrint would walk through for
nothing (:func:`compact_svg`).
"""

from __future__ import annotations

import functools
import hashlib
import io
import pickle
import re
import warnings
from collections import OrderedDict
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib.backends.backend_svg import FigureCanvasSVG  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.transforms import blended_transform_factory  # noqa: E402

from ..columns import BY_NAME  # noqa: E402
from ..heap import frozen_while_forking  # noqa: E402
from . import text_caches  # noqa: E402, F401 (importing it installs the caches)
from .svg import compact_svg  # noqa: E402
from .traces import COLUMN_MM, COLUMNS, decimate, trace  # noqa: E402, F401

TEXT_WIDTH_IN = 170 / 25.4
"""Width of every figure [in]: the A4 text width (210 mm - 2 x 20 mm margins)."""

FALLBACK_FONTS = ("Noto Sans CJK JP",)
"""Fonts after DejaVu Sans for the glyphs it lacks (Chinese, Japanese, Korean names):
fonts-noto-cjk of .ci/system-deps. Used where matplotlib knows them (its font cache
lists the fonts installed before it was built); the PDF falls back per glyph anyway."""


def _families() -> list[str]:
    from matplotlib import font_manager

    known = {f.name for f in font_manager.fontManager.ttflist}
    return ["DejaVu Sans", *(f for f in FALLBACK_FONTS if f in known)]


RC = {
    "svg.hashsalt": "roadload",
    "svg.fonttype": "none",
    "font.family": _families(),
    "font.size": 8.0,
    "axes.titlesize": 8.5,
    "axes.labelsize": 8.0,
    "xtick.labelsize": 7.5,
    "ytick.labelsize": 7.5,
    "legend.fontsize": 7.5,
    "legend.frameon": False,
    "axes.grid": True,
    "grid.color": "#d9d9d9",
    "grid.linewidth": 0.5,
    "axes.linewidth": 0.6,
    "lines.linewidth": 0.9,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "path.simplify": True,
    "path.simplify_threshold": 0.2,
    "mathtext.fontset": "dejavusans",
}
"""matplotlib settings of every figure; ``svg.hashsalt`` makes the SVG ids fixed."""

COLORS = {
    "conventional": "#1f5fa8",
    "hybrid": "#2e8b3d",
    "rolling": "#8c564b",
    "aero": "#1f77b4",
    "grade": "#9467bd",
    "inertia": "#d62728",
    "traction": "#1f5fa8",
    "recoverable": "#e07b00",
    "speed": "#1f5fa8",
    "accel": "#d62728",
    "distance": "#2e8b3d",
    "force": "#444444",
}
"""The colour of each quantity, the same in every figure of the PDF and in the workbook's
charts (which read this table): conventional blue, mild hybrid green, and so on."""
VEHICLE_COLORS = ("#1f5fa8", "#e07b00", "#2e8b3d", "#d62728", "#9467bd", "#8c564b", "#e377c2")
"""The colour of each vehicle, in the scenario's order, where a figure draws several
(a single vehicle keeps the conventional colour)."""
LINE_STYLES = ("-", "--", "-.", ":")
"""Line styles of lines that may coincide: told apart where the colours overlap."""

_SCALE = {"": 1.0, "k": 1.0e-3, "M": 1.0e-6}

# -- symbols and units ---------------------------------------------------------

_GREEK_TEX = {
    "alpha": r"\alpha",
    "gamma": r"\gamma",
    "eta": r"\eta",
    "mu": r"\mu",
    "rho": r"\rho",
    "xi": r"\xi",
    "sum": r"\Sigma",
}
GREEK_HTML = {
    "alpha": "\u03b1",
    "gamma": "\u03b3",
    "eta": "\u03b7",
    "mu": "\u03bc",
    "rho": "\u03c1",
    "xi": "\u03be",
    "sum": "\u03a3",
}
DELTA = {"dd": "d", "dt": "t"}
"""Registry symbols that are a difference over the interval (Delta d, Delta t)."""
_TOKEN = re.compile(r"([A-Za-z]+)(?:_([A-Za-z0-9,]+))?(\+)?")
_POWER = re.compile(r"(?<=[A-Za-z)])([23])(?![0-9])")


def symbol_tokens(symbol: str) -> list[tuple[str, str, str, str]]:
    """Split a registry symbol (``F_W,X``, ``sum W_r``, ``eta_ICE``) into parts.

    Each part is ``(kind, base, sub, sup)``: kind ``"word"`` for a symbol
    (``base`` a Greek name, a Delta quantity or Latin letters) or ``"text"``
    for anything between symbols (``base`` holds the text).
    """
    out, pos = [], 0
    for m in _TOKEN.finditer(symbol):
        if m.start() > pos:
            out.append(("text", symbol[pos : m.start()], "", ""))
        out.append(("word", m.group(1), m.group(2) or "", m.group(3) or ""))
        pos = m.end()
    if pos < len(symbol):
        out.append(("text", symbol[pos:], "", ""))
    return out


def symbol_tex(symbol: str) -> str:
    """A registry symbol as matplotlib mathtext (``$F_{W,X}$``); '' for no symbol."""
    if not symbol:
        return ""
    parts = []
    for kind, base, sub, sup in symbol_tokens(symbol):
        if kind == "text":
            text = base.replace(" ", r"\,")
            parts.append(text)
            continue
        if base in _GREEK_TEX:
            tex = _GREEK_TEX[base]
        elif base in DELTA:
            tex = r"\Delta " + DELTA[base]
        elif len(base) == 1:
            tex = base
        else:
            tex = r"\mathrm{" + base + "}"
        if sub:
            tex += "_{" + (sub if len(sub) == 1 else r"\mathrm{" + sub + "}") + "}"
        if sup:
            tex += "^{" + sup + "}"
        parts.append(tex)
    return "$" + "".join(parts) + "$"


def unit_text(unit: str) -> str:
    """A registry unit for print: ``m/s2`` -> ``m/s²``, ``kg/m3`` -> ``kg/m³``."""
    return _POWER.sub(lambda m: "\u00b2" if m.group(1) == "2" else "\u00b3", unit)


def axis_label(column: str, text: str, prefix: str = "") -> str:
    """``text``, the column's symbol and its unit (with an SI ``prefix``): ``Speed V [km/h]``."""
    col = BY_NAME[column]
    sym = symbol_tex(col.symbol)
    return f"{text} {sym} [{prefix}{unit_text(col.unit)}]".replace("  ", " ")


def mpl_text(text: str) -> str:
    """User text (a vehicle name) safe for matplotlib: a ``$`` must not start mathtext."""
    return str(text).replace("$", r"\$")


# -- drawing helpers -----------------------------------------------------------


def to_svg(fig: Figure) -> str:
    """The figure's SVG, laid out once.

    ``savefig`` of a figure with a layout engine draws it twice: once with
    drawing switched off, for the layout, then for real, laying it out again
    on the way. The constrained layout is computed here once, with the SVG
    renderer's text metrics as ``savefig`` would, and the engine is then
    removed, so that ``savefig`` draws once and moves nothing: the same bytes
    for about a third less drawing time.
    """
    # the white figure and axes backgrounds paint nothing on the white page
    fig.patch.set_visible(False)
    for ax in fig.axes:
        ax.patch.set_visible(False)
    engine = fig.get_layout_engine()
    if engine is not None:
        FigureCanvasSVG(fig)  # the layout measures text as the SVG will show it
        engine.execute(fig)
        fig.set_layout_engine(None)
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    return compact_svg(buf.getvalue())


def new_figure(height_in: float, **kwargs) -> Figure:
    return Figure(figsize=(TEXT_WIDTH_IN, height_in), layout="constrained", **kwargs)


def shade_phases(axes: Sequence, phases: Sequence[tuple[str, float, float]], label: bool = True):
    """Shade every other phase of a cycle and name the phases at the top of the first axes."""
    if len(phases) < 2:
        return
    for ax in axes:
        for k, (_, start, end) in enumerate(phases):
            if k % 2:
                ax.axvspan(start, end, color="#efefef", zorder=0, lw=0)
    if label:
        ax = axes[0]
        tr = blended_transform_factory(ax.transData, ax.transAxes)
        for name, start, end in phases:
            ax.text(
                (start + end) / 2,
                1.01,
                mpl_text(name),
                transform=tr,
                ha="center",
                va="bottom",
                fontsize=7,
                color="#555555",
            )


def time_axis(ax, t: np.ndarray):
    ax.set_xlim(float(t[0]), float(t[-1]))
    ax.set_xlabel(axis_label("time_s", "Time"))


DRAWS: dict[str, tuple[str, ...]] = {
    "speed_accel": ("time_s", "speed_kmh", "accel_m_s2", "grade"),
    "speed_distance": ("time_s", "speed_kmh", "distance_km"),
    "work_loads": ("time_s", "work_inertia_j", "work_rolling_j", "work_aero_j", "work_grade_j"),
    "work_split": ("time_s", "traction_work_j", "recoverable_work_j"),
    "work_cumulative": (
        "time_s",
        "traction_work_cum_j",
        "recoverable_work_cum_j",
        "work_rolling_cum_j",
        "work_aero_cum_j",
        "work_inertia_cum_j",
        "work_grade_cum_j",
    ),
    "wheel_force": ("time_s", "force_wheel_n"),
    "fuel_cumulative": ("time_s", "distance_km", "fuel_cum_l", "hybrid_fuel_cum_l"),
    "battery_energy": ("time_s", "speed_kmh", "battery_energy_j"),  # figures_hybrid.py
}
"""The columns of the per-interval table (:data:`roadload.columns.BY_NAME`) each time
trace draws: its job's data holds these (and the cycle's phases), no other column."""


# -- the figures ---------------------------------------------------------------


def speed_accel(d: dict) -> str:
    """Figure 2: speed and acceleration vs time, and the grade where the cycle has one."""
    with matplotlib.rc_context(RC):
        graded = bool(np.any(d["grade"] != 0))
        fig = new_figure(d.get("height_in", 3.2) * (1.5 if graded else 1.0))
        axes = fig.subplots(3 if graded else 2, 1, sharex=True)
        ax1, ax2 = axes[0], axes[1]
        t = d["time_s"]
        if graded:
            trace(axes[2], t, d["grade"] * 100.0, color=COLORS["grade"], lw=0.9)
            axes[2].axhline(0, color="#888888", lw=0.5)
            axes[2].set_ylabel(f"Grade {symbol_tex('p')} [%]")
        trace(ax1, t, d["speed_kmh"], color=COLORS["speed"])
        ax1.set_ylabel(axis_label("speed_kmh", "Speed"))
        ax1.set_ylim(bottom=0)
        trace(ax2, t, d["accel_m_s2"], color=COLORS["accel"], lw=0.6)
        ax2.axhline(0, color="#888888", lw=0.5)
        ax2.set_ylabel(axis_label("accel_m_s2", "Accel." if graded else "Acceleration"))
        shade_phases(tuple(axes), d["phases"])
        time_axis(axes[-1], t)
        return to_svg(fig)


def speed_distance(d: dict) -> str:
    """Figure 3: speed and distance travelled vs time (distance on the right axis)."""
    with matplotlib.rc_context(RC):
        fig = new_figure(2.4)
        ax1 = fig.subplots()
        t = d["time_s"]
        (l1,) = trace(ax1, t, d["speed_kmh"], color=COLORS["speed"], label="speed")
        ax1.set_ylabel(axis_label("speed_kmh", "Speed"), color=COLORS["speed"])
        ax1.set_ylim(bottom=0)
        ax2 = ax1.twinx()
        ax2.spines["right"].set_visible(True)
        ax2.grid(False)
        (l2,) = trace(ax2, t, d["distance_km"], color=COLORS["distance"], lw=1.4, label="distance")
        ax2.set_ylabel(axis_label("distance_km", "Distance"), color=COLORS["distance"])
        ax2.set_ylim(bottom=0)
        ax1.legend(handles=[l1, l2], loc="upper left")
        shade_phases((ax1,), d["phases"])
        time_axis(ax1, t)
        return to_svg(fig)


def work_loads(d: dict) -> str:
    """Figure 4: work of each road load per interval (inertia above, the others below)."""
    with matplotlib.rc_context(RC):
        fig = new_figure(3.4)
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        t = d["time_s"]
        k = _SCALE["k"]
        trace(ax1, t, d["work_inertia_j"] * k, color=COLORS["inertia"], lw=0.6, label="inertia")
        ax1.axhline(0, color="#888888", lw=0.5)
        ax1.set_ylabel(axis_label("work_inertia_j", "Inertia", "k"))  # one line: no legend
        trace(ax2, t, d["work_rolling_j"] * k, color=COLORS["rolling"], label="rolling resistance")
        trace(ax2, t, d["work_aero_j"] * k, color=COLORS["aero"], label="aerodynamic drag")
        if np.any(d["work_grade_j"] != 0):
            trace(ax2, t, d["work_grade_j"] * k, color=COLORS["grade"], label="grade")
            ax2.set_ylabel(f"Work of the loads [k{unit_text(BY_NAME['work_aero_j'].unit)}]")
        else:
            ax2.set_ylabel(
                f"{symbol_tex('W_r')}, {symbol_tex('W_a')} "
                f"[k{unit_text(BY_NAME['work_aero_j'].unit)}]"
            )
        ax2.legend(loc="upper left", ncols=3)
        shade_phases((ax1, ax2), d["phases"])
        time_axis(ax2, t)
        return to_svg(fig)


def work_split(d: dict) -> str:
    """Figure 5: work the powertrain supplies vs work braking could recover, per interval."""
    with matplotlib.rc_context(RC):
        fig = new_figure(2.4)
        ax = fig.subplots()
        t = d["time_s"]
        k = _SCALE["k"]
        ax.fill_between(
            *decimate(t, d["traction_work_j"] * k),
            color=COLORS["traction"],
            alpha=0.55,
            lw=0,
            label=f"unrecoverable (traction) {symbol_tex(BY_NAME['traction_work_j'].symbol)}",
        )
        ax.fill_between(
            *decimate(t, d["recoverable_work_j"] * k),
            color=COLORS["recoverable"],
            alpha=0.75,
            lw=0,
            label=f"recoverable {symbol_tex(BY_NAME['recoverable_work_j'].symbol)}",
        )
        ax.set_ylim(bottom=0)
        ax.set_ylabel(f"Work per interval [k{unit_text(BY_NAME['traction_work_j'].unit)}]")
        ax.legend(loc="upper left")
        shade_phases((ax,), d["phases"])
        time_axis(ax, t)
        return to_svg(fig)


def work_cumulative(d: dict) -> str:
    """Figure 6: cumulative traction and recoverable work, with the road loads' shares."""
    with matplotlib.rc_context(RC):
        fig = new_figure(2.7)
        ax = fig.subplots()
        t = d["time_s"]
        m = _SCALE["M"]
        series = [
            ("traction_work_cum_j", "traction (unrecoverable)", "traction", 1.6, "-"),
            ("recoverable_work_cum_j", "recoverable", "recoverable", 1.6, "-"),
            ("work_rolling_cum_j", "rolling resistance", "rolling", 0.9, "--"),
            ("work_aero_cum_j", "aerodynamic drag", "aero", 0.9, "--"),
            ("work_inertia_cum_j", "inertia (net)", "inertia", 0.9, ":"),
        ]
        if np.any(d["work_grade_cum_j"] != 0):
            series.append(("work_grade_cum_j", "grade", "grade", 0.9, "--"))
        for name, label, color, lw, ls in series:
            sym = symbol_tex(BY_NAME[name].symbol)
            trace(ax, t, d[name] * m, color=COLORS[color], lw=lw, ls=ls, label=f"{label} {sym}")
        ax.axhline(0, color="#888888", lw=0.5)
        ax.set_ylabel(f"Cumulative work [M{unit_text(BY_NAME['traction_work_cum_j'].unit)}]")
        ax.legend(loc="upper left", ncols=2)
        shade_phases((ax,), d["phases"])
        time_axis(ax, t)
        return to_svg(fig)


def wheel_force(d: dict) -> str:
    """Figure 10 / A1-A4: the longitudinal wheel force over the cycle."""
    with matplotlib.rc_context(RC):
        fig = new_figure(d.get("height_in", 2.3))
        ax = fig.subplots()
        t = d["time_s"]
        trace(ax, t, d["force_wheel_n"], color=COLORS["force"], lw=0.6)
        ax.axhline(0, color="#888888", lw=0.5)
        # a low figure (an appendix cycle's) has room for the symbol and unit only
        low = d.get("height_in", 2.3) < 2.0
        ax.set_ylabel(axis_label("force_wheel_n", "" if low else "Wheel force").strip())
        shade_phases((ax,), d["phases"])
        time_axis(ax, t)
        return to_svg(fig)


def _fuel_marks(ax, d: dict, ends: list[int]):
    """Mark the cumulative fuel at the phase ends, conventional and hybrid.

    The values go in a block just left of and above the conventional point:
    both curves only rise, so that corner holds no curve of this cycle. A
    block that would overlap the one of an earlier phase end goes below and to
    the right of its point instead (under a rising curve), or higher up.
    """
    placed: list[tuple[float, float, float]] = []  # (left, right, bottom) of each block [pt]
    points = 72.0 / ax.figure.dpi
    for i in ends:
        x = float(d["time_s"][i])
        dist = float(d["distance_km"][i])
        lines = []
        for kind, key in (("conventional", "fuel_cum_l"), ("hybrid", "hybrid_fuel_cum_l")):
            y = float(d[key][i])
            ax.plot([x], [y], marker="o", ms=3, color=COLORS[kind], zorder=5)
            if dist > 0:  # no consumption per distance before the car has moved
                lines.append((f"{y * 100.0 / dist:.2f} L/100 km ({y:.3f} L)", COLORS[kind]))
            else:
                lines.append((f"{y:.3f} L", COLORS[kind]))
        y = float(d["fuel_cum_l"][i])
        px, py = (v * points for v in ax.transData.transform((x, y)))

        def free(left: float, right: float, bottom: float) -> bool:
            return not any(left < r and l_ < right and abs(bottom - b) < 19 for l_, r, b in placed)

        # (dx, dy of the block's lower corner, ha): above-left, below-right, then higher up
        options = [(-3.0, 3.0, "right"), (3.0, -22.0, "left")]
        options += [(-3.0, 3.0 + 19.0 * n, "right") for n in range(1, 4)]
        for dx, dy, ha in options:
            left, right = (px + dx - 82, px + dx) if ha == "right" else (px + dx, px + dx + 82)
            if free(left, right, py + dy):
                break
        placed.append((left, right, py + dy))
        for k, (text, color) in enumerate(reversed(lines)):
            ax.annotate(
                text,
                (x, y),
                xytext=(dx, dy + 8.5 * k),
                textcoords="offset points",
                ha=ha,
                va="bottom",
                fontsize=6.5,
                color=color,
                bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.85},
                zorder=6,
            )


def fuel_cumulative(d: dict) -> str:
    """Figures 11-12 / A1-A4: cumulative fuel, conventional and mild hybrid.

    The phase boundaries are drawn and the values at each phase end are
    marked (cumulative litres and the consumption from the start of the
    cycle). With more than one phase, a left panel shows the first phase
    in detail, as the paper's Figure 12 does for the low-speed sequence.
    """
    with matplotlib.rc_context(RC):
        phases = d["phases"]
        t = d["time_s"]
        detail = len(phases) > 1
        fig = new_figure(d.get("height_in", 3.2))
        if detail:
            ax0, ax = fig.subplots(1, 2, width_ratios=(1, 2.6))
        else:
            ax0, ax = None, fig.subplots()
        ends = [int(np.searchsorted(t, end, side="left")) for _, _, end in phases]
        ends = [min(i, t.size - 1) for i in ends]
        conv = axis_label("fuel_cum_l", "conventional")
        hyb = axis_label("hybrid_fuel_cum_l", "mild hybrid")
        panels = [(ax, None)] + ([(ax0, phases[0][1:])] if detail else [])
        for a, span in panels:
            kw = {"span": span, "lw": 1.3}
            trace(a, t, d["fuel_cum_l"], color=COLORS["conventional"], label=conv, **kw)
            # dashed: where the hybrid recovers nothing the two curves coincide
            trace(a, t, d["hybrid_fuel_cum_l"], color=COLORS["hybrid"], ls="--", label=hyb, **kw)
            a.set_ylabel(f"Cumulative fuel [{unit_text(BY_NAME['fuel_cum_l'].unit)}]")
            a.set_xlabel(axis_label("time_s", "Time"))
        top = max(float(d["fuel_cum_l"][-1]), 1e-9)  # a cycle that burns no fuel: 0 to ~0
        ax.set_xlim(float(t[0]), float(t[-1]))
        # room above the last point for its two lines of values
        ax.set_ylim(bottom=min(0.0, float(d["hybrid_fuel_cum_l"].min())), top=top / 0.8)
        for _, _, end in phases[:-1]:
            ax.axvline(end, color="#999999", lw=0.6, ls="--")
        shade_phases((ax,), phases)
        _fuel_marks(ax, d, ends)
        # below the axes: the values at the phase ends may be anywhere inside them
        fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=2)
        if detail:
            _, start, end = phases[0]
            i = ends[0]
            ax0.set_xlim(start, end)
            ax0.set_ylim(bottom=0, top=max(float(d["fuel_cum_l"][i]), 1e-9) / 0.75)
            ax0.set_title(f"detail: phase {mpl_text(phases[0][0])}", fontsize=7.5)
            _fuel_marks(ax0, d, [i])
        return to_svg(fig)


@functools.cache
def figure_functions() -> dict[str, Callable[[dict], str]]:
    """Every figure function by name (what a job names); the charts of summary
    figures are in :mod:`roadload.exporters.figures_studies`."""
    from . import figures_studies as charts
    from .equation_drawings import equation
    from .figures_hybrid import battery_energy

    return {
        f.__name__: f
        for f in (
            speed_accel,
            speed_distance,
            work_loads,
            work_split,
            work_cumulative,
            wheel_force,
            fuel_cumulative,
            battery_energy,
            charts.phase_bars,
            charts.study_lines,
            charts.study_sweep,
            charts.study_series,
            charts.variants_overlay,
            equation,
        )
    }


def draw(job: tuple[str, dict]) -> str:
    """Draw one job ``(figure name, data)`` to SVG text. matplotlib's warning (to stderr)
    that its font lacks a character is dropped: the PDF names it if no font has it."""
    name, data = job
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", r"Glyph \d+ .* missing from font", UserWarning)
        return figure_functions()[name](data)


def draw_all(jobs: Sequence[tuple[str, dict]], workers: int = 1) -> list[str]:
    """Draw every job, in order; with ``workers > 1`` in that many processes.

    Worker processes are forked (a forked worker needs no ``__main__`` guard
    in the calling script, and starts in milliseconds); where fork is not
    available the jobs are drawn here, one after the other. The equations
    are always taken here, before the workers are forked: their cache
    (:func:`~roadload.exporters.equation_drawings.equation_svg`) then lasts
    from one report to the next, and an equation that was not shipped drawn
    is parsed once, not once per worker. The SVG does not
    depend on the process that drew it, so the result is the same either way;
    a job this process drew before (the same name and data) is not drawn again
    (:data:`DRAWN_KEEP`).
    """
    import multiprocessing

    keys = [_job_key(j) for j in jobs]
    out = [_DRAWN.get(k, "") for k in keys]  # drawn before in this process: the same SVG
    todo = [i for i, svg in enumerate(out) if not svg]
    if workers <= 1 or len(todo) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        for i in todo:
            out[i] = draw(jobs[i])
    else:
        _draw_forked(jobs, todo, out, workers)
    for i in todo:
        _keep(keys[i], out[i])
    return out


def _draw_forked(jobs, todo: list[int], out: list[str], workers: int) -> None:
    import multiprocessing

    here = [i for i in todo if jobs[i][0] == "equation"]
    there = [i for i in todo if jobs[i][0] != "equation"]
    # the longest jobs first, so that neither worker is left with a long one at the end
    there.sort(key=lambda i: _COST.get(jobs[i][0], 1.0), reverse=True)
    ctx = multiprocessing.get_context("fork")
    for i in here:
        out[i] = draw(jobs[i])
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        # the workers are forked at the first job
        with frozen_while_forking():
            drawn = pool.map(draw, [jobs[i] for i in there], chunksize=1)
        for i, svg in zip(there, drawn, strict=True):
            out[i] = svg


DRAWN_KEEP = 64
"""Figures kept, by their job, for the next report of this process (a batch's reports share
their cycles: the trace of WLTC, the paper's car on it...): about 0.1-0.3 MB each."""
_DRAWN: OrderedDict[bytes, str] = OrderedDict()


def _job_key(job: tuple[str, dict]) -> bytes:
    """A job's digest: equal jobs (name, data: numbers, arrays, text) give equal SVG."""
    return hashlib.sha256(pickle.dumps(job, protocol=5)).digest()


def _keep(key: bytes, svg: str) -> None:
    _DRAWN[key] = svg
    _DRAWN.move_to_end(key)
    while len(_DRAWN) > DRAWN_KEEP:
        _DRAWN.popitem(last=False)


_COST = {
    "fuel_cumulative": 4.0,
    "work_loads": 4.0,
    "speed_accel": 3.5,
    "work_cumulative": 3.5,
    "phase_bars": 3.0,
    "speed_distance": 3.0,
    "work_split": 3.0,
    "wheel_force": 2.0,
    "battery_energy": 2.5,
    "study_lines": 2.0,
    "study_sweep": 2.0,
    "study_series": 2.5,
    "variants_overlay": 5.0,
}
"""Relative drawing time of each figure (measured), to schedule the long ones first."""
