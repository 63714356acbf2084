"""Batches over a process pool: the same files and messages as a serial run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from conftest import SCENARIOS, run, scenario_yaml, sigint_at_its_default, tree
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
        preexec_fn=sigint_at_its_default,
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


def test_one_scenario_builds_its_formats_at_once_with_the_same_bytes(tmp_path, monkeypatch):
    """A single file at -j 2: its run, then its csv, workbook and PDF as tasks of the pool
    (the progress names the formats still being built); the folder equals -j 1's."""
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    path = tmp_path / "one.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]"))
    serial = list(run_batch([path], BatchOptions(out=tmp_path / "j1"), jobs=1))
    stages = []
    pooled = list(
        run_batch(
            [path],
            BatchOptions(out=tmp_path / "j2"),
            jobs=2,
            on_stage=lambda i, s: stages.append(s),
        )
    )
    assert [o.ok for o in serial] == [o.ok for o in pooled] == [True]
    assert pooled[0].lines == serial[0].lines == []
    assert pooled[0].done == serial[0].done.replace("j1", "j2")
    assert tree(tmp_path / "j2" / "test") == tree(tmp_path / "j1" / "test")
    assert stages[:3] == ["load", "engine", "csv, xlsx, pdf"], stages
    # the PDF's steps, as its task writes them (the pool looks every 0.2 s; the PDF takes
    # seconds): the figures, then WeasyPrint's layout
    shown = [s for s in stages if "pdf: " in s]
    assert shown and all(s.endswith(("pdf: figures", "pdf: layout")) for s in shown), stages
    assert 0 < pooled[0].seconds  # its formats' build times, what its line prints


def _pool_workers(pid: int) -> list[int]:
    """The pool's workers: the forkserver's children (not the forkserver, nor the resource
    tracker, which are the command's own children)."""
    import psutil  # with distributed, in the test extra

    return [p.pid for p in psutil.Process(pid).children(recursive=True) if p.ppid() != pid]


def test_a_worker_killed_mid_batch_loses_no_scenario(tmp_path, monkeypatch):
    """SIGKILL to a pool worker (as the out-of-memory killer would): the pool is replaced,
    the tasks in flight run again, and every folder equals a serial run's; no partial file."""
    files = []
    for k in range(4):
        path = tmp_path / f"s{k}.yaml"
        path.write_text(scenario_yaml(cycles="[wltc_class3b]").replace("test", f"s{k}"))
        files.append(path)
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    # PYTHONFAULTHANDLER: if the batch never ends, SIGABRT makes it print every thread's stack
    env = {**os.environ, "PYTHONWARNINGS": "ignore", "PYTHONFAULTHANDLER": "1"}
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "roadload", *map(str, files), "-o", str(out), "-j", "2"],
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,  # its workers can be ended with it, if it never ends
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not list(out.glob("*/.roadload-stage-*")):
            time.sleep(0.05)  # a scenario's formats are being built
        os.kill(_pool_workers(proc.pid)[0], signal.SIGKILL)
        try:
            err = proc.communicate(timeout=300)[1].decode()
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGABRT)
            proc.wait(timeout=60)
            os.killpg(proc.pid, signal.SIGKILL)  # the workers, which hold its stderr open
            stacks = proc.communicate(timeout=60)[1].decode(errors="replace")
            pytest.fail(f"the batch still ran 300 s after the kill; where it waited:\n{stacks}")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0 and "Traceback" not in err, err
    again = [f for f in files if f"warning: {f}: a worker process of the pool ended" in err]
    assert again, err  # the kill hit a worker: what it held was built again
    assert err.count("built again") == len(again), err
    serial = run(*files, "-o", tmp_path / "j1", "-j", "1", "-q")
    assert serial.exit_code == 0, serial.stderr
    for f in files:
        assert tree(out / f.stem) == tree(tmp_path / "j1" / f.stem), f


