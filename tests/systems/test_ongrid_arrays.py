"""A frame read once for a run (``FrameArrays``) samples as the frame, and its windows, do.

The closed loop hands the FMU its whole exogenous frame read once, instead of a window of it
each step; the FMU inputs must be the same floats (bit for bit), and bad data must raise the
same error naming the same column.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control.loop import window
from core.errors import DataError
from core.systems import FMUSystem
from core.systems.ongrid import FrameArrays, Sampler

HEATERS = ("conHea_wes", "conHea_hal", "conHea_eas")


def _sampler(frame: pd.DataFrame, columns, hold) -> Sampler:
    s = Sampler(list(columns), np.array(hold, dtype=bool), "exogenous data")
    s.positions = np.array([frame.columns.get_loc(c) for c in columns], dtype=int)
    return s


def _mixed(seed: int = 0) -> pd.DataFrame:
    """Hourly weather joined to 10-minute loads (NaN rows in the weather), a held column."""
    rng = np.random.default_rng(seed)
    start = pd.Timestamp("2017-01-09 06:00", tz="UTC")
    fine = pd.date_range(start, periods=6 * 48, freq="10min")
    hourly = pd.date_range(start, periods=48, freq="1h")
    weather = pd.DataFrame({"weaTDryBul": 270 + rng.random(48), "weaHGloHor": rng.random(48)},
                           index=hourly)  # fmt: skip
    loads = pd.DataFrame({"QInt": rng.random(fine.size), "occ": rng.integers(0, 2, fine.size)},
                         index=fine)  # fmt: skip
    return pd.concat([weather, loads], axis=1, sort=True)


@pytest.mark.parametrize("nan_rows", [True, False])
def test_frame_arrays_sample_as_the_windows_do(nan_rows):
    ex = _mixed()
    if not nan_rows:
        ex = ex.interpolate(method="time").dropna()
    columns, hold = ["weaTDryBul", "QInt", "occ", "weaHGloHor"], [False, False, True, False]
    s = _sampler(ex, columns, hold)
    arrays = FrameArrays(ex)
    t = pd.Timestamp("2017-01-09 08:00", tz="UTC")
    for _ in range(20):
        end = t + pd.Timedelta("15min")
        tg = t.value + np.arange(15, dtype=np.int64) * 60 * 10**9
        np.testing.assert_array_equal(s(arrays, tg), s(window(ex, t, end), tg))
        np.testing.assert_array_equal(s(arrays, tg), s(ex, tg))
        t = end


def test_frame_arrays_raise_what_the_frame_raises():
    ex = _mixed()
    ex.loc["2017-01-09 10:00":"2017-01-09 14:00", "QInt"] = np.nan  # a 4-hour hole
    s = _sampler(ex, ["weaTDryBul", "QInt"], [False, False])
    tg = pd.Timestamp("2017-01-09 11:00", tz="UTC").value + np.arange(15) * 60 * 10**9
    errors = []
    for source in (ex, FrameArrays(ex)):
        with pytest.raises(DataError) as err:
            s(source, tg)
        errors.append(str(err.value))
    assert errors[0] == errors[1] and "QInt" in errors[0] and "gap" in errors[0]


def test_fmu_advance_from_frame_arrays_equals_advance_from_windows(emulator_fmu, january):
    ex, START, _, _ = january
    arrays = FrameArrays(ex)
    with FMUSystem(emulator_fmu, step=60.0) as a, FMUSystem(emulator_fmu, step=60.0) as b:
        a.reset(START)
        b.reset(START)
        t = START
        for v in (0.2, 0.7, 0.0):
            end = t + pd.Timedelta("15min")
            held = dict.fromkeys(HEATERS, v)
            ns_a, values_a, _ = a.advance_values(end, window(ex, t, end), held)
            ns_b, values_b, _ = b.advance_values(end, arrays, held)
            np.testing.assert_array_equal(ns_a, ns_b)
            np.testing.assert_array_equal(values_a, values_b)
            t = end
