"""The PDF's figures: decimation keeps what the page shows, caches change no byte."""

from __future__ import annotations

import contextlib
import re

import numpy as np
import pytest
from matplotlib.mathtext import MathTextParser

import roadload
from conftest import SCENARIOS, svg_data_uri
from roadload.exporters import equation_drawings, figures, text_caches
from roadload.exporters import pdf as pdf_exporter
from roadload.report import report_context

# -- decimation ----------------------------------------------------------------------


def _trace() -> tuple[np.ndarray, np.ndarray]:
    """A jagged 1 Hz signal of 1801 points with a one-sample spike and a one-sample dip."""
    rng = np.random.default_rng(7)
    x = np.arange(1801, dtype=float)
    y = np.cumsum(rng.normal(size=x.size))
    y[777], y[1234] = 500.0, -500.0
    return x, y


def test_decimation_keeps_each_columns_min_and_max_and_the_ends():
    x, y = _trace()
    columns = 100
    xd, yd = figures.decimate(x, y, columns)
    assert xd.size <= 2 * columns + 2 < x.size
    assert np.all(np.diff(xd) > 0)  # the kept points in their order
    assert (xd[0], yd[0], xd[-1], yd[-1]) == (x[0], y[0], x[-1], y[-1])
    column = np.minimum((x - x[0]) / (x[-1] - x[0]) * columns, columns - 1).astype(int)
    kept = dict(zip(xd, yd, strict=True))
    for c in range(columns):
        inside = column == c
        lowest = x[inside][np.argmin(y[inside])]
        highest = x[inside][np.argmax(y[inside])]
        assert kept[lowest] == y[inside].min() and kept[highest] == y[inside].max(), c
        # the kept points span the same vertical extent in the column as the trace
        assert yd[(xd >= x[inside][0]) & (xd <= x[inside][-1])].max() == y[inside].max()
    assert 500.0 in yd and -500.0 in yd  # the peaks a reviewer looks for


def test_decimation_within_a_span_keeps_its_neighbours_only():
    x, y = _trace()
    xd, yd = figures.decimate(x, y, 50, span=(300.0, 900.0))
    assert xd[0] == 299.0 and xd[-1] == 901.0  # the line reaches both edges of the axes
    assert 500.0 in yd and -500.0 not in yd  # the dip at 1234 s is outside
    assert xd.size <= 2 * 50 + 4


def test_a_short_or_broken_trace_is_drawn_whole():
    x, y = _trace()
    assert figures.decimate(x[:200], y[:200], 100)[0].size == 200  # <= 2 points a column
    y[5] = np.nan
    assert figures.decimate(x, y, 100)[0].size == x.size


# -- caches --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def jobs():
    """One job of each figure the paper's Table 1 report draws, and three equations."""
    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_table1.yaml"))
    _, refs = pdf_exporter.document(result, report_context(result))
    by_name: dict = {}
    for ref in refs:
        if ref.job[0] != "equation" or len(by_name.setdefault("equation", [])) < 3:
            by_name.setdefault(ref.job[0], []).append(ref.job)
    return [job for name in sorted(by_name) for job in by_name[name][:3]]


@pytest.fixture
def live_equations(monkeypatch):
    """Every equation drawn in this process, none taken from the shipped drawings: each
    ``_equation_svg.cache_clear()`` then makes the next one be drawn again."""
    looked = []
    monkeypatch.setattr(equation_drawings, "_shipped_for", lambda rc: looked.append(rc) or {})
    equation_drawings._equation_svg.cache_clear()
    # the lookup of a shipped drawing is the patched one: had the patch missed it (as it once
    # did, when equation_svg stopped calling shipped()), the tests would compare shipped SVG
    equation_drawings.equation_svg(equation_drawings.printable()[0], equation_drawings.SIZE_PT)
    assert looked, "live_equations no longer reaches the lookup of the shipped drawings"
    equation_drawings._equation_svg.cache_clear()
    yield
    equation_drawings._equation_svg.cache_clear()


