"""Min-max decimation for figures: the envelope of every bucket is kept exactly.

Independent answer: a plain loop over the same equal-count buckets.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.display import downsample, minmax_positions
from core.errors import DataError


def _loop_extremes(values: np.ndarray, buckets: int) -> list[tuple[float, float]]:
    size = -(-len(values) // buckets)
    out = []
    for start in range(0, len(values), size):
        chunk = values[start : start + size]
        chunk = chunk[~np.isnan(chunk)]
        if chunk.size:
            out.append((float(chunk.min()), float(chunk.max())))
    return out


@pytest.mark.parametrize("n", [10_001, 525_600])
def test_every_bucket_keeps_its_minimum_and_maximum(n):
    rng = np.random.default_rng(n)
    values = np.cumsum(rng.normal(size=n))
    values[rng.integers(0, n, 50)] = np.nan
    buckets = 999
    kept = minmax_positions(values, buckets)
    assert kept[0] == 0 and kept[-1] == n - 1 and (np.diff(kept) > 0).all()
    assert len(kept) <= 3 * buckets + 2
    size = -(-n // buckets)
    got = []
    for start in range(0, n, size):
        sel = kept[(kept >= start) & (kept < start + size)]
        v = values[sel]
        v = v[~np.isnan(v)]
        if v.size:
            got.append((float(v.min()), float(v.max())))
    assert got == _loop_extremes(values, buckets)
    # a bucket with a gap keeps a NaN so the drawn line breaks there
    gaps = {p // size for p in np.flatnonzero(np.isnan(values))}
    assert gaps == {p // size for p in kept[np.isnan(values[kept])]}


def test_frame_keeps_aligned_rows_and_small_data_unchanged():
    idx = pd.date_range("2023-01-01", periods=525_600, freq="1min", tz="UTC")
    frame = pd.DataFrame(
        {"a": np.sin(np.arange(len(idx)) / 500.0), "b": np.arange(len(idx), dtype=float)},
        index=idx,
    )
    frame.iloc[1234, 0] = 5.0  # a one-minute spike must survive
    shown = downsample(frame, 2000)
    assert len(shown) <= 2 * 2000 and shown.index.is_monotonic_increasing
    assert shown["a"].max() == 5.0 and shown.index[0] == idx[0] and shown.index[-1] == idx[-1]
    pd.testing.assert_frame_equal(shown, frame.loc[shown.index])
    small = frame.iloc[:100]
    assert downsample(small, 2000) is small
    with pytest.raises(DataError):
        downsample(frame, 2)
