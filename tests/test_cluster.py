"""Batches on a Dask cluster (--scheduler): the same folders and messages as a local run.

The cluster is a real ``distributed.LocalCluster`` (a scheduler and two worker
processes under nannies, on 127.0.0.1 only), started once for the module.
Every test is bounded in time by an alarm.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time

import distributed  # in the test extra: the cluster tests run in CI, never skipped
import pytest

from _problem_scenario import ONLY_FAILING, problem_text
from conftest import run, scenario_yaml, sigint_at_its_default, tree
from roadload import cluster as cluster_mod
from roadload.inputs import sha256_of
from roadload.reportdir import MANIFEST

EPOCH = "1700000000"
TEST_SECONDS = 75
"""No test of this module may take longer (the alarm fails it, the fixtures clean up)."""


class _Overtime(Exception):
    pass


@pytest.fixture(autouse=True)
def time_limit():
    def overtime(_signum, _frame):
        raise _Overtime(f"a cluster test took more than {TEST_SECONDS} s")

    previous = signal.signal(signal.SIGALRM, overtime)
    signal.alarm(TEST_SECONDS)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@pytest.fixture(scope="module")
def cluster():
    """A local cluster and a client of the test's own (to watch and kill workers)."""
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            timeout="30s",
        ) as local,
        distributed.Client(local, timeout="30s", set_as_default=False) as client,
    ):
        client.wait_for_workers(2, timeout=30)
        yield local, client


def scenario_files(folder, masses, cycles="[us06]"):
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for k, mass in enumerate(masses):
        path = folder / f"s{k}.yaml"
        text = scenario_yaml(cycles=cycles).replace("scenario: test", f"scenario: s{k}")
        path.write_text(text.replace("mass_kg: 1200", f"mass_kg: {mass}"))
        files.append(path)
    return files


def assert_complete(folder):
    """The folder holds no staging folder, and its manifest names every file, unchanged."""
    assert not list(folder.glob(".roadload-stage-*")), folder
    manifest = json.loads((folder / MANIFEST).read_text())
    assert manifest["pending"] is None
    for name, entry in manifest["files"].items():
        assert sha256_of(folder / name) == entry["sha256"], name
    assert set(manifest["files"]) == set(tree(folder)) - {MANIFEST}


def test_a_cluster_writes_what_a_serial_run_writes_byte_for_byte(cluster, tmp_path, monkeypatch):
    local, _ = cluster
    monkeypatch.setenv("SOURCE_DATE_EPOCH", EPOCH)
    monkeypatch.chdir(tmp_path)  # relative paths: the workers have another working folder
    (s0,) = scenario_files(tmp_path / "in", (1200,))
    bad = tmp_path / "in" / "bad.yaml"
    bad.write_text(
        scenario_yaml()
        .replace("scenario: test", "scenario: bad")
        .replace("drag_coefficient: 0.30", "drag_coefficient: fast")
    )
    problems = tmp_path / "in" / "problems.yaml"
    problems.write_text(problem_text())
    files = [p.relative_to(tmp_path) for p in (s0, bad, problems)]
    serial = run(*files, "-o", "j1", "-j", "1", "-q")
    remote = run(*files, "-o", "dask", "--scheduler", local.scheduler_address, "-q")
    assert remote.exit_code == serial.exit_code == 1
    # the same errors, warnings, failed studies and tally, named by the files as given
    assert remote.stderr == serial.stderr
    assert remote.stdout == serial.stdout == ""
    assert f"error: {files[1]}: vehicles[0].drag_coefficient: input should be a valid number" in (
        remote.stderr
    )
    assert f"error: {files[2]}: studies[0] (mass-sweep)" in remote.stderr
    assert remote.stderr.endswith("1 of 3 scenario(s) failed\n")
    assert sorted(p.name for p in (tmp_path / "dask").iterdir()) == ["problems", "s0"]
    for sid in ("s0", "problems"):
        assert tree(tmp_path / "dask" / sid) == tree(tmp_path / "j1" / sid), sid
        assert_complete(tmp_path / "dask" / sid)
    # another mass, only the tables: the workbook and the PDF are stale, in both the same
    s0.write_text(s0.read_text().replace("mass_kg: 1200", "mass_kg: 1250"))
    serial = run(files[0], "-o", "j1", "-j", "1", "-f", "csv", "-q")
    remote = run(files[0], "-o", "dask", "-f", "csv", "--scheduler", local.scheduler_address)
    assert remote.exit_code == serial.exit_code == 0
    assert tree(tmp_path / "dask" / "s0") == tree(tmp_path / "j1" / "s0")
    stale = json.loads((tmp_path / "dask" / "s0" / "summary.json").read_text())["stale"]
    assert sorted(entry["format"] for entry in stale) == ["pdf", "xlsx"]


