"""The PDF design-review report: archival (PDF/A-3b, attachments, reproducible bytes),
escaping, and what a reader finds in the text.

Building a PDF takes seconds, so each is built once per module: the paper's
Table 1 scenario twice, in two separate processes started together (through
the command line, as a user would), and a small synthetic scenario with a
user cycle file, hostile names and studies, in this process.
"""

from __future__ import annotations

import dataclasses
import io
import logging
import os
import re
import subprocess
import sys
import threading
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pandas as pd
import pypdf
import pytest

import roadload
from _problem_scenario import ONLY_FAILING, STALE, problem_result
from conftest import scenario_yaml, svg_data_uri
from roadload.errors import ExportError
from roadload.exporters import pdf as pdf_exporter
from roadload.exporters.pdf import studies as pdf_studies
from roadload.report import report_context, write_report
from roadload.study_results import RESULT_TYPES, StudyResult

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenarios" / "paper_table1.yaml"
EPOCH = 1_700_000_000
BUILT = datetime.fromtimestamp(EPOCH, tz=UTC)
HOSTILE = "<b>x</b> {{ 7*7 }} $5"


def _pages(reader: pypdf.PdfReader) -> list[str]:
    return [page.extract_text() for page in reader.pages]


# -- fixtures ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def paper_pdfs(tmp_path_factory) -> list[Path]:
    """paper_table1.yaml built by two separate processes with SOURCE_DATE_EPOCH set."""
    env = {**os.environ, "SOURCE_DATE_EPOCH": str(EPOCH)}
    procs, paths = [], []
    for k in range(2):
        out = tmp_path_factory.mktemp(f"paper{k}")
        cmd = [sys.executable, "-m", "roadload", str(PAPER), "-o", str(out), "--format", "pdf"]
        procs.append(subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE))
        paths.append(out / "paper-table1" / "paper-table1.pdf")
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err.decode()
    return paths


@pytest.fixture(scope="module")
def paper(paper_pdfs):
    """The first build, read back: (reader, text of each page). Extracting is slow: once."""
    reader = pypdf.PdfReader(paper_pdfs[0])
    return reader, _pages(reader)


@pytest.fixture(scope="module")
def paper_result():
    return roadload.run_scenario(roadload.load_scenario(PAPER))


SYNTHETIC_YAML = """\
scenario: synthetic
title: "Escaping check <b>x</b> {{ 7*7 }}"
cycles:
  - file: cycles/ramp.csv
    name: ramp_user
    title: "Ramp & hill <i>user</i>"
    phases:
      - {name: up, start_s: 0, end_s: 40}
      - {name: down, start_s: 40, end_s: 80}
  - name: modal_inline
    breakpoints: [[0, 0], [10, 30], [30, 30], [40, 0]]
vehicles:
  - id: hostile
    name: "<b>x</b> {{ 7*7 }} $5"
    mass_kg: 1300
    drag_coefficient: 0.31
    frontal_area_m2: 2.1
    rotating_masses: {model: gear_ratio, overall_ratio: 12}
    rolling_resistance: {model: static_kinetic}
    engine_efficiency: 0.25
    driveline_efficiency: 0.9
    recovery_efficiency: 0.6
    fuel: E10
studies:
  - {id: mass-sweep, kind: sweep, title: Mass sweep study, field: mass_kg,
     values: {from: 1200, to: 1800, step: 200}}
  - {id: max-mass, kind: solve, title: Solved hybrid mass study, vehicle: hostile,
     field: mass_kg, cycle: ramp_user, figure: hybrid_fuel_l_100km, target: 5.0,
     bounds: [500, 3000], published_value: 1650, published_source: "a made-up figure"}
  - {id: rr-models, kind: models, title: Rolling models study}
  - {id: vs-ref, kind: compare, title: Reference comparison study, vehicle: hostile,
     cycle: ramp_user, file: cycles/reference.csv, source: "forward <model>"}
"""


def _ramp_csv() -> str:
    t = np.arange(0, 81, 2.0)
    v = np.where(t <= 40, t * 1.5, (80 - t) * 1.5)
    grade = np.where(t <= 40, 3.0, -3.0)
    rows = [f"{a:g},{b:g},{c:g}" for a, b, c in zip(t, v, grade, strict=True)]
    return "time_s,speed_kmh,grade_pct\n" + "\n".join(rows) + "\n"


