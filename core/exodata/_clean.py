"""Value cleaning for tabular readers: tokens, physical bounds, gaps, resampling.

Policies (each reported in plain sentences by the reader):

* **Tokens.** Empty cells and ``-``, ``--``, ``N/A``, ``NA``, ``NaN``, ``null``, ``None``, ``#N/A``,
  ``missing`` are missing; ``-9999`` and ``-999`` (logger and Weather Underground codes) are
  missing; ``Calm`` is 0 (wind). ``replace=`` adds or overrides tokens (case-insensitive).
* **Bounds.** Each glossary variable has a physical range. A value outside it by at most
  :data:`CLIP_TOLERANCE` of the range (relative humidity 100.4 %, irradiance -2 W/m2) is clipped
  to the bound; a value further out is an error of the sensor or file and becomes missing.
* **Gaps.** The length of a run of missing values is its number of samples times the typical
  (median) time step: one missing hourly value is a 1 h gap. A run of at most ``max_gap`` between
  two good samples is interpolated linearly in time (wind direction on the unit circle); a
  longer run, or a run at the start or end, stays missing and is reported with start and length.
* **Resampling** to a regular grid ``step``: instantaneous quantities (temperatures, pressure,
  humidity, angles, lengths) are interpolated in time to the grid instants (wind direction on
  the unit circle); rates (power, irradiance, flows, speeds, prices, control signals, gains) are
  averaged over ``[t, t + step)`` and held when the grid is finer than the data; amounts
  (energy, precipitation) are summed over ``[t, t + step)``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.errors import DataError
from core.variables import Variable

NA_TOKENS = ("", "-", "--", "---", "n/a", "na", "nan", "null", "none", "#n/a", "missing", "?")
MISSING_CODES = (-9999.0, -999.0)
DEFAULT_REPLACE = {"calm": 0.0}
_THOUSANDS = r"^-?\d{1,3}(,\d{3})+(\.\d+)?$"
CLIP_TOLERANCE = 0.05  # [1] of the variable's physical range

_MEAN = {
    "power",
    "power_flux",
    "velocity",
    "mass_flow",
    "volume_flow",
    "energy_price",
    "power_price",
    "emission_factor",
    "illuminance",
    "luminance",
}
_SUM = {"energy", "energy_intensity"}


def method_for(var: Variable) -> str:
    """Resampling method of a variable: ``interpolate``, ``circular``, ``mean`` or ``sum``."""
    stem = var.name.split("_")[0]
    if stem == "weaWinDir":
        return "circular"
    if var.quantity in _SUM or stem == "weaLiqPre":
        return "sum"
    if var.quantity in _MEAN or var.kind in ("control", "gains", "price"):
        return "mean"
    return "interpolate"


def to_numbers(
    raw: pd.Series,
    decimal: str,
    replace: dict[str, float | None],
    name: str,
    column: str,
    lines: np.ndarray,
) -> tuple[np.ndarray, int]:
    """Strings to floats with the token policy; return the values and the count of tokens."""
    if pd.api.types.is_numeric_dtype(raw):
        values = raw.to_numpy(dtype=float)
        missing = np.isin(values, MISSING_CODES)
        return np.where(missing, np.nan, values), int(missing.sum())
    text = raw.astype(str).str.strip()
    text = text.where(raw.notna(), "")
    lower = text.str.lower()
    values = np.full(len(text), np.nan)
    tokens = (
        {t: None for t in NA_TOKENS}
        | DEFAULT_REPLACE
        | {str(k).strip().lower(): v for k, v in (replace or {}).items()}
    )
    is_token = lower.isin(list(tokens)).to_numpy()
    for token, value in tokens.items():
        if value is not None:
            values[(lower == token).to_numpy()] = float(value)
    rest = text[~is_token]
    if decimal == ",":
        rest = rest.str.replace(".", "", regex=False).str.replace(",", ".", regex=False)
    else:  # thousands separators: "1,234.5"
        grouped = rest.str.match(_THOUSANDS)
        if grouped.any():
            rest = rest.where(~grouped, rest.str.replace(",", "", regex=False))
    nums = pd.to_numeric(rest, errors="coerce").to_numpy(dtype=float, copy=True)
    bad = np.flatnonzero(np.isnan(nums) & (rest.str.lower() != "nan").to_numpy())
    if bad.size:
        i = int(bad[0])
        raise DataError(
            "text in a numeric column",
            file=name,
            line=int(lines[np.flatnonzero(~is_token)[i]]),
            column=column,
            expected="a number" + (" with a decimal comma" if decimal == "," else ""),
            found=repr(rest.iloc[i]),
        )
    code = np.isin(nums, MISSING_CODES)
    nums[code] = np.nan
    values[~is_token] = nums
    return values, int(is_token.sum() + code.sum())


def apply_bounds(values: np.ndarray, var: Variable) -> tuple[np.ndarray, int, int]:
    """Clip slightly-out-of-range values, blank far-out ones; return (values, clipped, removed)."""
    lo, hi = var.minimum, var.maximum
    if lo is None and hi is None:
        return values, 0, 0
    finite = values[np.isfinite(values)]
    if lo is not None and hi is not None:
        tol = CLIP_TOLERANCE * (hi - lo)
    else:
        tol = CLIP_TOLERANCE * (float(np.max(np.abs(finite))) if finite.size else 0.0)
    out = values.copy()
    clipped = removed = 0
    with np.errstate(invalid="ignore"):
        if lo is not None:
            far = out < lo - tol
            near = (out < lo) & ~far
            removed += int(far.sum())
            clipped += int(near.sum())
            out[far] = np.nan
            out[near] = lo
        if hi is not None:
            far = out > hi + tol
            near = (out > hi) & ~far
            removed += int(far.sum())
            clipped += int(near.sum())
            out[far] = np.nan
            out[near] = hi
    return out, clipped, removed


def nan_runs(values: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` positions of each run of NaN."""
    isnan = np.isnan(values)
    if not isnan.any():
        return []
    edges = np.diff(np.concatenate([[0], isnan.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def fill_gaps(
    series: pd.Series, max_gap: pd.Timedelta, circular: bool = False
) -> tuple[pd.Series, int, list[tuple[pd.Timestamp, pd.Timedelta]]]:
    """Interpolate short NaN runs in time; return (series, filled count, long gaps)."""
    values = series.to_numpy(dtype=float).copy()
    t = series.index.as_unit("ns").asi8.astype(np.float64)
    filled = 0
    long_gaps: list[tuple[pd.Timestamp, pd.Timedelta]] = []
    n = len(values)
    step = pd.Timedelta(int(np.median(np.diff(t))), unit="ns") if n > 1 else pd.Timedelta(0)
    for first, last in nan_runs(values):
        inside = first > 0 and last < n - 1
        length = series.index[last] - series.index[first] + step
        if inside and length <= max_gap:
            seg = slice(first, last + 1)
            xp = [t[first - 1], t[last + 1]]
            if circular:
                a = values[[first - 1, last + 1]]
                s = np.interp(t[seg], xp, np.sin(a))
                c = np.interp(t[seg], xp, np.cos(a))
                values[seg] = np.mod(np.arctan2(s, c), 2 * np.pi)
            else:
                values[seg] = np.interp(t[seg], xp, values[[first - 1, last + 1]])
            filled += last - first + 1
        else:
            long_gaps.append((series.index[first], length))
    return pd.Series(values, index=series.index, name=series.name), filled, long_gaps


def resample_column(
    series: pd.Series, grid: pd.DatetimeIndex, step: pd.Timedelta, method: str, max_gap
) -> pd.Series:
    """Put one cleaned column on the regular ``grid`` (see the module policy)."""
    valid = series.dropna()
    if valid.empty:
        return pd.Series(np.nan, index=grid, name=series.name)
    if method in ("interpolate", "circular"):
        return _interp_to(valid, grid, max(max_gap, step), method == "circular")
    bins = valid.index.floor(step)
    grouped = valid.groupby(bins)
    agg = grouped.sum(min_count=1) if method == "sum" else grouped.mean()
    out = agg.reindex(grid)
    spacing = np.median(np.diff(valid.index.as_unit("ns").asi8)) if len(valid) > 1 else 0
    if method == "mean" and spacing > step.value:  # data coarser than the grid: hold the mean
        out = out.ffill(limit=round(spacing / step.value) - 1)
    return out.rename(series.name)


def _interp_to(valid: pd.Series, grid: pd.DatetimeIndex, reach: pd.Timedelta, circular: bool):
    t = valid.index.as_unit("ns").asi8.astype(np.float64)
    tg = grid.as_unit("ns").asi8.astype(np.float64)
    v = valid.to_numpy(dtype=float)
    if circular:
        s, c = np.interp(tg, t, np.sin(v)), np.interp(tg, t, np.cos(v))
        out = np.mod(np.arctan2(s, c), 2 * np.pi)
    else:
        out = np.interp(tg, t, v)
    right = np.searchsorted(t, tg, side="left")
    exact = (right < len(t)) & (t[np.minimum(right, len(t) - 1)] == tg)
    left = np.clip(right - 1, 0, len(t) - 1)
    right_c = np.clip(right, 0, len(t) - 1)
    width = t[right_c] - t[left]
    ok = exact | ((right > 0) & (right < len(t)) & (width <= reach.value))
    return pd.Series(np.where(ok, out, np.nan), index=grid, name=valid.name)
