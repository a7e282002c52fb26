"""A nonlinear model (a Modelica model, ``model.path == "nlp"``) as the controlled system.

:class:`NonlinearModelSystem` has :class:`core.control.ModelSystem`'s stepping interface: each
stretch between samples (and the exogenous samples inside it) is one RK4 step of
:func:`core.models.nonlinear.foh_step` with :func:`~core.models.nonlinear.substeps` sub-steps,
controls held, disturbances linear; the outputs at a sample use the control held just before it.
"""

from __future__ import annotations

import numpy as np

from core.control.plant import ModelSystem
from core.models.nonlinear import foh_step, substeps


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

    def _move(self, dt: float, x, u, d0, d1) -> np.ndarray:
        return np.array(self._step(dt)(x, u, d0, d1, self._p).full()).ravel()

    def _outputs(self, x, u, d) -> np.ndarray:
        return np.array(self.model.h(x, u, d, self._p).full()).ravel()
