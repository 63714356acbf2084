"""Studies: sweeps, model comparisons, the inverse problem (Section 6), reference series.

Each study of a scenario becomes a :class:`roadload.study_results.StudyResult`
of its kind (a table and typed details). A study that cannot run raises :class:`StudyError`,
whose message names the scenario file, the study and the field; the scenario's
other results and studies are unaffected.
"""

from __future__ import annotations

import difflib
from pathlib import Path

import numpy as np
import pandas as pd
from pydantic import ValidationError

from . import equations as eq
from .columns import SUMMARY_FIELDS
from .cycles import canonical_name, parse_number, read_csv_rows
from .engine import interval_table, sweep_sums
from .errors import InputFileError, RoadloadError
from .inputs import quoted
from .parameters import GAMMA_MODELS, ROLLING_MODELS, constant_parameters, vehicle_parameters
from .problems import StudyFailure
from .scenario import (
    CompareStudy,
    ConstantRolling,
    Constants,
    ModelsStudy,
    Scenario,
    SolveStudy,
    SpeedLinearRolling,
    StaticKineticRolling,
    SweepStudy,
    Vehicle,
    pydantic_problems,
)
from .study_results import (
    CompareResult,
    ModelsResult,
    SignalStatistics,
    SkippedVehicle,
    SolveResult,
    SolveTarget,
    StudyResult,
    SweepResult,
)
from .summary import figures_from_sums, totals
from .units import split_unit

FIGURES = tuple(f.name for f in SUMMARY_FIELDS)
MAX_VALUES = 1_000_000
"""Most values a study evaluates (a sweep's range is refused beyond it, likewise here)."""
RollingModels = SpeedLinearRolling | StaticKineticRolling | ConstantRolling


class StudyError(RoadloadError):
    def __init__(self, scenario: Scenario, index: int, study, field: str | None, message: str):
        self.message = message
        self.failure = StudyFailure(
            index, study.id, study.kind, study.title, scenario.path, field, message
        )
        super().__init__(str(self.failure))


# --------------------------------------------------------------------------
# Fields a study may vary
# --------------------------------------------------------------------------

FIELDS: dict[str, str] = {
    "mass_kg": "mass_kg",
    "drag_coefficient": "drag_coefficient",
    "frontal_area_m2": "frontal_area_m2",
    "engine_efficiency": "engine_efficiency",
    "driveline_efficiency": "driveline_efficiency",
    "recovery_efficiency": "recovery_efficiency",
    "fuel.density_kg_m3": "fuel_density_kg_m3",
    "fuel.gcv_mj_kg": "gcv_mj_kg",
    "rolling_resistance.f_r": "f_r",
    "rolling_resistance.mu_s": "mu_s",
    "rolling_resistance.mu_k": "mu_k",
    "rotating_masses.reference_speed_kmh": "reference_speed_kmh",
    "rotating_masses.overall_ratio": "overall_ratio",
    "rotating_masses.gamma": "gamma",
    "road_load.f0_n": "f0_n",
    "road_load.f1_n_per_kmh": "f1_n_per_kmh",
    "road_load.f2_n_per_kmh2": "f2_n_per_kmh2",
    "constants.g_m_s2": "g_m_s2",
    "constants.air_density_kg_m3": "air_density_kg_m3",
}
"""Field path (as in the scenario) -> engine parameter name."""


def resolve_field(name: str) -> str:
    """The full field path for a path or an unambiguous last component."""
    if name in FIELDS:
        return name
    matches = [f for f in FIELDS if f.rsplit(".", 1)[-1] == name]
    if len(matches) == 1:
        return matches[0]
    close = difflib.get_close_matches(name, list(FIELDS), n=1, cutoff=0.6)
    hint = f"did you mean '{close[0]}'? " if close else ""
    raise KeyError(f"unknown field {name!r}: {hint}fields a study can vary: {', '.join(FIELDS)}")


def column_of(field: str) -> str:
    """The CSV column named after a field: its last component (``reference_speed_kmh``)."""
    return field.rsplit(".", 1)[-1]


def _vehicle_dict(vehicle: Vehicle) -> dict:
    data = vehicle.model_dump(exclude_none=True)
    if vehicle.road_load is not None:
        for k in ("drag_coefficient", "frontal_area_m2", "rolling_resistance"):
            data.pop(k, None)
        rl = vehicle.road_load
        data["road_load"] = {
            "f0_n": rl.f0_n,
            "f1_n_per_kmh": rl.f1_n_per_kmh,
            "f2_n_per_kmh2": rl.f2_n_per_kmh2,
        }
    return data


