"""The input workbook: vehicles, cycles and studies described in Excel, no YAML.

:func:`write_input_workbook` writes it (``report --new-workbook``), and
:mod:`.input_reader` reads it back. Both read the layout from here: the sheets,
and each table's columns (:class:`Column`), generated from the model registry
(:mod:`roadload.models`) so that a new model's parameters get their columns.

Each table sheet (Vehicles, Cycles, References, Studies) has a title row, a note,
a row of group titles, a row of labels with units and a row of *keys*
(``mass_kg``), then one row per item; the reader finds its columns by their keys,
not by position. The Scenario and Constants sheets are a label, a value and a help
per row, each value cell a defined name (``scenario_id``, ``g_m_s2``).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from .. import models
from ..cycles import builtin_names
from ..errors import OutputError
from ..exporters.workbook.layout import KIND_INPUT, SOURCE_SHEET, write_source_sheet
from ..exporters.workbook.validation import list_rule, number_rule, range_text
from ..fuels import BUILTIN_FUELS
from ..limits import FIELD_LIMITS, Limit
from ..output import chmod_default
from ..schema import Constants, Vehicle
from ..studies.common import FIELDS, FIGURES

TITLE_ROW, NOTE_ROW, GROUP_ROW, LABEL_ROW, KEY_ROW, FIRST_ROW = range(6)
"""0-based rows of a table sheet: its title, a note, group titles, labels, keys, data."""
CUSTOM_FUEL = "custom"
"""The fuel choice that reads the fuel's density and GCV from their columns."""
STUDY_KINDS = ("sweep", "solve", "models")
"""Study kinds the workbook takes (compare studies are given in YAML)."""
STUDY_KEYS: dict[str, tuple[str, ...]] = {
    "sweep": ("field", "from", "to", "step", "values", "vehicles", "cycles"),
    "solve": ("vehicle", "field", "cycle", "figure", "target", "low", "high", "step"),
    "models": ("vehicles", "cycles"),
}
"""The columns (beside id, kind and title) each study kind reads."""
SELECTOR_TAGS = {"fuel": "name", **{a.key: "model" for a in models.ASPECTS.values() if a.key}}
"""Vehicle columns that choose what their group's other columns mean, and the key
the choice goes under in the group's mapping."""


@dataclass(frozen=True)
class Column:
    """One column of a table sheet."""

    key: str
    """Its key (row 5): the YAML key, or a model parameter's name."""
    label: str
    help: str
    kind: str = "text"
    """``text``, ``number`` or ``choice`` (a dropdown)."""
    unit: str = ""
    group: str = ""
    """Where a vehicle's value goes: "" (top level), ``fuel``, ``road_load`` or an aspect's key."""
    leaf: str = ""
    """Its key inside ``group``."""
    limit: Limit | None = None
    choices: str | None = None
    """The defined name of its dropdown's list."""
    strict: bool = True
    """Whether the dropdown refuses other text (a cycle may also name a sheet)."""
    readers: tuple[str, ...] = ()
    """For a model's parameter: the models that read it."""
    empty: str = ""
    """What an empty cell means, for its input message."""


@dataclass(frozen=True)
class Table:
    sheet: str
    title: str
    note: str
    columns: tuple[Column, ...]
    rows: int
    groups: dict[str, str] = field(default_factory=dict)
    """Group titles, above the group's first column, by the group's name."""

    def keys(self) -> list[str]:
        return [c.key for c in self.columns]


@dataclass(frozen=True)
class Entry:
    """One row of the Scenario or Constants sheet: label | value | help."""

    key: str
    label: str
    help: str
    name: str
    """The value cell's defined name."""
    unit: str = ""
    limit: Limit | None = None
    choices: str | None = None
    """The defined name of its dropdown's list."""


# -- the vehicles' columns, from the registry ----------------------------------------


def _default_text(p: models.Parameter) -> str:
    return "required" if p.default is None else f"empty: {p.default:g}"


