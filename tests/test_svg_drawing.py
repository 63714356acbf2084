"""WeasyPrint's SVG drawing as roadload.exporters.pdf.svg_drawing replaces it, against
WeasyPrint's own: text laid out a run at a time (the same words at the same places,
kerned), and paths read in one pass (the same calls, numbers and vertices)."""

from __future__ import annotations

import collections
import functools
import importlib
import io
import random
import re
import subprocess
import threading
import types

import pypdf
import pytest
import weasyprint

import roadload
from conftest import SCENARIOS, svg_data_uri
from roadload.exporters import figures
from roadload.exporters import pdf as pdf_exporter
from roadload.exporters.pdf import svg_drawing
from roadload.report import report_context

svg_module = importlib.import_module("weasyprint.svg")
STOCK = importlib.import_module("weasyprint.svg.text").text
STOCK_PATH = importlib.import_module("weasyprint.svg.path").path
TOLERANCE_PT = 0.05
"""Where a run without kerning pairs may differ from the same characters drawn one by one
[pt]: the rounding of Pango's advances (1/1024 px each), far below a printed dot."""
_WORD = re.compile(
    r'<word xMin="([^"]+)" yMin="([^"]+)" xMax="([^"]+)" yMax="([^"]+)">([^<]*)</word>'
)


def _pdf(svgs: list[str], runs: bool) -> bytes:
    """The SVGs one under another at their own size (1 user unit = 1 pt), in a PDF."""
    images = "".join(f'<p><img src="{svg_data_uri(s)}"></p>' for s in svgs)
    doc = weasyprint.HTML(string=f'<html lang="en"><body style="margin: 0">{images}</body></html>')
    if not runs:
        return doc.write_pdf()
    with svg_drawing.fast_drawing() as on:
        assert on
        return doc.write_pdf()


def _words(tmp_path, data: bytes, name: str) -> list[tuple[str, float, float, float, float]]:
    """Every word poppler reads, with its box [pt]: (text, x min, y min, x max, y max)."""
    (tmp_path / f"{name}.pdf").write_bytes(data)
    out = tmp_path / f"{name}.html"
    subprocess.run(["pdftotext", "-bbox", str(tmp_path / f"{name}.pdf"), str(out)], check=True)
    return [(m[5], *map(float, m.groups()[:4])) for m in _WORD.finditer(out.read_text())]


def _svg(body: str, height: int = 40) -> str:
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="300pt" height="{height}pt" '
        f'viewBox="0 0 300 {height}">{body}</svg>'
    )


def _text(s: str, anchor: str = "start", x: float = 150, extra: str = "") -> str:
    return (
        f'<text x="{x}" y="25" font-size="10px" font-family="DejaVu Sans" '
        f'text-anchor="{anchor}"{extra}>{s}</text>'
    )


def test_fast_drawing_is_on_in_this_thread_only_while_the_block_runs():
    assert svg_drawing.applies(), "the installed WeasyPrint is the one svg_drawing follows"
    seen: list[bool] = []
    with svg_drawing.fast_drawing():
        with svg_drawing.fast_drawing():  # nested: still on until the outer block ends
            pass
        assert svg_drawing.active()
        other = threading.Thread(target=lambda: seen.append(svg_drawing.active()))
        other.start()
        other.join()
        # installed once, for good: outside a block svg_drawing.text hands every node on
        assert svg_module.text is svg_drawing.text
        assert {t for t, f in svg_module.TAGS.items() if f is svg_drawing.text} == {
            "a",
            "text",
            "textPath",
            "tspan",
        }
        assert {t for t, f in svg_module.TAGS.items() if f is svg_drawing.path} == {"path"}
    assert seen == [False] and not svg_drawing.active()
    with pytest.raises(RuntimeError), svg_drawing.fast_drawing():
        raise RuntimeError
    assert not svg_drawing.active()


def test_a_weasyprint_other_than_the_one_followed_draws_by_itself(monkeypatch):
    monkeypatch.setitem(svg_drawing.WRITTEN_FOR, "weasyprint", "69.0")
    svg_drawing.applies.cache_clear()
    try:
        with svg_drawing.fast_drawing() as on:
            assert on is False
            assert not svg_drawing.active()
    finally:
        monkeypatch.undo()
        svg_drawing.applies.cache_clear()
    assert svg_drawing.applies()


