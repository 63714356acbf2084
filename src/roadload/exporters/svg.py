"""SVG for WeasyPrint: matplotlib's SVG in fewer nodes, painting the same (:func:`compact_svg`)."""

from __future__ import annotations

import functools
import re
import xml.etree.ElementTree as ET

_SVG_NS = "http://www.w3.org/2000/svg"
_XLINK_NS = "http://www.w3.org/1999/xlink"
_REFERENCE = re.compile(r"url\(#([^)]+)\)")
_NO_ROTATION = re.compile(r"^rotate\(-?0(?: [-0-9.e]+ [-0-9.e]+)?\)$")
_DECLARATION = re.compile(r"\s*([a-z-]+)\s*:\s*([^;]+?)\s*(?:;|$)")
_UNIVERSAL_RULE = re.compile(r"\s*\*\s*\{([^{}]*)\}\s*")
_NUMBER = r"-?[0-9]+(?:\.[0-9]*)?(?:e[-+]?[0-9]+)?"
_STRAIGHT = re.compile(rf"^\s*M\s+{_NUMBER}\s+{_NUMBER}\s*(?:[ML]\s+{_NUMBER}\s+{_NUMBER}\s*)*$")
"""A path of straight segments only, in absolute coordinates (matplotlib writes ``M x y L x y``)."""
_POINT = re.compile(rf"([ML])\s+({_NUMBER})\s+({_NUMBER})")
_SEGMENTS = re.compile(rf"^\s*(?:M\s+{_NUMBER}\s+{_NUMBER}\s+L\s+{_NUMBER}\s+{_NUMBER}\s*)+$")
"""Subpaths of one segment each: nothing to fill (a tick mark, whose fill is left as it is)."""
_CHANGES_A_STROKE = re.compile(r"opacity|dasharray|marker|filter|mask|blend")
"""Where two strokes painted one after the other differ from one path of both: a
partly transparent stroke darkens where two overlap, a dash restarts, a marker, a
filter or a blend is per element (and a gradient or pattern stroke, ``url(...)``,
spans the element's box)."""


def _plain_names(root: ET.Element) -> None:
    """Write the SVG and xlink names as matplotlib does (``<path>``, ``xlink:href``).

    ElementTree would invent prefixes from its process-wide registry, which
    any library may change: the bytes must not depend on what ran before.
    """
    prefix = {_SVG_NS: "", _XLINK_NS: "xlink:"}
    for el in root.iter():
        el.tag = el.tag.removeprefix(f"{{{_SVG_NS}}}")
        for key in [k for k in el.attrib if k.startswith("{")]:
            ns, _, local = key[1:].partition("}")
            el.attrib[prefix[ns] + local] = el.attrib.pop(key)
    root.set("xmlns", _SVG_NS)
    root.set("xmlns:xlink", _XLINK_NS)


@functools.lru_cache(maxsize=4096)
def _advance(family: str, style: str, weight: str, char: str) -> float:
    """The advance of ``char`` in the font the style names, at 1 px (unhinted, as mathtext)."""
    from matplotlib import font_manager
    from matplotlib.ft2font import LoadFlags

    prop = font_manager.FontProperties(family=family, style=style, weight=weight)
    font = font_manager.get_font(font_manager.findfont(prop, fallback_to_default=False))
    font.set_size(1000, 72)
    return font.load_char(ord(char), flags=LoadFlags.NO_HINTING).linearHoriAdvance / 65536e3


def _glyph_advance(style: str, char: str) -> float | None:
    """The advance of a mathtext glyph with this ``style`` [px]; None if it is not known."""
    declared = _declarations(style)
    try:
        size = float(declared["font-size"].removesuffix("px"))
        family = declared["font-family"].strip("'\"")
        return size * _advance(
            family,
            declared.get("font-style", "normal"),
            declared.get("font-weight", "normal"),
            char,
        )
    except (KeyError, ValueError, RuntimeError):
        return None


def _merge_glyphs(text: ET.Element) -> None:
    """A mathtext ``<text>``'s glyphs as runs: one ``<tspan>`` per run, not per glyph.

    matplotlib writes each glyph of a formula as a ``<tspan>`` with its own
    position, and WeasyPrint lays each out and paints it as a text of its
    own. A glyph that follows the previous one of the same style on the same
    baseline, where that one's advance ends, joins its run (WeasyPrint then
    puts it where that advance ends); a no-break space, which paints
    nothing, is left out (every glyph after it has its own x).
    """
    runs: list[list] = []  # [tspan, the x where the run's advance ends]
    for glyph in list(text):
        if glyph.text == "\u00a0":
            text.remove(glyph)
            continue
        x = float(glyph.get("x"))
        if runs:
            last, end = runs[-1]
            same = {k: v for k, v in glyph.attrib.items() if k != "x"} == {
                k: v for k, v in last.attrib.items() if k != "x"
            }
            size = float(_declarations(glyph.get("style", "")).get("font-size", "0px")[:-2] or 0)
            if same and end is not None and abs(x - end) <= 0.002 * size:
                advance = _glyph_advance(glyph.get("style", ""), glyph.text)
                last.text += glyph.text
                runs[-1][1] = None if advance is None else x + advance
                text.remove(glyph)
                continue
        advance = _glyph_advance(glyph.get("style", ""), glyph.text)
        runs.append([glyph, None if advance is None else x + advance])


