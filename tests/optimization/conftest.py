"""Fixtures of the optimisation tests: MPCPy's SimpleRC case (1R1C, sinusoidal ambient), and
the benchmark's synthetic January (``bench/bench_mpc.py``) for any model."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.exodata import time_of_use
from core.models import one_r_one_c

C_SIMPLE = 1e5  # [J/K]
R_SIMPLE = 0.01  # [K/W]


def simple_rc():
    """MPCPy's SimpleRC zone: C = 1e5 J/K, R = 0.01 K/W, heat input QHea_zon >= 0 [W]."""
    base = one_r_one_c(zone="zon", heater="heat")
    table = base.parameters.copy()
    table.loc["C_zon", ["Value", "Minimum", "Maximum"]] = [C_SIMPLE, 1e4, 1e6]
    table.loc["R_zon", ["Value", "Minimum", "Maximum"]] = [R_SIMPLE, 1e-3, 0.1]
    return base.with_table(table)


def ambient(step: float, days: float = 1.0, start="2017-01-01") -> pd.DataFrame:
    """278.15 + 10 sin(2 pi t / 86400) [K] on a grid of ``step`` [s] (UTC)."""
    n = round(days * 86400 / step)
    idx = pd.date_range(start, periods=n + 1, freq=pd.Timedelta(seconds=step), tz="UTC")
    t = (idx - idx[0]).total_seconds().to_numpy()
    return pd.DataFrame({"weaTDryBul": 278.15 + 10.0 * np.sin(2 * np.pi * t / 86400)}, index=idx)


@pytest.fixture(scope="session")
def simple_model():
    return simple_rc()


@pytest.fixture(scope="session")
def ambient_weather():
    """The function :func:`ambient` (weather of the SimpleRC case on a chosen grid)."""
    return ambient


def january(model, start: pd.Timestamp, days: float) -> pd.DataFrame:
    """The benchmark's synthetic January for every disturbance of ``model`` (15 min, UTC):
    outdoor air 268.15 +- 5 K, irradiance up to 400 W/m2 by day, 100 W on every other input
    from 14:00 to 23:00 UTC, and a ``price`` [$/J] of 0.12 $/kWh, five times that from 18:00
    to 21:00 Chicago time."""
    idx = pd.date_range(start, start + pd.Timedelta(days=days), freq="15min")
    t = (idx - idx[0]).total_seconds().to_numpy()
    cols = {}
    for d in model.disturbances:
        if d == "weaTDryBul":
            cols[d] = 268.15 + 5 * np.sin(2 * np.pi * (t / 86400 - 0.4))
        elif d.startswith("weaHGlo"):
            cols[d] = np.clip(400 * np.sin(2 * np.pi * (t / 86400 - 0.3)), 0, None)
        else:
            cols[d] = 100.0 * ((idx.hour >= 14) & (idx.hour < 23))
    ex = pd.DataFrame(cols, index=idx)
    return ex.join(time_of_use(idx, 0.12 / 3.6e6, [(18, 21, 5.0)], "America/Chicago"))


@pytest.fixture(scope="session")
def january_exogenous():
    """The function :func:`january` (the benchmark's synthetic weather, gains and price)."""
    return january
