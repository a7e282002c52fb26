"""The thermostat's per-step set point reads its comfort band once per run: the same values and
errors as ``hold`` on the band column at each step (bit for bit), and a new run (``reset``) or a
new band object reads the band again."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control import Thermostat, baselines
from core.errors import DataError
from core.exodata import comfort_band
from core.models.series import hold

START = pd.Timestamp("2017-01-09 06:00", tz="UTC")


def _band() -> pd.DataFrame:
    idx = pd.date_range(START, START + pd.Timedelta(days=2), freq="15min")
    return comfort_band(idx, ["a", "b"], (295.15, 298.15), (289.15, 303.15), (8.0, 18.0),
                        "America/Chicago")  # fmt: skip


def _decisions(therm: Thermostat, times, rng) -> list:
    therm.reset()
    out = []
    for t in times:
        meas = pd.Series({"TZon_a": rng.normal(294, 2), "TZon_b": rng.normal(297, 2)})
        out.append(therm.decide(t, meas, 300.0))
    return out


def test_set_points_and_decisions_equal_the_hold_path(monkeypatch):
    band = _band()
    times = START + pd.to_timedelta(np.arange(0, 86400 + 3600, 677.0), unit="s")
    therm = Thermostat(band, offset=0.5, cooling_zones=("b",), cooling_offset=0.5)
    for t in times[::7]:
        for z in ("a", "b"):
            ref = float(hold(band[f"TZonMin_{z}"], pd.DatetimeIndex([t]), "comfort band")[0])
            assert therm.setpoint(t, z) == ref + 0.5
    fast = _decisions(therm, times, np.random.default_rng(0))
    # the same thermostat with the band read by hold at every step (the code before)
    monkeypatch.setattr(baselines, "_held_reader", lambda band, column: (None, 0, None))
    slow = _decisions(Thermostat(band, offset=0.5, cooling_zones=("b",), cooling_offset=0.5),
                      times, np.random.default_rng(0))  # fmt: skip
    assert len(fast) == len(slow)
    for f, s in zip(fast, slow, strict=True):
        assert f.keys() == s.keys()
        assert all(np.float64(f[k]).tobytes() == np.float64(s[k]).tobytes() for k in f)


def test_errors_are_holds_and_a_new_run_reads_the_band_again():
    band = _band()
    therm = Thermostat(band, offset=0.0)
    early = START - pd.Timedelta(hours=1)
    with pytest.raises(DataError) as fast:
        therm.setpoint(early, "a")
    with pytest.raises(DataError) as slow:
        hold(band["TZonMin_a"], pd.DatetimeIndex([early]), "comfort band")
    assert str(fast.value) == str(slow.value)
    late = band.index[-1] + pd.Timedelta(hours=1)
    with pytest.raises(DataError, match="does not cover"):
        therm.setpoint(late, "a")
    naive = START.tz_localize(None)
    with pytest.raises(TypeError) as fast:  # what hold raises for a naive time
        therm.setpoint(naive, "a")
    with pytest.raises(TypeError) as slow:
        hold(band["TZonMin_a"], pd.DatetimeIndex([naive]), "comfort band")
    assert str(fast.value) == str(slow.value)
    t = START + pd.Timedelta(hours=3)
    before = therm.setpoint(t, "a")
    band.loc[:, "TZonMin_a"] = band["TZonMin_a"] + 1.0  # changed in place during the run
    assert therm.setpoint(t, "a") == before  # read once per run ...
    therm.reset()
    assert therm.setpoint(t, "a") == before + 1.0  # ... and again at the next run
    therm.comfort_band = band.assign(TZonMin_a=280.0)  # a new band object
    assert therm.setpoint(t, "a") == 280.0
    band.loc[band.index[12], "TZonMin_b"] = np.nan  # a hole where it is read: hold's error
    therm = Thermostat(band, offset=0.0)
    with pytest.raises(DataError, match="missing or non-finite"):
        therm.setpoint(band.index[12] + pd.Timedelta(minutes=5), "b")
