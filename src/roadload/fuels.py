"""Built-in fuels: density and gross calorific value, each with its source."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Fuel:
    name: str
    density_kg_m3: float
    gcv_mj_kg: float
    source: str


BUILTIN_FUELS: dict[str, Fuel] = {
    f.name: f
    for f in (
        Fuel(
            "E10",
            754.0,
            46.4,
            "the paper's Table 1 (Sustainability 2023, 15(6), 5344): rho_E10 = 754 kg/m3, "
            "GCV_E10 = 46.4 MJ/kg",
        ),
        Fuel(
            "E5",
            745.0,
            46.5,
            "typical EN 228 petrol: density inside the standard's 720-775 kg/m3 band, "
            "a typical gross calorific value of petrol; not from the paper, give measured "
            "values for design figures",
        ),
        Fuel(
            "diesel",
            832.0,
            45.6,
            "typical EN 590 diesel: density inside the standard's 820-845 kg/m3 band, "
            "a typical gross calorific value of diesel; not from the paper, give measured "
            "values for design figures",
        ),
    )
}
