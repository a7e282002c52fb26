"""The DuckDB schema of the run store and its forward migrations.

A store is created by running every migration from an empty database, so a new file and an old
file brought forward end in the same schema. ``meta`` holds ``app = 'mpc-studio'`` (how a store
is told from a foreign DuckDB file) and ``schema_version``.

Times are ``TIMESTAMP`` in UTC (naive in DuckDB, tz-aware UTC in pandas). JSON is kept as
``VARCHAR``. Time series are long: ``ts_variables`` has one row per (run or dataset, series,
variable) with a ``var_id``; ``timeseries`` holds ``(var_id, time, value)`` rows written in
``var_id`` order, so DuckDB's zone maps make a filter by run and variable read only that range.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable

import duckdb

APP_ID = "mpc-studio"

# Version 1: the first schema (projects, files, datasets, scenarios, runs and their results).
_V1 = """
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

# Version 2: sweeps (a run can belong to a sweep and carry its variant's settings) and a long
# view of the time series with names, for SQL users.
_V2 = """
CREATE SEQUENCE sweep_seq START 1;
CREATE TABLE sweeps (
    sweep_id INTEGER PRIMARY KEY,
    project_id INTEGER NOT NULL,
    name VARCHAR NOT NULL,
    base_scenario_json VARCHAR NOT NULL,
    vary VARCHAR NOT NULL,
    created_at TIMESTAMP NOT NULL
);
ALTER TABLE runs ADD COLUMN sweep_id INTEGER;
ALTER TABLE runs ADD COLUMN variant VARCHAR;
CREATE VIEW timeseries_long AS
    SELECT v.run_id, v.dataset_id, v.series, v.variable, t.time, t.value
    FROM timeseries t JOIN ts_variables v USING (var_id);
"""


# Version 3: a run says what it is (training, open loop, closed loop, sweep) in ``kind``, which
# earlier stores told by a name prefix ("training: ...") or a sweep id; existing runs get the
# kind those imply (core.store.records.infer_kind, written out in SQL).
_V3 = """
ALTER TABLE runs ADD COLUMN kind VARCHAR;
UPDATE runs SET kind = CASE
    WHEN sweep_id IS NOT NULL THEN 'sweep'
    WHEN lower(name) LIKE 'training:%' THEN 'training'
    WHEN lower(name) LIKE 'open loop%' THEN 'open loop'
    ELSE 'closed loop' END;
"""


def _run_script(con: duckdb.DuckDBPyConnection, script: str) -> None:
    for statement in script.split(";"):
        if statement.strip():
            con.execute(statement)


def _to_v1(con: duckdb.DuckDBPyConnection) -> None:
    _run_script(con, _V1)
    con.execute("INSERT INTO meta VALUES ('app', ?), ('schema_version', '0')", [APP_ID])


def _to_v2(con: duckdb.DuckDBPyConnection) -> None:
    _run_script(con, _V2)


def _to_v3(con: duckdb.DuckDBPyConnection) -> None:
    _run_script(con, _V3)


#: ``MIGRATIONS[i]`` brings a store from version ``i`` to version ``i + 1``.
MIGRATIONS: tuple[Callable[[duckdb.DuckDBPyConnection], None], ...] = (
    _to_v1,
    _to_v2,
    _to_v3,
)

#: The schema version this code writes.
SCHEMA_VERSION = len(MIGRATIONS)


def migrate(con: duckdb.DuckDBPyConnection, from_version: int) -> int:
    """Apply the migrations after ``from_version``, each in its own transaction.

    Returns the new version. A crash between two migrations leaves a store at an intermediate
    version that the next open continues from.
    """
    version = from_version
    for step in MIGRATIONS[from_version:]:
        con.execute("BEGIN TRANSACTION")
        try:
            step(con)
            version += 1
            con.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'", [str(version)])
            con.execute("COMMIT")
        except Exception:
            with contextlib.suppress(duckdb.Error):
                con.execute("ROLLBACK")
            raise
    return version
