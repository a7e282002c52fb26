"""Forward migration: a store written by schema version 1 opens, is migrated and keeps its data.

The version-1 DDL is frozen here on purpose (not imported from ``core.store.schema``), so a later
edit of the migration code cannot silently change what "a version-1 file" means.
"""

from __future__ import annotations

import duckdb
import pandas as pd
import pytest

from core.errors import StoreError
from core.store import SCHEMA_VERSION, Store

V1_DDL = """
CREATE TABLE meta (key VARCHAR PRIMARY KEY, value VARCHAR NOT NULL);
CREATE SEQUENCE project_seq START 1;
CREATE SEQUENCE dataset_seq START 1;
CREATE SEQUENCE scenario_seq START 1;
CREATE SEQUENCE run_seq START 1;
CREATE SEQUENCE var_seq START 1;
CREATE TABLE projects (
    project_id INTEGER PRIMARY KEY,
    name VARCHAR NOT NULL UNIQUE,
    description VARCHAR NOT NULL DEFAULT '',
    created_at TIMESTAMP NOT NULL
);
CREATE TABLE files (
    sha256 VARCHAR PRIMARY KEY,
    size BIGINT NOT NULL,
    content BLOB NOT NULL,
    created_at TIMESTAMP NOT NULL
);
CREATE TABLE project_files (
    project_id INTEGER NOT NULL,
    sha256 VARCHAR NOT NULL,
    original_name VARCHAR NOT NULL,
    kind VARCHAR NOT NULL,
    added_at TIMESTAMP NOT NULL
);
CREATE TABLE datasets (
    dataset_id INTEGER PRIMARY KEY,
    project_id INTEGER NOT NULL,
    name VARCHAR NOT NULL,
    kind VARCHAR NOT NULL,
    file_sha256 VARCHAR,
    column_map VARCHAR,
    metadata VARCHAR,
    n_rows BIGINT NOT NULL,
    start_time TIMESTAMP,
    end_time TIMESTAMP,
    created_at TIMESTAMP NOT NULL
);
CREATE TABLE scenarios (
    scenario_id INTEGER PRIMARY KEY,
    project_id INTEGER NOT NULL,
    name VARCHAR NOT NULL,
    schema_version INTEGER NOT NULL,
    json VARCHAR NOT NULL,
    created_at TIMESTAMP NOT NULL
);
CREATE TABLE runs (
    run_id INTEGER PRIMARY KEY,
    project_id INTEGER NOT NULL,
    scenario_id INTEGER,
    name VARCHAR NOT NULL,
    status VARCHAR NOT NULL,
    started_at TIMESTAMP,
    finished_at TIMESTAMP,
    scenario_json VARCHAR NOT NULL,
    code_version VARCHAR NOT NULL,
    solver_stats VARCHAR,
    error VARCHAR,
    created_at TIMESTAMP NOT NULL
);
CREATE TABLE parameters (
    run_id INTEGER NOT NULL,
    name VARCHAR NOT NULL,
    value DOUBLE,
    free BOOLEAN,
    minimum DOUBLE,
    maximum DOUBLE,
    covariance DOUBLE,
    unit VARCHAR
);
CREATE TABLE metrics (
    run_id INTEGER NOT NULL,
    output VARCHAR NOT NULL,
    metric VARCHAR NOT NULL,
    value DOUBLE
);
CREATE TABLE kpis (
    run_id INTEGER NOT NULL,
    controller VARCHAR NOT NULL,
    kpi VARCHAR NOT NULL,
    value DOUBLE,
    unit VARCHAR
);
CREATE TABLE ts_variables (
    var_id INTEGER PRIMARY KEY,
    run_id INTEGER,
    dataset_id INTEGER,
    series VARCHAR NOT NULL,
    variable VARCHAR NOT NULL,
    n_points BIGINT NOT NULL,
    t_start TIMESTAMP,
    t_end TIMESTAMP
);
CREATE TABLE timeseries (
    var_id INTEGER NOT NULL,
    time TIMESTAMP NOT NULL,
    value DOUBLE NOT NULL
);
"""


def _statements(script: str):
    return [s for s in script.split(";") if s.strip()]


