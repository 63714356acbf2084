"""A cycle file's table: the rows of a CSV file or an .xlsx sheet, as float columns.

:func:`read_table` streams the rows (a CSV file's delimiter is found from its
header line), checks the header (:func:`~roadload.cycles.header.header_columns`)
and keeps only the numbers of the columns used. A plain numeric CSV file is read
by numpy (:func:`_fast_csv`); any other file cell by cell (:func:`_parse_rows`),
which reports the exact row and cell of a bad value.
"""

from __future__ import annotations

import contextlib
import csv
import itertools
import math
import warnings
import zipfile
from array import array
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CycleError
from ..inputs import check_regular_file, excerpt, quoted
from .header import OUTSIDE, HeaderColumns, header_columns
from .trace import MAX_SAMPLES_CEILING

MAX_XLSX_PART_BYTES = 20_000_000
"""Largest unpacked size of an .xlsx part other than a sheet (shared strings, styles...):
openpyxl reads those whole, so a small zip must not unpack to gigabytes."""


@dataclass(frozen=True)
class Table:
    """The used columns of a cycle file's data rows (see :func:`read_table`)."""

    columns: HeaderColumns
    data: dict[str, np.ndarray]
    """Used column -> its values, in the order of :attr:`HeaderColumns.index`."""
    rownums: np.ndarray
    """The row (a CSV file's line) number of every data row."""


def read_table(
    path: Path, opened: Path, sheet: str | None, ignore: Sequence[str], max_samples: int, show: bool
) -> Table:
    """The used columns of a .csv file or an .xlsx sheet, at most ``max_samples`` rows.

    ``path`` is the file as named (for errors), ``opened`` the checked regular file
    to read (:func:`roadload.inputs.check_regular_file`). With ``show=False`` no
    error quotes the file's text.
    """
    suffix = path.suffix.lower()
    if suffix == ".csv":
        rows = _csv_rows(path, opened)
    else:
        rows = _xlsx_rows(path, opened, sheet, show)
    with contextlib.closing(rows):
        delimiter, header = next(rows)
        cols = header_columns(header, path, list(ignore), show)
        fast = _fast_csv(opened, delimiter, cols, max_samples) if suffix == ".csv" else None
        if fast is not None:
            data, rownums = fast
        else:
            data, rownums = _parse_rows(
                rows, cols, path, max_samples, delimiter not in (",", None), show
            )
    return Table(cols, data, rownums)


def _blank(cell) -> bool:
    return cell is None or (isinstance(cell, str) and not cell.strip())


def _parse_rows(
    rows: Iterable[tuple[int, Sequence]],
    cols: HeaderColumns,
    path: Path,
    max_samples: int,
    decimal_comma: bool,
    show: bool,
):
    """The used columns of the data rows as float arrays, and the rows' line numbers.

    Only the numbers are kept (8 bytes a cell), and reading stops at
    ``max_samples`` rows: memory follows what is kept, not the file's size.
    """
    names = list(cols.index)
    index = list(cols.index.values())
    data = [array("d") for _ in names]
    rownums = array("q")
    width = cols.width
    for rownum, cells in rows:
        if len(rownums) >= max_samples:
            raise CycleError(
                path,
                f"row {rownum}",
                f"more than {max_samples:,} samples, the most a cycle may have; a scenario "
                f"may raise the limit with max_samples: on the cycle (up to "
                f"{MAX_SAMPLES_CEILING:,})",
            )
        for k, j in enumerate(index):
            cell = cells[j] if j < len(cells) else None
            if _blank(cell):
                raise CycleError(path, f"row {rownum}", f"missing value in column '{names[k]}'")
            try:
                if decimal_comma and isinstance(cell, str) and "," in cell:
                    if "." in cell or cell.count(",") > 1:
                        raise ValueError(cell)
                    cell = cell.replace(",", ".")
                data[k].append(parse_number(cell))
            except (TypeError, ValueError):
                shown = quoted(cells[j]) if show else f"the cell ({OUTSIDE})"
                raise CycleError(
                    path, f"row {rownum}", f"column '{names[k]}': {shown} is not a finite number"
                ) from None
        if len(cells) > width and not all(_blank(c) for c in cells[width:]):
            raise CycleError(
                path,
                f"row {rownum}",
                f"a value beyond the header's {width} columns; give it a name in the header "
                "(and list it in ignore_columns if it is not a cycle column)",
            )
        for j in cols.unnamed:
            if j < len(cells) and not _blank(cells[j]):
                raise CycleError(
                    path,
                    f"row {rownum}",
                    f"column {j + 1} has no name in the header but holds a value; name it "
                    "(and list it in ignore_columns if it is not a cycle column)",
                )
        rownums.append(rownum)
    arrays = {
        n: np.frombuffer(d, dtype=float) if len(d) else np.empty(0)
        for n, d in zip(names, data, strict=True)
    }
    return arrays, np.frombuffer(rownums, dtype=np.int64) if len(rownums) else np.empty(0, int)


