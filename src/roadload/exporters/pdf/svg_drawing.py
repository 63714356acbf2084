"""Two of WeasyPrint's SVG drawing functions, replaced by faster ones where the page comes
out the same.

**Text.** WeasyPrint 70 draws every character of an SVG ``<text>`` or ``<tspan>`` as
a Pango layout of its own (``weasyprint/svg/text.py``), so that each can take
its own ``x``, ``y``, ``dx``, ``dy`` or ``rotate`` value. The figures'
text (tick labels, axis labels, annotations, mathtext runs; 16,000 characters
in the five shipped paper scenarios) has one position per element, and
painting it was the largest part of WeasyPrint's time. :func:`text` lays such
an element out once and draws it as one run, which is what a browser does
with it and what matplotlib measured when it placed it: shaped together, the
characters are kerned, a combining mark sits on its letter, right-to-left text
reads right to left and a ligature forms, where one at a time they did not.
Every other element (a list of positions, a rotation, letter spacing,
``textLength``, a ``textPath``, an empty element, or text that Pango breaks
into lines, at U+2028 say) is drawn by WeasyPrint's own function, unchanged.

**Paths.** WeasyPrint reads a path's ``d`` a coordinate at a time, each as a CSS
length (``weasyprint/svg/path.py``): 190,000 coordinates in the five shipped
paper reports. :func:`path` reads the absolute ``M``/``L``/``C``/``Q``/``z``
commands of plain decimal numbers that matplotlib writes in one pass and makes
the same calls, with the same numbers, to the PDF stream and to the node's
vertices (where markers go): the PDF is byte for byte the same. Any other
``d`` (relative or other commands, implicit repeats, exponents, commas) is
WeasyPrint's to read.

:func:`fast_drawing` turns both on for the blocks in which roadload writes a PDF,
in the thread that writes it, and only for the WeasyPrint whose code they were
written against: :data:`WRITTEN_FOR` holds WeasyPrint's version and the SHA-256
of the source of the functions replaced and of ``SVG.draw_node`` (which calls
them and tells text nodes by their function). With any other version
WeasyPrint draws as before: slower, and the same page.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib
import inspect
import re
import threading
from collections.abc import Iterator
from math import atan2, inf, pi

WRITTEN_FOR = {
    "weasyprint": "70.0",
    "weasyprint.svg.text.text": "67a30c3e181b4a80",
    "weasyprint.svg.path.path": "194cd562b8d98251",
    "weasyprint.svg.SVG.draw_node": "5e24443a435c491e",
}
"""The WeasyPrint this module follows: its version and the first 16 hex digits of the
SHA-256 of the three functions' source."""

_TAGS = frozenset({"text", "tspan"})
_PER_CHARACTER = ("dx", "dy", "rotate")
_LOCK = threading.Lock()
_ON = threading.local()
"""``depth``: how many :func:`fast_drawing` blocks this thread is in."""
_installed = False


def _source_hash(obj) -> str:
    return hashlib.sha256(inspect.getsource(obj).encode()).hexdigest()[:16]


@functools.cache
def applies() -> bool:
    """Whether the installed WeasyPrint's drawing is the one :func:`text` and :func:`path`
    follow."""
    try:
        svg = importlib.import_module("weasyprint.svg")
        stock = importlib.import_module("weasyprint.svg.text")
        stock_path = importlib.import_module("weasyprint.svg.path")
        found = {
            "weasyprint": importlib.import_module("weasyprint").__version__,
            "weasyprint.svg.text.text": _source_hash(stock.text),
            "weasyprint.svg.path.path": _source_hash(stock_path.path),
            "weasyprint.svg.SVG.draw_node": _source_hash(svg.SVG.draw_node),
        }
    except (ImportError, AttributeError, OSError, TypeError):
        return False
    return found == WRITTEN_FOR


def _position(node, name: str, font_size, extent) -> list[float]:
    """The attribute's values, parsed as ``weasyprint.svg.text.text`` parses them."""
    from weasyprint.svg.utils import normalize, size

    if name not in node.attrib:
        return []
    return [size(v, font_size, extent) for v in normalize(node.attrib[name]).strip().split(" ")]


def _run_start(svg, node, font_size) -> tuple[float | None, float | None] | None:
    """Where the element's one position puts its first character (x, y; None: from the
    cursor); None if it places its characters otherwise than one after the other."""
    if (
        node.tag not in _TAGS
        or not node.text
        or any(k in node.attrib for k in _PER_CHARACTER)
        or svg.length(node.get("letter-spacing"), font_size)
        or svg.length(node.get("textLength"), font_size)
    ):
        return None
    x = _position(node, "x", font_size, svg.inner_width)
    y = _position(node, "y", font_size, svg.inner_height)
    if len(x) > 1 or len(y) > 1:
        return None
    return (x or [None])[0], (y or [None])[0]