def test_a_run_starts_centres_or_ends_where_the_characters_did(tmp_path):
    # no kerning pair in these strings (DejaVu Sans kerns none of digits, '.', 'k', 'm', 'h')
    cases = [("1800.25", "start"), ("0.125", "middle"), ("km/h", "end"), ("4.26", "start")]
    svgs = [_svg(_text(s, anchor)) for s, anchor in cases]
    a = _words(tmp_path, _pdf(svgs, runs=False), "chars")
    b = _words(tmp_path, _pdf(svgs, runs=True), "runs")
    assert [w[0] for w in a] == [w[0] for w in b] == [s for s, _ in cases]
    for (text, *box_a), (_, *box_b) in zip(a, b, strict=True):
        # Pango gives each layout's advance in its units (1/1024 px) and WeasyPrint adds
        # them up: a character at a time, 7 roundings against one, a few 0.01 pt
        assert box_b == pytest.approx(box_a, abs=TOLERANCE_PT), text


def test_a_kerned_run_keeps_its_anchor_and_is_narrower_by_the_kerning(tmp_path):
    # "Ta", "AV", "Yo", "r." are kerning pairs of DejaVu Sans: a character at a time
    # they are not kerned, as one run they are, as matplotlib measured them
    cases = [("(Table", "start", 0), ("AVAYo", "middle", 1), ("car.", "end", 2)]
    svgs = [_svg(_text(s, anchor)) for s, anchor, _ in cases]
    a = _words(tmp_path, _pdf(svgs, runs=False), "chars")
    b = _words(tmp_path, _pdf(svgs, runs=True), "runs")
    assert [w[0] for w in a] == [w[0] for w in b] == [s for s, _, _ in cases]
    for (s, anchor, _), wa, wb in zip(cases, a, b, strict=True):
        (_, x0a, y0a, x1a, y1a), (_, x0b, y0b, x1b, y1b) = wa, wb
        assert (y0b, y1b) == pytest.approx((y0a, y1a), abs=TOLERANCE_PT), s
        kept = {
            "start": (x0a, x0b),
            "middle": ((x0a + x1a) / 2, (x0b + x1b) / 2),
            "end": (x1a, x1b),
        }
        assert kept[anchor][1] == pytest.approx(kept[anchor][0], abs=TOLERANCE_PT), s
        # narrower, by less than a tenth of an em (10 pt) per character
        assert 0 < (x1a - x0a) - (x1b - x0b) < 1.0 * len(s), s


def _content(data: bytes) -> list[bytes]:
    return [page.get_contents().get_data() for page in pypdf.PdfReader(io.BytesIO(data)).pages]


def test_positions_written_as_weasyprint_reads_them(tmp_path):
    # "10," and "1e1" are 10 to WeasyPrint's reader (which also takes "10-5" for a list)
    svgs = [_svg(f'<text x="{x}" y="25," font-size="10px">0.5</text>') for x in ("10,", "1e1")]
    a = _words(tmp_path, _pdf(svgs, runs=False), "chars")
    b = _words(tmp_path, _pdf(svgs, runs=True), "runs")
    assert [w[0] for w in b] == ["0.5", "0.5"]
    for (text, *box_a), (_, *box_b) in zip(a, b, strict=True):
        assert box_b == pytest.approx(box_a, abs=TOLERANCE_PT), text
    assert b[0][1] > 5  # not drawn at x = 0


def test_text_with_positions_per_character_is_drawn_by_weasyprint_unchanged():
    svgs = [
        _svg(_text("abc", extra=' x="10 20 30"')),  # a list of x: replaces x="150"
        _svg('<text x="10" y="25" dx="1 2 3" font-size="10px">abc</text>'),
        _svg('<text x="10" y="25" rotate="0 10 20" font-size="10px">abc</text>'),
        _svg('<text x="10" y="25" letter-spacing="2" font-size="10px">abc</text>'),
        _svg('<text x="10" y="25" textLength="80" font-size="10px">abc</text>'),
        _svg('<text x="10" y="25" font-size="10px"></text>'),
        # a line separator: Pango breaks the run there, and one run would show "ab" only
        _svg('<text x="10" y="25" font-size="10px">ab&#x2028;cd</text>'),
    ]
    svgs[0] = svgs[0].replace(' x="150"', "", 1)
    assert _content(_pdf(svgs, runs=True)) == _content(_pdf(svgs, runs=False))


