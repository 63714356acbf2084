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
from conftest import SCENARIOS, scenario_yaml, sigint_at_its_default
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
    # off a terminal: no progress bar, one line per scenario written
    head, *facts = result.stderr.splitlines()
    assert re.fullmatch(
        rf"paper-table1: 1 vehicle\(s\) x 5 cycle\(s\) = 5 run\(s\) -> "
        rf"{re.escape(str(folder))} \(9 files, \d+\.\d s\)",
        head,
    )
    # then what was read, a line per cycle (the published WLTC: 1800 s, 23.266 km)
    assert [f.split()[0] for f in facts] == list(summary["cycle"])
    assert facts[0].split()[3:7] == ["1800", "s", "23.266", "km"]
    assert run(SCENARIOS / "paper_table1.yaml", "-o", tmp_path, "-f", "csv", "-q").stderr == ""


def test_a_folder_argument_takes_its_yaml_files_and_workbooks(tmp_path):
    result = run(SCENARIOS, "--out", tmp_path, "--format", "csv")
    assert result.exit_code == 0, result.stderr
    files = [*SCENARIOS.glob("*.yaml"), *SCENARIOS.glob("*.xlsx")]
    assert any(p.suffix == ".xlsx" for p in files)  # the shipped input workbook
    expected = {roadload.read_scenario(p).id for p in files}
    assert {p.name for p in tmp_path.iterdir()} == expected


def test_a_bad_scenario_is_reported_and_the_others_still_run(tmp_path, write):
    bad = write("bad.yaml", scenario_yaml().replace("mass_kg: 1200", "mass_kg: -1"))
    good = write("good.yaml", scenario_yaml())
    result = run(bad, good, "--out", tmp_path / "out", "--format", "csv", "-q")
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

    import roadload.exporters.tables as tables_mod

    monkeypatch.setattr(tables_mod, "write_tables", half_then_crash)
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
    result = run(first, second, "--out", tmp_path / "out", "--format", "csv", "-q")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {second}: scenario: id 'test' writes the same folder as {first} in this run; "
        "not written\n1 of 2 scenario(s) failed\n"
    )
    summary = pd.read_csv(tmp_path / "out" / "test" / "summary.csv")
    assert summary["fuel_l_100km"].iloc[0] == pytest.approx(6.2032, abs=5e-5)  # the first


def test_a_progress_bar_on_a_terminal_unless_quiet(tmp_path, monkeypatch):
    import roadload.cli

    monkeypatch.setattr(roadload.cli, "stderr_is_terminal", lambda: True)
    args = [SCENARIOS / "paper_table1.yaml", "--out", tmp_path, "--format", "csv"]
    loud = run(*args)
    assert loud.exit_code == 0
    assert "1/1" in loud.stderr and "scenario" in loud.stderr  # tqdm's bar: done / total
    assert "paper-table1: 1 vehicle(s) x 5 cycle(s) = 5 run(s)" in loud.stderr
    assert run(*args, "--quiet").stderr == ""


# -- exit statuses, --check, --strict, --debug ----------------------------------

SLOW_CYCLE = "[{name: crawl, breakpoints: [[0, 0], [60, 10], [700, 10], [760, 0]]}]"


def test_exit_status_3_when_every_scenario_is_written_but_a_study_failed(tmp_path, write):
    text = scenario_yaml() + (
        "\nstudies:\n  - {id: s, kind: solve, vehicle: ref-1200, field: mass_kg, cycle: wltc,"
        " target: 1.0, bounds: [1000, 1100]}\n"
    )
    result = run(write("s.yaml", text), "--out", tmp_path / "out", "-f", "csv")
    assert result.exit_code == 3
    assert result.stderr.endswith("1 of 1 scenario(s) written with failed studies\n")
    assert (tmp_path / "out" / "test" / "summary.csv").is_file()


def test_ctrl_c_exits_130_without_a_traceback_or_a_partial_file(tmp_path, write, monkeypatch):
    import roadload.batch

    def interrupted(result, out, formats, **progress):
        raise KeyboardInterrupt

    monkeypatch.setattr(roadload.batch, "write_report", interrupted)
    result = run(write("s.yaml", scenario_yaml()), "--out", tmp_path / "out", "-f", "csv")
    assert result.exit_code == 130
    assert result.stderr == "interrupted: 0 of 1 scenario(s) done; no partial file was left\n"
    assert not (tmp_path / "out").exists()


def test_sigint_to_the_process_exits_130(tmp_path):
    import signal

    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "roadload",
            str(SCENARIOS / "paper_table1.yaml"),
            "-o",
            str(tmp_path / "out"),
        ],
        stderr=subprocess.PIPE,
        env=env,
        preexec_fn=sigint_at_its_default,
    )
    # wait until it has started writing (its staging folder exists), then interrupt it
    import time

    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not list(tmp_path.glob("out/*/.roadload-stage-*")):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1].decode()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted:" in err
    assert not (tmp_path / "out").exists()  # nothing of the interrupted run stays