def _reference_csv() -> str:
    t = np.arange(0, 81, 1.0)
    return "time_s,force_wheel_n\n" + "\n".join(f"{a:g},{300 + 2 * a:g}" for a in t) + "\n"


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """A scenario with a user cycle file, hostile names and three studies, built here."""
    folder = tmp_path_factory.mktemp("synthetic")
    (folder / "cycles").mkdir()
    (folder / "cycles" / "ramp.csv").write_text(_ramp_csv())
    (folder / "cycles" / "reference.csv").write_text(_reference_csv())
    path = folder / "synthetic.yaml"
    path.write_text(SYNTHETIC_YAML)
    result = roadload.run_scenario(roadload.load_scenario(path))
    assert result.failed_studies == []
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", str(EPOCH))
        context = report_context(result)
    out = folder / "out"
    written = pdf_exporter.write_pdf(result, out, context)
    assert written == [out / "synthetic.pdf"]
    reader = pypdf.PdfReader(written[0])
    text = "\n".join(_pages(reader))
    return {"folder": folder, "path": path, "result": result, "reader": reader, "text": text}


# -- archival ------------------------------------------------------------------------


def test_two_processes_build_identical_bytes(paper_pdfs):
    a, b = (p.read_bytes() for p in paper_pdfs)
    assert a[:8] == b"%PDF-1.7"
    assert a == b


ORDER_B_VEHICLE = """
  - id: other
    mass_kg: 1500
    drag_coefficient: 0.33
    frontal_area_m2: 2.3
    rotating_masses: {model: gear_ratio, overall_ratio: 11}
    rolling_resistance: {model: static_kinetic}
    engine_efficiency: 0.26
    driveline_efficiency: 0.9
    recovery_efficiency: 0.6
    fuel: E10
"""


def _build(path: Path, workers: int) -> bytes:
    result = roadload.run_scenario(roadload.load_scenario(path))
    return pdf_exporter.build_pdf(result, report_context(result), workers=workers)


def test_a_report_does_not_depend_on_what_the_process_built_before(tmp_path, monkeypatch):
    """The figure caches last a process: A, then B, then A again in one; B alone in another.

    B has other cycles, models and so equations than A. The first A's figures
    are drawn by the fork pool, the others' in this process.
    """
    monkeypatch.setenv("SOURCE_DATE_EPOCH", str(EPOCH))
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text(scenario_yaml("[us06]").replace("scenario: test", "scenario: a"))
    b.write_text(
        scenario_yaml("[hwfet, nedc]", ORDER_B_VEHICLE).replace("scenario: test", "scenario: b")
    )
    first_a = _build(a, workers=2)
    b_after_a = _build(b, workers=1)
    assert _build(a, workers=1) == first_a
    code = (
        "import sys; from pathlib import Path; import test_pdf; "
        "sys.stdout.buffer.write(test_pdf._build(Path(sys.argv[1]), workers=1))"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "tests"), *sys.path])}
    fresh = subprocess.run([sys.executable, "-c", code, str(b)], env=env, capture_output=True)
    assert fresh.returncode == 0, fresh.stderr.decode()
    assert fresh.stdout == b_after_a


def test_dates_come_from_source_date_epoch(paper):
    reader, pages = paper
    text = "\n".join(pages)
    assert reader.metadata.creation_date == BUILT
    assert reader.metadata.modification_date == BUILT
    assert "Built 2023-11-14 22:13:20 UTC" in text
    for files in reader.attachments.values():
        assert files  # the attachment dates: checked on the file specifications
    names = reader.trailer["/Root"]["/Names"]["/EmbeddedFiles"]["/Names"]
    for spec in names[1::2]:
        params = spec.get_object()["/EF"]["/F"].get_object()["/Params"]
        assert params["/CreationDate"] == "D:20231114221320Z"
        assert params["/ModDate"] == "D:20231114221320Z"


def test_is_pdfa_3b_with_each_attachment_listed_once(paper):
    reader, _ = paper
    xmp = reader.trailer["/Root"]["/Metadata"].get_object().get_data().decode()
    assert 'xmlns:pdfaid="http://www.aiim.org/pdfa/ns/id/"' in xmp
    assert 'pdfaid:part="3"' in xmp
    assert 'pdfaid:conformance="B"' in xmp
    af = [ref.idnum for ref in reader.trailer["/Root"]["/AF"]]
    assert len(af) == len(set(af)) == 3


