"""Store and transfer hardening (issue 13): garbage imports, values that are not numbers,
damaged or foreign store files, DuckDB's reach, and names that would become paths."""

from __future__ import annotations

import json
import os
import shutil
import sqlite3

import pandas as pd
import pytest

from core.errors import DataError, StoreCorruptError, StoreError
from core.store import Store
from core.store import timeseries as ts


@pytest.fixture
def store(tmp_path):
    with Store(tmp_path / "s.duckdb", preload_sample=False) as st:
        yield st


@pytest.fixture
def exported(store, record_factory, tmp_path):
    rid = store.save_run(record_factory(0))
    return store.export_run(rid, tmp_path / "export")


# ---- import of garbage ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "content",
    [b"not parquet at all", b"PAR1" + os.urandom(200) + b"PAR1", b"", b"\x00" * 1000],
    ids=["text", "lying magic", "empty", "zeros"],
)
def test_garbage_parquet_is_a_data_error(store, exported, content):
    (exported / "timeseries" / "mpc.parquet").write_bytes(content)
    with pytest.raises(DataError) as err:
        store.import_run(exported)
    assert err.value.file.endswith("mpc.parquet") and "Parquet" in str(err.value)


def test_garbage_csv_series_is_a_data_error(store, exported):
    (exported / "timeseries" / "mpc.parquet").unlink()
    (exported / "timeseries" / "mpc.csv").write_text("time,PTot\nyesterday,1\n")
    with pytest.raises(DataError, match="bad time values"):
        store.import_run(exported)
    (exported / "timeseries" / "mpc.csv").write_text("time,PTot\n2026-01-01T00:00:00Z,abc\n")
    with pytest.raises(DataError, match="not numeric"):
        store.import_run(exported)


# (case, file, column, bad value) -> the cell is refused with its line, never stored as NaN
BAD_CELLS = [
    ("kpi abc", "kpis.csv", "value", "abc"),
    ("metric 1,5", "metrics.csv", "value", "1,5"),
    ("parameter value x", "parameters.csv", "Value", "x"),
    ("covariance text", "parameters.csv", "Covariance", "big"),
]


@pytest.mark.parametrize("file, column, value", [c[1:] for c in BAD_CELLS],
                         ids=[c[0] for c in BAD_CELLS])  # fmt: skip
def test_a_cell_that_is_not_a_number_is_refused(store, exported, file, column, value):
    frame = pd.read_csv(exported / file, dtype=str, keep_default_na=False)
    frame.loc[0, column] = value
    frame.to_csv(exported / file, index=False)
    n_runs = len(store.runs())
    with pytest.raises(DataError) as err:
        store.import_run(exported)
    assert err.value.file.endswith(file) and err.value.line == 2 and err.value.column == column
    assert err.value.found == repr(value)
    assert len(store.runs()) == n_runs  # nothing stored


def test_empty_kpi_cells_stay_empty(store, exported):
    frame = pd.read_csv(exported / "kpis.csv", dtype=str, keep_default_na=False)
    frame.loc[0, "value"] = ""
    frame.to_csv(exported / "kpis.csv", index=False)
    rid = store.import_run(exported)
    assert store.kpis(rid)["value"].isna().sum() == 1


@pytest.mark.parametrize(
    "text",
    [b"\xff\xfe\x00garbage", b'{"format": ' + b"[" * 100_000 + b"]" * 100_000 + b"}"],
    ids=["not utf-8", "nested"],
)
def test_garbage_run_json(store, exported, text):
    (exported / "run.json").write_bytes(text)
    with pytest.raises(DataError) as err:
        store.import_run(exported)
    assert err.value.file.endswith("run.json")


@pytest.mark.parametrize(
    "key, value", [("series", "mpc"), ("solver_stats", [1]), ("status", "great"), ("name", 5)]
)
def test_run_json_fields_of_the_wrong_type(store, exported, key, value):
    info = json.loads((exported / "run.json").read_text())
    info[key] = value
    (exported / "run.json").write_text(json.dumps(info))
    with pytest.raises(DataError) as err:
        store.import_run(exported)
    assert err.value.column == key


def test_save_run_refuses_a_kpi_that_is_not_a_number(store, record_factory):
    record = record_factory(1)
    record.kpis = record.kpis.astype({"value": object})
    record.kpis.loc[0, "value"] = "abc"
    with pytest.raises(StoreError, match=r"kpis: row 1, column 'value': expected a number"):
        store.save_run(record)


# ---- damaged and foreign store files --------------------------------------------------------


@pytest.fixture(scope="module")
def big_store(tmp_path_factory):
    """Two runs of 200,000 rows x 2 variables (about 8 MB): big enough that a file cut at 90 %
    still opens and lists its runs, and fails when the data are read."""
    import numpy as np

    from core.store import RunRecord, kpi_frame

    path = tmp_path_factory.mktemp("big") / "big.duckdb"
    index = pd.date_range("2026-01-01", periods=200_000, freq="1min", tz="UTC")
    rng = np.random.default_rng(0)
    with Store(path, preload_sample=False) as st:
        for seed in range(2):
            frame = pd.DataFrame({"PTot": rng.random(len(index)), "TZon_a": rng.random(len(index))},
                                 index=index)  # fmt: skip
            st.save_run(RunRecord(name=f"big {seed}", scenario_json="{}", timeseries={"mpc": frame},
                                  kpis=kpi_frame({"mpc": {"cost_tot": 1.0}})))  # fmt: skip
    return path