def with_field(
    vehicle: Vehicle, constants: Constants, field: str, value: float
) -> tuple[Vehicle, Constants]:
    """A copy of the vehicle (or the constants) with one field set, validated as in a file."""
    head, _, leaf = field.rpartition(".")
    if head == "constants":
        data = constants.model_dump()
        data[leaf] = value
        return vehicle, Constants.model_validate(data)
    data = _vehicle_dict(vehicle)
    target = data.setdefault(head, {}) if head else data
    target[leaf] = value
    return Vehicle.model_validate(data), constants


def _cannot_vary(vehicle: Vehicle, field: str) -> str | None:
    """Why a vehicle has no such field to vary (a field path of :data:`FIELDS`), or None."""
    if field.startswith("constants.") or FIELDS[field] in vehicle_parameters(vehicle):
        return None
    head = field.split(".")[0]
    if vehicle.road_load is not None and head in ("rolling_resistance", "drag_coefficient"):
        return "it gives road_load coefficients instead"
    if head in ("rolling_resistance", "rotating_masses"):
        model = getattr(vehicle, head).model
        return f"its {head} model is '{model}', which has no {column_of(field)}"
    if head == "road_load":
        return "it has no road_load coefficients"
    return "it gives road_load coefficients instead"


def _resolved_field(scenario, index, study, field_name: str) -> str:
    try:
        return resolve_field(field_name)
    except KeyError as exc:
        raise StudyError(scenario, index, study, "field", exc.args[0]) from None


def _check_field(scenario, index, study, vehicle: Vehicle, field_name: str) -> tuple[str, str]:
    """(field path, parameter) for a study's field, or a StudyError saying why not."""
    field = _resolved_field(scenario, index, study, field_name)
    why = _cannot_vary(vehicle, field)
    if why is not None:
        usable = [f for f, p in FIELDS.items() if p in vehicle_parameters(vehicle)]
        raise StudyError(
            scenario,
            index,
            study,
            f"field {field_name!r}",
            f"vehicle '{vehicle.id}' cannot vary it: {why}; fields it can vary: "
            + ", ".join(usable),
        )
    return field, FIELDS[field]


def _validated(scenario, index, study, vehicle, field, value):
    try:
        return with_field(vehicle, scenario.constants, field, value)
    except ValidationError as err:
        where, msg = pydantic_problems(err)[0]
        raise StudyError(
            scenario,
            index,
            study,
            f"field {field!r}",
            f"value {_number(value)} is not allowed: {msg}",
        ) from None


def _number(x: float) -> str:
    """A number as short as it reads (1200, 0.3), but whole where short would round it."""
    short = f"{x:g}"
    return short if float(short) == x else repr(float(x))


def _vehicles(scenario, index, study, ids) -> list[Vehicle]:
    if ids is None:
        return list(scenario.vehicles)
    known = {v.id: v for v in scenario.vehicles}
    out = []
    for vid in ids:
        if vid not in known:
            raise StudyError(
                scenario,
                index,
                study,
                "vehicles",
                f"unknown vehicle {vid!r}; vehicles: {', '.join(known)}",
            )
        out.append(known[vid])
    return out


def _cycles(scenario, index, study, names, field="cycles"):
    by_name = {c.name: c for c in scenario.cycles}
    if names is None:
        return list(scenario.cycles)
    out = []
    for name in names:
        key = canonical_name(name) or name
        if key not in by_name:
            raise StudyError(
                scenario,
                index,
                study,
                field,
                f"cycle {name!r} is not in this scenario's cycles: {', '.join(by_name)}",
            )
        out.append(by_name[key])
    return out


def _figures_frame(figures: dict, n: int) -> dict:
    return {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)) for k, v in figures.items()}


# --------------------------------------------------------------------------
# Sweeps
# --------------------------------------------------------------------------


def sweep_rows(cycle, vehicle, constants, parameter, values) -> dict[str, np.ndarray]:
    """Summary figures of a vehicle on a cycle for every value of a parameter (vectorised)."""
    sums, fmax = sweep_sums(cycle, vehicle, constants, parameter, values)
    return figures_from_sums(sums, fmax)


