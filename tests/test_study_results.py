"""Typed study results: one type per study kind, and studies/<id>.json as before.

The files under ``tests/golden/studies`` are the details part of studies/<id>.json
(everything but ``rows``) as roadload wrote them when results were plain dicts;
``to_json()`` must give them byte for byte.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import roadload
from conftest import SCENARIOS, TABLE1_VEHICLE, scenario_yaml
from roadload.cycles import load_builtin
from roadload.engine import interval_table
from roadload.exporters.tables import _jsonable
from roadload.scenario import STUDY_KINDS
from roadload.studies import RUNNERS
from roadload.study_results import RESULT_TYPES, StudyResult

GOLDEN = Path(__file__).parent / "golden" / "studies"
REGENERATE = os.environ.get("ROADLOAD_REGENERATE_GOLDEN") == "1"

EXTRA_VEHICLES = (
    TABLE1_VEHICLE
    + "\n  - {id: eq4, inherits: ref-1200, rolling_resistance: {model: static_kinetic}}"
    "\n  - {id: rl, inherits: ref-1200, road_load: {f0_n: 120, f1_n_per_kmh: 0.6,"
    " f2_n_per_kmh2: 0.03}}\n"
)
TEXT_CASES = {
    # a sweep that skips vehicles, a solve with a number as target and a published value
    "skips_and_published": scenario_yaml(vehicles=EXTRA_VEHICLES) + "studies:\n"
    "  - {id: s, kind: sweep, field: mu_s, values: [0.01, 0.014]}\n"
    "  - {id: v, kind: solve, vehicle: ref-1200, cycle: wltc_class3b, field: mass_kg,"
    " figure: fuel_l_100km, target: 6.0, bounds: [1000, 1800], published_value: 1400,"
    " published_source: somewhere}\n",
}


def _compare_case(tmp_path: Path):
    """A compare study against a reference made from the engine's own table, perturbed."""
    s = roadload.parse_scenario(scenario_yaml(cycles="[wltc]"))
    table = interval_table(load_builtin("wltc"), s.vehicles[0], s.constants)
    t = table["time_s"].to_numpy()
    ref = table[["time_s", "force_wheel_n", "speed_kmh"]].copy()
    ref["force_wheel_n"] += 5.0 + (t % 7) / 4
    ref["fuel_l"] = table["fuel_cum_l"] * 1.02
    ref["transmission_torque_nm"] = (table["force_wheel_n"] + 150.0) * 0.3
    (tmp_path / "ref.csv").write_text(ref.to_csv(index=False), encoding="utf-8")
    speed = ref[["time_s", "speed_kmh"]]
    (tmp_path / "speed.csv").write_text(speed.to_csv(index=False), encoding="utf-8")
    text = scenario_yaml(cycles="[wltc]") + (
        "\nstudies:\n  - {id: cmp, kind: compare, vehicle: ref-1200, cycle: wltc,"
        " file: ref.csv, smoothing_samples: 10, wheel_radius_m: 0.3, source: made up}\n"
        "  - {id: cmp2, kind: compare, vehicle: ref-1200, cycle: wltc, file: speed.csv}\n"
    )
    path = tmp_path / "compare.yaml"
    path.write_text(text, encoding="utf-8")
    return roadload.load_scenario(path)


def _cases(tmp_path: Path):
    for path in sorted(SCENARIOS.glob("*.yaml")):
        yield path.stem, roadload.load_scenario(path)
    for name, text in TEXT_CASES.items():
        yield name, roadload.parse_scenario(text, f"{name}.yaml")
    yield "compare", _compare_case(tmp_path)


def _details(study) -> str:
    return json.dumps(_jsonable(study.to_json()), indent=2, ensure_ascii=False) + "\n"


def test_to_json_gives_the_json_written_before_the_types(tmp_path):
    seen = set()
    for name, scenario in _cases(tmp_path):
        result = roadload.run_scenario(scenario)
        assert result.failed_studies == []
        for study in result.studies:
            golden = GOLDEN / f"{name}__{study.id}.json"
            seen.add(golden.name)
            if REGENERATE:
                golden.write_text(_details(study), encoding="utf-8")
            assert _details(study) == golden.read_text(encoding="utf-8"), golden.name
    assert seen == {p.name for p in GOLDEN.glob("*.json")}


def test_every_study_kind_has_a_result_type():
    assert set(RESULT_TYPES) == set(STUDY_KINDS) == set(RUNNERS)
    for kind, result_type in RESULT_TYPES.items():
        assert issubclass(result_type, StudyResult)
        assert result_type.KIND == kind
        assert result_type.to_json is not StudyResult.to_json


def test_each_kind_runs_to_its_type_and_data_is_its_json(tmp_path):
    kinds = set()
    for _, scenario in _cases(tmp_path):
        for study in roadload.run_scenario(scenario).studies:
            assert type(study) is RESULT_TYPES[study.kind]
            assert study.data == study.to_json()
            assert list(study.to_json())[:2] == ["id", "kind"]
            kinds.add(study.kind)
    assert kinds == set(STUDY_KINDS)  # the cases cover every kind