def test_a_pool_that_breaks_between_a_look_and_a_submit_loses_nothing(tmp_path, monkeypatch):
    """A worker that dies after the pool was last looked at makes the next submit raise
    BrokenProcessPool (seen once in a full run: a traceback, exit 1). The task counts as
    lost with the worker: the pool is replaced, the scenario built again, the folder the
    same as a serial run's."""
    from concurrent.futures.process import BrokenProcessPool

    from roadload import flights

    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    path = tmp_path / "one.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]"))
    formats = ("csv", "pdf")
    (serial,) = run_batch([path], BatchOptions(out=tmp_path / "j1", formats=formats), jobs=1)
    new_pool, raised = flights.LocalFlights._new_pool, []

    def breaking_pool(self):
        pool = new_pool(self)
        submit = pool.submit

        def submit_once_broken(fn, *args):
            if fn is flights._export_task and not raised:
                raised.append(fn)
                raise BrokenProcessPool("a worker died just now")
            return submit(fn, *args)

        pool.submit = submit_once_broken
        return pool

    monkeypatch.setattr(flights.LocalFlights, "_new_pool", breaking_pool)
    (pooled,) = run_batch([path], BatchOptions(out=tmp_path / "j2", formats=formats), jobs=2)
    assert raised and serial.ok and pooled.ok, pooled.lines
    assert [text for _, text in pooled.lines] == [
        f"warning: {path}: a worker process of the pool ended (killed, or out of memory?) "
        "while this scenario was in flight; built again"
    ]
    assert tree(tmp_path / "j2" / "test") == tree(tmp_path / "j1" / "test")


def test_a_task_a_breaking_pool_leaves_unresolved_runs_again(tmp_path, monkeypatch):
    """CPython 3.11 marks a pool broken, and fails its pending tasks, without the lock that
    ``submit`` holds: a task submitted in that instant is left pending for ever (a batch
    in CI waited 300 s after a worker was killed). Here the pool breaks as the scenario's
    run is submitted, and its future is never resolved: the batch sees the broken pool,
    counts the task as lost, and builds the scenario in a new pool, as a serial run."""
    import threading
    from concurrent.futures import Future

    from roadload import flights

    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    path = tmp_path / "one.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]"))
    formats = ("csv", "xlsx")  # two tasks: one alone is run without a pool
    (serial,) = run_batch([path], BatchOptions(out=tmp_path / "j1", formats=formats), jobs=1)
    new_pool, orphaned = flights.LocalFlights._new_pool, []

    def breaking_pool(self):
        pool = new_pool(self)
        submit = pool.submit

        def submit_orphaned_once(fn, *args):
            if fn is flights._run_task and not orphaned:
                pool._broken = "a child process terminated abruptly"  # what CPython sets
                orphaned.append(Future())  # pending, and nobody will ever resolve it
                return orphaned[0]
            return submit(fn, *args)

        pool.submit = submit_orphaned_once
        return pool

    monkeypatch.setattr(flights.LocalFlights, "_new_pool", breaking_pool)
    outcomes = []
    options = BatchOptions(out=tmp_path / "j2", formats=formats)
    batch = threading.Thread(target=lambda: outcomes.extend(run_batch([path], options, jobs=2)))
    batch.daemon = True  # if the batch waits for ever, the test fails instead of hanging
    batch.start()
    batch.join(timeout=120)
    assert not batch.is_alive(), "the batch waits for a task the broken pool never resolves"
    (pooled,) = outcomes
    assert orphaned and orphaned[0].cancelled() and serial.ok and pooled.ok, pooled.lines
    assert [text for _, text in pooled.lines] == [
        f"warning: {path}: a worker process of the pool ended (killed, or out of memory?) "
        "while this scenario was in flight; built again"
    ]
    assert tree(tmp_path / "j2" / "test") == tree(tmp_path / "j1" / "test")