def test_shared_mathtext_layouts_give_the_bytes_matplotlib_gives(jobs, live_equations, monkeypatch):
    shared = [figures.draw(j) for j in jobs]
    again = [figures.draw(j) for j in jobs]  # now every layout comes from the cache
    equation_drawings._equation_svg.cache_clear()
    monkeypatch.setattr(MathTextParser, "_parse_cached", text_caches.MATPLOTLIB_PARSE)
    own = [figures.draw(j) for j in jobs]
    assert MathTextParser._parse_cached is text_caches.MATPLOTLIB_PARSE
    for job, a, b, c in zip(jobs, shared, again, own, strict=True):
        assert a == b == c, job[0]


def test_shared_text_metrics_give_the_bytes_matplotlib_gives(jobs, live_equations, monkeypatch):
    from matplotlib import text as mtext

    shared = [figures.draw(j) for j in jobs]
    assert text_caches._svg_text_metrics.cache_info().hits > 0
    equation_drawings._equation_svg.cache_clear()
    monkeypatch.setattr(mtext, "_get_text_metrics_function", text_caches.MATPLOTLIB_TEXT_METRICS)
    own = [figures.draw(j) for j in jobs]
    for job, a, b in zip(jobs, shared, own, strict=True):
        assert a == b, job[0]


def test_figures_keep_their_text_as_text(jobs):
    svg = figures.draw(next(j for j in jobs if j[0] == "wheel_force"))
    assert ">1000</text>" in svg  # a tick label of the time axis
    assert 'id="DejaVuSans-' not in svg  # no glyph drawn as a path


# -- SVG for WeasyPrint ----------------------------------------------------------------

SMALL_SVG = """<?xml version="1.0" encoding="utf-8" standalone="no"?>
<svg xmlns:xlink="http://www.w3.org/1999/xlink" width="10pt" height="10pt"
     viewBox="0 0 10 10" xmlns="http://www.w3.org/2000/svg" version="1.1">
 <metadata><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"/></metadata>
 <g id="figure_1">
  <g id="line2d_1"><path d="M 0 0 L 1 1" style="stroke: #000000"/></g>
  <g id="kept" clip-path="url(#c1)"><path d="M 1 1 L 2 2"/></g>
  <g id="text_1">
   <text x="1" y="2" transform="rotate(-0 1 2)">10</text>
   <g transform="translate(3 4)">
    <text>
     <tspan x="0" y="0" style="font-size: 8px">T</tspan>
     <tspan x="4.9" y="0" style="font-size: 8px">\u00a0</tspan>
    </text>
   </g>
  </g>
  <g id="referenced"><use xlink:href="#referenced"/></g>
 </g>
 <defs><clipPath id="c1"><rect x="0" y="0" width="5" height="5"/></clipPath></defs>
</svg>
"""


def test_compact_svg_leaves_out_what_paints_nothing():
    out = figures.compact_svg(SMALL_SVG)
    assert "metadata" not in out and "rdf" not in out
    assert 'id="figure_1"' not in out and 'id="line2d_1"' not in out and 'id="text_1"' not in out
    assert '<g id="kept" clip-path="url(#c1)">' in out  # a group that does something
    assert '<g id="referenced">' in out
    assert '<text x="1" y="2">10</text>' in out  # no rotate(-0)
    assert '<g transform="translate(3 4)">' in out
    # the no-break space paints nothing: left out (the glyphs have their own x)
    assert '<text><tspan x="0" y="0" font-size="8px">T</tspan></text>' in out
    assert "\u00a0" not in out
    assert out.startswith('<svg width="10pt" height="10pt" viewBox="0 0 10 10" version="1.1"')
    assert 'xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">' in out
    assert '<use xlink:href="#referenced" />' in out
    # the painted elements, in their order
    assert [m for m in ("M 0 0", "M 1 1", ">10<", ">T<", "<use") if m in out] == [
        "M 0 0",
        "M 1 1",
        ">10<",
        ">T<",
        "<use",
    ]


