"""Parameter and initial-state estimation of RC models.

Method
------
Single shooting with exact derivatives: the unknowns are the free parameters in log scale
``z = log(p / p_guess)`` (bounded by the log of their bounds) and the unknown initial states
[K]. The model is simulated with its zero-order-hold discretisation, ``x_k+1 = Phi(p) x_k +
Gamma(p) w_k``, where ``Phi, Gamma`` come symbolically (casadi SX) from scaling and squaring a
degree-8 Taylor series of the augmented matrix exponential: truncation error below 1e-10
relative while ``|A dt|_1 / 2^s <= 0.5`` (``s`` is chosen from the guesses with a factor-4
margin, and the fit is repeated with a larger ``s`` if the solution leaves that range). The
Jacobian of the output errors comes from casadi forward AD through the simulation
(``mapaccum``), and a projected Levenberg-Marquardt method (Marquardt scaling, active set on
the bounds) minimises the mean squared error.
A global option runs several starts (Latin hypercube over the log-bounds; the first start is the
guess) and keeps the best. The Jacobian at the solution gives the parameter covariance and the
identifiability diagnostics.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import pandas as pd
from scipy.stats import qmc

from core.errors import EstimationError
from core.models._data import Grid, grid_for
from core.models.rcmodel import RCModel, simulate_arrays

_TAYLOR = 8
_STATUS = {0: "maximum number of iterations reached", 1: "converged"}


class EstimationWarning(UserWarning):
    """A fit that finished but should not be trusted as is (bounds hit, poorly identifiable)."""


@dataclass(frozen=True, eq=False)
class EstimationResult:
    """Outcome of :func:`estimate`.

    model: the fitted model; parameters: its table with ``Covariance`` (variance [unit^2]) filled
    for the free parameters; x0 / x_end: states at the start / end of the training period [K];
    residuals: measured minus simulated outputs [output units]; rmse: per output [output units];
    objective: mean squared error of the best start; iterations, time_s [s], status (IPOPT's
    return status); warnings: plain sentences; starts: objective of every start.
    """

    model: RCModel
    parameters: pd.DataFrame
    x0: dict[str, float]
    x_end: dict[str, float]
    residuals: pd.DataFrame
    rmse: dict[str, float]
    objective: float
    iterations: int
    time_s: float
    status: str
    warnings: list[str] = field(default_factory=list)
    starts: list[float] = field(default_factory=list)
    predicted: pd.DataFrame | None = None

    def to_frame(self) -> pd.DataFrame:
        return self.parameters


def _discrete_sx(model: RCModel, dt: float, squarings: int) -> tuple[ca.SX, ca.SX, ca.SX]:
    """``(p, Phi(p), Gamma(p))``: ZOH matrices as SX in the parameter symbol ``p``."""
    s = model._sym
    zero = [ca.DM.zeros(s["x"].shape), ca.DM.zeros(s["u"].shape), ca.DM.zeros(s["d"].shape)]
    A = ca.jacobian(s["xdot"], s["x"])
    BE = ca.horzcat(ca.jacobian(s["xdot"], s["u"]), ca.jacobian(s["xdot"], s["d"]))
    A, BE = ca.substitute([A, BE], [s["x"], s["u"], s["d"]], zero)
    h = dt / 2.0**squarings
    Ah = A * h
    n = A.shape[0]
    term = ca.SX.eye(n)
    Phi = ca.SX.eye(n)
    S = ca.SX.eye(n)  # sum_k (A h)^k / (k+1)!
    fact = 1.0
    for k in range(1, _TAYLOR + 1):
        term = ca.mtimes(term, Ah)
        fact *= k
        Phi = Phi + term / fact
        S = S + term / (fact * (k + 1))
    Gam = ca.mtimes(S, BE * h)
    for _ in range(squarings):
        Gam = ca.mtimes(Phi, Gam) + Gam
        Phi = ca.mtimes(Phi, Phi)
    return s["p"], Phi, Gam


def _squarings(model: RCModel, dt: float, p: np.ndarray, margin: int = 2) -> int:
    A = model.linear(p)[0]
    norm = np.linalg.norm(A * dt, 1)
    return max(0, int(np.ceil(np.log2(max(norm, 1e-12) / 0.25)))) + margin


def _scaled_norm_ok(model: RCModel, dt: float, p: np.ndarray, squarings: int) -> bool:
    return np.linalg.norm(model.linear(p)[0] * dt, 1) / 2.0**squarings <= 0.5


@dataclass
class _Shooting:
    """Single-shooting residuals ``r(theta)`` and their exact Jacobian.

    theta = ``[z, x0_free]`` with ``z = log(p_free / p_ref)``; r: masked output errors [K or W],
    time-major (all outputs at t_0, then t_1 ...). ``lift(z)`` (casadi SX) gives the discrete
    matrices and, by casadi AD, their derivatives wrt z; the forward sensitivity recursion
    ``S_k+1 = Phi S_k + dPhi/dz x_k + dGamma/dz w_k`` then runs in numpy.
    """

    lift: ca.Function
    res: ca.Function
    nz: int
    free_x0: list[int]
    squarings: int
    x0_fixed: np.ndarray
    W: np.ndarray  # (N+1, nw) inputs [u, d]
    Y: np.ndarray  # (N+1, ny)
    mask: np.ndarray  # (N+1, ny)
    nu: int

    def residuals(self, theta: np.ndarray) -> np.ndarray:
        return np.array(self.res(theta).full()).ravel()

    def __call__(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nz, fx = self.nz, self.free_x0
        out = [np.array(v.full()) for v in self.lift(theta[:nz])]
        Phi, Gam, C, Du, Fd = out[:5]
        nx, nw, ny = Phi.shape[0], Gam.shape[1], C.shape[0]

        def tens(jm, rows, cols):  # casadi vec is column-major
            return jm.T.reshape(nz, cols, rows).transpose(0, 2, 1)

        dPhi, dGam = tens(out[5], nx, nx), tens(out[6], nx, nw)
        dC = tens(out[7], ny, nx)
        dDF = np.concatenate([tens(out[8], ny, self.nu), tens(out[9], ny, nw - self.nu)], axis=2)
        x = self.x0_fixed.copy()
        x[fx] = theta[nz:]
        W, N1 = self.W, len(self.W)
        GW = W @ Gam.T  # (N+1, nx)
        dGW = np.einsum("jab,kb->kaj", dGam, W)  # (N+1, nx, nz)
        DF = np.hstack([Du, Fd])
        dYin = np.einsum("jab,kb->kaj", dDF, W)  # (N+1, ny, nz)
        ntheta = nz + len(fx)
        S = np.zeros((nx, ntheta))
        S[fx, nz + np.arange(len(fx))] = 1.0
        X = np.empty((N1, nx))
        J = np.empty((N1, ny, ntheta))
        for k in range(N1):
            X[k] = x
            J[k] = C @ S
            J[k, :, :nz] += np.einsum("jab,b->aj", dC, x) + dYin[k]
            if k + 1 < N1:
                Sx = np.einsum("jab,b->aj", dPhi, x)
                S = Phi @ S
                S[:, :nz] += Sx + dGW[k]
                x = Phi @ x + GW[k]
        Yhat = X @ C.T + W @ DF.T
        r = ((Yhat - self.Y) * self.mask).ravel()
        J *= self.mask[:, :, None]
        return r, J.reshape(N1 * ny, ntheta)


def _shooting(model: RCModel, grid: Grid, free_idx, p_ref, fixed_x0: dict[int, float], sq: int):
    nx, N = len(model.states), len(grid.index) - 1
    nu = len(model.controls)
    p_sym, Phi, Gam = _discrete_sx(model, grid.dt, sq)
    s = model._sym
    out_idx = [model.outputs.index(o) for o in grid.outputs]
    Ysel = s["y"][out_idx]
    zero = [ca.DM.zeros(s["x"].shape), ca.DM.zeros(s["u"].shape), ca.DM.zeros(s["d"].shape)]
    mats = [ca.jacobian(Ysel, v) for v in (s["x"], s["u"], s["d"])]
    mats = ca.substitute(mats, [s["x"], s["u"], s["d"]], zero)
    nz = len(free_idx)
    z = ca.SX.sym("z", nz)
    pfull = ca.SX(model.p)
    for j, i in enumerate(free_idx):
        pfull[i] = p_ref[j] * ca.exp(z[j])
    lifted = ca.substitute([Phi, Gam, *mats], [p_sym], [pfull])
    derivs = [ca.jacobian(ca.vec(m), z) for m in (lifted[0], lifted[1], *lifted[2:])]
    lift = ca.Function("lift", [z], lifted + derivs)
    # residuals only (for line searches): casadi simulation with mapaccum
    nw = Gam.shape[1]
    xs, ws = ca.SX.sym("x", nx), ca.SX.sym("w", nw)
    ph, gm = ca.SX.sym("phi", nx, nx), ca.SX.sym("gam", nx, nw)
    step = ca.Function("step", [xs, ws, ph, gm], [ca.mtimes(ph, xs) + ca.mtimes(gm, ws)])
    acc = step.mapaccum("acc", N)
    free_x0 = [i for i in range(nx) if i not in fixed_x0]
    theta = ca.MX.sym("theta", nz + len(free_x0))
    x0 = ca.MX(ca.DM([fixed_x0.get(i, 0.0) for i in range(nx)]))
    for j, i in enumerate(free_x0):
        x0[i] = theta[nz + j]
    lift_mx = ca.Function("lift_values", [z], lifted)
    Phi_m, Gam_m, C, Du, Fd = lift_mx(theta[:nz])
    W = ca.DM(np.hstack([grid.U, grid.D]).T)
    Xn = acc(x0, W[:, :N], ca.repmat(Phi_m, 1, N), ca.repmat(Gam_m, 1, N))
    X = ca.horzcat(x0, Xn)
    Yhat = ca.mtimes(C, X) + ca.mtimes(Du, W[:nu, :]) + ca.mtimes(Fd, W[nu:, :])
    R = (Yhat - ca.DM(grid.Y.T)) * ca.DM(grid.mask.T)
    res = ca.Function("residuals", [theta], [ca.vec(R)])
    return _Shooting(
        lift,
        res,
        nz,
        free_x0,
        sq,
        np.array([fixed_x0.get(i, 0.0) for i in range(nx)]),
        np.hstack([grid.U, grid.D]),
        grid.Y,
        grid.mask,
        nu,
    )


def _levenberg_marquardt(prob: _Shooting, theta0, lb, ub, max_iter: int, tol: float = 1e-12):
    """Projected Levenberg-Marquardt (Marquardt's diagonal scaling) within box bounds.

    Variables on a bound whose gradient points outwards are held there (active set). Stops when
    the relative cost decrease and the scaled step are both below ``tol``, or after ``max_iter``
    Jacobian evaluations. Returns ``(theta, cost, J, n_jac, status)`` with status 1 converged,
    0 stopped at ``max_iter``; cost = 0.5 |r|^2.
    """
    theta = np.clip(np.asarray(theta0, float), lb, ub)
    r, J = prob(theta)
    cost = 0.5 * float(r @ r)
    lam, n_jac, status = 1e-3, 1, 0
    while n_jac < max_iter:
        g = J.T @ r
        H = J.T @ J
        free = ~(((theta <= lb) & (g > 0)) | ((theta >= ub) & (g < 0)))
        if not free.any():
            status = 1  # every variable pinned on a bound
            break
        Hf, gf = H[np.ix_(free, free)], g[free]
        dg = np.maximum(np.diag(Hf), 1e-12 * max(np.max(np.diag(Hf)), 1e-300))
        improved = False
        for _ in range(30):
            try:
                step = np.linalg.solve(Hf + lam * np.diag(dg), -gf)
            except np.linalg.LinAlgError:
                lam *= 10.0
                continue
            trial = theta.copy()
            trial[free] = np.clip(theta[free] + step, lb[free], ub[free])
            r_new = prob.residuals(trial)
            c_new = 0.5 * float(r_new @ r_new)
            if np.isfinite(c_new) and c_new < cost:
                dx = np.sqrt(np.sum(dg * (trial[free] - theta[free]) ** 2) / max(cost, 1e-300))
                rel = (cost - c_new) / max(cost, 1e-300)
                theta, cost = trial, c_new
                lam = max(lam / 3.0, 1e-12)
                improved = True
                break
            lam *= 4.0
        if not improved:
            status = 1  # no descent direction left: a (local) minimum to working precision
            break
        r, J = prob(theta)
        n_jac += 1
        if (rel < tol and dx < 1e-6) or cost < 1e-30:
            status = 1
            break
    return theta, cost, J, n_jac, status


def _x0_guess(model: RCModel, grid: Grid, x0: dict[str, float]) -> np.ndarray:
    """Start from given values, else the measurement of the state, else the zone's air temperature,
    else the mean of the measured temperatures at the first time."""
    first = {o: grid.Y[0, j] for j, o in enumerate(grid.outputs) if grid.mask[0, j] > 0}
    temps = [v for o, v in first.items() if o.startswith("T")]
    mean = float(np.mean(temps)) if temps else 293.15
    out = []
    for s in model.states:
        zone = s.split("_", 1)[1] if "_" in s else None
        if s in x0:
            out.append(float(x0[s]))
        elif s in first:
            out.append(first[s])
        elif zone and f"TZon_{zone}" in first:
            out.append(first[f"TZon_{zone}"])
        else:
            out.append(mean)
    return np.array(out)


def _diagnose(model, free_idx, z, lbz, ubz, J, resid, nobs) -> tuple[np.ndarray, list[str]]:
    """Variances of the free parameters [unit^2] and warnings (bounds, identifiability)."""
    names = [model.parameters.index[i] for i in free_idx]
    notes: list[str] = []
    nf = len(free_idx)
    at_lo = z - lbz < 1e-3
    at_hi = ubz - z < 1e-3
    for j, name in enumerate(names):
        if at_lo[j] or at_hi[j]:
            which = "lower" if at_lo[j] else "upper"
            notes.append(
                f"parameter '{name}' hit its {which} bound; widen the bound if it is physical, "
                "or give data that excites it (heater steps, a wider outdoor temperature swing, "
                "sunny days for solar apertures)"
            )
    var_p = np.full(nf, np.nan)
    active = ~(at_lo | at_hi)
    cols = np.concatenate([active, np.ones(J.shape[1] - nf, dtype=bool)])
    Ja = J[:, cols]
    dof = max(nobs - Ja.shape[1], 1)
    sigma2 = float(resid @ resid) / dof
    _, sv, Vt = np.linalg.svd(Ja, full_matrices=False)
    if sv.size and sv[-1] <= 1e-10 * sv[0]:
        weak = np.argsort(-np.abs(Vt[-1]))[:3]
        act_names = [n for n, a in zip(names, active, strict=True) if a]
        labels = [act_names[i] if i < len(act_names) else f"x0[{i - len(act_names)}]" for i in weak]
        notes.append(
            "the data cannot tell these apart (unidentifiable): "
            + ", ".join(labels)
            + "; fix some of them or use richer data (heater excitation, several days)"
        )
        return var_p, notes
    cov = (Vt.T / sv**2) @ Vt * sigma2
    rel = np.sqrt(np.clip(np.diag(cov)[: int(active.sum())], 0, None))  # std of log p
    p = np.asarray(model.p)[free_idx][active]
    var_p[active] = (rel * p) ** 2
    poor = [n for n, r in zip(np.array(names)[active], rel, strict=True) if r > 0.5]
    if poor and sigma2 > 0:
        notes.append(
            "poorly identifiable (relative standard error above 50 %): "
            + ", ".join(poor)
            + "; their values are guesses the data barely constrain"
        )
    return var_p, notes


def estimate(
    model: RCModel,
    measurements: pd.DataFrame,
    exogenous: pd.DataFrame,
    period,
    outputs,
    controls: pd.DataFrame | None = None,
    *,
    x0: dict[str, float] | None = None,
    n_starts: int = 1,
    seed: int = 0,
    max_iter: int = 300,
    max_rmse: float = 2.0,
    progress: Callable[[float, str], None] | None = None,
) -> EstimationResult:
    """Fit the free parameters and the initial states of ``model`` to measured outputs.

    measurements: measured outputs (e.g. ``TZon_<z>`` [K]) on a uniform UTC grid, NaN where
    missing; exogenous: the model's disturbances (interpolated linearly onto that grid if
    needed); period: ``(start, end)`` of the training data; outputs: which outputs to fit;
    controls: the applied controls (else taken from ``measurements`` or ``exogenous``); x0:
    initial states to hold fixed [K] (the others are estimated); n_starts: number of starts
    (> 1: Latin hypercube over the log-bounds, best kept); seed: of the Latin hypercube;
    max_iter: Gauss-Newton iterations per start; max_rmse: a temperature output fitted worse
    than this [K] raises (wrong units or mismatched data); progress: ``progress(fraction,
    message)`` after each start.

    Raises :class:`EstimationError` if no start gives a finite fit or the best fit misses a
    temperature by more than ``max_rmse``. Warns with :class:`EstimationWarning` (and lists the
    sentences in ``.warnings``) when the fit did not converge, parameters hit their bounds or
    the data cannot identify them.
    """
    t0 = time.perf_counter()
    report = progress or (lambda f, m: None)
    outputs = list(outputs)
    grid = grid_for(model, measurements, exogenous, period, outputs, controls)
    table = model.parameters
    free_idx = [i for i, n in enumerate(table.index) if table.at[n, "Free"]]
    if not free_idx:
        raise EstimationError("no free parameter to estimate; mark some parameters Free")
    lo = table["Minimum"].to_numpy()[free_idx]
    hi = table["Maximum"].to_numpy()[free_idx]
    bad = [table.index[i] for i, a, b in zip(free_idx, lo, hi, strict=True) if not 0 < a < b]
    if bad:
        raise EstimationError(
            f"free parameters {bad} need bounds 0 < Minimum < Maximum (they are fitted in log "
            "scale)"
        )
    p_ref = table["Value"].to_numpy()[free_idx].copy()
    x0 = dict(x0 or {})
    unknown = [k for k in x0 if k not in model.states]
    if unknown:
        raise EstimationError(f"x0 names unknown states {unknown}; states are {model.states}")
    fixed = {model.states.index(k): float(v) for k, v in x0.items()}
    x0_guess = _x0_guess(model, grid, x0)
    lbz, ubz = np.log(lo / p_ref), np.log(hi / p_ref)
    starts = [np.zeros(len(free_idx))]
    if n_starts > 1:
        lhs = qmc.LatinHypercube(d=len(free_idx), seed=seed).random(n_starts - 1)
        starts += list(lbz + lhs * (ubz - lbz))

    def pfull(z):
        p = model.p.copy()
        p[free_idx] = np.clip(p_ref * np.exp(z), lo, hi)
        return p

    sq = max(_squarings(model, grid.dt, pfull(zs)) for zs in starts)
    report(
        0.0, f"building the estimation problem ({len(grid.index)} samples, {len(starts)} starts)"
    )
    prob = _shooting(model, grid, free_idx, p_ref, fixed, sq)
    fx = prob.free_x0
    lb = np.concatenate([lbz, np.full(len(fx), 150.0)])
    ub = np.concatenate([ubz, np.full(len(fx), 450.0)])
    nobs = max(float(grid.mask.sum()), 1.0)
    best, objectives, iters, statuses = None, [], 0, []
    for k, zs in enumerate(starts):
        theta0 = np.clip(np.concatenate([zs, x0_guess[fx]]), lb, ub)
        for _attempt in range(3):
            theta, cost, J, n_jac, code = _levenberg_marquardt(prob, theta0, lb, ub, max_iter)
            iters += n_jac
            z = theta[: prob.nz]
            accurate = _scaled_norm_ok(model, grid.dt, pfull(z), prob.squarings)
            if accurate:
                break
            prob = _shooting(
                model, grid, free_idx, p_ref, fixed, _squarings(model, grid.dt, pfull(z))
            )
            theta0 = theta
        status = _STATUS[code]
        statuses.append(status)
        obj = float(2.0 * cost / nobs)
        ok = np.isfinite(obj)
        objectives.append(obj if ok else float("nan"))
        if ok and (best is None or obj < best[0]):
            best = (obj, theta.copy(), status, J, accurate)
        report((k + 1) / len(starts), f"start {k + 1} of {len(starts)}: {status}, MSE {obj:.3g}")
    if best is None:
        raise EstimationError(
            f"the estimation did not converge from any of {len(starts)} starts "
            f"({sorted(set(statuses))}); check that the measurements and inputs belong together "
            "and are in base units (K, W), or try more starts"
        )
    obj, theta, status, J, accurate = best
    z = theta[: prob.nz]
    p_hat = pfull(z)
    fitted = model.with_parameters({table.index[i]: p_hat[i] for i in free_idx})
    x0_hat = x0_guess.copy()
    x0_hat[fx] = theta[prob.nz :]
    Xsim, _ = simulate_arrays(fitted, np.full(len(grid.index) - 1, grid.dt), grid.U, grid.D, x0_hat)
    out_idx = [model.outputs.index(o) for o in grid.outputs]
    _, _, _, Cm, Dm, Fm = fitted.linear()
    Ysim = (Xsim @ Cm.T + grid.U @ Dm.T + grid.D @ Fm.T)[:, out_idx]
    resid = np.where(grid.mask > 0, grid.Y - Ysim, np.nan)
    residuals = pd.DataFrame(resid, index=grid.index, columns=list(grid.outputs))
    rmse = {o: float(np.sqrt(np.nanmean(resid[:, j] ** 2))) for j, o in enumerate(grid.outputs)}
    bad_fit = {o: v for o, v in rmse.items() if o.startswith("T") and v > max_rmse}
    if bad_fit:
        worst = max(bad_fit, key=bad_fit.get)
        level = float(np.nanmean(np.where(grid.mask > 0, grid.Y, np.nan)[:, outputs.index(worst)]))
        raise EstimationError(
            f"the best fit misses {worst} by {bad_fit[worst]:.2f} K RMSE (limit {max_rmse:g} K); "
            f"the measurements average {level:.2f}, expected kelvin (about 290): check the unit, "
            "the column mapping, that the controls and weather belong to these measurements, "
            "or pick a richer template"
        )
    rvec = np.nan_to_num(resid).ravel()
    var_p, notes = _diagnose(fitted, free_idx, z, lbz, ubz, np.asarray(J), rvec, int(nobs))
    if not accurate:
        notes.insert(
            0,
            "the fitted model is much faster than the sampling step allows to discretise "
            "accurately; its fastest time constant is below the data's step: use finer data",
        )
    if status == _STATUS[0]:
        notes.insert(
            0,
            f"the fit stopped after {max_iter} iterations without converging; the data may not "
            "identify every parameter (see below) or the guesses are far off: raise max_iter, "
            "use n_starts > 1, or fix some parameters",
        )
    new_table = fitted.parameters.copy()
    new_table["Covariance"] = np.nan
    col = new_table.columns.get_loc("Covariance")
    for j, i in enumerate(free_idx):
        new_table.iloc[i, col] = var_p[j]
    fitted = fitted.with_table(new_table)
    for note in notes:
        warnings.warn(note, EstimationWarning, stacklevel=2)
    return EstimationResult(
        model=fitted,
        parameters=fitted.parameters,
        x0=dict(zip(model.states, map(float, x0_hat), strict=True)),
        x_end=dict(zip(model.states, map(float, Xsim[-1]), strict=True)),
        residuals=residuals,
        rmse=rmse,
        objective=obj,
        iterations=iters,
        time_s=time.perf_counter() - t0,
        status=status,
        warnings=notes,
        starts=objectives,
        predicted=pd.DataFrame(Ysim, index=grid.index, columns=list(grid.outputs)),
    )
