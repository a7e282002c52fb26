"""Parameter and initial-state estimation of RC models.

Method
------
Single shooting with exact derivatives (:mod:`core.models._shooting`): the unknowns are the free
parameters in log scale ``z = log(p / p_guess)`` (bounded by the log of their bounds) and the
unknown initial state of every data segment [K]. The model is simulated with its exact
first-order-hold discretisation (controls held, weather and gains linear between samples,
:meth:`RCModel.discretize_foh`); the discretised matrices and their parameter derivatives come
numerically from the modal form of the network (matrix functions and their Frechet derivatives
by divided differences), and the forward sensitivities run as vectorised first-order filters.
``scipy.optimize.least_squares`` (trust-region reflective, our exact Jacobian, Jacobian-scaled
variables) minimises the squared output errors (or a robust loss), optionally with a Gaussian
prior toward the template's values; on long records, where its SVD of the whole Jacobian at
every step dominates, our projected Levenberg-Marquardt on the normal equations (Marquardt
scaling, active set on the bounds) does instead.

Gaps in the measurements cut the data into segments, each with its own initial state. Several
starts (Latin hypercube over the log-bounds; the first start is the guess) are judged by how
well they predict a held-out tail of the training period, not by their training error; the
start kept is then refitted on the whole period. The Jacobian at the solution gives the
parameter covariance and the identifiability diagnostics.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.stats import qmc
from threadpoolctl import threadpool_limits

from core.errors import EstimationError
from core.models._data import Grid, segments_for
from core.models._diagnostics import diagnose
from core.models._shooting import Shooting
from core.models.rcmodel import RCModel

_STATUS = {0: "maximum number of iterations reached", 1: "converged"}
_TRF_WORK = 5e7  # solver="auto": TRF up to this many rows x unknowns^2, our LM beyond
_COARSE = 5.0  # warn when the step exceeds this many fastest time constants
_LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")


class EstimationWarning(UserWarning):
    """A fit that finished but should not be trusted as is (bounds hit, poorly identifiable)."""


@dataclass(frozen=True, eq=False)
class EstimationResult:
    """Outcome of :func:`estimate`.

    model: the fitted model; parameters: its table with ``Covariance`` (variance [unit^2]) filled
    for the free parameters; x0 / x_end: states at the start of the first segment / end of the
    last one [K]; residuals: measured minus simulated outputs [output units] (NaN where not
    measured); rmse: per output [output units]; objective: mean squared error of the final fit;
    iterations: Jacobian evaluations over all starts; time_s [s]; status ("converged" or
    "maximum number of iterations reached"); warnings: plain sentences; starts: training MSE
    of every start; holdout: RMSE of every start on the held-out tail (empty without one);
    start: the start kept; segments: ``(start, end)`` of each fitted segment; x0_segments:
    initial state of each segment; notes: plain sentences on what the fit did (segments,
    hold-out, solver).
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
    holdout: list[float] = field(default_factory=list)
    start: int = 0
    segments: list[tuple[pd.Timestamp, pd.Timestamp]] = field(default_factory=list)
    x0_segments: list[dict[str, float]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def to_frame(self) -> pd.DataFrame:
        return self.parameters


class _Penalised:
    """The shooting residuals with prior rows ``w_j z_j`` appended (a Gaussian prior on
    ``log(p_j / p_template)`` with weight ``w_j = noise / sd_j``)."""

    def __init__(self, prob: Shooting, weights: np.ndarray) -> None:
        self.prob = prob
        self.w = weights
        self.rows = np.flatnonzero(weights > 0)

    def _prior(self, theta):
        return self.w[self.rows] * theta[self.rows]

    def residuals(self, theta):
        return np.concatenate([self.prob.residuals(theta), self._prior(theta)])

    def __call__(self, theta):
        r, J = self.prob(theta)
        Jp = np.zeros((len(self.rows), J.shape[1]))
        Jp[np.arange(len(self.rows)), self.rows] = self.w[self.rows]
        return np.concatenate([r, self._prior(theta)]), np.vstack([J, Jp])

    def jacobian(self, theta):
        return self(theta)[1]


def _levenberg_marquardt(prob, theta0, lb, ub, max_iter: int, tol: float = 1e-12):
    """Projected Levenberg-Marquardt (Marquardt's diagonal scaling) within box bounds.

    Variables on a bound whose gradient points outwards are held there (active set). Stops when
    the relative cost decrease and the scaled step are both below ``tol``, when the RMSE falls
    below 1e-9 (exact data), or after ``max_iter``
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
        # a fit within a nanokelvin RMSE (exact data) has nothing left to gain
        if (rel < tol and dx < 1e-6) or cost < 0.5e-18 * len(r):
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


def _start_points(lbz, ubz, n_starts: int, seed: int) -> list[np.ndarray]:
    starts = [np.zeros(len(lbz))]
    if n_starts > 1:
        lhs = qmc.LatinHypercube(d=len(lbz), seed=seed).random(n_starts - 1)
        starts += list(lbz + lhs * (ubz - lbz))
    return starts


def _prior_weights(model, free_idx, prior, noise: float) -> np.ndarray:
    """Weights of the prior rows per free parameter (0: no prior)."""
    names = [model.parameters.index[i] for i in free_idx]
    if prior is None:
        return np.zeros(len(names))
    if isinstance(prior, Mapping):
        unknown = [k for k in prior if k not in names]
        if unknown:
            raise EstimationError(f"prior names {unknown}, which are not free parameters {names}")
        sd = np.array([float(prior.get(n, np.inf)) for n in names])
    else:
        sd = np.full(len(names), float(prior))
    if np.any(sd <= 0):
        raise EstimationError("prior standard deviations must be > 0 (in log scale, e.g. 0.5)")
    return np.where(np.isfinite(sd), float(noise) / sd, 0.0)


class _Ticking:
    """``prob`` whose Jacobian evaluations (one per iteration of either solver) call
    ``tick(n)`` with the count so far, for progress on long fits."""

    def __init__(self, prob, tick: Callable[[int], None]) -> None:
        self._prob, self._tick, self._n = prob, tick, 0

    def __getattr__(self, name):
        return getattr(self._prob, name)

    def residuals(self, theta):
        return self._prob.residuals(theta)

    def jacobian(self, theta):
        self._n += 1
        self._tick(self._n)
        return self._prob.jacobian(theta)

    def __call__(self, theta):
        self._n += 1
        self._tick(self._n)
        return self._prob(theta)


def _solve(prob, theta0, lb, ub, max_iter: int, solver: str, loss: str, f_scale: float,
           tick: Callable[[int], None] | None = None):  # fmt: skip
    """Minimise ``0.5 |r|^2`` (or the robust loss) within bounds: ``(theta, n_jac, code)``;
    ``tick(n)`` is called at the ``n``-th iteration."""
    if tick is not None:
        prob = _Ticking(prob, tick)
    if solver == "lm":
        theta, _, _, n_jac, code = _levenberg_marquardt(prob, theta0, lb, ub, max_iter)
        return theta, n_jac, code
    sol = least_squares(
        prob.residuals,
        theta0,
        jac=prob.jacobian,
        bounds=(lb, ub),
        method="trf",
        x_scale="jac",
        loss=loss,
        f_scale=f_scale,
        ftol=1e-12,
        xtol=1e-12,
        gtol=1e-12,
        max_nfev=max_iter,
    )
    return sol.x, int(sol.njev or 0), 1 if sol.status > 0 else 0


PROGRESS_EVERY = 1.0
"""[s] least time between two progress reports of the iterations of one fit."""


def _ticker(report, k: int, n_starts: int, max_iter: int):
    """A ``tick(n)`` that reports iteration ``n`` of start ``k`` at most every
    :data:`PROGRESS_EVERY` seconds."""
    last = [time.perf_counter()]

    def tick(n: int) -> None:
        now = time.perf_counter()
        if now - last[0] >= PROGRESS_EVERY:
            last[0] = now
            report((k + min(n / max_iter, 1.0)) / n_starts,
                   f"start {k + 1} of {n_starts}: iteration {n} (at most {max_iter})")  # fmt: skip

    return tick


def _holdout_time(grids: list[Grid], holdout) -> pd.Timestamp | None:
    if holdout is None:
        return None
    t0, t1 = grids[0].index[0], grids[-1].index[-1]
    if isinstance(holdout, int | float):
        if not 0 < float(holdout) < 1:
            raise EstimationError(f"holdout must be a fraction in (0, 1), found {holdout}")
        return t1 - (t1 - t0) * float(holdout)
    return t1 - pd.Timedelta(holdout)


def _head(grid: Grid, t: pd.Timestamp) -> Grid | None:
    keep = grid.index < t
    if keep.sum() < 3 or grid.mask[keep].sum() < 3:
        return None
    n = int(keep.sum())
    return Grid(grid.index[:n], grid.dt, grid.U[:n], grid.D[:n], grid.Y[:n], grid.mask[:n],
                grid.outputs)


def _tail_rmse(prob: Shooting, theta, t_split) -> float:
    """RMSE over the measured values at or after ``t_split``."""
    r = prob.residuals(theta)
    sel, row = [], 0
    for g in prob.grids:
        n = len(g.index) * prob.ny
        late = np.repeat(g.index >= t_split, prob.ny) & (g.mask.ravel() > 0)
        sel.append(r[row : row + n][late])
        row += n
    e = np.concatenate(sel)
    return float(np.sqrt(np.mean(e**2))) if e.size else float("nan")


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
    loss: str = "linear",
    loss_scale: float = 0.1,
    prior: float | Mapping[str, float] | None = None,
    prior_noise: float = 0.1,
    holdout: float | str | None = "auto",
    gap: str | pd.Timedelta | None = "2h",
    solver: str = "auto",
) -> EstimationResult:
    """Fit the free parameters and the initial states of ``model`` to measured outputs.

    measurements: measured outputs (e.g. ``TZon_<z>`` [K]) on a uniform UTC grid (rows may be
    missing), NaN where missing; exogenous: the model's disturbances (interpolated linearly onto
    that grid if needed, and linear between its samples in the model); period: ``(start, end)``
    of the training data; outputs: which outputs to fit; controls: the applied controls (held
    between samples; else taken from ``measurements`` or ``exogenous``); x0: initial states to
    hold fixed [K] (the others are estimated, per segment); n_starts: number of starts (> 1:
    Latin hypercube over the log-bounds); seed: of the Latin hypercube; max_iter: Jacobian
    evaluations per start; max_rmse: a temperature output fitted worse than this [K] raises
    (wrong units or mismatched data); progress: ``progress(fraction, message)`` after each
    start.
    loss: ``"linear"`` (least squares) or a robust loss of ``scipy.optimize.least_squares``
    (``"soft_l1"``, ``"huber"``, ``"cauchy"``, ``"arctan"``) with residual scale
    ``loss_scale`` [output unit]: outliers beyond it weigh less.
    prior: standard deviation of ``log(p / p_template)`` (one number for every free parameter,
    or ``{name: sd}``; e.g. 0.7 = "within a factor 2"), pulling the fit toward the template's
    physical defaults; ``prior_noise`` [K] is the measurement noise it is weighed against.
    holdout: with several starts, the tail of the training period (a fraction, or a duration
    such as ``"12h"``; ``"auto"``: a quarter) on which each start, fitted on the rest,
    predicts; the start that predicts it best is refitted on the whole period. None: keep the
    lowest training error. gap: a stretch this long without measurements cuts the data into
    segments, each with its own initial state (None: never cut). solver: ``"trf"``
    (scipy's trust-region reflective, which factorises the whole Jacobian by SVD at every
    step), ``"lm"`` (our projected Levenberg-Marquardt on the normal equations, far cheaper per
    step on long records; linear loss only) or ``"auto"``: ``"trf"`` for a robust loss or a
    small problem (rows x unknowns^2 up to 5e7, e.g. three zones over three days), ``"lm"``
    beyond (``bench/bench_estimation.py`` measures both).

    Raises :class:`EstimationError` if no start gives a finite fit or the best fit misses a
    temperature by more than ``max_rmse``. Warns with :class:`EstimationWarning` (and lists the
    sentences in ``.warnings``) when the fit did not converge, parameters hit their bounds or
    the data cannot identify them, or the sampling is coarse against the fitted dynamics.

    The dense linear algebra here is small (a few thousand rows, tens of columns): it runs on
    one BLAS thread, which is faster than several, and much faster on a busy machine.
    """
    if getattr(model, "path", "lp") == "nlp":  # a nonlinear Modelica model (no exact FOH)
        from core.models.nonlinear import estimate_nonlinear

        return estimate_nonlinear(model, measurements, exogenous, period, outputs, controls,
                                  x0=x0, max_iter=max_iter, max_rmse=max_rmse, progress=progress)  # fmt: skip
    kw = {k: v for k, v in locals().items() if k not in ("model", "measurements", "exogenous")}
    with threadpool_limits(limits=1):
        return _estimate(model, measurements, exogenous, **kw)


def _estimate(
    model, measurements, exogenous, period, outputs, controls, *, x0, n_starts, seed, max_iter,
    max_rmse, progress, loss, loss_scale, prior, prior_noise, holdout, gap, solver,
) -> EstimationResult:
    t0 = time.perf_counter()
    report = progress or (lambda f, m: None)
    outputs = list(outputs)
    if loss not in _LOSSES:
        raise EstimationError(f"loss must be one of {_LOSSES}, found '{loss}'")
    if solver not in ("trf", "lm", "auto"):
        raise EstimationError(f"solver must be 'auto', 'trf' or 'lm', found '{solver}'")
    if solver == "lm" and loss != "linear":
        raise EstimationError("a robust loss needs solver='trf'")
    grids, notes_fit = segments_for(model, measurements, exogenous, period, outputs, controls, gap)
    if solver == "auto":
        # TRF's SVD of the whole Jacobian costs rows x unknowns^2 per step: cheap on small
        # problems (where TRF is the more robust), the bulk of the time on long records
        rows = sum(len(g.index) for g in grids) * len(outputs)
        unknowns = int(model.parameters["Free"].sum()) + len(model.states) * len(grids)
        solver = "trf" if loss != "linear" or rows * unknowns**2 <= _TRF_WORK else "lm"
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
    lbz, ubz = np.log(lo / p_ref), np.log(hi / p_ref)
    starts = _start_points(lbz, ubz, n_starts, seed)
    weights = _prior_weights(model, free_idx, prior, prior_noise)
    full = Shooting(model, grids, free_idx, p_ref, fixed)
    fx = full.free_x0
    guesses = [_x0_guess(model, g, x0)[fx] for g in grids]

    def bounds(n_seg):
        lb = np.concatenate([lbz, np.full(len(fx) * n_seg, 150.0)])
        ub = np.concatenate([ubz, np.full(len(fx) * n_seg, 450.0)])
        return lb, ub

    def problem(prob):
        padded = np.concatenate([weights, np.zeros(prob.ntheta - len(weights))])
        return _Penalised(prob, padded) if weights.any() else prob

    # with several starts, fit each on the head of the period and judge it on the tail
    t_split = _holdout_time(grids, 0.25 if holdout == "auto" else holdout)
    head = None
    if n_starts > 1 and t_split is not None:
        heads = [h for h in (_head(g, t_split) for g in grids) if h is not None]
        if heads:
            head = Shooting(model, heads, free_idx, p_ref, fixed)
            notes_fit.append(
                f"{len(starts)} starts fitted up to {t_split} and judged on how they predict "
                f"the held-out rest of the training period; the best was refitted on all of it"
            )
    fit_prob = head if head is not None else full
    lb, ub = bounds(len(fit_prob.grids))
    report(0.0, f"fitting {sum(len(g.index) for g in grids)} samples, {len(starts)} starts")
    objectives, held, thetas, iters, codes = [], [], [], 0, []
    nobs_fit = max(float(sum(g.mask.sum() for g in fit_prob.grids)), 1.0)
    for k, zs in enumerate(starts):
        theta0 = np.clip(np.concatenate([zs, *guesses[: len(fit_prob.grids)]]), lb, ub)
        try:
            theta, n_jac, code = _solve(
                problem(fit_prob), theta0, lb, ub, max_iter, solver, loss, loss_scale,
                tick=_ticker(report, k, len(starts), max_iter),
            )
            r = fit_prob.residuals(theta)
            obj = float(r @ r / nobs_fit)
        except (np.linalg.LinAlgError, ValueError, EstimationError):
            theta, n_jac, code, obj = theta0, 0, 0, float("nan")
        iters += n_jac
        codes.append(code)
        objectives.append(obj if np.isfinite(obj) else float("nan"))
        thetas.append(theta)
        if head is not None:
            th_full = np.concatenate([theta, *guesses[len(fit_prob.grids) :]])
            held.append(_tail_rmse(full, th_full, t_split) if np.isfinite(obj) else np.nan)
        msg = f"start {k + 1} of {len(starts)}: {_STATUS[code]}, MSE {obj:.3g}"
        if held:
            msg += f", held-out RMSE {held[-1]:.3g}"
        report((k + 1) / len(starts), msg)
    score = np.array(held if head is not None else objectives, dtype=float)
    if not np.isfinite(score).any():
        raise EstimationError(
            f"the estimation did not converge from any of {len(starts)} starts; check that the "
            "measurements and inputs belong together and are in base units (K, W), or try "
            "more starts"
        )
    best = int(np.nanargmin(score))
    theta, code = thetas[best], codes[best]
    if head is not None:  # refit the chosen start on the whole period
        lb, ub = bounds(len(grids))
        theta0 = np.clip(np.concatenate([theta, *guesses[len(head.grids) :]]), lb, ub)
        theta, n_jac, code = _solve(problem(full), theta0, lb, ub, max_iter, solver, loss,
                                    loss_scale)
        iters += n_jac
    return _result(
        model, full, theta, code, grids, free_idx, lbz, ubz, fixed, max_iter, max_rmse, outputs,
        objectives, held, best, iters, t0, notes_fit,
    )


def _result(model, prob, theta, code, grids, free_idx, lbz, ubz, fixed, max_iter, max_rmse,
            outputs, objectives, held, best, iters, t0, notes_fit) -> EstimationResult:
    table = model.parameters
    z = theta[: prob.nz]
    p_hat = prob.pfull(z)
    lo, hi = table["Minimum"].to_numpy(), table["Maximum"].to_numpy()
    p_hat[free_idx] = np.clip(p_hat[free_idx], lo[free_idx], hi[free_idx])  # exp(log) rounding
    fitted = model.with_parameters({table.index[i]: p_hat[i] for i in free_idx})
    _, J = prob(theta)
    Xs = prob.states(theta)
    nobs = max(float(sum(g.mask.sum() for g in grids)), 1.0)
    index = grids[0].index.append([g.index for g in grids[1:]]) if len(grids) > 1 else grids[0].index
    Ym = np.vstack([np.where(g.mask > 0, g.Y, np.nan) for g in grids])
    _, _, _, Cm, Dm, Fm = fitted.linear()
    out_idx = [model.outputs.index(o) for o in outputs]
    Ysim = np.vstack(
        [(X @ Cm.T + g.U @ Dm.T + g.D @ Fm.T)[:, out_idx] for X, g in zip(Xs, grids, strict=True)]
    )
    resid = Ym - Ysim
    residuals = pd.DataFrame(resid, index=index, columns=list(outputs))
    rmse = {o: float(np.sqrt(np.nanmean(resid[:, j] ** 2))) for j, o in enumerate(outputs)}
    bad_fit = {o: v for o, v in rmse.items() if o.startswith("T") and v > max_rmse}
    if bad_fit:
        worst = max(bad_fit, key=bad_fit.get)
        level = float(np.nanmean(Ym[:, outputs.index(worst)]))
        raise EstimationError(
            f"the best fit misses {worst} by {bad_fit[worst]:.2f} K RMSE (limit {max_rmse:g} K); "
            f"the measurements average {level:.2f}, expected kelvin (about 290): check the unit, "
            "the column mapping, that the controls and weather belong to these measurements, "
            "or pick a richer template"
        )
    rvec = np.nan_to_num(resid).ravel()
    var_p, notes = diagnose(fitted, free_idx, z, lbz, ubz, np.asarray(J), rvec, int(nobs))
    tau = fitted.time_constants()
    tau = tau[np.isfinite(tau) & (tau > 0)]
    dt = max(g.dt for g in grids)
    if tau.size and dt > tau[0]:
        sentence = (
            f"the sampling step ({dt / 60:g} min) is longer than the fitted model's fastest time "
            f"constant ({tau[0] / 60:.3g} min): the data cannot show that fast response, so the "
            "parameters behind it (air capacities, links to the air node) are weakly "
            "determined; use data sampled every few minutes if the controls need that response"
        )
        # within one step the fastest mode decays by exp(-dt/tau): below 1 % (dt > 5 tau) the
        # data hardly hold it at all, and that deserves a warning; otherwise a note
        if dt > _COARSE * tau[0]:
            notes.insert(0, sentence)
        else:
            notes_fit.append(sentence)
    if code == 0:
        notes.insert(
            0,
            f"the fit stopped after {max_iter} iterations without converging; the data may not "
            "identify every parameter (see below) or the guesses are far off: raise max_iter, "
            "use n_starts > 1, add a prior toward the template values, or fix some parameters",
        )
    new_table = fitted.parameters.copy()
    new_table["Covariance"] = np.nan
    col = new_table.columns.get_loc("Covariance")
    for j, i in enumerate(free_idx):
        new_table.iloc[i, col] = var_p[j]
    fitted = fitted.with_table(new_table)
    for note in notes:
        warnings.warn(note, EstimationWarning, stacklevel=4)
    x0s = []
    for s in range(len(grids)):
        x0s.append(dict(zip(model.states, map(float, prob.x0_of(theta, s)), strict=True)))
    return EstimationResult(
        model=fitted,
        parameters=fitted.parameters,
        x0=x0s[0],
        x_end=dict(zip(model.states, map(float, Xs[-1][-1]), strict=True)),
        residuals=residuals,
        rmse=rmse,
        objective=float(np.nansum(resid**2) / nobs),
        iterations=iters,
        time_s=time.perf_counter() - t0,
        status=_STATUS[code],
        warnings=notes,
        starts=objectives,
        predicted=pd.DataFrame(Ysim, index=index, columns=list(outputs)),
        holdout=list(held),
        start=best,
        segments=[(g.index[0], g.index[-1]) for g in grids],
        x0_segments=x0s,
        notes=list(notes_fit),
    )
