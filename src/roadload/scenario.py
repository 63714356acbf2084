"""Scenario files: YAML -> validated, resolved :class:`Scenario`.

Reading goes in three steps, each of which reports problems with the file
name, the path of the field, the bad value and what is allowed:

1. YAML is parsed with a safe loader that refuses duplicate keys
   (:mod:`roadload.yamlio`);
2. ``inherits:`` between vehicles is resolved on the raw mappings (a child
   takes every top-level field of its parent, then its own; nested mappings
   such as ``rolling_resistance`` are replaced whole, not merged);
3. pydantic models check types, ranges and unknown keys; cycles are loaded
   (built-in names or files relative to the scenario file).
"""

from __future__ import annotations

import dataclasses
import datetime
import difflib
import functools
import itertools
import numbers
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import TypeAdapter, ValidationError

from . import cycles as cyc
from .errors import InputFileError, ScenarioError, UnknownResultError
from .inputs import SPREADSHEETS_NOT_READ, is_inside, read_text
from .naming import output_key
from .plausibility import scenario_warnings
from .problems import InputWarning, StudyFailure
from .schema import (
    LIMITS,
    ROAD_LOAD_REPLACES,
    STUDY_KINDS,
    Constants,
    CycleSpec,
    FuelSpec,
    Limit,
    Reference,
    ScenarioFile,
    Study,
    Vehicle,
    combined_problems,
    field_limits,
    formula_start_problem,
    loc,
    pydantic_problems,
)
from .units import SPEED_UNITS_TO_KMH
from .yamlio import MAX_YAML_BYTES, load_yaml_file, load_yaml_text

# --------------------------------------------------------------------------
# The resolved scenario
# --------------------------------------------------------------------------


class Scenario:
    """A validated scenario with its cycles loaded; what the engine runs."""

    def __init__(
        self,
        spec: ScenarioFile,
        cycles: list[cyc.Cycle],
        path: Path | None,
        text: str,
        base_dir: Path | None = None,
        studies: Sequence[tuple[int, Study]] = (),
        study_errors: Sequence[StudyFailure] = (),
        inheritance: Mapping[str, tuple[str, frozenset[str]]] | None = None,
    ):
        fields = {
            "spec": spec,
            "id": spec.scenario,
            "title": spec.title or spec.scenario,
            "description": spec.description,
            "vehicles": tuple(spec.vehicles),
            "cycles": tuple(cycles),
            "constants": spec.constants,
            "references": tuple(spec.references),
            # the vehicle the others are compared with
            "baseline": spec.baseline or spec.vehicles[0].id,
            "path": path,
            # the scenario as YAML text (a mapping's YAML dump): the PDF attaches it
            "text": text,
            # where relative cycle and reference files are found
            "base_dir": base_dir or (path.parent if path else Path.cwd()),
            # valid studies with their index in the file
            "studies": tuple(studies),
            # the studies that failed validation (the rest still runs)
            "study_errors": tuple(study_errors),
            # by vehicle id: the vehicle it inherits from and the keys it gives itself
            "inheritance": dict(inheritance or {}),
        }
        for name, value in fields.items():
            object.__setattr__(self, name, value)

    def __setattr__(self, name, value):
        raise AttributeError(
            f"a Scenario is immutable (setting {name!r}); parse_scenario builds a new one"
        )

    @functools.cached_property
    def cycle_facts(self) -> dict[str, cyc.CycleFacts]:
        """What each cycle's trace holds (duration, distance, extremes), by name."""
        return {c.name: c.facts() for c in self.cycles}

    @functools.cached_property
    def warnings(self) -> list[InputWarning]:
        """Inputs accepted but implausible (:mod:`roadload.plausibility`), found once."""
        return scenario_warnings(self, self.cycle_facts)

    @property
    def input_files(self) -> list[Path]:
        """The scenario file, every user cycle file and every reference series it reads."""
        files = [self.path] if self.path else []
        for c in self.cycles:
            if not c.builtin:
                files.extend(c.input_files)
        base = self.base_dir
        for _, study in self.studies:
            if study.kind == "compare" and (base / study.file).is_file():
                files.append(base / study.file)
        return list(dict.fromkeys(files))

    def vehicle(self, vehicle_id: str) -> Vehicle:
        """A vehicle by id; :class:`~roadload.errors.UnknownResultError` (a KeyError) if none."""
        for v in self.vehicles:
            if v.id == vehicle_id:
                return v
        raise UnknownResultError(
            f"no vehicle {vehicle_id!r} in scenario {self.id!r}; vehicles: "
            + ", ".join(v.id for v in self.vehicles)
        )

    def reference(self, vehicle_id: str, cycle_name: str) -> Reference | None:
        for r in self.references:
            if r.vehicle == vehicle_id and cycle_name in (r.cycle, _cycle_key(r.cycle)):
                return r
        return None

    def __repr__(self):
        return f"Scenario({self.id!r}, vehicles={len(self.vehicles)}, cycles={len(self.cycles)})"


