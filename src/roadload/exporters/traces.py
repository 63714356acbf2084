"""Min-max decimation of the figures' time traces: only the points a page can show.

:func:`decimate` keeps, in each 0.5 mm column of a figure, the lowest and the
highest point of a trace, so that the line drawn through them covers the same
extent as the full trace's; :func:`trace` plots a decimated trace.
"""

from __future__ import annotations

import numpy as np

TEXT_WIDTH_MM = 170.0
"""The A4 text width (210 mm - 2 x 20 mm margins): no axes is wider."""


COLUMN_MM = 0.5
"""Width of the columns a trace is decimated to [mm]: 340 across the text width."""
COLUMNS = round(TEXT_WIDTH_MM / COLUMN_MM)
"""Columns across a figure's full width: no axes is wider than the figure."""


def decimate(
    x: np.ndarray, y: np.ndarray, columns: int = COLUMNS, span: tuple[float, float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The points of a trace ``y(x)`` that its drawing at ``columns`` columns can show.

    Min-max decimation: ``span`` (default: x's range) is cut into
    ``columns`` equal columns, and of the points in each column only the
    lowest and the highest are kept (the first of equal lows, the last of
    equal highs), with the first and the last point, all in their order.
    Every peak and trough a column holds survives, and the line through the
    kept points covers, in each column, the same vertical extent as the full
    trace's. Of the points outside ``span`` only the nearest on each side
    are kept, to carry the line to the axes' edge; ``x`` must be sorted. A
    trace with no more than two points per column, or with a value that is
    not finite, is returned whole.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    lo, hi = (float(x[0]), float(x[-1])) if span is None else span
    if not (hi > lo and np.all(np.isfinite(y))):
        return x, y
    start, stop = np.searchsorted(x, lo, side="left"), np.searchsorted(x, hi, side="right")
    if stop - start <= 2 * columns:
        return x, y
    column = np.minimum(((x[start:stop] - lo) / (hi - lo) * columns).astype(np.int64), columns - 1)
    order = np.lexsort((y[start:stop], column))  # by column, then by value; stable
    change = column[order][1:] != column[order][:-1]
    lows, highs = order[np.r_[True, change]], order[np.r_[change, True]]
    ends = [0, stop - start - 1]
    keep = np.unique(np.r_[lows, highs, ends]) + start
    keep = np.r_[[start - 1] if start > 0 else [], keep, [stop] if stop < x.size else []]
    keep = keep.astype(np.int64)
    return x[keep], y[keep]


def trace(ax, x, y, span: tuple[float, float] | None = None, **kwargs):
    """``ax.plot`` of a trace, min-max decimated (:func:`decimate`) to the page's columns."""
    return ax.plot(*decimate(x, y, span=span), **kwargs)
