"""Where roadload finds the data it ships: built-in cycles and report templates.

The single source of both is the project's top-level ``cycles/`` and
``templates/`` folders. A wheel carries copies inside the package
(``roadload/_data/``); a checkout or an editable install reads the top-level
folders directly.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """The folder ``name`` (``cycles`` or ``templates``) as shipped with roadload."""
    installed = _PACKAGE_DIR / "_data" / name
    if installed.is_dir():
        return installed
    checkout = _PACKAGE_DIR.parent.parent / name
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(
        f"roadload's {name}/ folder is missing: looked in {installed} and {checkout}"
    )
