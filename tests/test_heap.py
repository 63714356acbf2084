"""The garbage collector in roadload's own processes (roadload.heap), each case in a fresh
interpreter: a freeze lasts for the life of its process."""

from __future__ import annotations

import subprocess
import sys

import roadload.formats
from roadload import heap


def _run(code: str) -> list[str]:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return out.stdout.split()


def test_settle_freezes_once_and_makes_young_passes_rarer():
    code = (
        "import gc\n"
        "from roadload import heap\n"
        "first = heap.settle()\n"
        "frozen = gc.get_freeze_count()\n"
        "junk = [object() for _ in range(1000)]\n"
        "print(first, frozen > 10_000, heap.settle(), gc.get_freeze_count() == frozen,\n"
        "      gc.get_threshold() == heap.GC_THRESHOLD)\n"
    )
    assert _run(code) == ["True", "True", "False", "True", "True"]


def test_a_fork_leaves_a_freeze_it_did_not_make():
    code = (
        "import gc\n"
        "from roadload import heap\n"
        "with heap.frozen_while_forking():\n"
        "    inside = gc.get_freeze_count() > 0\n"
        "after = gc.get_freeze_count()\n"
        "heap.settle()\n"
        "settled = gc.get_freeze_count()\n"
        "junk = [[] for _ in range(100)]\n"
        "with heap.frozen_while_forking():\n"
        "    same = gc.get_freeze_count() == settled\n"
        "print(inside, after, same, gc.get_freeze_count() == settled)\n"
    )
    # not frozen before: frozen while the body forks, then as it was; a settled
    # process's freeze neither grows (junk would never be collected) nor is undone
    assert _run(code) == ["True", "0", "True", "True"]


def test_an_exporter_that_cannot_be_imported_is_left_to_fail_where_it_is_used(monkeypatch):
    imported, settled = [], []

    def import_module(name):
        imported.append(name)
        if name == "weasyprint":
            raise OSError("cannot load library 'libpango-1.0-0'")

    monkeypatch.setattr(roadload.formats.importlib, "import_module", import_module)
    monkeypatch.setattr(heap, "settle", lambda: settled.append(True))
    roadload.formats.settle_process(("csv", "pdf"))
    assert imported == ["roadload.exporters.tables", "roadload.exporters.pdf", "weasyprint"]
    assert settled == [True]
