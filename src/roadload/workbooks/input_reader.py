"""Reading an input workbook (:mod:`.template`) as the mapping a YAML scenario loads as.

Every cell with something in it is read, or refused with a problem naming it:
a unit typed beside a number, a formula (never evaluated), a parameter of a model
the vehicle does not choose, a column without a known key. The table sheets'
columns are found by their keys (row 5 as written), the Scenario and Constants
values by their defined names. A vehicle "based on" another takes that vehicle's
value for every empty cell; its model's parameters too, when it keeps the model.
"""

from __future__ import annotations

import datetime as dt
import difflib
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import models
from ..cycles import Phase, builtin_names, canonical_name, cycle_from_frame
from ..errors import CycleError
from ..exporters.workbook.layout import SOURCE_SHEET
from ..fuels import BUILTIN_FUELS
from ..scenario import user_cycle_title
from .located import Described, number_problem, switch_value, unit_words
from .template import (
    CONSTANT_ENTRIES,
    CUSTOM_FUEL,
    CYCLES,
    REFERENCES,
    REQUIRED_SHEETS,
    SCENARIO_ENTRIES,
    SELECTOR_TAGS,
    STUDIES,
    STUDY_KEYS,
    VEHICLES,
    Column,
    Entry,
    Table,
)

FORMULA = "holds a formula; type the value: roadload does not evaluate formulas"
_BAD = object()
"""A cell's value that was refused (its problem is already noted)."""
_CYCLE_UNITS = {"time_s": "s", "speed_kmh": "km/h", "speed_m_s": "m/s", "speed_mph": "mph"}
_PHASE = re.compile(r"^(?P<name>.+?)\s+(?P<start>\d+(?:\.\d*)?)\s*-\s*(?P<end>\d+(?:\.\d*)?)$")
TEMPLATE_SHEETS = {*REQUIRED_SHEETS, "About", "Lists", SOURCE_SHEET}
"""Sheets a Cycles row cannot name as a user cycle."""
_ASPECT_WORDS = {"rolling_resistance": "rolling-resistance", "rotating_masses": "rotating-mass"}


def _letter(col: int) -> str:
    from openpyxl.utils import get_column_letter

    return get_column_letter(col + 1)


def _empty(value) -> bool:
    return value is None or (isinstance(value, str) and not value.strip())


def _is_formula(value) -> bool:
    if isinstance(value, str):
        return value.startswith("=")
    return not isinstance(value, int | float | dt.date | dt.time | dt.timedelta)


@dataclass(frozen=True)
class _Cell:
    value: Any
    where: str
    """``Vehicles!D6 (mass_kg)``."""


def _split(text) -> list[str]:
    return [t.strip() for t in str(text).split(";") if t.strip()]


