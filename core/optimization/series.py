"""Time-series helpers of the optimiser: horizon grids, sampling onto them, checks.

A horizon of ``N`` steps of ``dt`` [s] from ``start`` has ``N + 1`` nodes ``start + k dt``;
interval ``k`` is ``[t_k, t_k+1)``. Controls, prices and disturbances are held over an interval
(zero-order hold, the convention of :mod:`core.models.rcmodel`); states live on the nodes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.errors import DataError


def utc_timestamp(value, what: str = "time") -> pd.Timestamp:
    """A UTC timestamp from a Timestamp/str/datetime; a naive value is an error (no guessing)."""
    ts = pd.Timestamp(value)
    if ts.tzinfo is None:
        raise DataError(
            f"{what} has no time zone",
            expected="a tz-aware time (e.g. '2017-01-02 00:00+00:00')",
            found=str(value),
        )
    return ts.tz_convert("UTC")


def horizon_nodes(start, dt: float, n_steps: int) -> pd.DatetimeIndex:
    """The ``n_steps + 1`` node times of a horizon [UTC]."""
    t0 = utc_timestamp(start, "start")
    nodes = pd.date_range(t0, periods=n_steps + 1, freq=pd.Timedelta(seconds=float(dt)))
    return nodes.as_unit("ns")


def check_index(frame: pd.DataFrame | pd.Series, what: str) -> None:
    """Raise :class:`DataError` unless ``frame`` has a sorted, unique, tz-aware DatetimeIndex."""
    index = frame.index
    if not isinstance(index, pd.DatetimeIndex) or index.tz is None:
        raise DataError(
            f"{what} must be indexed by time",
            expected="a tz-aware UTC DatetimeIndex",
            found=type(index).__name__
            if not isinstance(index, pd.DatetimeIndex)
            else "naive times",
        )
    if not index.is_monotonic_increasing or index.has_duplicates:
        raise DataError(
            f"{what} must have increasing, unique time stamps",
            expected="a strictly increasing index",
            found="unsorted or repeated time stamps",
        )


def _typical_step(index: pd.DatetimeIndex) -> pd.Timedelta:
    if len(index) < 2:
        return pd.Timedelta(0)
    return pd.Timedelta(np.median(np.diff(index.as_unit("ns").asi8)), "ns")


def _check_cover(index: pd.DatetimeIndex, times: pd.DatetimeIndex, what: str, hold: bool) -> None:
    if len(index) == 0:
        raise DataError(f"{what} is empty", expected="values over the horizon", found="no rows")
    late = _typical_step(index) if hold else pd.Timedelta(0)
    if times[0] < index[0] or times[-1] > index[-1] + late:
        raise DataError(
            f"{what} does not cover the horizon",
            expected=f"values from {times[0]} to {times[-1]}",
            found=f"values from {index[0]} to {index[-1]}",
        )


def interpolate(frame: pd.DataFrame, times: pd.DatetimeIndex, columns, what: str) -> np.ndarray:
    """Columns of ``frame`` linearly interpolated in time at ``times``: array (len(times), m).

    For weather and other continuous signals. Raises :class:`DataError` if a column is missing,
    a value is not finite, or the frame does not span ``times``.
    """
    columns = list(columns)
    if not columns:
        return np.zeros((len(times), 0))
    if frame.index.equals(times) and all(c in frame.columns for c in columns):
        values = frame.loc[:, columns].to_numpy(dtype=float)  # already on the nodes
        if np.isfinite(values).all():
            return values
    check_index(frame, what)
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise DataError(
            f"{what} lacks a column the model needs",
            column=missing[0],
            expected=f"columns {columns}",
            found=f"columns {list(frame.columns)}",
        )
    _check_cover(frame.index, times, what, hold=False)
    i0 = max(int(frame.index.searchsorted(times[0], side="right")) - 1, 0)
    i1 = int(frame.index.searchsorted(times[-1], side="left")) + 1
    sub = frame.iloc[i0:i1].loc[:, columns].astype(float)  # only the rows around the horizon
    values = sub.to_numpy()
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise DataError(
            f"{what} has a missing value at {sub.index[row]}",
            column=columns[col],
            expected="a finite number",
            found=str(values[row, col]),
        )
    src = sub.index.as_unit("ns").asi8.astype(float)
    dst = times.as_unit("ns").asi8.astype(float)
    return np.column_stack([np.interp(dst, src, values[:, j]) for j in range(len(columns))])


def hold(values, times: pd.DatetimeIndex, what: str) -> np.ndarray:
    """A number or a Series held (zero-order) at ``times``: the last value at or before each time.

    For prices, bounds and schedules. A Series must start at or before ``times[0]``; its last
    value holds for one typical step beyond its last time stamp.
    """
    if isinstance(values, pd.DataFrame):
        if values.shape[1] != 1:
            raise DataError(
                f"{what} must be one series",
                expected="a Series or a one-column DataFrame",
                found=f"columns {list(values.columns)}",
            )
        values = values.iloc[:, 0]
    if not isinstance(values, pd.Series):
        try:
            return np.full(len(times), float(values))
        except (TypeError, ValueError):
            raise DataError(
                f"{what} must be a number or a time series",
                expected="float or Series",
                found=type(values).__name__,
            ) from None
    check_index(values, what)
    _check_cover(values.index, times, what, hold=True)
    pos = values.index.searchsorted(times, side="right") - 1
    out = values.to_numpy(dtype=float)[pos]
    if np.isnan(out).any():
        k = int(np.argwhere(np.isnan(out))[0][0])
        raise DataError(
            f"{what} has no value at {times[k]}", expected="a number", found="NaN (missing)"
        )
    return out
