"""The range of a numeric input, and why it is that: one record per range.

The scenario schema (:mod:`roadload.schema`) enforces these ranges, the model
registry (:mod:`roadload.models`) gives one to every model parameter, and the
workbook's data validation and the documentation print them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydantic import Field


@dataclass(frozen=True)
class Limit:
    """The physically meaningful range of one numeric input, and why it is that."""

    low: float
    high: float
    unit: str
    reason: str
    low_inclusive: bool = True
    high_inclusive: bool = True

    def field(self, **extra) -> Any:
        """The pydantic ``Field`` that enforces this range (strict: no bools, no strings)."""
        bounds = {
            ("ge" if self.low_inclusive else "gt"): self.low,
            ("le" if self.high_inclusive else "lt"): self.high,
        }
        return Field(strict=True, **bounds, **extra)
