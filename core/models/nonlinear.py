"""Nonlinear models (a Modelica model whose equations are not linear in x, u, d): simulation,
estimation, validation and state estimation on the same conventions as the linear ones.

The linear models' exact discretisation has no counterpart here, so the step is RK4 with
``n_sub`` sub-steps (:func:`substeps`: ``h <= 0.2 tau_min`` at a nominal point, local error
below ``0.2^5/120 = 2.7e-6`` relative per sub-step), with the controls held over the step and
the disturbances linear in time between samples (first-order hold, evaluated at each RK4
stage), as the linear models discretise them. The same step function is the dynamics of the
IPOPT problem (:mod:`core.optimization.nlp`).

- :func:`simulate_nonlinear` / :func:`simulate_arrays_nl`: states and outputs on a grid;
- :func:`estimate_nonlinear`: least squares on the simulated outputs (single shooting over the
  period, the casadi Jacobian wrt log-parameters and the unmeasured initial states, scipy's
  trust-region reflective solver within the bounds): an :class:`EstimationResult`;
- :func:`validate_nonlinear`: open-loop simulation and 24-hour-ahead predictions from the
  extended Kalman filter's estimates: a :class:`ValidationResult`;
- :class:`ExtendedKalmanFilter`: :class:`KalmanFilter`'s interface (``reset``, ``update(y, u,
  d, d_next)``, ``x_hat``) with the Jacobians of the RK4 step;
- :func:`steady_state`: the other nodes in steady state with given zone temperatures.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence

import casadi as ca
import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from core.errors import EstimationError
from core.models._data import grid_for
from core.models.estimation import EstimationResult, EstimationWarning
from core.models.kalman import KalmanFilter, filter_states
from core.models.rcmodel import _step_seconds, initial_state, signals, simulation_frame
from core.models.validation import ValidationResult, validation_result
from core.variables import lookup

ACCURACY = 0.2  # sub-step over the fastest time constant at the nominal point
X_NOMINAL = 293.15  # [K]
X0_SPAN = 5.0  # [K] an unmeasured initial state is fitted within this of its zone's air


def _nominal(model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A typical operating point: states at 20 degC, controls at mid-range (0 if unbounded),
    temperature disturbances at 10 degC, the others zero."""
    x = np.full(len(model.states), X_NOMINAL)
    u = []
    for c in model.controls:
        lo, hi = model.control_bounds.get(c, (0.0, np.inf))
        u.append(0.5 * (lo + hi) if np.isfinite(lo) and np.isfinite(hi) else 0.0)
    d = [283.15 if lookup(n).quantity == "temperature" else 0.0 for n in model.disturbances]
    return x, np.array(u, dtype=float), np.array(d, dtype=float)


def substeps(model, dt: float, p=None, accuracy: float = ACCURACY) -> int:
    """RK4 sub-steps over ``dt`` [s] so that ``h <= accuracy * tau_min``, with ``tau_min`` the
    fastest time constant of ``df/dx`` at the nominal point."""
    s = model._sym
    jac = ca.Function("jx", [s["x"], s["u"], s["d"], s["p"]], [ca.jacobian(s["xdot"], s["x"])])
    x, u, d = _nominal(model)
    A = np.array(jac(x, u, d, model._p(p)).full(), dtype=float)
    ev = np.linalg.eigvals(A).real
    ev = ev[ev < 0]
    if ev.size == 0:
        return 1
    tau = float(np.min(-1.0 / ev))
    return max(1, int(np.ceil(float(dt) / (accuracy * tau))))


def foh_step(model, dt: float, n_sub: int) -> ca.Function:
    """``F(x, u, d0, d1, p) -> x_next``: RK4 over ``dt`` [s] in ``n_sub`` sub-steps, ``u``
    held, ``d`` linear in time from ``d0`` to ``d1``."""
    s = model._sym
    x, u, p = s["x"], s["u"], s["p"]
    d0 = ca.SX.sym("d0", s["d"].shape[0])
    d1 = ca.SX.sym("d1", s["d"].shape[0])
    f = model.f
    h = float(dt) / int(n_sub)

    def d_at(t):
        return d0 + (d1 - d0) * (t / float(dt))

    xk = x
    for i in range(int(n_sub)):
        t = i * h
        k1 = f(xk, u, d_at(t), p)
        k2 = f(xk + h / 2 * k1, u, d_at(t + h / 2), p)
        k3 = f(xk + h / 2 * k2, u, d_at(t + h / 2), p)
        k4 = f(xk + h * k3, u, d_at(t + h), p)
        xk = xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("F", [x, u, d0, d1, p], [xk], ["x", "u", "d0", "d1", "p"], ["x_next"])


