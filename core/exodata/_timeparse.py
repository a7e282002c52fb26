"""Find, parse and localise the time column of a table.

Policy for local clock times (stated once, used by every tabular reader):

* **Time zone.** ``tz`` is an IANA name (``America/Chicago``), a fixed offset (``UTC-6``,
  ``UTC+05:30``), ``"UTC"``, or ``"from_geography"`` (offline lookup from latitude/longitude).
  Time stamps that carry their own offset (ISO 8601 ``+02:00``, ``Z``) are converted from it and
  ``tz`` is used only if they do not. With no ``tz`` and no offset, a zone written in the column
  name (``TimePDT``, ``DateUTC``) is used and reported; otherwise the reader refuses to guess.
* **DST gap (spring forward).** A local time that does not exist (02:30 on the changeover day) is
  moved forward by the length of the gap (to 03:30) and reported.
* **Repeated hour (fall back).** A local time that occurs twice is read as summer time the first
  time it appears in the file and as standard time every later time; the count is reported.
"""

from __future__ import annotations

import datetime as dt
import re

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata._time import check_tz
from core.exodata.epw import iana_zone

_TIME_NAMES = re.compile(
    r"^\s*(date[\s_/-]*time|time[\s_-]*stamp|timestamp|datetime|date|time|dt|index|"
    r"local[\s_-]*time|utc|period|interval[\s_-]*(start|end)?)\s*(\(.*\)|\[.*\])?\s*$",
    re.IGNORECASE,
)
_TIME_PREFIX = re.compile(r"^\s*(date|time|timestamp)[\s_]*(utc|gmt|z|[a-z]{2,5})?\s*$", re.I)
_FIXED_OFFSET = re.compile(r"^(?:UTC|GMT)\s*([+-])(\d{1,2})(?::?(\d{2}))?$", re.IGNORECASE)

#: Zone abbreviations seen in column names of exports (Weather Underground ``TimePDT``...).
ABBREVIATIONS = {
    "UTC": "UTC",
    "GMT": "UTC",
    "Z": "UTC",
    "EST": "America/New_York",
    "EDT": "America/New_York",
    "CST": "America/Chicago",
    "CDT": "America/Chicago",
    "MST": "America/Denver",
    "MDT": "America/Denver",
    "PST": "America/Los_Angeles",
    "PDT": "America/Los_Angeles",
    "AKST": "America/Anchorage",
    "AKDT": "America/Anchorage",
    "HST": "Pacific/Honolulu",
    "CET": "Europe/Paris",
    "CEST": "Europe/Paris",
    "BST": "Europe/London",
}


_HAS_DATE = re.compile(r"\d{4}|\d{1,2}[/.-]\d{1,2}[/.-]\d{2,4}")


def find_time_column(columns: list[str], name: str, sample: dict | None = None) -> str:
    """The time column: time-like names (``Time``, ``Timestamp``, ``Date``, ``TimePDT``...).

    With several candidates, the first whose values carry a date wins (Weather Underground
    daily files have ``TimePDT`` with clock times only and ``DateUTC`` with full stamps).
    """
    exact = [c for c in columns if _TIME_NAMES.match(str(c))]
    prefixed = [c for c in columns if _TIME_PREFIX.match(str(c)) and c not in exact]
    candidates = exact + prefixed
    if not candidates:
        raise DataError(
            "no time column found",
            file=name,
            line=1,
            expected="a column named Time, Timestamp, Date, DateTime... (or pass time_column=)",
            found="columns " + ", ".join(repr(str(c)) for c in columns),
        )
    if sample is not None and len(candidates) > 1:
        for col in candidates:
            values = [str(v) for v in sample.get(col, [])[:5]]
            if values and all(_HAS_DATE.search(v) for v in values):
                return col
    return candidates[0]


_HAS_CLOCK = re.compile(r"\d{1,2}:\d{2}")
_DATE_ONLY = re.compile(r"^\s*date\s*$", re.IGNORECASE)
_TIME_ONLY = re.compile(r"^\s*(time|clock|hour)\s*(\(.*\)|\[.*\])?\s*$", re.IGNORECASE)


def date_and_time_columns(columns: list[str], sample: dict) -> tuple[str, str] | None:
    """``("Date", "Time")`` when a date column without clock times sits beside a time column."""
    dates = [c for c in columns if _DATE_ONLY.match(str(c))]
    clocks = [c for c in columns if _TIME_ONLY.match(str(c))]
    if not dates or not clocks:
        return None
    date_values = [str(v) for v in sample.get(dates[0], [])[:5]]
    clock_values = [str(v) for v in sample.get(clocks[0], [])[:5]]
    if any(_HAS_CLOCK.search(v) for v in date_values):
        return None
    if clock_values and all(_HAS_CLOCK.search(v) for v in clock_values):
        return dates[0], clocks[0]
    return None