def test_a_failed_study_on_a_cluster_exits_3_as_a_local_run(cluster, tmp_path):
    local, _ = cluster
    path = tmp_path / "problems.yaml"
    path.write_text(problem_text(ONLY_FAILING))
    serial = run(path, "-o", tmp_path / "j1", "-j", "1", "-f", "csv")
    remote = run(path, "-o", tmp_path / "dask", "--scheduler", local.scheduler_address, "-f", "csv")
    assert remote.exit_code == serial.exit_code == 3
    lines = remote.stderr.splitlines()
    assert lines[-1] == "1 of 1 scenario(s) written with failed studies"
    (done,) = [line for line in lines if line.startswith("problems: ")]
    assert done.startswith(
        f"problems: 1 vehicle(s) x 1 cycle(s) = 1 run(s) -> {tmp_path / 'dask' / 'problems'} "
        "(5 files, "
    )

    def others(text):
        return [line for line in text.splitlines() if not line.startswith("problems: ")]

    # the line per scenario carries its folder and seconds, which differ; the rest is the same
    assert others(remote.stderr) == others(serial.stderr)
    assert f"error: {path}: studies[0] (mass-sweep): field: " in remote.stderr


def test_a_scenario_on_a_cluster_shows_its_formats_as_they_are_built(cluster, tmp_path):
    """The progress on a cluster, as a local pool's: after the engine, the formats still
    being built (the PDF takes seconds; the client looks every 0.5 s)."""
    from roadload.batch import BatchOptions

    local, _ = cluster
    (path,) = scenario_files(tmp_path / "in", (1200,), cycles="[nedc]")
    stages = []
    outcomes = cluster_mod.run_on_cluster(
        local.scheduler_address,
        [path],
        BatchOptions(out=tmp_path / "out"),
        on_stage=lambda i, s: stages.append((i, s)),
    )
    assert [o.ok for o in outcomes] == [True]
    assert stages[:2] == [(0, "load"), (0, "engine")], stages
    shown = [s for _, s in stages[2:]]
    formats = ("csv", "xlsx", "pdf")
    # each a list of formats in the batch's order, fewer as they are built
    assert shown and all(
        [f for f in formats if f in s.split(", ")] == s.split(", ") for s in shown
    ), stages
    # (which format ends last is the scheduler's choice: a fresh clone's run saw the csv
    # wait behind the workbook and the PDF, so no order is asserted)
    assert [len(s.split(", ")) for s in shown] == sorted(
        (len(s.split(", ")) for s in shown), reverse=True
    ), stages


def test_the_same_id_twice_on_a_cluster_is_refused_as_in_a_local_run(cluster, tmp_path):
    local, _ = cluster
    first = tmp_path / "a.yaml"
    first.write_text(scenario_yaml(cycles="[us06]"))
    second = tmp_path / "b.yaml"
    second.write_text(scenario_yaml(cycles="[us06]").replace("mass_kg: 1200", "mass_kg: 1500"))
    address = local.scheduler_address
    result = run(first, second, "-o", tmp_path / "out", "-f", "csv", "-q", "--scheduler", address)
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {second}: scenario: id 'test' writes the same folder as {first} in this run; "
        "not written\n1 of 2 scenario(s) failed\n"
    )