def simulate_arrays_nl(model, dts, U, D, x0, p=None, n_sub: int | None = None):
    """States ``X`` (N+1, nx) and outputs ``Y`` (N+1, ny) over steps ``dts`` [s] (as
    :func:`core.models.rcmodel.simulate_arrays`; RK4 with FOH disturbances)."""
    pv = model._p(p)
    dts = np.asarray(dts, dtype=float)
    U, D = np.asarray(U, dtype=float), np.asarray(D, dtype=float)
    X = np.empty((len(dts) + 1, len(model.states)))
    X[0] = np.asarray(x0, dtype=float)
    keys = np.round(dts, 6)
    for key in np.unique(keys):
        rows = np.flatnonzero(keys == key)
        n = n_sub or substeps(model, float(key), pv)
        F = foh_step(model, float(key), n)
        if len(np.unique(keys)) == 1:
            acc = F.mapaccum("acc", len(dts), [0], [0])
            Xs = acc(X[0], U[:-1].T if len(U) > len(dts) else U.T, D[:-1].T, D[1:].T, pv)
            X[1:] = np.array(Xs.full(), dtype=float).T
            break
        for k in rows:  # pragma: no cover - irregular grids step one by one
            X[k + 1] = np.array(F(X[k], U[k], D[k], D[k + 1], pv).full()).ravel()
    hmap = model.h.map(len(X))
    Y = np.array(hmap(X.T, U.T, D.T, np.tile(pv[:, None], len(X))).full(), dtype=float).T
    return X, Y


def simulate_nonlinear(model, exogenous: pd.DataFrame, controls, x0, p=None) -> pd.DataFrame:
    """:func:`core.models.simulate` for a nonlinear model (RK4, controls held, disturbances
    linear between samples): states then outputs on the index of ``exogenous``."""
    dts = _step_seconds(exogenous.index)
    U, D = signals(model, exogenous, controls)
    X, Y = simulate_arrays_nl(model, dts, U, D, initial_state(model, x0), p)
    return simulation_frame(model, exogenous.index, X, Y)


# estimation ------------------------------------------------------------------------------------
_LINEAR_ONLY = {"loss", "loss_scale", "prior", "prior_noise", "holdout", "gap", "solver", "n_starts",
                "seed"}  # fmt: skip


def _x0_guess(model, grid) -> np.ndarray:
    first = {o: grid.Y[0, j] for j, o in enumerate(grid.outputs) if grid.mask[0, j] > 0}
    zones = [v for k, v in first.items() if k.startswith("TZon_")]
    mean = float(np.mean(zones)) if zones else X_NOMINAL
    out = []
    for s in model.states:
        zone = s.split("_", 1)[1] if "_" in s else None
        out.append(first.get(s, first.get(f"TZon_{zone}", mean)))
    return np.array(out, dtype=float)


