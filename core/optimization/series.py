"""Time grids of the optimiser: horizon nodes and control steps.

A horizon of ``N`` steps of ``dt`` [s] from ``start`` has ``N + 1`` nodes ``start + k dt``;
interval ``k`` is ``[t_k, t_k+1)``. Controls, prices and disturbances are held over an interval
(zero-order hold, the convention of :mod:`core.models.rcmodel`); states live on the nodes.
Sampling frames onto a grid (:func:`interpolate`, :func:`hold`, ...) lives in
:mod:`core.models.series`, re-exported here.
"""

from __future__ import annotations

import pandas as pd

from core.errors import OptimizationError
from core.models.series import (
    check_index,
    finite_values,
    hold,
    hold_columns,
    interpolate,
    require_columns,
    utc_timestamp,
)

__all__ = [
    "check_index",
    "finite_values",
    "hold",
    "hold_columns",
    "horizon_nodes",
    "interpolate",
    "require_columns",
    "step_times",
    "utc_timestamp",
]


def horizon_nodes(start, dt: float, n_steps: int) -> pd.DatetimeIndex:
    """The ``n_steps + 1`` node times of a horizon [UTC]."""
    t0 = utc_timestamp(start, "start")
    nodes = pd.date_range(t0, periods=n_steps + 1, freq=pd.Timedelta(seconds=float(dt)))
    return nodes.as_unit("ns")


def step_times(start, end, step: float) -> pd.DatetimeIndex:
    """Start times of the whole ``step`` [s] intervals from ``start`` to ``end`` [UTC].

    Raises :class:`OptimizationError` unless ``end - start`` is a whole number (>= 1) of steps.
    """
    t0, t1 = utc_timestamp(start, "start"), utc_timestamp(end, "end")
    n = (t1 - t0).total_seconds() / float(step)
    if n < 1 or abs(n - round(n)) > 1e-9:
        raise OptimizationError(
            f"the period {t0} to {t1} is not a whole number (>= 1) of {float(step):g} s steps"
        )
    return pd.date_range(t0, periods=round(n), freq=pd.Timedelta(seconds=float(step)))