def test_a_worker_killed_mid_batch_loses_no_scenario(cluster, tmp_path):
    local, client = cluster
    files = scenario_files(tmp_path, (1200, 1300, 1400))
    pids = client.run(os.getpid)
    killed: list[str] = []

    def exporting(dask_worker):
        keys = [str(ts.key) for ts in dask_worker.state.executing]
        return [k for k in keys if k.startswith("export_task")]

    def kill_a_busy_worker():
        """Kill the first worker seen in the same export twice, 0.3 s apart (a PDF)."""
        seen: dict[str, set[str]] = {}
        while not finished.is_set():
            for address, keys in client.run(exporting).items():
                if set(keys) & seen.get(address, set()):
                    os.kill(pids[address], signal.SIGKILL)
                    killed.append(address)
                    return
                seen[address] = set(keys)
            finished.wait(0.3)

    finished = threading.Event()
    killer = threading.Thread(target=kill_a_busy_worker, daemon=True)
    killer.start()
    out = tmp_path / "out"
    try:
        result = run(
            *files, "-o", out, "-f", "csv", "-f", "pdf", "--scheduler", local.scheduler_address
        )
    finally:
        finished.set()
        killer.join(timeout=10)
    assert killed, "no worker was seen busy with an export"
    assert result.exit_code == 0, result.stderr
    written = [line.split(":")[0] for line in result.stderr.splitlines() if line[:1] != " "]
    assert written == ["s0", "s1", "s2"]  # (each with its cycles' facts, indented, below it)
    for sid in ("s0", "s1", "s2"):
        assert_complete(out / sid)
        assert {"summary.csv", "summary.json", f"{sid}.pdf"} <= set(tree(out / sid)), sid
    client.wait_for_workers(2, timeout=30)  # the nanny started a new worker
    assert pids[killed[0]] not in client.run(os.getpid).values()


def test_ctrl_c_on_the_client_leaves_no_partial_folder(cluster, tmp_path):
    local, _ = cluster
    files = scenario_files(tmp_path, (1200, 1300, 1400))
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "roadload", *map(str, files), "-o", str(out)]
        + ["--scheduler", local.scheduler_address],
        stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
        preexec_fn=sigint_at_its_default,
    )
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and len(list(out.glob("s*"))) < 2:
            time.sleep(0.05)  # two scenarios in flight: their folders are open and locked
        proc.send_signal(signal.SIGINT)
        err = proc.communicate(timeout=30)[1].decode()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert err.endswith("no partial file was left\n"), err
    assert not out.exists() or not list(out.iterdir())  # nothing had been committed yet


