"""Forecasts of the exogenous data for the controller: perfect, or with seeded errors.

A noisy forecast adds to chosen variables an AR(1) error issued afresh at each control step:
zero at lead time 0 (the present is measured), ``e_k = phi e_(k-1) + w_k`` with
``phi = exp(-dt / tau)`` at each later node, scaled so that its standard deviation at a lead of
24 h is the variable's ``std``. The standard deviation grows with lead time like
``sqrt(1 - phi^(2k))`` (:func:`error_growth`): fast over the first hours, levelling off past
``tau`` (day-ahead weather forecasts behave like that: about a third of the day-ahead error one
hour ahead for ``tau`` = 24 h). With ``tau`` = inf the error is a random walk, growing like
``sqrt(lead / 24 h)``. Each control step draws from one seeded generator, so a run is
reproducible given its seed.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Mapping

import numpy as np
import pandas as pd

from core.errors import DataError
from core.optimization.series import horizon_nodes, interpolate, utc_timestamp

DAY = 86400.0
DEFAULT_TAU = DAY
"""[s] default correlation time of the forecast errors."""


def noise_spec(forecast_noise) -> dict[str, float]:
    """``{variable or pattern: std at 24 h}`` from a number (outdoor temperature [K]) or a
    mapping; a key may be a shell pattern (``"intConGai_*"``)."""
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


def _check_tau(tau: float) -> float:
    tau = float(tau)
    if not tau > 0:
        raise DataError(
            "the forecast error's correlation time must be positive",
            expected="tau > 0 [s] (inf for a random walk)",
            found=str(tau),
        )
    return tau


def error_growth(lead, dt: float, tau: float = DEFAULT_TAU) -> np.ndarray:
    """[1] standard deviation of the AR(1) forecast error at ``lead`` [s] relative to its value
    at 24 h (0 at lead 0), for nodes every ``dt`` [s]."""
    tau = _check_tau(tau)
    k = np.asarray(lead, dtype=float) / dt
    k24 = DAY / dt
    if np.isinf(tau):
        return np.sqrt(k / k24)
    phi2 = np.exp(-2.0 * dt / tau)
    return np.sqrt((1.0 - phi2**k) / (1.0 - phi2**k24))


def ar1_error(n_steps: int, std: float, dt: float, tau: float, rng) -> np.ndarray:
    """One AR(1) error path on ``n_steps + 1`` nodes (0 at the first), std ``std`` at 24 h."""
    tau = _check_tau(tau)
    phi = np.exp(-dt / tau)  # 1 for tau = inf: a random walk
    # innovation std so that the path's std at 24 h is ``std``
    k24 = DAY / dt
    var24 = k24 if np.isinf(tau) else (1.0 - phi ** (2 * k24)) / (1.0 - phi**2)
    sigma = std / np.sqrt(var24)
    w = rng.standard_normal(n_steps) * sigma
    e = np.zeros(n_steps + 1)
    for k in range(n_steps):
        e[k + 1] = phi * e[k] + w[k]
    return e


def _matches(spec: Mapping[str, float], columns) -> dict[str, float]:
    out: dict[str, float] = {}
    for key, std in spec.items():
        for c in columns:
            if c == key or fnmatch.fnmatchcase(c, key):
                out[c] = std
    return out


def _add_noise(values: np.ndarray, columns, noise, n_steps, dt, tau, rng) -> np.ndarray:
    """``values`` (nodes x columns) with the AR(1) errors of ``noise`` added in place."""
    for name, std in _matches(noise or {}, columns).items():
        if rng is None:
            raise DataError("a noisy forecast needs a random generator", expected="rng")
        j = columns.index(name)
        values[:, j] = values[:, j] + ar1_error(n_steps, std, dt, tau, rng)
        if not name.startswith("weaT"):
            values[:, j] = np.maximum(values[:, j], 0.0)
    return values


class Forecaster:
    """:func:`forecast` for a closed loop: the exogenous frame read once, each call only numpy.

    exogenous: the frame (UTC index); columns: the variables to forecast. Calling it with
    ``(start, dt, n_steps, noise, rng, tau)`` returns the array (nodes x columns) that
    :func:`forecast` would hold, value for value (the same interpolation, the same errors
    drawn from ``rng``). Data that :func:`forecast` would refuse (a short frame, a gap, a NaN
    where it is read) go to it, so the error is the same.
    """

    def __init__(self, exogenous: pd.DataFrame, columns) -> None:
        self.exogenous = exogenous
        self.columns = list(dict.fromkeys(columns))
        self._t = self._v = None
        index = exogenous.index
        if (
            isinstance(index, pd.DatetimeIndex)
            and index.tz is not None
            and index.is_monotonic_increasing
            and all(c in exogenous.columns for c in self.columns)
        ):
            try:
                values = exogenous[self.columns].to_numpy(dtype=float)
            except (TypeError, ValueError):
                values = None
            if values is not None:
                self._t = index.as_unit("ns").asi8
                self._tf = self._t.astype(float)
                self._v = values

    def __call__(self, start, dt, n_steps, noise=None, rng=None, tau=DEFAULT_TAU) -> np.ndarray:
        values = None
        if self._v is not None and self.columns:
            if isinstance(start, pd.Timestamp) and start.tzinfo is not None:
                t0 = start.value  # [ns] UTC, whatever the zone and unit
            else:
                t0 = utc_timestamp(start, "start").as_unit("ns").value
            step = pd.Timedelta(seconds=float(dt)).value  # [ns] as horizon_nodes' grid
            dst = t0 + step * np.arange(n_steps + 1, dtype=np.int64)
            src = self._t
            if src.size and src[0] <= dst[0] and dst[-1] <= src[-1]:
                i0 = max(int(np.searchsorted(src, dst[0], side="right")) - 1, 0)
                i1 = int(np.searchsorted(src, dst[-1], side="left")) + 1
                sub = self._v[i0:i1]
                if np.isfinite(sub).all():
                    x, xp = dst.astype(float), self._tf[i0:i1]
                    values = np.empty((dst.size, len(self.columns)))
                    for j in range(len(self.columns)):
                        values[:, j] = np.interp(x, xp, sub[:, j])
        if values is None:  # the general path (or its error)
            nodes = horizon_nodes(start, dt, n_steps)
            values = interpolate(self.exogenous, nodes, self.columns, "exogenous data")
        return _add_noise(values, self.columns, noise, n_steps, dt, tau, rng)


def forecast(
    exogenous: pd.DataFrame,
    start,
    dt: float,
    n_steps: int,
    columns,
    noise: Mapping[str, float] | None = None,
    rng: np.random.Generator | None = None,
    tau: float = DEFAULT_TAU,
) -> pd.DataFrame:
    """The exogenous ``columns`` on the horizon nodes from ``start``, with optional errors.

    noise: ``{variable or pattern: std at 24 h lead}`` [base units]; rng: the generator (needed
    with noise); tau: the errors' correlation time [s]. Irradiances and gains stay >= 0 after
    noise (clipped).
    """
    nodes = horizon_nodes(start, dt, n_steps)
    columns = list(dict.fromkeys(columns))
    values = interpolate(exogenous, nodes, columns, "exogenous data")
    values = _add_noise(values, columns, noise, n_steps, dt, tau, rng)
    return pd.DataFrame(values, index=nodes, columns=columns)
