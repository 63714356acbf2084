"""Model comparisons: rolling-resistance and rotating-mass models side by side."""

from __future__ import annotations

import pandas as pd

from ..engine import interval_table
from ..models import get as registered_model
from ..scenario import Scenario
from ..schema import MODEL_CLASSES, ModelsStudy
from ..study_results import ModelsResult
from ..summary import totals
from .common import StudyError, study_cycles, study_vehicles

_MODEL_KEYS = {cls: key for key, cls in MODEL_CLASSES.items()}


def describe_model(model) -> str:
    """A model and its parameters, in words: 'Eq. (4): mu_s = 0.012, mu_k = 8.8e-05'."""
    base = registered_model(*_MODEL_KEYS[type(model)]).summary.split(":")[0]
    params = {k: v for k, v in model.model_dump().items() if k != "model"}
    return base + (": " + ", ".join(f"{k} = {v:g}" for k, v in params.items()) if params else "")


def run_models(scenario: Scenario, index: int, study: ModelsStudy):
    vehicles = study_vehicles(scenario, index, study, study.vehicles)
    cycles = study_cycles(scenario, index, study, study.cycles)
    rows, series = [], []
    for vehicle in vehicles:
        if vehicle.road_load is not None:
            raise StudyError(
                scenario,
                index,
                study,
                "vehicles",
                f"vehicle '{vehicle.id}' gives road_load coefficients: it has no "
                "rolling-resistance model to compare",
            )
        gammas = study.rotating_masses or [vehicle.rotating_masses]
        for rr in study.rolling_resistance:
            for rm in gammas:
                variant = vehicle.model_copy(
                    update={"rolling_resistance": rr, "rotating_masses": rm}
                )
                for cycle in cycles:
                    table = interval_table(cycle, variant, scenario.constants)
                    figures = totals(table)
                    if vehicle is vehicles[0] and cycle is cycles[0]:
                        # the forces over time, as the paper's Figures 15-16 and 18
                        series.append(
                            pd.DataFrame(
                                {
                                    "time_s": table["time_s"],
                                    "rolling_resistance": describe_model(rr),
                                    "rotating_masses": describe_model(rm),
                                    "force_rolling_n": table["force_rolling_n"],
                                    "force_inertia_n": table["force_inertia_n"],
                                }
                            )
                        )
                    rows.append(
                        {
                            "vehicle": vehicle.id,
                            "cycle": cycle.name,
                            "rolling_resistance_model": rr.model,
                            "rolling_resistance": describe_model(rr),
                            "rotating_masses_model": rm.model,
                            "rotating_masses": describe_model(rm),
                            **figures,
                        }
                    )
    return ModelsResult(
        id=study.id,
        title=study.title or "Rolling-resistance and rotating-mass models",
        table=pd.DataFrame(rows),
        series=pd.concat(series, ignore_index=True),
        vehicles=tuple(v.id for v in vehicles),
        cycles=tuple(c.name for c in cycles),
        rolling_resistance=tuple(describe_model(m) for m in study.rolling_resistance),
        series_vehicle=vehicles[0].id,
        series_cycle=cycles[0].name,
    )
