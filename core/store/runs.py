"""Writing and reading run records (functions over a DuckDB cursor)."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd

from core.errors import StoreError
from core.store.connection import naive_utc, utcnow
from core.store.records import (
    KPI_COLUMNS,
    METRIC_COLUMNS,
    PARAMETER_COLUMNS,
    RunRecord,
    code_version,
)
from core.store.timeseries import read_series, series_names, write_series

RUN_COLUMNS = (
    "run_id, project_id, scenario_id, name, status, started_at, finished_at, scenario_json, "
    "code_version, solver_stats, error, created_at, sweep_id, variant, kind"
)


def _json(value) -> str | None:
    if value is None:
        return None

    def default(obj):
        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
        return str(obj)

    return json.dumps(value, default=default, allow_nan=True)


def _float(value) -> float | None:
    if value is None:
        return None
    try:
        out = float(value)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(out) else out


def _check_columns(frame: pd.DataFrame, columns, what: str) -> None:
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise StoreError(
            f"run record {what}: expected columns {', '.join(columns)}, "
            f"missing {', '.join(missing)}"
        )


def insert_run(cur, record: RunRecord, project_id: int) -> int:
    """Write a whole run inside the caller's transaction; return the new run id."""
    run_id = cur.execute("SELECT nextval('run_seq')").fetchone()[0]
    cur.execute(
        f"INSERT INTO runs ({RUN_COLUMNS}) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        [
            run_id,
            project_id,
            record.scenario_id,
            record.name,
            record.status,
            naive_utc(record.started_at),
            naive_utc(record.finished_at),
            record.scenario_json,
            record.code_version or code_version(),
            _json(record.solver_stats or {}),
            record.error,
            utcnow(),
            record.sweep_id,
            _json(record.variant),
            record.stored_kind(),
        ],
    )
    if record.parameters is not None and not record.parameters.empty:
        table = record.parameters
        _check_columns(table, PARAMETER_COLUMNS, "parameters")
        rows = [
            (
                run_id,
                str(name),
                _float(row["Value"]),
                None if pd.isna(row["Free"]) else bool(row["Free"]),
                _float(row["Minimum"]),
                _float(row["Maximum"]),
                _float(row["Covariance"]),
                None if pd.isna(row["Unit"]) else str(row["Unit"]),
            )
            for name, row in table.iterrows()
        ]
        cur.executemany("INSERT INTO parameters VALUES (?, ?, ?, ?, ?, ?, ?, ?)", rows)
    if record.metrics is not None and not record.metrics.empty:
        _check_columns(record.metrics, METRIC_COLUMNS, "metrics")
        rows = [
            (run_id, str(o), str(m), _float(v))
            for o, m, v in record.metrics[list(METRIC_COLUMNS)].itertuples(index=False)
        ]
        cur.executemany("INSERT INTO metrics VALUES (?, ?, ?, ?)", rows)
    if record.kpis is not None and not record.kpis.empty:
        _check_columns(record.kpis, KPI_COLUMNS, "kpis")
        rows = [
            (run_id, str(c), str(k), _float(v), None if pd.isna(u) else str(u))
            for c, k, v, u in record.kpis[list(KPI_COLUMNS)].itertuples(index=False)
        ]
        cur.executemany("INSERT INTO kpis VALUES (?, ?, ?, ?, ?)", rows)
    for series, frame in record.timeseries.items():
        write_series(cur, series, frame, run_id=run_id)
    return run_id


def delete_run(cur, run_id: int) -> None:
    """Remove a run and everything it owns, inside the caller's transaction."""
    cur.execute(
        "DELETE FROM timeseries WHERE var_id IN (SELECT var_id FROM ts_variables WHERE run_id = ?)",
        [run_id],
    )
    for table in ("ts_variables", "kpis", "metrics", "parameters", "runs"):
        cur.execute(f"DELETE FROM {table} WHERE run_id = ?", [run_id])