def _derived(field: str, values: np.ndarray) -> dict[str, np.ndarray]:
    """Extra columns a field calls for: Table 2 for the reference speed of Eq. (22)."""
    if field == "rotating_masses.reference_speed_kmh":
        gamma = eq.rotating_mass_factor_at_speed(values)
        # Eq. (23) has no real ratio for a gamma below 1.04 (V_ref above 89 km/h): left
        # empty (NaN) there, not taken as the square root of a negative number
        reachable = gamma >= eq.GAMMA_RATIO_BASE
        ratio = np.full(values.shape, np.nan)
        ratio[reachable] = eq.overall_ratio_from_rotating_mass_factor(gamma[reachable])
        return {"gamma_at_reference_speed": gamma, "overall_ratio": ratio}  # Eq. (8), (23)
    return {}


def run_sweep(scenario: Scenario, index: int, study: SweepStudy):
    values = np.asarray(study.value_list(), dtype=float)
    vehicles = _vehicles(scenario, index, study, study.vehicles)
    cycles = _cycles(scenario, index, study, study.cycles)
    field = _resolved_field(scenario, index, study, study.field)
    if study.vehicles is None:  # every vehicle: those without the field are skipped, and said
        skipped = [
            {"vehicle": v.id, "reason": why}
            for v in vehicles
            if (why := _cannot_vary(v, field)) is not None
        ]
        if len(skipped) < len(vehicles):  # none has it: the first one says why, below
            names = {s["vehicle"] for s in skipped}
            vehicles = [v for v in vehicles if v.id not in names]
    else:
        skipped = []  # a vehicle the study names must have the field
    frames = []
    for vehicle in vehicles:
        field, parameter = _check_field(scenario, index, study, vehicle, study.field)
        for value in {values.min(), values.max()}:  # the ranges allowed are intervals
            _validated(scenario, index, study, vehicle, field, float(value))
        column = column_of(field)
        for cycle in cycles:
            figures = sweep_rows(cycle, vehicle, scenario.constants, parameter, values)
            frames.append(
                pd.DataFrame(
                    {
                        column: values,
                        **_derived(field, values),
                        "vehicle": vehicle.id,
                        "cycle": cycle.name,
                        **_figures_frame(figures, values.size),
                    }
                )
            )
    table = pd.concat(frames, ignore_index=True)
    return SweepResult(
        id=study.id,
        title=study.title or f"Sweep of {field}",
        table=table,
        field=field,
        column=column_of(field),
        values=tuple(values.tolist()),
        vehicles=tuple(v.id for v in vehicles),
        cycles=tuple(c.name for c in cycles),
        skipped=tuple(SkippedVehicle(**s) for s in skipped),
    )


# --------------------------------------------------------------------------
# Model comparison
# --------------------------------------------------------------------------


def describe_model(model) -> str:
    """A model and its parameters, in words: 'Eq. (4): mu_s = 0.012, mu_k = 8.8e-05'."""
    names = ROLLING_MODELS if isinstance(model, RollingModels) else GAMMA_MODELS
    base = names[model.model].split(":")[0]
    params = {k: v for k, v in model.model_dump().items() if k != "model"}
    return base + (": " + ", ".join(f"{k} = {v:g}" for k, v in params.items()) if params else "")


def run_models(scenario: Scenario, index: int, study: ModelsStudy):
    vehicles = _vehicles(scenario, index, study, study.vehicles)
    cycles = _cycles(scenario, index, study, study.cycles)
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


# --------------------------------------------------------------------------
# The inverse problem (Section 6)
# --------------------------------------------------------------------------


def _brentq():
    """scipy's Brent root finder, imported only when a solve study runs (0.3 s, 36 MiB)."""
    from scipy.optimize import brentq

    return brentq