def test_a_run_lost_between_the_look_and_its_export_runs_again(tmp_path, monkeypatch):
    """A worker that dies after the pool was looked at, while its run was still in flight,
    ends that run with BrokenProcessPool: it is lost, not exported (a full run once ended
    with that traceback, exit 1). Here the look misses the death once."""
    from concurrent.futures import Future
    from concurrent.futures.process import BrokenProcessPool

    from roadload import flights

    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    path = tmp_path / "one.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]"))
    formats = ("csv", "xlsx")  # two tasks: one alone is run without a pool
    (serial,) = run_batch([path], BatchOptions(out=tmp_path / "j1", formats=formats), jobs=1)
    new_pool, lost, looks = flights.LocalFlights._new_pool, [], []
    pool_broke = flights.LocalFlights._pool_broke

    def losing_pool(self):
        pool = new_pool(self)
        submit = pool.submit

        def submit_lost_once(fn, *args):
            if fn is flights._run_task and not lost:
                lost.append(Future())
                lost[0].set_exception(BrokenProcessPool("terminated abruptly"))
                return lost[0]
            return submit(fn, *args)

        pool.submit = submit_lost_once
        return pool

    def late_look(self):  # the first look comes before the death
        looks.append(None)
        return len(looks) > 1 and pool_broke(self)

    monkeypatch.setattr(flights.LocalFlights, "_new_pool", losing_pool)
    monkeypatch.setattr(flights.LocalFlights, "_pool_broke", late_look)
    (pooled,) = run_batch([path], BatchOptions(out=tmp_path / "j2", formats=formats), jobs=2)
    assert lost and serial.ok and pooled.ok, pooled.lines
    assert [text for _, text in pooled.lines] == [
        f"warning: {path}: a worker process of the pool ended (killed, or out of memory?) "
        "while this scenario was in flight; built again"
    ]
    assert tree(tmp_path / "j2" / "test") == tree(tmp_path / "j1" / "test")


def test_a_serial_run_tells_its_stages_studies_included(tmp_path):
    sweep = "studies:\n  - {id: m, kind: sweep, field: mass_kg, values: [1000, 1100]}\n"
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]", extra=sweep))
    stages = []
    options = BatchOptions(out=tmp_path / "out", formats=("csv", "xlsx"))
    (outcome,) = run_batch([path], options, jobs=1, on_stage=lambda i, s: stages.append((i, s)))
    assert outcome.ok
    assert stages == [(0, "load"), (0, "engine"), (0, "studies"), (0, "csv"), (0, "xlsx")]


def test_a_serial_run_tells_the_steps_of_the_pdf(tmp_path):
    """A long single scenario shows what it is at: the figures, then the layout."""
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]"))
    stages = []
    options = BatchOptions(out=tmp_path / "out", formats=("csv", "pdf"))
    (outcome,) = run_batch([path], options, jobs=1, on_stage=lambda i, s: stages.append(s))
    assert outcome.ok
    assert stages == ["load", "engine", "csv", "pdf", "pdf: figures", "pdf: layout"]


def test_write_report_tells_formats_and_steps_apart(tmp_path):
    """The library's callbacks: on_format gets format names only, on_step (format, step)
    as the format declares its steps (the PDF tells what its record says it tells)."""
    import roadload
    from roadload.formats import BY_NAME

    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]"))
    result = roadload.run_scenario(roadload.load_scenario(path))
    formats, steps = [], []
    roadload.write_report(
        result,
        tmp_path / "out",
        ["csv", "pdf"],
        on_format=formats.append,
        on_step=lambda f, s: steps.append((f, s)),
    )
    assert formats == ["csv", "pdf"]
    assert (
        steps
        == [("pdf", s) for s in BY_NAME["pdf"].steps]
        == [
            ("pdf", "figures"),
            ("pdf", "layout"),
        ]
    )