def run_info(cur, run_id: int) -> dict:
    """The ``runs`` row of one run as a dict (JSON columns parsed, times tz-aware UTC)."""
    row = cur.execute(
        f"SELECT r.{RUN_COLUMNS.replace(', ', ', r.')}, p.name AS project "
        "FROM runs r JOIN projects p USING (project_id) WHERE r.run_id = ?",
        [run_id],
    ).fetchone()
    if row is None:
        raise StoreError(f"no run with id {run_id} in the store")
    names = [c.strip() for c in RUN_COLUMNS.split(",")] + ["project"]
    info = dict(zip(names, row, strict=True))
    info["solver_stats"] = json.loads(info["solver_stats"]) if info["solver_stats"] else {}
    info["variant"] = json.loads(info["variant"]) if info["variant"] else None
    for key in ("started_at", "finished_at", "created_at"):
        if info[key] is not None:
            info[key] = pd.Timestamp(info[key]).tz_localize("UTC")
    return info


def list_runs(
    cur, project: str | None = None, sweep_id: int | None = None, kind: str | None = None
) -> pd.DataFrame:
    """One row per run: id, project, name, kind (:data:`core.store.records.RUN_KINDS`),
    status, times, sweep, variant, code version; ``kind`` keeps runs of that kind."""
    sql = (
        "SELECT r.run_id, p.name AS project, r.name, r.kind, r.status, r.started_at, "
        "r.finished_at, "
        "r.sweep_id, r.variant, r.code_version, r.error FROM runs r "
        "JOIN projects p USING (project_id) WHERE 1 = 1"
    )
    params: list = []
    if project is not None:
        sql += " AND p.name = ?"
        params.append(project)
    if sweep_id is not None:
        sql += " AND r.sweep_id = ?"
        params.append(sweep_id)
    if kind is not None:
        sql += " AND r.kind = ?"
        params.append(kind)
    frame = cur.execute(sql + " ORDER BY r.run_id", params).df()
    for col in ("started_at", "finished_at"):
        frame[col] = pd.to_datetime(frame[col]).dt.tz_localize("UTC")
    return frame


def read_parameters(cur, run_id: int) -> pd.DataFrame:
    """The fitted parameter table of a run (index ``Name``)."""
    frame = cur.execute(
        "SELECT name AS Name, free AS Free, value AS Value, minimum AS Minimum, "
        "maximum AS Maximum, covariance AS Covariance, unit AS Unit "
        "FROM parameters WHERE run_id = ? ORDER BY rowid",
        [run_id],
    ).df()
    return frame.set_index("Name")


def read_metrics(cur, run_id: int) -> pd.DataFrame:
    """Validation metrics of a run, long (``output metric value``)."""
    return cur.execute(
        "SELECT output, metric, value FROM metrics WHERE run_id = ? ORDER BY rowid", [run_id]
    ).df()


def read_kpis(cur, run_id: int) -> pd.DataFrame:
    """KPIs of a run, long (``controller kpi value unit``)."""
    return cur.execute(
        "SELECT controller, kpi, value, unit FROM kpis WHERE run_id = ? ORDER BY rowid", [run_id]
    ).df()


def load_record(cur, run_id: int) -> RunRecord:
    """A stored run as a :class:`RunRecord` (the inverse of :func:`insert_run`)."""
    info = run_info(cur, run_id)
    return RunRecord(
        name=info["name"],
        scenario_json=info["scenario_json"],
        status=info["status"],
        project=info["project"],
        started_at=None if info["started_at"] is None else info["started_at"].to_pydatetime(),
        finished_at=None if info["finished_at"] is None else info["finished_at"].to_pydatetime(),
        code_version=info["code_version"],
        solver_stats=info["solver_stats"],
        error=info["error"],
        parameters=read_parameters(cur, run_id),
        metrics=read_metrics(cur, run_id),
        kpis=read_kpis(cur, run_id),
        timeseries={
            s: read_series(cur, s, run_id=run_id) for s in series_names(cur, run_id=run_id)
        },
        scenario_id=info["scenario_id"],
        sweep_id=info["sweep_id"],
        variant=info["variant"],
        kind=info["kind"],
    )
