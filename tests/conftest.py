"""Shared fixtures and paths for roadload's tests."""

from __future__ import annotations

import base64
import signal
from pathlib import Path

import pytest
from click.testing import CliRunner

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
SHARED = ROOT.parent / "shared"
"""The project's reference material (read-only); tests may read it, the product never does."""


def run(*args):
    """The report command through click's CliRunner (exact messages; exceptions propagate)."""
    from roadload.cli import main

    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def sigint_at_its_default() -> None:
    """A ``preexec_fn`` for a command a test interrupts: SIGINT as at a terminal, whatever
    pytest's process has. A child started with SIGINT ignored keeps it ignored (POSIX),
    and Python then never stops on it (a full run once saw a Ctrl-C test's command
    finish and exit 0). Nothing is imported here: the child is a fork of a process with
    threads (a cluster's event loop), where an import could wait on a lock for ever."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def svg_data_uri(svg: str) -> str:
    """An SVG as a data: URI, for HTML that WeasyPrint reads without roadload's figures."""
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode("utf-8")).decode("ascii")


def tree(folder: Path) -> dict[str, bytes]:
    """Every file below ``folder`` but roadload's hidden ones (relative path -> bytes)."""
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in folder.rglob("*")
        if p.is_file() and not p.name.startswith(".")
    }


@pytest.fixture(autouse=True)
def unsettled(monkeypatch):
    """The CLI run in this process (CliRunner) leaves its collector alone: a settled process
    stays frozen for good (roadload.heap), and pytest's is every test's. The CLI run as a
    process settles its own, and tests/test_heap.py and test_batch.py test the settling."""
    import roadload.batch

    monkeypatch.setattr(roadload.batch, "settle_process", lambda formats: None)


@pytest.fixture
def write(tmp_path):
    """Write a text file under tmp_path and return its path."""

    def _write(name: str, text: str) -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        return path

    return _write


TABLE1_VEHICLE = """
  - id: ref-1200
    name: Reference car (Table 1)
    mass_kg: 1200
    drag_coefficient: 0.30
    frontal_area_m2: 2.0
    engine_efficiency: 0.24
    driveline_efficiency: 0.92
    recovery_efficiency: 0.65
    fuel: E10
"""


TABLE1_MAPPING = {
    "id": "ref-1200",
    "mass_kg": 1200,
    "drag_coefficient": 0.30,
    "frontal_area_m2": 2.0,
    "engine_efficiency": 0.24,
    "driveline_efficiency": 0.92,
    "recovery_efficiency": 0.65,
    "fuel": "E10",
}
"""The same vehicle as a mapping (for ``parse_scenario`` of a dict)."""


def scenario_yaml(cycles: str = "[wltc_class3b]", vehicles: str = TABLE1_VEHICLE, extra: str = ""):
    """A minimal valid scenario text around the paper's Table 1 vehicle."""
    return f"scenario: test\ntitle: test scenario\ncycles: {cycles}\nvehicles:{vehicles}{extra}"
