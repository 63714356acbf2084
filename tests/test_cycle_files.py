"""User cycle files: every column used or refused, elevations, delimiters, workbooks, limits."""

from __future__ import annotations

import numpy as np
import openpyxl
import pytest

import roadload
from conftest import scenario_yaml
from roadload import cycles as cyc
from roadload.cycles import files as cycle_files
from roadload.cycles import tables as cycle_tables
from roadload.engine import interval_table
from roadload.errors import CycleError, ScenarioError

KNOWN = (
    "known columns are time_s, speed_kmh, speed_m_s, speed_mph, grade, grade_pct, elevation_m; "
    "a column you mean to leave out goes in the cycle's ignore_columns"
)


def error_of(path, **kw) -> str:
    with pytest.raises(CycleError) as err:
        cyc.read_cycle_file(path, **kw)
    return str(err.value)


def scenario_error(path) -> str:
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    return str(err.value)


# -- A. no column is ignored in silence --------------------------------------


@pytest.mark.parametrize(
    ("column", "message"),
    [
        ("grade_percent", f"unknown column 'grade_percent': did you mean 'grade_pct'? {KNOWN}"),
        ("grade_%", f"unknown column 'grade_%': did you mean 'grade_pct'? {KNOWN}"),
        ("slope", f"unknown column 'slope': did you mean 'grade'? {KNOWN}"),
        ("gradient", f"unknown column 'gradient': did you mean 'grade'? {KNOWN}"),
        ("altitude", f"unknown column 'altitude': did you mean 'elevation_m'? {KNOWN}"),
        ("elevation_ft", f"unknown column 'elevation_ft': did you mean 'elevation_m'? {KNOWN}"),
        ("rpm", f"unknown column 'rpm': {KNOWN}"),
        (
            "Grade",
            "column 'Grade': did you mean 'grade'? headers are matched exactly "
            "(case and spaces count)",
        ),
        (
            " grade_pct",
            "column ' grade_pct': did you mean 'grade_pct'? headers are matched exactly "
            "(case and spaces count)",
        ),
    ],
)
def test_an_unknown_grade_column_is_refused_not_ignored(write, column, message):
    # before: the column was skipped and the hilly route computed as flat
    path = write("hill.csv", f"time_s,speed_kmh,{column}\n0,0,0\n10,36,5\n")
    assert error_of(path) == f"{path}: row 1: {message}"


def test_a_wrong_case_of_the_speed_column_gets_a_hint(write):
    path = write("c.csv", "time_s,Speed_kmh\n0,0\n1,1\n")
    assert error_of(path) == (
        f"{path}: row 1: column 'Speed_kmh': did you mean 'speed_kmh'? headers are matched "
        "exactly (case and spaces count)"
    )


def test_ignore_columns_leaves_out_named_columns(write):
    path = write("log.csv", "time_s,rpm,speed_kmh,gear\n0,800,0,1\n1,1500,3.6,1\n")
    c = cyc.read_cycle_file(path, ignore_columns=["rpm", "gear"])
    assert list(c.speed_kmh) == [0, 3.6]
    assert c.grade_column is None


def test_ignore_columns_from_a_scenario(write):
    write("log.csv", "time_s,rpm,speed_kmh\n0,800,0\n1,1500,3.6\n")
    path = write("s.yaml", scenario_yaml(cycles="[{file: log.csv, ignore_columns: [rpm]}]"))
    assert roadload.load_scenario(path).cycles[0].samples == 2


