"""``report --to-yaml``: the scenario a workbook describes, as YAML beside it.

For version control and review: ``edited.xlsx`` gives ``edited.yaml`` and, when
the scenario has user cycles, their samples as ``edited.cycles/<cycle>.csv``
(every float written with all its digits, so the YAML runs to the same numbers
as the workbook). The YAML's header says roadload wrote it and holds the SHA-256
of its body and of each cycle file it wrote: roadload replaces only such a file
while it is as written (and the cycle files it lists, likewise), never one it
did not write or one somebody edited since.
"""

from __future__ import annotations

import hashlib
import io
from dataclasses import dataclass
from pathlib import Path

import yaml

from .. import cycles as cyc
from ..errors import OutputError
from ..inputs import sha256_of
from ..naming import safe_name
from ..output import atomic_write_text
from ..version import __version__
from . import describe_workbook
from .located import parse_described

MARK = "# Written by roadload"
"""How the first line of a YAML file ``--to-yaml`` wrote begins."""
_BODY = "# body sha256: "
_CYCLE = "# cycle file sha256: "


@dataclass(frozen=True)
class Written:
    yaml: Path
    cycles: tuple[Path, ...]


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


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
            rel = f"{folder}/{safe_name(entry.name)}.csv"  # never a path out of the folder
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
        "'report --to-yaml'.\n# It is the scenario the workbook describes. roadload replaces "
        "this file (and the cycle files below) only while they are as written.\n"
        f"{_BODY}{_sha(body)}\n"
        + "".join(f"{_CYCLE}{_sha(text)} {rel}\n" for rel, text in files.items())
    )
    return head + body, files


def _as_written(target: Path) -> dict[str, str] | None:
    """The cycle files (relative path -> SHA-256) an unedited YAML of ours lists; None when
    the file is not ours or was edited since."""
    try:
        text = target.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    lines = text.splitlines(keepends=True)
    if not lines or not lines[0].startswith(MARK):
        return None
    k = next((i for i, line in enumerate(lines) if line.startswith(_BODY)), None)
    if k is None:
        return None
    cycles = {}
    j = k + 1
    while j < len(lines) and lines[j].startswith(_CYCLE):
        digest, _, rel = lines[j][len(_CYCLE) :].rstrip("\n").partition(" ")
        cycles[rel] = digest
        j += 1
    if _sha("".join(lines[j:])) != lines[k][len(_BODY) :].strip():
        return None
    return cycles


def write_yaml(workbook: str | Path) -> Written:
    """Write ``<stem>.yaml`` (and its cycle files) beside the workbook; see the module."""
    workbook = Path(workbook)
    text, files = scenario_files(workbook)
    target = workbook.with_suffix(".yaml")
    ours = _as_written(target) if target.exists() else {}
    if ours is None:
        raise OutputError(
            f"{target}: exists, and roadload did not write it or it was edited since; move it "
            "away, or copy the workbook to another name first"
        )
    paths = {rel: workbook.parent / rel for rel in files}
    for rel, p in paths.items():
        if p.exists() and (rel not in ours or ours[rel] != sha256_of(p)):
            raise OutputError(
                f"{p}: exists, and roadload did not write it or it was edited since; move it "
                "away first"
            )
    for rel, body in files.items():
        paths[rel].parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(paths[rel], body)
    atomic_write_text(target, text)  # last: a YAML file names only complete cycle files
    return Written(target, tuple(paths.values()))


__all__ = ["MARK", "Written", "scenario_files", "write_yaml"]