@pytest.mark.parametrize("fraction", [0.5, 0.9])
def test_truncated_store_is_corrupt_with_advice(big_store, tmp_path, fraction):
    bad = tmp_path / "cut.duckdb"
    shutil.copy(big_store, bad)
    with bad.open("r+b") as fh:
        fh.truncate(int(big_store.stat().st_size * fraction))
    with pytest.raises(StoreCorruptError) as err, Store(bad, read_only=True) as st:
        for rid in st.runs()["run_id"]:  # opening or reading fails
            st.load_run(int(rid))
    text = str(err.value)
    assert str(bad) in text and "backup" in text and "export" in text


def test_sqlite_file_is_refused_without_touching_it(tmp_path):
    path = tmp_path / "app.db"
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE t (x INTEGER)")
    con.commit()
    con.close()
    before = path.read_bytes()
    with pytest.raises(StoreCorruptError, match=r"not a DuckDB database \(it is an SQLite"):
        Store(path)
    assert path.read_bytes() == before
    assert not (tmp_path / "app.db.wal").exists()


def test_extensions_and_external_files_are_off(store):
    settings = store.query(
        "SELECT current_setting('autoinstall_known_extensions') AS i, "
        "current_setting('autoload_known_extensions') AS l, "
        "current_setting('enable_external_access') AS e"
    ).iloc[0]
    assert not settings["i"] and not settings["l"] and not settings["e"]
    with pytest.raises(StoreError, match="disabled by configuration"):
        store.query("SELECT * FROM read_csv('/etc/hostname')")


def test_store_under_a_file_is_one_sentence(tmp_path):
    (tmp_path / "afile").write_text("x")
    with pytest.raises(StoreError, match=r"afile is a file, not a folder"):
        Store(tmp_path / "afile" / "s.duckdb")


# ---- names that become paths: save, export, import -------------------------------------------

UNSAFE = ["../../x", "/tmp/abs", "a/b", "a\\b", "..", ".hidden", "", "x" * 65, "nul\x00",
          "C:evil", "..\\..\\x", "ok/../../x"]  # fmt: skip


@pytest.mark.parametrize("name", UNSAFE)
def test_save_run_refuses_unsafe_series_names(store, record_factory, name):
    record = record_factory(2)
    record.timeseries = {name: record.timeseries["mpc"]}
    with pytest.raises(StoreError, match="series name cannot be used as a file name"):
        store.save_run(record)
    assert store.runs().empty or "run 2" not in set(store.runs()["name"])


@pytest.mark.parametrize("name", ["../../victim", "/abs/victim", "sub/../../victim"])
def test_import_refuses_series_names_that_leave_the_folder(store, exported, tmp_path, name):
    victim = tmp_path / "victim.parquet"
    shutil.copy(exported / "timeseries" / "mpc.parquet", victim)
    info = json.loads((exported / "run.json").read_text())
    info["series"] = [name]
    (exported / "run.json").write_text(json.dumps(info))
    with pytest.raises(DataError, match="series name cannot be used as a file name") as err:
        store.import_run(exported)
    assert err.value.file.endswith("run.json")


def test_import_refuses_a_symbolic_link_out_of_the_folder(store, exported, tmp_path):
    outside = tmp_path / "outside.parquet"
    shutil.move(exported / "timeseries" / "mpc.parquet", outside)
    os.symlink(outside, exported / "timeseries" / "mpc.parquet")
    with pytest.raises(DataError, match="outside the folders MPC Studio may read"):
        store.import_run(exported)
    os.symlink(tmp_path / "elsewhere.csv", exported / "kpis2.csv")
    (exported / "kpis.csv").unlink()
    os.symlink("/etc/hostname", exported / "kpis.csv")
    with pytest.raises(DataError, match="outside"):
        store.import_run(exported, roots=[exported])


def test_import_folder_must_be_under_an_allowed_root(exported, tmp_path, monkeypatch):
    from core.datapaths import ENV_ROOTS

    monkeypatch.setenv(ENV_ROOTS, "")
    with Store(tmp_path / "area" / "s.duckdb", preload_sample=False) as other:
        with pytest.raises(DataError, match="outside the folders MPC Studio may read"):
            other.import_run(exported)
        assert other.import_run(exported, roots=[exported]) > 0  # the folder a CLI user named
        inside = tmp_path / "area" / "runs"
        shutil.copytree(exported, inside)
        assert other.import_run(inside) > 0  # the store's file area is allowed


def test_export_never_writes_outside_its_folder(store, record_factory, tmp_path):
    """A bad name that reached a store by another way (an older version) stops the export."""
    rid = store.save_run(record_factory(3))
    frame = record_factory(3).timeseries["mpc"]
    with store.transaction() as cur:
        ts.write_series(cur, "../../escaped", frame, run_id=rid)
    target = tmp_path / "deep" / "out"
    with pytest.raises(StoreError, match="series name cannot be used as a file name"):
        store.export_run(rid, target)
    assert not list(tmp_path.rglob("escaped*"))