def test_ignoring_a_column_the_file_does_not_have_is_an_error(write):
    log = write("log.csv", "time_s,rpm,speed_kmh\n0,800,0\n1,1500,3.6\n")
    path = write("s.yaml", scenario_yaml(cycles="[{file: log.csv, ignore_columns: [rpm, gear]}]"))
    assert scenario_error(path) == (
        f"{path}: cycles[0]: {log}: ignore_columns: the file has no column 'gear'; "
        "it has time_s, rpm, speed_kmh"
    )


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        (
            "{name: m, breakpoints: [[0, 0], [1, 1]], ignore_columns: [rpm]}",
            "'ignore_columns' applies to a cycle file only",
        ),
        ("{file: a.csv, ignore_columns: [rpm, rpm]}", "'ignore_columns' names a column twice"),
        ("{file: a.xlsm, sheet: Trace}", "'sheet' applies to an .xlsx file only"),
        (
            "{file: a.csv, max_samples: 1}",
            "cycles[0].max_samples: input should be greater than or equal to 2 (got 1)",
        ),
        (
            "{file: a.csv, max_samples: 100000000}",
            "cycles[0].max_samples: input should be less than or equal to 20000000 (got 100000000)",
        ),
    ],
)
def test_cycle_entry_keys_are_checked(entry, message):
    with pytest.raises(ScenarioError) as err:
        roadload.parse_scenario(scenario_yaml(cycles=f"[{entry}]"), "s.yaml")
    expected = message if message.startswith("cycles[0]") else f"cycles[0]: {message}"
    assert str(err.value) == f"s.yaml: {expected}"


def test_an_empty_unnamed_column_is_allowed_but_not_one_with_values(write):
    # a trailing delimiter, as spreadsheets write it, is an empty column
    ok = write("ok.csv", "time_s,speed_kmh,\n0,0,\n1,1,\n")
    assert cyc.read_cycle_file(ok).samples == 2
    bad = write("bad.csv", "time_s,speed_kmh,\n0,0,\n1,1,7\n")
    assert error_of(bad) == (
        f"{bad}: row 3: column 3 has no name in the header but holds a value; name it "
        "(and list it in ignore_columns if it is not a cycle column)"
    )


def test_a_value_beyond_the_header_is_refused(write):
    path = write("c.csv", "time_s,speed_kmh\n0,0\n1,1,7\n")
    assert error_of(path) == (
        f"{path}: row 3: a value beyond the header's 2 columns; give it a name in the header "
        "(and list it in ignore_columns if it is not a cycle column)"
    )


def test_two_grade_sources_are_refused(write):
    path = write("c.csv", "time_s,speed_kmh,grade,elevation_m\n0,0,0,0\n1,1,0,0\n")
    assert error_of(path) == (
        f"{path}: row 1: give the grade once: 'grade' (fraction), 'grade_pct' or 'elevation_m', "
        "not grade and elevation_m"
    )


# -- elevation ----------------------------------------------------------------

HILL = "time_s,speed_kmh,elevation_m\n" + "".join(
    f"{t},{v},{h}\n"
    for t, v, h in [
        (0, 0, 312.0),
        (2, 0, 312.0),  # standing: no change
        (10, 30, 313.5),
        (25, 50, 320.25),
        (40, 45, 318.0),
        (55, 20, 311.7),
        (60, 0, 311.6),
        (70, 0, 311.65),  # standing: 5 cm of barometric drift, within the tolerance
        (90, 40, 305.0),
        (100, 10, 306.0),
    ]
)


def test_elevation_gives_a_grade_per_interval(write):
    c = cyc.read_cycle_file(write("hill.csv", HILL))
    assert c.grade_column == "elevation_m"
    v = c.speed_kmh / 3.6
    dd = (v[1:] + v[:-1]) / 2 * np.diff(c.time_s)
    assert c.grade[0] == 0 and c.grade[1] == 0 and c.grade[7] == 0  # standstill
    # (313.5 - 312) m over (0 + 30/3.6) / 2 * 8 s
    assert c.grade[2] == pytest.approx(1.5 / dd[1], rel=1e-15)


def test_grade_work_from_elevation_is_m_g_delta_h(write):
    c = cyc.read_cycle_file(write("hill.csv", HILL))
    v = roadload.parse_scenario(scenario_yaml()).vehicles[0]
    work = interval_table(c, v)["work_grade_j"].sum()
    # the 5 cm dropped at standstill (row 9) is the only difference from m g (h_end - h_0)
    expected = 1200 * 9.81 * ((306.0 - 312.0) - (311.65 - 311.6))
    # 1e-9: sums of a dozen products of doubles
    assert work == pytest.approx(expected, rel=1e-9)


