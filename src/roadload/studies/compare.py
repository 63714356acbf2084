"""Comparison with a reference time series (the paper's Figures 6-8, Eq. 21)."""

from __future__ import annotations

import difflib
from pathlib import Path

import numpy as np
import pandas as pd

from .. import equations as eq
from ..cycles import parse_number, read_csv_rows
from ..engine import interval_table
from ..errors import InputFileError
from ..inputs import quoted
from ..scenario import Scenario
from ..schema import CompareStudy
from ..study_results import CompareResult, SignalStatistics
from .common import StudyError, study_cycles, study_vehicles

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
    (vehicle,) = study_vehicles(scenario, index, study, [study.vehicle])
    (cycle,) = study_cycles(scenario, index, study, [study.cycle], field="cycle")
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
