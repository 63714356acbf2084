"""Scenario validation: every message names the file, the field, the value and what is allowed."""

from __future__ import annotations

import math

import numpy as np
import pytest

import roadload
from conftest import SCENARIOS, TABLE1_MAPPING, scenario_yaml
from roadload import models
from roadload.errors import ScenarioError
from roadload.fuels import BUILTIN_FUELS
from roadload.scenario import LIMITS
from roadload.studies import FIELDS


def error_of(text: str) -> str:
    with pytest.raises(ScenarioError) as err:
        roadload.parse_scenario(text, "s.yaml")
    return str(err.value)


def vehicle_with(old: str, new: str) -> str:
    text = scenario_yaml()
    assert old in text  # guard: the replacement must change the text
    return text.replace(old, new)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            vehicle_with("mass_kg: 1200", "mass_kgg: 1200"),
            "s.yaml: vehicles[0].mass_kgg: unknown key: did you mean 'mass_kg'? allowed keys are "
            "id, name, mass_kg, mass_lb, drag_coefficient, frontal_area_m2, road_load, "
            "rolling_resistance, rotating_masses, engine_efficiency, driveline_efficiency, "
            "recovery_efficiency, fuel, idle_fuel_l_h, stop_start, auxiliary_power_kw, payload_kg, "
            "recovery_power_kw, battery",
        ),
        (
            vehicle_with("mass_kg: 1200", "mass_kg: 1200\n    mass_kg: 1300"),
            "s.yaml: line 8: duplicate key 'mass_kg' (first at line 7, again at line 8); "
            "each key may appear once",
        ),
        (
            vehicle_with("mass_kg: 1200", "mass_kg: heavy"),
            "s.yaml: vehicles[0].mass_kg: input should be a valid number (got 'heavy')",
        ),
        (
            vehicle_with("mass_kg: 1200", "mass_kg: true"),
            "s.yaml: vehicles[0].mass_kg: input should be a valid number (got True)",
        ),
        (
            vehicle_with("mass_kg: 1200", "mass_kg: 0"),
            "s.yaml: vehicles[0].mass_kg: input should be greater than or equal to 1 (got 0)",
        ),
        (
            vehicle_with("engine_efficiency: 0.24", "engine_efficiency: 1.5"),
            "s.yaml: vehicles[0].engine_efficiency: input should be less than or equal to 1 "
            "(got 1.5)",
        ),
        (
            vehicle_with("recovery_efficiency: 0.65", "recovery_efficiency: 0"),
            "s.yaml: vehicles[0].recovery_efficiency: input should be greater than 0 (got 0)",
        ),
        (
            vehicle_with("fuel: E10", "fuel: E85"),
            "s.yaml: vehicles[0].fuel: unknown fuel 'E85'; built-in fuels are E10, E5, diesel, "
            "or give a mapping with density_kg_m3 and gcv_mj_kg",
        ),
        (
            vehicle_with("fuel: E10", "fuel: E10\n    rolling_resistance: {model: magic}"),
            "s.yaml: vehicles[0].rolling_resistance: unknown model 'magic'; allowed: "
            "'speed_linear', 'static_kinetic', 'speed_quadratic', 'constant'",
        ),
        (
            vehicle_with("fuel: E10", "fuel: E10\n    rolling_resistance: {model: constant}"),
            "s.yaml: vehicles[0].rolling_resistance.f_r: required field is missing",
        ),
        (
            vehicle_with("    mass_kg: 1200\n", ""),
            "s.yaml: vehicles[0].mass_kg: required field is missing",
        ),
        (
            scenario_yaml(cycles="[wltcc]"),
            "s.yaml: cycles[0]: unknown cycle 'wltcc': did you mean 'wltc'? built-in cycles are "
            "artemis_motorway_130, artemis_motorway_150, artemis_rural, artemis_urban, ftp75, "
            "hwfet, nedc, udds, us06, wltc_class3b (aliases cadc_urban, ftp72, la4, wltc, wltc3, "
            "wltp); a file needs a .csv or .xlsx name relative to the scenario file",
        ),
        (
            scenario_yaml() + "\nvehicels: []\n",
            "s.yaml: vehicels: unknown key: did you mean 'vehicles'? allowed keys are scenario, "
            "title, description, cycles, constants, vehicles, references, baseline, studies, "
            "combined",
        ),
        (
            scenario_yaml(vehicles="\n  - {id: a, inherits: zz}"),
            "s.yaml: vehicles[0].inherits: unknown vehicle 'zz'; vehicles in this file: none",
        ),
        (
            scenario_yaml(extra="\nreferences:\n  - {vehicle: nope, cycle: nedc, fuel_l_100km: 5}"),
            "s.yaml:\n  references[0].vehicle: unknown vehicle 'nope'; vehicles: ref-1200\n"
            "  references[0].cycle: cycle 'nedc' is not in this scenario's cycles: wltc_class3b",
        ),
        (
            "scenario: [\n",
            # libyaml's words (PyYAML's own parser: "expected the node content, but found
            # '<stream end>'")
            "s.yaml: line 2, column 1: not valid YAML: did not find expected node content",
        ),
        ("- just a list\n", "s.yaml: a scenario file must be a YAML mapping"),
        (
            scenario_yaml(extra="\n  - {inherits: ref-1200, mass_kg: 1500}"),
            "s.yaml: vehicles[1].id: required field is missing",
        ),
        (
            scenario_yaml(extra="\n  - {id: ref-1200/, inherits: ref-1200}"),
            "s.yaml: vehicles[1].id: 'ref-1200/' and 'ref-1200' (vehicles[0]) would write the "
            "same files ('ref-1200'); make them differ in more than case or punctuation",
        ),
        (
            vehicle_with("mass_kg: 1200", "mass_kg: .inf"),
            "s.yaml: vehicles[0].mass_kg: input should be a finite number (got inf)",
        ),
        (
            scenario_yaml(
                extra="\nreferences:\n  - {vehicle: ref-1200, cycle: wltc, fuel_l_100km: 6.1}"
                "\n  - {vehicle: ref-1200, cycle: wltc_class3b, fuel_l_100km: 6.2}"
            ),
            "s.yaml: references[1]: a second reference for vehicle 'ref-1200' on "
            "'wltc_class3b' (the first is references[0]); give one per vehicle and cycle",
        ),
        (
            scenario_yaml(cycles="[{file: a.csv, sheet: Trace}]"),
            "s.yaml: cycles[0]: 'sheet' applies to an .xlsx file only",
        ),
        (
            scenario_yaml(cycles="[{file: a.csv, speed_unit: mph}]"),
            "s.yaml: cycles[0]: 'speed_unit' applies to inline breakpoints only; a file names "
            "its unit in its speed column (speed_kmh, speed_m_s or speed_mph)",
        ),
        (
            scenario_yaml(cycles="[{name: long, breakpoints: [[0, 0], [1.0e12, 0]]}]"),
            "s.yaml: cycles[0]: breakpoint 2: time 1e+12 s is beyond 1e+07 s (about 115 days), "
            "the longest a cycle may span",
        ),
        (
            scenario_yaml(cycles="[{name: long, breakpoints: [[0, 0], [5.0e6, 0]]}]"),
            "s.yaml: cycles[0]: step_s: 5e+06 s in steps of 1 s is 5,000,001 samples, more than "
            "2,000,000; use a larger step, or raise the limit with max_samples: on the cycle "
            "(up to 20,000,000)",
        ),
    ],
)
def test_error_messages(text, message):
    assert error_of(text) == message


