"""Synthetic data for the models tests: inputs on a 10-minute grid and a PRBS heater signal."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.models import RCModel


def synthetic_inputs(model: RCModel, days: int = 3, seed: int = 0):
    """``(exogenous, controls)`` on a 10-minute UTC grid: a daily outdoor cycle with a random
    walk, facade irradiance bumps, office-hour gains, and a heater PRBS held 1-4 h."""
    n = days * 144 + 1
    idx = pd.date_range("2026-01-01", periods=n, freq="600s", tz="UTC")
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 600.0
    hours = (t % 86400) / 3600
    office = ((hours > 8) & (hours < 18)).astype(float)
    ex = pd.DataFrame(index=idx)
    for d in model.disturbances:
        if d == "weaTDryBul":
            ex[d] = 270 + 6 * np.sin(2 * np.pi * t / 86400) + 0.05 * rng.normal(0, 0.3, n).cumsum()
        elif d.startswith("weaHGlo"):
            shift = 3 * 3600 if d.endswith("Wes") else -3 * 3600
            ex[d] = np.clip(500 * np.sin(2 * np.pi * (t - 21600 - shift) / 86400), 0, None)
        elif d.startswith("intCon"):
            ex[d] = 300 * office
        else:
            ex[d] = 200 * office
    u = pd.DataFrame(index=idx)
    for c in model.controls:
        v = np.zeros(n)
        k = 0
        while k < n:
            hold = int(rng.integers(6, 24))
            v[k : k + hold] = rng.choice([0.1, 0.9])
            k += hold
        u[c] = v
    return ex, u


@pytest.fixture
def synth():
    return synthetic_inputs