def test_attachments_are_the_inputs_and_the_csv_summaries(paper, paper_result, tmp_path):
    reader, _ = paper
    files = {name: data[0] for name, data in reader.attachments.items()}
    assert set(files) == {"paper_table1.yaml", "summary.csv", "summary_phases.csv"}
    assert files["paper_table1.yaml"] == PAPER.read_bytes()
    # the same bytes as the CSV exporter writes
    folder = write_report(paper_result, tmp_path, ["csv"])
    assert files["summary.csv"] == (folder / "summary.csv").read_bytes()
    assert files["summary_phases.csv"] == (folder / "summary_phases.csv").read_bytes()


def _rerun_matches(reader: pypdf.PdfReader, yaml_name: str, original: Path):
    files = {name: data[0] for name, data in reader.attachments.items()}
    scenario = roadload.parse_scenario(files[yaml_name].decode("utf-8"), original)
    again = roadload.run_scenario(scenario)
    # the CSVs hold repr floats, so the same engine must give the very same text: no tolerance
    assert files["summary.csv"].decode() == again.summary.to_csv(index=False, lineterminator="\n")
    assert files["summary_phases.csv"].decode() == again.phases.to_csv(
        index=False, lineterminator="\n"
    )
    archived = pd.read_csv(io.BytesIO(files["summary.csv"]))
    assert list(archived["cycle"]) == [c.name for c in scenario.cycles] * len(scenario.vehicles)


def test_rerunning_the_embedded_scenario_gives_the_same_summary(paper):
    reader, _ = paper
    _rerun_matches(reader, "paper_table1.yaml", PAPER)


def test_user_cycle_file_is_embedded_and_resolves_on_rerun(synthetic):
    reader = synthetic["reader"]
    files = {name: data[0] for name, data in reader.attachments.items()}
    # the reference series of the compare study is an input too
    assert set(files) == {
        "synthetic.yaml",
        "cycles/ramp.csv",
        "cycles/reference.csv",
        "summary.csv",
        "summary_phases.csv",
    }
    assert files["cycles/ramp.csv"] == (synthetic["folder"] / "cycles" / "ramp.csv").read_bytes()
    ref = synthetic["folder"] / "cycles" / "reference.csv"
    assert files["cycles/reference.csv"] == ref.read_bytes()
    _rerun_matches(reader, "synthetic.yaml", synthetic["path"])


def test_each_attachment_carries_its_role(synthetic):
    """A role comes from what the scenario says a file is, not from its place in the list."""
    result = synthetic["result"]
    roles = {e.name: e.role for e in pdf_exporter.attachments(result, report_context(result))}
    assert roles == {
        "synthetic.yaml": "scenario file",
        "cycles/ramp.csv": "user cycle file",
        "cycles/reference.csv": "reference series of study vs-ref",
        "summary.csv": "summary per cycle",
        "summary_phases.csv": "summary per phase",
    }
    text = re.sub(r"\s+", " ", synthetic["text"])
    assert "cycles/reference.csv reference series of study vs-ref" in text
    assert "cycles/ramp.csv user cycle file" in text


# -- what a reader finds ---------------------------------------------------------------


def test_summary_rows_are_printed_as_in_the_summary(paper, paper_result):
    text = "\n".join(paper[1])
    for row in paper_result.summary.itertuples():
        # one line of the summary table: cycle, distance, conventional and hybrid L/100 km
        # (the vehicle column prints the vehicle's name, which may wrap over two lines)
        assert paper_result.vehicles[row.vehicle].name.split()[0] in text
        pattern = (
            rf"{re.escape(row.cycle)} {row.distance_km:.3f} "
            rf"{row.fuel_l_100km:.2f} {row.hybrid_fuel_l_100km:.2f} {row.fuel_saving_pct:.2f}"
        )
        assert re.search(pattern, text), pattern


def test_every_cycle_has_its_section_and_figures(paper, paper_result):
    text = "\n".join(paper[1])
    scenario = paper_result.scenario
    assert "5 Main cycle: WLTC class 3b" in text.replace("\u00a0", " ").replace("  ", " ")
    for cycle in scenario.cycles:
        assert cycle.name in text
        # the captions name the vehicle by its name, not its id
        words = re.sub(r"\s+", " ", text)
        assert f"Reference car (Table 1) on {cycle.name}: consumption per phase" in words
        assert f"Reference car (Table 1) on {cycle.name}: longitudinal wheel force" in words
    for k, cycle in enumerate(scenario.cycles[1:], start=1):
        assert f"Figure A{k}" in text, cycle.name


