"""CSV and JSON tables: summary.json keeps what the run found beside its figures."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import roadload
from _problem_scenario import STALE, problem_result
from conftest import SCENARIOS
from roadload.exporters.tables import csv_text, write_tables
from roadload.report import report_context

ORIGINAL_KEYS = ["scenario", "title", "tool", "built", "inputs", "summary", "phases"]
ADDED_KEYS = ["cycles", "warnings", "failed_studies", "stale"]


def _no_nan(token):
    raise AssertionError(f"summary.json holds {token}, which is not JSON")


def _summary_json(result, folder, context) -> dict:
    write_tables(result, folder, context)
    text = (folder / "summary.json").read_text(encoding="utf-8")
    return json.loads(text, parse_constant=_no_nan)


def test_summary_json_keeps_facts_warnings_failures_and_stale_files(tmp_path):
    result = problem_result(tmp_path / "problems.yaml")
    context = {**report_context(result), "stale": STALE}
    doc = _summary_json(result, tmp_path / "out", context)
    assert list(doc) == ORIGINAL_KEYS + ADDED_KEYS
    facts = result.cycle_facts["jump"]
    assert doc["cycles"]["jump"] == {
        "title": "User cycle of 4 breakpoints",
        "regulation": "",
        "source": "",
        "builtin": False,
        "file": None,  # given inline, read from no file
        "speed_unit": "kmh",
        "grade_column": None,
        "published_distance_km": None,
        **facts.as_dict(),
    }
    assert doc["cycles"]["jump"]["samples"] == 11
    assert doc["cycles"]["jump"]["max_accel_m_s2"] == pytest.approx(20 / 3.6)
    assert [w["code"] for w in doc["warnings"]] == ["acceleration", "mass"]
    assert doc["warnings"] == [w.as_dict() for w in result.warnings]
    assert doc["warnings"][1]["file"] == str(tmp_path / "problems.yaml")
    assert doc["failed_studies"] == [f.as_dict() for f in result.failed_studies]
    assert [(f["index"], f["id"], f["internal"]) for f in doc["failed_studies"]] == [
        (0, "mass-sweep", False),
        (2, "bad-solve", False),
        (3, "exploder", True),
    ]
    assert doc["stale"] == STALE
    # the study that ran is still written
    assert (tmp_path / "out" / "studies" / "ok-sweep.csv").is_file()


def test_summary_json_of_a_clean_run_has_empty_lists(tmp_path):
    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "hill_variants.yaml"))
    context = report_context(result)
    assert "stale" not in context or context["stale"] == []
    doc = _summary_json(result, tmp_path, context)
    assert list(doc) == ORIGINAL_KEYS + ADDED_KEYS
    assert doc["warnings"] == [] and doc["failed_studies"] == [] and doc["stale"] == []
    assert list(doc["cycles"]) == ["wltc_class3b", "hill_commute"]
    wltc, hill = doc["cycles"]["wltc_class3b"], doc["cycles"]["hill_commute"]
    # a built-in cycle is known by its name: no install path in the file
    assert wltc["builtin"] is True and wltc["file"] is None
    assert wltc["distance_km"] == pytest.approx(23.266, abs=1e-3)
    assert hill["file"] == "cycles/hill_commute.csv" and hill["grade_column"] == "grade_pct"
    assert (hill["grade_min"], hill["grade_max"]) == (pytest.approx(-0.02), pytest.approx(0.04))


# -- the fast CSV writer is pandas' to the byte -------------------------------


def _awkward_frame(seed: int, rows: int = 300) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    floats = np.concatenate(
        [
            rng.normal(0, 1, rows // 3) * 10.0 ** rng.integers(-320, 300, rows // 3),
            rng.random(rows // 3),
            np.array(
                [0.0, -0.0, np.nan, 1e16, 1e-5, 123456789012345.0, 5e-324, 1.7976931348623157e308]
            ),
        ]
    )
    floats = np.resize(floats, rows)
    texts = np.array(["a", "b,c", 'say "hi"', "two\nlines", "", "ünï", None], dtype=object)
    return pd.DataFrame(
        {
            "time_s": np.arange(rows, dtype=float) / 3.0,
            "value": floats,
            "count": rng.integers(-(10**12), 10**12, rows),
            "label": np.resize(texts, rows),
            "phase": pd.Categorical(np.resize(["low", "mid", "high"], rows)),
            'odd,"name"': rng.random(rows),
        }
    )


@pytest.mark.parametrize("seed", range(5))
def test_csv_text_is_byte_identical_to_pandas(seed):
    df = _awkward_frame(seed)
    assert csv_text(df) == df.to_csv(index=False, lineterminator="\n")
    # and for the shapes pandas quotes differently: one column, no rows
    with_cr = df.assign(label="x\r")  # quoted or not by Python version: left to pandas
    for part in (df[["value"]], df.iloc[:0], df.iloc[:1], with_cr):
        assert csv_text(part) == part.to_csv(index=False, lineterminator="\n")


def test_csv_text_of_every_shipped_table_is_pandas_to_the_byte():
    for path in sorted(SCENARIOS.glob("*.yaml")):
        result = roadload.run_scenario(roadload.load_scenario(path))
        frames = [*result.tables.values(), result.summary, result.phases]
        frames += [s.table for s in result.studies]
        for df in frames:
            assert csv_text(df) == df.to_csv(index=False, lineterminator="\n"), path


def test_csv_is_written_a_chunk_at_a_time_with_the_same_bytes(tmp_path, monkeypatch):
    from roadload.exporters import tables

    monkeypatch.setattr(tables, "CSV_CHUNK_ROWS", 7)  # 300 rows: 43 chunks, the last short
    df = _awkward_frame(9)
    df.loc[100, "label"] = "x\r"  # one chunk that only pandas writes right
    expected = df.to_csv(index=False, lineterminator="\n")
    assert csv_text(df) == expected
    tables.write_csv(tmp_path / "t.csv", df)
    assert (tmp_path / "t.csv").read_bytes() == expected.encode("utf-8")


def test_tables_written_by_forked_workers_are_the_same_bytes(tmp_path, monkeypatch):
    """Short tables are written by the workers themselves, long ones formatted by them in
    chunks: both give the bytes one process writes (small limits force both paths)."""
    import roadload
    from conftest import SCENARIOS, tree
    from roadload.exporters import tables as tables_mod

    result = roadload.run_scenario(roadload.load_scenario(SCENARIOS / "hill_variants.yaml"))
    monkeypatch.setattr(tables_mod, "WORKERS", 1)
    tables_mod.write_interval_tables(result, tmp_path / "one")
    monkeypatch.setattr(tables_mod, "WORKERS", 2)
    monkeypatch.setattr(tables_mod, "PARALLEL_MIN_CELLS", 0)
    monkeypatch.setattr(tables_mod, "CSV_CHUNK_ROWS", 400)  # WLTC (1801 rows) is long now
    tables_mod.write_interval_tables(result, tmp_path / "two")
    monkeypatch.setattr(tables_mod, "CSV_CHUNK_ROWS", 20_000)  # every table is short
    tables_mod.write_interval_tables(result, tmp_path / "three")
    one = tree(tmp_path / "one")
    assert len(one) == 8
    assert tree(tmp_path / "two") == one
    assert tree(tmp_path / "three") == one


def test_orjson_writes_floats_as_repr_does_outside_the_cells_left_to_repr():
    """The writer's premise (tables.REPR_BELOW): orjson's text of a finite float of
    magnitude 1e-4 or more (or zero) is repr's. A sample of the 79 million values checked
    when it was chosen: random bit patterns (every exponent), decimals, integers, and the
    2,000 neighbours either side of each threshold of either formatter."""
    import orjson

    from roadload.exporters import tables

    rng = np.random.default_rng(13)
    parts = [
        rng.integers(0, 2**64, 200_000, dtype=np.uint64).view(np.float64),
        rng.standard_normal(200_000) * 10.0 ** rng.integers(-5, 20, 200_000),
        np.round(rng.uniform(-1e4, 1e4, 200_000), 3),
        rng.integers(-(10**17), 10**17, 200_000).astype(float),
    ]
    for edge in (1e-4, 1e-3, 0.1, 1.0, 1e15, 1e16, 2.0**53, 1e17, 1e21, 1e22):
        up = [edge]
        down = [edge]
        for _ in range(2000):
            up.append(np.nextafter(up[-1], np.inf))
            down.append(np.nextafter(down[-1], -np.inf))
        parts.append(np.array(up + down))
        parts.append(-np.array(up + down))
    values = np.concatenate(parts)
    odd = tables._odd(values)
    plain = values[~odd]
    assert plain.size > 700_000  # most of the sample is compared, not left to repr
    text = orjson.dumps(plain, option=orjson.OPT_SERIALIZE_NUMPY).decode()[1:-1].split(",")
    assert text == list(map(repr, plain.tolist()))
    # and what is left to repr is where orjson differs: 1e-05 is 0.00001 to it
    assert orjson.dumps(1e-05) == b"0.00001" and tables._odd(np.array([1e-05, 1e-4]))[0]
    assert not tables._odd(np.array([1e-4]))[0]
    # the cells, odd ones included, are repr's (NaN empty)
    mixed = np.concatenate([values[:5000], [np.nan, np.inf, -np.inf, 1e-05, -0.0]])
    expected = ["" if v != v else repr(v) for v in mixed.tolist()]
    assert tables._float_rows(mixed.reshape(-1, 1)) == expected
    wide = np.ascontiguousarray(np.resize(mixed, (len(mixed) // 5, 5)))
    assert tables._float_rows(wide) == [",".join(row) for row in np.resize(expected, wide.shape)]