@pytest.fixture(scope="module")
def table1_figures() -> list[str]:
    """One figure of each kind of the Table 1 report, as SVG."""
    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_table1.yaml"))
    _, refs = pdf_exporter.document(result, report_context(result))
    kinds: dict = {}
    for ref in refs:
        kinds.setdefault(ref.job[0], ref.job)
    return [figures.draw(job) for job in kinds.values()]


def test_the_figures_show_the_same_words_on_the_same_lines(tmp_path, table1_figures):
    """Every figure kind of the Table 1 report: the words poppler reads, in order, each
    within 2 pt of where it was drawn a character at a time (the kerning of a long
    label: "Reference car (Table 1)" is 1.6 pt narrower at 7.5 pt)."""
    svgs = table1_figures
    a = _words(tmp_path, _pdf(svgs, runs=False), "chars")
    b = _words(tmp_path, _pdf(svgs, runs=True), "runs")
    assert len(a) > 300
    assert [w[0] for w in a] == [w[0] for w in b]
    for (text, *box_a), (_, *box_b) in zip(a, b, strict=True):
        # along a rotated label the kerning moves y, not x: every coordinate within 2 pt
        assert box_b == pytest.approx(box_a, abs=2.0), text


# -- paths ---------------------------------------------------------------------

_MARKERS = (
    '<defs><marker id="m" markerWidth="4" markerHeight="4" refX="2" refY="2" '
    'orient="auto"><path d="M 0 0 L 4 2 L 0 4 z" fill="red"/></marker></defs>'
)


def _path(d: str, markers: bool = False) -> str:
    """A stroked path, with a marker at every vertex (they show where WeasyPrint's
    vertices are, and at what angle) if ``markers``."""
    extra = ' marker-start="url(#m)" marker-mid="url(#m)" marker-end="url(#m)"' if markers else ""
    return f'<path d="{d}" fill="none" stroke="#1f77b4" stroke-width="0.8"{extra}/>'


def _stock_paths(monkeypatch) -> None:
    """Every ``d`` to WeasyPrint's own reading, as for a ``d`` the fast reader does not take."""
    monkeypatch.setattr(svg_drawing, "path_commands", lambda d: None)


@pytest.mark.parametrize(
    ("d", "commands"),
    [
        ("M 0 27.74  L 81.86 27.74  z ", [("M", [0, 27.74]), ("L", [81.86, 27.74]), ("z", [])]),
        (
            "M -1.5 2 C 1 2 3 4 5 6 Q 7 8 9 10",
            [("M", [-1.5, 2]), ("C", [1, 2, 3, 4, 5, 6]), ("Q", [7, 8, 9, 10])],
        ),
        ("M 1 2\nL 3 4", [("M", [1, 2]), ("L", [3, 4])]),
        ("", None),  # WeasyPrint's: a move to (0, 0) and nothing drawn
        ("m 1 2 l 3 4", None),  # relative
        ("M 1 2 H 3 V 4", None),  # other commands
        ("M 1 2 3 4", None),  # an implicit repeat (a line to 3 4)
        ("M 1 2 L 3", None),  # a number short
        ("M 1 2 z 3 4", None),
        ("1 2 L 3 4", None),  # a number first
        ("M 1e-5 2", None),  # an exponent
        ("M 1,2 L 3,4", None),  # commas
        ("M .5 2", None),
        ("M1 2L3 4", None),  # no spaces
        ("M 1\u00a02 L 3 4", None),  # a Unicode space, which WeasyPrint does not split at
        ("M 1 2\x0cL 3 4", None),  # a form feed, likewise
        ("M 1 2\tL 3 4\r\n", [("M", [1, 2]), ("L", [3, 4])]),
    ],
)
def test_path_commands_reads_only_what_it_draws_as_weasyprint_would(d, commands):
    assert svg_drawing.path_commands(d) == commands


