"""A workbook ``report`` wrote, read back as the scenario it now describes.

The workbook keeps what it was written from (:mod:`roadload.exporters.workbook.source`):
the scenario's YAML text as given and a record of every input cell as written.
Reading compares each input cell, found by its defined name, with that record:

* a cell as written (its value to 16 digits, or the same formula of the parent's
  cell) leaves the scenario as it was, to the last digit;
* a changed number is an edit of the scenario; an inherited cell (a formula of
  the parent's) that now holds a number is an override; a number replaced by the
  formula ``=<parent's name>`` follows the parent again; an emptied cell leaves
  the field out (the schema's default, or its "missing" error);
* a model dropdown changed chooses that model, with its parameters from the
  vehicle's cells;
* a user cycle's samples come from its vehicle x cycle sheets (the same on every
  sheet of the cycle); a built-in cycle's must be unchanged.

Only the input cells are read: every other formula is the method, recomputed by
the engine. A parameter of a model the vehicle does not use is not read (its
cell is there for the dropdown). Anything else that changed where it cannot be
read (a formula of its own in an input cell, text in a number cell, a renamed
sheet, a deleted defined name) is a problem naming its cell.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .. import cycles as cyc
from ..errors import CycleError, InputFileError
from ..exporters.workbook.layout import DATA_FIRST_ROW, DATA_NAME_ROW
from ..exporters.workbook.source import STATE_VERSION, decode_samples
from ..models import MODELS, PARAMETER_BY_NAME, get, of_aspect
from ..parameters import field_heads
from ..studies.common import US_FIELDS
from ..yamlio import load_yaml_text
from .cells import BLANK, FORMULA, NUMBER, TEXT, Cells, cell_text, formula_target, kind_of
from .located import Described, number_problem, switch_value, unit_words

SAME_REL = 1e-14
"""Relative difference below which a cell holds the value it was written with: a cell
keeps 16 significant digits, and a spreadsheet that re-saves it may keep 15."""
TRACE_COLUMNS = ("time_s", "speed_kmh", "grade")
"""The columns of a vehicle x cycle sheet that hold the cycle (values, not formulas)."""


def _text(kind: str, value) -> str:
    """A text cell's text; a number typed there as its digits (1234567, not 1.23457e+06)."""
    if value is None:
        return ""
    if kind == NUMBER:
        number = float(value)
        return str(int(number)) if number.is_integer() else repr(number)
    return str(value)


def _same(a: float, b: float) -> bool:
    return a == b or math.isclose(a, b, rel_tol=SAME_REL, abs_tol=0.0)