def _cycle_key(name: str) -> str:
    return cyc.canonical_name(name) or name


# --------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------


def _resolve_inheritance(raw_vehicles: list, path: Path | None) -> list:
    problems: list[tuple[str, str]] = []
    by_id: dict[str, tuple[int, dict]] = {}
    for i, v in enumerate(raw_vehicles):
        if not isinstance(v, dict):
            problems.append((f"vehicles[{i}]", f"must be a mapping, got {v!r}"))
            continue
        vid = v.get("id")
        if isinstance(vid, str):
            if vid in by_id:
                problems.append((f"vehicles[{i}].id", f"duplicate vehicle id {vid!r}"))
            by_id[vid] = (i, v)
    if problems:
        raise ScenarioError(path, problems)

    resolved: dict[int, dict] = {}

    def resolve(i: int, v: dict, chain: tuple[str, ...]) -> dict:
        if i in resolved:
            return resolved[i]
        parent_id = v.get("inherits")
        if parent_id is None:
            out = dict(v)
        else:
            if not isinstance(parent_id, str) or parent_id not in by_id:
                known = ", ".join(k for k in by_id if k != v.get("id")) or "none"
                raise ScenarioError(
                    path,
                    [
                        (
                            f"vehicles[{i}].inherits",
                            f"unknown vehicle {parent_id!r}; vehicles in this file: {known}",
                        )
                    ],
                )
            if parent_id in chain:
                raise ScenarioError(
                    path,
                    [
                        (
                            f"vehicles[{i}].inherits",
                            "inheritance loops: " + " -> ".join((*chain, parent_id)),
                        )
                    ],
                )
            pi, pv = by_id[parent_id]
            parent = resolve(pi, pv, (*chain, parent_id))
            # a road-load description and C_D/A_f/f_r replace each other whole
            if "road_load" in v:
                drop = {"id", "name", *ROAD_LOAD_REPLACES}
            elif any(k in v for k in ROAD_LOAD_REPLACES):
                drop = {"id", "name", "road_load"}
            else:
                drop = {"id", "name"}
            if "mass_kg" in v or "mass_lb" in v:  # the mass in kg or in lb replace each other
                drop = drop | {"mass_kg", "mass_lb"}
            out = {
                **{k: val for k, val in parent.items() if k not in drop},
                **{k: val for k, val in v.items() if k != "inherits"},
            }
        resolved[i] = out
        return out

    return [resolve(i, v, (str(v.get("id")),)) for i, v in enumerate(raw_vehicles)]


CYCLE_FILE_SUFFIXES = (".csv", ".xlsx", *SPREADSHEETS_NOT_READ)
"""Names a cycle entry reads as a file (the reader refuses the spreadsheet formats it does
not read, :data:`~roadload.inputs.SPREADSHEETS_NOT_READ`, saying what to save them as)."""


def user_cycle_title(file_name: str, sheet: str | None = None) -> str:
    """The title of a user cycle that the scenario gives none: where it is read from."""
    return f"User cycle from {file_name}" + (f", sheet {sheet}" if sheet else "")


