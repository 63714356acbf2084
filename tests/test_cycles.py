"""The cycle library against published figures, and user cycle files."""

from __future__ import annotations

import numpy as np
import openpyxl
import pytest

from roadload import cycles as cyc
from roadload.cycles import files as cycle_files
from roadload.errors import CycleError

# Published figures (../shared/reference/cycles/SOURCES.md and the regulations
# it cites): duration [s], distance [km], maximum speed [km/h], and the digits
# to which the distance is published. The distance test compares to those
# digits: the published figure is itself rounded (or, for NEDC, the regulation's
# 11.007 km against 11.013 km from its own table of operations; see below).
PUBLISHED = {
    "wltc_class3b": (1800, 23.266, 131.3),
    "nedc": (1180, 11.01, 120.0),
    "udds": (1369, 11.99, 91.2),
    "us06": (600, 12.89, 129.2),
    "hwfet": (765, 16.51, 96.4),
    "artemis_urban": (993, 4.87, 57.7),
    "artemis_rural": (1081, 17.27, 111.5),
    "artemis_motorway_130": (1067, 28.74, 131.8),
    "artemis_motorway_150": (1067, 29.55, 150.4),
    "ftp75": (1874, 17.77, 91.2),
}


def distance_km(c: cyc.Cycle) -> float:
    """Trapezoid distance computed here, independently of the engine."""
    v = c.speed_kmh / 3.6
    return float(np.sum((v[1:] + v[:-1]) / 2 * np.diff(c.time_s))) / 1000


def test_every_builtin_has_published_figures():
    assert sorted(PUBLISHED) == cyc.builtin_names()


@pytest.mark.parametrize("name", sorted(PUBLISHED))
def test_published_duration_distance_and_max_speed(name):
    duration, dist, vmax = PUBLISHED[name]
    c = cyc.load_builtin(name)
    assert c.duration_s == duration
    digits = len(str(dist).split(".")[1])
    # half a unit of the last published digit: the published figure is rounded
    assert distance_km(c) == pytest.approx(dist, abs=0.5 * 10**-digits)
    # US cycles are defined to 0.1 mph; their km/h maxima are published to 0.1 km/h
    assert c.speed_kmh.max() == pytest.approx(vmax, abs=0.05)


def test_ftp75_is_11_04_miles():
    c = cyc.load_builtin("ftp75")
    assert distance_km(c) / 1.609344 == pytest.approx(11.04, abs=0.005)


def test_wltc_phase_distances_and_average_speed():
    c = cyc.load_builtin("wltc_class3b")
    assert [p.name for p in c.phases] == ["low", "medium", "high", "extra_high"]
    idx = c.phase_index()
    v = c.speed_kmh / 3.6
    dd = np.r_[0, (v[1:] + v[:-1]) / 2 * np.diff(c.time_s)]
    per_phase = [dd[idx == k].sum() / 1000 for k in range(4)]
    # SOURCES.md: 3.095 / 4.756 / 7.162 / 8.254 km, to the metre
    assert per_phase == pytest.approx([3.095, 4.756, 7.162, 8.254], abs=0.0005)
    # published average speed 46.5 km/h, to 0.1 km/h
    assert distance_km(c) / (c.duration_s / 3600) == pytest.approx(46.5, abs=0.05)


def test_artemis_urban_average_speed():
    c = cyc.load_builtin("artemis_urban")
    assert distance_km(c) / (c.duration_s / 3600) == pytest.approx(17.7, abs=0.05)


@pytest.mark.parametrize(
    ("name", "phases"),
    [
        ("wltc_class3b", [(0, 589), (589, 1022), (1022, 1477), (1477, 1800)]),
        ("nedc", [(0, 780), (780, 1180)]),
        ("udds", [(0, 505), (505, 1369)]),
        ("ftp75", [(0, 505), (505, 1369), (1369, 1874)]),
        ("us06", [(0, 600)]),
        ("artemis_urban", [(0, 993)]),
    ],
)
def test_phases(name, phases):
    c = cyc.load_builtin(name)
    assert [(p.start_s, p.end_s) for p in c.phases] == phases
    # a sample at a phase end belongs to the phase that ends there
    idx = c.phase_index()
    for k, (_, end) in enumerate(phases):
        assert idx[np.searchsorted(c.time_s, end)] == k