def test_a_pool_task_leaves_its_last_step_beside_its_folder(tmp_path, monkeypatch):
    """What the pool's progress reads: the step file of a format's task, and the format's
    name before the task wrote one."""
    import roadload
    from roadload import flights
    from roadload.exporters import pdf
    from roadload.report import report_context

    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    monkeypatch.setattr(pdf, "WORKERS", pdf.WORKERS)  # the task sets it to 1, as in a worker
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]"))
    result = roadload.run_scenario(roadload.load_scenario(path))
    build = tmp_path / "build"
    (build / "pdf").mkdir(parents=True)
    flight = flights.Flight(None, None, None, {}, None, 0.0, build=build)
    assert flights.LocalFlights._step(flight, "pdf") == "pdf"
    env = flights._environment()
    built = flights._export_task(
        result, "pdf", report_context(result), str(build / "pdf"), env, False, str(path)
    )
    assert built.names == ["test.pdf"]
    assert flights.step_file(build / "pdf").read_text() == "pdf: layout"
    assert flights.LocalFlights._step(flight, "pdf") == "pdf: layout"
    assert sorted(p.name for p in build.iterdir()) == ["pdf", "pdf.step"]


def test_one_job_is_one_process_and_the_exporters_get_their_workers_back(tmp_path):
    """-j 1: the PDF's figures and the CSV's tables are made in this process (their pools
    are the -j N ways); after the batch the exporters' own settings are as before."""
    from roadload.exporters import pdf, tables

    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]"))
    before = (pdf.WORKERS, tables.WORKERS)
    assert before == (2, 2)
    seen = {}

    def stage(_i, name):
        seen[name] = (pdf.WORKERS, tables.WORKERS)

    options = BatchOptions(out=tmp_path / "out", formats=("csv", "pdf"))
    (outcome,) = run_batch([path], options, jobs=1, on_stage=stage)
    assert outcome.ok
    assert seen["csv"] == seen["pdf"] == (1, 1)
    assert (pdf.WORKERS, tables.WORKERS) == before


def test_a_step_that_cannot_be_written_fails_no_build(tmp_path):
    """The step file is progress only: its folder gone, the build goes on."""
    from roadload import flights

    flights._write_step(tmp_path / "gone" / "pdf.step", "pdf", "figures")
    assert not (tmp_path / "gone").exists()


def test_settling_a_process_imports_the_exporters_and_freezes_what_lives():
    """settle_process (the CLI's process at -j 1, every pool worker): WeasyPrint, which
    the PDF imports only in its last step, is imported, and the objects alive then are
    out of the collector's full passes. In a process of its own: freezing is for good."""
    code = (
        "import gc, signal, sys\n"
        "from roadload import flights\n"
        "before = 'weasyprint' in sys.modules, gc.get_freeze_count()\n"
        "flights._worker_init(('csv', 'pdf'))\n"
        "print(before, 'weasyprint' in sys.modules, gc.get_freeze_count() > 100_000,\n"
        "      signal.getsignal(signal.SIGINT) is flights._on_sigint, gc.get_threshold())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["(False,", "0)", "True", "True", "True", "(2000,", "10,", "10)"]


def test_only_the_batchs_own_process_is_settled(tmp_path, monkeypatch):
    """run_batch settles its process only when told it is the batch's own (the CLI's),
    and not for a check, which writes nothing: a library's caller keeps its collector."""
    from roadload import batch
    from roadload.cli import main

    calls = []
    monkeypatch.setattr(batch, "settle_process", lambda formats: calls.append(tuple(formats)))
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]"))
    options = BatchOptions(out=tmp_path / "out", formats=("csv",))
    assert [o.ok for o in run_batch([path], options, jobs=1)] == [True]
    assert calls == []
    assert [o.ok for o in run_batch([path], options, jobs=1, settle=True)] == [True]
    assert calls == [("csv",)]
    check = BatchOptions(out=tmp_path / "out", formats=("csv",), check=True)
    assert [o.ok for o in run_batch([path], check, jobs=1, settle=True)] == [True]
    assert calls == [("csv",)]
    args = [str(path), "-o", str(tmp_path / "cli"), "-j", "1", "-f", "csv", "-q"]
    result = CliRunner().invoke(main, args, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert calls == [("csv",), ("csv",)]