def _load_cycle(entry, index: int, base: Path, path: Path | None) -> cyc.Cycle:
    where = f"cycles[{index}]"
    try:
        if isinstance(entry, str):
            if cyc.canonical_name(entry):
                return cyc.load_builtin(entry)
            candidate = (base / entry) if not Path(entry).is_absolute() else Path(entry)
            if candidate.suffix.lower() in CYCLE_FILE_SUFFIXES:
                # the reader says if it is missing
                return cyc.read_cycle_file(
                    candidate,
                    show_content=is_inside(candidate, base),
                    title=user_cycle_title(candidate.name),
                )
            close = difflib.get_close_matches(
                entry.lower(), cyc.builtin_names() + list(cyc.aliases()), n=1
            )
            hint = f"did you mean '{close[0]}'? " if close else ""
            raise ScenarioError(
                path,
                [
                    (
                        where,
                        f"unknown cycle {entry!r}: {hint}built-in cycles are "
                        f"{', '.join(cyc.builtin_names())} (aliases "
                        f"{', '.join(sorted(cyc.aliases()))}); a file needs a .csv or .xlsx "
                        "name relative to the scenario file",
                    )
                ],
            )
        phases = [cyc.Phase(p.name, p.start_s, p.end_s) for p in entry.phases]
        if entry.title:
            title = entry.title
        elif entry.file:
            title = user_cycle_title(Path(entry.file).name, entry.sheet)
        else:
            title = f"User cycle of {len(entry.breakpoints)} breakpoints"
        meta = {"title": title}
        max_samples = entry.max_samples or cyc.DEFAULT_MAX_SAMPLES
        if isinstance(entry.breakpoints, list):
            ts = [b[0] for b in entry.breakpoints]
            vs = SPEED_UNITS_TO_KMH[entry.speed_unit](
                np.asarray([b[1] for b in entry.breakpoints], dtype=float)
            )
            return cyc.cycle_from_breakpoints(
                entry.name,
                ts,
                vs,
                step_s=entry.step_s,
                phases=phases,
                path=None,
                max_samples=max_samples,
                **meta,
            )
        candidate = base / entry.file
        return cyc.read_cycle_file(
            candidate,
            name=entry.name,
            phases=phases,
            sheet=entry.sheet,
            breakpoints=bool(entry.breakpoints),
            step_s=entry.step_s,
            ignore_columns=entry.ignore_columns,
            max_samples=max_samples,
            show_content=is_inside(candidate, base),
            **meta,
        )
    except ScenarioError:
        raise
    except InputFileError as exc:
        raise ScenarioError(path, [(where, str(exc))]) from None


def _source(entry, cycle: cyc.Cycle):
    """What a cycle was read from: two entries with the same source are one cycle twice."""
    if cycle.builtin or cycle.path is None:
        return ("name", cycle.name)
    sheet = entry.sheet if isinstance(entry, CycleSpec) else None
    return ("file", Path(cycle.path).resolve(), sheet)


def _path_tail(parts: tuple[str, ...], depth: int, keep_suffix: bool) -> str:
    """The last ``depth`` parts of a path, joined with '/', the file's suffix kept or not."""
    tail = list(parts[-depth:])
    if not keep_suffix:
        tail[-1] = Path(tail[-1]).stem
    return "/".join(tail)


def _tell_apart(entries: list, loaded: list[cyc.Cycle], base: Path) -> list[cyc.Cycle]:
    """Files of the same name in different folders: name each by the end of its path.

    A file cycle without a ``name:`` is named by its file's stem (``route`` for
    ``a/route.csv``). When another cycle has that name too, each such file
    cycle is named by the shortest end of its path (relative to the scenario's
    folder, or resolved when outside it), without the suffix, that tells them
    apart: ``a/route`` and ``b/route``; with the suffix when only that differs
    (``route.csv``, ``route.xlsx``). The same file listed twice stays one name
    (and is refused as listed twice).
    """
    root = base.resolve()
    out = list(loaded)
    groups: dict[str, list[int]] = {}
    for i, c in enumerate(loaded):
        groups.setdefault(c.name, []).append(i)
    for name, idx in groups.items():
        sources = {i: _source(entries[i], loaded[i]) for i in idx}
        if len(set(sources.values())) < 2:
            continue  # one cycle, or one source listed twice
        movable = [
            i
            for i in idx
            if sources[i][0] == "file"
            and not (isinstance(entries[i], CycleSpec) and entries[i].name)
        ]
        parts = {}
        for i in movable:
            full = sources[i][1]
            parts[i] = full.relative_to(root).parts if full.is_relative_to(root) else full.parts
        fixed = {output_key(loaded[i].name) for i in idx if i not in movable}
        taken = {output_key(n) for n in groups if n != name} | fixed
        deepest = max(map(len, parts.values()), default=0)
        for keep_suffix, depth in itertools.product((False, True), range(1, deepest + 1)):
            tails = {i: _path_tail(p, depth, keep_suffix) for i, p in parts.items()}
            keys = {sources[i]: output_key(t) for i, t in tails.items()}
            if len(set(keys.values())) == len(keys) and not set(keys.values()) & taken:
                for i in movable:
                    out[i] = dataclasses.replace(loaded[i], name=tails[i])
                break
    return out