def test_figures_and_tables_are_numbered_in_order(paper):
    text = "\n".join(paper[1])
    for kind in ("Figure", "Table"):
        numbers = [int(n) for n in re.findall(rf"^{kind} (\d+)\. ", text, flags=re.M)]
        assert numbers == list(range(1, len(numbers) + 1)), kind
    # 16 of the results and one speed figure per appendix cycle (4)
    assert len(re.findall(r"^Figure \d+\. ", text, flags=re.M)) == 20


def test_contents_gives_the_pages_of_the_sections(paper):
    pages = [p.replace("\u00a0", " ") for p in paper[1]]
    toc = pages[0]
    for title in ("Summary", "Method", "Appendix: other cycles"):
        m = re.search(rf"^(\d)\s+{re.escape(title)}[ .]*?(\d+)$", toc, flags=re.M)
        assert m, title
        number, page = m.group(1), int(m.group(2))
        # the running header names the section on the page it starts on
        heading = re.compile(rf"^{number}\s+{re.escape(title)}$", flags=re.M)
        assert heading.search(pages[page - 1]), (title, page)
        assert not any(heading.search(p) for p in pages[1 : page - 1]), title


def test_pages_are_numbered_with_a_running_header(paper):
    n = len(paper[1])
    for i, text in enumerate(paper[1]):
        assert f"Page {i + 1} of {n}" in text
        if i:
            assert "Table 1 vehicle over WLTC class 3b and the Appendix A cycles" in text


def test_yaml_text_is_escaped_not_interpreted(synthetic):
    text = synthetic["text"]
    assert HOSTILE in text
    assert "Escaping check <b>x</b> {{ 7*7 }}" in text
    assert "Ramp & hill <i>user</i>" in text
    assert synthetic["reader"].metadata.title == "Escaping check <b>x</b> {{ 7*7 }}"


def test_studies_are_shown_with_tables_figures_and_the_solution(synthetic):
    text = re.sub(r"\s+", " ", synthetic["text"])
    studies = {s.id: s for s in synthetic["result"].studies}
    assert (
        "Mass sweep study: consumption, conventional and mild hybrid, against vehicle mass" in text
    )
    assert "Mass sweep study: figures at each value of vehicle mass" in text
    solution = studies["max-mass"].solution
    assert f"Solution {solution:.1f} kg" in text
    assert f"solution mass_kg = {solution:.1f} kg" in text
    assert "Published value 1650 kg (a made-up figure)" in text
    assert "Rolling models study: the same vehicle under each model" in text
    assert "Eq. (4): mu_s = 0.012, mu_k = 8.8e-05" in text
    assert "under each model (as the paper's Figures 15-16)" in text
    assert "Reference comparison study: differences, backward-facing minus reference" in text
    assert "Source forward <model>" in text  # escaped, shown literally


def test_every_study_result_type_has_a_builder_and_no_other_does():
    assert set(pdf_studies.BUILDERS) == set(RESULT_TYPES.values())

    @dataclasses.dataclass(frozen=True)
    class FutureResult(StudyResult):
        KIND = "future"

    odd = FutureResult("odd", "future", "Odd study", pd.DataFrame({"x": [1.0]}))
    with pytest.raises(TypeError, match="no section for a FutureResult"):
        pdf_studies.study_section(odd)


def test_only_the_equations_that_apply_are_shown(synthetic, paper):
    synthetic_text = synthetic["text"]
    paper_text = "\n".join(paper[1])
    # the synthetic vehicle uses Eq. (4) and (7), the paper's Eq. (3), (8) and (22)
    assert "static and kinetic coefficients" in synthetic_text
    assert "from the overall ratio" in synthetic_text
    assert "so γ stays finite near standstill" not in synthetic_text
    assert "so γ stays finite near standstill" in paper_text
    assert "from the overall ratio" not in paper_text
    # no references in the synthetic scenario: no Eq. (18)
    assert "difference of the estimate Q_a" not in synthetic_text


