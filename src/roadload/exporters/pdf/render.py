"""From the context to the PDF: the embedded files, the templates, WeasyPrint.

Each embedded file carries its role (:class:`Embedded`): the scenario file, a
user cycle file, the reference series of a compare study, or a summary the run
wrote. The role is found from what the scenario says each file is, not from
the file's position in the list of inputs.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import html as html_lib
import io
import logging
import re
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import jinja2

from ... import resources
from ...errors import UNNAMED_SCENARIO, ExportError
from ...naming import safe_name
from ...run import ScenarioResult
from ..tables import csv_text
from . import svg_drawing
from .context import AttachmentInfo, Report

PDF_VARIANT = "pdf/a-3b"

SCENARIO_FILE = "scenario file"
CYCLE_FILE = "user cycle file"
REFERENCE_SERIES = "reference series"
INPUT_FILE = "input file"


@dataclass(frozen=True)
class Embedded:
    """A file the PDF carries, with what it is."""

    name: str
    """Its name in the PDF (as shown, relative to the scenario's folder)."""
    data: bytes
    role: str
    """What it is: "scenario file", "user cycle file", "reference series of study x", ..."""
    relationship: str
    """PDF/A-3's AFRelationship: "Source" for an input, "Data" for a result."""

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.data).hexdigest()

    @property
    def description(self) -> str:
        """The attachment's description in the PDF: its role, and for an input its hash."""
        if self.relationship == "Source":
            return f"{self.role} (SHA-256 {self.sha256})"
        return self.role

    def info(self) -> AttachmentInfo:
        """As the report lists it."""
        return AttachmentInfo(self.name, self.role, len(self.data), self.sha256)


def _key(path) -> Path:
    return Path(path).resolve()


def input_roles(result: ScenarioResult) -> dict[Path, str]:
    """The role of every file the scenario reads, by resolved path."""
    sc = result.scenario
    roles: dict[Path, str] = {}
    if sc.path:
        roles[_key(sc.path)] = SCENARIO_FILE
    for cycle in sc.cycles:
        if not cycle.builtin:
            for f in cycle.input_files:
                roles.setdefault(_key(f), CYCLE_FILE)
    for _, study in sc.studies:
        if study.kind == "compare":
            role = f"{REFERENCE_SERIES} of study {study.id}"
            roles.setdefault(_key(sc.base_dir / study.file), role)
    return roles


def attachments(result: ScenarioResult, context: dict) -> list[Embedded]:
    """The files the PDF carries: every input file, then the two summaries."""
    roles = input_roles(result)
    out = []
    for item in context["inputs"]:
        role = roles.get(_key(item["path"]), INPUT_FILE)
        out.append(Embedded(item["file"], Path(item["path"]).read_bytes(), role, "Source"))
    path = result.scenario.path
    if not out:  # a scenario parsed from text, not read from a file
        name = f"{safe_name(result.scenario.id)}.yaml"
        out.append(Embedded(name, result.scenario.text.encode("utf-8"), SCENARIO_FILE, "Source"))
    elif path is not None and path.suffix.lower() == ".xlsx":
        # a workbook's scenario as roadload read it, for a reader without Excel
        name = f"{path.stem}.as-read.yaml"
        role = f"the scenario as read from {path.name}"
        out.append(Embedded(name, result.scenario.text.encode("utf-8"), role, "Source"))
    for name, df, what in (
        ("summary.csv", result.summary, "summary per cycle"),
        ("summary_phases.csv", result.phases, "summary per phase"),
    ):
        out.append(Embedded(name, csv_text(df).encode("utf-8"), what, "Data"))
    if not result.combined.empty:
        text = csv_text(result.combined).encode("utf-8")
        out.append(Embedded("combined.csv", text, "combined figures per vehicle", "Data"))
    return out


FIGURE_SCHEME = "roadload-figure:"
"""The scheme of a figure's URI in the report's HTML: the URI names an SVG that
:func:`html_to_pdf` is given beside the HTML. The figures went in as ``data:`` URIs
before, 1.5 MB of base64 in a large report that the HTML parser read character by
character and urllib decoded again: 0.1 s of CPU a report. The PDF is the same."""