def _selector(group: str) -> Column:
    if group == "fuel":
        names = ", ".join(BUILTIN_FUELS)
        return Column(
            "fuel",
            "Fuel",
            f"A built-in fuel ({names}), or {CUSTOM_FUEL}: then give its density and GCV "
            "in the next columns. Required (a variant: empty = its base's).",
            "choice",
            group="fuel",
            choices="list_fuels",
        )
    aspect = next(a for a in models.ASPECTS.values() if a.key == group)
    default = models.default_model(aspect.name).name
    summaries = "; ".join(f"{m.name}: {m.summary}" for m in models.of_aspect(aspect.name))
    return Column(
        group,
        f"{aspect.title} model",
        f"{summaries}. Empty: {default} (a variant: its base's model).",
        "choice",
        group=group,
        choices=f"list_{aspect.name}",
    )


def _parameter_column(p: models.Parameter, group: str, leaf: str) -> Column:
    readers: tuple[str, ...] = ()
    if group in SELECTOR_TAGS and group != "fuel":
        aspect = next(a.name for a in models.ASPECTS.values() if a.key == group)
        readers = tuple(
            m.name for m in models.of_aspect(aspect) if leaf in {q.name for q in m.parameters}
        )
        when = f"Read by the {', '.join(readers)} model; {_default_text(p)}."
    elif group == "fuel":
        when = f"Only for fuel {CUSTOM_FUEL} (then required); a built-in fuel has its own."
    elif group == "road_load":
        when = (
            "Optional: give f0, f1 and f2 together in place of C_D, A and the "
            "rolling-resistance model."
        )
    elif group == "battery":
        when = "Optional: a battery for the mild hybrid (it needs the recovery power); " + (
            "give its usable energy." if p.default is None else f"{_default_text(p)}."
        )
    elif p.name in ("drag_coefficient", "frontal_area_m2"):
        when = "Required unless the road-load coefficients are given."
    elif p.name in Vehicle.model_fields and not Vehicle.model_fields[p.name].is_required():
        default = Vehicle.model_fields[p.name].default
        when = "Optional; empty: " + ("not given." if default is None else f"{default:g}.")
    else:
        when = "Required."
    unit = "-" if p.unit in ("", "-") else p.unit
    return Column(
        p.name,
        f"{p.label} [{unit}]",
        f"{p.label} ({p.symbol}), {p.equation}. {when} A variant: empty = its base's value.",
        "number",
        p.unit,
        group,
        leaf,
        p.limit,
        readers=readers,
        empty=when,
    )


def _vehicle_columns() -> tuple[Column, ...]:
    paths = {param: path for path, param in FIELDS.items() if not path.startswith("constants.")}
    cols = [
        Column("id", "Vehicle id", "A short unique id (letters, digits, - or _). Required."),
        Column("name", "Name", "What reports call it; empty: its id."),
        Column(
            "inherits",
            "Based on (vehicle id)",
            "The id of another vehicle: every empty cell of this row takes that vehicle's value.",
            "choice",
            choices="vehicle_ids",
        ),
    ]
    seen: set[str] = set()
    for p in models.REPORTED_VEHICLE_PARAMETERS:  # the recovery models' (a battery) too
        group, _, leaf = paths[p.name].rpartition(".")
        if group in SELECTOR_TAGS and group not in seen:
            cols.append(_selector(group))
        seen.add(group)
        cols.append(_parameter_column(p, group, leaf))
    return tuple(cols)


def _groups() -> dict[str, str]:
    out = {"fuel": "Fuel (custom: give its density and GCV)"}
    out |= {
        a.key: f"{a.title}: choose a model, fill in its parameters"
        for a in models.ASPECTS.values()
        if a.key
    }
    out["road_load"] = "Road load (optional: replaces C_D, A and the rolling-resistance model)"
    out["battery"] = "Battery (optional: the mild hybrid stores what it recovers)"
    return out


VEHICLES = Table(
    "Vehicles",
    "Vehicles: one row per vehicle",
    "Yellow cells are inputs; an empty cell is not given (the default applies, or, for a "
    "variant, the value of the vehicle it is based on). Row 5 holds the keys roadload "
    "reads the columns by: do not change them.",
    _vehicle_columns(),
    50,
    _groups(),
)


def _number(key: str, label: str, help: str, limit: Limit | None = None) -> Column:
    unit = limit.unit if limit else ""
    head = f"{label} [{unit}]" if unit else label
    return Column(key, head, help, "number", unit, limit=limit)


