"""The Excel workbook: the paper's method written into the cells as formulas.

One ``<scenario>.xlsx`` per scenario, written with XlsxWriter in
constant-memory mode (rows are streamed to disk in order, so memory stays
flat on large scenarios). Sheets, in order:

* ``About`` (:mod:`.about`): title, scenario, tool version, input files with
  SHA-256, the method with its equation numbers, the discretisation
  conventions and a legend of the per-interval columns;
* ``Parameters`` (:mod:`.parameters_sheet`): one column per vehicle with
  every number the engine read (:attr:`roadload.run.ScenarioResult.vehicles`)
  and the scenario constants. Each value is a defined name
  (``ref_1200_mass_kg``, ``g_m_s2``...), and these cells are the only inputs
  the formulas read; each has the schema's range as data validation
  (:mod:`.validation`). Each vehicle's rolling-resistance and rotating-mass
  model is a dropdown the model-dependent columns CHOOSE their formula by, and
  every model's parameters have a cell for every vehicle
  (:mod:`.input_cells`); a variant's inherited parameters are formulas of its
  parent's cells;
* ``Summary`` (:mod:`.summary_sheet`): the answer first (L/100 km
  conventional and mild hybrid, saving, references, with a bar chart), then per
  cycle and per phase every figure a formula over the vehicle x cycle sheets
  (Eq. 17, 18, 20);
* one sheet per vehicle x cycle (:mod:`.cycles_sheets`): time, speed and
  grade as values, every other column of :data:`roadload.columns.COLUMNS` a
  formula compiled (:mod:`.formulas`) from the registry's templates for the
  vehicle's models, with four native charts beside the table (speed,
  acceleration, cumulative work, cumulative fuel, with the phase starts);
* ``Studies`` (:mod:`.studies_sheet`, only when the scenario has studies):
  one table per study for people (units, digits by significance, a chart per
  sweep and solve, a solve's Goal Seek recipe), as values, and the studies
  that could not run with the reason, in the file's order.

The About sheet also lists the run's warnings, the files of other formats
that are older than this run's inputs, and the facts of every cycle's trace
(duration, distance, top speed, extremes), so that a unit slip is seen.

The workbook reads the run's result only (its vehicles' parameters and
models, its constants, tables and summaries) and the registries of
:mod:`roadload.models` and :mod:`roadload.columns`. That the formulas give the
engine's numbers, for every model, is tested (``tests/_formula_check.py``),
not checked at every export.

A sheet holds :data:`SHEET_MAX_ROWS` rows: :func:`check_limits` refuses, before
any engine work, a cycle too long for its sheet. The file is written with
ZIP64 allowed, which changes no byte of a workbook that does not need it
(Python's zipfile adds ZIP64 records only to members near 2 GiB and archives
beyond 4 GiB), so builds stay byte-identical.

Every formula cell stores the engine's value as its cached result, so readers
that do not recalculate (pandas, previewers, LibreOffice by default) show the
right numbers. A column whose formula cannot be rendered raises
:class:`~roadload.errors.ExportError`: the workbook never freezes values in
place of the method.
"""

from __future__ import annotations

from pathlib import Path

import xlsxwriter

from ...naming import safe_name
from ...output import staged_file
from ...run import ScenarioResult
from .. import notes
from .about import SCENARIO_ID_CELL, write_about
from .cycles_sheets import write_data_sheet
from .formats import Formats
from .formulas import SUMMARY_FORMULAS, CompiledColumn, compile_columns, compile_template
from .layout import (
    DATA_FIRST_ROW,
    DATA_NAME_ROW,
    FIXED_SHEETS,
    MAX_CYCLE_SAMPLES,
    SHEET_MAX_ROWS,
    check_limits,
    defined_names,
    quote_sheet,
    sheet_names,
)
from .parameters_sheet import write_parameters
from .plan import DataSheet, plan_sheets
from .source import SourceState, write_source
from .studies_sheet import write_studies
from .summary_sheet import write_summary

__all__ = [
    "DATA_FIRST_ROW",
    "DATA_NAME_ROW",
    "FIXED_SHEETS",
    "MAX_CYCLE_SAMPLES",
    "SHEET_MAX_ROWS",
    "SUMMARY_FORMULAS",
    "CompiledColumn",
    "DataSheet",
    "check_limits",
    "compile_columns",
    "compile_template",
    "defined_names",
    "plan_sheets",
    "quote_sheet",
    "sheet_names",
    "write_workbook",
]


def write_workbook(result: ScenarioResult, folder: Path, context: dict) -> list[Path]:
    """Write ``folder/<scenario>.xlsx``; returns ``[path]``.

    ``context`` is :func:`roadload.report.report_context`'s: ``version``,
    ``inputs`` and ``build_time`` (the document's fixed creation date, so the
    same inputs give the same bytes). Raises :class:`ExportError`, before any
    file is created, when a column cannot be written as a formula.
    """
    check_limits(result.scenario)
    names, plans = plan_sheets(result)
    path = Path(folder) / f"{safe_name(result.scenario.id)}.xlsx"
    with staged_file(path) as tmp:
        wb = xlsxwriter.Workbook(
            str(tmp),
            {
                "constant_memory": True,
                "strings_to_formulas": False,
                "strings_to_urls": False,
                "strings_to_numbers": False,
                # a long cycle's sheet can pass 2 GiB; no byte changes below that
                "use_zip64": True,
            },
        )
        try:
            _write_all(wb, result, context, names, plans)
        finally:
            wb.close()
    return [path]


def _write_all(wb, result: ScenarioResult, context: dict, names, plans) -> None:
    scenario = result.scenario
    wb.set_properties(
        {
            "title": scenario.title,
            "subject": f"roadload scenario {scenario.id}",
            "author": "roadload",
            "comments": f"written by roadload {context['version']}",
            "created": context["build_time"],
        }
    )
    f = Formats(wb)
    # the answer first: the Summary opens the workbook and its printout
    summary = wb.add_worksheet("Summary")
    params = wb.add_worksheet("Parameters")
    about = wb.add_worksheet("About")
    summary.activate()
    data_sheets = [wb.add_worksheet(p.sheet) for p in plans]
    has_studies = bool(result.studies or result.failed_studies)
    studies = wb.add_worksheet("Studies") if has_studies else None
    write_about(about, f, result, context, plans, names)
    wb.define_name("scenario_id", f"={SCENARIO_ID_CELL}")
    state = SourceState()
    state.add("scenario_id", "scenario_id", "text", scenario.id)
    write_parameters(wb, params, f, result, names, state)

    def on_ref(plan, name, row, col, value):
        state.reference(result, plan, name, row, col, value)

    goal_cells = write_summary(wb, summary, f, result, plans, on_ref)
    for ws, plan in zip(data_sheets, plans, strict=True):
        write_data_sheet(wb, ws, f, plan, result.table(plan.vehicle_id, plan.cycle_name))
    if studies is not None:
        for vid, vehicle_names in names.items():
            goal_cells |= {(vid, k): name for k, name in vehicle_names.items()}
        write_studies(studies, f, notes.ordered_studies(result), goal_cells, wb)
    write_source(wb, result, state, plans)
