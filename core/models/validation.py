"""Validation of a fitted model on held-out data: ASHRAE Guideline 14 metrics, the 24-hour-ahead
open-loop error that matters for MPC, and a plain-language verdict for the wizard.

Metrics per output (``n`` samples, ``m`` measured, ``s`` simulated, ``p = 1`` as in Guideline 14
for calibrated simulation):

- ``RMSE = sqrt(sum((m - s)^2) / n)`` [output unit];
- ``CVRMSE = sqrt(sum((m - s)^2) / (n - p)) / mean(m) * 100`` [%];
- ``NMBE = sum(m - s) / ((n - p) * mean(m)) * 100`` [%] (positive: the model under-predicts);
- ``RMSE_24h``: RMSE over every lead time up to 24 h of open-loop predictions started every
  ``ahead_every`` from the Kalman-filtered state (perfect input forecasts), i.e. what an MPC
  sees.

For temperatures the mean in CVRMSE and NMBE is taken in degrees Celsius: relative to kelvin
(about 293) every model would pass. Guideline 14's criteria are written for energy; for zone
temperatures the RMSE threshold in K is the criterion that matters for control.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from core.models._data import grid_for
from core.models.kalman import KalmanFilter, filter_states
from core.models.rcmodel import RCModel, simulate_arrays

G14_CVRMSE_HOURLY = 30.0  # [%] ASHRAE Guideline 14-2014, hourly calibration criterion
G14_NMBE_HOURLY = 10.0  # [%]
RMSE_CONTROL_K = 0.5  # [K] a comfort band is ~2 K wide; 0.5 K keeps prediction error well inside


@dataclass(frozen=True, eq=False)
class ValidationResult:
    """metrics: DataFrame indexed by output with ``RMSE CVRMSE NMBE RMSE_24h n``; series:
    ``{"measured": DataFrame, "predicted": DataFrame}`` for plots; x0: the initial state used."""

    metrics: pd.DataFrame
    series: dict[str, pd.DataFrame]
    x0: dict[str, float]
    notes: list[str] = field(default_factory=list)

    def to_frame(self) -> pd.DataFrame:
        return self.metrics


@dataclass(frozen=True)
class Verdict:
    """passed: every output meets its criteria; table: pass/fail per output; sentence: words."""

    passed: bool
    table: pd.DataFrame
    sentence: str


def _metrics(m: np.ndarray, s: np.ndarray, celsius: bool, n_par: int = 1) -> dict[str, float]:
    ok = np.isfinite(m) & np.isfinite(s)
    m, s = m[ok], s[ok]
    n = int(ok.sum())
    if n <= n_par:
        return {"RMSE": np.nan, "CVRMSE": np.nan, "NMBE": np.nan, "n": n}
    e = m - s
    mean = float(np.mean(m - 273.15 if celsius else m))
    rmse = float(np.sqrt(np.mean(e**2)))
    cv = float(np.sqrt(np.sum(e**2) / (n - n_par)) / abs(mean) * 100) if mean else np.nan
    nmbe = float(np.sum(e) / ((n - n_par) * mean) * 100) if mean else np.nan
    return {"RMSE": rmse, "CVRMSE": cv, "NMBE": nmbe, "n": n}


def validate(
    model: RCModel,
    measurements: pd.DataFrame,
    exogenous: pd.DataFrame,
    period,
    outputs,
    x0=None,
    controls: pd.DataFrame | None = None,
    *,
    ahead_every: str | pd.Timedelta = "6h",
    horizon: str | pd.Timedelta = "24h",
    q: float = 1e-4,
    r: float = 0.05**2,
) -> ValidationResult:
    """Simulate ``model`` open loop over ``period`` from ``x0`` and compare with measurements.

    x0: initial state [K] (mapping/array/float; e.g. ``EstimationResult.x_end`` when the period
    follows the training period). If None, measured states start at their measurement and the
    others at their zone's air temperature (a note says so). q, r: Kalman filter noise variances
    [K^2] for the state at each 24-hour-ahead origin.
    """
    if getattr(model, "path", "lp") == "nlp":  # a nonlinear Modelica model (no exact FOH)
        from core.models.nonlinear import validate_nonlinear

        return validate_nonlinear(model, measurements, exogenous, period, outputs, x0, controls,
                                  ahead_every=ahead_every, horizon=horizon, q=q, r=r)  # fmt: skip
    grid = grid_for(model, measurements, exogenous, period, outputs, controls)
    notes: list[str] = []
    if x0 is None:
        from core.models.estimation import _x0_guess

        x0v = _x0_guess(model, grid, {})
        notes.append(
            "no initial state given: unmeasured states start at their zone's air temperature, "
            "which biases the first hours"
        )
    else:
        from core.models.rcmodel import initial_state

        x0v = initial_state(model, x0)
    N = len(grid.index) - 1
    dts = np.full(N, grid.dt)
    X, Y = simulate_arrays(model, dts, grid.U, grid.D, x0v)
    out_idx = [model.outputs.index(o) for o in grid.outputs]
    Yp = Y[:, out_idx]
    Ym = np.where(grid.mask > 0, grid.Y, np.nan)
    # 24-hour-ahead: filtered state at each origin, open-loop prediction up to the horizon
    step_origin = max(1, round(pd.Timedelta(ahead_every).total_seconds() / grid.dt))
    n_ahead = max(1, round(pd.Timedelta(horizon).total_seconds() / grid.dt))
    kf = KalmanFilter(model, grid.dt, q=q, r=r, outputs=grid.outputs)
    kf.reset(x0v)
    Xf = filter_states(kf, Ym, grid.U, grid.D)
    Ad, Bd, E0, E1 = model.discretize_foh(grid.dt)
    _, _, _, C, Dm, F = model.linear()
    errs: list[list[float]] = [[] for _ in grid.outputs]
    for k0 in range(0, N, step_origin):
        x = X[0] if k0 == 0 else Xf[k0]
        for k in range(k0, min(k0 + n_ahead, N)):
            x = Ad @ x + Bd @ grid.U[k] + E0 @ grid.D[k] + E1 @ grid.D[k + 1]
            y = (C @ x + Dm @ grid.U[k + 1] + F @ grid.D[k + 1])[out_idx]
            for j in range(len(grid.outputs)):
                if grid.mask[k + 1, j] > 0:
                    errs[j].append(grid.Y[k + 1, j] - y[j])
    return validation_result(model, grid, Ym, Yp, errs, x0v, notes)


def validation_result(model, grid, Ym, Yp, errs, x0v, notes) -> ValidationResult:
    """The :class:`ValidationResult` of a validation on ``grid``: measured ``Ym`` and simulated
    ``Yp`` outputs (NaN where unmeasured), the 24-hour-ahead errors of each output ``errs``
    (lists), the initial state ``x0v`` [K] in state order, and the notes."""
    rows = {}
    for j, o in enumerate(grid.outputs):
        met = _metrics(Ym[:, j], Yp[:, j], celsius=o.startswith("T"))
        e = np.asarray(errs[j])
        met["RMSE_24h"] = float(np.sqrt(np.mean(e**2))) if e.size else np.nan
        rows[o] = met
    metrics = pd.DataFrame.from_dict(rows, orient="index")[
        ["RMSE", "CVRMSE", "NMBE", "RMSE_24h", "n"]
    ]
    series = {
        "measured": pd.DataFrame(Ym, index=grid.index, columns=list(grid.outputs)),
        "predicted": pd.DataFrame(Yp, index=grid.index, columns=list(grid.outputs)),
    }
    return ValidationResult(
        metrics, series, dict(zip(model.states, map(float, x0v), strict=True)), notes
    )


def verdict(
    metrics: pd.DataFrame | ValidationResult,
    rmse_max: float = RMSE_CONTROL_K,
    cvrmse_max: float = G14_CVRMSE_HOURLY,
    nmbe_max: float = G14_NMBE_HOURLY,
) -> Verdict:
    """Judge validation metrics: ASHRAE G14 hourly criteria (CV(RMSE) <= 30 %, |NMBE| <= 10 %)
    and, for temperatures, ``RMSE <= rmse_max`` [K]. Returns a :class:`Verdict` with a sentence."""
    if isinstance(metrics, ValidationResult):
        metrics = metrics.metrics
    t = metrics.copy()
    t["G14"] = (t["CVRMSE"] <= cvrmse_max) & (t["NMBE"].abs() <= nmbe_max)
    is_temp = pd.Series([str(o).startswith("T") for o in t.index], index=t.index)
    t["RMSE_ok"] = ~is_temp | (t["RMSE"] <= rmse_max)
    t["passed"] = t["G14"] & t["RMSE_ok"]
    passed = bool(t["passed"].all())
    worst = t["RMSE"].idxmax()
    unit = "K" if str(worst).startswith("T") else "W"
    if passed:
        sentence = (
            f"The model predicts within {t.at[worst, 'RMSE']:.2f} {unit} RMSE at worst ({worst}), "
            f"inside the {rmse_max:g} K needed for control, and meets ASHRAE Guideline 14 "
            f"(CV(RMSE) up to {t['CVRMSE'].max():.1f} % <= {cvrmse_max:g} %, |NMBE| up to "
            f"{t['NMBE'].abs().max():.1f} % <= {nmbe_max:g} %): it is ready for MPC."
        )
    else:
        bad = t.index[~t["passed"]]
        parts = []
        for o in bad:
            why = []
            if not t.at[o, "RMSE_ok"]:
                why.append(f"RMSE {t.at[o, 'RMSE']:.2f} K > {rmse_max:g} K")
            if not t.at[o, "G14"]:
                why.append(
                    f"CV(RMSE) {t.at[o, 'CVRMSE']:.1f} %, NMBE {t.at[o, 'NMBE']:.1f} % outside "
                    "ASHRAE Guideline 14"
                )
            parts.append(f"{o} ({'; '.join(why)})")
        sentence = (
            "The model is not good enough for control yet: "
            + ", ".join(parts)
            + ". Train on more varied data (heater steps, several days) or pick a richer "
            "template."
        )
    return Verdict(passed, t, sentence)
