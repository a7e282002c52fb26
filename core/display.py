"""Thin a long time series for display only: min-max decimation.

A browser draws a few thousand points per trace quickly and half a million slowly, if at all;
a screen shows at most a few thousand columns of pixels anyway. :func:`downsample` splits the
rows into equal-count buckets and keeps, in each, the rows holding each column's minimum and
maximum (and the first missing value, so a gap still breaks the line), plus the first and last
row. Peaks and troughs survive; the line drawn between kept points is what the full series
looks like at screen resolution. The data behind a plot (stored, exported, used by any
computation) are never thinned; only figures call this.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.errors import DataError

#: Default number of points per trace a figure receives: 1000 min-max buckets, about one per
#: pixel column of a wide chart. In headless Chromium (software rendering, 2 cores) five traces
#: of 4000 points took 4.4 s to draw, of 2000 points about 2 s (tests/browser/test_browser_big_upload.py).
MAX_POINTS = 2000


def minmax_positions(values: np.ndarray, buckets: int) -> np.ndarray:
    """Positions of the minimum, the maximum and the first NaN of each of ``buckets``
    equal-count buckets of ``values`` (1-D), with the first and last position; sorted."""
    n = len(values)
    if n <= 2 * buckets + 2:
        return np.arange(n)
    size = -(-n // buckets)  # ceil
    padded = np.full(buckets * size, np.nan)
    padded[:n] = values
    block = padded.reshape(buckets, size)
    nan = np.isnan(block)
    nan[-1, n - (buckets - 1) * size :] = False  # the padding is not a gap
    starts = np.arange(buckets) * size
    lo = np.argmin(np.where(nan, np.inf, block), axis=1)
    hi = np.argmax(np.where(nan, -np.inf, block), axis=1)
    keep = [starts + lo, starts + hi, [0, n - 1]]
    has_gap = nan.any(axis=1)
    keep.append(starts[has_gap] + np.argmax(nan[has_gap], axis=1))
    out = np.unique(np.concatenate(keep))
    return out[out < n]


def downsample(data: pd.DataFrame | pd.Series, max_points: int = MAX_POINTS):
    """``data`` with at most about ``max_points`` rows per column kept (min-max per bucket).

    A frame keeps the union of its columns' rows, so the traces stay aligned on one x axis;
    data with fewer rows than ``max_points`` come back unchanged (the same object).
    """
    if max_points < 4:
        raise DataError(
            "too few points for a figure", expected="max_points >= 4", found=str(max_points)
        )
    if len(data) <= max_points:
        return data
    buckets = max_points // 2 - 1
    frame = data.to_frame() if isinstance(data, pd.Series) else data
    keep = [
        minmax_positions(pd.to_numeric(frame[c], errors="coerce").to_numpy(dtype=float), buckets)
        for c in frame.columns
    ] or [np.array([0, len(frame) - 1])]
    rows = np.unique(np.concatenate(keep))
    return data.iloc[rows]
