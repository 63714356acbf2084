"""A safe YAML loader that refuses duplicate keys.

PyYAML's loaders silently keep the last of two equal keys, so a scenario with
``mass_kg`` written twice would run with whichever came last. This loader
builds on :class:`yaml.SafeLoader` (no arbitrary objects; libyaml's CSafeLoader
when PyYAML has it) and raises instead.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from .errors import InputFileError
from .inputs import read_text


class DuplicateKeyError(yaml.constructor.ConstructorError):
    pass


_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""libyaml's safe loader where PyYAML has it (about ten times faster on a large scenario;
the same safe constructor), else the pure-Python one."""


class _UniqueKeySafeLoader(_SAFE_LOADER):
    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            self.flatten_mapping(node)
        seen: dict = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                continue  # the base class reports unhashable keys
            if key in seen:
                raise DuplicateKeyError(
                    None,
                    None,
                    f"duplicate key {key!r} (first at line {seen[key] + 1}, again at line "
                    f"{key_node.start_mark.line + 1}); each key may appear once",
                    key_node.start_mark,
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


MAX_YAML_BYTES = 16 * 2**20
"""Largest YAML file read [bytes]: a scenario of thousands of vehicles is a few MB; a
larger file is surely not a scenario (a 50 MB one took 23 s to be refused field by field)."""


def load_yaml_text(text: str, path: str | Path | None = None):
    """Parse YAML text safely, refusing duplicate keys; errors name ``path``."""
    try:
        return yaml.load(text, Loader=_UniqueKeySafeLoader)  # noqa: S506 - a SafeLoader subclass
    except RecursionError:  # PyYAML's composer recurses once per level of nesting
        raise InputFileError(
            path, None, "not valid YAML here: nested too deeply (hundreds of levels)"
        ) from None
    except DuplicateKeyError as exc:
        line = exc.problem_mark.line + 1 if exc.problem_mark else None
        raise InputFileError(path, f"line {line}" if line else None, exc.problem) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputFileError(path, where, f"not valid YAML: {problem}") from None


def load_yaml_file(path: str | Path):
    """Read and parse a YAML file safely (see :func:`load_yaml_text`); only a regular file
    is read (:func:`roadload.inputs.check_regular_file`)."""
    path = Path(path)
    try:
        text = read_text(path, MAX_YAML_BYTES)
    except FileNotFoundError:
        raise InputFileError(path, None, "file not found") from None
    except UnicodeDecodeError as exc:
        raise InputFileError(path, None, f"not UTF-8 text ({exc.reason})") from None
    except OSError as exc:
        raise InputFileError(path, None, f"cannot be read ({exc.strerror})") from None
    return load_yaml_text(text, path)