CYCLES = Table(
    "Cycles",
    "Cycles: one row per drive cycle",
    "cycle: a built-in cycle (the dropdown), or the name of a sheet of this workbook with "
    "columns time_s, speed_kmh (or speed_m_s, speed_mph) and grade (optional, rise/run).",
    (
        Column(
            "cycle",
            "Cycle or sheet",
            "A built-in cycle, or the name of a sheet of this workbook holding a user cycle.",
            "choice",
            choices="list_cycles",
            strict=False,
        ),
        Column("name", "Name", "A user cycle's name in reports; empty: the sheet's name."),
        Column("title", "Title", "A user cycle's title; empty: where it is read from."),
        Column(
            "phases",
            "Phases",
            "A user cycle's phases, optional: NAME START-END [s] separated by ';', "
            "e.g. 'town 0-300; road 300-600'. Empty: one phase.",
        ),
    ),
    20,
)

REFERENCES = Table(
    "References",
    "References: values to compare a vehicle on a cycle with (Eq. 18), optional",
    "A row per vehicle and cycle; give fuel_l_100km, hybrid_fuel_l_100km or both.",
    (
        Column("vehicle", "Vehicle id", "The vehicle compared.", "choice", choices="vehicle_ids"),
        Column("cycle", "Cycle", "The cycle's name as in the Cycles sheet.", strict=False),
        _number(
            "fuel_l_100km",
            "Fuel consumption",
            "From another model or a test.",
            FIELD_LIMITS["references.fuel_l_100km"],
        ),
        _number(
            "hybrid_fuel_l_100km",
            "Hybrid fuel consumption",
            "With braking energy recovered.",
            FIELD_LIMITS["references.hybrid_fuel_l_100km"],
        ),
        Column("source", "Source", "Where the values come from."),
    ),
    20,
)

STUDIES = Table(
    "Studies",
    "Studies: one row per study, optional (compare studies: give them in YAML)",
    "sweep: vary field over from/to/step or a list of values; solve: the field's value "
    "between low and high at which figure equals target; models: each model in turn.",
    (
        Column("id", "Study id", "A short unique id."),
        Column("kind", "Kind", "sweep, solve or models.", "choice", choices="list_study_kinds"),
        Column("title", "Title", "What reports call it."),
        Column(
            "field",
            "Field",
            "The vehicle field varied (sweep, solve).",
            "choice",
            choices="list_fields",
        ),
        _number("from", "From", "sweep: the first value."),
        _number("to", "To", "sweep: the last value."),
        _number("step", "Step", "sweep: the step; solve: the step of the sweep shown beside it."),
        Column("values", "Values", "sweep, in place of from/to/step: numbers separated by ';'."),
        Column("vehicles", "Vehicles", "sweep, models: vehicle ids separated by ';'; empty: all."),
        Column("cycles", "Cycles", "sweep, models: cycle names separated by ';'; empty: all."),
        Column("vehicle", "Vehicle", "solve: the vehicle.", "choice", choices="vehicle_ids"),
        Column("cycle", "Cycle", "solve: the cycle."),
        Column(
            "figure",
            "Figure",
            "solve: the summary figure; empty: hybrid_fuel_l_100km.",
            "choice",
            choices="list_figures",
        ),
        _number("target", "Target", "solve: the figure's value sought."),
        _number("low", "Low bound", "solve: the field's lowest value."),
        _number("high", "High bound", "solve: the field's highest value."),
    ),
    20,
)

TABLES = (VEHICLES, CYCLES, REFERENCES, STUDIES)

SCENARIO_ENTRIES = (
    Entry("scenario", "Scenario id", "A short id; reports are named by it.", "scenario_id"),
    Entry("title", "Title", "A one-line title for the reports.", "scenario_title"),
    Entry("description", "Description", "What the scenario is for.", "scenario_description"),
    Entry(
        "baseline",
        "Baseline vehicle",
        "The vehicle the others are compared with; empty: the first.",
        "scenario_baseline",
        choices="vehicle_ids",
    ),
)
CONSTANT_ENTRIES = tuple(
    Entry(
        p.name,
        p.label,
        f"{p.label} ({p.symbol}), {p.equation}; empty: {Constants.model_fields[p.name].default:g}.",
        p.name,
        p.unit,
        p.limit,
    )
    for p in models.CONSTANT_PARAMETERS
)
ENTRY_SHEETS = {"Scenario": SCENARIO_ENTRIES, "Constants": CONSTANT_ENTRIES}
ENTRY_FIRST_ROW = 2
"""0-based row of the first entry of the Scenario and Constants sheets (B3)."""
REQUIRED_SHEETS = ("Scenario", "Vehicles", "Cycles", "Constants", "References", "Studies")
"""The sheets the reader reads (About, Lists and the user cycles' sheets aside)."""


