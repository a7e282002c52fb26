"""Find, parse and localise the time column of a table.

Policy for local clock times (stated once, used by every tabular reader):

* **Time zone.** ``tz`` is an IANA name (``America/Chicago``), a fixed offset (``UTC-6``,
  ``UTC+05:30``), ``"UTC"``, or ``"from_geography"`` (offline lookup from latitude/longitude).
  Time stamps that carry their own offset (ISO 8601 ``+02:00``, ``Z``) are converted from it and
  ``tz`` is used only if they do not. With no ``tz`` and no offset, a zone written in the column
  name (``TimePDT``, ``DateUTC``) is used and reported; otherwise the reader refuses to guess.
* **DST gap (spring forward).** A local time that does not exist (02:30 on the changeover day) is
  moved forward by the length of the gap (to 03:30) and reported.
* **Formats.** Inferred from a sample of the column and checked on all of it (see
  :func:`parse_times`); rows in another format are read on their own and reported; a column
  of clock times without dates, a time outside 1678-2262, ``now`` or ``today`` are refused.
* **Repeated hour (fall back).** A local time that occurs twice is read as summer time the first
  time it appears in the file and as standard time every later time; the count is reported.
"""

from __future__ import annotations

import datetime as dt
import re
import warnings

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata import _timeformat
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


def is_time_name(column: str) -> bool:
    """Whether a column name looks like a time, date or clock column."""
    text = str(column)
    return any(p.match(text) for p in (_TIME_NAMES, _TIME_PREFIX, _DATE_ONLY, _TIME_ONLY))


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
        hours, minutes = int(m.group(2)), int(m.group(3) or 0)
        if hours > 14 or minutes >= 60 or (hours == 14 and minutes):
            raise DataError(
                "the argument tz is an offset out of range",
                expected="an offset between UTC-14 and UTC+14, e.g. 'UTC-6' or 'UTC+05:30'",
                found=repr(text),
            )
        return dt.timezone(sign * dt.timedelta(hours=hours, minutes=minutes))
    return check_tz(
        text, expected="an IANA name such as 'America/Chicago', 'UTC-6' or 'from_geography'"
    )


_CLOCK_ONLY = re.compile(r"^\d{1,2}:\d{2}(?::\d{2}(?:\.\d+)?)?\s*(?:[AaPp]\.?[Mm]\.?)?$")
_MONTH_NAME = re.compile(r"(?:jan|feb|mar|apr|may|jun|jul|aug|sep|oct|nov|dec)", re.IGNORECASE)
NAT_NS = np.iinfo(np.int64).min
_EPOCH_NS = {"epoch_s": 1_000_000_000, "epoch_ms": 1_000_000}


def parse_times(
    values: pd.Series,
    time_format: str | None,
    name: str,
    column: str,
    lines: np.ndarray,
    issues: list[str] | None = None,
) -> pd.DatetimeIndex:
    """Parse time stamps; raise :class:`DataError` at the first one that cannot be read.

    ``time_format`` is a strptime format, ``"epoch_s"``/``"epoch_ms"``, or None to infer it:
    ISO 8601 (with or without offsets), or the strptime format that reads a sample of the
    column (first, last and evenly spaced rows: 12-hour clock, day-first, two-digit years...),
    checked on the whole column. When two formats read every row (day-first or month-first
    with days up to 12), the one whose times run in order over the shorter span wins, and the
    choice is reported. Rows that do not follow the format are read one by one and reported;
    a row that still cannot be read, a time outside 1678-2262 (the range of a nanosecond
    clock) and a column of clock times without dates are errors naming the line.
    """
    times, _ = read_times(values, time_format, name, column, lines, issues)
    return times


