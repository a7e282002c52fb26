"""A nonlinear model (a Modelica model, ``model.path == "nlp"``) as the controlled system.

:class:`NonlinearModelSystem` has :class:`core.control.ModelSystem`'s stepping interface: each
stretch between samples (and the exogenous samples inside it) is one RK4 step of
:func:`core.models.nonlinear.foh_step` with :func:`~core.models.nonlinear.substeps` sub-steps,
controls held, disturbances linear; the outputs at a sample use the control held just before it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.control.plant import ModelSystem, advance_nodes
from core.errors import ModelError
from core.models.nonlinear import foh_step, substeps
from core.models.series import hold_columns, interpolate, utc_timestamp


def model_system(model, x0=None, output_step: float = 60.0, measured=None):
    """The plant of a model: :class:`core.control.ModelSystem` (linear, exact) or
    :class:`NonlinearModelSystem` (``model.path == "nlp"``)."""
    if getattr(model, "path", "lp") == "nlp":
        return NonlinearModelSystem(model, x0, output_step, measured)
    return ModelSystem(model, x0=x0, output_step=output_step, measured=measured)


class NonlinearModelSystem(ModelSystem):
    """:class:`core.control.ModelSystem` for a nonlinear model: each stretch between samples
    (and exogenous samples inside) is one RK4 step with :func:`substeps` sub-steps, controls
    held, disturbances linear; outputs at a sample use the control held just before it."""

    def __init__(self, model, x0=None, output_step: float = 60.0, measured=None) -> None:
        self.model = model
        self.output_step = float(output_step)
        self.measured = tuple(measured) if measured is not None else tuple(model.outputs)
        self._x0 = x0
        self._t = None
        self._x = None
        self._cache: dict = {}
        self._p = model.p

    def _step(self, dt: float):
        key = round(dt, 6)
        if key not in self._cache:
            self._cache[key] = foh_step(self.model, key, substeps(self.model, key, self._p))
        return self._cache[key]

    def advance(self, until, exogenous: pd.DataFrame, controls: pd.DataFrame) -> pd.DataFrame:
        if self._t is None:
            raise ModelError("the system has not been reset (reset(start) first)")
        until = utc_timestamp(until, "until")
        if until <= self._t:
            raise ModelError(f"advance must move forward: from {self._t} to {until}")
        times, sample = advance_nodes(self._t, until, exogenous.index, self.output_step)
        d = interpolate(exogenous, times, self.model.disturbances, "exogenous data")
        U = hold_columns(controls, self.model.controls, times[:-1], "controls", open_end=True)
        rows, stamps = [], []
        x = self._x
        for k in range(len(times) - 1):
            dt = (times[k + 1] - times[k]).total_seconds()
            x = np.array(self._step(dt)(x, U[k], d[k], d[k + 1], self._p).full()).ravel()
            if times[k + 1] in sample:
                y = np.array(self.model.h(x, U[k], d[k + 1], self._p).full()).ravel()
                rows.append(np.concatenate([x, y]))
                stamps.append(times[k + 1])
        self._x, self._t = x, until
        names = list(self.model.states) + list(self.model.outputs)
        frame = pd.DataFrame(rows, index=pd.DatetimeIndex(stamps), columns=names)
        frame = frame.loc[:, ~frame.columns.duplicated()]
        keep = list(dict.fromkeys([*self.measured, *self.model.states]))
        return frame.loc[:, [c for c in keep if c in frame.columns]]

