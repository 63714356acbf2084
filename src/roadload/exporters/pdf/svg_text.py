"""WeasyPrint's SVG text, laid out a run at a time where that places the same glyphs.

WeasyPrint 70 draws every character of an SVG ``<text>`` or ``<tspan>`` as a
Pango layout of its own (``weasyprint/svg/text.py``), so that each can take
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

:func:`whole_runs` turns it on for the blocks in which roadload writes a PDF,
in the thread that writes it, and only for the WeasyPrint whose drawing code it
was written against: :data:`WRITTEN_FOR` holds WeasyPrint's version and the
SHA-256 of the source of ``weasyprint.svg.text.text`` and of ``SVG.draw_node``
(which recognises text nodes by that function). With any other version
WeasyPrint draws the text itself, as before: slower, and the same page.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib
import inspect
import threading
from collections.abc import Iterator
from math import inf

WRITTEN_FOR = {
    "weasyprint": "70.0",
    "weasyprint.svg.text.text": "67a30c3e181b4a80",
    "weasyprint.svg.SVG.draw_node": "5e24443a435c491e",
}
"""The WeasyPrint this module follows: its version and the first 16 hex digits of the
SHA-256 of the two functions' source."""

_TAGS = frozenset({"text", "tspan"})
_PER_CHARACTER = ("dx", "dy", "rotate")
_LOCK = threading.Lock()
_ON = threading.local()
"""``depth``: how many :func:`whole_runs` blocks this thread is in."""
_installed = False


def _source_hash(obj) -> str:
    return hashlib.sha256(inspect.getsource(obj).encode()).hexdigest()[:16]


@functools.cache
def applies() -> bool:
    """Whether the installed WeasyPrint's text drawing is the one :func:`text` follows."""
    try:
        svg = importlib.import_module("weasyprint.svg")
        stock = importlib.import_module("weasyprint.svg.text")
        found = {
            "weasyprint": importlib.import_module("weasyprint").__version__,
            "weasyprint.svg.text.text": _source_hash(stock.text),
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


@contextlib.contextmanager
def whole_runs() -> Iterator[bool]:
    """While the block runs, this thread's WeasyPrint draws SVG text with :func:`text`;
    yields whether it does (False with a WeasyPrint other than :data:`WRITTEN_FOR`'s).

    ``draw_node`` dispatches on ``TAGS`` and tells text nodes by comparing with the
    module's ``text``: both are replaced once, on the first block, and stay; outside a
    block, and in every other thread, :func:`text` hands each node to WeasyPrint's
    own function. Nothing is swapped back and forth while another thread draws.
    """
    global _installed
    if not applies():
        yield False
        return
    with _LOCK:
        if not _installed:
            svg = importlib.import_module("weasyprint.svg")
            stock = importlib.import_module("weasyprint.svg.text").text
            svg.TAGS.update({tag: text for tag, draw in svg.TAGS.items() if draw is stock})
            svg.text = text
            _installed = True
    _ON.depth = getattr(_ON, "depth", 0) + 1
    try:
        yield True
    finally:
        _ON.depth -= 1


def active() -> bool:
    """Whether this thread draws SVG text a run at a time now."""
    return bool(getattr(_ON, "depth", 0))
