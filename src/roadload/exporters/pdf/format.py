"""How the report prints numbers, symbols, units and labels (text and Markup)."""

from __future__ import annotations

import math
import numbers

import numpy as np
from markupsafe import Markup, escape

from ...columns import BY_NAME as COLUMN_BY_NAME
from ...columns import REFERENCE_FIELDS, SUMMARY_FIELDS
from ...models import PARAMETER_BY_NAME
from ...units import split_unit
from .. import figures as figs

FIELD_BY_NAME = {f.name: f for f in (*SUMMARY_FIELDS, *REFERENCE_FIELDS)}
DECIMALS = {"L/100 km": 2, "%": 2, "km": 3, "s": 0, "L": 3, "MJ": 3, "N": 0, "kg": 0,
            "g/km": 1, "mpg (US)": 2, "mpg (UK)": 2, "kWh/100 km": 2, "kW": 1}  # fmt: skip
"""Decimals printed for a value by its unit; other numbers get 4 significant digits."""


DIMENSIONLESS = ("", "-", "1")
"""How the registries write a dimensionless unit: printed as nothing (a header) or "–"."""


def unit_html(unit: str) -> str:
    """A registry unit for print (``m/s2`` -> ``m/s²``); a dimensionless one as "–"."""
    return "\u2013" if unit in DIMENSIONLESS else figs.unit_text(unit)


def with_unit(text: str, unit: str) -> str:
    """A value and its unit in a sentence (``1550 kg``); no unit for a dimensionless one."""
    return text if unit in DIMENSIONLESS else f"{text} {figs.unit_text(unit)}"


def _no_minus_zero(out: str) -> str:
    """``-0.00`` and ``-0`` print as a zero: a value that rounds to 0 has no sign."""
    try:
        return out.lstrip("-") if float(out) == 0 else out
    except ValueError:
        return out


def symbol_html(symbol: str) -> Markup:
    """A registry symbol as HTML: ``F_W,X`` -> F<sub>W,X</sub>, ``eta_ICE`` -> η<sub>ICE</sub>."""
    out = []
    for kind, base, sub, sup in figs.symbol_tokens(symbol):
        if kind == "text":
            out.append(escape(base.replace("-", "\u2212")))
            continue
        if base in figs.GREEK_HTML:
            word = Markup(figs.GREEK_HTML[base])
        elif base in figs.DELTA:
            word = Markup("\u0394<i>{}</i>").format(figs.DELTA[base])
        elif len(base) == 1:
            word = Markup("<i>{}</i>").format(base)
        else:
            word = escape(base)
        if sub:
            word += Markup("<sub>{}</sub>").format(sub)
        if sup:
            word += Markup("<sup>{}</sup>").format(sup)
        out.append(word)
    return Markup('<span class="sym">{}</span>').format(Markup("").join(out))


def fmt(value, unit: str = "") -> str:
    """A number as printed in the report's tables (decimals by unit, '–' for none)."""
    if value is None:
        return "\u2013"
    if isinstance(value, str):
        return value
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if not isinstance(value, numbers.Real):
        return str(value)
    v = float(value)
    if not math.isfinite(v):
        return "\u2013"
    if unit in DECIMALS:
        return _no_minus_zero(f"{v:.{DECIMALS[unit]}f}")
    return _no_minus_zero(f"{v:.4g}")


def significant(value: float, unit: str = "", digits: int = 4) -> str:
    """A solved or swept value with the digits that tell it apart: 1578.6 kg, 0.2949."""
    v = float(value)
    if unit == "kg" or abs(v) >= 1000:
        return _no_minus_zero(f"{v:.1f}")
    return _no_minus_zero(f"{v:.{digits}g}")


def distinct(values, digits: int = 3) -> int:
    """The decimals that print the values apart, with at least ``digits`` significant."""
    vals = sorted({float(v) for v in values if math.isfinite(float(v))})
    top = max((abs(v) for v in vals), default=0.0)
    start = max(0, digits - 1 - math.floor(math.log10(top))) if top > 0 else 0
    for d in range(start, 10):
        if len({f"{v:.{d}f}" for v in vals}) == len(vals):
            return d
    return 10


def fmt_parameter(value: float) -> Markup:
    """A parameter value as in the paper's Table 1: ``1200``, ``0.3``, ``8.8 × 10⁻⁵``."""
    v = float(value)
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e6):
        mant, exp = f"{v:.4e}".split("e")
        mant = mant.rstrip("0").rstrip(".")
        return Markup("{} \u00d7 10<sup>{}</sup>").format(mant, int(exp))
    return Markup(escape(f"{v:.6g}"))


def field_label(name: str) -> tuple[str, str, str]:
    """(label, symbol, unit) of a result column: registry first, else from its name."""
    if name in FIELD_BY_NAME:
        f = FIELD_BY_NAME[name]
        return f.description, "", f.unit
    if name in COLUMN_BY_NAME:
        c = COLUMN_BY_NAME[name]
        return c.description, c.symbol, c.unit
    if name in PARAMETER_BY_NAME:
        p = PARAMETER_BY_NAME[name]
        return p.label, p.symbol, p.unit
    base, unit = split_unit(name)  # a study column in no registry: its name's suffix
    return base.replace("_", " "), "", unit


def capital(text: str) -> str:
    """The text with its first letter upper case."""
    return text[:1].upper() + text[1:]


def lower(label: str) -> str:
    """A registry label inside a sentence: 'Vehicle mass' -> 'vehicle mass' (not 'GCV')."""
    return label[:1].lower() + label[1:] if label[1:2].islower() else label


def axis_text(label: str, unit: str) -> str:
    """An axis label from a field's label and unit: ``Vehicle mass [kg]``."""
    return capital(label) + (f" [{figs.unit_text(unit)}]" if unit else "")


def fmt_entered(value: float, entered: str | None) -> Markup:
    """A parameter's SI value and, when the scenario gave it in other units, as entered."""
    if not entered:
        return fmt_parameter(value)
    return Markup('{} <span class="entered">(entered as {})</span>').format(
        fmt_parameter(value), entered
    )