def _name_collisions(what: str, ids: list[str], suffix: str) -> list[tuple[str, str]]:
    problems, first = [], {}
    for i, name in enumerate(ids):
        key = output_key(name)
        if key in first and ids[first[key]] != name:
            problems.append(
                (
                    f"{what}[{i}]{suffix}",
                    f"{name!r} and {ids[first[key]]!r} ({what}[{first[key]}]) would write the "
                    f"same files ({key!r}); make them differ in more than case or punctuation",
                )
            )
        first.setdefault(key, i)
    return problems


_MAX_DEPTH = 50


def _plain(value, where: list, problems: list) -> Any:
    """A mapping's value as YAML would give it (dicts, lists and scalars), or a problem."""
    if len(where) > _MAX_DEPTH:  # a mapping that contains itself, or nearly
        problems.append((loc(where[:_MAX_DEPTH]), f"nested deeper than {_MAX_DEPTH} levels"))
        return None
    if isinstance(value, Mapping):
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                problems.append(
                    (
                        loc(where) or None,
                        f"keys must be strings, got {key!r} ({type(key).__name__})",
                    )
                )
                continue
            out[key] = _plain(item, [*where, key], problems)
        return out
    if isinstance(value, list | tuple):
        return [_plain(item, [*where, i], problems) for i, item in enumerate(value)]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, str | None | datetime.date):  # a YAML timestamp is a date
        return value
    if isinstance(value, numbers.Integral):  # numpy's integers too
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    problems.append(
        (
            loc(where) or None,
            f"{type(value).__name__} {value!r} is not a YAML value; use a mapping, a list, "
            "a string, a number, a boolean or null",
        )
    )
    return None


def parse_scenario(
    source: str | Mapping[str, Any],
    path: str | Path | None = None,
    base_dir: str | Path | None = None,
) -> Scenario:
    """Validate a scenario given as YAML text or as a mapping (as YAML would load it).

    ``path`` names the scenario in messages (and in the report); relative cycle
    and reference files resolve against ``base_dir``, by default ``path``'s folder,
    else the current directory. A mapping's :attr:`Scenario.text` is its YAML dump.
    To read a file, use :func:`load_scenario`.
    """
    path = Path(path) if path is not None else None
    if base_dir is not None:
        base = Path(base_dir)
    else:
        base = path.parent if path is not None else Path.cwd()
    source, given = _python_cycles(source)
    raw, text = _raw_and_text(source, path)
    if given:
        text = (
            "".join(
                f"# cycles[{i}] ({c.name}): {c.source or 'given in Python'}, "
                f"{c.time_s.size} samples\n"
                for i, c in given.items()
            )
            + text
        )
    spec = _validated(raw, path)
    inheritance = inheritance_of(raw["vehicles"])
    loaded = [
        given[i] if i in given else _load_cycle(entry, i, base, path)
        for i, entry in enumerate(spec.cycles)
    ]
    loaded = _tell_apart(list(spec.cycles), loaded, base)
    names = [c.name for c in loaded]
    problems = _cycle_name_problems(spec, loaded) + _reference_problems(spec, names)
    problems += combined_problems(spec.combined, names)
    vids = [v.id for v in spec.vehicles]
    if spec.baseline is not None and spec.baseline not in vids:
        problems.append(
            ("baseline", f"unknown vehicle {spec.baseline!r}; vehicles: {', '.join(vids)}")
        )
    if problems:
        raise ScenarioError(path, problems)
    studies, failures = _validate_studies(spec.studies, path)
    return Scenario(spec, loaded, path, text, base, studies, failures, inheritance)


