"""Exceptions raised at roadload's input boundary.

Every message names the file, where in it the problem is, the bad value and
what is allowed, so that the CLI can print it as it is.
"""

from __future__ import annotations

from pathlib import Path

UNNAMED_SCENARIO = "<scenario>"
"""How a message names a scenario that was not read from a file (parsed from text)."""


def scenario_place(path: str | Path | None) -> str:
    """A scenario file as a message names it: its path, or :data:`UNNAMED_SCENARIO`."""
    return str(path) if path is not None else UNNAMED_SCENARIO


class RoadloadError(Exception):
    """Base class of every error roadload raises for bad input."""


class InputFileError(RoadloadError):
    """A problem in an input file, located by ``where`` (a field path or a row)."""

    def __init__(self, path: str | Path | None, where: str | None, message: str):
        self.path = None if path is None else Path(path)
        self.where = where
        self.message = message
        super().__init__(self.__str__())

    def __str__(self) -> str:
        parts = [str(self.path)] if self.path is not None else []
        if self.where:
            parts.append(self.where)
        parts.append(self.message)
        return ": ".join(parts)


class CycleError(InputFileError):
    """A bad drive-cycle file or cycle definition."""


class ScenarioError(InputFileError):
    """A bad scenario file; may carry several problems at once."""

    def __init__(self, path, problems: list[tuple[str | None, str]]):
        self.problems = list(problems)
        where, message = self.problems[0]
        super().__init__(path, where, message)

    def __str__(self) -> str:
        head = scenario_place(self.path)
        lines = [f"{where}: {msg}" if where else msg for where, msg in self.problems]
        if len(lines) == 1:
            return f"{head}: {lines[0]}"
        return head + ":\n" + "\n".join("  " + line for line in lines)


class ExportError(RoadloadError):
    """An exporter cannot represent what the scenario asks for."""


class OutputError(RoadloadError):
    """A report folder roadload may not write (not its own, holds an input, in use)."""


class UsageError(RoadloadError, ValueError):
    """A library function called with arguments it does not take (an unknown format, ...)."""


class UnknownResultError(RoadloadError, KeyError):
    """A vehicle, cycle or result asked for by name that is not there (a ``KeyError`` too)."""

    def __init__(self, message: str):
        self.message = message
        super().__init__(message)

    def __str__(self) -> str:  # KeyError would quote the message
        return self.message