def run_solve(scenario: Scenario, index: int, study: SolveStudy):
    (vehicle,) = _vehicles(scenario, index, study, [study.vehicle])
    (cycle,) = _cycles(scenario, index, study, [study.cycle], field="cycle")
    field, parameter = _check_field(scenario, index, study, vehicle, study.field)
    if study.figure not in FIGURES:
        raise StudyError(
            scenario,
            index,
            study,
            "figure",
            f"unknown figure {study.figure!r}; figures: {', '.join(FIGURES)}",
        )
    lo, hi = study.bounds
    for value in (lo, hi):
        _validated(scenario, index, study, vehicle, field, value)
    if study.published_value is not None:  # compared with the solution by Eq. (18)
        try:
            with_field(vehicle, scenario.constants, field, study.published_value)
        except ValidationError as err:
            raise StudyError(
                scenario,
                index,
                study,
                "published_value",
                f"{_number(study.published_value)} is not a value of {field}: "
                + pydantic_problems(err)[0][1],
            ) from None

    if isinstance(study.target, float | int):
        target_value, target_vehicle_figures = float(study.target), None
        target_desc = SolveTarget(target_value)
    else:
        tv = study.target
        if tv.figure not in FIGURES:
            raise StudyError(
                scenario,
                index,
                study,
                "target.figure",
                f"unknown figure {tv.figure!r}; figures: {', '.join(FIGURES)}",
            )
        (other,) = _vehicles(scenario, index, study, [tv.vehicle])
        target_vehicle_figures = totals(interval_table(cycle, other, scenario.constants))
        target_value = target_vehicle_figures[tv.figure]
        target_desc = SolveTarget(target_value, other.id, tv.figure)

    def figure_at(x: float) -> dict:
        v, c = with_field(vehicle, scenario.constants, field, x)
        return totals(interval_table(cycle, v, c))

    def residual(x: float) -> float:
        return figure_at(x)[study.figure] - target_value

    f_lo, f_hi = figure_at(lo)[study.figure], figure_at(hi)[study.figure]
    r_lo, r_hi = f_lo - target_value, f_hi - target_value
    unit = _unit(field)
    at_bounds = f"{study.figure} is {f_lo:.6g} at {lo:g}{unit} and {f_hi:.6g} at {hi:g}{unit}"
    if not (np.isfinite(r_lo) and np.isfinite(r_hi) and np.isfinite(target_value)):
        # a figure undefined at a bound (no distance, no fuel) has no crossing to find
        raise StudyError(
            scenario,
            index,
            study,
            "figure",
            f"{at_bounds}, the target {target_value:.6g}: a solve needs the figure and the "
            "target defined at both bounds (per 100 km needs a distance, a saving needs fuel)",
        )
    if np.sign(r_lo) * np.sign(r_hi) > 0:
        raise StudyError(
            scenario,
            index,
            study,
            f"field {field!r}",
            f"no crossing in [{lo:g}, {hi:g}]{unit}: {at_bounds}, the target is "
            f"{target_value:.6g} (both {'above' if r_lo > 0 else 'below'} it); widen the bounds",
        )
    # The figures are piecewise linear in the field (max(W, 0) switches interval by
    # interval), so Brent's bracketing method converges in a few steps; xtol far
    # below the 0.1 kg the issue asks for.
    try:
        solution = (
            lo
            if r_lo == 0
            else hi
            if r_hi == 0
            else _brentq()(residual, lo, hi, xtol=1e-9 * max(1.0, abs(hi)))
        )
    except (ValueError, RuntimeError) as exc:  # no convergence: the figure jumps or is undefined
        raise StudyError(
            scenario, index, study, f"field {field!r}", f"{at_bounds}: no solution found ({exc})"
        ) from None
    at_solution = figure_at(solution)

    step = study.step or (hi - lo) / 12
    if (hi - lo) / step > MAX_VALUES:
        raise StudyError(
            scenario,
            index,
            study,
            "step",
            f"{step:g} gives more than {MAX_VALUES:,} values over the bounds; use a larger step",
        )
    values = np.unique(np.r_[np.arange(lo, hi + step * 1e-9, step), solution])
    rows = sweep_rows(cycle, vehicle, scenario.constants, parameter, values)
    column = column_of(field)
    table = pd.DataFrame(
        {
            column: values,
            "vehicle": vehicle.id,
            "cycle": cycle.name,
            study.figure: rows[study.figure],
            "target": target_value,
            "difference": rows[study.figure] - target_value,
            "is_solution": values == solution,
        }
    )
    published = {}
    if study.published_value is not None:
        published = {
            "published_value": study.published_value,
            "published_source": study.published_source,
            "difference": float(solution) - study.published_value,
            "difference_pct": (
                eq.difference_pct(study.published_value, float(solution))
                if study.published_value
                else None
            ),
        }
    return SolveResult(
        id=study.id,
        title=study.title or f"{column} at which {study.figure} meets the target",
        table=table,
        field=field,
        column=column,
        vehicle=vehicle.id,
        cycle=cycle.name,
        figure=study.figure,
        target=target_desc,
        bounds=(lo, hi),
        solution=float(solution),
        figures_at_solution=at_solution,
        target_vehicle_figures=target_vehicle_figures,
        **published,
    )


