"""Problems found in a run, as records: warnings on inputs and studies that could not run.

They travel as data (file, place, message) from where they are found to every
reader: the terminal, ``summary.json``, the PDF and the workbook.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


def _located(file: Path | None, where: str | None, message: str) -> str:
    parts = [str(file) if file is not None else "<scenario>"]
    if where:
        parts.append(where)
    parts.append(message)
    return ": ".join(parts)


@dataclass(frozen=True)
class InputWarning:
    """An input that was accepted but looks wrong (``--strict`` makes it an error)."""

    code: str
    """A short stable name of the check, e.g. ``acceleration`` or ``mass``."""
    file: Path | None
    """The scenario file (or the cycle file the warning is about)."""
    where: str | None
    """The field path or the cycle, e.g. ``vehicles[0].mass_kg`` or ``cycles[1] (route)``."""
    message: str

    def __str__(self) -> str:
        return _located(self.file, self.where, self.message)

    def as_dict(self) -> dict:
        return {
            "code": self.code,
            "file": None if self.file is None else str(self.file),
            "where": self.where,
            "message": self.message,
        }


@dataclass(frozen=True)
class StudyFailure:
    """A study of the scenario that could not run; the rest of the scenario stands."""

    index: int
    """Its position in the scenario's ``studies:`` list."""
    id: str | None
    kind: str | None
    title: str
    file: Path | None
    field: str | None
    """The field of the study at fault, where one is."""
    message: str
    internal: bool = False
    """True when the failure is a bug in roadload, not bad input."""

    @property
    def label(self) -> str:
        return f"studies[{self.index}]" + (f" ({self.id})" if self.id else "")

    def __str__(self) -> str:
        where = self.label + (f": {self.field}" if self.field else "")
        return _located(self.file, where, self.message)

    def as_dict(self) -> dict:
        return {
            "index": self.index,
            "id": self.id,
            "kind": self.kind,
            "title": self.title,
            "field": self.field,
            "message": self.message,
            "internal": self.internal,
        }


__all__ = ["StudyFailure", "InputWarning"]