def test_a_closed_loop_from_elevation_does_no_net_grade_work(write):
    rows = [(0, 0, 100), (10, 36, 104), (20, 54, 112.5), (30, 54, 108), (40, 36, 101), (50, 0, 100)]
    path = write(
        "loop.csv",
        "time_s,speed_kmh,elevation_m\n" + "".join(f"{r[0]},{r[1]},{r[2]}\n" for r in rows),
    )
    s = roadload.load_scenario(write("s.yaml", scenario_yaml(cycles="[loop.csv]")))
    c = s.cycles[0]
    assert c.grade_column == "elevation_m" and c.path == path
    df = interval_table(c, s.vehicles[0])
    climb = float(df["work_grade_j"].clip(lower=0).sum())
    assert climb == pytest.approx(1200 * 9.81 * 12.5, rel=1e-12)
    # zero up to rounding of the climb's 147 kJ: 1e-9 of it
    assert abs(float(df["work_grade_j"].sum())) < 1e-9 * climb


def test_elevation_change_at_standstill_is_refused(write):
    path = write("c.csv", "time_s,speed_kmh,elevation_m\n0,0,10\n5,18,11\n10,0,12\n20,0,12.5\n")
    assert error_of(path) == (
        f"{path}: row 5: the elevation changes by 0.5 m (from 12 m to 12.5 m) while the vehicle "
        "stands still: with no distance there is no grade to carry it; more than 0.1 m is refused"
    )


def test_a_steep_elevation_step_is_refused(write):
    path = write("c.csv", "time_s,speed_kmh,elevation_m\n0,36,10\n10,36,30\n20,36,90\n")
    assert error_of(path) == (
        f"{path}: row 4: the elevation step of 60 m over 100 m gives a grade of 0.6 (60 %), "
        "steeper than 0.5 (50 %)"
    )


def test_breakpoints_cannot_carry_elevation(write):
    path = write("b.csv", "time_s,speed_kmh,elevation_m\n0,0,0\n10,36,5\n")
    assert error_of(path, breakpoints=True) == (
        f"{path}: a breakpoint cycle cannot carry a grade column"
    )


# -- delimiters ------------------------------------------------------------------


def test_semicolons_with_decimal_commas_are_read(write):
    # a German Excel export
    path = write("de.csv", "time_s;speed_kmh;grade\n0;0;0\n1,5;10,5;0,01\n3;12;-0,02\n")
    c = cyc.read_cycle_file(path)
    assert list(c.time_s) == [0, 1.5, 3]
    assert list(c.speed_kmh) == [0, 10.5, 12]
    assert list(c.grade) == [0, 0.01, -0.02]


def test_tabs_are_read(write):
    path = write("tab.csv", "time_s\tspeed_kmh\n0\t0\n1\t2.5\n")
    assert list(cyc.read_cycle_file(path).speed_kmh) == [0, 2.5]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "time_s;speed_kmh,grade\n0;0,0\n",
            "row 1: the header holds more than one kind of delimiter (comma and semicolon); "
            "use one of comma, semicolon or tab between the columns",
        ),
        # a decimal comma only where the comma is not the delimiter
        (
            'time_s,speed_kmh\n0,0\n1,"1,5"\n',
            "row 3: column 'speed_kmh': '1,5' is not a finite number",
        ),
        # a thousands separator is not a decimal comma
        (
            "time_s;speed_kmh\n0;0\n1;1.000,5\n",
            "row 3: column 'speed_kmh': '1.000,5' is not a finite number",
        ),
    ],
)
def test_delimiter_problems(write, text, message):
    path = write("c.csv", text)
    assert error_of(path) == f"{path}: {message}"