class _Reader:
    """One reading: the cells, the problems found, the state of every input cell."""

    def __init__(self, wb, path: Path, texts: dict[str, str]):
        self.cells = Cells(wb, path)
        self.path = path
        self.problems: list[tuple[str | None, str]] = []
        self.locations: dict[str, str] = {}
        try:
            self.raw = load_yaml_text(texts.get("scenario", ""), path)
            state = json.loads(texts.get("state") or "{}")
            self.cycle_state = json.loads(texts.get("cycles") or "[]")
        except (InputFileError, ValueError) as exc:
            raise self._broken(f"its source sheet cannot be read ({exc})") from None
        entries = state.get("cells") if isinstance(state, dict) else None
        if (
            not isinstance(self.raw, dict)
            or not isinstance(state, dict)
            or state.get("version") != STATE_VERSION
            or not isinstance(entries, list)
            or not all(isinstance(e, dict) and {"name", "role", "kind"} <= set(e) for e in entries)
            or not isinstance(self.cycle_state, list)
        ):
            raise self._broken("its source sheet is not one this roadload wrote")
        self.entries = entries
        self.base_dir = state.get("base_dir")
        self.now: dict[str, tuple[str, object, str]] = {}
        """defined name -> (kind, value, cell text) of every input cell found."""

    def _broken(self, message: str):
        from ..errors import ScenarioError

        return ScenarioError(
            self.path, [(None, f"{message}; write the workbook again with report")]
        )

    def problem(self, where: str | None, message: str) -> None:
        self.problems.append((where, message))

    # -- reading every input cell ------------------------------------------

    def read_cells(self) -> None:
        missing: dict[str, list[str]] = {}
        for e in self.entries:
            value, where = self.cells.value_of(e["name"])
            if where is None:
                missing.setdefault(self.cells.why_missing(e["name"]), []).append(e["name"])
                continue
            self.now[e["name"]] = (kind_of(value), value, where)
        for why, names in missing.items():
            shown = ", ".join(names[:6]) + (f" and {len(names) - 6} more" if len(names) > 6 else "")
            self.problem(
                None,
                f"the defined name{'s' if len(names) > 1 else ''} {shown} "
                f"{'are' if len(names) > 1 else 'is'} {why}: roadload reads each input by its "
                "defined name; undo the change, or write the workbook again with report",
            )

    def where(self, e: dict) -> str | None:
        """``Sheet!A1 (name)`` of entry ``e``'s cell (None: it was not found)."""
        found = self.now.get(e["name"])
        return found[2] if found else None

    def parent_of(self, e: dict) -> str | None:
        """The defined name of the parent's cell for the input of entry ``e`` (or None): the
        source records it for every cell of a variant, inherited or its own (which
        ``=<parent's name>`` makes follow the parent again)."""
        return e.get("parent")

    def state(self, e: dict) -> tuple[str, object] | None:
        """The cell of entry ``e`` now: ("value", x), ("inherited", None), ("blank", None);
        None after a problem (or a missing cell)."""
        found = self.now.get(e["name"])
        if found is None:
            return None
        kind, value, where = found
        if kind != NUMBER:  # a TRUE/FALSE switch reads as 1/0
            value = switch_value(e.get("parameter"), value)
            kind = kind_of(value)
        if kind == NUMBER:
            # a cell as written holds 16 digits (15 once re-saved): the record keeps them all
            if e["kind"] == "value" and _same(float(value), float(e["value"])):
                return "value", float(e["value"])
            return "value", float(value)
        if kind == BLANK:
            return "blank", None
        parent = self.parent_of(e)
        if kind == FORMULA and parent and formula_target(value) == parent.casefold():
            return "inherited", None
        if kind == FORMULA:
            follow = f" or ={parent} to take the parent's value" if parent else ""
            self.problem(
                where,
                f"holds the formula {value}: type the value{follow} (roadload reads inputs, "
                "it does not evaluate formulas)",
            )
            return None
        return "text", value

    def changed(self, e: dict, now) -> bool:
        if now is None:
            return False
        kind, value = now
        if kind != e["kind"]:
            return True
        return kind == "value" and not _same(value, float(e["value"]))

    # -- vehicles ------------------------------------------------------------

    def numbers(self, entries: list[dict]) -> dict[str, tuple[str, object]]:
        """{parameter: its state now} of a vehicle's parameter cells (problems noted)."""
        out = {}
        for e in entries:
            now = self.state(e)
            if now is not None and now[0] == "text":
                unit = unit_words(PARAMETER_BY_NAME[e["parameter"]].unit)
                self.problem(self.now[e["name"]][2], number_problem(now[1], unit))
                now = None
            if now is not None:
                out[e["parameter"]] = now
        return out

    def model_now(self, e: dict) -> tuple[str, object] | None:
        """A model cell now: ("value", name) or ("inherited", None)."""
        found = self.now.get(e["name"])
        if found is None:
            return None
        kind, value, where = found
        if kind == TEXT:
            return "value", value.strip()
        parent = self.parent_of(e)
        if kind == FORMULA and parent and formula_target(value) == parent.casefold():
            return "inherited", None
        names = ", ".join(m.name for m in of_aspect(e["aspect"]))
        shown = value if kind == FORMULA else repr(value)
        self.problem(where, f"holds {shown}; choose a model from the list: {names}")
        return None