class _Reader:
    """The cells of one workbook, read into a mapping, with their problems and places."""

    def __init__(self, wb, path: Path):
        self.wb = wb
        self.path = path
        self.problems: list[tuple[str | None, str]] = []
        self.locations: dict[str, str] = {}
        self.columns: dict[str, dict[str, int]] = {}
        """Each table sheet's columns: key -> 0-based column."""

    def problem(self, where: str | None, message: str) -> None:
        self.problems.append((where, message))

    def rows(self, sheet: str) -> list[tuple] | None:
        if sheet not in self.wb.sheetnames:
            return None
        return [tuple(r) for r in self.wb[sheet].iter_rows(values_only=True)]

    def value(self, cell: _Cell, kind: str = "text", unit: str = "-"):
        """A cell's value as the schema reads it, or ``_BAD`` (its problem noted)."""
        v = cell.value
        if _is_formula(v):
            self.problem(cell.where, FORMULA)
            return _BAD
        if kind == "number":
            why = number_problem(v, unit_words(unit))
            if why:
                self.problem(cell.where, why)
                return _BAD
            return v
        if isinstance(v, bool):
            return "TRUE" if v else "FALSE"
        if isinstance(v, float) and v.is_integer():
            return str(int(v))
        if isinstance(v, int | float | dt.date | dt.time | dt.timedelta):
            return str(v)
        return v.strip()

    def located(self, path: str, cell: _Cell) -> None:
        self.locations[path] = cell.where

    # -- sheets ------------------------------------------------------------------

    def entries(self, sheet: str, entries: tuple[Entry, ...], prefix: str = "") -> dict:
        """The Scenario or Constants sheet's values by key, their cells by defined name."""
        from openpyxl.utils.cell import column_index_from_string, coordinate_from_string

        rows = self.rows(sheet)
        out: dict[str, Any] = {}
        for e in entries:
            dn = self.wb.defined_names.get(e.name)
            try:
                (dest_sheet, ref), *more = list(dn.destinations) if dn else [(None, "")]
                letter, row = coordinate_from_string(ref.replace("$", ""))
            except Exception:  # a name that is #REF!, a range, or not a cell reference
                dest_sheet, more = None, ()
            if rows is None:
                continue
            if dest_sheet != sheet or more:
                self.problem(
                    sheet,
                    f"the defined name {e.name!r} ({e.label}) is missing or does not name one "
                    f"cell of this sheet; write a new input workbook and copy the values over",
                )
                continue
            col = column_index_from_string(letter) - 1
            value = rows[row - 1][col] if row <= len(rows) and col < len(rows[row - 1]) else None
            cell = _Cell(value, f"{sheet}!{letter}{row} ({e.name})")
            self.located(prefix + e.key, cell)
            if _empty(value):
                continue
            got = self.value(cell, "number" if e.limit else "text", e.unit or "-")
            if got is not _BAD:
                out[e.key] = got
        return out

    def _keys(self, table: Table, row: tuple, r: int) -> tuple[dict[int, str], set[int]]:
        expected = table.keys()
        keys: dict[int, str] = {}
        bad: set[int] = set()
        for c, v in enumerate(row):
            if _empty(v):
                continue
            key, where = str(v).strip(), f"{table.sheet}!{_letter(c)}{r + 1}"
            if key in keys.values():
                self.problem(where, f"the column key {key!r} appears twice")
            elif key not in expected:
                close = difflib.get_close_matches(key, expected, n=1, cutoff=0.6)
                hint = f"did you mean '{close[0]}'? " if close else ""
                self.problem(
                    where,
                    f"unknown column key {key!r}: {hint}roadload reads every column of this "
                    f"sheet, and its keys are {', '.join(expected)}",
                )
            else:
                keys[c] = key
                continue
            bad.add(c)
        for key in expected:
            if key not in keys.values():
                self.problem(
                    f"{table.sheet}!{r + 1}:{r + 1}",
                    f"the column {key!r} is missing (its key is not in row {r + 1}): put the "
                    "column back, or write a new input workbook and copy the values over",
                )
        return keys, bad

    def table(self, table: Table) -> list[tuple[int, dict[str, _Cell]]]:
        """The table's rows with something in them: (row number, key -> cell)."""
        rows = self.rows(table.sheet)
        if rows is None:
            return []
        expected = set(table.keys())
        head = next((r for r, row in enumerate(rows) if sum(v in expected for v in row) >= 2), None)
        if head is None:
            self.problem(
                table.sheet,
                f"no row of column keys ({', '.join(table.keys()[:3])}, ...): write a new "
                "input workbook and copy the values over",
            )
            return []
        keys, bad = self._keys(table, rows[head], head)
        self.columns[table.sheet] = {key: c for c, key in keys.items()}
        out = []
        for r in range(head + 1, len(rows)):
            cells = {}
            for c, v in enumerate(rows[r]):
                where = f"{table.sheet}!{_letter(c)}{r + 1}"
                if _empty(v) or c in bad:
                    continue
                if c not in keys:
                    self.problem(where, f"is in a column without a key in row {head + 1}")
                    continue
                cells[keys[c]] = _Cell(v, f"{where} ({keys[c]})")
            if cells:
                out.append((r + 1, cells))
        return out

    def empty_cells(self, table: Table, row: int, prefix: str, path=lambda c: c.key) -> None:
        """Locate each column's field at this row's cell, given or not (a required field
        left out is put on its empty cell; a given one is located again where it is read)."""
        at = self.columns.get(table.sheet, {})
        for c in table.columns:
            if c.key in at:
                cell = f"{table.sheet}!{_letter(at[c.key])}{row} ({c.key})"
                self.locations[f"{prefix}.{path(c)}"] = cell

    def plain(self, table: Table, cells: dict[str, _Cell], prefix: str, skip=()) -> dict:
        """A row's cells as a mapping by key (numbers checked as numbers), located."""
        out = {}
        for c in table.columns:
            cell = cells.get(c.key)
            if cell is None or c.key in skip:
                continue
            value = self.value(cell, c.kind if c.kind == "number" else "text", c.unit or "-")
            if value is not _BAD:
                out[c.key] = value
                self.located(f"{prefix}.{c.key}", cell)
        return out

    # -- vehicles ----------------------------------------------------------------

    def _vehicle_row(self, cells: dict[str, _Cell], i: int) -> _Own:
        own = _Own({}, {}, {g: {} for g in GROUPS})
        for c in VEHICLES.columns:
            cell = cells.get(c.key)
            if cell is None:
                continue
            kind = "number" if c.kind == "number" else "text"
            value = self.value(_Cell(switch_value(c.key, cell.value), cell.where), kind,
                               c.unit or "-")  # fmt: skip
            if value is _BAD:
                continue
            if c.key in SELECTOR_TAGS:
                own.choice[c.key] = (_fuel_choice(value) if c.key == "fuel" else value, cell)
            elif c.group:
                own.params[c.group][c.leaf] = (value, cell)
            else:
                own.top[c.key] = value
                self.located(f"vehicles[{i}].{c.key}", cell)
        self.located(f"vehicles[{i}]", cells.get("id") or next(iter(cells.values())))
        return own

    def _vehicle(self, i: int, own: _Own, chains: _Chains) -> dict:
        v = dict(own.top)
        for g in GROUPS:
            if g not in own.choice and not own.params[g]:
                continue  # nothing given: as its base (inherits), or the default
            choice = chains.choice(i, g)
            reads = _reads(g, choice)
            for leaf, (_, cell) in own.params[g].items():
                if reads is not None and leaf not in reads:
                    self.problem(cell.where, _not_read(g, choice, leaf))
            given = {k: vc for k, vc in chains.params(i, g).items() if reads is None or k in reads}
            for leaf, (_, cell) in given.items():
                self.located(f"vehicles[{i}].{g}.{leaf}", cell)
            head = own.choice[g][1] if g in own.choice else next(iter(own.params[g].values()))[1]
            self.located(f"vehicles[{i}].{g}", head)
            entry = _entry(g, choice, {k: value for k, (value, _) in given.items()})
            if entry is not None:
                v[g] = entry
        return v

    def vehicles(self) -> list[dict]:
        rows = self.table(VEHICLES)
        if not rows and VEHICLES.sheet in self.wb.sheetnames:
            self.problem(
                VEHICLES.sheet,
                f"no vehicle: describe at least one, a row from row {FIRST_DATA_ROW} on",
            )
        for i, (row, _) in enumerate(rows):
            self.empty_cells(VEHICLES, row, f"vehicles[{i}]", _vehicle_path)
        owns = [self._vehicle_row(cells, i) for i, (_, cells) in enumerate(rows)]
        chains = _Chains(owns)
        return [self._vehicle(i, own, chains) for i, own in enumerate(owns)]