def test_a_huge_csv_cell_is_a_cycle_error(write):
    # the csv module's field limit (131,072 characters) used to end in an internal error
    path = write("c.csv", "time_s,speed_kmh\n0,0\n1," + "9" * 200_000 + "\n")
    assert error_of(path) == (
        f"{path}: line 3: not readable as CSV (field larger than field limit (131072))"
    )


# -- workbooks --------------------------------------------------------------------


def workbook(path, sheets=("Trace",), rows=((0, 0), (1, 3.6), (2, 7.2))):
    wb = openpyxl.Workbook()
    for k, title in enumerate(sheets):
        ws = wb.active if k == 0 else wb.create_sheet()
        ws.title = title
        ws.append(["time_s", "speed_kmh"])
        for row in rows:
            ws.append(list(row))
    wb.save(path)
    return path


def test_one_sheet_is_read_without_naming_it(tmp_path):
    assert cyc.read_cycle_file(workbook(tmp_path / "w.xlsx")).samples == 3


def test_several_sheets_need_a_sheet(tmp_path):
    path = workbook(tmp_path / "w.xlsx", sheets=("Trace", "Notes", "Raw"))
    assert error_of(path) == (
        f"{path}: sheet: the workbook has 3 sheets: 'Trace', 'Notes', 'Raw'; "
        "name the one to read with sheet:"
    )
    assert cyc.read_cycle_file(path, sheet="Raw").samples == 3
    assert error_of(path, sheet="Data") == (
        f"{path}: sheet: no sheet 'Data'; the workbook has 3 sheets: 'Trace', 'Notes', 'Raw'"
    )


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("m.xlsm", "a macro-enabled workbook (.xlsm) is not read; save the sheet as .xlsx or .csv"),
        ("old.xls", "the old Excel format .xls is not read; save the sheet as .xlsx or .csv"),
        (
            "t.ods",
            "an OpenDocument spreadsheet (.ods) is not read; save the sheet as .xlsx or .csv",
        ),
        (
            "renamed.xlsx",
            "not an .xlsx workbook (it is not a zip archive; if it is a CSV file, name it .csv)",
        ),
    ],
)
def test_workbooks_that_are_not_read(write, name, message):
    path = write(name, "time_s,speed_kmh\n0,0\n1,1\n")
    assert error_of(path) == f"{path}: {message}"


@pytest.mark.parametrize("name", ["t.ods", "t.xlsb", "t.xltm", "t.xls"])
def test_a_spreadsheet_named_in_a_scenario_is_refused_by_the_reader(write, name):
    """A cycle named as a string goes to the file reader, which says what the file is."""
    from roadload.inputs import spreadsheet_not_read

    f = write(name, "")
    path = write("s.yaml", scenario_yaml(cycles=f"[{name}]"))
    why = spreadsheet_not_read(f, "save the sheet as .xlsx or .csv")
    assert why.endswith("is not read; save the sheet as .xlsx or .csv")
    assert scenario_error(path) == f"{path}: cycles[0]: {f}: {why}"


def test_a_macro_workbook_named_in_a_scenario_is_refused_by_the_reader(write):
    m = write("m.xlsm", "")
    path = write("s.yaml", scenario_yaml(cycles="[m.xlsm]"))
    assert scenario_error(path) == (
        f"{path}: cycles[0]: {m}: a macro-enabled workbook (.xlsm) is not read; "
        "save the sheet as .xlsx or .csv"
    )


def test_a_workbook_part_that_unpacks_too_large_is_refused(tmp_path, monkeypatch):
    path = workbook(tmp_path / "w.xlsx")
    monkeypatch.setattr(cycle_tables, "MAX_XLSX_PART_BYTES", 100)
    assert error_of(path).startswith(f"{path}: the workbook part '")
    assert "bytes, more than the 100 allowed for a part other than a sheet" in error_of(path)


# -- the same file name in two folders -----------------------------------------


