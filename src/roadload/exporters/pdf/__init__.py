"""The PDF design-review report: ``<scenario>.pdf``, PDF/A-3b with its inputs attached.

The report reproduces the paper's figures (Sustainability 2023, 15(6), 5344:
Figures 2-6, 10-12 and A1-A4) for the scenario's vehicles and cycles. The
package:

- :mod:`.context`: the template's context, frozen dataclasses with a help
  text per field (what ``templates/report.html`` and ``_macros.html`` read);
- :mod:`.sections`: one builder per section, and :func:`document`, which
  calls them in reading order; :mod:`.studies`: one builder per study result
  type (:data:`roadload.study_results.RESULT_TYPES`), no generic fallback;
- :mod:`.numbering`: the one place that numbers sections, anchors, tables and
  figures, in reading order;
- :mod:`.render`: the embedded files with their roles, jinja2 (autoescape on,
  undefined variables are errors) and WeasyPrint, whose every warning about what
  it could not draw fails the PDF; :mod:`.svg_drawing`: the figures' text laid out a
  run at a time, as one ``<text>`` is, instead of a character at a time, and their
  paths read in one pass;
- :mod:`.format`: how numbers, symbols and units are printed.

:func:`build_pdf` times its three steps: the **figures** (:func:`document`
lists them, :func:`roadload.exporters.figures.draw_all` draws them to SVG, in
parallel processes when ``workers > 1``), the **templating** and
**WeasyPrint**, which lays the HTML out on A4 pages and writes PDF/A-3b with
the scenario YAML, every other input file and ``summary.csv`` /
``summary_phases.csv`` embedded.

The same inputs give the same bytes: every date in the file (the document's
and the attachments') is ``context["build_time"]``, which comes from
``SOURCE_DATE_EPOCH`` when it is set; the figures' SVG is deterministic and
the PDF identifier is a hash of the content.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from ...errors import scenario_place
from ...naming import safe_name
from ...output import atomic_write_bytes
from ...run import ScenarioResult
from .. import figures as figs
from .format import fmt, fmt_parameter, symbol_html, unit_html
from .numbering import with_uris
from .render import (
    PDF_VARIANT,
    Embedded,
    FigureFiles,
    attachments,
    environment,
    html_to_pdf,
    render_html,
)
from .sections import document

WORKERS = 2
"""Processes drawing the figures (see benchmarks/bench_pdf.py for the measurement); 1 in
a pool's worker, a cluster's task and at ``-j 1``, which are the parallelism or want none
(:meth:`~roadload.formats.OutputFormat.run_in_one_process`)."""


def build_pdf(
    result: ScenarioResult,
    context: dict,
    workers: int | None = None,
    timings: dict | None = None,
    on_step: Callable[[str], None] | None = None,
) -> bytes:
    """The report's PDF bytes; ``timings`` (if given) receives the seconds of each step.

    ``workers``: processes drawing the figures (default :data:`WORKERS`, read at call
    time, so that a batch's worker processes can set it to 1). ``on_step`` is told
    ``"figures"`` as they are drawn, then ``"layout"`` as WeasyPrint starts.
    """
    workers = WORKERS if workers is None else workers
    tell = on_step or (lambda _step: None)
    tell("figures")
    t0 = time.perf_counter()
    embedded = attachments(result, context)
    report, refs = document(result, context, [e.info() for e in embedded])
    svgs = figs.draw_all([r.job for r in refs], workers=workers)
    files = FigureFiles()
    report = with_uris(report, {id(r): files.uri(s) for r, s in zip(refs, svgs, strict=True)})
    t1 = time.perf_counter()
    html = render_html(report)
    t2 = time.perf_counter()
    tell("layout")
    where = scenario_place(result.scenario.path)
    pdf = html_to_pdf(html, embedded, context["build_time"], where, files.svgs)
    t3 = time.perf_counter()
    if timings is not None:
        timings.update(figures=t1 - t0, templating=t2 - t1, weasyprint=t3 - t2, total=t3 - t0)
    return pdf


def write_pdf(
    result: ScenarioResult,
    folder: Path,
    context: dict,
    on_step: Callable[[str], None] | None = None,
) -> list[Path]:
    """Write ``folder/<scenario id>.pdf`` (temporary file, then renamed into place);
    ``on_step`` as :func:`build_pdf`'s."""
    path = Path(folder) / f"{safe_name(result.scenario.id)}.pdf"
    atomic_write_bytes(path, build_pdf(result, context, on_step=on_step))
    return [path]


__all__ = [
    "PDF_VARIANT",
    "WORKERS",
    "Embedded",
    "FigureFiles",
    "attachments",
    "build_pdf",
    "document",
    "environment",
    "fmt",
    "fmt_parameter",
    "html_to_pdf",
    "render_html",
    "symbol_html",
    "unit_html",
    "write_pdf",
]
