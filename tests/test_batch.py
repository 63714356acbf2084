"""Batches over a process pool: the same files and messages as a serial run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from conftest import SCENARIOS, run, scenario_yaml, tree
from roadload.batch import BatchOptions, run_batch


def batch_files(tmp_path):
    files = []
    for k, mass in enumerate((1200, 1300, 1400)):
        path = tmp_path / f"s{k}.yaml"
        text = scenario_yaml(cycles="[nedc, us06]").replace("scenario: test", f"scenario: s{k}")
        path.write_text(text.replace("mass_kg: 1200", f"mass_kg: {mass}"))
        files.append(path)
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        scenario_yaml()
        .replace("scenario: test", "scenario: bad")
        .replace("drag_coefficient: 0.30", "drag_coefficient: fast")
    )
    return [files[0], bad, *files[1:]]


def test_two_workers_write_what_one_writes_byte_for_byte(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    files = batch_files(tmp_path)
    serial = run(*files, "-o", tmp_path / "j1", "-j", "1", "-f", "csv", "-f", "xlsx", "-q")
    pooled = run(*files, "-o", tmp_path / "j2", "-j", "2", "-f", "csv", "-f", "xlsx", "-q")
    assert serial.exit_code == pooled.exit_code == 1
    # a scenario that fails in a worker is reported exactly as in a serial run
    assert pooled.stderr == serial.stderr
    assert serial.stderr == (
        f"error: {files[1]}: vehicles[0].drag_coefficient: input should be a valid number "
        "(got 'fast')\n1 of 4 scenario(s) failed\n"
    )
    for sid in ("s0", "s1", "s2"):
        assert tree(tmp_path / "j2" / sid) == tree(tmp_path / "j1" / sid), sid
    assert sorted(p.name for p in (tmp_path / "j2").iterdir()) == ["s0", "s1", "s2"]


def test_outcomes_come_in_the_files_order_whatever_finishes_first(tmp_path):
    files = batch_files(tmp_path)
    finished = []
    outcomes = list(
        run_batch(
            files,
            BatchOptions(out=tmp_path / "out", formats=("csv",)),
            jobs=2,
            on_done=lambda o: finished.append(o.index),
        )
    )
    assert [o.path for o in outcomes] == files
    assert [o.ok for o in outcomes] == [True, False, True, True]
    assert sorted(finished) == [0, 1, 2, 3]


def test_the_same_id_twice_in_a_pooled_batch(tmp_path):
    first = tmp_path / "a.yaml"
    first.write_text(scenario_yaml())
    second = tmp_path / "b.yaml"
    second.write_text(scenario_yaml().replace("mass_kg: 1200", "mass_kg: 1500"))
    result = run(first, second, "-o", tmp_path / "out", "-j", "2", "-f", "csv", "-q")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {second}: scenario: id 'test' writes the same folder as {first} in this run; "
        "not written\n1 of 2 scenario(s) failed\n"
    )


def test_an_invalid_first_file_does_not_claim_its_id(tmp_path):
    first = tmp_path / "a.yaml"
    first.write_text(scenario_yaml().replace("mass_kg: 1200", "mass_kg: -1"))
    second = tmp_path / "b.yaml"
    second.write_text(scenario_yaml())
    for jobs in ("1", "2"):
        result = run(first, second, "-o", tmp_path / f"out{jobs}", "-j", jobs, "-f", "csv", "-q")
        assert result.stderr == (
            f"error: {first}: vehicles[0].mass_kg: input should be greater than or equal to 1 "
            "(got -1)\n"
            "1 of 2 scenario(s) failed\n"
        ), jobs
        assert (tmp_path / f"out{jobs}" / "test" / "summary.csv").is_file()


def test_ctrl_c_stops_every_worker_and_leaves_no_partial_file(tmp_path):
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "roadload", str(SCENARIOS), "-o", str(out), "-j", "2"],
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,  # its own process group, as a terminal's Ctrl-C reaches
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(out.glob("*/.roadload-stage-*"))) < 2:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    err = proc.communicate(timeout=120)[1].decode()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert err.endswith("no partial file was left\n")
    # every folder left is complete (a manifest naming every file) or gone
    for folder in out.iterdir() if out.exists() else []:
        assert not list(folder.glob(".roadload-stage-*")), folder
        assert (folder / "roadload-manifest.json").is_file(), folder