def test_the_same_file_name_in_two_folders_is_two_cycles(write):
    write("a/route.csv", "time_s,speed_kmh\n0,0\n10,36\n")
    write("b/route.csv", "time_s,speed_kmh\n0,0\n10,72\n")
    write("c/other.csv", "time_s,speed_kmh\n0,0\n10,72\n")
    path = write("s.yaml", scenario_yaml(cycles="[a/route.csv, b/route.csv, c/other.csv]"))
    s = roadload.load_scenario(path)
    assert [c.name for c in s.cycles] == ["a/route", "b/route", "other"]
    assert [c.speed_kmh[-1] for c in s.cycles] == [36, 72, 72]


def test_a_deeper_path_tells_apart_when_the_folder_names_match(write):
    write("x/a/route.csv", "time_s,speed_kmh\n0,0\n10,36\n")
    write("y/a/route.csv", "time_s,speed_kmh\n0,0\n10,72\n")
    write("udds.csv", "time_s,speed_kmh\n0,0\n10,72\n")
    write("t/udds.csv", "time_s,speed_kmh\n0,0\n10,72\n")
    path = write("s.yaml", scenario_yaml(cycles="[x/a/route.csv, y/a/route.csv, udds, t/udds.csv]"))
    names = [c.name for c in roadload.load_scenario(path).cycles]
    assert names == ["x/a/route", "y/a/route", "udds", "t/udds"]
    path = write("s.yaml", scenario_yaml(cycles="[udds.csv, udds]"))
    assert [c.name for c in roadload.load_scenario(path).cycles] == ["udds.csv", "udds"]


def test_the_same_file_listed_twice_is_still_an_error(write):
    write("a/route.csv", "time_s,speed_kmh\n0,0\n10,36\n")
    path = write("s.yaml", scenario_yaml(cycles="[a/route.csv, {file: a/../a/route.csv}]"))
    assert scenario_error(path) == f"{path}: cycles[1]: cycle 'route' is listed twice"


def test_two_different_cycles_given_the_same_name_are_an_error(write):
    write("a.csv", "time_s,speed_kmh\n0,0\n10,36\n")
    write("b.csv", "time_s,speed_kmh\n0,0\n10,36\n")
    path = write("s.yaml", scenario_yaml(cycles="[{file: a.csv, name: r}, {file: b.csv, name: r}]"))
    assert scenario_error(path) == (
        f"{path}: cycles[1]: cycle 'r' has the name of cycles[0], a different cycle; "
        "give them different names with name:"
    )


# -- B. limits -------------------------------------------------------------------


def test_a_trace_longer_than_max_samples_is_refused(write):
    path = write("c.csv", "time_s,speed_kmh\n" + "".join(f"{t},0\n" for t in range(10)))
    assert error_of(path, max_samples=5) == (
        f"{path}: row 7: more than 5 samples, the most a cycle may have; a scenario may raise "
        "the limit with max_samples: on the cycle (up to 20,000,000)"
    )
    assert cyc.read_cycle_file(path, max_samples=10).samples == 10


def test_max_samples_from_a_scenario(write):
    write("c.csv", "time_s,speed_kmh\n" + "".join(f"{t},0\n" for t in range(10)))
    path = write("s.yaml", scenario_yaml(cycles="[{file: c.csv, max_samples: 4}]"))
    assert scenario_error(path).endswith(
        "c.csv: row 6: more than 4 samples, the most a cycle "
        "may have; a scenario may raise the limit with max_samples: on the cycle (up to 20,000,000)"
    )


def test_the_default_sample_limit_is_two_million():
    assert cyc.DEFAULT_MAX_SAMPLES == 2_000_000
    assert cyc.max_file_bytes(".csv") == 200_000_000
    assert cyc.max_file_bytes(".xlsx") == 50_000_000


def test_a_workbook_is_read_only_up_to_the_sample_limit(tmp_path):
    path = workbook(tmp_path / "w.xlsx", rows=[(t, 0) for t in range(50)])
    assert error_of(path, max_samples=20) == (
        f"{path}: row 22: more than 20 samples, the most a cycle may have; a scenario may raise "
        "the limit with max_samples: on the cycle (up to 20,000,000)"
    )


