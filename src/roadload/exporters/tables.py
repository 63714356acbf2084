"""CSV and JSON tables: the per-interval tables and the summaries."""

from __future__ import annotations

import json
import math
import multiprocessing
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import orjson
import pandas as pd

from ..heap import frozen_while_forking
from ..naming import safe_name
from ..output import atomic_write_text, staged_file
from ..run import ScenarioResult
from .notes import cycle_record


def _pandas_csv(df: pd.DataFrame) -> str:
    return df.to_csv(index=False, lineterminator="\n")


def _quoted(text: str) -> str:
    """A cell as the csv module's QUOTE_MINIMAL writes it with a "\\n" line end."""
    if any(c in text for c in ',"\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


REPR_BELOW = 1e-4
"""orjson writes a float as Python's ``repr`` does (the shortest text that reads back to
the same double; exponent form from 1e16 up) except below this magnitude, where it keeps
the positional form (``0.00001`` for ``1e-05``): such cells, and NaN (an empty cell) and
infinities, are written by ``repr``. Checked on 79 million floats (every bit pattern,
decimals, integers, the neighbours of each threshold): tests/test_tables.py keeps a sample."""


def _odd(values: np.ndarray) -> np.ndarray:
    """Where orjson's text of a float differs from ``repr``'s (see :data:`REPR_BELOW`)."""
    with np.errstate(invalid="ignore"):
        return ~np.isfinite(values) | ((np.abs(values) < REPR_BELOW) & (values != 0))


def _float_rows(matrix: np.ndarray) -> list[str]:
    """The rows of a block of float columns (2-D, C-contiguous float64), each row's cells
    ``repr`` of its values joined by commas (NaN: an empty cell). orjson writes the whole
    block in one call (``[[a,b],[c,d]]``); the few cells it writes otherwise than ``repr``
    are written again by ``repr`` (see :data:`REPR_BELOW`)."""
    odd = _odd(matrix)
    text = orjson.dumps(matrix, option=orjson.OPT_SERIALIZE_NUMPY).decode("ascii")
    rows = text[2:-2].split("],[")  # orjson's cells hold no comma: "null" for NaN
    at, cells = -1, []
    rows_i, columns_j = np.nonzero(odd)  # row by row
    for i, j, v in zip(rows_i.tolist(), columns_j.tolist(), matrix[odd].tolist(), strict=True):
        if i != at:
            if at >= 0:
                rows[at] = ",".join(cells)
            at, cells = i, rows[i].split(",")
        cells[j] = "" if v != v else repr(v)
    if at >= 0:
        rows[at] = ",".join(cells)
    return rows


def _is_float(dtype) -> bool:
    return isinstance(dtype, np.dtype) and dtype.kind == "f"


def _cells(column: pd.Series) -> list[str] | None:
    """A column's cells as ``DataFrame.to_csv`` writes them, or None for values that only
    pandas writes right (integer, categorical and text columns; floats: :func:`_float_rows`)."""
    dtype = column.dtype
    if isinstance(dtype, np.dtype) and dtype.kind in "iu":
        return list(map(repr, column.to_numpy().tolist()))
    if isinstance(dtype, pd.CategoricalDtype):
        cells = _text_cells(list(dtype.categories))
        if cells is None:
            return None
        lookup = np.array([*cells, ""], dtype=object)  # code -1 (missing) is the last
        return lookup[column.cat.codes.to_numpy()].tolist()
    if isinstance(dtype, np.dtype) and dtype.kind == "O":
        return _text_cells(column.tolist())
    return None


def _text_cells(values: list) -> list[str] | None:
    """Text cells quoted as the csv module quotes them; None where pandas must decide."""
    if not all(v is None or v != v or (isinstance(v, str) and "\r" not in v) for v in values):
        return None  # a carriage return is quoted or not by Python version: pandas decides
    return ["" if v is None or v != v else _quoted(v) for v in values]


CSV_CHUNK_ROWS = 20_000
"""Rows formatted at a time: memory for the text stays a few MB, whatever the table's length
(a 1,000,000-row table formatted whole held 4.5 GB of cell strings)."""


def _fast(df: pd.DataFrame) -> bool:
    """Whether this module's writer handles the table's shape and dtypes (else pandas writes
    it; a text column's values are checked as its cells are made)."""
    if len(df.columns) < 2 or not df.columns.is_unique:
        return False
    if not all(isinstance(n, str) for n in df.columns):
        return False
    for dtype in df.dtypes:
        if isinstance(dtype, pd.CategoricalDtype):
            if _text_cells(list(dtype.categories)) is None:
                return False
        elif not (isinstance(dtype, np.dtype) and dtype.kind in "fiuO"):
            return False
    return True


def csv_header(df: pd.DataFrame) -> str:
    """The header line of a table's CSV (see :func:`csv_chunks`)."""
    if not _fast(df):
        return _pandas_csv(df.iloc[:0])
    return ",".join(_quoted(n) for n in df.columns) + "\n"


def csv_body(part: pd.DataFrame) -> str:
    """The CSV lines of some rows of a table, without the header (see :func:`csv_chunks`)."""
    if len(part) == 0 or not _fast(part):
        return _pandas_csv(part).split("\n", 1)[1]
    return _body(part)


def _body(part: pd.DataFrame) -> str:
    dtypes = list(part.dtypes)
    segments: list[list[str]] = []  # the rows of a run of float columns, or one column's cells
    i = 0
    while i < len(dtypes):
        j = i
        while j < len(dtypes) and _is_float(dtypes[j]):
            j += 1
        if j > i:
            block = part.iloc[:, i:j].to_numpy(dtype=np.float64)
            segments.append(_float_rows(np.ascontiguousarray(block)))
            i = j
            continue
        cells = _cells(part.iloc[:, i])
        if cells is None:  # a value that only pandas writes right
            return _pandas_csv(part).split("\n", 1)[1]
        segments.append(cells)
        i += 1
    rows = segments[0] if len(segments) == 1 else map(",".join, zip(*segments, strict=True))
    return "\n".join(rows) + "\n"


def csv_chunks(df: pd.DataFrame) -> Iterator[str]:
    """A table's CSV text in pieces of at most :data:`CSV_CHUNK_ROWS` rows (header first).

    Joined, byte for byte what ``df.to_csv(index=False, lineterminator="\\n")``
    writes (repr-precision floats, round-trip exact; empty cells for missing
    values), about ten times as fast: pandas converts every float through
    ``astype(str)``, which is most of the time of writing a per-interval table;
    here orjson writes the floats (see :data:`REPR_BELOW`). A column of any other
    dtype (or a table of one column, where the csv module quotes an empty cell) is
    left to pandas.
    """
    if not _fast(df):
        yield _pandas_csv(df)
        return
    yield csv_header(df)
    for start in range(0, len(df), CSV_CHUNK_ROWS):
        yield _body(df.iloc[start : start + CSV_CHUNK_ROWS])


def csv_text(df: pd.DataFrame) -> str:
    """A table as written to CSV (see :func:`csv_chunks`; exporters that embed CSV use this)."""
    return "".join(csv_chunks(df))


def write_csv(path: Path, df: pd.DataFrame) -> None:
    """Write a table as :func:`csv_text`, a chunk at a time, atomically."""
    with staged_file(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as fh:
        for chunk in csv_chunks(df):
            fh.write(chunk)


def _clean(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _records(df: pd.DataFrame) -> list[dict]:
    return [_jsonable(row) for row in df.to_dict(orient="records")]


def table_path(folder: Path, vehicle_id: str, cycle_name: str) -> Path:
    return folder / safe_name(vehicle_id) / f"{safe_name(cycle_name)}.csv"


WORKERS = 2
"""Processes writing a scenario's per-interval tables (forked from this one; formatting
the floats is most of the time of a CSV run). 1 inside a pool's worker or a cluster's task,
which are the parallelism already (:meth:`~roadload.formats.OutputFormat.run_in_one_process`)."""
PARALLEL_MIN_CELLS = 2_000_000
"""Below this many cells a scenario's tables are written here: forking costs more."""


_FORKED: tuple = ()
"""What the forked writers read: (result, folder) or (table,): inherited, never sent."""


def _write_short(key: tuple[str, str]) -> None:
    result, folder = _FORKED
    write_csv(table_path(folder, *key), result.tables[key])


def _format_rows(start: int) -> bytes:
    (table,) = _FORKED
    return csv_body(table.iloc[start : start + CSV_CHUNK_ROWS]).encode("utf-8")


def _forked_map(function, items, shared: tuple, workers: int):
    """``map(function, items)`` in forked processes that inherit ``shared`` (in order)."""
    global _FORKED
    ctx = multiprocessing.get_context("fork")
    _FORKED = shared
    try:
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            with frozen_while_forking():
                yield from pool.map(function, items, chunksize=8 if len(items) > 64 else 1)
    finally:
        _FORKED = ()


def write_interval_tables(result: ScenarioResult, folder: Path) -> list[Path]:
    """``<vehicle>/<cycle>.csv`` of every vehicle and cycle; in :data:`WORKERS` forked
    processes when the tables are large (the same bytes either way)."""
    keys = list(result.tables)
    samples = {name: facts.samples for name, facts in result.cycle_facts.items()}
    cells = sum(samples.get(c, 0) for _, c in keys) * len(result.summary.columns)
    parallel = (
        WORKERS > 1
        and cells >= PARALLEL_MIN_CELLS
        and "fork" in multiprocessing.get_all_start_methods()
    )
    paths = [table_path(folder, v, c) for v, c in keys]
    if not parallel:
        for key, path in zip(keys, paths, strict=True):
            write_csv(path, result.tables[key])
        return paths
    short = [k for k in keys if samples.get(k[1], 0) <= 2 * CSV_CHUNK_ROWS]
    for _ in _forked_map(_write_short, short, (result, folder), WORKERS):
        pass  # each worker writes its tables' files itself
    for key, path in zip(keys, paths, strict=True):
        if key in short:
            continue
        table = result.tables[key]  # a long table: its rows formatted in the workers
        starts = list(range(0, len(table), CSV_CHUNK_ROWS))
        with staged_file(path) as tmp, open(tmp, "wb") as fh:
            fh.write(csv_header(table).encode("utf-8"))
            for data in _forked_map(_format_rows, starts, (table,), WORKERS):
                fh.write(data)  # encoded in the worker too
    return paths


def write_tables(result: ScenarioResult, folder: Path, context: dict) -> list[Path]:
    """summary.csv, summary_phases.csv, summary.json and <vehicle>/<cycle>.csv; combined.csv
    where the run has combined figures."""
    written = write_interval_tables(result, folder)
    for name, df in (("summary.csv", result.summary), ("summary_phases.csv", result.phases)):
        write_csv(folder / name, df)
        written.append(folder / name)
    combined = result.combined  # per vehicle, where the scenario has FTP-75 and HWFET or
    if not combined.empty:  # a combined: weighting (roadload.combined); else no file
        write_csv(folder / "combined.csv", combined)
        written.append(folder / "combined.csv")
    doc = {
        "scenario": result.scenario.id,
        "title": result.scenario.title,
        "tool": {"name": "roadload", "version": context["version"]},
        "built": context["build_time"].isoformat(),
        "inputs": [{"file": i["file"], "sha256": i["sha256"]} for i in context["inputs"]],
        "summary": _records(result.summary),
        "phases": _records(result.phases),
        # what each cycle's trace holds, so that a unit slip shows (a 3 km WLTC)
        "cycles": {name: _jsonable(cycle_record(result, name)) for name in result.cycle_facts},
        "warnings": [_jsonable(w.as_dict()) for w in result.warnings],
        "failed_studies": [_jsonable(f.as_dict()) for f in result.failed_studies],
        # files of other formats in the report folder older than this run's inputs
        "stale": _jsonable(list(context.get("stale", []))),
    }
    if not combined.empty:
        doc["combined"] = _records(combined)
    path = folder / "summary.json"
    atomic_write_text(path, json.dumps(doc, indent=2, ensure_ascii=False, allow_nan=False) + "\n")
    written.append(path)
    for study in result.studies:
        # names built by appending: an id like "mass.v1" must not lose its ".v1"
        name = safe_name(study.id)
        studies = folder / "studies"
        write_csv(studies / f"{name}.csv", study.table)
        # the JSON holds the study's details and, like the CSV, every row
        payload = {**_jsonable(study.to_json()), "rows": _records(study.table)}
        text = json.dumps(payload, indent=2, ensure_ascii=False) + "\n"
        atomic_write_text(studies / f"{name}.json", text)
        written += [studies / f"{name}.csv", studies / f"{name}.json"]
        if study.series is not None:
            write_csv(studies / f"{name}_series.csv", study.series)
            written.append(studies / f"{name}_series.csv")
    return written


def _jsonable(value):
    """Plain JSON types (numpy scalars and NaN as numbers and null)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "item"):
        value = value.item()
    return _clean(value)
