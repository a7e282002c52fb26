"""Fixtures of the optimisation tests: MPCPy's SimpleRC case (1R1C, sinusoidal ambient), and
the benchmark's synthetic January (``bench/bench_mpc.py``) for any model."""

from __future__ import annotations

import functools
import importlib.util
from pathlib import Path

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


def january(model, start: pd.Timestamp, days: float) -> pd.DataFrame:
    """The benchmark's synthetic January (``exogenous`` of ``bench/bench_mpc.py``, read from
    there so that the tests guard the data the bench times) from ``start``."""
    return _bench_mpc().exogenous(model, days, start)


@functools.cache
def _bench_mpc():
    path = Path(__file__).resolve().parents[2] / "bench" / "bench_mpc.py"
    spec = importlib.util.spec_from_file_location("bench_mpc", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def january_exogenous():
    """The function :func:`january` (the benchmark's synthetic weather, gains and price)."""
    return january