def test_check_prints_the_cycle_facts_and_writes_nothing(tmp_path):
    result = run("--check", SCENARIOS / "paper_table1.yaml", "--out", tmp_path / "out")
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == (
        f"paper-table1 ({SCENARIOS / 'paper_table1.yaml'}): 1 vehicle(s) x 5 cycle(s), "
        "0 valid studies, 0 warning(s)"
    )
    # WLTC class 3b: 1800 s, 23.266 km, 131.3 km/h (the published figures)
    assert lines[1].split() == [
        "wltc_class3b", "1801", "samples", "1800", "s", "23.266", "km", "top", "131.3", "km/h",
        "accel", "+1.67/-1.50", "m/s2", "grade", "0.0", "to", "0.0", "%",
    ]  # fmt: skip
    assert len(lines) == 6
    assert not (tmp_path / "out").exists()


def test_check_reports_a_bad_scenario_with_status_1(tmp_path, write):
    bad = write("bad.yaml", scenario_yaml().replace("mass_kg: 1200", "mass_kg: -1"))
    result = run("--check", bad, "--out", tmp_path / "out")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {bad}: vehicles[0].mass_kg: input should be greater than or equal to 1 (got -1)\n"
        "1 of 1 scenario(s) invalid\n"
    )


def test_warnings_are_printed_and_strict_makes_them_errors(tmp_path, write):
    path = write("slow.yaml", scenario_yaml(cycles=SLOW_CYCLE))
    warning = (
        f"{path}: cycles[0] (crawl): top speed 10.0 km/h over 13 min: is the speed in m/s "
        "under a km/h header?"
    )
    result = run(path, "--out", tmp_path / "out", "-f", "csv", "-q")
    assert result.exit_code == 0
    assert result.stderr == f"warning: {warning}\n"
    assert (tmp_path / "out" / "test" / "summary.csv").is_file()
    strict = run(path, "--out", tmp_path / "strict", "-f", "csv", "--strict")
    assert strict.exit_code == 1
    assert strict.stderr == (
        f"error: {warning}\nerror: {path}: 1 warning(s) and --strict; not written\n"
        "1 of 1 scenario(s) failed\n"
    )
    assert not (tmp_path / "strict").exists()
    check = run("--check", path, "--strict")
    assert check.exit_code == 1


def test_an_internal_error_asks_for_a_report_and_debug_shows_the_traceback(
    tmp_path, write, monkeypatch
):
    import roadload.batch

    def bug(scenario, on_stage=None):
        raise ZeroDivisionError("boom")

    monkeypatch.setattr(roadload.batch, "run_scenario", bug)
    path = write("s.yaml", scenario_yaml())
    result = run(path, "--out", tmp_path / "out", "-f", "csv")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {path}: internal error ZeroDivisionError: boom (a bug in roadload: please "
        "report it with the scenario; --debug prints the traceback)\n"
        "1 of 1 scenario(s) failed\n"
    )
    debug = run(path, "--out", tmp_path / "out", "-f", "csv", "--debug")
    assert "Traceback (most recent call last):" in debug.stderr
    assert 'raise ZeroDivisionError("boom")' in debug.stderr


def test_help_documents_the_exit_statuses_and_the_folder_rule():
    text = " ".join(run("--help").stdout.split())
    for phrase in (
        "0 every scenario written",
        "1 some scenario not written",
        "2 usage error",
        "3 every scenario written, but some study could not run",
        "130 interrupted",
        "roadload replaces only files it wrote",
        "--check",
        "--strict",
        "--debug",
    ):
        assert phrase in text, phrase


def test_a_character_no_font_has_fails_the_pdf_by_name_and_the_others_are_written(tmp_path, write):
    # U+10FFFD, a private-use character of the last plane: no installed font draws it
    # (the message shows it escaped, as repr does a character that does not print)
    odd = write("odd.yaml", scenario_yaml().replace("name: Reference car", "name: Car \U0010fffd"))
    good = write("good.yaml", scenario_yaml().replace("scenario: test", "scenario: good"))
    result = run(odd, good, "--out", tmp_path / "out", "--format", "pdf", "-q", "-j", "1")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {odd}: the PDF was not written: WeasyPrint could not lay the report out as "
        "built: no font on this machine has the character '\\U0010fffd' (U+10FFFD), which "
        "would print as a box: install a font that has it (the Noto fonts cover most "
        "scripts) or leave it out of the scenario's names and texts\n"
        "1 of 2 scenario(s) failed\n"
    )
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["good"]
    assert (tmp_path / "out" / "good" / "good.pdf").is_file()