def test_formatting_of_numbers_and_symbols():
    assert pdf_exporter.fmt(-0.001, "L/100 km") == "0.00"
    assert pdf_exporter.fmt(float("nan"), "%") == "\u2013"
    assert pdf_exporter.fmt(6.2031, "L/100 km") == "6.20"
    assert str(pdf_exporter.fmt_parameter(8.8e-5)) == "8.8 \u00d7 10<sup>-5</sup>"
    assert str(pdf_exporter.symbol_html("F_W,X")) == (
        '<span class="sym"><i>F</i><sub>W,X</sub></span>'
    )
    assert pdf_exporter.unit_html("kg/m3") == "kg/m\u00b3"


def test_a_road_load_vehicle_shows_its_equation_instead_of_eq5(tmp_path):
    text = """\
scenario: coast
title: Road-load coefficients only
cycles: [us06]
vehicles:
  - id: coast
    mass_kg: 1200
    road_load: {f0_lbf: 26.5, f1_lbf_per_mph: 0.27, f2_lbf_per_mph2: 0.0163}
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
"""
    path = tmp_path / "coast.yaml"
    path.write_text(text)
    result = roadload.run_scenario(roadload.load_scenario(path))
    (pdf,) = pdf_exporter.write_pdf(result, tmp_path / "out", report_context(result))
    words = re.sub(r"\s+", " ", "\n".join(_pages(pypdf.PdfReader(pdf))))
    assert "road-load (coast-down) coefficients, V in km/h, in place of Eq. (2)-(5)" in words
    assert "aerodynamic resistance in still air" not in words  # Eq. (5) does not apply
    assert "Road-load constant term" in words  # f0 in the vehicle's parameter table


# -- problems: warnings, failed studies, stale files, cycle facts ---------------------


@pytest.fixture(scope="module")
def problems(tmp_path_factory):
    """The problem scenario's PDF (warnings, failed and internal studies, a stale file)."""
    folder = tmp_path_factory.mktemp("problems")
    result = problem_result(folder / "problems.yaml")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SOURCE_DATE_EPOCH", str(EPOCH))
        context = {**report_context(result), "stale": STALE}
    (path,) = pdf_exporter.write_pdf(result, folder / "out", context)
    pages = [re.sub(r"\s+", " ", p) for p in _pages(pypdf.PdfReader(path))]
    return {"result": result, "pages": pages, "text": " ".join(pages)}


def test_warnings_are_listed_with_their_place_on_the_summary_page(problems):
    summary = next(p for p in problems["pages"] if "2 Summary Warnings" in p)
    for w in problems["result"].warnings:
        assert f"problems.yaml: {w.where}" in summary, w
        assert w.message in summary, w
    assert "3 studies could not run; Section 6 gives the reasons." in summary
    assert (
        "Stale file. The PDF beside this report (problems.pdf, built 2026-12-15T14:00:00+00:00) "
        "is older than this run's inputs: built from other inputs (problems.yaml changed)."
    ) in summary


def test_failed_studies_keep_their_place_with_the_reason(problems):
    text = problems["text"]
    heads = [
        "6.1 Broken sweep (could not run)",
        "6.2 Working sweep",
        "6.3 Unsolvable (could not run)",
        "6.4 Exploding models (could not run)",
    ]
    at = [text.find(h, text.find("6 Studies The studies")) for h in heads]
    assert -1 not in at and at == sorted(at), at
    assert (
        "Study mass-sweep (sweep) could not run: studies[0] field 'field': unknown field 'x'"
        in text
    )
    assert (
        "Study bad-solve (solve) could not run: studies[2] field 'mass_kg': no crossing in" in text
    )
    assert (
        "Study exploder (models) could not run because of an internal error (this is a bug in "
        "roadload: please report it with the scenario file): studies[3]: internal error "
        "KeyError: 'x'"
    ) in text
    # the study that ran is shown as before
    assert "Working sweep: figures at each value of vehicle mass" in text


def test_cycle_tables_show_the_facts_of_the_trace(problems):
    text = problems["text"]
    assert "Duration 10 s, 11 samples" in text
    f = problems["result"].cycle_facts["jump"]
    assert f"Distance {f.distance_km:.3f} km (trapezoidal, as the engine integrates it)" in text
    assert "top speed 20 km/h; largest acceleration 5.56 m/s²" in text
    assert "largest deceleration 1.11 m/s²" in text
    assert "Grade flat (0 %)" in text