def zone_from_column_name(column: str) -> str | None:
    """IANA zone for a zone abbreviation at the end of a column name (``TimePDT``)."""
    m = re.search(r"(?:time|date|stamp)[\s_(\[]*([A-Za-z]{1,5})[)\]]?\s*$", column, re.I)
    if not m:
        return None
    return ABBREVIATIONS.get(m.group(1).upper())


def resolve_tz(tz, latitude=None, longitude=None):
    """Turn a ``tz`` argument into something pandas can localise with (or None)."""
    if tz is None:
        return None
    if isinstance(tz, dt.tzinfo):
        return tz
    text = str(tz).strip()
    if text.lower() == "from_geography":
        if latitude is None or longitude is None:
            raise DataError(
                "tz='from_geography' needs the site's latitude and longitude",
                expected="latitude= and longitude= [deg]",
                found=f"latitude={latitude}, longitude={longitude}",
            )
        zone = iana_zone(latitude, longitude)
        if zone is None:
            raise DataError(
                "no time zone is known at this location",
                expected="a location on land",
                found=f"{latitude}, {longitude}",
            )
        return zone
    m = _FIXED_OFFSET.match(text)
    if m:
        sign = -1 if m.group(1) == "-" else 1
        delta = dt.timedelta(hours=int(m.group(2)), minutes=int(m.group(3) or 0))
        return dt.timezone(sign * delta)
    return check_tz(
        text, expected="an IANA name such as 'America/Chicago', 'UTC-6' or 'from_geography'"
    )


def parse_times(
    values: pd.Series, time_format: str | None, name: str, column: str, lines: np.ndarray
) -> pd.DatetimeIndex:
    """Parse time stamps; raise :class:`DataError` at the first one that does not parse.

    ``time_format`` is a strptime format, ``"epoch_s"``/``"epoch_ms"``, or None (ISO 8601
    first, then pandas' inference).
    """
    text = values.astype(str).str.strip()
    if time_format in ("epoch_s", "epoch_ms"):
        nums = pd.to_numeric(text, errors="coerce")
        parsed = pd.to_datetime(nums, unit=time_format[-1] if time_format == "epoch_s" else "ms")
        parsed = parsed.dt.tz_localize("UTC")
    elif time_format:
        parsed = pd.to_datetime(text, format=time_format, errors="coerce")
    else:
        parsed = _infer(text)
    bad = np.flatnonzero(parsed.isna().to_numpy())
    if bad.size:
        i = int(bad[0])
        raise DataError(
            "a time stamp cannot be read",
            file=name,
            line=int(lines[i]),
            column=column,
            expected=f"a time in format {time_format!r}" if time_format else "a date and time",
            found=repr(text.iloc[i]),
        )
    return pd.DatetimeIndex(parsed)


def _infer(text: pd.Series) -> pd.Series:
    try:
        parsed = pd.to_datetime(text, format="ISO8601", errors="raise")
        if parsed.notna().all():
            return parsed
    except (ValueError, TypeError):
        pass
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            return pd.to_datetime(text, errors="coerce")
        except (ValueError, TypeError):  # mixed offsets
            return pd.to_datetime(text, errors="coerce", utc=True)


def to_utc(
    times: pd.DatetimeIndex, tz, issues: list[str], name: str = "<buffer>", column=None
) -> pd.DatetimeIndex:
    """Localise naive local times with the DST policy of this module, then convert to UTC."""
    if times.tz is not None:
        return times.tz_convert("UTC")
    if tz is None:
        raise DataError(
            "the time stamps have no time zone",
            file=name,
            column=column,
            expected="tz= an IANA name (e.g. 'America/Chicago'), 'UTC', 'UTC-6' or "
            "'from_geography'",
            found=f"local times such as {times[0]}",
        )
    probe = times.tz_localize(tz, ambiguous="NaT", nonexistent="shift_forward")
    ambiguous = np.asarray(probe.isna())
    is_dst = np.zeros(len(times), dtype=bool)
    if ambiguous.any():
        amb_values = pd.Series(times[ambiguous])
        is_dst[ambiguous] = amb_values.groupby(amb_values).cumcount().to_numpy() == 0
        issues.append(
            f"{int(ambiguous.sum())} time stamps in the repeated hour at the end of summer time "
            f"(from {times[ambiguous][0]}) were read as summer time on their first appearance "
            "and standard time after."
        )
    missing = times.tz_localize(tz, ambiguous=is_dst, nonexistent="NaT")
    gap = np.asarray(missing.isna())
    if gap.any():
        issues.append(
            f"{int(gap.sum())} time stamps fall in the hour skipped when summer time starts "
            f"(first {times[gap][0]}); they were moved forward by the skipped hour."
        )
    local = times.tz_localize(tz, ambiguous=is_dst, nonexistent=pd.Timedelta(hours=1))
    return local.tz_convert("UTC")