def test_nedc_is_resampled_from_the_regulations_breakpoints():
    c = cyc.load_builtin("nedc")
    assert c.samples == 1181
    assert np.all(np.diff(c.time_s) == 1.0)
    # ECE-15: 15 km/h reached at 15 s after 4 s of linear acceleration from 11 s
    assert c.speed_kmh[11] == 0 and c.speed_kmh[13] == pytest.approx(7.5) and c.speed_kmh[15] == 15
    # 4 x ECE (about 1.015 km each) + EUDC (6.955 km) = 11.013 km from the table of operations
    assert distance_km(c) == pytest.approx(11.013, abs=0.0005)


def test_ftp75_is_udds_then_its_first_505_s():
    udds, ftp = cyc.load_builtin("udds"), cyc.load_builtin("ftp75")
    assert ftp.samples == udds.samples + 505
    assert np.array_equal(ftp.speed_kmh[: udds.samples], udds.speed_kmh)
    assert np.array_equal(ftp.speed_kmh[udds.samples - 1 :], udds.speed_kmh[:506])


@pytest.mark.parametrize(
    ("alias", "name"),
    [
        ("wltc", "wltc_class3b"),
        ("wltp", "wltc_class3b"),
        ("WLTC3", "wltc_class3b"),
        ("ftp72", "udds"),
        ("la4", "udds"),
        ("cadc_urban", "artemis_urban"),
    ],
)
def test_aliases(alias, name):
    assert cyc.canonical_name(alias) == name
    assert cyc.load_builtin(alias).name == name


def test_us_cycles_are_converted_from_mph():
    c = cyc.load_builtin("us06")
    assert c.speed_unit == "mph"
    assert c.speed_kmh.max() == pytest.approx(80.3 * 1.609344, rel=1e-12)


def test_builtin_arrays_are_read_only():
    c = cyc.load_builtin("udds")
    with pytest.raises(ValueError):
        c.speed_kmh[0] = 1.0


# -- user cycle files -----------------------------------------------------


def test_user_csv_with_nonuniform_steps_and_grade(write):
    path = write("route.csv", "time_s,speed_m_s,grade_pct\n0,0,0\n1,2,1\n3,4,2.5\n6.5,0,-1\n")
    c = cyc.read_cycle_file(path)
    assert c.name == "route"
    assert list(c.time_s) == [0, 1, 3, 6.5]
    assert list(c.speed_kmh) == pytest.approx([0, 7.2, 14.4, 0])
    assert list(c.grade) == pytest.approx([0, 0.01, 0.025, -0.01])
    assert [(p.name, p.start_s, p.end_s) for p in c.phases] == [("cycle", 0, 6.5)]


def test_user_xlsx(tmp_path):
    path = tmp_path / "trace.xlsx"
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.append(["time_s", "speed_mph", "grade"])
    for row in ([0, 0, 0], [1, 10, 0.02], [2, 20, 0.02]):
        ws.append(row)
    wb.save(path)
    c = cyc.read_cycle_file(path)
    assert list(c.speed_kmh) == pytest.approx([0, 16.09344, 32.18688])
    assert list(c.grade) == [0, 0.02, 0.02]
    # a boolean cell is not a speed of 1
    ws.append([3, True, 0])
    wb.save(path)
    with pytest.raises(CycleError, match="row 5: column 'speed_mph': True is not a finite number"):
        cyc.read_cycle_file(path)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("time_s,speed_kmh\n0,0\n1,x\n", "row 3: column 'speed_kmh': 'x' is not a finite number"),
        ("time_s,speed_kmh\n0,0\n1,\n", "row 3: missing value in column 'speed_kmh'"),
        (
            "time_s,speed_kmh\n0,0\n2,5\n2,6\n",
            "row 4: time must increase strictly: 2 s follows 2 s",
        ),
        ("time_s,speed_kmh\n0,0\n1,-3\n", "row 3: speed must not be negative, got -3"),
        (
            "time_s,speed_kph\n0,0\n1,3\n",
            "row 1: unknown speed unit in column 'speed_kph'; the speed column must be one of "
            "speed_kmh, speed_m_s, speed_mph",
        ),
        ("time_s,speed_kmh\n0,0\n", "a cycle needs at least 2 rows of data, found 1"),
        (
            "speed_kmh,grade\n0,0\n1,0\n",
            "row 1: no 'time_s' column in the header (it has speed_kmh, grade)",
        ),
    ],
)
def test_bad_cycle_files_name_file_row_and_problem(write, text, message):
    path = write("bad.csv", text)
    with pytest.raises(CycleError) as err:
        cyc.read_cycle_file(path)
    assert str(err.value) == f"{path}: {message}"