def test_yaml_tags_are_refused():
    # a safe loader only: no Python objects from YAML
    text = scenario_yaml().replace(
        "title: test scenario", "title: !!python/object/apply:os.getcwd []"
    )
    assert "not valid YAML" in error_of(text)


def test_inheritance_overrides_and_chains():
    text = scenario_yaml(
        extra="""
  - {id: heavy, inherits: ref-1200, mass_kg: 1650}
  - {id: heavy-eq4, inherits: heavy, rolling_resistance: {model: static_kinetic}}
"""
    )
    s = roadload.parse_scenario(text)
    base, heavy, eq4 = s.vehicles
    assert heavy.mass_kg == 1650 and heavy.drag_coefficient == base.drag_coefficient
    assert heavy.name == "heavy"  # names are not inherited: they would mislabel the variant
    assert eq4.mass_kg == 1650 and eq4.rolling_resistance.model == "static_kinetic"
    assert base.rolling_resistance.model == "speed_linear"


def test_inheritance_loop_is_refused():
    text = scenario_yaml(vehicles="\n  - {id: a, inherits: b}\n  - {id: b, inherits: a}")
    assert error_of(text) == "s.yaml: vehicles[1].inherits: inheritance loops: a -> b -> a"


def test_defaults_are_the_papers():
    v = roadload.parse_scenario(scenario_yaml()).vehicles[0]
    assert v.rolling_resistance.model == "speed_linear"
    assert v.rotating_masses.model == "speed_based"
    assert v.rotating_masses.reference_speed_kmh == 20
    assert (v.fuel.density_kg_m3, v.fuel.gcv_mj_kg) == (754, 46.4)
    s = roadload.parse_scenario(scenario_yaml())
    assert (s.constants.g_m_s2, s.constants.air_density_kg_m3) == (9.81, 1.225)


