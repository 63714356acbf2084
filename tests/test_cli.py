"""The report command, through click's CliRunner (exact messages) and as a process."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import pandas as pd
import pytest
from click.testing import CliRunner

import roadload
from conftest import SCENARIOS, scenario_yaml
from roadload import report as report_mod
from roadload.cli import main


def run(*args, **kw):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False, **kw)


def test_help_lists_every_option():
    result = run("--help")
    assert result.exit_code == 0
    for option in ("--out", "--format", "--quiet", "--list-cycles", "--version", "--help"):
        assert option in result.stdout
    assert "SCENARIO..." in result.stdout


def test_list_cycles():
    result = run("--list-cycles")
    assert result.exit_code == 0
    assert "wltc_class3b" in result.stdout and "(also: wltc, wltc3, wltp)" in result.stdout
    assert len(result.stdout.strip().splitlines()) == len(roadload.cycles.builtin_names())


def test_writes_the_tables_of_a_shipped_scenario(tmp_path):
    result = run(SCENARIOS / "paper_table1.yaml", "--out", tmp_path, "--format", "csv")
    assert result.exit_code == 0, result.stderr
    folder = tmp_path / "paper-table1"
    summary = pd.read_csv(folder / "summary.csv")
    assert list(summary["cycle"]) == ["wltc_class3b", "nedc", "us06", "udds", "artemis_urban"]
    phases = pd.read_csv(folder / "summary_phases.csv")
    assert list(phases.query("cycle == 'nedc'")["phase"]) == ["udc", "eudc"]
    table = pd.read_csv(folder / "ref-1200" / "wltc_class3b.csv")
    assert len(table) == 1801
    doc = json.loads((folder / "summary.json").read_text())
    assert doc["summary"][0]["fuel_l_100km"] == pytest.approx(summary["fuel_l_100km"][0], rel=1e-15)
    assert doc["inputs"][0]["file"] == "paper_table1.yaml"
    assert len(doc["inputs"][0]["sha256"]) == 64
    # missing reference values are null in JSON, empty in CSV
    assert doc["summary"][1]["reference_fuel_l_100km"] is None
    # no progress lines when not on a terminal
    assert result.stderr == ""


def test_a_folder_argument_takes_its_yaml_files(tmp_path):
    result = run(SCENARIOS, "--out", tmp_path, "--format", "csv")
    assert result.exit_code == 0, result.stderr
    expected = {roadload.load_scenario(p).id for p in SCENARIOS.glob("*.yaml")}
    assert {p.name for p in tmp_path.iterdir()} == expected


def test_a_bad_scenario_is_reported_and_the_others_still_run(tmp_path, write):
    bad = write("bad.yaml", scenario_yaml().replace("mass_kg: 1200", "mass_kg: -1"))
    good = write("good.yaml", scenario_yaml())
    result = run(bad, good, "--out", tmp_path / "out", "--format", "csv")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {bad}: vehicles[0].mass_kg: input should be greater than or equal to 1 (got -1)\n"
        "1 of 2 scenario(s) failed\n"
    )
    assert (tmp_path / "out" / "test" / "summary.csv").is_file()


def test_missing_file(tmp_path):
    result = run(tmp_path / "nope.yaml", "--out", tmp_path, "--format", "csv")
    assert result.exit_code == 1
    assert result.stderr.startswith(f"error: {tmp_path / 'nope.yaml'}: file not found\n")


def test_ids_cannot_escape_the_output_root(tmp_path, write):
    text = scenario_yaml().replace("scenario: test", "scenario: ../../escape")
    text = text.replace("id: ref-1200", "id: ../../../car")
    path = write("s.yaml", text)
    out = tmp_path / "out"
    result = run(path, "--out", out, "--format", "csv")
    assert result.exit_code == 0, result.stderr
    written = [p for p in tmp_path.rglob("*") if p.is_file() and p != path]
    assert written and all(out in p.parents for p in written)
    assert (out / "escape" / "car" / "wltc_class3b.csv").is_file()


def test_a_crash_leaves_the_previous_report_untouched(tmp_path, monkeypatch, write):
    path = write("s.yaml", scenario_yaml())
    out = tmp_path / "out"
    assert run(path, "--out", out, "--format", "csv").exit_code == 0
    before = {p: p.read_bytes() for p in (out / "test").rglob("*") if p.is_file()}

    def half_then_crash(result, folder, context):
        (folder / "summary.csv").write_text("half")
        raise OSError("disk full")

    monkeypatch.setattr(report_mod, "write_tables", half_then_crash)
    result = run(path, "--out", out, "--format", "csv")
    assert result.exit_code == 1
    assert "internal error OSError: disk full" in result.stderr
    after = {p: p.read_bytes() for p in (out / "test").rglob("*") if p.is_file()}
    assert after == before
    assert [p.name for p in out.iterdir()] == ["test"]  # no partial folder left behind


def test_unknown_format_is_a_usage_error(tmp_path):
    result = CliRunner().invoke(main, [str(SCENARIOS / "paper_table1.yaml"), "-f", "docx"])
    assert result.exit_code == 2
    assert "Invalid value for '-f' / '--format'" in result.stderr


def test_python_m_roadload_and_version():
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    out = subprocess.run(
        [sys.executable, "-m", "roadload", "--version"], capture_output=True, text=True, env=env
    )
    assert out.returncode == 0
    assert out.stdout.strip() == f"roadload, version {roadload.__version__}"


def test_reports_get_the_usual_file_modes(tmp_path):
    # temporary files are private until renamed; the report must not stay so
    old = os.umask(0o022)
    try:
        result = run(SCENARIOS / "paper_mass_study.yaml", "--out", tmp_path)
    finally:
        os.umask(old)
    assert result.exit_code == 0, result.stderr
    folder = tmp_path / "paper-mass-study"
    assert folder.stat().st_mode & 0o777 == 0o755
    for name in (
        "summary.csv",
        "paper-mass-study.xlsx",
        "paper-mass-study.pdf",
        "studies/mass-sweep.csv",
    ):
        assert (folder / name).stat().st_mode & 0o777 == 0o644, name


def test_two_scenarios_with_one_id_in_one_run(tmp_path, write):
    first = write("a.yaml", scenario_yaml())
    second = write("b.yaml", scenario_yaml().replace("mass_kg: 1200", "mass_kg: 1500"))
    result = run(first, second, "--out", tmp_path / "out", "--format", "csv")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {second}: scenario: id 'test' writes the same folder as {first} in this run; "
        "not written\n1 of 2 scenario(s) failed\n"
    )
    summary = pd.read_csv(tmp_path / "out" / "test" / "summary.csv")
    assert summary["fuel_l_100km"].iloc[0] == pytest.approx(6.2032, abs=5e-5)  # the first


def test_progress_lines_on_a_terminal_unless_quiet(tmp_path, monkeypatch):
    import roadload.cli

    monkeypatch.setattr(roadload.cli, "stderr_is_terminal", lambda: True)
    args = [SCENARIOS / "paper_table1.yaml", "--out", tmp_path, "--format", "csv"]
    loud = run(*args)
    assert loud.exit_code == 0
    assert re.fullmatch(
        rf"paper-table1: 1 vehicle\(s\) x 5 cycle\(s\) = 5 run\(s\) -> "
        rf"{re.escape(str(tmp_path / 'paper-table1'))} \(\d+\.\d s\)\n",
        loud.stderr,
    )
    assert run(*args, "--quiet").stderr == ""
