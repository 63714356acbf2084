"""The built-in cycle library: the top-level ``cycles/`` folder and its names.

Each built-in cycle is a YAML sidecar of metadata (title, regulation, phases,
aliases) beside a CSV trace (``data:``), a CSV of breakpoints
(``breakpoints:``), or a composition of other built-in cycles (``compose:``).
"""

from __future__ import annotations

import math
from functools import cache, lru_cache
from pathlib import Path

import numpy as np

from .. import resources
from ..errors import CycleError, InputFileError
from ..yamlio import load_yaml_file
from .files import read_cycle_file
from .trace import Cycle, Phase, make_cycle


def cycles_dir() -> Path:
    """The folder of built-in cycles (the top-level ``cycles/`` of the project)."""
    return resources.data_dir("cycles")


@lru_cache(maxsize=1)
def _catalog() -> dict[str, dict]:
    out = {}
    for sidecar in sorted(cycles_dir().glob("*.yaml")):
        meta = load_yaml_file(sidecar)
        if not isinstance(meta, dict) or meta.get("name") != sidecar.stem:
            raise InputFileError(sidecar, "name", "must equal the file's stem")
        meta["_sidecar"] = sidecar
        out[sidecar.stem] = meta
    return out


def builtin_names() -> list[str]:
    """Canonical names of the built-in cycles."""
    return sorted(_catalog())


def aliases() -> dict[str, str]:
    """Alias -> canonical name, for the names users type (``wltc``, ``la4``, ...)."""
    return {a: name for name, meta in _catalog().items() for a in meta.get("aliases") or []}


def canonical_name(name: str) -> str | None:
    """The canonical built-in name for a name or alias (case-insensitive), else None."""
    key = name.strip().lower()
    if key in _catalog():
        return key
    return aliases().get(key)


@cache
def load_builtin(name: str) -> Cycle:
    """A built-in cycle by canonical name or alias."""
    canon = canonical_name(name)
    if canon is None:
        raise CycleError(
            None,
            None,
            f"unknown cycle {name!r}; built-in cycles are {', '.join(builtin_names())} "
            f"(aliases: {', '.join(sorted(aliases()))})",
        )
    meta = _catalog()[canon]
    sidecar: Path = meta["_sidecar"]
    phases = [
        Phase(str(p["name"]), float(p["start_s"]), float(p["end_s"]))
        for p in meta.get("phases") or []
    ]
    info = dict(
        title=meta.get("title", canon),
        regulation=meta.get("regulation", ""),
        source=meta.get("source", ""),
        builtin=True,
        published_distance_km=meta.get("published_distance_km"),
    )
    if "data" in meta:
        return read_cycle_file(sidecar.parent / meta["data"], name=canon, phases=phases, **info)
    if "breakpoints" in meta:
        return read_cycle_file(
            sidecar.parent / meta["breakpoints"],
            name=canon,
            phases=phases,
            breakpoints=True,
            **info,
        )
    if "compose" in meta:
        info["speed_unit"] = meta.get("speed_unit", "kmh")
        return _compose(canon, meta["compose"], phases, sidecar, info)
    raise InputFileError(sidecar, None, "needs one of 'data', 'breakpoints' or 'compose'")


def _compose(name, parts, phases, sidecar, info) -> Cycle:
    """Concatenate cycles (each optionally cut at ``until_s``), end to start."""
    times, speeds, grades, files = [], [], [], []
    offset = 0.0
    for k, part in enumerate(parts):
        c = load_builtin(part["cycle"])
        keep = c.time_s <= float(part.get("until_s", c.time_s[-1])) + 1e-9
        t, v, p = c.time_s[keep] - c.time_s[0] + offset, c.speed_kmh[keep], c.grade[keep]
        if k:  # the first sample of a part is the last of the one before
            if not math.isclose(v[0], speeds[-1][-1]):
                raise InputFileError(sidecar, f"compose[{k}]", "parts must join at equal speeds")
            t, v, p = t[1:], v[1:], p[1:]
        times.append(t)
        speeds.append(v)
        grades.append(p)
        files.extend(c.input_files)
        offset = float(t[-1])
    return make_cycle(
        name,
        np.concatenate(times),
        np.concatenate(speeds),
        np.concatenate(grades),
        phases=phases,
        path=sidecar,
        input_files=tuple(dict.fromkeys(files)),
        **info,
    )
