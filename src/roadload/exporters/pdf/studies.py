"""One builder per study kind, dispatched by the type of the study's result.

:data:`BUILDERS` is keyed by the classes of
:data:`roadload.study_results.RESULT_TYPES`; a result of any other type is an
error (there is no generic section). Each builder returns the study's facts,
figures and tables, unnumbered; :func:`study_section` wraps them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import pandas as pd
from markupsafe import Markup

from ...problems import StudyFailure
from ...study_results import (
    CompareResult,
    ModelsResult,
    SolveResult,
    StudyResult,
    SweepResult,
)
from .. import figures as figs
from .. import notes
from . import context as c
from .format import axis_text, capital, distinct, field_label, fmt, lower, significant, with_unit

_STUDY_FIGURES = (
    "traction_work_mj",
    "recoverable_work_mj",
    "fuel_l_100km",
    "hybrid_fuel_l_100km",
    "fuel_saving_pct",
)
"""Summary columns a study table prints (the CSV beside the report has them all)."""

Parts = tuple[tuple[c.Fact, ...], tuple[c.Figure, ...], tuple[c.Table, ...]]


def _rows_table(
    df: pd.DataFrame,
    names: list[str],
    caption: str,
    strong=None,
    units: dict | None = None,
    formats: dict | None = None,
) -> c.Table:
    """A table of some columns of a study's rows; ``strong`` marks rows (a boolean array).

    ``units`` gives a column a unit the registry does not know (a solve's target has
    its figure's unit); ``formats`` a column its own formatting function.
    """
    names = [n for n in names if n in df.columns]
    units, formats = units or {}, formats or {}
    columns, units_ = [], []
    for name in names:
        label, symbol, unit = field_label(str(name))
        unit = units.get(name, unit)
        numeric = pd.api.types.is_numeric_dtype(df[name])
        columns.append(c.column(capital(label), unit, symbol, numeric))
        units_.append(unit)
    rows = []
    for k, rec in enumerate(df[names].itertuples(index=False)):
        cells = tuple(
            formats[n](v) if n in formats else fmt(v, u)
            for n, v, u in zip(names, rec, units_, strict=True)
        )
        rows.append(c.Row(cells, bool(strong[k]) if strong is not None else False))
    return c.table(caption, columns, rows, size="small")


def sweep_parts(study: SweepResult) -> Parts:
    df, column = study.table, study.column
    label, _, unit = field_label(column)
    derived = [n for n in ("gamma_at_reference_speed", "overall_ratio") if n in df.columns]
    digits = distinct(df[column], 3)
    groups = [
        {
            "label": f"{vehicle} / {cycle}",
            "x": part[column].to_numpy(dtype=float),
            "conventional": part["fuel_l_100km"].to_numpy(dtype=float),
            "hybrid": part["hybrid_fuel_l_100km"].to_numpy(dtype=float),
        }
        for (vehicle, cycle), part in df.groupby(["vehicle", "cycle"], sort=False)
    ]
    figures = ()
    if len(df[column].unique()) > 1:
        figures = (
            c.Figure(
                f"{study.title}: consumption, conventional and mild hybrid, against "
                f"{lower(label)}.",
                ("study_sweep", {"groups": groups, "xlabel": axis_text(label, unit)}),
            ),
        )
    table = _rows_table(
        df,
        [column, *derived, "vehicle", "cycle", *_STUDY_FIGURES],
        f"{study.title}: figures at each value of {lower(label)}.",
        formats={
            column: lambda v: f"{v:.{digits}f}",  # the digits that tell the values apart
            **{n: (lambda v: f"{v:.3f}") for n in derived},  # Table 2's digits
        },
    )
    vals = study.values
    facts = [
        c.Fact("Field", Markup("<code>{}</code>").format(study.field)),
        c.Fact(
            "Values",
            f"{len(vals)}, from {with_unit(f'{min(vals):.{digits}f}', unit)} to "
            f"{with_unit(f'{max(vals):.{digits}f}', unit)}",
        ),
        c.Fact("Vehicles", ", ".join(study.vehicles)),
        c.Fact("Cycles", ", ".join(study.cycles)),
    ]
    if study.skipped:  # a field only some vehicles have: the others are left out, and said
        text = "; ".join(f"{s.vehicle}: {s.reason}" for s in study.skipped)
        facts.append(c.Fact("Skipped", text))
    if derived:
        facts.append(
            c.Fact(
                "Extra columns",
                "gamma at the reference speed (Eq. 8) and the "
                "overall ratio that gives it (Eq. 23), as in the paper's Table 2",
            )
        )
    return tuple(facts), figures, (table,)


def _solve_facts(study: SolveResult, unit: str, flabel: str, funit: str) -> list[c.Fact]:
    solution = float(study.solution)
    low, high = study.bounds
    facts = [
        c.Fact("Field", Markup("<code>{}</code> of {}").format(study.field, study.vehicle)),
        c.Fact("Cycle", study.cycle),
        c.Fact("Condition", capital(study.condition or _target_text(study, flabel, funit))),
        c.Fact(
            "Bounds", f"{with_unit(fmt(low, unit), unit)} to {with_unit(fmt(high, unit), unit)}"
        ),
        c.Fact(
            "Solution",
            Markup("<strong>{}</strong>").format(with_unit(significant(solution, unit), unit)),
        ),
    ]
    grid = study.grid
    if grid is not None:
        facts.append(c.Fact("On the study's grid", grid_text(study, unit, funit)))
    if study.published_value is not None:
        facts += [
            c.Fact(
                "Published value",
                f"{with_unit(f'{study.published_value:g}', unit)} "
                f"({study.published_source or 'as quoted by the scenario'})",
            ),
            c.Fact("Difference", difference_text(study, unit)),
        ]
        if grid is not None:
            facts.append(c.Fact("Why they differ", why_text(study, unit)))
    return facts


def _target_text(study: SolveResult, flabel: str, funit: str) -> str:
    target = study.target
    value = with_unit(fmt(target.value, funit), funit)
    if target.vehicle is None:
        return f"{flabel} = {value}"
    return f"{flabel} equals the {field_label(target.figure)[0]} of {target.vehicle}, {value}"


def difference_text(study: SolveResult, unit: str) -> str:
    """This tool against the published value, in one sign, and Eq. (18) as the paper uses it."""
    words = "below" if study.difference < 0 else "above"
    text = f"{with_unit(f'{study.difference:+.1f}', unit)}"
    if study.delta_pct is None:
        return text
    return (
        f"{text}: this tool's value is {abs(study.delta_pct):.2f} % {words} the published one "
        f"(Eq. (18), published minus this tool over published: {study.difference_pct:+.2f} %)"
    )


def grid_text(study: SolveResult, unit: str, funit: str) -> str:
    """Where the solution falls on the study's grid, as a sentence."""
    g = study.grid
    flabel = field_label(study.figure)[0]
    below, above = (with_unit(fmt(v, funit), funit) for v in (g.below_figure, g.above_figure))
    return (
        f"stepping {study.column} by {with_unit(f'{g.step:g}', unit)}, the answer lies between "
        f"{with_unit(f'{g.below:g}', unit)} ({flabel} {below}) "
        f"and {with_unit(f'{g.above:g}', unit)} ({above}); "
        f"the target is {with_unit(fmt(study.target.value, funit), funit)}"
    )


def why_text(study: SolveResult, unit: str) -> str:
    """Why the solution differs from the published value, when the study names a step."""
    g = study.grid
    sol = with_unit(significant(float(study.solution), unit), unit)
    pub = with_unit(f"{study.published_value:g}", unit)
    return (
        f"this tool solves the condition exactly ({sol}); the source stepped the field by "
        f"{with_unit(f'{g.step:g}', unit)} and reported a grid value ({pub}). On that grid the "
        f"condition changes sign between {with_unit(f'{g.below:g}', unit)} and "
        f"{with_unit(f'{g.above:g}', unit)}."
    )


def solve_headline(study: SolveResult) -> str:
    """The solve's answer in one sentence, for the summary page."""
    _, _, unit = field_label(study.column)
    sol = with_unit(significant(float(study.solution), unit), unit)
    label = lower(field_label(study.column)[0])
    text = f"{study.title}: {label} of {study.vehicle} = {sol}"
    if study.condition:
        text += f", where {study.condition}"
    if study.published_value is not None:
        text += f"; the source reported {with_unit(f'{study.published_value:g}', unit)}"
        if study.grid is not None:
            text += (
                f" from a {with_unit(f'{study.grid.step:g}', unit)} grid (on that grid: between "
                f"{with_unit(f'{study.grid.below:g}', unit)} and "
                f"{with_unit(f'{study.grid.above:g}', unit)})"
            )
    return text + "."


def _solve_comparison(study: SolveResult, unit: str) -> c.Table:
    solution = float(study.solution)
    at, other = study.figures_at_solution, study.target_vehicle_figures
    names = [
        "fuel_l_100km",
        "hybrid_fuel_l_100km",
        "traction_work_mj",
        "recoverable_work_mj",
        "fuel_saving_pct",
    ]
    cols = [
        c.column("Figure", numeric=False),
        c.column("Unit", numeric=False),
        c.column(f"{study.vehicle} at {with_unit(significant(solution, unit), unit)}"),
    ]
    if other:
        cols.append(c.column(f"{study.target.vehicle} (target)"))
    rows = []
    for n in names:
        lab, _, u = field_label(n)
        cells = [capital(lab), figs.unit_text(u), fmt(at[n], u)]
        if other:
            cells.append(fmt(other[n], u))
        rows.append(c.Row(tuple(cells), n == study.figure))
    return c.table(f"{study.title}: figures at the solution.", cols, rows, size="small")


def solve_parts(study: SolveResult) -> Parts:
    df, column, figure_name = study.table, study.column, study.figure
    label, _, unit = field_label(column)
    flabel, _, funit = field_label(figure_name)
    solution = float(study.solution)
    figure = c.Figure(
        f"{study.title}: {flabel} of {study.vehicle} against {lower(label)}, the target and "
        f"the solution {column} = {with_unit(significant(solution, unit), unit)}.",
        (
            "study_lines",
            {
                "x": df[column].to_numpy(dtype=float),
                "y": {figure_name: df[figure_name].to_numpy(dtype=float)},
                "xlabel": axis_text(label, unit),
                "solution": float(significant(solution, unit)),
                "levels": [{"label": "target", "value": float(study.target.value)}],
            },
        ),
    )
    table = _rows_table(
        df,
        [column, figure_name, "target", "difference"],
        f"{study.title}: {flabel} around the solution (bold).",
        strong=df["is_solution"].to_numpy() if "is_solution" in df else None,
        units={"target": funit, "difference": funit},
        formats={
            column: lambda v: significant(v, unit),
            figure_name: lambda v: f"{v:.4f}",
            "target": lambda v: f"{v:.4f}",
            "difference": lambda v: f"{v:+.4f}",
        },
    )
    facts = _solve_facts(study, unit, flabel, funit)
    return tuple(facts), (figure,), (_solve_comparison(study, unit), table)


def models_parts(study: ModelsResult) -> Parts:
    table = _rows_table(
        study.table,
        [
            "vehicle",
            "cycle",
            "rolling_resistance",
            "rotating_masses",
            "work_rolling_mj",
            *_STUDY_FIGURES,
        ],
        f"{study.title}: the same vehicle under each model.",
    )
    facts = (
        c.Fact("Vehicles", ", ".join(study.vehicles)),
        c.Fact("Cycles", ", ".join(study.cycles)),
    )
    figures = []
    series = study.series
    if series is not None:
        # one figure per model family that varies: Figures 15-16 (rolling), 18 (inertia)
        for family, column, paper in (
            ("rolling_resistance", "force_rolling_n", "Figures 15-16"),
            ("rotating_masses", "force_inertia_n", "Figure 18"),
        ):
            variants = list(dict.fromkeys(series[family]))
            if len(variants) < 2:
                continue
            other = "rotating_masses" if family == "rolling_resistance" else "rolling_resistance"
            keep = series[other] == series[other].iloc[0]
            label, _, _ = field_label(column)
            lines = [
                {"label": v, "y": series.loc[keep & (series[family] == v), column].to_numpy()}
                for v in variants
            ]
            t = series.loc[keep & (series[family] == variants[0]), "time_s"].to_numpy()
            ylabel = figs.axis_label(column, capital(label))
            figures.append(
                c.Figure(
                    f"{study.title}: {lower(label)} of {study.series_vehicle} on "
                    f"{study.series_cycle} under each model (as the paper's {paper}).",
                    ("study_series", {"t": t, "lines": lines, "ylabel": ylabel}),
                )
            )
    return facts, tuple(figures), (table,)


def _signal_column(signal: str) -> str:
    return "fuel_cum_l" if signal == "fuel_l" else signal


def _compare_figure(study: CompareResult, sig: str) -> c.Figure:
    df = study.table
    label, _, _ = field_label(_signal_column(sig))
    suffix = "_smoothed" if f"{sig}_engine_smoothed" in df else ""
    smooth = f", moving average over {study.smoothing_samples} samples" if suffix else ""
    lines = [
        {
            "label": "backward-facing (roadload)",
            "y": df[f"{sig}_engine{suffix}"].to_numpy(dtype=float),
        },
        {
            "label": study.source or "reference",
            "y": df[f"{sig}_reference{suffix}"].to_numpy(dtype=float),
        },
    ]
    return c.Figure(
        f"{study.title}: {label} of {study.vehicle} on {study.cycle}, backward-facing "
        f"against the reference{smooth}.",
        (
            "study_series",
            {
                "t": df["time_s"].to_numpy(dtype=float),
                "lines": lines,
                "ylabel": figs.axis_label(_signal_column(sig), capital(label)),
            },
        ),
    )


def compare_parts(study: CompareResult) -> Parts:
    cols = [
        c.column("Signal", numeric=False),
        c.column("Unit", numeric=False),
        c.column("Mean difference"),
        c.column("RMS difference"),
        c.column("Largest |difference|"),
        c.column("at", "s"),
        c.column("Total", numeric=False),
        c.column("Engine"),
        c.column("Reference"),
        c.column("Difference", "%", "diff"),
    ]
    rows = []
    for sig, st in study.statistics.items():
        label, _, unit = field_label(_signal_column(sig))
        cells = (
            capital(label),
            figs.unit_text(unit),
            fmt(st.mean_difference),
            fmt(st.rms_difference),
            fmt(st.max_abs_difference),
            fmt(st.max_abs_difference_time_s, "s"),
            st.total,
            fmt(st.engine_total),
            fmt(st.reference_total),
            fmt(st.diff_pct, "%"),
        )
        rows.append(c.Row(cells, False))
    table = c.table(
        f"{study.title}: differences, backward-facing minus reference, and Eq. (18) for "
        "the totals.",
        cols,
        rows,
        size="small",
    )
    facts = [
        c.Fact("Vehicle", study.vehicle),
        c.Fact("Cycle", study.cycle),
        c.Fact("Reference file", Markup("<code>{}</code>").format(study.file)),
    ]
    if study.source:
        facts.append(c.Fact("Source", study.source))
    figures = tuple(_compare_figure(study, sig) for sig in study.signals)
    return tuple(facts), figures, (table,)


BUILDERS: dict[type[StudyResult], Callable[..., Parts]] = {
    SweepResult: sweep_parts,
    SolveResult: solve_parts,
    ModelsResult: models_parts,
    CompareResult: compare_parts,
}
"""The builder of each study result type (every type of ``RESULT_TYPES``)."""


def with_names(study: StudyResult, names: dict[str, str]) -> StudyResult:
    """The study as the report shows it: vehicles by their names, not their ids (the
    CSV and JSON beside the report keep the ids)."""
    if not names:
        return study
    name = names.get
    changes: dict = {}
    for attr in ("table", "series"):
        frame = getattr(study, attr)
        if frame is not None and "vehicle" in frame.columns:
            frame = frame.copy()
            frame["vehicle"] = [name(v, v) for v in frame["vehicle"]]
            changes[attr] = frame
    for attr in ("vehicles",):
        if hasattr(study, attr):
            changes[attr] = tuple(name(v, v) for v in getattr(study, attr))
    for attr in ("vehicle", "series_vehicle"):
        if isinstance(getattr(study, attr, None), str):
            changes[attr] = name(getattr(study, attr), getattr(study, attr))
    target = getattr(study, "target", None)
    if target is not None and target.vehicle is not None:
        changes["target"] = dataclasses.replace(
            target, vehicle=name(target.vehicle, target.vehicle)
        )
    if getattr(study, "skipped", ()):
        changes["skipped"] = tuple(
            dataclasses.replace(s, vehicle=name(s.vehicle, s.vehicle)) for s in study.skipped
        )
    return dataclasses.replace(study, **changes)


def study_section(study: StudyResult, names: dict[str, str] | None = None) -> c.StudySection:
    """The report's section of one study, by the type of its result (vehicles by name)."""
    study = with_names(study, names or {})
    build = BUILDERS.get(type(study))
    if build is None:
        raise TypeError(
            f"study {study.id!r}: the PDF has no section for a {type(study).__name__} "
            f"(kind {study.kind!r}); it knows " + ", ".join(t.__name__ for t in BUILDERS)
        )
    facts, figures, tables = build(study)
    return c.StudySection(
        c.Heading(study.title, 2), study.id, study.kind, False, False, "", facts, figures, tables
    )


def failed_study_section(failure: StudyFailure) -> c.StudySection:
    """A study that could not run: its place in the Studies section, with the reason."""
    name = failure.title or failure.id or failure.label
    return c.StudySection(
        c.Heading(f"{name} (could not run)", 2),
        failure.id or failure.label,
        failure.kind or "",
        True,
        failure.internal,
        notes.failure_text(failure),
        (),
        (),
        (),
    )