def test_no_problem_block_in_a_clean_report(paper):
    text = re.sub(r"\s+", " ", " ".join(paper[1]))
    assert "Warnings" not in text and "could not run" not in text and "Stale file" not in text
    # but the facts of every cycle are there
    assert "Distance 23.266 km (trapezoidal, as the engine integrates it); published 23.266 km" in (
        text
    )


def test_a_scenario_whose_only_studies_failed_has_a_studies_section():
    result = problem_result(studies=ONLY_FAILING, internal=False)
    assert result.studies == [] and len(result.failed_studies) == 1
    context = {**report_context(result), "build_time": BUILT}
    ctx, _ = pdf_exporter.document(result, context)
    assert [s.heading.title for s in ctx.studies[0].studies] == ["Broken sweep (could not run)"]
    assert (
        ctx.studies[0].studies[0].failed and "unknown field 'x'" in ctx.studies[0].studies[0].reason
    )
    studies = next(s for s in ctx.contents if s.title == "Studies")
    assert [c.title for c in studies.children] == ["Broken sweep (could not run)"]
    html = pdf_exporter.render_html(ctx)
    assert "This scenario defines no studies" not in html
    assert "Study mass-sweep (sweep) could not run" in html


def test_a_sweep_says_which_vehicles_it_skipped(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    vehicles = (
        "\n  - {id: eq4, inherits: ref-1200, rolling_resistance: {model: static_kinetic}}"
        "\n  - {id: rl, inherits: ref-1200, road_load: {f0_n: 120, f1_n_per_kmh: 0.6,"
        " f2_n_per_kmh2: 0.03}}"
    )
    text = scenario_yaml(cycles="[us06]", extra=vehicles) + (
        "\nstudies:\n  - {id: s, kind: sweep, field: mu_s, values: [0.01, 0.014]}\n"
    )
    path = tmp_path / "s.yaml"
    path.write_text(text)
    result = roadload.run_scenario(roadload.load_scenario(path))
    folder = write_report(result, tmp_path / "out", ["pdf"])
    reader = pypdf.PdfReader(folder / "test.pdf")
    words = " ".join(" ".join(_pages(reader)).split())
    assert (
        # vehicles by name in the report (the JSON keeps the ids)
        "Skipped Reference car (Table 1): its rolling_resistance model is 'speed_linear', "
        "which has no mu_s; rl: it gives road_load coefficients instead"
    ) in words


# -- what WeasyPrint could not draw --------------------------------------------------


def _html_with(body: str) -> str:
    return f'<!DOCTYPE html><html lang="en"><head><title>t</title></head><body>{body}</body></html>'


BROKEN_SVG = "<svg xmlns='http://www.w3.org/2000/svg'><path d="


def test_a_figure_weasyprint_cannot_draw_fails_the_pdf_by_its_name():
    # WeasyPrint logs a figure it cannot paint and writes the page without it
    files = pdf_exporter.FigureFiles()
    good = files.uri(_svg_box())
    broken = files.uri(BROKEN_SVG)
    assert (good, broken, files.uri(BROKEN_SVG)) == (
        "roadload-figure:1.svg",
        "roadload-figure:2.svg",
        "roadload-figure:2.svg",  # an SVG shown twice is one file
    )
    html = _html_with(f'<img src="{good}" alt="Figure 2"><img src="{broken}" alt="Figure 3">')
    with pytest.raises(ExportError) as exc:
        pdf_exporter.html_to_pdf(html, [], BUILT, figures=files.svgs)
    assert str(exc.value) == (
        "<scenario>: the PDF was not written: WeasyPrint could not lay the report out as "
        "built: Failed to load image at 'Figure 3': "
    )


def test_a_figure_the_pdf_was_not_given_fails_it_by_its_name():
    files = pdf_exporter.FigureFiles()
    html = _html_with(f'<img src="{files.uri(_svg_box())}" alt="Figure 1">')
    with pytest.raises(ExportError) as exc:
        pdf_exporter.html_to_pdf(html, [], BUILT, "x.yaml")  # no figures given
    assert str(exc.value) == (
        "x.yaml: the PDF was not written: WeasyPrint could not lay the report out as built: "
        "Failed to load image at 'Figure 1': ValueError: the report drew no such figure"
    )


def test_a_data_uri_image_weasyprint_cannot_draw_is_named_too():
    html = _html_with(f'<img src="{svg_data_uri(BROKEN_SVG)}" alt="Figure 4">')
    with pytest.raises(ExportError, match=r"built: Failed to load image at 'Figure 4': $"):
        pdf_exporter.html_to_pdf(html, [], BUILT)


def _svg_box() -> str:
    return (
        "<svg xmlns='http://www.w3.org/2000/svg' width='20pt' height='10pt'>"
        "<rect width='20' height='10' fill='#1f5fa8'/></svg>"
    )


@pytest.mark.parametrize("anchor", ["nowhere", "metadata:x"])  # not taken for a data: URI
def test_a_link_with_no_target_fails_the_pdf(anchor):
    with pytest.raises(ExportError) as exc:
        pdf_exporter.html_to_pdf(_html_with(f'<a href="#{anchor}">see</a>'), [], BUILT, "x.yaml")
    assert str(exc.value).endswith(f"built: No anchor #{anchor} for internal URI reference")


def test_a_report_fetches_nothing_from_the_network():
    html = _html_with('<img src="https://example.org/plot.svg" alt="Figure 9">')
    with pytest.raises(ExportError) as exc:
        pdf_exporter.html_to_pdf(html, [], BUILT, "x.yaml")
    assert str(exc.value).endswith(
        "Failed to load image at 'https://example.org/plot.svg': ValueError: URI uses "
        "disallowed protocol: https://example.org/plot.svg"
    )


def test_only_the_font_subsetter_notice_passes_and_only_this_threads_records_count():
    logger = logging.getLogger("weasyprint")
    level, handlers = logger.level, list(logger.handlers)
    logger.setLevel(logging.ERROR)  # a caller that silenced WeasyPrint's warnings
    try:
        with pdf_exporter.render._layout_problems() as problems:
            logger.warning("Using fontTools instead of HarfBuzz-Subset for font %r.", "DejaVu")
            logger.warning(
                '.notdef glyph rendered for Unicode string unsupported by fonts: "%s" (U+%04X)',
                *("\u30d7", 0x30D7),
            )
            other = threading.Thread(target=logger.error, args=("another document's image",))
            other.start()
            other.join()
            logger.info("Step 5 - Creating layout")
        assert problems == [
            "no font on this machine has the character '\u30d7' (U+30D7), which would print as a "
            "box: install a font that has it (the Noto fonts cover most scripts) or leave it out "
            "of the scenario's names and texts"
        ]
        assert (logger.level, logger.handlers, logger.filters) == (logging.ERROR, handlers, [])
    finally:
        logger.setLevel(level)


def test_problems_are_kept_per_thread_whatever_the_logging_settings(monkeypatch):
    """Two writes at once, on a logger set to ERROR, with thread ids off in the records:
    each gets its own problems, warnings below the owner's level reach no handler, the
    level comes back when the last write ends, and a record whose arguments do not fit
    its message is still a problem, not an exception inside WeasyPrint."""
    logger = logging.getLogger("weasyprint")
    seen: list[str] = []

    class Seen(logging.Handler):
        def emit(self, record):
            seen.append(record.getMessage())

    handler = Seen()
    monkeypatch.setattr(logging, "logThreads", False)
    level = logger.level
    logger.setLevel(logging.ERROR)
    logger.addHandler(handler)
    layout = pdf_exporter.render._layout_problems
    try:
        first, second = layout(), layout()
        a = first.__enter__()
        other: list = []

        def write():
            with layout() as mine:
                logger.warning("Failed to apply CSS rule in SVG rule: %s", "x")
                other.extend(mine)

        thread = threading.Thread(target=write)
        thread.start()
        thread.join()
        b = second.__enter__()  # a second write of this thread, inside the first
        logger.error("Failed to load image at %r: %s", "a.png", "gone")
        second.__exit__(None, None, None)
        logger.warning(
            '.notdef glyph rendered for Unicode string unsupported by fonts: "%s"', "x", "y"
        )
        assert logger.level == logging.WARNING  # lowered while a write runs
        first.__exit__(None, None, None)
        assert other == ["Failed to apply CSS rule in SVG rule: x"]
        assert b == ["Failed to load image at 'a.png': gone"]
        assert a == [
            ".notdef glyph rendered for Unicode string unsupported by fonts: \"%s\" ('x', 'y')"
        ]
        assert seen == ["Failed to load image at 'a.png': gone"]  # the error only
        assert (logger.level, logger.filters) == (logging.ERROR, [])
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
