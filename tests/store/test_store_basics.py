"""Store basics: projects, files, datasets, scenarios, runs and their time series."""

from __future__ import annotations

import hashlib
import io

import numpy as np
import pandas as pd
import pytest

from core.errors import StoreError
from core.store import SCHEMA_VERSION, Store, default_store_path


@pytest.fixture
def store(tmp_path):
    with Store(tmp_path / "s.duckdb", preload_sample=False) as st:
        yield st


def test_new_store_has_current_schema_and_default_path(tmp_path, monkeypatch):
    path = tmp_path / "deep" / "folder" / "s.duckdb"
    with Store(path, preload_sample=False) as st:
        assert st.created and st.schema_version == SCHEMA_VERSION
    with Store(path, preload_sample=False) as st:
        assert not st.created
    monkeypatch.setenv("MPC_STUDIO_DB", str(tmp_path / "env.duckdb"))
    assert default_store_path() == tmp_path / "env.duckdb"
    monkeypatch.delenv("MPC_STUDIO_DB")
    assert default_store_path().name == "store.duckdb"


def test_files_are_content_addressed(store, tmp_path):
    data = b"Date,T\n2026-01-01,1\n"
    digest = store.put_file(data, "a.csv", kind="csv", project="P")
    assert digest == hashlib.sha256(data).hexdigest()
    (tmp_path / "b.csv").write_bytes(data)
    assert store.put_file(tmp_path / "b.csv", kind="csv", project="P") == digest
    assert store.put_file(io.BytesIO(data), "c.csv", project="Q") == digest
    assert store.get_file(digest) == data
    files = store.files("P")
    assert sorted(files["original_name"]) == ["a.csv", "b.csv"]
    assert set(files["size"]) == {len(data)}
    assert store.query("SELECT count(*) AS n FROM files")["n"].iloc[0] == 1
    with pytest.raises(StoreError, match="no file with sha256"):
        store.get_file("0" * 64)


def test_dataset_round_trip(store):
    index = pd.date_range("2026-01-01", periods=48, freq="h", tz="UTC")
    frame = pd.DataFrame({"weaTDryBul": np.linspace(260, 280, 48), "weaRelHum": 0.5}, index=index)
    frame.iloc[5, 0] = np.nan
    did = store.save_dataset(
        "weather", frame, kind="epw", column_map={"T": ["weaTDryBul", "degC"]}, metadata={"a": 1}
    )
    pd.testing.assert_frame_equal(store.load_dataset(did), frame, check_freq=False)
    info = store.dataset_info(did)
    assert info["column_map"] == {"T": ["weaTDryBul", "degC"]} and info["n_rows"] == 48


def test_run_round_trip(store, record_factory, same_record):
    record = record_factory(3)
    run_id = store.save_run(record)
    same_record(record, store.load_run(run_id))
    info = store.run_info(run_id)
    assert info["status"] == "succeeded" and info["code_version"].startswith("0.")
    assert info["started_at"] == pd.Timestamp("2026-01-12T00:00", tz="UTC")
    assert store.series_names(run_id) == ["baseline", "mpc"]
    runs = store.runs()
    assert list(runs["run_id"]) == [run_id] and runs["project"].iloc[0] == "Default"


def test_timeseries_filters(store, record_factory):
    record = record_factory(1, n=96)
    run_id = store.save_run(record)
    full = record.timeseries["mpc"]
    t0 = full.index[10]
    t1 = full.index[20]
    got = store.timeseries(run_id, "mpc", variables=["PTot"], start=t0, end=t1)
    pd.testing.assert_frame_equal(got, full.loc[t0 : full.index[19], ["PTot"]], check_freq=False)
    with pytest.raises(StoreError, match="no variable 'nope'"):
        store.timeseries(run_id, "mpc", variables=["nope"])
    with pytest.raises(StoreError, match=r"no series 'forecast' \(it has baseline, mpc\)"):
        store.timeseries(run_id, "forecast")
    # an unknown run is an error everywhere, not an empty answer
    for read in (store.series_names, store.kpis, store.metrics, store.parameters):
        with pytest.raises(StoreError, match="no run with id 99"):
            read(99)
    for read in (store.variables, store.timeseries):
        with pytest.raises(StoreError, match="no run with id 99"):
            read(99, "mpc")


def test_variables_on_different_times_are_joined(store, record_factory):
    fast = pd.Series(
        np.arange(8.0), index=pd.date_range("2026-01-01", periods=8, freq="15min", tz="UTC")
    )
    slow = pd.Series([1.0, 2.0], index=pd.date_range("2026-01-01", periods=2, freq="1h", tz="UTC"))
    frame = pd.concat({"PTot": fast, "TZon_wes": slow}, axis=1)
    run_id = store.save_run(record_factory(0, timeseries={"mpc": frame}))
    got = store.timeseries(run_id, "mpc")
    pd.testing.assert_frame_equal(got, frame, check_freq=False)
    assert got["TZon_wes"].notna().sum() == 2


def test_bad_records_are_refused(store, record_factory):
    naive = pd.DataFrame({"PTot": [1.0]}, index=pd.DatetimeIndex(["2026-01-01"]))
    with pytest.raises(StoreError, match="without time zone"):
        store.save_run(record_factory(0, timeseries={"mpc": naive}))
    text = pd.DataFrame({"PTot": ["a"]}, index=pd.DatetimeIndex(["2026-01-01"], tz="UTC"))
    with pytest.raises(StoreError, match="column 'PTot': values must be numbers"):
        store.save_run(record_factory(0, timeseries={"mpc": text}))
    with pytest.raises(StoreError, match="run status must be one of"):
        record_factory(0, status="done")
    # nothing of the refused runs was kept
    assert store.runs().empty
    assert store.query("SELECT count(*) AS n FROM timeseries")["n"].iloc[0] == 0
    # query is for reading: a write through it would bypass the whole-run transactions
    for sql in ("DELETE FROM runs", "SELECT 1; DROP TABLE runs", "SELEKT 1"):
        with pytest.raises(StoreError, match=r"Store\.query"):
            store.query(sql)
    assert store.query("SELECT count(*) AS n FROM runs")["n"].iloc[0] == 0
    with pytest.raises(StoreError, match="no run with id 42"):
        store.run_info(42)


def test_failed_run_and_delete(store, record_factory):
    failed = record_factory(0, status="failed", error="emulator crashed", timeseries={})
    rid = store.save_run(failed)
    keep = store.save_run(record_factory(1))
    assert store.run_info(rid)["error"] == "emulator crashed"
    store.delete_run(rid)
    assert list(store.runs()["run_id"]) == [keep]
    left = store.query("SELECT DISTINCT run_id FROM ts_variables")["run_id"].tolist()
    assert left == [keep]


def test_read_only_store(tmp_path, record_factory):
    path = tmp_path / "s.duckdb"
    with Store(path, preload_sample=False) as st:
        rid = st.save_run(record_factory(0))
    with Store(path, read_only=True) as ro:
        assert ro.run_info(rid)["name"] == "run 0"
        with pytest.raises(StoreError, match="read-only"):
            ro.save_run(record_factory(1))


def test_same_process_shares_the_file(tmp_path, record_factory):
    path = tmp_path / "s.duckdb"
    with Store(path, preload_sample=False) as a, Store(path, preload_sample=False) as b:
        rid = a.save_run(record_factory(0))
        assert b.run_info(rid)["name"] == "run 0"  # one database, two handles
        with pytest.raises(StoreError, match="already open in this process with other settings"):
            Store(path, read_only=True)