class _Vehicles:
    """Every vehicle's input cells now, with inheritance followed through the cells."""

    def __init__(self, reader: _Reader):
        self.r = reader
        self.by_vehicle: dict[str, dict[str, list[dict]]] = {}
        for e in reader.entries:
            if "vehicle" in e:
                self.by_vehicle.setdefault(e["vehicle"], {}).setdefault(e["role"], []).append(e)
        self.parents = {
            e["vehicle"]: e["value"] or None
            for e in reader.entries
            if e["role"] == "text" and e.get("field") == "inherits"
        }
        self.params = {
            v: reader.numbers(g.get("parameter", [])) for v, g in self.by_vehicle.items()
        }
        self.models = {
            v: {e["aspect"]: reader.model_now(e) for e in g.get("model", [])}
            for v, g in self.by_vehicle.items()
        }

    def value(self, vid: str, name: str, depth: int = 0) -> float | None:
        """The parameter's value for the vehicle, following inherited cells to the parent."""
        now = self.params.get(vid, {}).get(name)
        if now is None or now[0] == "blank" or depth > 50:
            return None
        if now[0] == "inherited":
            parent = self.parents.get(vid)
            return self.value(parent, name, depth + 1) if parent else None
        return now[1]

    def model(self, vid: str, aspect: str, depth: int = 0) -> str | None:
        now = self.models.get(vid, {}).get(aspect)
        if now is None or depth > 50:
            return None
        if now[0] == "inherited":
            parent = self.parents.get(vid)
            return self.model(parent, aspect, depth + 1) if parent else None
        return now[1]


SWITCHABLE = ("rolling_resistance", "rotating_masses")
MODEL_PARAMETERS = frozenset(p.name for m in MODELS for p in m.parameters)
"""Parameters that belong to a model (read only when the vehicle uses that model)."""


def _vehicle_models(entries: dict[str, list[dict]], chosen: dict[str, str | None]) -> dict:
    """The vehicle's models now: its road terms (those its cells are of) and its choices."""
    names = {e["parameter"] for e in entries.get("parameter", [])}
    road = next(m for m in of_aspect("road_terms") if all(p.name in names for p in m.parameters))
    out = {"road_terms": road}
    for aspect, name in chosen.items():
        try:
            out[aspect] = get(aspect, name)
        except (KeyError, LookupError):
            out[aspect] = None  # the schema says why (the cell is located)
    return out


def _apply_vehicle(r: _Reader, vs: _Vehicles, index: int, raw_v: dict) -> None:
    """Apply the changes of one vehicle's cells to its mapping (and locate its fields)."""
    vid = raw_v.get("id")
    entries = vs.by_vehicle.get(vid, {})
    base = f"vehicles[{index}]"
    for e in entries.get("text", []):
        _check_text(r, e)
    for e in entries.get("vehicle_name", []):
        kind, value, where = r.now.get(e["name"], (None, None, None))
        r.locations[f"{base}.name"] = where
        r.locations.setdefault(base, where)  # a vehicle's own problems: at its name
        text = _text(kind, value)
        if kind is not None and text != e["value"]:
            if text:
                raw_v["name"] = text
            else:
                raw_v.pop("name", None)
    model_entries = {e["aspect"]: e for e in entries.get("model", [])}
    chosen = {a: vs.model(vid, a) for a in model_entries}
    models = _vehicle_models(entries, chosen)
    heads = field_heads({a: m for a, m in models.items() if m is not None})
    changed_heads = set()
    for aspect, e in model_entries.items():
        r.locations[f"{base}.{aspect}"] = r.where(e)
        now = vs.models[vid].get(aspect)
        if now is not None and (
            now[0] != e["kind"] or (now[0] == "value" and now[1] != e["value"])
        ):
            changed_heads.add(aspect)
    for e in entries.get("parameter", []):
        p = e["parameter"]
        head = heads.get(p, None if p in MODEL_PARAMETERS else p)
        if head is None:  # a parameter of a model the vehicle does not use: not read
            now = vs.params[vid].get(p)
            if r.changed(e, now) and now[0] == "value":  # a number typed there: said
                _unused(r, e, chosen)
            continue
        where = r.where(e)
        path = f"{base}.{p}" if head == p else f"{base}.{head}.{_field_name(head, p)}"
        r.locations[path] = where
        if r.changed(e, vs.params[vid].get(p)):
            changed_heads.add(head)
    for head in changed_heads:
        _set_head(r, vs, vid, raw_v, head, models, heads, entries)