def test_cycles_by_path_relative_to_the_scenario(write):
    write("cyc/route.csv", "time_s,speed_kmh\n0,0\n10,36\n20,0\n")
    path = write("s.yaml", scenario_yaml(cycles="[cyc/route.csv, la4]"))
    s = roadload.load_scenario(path)
    assert [c.name for c in s.cycles] == ["route", "udds"]
    assert s.input_files == [path, path.parent / "cyc/route.csv"]


def test_bad_cycle_file_error_names_scenario_and_cycle_file(write):
    bad = write("bad.csv", "time_s,speed_kmh\n0,0\n1,-2\n")
    path = write("s.yaml", scenario_yaml(cycles="[bad.csv]"))
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    assert str(err.value) == f"{path}: cycles[0]: {bad}: row 3: speed must not be negative, got -2"


def test_inline_breakpoints_cycle():
    s = roadload.parse_scenario(
        scenario_yaml(
            cycles="[{name: ramp, breakpoints: [[0, 0], [10, 20], [20, 0]], speed_unit: mph}]"
        )
    )
    c = s.cycles[0]
    assert c.samples == 21 and c.speed_kmh.max() == pytest.approx(20 * 1.609344)


def test_references_match_aliases():
    s = roadload.parse_scenario(
        scenario_yaml(
            extra="\nreferences:\n  - {vehicle: ref-1200, cycle: wltp, fuel_l_100km: 6.13}"
        )
    )
    assert s.reference("ref-1200", "wltc_class3b").fuel_l_100km == 6.13


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_scenarios_are_valid(path):
    s = roadload.load_scenario(path)
    assert s.vehicles and s.cycles


def test_shipped_own_scenario_shows_grade_user_cycle_and_inheritance():
    s = roadload.load_scenario(SCENARIOS / "hill_variants.yaml")
    user = [c for c in s.cycles if not c.builtin]
    assert user and any(abs(c.grade).max() > 0 for c in user)
    assert "inherits" in s.text


# -- the range of every numeric input ---------------------------------------

TABLE1 = TABLE1_MAPPING
ROAD_LOAD_SI = {"f0_n": 120.0, "f1_n_per_kmh": 0.6, "f2_n_per_kmh2": 0.03}
ROAD_LOAD_US = {"f0_lbf": 27.0, "f1_lbf_per_mph": 0.2, "f2_lbf_per_mph2": 0.02}


def model_with(head: str, leaf: str) -> dict:
    """The first registered model of aspect ``head`` with parameter ``leaf``, its other
    required parameters at the middle of their range (a valid value)."""
    model = next(m for m in models.of_aspect(head) if leaf in {p.name for p in m.parameters})
    out: dict = {"model": model.name}
    for p in model.parameters:
        if p.default is None and p.name != leaf:
            out[p.name] = (p.limit.low + p.limit.high) / 2
    return out


