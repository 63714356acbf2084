"""The PDF as a design review (issue 10): what a reviewer reads in the shipped reports.

Every shipped scenario is built once (in this process) and its text read back
with pypdf; the tests read that text as a reviewer would: no raw LaTeX, the
source's values beside this tool's, the solve's grid, the variants compared,
grade drawn where a cycle has grade, odd phase values explained, and names in
any script extracted back from the PDF.
"""

from __future__ import annotations

import re
import subprocess
from datetime import UTC, datetime
from pathlib import Path

import pypdf
import pytest

import roadload
from roadload.exporters import pdf as pdf_exporter
from roadload.report import report_context

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
BUILT = datetime.fromtimestamp(1_700_000_000, tz=UTC)


def _build(path: Path, folder: Path):
    result = roadload.run_scenario(roadload.load_scenario(path))
    context = {**report_context(result), "build_time": BUILT}
    (pdf,) = pdf_exporter.write_pdf(result, folder, context)
    reader = pypdf.PdfReader(pdf)
    pages = [p.extract_text() for p in reader.pages]
    return result, context, pages, pdf


@pytest.fixture(scope="module")
def shipped(tmp_path_factory) -> dict[str, tuple]:
    """Every shipped scenario: (result, context, text of each page, PDF), by file stem."""
    out = tmp_path_factory.mktemp("shipped")
    return {p.stem: _build(p, out) for p in SCENARIOS}


def _words(pages) -> str:
    return re.sub(r"\s+", " ", "\n".join(pages).replace("\u00a0", " "))


def test_no_raw_latex_or_backslash_in_any_shipped_report(shipped):
    for name, (_, _, pages, _) in shipped.items():
        for k, text in enumerate(pages):
            assert "$" not in text and "\\" not in text, (name, k + 1)


def test_the_sources_values_are_printed_beside_the_tools(shipped):
    result, _, pages, _ = shipped["paper_table1"]
    words = _words(pages)
    row = result.summary.iloc[0]
    assert "Source's value (this method)" in words and "Eq. (18), source printed" in words
    # conventional: the source's 6.18 | this tool's 6.20 | delta; the other model's 6.13
    # with this tool's Eq. (18) and the one the source printed
    conv = (
        f"{row.published_fuel_l_100km:.2f} {row.fuel_l_100km:.2f} "
        f"+{row.published_delta_pct:.2f} {row.reference_fuel_l_100km:.2f} "
        f"{row.diff_pct:.2f} {row.published_diff_pct:.2f}"
    )
    hyb = (
        f"{row.published_hybrid_fuel_l_100km:.2f} {row.hybrid_fuel_l_100km:.2f} "
        f"+{row.published_hybrid_delta_pct:.2f} {row.reference_hybrid_fuel_l_100km:.2f} "
        f"+{row.hybrid_diff_pct:.2f} +{row.published_hybrid_diff_pct:.2f}"
    )
    assert "6.18 6.20" in conv and conv in words, conv
    assert "5.25 5.28" in hyb and hyb in words, hyb


def test_the_solve_says_why_it_differs_from_the_paper_and_is_on_the_summary_page(shipped):
    result, _, pages, _ = shipped["paper_mass_study"]
    words = _words(pages)
    assert "stepping mass_kg by 50 kg, the answer lies between 1550 kg" in words
    assert "the source stepped the field by 50 kg and reported a grid value (1650 kg)" in words
    assert "Condition The mild-hybrid consumption equals the conventional consumption" in words
    summary = _words(p for p in pages if "2 Summary" in p.replace("\u00a0", " "))
    assert "Solved." in summary and "= 1578.6 kg" in summary
    assert "the source reported 1650 kg from a 50 kg grid" in summary


def test_a_variants_scenario_compares_its_variants(shipped):
    result, context, pages, _ = shipped["hill_variants"]
    words = _words(pages)
    assert "Variants compared" in words
    assert "Each vehicle against the baseline, Base car, on every cycle" in words
    assert "Every vehicle on WLTC class 3b: cumulative fuel" in words
    # one parameter table for all four, the differing values marked
    assert "Parameters of every vehicle; \u25c6 marks a value that differs" in words
    assert "1600 \u25c6" in words and "0.26 \u25c6" in words
    assert "Parameters of Base car, +250 kg payload" not in words
    ctx, _ = pdf_exporter.document(result, context)
    assert ctx.vehicles.vehicles == () and len(ctx.vehicles.comparison) == 1
    # names, not ids, in the headings
    titles = [h.title for s in ctx.contents for h in (s, *s.children)]
    assert "Base car, +250 kg payload (base-heavy)" in titles