def _python_cycles(source):
    """A mapping's cycles given as :class:`~roadload.cycles.Cycle` objects (a notebook's,
    from ``cycle_from_frame``), each replaced by its name for validation, by index."""
    if not isinstance(source, Mapping) or not isinstance(source.get("cycles"), list | tuple):
        return source, {}
    given = {i: c for i, c in enumerate(source["cycles"]) if isinstance(c, cyc.Cycle)}
    if not given:
        return source, {}
    cycles = [{"name": c.name, "file": "<python>"} if i in given else c
              for i, c in enumerate(source["cycles"])]  # fmt: skip
    return {**source, "cycles": cycles}, given


def inheritance_of(raw_vehicles: list) -> dict[str, tuple[str, frozenset[str]]]:
    """By vehicle id, the vehicle it inherits from and the top-level keys it gives
    itself (``inherits:`` as written, before it is resolved)."""
    return {
        v["id"]: (v["inherits"], frozenset(v) - {"id", "name", "inherits"})
        for v in raw_vehicles
        if isinstance(v, dict) and isinstance(v.get("inherits"), str)
    }


def _raw_and_text(source, path: Path | None) -> tuple[Any, str]:
    """The scenario as YAML would load it, and its YAML text."""
    if isinstance(source, Mapping):
        problems: list[tuple[str | None, str]] = []
        raw = _plain(source, [], problems)
        if problems:
            raise ScenarioError(path, problems)
        text = yaml.safe_dump(raw, sort_keys=False, allow_unicode=True)
    elif isinstance(source, str):
        text = source
        try:
            raw = load_yaml_text(text, path)
        except InputFileError as exc:
            raise ScenarioError(path, [(exc.where, exc.message)]) from None
    else:
        raise TypeError(
            f"parse_scenario takes YAML text or a mapping, not {type(source).__name__}; "
            "load_scenario reads a file"
        )
    return raw, text


def _validated(raw, path: Path | None) -> ScenarioFile:
    """The scenario mapping through ``inherits:`` and the schema."""
    if not isinstance(raw, dict):
        raise ScenarioError(path, [(None, "a scenario file must be a YAML mapping")])
    if isinstance(raw.get("vehicles"), list):
        raw = {**raw, "vehicles": _resolve_inheritance(raw["vehicles"], path)}
    try:
        spec = ScenarioFile.model_validate(raw)
    except ValidationError as err:
        raise ScenarioError(path, pydantic_problems(err)) from None

    return spec


def _cycle_name_problems(spec: ScenarioFile, loaded: list[cyc.Cycle]) -> list[tuple[str, str]]:
    """Cycles listed twice, names that clash or write the same files, ids of vehicles too."""
    problems: list[tuple[str, str]] = []
    names = [c.name for c in loaded]
    sources = [_source(e, c) for e, c in zip(spec.cycles, loaded, strict=True)]
    for i, n in enumerate(names):
        if n in names[:i]:
            j = names.index(n)
            if sources[j] == sources[i]:
                problems.append((f"cycles[{i}]", f"cycle {n!r} is listed twice"))
            else:
                problems.append(
                    (
                        f"cycles[{i}]",
                        f"cycle {n!r} has the name of cycles[{j}], a different cycle; "
                        "give them different names with name:",
                    )
                )
    problems += _name_collisions("vehicles", [v.id for v in spec.vehicles], ".id")
    problems += _name_collisions("cycles", names, "")
    problems += [
        (f"cycles[{i}]", f"cycle name {problem}; give the cycle a 'name:'")
        for i, n in enumerate(names)
        if (problem := formula_start_problem(n))
        and not (isinstance(spec.cycles[i], CycleSpec) and spec.cycles[i].name)
    ]
    return problems


