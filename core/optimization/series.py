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
    "held_positions",
    "hold",
    "hold_columns",
    "hold_fast",
    "hold_tighter",
    "horizon_nodes",
    "interpolate",
    "require_columns",
    "stamp_entry",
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


_INDEX_CACHE: OrderedDict = OrderedDict()  # id -> (datetime array, stamps, step, ok to hold)
_SAME_STAMPS: OrderedDict = OrderedDict()  # (size, hash) -> stamps arrays seen with them


def stamp_entry(index: pd.DatetimeIndex) -> tuple:
    """``(datetime array, ns stamps, typical step [ns], ok)`` of an index, cached per backing
    array (``Index.array``; an Index is immutable). The key is not the Index object: a column
    taken from a frame (``frame["price"]``) gets a new Index object on the same array. ok: the
    index is UTC-aware, not empty, sorted and unique (what :func:`hold_fast` needs).

    Indexes with equal stamps (the bands of several zones, made one by one) share one stamps
    array, so the positions of a solve's times are looked up once for all of them.
    """
    data = index.array
    key = id(data)
    hit = _INDEX_CACHE.get(key)
    if hit is not None and hit[0] is data:
        _INDEX_CACHE.move_to_end(key)
        return hit
    src = index.as_unit("ns").asi8
    late = int(np.median(np.diff(src))) if src.size > 1 else 0
    ok = (
        index.tz is not None
        and len(index) > 0
        and bool(index.is_monotonic_increasing)
        and bool(index.is_unique)
    )
    same = (src.size, hash(src.tobytes()))
    seen = _SAME_STAMPS.setdefault(same, [])
    src = next((other for other in seen if np.array_equal(other, src)), src)
    if not any(other is src for other in seen):
        seen.append(src)
    _SAME_STAMPS.move_to_end(same)
    if len(_SAME_STAMPS) > 32:
        _SAME_STAMPS.popitem(last=False)
    hit = _INDEX_CACHE[key] = (data, src, late, ok)
    if len(_INDEX_CACHE) > 64:
        _INDEX_CACHE.popitem(last=False)
    return hit


def stamps(index: pd.DatetimeIndex):
    """``(ns stamps, typical step [ns])`` of an index, cached per backing array."""
    hit = stamp_entry(index)
    return hit[1], hit[2]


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
    if not isinstance(index, pd.DatetimeIndex):
        return hold(values, _times_index(times), what, just_before)
    _, src, late, ok = stamp_entry(index)
    if not ok:  # naive, empty, unsorted or repeated stamps
        return hold(values, _times_index(times), what, just_before)
    if isinstance(times, np.ndarray):
        t = times
    else:
        t = times.asi8 if times.unit == "ns" else times.as_unit("ns").asi8
    if t.size and (t[0] < src[0] or t[-1] > src[-1] + late):
        return hold(values, _times_index(times), what, just_before)
    out = _floats(values)[held_positions(src, t, just_before)]
    if not np.isfinite(out).all():
        return hold(values, _times_index(times), what, just_before)
    return out


def hold_tighter(values, times: np.ndarray, tighter) -> np.ndarray | None:
    """``tighter(hold_fast(values, times), hold_fast(values, times, just_before=True))`` for a
    Series in one pass (``tighter``: ``np.maximum`` or ``np.minimum``; times [int64 ns]), or
    None wherever :func:`hold_fast` would take its slow path (then call it: it raises the
    precise error). The same values, one read of the Series."""
    if not isinstance(values, pd.Series):
        return None
    index = values.index
    if not isinstance(index, pd.DatetimeIndex):
        return None
    _, src, late, ok = stamp_entry(index)
    n = times.size
    if not ok or (n and (times[0] < src[0] or times[-1] > src[-1] + late)):
        return None
    both = _floats(values)[held_positions(src, times, None)]  # at each time, then just before
    if not np.isfinite(both).all():  # a NaN or an infinity on either side
        return None
    return tighter(both[:n], both[n:])


def _floats(values: pd.Series) -> np.ndarray:
    """``values.to_numpy(dtype=float)`` (without the conversion when already float64)."""
    v = values.to_numpy()
    return v if v.dtype == np.float64 else values.to_numpy(dtype=float)


_POS_CACHE: OrderedDict = OrderedDict()  # (id of stamps, side, times) -> (stamps, positions)


def held_positions(src: np.ndarray, t: np.ndarray, just_before: bool | None) -> np.ndarray:
    """Positions in stamps ``src`` of the values held at ``t`` [ns]: the last at or before
    each time (strictly before with ``just_before``; None: both, at then before, end to end).

    Cached per (stamps, side, times): the bounds of several zones and both sides of a band
    read the same stamps at the same node times in a solve, so one ``np.searchsorted`` serves
    them all.
    """
    key = (id(src), just_before, t.tobytes())
    hit = _POS_CACHE.get(key)
    if hit is not None and hit[0] is src:
        _POS_CACHE.move_to_end(key)
        return hit[1]
    if just_before is None:
        pos = np.concatenate([held_positions(src, t, False), held_positions(src, t, True)])
    else:
        pos = np.maximum(src.searchsorted(t, side="left" if just_before else "right") - 1, 0)
    pos.flags.writeable = False
    _POS_CACHE[key] = (src, pos)
    if len(_POS_CACHE) > 64:
        _POS_CACHE.popitem(last=False)
    return pos