def _declarations(text: str) -> dict[str, str]:
    return dict(_DECLARATION.findall(text))


def _presentation_attributes(root: ET.Element) -> None:
    """Every ``style`` as attributes, and matplotlib's ``*{...}`` style sheet folded in.

    WeasyPrint parses each ``style`` attribute with its CSS tokenizer and
    matches each node against the style sheet, which costs more than the
    drawing of a short path; attributes it reads as they are. What each
    element ends up with is the same: its own declarations win over the
    ``*`` rule's, which every element gets, so an element is given the rule's
    value (or its own) wherever it would not inherit that same value from its
    parent, and always where it has an ``id`` (a ``<use>`` may draw it under
    another parent). A style sheet other than one ``*`` rule is left alone.
    """
    rule: dict[str, str] = {}
    for parent in root.iter():
        for sheet in [c for c in parent if c.tag == "style"]:
            m = _UNIVERSAL_RULE.fullmatch(sheet.text or "")
            if m is None:
                return
            rule |= _declarations(m.group(1))
    for parent in list(root.iter()):
        for sheet in [c for c in parent if c.tag == "style"]:
            parent.remove(sheet)

    def convert(el: ET.Element, inherited: dict[str, str]) -> None:
        own = _declarations(el.attrib.pop("style", ""))
        values = dict(inherited)
        for name, value in rule.items():
            value = own.pop(name, value)
            if inherited.get(name) != value or "id" in el.attrib:
                el.set(name, value)
            values[name] = value
        for name, value in own.items():
            el.set(name, value)
        for child in el:
            convert(child, values)

    convert(root, {})


def _short(value: float) -> str:
    """A coordinate as matplotlib's SVG writes one: ``%f`` without trailing zeros."""
    return f"{value:f}".rstrip("0").rstrip(".")


def _joined(d: str, more: str) -> str:
    """Two paths' data as one path's: the subpaths of ``d``, then those of ``more``."""
    return f"{d.rstrip()} {more.lstrip()}"


def _plain_stroke(el: ET.Element) -> bool:
    """A path of straight segments, stroked, not filled or with nothing to fill, that no
    other node refers to."""
    declared = _declarations(el.get("style", ""))
    return (
        el.tag == "path"
        and "id" not in el.attrib
        and "transform" not in el.attrib
        and bool(_STRAIGHT.match(el.get("d", "")))
        and (
            declared.get("fill", el.get("fill")) == "none"
            or ("fill" not in declared and "fill" not in el.attrib and _SEGMENTS.match(el.get("d")))
        )
        and not any(_CHANGES_A_STROKE.search(k) for k in (*el.attrib, *declared))
        and "url(" not in declared.get("stroke", el.get("stroke", ""))
    )


def _tick_mark(use: ET.Element, paths: dict[str, ET.Element]) -> ET.Element | None:
    """The ``<use>`` of a tick mark as the path it draws, placed; None if it is not one."""
    marker = paths.get(use.get("xlink:href", "")[1:])
    if (
        marker is None
        or set(use.attrib) - {"xlink:href", "x", "y", "style"}
        or set(marker.attrib) - {"id", "d", "style"}
        or not _STRAIGHT.match(marker.get("d", ""))
        or _CHANGES_A_STROKE.search(use.get("style", "") + marker.get("style", ""))
    ):
        return None
    x, y = float(use.get("x", "0")), float(use.get("y", "0"))
    d = "".join(
        f"{op} {_short(float(px) + x)} {_short(float(py) + y)} "
        for op, px, py in _POINT.findall(marker.get("d", ""))
    )
    # the marker's own declarations win over what it inherits from the <use>
    style = _declarations(use.get("style", "")) | _declarations(marker.get("style", ""))
    path = ET.Element("path", {"d": d, "style": "; ".join(f"{k}: {v}" for k, v in style.items())})
    return path if _plain_stroke(path) else None


def _merge_axis_strokes(root: ET.Element) -> None:
    """An axis's gridlines as one path, and its tick marks as another.

    matplotlib writes, for each tick of an axis (``<g id="matplotlib.axis_N">``),
    its gridline (a path clipped to the axes), its mark (a ``<use>`` of one
    marker path) and its label; WeasyPrint then styles, clips and paints each
    line on its own. The gridlines of the same style become one path with a
    subpath each, where the first one (in document order) was, and the marks of
    the same style one path where the first mark was; only lines whose groups
    up to the axis's say nothing but an id are merged (a group's transform,
    clip or style would be lost). Opaque straight strokes (:func:`_plain_stroke`)
    paint the same as one path or as several, and what a merged line now
    precedes is another tick's: its gridline lies inside the axes, its mark and
    label outside, beyond the mark. That holds for tick labels outside the axes,
    matplotlib's default and every figure of the report (whose pages are
    compared pixel by pixel at 300 dpi in the tests); a figure with its labels
    inside (a negative pad, polar axes) must not be drawn through this.
    """
    paths = {el.get("id"): el for el in root.iter("path") if el.get("id")}
    for axis in root.iter("g"):
        if axis.get("id", "").startswith("matplotlib.axis_"):
            _merge_under(axis, paths, {})


