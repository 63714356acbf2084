"""The report's equations as SVG: drawn when roadload is built, not again in every process.

An equation is LaTeX typeset by matplotlib's mathtext, whose parser takes
about 40 ms an equation: about 1 s for the equations of a report, paid by
every process that writes a PDF. The drawings of every equation a report can
print (:data:`roadload.method.EQUATIONS` and each model's) ship in
``equation_drawings.json`` beside this module, with the environment they were
drawn in (:func:`environment`: a digest of roadload's drawing code and
settings, matplotlib's and FreeType's versions, the font files mathtext reads
and every matplotlib setting the drawing can read). A process takes a drawing
from the file only when its own environment is that one; anywhere else, and
for an equation not in the file, it draws the equation itself. Either way the
SVG is the same, byte for byte (``tests/test_equation_drawings.py`` draws each
shipped equation again and compares).

After a change to an equation or to the drawing's code (``tests/test_equation_drawings.py``
fails until then), or for another matplotlib, draw the file again::

    python -m roadload.exporters.equation_drawings
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import io
import json
import os
import re
from collections.abc import Iterable
from pathlib import Path

import matplotlib
import matplotlib.ft2font
from matplotlib.figure import Figure

from ..output import atomic_write_text
from . import svg
from .figures import RC
from .svg import compact_svg

SHIPPED = Path(__file__).with_name("equation_drawings.json")
"""The drawings made when roadload was built, with the environment they were made in."""

SIZE_PT = 11.0
"""Font size of an equation [pt], where its job does not give one."""


def settings() -> dict:
    """matplotlib settings of an equation: the figures' own, with glyphs as text (searchable,
    extractable) in DejaVu Serif, a system font of the report (.ci/system-deps)."""
    return {**RC, "mathtext.fontset": "dejavuserif", "svg.fonttype": "none"}


def draw_equation(tex: str, size: float) -> str:
    """An equation's SVG, drawn now: ``tex`` is mathtext without the dollars, ``size`` [pt]."""
    # DejaVu Serif's display variant, which mathtext takes for sized delimiters and big
    # operators, ships with matplotlib only: the delimiters are written unsized, and what
    # is left of that variant is named by DejaVu Serif
    tex = re.sub(r"\\(?:left|right)\s*\.|\\(?:left|right|big|Big|bigg|Bigg)\b\s*", "", tex)
    with matplotlib.rc_context(settings()):
        fig = Figure(figsize=(6, 1))
        fig.text(0, 0, "$" + tex + "$", fontsize=size)
        buf = io.StringIO()
        fig.savefig(
            buf,
            format="svg",
            bbox_inches="tight",
            pad_inches=0.02,
            transparent=True,
            metadata={"Date": None},
        )
        return compact_svg(buf.getvalue().replace("DejaVu Serif Display", "DejaVu Serif"))


def _mathtext_fonts() -> list[str] | None:
    """The font file of each role of an equation's mathtext (its font set, then the
    fallback's), as ``role: matplotlib/`` or ``system/``, file name and size; None if this
    matplotlib does not say."""
    try:
        from matplotlib import _mathtext
        from matplotlib.font_manager import FontProperties
        from matplotlib.ft2font import LoadFlags

        with matplotlib.rc_context(settings()):
            fonts = _mathtext.DejaVuSerifFonts(FontProperties(), LoadFlags.NO_HINTING)
            roles = [("", fonts.fontmap), ("fallback ", fonts._fallback_font.fontmap)]
        own = os.path.realpath(matplotlib.get_data_path())
        out = set()
        for prefix, fontmap in roles:
            for role, font in fontmap.items():
                path = os.path.realpath(os.fspath(font))
                where = "matplotlib" if path.startswith(own + os.sep) else "system"
                name, size = os.path.basename(path), os.path.getsize(path)
                out.add(f"{prefix}{role}: {where}/{name} {size} B")
    except (ImportError, AttributeError, TypeError, OSError):  # not a matplotlib this knows
        return None
    return sorted(out)


