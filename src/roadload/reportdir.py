"""A scenario's report folder: roadload owns only the files it wrote.

Every scenario folder (``<out>/<scenario-id>/``) holds a manifest,
:data:`MANIFEST`, naming each file roadload wrote there with its SHA-256, its
format and the run that wrote it (with that run's inputs and their hashes).
Only those files are roadload's to replace or remove; anything else in the
folder (a user's notes, an edited copy of the workbook, a file roadload wrote
but somebody changed since) is left as it is.

The rules, in the order they are checked:

* a folder that exists, has no manifest and holds anything is not roadload's:
  it is refused, and nothing is written;
* a folder that is, or contains, an input of the run (the scenario file, a
  cycle file, a reference series) is refused;
* a second run on the same folder while one is writing it is refused (an
  advisory lock, released by the kernel even when a run is killed);
* the files of the formats a run writes replace that format's files of
  earlier runs; the other formats' files stay, and the manifest says which
  run each is from.

Writing is all or nothing, per scenario, even under SIGKILL: every file is
built in a hidden staging folder inside the scenario folder; when all are
complete (and fsync'ed) the manifest records the pending commit (a journal),
then each file is renamed into place (atomic, one at a time), then the
manifest is rewritten without the journal. A run that finds a journal left by
a killed run finishes that commit first (its staged files are complete);
staging folders without a journal are partial builds and are removed. So a
file under its final name is always complete and from one run, and the
manifest never names a missing or partial file.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from .errors import OutputError
from .inputs import sha256_of
from .output import atomic_write_text, chmod_default

MANIFEST = "roadload-manifest.json"
"""The manifest's file name, in every scenario folder roadload writes."""
LOCK = ".roadload.lock"
"""The lock file of a scenario folder (held while a run writes the folder)."""
STAGE_PREFIX = ".roadload-stage-"
"""Staging folders inside a scenario folder; one without a journal is a partial build."""
MANIFEST_VERSION = 1

_OWN_NAMES = (MANIFEST, LOCK)


def is_own_name(name: str) -> bool:
    """The manifest, the lock, staging folders and a half-written manifest's temporary file."""
    return (
        name in _OWN_NAMES
        or name.startswith(STAGE_PREFIX)
        or (name.startswith(f".{MANIFEST}.") and name.endswith(".tmp"))
    )


def _within(child: Path, parent: Path) -> bool:
    return child == parent or parent in child.parents


@dataclass
class Manifest:
    """The manifest's content (see the module docstring); ``files`` by relative POSIX path."""

    scenario: str
    files: dict[str, dict] = field(default_factory=dict)
    """name -> {sha256, bytes, format, run}."""
    runs: dict[str, dict] = field(default_factory=dict)
    """run id -> {built, tool_version, formats, inputs: [{file, sha256}]}."""
    dirs: list[str] = field(default_factory=list)
    """Sub-folders roadload created (removed again when they become empty)."""
    pending: dict | None = None
    """The journal of a commit under way: {run, stage, files, retire, run_info}; ``retire``
    maps the files the commit removes (no longer in ``files``) to their entries."""

    def to_json(self) -> str:
        doc = {
            "roadload_manifest": MANIFEST_VERSION,
            "scenario": self.scenario,
            "files": dict(sorted(self.files.items())),
            "runs": self.runs,
            "dirs": sorted(set(self.dirs)),
            "pending": self.pending,
        }
        return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"

    @classmethod
    def read(cls, path: Path) -> Manifest:
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
            if not isinstance(doc, dict) or doc.get("roadload_manifest") != MANIFEST_VERSION:
                raise ValueError("not a roadload manifest of version 1")
            m = cls(
                scenario=str(doc["scenario"]),
                files=dict(doc.get("files") or {}),
                runs=dict(doc.get("runs") or {}),
                dirs=list(doc.get("dirs") or []),
                pending=doc.get("pending"),
            )
            for name, entry in m.files.items():
                if not isinstance(entry, dict) or not isinstance(entry.get("sha256"), str):
                    raise ValueError(f"entry {name!r} has no sha256")
                _check_relative(name)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise OutputError(
                f"{path}: the manifest cannot be read ({exc}); roadload cannot tell which files "
                "of this folder it wrote: move the folder away or choose another --out"
            ) from None
        return m


def _check_relative(name: str) -> None:
    p = Path(name)
    if p.is_absolute() or ".." in p.parts or not p.parts:
        raise ValueError(f"file name {name!r} leaves the folder")