def test_compact_svg_writes_a_formulas_glyphs_as_runs():
    """Glyphs that follow each other (same style, baseline, where the advance ends) join."""
    from roadload.exporters.svg import _glyph_advance

    style = "font-size: 8px; font-family: 'DejaVu Sans'"
    x1 = _glyph_advance(style, "a")
    x2 = x1 + _glyph_advance(style, "b")
    glyphs = [(0, "a", style), (x1, "b", style), (x2 + 1.0, "c", style)]  # a gap before c
    glyphs += [(x2, "x", "font-style: oblique; " + style)]  # another style
    spans = "".join(f'<tspan x="{x}" y="0" style="{st}">{ch}</tspan>' for x, ch, st in glyphs)
    svg = SMALL_SVG.replace('<text x="1" y="2" transform="rotate(-0 1 2)">10</text>', "")
    out = figures.compact_svg(svg.replace('<g id="text_1">', f"<g><text>{spans}</text>"))
    runs = re.findall(r"<tspan x=\"([^\"]+)\"[^>]*>([^<]*)</tspan>", out)
    assert [(float(x), t) for x, t in runs if t != "T"] == [(0, "ab"), (x2 + 1.0, "c"), (x2, "x")]


def test_compact_svg_does_not_depend_on_elementtrees_registry(monkeypatch):
    """Another library's prefixes (WeasyPrint registers some) change no byte."""
    import xml.etree.ElementTree as ET

    before = figures.compact_svg(SMALL_SVG)
    monkeypatch.setattr(ET, "_namespace_map", dict(ET._namespace_map))  # restored after
    ET.register_namespace("", "http://www.w3.org/1999/xhtml")
    ET.register_namespace("svg", "http://www.w3.org/2000/svg")
    assert figures.compact_svg(SMALL_SVG) == before


def _declarations(text: str) -> dict[str, str]:
    pairs = (d.split(":", 1) for d in text.split(";") if d.strip())
    return {k.strip(): v.strip() for k, v in pairs}


def _painted(svg: str) -> list[tuple]:
    """Every element that paints or defines something, in order, with what it says.

    What it says: its attributes, then what it inherits of the properties
    matplotlib's style sheet sets (``*{stroke-linejoin: ...}``), the style
    sheet's rule, which every element gets, and its ``style`` declarations,
    which win; the elements that say nothing of their own (a ``<g>`` with an
    ``id`` only) and the style sheet itself are left out. A formula's
    ``<text>`` says which glyphs it draws in which style (its glyphs may be
    written one a ``<tspan>`` or as runs).
    """
    import re
    import xml.etree.ElementTree as ET

    out = []
    root = ET.fromstring(svg)
    skip = {id(e) for m in root.iter("{http://www.w3.org/2000/svg}metadata") for e in m.iter()}
    rule = {}
    for sheet in root.iter("{http://www.w3.org/2000/svg}style"):
        universal = re.fullmatch(r"\s*\*\s*\{([^{}]*)\}\s*", sheet.text or "")
        rule |= _declarations(universal.group(1))
        skip.add(id(sheet))
    inheriting = ("stroke-linejoin", "stroke-linecap")

    def walk(el, inherited):
        attrib = inherited | dict(el.attrib) | rule | _declarations(el.get("style", ""))
        attrib.pop("style", None)
        if attrib.get("transform", "").startswith("rotate(-0 "):
            del attrib["transform"]
        own = set(attrib) - set(inheriting)
        inherit = {k: attrib[k] for k in inheriting if k in attrib}
        children = list(el)
        if el.tag.endswith("}text") and children and all(c.tag.endswith("}tspan") for c in el):
            # a formula: its glyphs, each with its style (one tspan a glyph, or a run)
            glyphs = []
            for span in children:
                span_attrib = inherit | dict(span.attrib) | rule
                span_attrib |= _declarations(span_attrib.pop("style", ""))
                style = tuple(sorted((k, v) for k, v in span_attrib.items() if k != "x"))
                glyphs += [(style, ch) for ch in span.text if ch != "\u00a0"]
            out.append((el.tag, attrib, sorted(glyphs)))
            return
        if id(el) not in skip and not (el.tag.endswith("}g") and own <= {"id"}):
            out.append((el.tag, attrib, (el.text or "").strip()))
        for child in children:
            walk(child, inherit)

    walk(root, {})
    return out