def scenario_with(path: str, value) -> tuple[dict, str]:
    """A valid scenario mapping with one field (a path of LIMITS) set, and where it sits."""
    vehicle = dict(TABLE1)
    doc = {"scenario": "t", "cycles": ["nedc"], "vehicles": [vehicle]}
    head, _, leaf = path.rpartition(".")
    if head == "":
        vehicle[leaf] = value
        return doc, f"vehicles[0].{leaf}"
    if head == "fuel":
        vehicle["fuel"] = {"density_kg_m3": 754, "gcv_mj_kg": 46.4, leaf: value}
        return doc, f"vehicles[0].fuel.{leaf}"
    if head in ("rolling_resistance", "rotating_masses"):
        vehicle[head] = model_with(head, leaf)
        vehicle[head][leaf] = value
        return doc, f"vehicles[0].{head}.{leaf}"
    if head == "road_load":
        for k in ("drag_coefficient", "frontal_area_m2"):
            del vehicle[k]
        vehicle["road_load"] = {**(ROAD_LOAD_SI if leaf in ROAD_LOAD_SI else ROAD_LOAD_US)}
        vehicle["road_load"][leaf] = value
        return doc, f"vehicles[0].road_load.{leaf}"
    if head == "battery":  # a battery needs the recovery power limit (issue 12)
        vehicle["recovery_power_kw"] = 10.0
        vehicle["battery"] = {"usable_energy_kwh": 0.5, "assist_power_kw": 10.0, leaf: value}
        return doc, f"vehicles[0].battery.{leaf}"
    if head == "constants":
        doc["constants"] = {leaf: value}
        return doc, f"constants.{leaf}"
    if head == "references":
        base = {
            "vehicle": "ref-1200",
            "cycle": "nedc",
            "fuel_l_100km": 6.13,
            "hybrid_fuel_l_100km": 5.55,
        }
        doc["references"] = [{**base, leaf: value}]
        return doc, f"references[0].{leaf}"
    raise AssertionError(path)  # a study's field: see test_studies


SCHEMA_LIMITS = [p for p in LIMITS if not p.startswith("compare.")]


def outside(limit, side: str) -> float:
    """The nearest value beyond a bound (the bound itself where it is excluded)."""
    bound = limit.low if side == "low" else limit.high
    inclusive = limit.low_inclusive if side == "low" else limit.high_inclusive
    if not inclusive:
        return float(bound)
    return math.nextafter(float(bound), -math.inf if side == "low" else math.inf)


@pytest.mark.parametrize("path", SCHEMA_LIMITS)
@pytest.mark.parametrize("side", ["low", "high"])
def test_every_limit_is_enforced_with_the_bound_in_the_message(path, side):
    limit = LIMITS[path]
    value = outside(limit, side)
    doc, where = scenario_with(path, value)
    with pytest.raises(ScenarioError) as err:
        roadload.parse_scenario(doc)
    if side == "low":
        relation = "greater than or equal to" if limit.low_inclusive else "greater than"
    else:
        relation = "less than or equal to" if limit.high_inclusive else "less than"
    bound = limit.low if side == "low" else limit.high
    assert str(err.value) == (
        f"<scenario>: {where}: input should be {relation} {as_pydantic_prints(bound)} "
        f"(got {value!r})"
    )


def as_pydantic_prints(bound) -> str:
    """A bound as pydantic-core writes it: positional where Python would use an exponent
    (1e-05 is "0.00001")."""
    if isinstance(bound, float) and bound != 0 and abs(bound) < 1e-4:
        return np.format_float_positional(bound, trim="-")
    return f"{bound}"


