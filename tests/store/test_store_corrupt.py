"""Files that are not stores, or damaged stores, give StoreCorruptError with a clear sentence."""

from __future__ import annotations

import os
import shutil

import duckdb
import pytest

from core.errors import StoreCorruptError, StoreError
from core.store import Store


def test_random_bytes(tmp_path):
    path = tmp_path / "notes.duckdb"
    path.write_bytes(os.urandom(20_000))
    with pytest.raises(StoreCorruptError, match="not an MPC Studio store: it is not a DuckDB"):
        Store(path)


def test_text_file_and_empty_file(tmp_path):
    text = tmp_path / "weather.epw"
    text.write_text("LOCATION,Chicago Ohare Intl Ap,IL,USA,TMY3,725300\n" * 100)
    with pytest.raises(StoreCorruptError, match="not a DuckDB database"):
        Store(text)
    empty = tmp_path / "empty.duckdb"
    empty.touch()
    with pytest.raises(StoreCorruptError, match="the file is empty"):
        Store(empty)


def test_foreign_duckdb_database(tmp_path):
    path = tmp_path / "other.duckdb"
    con = duckdb.connect(str(path))
    con.execute("CREATE TABLE sales (id INTEGER, amount DOUBLE)")
    con.close()
    with pytest.raises(StoreCorruptError, match="DuckDB database but not an MPC Studio store"):
        Store(path)
    con = duckdb.connect(str(path))
    con.execute("CREATE TABLE meta (key VARCHAR, value VARCHAR)")
    con.execute("INSERT INTO meta VALUES ('app', 'someone-else')")
    con.close()
    with pytest.raises(StoreCorruptError, match="found 'someone-else'"):
        Store(path)


def test_directory(tmp_path):
    with pytest.raises(StoreError, match="it is a directory"):
        Store(tmp_path)


def test_damaged_blocks(tmp_path, record_factory):
    good = tmp_path / "good.duckdb"
    with Store(good, preload_sample=False) as st:
        rid = st.save_run(record_factory(0, n=100_000))
    size = good.stat().st_size
    seen = []
    # overwrite a 4 KiB block at a few places: the header, the catalog and the data
    for offset in (0, 12_288, size // 2):
        bad = tmp_path / f"bad{offset}.duckdb"
        shutil.copy(good, bad)
        with bad.open("r+b") as f:
            f.seek(offset)
            f.write(os.urandom(4096))
        with pytest.raises(StoreCorruptError) as err, Store(bad, preload_sample=False) as st:
            st.load_run(rid)
        seen.append(str(err.value))
    assert all(str(tmp_path) in text for text in seen)
