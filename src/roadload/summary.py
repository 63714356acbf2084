"""Totals of the per-interval table: per cycle and per phase (Eq. 17, 18)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .columns import (
    REFERENCE_FIELDS,
    ROW_AGGREGATES,
    ROW_COLUMNS,
    SUM_COLUMNS,
    SUMMARY_FIELDS,
    aggregate,
)
from .schema import Reference

SUMMARY_COLUMNS = ("scenario", "vehicle", "cycle", *(f.name for f in SUMMARY_FIELDS))
PHASE_COLUMNS = (
    "scenario",
    "vehicle",
    "cycle",
    "phase",
    "start_s",
    "end_s",
    *(f.name for f in SUMMARY_FIELDS),
)
REFERENCE_COLUMNS = tuple(f.name for f in REFERENCE_FIELDS)


def figures_from_sums(sums: dict, others) -> dict:
    """Summary figures from the column sums of :data:`SUM_COLUMNS`: a loop over the fields.

    ``others`` holds the other aggregates of the rows (:data:`ROW_AGGREGATES`:
    ``max:force_wheel_n``, ``p95:wheel_power_kw``, ...) by key; an array or a
    number instead is the largest wheel force alone (the other figures of the
    rows are then NaN). Each :class:`~roadload.columns.SummaryField` computes
    its figure from these and the figures before it. Values may be floats (one
    run) or arrays (a sweep): the same arithmetic serves both, so a sweep's rows
    equal single runs.
    """
    if not isinstance(others, dict):
        others = {"max:force_wheel_n": others}
    scope = {f"sum:{name}": value for name, value in sums.items()}
    nan = np.full(np.shape(others["max:force_wheel_n"]), np.nan)
    scope |= {key: others.get(key, nan) for key in ROW_AGGREGATES}
    out: dict = {}
    for f in SUMMARY_FIELDS:
        out[f.name] = f.function(*(scope[a] if ":" in a else out[a] for a in f.args))
    if np.ndim(out["fuel_l"]) == 0:
        return {k: float(v) for k, v in out.items()}
    shape = np.shape(out["fuel_l"])
    return {k: np.broadcast_to(np.asarray(v, dtype=float), shape) for k, v in out.items()}


def totals(table: pd.DataFrame) -> dict[str, float]:
    """Summary figures of a per-interval table (or of a slice of its rows)."""
    return _totals({c: table[c].to_numpy() for c in ROW_COLUMNS})


def _totals(columns: dict[str, np.ndarray], rows=slice(None)) -> dict[str, float]:
    """Summary figures of some rows of the columns (numpy's pairwise sums, as pandas')."""
    sums = {c: float(columns[c][rows].sum()) for c in SUM_COLUMNS}
    others = {k: float(aggregate(k, columns[k.partition(":")[2]][rows])) for k in ROW_AGGREGATES}
    return figures_from_sums(sums, others)


def reference_figures(figures: dict, reference: Reference | None) -> dict:
    """Eq. (18) against a reference value, and this tool against the source's published
    value for the same method, where the scenario gives them (NaN or "" where not)."""
    out: dict = {f.name: (float("nan") if f.unit else "") for f in REFERENCE_FIELDS}
    if reference is None:
        return out
    # a field without a function is the reference's attribute of that name (the
    # ``reference_`` prefix aside): a value or a text the scenario gives, or None
    given = {
        f.name: getattr(reference, f.name.removeprefix("reference_"))
        for f in REFERENCE_FIELDS
        if f.function is None
    }
    out |= {k: v for k, v in given.items() if v is not None}
    scope = {**figures, **{k: v for k, v in given.items() if v is not None}}
    for f in REFERENCE_FIELDS:
        if f.function is not None and all(a in scope for a in f.args):
            out[f.name] = f.function(*(scope[a] for a in f.args))
    return out


def phase_totals(table: pd.DataFrame, phases) -> list[dict]:
    """Summary figures per phase; the phases' distances and fuels add to the cycle's."""
    columns = {c: table[c].to_numpy() for c in ROW_COLUMNS}
    codes = table["phase"].cat.codes.to_numpy()
    # a cycle's phases follow each other in time, so each holds a run of rows (a slice,
    # summed as pandas sums the rows a mask picks: the same bits, without the copies)
    in_order = bool(np.all(np.diff(codes) >= 0))
    rows = []
    for k, ph in enumerate(phases):
        if in_order:
            rows_of = slice(
                int(np.searchsorted(codes, k, "left")), int(np.searchsorted(codes, k, "right"))
            )
        else:
            rows_of = codes == k
        figures = _totals(columns, rows_of)
        rows.append({"phase": ph.name, "start_s": ph.start_s, "end_s": ph.end_s, **figures})
    return rows