@pytest.mark.parametrize("path", SCHEMA_LIMITS)
def test_every_included_bound_is_accepted(path):
    limit = LIMITS[path]
    for bound, included in ((limit.low, limit.low_inclusive), (limit.high, limit.high_inclusive)):
        if included:
            doc, _ = scenario_with(path, bound)
            roadload.parse_scenario(doc)  # does not raise


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        # these ran into OverflowError / ZeroDivisionError / NaN axis limits before
        ("constants.g_m_s2", 1e308, "constants.g_m_s2: input should be less than or equal to 100"),
        (
            "fuel.density_kg_m3",
            1e-300,
            "vehicles[0].fuel.density_kg_m3: input should be greater than or equal to 10",
        ),
        (
            "rotating_masses.overall_ratio",
            1e200,
            "vehicles[0].rotating_masses.overall_ratio: input should be less than or equal to 100",
        ),
        (
            "engine_efficiency",
            5e-324,
            "vehicles[0].engine_efficiency: input should be greater than or equal to 0.01",
        ),
    ],
)
def test_values_that_overflowed_are_refused(path, value, message):
    doc, _ = scenario_with(path, value)
    with pytest.raises(ScenarioError) as err:
        roadload.parse_scenario(doc)
    assert str(err.value) == f"<scenario>: {message} (got {value!r})"


def test_field_limits_cover_every_field_a_study_varies():
    limits = roadload.field_limits()
    assert set(FIELDS) <= set(limits)
    assert limits["mass_kg"] == (1, 1_000_000, "kg")
    assert limits["constants.g_m_s2"] == (0.1, 100, "m/s2")
    assert limits["fuel.density_kg_m3"] == (10, 2000, "kg/m3")
    for path, (low, high, unit) in limits.items():
        assert low < high and unit and LIMITS[path].reason, path


def test_the_papers_values_and_the_builtin_fuels_lie_within_the_limits():
    # the defaults are validated too: a default outside its range would fail here
    v = roadload.parse_scenario(scenario_yaml()).vehicles[0]
    assert v.rotating_masses.reference_speed_kmh == 20
    for name in BUILTIN_FUELS:
        doc, _ = scenario_with("mass_kg", 1200)
        doc["vehicles"][0]["fuel"] = name
        roadload.parse_scenario(doc)


def test_ids_that_a_spreadsheet_would_run_as_formulas_are_refused(tmp_path, write):
    # CSV injection: summary.csv carries the ids, and Excel runs a cell '=...' or '@...'
    text = scenario_yaml().replace("scenario: test", "scenario: '=HYPERLINK(1)'")
    text = text.replace("id: ref-1200", "id: '@SUM(A1)'")
    with pytest.raises(ScenarioError) as err:
        roadload.parse_scenario(text, "s.yaml")
    assert str(err.value) == (
        "s.yaml:\n"
        "  scenario: '=HYPERLINK(1)' starts with '=', which a spreadsheet opening the CSV "
        "tables would run as a formula; start the id with a letter or a digit\n"
        "  vehicles[0].id: '@SUM(A1)' starts with '@', which a spreadsheet opening the CSV "
        "tables would run as a formula; start the id with a letter or a digit"
    )
    (tmp_path / "=1+1.csv").write_text("time_s,speed_kmh\n0,0\n10,36\n20,0\n")
    path = write("c.yaml", scenario_yaml(cycles="['=1+1.csv']"))
    with pytest.raises(ScenarioError) as err:
        roadload.load_scenario(path)
    assert str(err.value) == (
        f"{path}: cycles[0]: cycle name '=1+1' starts with '=', which a spreadsheet opening "
        "the CSV tables would run as a formula; start the id with a letter or a digit; give "
        "the cycle a 'name:'"
    )
    named = write("n.yaml", scenario_yaml(cycles="[{file: '=1+1.csv', name: sum}]"))
    assert roadload.load_scenario(named).cycles[0].name == "sum"


def test_a_user_cycle_without_a_title_is_titled_by_where_it_comes_from(write):
    write("trip.csv", "time_s,speed_kmh\n0,0\n10,36\n20,0\n")
    path = write(
        "s.yaml",
        scenario_yaml(cycles="[trip.csv, {file: trip.csv, name: again}, "
        "{name: bp, breakpoints: [[0, 0], [10, 20], [20, 0]]}]"),
    )  # fmt: skip
    titles = [c.title for c in roadload.load_scenario(path).cycles]
    assert titles == ["User cycle from trip.csv"] * 2 + ["User cycle of 3 breakpoints"]