def _unit(field: str) -> str:
    """The field's unit with a leading space, for a message ("1200 kg"), or ""."""
    unit = split_unit(column_of(field))[1]
    return f" {unit}" if unit else ""


# --------------------------------------------------------------------------
# Comparison with a reference time series
# --------------------------------------------------------------------------

REFERENCE_SIGNALS = {
    "force_wheel_n": "force_wheel_n",
    "force_rolling_n": "force_rolling_n",
    "force_aero_n": "force_aero_n",
    "force_inertia_n": "force_inertia_n",
    "speed_kmh": "speed_kmh",
    "fuel_l": "fuel_cum_l",
}
"""Signal a reference file may give -> the engine column it is compared with
(``fuel_l`` in a reference file is cumulative)."""
TORQUE_COLUMN = "transmission_torque_nm"


def read_reference_series(path: Path) -> pd.DataFrame:
    """A reference time series: ``time_s`` plus any of :data:`REFERENCE_SIGNALS`.

    ``transmission_torque_nm`` (the drivetrain's TransTrq) may be given with
    ``force_wheel_n`` (FwX) to derive the rolling resistance by Eq. (21).
    """
    header, rows = read_csv_rows(path)  # raises for a missing, unreadable or empty file
    header = [h.strip() for h in header]
    twice = sorted({h for h in header if header.count(h) > 1})
    if twice:
        raise InputFileError(path, "row 1", f"column {quoted(twice[0])} appears more than once")
    allowed = ["time_s", *REFERENCE_SIGNALS, TORQUE_COLUMN]
    for h in header:
        if h not in allowed:
            close = difflib.get_close_matches(h, allowed, n=1)
            hint = f"did you mean '{close[0]}'? " if close else ""
            raise InputFileError(
                path, "row 1", f"unknown column {quoted(h)}: {hint}allowed: {', '.join(allowed)}"
            )
    if "time_s" not in header:
        raise InputFileError(path, "row 1", "no 'time_s' column")
    data = np.empty((len(rows), len(header)))
    for r, (line, row) in enumerate(rows):
        for j, name in enumerate(header):
            cell = row[j] if j < len(row) else ""
            try:
                data[r, j] = parse_number(cell)
            except ValueError:
                raise InputFileError(
                    path, f"row {line}", f"column '{name}': {quoted(cell)} is not a finite number"
                ) from None
    df = pd.DataFrame(data, columns=header)
    bad = np.flatnonzero(np.diff(df["time_s"].to_numpy()) <= 0)
    if bad.size:
        raise InputFileError(path, f"row {rows[bad[0] + 1][0]}", "time must increase strictly")
    if len(df) < 2:
        raise InputFileError(path, None, "needs at least 2 rows")
    return df


def comparison_statistics(
    engine: np.ndarray, reference: np.ndarray, time_s: np.ndarray, cumulative: bool
) -> dict:
    """Differences (engine - reference) and Eq. (18) for the totals."""
    diff = engine - reference
    k = int(np.argmax(np.abs(diff)))
    if cumulative:  # a cumulative signal's total is its final value
        engine_total, reference_total, total = (
            float(engine[-1]),
            float(reference[-1]),
            "final value",
        )
    else:
        engine_total, reference_total, total = float(engine.mean()), float(reference.mean()), "mean"
    return {
        "mean_difference": float(diff.mean()),
        "rms_difference": float(np.sqrt(np.mean(diff**2))),
        "max_abs_difference": float(abs(diff[k])),
        "max_abs_difference_time_s": float(time_s[k]),
        "total": total,
        "engine_total": engine_total,
        "reference_total": reference_total,
        "diff_pct": eq.difference_pct(reference_total, engine_total) if reference_total else None,
    }


def moving_average(x: np.ndarray, samples: int) -> np.ndarray:
    """Trailing moving average over ``samples`` samples (fewer at the start), for display.

    The paper smooths the inertia force with MATLAB's filter(ones(1,10)/10, ...).
    """
    return pd.Series(x).rolling(samples, min_periods=1).mean().to_numpy()