@dataclass
class _Own:
    """What one vehicle row gives itself."""

    top: dict[str, Any]
    choice: dict[str, tuple[Any, _Cell]]
    """Group -> (its choice: a fuel or a model's name, its cell)."""
    params: dict[str, dict[str, tuple[Any, _Cell]]]
    """Group -> leaf -> (value, cell)."""


class _Chains:
    """Each vehicle's choices and parameters, taken from the vehicle it is based on
    where it gives none (a parameter: only while it keeps that vehicle's choice)."""

    def __init__(self, owns: list[_Own]):
        self.owns = owns
        self.index = {o.top.get("id"): i for i, o in enumerate(owns) if "id" in o.top}

    def parent(self, i: int, seen: tuple[int, ...]) -> int | None:
        p = self.index.get(self.owns[i].top.get("inherits"))
        return None if p is None or p == i or p in seen else p

    def choice(self, i: int, group: str, seen: tuple[int, ...] = ()):
        if group in self.owns[i].choice:
            return self.owns[i].choice[group][0]
        p = self.parent(i, seen)
        return _default_choice(group) if p is None else self.choice(p, group, (*seen, i))

    def params(self, i: int, group: str, seen: tuple[int, ...] = ()) -> dict:
        p = self.parent(i, seen)
        base = {}
        if p is not None and self.choice(p, group, (*seen, i)) == self.choice(i, group, seen):
            base = self.params(p, group, (*seen, i))
        return {**base, **self.owns[i].params[group]}


GROUPS = tuple(dict.fromkeys(c.group for c in VEHICLES.columns if c.group))
"""The vehicle's keys that hold a mapping: fuel, road_load, battery and the models' aspects."""
FIRST_DATA_ROW = 6


def _vehicle_path(c: Column) -> str:
    """A vehicle column's field path below the vehicle (``rolling_resistance.mu_s``)."""
    if c.key in SELECTOR_TAGS:
        return c.key
    return f"{c.group}.{c.leaf}" if c.group else c.key


