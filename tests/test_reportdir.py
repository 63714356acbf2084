"""Report folders: roadload owns only the files it wrote, and a kill never leaves a mixture."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap

import pytest

import roadload
from conftest import run, scenario_yaml
from roadload.errors import OutputError, UsageError
from roadload.inputs import sha256_of
from roadload.reportdir import MANIFEST, STAGE_PREFIX, is_own_name, open_folder

# A small scenario: two vehicles on a short modal cycle, so that a run takes milliseconds.
SMALL = """scenario: small
cycles:
  - {name: hop, breakpoints: [[0, 0], [10, 36], [40, 36], [50, 0]]}
vehicles:
  - {id: a, mass_kg: 1200, drag_coefficient: 0.3, frontal_area_m2: 2.0, engine_efficiency: 0.24,
     driveline_efficiency: 0.92, recovery_efficiency: 0.65, fuel: E10}
  - {id: b, inherits: a, mass_kg: 1500}
"""


def files_of(folder):
    """Every file below ``folder`` (relative POSIX path -> bytes), roadload's hidden ones too."""
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()
    }


def write_small(tmp_path, text=SMALL, name="small.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# -- what a folder may hold -----------------------------------------------------


def test_a_users_files_survive_every_later_run(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    assert run(path, "-o", out, "-f", "csv", "-f", "xlsx").exit_code == 0
    folder = out / "small"
    (folder / "notes.txt").write_text("my notes")
    (folder / "small-edited.xlsx").write_bytes((folder / "small.xlsx").read_bytes() + b"x")
    (folder / "a" / "mine.csv").write_text("1,2")
    assert run(path, "-o", out, "-f", "csv").exit_code == 0
    assert (folder / "notes.txt").read_text() == "my notes"
    assert (folder / "small-edited.xlsx").is_file()
    assert (folder / "a" / "mine.csv").read_text() == "1,2"
    assert (folder / "small.xlsx").is_file()  # another format's file stays


def test_formats_written_one_after_another_all_stay(tmp_path):
    scenario = roadload.load_scenario(write_small(tmp_path))
    result = roadload.run_scenario(scenario)
    out = tmp_path / "out"
    for fmt in ("csv", "xlsx"):
        roadload.write_report(result, out, [fmt])
    names = set(files_of(out / "small"))
    assert {"summary.csv", "summary.json", "a/hop.csv", "small.xlsx", MANIFEST} <= names
    manifest = json.loads((out / "small" / MANIFEST).read_text())
    assert manifest["files"]["small.xlsx"]["format"] == "xlsx"
    assert manifest["files"]["summary.csv"]["format"] == "csv"
    # which run wrote each file: two runs, each with its inputs and their hashes
    runs = {e["run"] for e in manifest["files"].values()}
    assert len(runs) == 2 and set(manifest["runs"]) == runs
    for entry in manifest["runs"].values():
        assert entry["inputs"][0]["file"] == "small.yaml"
        assert entry["inputs"][0]["sha256"] == sha256_of(tmp_path / "small.yaml")
    for name, entry in manifest["files"].items():
        assert sha256_of(out / "small" / name) == entry["sha256"], name
    assert manifest["pending"] is None


def test_a_format_string_is_one_format_and_an_unknown_one_is_refused(tmp_path):
    result = roadload.run_scenario(roadload.load_scenario(write_small(tmp_path)))
    roadload.write_report(result, tmp_path / "out", "csv")
    assert (tmp_path / "out" / "small" / "summary.csv").is_file()
    with pytest.raises(UsageError) as err:
        roadload.write_report(result, tmp_path / "out", ["csv", "docx"])
    assert str(err.value) == "unknown format(s) 'docx'; known: csv, xlsx, pdf"


def test_a_vehicle_removed_from_the_scenario_loses_its_tables(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    assert run(path, "-o", out, "-f", "csv").exit_code == 0
    assert (out / "small" / "b" / "hop.csv").is_file()
    path.write_text(SMALL.replace("  - {id: b, inherits: a, mass_kg: 1500}\n", ""))
    assert run(path, "-o", out, "-f", "csv").exit_code == 0
    assert not (out / "small" / "b").exists()  # roadload made the folder, and emptied it
    assert "b/hop.csv" not in json.loads((out / "small" / MANIFEST).read_text())["files"]


def test_a_file_changed_since_roadload_wrote_it_is_not_overwritten(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    assert run(path, "-o", out, "-f", "csv").exit_code == 0
    changed = out / "small" / "summary.csv"
    changed.write_text("edited by hand")
    before = files_of(out / "small")
    result = run(path, "-o", out, "-f", "csv")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {changed}: was changed since roadload wrote it (its SHA-256 differs from "
        f"{MANIFEST}); rename it to keep your changes, or delete it, then run again\n"
        "1 of 1 scenario(s) failed\n"
    )
    assert files_of(out / "small") == before  # nothing written, nothing left behind


def test_a_changed_file_that_a_run_no_longer_writes_is_kept(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    assert run(path, "-o", out, "-f", "csv").exit_code == 0
    (out / "small" / "b" / "hop.csv").write_text("mine now")
    path.write_text(SMALL.replace("  - {id: b, inherits: a, mass_kg: 1500}\n", ""))
    assert run(path, "-o", out, "-f", "csv").exit_code == 0
    assert (out / "small" / "b" / "hop.csv").read_text() == "mine now"
    assert "b/hop.csv" not in json.loads((out / "small" / MANIFEST).read_text())["files"]


def test_a_file_roadload_did_not_write_in_the_way_is_refused(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    (out / "small").mkdir(parents=True)
    (out / "small" / MANIFEST).write_text(
        json.dumps({"roadload_manifest": 1, "scenario": "small", "files": {}, "runs": {}})
    )
    (out / "small" / "summary.csv").write_text("a user's summary")
    result = run(path, "-o", out, "-f", "csv")
    assert result.exit_code == 1
    assert result.stderr.startswith(
        f"error: {out / 'small' / 'a'}/hop.csv: exists and roadload did not write it"
    ) or result.stderr.startswith(
        f"error: {out / 'small' / 'summary.csv'}: exists and roadload did not write it; rename "
        "or move it (roadload never overwrites a file it did not write), then run again\n"
    )
    assert (out / "small" / "summary.csv").read_text() == "a user's summary"
    assert not (out / "small" / "a").exists()


def test_a_folder_roadload_did_not_write_is_refused_and_left_alone(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    (out / "small").mkdir(parents=True)
    (out / "small" / "thesis.docx").write_text("years of work")
    result = run(path, "-o", out, "-f", "csv")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {out / 'small'}: the folder exists and was not written by roadload (no "
        f"{MANIFEST}; it holds thesis.docx); choose another --out, or move the folder away\n"
        "1 of 1 scenario(s) failed\n"
    )
    assert os.listdir(out / "small") == ["thesis.docx"]


def test_an_empty_folder_is_taken(tmp_path):
    path = write_small(tmp_path)
    (tmp_path / "out" / "small").mkdir(parents=True)
    assert run(path, "-o", tmp_path / "out", "-f", "csv").exit_code == 0
    assert (tmp_path / "out" / "small" / MANIFEST).is_file()


def test_a_folder_holding_an_input_is_refused(tmp_path):
    # `report s.yaml -o . -f csv` with `scenario: cycles` once replaced the user's cycles/
    (tmp_path / "cycles").mkdir()
    trace = tmp_path / "cycles" / "route.csv"
    trace.write_text("time_s,speed_kmh\n0,0\n10,36\n20,0\n")
    text = scenario_yaml(cycles="[cycles/route.csv]").replace("scenario: test", "scenario: cycles")
    path = write_small(tmp_path, text, "s.yaml")
    result = run(path, "-o", tmp_path, "-f", "csv")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {tmp_path / 'cycles'}: the report folder would contain the input {trace}; "
        "choose another --out (roadload never writes over its inputs)\n"
        "1 of 1 scenario(s) failed\n"
    )
    assert os.listdir(tmp_path / "cycles") == ["route.csv"]


def test_a_folder_that_is_the_scenario_file_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    path = write_small(out, SMALL.replace("scenario: small", "scenario: small.yaml"))
    result = run(path, "-o", out, "-f", "csv")
    assert result.exit_code == 1
    assert "the report folder would contain the input" in result.stderr
    assert path.read_text().startswith("scenario: small.yaml")


def test_a_target_that_is_a_file_or_a_link_is_refused(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    (out / "small").write_text("a file")
    result = run(path, "-o", out, "-f", "csv")
    assert result.stderr.startswith(
        f"error: {out / 'small'}: exists and is not a folder; roadload did not write it\n"
    )
    (out / "small").unlink()
    (tmp_path / "elsewhere").mkdir()
    (out / "small").symlink_to(tmp_path / "elsewhere")
    result = run(path, "-o", out, "-f", "csv")
    assert result.stderr.startswith(
        f"error: {out / 'small'}: is a symbolic link; roadload writes only real folders\n"
    )
    assert os.listdir(tmp_path / "elsewhere") == []


def test_a_corrupt_manifest_is_refused(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    assert run(path, "-o", out, "-f", "csv").exit_code == 0
    (out / "small" / MANIFEST).write_text("{not json")
    result = run(path, "-o", out, "-f", "csv")
    assert result.exit_code == 1
    assert "the manifest cannot be read" in result.stderr
    assert "roadload cannot tell which files of this folder it wrote" in result.stderr


def test_a_failed_scenario_leaves_nothing_in_the_output_root(tmp_path, monkeypatch):
    from roadload.exporters import tables as tables_mod

    def crash(result, folder, context):
        (folder / "summary.csv").write_text("half")
        raise OSError("disk full")

    monkeypatch.setattr(tables_mod, "write_tables", crash)
    out = tmp_path / "out"
    result = run(write_small(tmp_path), "-o", out, "-f", "csv")
    assert result.exit_code == 1
    assert not out.exists()
    out.mkdir()
    run(write_small(tmp_path), "-o", out, "-f", "csv")
    assert os.listdir(out) == []


def test_stale_files_of_another_format_are_named(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    assert run(path, "-o", out, "-f", "csv").exit_code == 0
    path.write_text(SMALL.replace("mass_kg: 1500", "mass_kg: 1600"))
    scenario = roadload.load_scenario(path)
    from roadload.report import report_context

    context = report_context(roadload.run_scenario(scenario))
    with open_folder(out / "small", "small", scenario.input_files) as folder:
        stale = folder.stale(["xlsx"], context["inputs"], context["version"])
        fresh = folder.stale(["csv"], context["inputs"], context["version"])
    assert fresh == []
    (item,) = stale
    assert item["format"] == "csv"
    assert item["reason"] == "built from other inputs (small.yaml differ)"
    assert "summary.csv" in item["files"] and "b/hop.csv" in item["files"]


# -- two runs at once -----------------------------------------------------------


def test_a_second_run_on_a_folder_being_written_is_refused(tmp_path):
    path = write_small(tmp_path)
    out = tmp_path / "out"
    scenario = roadload.load_scenario(path)
    with open_folder(out / "small", "small", scenario.input_files):
        result = run(path, "-o", out, "-f", "csv")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {out / 'small'}: another roadload run is writing this folder now; run again "
        "when it has finished\n1 of 1 scenario(s) failed\n"
    )
    assert run(path, "-o", out, "-f", "csv").exit_code == 0  # the lock went with the first


def test_two_processes_at_once_never_mix(tmp_path):
    """Two real processes on one folder: each either writes the whole folder or is refused."""
    path = write_small(tmp_path)
    other = write_small(tmp_path, SMALL.replace("mass_kg: 1500", "mass_kg: 1700"), "other.yaml")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "roadload", "-o", str(out), "-f", "csv"]
    for _ in range(3):
        procs = [subprocess.Popen([*cmd, str(p)], stderr=subprocess.PIPE) for p in (path, other)]
        errs = [p.communicate(timeout=120)[1].decode() for p in procs]
        codes = [p.returncode for p in procs]
        assert 0 in codes
        for code, err in zip(codes, errs, strict=True):
            assert code == 0 or "another roadload run is writing this folder now" in err, err
        manifest = json.loads((out / "small" / MANIFEST).read_text())
        assert len({e["run"] for e in manifest["files"].values()}) == 1  # one run's files
        for name, entry in manifest["files"].items():
            assert sha256_of(out / "small" / name) == entry["sha256"]


# -- SIGKILL at every step ------------------------------------------------------

CHILD = textwrap.dedent(
    """
    import os, signal, sys
    import roadload

    mode, k = sys.argv[1], int(sys.argv[2])
    calls = {"n": 0}
    real_replace, real_unlink = os.replace, os.unlink

    def counted(real):
        def f(*args, **kwargs):
            calls["n"] += 1
            if calls["n"] == k and mode == "before":
                os.kill(os.getpid(), signal.SIGKILL)
            out = real(*args, **kwargs)
            if calls["n"] == k and mode == "after":
                os.kill(os.getpid(), signal.SIGKILL)
            return out
        return f

    os.replace, os.unlink = counted(real_replace), counted(real_unlink)
    result = roadload.run_scenario(roadload.load_scenario(sys.argv[3]))
    roadload.write_report(result, sys.argv[4], ["csv"])
    print(calls["n"])
    """
)

CHANGED = SMALL.replace("mass_kg: 1500", "mass_kg: 1600").replace(
    "  - {id: b,", "  - {id: c,"
)  # vehicle b goes (its tables retire), c comes, a stays but its numbers do not change


def _child(args, env):
    return subprocess.run(
        [sys.executable, "-c", CHILD, *map(str, args)], capture_output=True, text=True, env=env
    )


def _write_in_process(scenario_path, out):
    result = roadload.run_scenario(roadload.load_scenario(scenario_path))
    roadload.write_report(result, out, ["csv"])


def test_a_kill_at_any_step_leaves_complete_files_of_one_run(tmp_path, monkeypatch):
    env = {**os.environ, "SOURCE_DATE_EPOCH": "1700000000", "PYTHONWARNINGS": "ignore"}
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    work = tmp_path / "work"
    work.mkdir()
    scenario, out = work / "small.yaml", work / "out"
    folder = out / "small"
    # the two complete states: the old run's folder and the new one's
    scenario.write_text(CHANGED)
    _write_in_process(scenario, tmp_path / "new")
    new = files_of(tmp_path / "new" / "small")
    scenario.write_text(SMALL)
    _write_in_process(scenario, tmp_path / "old")
    old = files_of(tmp_path / "old" / "small")
    # how many renames and removals the new run makes over the old: each is a point to kill at
    scenario.write_text(CHANGED)
    steps = int(_child(["none", 0, scenario, tmp_path / "old"], env).stdout)
    assert steps >= 10  # staging writes, the journal, the renames, the retirements, the manifest
    killed = 0
    for mode in ("before", "after"):
        for k in range(1, steps + 1):
            shutil.rmtree(out, ignore_errors=True)
            out.mkdir()
            (folder).mkdir()
            for name, data in old.items():
                (folder / name).parent.mkdir(parents=True, exist_ok=True)
                (folder / name).write_bytes(data)
            child = _child([mode, k, scenario, out], env)
            killed += child.returncode == -signal.SIGKILL
            manifest = json.loads((folder / MANIFEST).read_text())
            pending = (manifest["pending"] or {}).get("files", {})
            retiring = (manifest["pending"] or {}).get("retire", {})
            for name, data in files_of(folder).items():
                if is_own_name(name.split("/")[0]):
                    continue  # the manifest, the lock, staging, a manifest's temporary file
                # complete, and from one run: byte for byte the old run's or the new one's
                assert data in (old.get(name), new.get(name)), (mode, k, name)
                assert name in manifest["files"] or name in pending or name in retiring, (mode, k)
            for name, entry in manifest["files"].items():
                path = folder / name
                assert path.is_file(), (mode, k, name)  # the manifest never names a missing file
                assert sha256_of(path) in (entry["sha256"], pending.get(name, {}).get("sha256"))
            # the next run finishes or cleans up whatever the kill left
            _write_in_process(scenario, out)
            after = files_of(folder)
            assert not any(n.startswith(STAGE_PREFIX) for n in after)
            assert json.loads(after[MANIFEST])["pending"] is None
            assert after == new, (mode, k)
    assert killed == 2 * steps  # every point was reached


def test_an_input_gone_before_the_report_is_a_named_error(tmp_path):
    path = write_small(tmp_path)
    result = roadload.run_scenario(roadload.load_scenario(path))
    path.unlink()
    with pytest.raises(roadload.RoadloadError) as err:
        roadload.write_report(result, tmp_path / "out", "csv")
    assert str(err.value) == (
        f"{path}: cannot be read any more (No such file or directory); was it moved during the run?"
    )
    assert not (tmp_path / "out").exists()


def test_a_bad_source_date_epoch_is_a_usage_error(tmp_path, monkeypatch):
    result = roadload.run_scenario(roadload.load_scenario(write_small(tmp_path)))
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "yesterday")
    with pytest.raises(UsageError) as err:
        roadload.write_report(result, tmp_path / "out", "csv")
    assert str(err.value) == (
        "SOURCE_DATE_EPOCH must be an integer (seconds since 1970), got 'yesterday'"
    )


def test_an_output_root_that_is_a_file_is_a_named_error(tmp_path):
    path = write_small(tmp_path)
    (tmp_path / "out").write_text("not a folder")
    assert run(path, "-o", tmp_path / "out", "-f", "csv").exit_code == 2  # click's usage error
    result = roadload.run_scenario(roadload.load_scenario(path))
    with pytest.raises(OutputError) as err:
        roadload.write_report(result, tmp_path / "out", "csv")
    assert str(err.value) == (
        f"{tmp_path / 'out' / 'small'}: the folder cannot be made (Not a directory)"
    )
    assert (tmp_path / "out").read_text() == "not a folder"


def test_a_folder_from_an_older_roadload_is_refused_with_the_reason(tmp_path):
    path = write_small(tmp_path)
    old = tmp_path / "out" / "small"
    old.mkdir(parents=True)
    (old / "summary.json").write_text('{"scenario": "small", "tool": {"name": "roadload"}}')
    result = run(path, "-o", tmp_path / "out", "-f", "csv", "-q")
    assert result.stderr == (
        f"error: {old}: the folder exists and was not written by roadload (no {MANIFEST}; it "
        "holds summary.json) (its summary.json is from a roadload older than 0.2, which kept "
        "no manifest); choose another --out, or move the folder away\n"
        "1 of 1 scenario(s) failed\n"
    )