def check_target(target: Path, inputs: Iterable[Path]) -> None:
    """Refuse a target folder that roadload may not write (see the module docstring).

    Cheap: run before any work. Raises :class:`~roadload.errors.OutputError`.
    """
    target = Path(target)
    resolved = target.resolve()
    for f in inputs:
        fr = Path(f).resolve()
        if _within(fr, resolved):
            raise OutputError(
                f"{target}: the report folder would contain the input {f}; "
                "choose another --out (roadload never writes over its inputs)"
            )
    if target.is_symlink():
        raise OutputError(f"{target}: is a symbolic link; roadload writes only real folders")
    if target.exists() and not target.is_dir():
        raise OutputError(f"{target}: exists and is not a folder; roadload did not write it")
    if target.is_dir() and not (target / MANIFEST).is_file():
        foreign = sorted(n for n in os.listdir(target) if not is_own_name(n))
        if foreign:
            shown = ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")
            older = (
                " (its summary.json is from a roadload older than 0.2, which kept no manifest)"
                if _written_by_old_roadload(target)
                else ""
            )
            raise OutputError(
                f"{target}: the folder exists and was not written by roadload (no {MANIFEST}; "
                f"it holds {shown}){older}; choose another --out, or move the folder away"
            )


def _written_by_old_roadload(folder: Path) -> bool:
    """A folder an earlier roadload wrote whole: its summary.json names the tool."""
    try:
        doc = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
        return doc.get("tool", {}).get("name") == "roadload"
    except (OSError, ValueError, AttributeError):
        return False


def _lock(target: Path):
    """An exclusive, non-blocking advisory lock on the folder; None when another run holds it."""
    import fcntl  # POSIX; roadload's report folders are locked on Linux and macOS

    fh = open(target / LOCK, "a+b")  # noqa: SIM115 - held for the whole run
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.close()
        return None
    return fh


