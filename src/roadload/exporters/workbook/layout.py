"""Where things sit in the workbook: sheet names, header rows, defined names, limits.

Every sheet module reads these; :func:`check_limits` refuses, before any engine
work, a cycle too long for its sheet.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from ...columns import COLUMNS
from ...errors import ExportError, scenario_place
from ...models import CONSTANT_PARAMETERS, REPORTED_VEHICLE_PARAMETERS

FIXED_SHEETS = ("Summary", "Parameters", "About", "Studies", "roadload")
"""Sheet names the exporter uses itself; vehicle x cycle sheets never take them."""
SHEET_NAME_MAX = 31
_SHEET_BAD = re.compile(r"[\[\]:*?/\\\x00-\x1f\x7f]")

DATA_TITLE_ROW = 0
DATA_NAME_ROW = 1
DATA_SYMBOL_ROW = 2
DATA_UNIT_ROW = 3
DATA_EQUATION_ROW = 4
DATA_FIRST_ROW = 5
"""0-based row of a vehicle x cycle sheet's first data row (the cycle's row 0)."""
PHASE_COL = len(COLUMNS)
"""0-based column of the phase names, after the numeric columns."""
CHART_COL = PHASE_COL + 2
CHART_ROWS = 16
"""Rows each chart spans (at the default row height)."""

SHEET_MAX_ROWS = 1_048_576
"""Rows of a worksheet (Excel's limit, header rows included)."""
MAX_CYCLE_SAMPLES = SHEET_MAX_ROWS - DATA_FIRST_ROW
"""Most samples a cycle may have to fit its vehicle x cycle sheet below the header rows."""

PARAM_FIRST_VEHICLE_COL = 5
"""0-based column of the first vehicle on the Parameters sheet (F)."""

VALUE_NOTE = "values, not formulas"

VEHICLE_TEXT_KEYS = ("name", "inherits", "fuel", "fuel_source")
"""Keys, in :func:`defined_names`, of a vehicle's text cells on the Parameters sheet (its
name is an input; the others say what the scenario gave and are read back unchanged)."""

SWITCHABLE_ASPECTS = ("rolling_resistance", "rotating_masses")
"""Aspects whose model is a dropdown cell of the Parameters sheet: the columns they
compute choose their formula from it (CHOOSE over the registry's formulas)."""


def model_key(aspect: str) -> str:
    """The key, in :func:`defined_names`, of a vehicle's model choice cell of ``aspect``."""
    return f"{aspect}_model"


def index_key(aspect: str) -> str:
    """The key of the cell holding the chosen model's number (MATCH in the model list)."""
    return f"{aspect}_model_no"


def model_list_name(aspect: str) -> str:
    """The defined name of the list of models of ``aspect`` (the dropdown's source)."""
    return f"models_{aspect}"


_NAME_PART = re.compile(r"[^A-Za-z0-9]+")


def check_limits(scenario) -> None:
    """Raise :class:`ExportError` if a cycle of ``scenario`` is too long for a sheet.

    Cheap (it reads ``cycle.samples`` only), so the caller can refuse the
    workbook before any engine work. Each sample is a row of a vehicle x cycle
    sheet, below its :data:`DATA_FIRST_ROW` header rows.
    """
    for cycle in scenario.cycles:
        samples = int(cycle.samples)
        if samples > MAX_CYCLE_SAMPLES:
            where = scenario_place(getattr(scenario, "path", None))
            raise ExportError(
                f"{where}: cycle {cycle.name!r} has {samples:,} samples, but a workbook sheet "
                f"holds {SHEET_MAX_ROWS:,} rows, {MAX_CYCLE_SAMPLES:,} samples below its "
                f"{DATA_FIRST_ROW} header rows: the workbook cannot be written; write the "
                "other formats only (-f csv -f pdf)"
            )


def quote_sheet(name: str) -> str:
    """A sheet name as a formula reference prefix: ``'name'``, apostrophes doubled."""
    return "'" + name.replace("'", "''") + "'"


def sheet_names(pairs: Sequence[tuple[str, str]], taken: Sequence[str] = FIXED_SHEETS) -> list[str]:
    """A valid, unique sheet name for every (vehicle id, cycle name).

    Excel allows 31 characters, none of ``[]:*?/\\``, no apostrophe first or
    last, and compares names without regard to case. Names that collide
    (after shortening, say) get a ``~2``, ``~3``... suffix.
    """
    used = {t.casefold() for t in taken}
    out = []
    for vehicle_id, cycle_name in pairs:
        base = _SHEET_BAD.sub("_", f"{vehicle_id} {cycle_name}").strip().strip("'") or "sheet"
        name = base[:SHEET_NAME_MAX].rstrip().rstrip("'")
        k = 1
        while name.casefold() in used:
            k += 1
            suffix = f"~{k}"
            name = base[: SHEET_NAME_MAX - len(suffix)].rstrip().rstrip("'") + suffix
        used.add(name.casefold())
        out.append(name)
    return out


def _name_prefix(vehicle_id: str) -> str:
    prefix = _NAME_PART.sub("_", vehicle_id).strip("_").lower()
    if not prefix:
        return "vehicle"
    if not prefix[0].isalpha():
        prefix = "v_" + prefix
    return prefix


def defined_names(vehicle_ids: Sequence[str]) -> dict[str, dict[str, str]]:
    """The defined name of every vehicle parameter, by vehicle id and parameter name.

    Names are ``<prefix>_<parameter>`` with the prefix built from the vehicle
    id (ASCII letters, digits and underscores, starting with a letter); Excel
    names ignore case, so two ids that give the same prefix, or a name equal
    to a constant's, get ``_2``, ``_3``... on the prefix. A name with an
    underscore cannot be read as a cell reference (``AB12``, ``R1C1``).
    """
    used = {p.name.casefold() for p in CONSTANT_PARAMETERS} | {"scenario_id"}
    used |= {model_list_name(a).casefold() for a in SWITCHABLE_ASPECTS}
    out: dict[str, dict[str, str]] = {}
    for vid in vehicle_ids:
        base = _name_prefix(vid)
        prefix, k = base, 1
        while True:
            keys = [p.name for p in REPORTED_VEHICLE_PARAMETERS] + list(VEHICLE_TEXT_KEYS)
            keys += [k(a) for a in SWITCHABLE_ASPECTS for k in (model_key, index_key)]
            names = {key: f"{prefix}_{key}" for key in keys}
            if not any(n.casefold() in used for n in names.values()):
                break
            k += 1
            prefix = f"{base}_{k}"
        used.update(n.casefold() for n in names.values())
        out[vid] = names
    return out


# -- the source sheet: what a workbook was written from (read back by roadload.workbooks)

SOURCE_SHEET = FIXED_SHEETS[-1]
"""The (very hidden) sheet that says a workbook is roadload's and holds what it was
written from: its kind, format version and the scenario, as text cells."""
SOURCE_MARKER = "roadload workbook"
"""Cell A1 of :data:`SOURCE_SHEET`."""
SOURCE_FORMAT = 1
"""Cell C1: the layout version a reader checks before it reads anything else."""
KIND_REPORT = "report"
"""Cell B1 of a workbook ``report`` wrote for a scenario (live formulas)."""
KIND_INPUT = "input"
"""Cell B1 of an input workbook (``report --new-workbook``)."""
SOURCE_CHUNK = 32_000
"""Characters per cell of a long text on the source sheet (a cell holds 32,767)."""
SOURCE_ROWS = ("scenario", "state", "cycles")
"""Rows 2, 3, 4 of the source sheet, by their label in column A: the scenario's YAML
text as given, the JSON of every input cell as written (name, kind, exact value), and
the JSON of the user cycles' exact samples; each text runs over the cells from B on."""


def write_source_sheet(ws, kind: str, texts: dict[str, str]) -> None:
    """Fill the (new, empty) source sheet: the marker row, then one row per text."""
    ws.write_string(0, 0, SOURCE_MARKER)
    ws.write_string(0, 1, kind)
    ws.write_number(0, 2, SOURCE_FORMAT)
    for row, label in enumerate(SOURCE_ROWS, start=1):
        text = texts.get(label, "")
        ws.write_string(row, 0, label)
        for k in range(0, len(text), SOURCE_CHUNK):
            ws.write_string(row, 1 + k // SOURCE_CHUNK, text[k : k + SOURCE_CHUNK])
    ws.very_hidden()