def parse_number(cell) -> float:
    """A cell as a finite number; ValueError for text, booleans, '1_0' and inf/nan."""
    if isinstance(cell, bool) or (isinstance(cell, str) and "_" in cell):
        raise ValueError(cell)
    value = float(cell)
    if not math.isfinite(value):
        raise ValueError(cell)
    return value


_DELIMITERS = {",": "comma", ";": "semicolon", "\t": "tab"}
MAX_HEADER_CHARS = 1 << 20
"""Longest header line a CSV cycle may have [characters]."""


def _sniff_delimiter(first_line: str, path: Path) -> str:
    """The delimiter of a CSV file: the one of comma, semicolon and tab in its header line.

    A header naming its columns holds exactly one of them (or none: one column,
    read as comma-separated); a header with two kinds is refused, naming them.
    """
    found = [d for d in _DELIMITERS if d in first_line]
    if len(found) > 1:
        raise CycleError(
            path,
            "row 1",
            "the header holds more than one kind of delimiter ("
            + " and ".join(_DELIMITERS[d] for d in found)
            + "); use one of comma, semicolon or tab between the columns",
        )
    return found[0] if found else ","


def _open_text_error(path: Path, exc: Exception, line: int | None) -> CycleError:
    where = f"line {line}" if line else None
    if isinstance(exc, UnicodeDecodeError):
        return CycleError(path, where, f"not UTF-8 text ({exc.reason})")
    if isinstance(exc, csv.Error):
        return CycleError(path, where, f"not readable as CSV ({exc})")
    return CycleError(path, where, f"cannot be read ({getattr(exc, 'strerror', None) or exc})")


def _csv_rows(path: Path, opened: Path):
    """Yield (line number, cells) of a CSV file's header and non-blank rows; then close it.

    The first item is the header with the delimiter (see :func:`_sniff_delimiter`).
    """
    reader = None
    try:
        with opened.open(newline="", encoding="utf-8-sig") as fh:
            first = fh.readline(MAX_HEADER_CHARS)
            if not first:
                raise CycleError(path, None, "the file is empty")
            if len(first) >= MAX_HEADER_CHARS and not first.endswith("\n"):
                raise CycleError(
                    path, "row 1", f"the header line is longer than {MAX_HEADER_CHARS:,} characters"
                )
            delimiter = _sniff_delimiter(first.rstrip("\r\n"), path)
            reader = csv.reader(itertools.chain([first], fh), delimiter=delimiter)
            yield delimiter, next(reader)
            for row in reader:
                if any(c.strip() for c in row):
                    yield reader.line_num, row
    except UnicodeDecodeError as exc:  # decoded in chunks: the line is not known
        raise _open_text_error(path, exc, None) from None
    except (csv.Error, OSError) as exc:
        raise _open_text_error(path, exc, reader.line_num if reader else 1) from None


def read_csv_rows(path: Path):
    """A CSV file's header and its non-blank rows as (line number, cells).

    Only a regular file is read (:func:`roadload.inputs.check_regular_file`);
    the delimiter is found as :func:`_sniff_delimiter` says.
    """
    path = Path(path)
    rows = _csv_rows(path, check_regular_file(path, CycleError))
    _, header = next(rows)
    return header, list(rows)


FAST_CSV = True
"""Read plain numeric CSV files with numpy (:func:`_fast_csv`); False: always cell by cell."""
FAST_CSV_MAX_CELLS = 16_000_000
"""Most cells (rows times columns, ignored ones too) the fast reader holds at once (128 MB)."""


def _scan_lines(opened: Path) -> tuple[int, int] | None:
    """Lines of a file and its longest line [bytes]; None if it holds a NUL byte."""
    newlines, longest, last, pos, last_byte = 0, 0, -1, 0, 10
    with opened.open("rb") as fh:
        while chunk := fh.read(1 << 24):
            a = np.frombuffer(chunk, dtype=np.uint8)
            if not a.all():
                return None
            nl = np.flatnonzero(a == 10) + pos
            if nl.size:
                longest = max(longest, int(np.diff(nl, prepend=last).max()))
                last = int(nl[-1])
            newlines += nl.size
            pos += len(chunk)
            last_byte = chunk[-1]
    longest = max(longest, pos - 1 - last)
    return newlines + (last_byte != 10), longest


