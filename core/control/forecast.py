"""Forecasts of the exogenous data for the controller: perfect, or with seeded noise.

A noisy forecast adds a random walk to chosen variables: zero at lead time 0 (the present is
measured) and with standard deviation ``std`` at a lead time of 24 h, growing like
``sqrt(lead / 24 h)``. Each control step draws a new walk from one seeded generator, so a run is
reproducible.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from core.errors import DataError
from core.optimization.series import horizon_nodes, interpolate

DAY = 86400.0


def noise_spec(forecast_noise) -> dict[str, float]:
    """``{variable: std at 24 h}`` from a number (outdoor temperature [K]) or a mapping."""
    if forecast_noise is None:
        return {}
    if isinstance(forecast_noise, Mapping):
        spec = {str(k): float(v) for k, v in forecast_noise.items()}
    else:
        spec = {"weaTDryBul": float(forecast_noise)}
    bad = {k: v for k, v in spec.items() if not (np.isfinite(v) and v >= 0)}
    if bad:
        raise DataError(
            "forecast noise must be >= 0", expected="std >= 0 [base units]", found=str(bad)
        )
    return {k: v for k, v in spec.items() if v > 0}


def forecast(
    exogenous: pd.DataFrame,
    start,
    dt: float,
    n_steps: int,
    columns,
    noise: Mapping[str, float] | None = None,
    rng: np.random.Generator | None = None,
) -> pd.DataFrame:
    """The exogenous ``columns`` on the horizon nodes from ``start``, with optional noise.

    noise: ``{variable: std at 24 h lead}`` [base units]; rng: the generator (needed if noise).
    Irradiances and gains stay >= 0 after noise (clipped).
    """
    nodes = horizon_nodes(start, dt, n_steps)
    columns = list(dict.fromkeys(columns))
    values = interpolate(exogenous, nodes, columns, "exogenous data")
    frame = pd.DataFrame(values, index=nodes, columns=columns)
    for name, std in (noise or {}).items():
        if name not in frame.columns:
            continue
        if rng is None:
            raise DataError("a noisy forecast needs a random generator", expected="rng")
        steps = rng.standard_normal(n_steps) * std * np.sqrt(dt / DAY)
        walk = np.concatenate([[0.0], np.cumsum(steps)])
        frame[name] = frame[name] + walk
        if not name.startswith("weaT"):
            frame[name] = frame[name].clip(lower=0.0)
    return frame
