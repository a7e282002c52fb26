"""Put measurements, exogenous data and controls on one uniform grid for estimation/validation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from core.errors import DataError
from core.models.rcmodel import RCModel, _step_seconds
from core.models.series import finite_values, hold_columns, interpolate


@dataclass(frozen=True)
class Grid:
    """Signals on the measurement grid ``t_0 .. t_N`` (uniform step ``dt`` [s]).

    U: controls (N+1, nu); D: disturbances (N+1, nd); Y: measured outputs (N+1, ny) with NaN
    replaced by 0; mask: 1 where a measurement exists, else 0.
    """

    index: pd.DatetimeIndex
    dt: float
    U: np.ndarray
    D: np.ndarray
    Y: np.ndarray
    mask: np.ndarray
    outputs: tuple[str, ...]


def to_utc(t) -> pd.Timestamp:
    ts = pd.Timestamp(t)
    return ts.tz_localize("UTC") if ts.tzinfo is None else ts.tz_convert("UTC")


def _onto(frame: pd.DataFrame, names, index, what: str, how: str) -> np.ndarray:
    """Columns ``names`` of ``frame`` on ``index``: held (``zoh``) or interpolated in time."""
    if not names:
        return np.zeros((len(index), 0))
    if frame.index.equals(index):
        return finite_values(frame, names, what)
    if how == "zoh":
        return hold_columns(frame, names, index, what, span="period")
    return interpolate(frame, index, names, what, span="period")


def grid_for(
    model: RCModel,
    measurements: pd.DataFrame,
    exogenous: pd.DataFrame,
    period,
    outputs,
    controls: pd.DataFrame | None = None,
) -> Grid:
    """Signals on the measurement times inside ``period = (start, end)`` (both included).

    Disturbances are interpolated linearly in time onto that grid when ``exogenous`` has another
    index (e.g. hourly weather, 10-minute measurements); controls are held (zero-order hold).
    Controls are taken from ``controls``, else from ``measurements``, else from ``exogenous``.
    """
    outputs = tuple(outputs)
    unknown = [o for o in outputs if o not in model.outputs]
    if unknown:
        raise DataError(
            "outputs are not outputs of the model",
            column=unknown[0],
            expected=f"one of {list(model.outputs)}",
            found=str(unknown),
        )
    start, end = to_utc(period[0]), to_utc(period[1])
    if not start < end:
        raise DataError("period must have start < end", found=f"{start} .. {end}")
    meas = measurements.loc[(measurements.index >= start) & (measurements.index <= end)]
    if len(meas) < 3:
        raise DataError(
            "too few measurements in the period",
            expected="at least 3 rows between " + f"{start} and {end}",
            found=f"{len(meas)} rows",
        )
    dts = _step_seconds(meas.index)
    if np.ptp(dts) > 1e-6 * dts[0]:
        k = int(np.argmax(np.abs(dts - dts[0]) > 1e-6 * dts[0]))
        raise DataError(
            "measurements must be on a uniform time grid",
            expected=f"a step of {dts[0]:g} s",
            found=f"a step of {dts[k]:g} s at {meas.index[k]}",
        )
    missing = [o for o in outputs if o not in meas.columns]
    if missing:
        raise DataError(
            "measurements lack an output to fit",
            column=missing[0],
            expected=f"columns {list(outputs)}",
            found=f"columns {list(meas.columns)}",
        )
    Y = meas.loc[:, list(outputs)].to_numpy(dtype=float)
    mask = np.isfinite(Y).astype(float)
    if mask.sum() < 3:
        raise DataError("the measured outputs are almost all missing", found=f"{int(mask.sum())}")
    Y = np.where(mask > 0, Y, 0.0)
    index = meas.index
    csrc = controls
    if csrc is None:
        have = set(meas.columns)
        csrc = measurements if all(c in have for c in model.controls) else exogenous
    U = _onto(csrc, model.controls, index, "controls", "zoh")
    D = _onto(exogenous, model.disturbances, index, "exogenous data", "linear")
    return Grid(index, float(dts[0]), U, D, Y, mask, outputs)


def segments_for(
    model: RCModel,
    measurements: pd.DataFrame,
    exogenous: pd.DataFrame,
    period,
    outputs,
    controls: pd.DataFrame | None = None,
    gap="2h",
) -> tuple[list[Grid], list[str]]:
    """The period's data cut at its gaps: ``(grids, notes)``, one :class:`Grid` per segment.

    A gap is a stretch of at least ``gap`` (a duration; None: never cut) without any measured
    output, or missing rows; each segment then gets its own initial state in the fit, so the
    inputs need not be known inside a gap. Shorter holes stay inside a segment (masked).
    Measurements must lie on one time lattice (a uniform step, rows possibly missing).
    Segments with fewer than 3 measured values are left out (a note says so).
    """
    outputs = tuple(outputs)
    start, end = to_utc(period[0]), to_utc(period[1])
    meas = measurements.loc[(measurements.index >= start) & (measurements.index <= end)]
    if gap is None or len(meas) < 3 or any(o not in meas.columns for o in outputs):
        return [grid_for(model, measurements, exogenous, period, outputs, controls)], []
    _step_seconds(meas.index)  # sorted, unique
    steps = np.diff(meas.index.as_unit("ns").asi8) / 1e9
    step = float(np.min(steps))
    off = steps / step
    if np.any(np.abs(off - np.round(off)) > 1e-6):
        k = int(np.argmax(np.abs(off - np.round(off)) > 1e-6))
        raise DataError(
            "measurements must be on a uniform time grid",
            expected=f"a step of {step:g} s (rows may be missing)",
            found=f"a step of {steps[k]:g} s at {meas.index[k]}",
        )
    gap_s = pd.Timedelta(gap).total_seconds()
    observed = meas.loc[:, list(outputs)].notna().any(axis=1).to_numpy()
    times = meas.index[observed]
    if len(times) < 3:
        return [grid_for(model, measurements, exogenous, period, outputs, controls)], []
    held = np.diff(times.as_unit("ns").asi8) / 1e9
    # cut where the next measured row is at least `gap` away, or rows are missing in between
    rows_between = np.diff(np.flatnonzero(observed)) - 1
    missing_rows = np.round(held / step).astype(int) - 1 > rows_between
    cut = (held - step >= gap_s - 1e-9) | missing_rows
    bounds = np.split(np.arange(len(times)), np.flatnonzero(cut) + 1)
    if len(bounds) == 1 and not missing_rows.any():
        return [grid_for(model, measurements, exogenous, period, outputs, controls)], []
    csrc = controls
    if csrc is None:
        csrc = measurements if all(c in meas.columns for c in model.controls) else exogenous
    grids, notes, skipped = [], [], []
    for seg in bounds:
        a, b = times[seg[0]], times[seg[-1]]
        n_obs = int(meas.loc[a:b, list(outputs)].notna().to_numpy().sum())
        if len(seg) < 3 or n_obs < 3:
            skipped.append(f"{a} .. {b}")
            continue
        grids.append(grid_for(model, meas, exogenous, (a, b), outputs, csrc))
    if not grids:
        raise DataError(
            "no stretch of the period has enough measurements between its gaps",
            expected=f"at least 3 measured rows in a row without a gap of {gap}",
            found=f"{len(bounds)} pieces",
        )
    notes.append(
        f"the measurements have {len(bounds) - 1} gap(s) of {gap} or missing rows; the fit "
        f"uses {len(grids)} segments, each with its own initial state: "
        + ", ".join(f"{g.index[0]} .. {g.index[-1]}" for g in grids)
    )
    if skipped:
        notes.append("segments too short to fit (left out): " + ", ".join(skipped))
    return grids, notes