PATHS = [
    "M 0 27.74  L 81.86 27.74  L 81.86 0  L 0 0  L 0 27.74  z ",  # matplotlib's rectangle
    "M 10 30 L 40 5 L 70 30 L 100 12",  # open, with vertices at angles
    "M 10 5 C 30 40 60 -10 90 30 Q 110 0 130 30 z M 150 5 L 170 30 L 150 30 z",
    "M 10 10 z L 40 30",  # z first: no subpath drawn, then a line from the start
    "M 10 10 M 20 20 L 30 5 z z L 60 30",  # a move after a move, two z's, a line after z
    "M -5.25 33.5 L 305.125 -2",  # out of the view box
]


@pytest.mark.parametrize("markers", [False, True])
def test_paths_drawn_in_one_pass_give_the_same_pdf_bytes(monkeypatch, markers):
    svgs = [_svg(_MARKERS + _path(d, markers)) for d in PATHS]
    assert all(svg_drawing.path_commands(d) for d in PATHS)
    fast = _pdf(svgs, runs=True)
    _stock_paths(monkeypatch)
    assert _content(fast) == _content(_pdf(svgs, runs=True))


def test_the_figures_paths_give_the_same_pdf_bytes(monkeypatch, table1_figures):
    """Every figure kind of the Table 1 report, drawn in one PDF: every path the
    figures have is read in one pass (none left to WeasyPrint), and the pages' content
    is byte for byte WeasyPrint's own."""
    svgs = table1_figures
    ds = [d for s in svgs for d in re.findall(r' d="([^"]*)"', s)]
    assert len(ds) > 100 and all(svg_drawing.path_commands(d) for d in ds)
    fast = _pdf(svgs, runs=True)
    _stock_paths(monkeypatch)
    assert _content(fast) == _content(_pdf(svgs, runs=True))


class _Recorder:
    """A PDF stream that keeps the calls made to it."""

    def __init__(self):
        self.calls: list[tuple] = []

    def __getattr__(self, name):
        return lambda *args: self.calls.append((name, *args))


class _Node(dict):
    def __init__(self, d: str):
        super().__init__(d=d)
        self.vertices: collections.deque = collections.deque()


def _drawn(draw, d: str) -> tuple[list, list]:
    """The stream calls and the vertices that ``draw`` makes of a path ``d``."""
    svg = types.SimpleNamespace(stream=_Recorder(), inner_width=300, inner_height=40)
    svg.point = functools.partial(svg_module.SVG.point, svg)
    node = _Node(d)
    with svg_drawing.fast_drawing():
        draw(svg, node, 10)
    return svg.stream.calls, list(node.vertices)


def _random_d(rng: random.Random) -> str:
    def number() -> str:
        return rng.choice(
            ["0", "-0", "12", "-3", f"{rng.uniform(-500, 500):.{rng.randint(1, 6)}f}"]
        )

    parts = []
    for _ in range(rng.randint(1, 12)):
        letter = rng.choice("MMLLLLCQzz")
        parts.append(" ".join([letter] + [number() for _ in range(svg_drawing._ARITY[letter])]))
    return rng.choice([" ", "  ", "\n", "\t", "\r\n"]).join(parts) + rng.choice(["", " ", "\n"])


def test_random_paths_make_the_same_calls_and_vertices_as_weasyprint():
    """An independent check of :func:`path` on 2,000 random ``d`` of the commands it
    reads (moves after moves, z's anywhere, negative zeros): the same stream calls with
    the same numbers, the same vertices, as WeasyPrint's ``path``."""
    rng = random.Random(20261224)
    for _ in range(2000):
        d = _random_d(rng)
        assert svg_drawing.path_commands(d) is not None, d
        # repr: -0.0 and 0.0 are equal floats, not the same numbers
        assert repr(_drawn(svg_drawing.path, d)) == repr(_drawn(STOCK_PATH, d)), d
