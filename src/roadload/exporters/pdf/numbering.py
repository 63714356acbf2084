"""The one place that numbers the report: sections, anchors, tables and figures.

The builders make headings, tables and figures without numbers. :func:`number`
walks the finished :class:`~.context.Report` in reading order (the order of
its fields, which is the order the template prints them; a test renders the
HTML and checks that the numbers it meets are 1, 2, 3, ...) and gives each
heading its number and anchor (``3.2``, ``sec-3-2``), each table and figure
the next number and its anchor (``tab-4``, ``fig-7``), then builds the table
of contents from the numbered headings. The template prints these; it
computes no number.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import fields, is_dataclass, replace

from .context import EquationImage, Figure, Heading, Report, Table, TocEntry


def transform(obj, fn: Callable):
    """``obj`` with ``fn`` applied to every dataclass inside it, depth first, in field order.

    ``fn`` gets each dataclass after its fields were transformed and returns it
    or a replacement; tuples are walked in order, other values kept as they are.
    """
    if isinstance(obj, tuple):
        out = tuple(transform(x, fn) for x in obj)
        return obj if all(a is b for a, b in zip(out, obj, strict=True)) else out
    if is_dataclass(obj) and not isinstance(obj, type):
        changes = {}
        for f in fields(obj):
            value = getattr(obj, f.name)
            new = transform(value, fn)
            if new is not value:
                changes[f.name] = new
        return fn(replace(obj, **changes) if changes else obj)
    return obj


def walk(obj) -> list:
    """Every dataclass inside ``obj``, in reading order."""
    out: list = []

    def visit(x):
        out.append(x)
        return x

    transform(obj, visit)
    return out


class _Counter:
    def __init__(self):
        self.levels: list[int] = []
        self.tables = 0
        self.figures = 0
        self.headings: list[Heading] = []

    def __call__(self, obj):
        if isinstance(obj, Heading):
            del self.levels[obj.level :]
            while len(self.levels) < obj.level:
                self.levels.append(0)
            self.levels[-1] += 1
            parts = [str(n) for n in self.levels]
            obj = replace(obj, number=".".join(parts), anchor="sec-" + "-".join(parts))
            self.headings.append(obj)
        elif isinstance(obj, Table):
            self.tables += 1
            obj = replace(obj, number=self.tables, anchor=f"tab-{self.tables}")
        elif isinstance(obj, Figure):
            self.figures += 1
            obj = replace(obj, number=self.figures, anchor=f"fig-{self.figures}")
        return obj


def _contents(headings: list[Heading]) -> tuple[TocEntry, ...]:
    out: list[TocEntry] = []
    for h in headings:
        if h.level == 1:
            out.append(TocEntry(h.number, h.anchor, h.title, ()))
        elif h.level == 2 and out:
            top = out[-1]
            entry = TocEntry(h.number, h.anchor, h.title, ())
            out[-1] = replace(top, children=(*top.children, entry))
    return tuple(out)


def number(report: Report) -> Report:
    """The report with its headings, tables and figures numbered, and its contents."""
    counter = _Counter()
    numbered = transform(replace(report, contents=()), counter)
    return replace(numbered, contents=_contents(counter.headings))


def drawables(report: Report) -> list[Figure | EquationImage]:
    """The figures and equations to draw, each once, in reading order."""
    seen: dict[int, Figure | EquationImage] = {}
    for obj in walk(report):
        if isinstance(obj, Figure | EquationImage):
            seen.setdefault(id(obj), obj)
    return list(seen.values())


def with_uris(report: Report, uris: dict[int, str]) -> Report:
    """The report with each drawn figure's URI (``uris``: id of the object -> URI)."""

    def fill(obj):
        if isinstance(obj, Figure | EquationImage) and id(obj) in uris:
            return replace(obj, uri=uris[id(obj)])
        return obj

    return transform(report, fill)
