"""Built-in fuels: density, gross calorific value and CO2 factor, each with its source.

The CO2 factors are tank to wheel (tailpipe) and count every carbon atom of the
fuel, biogenic ones included, as a test cell measures them: the petrol blends
are EPA's gasoline (8,887 g CO2 per US gallon = 2.348 kg/L, EPA-420-F-11-041,
the factor of 75 FR 25324) and ethanol by stoichiometry (C2H5OH at 789 kg/m3
gives two CO2 per molecule: 1.507 kg/L) mixed by volume; diesel is EPA's
10,180 g per US gallon = 2.689 kg/L (the same fact sheet, from 40 CFR 600.113).
They are typical values: a fuel's analysis gives its own.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Fuel:
    name: str
    density_kg_m3: float
    gcv_mj_kg: float
    source: str
    co2_kg_per_l: float
    """Tank-to-wheel CO2 [kg per litre burnt]."""
    co2_source: str


BUILTIN_FUELS: dict[str, Fuel] = {
    f.name: f
    for f in (
        Fuel(
            "E10",
            754.0,
            46.4,
            "the paper's Table 1 (Sustainability 2023, 15(6), 5344): rho_E10 = 754 kg/m3, "
            "GCV_E10 = 46.4 MJ/kg",
            2.264,
            "typical: 90 % by volume EPA's gasoline, 2.348 kg/L (8,887 g/US gal, "
            "EPA-420-F-11-041), 10 % ethanol, 1.507 kg/L by stoichiometry; tailpipe, "
            "biogenic CO2 included; not from the paper",
        ),
        Fuel(
            "E5",
            745.0,
            46.5,
            "typical EN 228 petrol: density inside the standard's 720-775 kg/m3 band, "
            "a typical gross calorific value of petrol; not from the paper, give measured "
            "values for design figures",
            2.306,
            "typical: 95 % by volume EPA's gasoline, 2.348 kg/L (8,887 g/US gal, "
            "EPA-420-F-11-041), 5 % ethanol, 1.507 kg/L by stoichiometry; tailpipe, "
            "biogenic CO2 included",
        ),
        Fuel(
            "diesel",
            832.0,
            45.6,
            "typical EN 590 diesel: density inside the standard's 820-845 kg/m3 band, "
            "a typical gross calorific value of diesel; not from the paper, give measured "
            "values for design figures",
            2.689,
            "typical: EPA's diesel, 10,180 g/US gal = 2.689 kg/L (EPA-420-F-11-041, "
            "from 40 CFR 600.113); tailpipe",
        ),
    )
}


FUEL_ALIASES: dict[str, tuple[str, str]] = {
    "petrol": ("E5", "'petrol' read as E5: EN 228 pump petrol, sold as E5 (and E10) in Europe"),
    "gasoline": ("E10", "'gasoline' read as E10: US pump gasoline is E10"),
}
"""Names a scenario may give for a built-in fuel (case-insensitive): (the fuel, the choice
as the fuel table's source text states it). Not fuels of their own."""


def builtin_fuel(name: str) -> tuple[Fuel, str] | None:
    """The built-in fuel a name or alias stands for (case-insensitive) and, for an alias,
    the choice it makes ("" for a fuel's own name); None for no built-in fuel."""
    if name in BUILTIN_FUELS:
        return BUILTIN_FUELS[name], ""
    by_lower = {k.lower(): f for k, f in BUILTIN_FUELS.items()}
    if name.lower() in by_lower:
        return by_lower[name.lower()], ""
    alias = FUEL_ALIASES.get(name.lower())
    if alias is None:
        return None
    return BUILTIN_FUELS[alias[0]], alias[1]