def read_times(
    values: pd.Series,
    time_format: str | None,
    name: str,
    column: str,
    lines: np.ndarray,
    issues: list[str] | None = None,
) -> tuple[pd.DatetimeIndex, str]:
    """:func:`parse_times` and the format used (``"ISO8601"``, a strptime format, ``epoch_*``)."""
    issues = [] if issues is None else issues
    where = {"file": name, "column": column}
    if time_format in _EPOCH_NS:
        return _epoch(values, time_format, where, lines), time_format
    text = _as_text(values)
    empty = np.flatnonzero((text == "").to_numpy())
    if empty.size:
        raise DataError(
            "a time stamp is missing", line=int(lines[empty[0]]), expected="a date and time",
            found="an empty cell", **where,
        )  # fmt: skip
    if time_format:
        if not _timeformat.has_date(time_format):
            raise DataError(
                "time_format has no date",
                column=column,
                expected="a format with the date, e.g. '%Y-%m-%d %H:%M'",
                found=repr(time_format),
            )
        formats = [time_format]
    else:
        sample = text.iloc[_timeformat.sample_positions(len(text))].tolist()
        if all(_CLOCK_ONLY.match(v) for v in sample):
            raise DataError(
                "the times have no date",
                line=int(lines[0]),
                expected="a date with each time (e.g. '2023-03-12 02:15'), or "
                "time_column=(date column, time column)",
                found=repr(text.iloc[0]),
                **where,
            )
        formats = _timeformat.infer_formats(sample) or _partial_formats(sample)
    best = None
    for fmt in formats[:4]:
        times, out_of_range = _timeformat.parse_with(text, fmt)
        score = _timeformat.order_score(times)
        if best is None or score < best[0]:
            best = (score, fmt, times, out_of_range)
    if best is None:  # no known format: pandas' general parser, stamp by stamp (slow)
        nat = pd.DatetimeIndex(np.full(len(text), NAT_NS).view("datetime64[ns]"))
        times = _one_by_one(text, nat, np.arange(len(text)), None, where, lines, issues)
        return times, None
    _, fmt, times, out_of_range = best
    if len(formats) > 1 and not time_format:
        others = ", ".join(repr(f) for f in formats[:4] if f != fmt)
        issues.append(
            f"The times of '{column}' could also be read as {others}; {fmt!r} was used (its "
            "times run in order over the shortest span, month before day when equal); pass "
            "time_format= to choose."
        )
    if out_of_range.size:
        outside(text, int(out_of_range[0]), name, column, lines)
    bad = np.flatnonzero(times.isna())
    if bad.size:
        times = _one_by_one(text, times, bad, fmt, where, lines, issues)
    return times, fmt


def _as_text(values: pd.Series) -> pd.Series:
    if pd.api.types.is_numeric_dtype(values):
        values = values.astype(object).where(values.notna(), "")
    text = values.astype(str).str.strip()
    return text.where(values.notna(), "").reset_index(drop=True)


def outside(text: pd.Series, i: int, name: str, column: str, lines) -> None:
    """Raise the error for a time out of the nanosecond range at position ``i``."""
    raise DataError(
        "a time stamp is outside the years a time index can hold",
        line=int(lines[i]),
        expected="a time between 1678-01-01 and 2262-04-11",
        found=repr(text.iloc[i]),
        file=name,
        column=column,
    )


