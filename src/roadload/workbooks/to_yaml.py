"""``report --to-yaml``: the scenario a workbook describes, as YAML beside it.

For version control and review: ``edited.xlsx`` gives ``edited.yaml`` and, when
the scenario has user cycles, their samples as ``edited.cycles/<cycle>.csv``
(every float written with all its digits, so the YAML runs to the same numbers
as the workbook). The YAML's first line says roadload wrote it; roadload
replaces only such a file (and the cycle files beside it), never one it did
not write.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import yaml

from .. import cycles as cyc
from ..errors import OutputError
from ..inputs import sha256_of
from ..output import atomic_write_text
from ..version import __version__
from . import describe_workbook
from .located import parse_described

MARK = "# Written by roadload"
"""How the first line of a YAML file ``--to-yaml`` wrote begins."""


@dataclass(frozen=True)
class Written:
    yaml: Path
    cycles: tuple[Path, ...]


def _cycle_csv(cycle: cyc.Cycle) -> str:
    out = io.StringIO()
    out.write("time_s,speed_kmh,grade\n")
    for t, v, g in zip(cycle.time_s, cycle.speed_kmh, cycle.grade, strict=True):
        out.write(f"{float(t)!r},{float(v)!r},{float(g)!r}\n")
    return out.getvalue()


def _plain(value):
    """A value as YAML should show it: integral floats as integers (1400.0 -> 1400)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if isinstance(value, float) and value.is_integer() and abs(value) < 2**53:
        return int(value)
    return value


def _ours(path: Path) -> bool:
    try:
        with path.open(encoding="utf-8", errors="replace") as fh:
            return fh.readline().startswith(MARK)
    except OSError:
        return False


def scenario_files(workbook: str | Path) -> tuple[str, dict[str, str]]:
    """The YAML text and the cycle files ({relative path: CSV text}) of a workbook.

    The workbook is validated first (:class:`~roadload.errors.ScenarioError` as
    ``report`` would give), so the YAML written is a valid scenario.
    """
    workbook = Path(workbook)
    described = describe_workbook(workbook)
    parse_described(described, workbook)
    mapping = dict(described.mapping)
    folder = f"{workbook.stem}.cycles"
    files: dict[str, str] = {}
    entries = []
    for entry in mapping.get("cycles", []):
        if isinstance(entry, cyc.Cycle):
            rel = f"{folder}/{entry.name}.csv"
            files[rel] = _cycle_csv(entry)
            spec = {"name": entry.name, "file": rel}
            if entry.title:
                spec["title"] = entry.title
            spec["phases"] = [
                {"name": p.name, "start_s": p.start_s, "end_s": p.end_s} for p in entry.phases
            ]
            entry = spec
        entries.append(entry)
    mapping["cycles"] = entries
    body = yaml.safe_dump(_plain(mapping), sort_keys=False, allow_unicode=True, width=88)
    head = (
        f"{MARK} {__version__} from {workbook.name} (SHA-256 {sha256_of(workbook)}) with "
        "'report --to-yaml'.\n# It is the scenario the workbook describes; edit it freely "
        "(roadload replaces this file only while this line starts it).\n"
    )
    return head + body, files


def write_yaml(workbook: str | Path) -> Written:
    """Write ``<stem>.yaml`` (and its cycle files) beside the workbook; see the module."""
    workbook = Path(workbook)
    text, files = scenario_files(workbook)
    target = workbook.with_suffix(".yaml")
    if target.exists() and not _ours(target):
        raise OutputError(
            f"{target}: exists and roadload did not write it; move it away, or copy the "
            "workbook to another name first"
        )
    cycle_paths = [workbook.parent / rel for rel in files]
    for p in cycle_paths:
        if p.exists() and not target.exists():
            raise OutputError(f"{p}: exists and roadload did not write it; move it away first")
    for p, body in zip(cycle_paths, files.values(), strict=True):
        p.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(p, body)
    atomic_write_text(target, text)  # last: a YAML file names only complete cycle files
    return Written(target, tuple(cycle_paths))


__all__ = ["MARK", "Written", "scenario_files", "write_yaml"]
