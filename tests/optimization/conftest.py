"""Fixtures of the optimisation tests: MPCPy's SimpleRC case (1R1C, sinusoidal ambient)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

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