@contextlib.contextmanager
def _unmerged(monkeypatch):
    """Within it, :func:`compact_svg` keeps every stroke a path of its own."""
    from roadload.exporters import svg as svg_module

    with monkeypatch.context() as m:
        m.setattr(svg_module, "_merge_axis_strokes", lambda root: None)
        m.setattr(svg_module, "_merge_neighbour_strokes", lambda parent: None)
        yield


def test_compacted_figures_paint_the_same_elements(jobs, live_equations, monkeypatch):
    """Element by element, strokes left unmerged (the merged strokes are checked pixel by
    pixel in test_merged_strokes_paint_the_same_pixels)."""
    with monkeypatch.context() as m:
        m.setattr(figures, "compact_svg", lambda svg: svg)
        m.setattr(equation_drawings, "compact_svg", lambda svg: svg)
        equation_drawings._equation_svg.cache_clear()
        raw = [figures.draw(j) for j in jobs]
    equation_drawings._equation_svg.cache_clear()
    for job, svg in zip(jobs, raw, strict=True):
        compact = figures.draw(job)
        assert compact == figures.compact_svg(svg)
        assert len(compact) < len(svg)
        with _unmerged(monkeypatch):
            unmerged = figures.compact_svg(svg)
        assert _painted(unmerged) == _painted(svg), job[0]
        # a run starts where its first glyph was
        starts = set(re.findall(r'<tspan x="([^"]+)"', compact))
        assert starts <= set(re.findall(r'<tspan x="([^"]+)"', svg)), job[0]


def _pages(tmp_path, name: str, svgs: list[str]) -> list:
    """The figures one under another in a PDF, as WeasyPrint paints them, at 300 dpi."""
    import subprocess

    import weasyprint
    from PIL import Image

    images = "".join(f'<p><img style="width: 16cm" src="{svg_data_uri(s)}"></p>' for s in svgs)
    pdf = tmp_path / f"{name}.pdf"
    pdf.write_bytes(weasyprint.HTML(string=f"<html><body>{images}</body></html>").write_pdf())
    subprocess.run(["pdftoppm", "-r", "300", "-png", str(pdf), str(tmp_path / name)], check=True)
    return [Image.open(p).convert("RGB") for p in sorted(tmp_path.glob(f"{name}-*.png"))]


def test_merged_strokes_paint_the_same_pixels(jobs, monkeypatch, tmp_path):
    """An axis's gridlines and tick marks, and neighbouring spines, drawn as one path each:
    every pixel of every figure the same at 300 dpi (poppler), in far fewer nodes."""
    from PIL import ImageChops

    plots = [j for j in jobs if j[0] != "equation"]
    merged = [figures.draw(j) for j in plots]
    with _unmerged(monkeypatch):
        separate = [figures.draw(j) for j in plots]
    for job, a, b in zip(plots, merged, separate, strict=True):
        assert a.count("<path") + a.count("<use") < b.count("<path") + b.count("<use"), job[0]
    before, after = _pages(tmp_path, "separate", separate), _pages(tmp_path, "merged", merged)
    assert len(before) == len(after) > 1
    for page, (a, b) in enumerate(zip(before, after, strict=True)):
        assert ImageChops.difference(a, b).getbbox() is None, f"page {page + 1} differs"


