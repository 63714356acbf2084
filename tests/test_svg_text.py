"""SVG text laid out a run at a time (roadload.exporters.pdf.svg_text) against WeasyPrint's
own drawing, a character at a time: the same words at the same places, kerned."""

from __future__ import annotations

import importlib
import io
import re
import subprocess
import threading

import pypdf
import pytest
import weasyprint

import roadload
from conftest import SCENARIOS
from roadload.exporters import figures
from roadload.exporters import pdf as pdf_exporter
from roadload.exporters.pdf import svg_text, svg_uri
from roadload.report import report_context

svg_module = importlib.import_module("weasyprint.svg")
STOCK = importlib.import_module("weasyprint.svg.text").text
TOLERANCE_PT = 0.05
"""Where a run without kerning pairs may differ from the same characters drawn one by one
[pt]: the rounding of Pango's advances (1/1024 px each), far below a printed dot."""
_WORD = re.compile(
    r'<word xMin="([^"]+)" yMin="([^"]+)" xMax="([^"]+)" yMax="([^"]+)">([^<]*)</word>'
)


def _pdf(svgs: list[str], runs: bool) -> bytes:
    """The SVGs one under another at their own size (1 user unit = 1 pt), in a PDF."""
    images = "".join(f'<p><img src="{svg_uri(s)}"></p>' for s in svgs)
    doc = weasyprint.HTML(string=f'<html lang="en"><body style="margin: 0">{images}</body></html>')
    if not runs:
        return doc.write_pdf()
    with svg_text.whole_runs() as on:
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


def test_whole_runs_draw_in_this_thread_only_while_the_block_runs():
    assert svg_text.applies(), "the installed WeasyPrint is the one svg_text follows"
    seen: list[bool] = []
    with svg_text.whole_runs():
        with svg_text.whole_runs():  # nested: still on until the outer block ends
            pass
        assert svg_text.active()
        other = threading.Thread(target=lambda: seen.append(svg_text.active()))
        other.start()
        other.join()
        # installed once, for good: outside a block svg_text.text hands every node on
        assert svg_module.text is svg_text.text
        assert {t for t, f in svg_module.TAGS.items() if f is svg_text.text} == {
            "a",
            "text",
            "textPath",
            "tspan",
        }
    assert seen == [False] and not svg_text.active()
    with pytest.raises(RuntimeError), svg_text.whole_runs():
        raise RuntimeError
    assert not svg_text.active()


def test_a_weasyprint_other_than_the_one_followed_draws_its_text_itself(monkeypatch):
    monkeypatch.setitem(svg_text.WRITTEN_FOR, "weasyprint", "69.0")
    svg_text.applies.cache_clear()
    try:
        with svg_text.whole_runs() as on:
            assert on is False
            assert not svg_text.active()
    finally:
        monkeypatch.undo()
        svg_text.applies.cache_clear()
    assert svg_text.applies()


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


def test_the_figures_show_the_same_words_on_the_same_lines(tmp_path):
    """Every figure kind of the Table 1 report: the words poppler reads, in order, each
    within 2 pt of where it was drawn a character at a time (the kerning of a long
    label: "Reference car (Table 1)" is 1.6 pt narrower at 7.5 pt)."""
    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_table1.yaml"))
    _, refs = pdf_exporter.document(result, report_context(result))
    kinds: dict = {}
    for ref in refs:
        kinds.setdefault(ref.job[0], ref.job)
    svgs = [figures.draw(job) for job in kinds.values()]
    a = _words(tmp_path, _pdf(svgs, runs=False), "chars")
    b = _words(tmp_path, _pdf(svgs, runs=True), "runs")
    assert len(a) > 300
    assert [w[0] for w in a] == [w[0] for w in b]
    for (text, *box_a), (_, *box_b) in zip(a, b, strict=True):
        # along a rotated label the kerning moves y, not x: every coordinate within 2 pt
        assert box_b == pytest.approx(box_a, abs=2.0), text