def _write_v1_store(path) -> None:
    con = duckdb.connect(str(path))
    for statement in _statements(V1_DDL):
        con.execute(statement)
    con.execute("INSERT INTO meta VALUES ('app', 'mpc-studio'), ('schema_version', '1')")
    con.execute("INSERT INTO projects VALUES (1, 'Old', '', '2025-06-01 00:00:00')")
    con.execute(
        "INSERT INTO runs VALUES (1, 1, NULL, 'old run', 'succeeded', '2025-06-01 00:00:00', "
        "'2025-06-01 00:05:00', '{\"name\": \"old\"}', '0.0.1', '{}', NULL, "
        "'2025-06-01 00:05:00')"
    )
    con.execute("INSERT INTO kpis VALUES (1, 'mpc', 'cost_tot', 1.25, '$/m2')")
    con.execute(
        "INSERT INTO ts_variables VALUES (1, 1, NULL, 'mpc', 'PTot', 3, "
        "'2025-06-01 00:00:00', '2025-06-01 00:30:00')"
    )
    con.execute(
        "INSERT INTO timeseries VALUES (1, '2025-06-01 00:00:00', 10.0), "
        "(1, '2025-06-01 00:15:00', 20.0), (1, '2025-06-01 00:30:00', 30.0)"
    )
    # sequences must continue after the old rows, as the old code left them
    for seq in ("project_seq", "run_seq", "var_seq"):
        con.execute(f"SELECT nextval('{seq}')")
    con.close()


def _columns(path) -> pd.DataFrame:
    con = duckdb.connect(str(path), read_only=True)
    try:
        return con.execute(
            "SELECT table_name, column_name, data_type FROM information_schema.columns "
            "WHERE table_schema = 'main' ORDER BY table_name, column_name"
        ).df()
    finally:
        con.close()


def test_v1_store_is_migrated_and_keeps_its_runs(tmp_path, record_factory):
    old = tmp_path / "v1.duckdb"
    _write_v1_store(old)
    with Store(old, preload_sample=False) as st:
        assert not st.created and st.schema_version == SCHEMA_VERSION == 3
        runs = st.runs()
        assert runs["name"].tolist() == ["old run"] and runs["sweep_id"].isna().all()
        assert runs["kind"].tolist() == ["closed loop"]
        assert st.kpis(1)["value"].tolist() == [1.25]
        series = st.timeseries(1, "mpc")
        assert series["PTot"].tolist() == [10.0, 20.0, 30.0]
        assert str(series.index.tz) == "UTC"
        # the migrated store takes new runs (with the v2 columns) after the old ones
        sweep = st.create_sweep("s", "{}", {"control.horizon": [1, 2]})
        new = st.save_run(record_factory(0, sweep_id=sweep, variant={"control.horizon": 1}))
        assert new == 2 and st.run_info(new)["variant"] == {"control.horizon": 1}
        assert st.run_info(new)["kind"] == "sweep"
        assert st.query("SELECT count(*) AS n FROM timeseries_long WHERE run_id = 1")["n"][0] == 3
    fresh = tmp_path / "fresh.duckdb"
    Store(fresh, preload_sample=False).close()
    # a migrated file and a new file have exactly the same tables, columns and types
    pd.testing.assert_frame_equal(_columns(old), _columns(fresh))


def test_store_from_a_newer_version_is_refused(tmp_path):
    path = tmp_path / "future.duckdb"
    Store(path, preload_sample=False).close()
    con = duckdb.connect(str(path))
    con.execute("UPDATE meta SET value = '99' WHERE key = 'schema_version'")
    con.close()
    with pytest.raises(StoreError, match="schema version 99, newer than this MPC Studio"):
        Store(path)


def test_read_only_open_of_an_old_store_says_it_needs_migrating(tmp_path):
    old = tmp_path / "v1.duckdb"
    _write_v1_store(old)
    with pytest.raises(StoreError, match="needs migrating"):
        Store(old, read_only=True)


def test_migration_gives_old_runs_the_kind_their_names_and_sweeps_imply(tmp_path):
    old = tmp_path / "v1.duckdb"
    _write_v1_store(old)
    con = duckdb.connect(str(old))
    for run_id, name in ((2, "training: lbnl71t"), (3, "Open loop: Monday"), (4, "my study")):
        con.execute(
            f"INSERT INTO runs VALUES ({run_id}, 1, NULL, '{name}', 'succeeded', NULL, NULL, "
            "'{}', '0.0.1', '{}', NULL, '2025-06-01 00:05:00')"
        )
    con.close()
    with Store(old, preload_sample=False) as st:
        runs = st.runs().set_index("run_id")
        assert runs["kind"].to_dict() == {
            1: "closed loop", 2: "training", 3: "open loop", 4: "closed loop"
        }