def _unused(r: _Reader, e: dict, chosen: dict[str, str | None]) -> None:
    """A changed cell of a model the vehicle does not use: said, not ignored."""
    p = e["parameter"]
    aspect = next((m.aspect for m in MODELS if any(q.name == p for q in m.parameters)), "")
    readers = [m.name for m in MODELS if any(q.name == p for q in m.parameters)]
    now = chosen.get(aspect)
    what = f"its {aspect.replace('_', ' ')} model is {now}" if now else "none of its models"
    r.problem(
        r.now[e["name"]][2],
        f"was changed, but {e['vehicle']} does not read it: {what} "
        f"(it is read by {', '.join(readers)}); choose that model in the dropdown, or undo "
        "the change",
    )


def _field_name(head: str, parameter: str) -> str:
    """A parameter's key inside its head's mapping (the fuel's keys drop ``fuel_``)."""
    return (
        {"fuel_density_kg_m3": "density_kg_m3"}.get(parameter, parameter)
        if head == "fuel"
        else parameter
    )


def _set_head(r: _Reader, vs: _Vehicles, vid: str, raw_v: dict, head: str, models, heads, entries):
    """Write one top-level key of the vehicle's mapping from its cells now."""
    params = [p for p, h in heads.items() if h == head]
    # a switchable model is a block even when its name is unknown (no heads of its own):
    # the schema then names the unknown model at its cell, rather than the block being
    # dropped and the default model run in silence
    if head not in SWITCHABLE and (head not in heads.values() or heads.get(head) == head):
        now = vs.params[vid].get(head)
        for us, (si, _) in US_FIELDS.items():  # the cell is SI: its US key gives way
            if si == head:
                raw_v.pop(us, None)
        if now is not None and now[0] == "value":
            raw_v[head] = now[1]
        else:
            raw_v.pop(head, None)
        return
    states = [vs.params[vid].get(p, ("blank",))[0] for p in params]
    if head in SWITCHABLE:
        states.append(vs.models[vid].get(head, ("blank",))[0])
    if states and all(s == "inherited" for s in states):
        raw_v.pop(head, None)  # every cell follows the parent's: the key is the parent's
        return
    block: dict = {}
    if head in SWITCHABLE:
        block["model"] = vs.model(vid, head)
    if head == "fuel":
        texts = {e["field"]: e["value"] for e in entries.get("text", [])}
        block["name"] = texts.get("fuel") or "custom"
        block["source"] = f"{texts.get('fuel_source') or ''}; edited in the workbook {r.path.name}"
    for p in params:
        value = vs.value(vid, p)
        if value is not None:
            block[_field_name(head, p)] = value
    raw_v[head] = block


def _check_text(r: _Reader, e: dict) -> None:
    """A text cell that is not an input (inherits, fuel, its source) must be as written."""
    kind, value, where = r.now.get(e["name"], (None, None, None))
    if kind is None:
        return
    text = "" if value is None else str(value)
    if text.strip() != (e["value"] or "").strip():
        what = {
            "inherits": "which vehicle this one inherits from",
            "fuel": "the fuel (to change it, change its density and gross calorific value below)",
            "fuel_source": "where the fuel's data come from",
        }[e["field"]]
        r.problem(
            where,
            f"was changed to {text!r}, but it is not an input: it says {what}, as the "
            f"scenario gives it (was {e['value']!r}); change it in the scenario "
            "(report --to-yaml writes the workbook's scenario as YAML)",
        )