def _aspect(group: str) -> str:
    return next(a.name for a in models.ASPECTS.values() if a.key == group)


def _fuel_choice(text: str) -> str:
    low = text.lower()
    by_lower = {name.lower(): name for name in (*BUILTIN_FUELS, CUSTOM_FUEL)}
    return by_lower.get(low, text)


def _default_choice(group: str):
    if group == "fuel" or group not in SELECTOR_TAGS:  # road_load, battery: no choice
        return None
    return models.default_model(_aspect(group)).name


def _reads(group: str, choice) -> set[str] | None:
    """The leaves a group's choice reads; None: an unknown choice (the schema says so)."""
    leaves = {c.leaf for c in VEHICLES.columns if c.group == group and c.key not in SELECTOR_TAGS}
    if group not in SELECTOR_TAGS:  # a plain mapping (road_load, battery): all its leaves
        return leaves
    if group == "fuel":
        if choice == CUSTOM_FUEL:
            return leaves
        return set() if choice is None or choice in BUILTIN_FUELS else None
    try:
        return {p.name for p in models.get(_aspect(group), choice).parameters}
    except KeyError:
        return None


def _not_read(group: str, choice, leaf: str) -> str:
    if group == "fuel":
        if choice is None:
            return f"given, but the vehicle chooses no fuel; choose {CUSTOM_FUEL} in column fuel"
        return (
            f"given, but the vehicle's fuel is {choice}, a built-in fuel with its own density "
            f"and GCV; choose {CUSTOM_FUEL} in column fuel to give them, or clear the cell"
        )
    column: Column = next(c for c in VEHICLES.columns if c.group == group and c.leaf == leaf)
    return (
        f"given, but the vehicle's {_ASPECT_WORDS.get(group, group)} model is {choice}, which "
        f"does not read it; choose {' or '.join(column.readers)} in column {group}, or clear "
        "the cell"
    )


def _entry(group: str, choice, values: dict):
    """A group's value in the vehicle's mapping (None: leave it out)."""
    if group not in SELECTOR_TAGS:
        return values
    if group == "fuel":
        if choice == CUSTOM_FUEL:
            return {"name": CUSTOM_FUEL, **values}
        return choice
    return {"model": choice, **values}


# -- cycles --------------------------------------------------------------------------


def _phases(rd: _Reader, cell: _Cell | None) -> tuple[Phase, ...] | None:
    if cell is None:
        return ()
    text = rd.value(cell)
    if text is _BAD:
        return None
    out = []
    for part in _split(text):
        m = _PHASE.match(part)
        if not m:
            rd.problem(
                cell.where,
                f"phase {part!r} is not NAME START-END in seconds; give e.g. "
                "'town 0-300; road 300-600'",
            )
            return None
        out.append(Phase(m["name"].strip(), float(m["start"]), float(m["end"])))
    return tuple(out)


def _cycle_where(sheet: str, where: str | None, head: int) -> str:
    """A cycle's problem's place in its sheet (the cycle reader numbers data rows from 1)."""
    m = re.fullmatch(r"row (\d+)", where or "")
    if m:
        return f"sheet {sheet!r}, row {int(m[1]) + head + 1}"
    return f"sheet {sheet!r}" + (f", column {where}" if where else "")


def _cycle_columns(rd: _Reader, sheet: str) -> tuple[dict[str, list], int] | None:
    """A user cycle sheet's columns by their header (row 1), every cell a number."""
    rows = rd.rows(sheet) or []
    head = next((r for r, row in enumerate(rows) if any(not _empty(v) for v in row)), None)
    if head is None:
        rd.problem(f"sheet {sheet!r}", "is empty; give columns time_s, speed_kmh and grade")
        return None
    body = rows[head + 1 :]
    while body and all(_empty(v) for v in body[-1]):
        body.pop()
    before = len(rd.problems)
    frame: dict[str, list] = {}
    for c, key in enumerate(rows[head]):
        column = [row[c] if c < len(row) else None for row in body]
        if _empty(key):
            if any(not _empty(v) for v in column):
                rd.problem(f"{sheet}!{_letter(c)}{head + 1}", "a column of values has no header")
            continue
        key = str(key).strip()
        frame[key] = values = []
        for r, v in enumerate(column):
            cell = _Cell(v, f"{sheet}!{_letter(c)}{head + r + 2} ({key})")
            if _empty(v):
                rd.problem(cell.where, "is empty; give a number, or delete the row")
            else:
                values.append(rd.value(cell, "number", _CYCLE_UNITS.get(key, "-")))
    return (frame, head) if len(rd.problems) == before else None