MERGE_SVG = """<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"
     width="10pt" height="10pt" viewBox="0 0 10 10" version="1.1">
 <g id="matplotlib.axis_1">
  <g id="xtick_1">
   <g id="line2d_1"><path d="M 1 9 L 1 1" clip-path="url(#c)" style="fill: none; stroke: #ccc"/></g>
   <g id="line2d_2">
    <defs><path id="m1" d="M 0 0 L 0 3.5" style="stroke: #000000; stroke-width: 0.8"/></defs>
    <g><use xlink:href="#m1" x="1" y="9" style="stroke: #000000; stroke-width: 0.8"/></g>
   </g>
   <g id="text_1"><text x="1" y="12">0</text></g>
  </g>
  <g id="xtick_2">
   <g id="line2d_3">
    <path d="M 5.5 9 L 5.5 1" clip-path="url(#c)" style="fill: none; stroke: #ccc"/>
   </g>
   <g id="line2d_4">
    <g><use xlink:href="#m1" x="5.5" y="9" style="stroke: #000000; stroke-width: 0.8"/></g>
   </g>
   <g id="text_2"><text x="5.5" y="12">5</text></g>
  </g>
  <g id="xtick_3">
   <g id="line2d_5">
    <path d="M 8 9 L 8 1" clip-path="url(#c)" style="fill: none; stroke: #ccc; stroke-opacity: .5"/>
   </g>
   <g id="line2d_6">
    <path d="M 9 9 L 9 1" clip-path="url(#c)" style="fill:none; stroke: #ccc; stroke-dasharray: 1"/>
   </g>
  </g>
 </g>
 <g id="patch_1"><path d="M 0 9 L 0 0" style="fill: none; stroke: #000"/></g>
 <g id="patch_2"><path d="M 0 9 L 10 9" style="fill: none; stroke: #000"/></g>
 <g id="patch_3"><path d="M 0 0 L 1 1 L 0 1" style="stroke: #000"/></g>
 <defs><clipPath id="c"><rect x="0" y="0" width="10" height="9"/></clipPath></defs>
</svg>
"""


def test_strokes_merge_only_where_they_paint_the_same():
    out = figures.compact_svg(MERGE_SVG)
    paths = re.findall(r'<path d="([^"]*)"([^>]*)>', out)
    painted = [(" ".join(d.split()), rest) for d, rest in paths if "id=" not in rest]
    # gridlines first, then the marks placed (the marker's 3.5 below each tick), then labels
    assert painted[0][0] == "M 1 9 L 1 1 M 5.5 9 L 5.5 1"
    assert painted[1][0] == "M 1 9 L 1 12.5 M 5.5 9 L 5.5 12.5"
    assert out.index("M 5.5 9 L 5.5 12.5") < out.index(">0<") < out.index(">5<")
    # a half-transparent or a dashed line is painted as it was, and so is a filled shape
    assert [d for d, _ in painted[2:4]] == ["M 8 9 L 8 1", "M 9 9 L 9 1"]
    # the spines, one after the other with the same stroke: one path
    assert painted[4][0] == "M 0 9 L 0 0 M 0 9 L 10 9"
    assert painted[5][0] == "M 0 0 L 1 1 L 0 1" and len(painted) == 6
    assert "<use" not in out


def test_the_pool_draws_what_this_process_draws_and_unfreezes_it(jobs, monkeypatch):
    import gc
    from collections import OrderedDict

    some = [j for j in jobs if j[0] in ("wheel_force", "phase_bars", "equation")][:4]
    monkeypatch.setattr(figures, "_DRAWN", OrderedDict())  # each call draws every job
    before = gc.get_freeze_count()
    pooled = figures.draw_all(some, workers=2)
    monkeypatch.setattr(figures, "_DRAWN", OrderedDict())
    assert pooled == figures.draw_all(some, workers=1)
    assert gc.get_freeze_count() == before == 0  # this process's collections see everything