def _study_files(r: _Reader) -> None:
    """A compare study's series named relative to the scenario's folder: found there still
    (its absolute path), else beside the workbook (a copy carried with it)."""
    if not r.base_dir:
        return
    for study in r.raw.get("studies") or []:
        if not isinstance(study, dict) or not isinstance(study.get("file"), str):
            continue
        given = Path(study["file"])
        if not given.is_absolute() and (Path(r.base_dir) / given).is_file():
            if not (r.path.parent / given).is_file():
                study["file"] = str(Path(r.base_dir) / given)


def _apply_scenario_id(r: _Reader) -> None:
    """The scenario id (About!B3): a new one sends the reports to a folder of their own."""
    for e in r.entries:
        if e["role"] != "scenario_id" or e["name"] not in r.now:
            continue
        kind, value, where = r.now[e["name"]]
        r.locations["scenario"] = where
        text = _text(kind, value)
        if kind == FORMULA:
            r.problem(where, f"holds the formula {value}: type the scenario's id")
        elif text.strip() != e["value"]:
            r.raw["scenario"] = text.strip()


def _apply_constants_and_references(r: _Reader) -> None:
    for e in r.entries:
        if e["role"] not in ("constant", "reference"):
            continue
        now = r.state(e)
        where = r.where(e)
        if e["role"] == "constant":
            key = e["parameter"]
            path, holder = f"constants.{key}", r.raw.get("constants") or {}
            unit = PARAMETER_BY_NAME[key].unit
        else:
            k = e["reference"]
            path, holder, key = f"references[{k}].{e['field']}", r.raw["references"][k], e["field"]
            unit = "L/100 km" if key.endswith("l_100km") else "%"
        r.locations[path] = where
        if e["role"] == "reference":
            r.locations.setdefault(f"references[{e['reference']}]", where)
        if now is not None and now[0] == "text":
            r.problem(where, number_problem(now[1], unit_words(unit)))
        elif r.changed(e, now):
            if now[0] == "value":
                holder[key] = now[1]
            else:
                holder.pop(key, None)
            if e["role"] == "constant":
                r.raw["constants"] = holder


# -- cycles --------------------------------------------------------------------


def _trace(r: _Reader, sheet: str) -> tuple[dict[str, np.ndarray], list[int], dict] | None:
    """The time, speed and grade columns of a vehicle x cycle sheet (None: a problem)."""
    if not r.cells.has_sheet(sheet):
        r.problem(
            None,
            f"the sheet {sheet!r} is missing (renamed or deleted?): it holds a cycle's samples; "
            "give it its name back",
        )
        return None
    rows = r.cells.rows(sheet)
    header = rows[DATA_NAME_ROW] if len(rows) > DATA_NAME_ROW else ()
    cols = {}
    for name in TRACE_COLUMNS:
        if name not in header:
            r.problem(cell_text(sheet, DATA_NAME_ROW, 0), f"has no column {name!r} in row "
                      f"{DATA_NAME_ROW + 1}; undo the change to the sheet's header")  # fmt: skip
            return None
        cols[name] = header.index(name)
    out: dict[str, list[float]] = {n: [] for n in TRACE_COLUMNS}
    where = []
    for i in range(DATA_FIRST_ROW, len(rows)):
        row = rows[i]
        if kind_of(row[cols["time_s"]] if cols["time_s"] < len(row) else None) == BLANK:
            break
        for name, j in cols.items():
            value = row[j] if j < len(row) else None
            if kind_of(value) != NUMBER:
                unit = {"time_s": "s", "speed_kmh": "km/h", "grade": "a fraction (0.04 for 4 %)"}
                r.problem(cell_text(sheet, i, j), number_problem(value, unit[name]))
                return None
            out[name].append(float(value))
        where.append(i)
    return {n: np.array(v, dtype=float) for n, v in out.items()}, where, cols


