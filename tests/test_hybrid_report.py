"""The report side of the mild hybrid with limits (issue 12, section 4).

The shipped delivery van (a 48 V hybrid with a 0.5 kWh battery, its variant with
stop-start and one with the recovery cap only) is built once; its PDF text, read
back with pypdf, must give the charge-sustaining consumption, the battery's
balance and how long each limit was active, with the numbers of the summary, and
the battery's figure where (and only where) a vehicle has a battery. The paper's
scenarios (the unlimited hybrid of Eq. (19)-(20)) show none of it.
"""

from __future__ import annotations

import re
from datetime import UTC, datetime
from pathlib import Path

import pypdf
import pytest

import roadload
from roadload.exporters import figures
from roadload.exporters import pdf as pdf_exporter
from roadload.exporters.pdf.format import fmt
from roadload.exporters.pdf.hybrid import has_battery, has_limits
from roadload.report import report_context

ROOT = Path(__file__).resolve().parents[1]
VAN = ROOT / "scenarios" / "delivery_van.yaml"
PAPER = sorted((ROOT / "scenarios").glob("paper_*.yaml"))
BUILT = datetime.fromtimestamp(1_700_000_000, tz=UTC)
SOC_CAPTION = "battery energy (state of charge) vs time"


def _words(text: str) -> str:
    return re.sub(r"\s+", " ", text.replace("\u00a0", " "))


@pytest.fixture(scope="module")
def van(tmp_path_factory):
    result = roadload.run_scenario(roadload.load_scenario(VAN))
    context = {**report_context(result), "build_time": BUILT}
    (path,) = pdf_exporter.write_pdf(result, tmp_path_factory.mktemp("van"), context)
    pages = [p.extract_text() for p in pypdf.PdfReader(path).pages]
    return result, [_words(p) for p in pages]


def _html(path: Path) -> str:
    """The report's text without its figures drawn (what the template prints)."""
    result = roadload.run_scenario(roadload.load_scenario(path))
    context = {**report_context(result), "build_time": BUILT}
    report, _ = pdf_exporter.document(result, context)
    return _words(re.sub(r"<[^>]+>", " ", pdf_exporter.render_html(report)))


def test_the_van_runs_without_warnings_and_exercises_every_limit(van):
    result, _ = van
    assert result.warnings == []
    assert [c.name for c in result.scenario.cycles] == ["ftp75", "hwfet", "stop_and_go"]
    models = {vid: v.models["recovery"].name for vid, v in result.vehicles.items()}
    assert models == {"van": "battery", "van-stop-start": "battery", "van-no-battery": "capped"}
    s = result.summary
    assert (s["idle_fuel_l"][s["vehicle"] == "van"] > 0).all()
    assert (s["idle_fuel_l"][s["vehicle"] == "van-stop-start"] == 0).all()
    for name in ("recovery_capped_s", "battery_empty_s", "assist_limited_s"):
        assert (s[name][s["vehicle"] == "van"] > 0).all(), name
    assert result.variants is not None  # the variants section compares them


