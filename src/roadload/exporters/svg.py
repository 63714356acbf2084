"""SVG for WeasyPrint: matplotlib's SVG less the nodes that paint nothing (:func:`compact_svg`)."""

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


def compact_svg(svg: str) -> str:
    """matplotlib's SVG less what paints nothing: the same picture in fewer nodes.

    WeasyPrint walks, styles and paints an SVG node by node, so every node
    costs time, painted or not. Left out: the ``<metadata>``; the ``<g>``
    wrappers with no attribute but an ``id`` that nothing refers to (one
    around every artist), whose children move up in their place and order;
    the whitespace between the glyphs of a ``<text>`` whose glyphs each
    have their own x (matplotlib's indentation, for mathtext); and
    ``rotate(0)`` transforms. The styles become attributes
    (:func:`_presentation_attributes`). Everything else, text included, is
    kept as it is.
    """
    root = ET.fromstring(svg)
    for metadata in root.findall(f"{{{_SVG_NS}}}metadata"):
        root.remove(metadata)
    _plain_names(root)
    referenced = set(_REFERENCE.findall(svg))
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
