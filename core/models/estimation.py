"""Parameter and initial-state estimation of RC models (multiple shooting, IPOPT via casadi).

Method
------
Decision variables: the free parameters in log scale ``z = log(p / p_guess)`` (bounded by the
log of their bounds) and the states at every grid time ``x_0 .. x_N`` [K]. The continuity
constraints ``x_k+1 = Phi(p) x_k + Gamma(p) w_k`` use the zero-order-hold discretisation of the
linear model, computed symbolically by scaling and squaring a degree-8 Taylor series of the
augmented matrix exponential (truncation error below 1e-10 relative while ``|A dt| / 2^s <=
0.5``; ``s`` is re-chosen and the fit repeated if the solution leaves that range). The objective
is the mean squared output error over the training period. The states are initialised by a
simulation with the guessed parameters, with measured states replaced by their measurements
(multiple shooting initialised by simulation), which converges from poor guesses. IPOPT gets
exact derivatives (casadi SX, ``expand=True``). A global option runs several starts (Latin
hypercube over the log-bounds, the first start being the guess) and keeps the best.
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
class _Problem:
    solver: ca.Function
    nz: int
    nx: int
    N: int
    lbx: np.ndarray
    ubx: np.ndarray
    squarings: int
    lift: ca.Function
    nl: int

    def start(self, z: np.ndarray, X: np.ndarray) -> np.ndarray:
        """Initial decision vector from log-parameters ``z`` and states ``X`` (N+1, nx)."""
        return np.concatenate([z, np.array(self.lift(z).full()).ravel(), X.ravel()])

    def split(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return w[: self.nz], w[self.nz + self.nl :].reshape(self.N + 1, self.nx)


def _build(model: RCModel, grid: Grid, free_idx, p_ref, fixed_x0: dict[int, float], sq: int):
    """The NLP, lifted: the entries of ``Phi`` and ``Gamma`` are decision variables tied to the
    parameters by a few (N-independent) constraints, so the N continuity constraints are bilinear
    and the exact Hessian stays cheap to build."""
    nx, N = len(model.states), len(grid.index) - 1
    p_sym, Phi, Gam = _discrete_sx(model, grid.dt, sq)
    nz = len(free_idx)
    z = ca.SX.sym("z", nz)
    pfull = ca.SX(model.p)
    for j, i in enumerate(free_idx):
        pfull[i] = p_ref[j] * ca.exp(z[j])
    Phi, Gam = ca.substitute([Phi, Gam], [p_sym], [pfull])
    nw = Gam.shape[1]
    phi = ca.SX.sym("phi", nx, nx)
    gam = ca.SX.sym("gam", nx, nw)
    X = ca.SX.sym("X", nx, N + 1)
    W = ca.SX.sym("W", nw, N + 1)  # [u; d] at every grid time (parameter)
    Ym = ca.SX.sym("Y", len(grid.outputs), N + 1)
    Mk = ca.SX.sym("M", len(grid.outputs), N + 1)
    g_lift = ca.veccat(phi - Phi, gam - Gam)
    g_dyn = X[:, 1:] - (ca.mtimes(phi, X[:, :-1]) + ca.mtimes(gam, W[:, :-1]))
    s = model._sym
    nu = len(model.controls)
    out_idx = [model.outputs.index(o) for o in grid.outputs]
    Ysel = s["y"][out_idx]
    C, Du, Fd = (ca.jacobian(Ysel, v) for v in (s["x"], s["u"], s["d"]))
    zero = [ca.DM.zeros(s["x"].shape), ca.DM.zeros(s["u"].shape), ca.DM.zeros(s["d"].shape)]
    C, Du, Fd = ca.substitute([C, Du, Fd], [s["x"], s["u"], s["d"]], zero)
    C, Du, Fd = ca.substitute([C, Du, Fd], [s["p"]], [pfull])
    Yhat = ca.mtimes(C, X) + ca.mtimes(Du, W[:nu, :]) + ca.mtimes(Fd, W[nu:, :])
    R = (Yhat - Ym) * Mk
    nobs = max(float(grid.mask.sum()), 1.0)
    nlp = {
        "x": ca.veccat(z, phi, gam, X),
        "f": ca.sumsqr(R) / nobs,
        "g": ca.veccat(g_lift, g_dyn),
        "p": ca.veccat(W, Ym, Mk),
    }
    opts = {
        "expand": True,
        "print_time": False,
        "ipopt": {
            "print_level": 0,
            "sb": "yes",
            "tol": 1e-12,
            "acceptable_tol": 1e-8,
            "max_iter": 300,
            "mu_strategy": "adaptive",
        },
    }
    solver = ca.nlpsol("rc_estimation", "ipopt", nlp, opts)
    lift = ca.Function("lift", [z], [ca.veccat(Phi, Gam)])
    lo = model.parameters["Minimum"].to_numpy()[free_idx]
    hi = model.parameters["Maximum"].to_numpy()[free_idx]
    lbz, ubz = np.log(lo / p_ref), np.log(hi / p_ref)
    nl = nx * (nx + nw)
    lbX = np.full((nx, N + 1), 150.0)
    ubX = np.full((nx, N + 1), 450.0)
    for i, v in fixed_x0.items():
        lbX[i, 0] = ubX[i, 0] = v
    lbx = np.concatenate([lbz, np.full(nl, -np.inf), lbX.ravel(order="F")])
    ubx = np.concatenate([ubz, np.full(nl, np.inf), ubX.ravel(order="F")])
    return _Problem(solver, nz, nx, N, lbx, ubx, sq, lift, nl)


def _initial_states(model: RCModel, grid: Grid, p: np.ndarray, x0_guess: np.ndarray):
    X, _ = simulate_arrays(
        model, np.full(len(grid.index) - 1, grid.dt), grid.U, grid.D, x0_guess, p
    )
    for j, o in enumerate(grid.outputs):
        if o in model.states:
            i = model.states.index(o)
            X[:, i] = np.where(grid.mask[:, j] > 0, grid.Y[:, j], X[:, i])
    return X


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


def _sensitivities(model: RCModel, grid: Grid, p: np.ndarray, free_idx, x0: np.ndarray):
    """Jacobian of the simulated outputs wrt ``[log p_free, x0]`` (rows: masked observations)."""
    s = model._sym
    nx = len(model.states)
    out_idx = [model.outputs.index(o) for o in grid.outputs]
    Ysel = s["y"][out_idx]
    zero = [ca.DM.zeros(s["x"].shape), ca.DM.zeros(s["u"].shape), ca.DM.zeros(s["d"].shape)]
    xs, us, ds = s["x"], s["u"], s["d"]
    mats = [ca.jacobian(s["xdot"], v) for v in (xs, us, ds)]
    mats += [ca.jacobian(Ysel, v) for v in (xs, us, ds)]
    mats = ca.substitute(mats, [xs, us, ds], zero)
    jacs = [ca.jacobian(ca.vec(m), s["p"]) for m in mats]
    fun = ca.Function("mats", [s["p"]], mats + jacs)
    res = [np.array(v.full()) for v in fun(p)]
    A, B, E, C, _, _ = res[:6]
    dmats = res[6:]
    # dM/dlog p_i = p_i dM/dp_i, reshaped to (nfree, rows, cols) (casadi vec is column-major)
    d = []
    for m, jm in zip(res[:6], dmats, strict=True):
        cols = jm[:, free_idx] * p[free_idx]
        d.append(cols.T.reshape(len(free_idx), m.shape[1], m.shape[0]).transpose(0, 2, 1))
    dA, dB, dE, dC, dDu, dFd = d
    W = np.hstack([grid.U, grid.D])
    BE = np.hstack([B, E])
    dBE = np.concatenate([dB, dE], axis=2)
    # sensitivities of the exact ZOH map by differentiating the augmented exponential
    from scipy.linalg import expm

    n, m = nx, BE.shape[1]
    nf = len(free_idx)
    big = np.zeros((2 * (n + m), 2 * (n + m)))
    Phi_s, Gam_s = np.empty((nf, n, n)), np.empty((nf, n, m))
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * grid.dt, BE * grid.dt
    for j in range(nf):
        dM = np.zeros_like(M)
        dM[:n, :n], dM[:n, n:] = dA[j] * grid.dt, dBE[j] * grid.dt
        big[: n + m, : n + m] = M
        big[n + m :, n + m :] = M
        big[: n + m, n + m :] = dM
        e = expm(big)
        Phi_s[j], Gam_s[j] = e[:n, n + m : 2 * n + m], e[:n, 2 * n + m :]
    e = expm(M)
    Phi, Gam = e[:n, :n], e[:n, n:]
    N = len(grid.index) - 1
    S = np.zeros((nx, nf + nx))
    S[:, nf:] = np.eye(nx)
    x = x0.copy()
    rows = []
    for k in range(N + 1):
        u, dd = grid.U[k], grid.D[k]
        Jy = C @ S
        Jy[:, :nf] += (
            np.einsum("jab,b->aj", dC, x)
            + np.einsum("jab,b->aj", dDu, u)
            + np.einsum("jab,b->aj", dFd, dd)
        )
        rows.append(Jy * grid.mask[k][:, None])
        if k < N:
            w = W[k]
            Snew = Phi @ S
            Snew[:, :nf] += np.einsum("jab,b->aj", Phi_s, x) + np.einsum("jab,b->aj", Gam_s, w)
            S = Snew
            x = Phi @ x + Gam @ w
    return np.vstack(rows)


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
    progress: Callable[[float, str], None] | None = None,
) -> EstimationResult:
    """Fit the free parameters and the initial states of ``model`` to measured outputs.

    measurements: measured outputs (e.g. ``TZon_<z>`` [K]) on a uniform UTC grid; exogenous:
    the model's disturbances (interpolated onto that grid if needed); period: ``(start, end)``
    of the training data; outputs: which outputs to fit; controls: the applied controls (else
    from ``measurements`` or ``exogenous``); x0: initial states to hold fixed [K] (the others are
    estimated); n_starts: number of starts (> 1: Latin hypercube over the log-bounds, best kept);
    progress: ``progress(fraction, message)``.

    Raises :class:`EstimationError` if IPOPT fails on every start. Warns with
    :class:`EstimationWarning` (and lists the sentences in ``.warnings``) when parameters hit
    their bounds or the data cannot identify them.
    """
    t0 = time.perf_counter()
    report = progress or (lambda f, m: None)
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
    fixed = {model.states.index(k): float(v) for k, v in x0.items()}
    x0_guess = _x0_guess(model, grid, x0)
    starts = [np.zeros(len(free_idx))]
    if n_starts > 1:
        lhs = qmc.LatinHypercube(d=len(free_idx), seed=seed).random(n_starts - 1)
        starts += list(np.log(lo / p_ref) + lhs * np.log(hi / lo))

    def pfull(z):
        p = model.p.copy()
        p[free_idx] = p_ref * np.exp(z)
        return p

    sq = max(_squarings(model, grid.dt, pfull(zs)) for zs in starts)
    report(
        0.0, f"building the estimation problem ({len(grid.index)} samples, {len(starts)} starts)"
    )
    prob = _build(model, grid, free_idx, p_ref, fixed, sq)
    W = np.hstack([grid.U, grid.D]).T
    par = np.concatenate(
        [W.ravel(order="F"), grid.Y.T.ravel(order="F"), grid.mask.T.ravel(order="F")]
    )
    best, objectives, iters, statuses = None, [], 0, []
    for k, zs in enumerate(starts):
        attempt = 0
        z_start, X_start = zs, _initial_states(model, grid, pfull(zs), x0_guess)
        while True:
            w0 = prob.start(z_start, X_start)
            sol = prob.solver(x0=w0, lbx=prob.lbx, ubx=prob.ubx, lbg=0, ubg=0, p=par)
            stats = prob.solver.stats()
            iters += int(stats.get("iter_count", 0))
            z, Xz = prob.split(np.array(sol["x"].full()).ravel())
            if _scaled_norm_ok(model, grid.dt, pfull(z), prob.squarings) or attempt >= 2:
                break
            attempt += 1
            prob = _build(model, grid, free_idx, p_ref, fixed, _squarings(model, grid.dt, pfull(z)))
            z_start = z
            X_start = Xz
        status = str(stats.get("return_status", "unknown"))
        statuses.append(status)
        obj = float(sol["f"])
        ok = stats.get("success", False) or status in ("Solved_To_Acceptable_Level",)
        objectives.append(obj if ok else float("nan"))
        if ok and (best is None or obj < best[0]):
            best = (obj, z, Xz, status)
        report((k + 1) / len(starts), f"start {k + 1} of {len(starts)}: {status}, MSE {obj:.3g}")
    if best is None:
        raise EstimationError(
            f"the estimation did not converge from any of {len(starts)} starts (IPOPT: "
            f"{sorted(set(statuses))}); check that the measurements and inputs belong together "
            "and are in base units (K, W), or try more starts"
        )
    obj, z, Xs, status = best
    p_hat = pfull(z)
    fitted = model.with_parameters({table.index[i]: p_hat[i] for i in free_idx})
    x0_hat = Xs[0].copy()
    Xsim, Ysim = simulate_arrays(fitted, np.full(prob.N, grid.dt), grid.U, grid.D, x0_hat)
    out_idx = [model.outputs.index(o) for o in grid.outputs]
    _, _, _, Cm, Dm, Fm = fitted.linear()
    Ysim = (Xsim @ Cm.T + grid.U @ Dm.T + grid.D @ Fm.T)[:, out_idx]
    resid = np.where(grid.mask > 0, grid.Y - Ysim, np.nan)
    residuals = pd.DataFrame(resid, index=grid.index, columns=list(grid.outputs))
    rmse = {o: float(np.sqrt(np.nanmean(resid[:, j] ** 2))) for j, o in enumerate(grid.outputs)}
    lbz, ubz = prob.lbx[: prob.nz], prob.ubx[: prob.nz]
    J = _sensitivities(fitted, grid, p_hat, free_idx, x0_hat)
    rvec = np.nan_to_num(resid).ravel()
    var_p, notes = _diagnose(fitted, free_idx, z, lbz, ubz, J, rvec, int(grid.mask.sum()))
    new_table = fitted.parameters.copy()
    new_table["Covariance"] = np.nan
    for j, i in enumerate(free_idx):
        new_table.iloc[i, new_table.columns.get_loc("Covariance")] = var_p[j]
    fitted = fitted.with_table(new_table)
    for note in notes:
        warnings.warn(note, EstimationWarning, stacklevel=2)
    predicted = pd.DataFrame(Ysim, index=grid.index, columns=list(grid.outputs))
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
        predicted=predicted,
    )
