"""The closed loop's fast path through the emulator: ``advance_values`` and held controls as a
mapping give what ``advance`` with a one-row control frame gives, and a closed loop over the
fast path records what it records over the frame path (bit for bit)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.control import run_closed_loop
from core.control.loop import window
from core.exodata import comfort_band, comfort_constraints, time_of_use
from core.models import KalmanFilter, lbnl71t
from core.optimization import Problem
from core.systems import FMUSystem

HEATERS = ("conHea_wes", "conHea_hal", "conHea_eas")


def test_advance_values_equals_advance(emulator_fmu, january):
    ex, START, _, _ = january
    ends = [START + pd.Timedelta(minutes=15 * (k + 1)) for k in range(3)]
    u = [0.2, 0.7, 0.0]
    with FMUSystem(emulator_fmu, step=60.0) as a, FMUSystem(emulator_fmu, step=60.0) as b:
        a.reset(START)
        b.reset(START)
        t = START
        for end, v in zip(ends, u, strict=True):
            held = dict.fromkeys(HEATERS, v)
            frame = a.advance(end, window(ex, t, end), pd.DataFrame([held], index=[t]))
            ns, values, columns = b.advance_values(end, window(ex, t, end), held)
            assert ns.dtype == np.int64 and columns.equals(frame.columns)
            np.testing.assert_array_equal(ns, frame.index.asi8)
            np.testing.assert_array_equal(values, frame.to_numpy())
            t = end


class _FramesOnly:
    """The emulator behind the plain stepping interface (no ``advance_values``)."""

    def __init__(self, system) -> None:
        self.system = system

    def reset(self, start, x_init=None):
        return self.system.reset(start, x_init=x_init)

    def advance(self, until, exogenous, controls):
        return self.system.advance(until, exogenous, controls)


def test_closed_loop_fast_path_records_what_the_frame_path_records(emulator_fmu, january):
    ex, START, _, meta = january
    tz = meta["tz"] or "Etc/GMT+6"
    ex = ex.dropna(axis=1, how="all").interpolate(method="time").dropna()  # weather between hours
    ex = ex.join(time_of_use(ex.index, 0.12 / 3.6e6, [(18.0, 21.0, 5.0)], tz))
    model = lbnl71t(q_max={"wes": 1850.0, "hal": 1070.0, "eas": 1850.0})
    end = START + pd.Timedelta("2h")
    idx = pd.date_range(START - pd.Timedelta("1D"), end + pd.Timedelta("2D"), freq="15min")
    band = comfort_band(idx, ["wes", "hal", "eas"], (295.15, 298.15), (289.15, 303.15),
                        (8.0, 18.0), tz)  # fmt: skip
    x_init = {f"TZon_{z}": 294.15 for z in ("wes", "hal", "eas")}
    runs = []
    for wrap in (lambda s: s, _FramesOnly):
        problem = Problem(model, "cost", 16, 900.0, comfort_constraints(band, soft_weight=2e-4))
        with FMUSystem(emulator_fmu, step=60.0) as system:
            kf = KalmanFilter(model, 900.0, q=1e-2)
            run = run_closed_loop(
                wrap(system), model, problem, ex, START, end, estimator=kf, x_init=x_init,
                forecast_noise=0.5, seed=3, record_step=300.0,
            )  # fmt: skip
            runs.append(run)
    fast, frames = runs
    for name in ("measurements", "controls", "predictions", "estimates"):
        pd.testing.assert_frame_equal(getattr(fast, name), getattr(frames, name))
    timing = ["t_solver", "t_wall", "timCon"]
    pd.testing.assert_frame_equal(fast.steps.drop(columns=timing),
                                  frames.steps.drop(columns=timing))  # fmt: skip
    assert len(fast.steps) == 8 and fast.record_step == 60.0  # the emulator samples every 60 s
    assert (fast.measurements.index.to_series().diff().dropna() == pd.Timedelta("60s")).all()


def test_sampler_on_holed_frames_matches_column_by_column_interpolation():
    """Columns on different grids (hourly weather joined to 10-min loads): sampled in groups of
    the same missing rows, each equal to np.interp on its own samples (held ones: the last
    sample at or before), and a short column is named."""
    import pytest

    from core.errors import DataError
    from core.systems.ongrid import Sampler

    t0 = pd.Timestamp("2017-01-09", tz="UTC")
    fine = pd.date_range(t0, periods=13, freq="10min")
    hourly = pd.Series([270.0, 272.0, 271.0], index=fine[::6])
    rng = np.random.default_rng(0)
    frame = pd.DataFrame(
        {"a": hourly, "b": rng.random(13), "c": hourly * 2, "d": rng.random(13)}, index=fine
    )
    frame.loc[fine[::6], "a"] = hourly.to_numpy()  # a and c share the hourly rows
    cols = ["a", "b", "c", "d"]
    hold = np.array([False, False, False, True])
    sampler = Sampler(cols, hold, "exogenous data")
    sampler.positions = np.arange(4)
    tg = t0.value + np.arange(0, 7200, 60, dtype=np.int64) * 10**9
    got = sampler(frame, tg)
    for j, c in enumerate(cols):
        s = frame[c].dropna()
        ts = s.index.as_unit("ns").asi8
        if hold[j]:
            want = s.to_numpy()[np.searchsorted(ts, tg, side="right") - 1]
        else:
            want = np.interp(tg, ts, s.to_numpy())
        np.testing.assert_array_equal(got[:, j], want)
    short = frame.copy()
    short.loc[fine[-1], "c"] = np.nan  # c no longer reaches the end; a still does
    short.loc[fine[-1], "a"] = 272.0
    with pytest.raises(DataError, match="'c'"):
        sampler(short, tg)