def test_a_file_larger_than_its_limit_is_refused_before_reading(write, monkeypatch):
    # at max_samples 2 a .csv may have 200 bytes (without the 1 MB floor)
    monkeypatch.setattr(cycle_files, "MIN_FILE_LIMIT_BYTES", 0)
    path = write("c.csv", "time_s,speed_kmh\n0,0\n" + "#" * 300)
    assert error_of(path, max_samples=2) == (
        f"{path}: the file has 321 bytes, more than the 200 a .csv cycle of at most 2 samples "
        "may have; a scenario may raise the limit with max_samples:"
    )


def test_breakpoints_resampled_past_the_limit_are_refused_before_allocating():
    # 1e7 s at 1 ms would be 10^10 samples (80 GB per array)
    with pytest.raises(CycleError) as err:
        cyc.cycle_from_breakpoints("x", [0, 1e7], [0, 10], step_s=0.001)
    assert str(err.value) == (
        "step_s: 1e+07 s in steps of 0.001 s is 10,000,000,001 samples, more than 2,000,000; "
        "use a larger step, or raise the limit with max_samples: on the cycle (up to 20,000,000)"
    )


def test_max_samples_raises_the_breakpoint_limit():
    c = cyc.cycle_from_breakpoints("x", [0, 3000], [0, 10], step_s=0.001, max_samples=3_000_001)
    assert c.samples == 3_000_001


def test_inline_breakpoints_with_max_samples(write):
    text = scenario_yaml(
        cycles="[{name: fine, breakpoints: [[0, 0], [10, 36]], step_s: 0.001, max_samples: 10000}]"
    )
    assert str(pytest.raises(ScenarioError, roadload.parse_scenario, text, "s.yaml").value) == (
        "s.yaml: cycles[0]: step_s: 10 s in steps of 0.001 s is 10,001 samples, more than "
        "10,000; use a larger step, or raise the limit with max_samples: on the cycle "
        "(up to 20,000,000)"
    )


@pytest.mark.parametrize(
    ("time_s", "speed", "step_s", "message"),
    [
        (
            [0, 10],
            [0, 1e200],
            1,
            "breakpoint 2: speed 1e+200 km/h is above 500 km/h, the fastest "
            "a cycle may give: is the unit in the speed column's name right?",
        ),
        (
            [0, 1e300],
            [0, 10],
            1,
            "breakpoint 2: time 1e+300 s is beyond 1e+07 s (about 115 days), "
            "the longest a cycle may span",
        ),
        (
            [-2e7, 0],
            [0, 10],
            1,
            "breakpoint 1: time -2e+07 s is beyond 1e+07 s (about 115 days), "
            "the longest a cycle may span",
        ),
        ([0, 10], [0, 10], 1e-6, "step_s: must be at least 0.001 s, got 1e-06"),
    ],
)
def test_breakpoint_ranges(time_s, speed, step_s, message):
    with pytest.raises(CycleError) as err:
        cyc.cycle_from_breakpoints("x", time_s, speed, step_s=step_s)
    assert str(err.value) == message


def test_a_speed_over_the_limit_after_conversion_is_refused(write):
    # 320 mph is 515 km/h
    path = write("c.csv", "time_s,speed_mph\n0,0\n1,320\n")
    assert error_of(path) == (
        f"{path}: row 3: speed 514.99 km/h is above 500 km/h, the fastest a cycle may give: "
        "is the unit in the speed column's name right?"
    )


def test_inline_breakpoints_out_of_range_in_a_scenario():
    text = scenario_yaml(cycles="[{name: m, breakpoints: [[0, 0], [10, 1.0e200]]}]")
    assert str(pytest.raises(ScenarioError, roadload.parse_scenario, text, "s.yaml").value) == (
        "s.yaml: cycles[0]: breakpoint 2: speed 1e+200 km/h is above 500 km/h, the fastest a "
        "cycle may give: is the unit in the speed column's name right?"
    )