# -- the example: the paper's reference car and a variant --------------------------

EXAMPLE = {
    "Scenario": {
        "scenario": "paper-example",
        "title": "The paper's reference car (Table 1) and a heavier variant",
        "description": "An example input workbook: change the yellow cells, then run "
        "'report FILE.xlsx'.",
    },
    "Vehicles": [
        {
            "id": "ref-1200",
            "name": "Reference car (Table 1)",
            "mass_kg": 1200,
            "drag_coefficient": 0.30,
            "frontal_area_m2": 2.0,
            "engine_efficiency": 0.24,
            "driveline_efficiency": 0.92,
            "recovery_efficiency": 0.65,
            "fuel": "E10",
            "rolling_resistance": "speed_linear",
            "rotating_masses": "speed_based",
        },
        {"id": "ref-1400", "name": "Heavier variant", "inherits": "ref-1200", "mass_kg": 1400},
    ],
    "Cycles": [
        {"cycle": "wltc_class3b"},
        {"cycle": "nedc"},
        {"cycle": "cycle_example"},  # a user cycle: its sheet, as a user's would be
    ],
    "References": [],
    "Studies": [
        {
            "id": "mass-sweep",
            "kind": "sweep",
            "title": "Fuel consumption against mass",
            "field": "mass_kg",
            "from": 1000,
            "to": 1600,
            "step": 200,
            "vehicles": "ref-1200",
        }
    ],
}
"""The example workbook's inputs, by sheet (a table's rows by column key)."""
EXAMPLE_CYCLE_SHEET = "cycle_example"


def example_cycle() -> dict[str, list[float]]:
    """The example user cycle: 0 to 50 km/h in 20 s, 20 s at 50 km/h, a stop in 20 s."""
    speeds = [2.5 * t for t in range(20)] + [50.0] * 21 + [50.0 - 2.5 * t for t in range(1, 21)]
    return {
        "time_s": [float(t) for t in range(len(speeds))],
        "speed_kmh": speeds,
        "grade": [0.0] * len(speeds),
    }


ABOUT = (
    "roadload input workbook",
    "",
    "Describe vehicles, drive cycles and studies here, without YAML; then run",
    "    report FILE.xlsx",
    "which reads this workbook as a scenario and writes the reports.",
    "",
    "Yellow cells are inputs. An empty cell is not given: the default applies (each",
    "column's comment and input message say which), or, for a vehicle based on another,",
    "that vehicle's value. Type numbers alone, without units; type values, not formulas.",
    "",
    "Scenario: its id (required), title, description and baseline vehicle.",
    "Vehicles: one row per vehicle. Choose a rolling-resistance and a rotating-mass model",
    "  and fill in the parameters of the model chosen only; or give the road-load",
    "  coefficients f0, f1, f2 in place of C_D, A and the rolling-resistance model.",
    "  A fuel is a built-in one, or custom with its density and GCV.",
    "Cycles: a built-in cycle, or the name of a sheet of this workbook holding a user",
    "  cycle: columns time_s, speed_kmh (or speed_m_s or speed_mph), grade (optional),",
    f"  as the sheet {EXAMPLE_CYCLE_SHEET} of the example workbook.",
    "Constants, References: optional. Studies: sweep, solve or models, optional",
    "  (compare studies are given in YAML).",
    "",
    "Row 5 of the table sheets holds the keys roadload reads the columns by, and the",
    "sheets' names matter: do not change them, nor delete a column.",
)


# -- writing --------------------------------------------------------------------------