class FigureFiles:
    """A report's figures by URI (:data:`FIGURE_SCHEME`), each SVG once."""

    def __init__(self):
        self.svgs: dict[str, bytes] = {}
        """Each URI's SVG, what :func:`html_to_pdf` serves for it."""
        self._uris: dict[str, str] = {}

    def uri(self, svg: str) -> str:
        """The URI of ``svg``: the same for equal SVGs (WeasyPrint then reads it once)."""
        if svg not in self._uris:
            uri = f"{FIGURE_SCHEME}{len(self._uris) + 1}.svg"
            self._uris[svg] = uri
            self.svgs[uri] = svg.encode("utf-8")
        return self._uris[svg]


@functools.cache
def _fetcher_class() -> type:
    """WeasyPrint's URL fetcher, serving the figures' URIs from the SVGs given."""
    from weasyprint.urls import URLFetcher, URLFetcherResponse

    class FigureFetcher(URLFetcher):
        def __init__(self, svgs: dict[str, bytes]):
            super().__init__(allowed_protocols=("data", "file"))  # a report needs no network
            self.svgs = svgs

        def fetch(self, url, headers=None):
            if not url.startswith(FIGURE_SCHEME):  # an image the HTML holds as a data: URI
                return super().fetch(url, headers)
            if url not in self.svgs:  # WeasyPrint logs it: the PDF fails, naming the image
                raise ValueError("the report drew no such figure")
            return URLFetcherResponse(url, self.svgs[url], {"Content-Type": "image/svg+xml"})

    return FigureFetcher


@functools.cache
def environment() -> jinja2.Environment:
    """The jinja2 environment of the report templates (autoescape, StrictUndefined), one
    per process: it keeps the templates compiled (50 ms a report), and reloads one whose
    file changed."""
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(resources.data_dir("templates"))),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )


def render_html(report: Report) -> str:
    """The report's HTML from its context (the fields of :class:`Report` are the variables)."""
    return environment().get_template("report.html").render(report.variables())


def html_to_pdf(
    html: str,
    embedded: list[Embedded],
    build_time: datetime,
    where: str = UNNAMED_SCENARIO,
    figures: dict[str, bytes] | None = None,
) -> bytes:
    """Lay out the HTML with WeasyPrint and write PDF/A-3b with the files embedded.

    ``figures``: the SVG of each :data:`FIGURE_SCHEME` URI the HTML shows
    (:attr:`FigureFiles.svgs`). Raises :class:`ExportError`, its message starting
    with ``where`` (the scenario file), if WeasyPrint reports that the PDF would not
    show what the HTML holds (:data:`LAYOUT_NOTICES_OK` lists what it may report).
    """
    import weasyprint

    when = build_time.astimezone(UTC).replace(tzinfo=None)
    files = [
        weasyprint.Attachment(
            file_obj=io.BytesIO(e.data),
            name=e.name,
            description=e.description,
            created=when,
            modified=when,
            relationship=e.relationship,
        )
        for e in embedded
    ]
    fetcher = _fetcher_class()(figures or {})
    base = str(resources.data_dir("templates"))
    doc = weasyprint.HTML(string=html, base_url=base, url_fetcher=fetcher)
    with _layout_problems() as problems, svg_drawing.fast_drawing():
        pdf = doc.write_pdf(pdf_variant=PDF_VARIANT, attachments=files, finisher=_unique_af)
    if problems:
        shown = list(
            dict.fromkeys(_IMAGE_URI.sub(lambda m: _image_named(m[1], html), p) for p in problems)
        )
        more = f"; and {len(shown) - 5} more" if len(shown) > 5 else ""
        raise ExportError(
            f"{where}: the PDF was not written: WeasyPrint could not lay the report out as "
            "built: " + "; ".join(shown[:5]) + more
        )
    return pdf


_IMAGE_URI = re.compile(
    r"'?(?<![\w.+-])((?:data|" + re.escape(FIGURE_SCHEME[:-1]) + r"):[^\s'\"]+)'?"
)
_ALT = re.compile(r'\balt="([^"]*)"')


def _image_named(uri: str, html: str) -> str:
    """An image of the HTML by its alt text, not its URI (a data: URI is a whole SVG)."""
    at = html.find(uri)
    start = html.rfind("<img", 0, at)
    inside = at >= 0 and start >= 0 and ">" not in html[start:at]
    alt = _ALT.search(html, start, html.find(">", at)) if inside else None
    return repr(html_lib.unescape(alt[1])) if alt else "(an embedded image)"


