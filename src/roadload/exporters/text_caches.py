"""Process-wide caches of matplotlib's text layouts, for the report's SVG figures.

Importing this module installs them (:mod:`roadload.exporters.figures` does):
matplotlib keeps its caches per parser and per renderer, and every figure,
layout pass and ``savefig`` makes new ones, so each figure measured and laid
out its labels again. The cached values are those matplotlib computes, keyed
on all that they read: no byte of a figure changes.
"""

from __future__ import annotations

import functools

import matplotlib
from matplotlib import text as mtext
from matplotlib.backends.backend_svg import RendererSVG
from matplotlib.mathtext import MathTextParser
from matplotlib.textpath import text_to_path

MATPLOTLIB_PARSE = MathTextParser._parse_cached
"""matplotlib's own mathtext cache (what :func:`_shared_mathtext_parse` replaces)."""
_MATHTEXT_RC = tuple(sorted(k for k in matplotlib.rcParams if k.startswith("mathtext.")))
_OUTPUT = {"vector": "path", "raster": "agg"}
"""A parser's ``_output_type`` -> the ``output`` that makes such a parser."""


@functools.lru_cache(maxsize=1024)
def _parse_once(output_type, s, dpi, prop, antialiased, load_glyph_flags, rc) -> object:
    parser = MathTextParser(_OUTPUT[output_type])
    return MATPLOTLIB_PARSE.__wrapped__(parser, s, dpi, prop, antialiased, load_glyph_flags)


def _shared_mathtext_parse(parser, s, dpi, prop, antialiased, load_glyph_flags):
    """A mathtext layout, computed once per process (replaces matplotlib's cache).

    matplotlib keeps 50 layouts per *parser*, and every renderer makes its
    own parser: each figure (and its layout pass) starts with an empty cache
    and parses each label again. This cache is keyed on the parser's output
    type instead, with the rest of matplotlib's own key (text, dpi, a copy of
    the font properties, antialiasing, hinting) and the ``mathtext.*``
    rcParams, the only other settings a parse reads. A layout is a value
    matplotlib already shares between the draws of one figure, so sharing it
    between figures changes no byte, whatever was drawn before.
    """
    rc = tuple(matplotlib.rcParams[k] for k in _MATHTEXT_RC)
    return _parse_once(parser._output_type, s, dpi, prop, antialiased, load_glyph_flags, rc)


MathTextParser._parse_cached = _shared_mathtext_parse

MATPLOTLIB_TEXT_METRICS = mtext._get_text_metrics_function
"""matplotlib's per-renderer cache of text extents (what :func:`_shared_text_metrics` replaces)."""
_TEXT_RC = (*_MATHTEXT_RC, "text.hinting_factor", "text.kerning_factor")


@functools.lru_cache(maxsize=8192)
def _svg_text_metrics(text, prop, ismath, dpi, rc) -> tuple[float, float, float]:
    return text_to_path.get_text_width_height_descent(text, prop, ismath)


def _shared_text_metrics(renderer):
    """Text extents for an SVG renderer, measured once per process.

    matplotlib caches the extents of a text per renderer, and each layout
    pass and each ``savefig`` makes a new one: every tick label of every
    figure was measured again. The SVG renderer measures with a
    :class:`~matplotlib.textpath.TextToPath` that reads nothing but the text,
    its font properties (a copy, matplotlib's key), whether it is math, and
    the rcParams the font loading and mathtext read, which are the key here;
    other renderers keep matplotlib's cache.
    """
    if type(getattr(renderer, "_renderer", renderer)) is not RendererSVG:
        return MATPLOTLIB_TEXT_METRICS(renderer)

    def metrics(text, prop, ismath, dpi):
        rc = tuple(matplotlib.rcParams[k] for k in _TEXT_RC)
        return _svg_text_metrics(text, prop, ismath, dpi, rc)

    return metrics


mtext._get_text_metrics_function = _shared_text_metrics