def test_without_dask_the_option_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml())
    result = run(path, "-o", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:8786")
    assert result.exit_code == 2
    assert result.stderr == (
        "error: --scheduler needs the packages dask and distributed, which are not installed; "
        "install them with: pip install 'roadload[cluster]'\n"
    )
    assert not (tmp_path / "out").exists()


def test_dask_is_not_imported_unless_the_option_is_used():
    code = (
        "import sys, roadload.cli, roadload.cluster, roadload.batch; "
        "print(sorted(m for m in ('dask', 'distributed') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    assert out.stdout == "[]\n"


def test_an_unreachable_scheduler_is_an_error(tmp_path, monkeypatch):
    monkeypatch.setattr(cluster_mod, "CONNECT_TIMEOUT_S", 0.5)
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml())
    address = "tcp://127.0.0.1:1"  # nothing listens on port 1
    result = run(path, "-o", tmp_path / "out", "--scheduler", address)
    assert result.exit_code == 1
    assert result.stderr.startswith(
        f"error: cannot reach the Dask scheduler at {address} within 0.5 s ("
    )
    assert result.stderr.endswith("); is `dask scheduler` running there?\n")
    assert not (tmp_path / "out").exists()


def test_jobs_and_scheduler_exclude_each_other(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml())
    result = run(path, "-j", "2", "--scheduler", "tcp://127.0.0.1:8786")
    assert result.exit_code == 2
    assert result.stderr.endswith(
        "Error: -j/--jobs and --scheduler exclude each other: the cluster's workers run the "
        "scenarios\n"
    )


def test_check_with_a_scheduler_needs_no_cluster(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml())
    remote = run("--check", path, "--scheduler", "tcp://127.0.0.1:1")
    local = run("--check", path)
    assert remote.exit_code == local.exit_code == 0
    assert remote.stdout == local.stdout and remote.stdout.startswith(f"test ({path}): ")


# -- what a worker refuses (the task functions, called here as a worker would) ---------


def test_a_worker_without_the_clients_folder_refuses_the_scenario(tmp_path):
    failed = cluster_mod.run_task(str(tmp_path / "elsewhere"), "s.yaml", [], debug=False)
    assert failed.lines == [
        (
            "err",
            f"error: s.yaml: the worker (not a worker) cannot enter the client's working folder "
            f"{tmp_path / 'elsewhere'} (No such file or directory); the inputs must be on a file "
            "system the workers share, at the same paths",
        )
    ]


def test_a_worker_refuses_inputs_that_differ_from_the_clients(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml())
    failed = cluster_mod.run_task(str(tmp_path), "s.yaml", ["0" * 64], debug=False)
    assert failed.lines == [
        (
            "err",
            "error: s.yaml: the worker (not a worker) reads s.yaml with other content than the "
            "client (its SHA-256 differs); the inputs must be on a file system the workers "
            "share, at the same paths",
        )
    ]
    missing = cluster_mod.run_task(str(tmp_path), "gone.yaml", [], debug=False)
    assert missing.lines == [
        (
            "err",
            f"error: gone.yaml: not found on the worker (not a worker) (in {tmp_path}); the "
            "inputs must be on a file system the workers share, at the same paths",
        )
    ]


def test_a_run_that_failed_on_a_worker_is_passed_on_by_every_export(tmp_path):
    failed = cluster_mod.run_task(str(tmp_path), "gone.yaml", [], debug=False)
    context = {"inputs": [], "version": "0", "build_time": None}
    assert cluster_mod.export_task(failed, "csv", context, str(tmp_path), "gone.yaml", False) is (
        failed
    )


SWEEP = """
studies:
  - {id: big-sweep, kind: sweep, field: mass_kg, values: {from: 1000, to: 1999, step: 1}}
"""


def test_a_large_sweep_is_spread_over_the_workers_and_gives_the_same_bits(
    cluster, tmp_path, monkeypatch
):
    """1,000 values in chunks of 150 (the limit lowered for the test): 7 tasks on the
    workers; the study's files equal a local run's byte for byte."""
    local, client = cluster
    monkeypatch.setenv("SOURCE_DATE_EPOCH", EPOCH)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cluster_mod, "SWEEP_CHUNK_VALUES", 150)
    path = tmp_path / "sweep.yaml"
    path.write_text(scenario_yaml(cycles="[nedc]", extra=SWEEP))
    serial = run("sweep.yaml", "-o", "j1", "-j", "1", "-f", "csv", "-q")
    before = set(client.run_on_scheduler(lambda dask_scheduler: list(dask_scheduler.tasks)))
    remote = run(
        "sweep.yaml", "-o", "dask", "-f", "csv", "-q", "--scheduler", local.scheduler_address
    )
    assert remote.exit_code == serial.exit_code == 0, remote.stderr
    assert tree(tmp_path / "dask" / "test") == tree(tmp_path / "j1" / "test")
    table = (tmp_path / "dask" / "test" / "studies" / "big-sweep.csv").read_text()
    assert table.count("\n") == 1 + 1000
    log = client.run_on_scheduler(
        lambda dask_scheduler: [k for k, *_ in dask_scheduler.transition_log]
    )
    chunks = {str(k) for k in log if "sweep_chunk" in str(k)} - {str(k) for k in before}
    assert len(chunks) == 7, sorted(chunks)
