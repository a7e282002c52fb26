"""Time series to arrays: the one place where frames meet the numerics of models, OCP and loop.

Estimation, validation, the optimal control problem, the plant model and the KPIs all take
DataFrames on a tz-aware UTC index (glossary names, base units) and need numpy arrays on a time
grid of their own. The rules, the same everywhere:

- continuous signals (weather, gains) are interpolated linearly in time (:func:`interpolate`);
- held signals (controls, prices, bounds, schedules) take the last value at or before each time,
  zero-order hold (:func:`hold`, :func:`hold_columns`);
- a missing column, a frame that does not span the grid, or a NaN where a value is needed is a
  :class:`core.errors.DataError` naming the column and the time; nothing is filled silently.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata._time import utc_timestamp

__all__ = ["utc_timestamp"]  # re-exported: models, OCP and loop import it from here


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


def require_columns(frame: pd.DataFrame, names, what: str) -> None:
    """Raise :class:`DataError` naming the first of ``names`` that ``frame`` lacks."""
    missing = [n for n in names if n not in frame.columns]
    if missing:
        raise DataError(
            f"{what} lack a column the model needs",
            column=missing[0],
            expected=f"columns {list(names)}",
            found=f"columns {list(frame.columns)}",
        )


def finite_values(frame: pd.DataFrame | None, names, what: str) -> np.ndarray:
    """Columns ``names`` of ``frame`` as a float array (rows, len(names)), all finite.

    Raises :class:`DataError` for a missing frame or column, or a NaN/inf (naming its time).
    """
    names = list(names)
    if not names:
        return np.zeros((0 if frame is None else len(frame), 0))
    if frame is None:
        raise DataError(f"no {what} given", expected=f"columns {names}", found="None")
    require_columns(frame, names, what)
    values = frame.loc[:, names].to_numpy(dtype=float)
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise DataError(
            f"{what} have a missing or non-finite value at {frame.index[row]}",
            column=names[col],
            expected="a finite number",
            found=str(values[row, col]),
        )
    return values


def _typical_step(index: pd.DatetimeIndex) -> pd.Timedelta:
    if len(index) < 2:
        return pd.Timedelta(0)
    return pd.Timedelta(np.median(np.diff(index.as_unit("ns").asi8)), "ns")


def _check_cover(index: pd.DatetimeIndex, times, what: str, late, span: str) -> None:
    """``index`` must start at or before ``times[0]`` and end no more than ``late`` before
    ``times[-1]`` (``late=None``: the end is open, the last value holds on)."""
    if len(index) == 0:
        raise DataError(f"{what} is empty", expected=f"values over the {span}", found="no rows")
    if len(times) == 0:
        return
    if times[0] < index[0] or (late is not None and times[-1] > index[-1] + late):
        raise DataError(
            f"{what} does not cover the {span}",
            expected=f"values from {times[0]} to {times[-1]}",
            found=f"values from {index[0]} to {index[-1]}",
        )


def interpolate(
    frame: pd.DataFrame, times: pd.DatetimeIndex, columns, what: str, span: str = "horizon"
) -> np.ndarray:
    """Columns of ``frame`` linearly interpolated in time at ``times``: array (len(times), m).

    For weather and other continuous signals. Raises :class:`DataError` if a column is missing,
    a value is not finite, or the frame does not span ``times`` (the message calls that grid
    the ``span``: "horizon", "period").
    """
    columns = list(columns)
    if not columns:
        return np.zeros((len(times), 0))
    if frame.index.equals(times):  # already on the grid
        return finite_values(frame, columns, what)
    check_index(frame, what)
    require_columns(frame, columns, what)
    _check_cover(frame.index, times, what, pd.Timedelta(0), span)
    i0 = max(int(frame.index.searchsorted(times[0], side="right")) - 1, 0)
    i1 = int(frame.index.searchsorted(times[-1], side="left")) + 1
    sub = frame.iloc[i0:i1]  # only the rows around the grid
    values = finite_values(sub, columns, what)
    src = sub.index.as_unit("ns").asi8.astype(float)
    dst = times.as_unit("ns").asi8.astype(float)
    return np.column_stack([np.interp(dst, src, values[:, j]) for j in range(len(columns))])


def _held(index, values: np.ndarray, times, what: str, names, late, span: str, just_before: bool):
    """Rows of ``values`` (on ``index``) held at ``times``; see :func:`hold_columns`."""
    _check_cover(index, times, what, late, span)
    pos = np.maximum(index.searchsorted(times, side="left" if just_before else "right") - 1, 0)
    out = values[pos]
    bad = ~np.isfinite(out)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise DataError(
            f"{what} has a missing or non-finite value at {index[pos[row]]}",
            column=None if names is None else names[col],
            expected="a finite number",
            found=str(out[row, col]),
        )
    return out


def hold_columns(
    frame: pd.DataFrame,
    columns,
    times: pd.DatetimeIndex,
    what: str,
    open_end: bool = False,
    span: str = "horizon",
    just_before: bool = False,
) -> np.ndarray:
    """Columns of ``frame`` held (zero-order) at ``times``: the last row at or before each time.

    The frame must start at or before ``times[0]``. Its last row holds for one typical step
    beyond its last time stamp, or for ever with ``open_end`` (controls hold until replaced).
    just_before: the left limit instead, the last row strictly before each time (the value held
    over the interval that ends there; the first row where none is before).
    Raises :class:`DataError` for a missing column, a short frame or a NaN where it is read.
    """
    columns = list(columns)
    if not columns:
        return np.zeros((len(times), 0))
    check_index(frame, what)
    require_columns(frame, columns, what)
    late = None if open_end else _typical_step(frame.index)
    values = frame.loc[:, columns].to_numpy(dtype=float)
    return _held(frame.index, values, times, what, columns, late, span, just_before)


def hold(values, times: pd.DatetimeIndex, what: str, just_before: bool = False) -> np.ndarray:
    """A number or a Series held (zero-order) at ``times``: the last value at or before each time.

    For prices, bounds and schedules. A Series must start at or before ``times[0]``; its last
    value holds for one typical step beyond its last time stamp. just_before: the left limit
    (see :func:`hold_columns`).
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
    late = _typical_step(values.index)
    array = values.to_numpy(dtype=float)[:, None]
    return _held(values.index, array, times, what, None, late, "horizon", just_before)[:, 0]