def _formats(wb) -> dict:
    return {
        "title": wb.add_format({"bold": True, "font_size": 14}),
        "note": wb.add_format({"italic": True, "font_color": "#555555"}),
        "group": wb.add_format({"bold": True, "font_color": "#1F4E79"}),
        "label": wb.add_format({"bold": True, "text_wrap": True, "valign": "top", "border": 1}),
        "key": wb.add_format({"font_color": "#808080", "font_size": 8, "border": 1}),
        "input": wb.add_format({"bg_color": "#FFF2CC", "border": 1, "border_color": "#BFBFBF"}),
    }


def _lists(wb) -> None:
    from xlsxwriter.utility import xl_col_to_name

    ws = wb.add_worksheet("Lists")
    lists = {"list_fuels": [*BUILTIN_FUELS, CUSTOM_FUEL]}
    lists |= {
        f"list_{a.name}": [m.name for m in models.of_aspect(a.name)]
        for a in models.ASPECTS.values()
        if a.key
    }
    lists |= {
        "list_cycles": builtin_names(),
        "list_study_kinds": list(STUDY_KINDS),
        "list_fields": list(FIELDS),
        "list_figures": list(FIGURES),
    }
    for col, (name, items) in enumerate(lists.items()):
        ws.write_string(0, col, name)
        for row, item in enumerate(items, start=1):
            ws.write_string(row, col, item)
        letter = xl_col_to_name(col)
        wb.define_name(name, f"=Lists!${letter}$2:${letter}${len(items) + 1}")
    first, last = FIRST_ROW + 1, FIRST_ROW + VEHICLES.rows
    wb.define_name("vehicle_ids", f"=Vehicles!$A${first}:$A${last}")
    ws.hide()


def _clip(text: str, n: int = 255) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _rule(c: Column, col: int) -> dict:
    """The data validation of a column's input cells."""
    title = c.key[:32]
    if c.kind == "number" and c.limit is not None:
        quantity = c.label.split(" [")[0]
        return number_rule(FIRST_ROW, col, c.limit, title, quantity, c.empty.rstrip("."))
    if c.kind == "choice":
        rule = list_rule(c.choices, title, c.help)
        rule["error_title"] = f"{c.key}: not in the list"[:32]
        if not c.strict:
            rule["error_type"] = "information"
            rule["error_message"] = _clip(f"Not in the list. {c.help}")
        return rule
    return {"validate": "any", "input_title": title, "input_message": _clip(c.help)}


def _write(ws, row: int, col: int, value, fmt) -> None:
    if value is None:
        ws.write_blank(row, col, None, fmt)
    elif isinstance(value, str):
        ws.write_string(row, col, value, fmt)
    else:
        ws.write_number(row, col, value, fmt)