def _user_cycle(rd: _Reader, sheet: str, cells: dict[str, _Cell]):
    texts = {k: rd.value(cells[k]) for k in ("name", "title") if k in cells}
    phases = _phases(rd, cells.get("phases"))
    read = _cycle_columns(rd, sheet)
    if read is None or phases is None or _BAD in texts.values():
        return None
    frame, head = read
    try:
        return cycle_from_frame(
            frame,
            texts.get("name") or sheet,
            phases=phases,
            title=texts.get("title") or user_cycle_title(rd.path.name, sheet),
            source=f"workbook {rd.path.name}, sheet {sheet!r}",
        )
    except CycleError as err:
        rd.problem(_cycle_where(sheet, err.where, head), err.message)
        return None


def _cycles(rd: _Reader) -> list:
    out = []
    named: set[str] = set()
    rows = rd.table(CYCLES)
    for i, (_, cells) in enumerate(rows):
        cell = cells.get("cycle")
        rd.located(f"cycles[{i}]", cell or next(iter(cells.values())))
        if cell is None:
            rd.problem(
                next(iter(cells.values())).where,
                "the row names no cycle: give a built-in cycle or a sheet's name, or clear it",
            )
            continue
        name = rd.value(cell)
        if name is _BAD:
            continue
        if name in rd.wb.sheetnames and name not in TEMPLATE_SHEETS:
            named.add(name)
            out.append(_user_cycle(rd, name, cells))
        elif canonical_name(name):
            for key in ("name", "title", "phases"):
                if key in cells:
                    rd.problem(
                        cells[key].where,
                        "applies to a user cycle (a sheet) only; a built-in cycle has its own",
                    )
            out.append(name)
        else:
            rd.problem(
                cell.where,
                f"{name!r} is neither a built-in cycle ({', '.join(builtin_names())}) nor a "
                f"sheet of this workbook",
            )
    if not rows and CYCLES.sheet in rd.wb.sheetnames:
        rd.problem(
            CYCLES.sheet,
            f"no cycle: give at least one, a row from row {FIRST_DATA_ROW} on",
        )
    _unnamed_cycle_sheets(rd, named)
    return out


def _unnamed_cycle_sheets(rd: _Reader, named: set[str]) -> None:
    """A sheet that holds a cycle (``time_s`` in A1) but that no Cycles row names: said,
    not ignored (the user may have forgotten its row)."""
    for sheet in rd.wb.sheetnames:
        if sheet in named or sheet in TEMPLATE_SHEETS:
            continue
        first = next(rd.wb[sheet].iter_rows(max_row=1, max_col=1, values_only=True), (None,))
        if first and first[0] == "time_s":
            rd.problem(
                f"{sheet}!A1",
                "holds a cycle (time_s), but no row of the Cycles sheet names it: add a row "
                f"with {sheet!r} in its cycle column, or delete the sheet",
            )


# -- references and studies ----------------------------------------------------------


def _references(rd: _Reader) -> list[dict]:
    out = []
    for i, (row, cells) in enumerate(rd.table(REFERENCES)):
        rd.empty_cells(REFERENCES, row, f"references[{i}]")
        rd.located(f"references[{i}]", cells.get("vehicle") or next(iter(cells.values())))
        out.append(rd.plain(REFERENCES, cells, f"references[{i}]"))
    return out


def _numbers(rd: _Reader, cell: _Cell) -> list | None:
    if isinstance(cell.value, int | float) and not isinstance(cell.value, bool):
        return [cell.value]
    text = rd.value(cell)
    if text is _BAD:
        return None
    out = []
    for part in _split(text):
        try:
            out.append(float(part))
        except ValueError:
            rd.problem(cell.where, f"{part!r} is not a number; give numbers separated by ';'")
            return None
    return out