def test_a_figure_drawn_before_in_the_process_is_not_drawn_again(jobs, monkeypatch):
    """A batch's reports share figures (a cycle's trace, the same car on it): a job with the
    same name and data is the SVG drawn first; other data is drawn; the cache is bounded."""
    from collections import OrderedDict

    monkeypatch.setattr(figures, "_DRAWN", OrderedDict())
    job = next(j for j in jobs if j[0] == "speed_accel")
    first = figures.draw_all([job])
    drawn = []
    monkeypatch.setattr(figures, "draw", lambda j: drawn.append(j) or "new")
    assert figures.draw_all([job]) == first and drawn == []
    name, data = job
    other = (name, {**data, "title": "another cycle"})
    assert figures.draw_all([job, other]) == [first[0], "new"] and drawn == [other]
    monkeypatch.setattr(figures, "DRAWN_KEEP", 3)
    figures.draw_all([(name, {**data, "title": str(k)}) for k in range(5)])
    assert len(figures._DRAWN) == 3


def test_figures_declare_the_columns_they_draw(jobs):
    from roadload.columns import BY_NAME, SUMMARY_FIELDS
    from roadload.exporters import figures_studies

    declared = {**figures.DRAWS, **figures_studies.DRAWS}
    assert set(declared) == set(figures.figure_functions()) - {"equation"}
    for name, columns in figures.DRAWS.items():
        assert columns and all(c in BY_NAME for c in columns), name
    summary = {f.name for f in SUMMARY_FIELDS}
    for name, columns in figures_studies.DRAWS.items():
        assert all(c in summary for c in columns), name
    # a time trace's job holds the columns it declares, and no other
    for name, data in jobs:
        if name in figures.DRAWS:
            extra = {"phases", "height_in", "usable_kwh"}  # usable_kwh: the battery's scale
            assert set(data) - extra == set(figures.DRAWS[name]), name


NOT_MERGED_SVG = """<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"
     width="10pt" height="10pt" viewBox="0 0 10 10" version="1.1">
 <defs><path id="m1" d="M 0 0 L 0 3.5" style="stroke: #000000"/></defs>
 <g id="matplotlib.axis_1">
  <g id="xtick_1"><use xlink:href="#m1" x="1" y="9" style="stroke: #000000"/></g>
  <g id="xtick_2" transform="translate(2 0)"><use xlink:href="#m1" x="2" y="9"/></g>
  <g id="xtick_3" clip-path="url(#c)"><use xlink:href="#m1" x="3" y="9"/></g>
  <g id="xtick_4"><path d="M 1 9 L 1 1" clip-path="url(#c)" style="fill:none; stroke:#ccc"/></g>
  <g id="xtick_5"><path d="L 5 1" clip-path="url(#c)" style="fill:none; stroke:#ccc"/></g>
  <g id="xtick_6"><path d="M 6 9 L 6 1" clip-path="url(#c)" style="fill:none; stroke:url(#g)"/></g>
 </g>
 <clipPath id="c">
  <path d="M 0 0 L 10 0 L 10 9" style="fill: none"/>
  <path d="M 0 0 L 0 9 L 10 9" style="fill: none"/>
 </clipPath>
</svg>
"""


def test_strokes_under_a_transform_a_clip_or_in_a_clip_path_are_not_merged():
    """A group's transform or clip applies to what it holds; a clip path's children are
    filled whatever their fill; a path that starts with L, or strokes with a gradient,
    would paint differently joined."""
    out = figures.compact_svg(NOT_MERGED_SVG)
    assert out.count("<use") == 2  # the translated and the clipped marks stay as they were
    assert '<g id="xtick_2" transform="translate(2 0)">' in out
    paths = [" ".join(d.split()) for d in re.findall(r'<path d="([^"]*)"', out)]
    assert "M 0 0 L 10 0 L 10 9" in paths and "M 0 0 L 0 9 L 10 9" in paths  # the clip path
    assert "L 5 1" in paths and "M 6 9 L 6 1" in paths and "M 1 9 L 1 1" in paths