# -- the fast CSV reader: the same numbers and the same messages -----------------

TRICKY = [
    "time_s,speed_kmh,grade\n0,0,0\n1,3.5,0.01\n2.5,1e1,-0.02\n",
    "time_s,speed_kmh\r\n0,0\r\n1, 2.5 \r\n",
    "\ufefftime_s,speed_kmh\n0,0\n1,2\n",
    'time_s,speed_kmh\n0,0\n1,"2.5"\n',
    "time_s,speed_kmh\n0,0\n\n1,2\n",
    "time_s,speed_kmh\n0,0\n   \n1,2\n",
    "time_s,speed_kmh\n0,0\n,\n1,2\n",
    "time_s,speed_kmh\n0,0\n1,2",
    "time_s,speed_kmh\n0,0\n1,1_0\n",
    "time_s,speed_kmh\n0,0\n1,inf\n",
    "time_s,speed_kmh\n0,0\n1,1e400\n",
    "time_s,speed_kmh\n0,0\n1,\n",
    "time_s,speed_kmh\n0,0\n1\n",
    "time_s,speed_kmh\n0,0\n1,2,\n",
    "time_s,speed_kmh\n0,0\n1,2,3\n",
    "time_s,speed_kmh,\n0,0,\n1,2,\n",
    "time_s,speed_kmh,rpm\n0,0,800\n1,2,idle\n",
    "time_s,speed_kmh,rpm\n0,0,800\n1,2,nan\n",
    'time_s,speed_kmh,rpm\n0,0,"8\n00"\n1,2,3\n',
    "time_s,speed_kmh\n0,0\n2,5\n2,6\n",
    "time_s,speed_kmh\n0,0\n1,-3\n",
    "time_s;speed_kmh;grade\n0;0;0\n1,5;10,5;0,01\n",
    "time_s;speed_kmh\n0;0\n1;2.5\n",
    "time_s\tspeed_kmh\n0\t0\n1\t2\n",
    "time_s,speed_kmh\n0,0\n1,\x002\n",
    "time_s,speed_kmh,elevation_m\n0,0,1\n10,36,2\n20,0,2.05\n",
    "time_s,speed_kmh\n" + "".join(f"{t},{t % 7}\n" for t in range(30)),
]


def outcome(path, **kw):
    try:
        c = cyc.read_cycle_file(
            path, ignore_columns=["rpm"] if "rpm" in path.read_text() else (), **kw
        )
    except CycleError as exc:
        return str(exc)
    return [c.time_s.tolist(), c.speed_kmh.tolist(), c.grade.tolist(), c.grade_column]


@pytest.mark.parametrize("text", TRICKY)
def test_the_fast_csv_reader_reads_what_the_cell_by_cell_reader_reads(write, monkeypatch, text):
    path = write("c.csv", text)
    fast = outcome(path, max_samples=20)
    monkeypatch.setattr(cycle_tables, "FAST_CSV", False)
    assert fast == outcome(path, max_samples=20)


def test_a_plain_csv_takes_the_fast_path(write, monkeypatch):
    def slow(*args, **kw):
        raise AssertionError("read cell by cell")

    monkeypatch.setattr(cycle_tables, "_parse_rows", slow)
    path = write("c.csv", "time_s,speed_kmh,grade\n0,0,0\n1,3.6,0.01\n")
    assert cyc.read_cycle_file(path).speed_kmh.tolist() == [0, 3.6]


def test_a_long_header_is_listed_short(write):
    names = [f"c{k}" for k in range(12)]
    path = write("wide.csv", ",".join(["time_s", "speed_kmh", *names]) + "\n0,0" + ",0" * 12 + "\n")
    assert error_of(path, ignore_columns=["gear"]) == (
        f"{path}: ignore_columns: the file has no column 'gear'; it has time_s, speed_kmh, "
        "c0, c1, c2, c3, c4, c5, ... (14 in all)"
    )
