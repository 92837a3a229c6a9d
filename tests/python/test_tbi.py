"""The Python package `tbi` against the `tbi` binary (run by scripts/python-test.sh, which
builds both): same summaries bit for bit, same study files, typed Parquet exports that
pyarrow, polars and pandas read as jobs.jsonl holds them, Ctrl-C keeping finished jobs."""

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import tbi

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("TBI_BIN", str(ROOT / "target" / "release" / "tbi"))

CASES = {
    "paper": {},
    "rough": {"speed_m_s": 60.0, "track": {"random": {"class": 5, "seed": 3}}},
    "defect": {"speed_m_s": 80.0, "track": {"defects": {"first_m": 10.0}}},
    "continuous": {
        "speed_m_s": 70.0,
        "vehicle": {"cars": 2},
        "bridge": {"spans_m": [20.0, 25.0], "continuity": "continuous", "modes": 8},
    },
}


def cli(*args, check=True):
    return subprocess.run([BIN, *map(str, args)], check=check, capture_output=True, text=True)


def same(a, b):
    """Equal JSON values, floats bit for bit (NaN equal to NaN)."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b and type(a) is type(b)


@pytest.mark.parametrize("name", sorted(CASES))
def test_simulate_equals_the_cli_bit_for_bit(tmp_path, name):
    case = tmp_path / "case.json"
    case.write_text(json.dumps(CASES[name]))
    cli("simulate", case, "--out", tmp_path / "out")
    want = json.loads((tmp_path / "out" / "summary.json").read_text())
    for source in (CASES[name], case, str(case)):
        got = tbi.simulate(source, history=True)
        h = got.pop("history")
        assert same(got, want), name
    # the history equals history.csv, column for column, bit for bit
    lines = (tmp_path / "out" / "history.csv").read_text().splitlines()
    head = lines[0].split(",")
    assert list(h) == head
    rows = [list(map(float, l.split(","))) for l in lines[1:]]
    for i, c in enumerate(head):
        assert [r[i] for r in rows] == h[c].tolist(), c
    df = tbi.simulate(CASES[name], history=True, dataframe=True)["history"]
    assert list(df.columns) == head and len(df) == len(rows)


def test_a_failed_integration_raises_solve_error_with_its_kind():
    # a 3 cm dip over 1 m at 90 m/s lifts the wheels; the case asks to fail on it
    case = {
        "speed_m_s": 90.0,
        "vehicle": {"cars": 1},
        "solver": {"fail_on_contact_loss": True},
        "track": {"defects": {"depth_m": 0.03, "length_m": 1.0, "first_m": 10.0}},
    }
    with pytest.raises(tbi.SolveError, match="contact loss") as e:
        tbi.simulate(case)
    assert e.value.kind == "contact_loss" and isinstance(e.value, RuntimeError)


def test_a_hertz_contact_lets_the_wheel_fly_and_reports_it():
    # the same dip with Hertz contact: the wheels leave the rail instead of pulling on it
    case = {
        "speed_m_s": 90.0,
        "vehicle": {"cars": 1},
        "bridge": {"modes": 4},
        "contact": {"model": "hertz"},
        "track": {"defects": {"depth_m": 0.03, "length_m": 1.0, "first_m": 10.0}},
    }
    s = tbi.simulate(case)
    assert s["contact_loss"] and s["min_contact_force_n"] == 0.0
    rs = s["running_safety"]
    assert rs["max_wheel_unloading_ratio"] == 1.0 and rs["longest_contact_loss_s"] > 0.0
    assert rs["wheels_losing_contact"][0] == 1


def test_bad_input_is_a_value_error_naming_the_field():
    with pytest.raises(ValueError, match="bridge.span_m"):
        tbi.simulate({"bridge": {"span_m": -3.0}})
    with pytest.raises(ValueError, match="nonexistent_field"):
        tbi.simulate({"nonexistent_field": 1.0})
    with pytest.raises(ValueError, match="no-such-file.json"):
        tbi.simulate("no-such-file.json")


def test_a_batch_out_of_range_is_a_value_error_and_writes_nothing(tmp_path):
    for batch in (0, 1025):
        with pytest.raises(ValueError, match="batch = "):
            tbi.run(STUDY, tmp_path / "out", progress=False, batch=batch)
    assert not (tmp_path / "out").exists()


STUDY = {
    "name": "py-small",
    "seed": 7,
    "samples": 3,
    "base": {"bridge": {"modes": 6}, "track": {"random": {"class": 4}}},
    "grid": [{"path": "speed_m_s", "values": [50.0, 70.0]}],
}


def test_run_equals_the_cli_run(tmp_path):
    study = tmp_path / "study.json"
    study.write_text(json.dumps(STUDY))
    cli("run", study, "--out", tmp_path / "cli", "--quiet")
    r = tbi.run(STUDY, tmp_path / "py", threads=2, progress=False)
    assert r["exit_code"] == 0
    assert r["summary"]["jobs_ok"] == 6
    for f in ("summary.csv", "jobs.jsonl"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    # a path works as well as a dict, and a finished folder resumes to the same files
    r2 = tbi.run(study, tmp_path / "py", threads=1, progress=False)
    assert r2["exit_code"] == 0
    assert (tmp_path / "py" / "summary.csv").read_bytes() == (tmp_path / "cli" / "summary.csv").read_bytes()


@pytest.mark.parametrize("batch", [1, 8])
def test_ctrl_c_keeps_the_finished_jobs_and_resumes(tmp_path, batch):
    # enough batches that the two threads cannot have started them all when five records
    # are on disk (batch 8: 30 batches, at most 3 of them running or done by then)
    big = dict(STUDY, samples=120, name="py-interrupt")
    study = tmp_path / "big.json"
    study.write_text(json.dumps(big))
    out = tmp_path / "out"
    # the child restores Python's SIGINT handler: started from a background shell it would
    # inherit SIGINT ignored (and never see the interrupt)
    script = (
        "import signal, sys, tbi\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "try:\n"
        f"    tbi.run({str(study)!r}, {str(out)!r}, threads=2, progress=False, batch={batch})\n"
        "except KeyboardInterrupt:\n"
        "    sys.exit(42)\n"
        "sys.exit(0)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script])
    jobs = out / "jobs.jsonl"
    t0 = time.time()
    while not (jobs.exists() and jobs.read_text().count("\n") >= 5) and time.time() - t0 < 60:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    assert p.wait(timeout=120) == 42, "KeyboardInterrupt raised in the caller"
    kept = [json.loads(l) for l in jobs.read_text().splitlines()]
    assert 5 <= len(kept) < 240
    # resume: the rest runs, the kept records are unchanged, the result equals an
    # uninterrupted CLI run
    tbi.run(study, out, progress=False)
    after = {json.loads(l)["key"]: l for l in jobs.read_text().splitlines()}
    assert len(after) == 240
    for r in kept:
        assert json.loads(after[r["key"]]) == r
    cli("run", study, "--out", tmp_path / "cli", "--quiet")
    assert (out / "summary.csv").read_bytes() == (tmp_path / "cli" / "summary.csv").read_bytes()


def test_parquet_exports_equal_the_records(tmp_path):
    import pandas as pd
    import polars as pl
    import pyarrow.parquet as pq

    study = dict(STUDY, base={"bridge": {"modes": 6}, "track": {"random": {"class": 4}},
                              "vehicle": {"cars": 2}},
                 keep_history=[{"speed_m_s": 50.0, "sample": 1}])
    tbi.run(study, tmp_path / "r", progress=False)
    cli("export", tmp_path / "r", "--format", "parquet")
    records = [json.loads(l) for l in (tmp_path / "r" / "jobs.jsonl").read_text().splitlines()]
    tables = {
        "pyarrow": pq.read_table(tmp_path / "r" / "jobs.parquet").to_pylist(),
        "polars": pl.read_parquet(tmp_path / "r" / "jobs.parquet").to_dicts(),
        "pandas": pd.read_parquet(tmp_path / "r" / "jobs.parquet").to_dict("records"),
        "tbi.load": tbi.load(tmp_path / "r").to_dict("records"),
    }
    schema = pq.read_schema(tmp_path / "r" / "jobs.parquet")
    assert str(schema.field("daf").type) == "double"
    assert str(schema.field("sample").type) == "int64"
    assert str(schema.field("steps").type) == "int64"
    assert str(schema.field("status").type) == "string"
    assert str(schema.field("param.speed_m_s").type) == "double"
    assert str(schema.field("contact_loss").type) == "bool"
    for lib, rows in tables.items():
        assert len(rows) == len(records), lib
        for row, rec in zip(rows, records):
            assert row["key"] == rec["key"] and row["sample"] == rec["sample"], lib
            assert row["param.speed_m_s"] == rec["params"]["speed_m_s"], lib
            s = rec["summary"]
            for k, v in s.items():
                if isinstance(v, float):
                    assert row[k] == v or (math.isnan(v) and math.isnan(row[k])), (lib, k)
            assert row["cars.1.max_body_accel_m_s2"] == s["cars"][1]["max_body_accel_m_s2"], lib
            assert list(row["axle_positions_m"]) == s["axle_positions_m"], lib
    # summary.parquet: counts as integers, statistics as floats, as summary.csv
    sp = pl.read_parquet(tmp_path / "r" / "summary.parquet")
    assert sp.schema["n_ok"] == pl.Int64 and sp.schema["daf_mean"] == pl.Float64
    assert tbi.summary(tmp_path / "r")["daf_mean"].tolist() == sp["daf_mean"].to_list()
    # duckdb reads both files with no options: the same rows and the same numbers
    import duckdb

    q = duckdb.sql(f"select key, daf, sample from '{tmp_path / 'r' / 'jobs.parquet'}'").fetchall()
    assert [(r["key"], r["summary"]["daf"], r["sample"]) for r in records] == q
    n = duckdb.sql(f"select count(*) from '{tmp_path / 'r' / 'summary.parquet'}'").fetchall()
    assert n[0][0] == sp.height
    # the kept history as Parquet beside its CSV, every column float64, the same numbers
    (hcsv,) = (tmp_path / "r" / "histories").glob("*.csv")
    hp = pl.read_parquet(hcsv.with_suffix(".parquet"))
    hc = pl.read_csv(hcsv)
    assert hp.columns == hc.columns and all(t == pl.Float64 for t in hp.dtypes)
    assert hp.to_numpy().tolist() == hc.to_numpy().astype(float).tolist()
    # polars reads jobs.jsonl itself, without options
    nd = pl.read_ndjson(tmp_path / "r" / "jobs.jsonl")
    assert nd.height == len(records)


def test_trains_and_validate():
    names = [t["name"] for t in tbi.trains()]
    assert "HSLM-A1" in names and "Eurostar" in names
    a1 = tbi.train("HSLM-A1")
    assert len(a1["axles_m"]) == 50 and a1["length_m"] == 397.525
    with pytest.raises(ValueError, match="not in the library") as e:
        tbi.train("TGV-X")
    assert "TGV-X" in str(e.value) and "--train" not in str(e.value)
    checks = tbi.validate()
    assert checks and all(c["pass"] for c in checks)


def test_quickstart_example_writes_its_png(tmp_path):
    env = dict(os.environ, TBI_QUICKSTART_OUT=str(tmp_path))
    subprocess.run([sys.executable, str(ROOT / "examples" / "quickstart.py")], check=True, env=env)
    png = tmp_path / "quickstart.png"
    assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