def _reference_problems(spec: ScenarioFile, names: list[str]) -> list[tuple[str, str]]:
    """References given twice, or naming a vehicle or cycle the scenario does not have."""
    problems: list[tuple[str, str]] = []
    seen_refs: dict[tuple[str, str], int] = {}
    for i, r in enumerate(spec.references):
        key = (r.vehicle, r.cycle if r.cycle in names else _cycle_key(r.cycle))
        if key in seen_refs:
            problems.append(
                (
                    f"references[{i}]",
                    f"a second reference for vehicle {r.vehicle!r} on {r.cycle!r} "
                    f"(the first is references[{seen_refs[key]}]); give one per vehicle and cycle",
                )
            )
        seen_refs.setdefault(key, i)
    vids = {v.id for v in spec.vehicles}
    for i, r in enumerate(spec.references):
        if r.vehicle not in vids:
            problems.append(
                (
                    f"references[{i}].vehicle",
                    f"unknown vehicle {r.vehicle!r}; vehicles: {', '.join(sorted(vids))}",
                )
            )
        if r.cycle not in names and _cycle_key(r.cycle) not in names:
            problems.append(
                (
                    f"references[{i}].cycle",
                    f"cycle {r.cycle!r} is not in this scenario's cycles: {', '.join(names)}",
                )
            )
    return problems


_STUDY_ADAPTER = TypeAdapter(Study)


def _validate_studies(
    raws: list, path: Path | None
) -> tuple[list[tuple[int, Study]], list[StudyFailure]]:
    """The valid studies (with their index in the file) and the failures, one by one."""
    seen: set[str] = set()
    studies: list[tuple[int, Study]] = []
    failures: list[StudyFailure] = []

    def fail(i, raw, field, message):
        get = raw.get if isinstance(raw, dict) else (lambda _k, _d=None: None)
        sid, kind = get("id"), get("kind")
        failures.append(
            StudyFailure(
                index=i,
                id=sid if isinstance(sid, str) else None,
                kind=kind if isinstance(kind, str) else None,
                title=str(get("title") or ""),
                file=path,
                field=field,
                message=message,
            )
        )

    for i, raw in enumerate(raws):
        if isinstance(raw, dict) and raw.get("kind") not in STUDY_KINDS:
            fail(
                i,
                raw,
                "kind",
                f"unknown study kind {raw.get('kind')!r}; allowed: {', '.join(STUDY_KINDS)}",
            )
            continue
        try:
            study = _STUDY_ADAPTER.validate_python(raw)
        except ValidationError as err:
            for where, msg in pydantic_problems(err):
                if where and where.split(".")[0] in STUDY_KINDS:
                    where = where.partition(".")[2]  # drop the union's tag from the path
                fail(i, raw, where or None, msg)
            continue
        if output_key(study.id) in seen:
            fail(i, raw, "id", "another study has this id, or one that writes the same files")
            continue
        seen.add(output_key(study.id))
        studies.append((i, study))
    return studies, failures


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file (see the module docstring).

    Cycle and reference files named in it resolve against its folder. For YAML
    text or a mapping built in Python, use :func:`parse_scenario`.
    """
    if isinstance(path, Mapping):
        raise TypeError("load_scenario reads a file; pass a mapping to parse_scenario")
    path = Path(path)
    try:
        text = read_text(path, MAX_YAML_BYTES)
    except InputFileError as exc:
        raise ScenarioError(path, [(exc.where, exc.message)]) from None
    except FileNotFoundError:
        raise ScenarioError(path, [(None, "file not found")]) from None
    except IsADirectoryError:
        raise ScenarioError(path, [(None, "is a folder, not a scenario file")]) from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(path, [(None, f"not UTF-8 text ({exc.reason})")]) from None
    except OSError as exc:
        raise ScenarioError(path, [(None, f"cannot be read ({exc.strerror or exc})")]) from None
    return parse_scenario(text, path)


__all__ = [
    "LIMITS",
    "Constants",
    "FuelSpec",
    "Limit",
    "Reference",
    "Scenario",
    "ScenarioFile",
    "Vehicle",
    "field_limits",
    "load_scenario",
    "load_yaml_file",
    "parse_scenario",
]