def test_breakpoints_define_a_modal_cycle():
    c = cyc.cycle_from_breakpoints("modal", [0, 10, 20, 25], [0, 36, 36, 0])
    assert c.samples == 26
    assert c.speed_kmh[5] == 18.0
    # trapezoid of a trapezoid: exact
    assert distance_km(c) == pytest.approx((5 + 10 + 2.5) * 10 / 1000, rel=1e-12)


def test_phases_must_cover_the_cycle():
    with pytest.raises(CycleError, match="phases must cover the cycle from 0 s to 10 s"):
        cyc.make_cycle("x", [0, 10], [0, 0], phases=[cyc.Phase("a", 0, 5)])


def test_a_cycle_file_is_read_once_while_it_is_unchanged(tmp_path, monkeypatch):
    cyc.clear_cycle_cache()
    path = tmp_path / "route.csv"
    path.write_text("time_s,speed_kmh\n0,0\n10,36\n20,0\n")
    reads = []
    real = cycle_files._read_cycle_file
    monkeypatch.setattr(
        cycle_files, "_read_cycle_file", lambda *a, **k: reads.append(1) or real(*a, **k)
    )
    first = cyc.read_cycle_file(path)
    assert cyc.read_cycle_file(path) is first  # immutable, so shared
    assert len(reads) == 1
    assert cyc.read_cycle_file(path, name="other").name == "other"  # other arguments: read
    assert len(reads) == 2
    path.write_text("time_s,speed_kmh\n0,0\n10,72\n20,0\n")  # same size, same second
    assert cyc.read_cycle_file(path).speed_kmh.max() == 72
    path.write_text("time_s,speed_kmh\n0,0\n")
    for _ in range(2):  # errors are never cached
        with pytest.raises(CycleError):
            cyc.read_cycle_file(path)
    assert len(reads) == 5


@pytest.mark.parametrize(
    ("time_s", "speed_kmh", "message"),
    [
        (["a", "b"], [0, 1], "time values must be numbers"),
        ([0, 1], ["x", 1], "speed values must be numbers"),
        (
            [0, 1e-300, 2e-300],
            [0, 10, 0],
            "row 2: time step 1e-300 s (from 0 s) is shorter than 0.001 s, the shortest a "
            "cycle may have",
        ),
    ],
)
def test_traces_that_are_not_numbers_or_too_finely_timed(time_s, speed_kmh, message):
    # steps of 1e-300 s once overflowed the acceleration into an internal error
    with pytest.raises(CycleError) as err:
        cyc.make_cycle("x", time_s, speed_kmh)
    assert str(err.value) == message


def test_breakpoints_of_unequal_lengths_and_a_last_step_too_short():
    with pytest.raises(CycleError) as err:
        cyc.cycle_from_breakpoints("x", [0, 10, 20], [0, 10])
    assert str(err.value) == "breakpoint times and speeds must be two lists of one length"
    # 10.0005 s in steps of 1 s: the grid ends at the last breakpoint, no 0.5 ms step
    c = cyc.cycle_from_breakpoints("x", [0, 10.0005], [0, 10])
    assert c.time_s[-2:].tolist() == [9.0, 10.0005]
