"""Names of the files a scenario writes, from its ids: read and written alike.

Validation (:mod:`roadload.scenario`) refuses ids that would write the same
files; the writers (:mod:`roadload.report`, :mod:`roadload.exporters`) name
the files. Both read these two functions.
"""

from __future__ import annotations

import re

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def safe_name(text: str, default: str = "unnamed") -> str:
    """A file or folder name from an id: no separators, no leading dot, never '..'."""
    name = _UNSAFE.sub("_", str(text)).strip("._") or default
    return name[:120]


def output_key(name: str) -> str:
    """Ids with the same key write the same files: ``a`` and ``a/``, ``Car`` and ``car``."""
    return safe_name(name).casefold()