def _fast_csv(opened: Path, delimiter: str, cols: HeaderColumns, max_samples: int):
    """The used columns and row numbers of a plain numeric CSV file, read by numpy; or None.

    A fast path only: it accepts a file only when the cell-by-cell reader
    (:func:`_parse_rows`) would read the same numbers from it, and otherwise
    returns None so that reader runs and reports the exact row and cell.
    "Plain" is: one record per line, no blank lines (then the data row k is
    line k + 2), every row as wide as the header, every cell a number
    (ignored columns too) with a dot as the decimal mark, no unnamed column,
    no line longer than the csv module's field limit, at most
    ``max_samples`` rows and :data:`FAST_CSV_MAX_CELLS` cells. numpy's
    parser rounds as ``float()`` does.
    """
    if not FAST_CSV or cols.unnamed:
        return None
    scan = _scan_lines(opened)
    if scan is None or scan[1] > csv.field_size_limit():
        return None
    rows = scan[0] - 1
    if not 0 < rows <= max_samples or rows * cols.width > FAST_CSV_MAX_CELLS:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # e.g. a blank line: the slow path reads it
            table = np.loadtxt(
                opened,
                delimiter=delimiter,
                skiprows=1,
                max_rows=rows,
                dtype=float,
                comments=None,
                quotechar='"',
                encoding="utf-8-sig",
                ndmin=2,
            )
    except (ValueError, UnicodeDecodeError, OSError, Warning):
        return None
    if table.shape != (rows, cols.width):
        return None  # blank lines skipped, or a record over several lines
    data = {n: np.ascontiguousarray(table[:, j]) for n, j in cols.index.items()}
    del table
    if not all(np.isfinite(a).all() for a in data.values()):
        return None
    return data, np.arange(2, rows + 2)


def _check_xlsx_archive(path: Path, opened: Path, show: bool = True) -> None:
    """An .xlsx file is a zip archive whose parts openpyxl reads whole stay small."""
    if not zipfile.is_zipfile(opened):
        raise CycleError(
            path,
            None,
            "not an .xlsx workbook (it is not a zip archive; if it is a CSV file, name it .csv)",
        )
    try:
        with zipfile.ZipFile(opened) as z:
            for info in z.infolist():
                if not info.filename.startswith("xl/worksheets/") and (
                    info.file_size > MAX_XLSX_PART_BYTES
                ):
                    part = quoted(info.filename) if show else f"(its name {OUTSIDE})"
                    raise CycleError(
                        path,
                        None,
                        f"the workbook part {part} unpacks to "
                        f"{info.file_size:,} bytes, more than the {MAX_XLSX_PART_BYTES:,} "
                        "allowed for a part other than a sheet",
                    )
    except (zipfile.BadZipFile, OSError) as exc:
        raise CycleError(path, None, f"not a readable .xlsx workbook ({exc})") from None


def _xlsx_rows(path: Path, opened: Path, sheet: str | None, show: bool):
    """Yield (row number, cells) of a sheet's header and non-blank rows, streaming."""
    import openpyxl  # imported here: only .xlsx cycles need it

    _check_xlsx_archive(path, opened, show)
    try:
        wb = openpyxl.load_workbook(opened, read_only=True, data_only=True)
    except Exception as exc:  # openpyxl raises many kinds for a bad file
        raise CycleError(path, None, f"not a readable .xlsx workbook ({excerpt(exc)})") from None
    try:
        n = len(wb.sheetnames)
        if show:
            sheets = f"{n} sheets: " + ", ".join(map(quoted, wb.sheetnames))
        else:
            sheets = f"{n} sheets (their names are {OUTSIDE})"
        if sheet is None:
            if n > 1:
                raise CycleError(
                    path, "sheet", f"the workbook has {sheets}; name the one to read with sheet:"
                )
            ws = wb.worksheets[0]
        elif sheet in wb.sheetnames:
            ws = wb[sheet]
        else:
            raise CycleError(path, "sheet", f"no sheet {sheet!r}; the workbook has {sheets}")
        it = ws.iter_rows(values_only=True)
        try:
            yield None, list(next(it))
        except StopIteration:
            raise CycleError(path, None, "the sheet is empty") from None
        for k, row in enumerate(it, start=2):
            if not all(_blank(c) for c in row):
                yield k, row
    finally:
        wb.close()