def _exact(now: np.ndarray, written: np.ndarray) -> np.ndarray:
    """The samples now, with every one still as written (to 16 digits) at its exact value."""
    if now.shape != written.shape:
        return now
    same = np.isclose(now, written, rtol=SAME_REL, atol=0.0) | (now == written)
    return np.where(same, written, now)


def _same_on_every_sheet(r: _Reader, entry: dict, traces: list) -> bool:
    first, sheets = traces[0][0], entry["sheets"]
    for (trace, rows, cols), sheet in zip(traces[1:], sheets[1:], strict=True):
        for name in TRACE_COLUMNS:
            a, b = first[name], trace[name]
            n = min(a.size, b.size)
            bad = np.flatnonzero(a[:n] != b[:n])
            if bad.size or a.size != b.size:
                i = int(bad[0]) if bad.size else n
                row = rows[i] if i < len(rows) else DATA_FIRST_ROW + i
                r.problem(
                    cell_text(sheet, row, cols[name]),
                    f"the cycle {entry['name']!r} differs here from the sheet {sheets[0]!r}: a "
                    "cycle is the same for every vehicle, so edit its samples alike on every "
                    f"sheet of the cycle ({', '.join(repr(s) for s in sheets)})",
                )
                return False
    return True


def _read_cycle(r: _Reader, entry: dict):
    """The cycle of ``entry`` from its sheets: a Cycle for a user cycle, None if unchanged."""
    traces = [t for t in (_trace(r, s) for s in entry["sheets"]) if t is not None]
    if (
        len(traces) != len(entry["sheets"])
        or not traces
        or not _same_on_every_sheet(r, entry, traces)
    ):
        return None
    trace = traces[0][0]
    if entry["builtin"]:
        builtin = cyc.load_builtin(entry["name"])
        given = {"time_s": builtin.time_s, "speed_kmh": builtin.speed_kmh, "grade": builtin.grade}
        for name in TRACE_COLUMNS:
            if (
                _exact(trace[name], given[name]).tobytes()
                != np.asarray(given[name], float).tobytes()
            ):
                r.problem(
                    f"sheet {entry['sheets'][0]!r}",
                    f"the samples of the built-in cycle {entry['name']!r} were changed ({name}): a "
                    "built-in cycle is not an input; to run an edited trace, give it as a user "
                    "cycle (a CSV or .xlsx file named in the scenario's cycles)",
                )
                break
        return None
    data = {n: _exact(trace[n], decode_samples(entry[n])) for n in TRACE_COLUMNS}
    phases = [cyc.Phase(n, float(a), float(b)) for n, a, b in entry["phases"]]
    try:
        return cyc.cycle_from_frame(
            data,
            entry["name"],
            phases=phases,
            title=entry["title"],
            source=f"read from the workbook {r.path.name}, sheet {entry['sheets'][0]!r}",
        )
    except CycleError as err:
        r.problem(
            f"sheet {entry['sheets'][0]!r}", f"{err.where + ': ' if err.where else ''}{err.message}"
        )
        return None


def read_report_workbook(wb, path: Path, texts: dict[str, str]) -> Described:
    """What a workbook ``report`` wrote describes now (see the module docstring)."""
    r = _Reader(wb, Path(path), texts)
    r.read_cells()
    vs = _Vehicles(r)
    for index, raw_v in enumerate(r.raw.get("vehicles") or []):
        if isinstance(raw_v, dict):
            _apply_vehicle(r, vs, index, raw_v)
    _apply_scenario_id(r)
    _study_files(r)
    _apply_constants_and_references(r)
    cycles = list(r.raw.get("cycles") or [])
    for entry in r.cycle_state:
        cycle = _read_cycle(r, entry)
        if cycle is not None:
            cycles[entry["index"]] = cycle
            r.locations[f"cycles[{entry['index']}]"] = f"sheet {entry['sheets'][0]!r}"
    r.raw["cycles"] = cycles
    return Described(r.raw, r.locations, r.problems)