LAYOUT_NOTICES_OK = (
    # which library subsets the embedded fonts, or that the whole font is embedded
    # because neither could: the pages are the same either way
    "Using fontTools instead of HarfBuzz-Subset for font",
    'Unable to subset "%s" with HarfBuzz',
    'Unable to subset "%s" with fontTools',
)
"""The starts of the WeasyPrint warnings that do not fail a PDF. Every other warning or
error WeasyPrint logs while writing one (an image or figure it could not draw, a file
it could not attach, a link with no target, a character no font has, a style it
dropped) means the PDF would not show what the report built, and fails it."""

_LOG_LOCK = threading.Lock()


def _problem(record: logging.LogRecord) -> str | None:
    """What a WeasyPrint record says is wrong with the PDF; None for a notice that passes."""
    msg = str(record.msg)
    if record.levelno < logging.WARNING or msg.startswith(LAYOUT_NOTICES_OK):
        return None
    args = record.args if isinstance(record.args, tuple) else ()
    if msg.startswith(".notdef glyph") and len(args) == 2 and isinstance(args[1], int):
        return (
            f"no font on this machine has the character {args[0]!r} (U+{args[1]:04X}), which "
            "would print as a box: install a font that has it (the Noto fonts cover most "
            "scripts) or leave it out of the scenario's names and texts"
        )
    try:
        return record.getMessage()
    except Exception:  # arguments that do not fit the message: say what there is
        return f"{msg} {args!r}"


class _Collect(logging.Filter):
    """The one filter on WeasyPrint's logger while any PDF is written: it keeps each
    writing thread's problems, and lets a record on to the handlers only at the level
    the logger's owner had set (the writes may have lowered it to WARNING)."""

    def __init__(self, level: int, own_level: int):
        super().__init__()
        self.level = level
        """The logger's effective level before: below it a record stops at the logger."""
        self.own_level = own_level
        """The level set on the logger before (NOTSET: its parent's), restored after."""
        self.problems: dict[int, list[str]] = {}
        """The problems of each thread writing a PDF now."""

    def filter(self, record: logging.LogRecord) -> bool:
        problems = self.problems.get(threading.get_ident())
        if problems is not None:
            problem = _problem(record)
            if problem is not None:
                problems.append(problem)
        return record.levelno >= self.level


_COLLECT: list[_Collect] = []
"""The filter while any PDF is written, with the logger's own level from before."""


@contextlib.contextmanager
def _layout_problems() -> Iterator[list[str]]:
    """The warnings and errors WeasyPrint logs in this thread while the block runs.

    WeasyPrint reports what it cannot draw to its logger and goes on: with no
    handler configured, a figure it failed to paint would leave a blank space in
    a PDF that looks complete. If its logger was set above WARNING it is lowered
    to WARNING while any block runs (records below the level it had stop at the
    logger, as before), and restored when the last block ends.
    """
    logger = logging.getLogger("weasyprint")
    thread = threading.get_ident()
    with _LOG_LOCK:
        if not _COLLECT:
            _COLLECT.append(_Collect(logger.getEffectiveLevel(), logger.level))
            if logger.getEffectiveLevel() > logging.WARNING:
                logger.setLevel(logging.WARNING)
            logger.addFilter(_COLLECT[0])
        collect = _COLLECT[0]
        outer = collect.problems.get(thread)
        problems = collect.problems[thread] = []
    try:
        yield problems
    finally:
        with _LOG_LOCK:
            if outer is None:
                del collect.problems[thread]
            else:  # a write inside a write of the same thread: the outer one goes on
                collect.problems[thread] = outer
            if not collect.problems:
                logger.removeFilter(collect)
                logger.setLevel(collect.own_level)
                _COLLECT.clear()


def _unique_af(document, pdf) -> None:
    """List each attachment once in the catalog's /AF (WeasyPrint 70 adds each twice)."""
    af = pdf.catalog.get("AF")
    if af:
        unique = list(dict.fromkeys(af))
        af.clear()
        af.extend(unique)