def text(svg, node, font_size):
    """Draw a text node: as one run (:func:`_run_start`), else as WeasyPrint does.

    The run's style, position, vertical alignment, bounding box and the cursor
    left for the next node are computed as ``weasyprint.svg.text.text``
    computes them for the first character and carries them to the last; the
    only difference is that the characters are shaped together.
    """
    stock = importlib.import_module("weasyprint.svg.text")
    start = _run_start(svg, node, font_size) if active() else None
    if start is None:
        return stock.text(svg, node, font_size)

    from weasyprint.draw.text import draw_emojis, draw_first_line
    from weasyprint.matrix import Matrix
    from weasyprint.svg.bounding_box import extend_bounding_box
    from weasyprint.text.line_break import split_first_line

    style = _style(stock, svg, node, font_size)
    layout, _, resume, width, height, baseline = split_first_line(
        node.text, style, svg.context, inf, 0
    )
    if resume is not None:  # Pango broke the text into lines: one run would show the first
        return stock.text(svg, node, font_size)
    x, y = start
    y_align = _y_align(node, font_size, height)

    # the first character's position, as WeasyPrint's loop takes it (a zero x or y
    # does not reset the offset there either)
    if x:
        svg.cursor_d_position[0] = 0
    if y:
        svg.cursor_d_position[1] = 0
    x = svg.cursor_position[0] if x is None else x
    y = svg.cursor_position[1] if y is None else y
    svg.cursor_position = x + width, y
    x_position = x + svg.cursor_d_position[0]
    y_position = y + svg.cursor_d_position[1] + y_align
    points = (
        (x_position, y_position - baseline),
        (x_position + width, y_position - baseline + height),
    )
    node.text_bounding_box = extend_bounding_box(node.text_bounding_box, points)

    svg.stream.push_state()
    fill, stroke = svg.set_graphical_state(node, font_size)
    svg.stream.begin_text()
    layout.reactivate(style)
    svg.fill_stroke(fill, stroke, text=True)
    box = stock.TextBox(layout, style)
    box.baseline = baseline
    matrix = Matrix(a=1, d=-1, e=x_position, f=y_position)
    emojis = draw_first_line(svg.stream, box, "none", "none", matrix)
    svg.stream.end_text()
    svg.stream.pop_state()
    draw_emojis(svg.stream, style, x, y, emojis)


def _style(stock, svg, node, font_size):
    """The text's style, as ``weasyprint.svg.text.text`` builds it."""
    from weasyprint.css.properties import INITIAL_VALUES

    style = stock.Style()
    style.update(INITIAL_VALUES)
    style.font_config = svg.font_config
    style["font_family"] = [
        font.strip("\"'") for font in node.get("font-family", "sans-serif").split(",")
    ]
    style["font_style"] = node.get("font-style", "normal")
    style["font_weight"] = node.get("font-weight", 400)
    style["font_size"] = font_size
    if node.get("direction") in ("ltr", "rtl"):
        style["direction"] = node.get("direction")
    if style["font_weight"] == "normal":
        style["font_weight"] = 400
    elif style["font_weight"] == "bold":
        style["font_weight"] = 700
    else:
        try:
            style["font_weight"] = int(style["font_weight"])
        except ValueError:
            style["font_weight"] = 400
    return style


def _y_align(node, font_size, height) -> float:
    """The vertical shift of the text's baseline, as ``weasyprint.svg.text.text`` takes it."""
    ascent, descent = font_size * 0.8, font_size * 0.2
    display_anchor = node.get("display-anchor")
    alignment_baseline = node.get("dominant-baseline", node.get("alignment-baseline"))
    if display_anchor == "middle":
        return -height / 2
    if display_anchor == "top":
        return 0
    if display_anchor == "bottom":
        return -height
    if alignment_baseline in ("central", "middle"):
        return (ascent + descent) / 2 - descent
    if alignment_baseline in ("text-before-edge", "before_edge", "top", "hanging", "text-top"):
        return ascent
    if alignment_baseline in ("text-after-edge", "after_edge", "bottom", "text-bottom"):
        return -descent
    return 0