def test_grade_is_plotted_where_a_cycle_has_grade(shipped):
    result, context, pages, _ = shipped["hill_variants"]
    words = _words(pages)
    assert "Hilly commute (4 % up, 2 % down): speed, acceleration and grade vs time" in words
    assert "WLTC class 3b: speed and acceleration vs time" in words  # flat: no promise
    ctx, figures = pdf_exporter.document(result, context)
    (job,) = [
        f.job
        for f in figures
        if getattr(f, "caption", "").startswith("Hilly commute") and f.job[0] == "speed_accel"
    ]
    assert job[1]["grade"].max() > 0.03
    svg = pdf_exporter.figs.draw(job)
    assert "Grade" in re.sub(r"<[^>]+>|\s", "", svg)  # a mathtext label: one tspan a glyph


def test_odd_phase_values_are_explained_where_they_stand(shipped):
    _, _, pages, _ = shipped["hill_variants"]
    words = _words(pages)
    assert "the method credits the recovered braking energy to the interval" in words
    assert "Mild hybrid from the start" in words
    assert not re.search(r"(?<![\d.])-0(\.0+)?(?![\d.])", words)  # no "-0.00", "-0"


def test_no_page_says_there_are_no_studies(shipped):
    for name, (_, _, pages, _) in shipped.items():
        assert "defines no studies" not in _words(pages), name
        assert "The scenario has a single cycle" not in _words(pages), name


def test_a_solved_efficiency_keeps_its_digits():
    from roadload.exporters.pdf.format import distinct, significant

    assert significant(0.29487, "-") == "0.2949"
    assert significant(1578.63, "kg") == "1578.6"
    assert distinct([1200, 1250, 1300]) == 0
    assert distinct([0.008, 0.009, 0.0095]) >= 4


CJK = {"zh": "\u6d4b\u8bd5\u8f66", "ja": "\u30c6\u30b9\u30c8\u8eca", "ko": "\uc2dc\ud5d8\ucc28"}


def test_chinese_japanese_and_korean_names_render_and_extract(tmp_path):
    vehicles = "".join(
        f"\n  - {{id: car-{k}, name: {name}, inherits: base}}" for k, name in CJK.items()
    )
    text = f"""\
scenario: cjk
title: Names in any script
cycles: [us06]
vehicles:
  - id: base
    name: Base
    mass_kg: 1200
    drag_coefficient: 0.3
    frontal_area_m2: 2.0
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10{vehicles}
"""
    path = tmp_path / "cjk.yaml"
    path.write_text(text, encoding="utf-8")
    _, _, pages, _ = _build(path, tmp_path / "out")
    words = "\n".join(pages)
    for lang, name in CJK.items():
        assert name in words, lang
    contents = pages[0]
    assert all(name in contents for name in CJK.values())


def test_equations_and_figures_keep_their_text_as_text(shipped):
    _, _, pages, pdf = shipped["paper_table1"]
    # Eq. (1), typeset, read back as text (pdftotext reads the text of the SVG images)
    text = subprocess.run(["pdftotext", str(pdf), "-"], capture_output=True, text=True).stdout
    assert re.search(r"F\s*W\s*,\s*X\s*=\s*R\s*r\s*\+", text)
    tex = r"f_r = 0.01\,\left(1 + \dfrac{V}{160}\right)"
    svg = pdf_exporter.figs.draw(("equation", {"tex": tex}))
    assert "<text" in svg and "DejaVu Serif Display" not in svg  # a font the system lacks
    # the figures' axis labels are text too
    assert re.search(r"Cumulative\s+fuel\s+\[L\]", _words(pages))


def test_us_road_load_inputs_are_shown_as_entered_beside_their_si_values():
    """Issue 10, item 7: a reviewer checks the entry against the source's list."""
    from conftest import scenario_yaml
    from roadload.exporters.pdf import document, render_html
    from roadload.report import report_context

    vehicle = """
  - id: us-car
    mass_kg: 1500
    road_load: {f0_lbf: 27.0, f1_lbf_per_mph: 0.2, f2_lbf_per_mph2: 0.02}
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
"""
    result = roadload.run_scenario(roadload.parse_scenario(scenario_yaml(vehicles=vehicle)))
    assert result.vehicles["us-car"].entered == {
        "f0_n": "27 lbf",
        "f1_n_per_kmh": "0.2 lbf/mph",
        "f2_n_per_kmh2": "0.02 lbf/mph\u00b2",
    }
    html = render_html(document(result, report_context(result))[0])
    assert "(entered as 27 lbf)" in html
    assert "(entered as 0.02 lbf/mph\u00b2)" in html
    # 27 lbf = 120.1 N, the SI value beside it
    assert result.vehicles["us-car"].parameters["f0_n"] == pytest.approx(27 * 4.4482216152605)
