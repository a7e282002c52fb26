"""State estimation for control: a linear Kalman filter on the exact discretisation of the model
(controls held over a step, disturbances linear between samples; :meth:`RCModel.discretize_foh`).

The RC model is linear in x for fixed parameters, so the linear Kalman filter is the exact
minimum-variance estimator for Gaussian noise. It estimates the unmeasured states (mass and wall
temperatures) from the measured outputs (zone air temperatures by default).

Timing convention: ``reset(x0)`` sets the estimate at the time of the next measurement; the first
``update`` then only corrects. Every later ``update(y, u, d, d_next)`` first predicts over one
step ``dt`` with ``u`` = the control held over the step that just ended and the disturbances going
linearly from ``d`` (its start) to ``d_next`` (now), then corrects with ``y``. Without
``d_next`` the disturbances are taken as constant ``d`` over the step.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from core.errors import DataError, ModelError
from core.models.rcmodel import RCModel, initial_state


def _diag(value, names: Sequence[str], what: str) -> np.ndarray:
    if isinstance(value, Mapping):
        missing = [n for n in names if n not in value]
        if missing:
            raise ModelError(f"{what} lacks {missing}")
        return np.diag([float(value[n]) for n in names])
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return np.eye(len(names)) * float(arr)
    if arr.ndim == 1 and arr.size == len(names):
        return np.diag(arr)
    if arr.shape == (len(names), len(names)):
        return arr
    raise ModelError(f"{what} must be a scalar, {len(names)} values or a square matrix")


class KalmanFilter:
    """Linear Kalman filter for an :class:`RCModel` sampled every ``dt`` [s].

    q: process noise variance per step [K^2] (scalar, per state mapping/array, or matrix);
    r: measurement noise variance [K^2] (scalar, per output, or matrix); outputs: the measured
    outputs (default: the zone air temperatures ``TZon_<z>``); p: parameter values (default: the
    model's table); p0: initial estimate variance [K^2].
    """

    def __init__(
        self,
        model: RCModel,
        dt: float,
        q=1e-4,
        r=0.05**2,
        outputs: Sequence[str] | None = None,
        p=None,
        p0=1.0,
    ) -> None:
        self._setup(model, dt, q, r, outputs, p0)
        self.Ad, self.Bd, self.E0, self.E1 = model.discretize_foh(self.dt, p)
        self.Ed = self.E0 + self.E1  # zero-order hold of d (d constant over the step)
        _, _, _, C, D, F = model.linear(p)
        idx = [model.outputs.index(o) for o in self.outputs]
        self.C, self.D, self.F = C[idx], D[idx], F[idx]

    def _setup(self, model, dt: float, q, r, outputs, p0) -> None:
        """What every filter of this family holds: the model, the step, the measured outputs,
        the noise covariances and the estimate (at ``p0``, fresh: corrected before predicted)."""
        self.model = model
        self.dt = float(dt)
        self.outputs = tuple(outputs or [o for o in model.outputs if o.startswith("TZon_")])
        unknown = [o for o in self.outputs if o not in model.outputs]
        if unknown:
            raise ModelError(f"{unknown} are not outputs of the model ({model.outputs})")
        self.Q = _diag(q, model.states, "q")
        self.R = _diag(r, self.outputs, "r")
        self._p0 = _diag(p0, model.states, "p0")
        self.x = np.zeros(len(model.states))
        self.P = self._p0.copy()
        self._fresh = True

    @property
    def x_hat(self) -> dict[str, float]:
        """The current state estimate ``{state: K}``."""
        return dict(zip(self.model.states, map(float, self.x), strict=True))

    def with_model(self, model) -> KalmanFilter:
        """The same filter (noise, current estimate) for a re-estimated model (adaptive MPC)."""
        new = type(self)(model, self.dt, q=self.Q, r=self.R, outputs=self.outputs)
        new.x, new.P, new._fresh = self.x.copy(), self.P.copy(), self._fresh
        return new

    def reset(self, x0, P0=None) -> None:
        """Set the estimate at the time of the next measurement (mapping, array or one float)."""
        self.x = initial_state(self.model, x0).copy()
        self.P = self._p0.copy() if P0 is None else _diag(P0, self.model.states, "P0")
        self._fresh = True

    def predict(self, u, d, d_next=None) -> np.ndarray:
        """Propagate the estimate over one step: control ``u`` held, disturbances linear from
        ``d`` (start of the step) to ``d_next`` (end; None: ``d`` held)."""
        d = np.asarray(d, float)
        d1 = d if d_next is None else np.asarray(d_next, float)
        self.x = self.Ad @ self.x + self.Bd @ np.asarray(u, float) + self.E0 @ d + self.E1 @ d1
        self.P = self.Ad @ self.P @ self.Ad.T + self.Q
        return self.x

    def correct(self, y, u, d) -> np.ndarray:
        """Correct the estimate with measured outputs ``y`` (NaN entries are skipped)."""
        y = np.asarray(y, dtype=float).ravel()
        if y.size != len(self.outputs):
            raise DataError(
                "measurement vector has the wrong length",
                expected=f"{len(self.outputs)} values {list(self.outputs)}",
                found=f"{y.size} values",
            )
        ok = np.isfinite(y)
        if not ok.any():
            return self.x
        y_pred, C = self._observe(np.asarray(u, float), np.asarray(d, float))
        C, R = C[ok], self.R[np.ix_(ok, ok)]
        S = C @ self.P @ C.T + R
        K = np.linalg.solve(S, C @ self.P).T
        self.x = self.x + K @ (y[ok] - y_pred[ok])
        I_KC = np.eye(len(self.x)) - K @ C
        self.P = I_KC @ self.P @ I_KC.T + K @ R @ K.T  # Joseph form: stays symmetric PSD
        return self.x

    def _observe(self, u: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(the measured outputs predicted at the estimate, their Jacobian wrt the state)."""
        return self.C @ self.x + self.D @ u + self.F @ d, self.C

    def update(self, y, u, d, d_next=None) -> np.ndarray:
        """Predict over the step that just ended (control ``u``, disturbances from ``d`` to
        ``d_next``), then correct with ``y`` (measured now, with the disturbances ``d_next``).

        Right after :meth:`reset` only the correction runs. Returns the estimate [K].
        """
        if not self._fresh:
            self.predict(u, d, d_next)
        self._fresh = False
        return self.correct(y, u, d if d_next is None else d_next).copy()


def filter_states(kf: KalmanFilter, Y: np.ndarray, U: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Run ``kf`` along arrays ``Y`` (N, ny), ``U`` (N, nu), ``D`` (N, nd) on its grid; the
    control of row k is held over ``[t_k, t_k+1)``, the disturbances are linear between rows;
    the filter's current estimate is the prior at the first row. Returns the filtered states
    (N, nx)."""
    out = np.empty((len(Y), len(kf.x)))
    for k in range(len(Y)):
        if k > 0:
            kf.predict(U[k - 1], D[k - 1], D[k])
        out[k] = kf.correct(Y[k], U[k], D[k])
    kf._fresh = False
    return out
