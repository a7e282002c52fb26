"""Time grids of the optimiser: horizon nodes and control steps.

A horizon of ``N`` steps of ``dt`` [s] from ``start`` has ``N + 1`` nodes ``start + k dt``;
interval ``k`` is ``[t_k, t_k+1)``. Controls, prices and disturbances are held over an interval
(zero-order hold, the convention of :mod:`core.models.rcmodel`); states live on the nodes.
Sampling frames onto a grid (:func:`interpolate`, :func:`hold`, ...) lives in
:mod:`core.models.series`, re-exported here.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
import pandas as pd

from core.errors import OptimizationError
from core.models.series import (
    check_index,
    finite_values,
    hold,
    hold_columns,
    interpolate,
    require_columns,
    utc_timestamp,
)

__all__ = [
    "check_index",
    "finite_values",
    "hold",
    "hold_columns",
    "hold_fast",
    "horizon_nodes",
    "interpolate",
    "require_columns",
    "stamps",
    "step_times",
    "utc_timestamp",
]


def horizon_nodes(start, dt: float, n_steps: int) -> pd.DatetimeIndex:
    """The ``n_steps + 1`` node times of a horizon [UTC]."""
    t0 = utc_timestamp(start, "start")
    nodes = pd.date_range(t0, periods=n_steps + 1, freq=pd.Timedelta(seconds=float(dt)))
    return nodes.as_unit("ns")


def step_times(start, end, step: float) -> pd.DatetimeIndex:
    """Start times of the whole ``step`` [s] intervals from ``start`` to ``end`` [UTC].

    Raises :class:`OptimizationError` unless ``end - start`` is a whole number (>= 1) of steps.
    """
    t0, t1 = utc_timestamp(start, "start"), utc_timestamp(end, "end")
    n = (t1 - t0).total_seconds() / float(step)
    if n < 1 or abs(n - round(n)) > 1e-9:
        raise OptimizationError(
            f"the period {t0} to {t1} is not a whole number (>= 1) of {float(step):g} s steps"
        )
    return pd.date_range(t0, periods=round(n), freq=pd.Timedelta(seconds=float(step)))


_INDEX_CACHE: OrderedDict = OrderedDict()  # id -> (datetime array, ns stamps, typical step [ns])


def stamps(index: pd.DatetimeIndex):
    """``(ns stamps, typical step [ns])`` of an index, cached per datetime array (immutable).

    The key is the index's backing array (``Index.array``), not the Index object: a column
    taken from a frame (``frame["price"]``) gets a new Index object on the same array.
    """
    data = index.array
    key = id(data)
    hit = _INDEX_CACHE.get(key)
    if hit is not None and hit[0] is data:
        _INDEX_CACHE.move_to_end(key)
        return hit[1], hit[2]
    src = index.as_unit("ns").asi8
    late = int(np.median(np.diff(src))) if src.size > 1 else 0
    _INDEX_CACHE[key] = (data, src, late)
    if len(_INDEX_CACHE) > 32:
        _INDEX_CACHE.popitem(last=False)
    return src, late


def _times_index(times) -> pd.DatetimeIndex:
    """``times`` as a DatetimeIndex [UTC] (int64 ns since the epoch are converted)."""
    if isinstance(times, np.ndarray):
        return pd.DatetimeIndex(times, tz="UTC")
    return times


def hold_fast(values, times, what: str, just_before: bool = False):
    """:func:`hold` for the hot path of a re-solve: the same values and the same errors.

    times: a DatetimeIndex, or the same times as int64 ns since the epoch [UTC] (no pandas on
    the hot path). A Series index's stamps and typical step are computed once per index object
    (an Index is immutable) and the lookup is one ``np.searchsorted``; anything unusual (a
    DataFrame, an index that is not UTC-aware or sorted, a short series, a NaN) goes to
    :func:`hold`, which raises the precise error.
    """
    if not isinstance(values, pd.Series):
        if isinstance(values, pd.DataFrame):
            return hold(values, _times_index(times), what, just_before)
        try:
            return np.full(len(times), float(values))
        except (TypeError, ValueError):
            return hold(values, _times_index(times), what, just_before)
    index = values.index
    if not isinstance(index, pd.DatetimeIndex) or index.tz is None or len(index) == 0:
        return hold(values, _times_index(times), what, just_before)
    if not (index.is_monotonic_increasing and index.is_unique):
        return hold(values, _times_index(times), what, just_before)
    src, late = stamps(index)
    if isinstance(times, np.ndarray):
        t = times
    else:
        t = times.asi8 if times.unit == "ns" else times.as_unit("ns").asi8
    if t.size and (t[0] < src[0] or t[-1] > src[-1] + late):
        return hold(values, _times_index(times), what, just_before)
    pos = np.maximum(np.searchsorted(src, t, side="left" if just_before else "right") - 1, 0)
    out = values.to_numpy(dtype=float)[pos]
    if not np.isfinite(out).all():
        return hold(values, _times_index(times), what, just_before)
    return out