class ReportFolder:
    """An open, locked scenario folder; use :func:`open_folder`."""

    def __init__(self, target: Path, manifest: Manifest):
        self.target = target
        self.manifest = manifest

    # -- reading ---------------------------------------------------------------

    def _ours_unchanged(self, name: str) -> bool:
        """The file is one roadload wrote and nobody has changed since."""
        entry = self.manifest.files.get(name)
        path = self.target / name
        if entry is None or not path.is_file() or path.is_symlink():
            return False
        return sha256_of(path) == entry["sha256"]

    def stale(self, formats: Sequence[str], inputs: list[dict], version: str) -> list[dict]:
        """Files of other formats built from other inputs (or another tool version)."""
        now = {(i["file"], i["sha256"]) for i in inputs}
        out: dict[tuple[str, str], dict] = {}
        for name, entry in sorted(self.manifest.files.items()):
            if entry.get("format") in formats:
                continue
            run = self.manifest.runs.get(entry.get("run"), {})
            then = {(i.get("file"), i.get("sha256")) for i in run.get("inputs", [])}
            reasons = []
            changed = sorted({f for f, _ in now ^ then})
            if changed:
                reasons.append("built from other inputs (" + ", ".join(changed) + " differ)")
            if run.get("tool_version") != version:
                reasons.append(f"built by roadload {run.get('tool_version')}, not {version}")
            if not reasons:
                continue
            key = (entry.get("format"), entry.get("run"))
            item = out.setdefault(
                key,
                {
                    "format": entry.get("format"),
                    "files": [],
                    "built": run.get("built"),
                    "reason": "; ".join(reasons),
                },
            )
            item["files"].append(name)
        return list(out.values())

    # -- writing ---------------------------------------------------------------

    @contextlib.contextmanager
    def stage(self) -> Iterator[Path]:
        """A hidden staging folder inside the scenario folder; removed if the body fails."""
        stage = Path(tempfile.mkdtemp(dir=self.target, prefix=STAGE_PREFIX))
        chmod_default(stage, directory=True)
        try:
            yield stage
        finally:
            shutil.rmtree(stage, ignore_errors=True)

    def commit(self, stage: Path, produced: dict[str, list[str]], run_id: str, run: dict) -> None:
        """Move the staged files into place (see the module docstring for the order).

        ``produced`` maps each format written to the relative names it staged.
        Raises :class:`OutputError`, with nothing moved, when a file to be replaced
        is not roadload's (or was changed since roadload wrote it).
        """
        m = self.manifest
        new_files: dict[str, dict] = {}
        for fmt, names in produced.items():
            for name in names:
                staged = stage / name
                new_files[name] = {
                    "sha256": sha256_of(staged),
                    "bytes": staged.stat().st_size,
                    "format": fmt,
                    "run": run_id,
                }
        for name in sorted(new_files):
            self._check_replaceable(name)
        formats = set(produced)
        retire = sorted(
            n for n, e in m.files.items() if e.get("format") in formats and n not in new_files
        )
        # retired files leave ``files`` with the journal, so that the manifest never names
        # a file that the commit is about to remove; the journal keeps their hashes
        m.pending = {
            "run": run_id,
            "stage": stage.name,
            "files": new_files,
            "retire": {n: m.files.pop(n) for n in retire},
            "dirs": sorted(
                {
                    parent.as_posix()
                    for name in new_files
                    for parent in Path(name).parents[:-1]
                    if not (self.target / parent).is_dir()
                }
            ),
            "run_info": run,
        }
        self._save()  # the journal: from here on the commit is finished even after a kill
        self._finish_pending()

    def _check_replaceable(self, name: str) -> None:
        path = self.target / name
        # every folder on the way must be a real folder (a user's file there is refused)
        for parent in reversed(Path(name).parents[:-1]):
            p = self.target / parent
            if p.is_symlink() or (p.exists() and not p.is_dir()):
                raise OutputError(
                    f"{p}: is in the way of {name} and roadload did not write it; "
                    "rename or move it, then run again"
                )
        if not (path.exists() or path.is_symlink()):
            return
        if name not in self.manifest.files:
            raise OutputError(
                f"{path}: exists and roadload did not write it; rename or move it "
                "(roadload never overwrites a file it did not write), then run again"
            )
        if not self._ours_unchanged(name):
            raise OutputError(
                f"{path}: was changed since roadload wrote it (its SHA-256 differs from "
                f"{MANIFEST}); rename it to keep your changes, or delete it, then run again"
            )

    def _finish_pending(self) -> None:
        """Roll a journalled commit forward: rename what is still staged, retire, save."""
        m = self.manifest
        p = m.pending
        if not p:
            return
        stage = self.target / p["stage"]
        for name in sorted(p["files"]):
            staged = stage / name
            if not staged.is_file():
                continue  # renamed already, before a kill
            dest = self.target / name
            for parent in reversed(Path(name).parents[:-1]):
                d = self.target / parent
                if not d.is_dir():
                    d.mkdir()
                    chmod_default(d, directory=True)
            os.replace(staged, dest)
        m.dirs += p.get("dirs", [])  # the folders the commit created (listed in the journal)
        for name, entry in p["retire"].items():
            path = self.target / name
            if path.is_file() and not path.is_symlink() and sha256_of(path) == entry["sha256"]:
                os.unlink(path)
            # a retired file that somebody changed is theirs now: left where it is
        m.files.update(p["files"])
        m.runs[p["run"]] = p["run_info"]
        used = {e.get("run") for e in m.files.values()}
        m.runs = {k: v for k, v in m.runs.items() if k in used}
        for d in sorted(set(m.dirs), key=lambda s: -len(Path(s).parts)):
            path = self.target / d
            if path.is_dir() and not any(path.iterdir()):
                path.rmdir()
        m.dirs = sorted({d for d in m.dirs if (self.target / d).is_dir()})
        m.pending = None
        self._save()
        shutil.rmtree(stage, ignore_errors=True)

    def _save(self) -> None:
        atomic_write_text(self.target / MANIFEST, self.manifest.to_json())

    def _clean_stages(self) -> None:
        """Remove what killed runs left: staging folders, a manifest's temporary file."""
        for child in self.target.iterdir():
            if child.is_symlink() or not is_own_name(child.name) or child.name in _OWN_NAMES:
                continue
            if child.is_dir():
                shutil.rmtree(child, ignore_errors=True)
            else:
                child.unlink()


@contextlib.contextmanager
def open_folder(target: Path, scenario_id: str, inputs: Iterable[Path]) -> Iterator[ReportFolder]:
    """Check, create if needed and lock a scenario folder; finish a killed run's commit.

    A folder this call created is removed again (with the output root, if this
    call created that too) when nothing was committed to it.
    """
    target = Path(target)
    check_target(target, inputs)
    created: list[Path] = []
    for d in reversed([target, *target.parents]):
        if not d.exists():
            created.append(d)
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError as exc:  # a file where a folder of the path should be, no permission, ...
        raise OutputError(f"{target}: the folder cannot be made ({exc.strerror})") from None
    for d in created:
        chmod_default(d, directory=True)
    lock = _lock(target)
    if lock is None:
        raise OutputError(
            f"{target}: another roadload run is writing this folder now; "
            "run again when it has finished"
        )
    try:
        path = target / MANIFEST
        manifest = Manifest.read(path) if path.is_file() else Manifest(scenario_id)
        folder = ReportFolder(target, manifest)
        folder._finish_pending()
        folder._clean_stages()
        try:
            yield folder
        finally:
            if not path.is_file():  # nothing committed: leave no trace of this run
                with contextlib.suppress(OSError):
                    os.unlink(target / LOCK)
                for d in reversed(created):
                    with contextlib.suppress(OSError):
                        d.rmdir()
    finally:
        lock.close()


__all__ = ["LOCK", "MANIFEST", "Manifest", "ReportFolder", "check_target", "open_folder"]