def _epoch(values: pd.Series, time_format: str, where: dict, lines) -> pd.DatetimeIndex:
    text = _as_text(values)
    nums = pd.to_numeric(text, errors="coerce").to_numpy(dtype=float)
    ns_per = _EPOCH_NS[time_format]
    with np.errstate(invalid="ignore", over="ignore"):
        ok = np.isfinite(nums) & (np.abs(nums) * ns_per < 9.2e18)
    bad = np.flatnonzero(~ok)
    if bad.size:
        i = int(bad[0])
        unit = "seconds" if time_format == "epoch_s" else "milliseconds"
        raise DataError(
            "a time stamp cannot be read" if not np.isfinite(nums[i]) else
            "a time stamp is outside the years a time index can hold",
            line=int(lines[i]),
            expected=f"{unit} since 1970-01-01 UTC, before 2262-04-11",
            found=repr(text.iloc[i]),
            **where,
        )  # fmt: skip
    micro = np.round(nums * (ns_per // 1000)).astype(np.int64) * 1000
    return pd.DatetimeIndex(micro.view("datetime64[ns]")).tz_localize("UTC")


def _partial_formats(sample: list[str]) -> list[str]:
    """The format that reads most of the sample (at least half), when none reads all of it."""
    distinct = list(dict.fromkeys(sample))
    tried = dict.fromkeys(f for v in distinct[:5] for f in _timeformat.candidates_for(v))
    counts = {f: sum(_timeformat.strptime_ok(f, v) for v in distinct) for f in tried}
    good = sorted((f for f, c in counts.items() if c >= 0.5 * len(distinct)),
                  key=lambda f: -counts[f])  # fmt: skip
    return good[:1]


def _second_format(text, times, bad, fmt):
    """Many rows in a second format: infer it from them and parse them vectorised."""
    rest = text.iloc[bad].reset_index(drop=True)
    sample = rest.iloc[_timeformat.sample_positions(len(rest))].tolist()
    formats = [f for f in _timeformat.infer_formats(sample) if f != fmt]
    if not formats:
        return times
    more, _ = _timeformat.parse_with(rest, formats[0])
    if (more.tz is not None) != (times.tz is not None):
        return times
    values = times.asi8.copy()
    ok = ~more.isna()
    values[bad[ok]] = more.asi8[ok]
    out = pd.DatetimeIndex(values.view("datetime64[ns]"))
    return out.tz_localize("UTC") if times.tz is not None else out


def _one_by_one(text, times, bad, fmt, where, lines, issues) -> pd.DatetimeIndex:
    """Read the rows that did not follow ``fmt``: a second format when many rows share one,
    else one at a time (a date is required)."""
    dayfirst = bool(fmt) and "%d" in fmt and "%m" in fmt and fmt.index("%d") < fmt.index("%m")
    first_bad = bad
    if fmt is None:  # every row: stamps with an offset make an aware column
        aware = _timeformat.OFFSET.search(text.iloc[0]) is not None
        times = times.tz_localize("UTC") if aware else times
    aware = times.tz is not None
    if bad.size > 100 and fmt is not None:
        times = _second_format(text, times, bad, fmt)
        bad = bad[times.isna()[bad]]
    values = times.asi8.copy()
    failed = []
    read: dict[str, int | None] = {}
    for i in bad:
        raw = text.iloc[i]
        if raw not in read:
            read[raw] = _read_one(raw, dayfirst, aware)
        value = read[raw]
        if value is None:
            failed.append(i)
        elif value == "outside":
            outside(text, int(i), where['file'], where['column'], lines)
        else:
            values[i] = value
    if failed:
        i = int(failed[0])
        raise DataError(
            "a time stamp cannot be read",
            line=int(lines[i]),
            expected=f"a time in format {fmt!r} like the other rows" if fmt else "a date and time",
            found=repr(text.iloc[i]),
            **where,
        )
    out = pd.DatetimeIndex(values.view("datetime64[ns]"))
    out = out.tz_localize("UTC") if aware else out
    bad = first_bad
    i = int(bad[0])
    if fmt is None:
        issues.append(
            f"The time format of '{where['column']}' is not one MPC Studio knows (first "
            f"{text.iloc[0]!r}, read as {out[0].strftime('%Y-%m-%d %H:%M:%S')}); each stamp was "
            "read on its own, which is slow: pass time_format= for a large file."
        )
        return out
    issues.append(
        f"{bad.size} time stamps of '{where['column']}' did not follow the format {fmt!r} of "
        f"the others (first at line {int(lines[i])}: {text.iloc[i]!r}); they were read on their "
        f"own (that one as {out[i].strftime('%Y-%m-%d %H:%M:%S')})."
    )
    return out


def _read_one(raw: str, dayfirst: bool, aware: bool):
    """One stamp by pandas' general parser: ns since 1970 (UTC when ``aware``), ``"outside"``
    for a time out of range, None when it cannot be read, has no date, or has an offset in a
    column without (or none in a column with)."""
    if not _HAS_DATE.search(raw) and not (_MONTH_NAME.search(raw) and re.search(r"\d", raw)):
        return None  # no date: never "today", "now" or a clock time dated today
    try:
        with warnings.catch_warnings():  # "Parsing dates in %d/%m/%Y format..."
            warnings.simplefilter("ignore", UserWarning)
            ts = pd.Timestamp(pd.to_datetime(raw, dayfirst=dayfirst))
    except (ValueError, TypeError, OverflowError) as exc:
        return "outside" if "OutOfBounds" in type(exc).__name__ else None
    if ts is pd.NaT or pd.isna(ts) or (ts.tzinfo is not None) != aware:
        return None
    if ts.tzinfo is not None:
        ts = ts.tz_convert("UTC").tz_localize(None)
    try:
        return int(ts.as_unit("ns").value)
    except (ValueError, OverflowError):
        return "outside"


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
