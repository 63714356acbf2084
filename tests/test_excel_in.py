"""Excel in, at the command line: the shipped input workbook, --new-workbook, folders."""

from __future__ import annotations

import pandas as pd

import roadload
from conftest import SCENARIOS, run
from roadload.cli import expand_paths
from roadload.workbooks.template import write_input_workbook

EXAMPLE = SCENARIOS / "workbook_example.xlsx"
REGENERATE = (
    'python -c "from roadload.workbooks.template import write_input_workbook; '
    "write_input_workbook('scenarios/workbook_example.xlsx', example=True)\""
)


def test_the_shipped_input_workbook_is_the_template_s_example(tmp_path):
    fresh = write_input_workbook(tmp_path / "fresh.xlsx", example=True)
    shipped, new = roadload.read_scenario(EXAMPLE), roadload.read_scenario(fresh)
    assert shipped.id == new.id == "paper-example"
    # the same scenario: the same numbers, exactly
    a, b = roadload.run_scenario(shipped), roadload.run_scenario(new)
    assert a.summary.equals(b.summary), f"regenerate it: {REGENERATE}"
    assert [v.id for v in shipped.vehicles] == ["ref-1200", "ref-1400"]


def test_the_example_is_the_paper_s_car_to_the_digit():
    """Its ref-1200 on WLTC gives what the YAML scenario of Table 1 gives."""
    workbook = roadload.run_scenario(roadload.read_scenario(EXAMPLE)).summary
    yaml = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "paper_table1.yaml")).summary
    pick = ["fuel_l_100km", "hybrid_fuel_l_100km", "traction_work_mj"]
    a = workbook.set_index(["vehicle", "cycle"]).loc[("ref-1200", "wltc_class3b"), pick]
    b = yaml.set_index(["vehicle", "cycle"]).loc[("ref-1200", "wltc_class3b"), pick]
    pd.testing.assert_series_equal(a, b, check_exact=True, check_names=False)


def test_new_workbook_writes_one_and_never_replaces_a_file(tmp_path):
    target = tmp_path / "cars.xlsx"
    first = run("--new-workbook", target)
    assert first.exit_code == 0
    assert first.stderr == (
        f"wrote {target}: fill in its Vehicles and Cycles sheets (yellow cells), then run "
        f"'report {target}'\n"
    )
    before = target.read_bytes()
    again = run("--new-workbook", target)
    assert again.exit_code == 1
    assert again.stderr == (
        f"error: {target}: already exists; roadload does not overwrite it: choose another "
        "name or remove the file\n"
    )
    assert target.read_bytes() == before


def test_an_empty_input_workbook_says_what_to_fill_in(tmp_path):
    target = tmp_path / "cars.xlsx"
    run("--new-workbook", target)
    result = run(target, "-o", tmp_path / "out")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {target}:\n"
        "  Cycles: no cycle: give at least one, a row from row 6 on\n"
        "  Vehicles: no vehicle: describe at least one, a row from row 6 on\n"
        "1 of 1 scenario(s) failed\n"
    )
    assert not (tmp_path / "out").exists()


def test_a_folder_gives_its_workbooks_but_not_excel_s_lock_files(tmp_path):
    for name in ("a.yaml", "b.xlsx", "~$b.xlsx", "c.csv", "d.yml"):
        (tmp_path / name).write_text("")
    got = [p.name for p in expand_paths((str(tmp_path),))]
    assert got == ["a.yaml", "b.xlsx", "d.yml"]


def test_to_yaml_reads_workbooks_only(tmp_path):
    result = run("--to-yaml", SCENARIOS / "paper_table1.yaml")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {SCENARIOS / 'paper_table1.yaml'}: --to-yaml reads workbooks (.xlsx), not YAML\n"
        "1 of 1 workbook(s) not converted\n"
    )


def test_two_workbooks_of_one_scenario_in_a_batch_write_its_folder_once(tmp_path):
    import shutil

    a, b = tmp_path / "a.xlsx", tmp_path / "b.xlsx"
    shutil.copy(EXAMPLE, a)
    shutil.copy(EXAMPLE, b)
    result = run(a, b, "-o", tmp_path / "out", "-f", "csv", "-q")
    assert result.exit_code == 1
    assert (
        f"error: {b}: scenario: id 'paper-example' writes the same folder as {a} in this run; "
        "not written\n"
    ) in result.stderr
    assert (tmp_path / "out" / "paper-example" / "summary.csv").is_file()


def test_the_input_workbook_resaved_by_libreoffice_reads_back_the_same(tmp_path):
    from lo_recalc import recalculate, require_soffice

    require_soffice()
    resaved = recalculate([EXAMPLE], tmp_path)[EXAMPLE]
    a = roadload.run_scenario(roadload.read_scenario(EXAMPLE))
    b = roadload.run_scenario(roadload.read_scenario(resaved))
    assert a.summary.equals(b.summary)