def _table(wb, table: Table, rows: list[dict], f: dict) -> None:
    ws = wb.add_worksheet(table.sheet)
    ws.write_string(TITLE_ROW, 0, table.title, f["title"])
    ws.write_string(NOTE_ROW, 0, table.note, f["note"])
    seen: set[str] = set()
    for col, c in enumerate(table.columns):
        if c.group in table.groups and c.group not in seen:
            ws.write_string(GROUP_ROW, col, table.groups[c.group], f["group"])
        seen.add(c.group)
        ws.write_string(LABEL_ROW, col, c.label, f["label"])
        ws.write_comment(LABEL_ROW, col, c.help, {"x_scale": 2, "y_scale": 2})
        ws.write_string(KEY_ROW, col, c.key, f["key"])
        ws.data_validation(FIRST_ROW, col, FIRST_ROW + table.rows - 1, col, _rule(c, col))
        ws.set_column(col, col, max(12, min(24, len(c.label) * 0.6 + 4)))
        for r in range(table.rows):
            value = rows[r].get(c.key) if r < len(rows) else None
            _write(ws, FIRST_ROW + r, col, value, f["input"])
    ws.set_row(LABEL_ROW, 45)
    ws.freeze_panes(FIRST_ROW, 1)
    # print: landscape, the rows filled in and a few more, about ten columns a page wide,
    # the headers and the id column on every page
    _print(
        ws,
        FIRST_ROW + max(len(rows), 1) + 4,
        len(table.columns) - 1,
        wide=-(-len(table.columns) // 10),
    )
    ws.repeat_rows(TITLE_ROW, KEY_ROW)
    ws.repeat_columns(0)


def _print(ws, last_row: int, last_col: int, wide: int = 1) -> None:
    """A4 landscape, ``wide`` pages wide, as many tall as needed, over the area given."""
    ws.set_landscape()
    ws.set_paper(9)
    ws.fit_to_pages(wide, 0)
    ws.print_area(0, 0, last_row, last_col)


def _entries(wb, sheet: str, entries: tuple[Entry, ...], values: dict, f: dict) -> None:
    ws = wb.add_worksheet(sheet)
    ws.write_string(0, 0, sheet, f["title"])
    for col, head in enumerate(("What", "Value", "Help")):
        ws.write_string(ENTRY_FIRST_ROW - 1, col, head, f["label"])
    for k, e in enumerate(entries):
        row = ENTRY_FIRST_ROW + k
        ws.write_string(row, 0, e.label + (f" [{e.unit}]" if e.unit else ""))
        _write(ws, row, 1, values.get(e.key), f["input"])
        help = e.help + (f" Allowed: {range_text(e.limit)}." if e.limit else "")
        ws.write_string(row, 2, help, f["note"])
        wb.define_name(e.name, f"={sheet}!$B${row + 1}")
        if e.limit is not None:
            ws.data_validation(row, 1, row, 1, number_rule(row, 1, e.limit, e.key, e.label, ""))
        elif e.choices:
            ws.data_validation(row, 1, row, 1, list_rule(e.choices, e.key, e.help))
    ws.set_column(0, 0, 30)
    ws.set_column(1, 1, 40)
    ws.set_column(2, 2, 80)
    _print(ws, ENTRY_FIRST_ROW + len(entries), 2)


def _about(wb, f: dict) -> None:
    ws = wb.add_worksheet("About")
    for row, line in enumerate(ABOUT):
        ws.write_string(row, 0, line, f["title"] if row == 0 else None)
    ws.set_column(0, 0, 100)
    _print(ws, len(ABOUT), 0)
    ws.activate()


def _cycle_sheet(wb, f: dict) -> None:
    ws = wb.add_worksheet(EXAMPLE_CYCLE_SHEET)
    for col, (key, values) in enumerate(example_cycle().items()):
        ws.write_string(0, col, key, f["label"])
        for row, value in enumerate(values, start=1):
            ws.write_number(row, col, value, f["input"])


def _exists(path: Path) -> OutputError:
    return OutputError(
        f"{path}: already exists; roadload does not overwrite it: choose another name "
        "or remove the file"
    )


def _fill(wb, given: dict, example: bool) -> None:
    """Every sheet of the input workbook, in order."""
    f = _formats(wb)
    _about(wb, f)
    constants = {e.key: Constants.model_fields[e.key].default for e in CONSTANT_ENTRIES}
    _entries(wb, "Scenario", SCENARIO_ENTRIES, given.get("Scenario", {}), f)
    for table in TABLES[:2]:
        _table(wb, table, given.get(table.sheet, []), f)
    _entries(wb, "Constants", CONSTANT_ENTRIES, constants, f)
    for table in TABLES[2:]:
        _table(wb, table, given.get(table.sheet, []), f)
    if example:
        _cycle_sheet(wb, f)
    _lists(wb)
    write_source_sheet(wb.add_worksheet(SOURCE_SHEET), KIND_INPUT, {})


def write_input_workbook(path: Path, example: bool = False) -> Path:
    """Write an input workbook at ``path`` (a new file) and return the path.

    ``example``: filled in with the paper's reference car, a variant of it, two
    cycles and a sweep, so that it runs as it is. Raises
    :class:`~roadload.errors.OutputError` if ``path`` exists.
    """
    import xlsxwriter

    path = Path(path)
    if path.suffix.lower() != ".xlsx":
        raise OutputError(f"{path}: an input workbook is an .xlsx file; name it FILE.xlsx")
    if path.exists() or path.is_symlink():
        raise _exists(path)
    given = EXAMPLE if example else {}
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    tmp = Path(name)
    try:
        wb = xlsxwriter.Workbook(str(tmp))
        _fill(wb, given, example)
        wb.close()
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        chmod_default(tmp, directory=False)
        try:  # a hard link is created only where no file is: never over one made meanwhile
            os.link(tmp, path)
        except FileExistsError:
            raise _exists(path) from None
        except OSError:  # a file system without hard links
            if path.exists():
                raise _exists(path) from None
            os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
