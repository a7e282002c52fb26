"""Value cleaning for tabular readers: tokens, physical bounds, gaps, resampling.

Policies (each reported in plain sentences by the reader):

* **Tokens.** Empty cells and ``-``, ``--``, ``N/A``, ``NA``, ``NaN``, ``null``, ``None``, ``#N/A``,
  ``missing`` are missing; ``-9999`` and ``-999`` (logger and Weather Underground codes) are
  missing; ``Calm`` is 0 (wind). ``replace=`` adds or overrides tokens (case-insensitive).
* **Units in cells.** A number followed by a unit (``55 °F``, ``12mph``, ``45%``, ``29.92 in``
  in an inHg column) is read as the number when that unit equals the column's mapped unit
  (same scale and offset, e.g. ``°F`` for ``degF``, ``hPa`` for ``mbar``); a different unit
  (``13 °C`` in a ``degF`` column) is an error naming the line and column, never converted
  silently.
* **Bounds.** An infinite value (``inf``) is an error where the variable has no bound on that
  side, and far out of range where it has one. Each glossary variable has a physical range. A value outside it by at most
  :data:`CLIP_TOLERANCE` of the range (relative humidity 100.4 %, irradiance -2 W/m2) is clipped
  to the bound; a value further out is an error of the sensor or file and becomes missing.
* **Gaps.** The length of a run of missing values is its number of samples times the typical
  (median) time step: one missing hourly value is a 1 h gap. A run of at most ``max_gap`` between
  two good samples is interpolated linearly in time (wind direction on the unit circle); a
  longer run, or a run at the start or end, stays missing and is reported with start and length.
* **Resampling** to a regular grid ``step``: instantaneous quantities (temperatures, pressure,
  humidity, angles, lengths) are interpolated in time to the grid instants (wind direction on
  the unit circle). Rates (power, irradiance, flows, speeds, prices, control signals, gains) are
  *time-weighted* means over ``[t, t + step)`` and amounts (energy, precipitation) are summed
  over it, with each sample standing for the interval up to the next sample (a meter's value
  holds until it is logged again): a reading that held for 57 minutes of an hour weighs 57 times
  one that held for a minute. An interval longer than ``max_gap`` is a gap, not a hold: the
  sample before it stands for the typical (median) step only. An amount is spread evenly over
  its interval, so a grid finer than the data keeps the total.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.errors import DataError, UnitError
from core.units import convert
from core.variables import Variable

NA_TOKENS = ("", "-", "--", "---", "n/a", "na", "nan", "null", "none", "#n/a", "missing", "?")
MISSING_CODES = (-9999.0, -999.0)
DEFAULT_REPLACE = {"calm": 0.0}
_THOUSANDS = r"^-?\d{1,3}(,\d{3})+(\.\d+)?$"
#: a number followed by a unit: ``55 °F``, ``12mph``, ``-3.5 degC``, ``1,234.5 kW``, ``45%``.
NUMBER_UNIT = r"^([-+]?(?:\d[\d.,]*|[.,]\d+)(?:[eE][-+]?\d+)?)\s*([^\d\s.,+-].*?)\s*$"
#: units that exports write in cells for something else than pint reads (Weather Underground).
CELL_ALIASES = {"in": "inHg", "mb": "mbar"}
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
    unit: str | None = None,
) -> tuple[np.ndarray, int, int]:
    """Strings to floats with the token policy.

    ``unit`` is the column's mapped unit: a cell such as ``55 °F`` is read as 55 when its unit
    agrees with it (see the module policy); None reads bare numbers only. Returns the values,
    the count of tokens and the count of cells whose unit was removed.
    """
    if pd.api.types.is_numeric_dtype(raw) and not pd.api.types.is_bool_dtype(raw):
        values = raw.to_numpy(dtype=float, na_value=np.nan)
        missing = np.isin(values, MISSING_CODES) | np.isnan(values)
        return np.where(missing, np.nan, values), int(missing.sum()), 0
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
    nums = _parse_numbers(rest, decimal)
    bad = np.flatnonzero(np.isnan(nums) & (rest.str.lower() != "nan").to_numpy())
    n_bad = bad.size
    if bad.size and unit is not None:
        bad = _strip_cell_units(rest, nums, bad, decimal, unit, name, column, lines, ~is_token)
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
    return values, int(is_token.sum() + code.sum()), int(n_bad - bad.size)


def _parse_numbers(text: pd.Series, decimal: str) -> np.ndarray:
    """Numbers of a text column (decimal comma or thousands separators); NaN where not one."""
    if decimal == ",":
        text = text.str.replace(".", "", regex=False).str.replace(",", ".", regex=False)
    else:  # thousands separators: "1,234.5"
        grouped = text.str.match(_THOUSANDS)
        if grouped.any():
            text = text.where(~grouped, text.str.replace(",", "", regex=False))
    return pd.to_numeric(text, errors="coerce").to_numpy(dtype=float, copy=True)


def _same_unit(written: str, mapped: str) -> bool | None:
    """Whether a unit written in a cell is the mapped unit (same scale and offset); None when
    the text is not a unit of the mapped quantity at all (``12 apples``)."""
    for candidate in dict.fromkeys((written, CELL_ALIASES.get(written.lower(), written))):
        try:
            zero, one = (float(convert(v, candidate, mapped)) for v in (0.0, 1.0))
        except (UnitError, DataError, ValueError, TypeError, AttributeError):
            continue
        return bool(abs(zero) <= 1e-9 and abs(one - 1.0) <= 1e-9)
    return None


def _strip_cell_units(rest, nums, bad, decimal, unit, name, column, lines, not_token):
    """Read ``number unit`` cells whose unit is the mapped one into ``nums`` (in place);
    return the positions that are still not numbers; raise on a cell with another unit."""
    parts = rest.iloc[bad].str.extract(NUMBER_UNIT)
    agree = {u: _same_unit(u, unit) for u in parts[1].dropna().unique()}
    verdict = parts[1].map(agree).to_numpy(dtype=object)
    wrong = np.flatnonzero(verdict == False)  # noqa: E712 (None means "not a unit")
    if wrong.size:
        pos = bad[wrong[0]]
        raise DataError(
            "a cell carries another unit than the one mapped to its column",
            file=name,
            line=int(lines[np.flatnonzero(not_token)[pos]]),
            column=column,
            expected=f"a number in {unit} (the mapped unit; change the column map to read "
            f"{parts[1].iloc[wrong[0]]})",
            found=repr(rest.iloc[pos]),
        )
    ok = verdict == True  # noqa: E712
    if ok.any():
        nums[bad[ok]] = _parse_numbers(parts[0][ok], decimal)
    return bad[np.isnan(nums[bad])]


def check_infinite(values: np.ndarray, var: Variable, name: str, column: str, lines) -> None:
    """Refuse an infinite value where the variable has no bound on that side (a bounded side
    treats it as far out of range, see :func:`apply_bounds`)."""
    with np.errstate(invalid="ignore"):
        bad = (values == np.inf) if var.maximum is None else np.zeros(len(values), bool)
        if var.minimum is None:
            bad |= values == -np.inf
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise DataError(
            "an infinite value",
            file=name,
            line=int(lines[i]),
            column=column,
            expected=f"a finite number for {var.name}",
            found=repr(float(values[i])),
        )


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
    values = _time_weighted(valid, grid, step, pd.Timedelta(max_gap), method == "sum")
    return pd.Series(values, index=grid, name=series.name)


def _time_weighted(
    valid: pd.Series, grid: pd.DatetimeIndex, step: pd.Timedelta, max_gap: pd.Timedelta, total
) -> np.ndarray:
    """Time-weighted mean (or sum, ``total=True``) of held samples over ``[g, g + step)``.

    Sample ``i`` holds over ``[t_i, t_i+1)``, or over the median step when that interval is
    longer than ``max_gap``. The integral of the held signal and the covered time are piecewise
    linear in time, so both are interpolated at the bin edges exactly.
    """
    t0 = valid.index[0]
    t = (valid.index - t0).total_seconds().to_numpy(dtype=float)
    x = valid.to_numpy(dtype=float)
    step_s, gap_s = step.total_seconds(), max_gap.total_seconds()
    spacing = np.diff(t)
    typical = float(np.median(spacing)) if spacing.size else step_s
    ends = np.empty_like(t)
    ends[:-1] = np.where(spacing <= gap_s, t[1:], t[:-1] + np.minimum(spacing, typical))
    ends[-1] = t[-1] + typical
    held = ends - t
    density = x / held if total else x
    knots = np.empty(2 * len(t))
    knots[0::2], knots[1::2] = t, ends
    integral, covered = (np.concatenate([[0.0], np.cumsum(w)]) for w in (density * held, held))
    edges = np.append((grid - t0).total_seconds().to_numpy(dtype=float), 0.0)
    edges[-1] = edges[-2] + step_s
    sums = []
    for cum in (integral, covered):
        at_knots = np.empty(2 * len(t))
        at_knots[0::2], at_knots[1::2] = cum[:-1], cum[1:]
        sums.append(np.diff(np.interp(edges, knots, at_knots)))
    amount, cover = sums
    ok = cover > 1e-9 * step_s
    out = np.full(len(grid), np.nan)
    out[ok] = amount[ok] if total else amount[ok] / cover[ok]
    return out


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
