"""Time helpers shared by readers, builders, systems and models: UTC checks, local clock hours."""

from __future__ import annotations

import numpy as np
import pandas as pd

from core.errors import DataError


def check_utc_index(index, what: str = "index") -> pd.DatetimeIndex:
    """Return ``index`` as a tz-aware UTC DatetimeIndex, or raise :class:`DataError`."""
    if not isinstance(index, pd.DatetimeIndex):
        raise DataError(
            f"the {what} must be a time index",
            expected="a tz-aware DatetimeIndex",
            found=type(index).__name__,
        )
    if index.tz is None:
        raise DataError(
            f"the {what} has no time zone",
            expected="a tz-aware (UTC) DatetimeIndex",
            found="naive time stamps",
        )
    return index.tz_convert("UTC")


def check_tz(tz: str | None, expected: str = "an IANA name such as 'America/Chicago'") -> str:
    """Validate an IANA time-zone name (``None`` means UTC); ``expected`` words the error."""
    if tz is None:
        return "UTC"
    try:
        pd.Timestamp("2001-01-01", tz=tz)
    except Exception:
        raise DataError("unknown time zone", expected=expected, found=repr(tz)) from None
    return tz


def local_clock(index: pd.DatetimeIndex, tz: str | None) -> tuple[np.ndarray, np.ndarray]:
    """Local hour of day as a float [h] (e.g. 18.5) and weekday (Monday 0) of each instant."""
    local = check_utc_index(index).tz_convert(check_tz(tz))
    hours = local.hour + local.minute / 60.0 + local.second / 3600.0
    return np.asarray(hours, float), np.asarray(local.day_of_week, int)


def in_window(hours: np.ndarray, start_h: float, end_h: float) -> np.ndarray:
    """True where ``start_h <= hour < end_h``; a window past midnight (22 -> 6) wraps."""
    if not (0 <= start_h <= 24 and 0 <= end_h <= 24):
        raise DataError(
            "a time window is out of range",
            expected="hours between 0 and 24",
            found=f"{start_h} to {end_h}",
        )
    if start_h <= end_h:
        return (hours >= start_h) & (hours < end_h)
    return (hours >= start_h) | (hours < end_h)


def utc_timestamp(value, what: str = "time") -> pd.Timestamp:
    """A UTC timestamp from a Timestamp/str/datetime; a naive value is an error (no guessing)."""
    ts = pd.Timestamp(value)
    if ts.tzinfo is None:
        raise DataError(
            f"{what} has no time zone",
            expected="a tz-aware time (e.g. '2017-01-02 00:00+00:00')",
            found=str(value),
        )
    return ts.tz_convert("UTC")
