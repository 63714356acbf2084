"""The report's equations as SVG: drawn when roadload is built, not again in every process.

An equation is LaTeX typeset by matplotlib's mathtext, whose parser takes
about 40 ms an equation: about 1 s for the equations of a report, paid by
every process that writes a PDF. The drawings of every equation a report can
print (:data:`roadload.method.EQUATIONS` and each model's) ship in
``equation_drawings.json`` beside this module, with the environment they were
drawn in: matplotlib's version, the font files its mathtext reads, and a
digest of the settings of :func:`draw_equation`. A process takes a drawing
from the file only when its own environment is that one; anywhere else, and
for an equation not in the file, it draws the equation itself. Either way the
SVG is the same, byte for byte (``tests/test_equation_drawings.py`` draws each
shipped equation again and compares).

After a change to an equation, to :func:`draw_equation` or to matplotlib,
draw the file again::

    python -m roadload.exporters.equation_drawings
"""

from __future__ import annotations

import functools
import hashlib
import io
import json
import os
import re
from collections.abc import Iterable
from pathlib import Path

import matplotlib
from matplotlib.figure import Figure

from ..output import atomic_write_text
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
    """The font files an equation's mathtext reads (its font set and the fallback), each as
    ``matplotlib/`` or ``system/``, file name and size; None if matplotlib does not say."""
    try:
        from matplotlib import _mathtext
        from matplotlib.font_manager import FontProperties
        from matplotlib.ft2font import LoadFlags

        with matplotlib.rc_context(settings()):
            fonts = _mathtext.DejaVuSerifFonts(FontProperties(), LoadFlags.NO_HINTING)
            paths = {*fonts.fontmap.values(), *fonts._fallback_font.fontmap.values()}
        own = os.path.realpath(matplotlib.get_data_path())
        out = set()
        for p in map(os.path.realpath, map(os.fspath, paths)):
            where = "matplotlib" if p.startswith(own + os.sep) else "system"
            out.add(f"{where}/{os.path.basename(p)} {os.path.getsize(p)} B")
    except (ImportError, AttributeError, TypeError, OSError):  # another matplotlib: draw
        return None
    return sorted(out)


def environment() -> dict:
    """What an equation's drawing reads besides its LaTeX and size: the machine's part
    (matplotlib, the fonts it finds) and roadload's (a digest of the other settings)."""
    rc = settings()
    family = rc.pop("font.family")  # the fonts installed (figures.FALLBACK_FONTS)
    digest = hashlib.sha256(repr(sorted(rc.items())).encode()).hexdigest()[:16]
    return {
        "matplotlib": matplotlib.__version__,
        "fonts": _mathtext_fonts(),
        "font.family": family,
        "settings": digest,
    }


@functools.cache
def shipped() -> dict[tuple[str, float], str]:
    """The shipped drawings by (LaTeX, size), if they were drawn in this environment; else none."""
    here = environment()
    try:
        data = json.loads(SHIPPED.read_text(encoding="utf-8"))
        if here["fonts"] is None or data["environment"] != here:
            return {}
        return {(d["tex"], float(d["size_pt"])): str(d["svg"]) for d in data["drawings"]}
    except (OSError, ValueError, LookupError, TypeError):  # no file, or not one this wrote
        return {}


@functools.lru_cache(maxsize=256)
def equation_svg(tex: str, size: float) -> str:
    """An equation's SVG: shipped, or drawn once per process (the same formulas recur in
    every report). Keyed on all that :func:`draw_equation` reads but its fixed settings."""
    return shipped().get((tex, float(size))) or draw_equation(tex, size)


def equation(d: dict) -> str:
    """The figure of a formula (mathtext, ``d["tex"]`` without the dollars) as a tight SVG."""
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