def test_the_pdf_gives_the_charge_sustaining_figure_the_balance_and_the_limits(van):
    result, pages = van
    text = " ".join(pages)
    summary = " ".join(pages[1:4])  # the Summary section's pages
    assert "charge-sustaining consumption is the figure to quote" in summary
    u = "L/100 km"
    for rec in result.summary.to_dict(orient="records"):
        v = result.vehicles[rec["vehicle"]]
        cy = rec["cycle"]
        if has_battery(v):
            assert f"{fmt(rec['cs_hybrid_fuel_l_100km'], u)} {u} on {cy}" in text
            assert f"{fmt(rec['hybrid_fuel_l_100km'], u)} before the battery's correction" in text
            kwh = fmt(abs(rec["battery_delta_mj"]) / 3.6, "kWh")
            assert rec["battery_delta_mj"] < 0  # the van's battery ends lower on every cycle
            assert (
                f"{kwh} kWh ({fmt(abs(rec['battery_delta_mj']), 'MJ')} MJ) below its start on "
                f"{cy}, balanced by {fmt(rec['charge_sustaining_fuel_l'], 'L')} L of fuel"
            ) in text
            assert f"of {cy} ({fmt(rec['battery_empty_s'], 's')} s)" in text
            assert f"of {cy} ({fmt(rec['assist_limited_s'], 's')} s)" in text
        t = result.table(v.id, cy)
        braking = t["dt_s"][t["recoverable_work_j"] > 0].sum()
        pct = rec["recovery_capped_s"] / braking * 100
        assert f"{pct:.0f} % of the braking time on {cy} ({rec['recovery_capped_s']:.0f} s," in text
    assert "The 12 kW recovery limit capped" in text
    assert "The 10 kW assist limit bound for" in text
    assert "Consumption, mild hybrid, charge- sustaining" in summary or (
        "charge-sustaining [L/100 km]" in summary
    )


def test_the_state_of_charge_figure_only_with_a_battery(van):
    result, pages = van
    text = " ".join(pages)
    main = result.scenario.cycles[0].name
    for v in result.vehicles.values():
        caption = f"{v.name} on {main}: {SOC_CAPTION}"
        assert (caption in text) == has_battery(v), v.id
    assert "battery_energy" in figures.figure_functions()
    assert figures.DRAWS["battery_energy"] == ("time_s", "speed_kmh", "battery_energy_j")


def test_the_battery_figure_draws_the_state_of_charge():
    result = roadload.run_scenario(roadload.load_scenario(VAN))
    report, _ = pdf_exporter.document(result, {**report_context(result), "build_time": BUILT})
    (fig,) = report.main.vehicles[0].battery
    svg = figures.draw(fig.job)
    assert "State of charge [%]" in svg
    assert report.main.vehicles[2].battery == ()  # the cap only: no battery
    assert all(has_limits(v) for v in result.vehicles.values())


@pytest.mark.parametrize("path", PAPER, ids=lambda p: p.stem)
def test_the_papers_scenarios_show_none_of_it(path):
    text = _html(path)
    for words in ("charge-sustaining", "Charge-sustaining", "recovery limit", SOC_CAPTION,
                  "Mild hybrid with limits", "assist limit"):  # fmt: skip
        assert words not in text, words


def test_the_variants_compare_the_charge_sustaining_consumption_only_with_a_battery():
    def labels(path):
        result = roadload.run_scenario(roadload.load_scenario(path))
        report, _ = pdf_exporter.document(result, {**report_context(result), "build_time": BUILT})
        (va,) = report.variants
        return result, [col.label for col in va.table.columns], va.table.rows

    result, cols, rows = labels(VAN)
    k = cols.index("Consumption, mild hybrid, charge-sustaining")
    by = result.summary.set_index(["vehicle", "cycle"])["cs_hybrid_fuel_l_100km"]
    names = {v.name: vid for vid, v in result.vehicles.items()}
    for row in rows:
        assert row.cells[k] == fmt(by[(names[row.cells[1]], row.cells[0])], "L/100 km")
    _, cols, _ = labels(ROOT / "scenarios" / "hill_variants.yaml")
    assert not any("charge-sustaining" in c for c in cols)


def test_the_workbook_charts_the_battery_energy_where_a_vehicle_has_a_battery(tmp_path):
    import zipfile

    from roadload.exporters.workbook import write_workbook

    result = roadload.run_scenario(roadload.load_scenario(VAN))
    (path,) = write_workbook(result, tmp_path, {**report_context(result), "build_time": BUILT})
    with zipfile.ZipFile(path) as z:
        charts = [z.read(n).decode() for n in z.namelist() if n.startswith("xl/charts/chart")]
    battery = [x for x in charts if "Battery energy (state of charge)" in x]
    batteries = sum(has_battery(v) for v in result.vehicles.values())
    assert len(battery) == batteries * len(result.scenario.cycles) == 6
