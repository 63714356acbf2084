"""Workbooks as scenarios: Excel in, not only Excel out.

Two kinds of workbook are read, both marked by their very hidden source sheet
(:data:`~roadload.exporters.workbook.layout.SOURCE_SHEET`):

* a workbook ``report`` wrote (:mod:`.report_reader`): the Parameters sheet's
  input cells by their defined names, the model dropdowns, the constants, the
  references and the user cycles' samples, over the scenario it was written
  from (kept on the source sheet);
* an input workbook (:mod:`.template` writes it, :mod:`.input_reader` reads it):
  a Vehicles sheet with a row per vehicle, Cycles, Constants, References and
  Studies sheets, for people who do not write YAML.

Either becomes the mapping a YAML file would load as (:class:`.located.Described`)
and is validated exactly as one is, every problem named by its cell
(:func:`.located.parse_described`). :func:`read_scenario` reads any scenario file.
"""

from __future__ import annotations

from pathlib import Path

from ..exporters.workbook.layout import KIND_REPORT
from ..scenario import Scenario, load_scenario
from .located import Described, parse_described
from .opening import is_workbook_path, open_workbook, read_source


def describe_workbook(path: str | Path) -> Described:
    """What a roadload workbook describes, not yet validated (see :func:`read_workbook`)."""
    path = Path(path)
    wb = open_workbook(path)
    try:
        kind, texts = read_source(wb, path)
        if kind == KIND_REPORT:
            from .report_reader import read_report_workbook as reader
        else:
            from .input_reader import read_input_workbook as reader
        return reader(wb, path, texts)
    finally:
        wb.close()


def read_workbook(path: str | Path) -> Scenario:
    """The scenario a roadload workbook describes, validated as a YAML scenario is.

    Raises :class:`~roadload.errors.ScenarioError` naming the sheet, the cell, its
    defined name and the value at fault.
    """
    return parse_described(describe_workbook(path), path)


def read_scenario(path: str | Path) -> Scenario:
    """Any scenario file: a workbook (by its suffix) or YAML."""
    return read_workbook(path) if is_workbook_path(path) else load_scenario(path)


def peek_id(path: str | Path) -> str | None:
    """The scenario id a roadload workbook gives, read cheaply (None: not known)."""
    from ..yamlio import load_yaml_text
    from .cells import Cells

    try:
        wb = open_workbook(path)
    except Exception:  # a guess only: reading the workbook reports what is wrong
        return None
    try:
        kind, texts = read_source(wb, Path(path))
        # both kinds hold the id in a cell named scenario_id (an input: it may be edited)
        sid, where = Cells(wb, Path(path)).value_of("scenario_id")
        if where is None and kind == KIND_REPORT:
            raw = load_yaml_text(texts.get("scenario", ""), path)
            sid = raw.get("scenario") if isinstance(raw, dict) else None
        if isinstance(sid, str):
            sid = sid.strip()
        return sid if isinstance(sid, str) else None
    except Exception:
        return None
    finally:
        wb.close()


__all__ = [
    "Described",
    "describe_workbook",
    "is_workbook_path",
    "peek_id",
    "read_scenario",
    "read_workbook",
]