def _study(rd: _Reader, i: int, cells: dict[str, _Cell]) -> dict | None:
    kind_cell = cells.get("kind")
    kind = rd.value(kind_cell) if kind_cell else None
    where = kind_cell.where if kind_cell else next(iter(cells.values())).where
    if kind == "compare":
        rd.problem(
            where, "compare studies are not read from a workbook: give compare studies in YAML"
        )
        return None
    if kind not in STUDY_KEYS:
        if kind is not _BAD:
            rd.problem(where, f"give the study's kind: {', '.join(STUDY_KEYS)} (got {kind!r})")
        return None
    reads = {"id", "kind", "title", *STUDY_KEYS[kind]}
    for key, cell in cells.items():
        if key not in reads:
            rd.problem(
                cell.where, f"does not apply to a {kind} study (it reads {', '.join(reads)})"
            )
    prefix = f"studies[{i}]"
    rd.located(prefix, cells.get("id") or kind_cell)
    skip = ("from", "to", "step", "values", "vehicles", "cycles", "low", "high")
    study = rd.plain(STUDIES, {k: c for k, c in cells.items() if k in reads}, prefix, skip)
    for key in ("vehicles", "cycles"):
        if key in cells and key in reads:
            got = rd.value(cells[key])
            if got is not _BAD:
                study[key] = _split(got)
                rd.located(f"{prefix}.{key}", cells[key])
    if kind == "sweep":
        _sweep_values(rd, study, cells, prefix)
    elif kind == "solve":
        _solve_numbers(rd, study, cells, prefix)
    return study


def _given_numbers(rd: _Reader, cells: dict[str, _Cell], keys) -> dict:
    out = {}
    for key in keys:
        if key in cells:
            value = rd.value(cells[key], "number")
            if value is not _BAD:
                out[key] = value
    return out


def _sweep_values(rd: _Reader, study: dict, cells: dict[str, _Cell], prefix: str) -> None:
    rng = _given_numbers(rd, cells, ("from", "to", "step"))
    if "values" in cells:
        if rng:
            rd.problem(cells["values"].where, "give values or from/to/step, not both")
        values = _numbers(rd, cells["values"])
        if values is not None:
            study["values"] = values
        rd.located(f"{prefix}.values", cells["values"])
    elif rng:
        study["values"] = rng
        first = next(k for k in ("from", "to", "step") if k in cells)
        rd.located(f"{prefix}.values", cells[first])
        for key in rng:
            rd.located(f"{prefix}.values.{key}", cells[key])


def _solve_numbers(rd: _Reader, study: dict, cells: dict[str, _Cell], prefix: str) -> None:
    given = _given_numbers(rd, cells, ("step", "low", "high"))
    if "step" in given:
        study["step"] = given["step"]
        rd.located(f"{prefix}.step", cells["step"])
    if "low" in cells or "high" in cells:
        rd.located(f"{prefix}.bounds", cells.get("low") or cells["high"])
    if "low" in given and "high" in given:
        study["bounds"] = [given["low"], given["high"]]
    elif "low" in cells or "high" in cells:
        missing = "high" if "low" in cells else "low"
        rd.problem(rd.locations[f"{prefix}.bounds"], f"give the {missing} bound too")


def _studies(rd: _Reader) -> list[dict]:
    studies = [_study(rd, i, cells) for i, (_, cells) in enumerate(rd.table(STUDIES))]
    return [s for s in studies if s is not None]


# -- the workbook ----------------------------------------------------------------------


def read_input_workbook(wb, path: Path, texts: dict[str, str]) -> Described:
    """What an input workbook describes: the mapping a YAML scenario would load as.

    ``wb`` is opened read-only with formulas as written (:func:`.opening.open_workbook`);
    ``texts`` (the source sheet's) are empty for an input workbook. Every problem
    found in the cells is in :attr:`Described.problems`, named by its cell.
    """
    rd = _Reader(wb, Path(path))
    for sheet in REQUIRED_SHEETS:
        if sheet not in wb.sheetnames:
            rd.problem(
                None,
                f"the sheet {sheet!r} is missing (renamed or deleted?); an input workbook has "
                f"the sheets {', '.join(REQUIRED_SHEETS)}",
            )
    mapping: dict[str, Any] = {}
    scenario = rd.entries("Scenario", SCENARIO_ENTRIES)
    mapping |= {k: scenario[k] for k in ("scenario", "title", "description") if k in scenario}
    rd.locations |= {"cycles": CYCLES.sheet, "vehicles": VEHICLES.sheet}
    mapping["cycles"] = _cycles(rd)
    mapping["constants"] = rd.entries("Constants", CONSTANT_ENTRIES, "constants.")
    mapping["vehicles"] = rd.vehicles()
    mapping["references"] = _references(rd)
    if "baseline" in scenario:
        mapping["baseline"] = scenario["baseline"]
    mapping["studies"] = _studies(rd)
    return Described(mapping, rd.locations, rd.problems)
