"""The engine's inputs as one flat, labelled list per vehicle.

The engine reads a vehicle through :func:`vehicle_parameters`, and the
workbook's Parameters sheet and the report's vehicle table print the same
list, so every number the method uses is shown once, with its symbol, unit
and equation.
"""

from __future__ import annotations

from dataclasses import dataclass

from .scenario import Constants, Vehicle


@dataclass(frozen=True)
class Parameter:
    name: str
    label: str
    symbol: str
    unit: str
    equation: str = ""


VEHICLE_PARAMETERS: tuple[Parameter, ...] = (
    Parameter("mass_kg", "Vehicle mass", "m", "kg", "Eq. (1), (2), (6)"),
    Parameter("drag_coefficient", "Drag coefficient", "C_D", "-", "Eq. (5)"),
    Parameter("frontal_area_m2", "Frontal area", "A_f", "m2", "Eq. (5)"),
    Parameter("engine_efficiency", "Engine efficiency", "eta_ICE", "-", "Eq. (15)"),
    Parameter("driveline_efficiency", "Driveline efficiency", "eta_DL", "-", "Eq. (15), (20)"),
    Parameter("recovery_efficiency", "Energy conversion efficiency", "eta_ME", "-", "Eq. (20)"),
    Parameter("fuel_density_kg_m3", "Fuel density", "rho_fuel", "kg/m3", "Eq. (15)"),
    Parameter("gcv_mj_kg", "Fuel gross calorific value", "GCV", "MJ/kg", "Eq. (15)"),
    Parameter("f0_n", "Road-load constant term", "f_0", "N", "road load"),
    Parameter("f1_n_per_kmh", "Road-load linear term", "f_1", "N/(km/h)", "road load"),
    Parameter("f2_n_per_kmh2", "Road-load quadratic term", "f_2", "N/(km/h)2", "road load"),
    # model parameters: present only for the model the vehicle chose
    Parameter("mu_s", "Static rolling resistance coefficient", "mu_s", "-", "Eq. (4)"),
    Parameter("mu_k", "Kinetic rolling resistance coefficient", "mu_k", "s/m", "Eq. (4)"),
    Parameter("f_r", "Rolling resistance coefficient", "f_r", "-", "Eq. (2)"),
    Parameter("reference_speed_kmh", "Reference speed", "V_ref", "km/h", "Eq. (22)"),
    Parameter("overall_ratio", "Overall ratio", "xi_0 xi_gb", "-", "Eq. (7)"),
    Parameter("gamma", "Rotating-mass factor", "gamma", "-", "Eq. (1)"),
)
CONSTANT_PARAMETERS: tuple[Parameter, ...] = (
    Parameter("g_m_s2", "Gravitational acceleration", "g", "m/s2", "Eq. (1), (2), (6)"),
    Parameter("air_density_kg_m3", "Air density", "rho_air", "kg/m3", "Eq. (5)"),
)
BY_NAME = {p.name: p for p in (*VEHICLE_PARAMETERS, *CONSTANT_PARAMETERS)}

ROLLING_MODELS = {
    "speed_linear": "Eq. (3): f_r = 0.01 (1 + V/160)",
    "static_kinetic": "Eq. (4): f_r = mu_s + mu_k V/3.6",
    "constant": "constant f_r",
    "road_load": "road-load coefficients: R_r + R_a = f0 + f1 V + f2 V^2, in place of Eq. (2)-(5)",
}
GAMMA_MODELS = {
    "speed_based": "Eq. (8) with Eq. (22): gamma = 1/(1.02 - 5.22/max(V, V_ref))",
    "gear_ratio": "Eq. (7): gamma = 1.04 + 0.0025 (xi_0 xi_gb)^2",
    "constant": "constant gamma",
}


def vehicle_parameters(vehicle: Vehicle) -> dict[str, float]:
    """Every number the engine reads from a vehicle, by parameter name."""
    out = {"mass_kg": vehicle.mass_kg}
    rl = vehicle.road_load
    if rl is None:
        out.update(
            drag_coefficient=vehicle.drag_coefficient, frontal_area_m2=vehicle.frontal_area_m2
        )
    else:
        out.update(f0_n=rl.f0_n, f1_n_per_kmh=rl.f1_n_per_kmh, f2_n_per_kmh2=rl.f2_n_per_kmh2)
    out |= {
        "engine_efficiency": vehicle.engine_efficiency,
        "driveline_efficiency": vehicle.driveline_efficiency,
        "recovery_efficiency": vehicle.recovery_efficiency,
        "fuel_density_kg_m3": vehicle.fuel.density_kg_m3,
        "gcv_mj_kg": vehicle.fuel.gcv_mj_kg,
    }
    rr, rm = vehicle.rolling_resistance, vehicle.rotating_masses
    if rl is not None:
        pass  # the road-load terms replace the rolling-resistance model
    elif rr.model == "static_kinetic":
        out.update(mu_s=rr.mu_s, mu_k=rr.mu_k)
    elif rr.model == "constant":
        out.update(f_r=rr.f_r)
    if rm.model == "speed_based":
        out.update(reference_speed_kmh=rm.reference_speed_kmh)
    elif rm.model == "gear_ratio":
        out.update(overall_ratio=rm.overall_ratio)
    elif rm.model == "constant":
        out.update(gamma=rm.gamma)
    return {k: float(v) for k, v in out.items()}


def constant_parameters(constants: Constants) -> dict[str, float]:
    return {
        "g_m_s2": float(constants.g_m_s2),
        "air_density_kg_m3": float(constants.air_density_kg_m3),
    }