def estimate_nonlinear(
    model,
    measurements: pd.DataFrame,
    exogenous: pd.DataFrame,
    period,
    outputs,
    controls: pd.DataFrame | None = None,
    *,
    x0=None,
    max_iter: int = 100,
    max_rmse: float = 2.0,
    progress=None,
    **options,
) -> EstimationResult:
    """Fit the free parameters (and the unmeasured initial states) of a nonlinear model.

    Least squares of the measured ``outputs`` against the model simulated over ``period``
    (single shooting, RK4 with FOH disturbances, casadi Jacobian), in log scale within the
    table's bounds (scipy ``least_squares``, ``trf``). Measured states start at their first
    measurement (fixed); ``x0`` ({state: K}) fixes others. Options of the linear estimator
    that have no meaning here (``loss``, ``prior``, ``holdout``...) are noted and ignored.
    """
    unknown = set(options) - _LINEAR_ONLY
    if unknown:
        raise TypeError(f"estimate_nonlinear() got an unexpected keyword argument {sorted(unknown)[0]!r}")
    t0 = time.perf_counter()
    notes = ["nonlinear model: single-shooting least squares (RK4, scipy trf), path 'nlp'"]
    if options:
        notes.append(f"options of the linear estimator ignored: {', '.join(sorted(options))}")
    grid = grid_for(model, measurements, exogenous, period, outputs, controls)
    N = len(grid.index) - 1
    table = model.parameters
    names = list(table.index)
    free = [names.index(n) for n in model.free_parameters]
    if not free:
        raise EstimationError("no free parameter to estimate: mark some 'Free' in the table")
    pv = model.p.copy()
    x_guess = _x0_guess(model, grid)
    fixed_x = {s: float(x_guess[i]) for i, s in enumerate(model.states) if s in grid.outputs}
    if x0 is not None:
        fixed_x.update({s: float(v) for s, v in dict(x0).items() if s in model.states})
    free_x = [i for i, s in enumerate(model.states) if s not in fixed_x]
    n_sub = substeps(model, grid.dt, pv)
    F = foh_step(model, grid.dt, n_sub)
    z = ca.SX.sym("z", len(free) + len(free_x))
    p_sym = ca.SX(ca.DM(pv))
    for k, i in enumerate(free):
        p_sym[i] = ca.exp(z[k])
    x0_sym = ca.SX(ca.DM([fixed_x.get(s, 0.0) for s in model.states]))
    for k, i in enumerate(free_x):
        x0_sym[i] = z[len(free) + k]
    acc = F.mapaccum("acc", N)
    Xs = acc(x0_sym, grid.U[:-1].T, grid.D[:-1].T, grid.D[1:].T, ca.repmat(p_sym, 1, N))
    X = ca.horzcat(x0_sym, Xs)
    out_idx = [model.outputs.index(o) for o in grid.outputs]
    Y = model.h.map(N + 1)(X, grid.U.T, grid.D.T, ca.repmat(p_sym, 1, N + 1))[out_idx, :]
    res = ca.vec((Y.T - ca.DM(grid.Y)) * ca.DM(grid.mask))
    r_fn = ca.Function("r", [z], [res])
    j_fn = ca.Function("J", [z], [ca.jacobian(res, z)])
    # an unmeasured initial state within X0_SPAN of its guess (the zone air at the start):
    # free, it would absorb misfit at unphysical temperatures
    lo = np.concatenate([np.log(np.maximum(table["Minimum"].to_numpy()[free], 1e-300)),
                         x_guess[free_x] - X0_SPAN])  # fmt: skip
    hi = np.concatenate([np.log(table["Maximum"].to_numpy()[free]), x_guess[free_x] + X0_SPAN])
    if np.any(table["Value"].to_numpy()[free] <= 0):
        raise EstimationError("the nonlinear estimator fits positive parameters only (log scale)")
    zg = np.concatenate([np.log(pv[free]), x_guess[free_x]])
    zg = np.clip(zg, lo + 1e-9 * np.abs(lo), hi - 1e-9 * np.abs(hi))

    def r(zz):
        return np.array(r_fn(zz).full(), dtype=float).ravel()

    def jac(zz):
        return np.array(j_fn(zz).full(), dtype=float)

    if progress is not None:
        progress(0.0, "fitting the nonlinear model")
    sol = least_squares(r, zg, jac=jac, bounds=(lo, hi), method="trf", max_nfev=max_iter,
                        x_scale="jac", xtol=1e-8, ftol=1e-10, gtol=1e-8)  # fmt: skip
    status = "converged" if sol.status > 0 else "maximum number of iterations reached"
    fitted_p = pv.copy()
    fitted_p[free] = np.exp(sol.x[: len(free)])
    fitted = model.with_parameters({names[i]: fitted_p[i] for i in free})
    n_meas = int(grid.mask.sum())
    mse = float(np.sum(sol.fun**2) / max(n_meas, 1))
    tab = fitted.parameters.copy()
    J = sol.jac[:, : len(free)]
    warn: list[str] = []
    try:
        cov_log = np.linalg.inv(J.T @ J) * mse
        tab.loc[[names[i] for i in free], "Covariance"] = np.diag(cov_log) * fitted_p[free] ** 2
    except np.linalg.LinAlgError:
        warn.append("the parameters are not identifiable from these data (singular Jacobian)")
    fitted = fitted.with_table(tab)
    x_start = np.array(ca.evalf(ca.substitute(x0_sym, z, ca.DM(sol.x))).full()).ravel()
    Xf, Yf = simulate_arrays_nl(fitted, np.full(N, grid.dt), grid.U, grid.D, x_start, n_sub=n_sub)
    Ym = np.where(grid.mask > 0, grid.Y, np.nan)
    resid = pd.DataFrame(Ym - Yf[:, out_idx], index=grid.index, columns=list(grid.outputs))
    rmse = {o: float(np.sqrt(np.nanmean(resid[o] ** 2))) for o in grid.outputs}
    if status != "converged":
        warn.append(f"the fit stopped after {sol.nfev} evaluations without converging")
    bad = [o for o, v in rmse.items() if v > max_rmse]
    if bad:
        warn.append(f"the fit misses {', '.join(bad)} by more than {max_rmse:g} RMSE")
    for w in warn:
        warnings.warn(w, EstimationWarning, stacklevel=2)
    if progress is not None:
        progress(1.0, "nonlinear model fitted")
    predicted = pd.DataFrame(Yf[:, out_idx], index=grid.index, columns=list(grid.outputs))
    states = list(model.states)
    return EstimationResult(
        model=fitted,
        parameters=tab,
        x0=dict(zip(states, map(float, Xf[0]), strict=True)),
        x_end=dict(zip(states, map(float, Xf[-1]), strict=True)),
        residuals=resid,
        rmse=rmse,
        objective=mse,
        iterations=int(sol.njev or 0),
        time_s=time.perf_counter() - t0,
        status=status,
        warnings=warn,
        starts=[mse],
        predicted=predicted,
        segments=[(grid.index[0], grid.index[-1])],
        x0_segments=[dict(zip(states, map(float, Xf[0]), strict=True))],
        notes=notes,
    )