DRAWING_RC = ("figure.", "font.", "mathtext.", "savefig.", "svg.", "text.")
"""The matplotlib settings an equation's drawing can read, by prefix: each one's value,
where :func:`settings` leaves it to the process (a ``matplotlibrc``, a style), is part of
the environment."""


def _process_rc() -> tuple[tuple[str, str], ...]:
    """This process's value of each setting in :data:`DRAWING_RC`, now."""
    rc = matplotlib.rcParams
    return tuple(sorted((k, repr(rc[k])) for k in rc if k.startswith(DRAWING_RC)))


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def environment(rc: tuple | None = None) -> dict:
    """What an equation's drawing reads besides its LaTeX and size (``rc``: the process's
    settings, :func:`_process_rc`, if the caller has them).

    ``code``: roadload's part, the same on every machine (the source of
    :func:`draw_equation` and of :mod:`roadload.exporters.svg`, and :func:`settings`
    but the fonts installed); the rest is the machine's: matplotlib and FreeType,
    the font files, the fonts installed, and every other setting the drawing reads.
    """
    own = settings()
    family = own.pop("font.family")  # the fonts installed (figures.FALLBACK_FONTS)
    try:
        source = inspect.getsource(draw_equation) + inspect.getsource(svg)
        code = source + repr(sorted(own.items()))
    except (OSError, TypeError):  # no source to read: never the drawings' code
        code = ""
    return {
        "code": _digest(code) if code else None,
        "matplotlib": matplotlib.__version__,
        "freetype": getattr(matplotlib.ft2font, "__freetype_version__", None),
        "fonts": _mathtext_fonts(),
        "font.family": family,
        "rc": _digest(repr(_process_rc() if rc is None else rc)),
    }


def shipped() -> dict[tuple[str, float], str]:
    """The shipped drawings by (LaTeX, size), if they were drawn in this environment; else none."""
    return _shipped_for(_process_rc())


@functools.lru_cache(maxsize=4)
def _shipped_for(rc: tuple) -> dict[tuple[str, float], str]:
    here = environment(rc)
    if here["fonts"] is None or here["code"] is None:
        return {}
    try:
        data = json.loads(SHIPPED.read_text(encoding="utf-8"))
        if data["environment"] != here:
            return {}
        out = {(d["tex"], float(d["size_pt"])): d["svg"] for d in data["drawings"]}
    except (OSError, ValueError, LookupError, TypeError):  # no file, or not one this wrote
        return {}
    return out if all(isinstance(k[0], str) and isinstance(v, str) for k, v in out.items()) else {}


def equation_svg(tex: str, size: float) -> str:
    """An equation's SVG (``tex`` mathtext without the dollars, ``size`` [pt]): shipped, or
    drawn once per process and setting (the same formulas recur in every report)."""
    return _equation_svg(tex, float(size), _process_rc())


@functools.lru_cache(maxsize=256)
def _equation_svg(tex: str, size: float, rc: tuple) -> str:
    return _shipped_for(rc).get((tex, size)) or draw_equation(tex, size)


def equation(d: dict) -> str:
    """The figure of a formula as a tight SVG: ``d["tex"]`` mathtext without the dollars,
    ``d["size"]`` its font size [pt] (default :data:`SIZE_PT`)."""
    return equation_svg(d["tex"], d.get("size", SIZE_PT))


def printable() -> list[str]:
    """The LaTeX of every equation a report can print, in the registries' order."""
    from .. import method, models

    out = [e.tex for e in method.EQUATIONS]
    out += [e.tex for m in models.MODELS for e in m.equations]
    return list(dict.fromkeys(out))


def write_shipped(texs: Iterable[str], path: Path = SHIPPED) -> None:
    """Draw each equation at :data:`SIZE_PT` and write them, with this environment, to ``path``."""
    drawings = [{"tex": t, "size_pt": SIZE_PT, "svg": draw_equation(t, SIZE_PT)} for t in texs]
    data = {"environment": environment(), "drawings": drawings}
    atomic_write_text(path, json.dumps(data, indent=1, ensure_ascii=False) + "\n")


if __name__ == "__main__":
    write_shipped(printable())