_ARITY = {"M": 2, "L": 2, "C": 6, "Q": 4, "z": 0}
_PLAIN_D = re.compile(r"[ \t\n\r]*(?:(?:[MLCQz]|-?[0-9]+(?:\.[0-9]+)?)(?:[ \t\n\r]+|\Z))*")
"""A ``d`` of the commands :func:`path` reads and plain decimal numbers, separated by
the whitespace WeasyPrint's reader separates numbers by (space, tab, CR, LF: not a
Unicode space) (what matplotlib's SVG backend writes)."""


def path_commands(d: str) -> list[tuple[str, list[float]]] | None:
    """The commands of a path's ``d`` as (letter, numbers), if it has only absolute
    ``M``/``L``/``C``/``Q``/``z`` commands, each with exactly its own count of plain
    decimal numbers; else None (WeasyPrint reads it)."""
    if not _PLAIN_D.fullmatch(d):
        return None
    tokens = d.split()
    out = []
    i = 0
    while i < len(tokens):
        letter, k = tokens[i], _ARITY.get(tokens[i])
        if k is None:
            return None  # a number where a command is due: first, or an implicit repeat
        args = tokens[i + 1 : i + 1 + k]
        if len(args) != k or any(a in _ARITY for a in args):
            return None  # too few numbers
        out.append((letter, [float(a) for a in args]))
        i += 1 + k
    return out or None


def path(svg, node, font_size):
    """Draw a path node: its :func:`path_commands` as ``weasyprint.svg.path.path`` draws
    them, the same stream calls with the same numbers and the same vertices; any other
    ``d`` (or outside :func:`fast_drawing`) by WeasyPrint's own function."""
    commands = path_commands(node.get("d", "")) if active() else None
    if commands is None:
        return importlib.import_module("weasyprint.svg.path").path(svg, node, font_size)
    stream, vertices = svg.stream, node.vertices
    current = (0, 0)
    stream.move_to(*current)
    last = first = None
    for letter, a in commands:
        # where a subpath starts, as WeasyPrint keeps it (for a closing z)
        if last in (None, "z") and letter != "M":
            vertices.append(current)
        if last in (None, "M", "z"):
            first = None
        if letter not in ("M", "z") and first is None:
            first = current
        if letter == "L":
            x, y = a
            angle = atan2(y - current[1], x - current[0])
            vertices.append((pi - angle, angle))
            stream.line_to(x, y)
            current = x, y
        elif letter == "M":
            if last and last != "z":
                vertices.append(None)
            stream.move_to(*a)
            current = a[0], a[1]
        elif letter == "C":
            x1, y1, x2, y2, x3, y3 = a
            vertices.append((atan2(y1 - y2, x1 - x2), atan2(y3 - y2, x3 - x2)))
            stream.curve_to(*a)
            current = x3, y3
        elif letter == "Q":  # as a cubic curve, as WeasyPrint draws it
            (x1, y1), (x2, y2, x3, y3) = current, a
            q = (x2 * 2 / 3 + x1 / 3, y2 * 2 / 3 + y1 / 3, x2 * 2 / 3 + x3 / 3, y2 * 2 / 3 + y3 / 3)
            stream.curve_to(*q, x3, y3)
            vertices.append((0, 0))
            current = x3, y3
        elif first:  # z, closing a subpath that drew something
            vertices.append(None)
            stream.close()
            current = first
        if letter != "z":
            vertices.append(current)
        last = letter


@contextlib.contextmanager
def fast_drawing() -> Iterator[bool]:
    """While the block runs, this thread's WeasyPrint draws SVG text with :func:`text`
    and paths with :func:`path`; yields whether it does (False with a WeasyPrint other
    than :data:`WRITTEN_FOR`'s).

    ``draw_node`` dispatches on ``TAGS`` and tells text nodes by comparing with the
    module's ``text``: both are replaced once, on the first block, and stay; outside a
    block, and in every other thread, :func:`text` and :func:`path` hand each node to
    WeasyPrint's own functions. Nothing is swapped back and forth while another thread
    draws.
    """
    global _installed
    if not applies():
        yield False
        return
    with _LOCK:
        if not _installed:
            svg = importlib.import_module("weasyprint.svg")
            stock = importlib.import_module("weasyprint.svg.text").text
            stock_path = importlib.import_module("weasyprint.svg.path").path
            ours = {stock: text, stock_path: path}
            svg.TAGS.update({tag: ours[draw] for tag, draw in svg.TAGS.items() if draw in ours})
            svg.text = text
            _installed = True
    _ON.depth = getattr(_ON, "depth", 0) + 1
    try:
        yield True
    finally:
        _ON.depth -= 1


def active() -> bool:
    """Whether this thread draws SVG text and paths with :func:`text` and :func:`path` now."""
    return bool(getattr(_ON, "depth", 0))