# state estimation ------------------------------------------------------------------------------
class ExtendedKalmanFilter(KalmanFilter):
    """:class:`core.models.KalmanFilter` for a nonlinear model: the RK4 step (FOH
    disturbances) and its Jacobian wrt the state predict; the output Jacobian corrects.
    q, r, outputs, p, p0 as for the linear filter."""

    def __init__(self, model, dt: float, q=1e-4, r=0.05**2, outputs: Sequence[str] | None = None,
                 p=None, p0=1.0) -> None:  # fmt: skip
        self._setup(model, dt, q, r, outputs, p0)
        self.p = model._p(p)
        F = foh_step(model, self.dt, substeps(model, self.dt, self.p))
        s = model._sym
        x, u, pp = s["x"], s["u"], s["p"]
        d0, d1 = ca.SX.sym("d0", s["d"].shape[0]), ca.SX.sym("d1", s["d"].shape[0])
        xn = F(x, u, d0, d1, pp)
        self._step = ca.Function("step", [x, u, d0, d1, pp], [xn, ca.jacobian(xn, x)])
        idx = [model.outputs.index(o) for o in self.outputs]
        y = s["y"][idx]
        self._out = ca.Function("out", [x, u, s["d"], pp], [y, ca.jacobian(y, x)])

    def predict(self, u, d, d_next=None) -> np.ndarray:
        d = np.asarray(d, float)
        d1 = d if d_next is None else np.asarray(d_next, float)
        xn, A = self._step(self.x, np.asarray(u, float), d, d1, self.p)
        A = np.array(A.full(), dtype=float)
        self.x = np.array(xn.full(), dtype=float).ravel()
        self.P = A @ self.P @ A.T + self.Q
        return self.x

    def _observe(self, u: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        yp, C = self._out(self.x, u, d, self.p)
        return np.array(yp.full(), dtype=float).ravel(), np.array(C.full(), dtype=float)


def validate_nonlinear(
    model, measurements, exogenous, period, outputs, x0=None, controls=None, *,
    ahead_every="6h", horizon="24h", q=1e-4, r=0.05**2,
) -> ValidationResult:  # fmt: skip
    """:func:`core.models.validate` for a nonlinear model (RK4 simulation; the 24-hour-ahead
    predictions start from the :class:`ExtendedKalmanFilter`'s estimates)."""
    grid = grid_for(model, measurements, exogenous, period, outputs, controls)
    notes = ["nonlinear model: RK4 simulation and an extended Kalman filter"]
    if x0 is None:
        x0v = _x0_guess(model, grid)
        notes.append("no initial state given: unmeasured states start at their zone's air "
                     "temperature, which biases the first hours")  # fmt: skip
    else:
        x0v = initial_state(model, x0)
    N = len(grid.index) - 1
    n_sub = substeps(model, grid.dt)
    X, Y = simulate_arrays_nl(model, np.full(N, grid.dt), grid.U, grid.D, x0v, n_sub=n_sub)
    out_idx = [model.outputs.index(o) for o in grid.outputs]
    Yp = Y[:, out_idx]
    Ym = np.where(grid.mask > 0, grid.Y, np.nan)
    kf = ExtendedKalmanFilter(model, grid.dt, q=q, r=r, outputs=grid.outputs)
    kf.reset(x0v)
    Xf = filter_states(kf, Ym, grid.U, grid.D)
    step_origin = max(1, round(pd.Timedelta(ahead_every).total_seconds() / grid.dt))
    n_ahead = max(1, round(pd.Timedelta(horizon).total_seconds() / grid.dt))
    errs: list[list[float]] = [[] for _ in grid.outputs]
    for k0 in range(0, N, step_origin):
        k1 = min(k0 + n_ahead, N)
        xs = X[0] if k0 == 0 else Xf[k0]
        _, Ya = simulate_arrays_nl(model, np.full(k1 - k0, grid.dt), grid.U[k0 : k1 + 1],
                                   grid.D[k0 : k1 + 1], xs, n_sub=n_sub)  # fmt: skip
        for k in range(k0 + 1, k1 + 1):
            for j, i in enumerate(out_idx):
                if grid.mask[k, j] > 0:
                    errs[j].append(grid.Y[k, j] - Ya[k - k0, i])
    return validation_result(model, grid, Ym, Yp, errs, x0v, notes)


def steady_state(model, zone_temps: dict[str, float], d) -> dict[str, float]:
    """A full state [K]: the given zone temperatures, every other state where its derivative
    is zero under the disturbances ``d`` (model order) with the controls at zero (Newton on
    the casadi rhs)."""
    s = model._sym
    states = list(model.states)
    free = [i for i, n in enumerate(states) if n not in zone_temps]
    x = np.array([zone_temps.get(n, np.nan) for n in states], dtype=float)
    if free:
        fill = float(np.mean(list(zone_temps.values()))) if zone_temps else X_NOMINAL
        z = ca.SX.sym("z", len(free))
        xs = ca.SX(ca.DM(np.nan_to_num(x, nan=0.0)))
        for k, i in enumerate(free):
            xs[i] = z[k]
        u0 = np.zeros(len(model.controls))
        rhs = ca.substitute(s["xdot"], ca.vertcat(s["x"], s["u"], s["d"], s["p"]),
                            ca.vertcat(xs, u0, np.asarray(d, float), model.p))[free]  # fmt: skip
        solver = ca.rootfinder("ss", "newton", ca.Function("g", [z], [rhs]))
        x[free] = np.array(solver(np.full(len(free), fill)).full()).ravel()
    return dict(zip(states, map(float, x), strict=True))


def kalman_for(model, dt: float, **kw):
    """The state estimator of a model: :class:`core.models.KalmanFilter` (linear) or
    :class:`ExtendedKalmanFilter` (``model.path == "nlp"``)."""
    if getattr(model, "path", "lp") == "nlp":
        return ExtendedKalmanFilter(model, dt, **kw)
    from core.models.kalman import KalmanFilter

    return KalmanFilter(model, dt, **kw)


def output_rows(model) -> tuple[np.ndarray, np.ndarray]:
    """``(C, D)``: the Jacobians of the outputs wrt the states and the controls for the
    outputs that are linear in (x, u, d) (a power ``PHea_<z> = QHeaMax_<z> conHea_<z>`` of a
    nonlinear model), NaN rows for the others."""
    s = model._sym
    xud = ca.vertcat(s["x"], s["u"], s["d"])
    C = np.full((len(model.outputs), len(model.states)), np.nan)
    D = np.full((len(model.outputs), len(model.controls)), np.nan)
    jx, ju = ca.jacobian(s["y"], s["x"]), ca.jacobian(s["y"], s["u"])
    f = ca.Function("rows", [s["p"]], [ca.substitute(jx, xud, ca.DM.zeros(xud.shape)),
                                       ca.substitute(ju, xud, ca.DM.zeros(xud.shape))])  # fmt: skip
    cx, cu = (np.array(m.full(), dtype=float) for m in f(model.p))
    for i in range(len(model.outputs)):
        row = s["y"][i]
        if not ca.depends_on(ca.jacobian(row, xud), xud):
            C[i], D[i] = cx[i], cu[i]
    return C, D
