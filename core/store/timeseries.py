"""Write and read long-format time series (functions over a DuckDB cursor).

A wide frame (UTC index, one column per variable) is stored as one ``ts_variables`` row per
column and ``(var_id, time, value)`` rows in ``timeseries``, written contiguously in ``var_id``
then time order. NaN cells are not stored, so reading gives back the frame on the union of the
times each variable has.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow as pa

from core.errors import StoreError


def _utc_index(frame: pd.DataFrame, what: str) -> pd.DatetimeIndex:
    index = frame.index
    if not isinstance(index, pd.DatetimeIndex):
        found = type(index).__name__
    elif index.tz is None:
        found = "a DatetimeIndex without time zone"
    else:
        return index.tz_convert("UTC")
    raise StoreError(f"{what}: time series need a tz-aware UTC DatetimeIndex (found {found})")


def _numeric_values(frame: pd.DataFrame, what: str) -> np.ndarray:
    for column in frame.columns:
        if not isinstance(column, str) or not column:
            raise StoreError(f"{what}: column names must be variable names, found {column!r}")
        if not (
            pd.api.types.is_numeric_dtype(frame[column])
            or pd.api.types.is_bool_dtype(frame[column])
        ):
            raise StoreError(
                f"{what}, column '{column}': values must be numbers "
                f"(found dtype {frame[column].dtype})"
            )
    return frame.to_numpy(dtype=float, na_value=np.nan)


def write_series(
    cur,
    series: str,
    frame: pd.DataFrame,
    *,
    run_id: int | None = None,
    dataset_id: int | None = None,
) -> int:
    """Append ``frame`` as series ``series`` of a run or a dataset; return the rows written.

    Must run inside the caller's transaction.
    """
    what = f"series '{series}'"
    if frame.columns.has_duplicates:
        dup = frame.columns[frame.columns.duplicated()][0]
        raise StoreError(f"{what}: column '{dup}' appears twice")
    if frame.shape[1] == 0:
        return 0
    index = _utc_index(frame, what)
    values = _numeric_values(frame, what)
    times = index.as_unit("us").asi8
    order = None if index.is_monotonic_increasing else np.argsort(times, kind="stable")
    if order is not None:
        times, values = times[order], values[order]
    n_vars = values.shape[1]
    var_ids = [
        row[0]
        for row in cur.execute("SELECT nextval('var_seq') FROM range(?)", [n_vars]).fetchall()
    ]
    var_ids.sort()
    id_parts, time_parts, value_parts, meta_rows = [], [], [], []
    for j, column in enumerate(frame.columns):
        column_values = values[:, j]
        keep = ~np.isnan(column_values)
        t = times if keep.all() else times[keep]
        v = column_values if keep.all() else column_values[keep]
        id_parts.append(np.full(len(t), var_ids[j], dtype=np.int32))
        time_parts.append(t)
        value_parts.append(v)
        t_start = pd.Timestamp(t[0], unit="us").to_pydatetime() if len(t) else None
        t_end = pd.Timestamp(t[-1], unit="us").to_pydatetime() if len(t) else None
        meta_rows.append((var_ids[j], run_id, dataset_id, series, column, len(t), t_start, t_end))
    cur.executemany("INSERT INTO ts_variables VALUES (?, ?, ?, ?, ?, ?, ?, ?)", meta_rows)
    batch = pa.table(
        {
            "var_id": pa.array(np.concatenate(id_parts)),
            "time": pa.array(np.concatenate(time_parts).astype("datetime64[us]")),
            "value": pa.array(np.concatenate(value_parts)),
        }
    )
    cur.register("_mpc_ts_batch", batch)
    try:
        cur.execute("INSERT INTO timeseries SELECT var_id, time, value FROM _mpc_ts_batch")
    finally:
        cur.unregister("_mpc_ts_batch")
    return batch.num_rows


def _owner_clause(run_id: int | None, dataset_id: int | None) -> tuple[str, list]:
    if (run_id is None) == (dataset_id is None):
        raise StoreError("give exactly one of run_id and dataset_id")
    return ("run_id = ?", [run_id]) if run_id is not None else ("dataset_id = ?", [dataset_id])


def series_names(cur, *, run_id: int | None = None, dataset_id: int | None = None) -> list[str]:
    """Names of the series stored for a run or a dataset, sorted."""
    clause, params = _owner_clause(run_id, dataset_id)
    rows = cur.execute(
        f"SELECT DISTINCT series FROM ts_variables WHERE {clause} ORDER BY series", params
    ).fetchall()
    return [r[0] for r in rows]


def series_variables(
    cur, series: str, *, run_id: int | None = None, dataset_id: int | None = None
) -> pd.DataFrame:
    """``variable n_points t_start t_end`` of one series (times tz-aware UTC)."""
    clause, params = _owner_clause(run_id, dataset_id)
    frame = cur.execute(
        f"SELECT variable, n_points, t_start, t_end FROM ts_variables "
        f"WHERE {clause} AND series = ? ORDER BY var_id",
        [*params, series],
    ).df()
    for col in ("t_start", "t_end"):
        frame[col] = pd.to_datetime(frame[col]).dt.tz_localize("UTC")
    return frame


def _as_naive_utc(value) -> pd.Timestamp | None:
    if value is None:
        return None
    ts = pd.Timestamp(value)
    ts = ts.tz_localize("UTC") if ts.tz is None else ts.tz_convert("UTC")
    return ts.tz_localize(None).to_pydatetime()


def read_series(
    cur,
    series: str,
    *,
    run_id: int | None = None,
    dataset_id: int | None = None,
    variables: list[str] | None = None,
    start=None,
    end=None,
) -> pd.DataFrame:
    """Read one series back as a wide frame (UTC index, one column per variable).

    ``variables`` keeps only those columns (in that order); ``start`` (inclusive) and ``end``
    (exclusive) cut the time range (tz-aware, or naive meaning UTC). An unknown variable raises
    :class:`StoreError`.
    """
    clause, params = _owner_clause(run_id, dataset_id)
    rows = cur.execute(
        f"SELECT var_id, variable FROM ts_variables WHERE {clause} AND series = ? ORDER BY var_id",
        [*params, series],
    ).fetchall()
    found = {name: var_id for var_id, name in rows}
    if variables is None:
        names = [name for _, name in rows]
    else:
        missing = [v for v in variables if v not in found]
        if missing:
            raise StoreError(
                f"series '{series}' has no variable {', '.join(map(repr, missing))} "
                f"(it has {', '.join(found) or 'none'})"
            )
        names = list(variables)
    sql = "SELECT time, value FROM timeseries WHERE var_id = ?"
    extra: list = []
    if start is not None:
        sql += " AND time >= ?"
        extra.append(_as_naive_utc(start))
    if end is not None:
        sql += " AND time < ?"
        extra.append(_as_naive_utc(end))
    columns: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for name in names:
        got = cur.execute(sql, [found[name], *extra]).fetchnumpy()
        t = np.asarray(got["time"]).astype("datetime64[us]").view(np.int64)
        v = np.asarray(got["value"], dtype=float)
        if len(t) > 1 and not (np.diff(t) >= 0).all():
            order = np.argsort(t, kind="stable")
            t, v = t[order], v[order]
        columns[name] = (t, v)
    return _assemble(columns)


def _assemble(columns: dict[str, tuple[np.ndarray, np.ndarray]]) -> pd.DataFrame:
    def to_index(t: np.ndarray) -> pd.DatetimeIndex:
        return pd.DatetimeIndex(t.astype("datetime64[us]"), tz="UTC")

    if not columns:
        return pd.DataFrame(index=to_index(np.array([], dtype=np.int64)), dtype=float)
    first_t = next(iter(columns.values()))[0]
    if all(len(t) == len(first_t) and np.array_equal(t, first_t) for t, _ in columns.values()):
        return pd.DataFrame({name: v for name, (_, v) in columns.items()}, index=to_index(first_t))
    union = np.unique(np.concatenate([t for t, _ in columns.values()]))
    data = {}
    for name, (t, v) in columns.items():
        full = np.full(len(union), np.nan)
        full[np.searchsorted(union, t)] = v
        data[name] = full
    return pd.DataFrame(data, index=to_index(union))