def run_compare(scenario: Scenario, index: int, study: CompareStudy):
    (vehicle,) = _vehicles(scenario, index, study, [study.vehicle])
    (cycle,) = _cycles(scenario, index, study, [study.cycle], field="cycle")
    path = scenario.base_dir / study.file
    try:
        ref = read_reference_series(path)
    except InputFileError as exc:
        raise StudyError(scenario, index, study, "file", str(exc)) from None
    if TORQUE_COLUMN in ref:
        if study.wheel_radius_m is None:
            raise StudyError(
                scenario,
                index,
                study,
                "wheel_radius_m",
                f"{path} gives {TORQUE_COLUMN}: Eq. (21) needs the wheel radius r_r",
            )
        if "force_wheel_n" not in ref:
            raise StudyError(
                scenario,
                index,
                study,
                "file",
                f"{path}: Eq. (21) needs force_wheel_n (FwX) beside {TORQUE_COLUMN}",
            )
        # Eq. (21): R_r,s = TransTrq / r_r - FwX
        ref["force_rolling_n"] = ref[TORQUE_COLUMN] / study.wheel_radius_m - ref["force_wheel_n"]
    t = cycle.time_s
    t_ref = ref["time_s"].to_numpy()
    if t_ref[0] > t[0] + 1e-9 or t_ref[-1] < t[-1] - 1e-9:
        raise StudyError(
            scenario,
            index,
            study,
            "file",
            f"{path} covers {t_ref[0]:g}-{t_ref[-1]:g} s, the cycle {cycle.name} runs "
            f"{t[0]:g}-{t[-1]:g} s",
        )
    table = interval_table(cycle, vehicle, scenario.constants)
    signals = [s for s in REFERENCE_SIGNALS if s in ref]
    if not signals:
        raise StudyError(
            scenario,
            index,
            study,
            "file",
            f"{path} has no signal to compare; give any of {', '.join(REFERENCE_SIGNALS)}",
        )
    out = {"time_s": t}
    stats = {}
    for s in signals:
        engine = table[REFERENCE_SIGNALS[s]].to_numpy()
        reference = np.interp(t, t_ref, ref[s].to_numpy())  # aligned on the cycle's time
        out[f"{s}_engine"] = engine
        out[f"{s}_reference"] = reference
        out[f"{s}_difference"] = engine - reference
        if study.smoothing_samples:
            out[f"{s}_engine_smoothed"] = moving_average(engine, study.smoothing_samples)
            out[f"{s}_reference_smoothed"] = moving_average(reference, study.smoothing_samples)
        stats[s] = SignalStatistics.from_dict(
            comparison_statistics(engine, reference, t, cumulative=(s == "fuel_l"))
        )
    return CompareResult(
        id=study.id,
        title=study.title or f"Comparison with {Path(study.file).name}",
        table=pd.DataFrame(out),
        vehicle=vehicle.id,
        cycle=cycle.name,
        file=study.file,
        source=study.source,
        signals=tuple(signals),
        smoothing_samples=study.smoothing_samples,
        statistics=stats,
    )


RUNNERS = {"sweep": run_sweep, "models": run_models, "solve": run_solve, "compare": run_compare}


def run_studies(scenario: Scenario) -> tuple[list[StudyResult], list[StudyFailure]]:
    """Every valid study of the scenario, and the failures (validation's first)."""
    results, failures = [], list(scenario.study_errors)
    for index, study in scenario.studies:
        try:
            results.append(RUNNERS[study.kind](scenario, index, study))
        except StudyError as exc:
            failures.append(exc.failure)
        except Exception as exc:  # a bug: say which study, keep the others
            failures.append(
                StudyFailure(
                    index,
                    study.id,
                    study.kind,
                    study.title,
                    scenario.path,
                    None,
                    f"internal error {type(exc).__name__}: {exc}",
                    internal=True,
                )
            )
    failures.sort(key=lambda f: f.index)
    return results, failures


__all__ = [
    "FIELDS",
    "StudyResult",
    "StudyError",
    "comparison_statistics",
    "constant_parameters",
    "moving_average",
    "read_reference_series",
    "resolve_field",
    "run_studies",
    "sweep_rows",
    "with_field",
]
