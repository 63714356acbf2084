"""The one home of the checks every input reader makes before and while reading.

* :func:`check_regular_file`: only regular files are read. A FIFO would make a
  reader hang, a device (``/dev/zero``, also through a symlink) would feed it
  without end, a folder cannot be read at all. The check is an ``os.stat`` of
  the resolved path, made before the file is opened.
* :func:`spreadsheet_not_read`: a spreadsheet format roadload does not read
  (macros, .xls, .xlsb, .ods) is refused by its suffix, named, with what to
  save it as instead; the scenario and the cycle readers word it the same.
* :func:`excerpt`: an error quotes at most :data:`EXCERPT_CHARS` characters of
  a file's content, with control characters replaced, so that a message can
  be printed as it is and never carries a line of some file at length.
"""

from __future__ import annotations

import hashlib
import os
import stat
from pathlib import Path

from .errors import InputFileError

EXCERPT_CHARS = 40
"""Most characters of a file's content an error message quotes."""

SPREADSHEETS_NOT_READ = {
    ".xlsm": "a macro-enabled workbook (.xlsm)",
    ".xltm": "a macro-enabled template (.xltm)",
    ".xls": "the old Excel format .xls",
    ".xlsb": "a binary workbook (.xlsb)",
    ".ods": "an OpenDocument spreadsheet (.ods)",
}
"""Spreadsheet formats refused by their suffix (roadload reads .xlsx), as a message names them."""


def spreadsheet_not_read(path: str | Path, instead: str) -> str | None:
    """Why ``path`` is not read, if its suffix is a spreadsheet format roadload refuses:
    ``"the old Excel format .xls is not read; " + instead``; else None."""
    what = SPREADSHEETS_NOT_READ.get(Path(path).suffix.lower())
    return None if what is None else f"{what} is not read; {instead}"


_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def check_regular_file(path: str | Path, error: type[InputFileError] = InputFileError) -> Path:
    """The resolved path of ``path`` if it is a regular file; else ``error`` (never opened).

    Symlinks are followed first, so a link to ``/dev/zero`` is refused as the
    character device it resolves to; the message shows that resolved path.
    ``error`` is raised as ``error(path, None, message)``.
    """
    path = Path(path)
    try:
        resolved = path.resolve(strict=True)
        mode = os.stat(resolved).st_mode
    except FileNotFoundError:
        raise error(path, None, "file not found") from None
    except RuntimeError:  # a symlink loop (Python < 3.13)
        raise error(path, None, "cannot be read (a loop of symbolic links)") from None
    except OSError as exc:
        raise error(path, None, f"cannot be read ({exc.strerror})") from None
    if not stat.S_ISREG(mode):
        kind = next((name for test, name in _KINDS if test(mode)), "not a regular file")
        via = "" if resolved == path.absolute() else f"resolves to {resolved}, which "
        raise error(path, None, f"{via}is {kind}, not a regular file; only regular files are read")
    return resolved


def sha256_of(path: str | Path) -> str:
    """The SHA-256 of a file's bytes, hex: how reports and manifests name an input or output."""
    h = hashlib.sha256()
    with Path(path).open("rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 16), b""):
            h.update(chunk)
    return h.hexdigest()


def read_text(
    path: str | Path,
    max_bytes: int,
    error: type[InputFileError] = InputFileError,
    what: str = "a YAML file",
) -> str:
    """A regular file's UTF-8 text, refused unread (``error``) when larger than ``max_bytes``."""
    resolved = check_regular_file(path, error)
    size = resolved.stat().st_size
    if size > max_bytes:
        raise error(
            Path(path),
            None,
            f"the file has {size:,} bytes, more than the {max_bytes:,} {what} may have",
        )
    return resolved.read_text(encoding="utf-8")


def excerpt(text, limit: int = EXCERPT_CHARS) -> str:
    """At most ``limit`` characters of ``text``, control characters as '?', cut with '...'."""
    text = "".join(ch if ch.isprintable() else "?" for ch in str(text)[: limit + 1])
    return text if len(text) <= limit else text[: limit - 3] + "..."


def quoted(value) -> str:
    """A cell or name for a message: ``repr`` of its :func:`excerpt` (a string) or the value."""
    if isinstance(value, str):
        return repr(excerpt(value))
    return excerpt(repr(value))


def is_inside(path: Path, folder: Path) -> bool:
    """Whether ``path`` (resolved, symlinks followed) lies in ``folder`` (resolved)."""
    try:
        return Path(path).resolve().is_relative_to(Path(folder).resolve())
    except (OSError, RuntimeError):
        return False