def _merge_under(parent: ET.Element, paths: dict, first: dict[tuple, ET.Element]) -> None:
    """:func:`_merge_axis_strokes` below ``parent``, in document order; ``first`` holds
    the merged path of each kind of line met so far."""
    for el in list(parent):
        if el.tag == "g" and set(el.attrib) <= {"id"}:
            _merge_under(el, paths, first)
        elif el.tag == "use":
            mark = _tick_mark(el, paths)
            if mark is None:
                continue
            key = ("mark", mark.get("style"))
            if key in first:
                first[key].set("d", _joined(first[key].get("d"), mark.get("d")))
            else:
                mark.tail = el.tail
                parent.insert(list(parent).index(el), mark)
                first[key] = mark
            parent.remove(el)
        elif _plain_stroke(el) and "clip-path" in el.attrib:
            key = ("grid", *sorted((k, v) for k, v in el.attrib.items() if k != "d"))
            if key not in first:
                first[key] = el
                continue
            first[key].set("d", _joined(first[key].get("d"), el.get("d")))
            parent.remove(el)


def _merge_neighbour_strokes(parent: ET.Element) -> None:
    """Paths painted one after the other with the same opaque straight stroke, as one
    path (an axes' four spines): nothing is painted between them."""
    kept: list[ET.Element] = []
    for child in parent:
        last = kept[-1] if kept else None
        if (
            last is not None
            and _plain_stroke(child)
            and _plain_stroke(last)
            and {k: v for k, v in child.attrib.items() if k != "d"}
            == {k: v for k, v in last.attrib.items() if k != "d"}
        ):
            last.set("d", _joined(last.get("d"), child.get("d")))
            last.tail = child.tail
            continue
        kept.append(child)
    parent[:] = kept


_NOT_PAINTED = {"defs", "clipPath", "mask", "pattern", "marker", "symbol"}
"""Containers whose children are not painted where they stand (a clip path's are
filled, whatever their fill): no merging inside."""


def _merge_painted(parent: ET.Element) -> None:
    """:func:`_merge_neighbour_strokes` in every painted container."""
    if parent.tag in _NOT_PAINTED:
        return
    _merge_neighbour_strokes(parent)
    for child in parent:
        _merge_painted(child)


def compact_svg(svg: str) -> str:
    """matplotlib's SVG less what paints nothing: the same picture in fewer nodes.

    WeasyPrint walks, styles and paints an SVG node by node, so every node
    costs time, painted or not. Left out: the ``<metadata>``; the ``<g>``
    wrappers with no attribute but an ``id`` that nothing refers to (one
    around every artist), whose children move up in their place and order;
    the whitespace between the glyphs of a ``<text>`` whose glyphs each
    have their own x (matplotlib's indentation, for mathtext); and
    ``rotate(0)`` transforms. An axis's gridlines and its tick marks are
    one path each (:func:`_merge_axis_strokes`), and so are neighbouring
    paths with the same plain stroke, such as an axes' spines
    (:func:`_merge_neighbour_strokes`). The styles become attributes
    (:func:`_presentation_attributes`). Everything else, text included, is
    kept as it is.
    """
    root = ET.fromstring(svg)
    for metadata in root.findall(f"{{{_SVG_NS}}}metadata"):
        root.remove(metadata)
    _plain_names(root)
    referenced = set(_REFERENCE.findall(svg))
    _merge_axis_strokes(root)
    referenced |= {el.get("xlink:href", "")[1:] for el in root.iter("use")}

    def flatten(parent: ET.Element) -> None:
        children = []
        for child in parent:
            flatten(child)
            if child.tag == "g" and set(child.attrib) <= {"id"}:
                if child.get("id") not in referenced:
                    children.extend(child)
                    continue
            children.append(child)
        parent[:] = children

    flatten(root)
    _merge_painted(root)
    for text in root.iter("text"):
        glyphs = list(text)
        if glyphs and all(g.tag == "tspan" and "x" in g.attrib for g in glyphs):
            text.text = None
            for g in glyphs:
                g.tail = None
            if all(len(g) == 0 and len(g.text or "") == 1 for g in glyphs):
                _merge_glyphs(text)
        if _NO_ROTATION.match(text.get("transform", "")):
            del text.attrib["transform"]
    _presentation_attributes(root)
    return ET.tostring(root, encoding="unicode")
