"""The RC model itself as the controlled system (a plant with the FMUSystem stepping interface).

Simulated exactly with the controls held and the exogenous inputs linear in time between the
samples of ``exogenous`` (the discretisation the estimator and the MPC use,
:meth:`core.models.RCModel.discretize_foh`).

Useful when no emulator is at hand, and in tests where the true state is known. Measurements are
reported every ``output_step`` [s]; at a sample time ``t`` the states are ``x(t)`` and the powers
are those of the control held just before ``t`` (left limit), the convention of an FMU output
read after a communication step.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.errors import DataError
from core.models.plants import electric_outputs
from core.models.series import hold_columns, interpolate, utc_timestamp


def advance_nodes(t0, until, exogenous_index, output_step: float):
    """``(times, sample)`` of an advance from ``t0`` to ``until``: the output times every
    ``output_step`` [s] (and ``until``), which are recorded (``sample``, a set), and between them
    the exogenous samples, so the inputs stay exactly piecewise linear between them however
    coarse the output step is."""
    times = list(pd.date_range(t0, until, freq=pd.Timedelta(seconds=output_step)))
    if times[-1] != until:
        times.append(until)
    inner = exogenous_index[(exogenous_index > t0) & (exogenous_index < until)]
    sample = set(times)
    return pd.DatetimeIndex(sorted(sample | set(inner))), sample


class ModelSystem:
    """An :class:`core.models.RCModel` simulated exactly (controls held, exogenous inputs
    linear between samples) as a plant.

    model: the plant model; x0: initial state ``{state: K}`` or array (set again by
    :meth:`reset`); output_step: measurement interval [s]; measured: names reported (default:
    the model's outputs).
    """

    def __init__(self, model, x0=None, output_step: float = 60.0, measured=None) -> None:
        self.model = model
        self.output_step = float(output_step)
        self.measured = tuple(measured) if measured is not None else tuple(model.outputs)
        self._x0 = x0
        self._t: pd.Timestamp | None = None
        self._x: np.ndarray | None = None
        self._cache: dict = {}
        _, _, _, self._C, self._D, self._F = model.linear()
        self._curves = bool(model.power_curves)

    @property
    def state(self) -> dict[str, float]:
        """The true current state ``{state: K}`` (a plant model can tell it)."""
        if self._x is None:
            raise DataError("the system has not been reset", expected="reset(start) first")
        return dict(zip(self.model.states, map(float, self._x), strict=True))

    def reset(self, start, x_init=None) -> pd.DataFrame:
        """Start at ``start`` from ``x_init`` (or the constructor's ``x0``); returns the states."""
        x = x_init if x_init is not None else self._x0
        if x is None:
            raise DataError("no initial state for the plant model", expected="x_init or x0")
        if isinstance(x, dict):
            x = [float(x[s]) for s in self.model.states]
        self._x = np.asarray(x, dtype=float).ravel().copy()
        self._t = utc_timestamp(start, "start")
        return pd.DataFrame([self._x], index=[self._t], columns=list(self.model.states))

    def _foh(self, dt: float):
        key = round(dt, 6)
        if key not in self._cache:
            self._cache[key] = self.model.discretize_foh(dt)
        return self._cache[key]

    def _move(self, dt: float, x, u, d0, d1) -> np.ndarray:
        """The state ``dt`` [s] after ``x``: control ``u`` held, disturbances from ``d0`` to
        ``d1`` (exact, the first-order hold)."""
        Ad, Bd, E0, E1 = self._foh(dt)
        return Ad @ x + Bd @ u + E0 @ d0 + E1 @ d1

    def _outputs(self, x, u, d) -> np.ndarray:
        """The outputs at state ``x`` with control ``u`` and disturbances ``d``."""
        y = self._C @ x + self._D @ u + self._F @ d
        if self._curves:  # heat pumps: electric power = thermal / COP(T_out, T_zone)
            y = electric_outputs(self.model, y[None], d[None], x[None])[0]
        return y

    def advance(self, until, exogenous: pd.DataFrame, controls: pd.DataFrame) -> pd.DataFrame:
        """Simulate to ``until`` with ``controls`` held (their last row at or before each time)
        and ``exogenous`` linear in time between its own samples.

        Returns measurements at the sample times in ``(t, until]`` (every ``output_step`` and
        at ``until``): the measured outputs and states on a UTC index.
        """
        if self._t is None:
            raise DataError("the system has not been reset", expected="reset(start) first")
        until = utc_timestamp(until, "until")
        if until <= self._t:
            raise DataError(
                "advance must move forward", expected=f"after {self._t}", found=str(until)
            )
        times, sample = advance_nodes(self._t, until, exogenous.index, self.output_step)
        d = interpolate(exogenous, times, self.model.disturbances, "exogenous data")
        U = hold_columns(controls, self.model.controls, times[:-1], "controls", open_end=True)
        rows, stamps = [], []
        x = self._x
        for k in range(len(times) - 1):
            dt = (times[k + 1] - times[k]).total_seconds()
            x = self._move(dt, x, U[k], d[k], d[k + 1])
            if times[k + 1] in sample:
                y = self._outputs(x, U[k], d[k + 1])
                rows.append(np.concatenate([x, y]))
                stamps.append(times[k + 1])
        self._x, self._t = x, until
        names = list(self.model.states) + list(self.model.outputs)
        frame = pd.DataFrame(rows, index=pd.DatetimeIndex(stamps), columns=names)
        frame = frame.loc[:, ~frame.columns.duplicated()]
        keep = list(dict.fromkeys([*self.measured, *self.model.states]))
        return frame.loc[:, [c for c in keep if c in frame.columns]]

    def close(self) -> None:
        """Nothing to release (for symmetry with :class:`core.systems.FMUSystem`)."""

    def __enter__(self) -> ModelSystem:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
