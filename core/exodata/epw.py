"""EnergyPlus weather files (EPW) into the data contract.

Time convention (the Modelica Buildings weather reader, ``ReaderTMY3``):

* An EPW row stamped hour ``h`` (1..24) of a day is the state at the *end* of that hour, ``h:00``
  local standard time (LST, no daylight saving). Hour 24 of 31 December is 1 January 00:00 of the
  next year. Sub-hourly files stamp the end of each interval, ``(h - 1):00 + minute``.
* The index is converted to UTC with the header's time-zone offset (``-6`` for Chicago, so the
  first row, 1 January 01:00 LST, is 07:00 UTC). The IANA zone (``metadata["tz"]``) is looked up
  offline from latitude and longitude (timezonefinder) for local display only.
* Global, direct normal and diffuse horizontal radiation are means over the interval *before*
  their stamp, i.e. best values half an interval earlier. Like ``ReaderTMY3`` (which reads them
  at ``t + 1800 s``), the value at index ``t`` is the linear interpolation half way between the
  rows stamped ``t`` and ``t + dt``: ``0.5 * (R(t) + R(t + dt))``. A full-year file wraps around
  (the year is periodic); a partial file holds its last value. ``shift_radiation=False`` keeps
  the raw interval means.

Study year: TMY files mix months from different years. ``year=None`` uses the file's year when
all rows share one year (an actual-year file); otherwise the most recent non-leap year not later
than :data:`LATEST_DEFAULT_YEAR` whose 1 January falls on the weekday in ``DATA PERIODS`` (2023
for a Sunday start), so weekday schedules match the file. Leap days: when the study year is a
leap year and the file has no 29 February, the day is filled with a copy of 28 February; when the
file has a 29 February and the study year has none, that day is dropped. Either is reported in
``metadata["issues"]``.

Missing-value codes (99.9 for temperatures, 999 for humidity, 9999 for radiation, 999999 for
illuminance and pressure...) become NaN; ``metadata["missing_counts"]`` counts them per column.
"""

from __future__ import annotations

import calendar
import csv
import datetime as dt
import io
import math
from functools import lru_cache

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata._epw_checks import (
    _EXTRA_NUMERIC,
    _TEXT_FIELDS,
    FIELDS,
    HEADER_LINES,
    N_FIELDS,
    ROW_YEAR_RANGE,
    SHIFTED_RADIATION,
    VARIABLE_MAP,
    YEAR_RANGE,
    _apply_bounds,
    _check_dates,
    _check_field_counts,
    _check_length,
    _check_year_argument,
    _label,
    _to_numbers,
)
from core.exodata._source import PathOrBuffer, read_text

#: Upper bound of the default study year for multi-year (TMY) files, fixed for reproducibility.
LATEST_DEFAULT_YEAR = 2025

__all__ = [
    "FIELDS", "HEADER_LINES", "LATEST_DEFAULT_YEAR", "N_FIELDS", "ROW_YEAR_RANGE",
    "SHIFTED_RADIATION", "VARIABLE_MAP", "YEAR_RANGE", "iana_zone", "read_epw",
]  # fmt: skip
_WEEKDAYS = ("monday", "tuesday", "wednesday", "thursday", "friday", "saturday", "sunday")


@lru_cache(maxsize=1)
def _tz_finder():
    from timezonefinder import TimezoneFinder

    return TimezoneFinder()


def iana_zone(latitude: float, longitude: float) -> str | None:
    """IANA time-zone name at a location (offline lookup), or None at sea or on bad input.

    Parameters
    ----------
    latitude : float
        [deg] north positive.
    longitude : float
        [deg] east positive.
    """
    try:
        return _tz_finder().timezone_at(lat=float(latitude), lng=float(longitude))
    except ValueError:
        return None


def read_epw(
    path_or_buffer: PathOrBuffer, year: int | None = None, shift_radiation: bool = True
) -> tuple[pd.DataFrame, dict]:
    """Read an EPW file into a UTC-indexed DataFrame in base units.

    Parameters
    ----------
    path_or_buffer : path, bytes or file-like
        The EPW file (a Streamlit upload works as is).
    year : int, optional
        Study year that replaces the years of the rows (see the module docstring), an integer
        in :data:`YEAR_RANGE` (1900..2100) [year].
    shift_radiation : bool
        Apply the Modelica Buildings half-interval shift to global, direct and diffuse radiation.

    Returns
    -------
    (DataFrame, dict)
        Columns ``weaTDryBul`` [K], ``weaRelHum`` [1], ``weaPAtm`` [Pa], radiation [W/m2],
        ``weaWinDir`` [rad], ``weaWinSpe`` [m/s], ``weaNTot``/``weaNOpa`` [1], ``weaCelHei`` [m]
        and the other numeric EPW fields (see :data:`FIELDS`). Metadata keys: ``city, state,
        country, source, wmo, latitude, longitude, tz_offset_hours, elevation, tz,
        missing_counts, year, source_years, records_per_hour, start_weekday, radiation_shift_s,
        issues, file, text_fields`` (per row: the data-source flags, present-weather
        observation and codes, and the liquid-precipitation quantity [h], which the glossary
        does not name), ``out_of_range`` (``{column: {"clipped": n, "removed": n}}``) and
        ``start_wrapped`` (True when 1 January 00:00 was taken from the last row, see below).

    Notes
    -----
    A full-year file that starts with hour 1 of 1 January has its first stamp at 01:00 LST,
    so a study starting at local midnight on 1 January would miss one sample. When the study
    year replaces the rows' years (a TMY, or any file read with ``year=``) the year is
    periodic: the last row (31 December hour 24, i.e. 1 January 00:00 of the next year) is
    also put at 1 January 00:00 of the study year (the TMY wrap), so the frame covers the
    whole closed year ``[1 Jan 00:00, 31 Dec 24:00]`` LST: 8761 hourly rows (8785 in a leap
    year). An actual-year file read with its own years is not wrapped (its 1 January 00:00
    belongs to the previous year's file). ``missing_counts`` count the file's rows.

    Raises
    ------
    DataError
        Naming file, line, field, what was expected and what was found, for a malformed file:
        wrong field counts, text or non-finite numbers (``inf``, ``nan``) in numeric fields,
        non-integer dates (month ``1.5``), dates or years out of range, a bad header. Blank
        data fields are missing values (like the EPW missing codes). Values outside the
        glossary's physical range are clipped when near it and removed (left empty) when far
        (the CSV readers' policy, :func:`core.exodata._clean.apply_bounds`), and reported in
        ``issues``.
    """
    year = _check_year_argument(year, path_or_buffer)
    text, name, _ = read_text(path_or_buffer)
    return _parse_epw(text, name, year=year, shift_radiation=shift_radiation)


def _parse_epw(
    text: str, name: str = "<buffer>", year: int | None = None, shift_radiation: bool = True
) -> tuple[pd.DataFrame, dict]:
    """Parse the text of an EPW file; see :func:`read_epw`."""
    lines = text.splitlines()
    meta = _parse_header(lines, name)
    body = lines[HEADER_LINES:]
    while body and not body[-1].strip():
        body.pop()
    if not body:
        raise DataError(
            "the EPW file has a header but no data rows",
            file=name,
            line=HEADER_LINES + 1,
            expected="hourly data rows",
            found="end of file",
        )
    _check_field_counts(body, name)
    try:
        raw = pd.read_csv(
            io.StringIO("\n".join(body)),
            header=None,
            names=[f"f{i}" for i in range(1, N_FIELDS + 1)],
            dtype={f"f{k}": str for k in _TEXT_FIELDS},
            skipinitialspace=True,
            engine="c",
            na_filter=False,
            quoting=csv.QUOTE_NONE,  # a quote is text like any other (fields are counted so)
        )
    except (pd.errors.ParserError, ValueError, OverflowError) as err:  # pragma: no cover
        raise DataError(
            "the data rows cannot be parsed", file=name, expected="comma-separated numbers",
            found=type(err).__name__,
        ) from None  # fmt: skip
    raw.columns = list(range(1, N_FIELDS + 1))
    blanks = _to_numbers(raw, name)
    _check_dates(raw, name)
    _check_length(raw, meta, name)
    issues: list[str] = []
    periodic = year is not None or not _is_actual_year(raw)  # the study year replaces the rows'
    index, keep, study_year, source_years = _build_index(raw, meta, name, year, issues)
    raw = raw.loc[keep].reset_index(drop=True)
    blanks = {k: v[keep] for k, v in blanks.items()}
    index = index[keep]
    frame, missing = _to_base_units(raw, blanks)
    _fix_precipitable_water(frame, issues)
    out_of_range = _apply_bounds(frame, issues)
    frame.index = index
    extra = {**_TEXT_FIELDS, **_EXTRA_NUMERIC}
    text_fields = pd.DataFrame({v: raw[k].to_numpy() for k, v in extra.items()}, index=index)
    has_feb29 = bool(((raw[2] == 2) & (raw[3] == 29)).any())
    if calendar.isleap(study_year) and not has_feb29:
        frame, text_fields = _fill_leap_day(frame, text_fields, study_year, meta, issues)
    dt_s = 3600.0 / meta["records_per_hour"]
    full_year = len(frame) * dt_s >= 365 * 86400
    if shift_radiation:
        for col in SHIFTED_RADIATION:
            values = frame[col].to_numpy()
            nxt = np.roll(values, -1)
            if not full_year:
                nxt[-1] = values[-1]
            frame[col] = 0.5 * (values + nxt)
    wrapped = periodic and full_year and _starts_the_year(raw)
    if wrapped:
        frame, text_fields = _wrap_start(frame, text_fields, dt_s)
    for col, count in missing.items():
        issues.append(f"{count} missing values of {col} (EPW missing-value code) are left empty.")
    meta.update(
        {
            "missing_counts": missing,
            "year": study_year,
            "source_years": source_years,
            "radiation_shift_s": -dt_s / 2 if shift_radiation else 0.0,
            "issues": issues,
            "file": name,
            "text_fields": text_fields,
            "out_of_range": out_of_range,
            "start_wrapped": wrapped,
        }
    )
    return frame, meta


def _starts_the_year(raw: pd.DataFrame) -> bool:
    """True when the first row is the first interval of 1 January."""
    first = raw.iloc[0]
    return bool(first[2] == 1 and first[3] == 1 and first[4] == 1 and first[5] in (0, 60))


def _wrap_start(
    frame: pd.DataFrame, text: pd.DataFrame, dt_s: float
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Put the last row (31 December 24:00 LST) also at 1 January 00:00 (the periodic year)."""
    stamp = frame.index[0] - pd.Timedelta(seconds=dt_s)
    head = frame.iloc[[-1]].copy()
    head.index = pd.DatetimeIndex([stamp])
    head_text = text.iloc[[-1]].copy()
    head_text.index = head.index
    return pd.concat([head, frame]), pd.concat([head_text, text])


def _num(value: str, name: str, line: int, column: str, expected: str) -> float:
    try:
        out = float(value)
    except ValueError:
        raise DataError(
            "a header value is not a number",
            file=name,
            line=line,
            column=column,
            expected=expected,
            found=repr(value[:40]),
        ) from None
    if not math.isfinite(out):
        raise DataError(
            "a header value is not a finite number",
            file=name,
            line=line,
            column=column,
            expected=expected,
            found=repr(value[:40]),
        )
    return out


def _parse_header(lines: list[str], name: str) -> dict:
    first = lines[0].strip() if lines else ""
    if not first.upper().startswith("LOCATION"):
        # the first line is not quoted: a path pointing elsewhere must not echo that file
        raise DataError(
            "this is not an EPW weather file",
            file=name,
            line=1,
            expected="a first line starting with 'LOCATION,'",
            found=f"a first line of {len(first)} characters that does not start so",
        )
    loc = [f.strip() for f in first.split(",")]
    if len(loc) < 10:
        raise DataError(
            "the LOCATION line is incomplete",
            file=name,
            line=1,
            expected="10 fields",
            found=f"{len(loc)} fields",
        )
    if len(lines) < HEADER_LINES:
        raise DataError(
            "the EPW header is truncated",
            file=name,
            line=len(lines),
            expected=f"{HEADER_LINES} header lines",
            found=f"{len(lines)} lines",
        )
    lat = _num(loc[6], name, 1, "latitude", "degrees north")
    lon = _num(loc[7], name, 1, "longitude", "degrees east")
    tz_off = _num(loc[8], name, 1, "time zone", "hours from UTC")
    elev = _num(loc[9], name, 1, "elevation", "metres")
    if not (-90 <= lat <= 90 and -180 <= lon <= 180 and -12 <= tz_off <= 14):
        raise DataError(
            "location out of range",
            file=name,
            line=1,
            expected="latitude in [-90, 90], longitude in [-180, 180], offset in [-12, 14]",
            found=f"{lat}, {lon}, {tz_off}",
        )
    if not -500 <= elev <= 9000:
        raise DataError(
            "elevation out of range",
            file=name,
            line=1,
            column="elevation",
            expected="metres in [-500, 9000]",
            found=str(elev),
        )
    period = [f.strip() for f in lines[7].split(",")]
    if not period[0].upper().startswith("DATA PERIODS") or len(period) < 7:
        raise DataError(
            "the DATA PERIODS header line is missing or incomplete",
            file=name,
            line=8,
            expected="'DATA PERIODS,1,1,Data,Sunday, 1/ 1,12/31'",
            found=repr(lines[7][:60]),
        )
    rph_value = _num(period[2], name, 8, "records per hour", "an integer 1..60")
    if rph_value != int(rph_value) or int(rph_value) < 1 or 60 % int(rph_value):
        raise DataError(
            "invalid records per hour",
            file=name,
            line=8,
            column="records per hour",
            expected="an integer that divides 60",
            found=repr(period[2][:40]),
        )
    rph = int(rph_value)
    weekday = period[4].lower() if period[4].lower() in _WEEKDAYS else None
    return {
        "city": loc[1],
        "state": loc[2],
        "country": loc[3],
        "source": loc[4],
        "wmo": loc[5],
        "latitude": lat,
        "longitude": lon,
        "tz_offset_hours": tz_off,
        "elevation": elev,
        "tz": iana_zone(lat, lon),
        "records_per_hour": rph,
        "start_weekday": weekday,
        "period_start": period[5].replace(" ", ""),
        "period_end": period[6].replace(" ", ""),
        "comments": [ln.split(",", 1)[1].strip() for ln in lines[5:7] if "," in ln],
    }


def _is_actual_year(raw: pd.DataFrame) -> bool:
    """True when the rows' own years form a calendar (one year, or two across 31 December)."""
    years = raw[1].to_numpy(dtype=np.int64)
    if (years == years[0]).all():
        return True
    wrap = np.concatenate([[0], np.cumsum(np.diff(raw[2].to_numpy()) < 0)])
    return bool((years == years[0] + wrap).all())


def _default_year(raw: pd.DataFrame, meta: dict) -> int:
    if _is_actual_year(raw):
        return int(raw[1].iloc[0])
    weekday = meta.get("start_weekday")
    for y in range(LATEST_DEFAULT_YEAR, LATEST_DEFAULT_YEAR - 28, -1):
        if calendar.isleap(y):
            continue
        if weekday is None or _WEEKDAYS[dt.date(y, 1, 1).weekday()] == weekday:
            return y
    return LATEST_DEFAULT_YEAR  # pragma: no cover - every weekday occurs within 28 years


def _build_index(
    raw: pd.DataFrame, meta: dict, name: str, year: int | None, issues: list[str]
) -> tuple[pd.DatetimeIndex, np.ndarray, int, list[int]]:
    source_years = sorted(int(y) for y in np.unique(raw[1].to_numpy()))
    study_year = int(year) if year is not None else _default_year(raw, meta)
    month = raw[2].to_numpy(dtype=np.int64)
    day = raw[3].to_numpy(dtype=np.int64)
    hour = raw[4].to_numpy(dtype=np.int64)
    minute = raw[5].to_numpy(dtype=np.int64)
    bad = np.flatnonzero((month < 1) | (month > 12) | (day < 1) | (day > 31) | (hour < 1))
    bad = bad if bad.size else np.flatnonzero((hour > 24) | (minute < 0) | (minute > 60))
    if bad.size:
        i = int(bad[0])
        raise DataError(
            "invalid date or hour in a data row",
            file=name,
            line=HEADER_LINES + i + 1,
            expected="month 1..12, day 1..31, hour 1..24, minute 0..60",
            found=f"{month[i]}/{day[i]} hour {hour[i]} minute {minute[i]}",
        )
    if year is None and _is_actual_year(raw):
        years = raw[1].to_numpy(dtype=np.int64)
        out = np.flatnonzero((years < YEAR_RANGE[0]) | (years > YEAR_RANGE[1]))
        if out.size:
            i = int(out[0])
            raise DataError(
                "the year of an actual-year file is out of range",
                file=name,
                line=HEADER_LINES + i + 1,
                column=_label(1),
                expected=f"a year from {YEAR_RANGE[0]} to {YEAR_RANGE[1]} (or read_epw(year=...))",
                found=str(years[i]),
            )
    else:  # a new year starts whenever the month goes back (a period across 31 December)
        wrap = np.concatenate([[0], np.cumsum(np.diff(month) < 0)])
        years = study_year + wrap
    keep = np.ones(len(raw), dtype=bool)
    feb29 = (month == 2) & (day == 29)
    leap = np.array([calendar.isleap(int(y)) for y in years]) if feb29.any() else None
    if leap is not None and (feb29 & ~leap).any():
        keep &= ~(feb29 & ~leap)
        issues.append(
            f"29 February rows were dropped because {study_year} is not a leap year "
            "(use year= a leap year to keep them)."
        )
    years, month, day = years[keep], month[keep], day[keep]
    hour, minute = hour[keep], minute[keep]
    try:
        dates = pd.to_datetime({"year": years, "month": month, "day": day})
    except (ValueError, OverflowError) as exc:
        raise DataError(
            "a data row has a date that does not exist",
            file=name,
            expected="valid calendar dates",
            found=str(exc)[:120],
        ) from None
    offset = hour * 3600 if meta["records_per_hour"] == 1 else (hour - 1) * 3600 + minute * 60
    local = pd.DatetimeIndex(dates) + pd.to_timedelta(offset, unit="s")
    utc = (local - pd.Timedelta(hours=meta["tz_offset_hours"])).tz_localize("UTC")
    steps = np.diff(utc.asi8)
    if (steps <= 0).any():
        i = int(np.flatnonzero(steps <= 0)[0]) + 1
        line = HEADER_LINES + int(np.flatnonzero(keep)[i]) + 1
        raise DataError(
            "the time stamps do not increase",
            file=name,
            line=line,
            expected=f"a time after {utc[i - 1]}",
            found=str(utc[i]),
        )
    full = np.zeros(len(raw), dtype="datetime64[ns]")
    full[keep] = utc.tz_localize(None).to_numpy()
    return pd.DatetimeIndex(full).tz_localize("UTC"), keep, study_year, source_years


def _to_base_units(
    raw: pd.DataFrame, blanks: dict[int, np.ndarray] | None = None
) -> tuple[pd.DataFrame, dict[str, int]]:
    """Base units; missing codes and blank fields become NaN, counted per column."""
    data: dict[str, np.ndarray] = {}
    missing: dict[str, int] = {}
    blanks = blanks or {}
    for field, var, scale, offset, code in FIELDS:
        values = raw[field].to_numpy(dtype=np.float64)
        mask = np.isnan(values) if field in blanks else np.zeros(len(values), dtype=bool)
        if code is not None:
            mask |= values >= code - 1e-9
        n = int(mask.sum())
        if n:
            values = np.where(mask, np.nan, values)
            missing[var] = n
        data[var] = values * scale + offset
    return pd.DataFrame(data), missing


def _fix_precipitable_water(frame: pd.DataFrame, issues: list[str]) -> None:
    """TMY3-derived EPWs write precipitable water in tenths of a millimetre, not millimetres.

    Nowhere on Earth exceeds about 80 mm, so a maximum above 100 mm can only be that scale.
    """
    pw = frame["weaPreWatCon"]
    if pw.max() > 0.1:
        frame["weaPreWatCon"] = pw / 10.0
        issues.append(
            f"precipitable water reaches {pw.max() * 1000:.0f} mm, which is impossible: read "
            "as tenths of a millimetre (the TMY3 converter's scale)."
        )


def _fill_leap_day(
    frame: pd.DataFrame, text: pd.DataFrame, year: int, meta: dict, issues: list[str]
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Insert 29 February as a copy of 28 February (local standard time days)."""
    off = pd.Timedelta(hours=meta["tz_offset_hours"])
    local = frame.index + off
    # a local day D covers the stamps (D 00:00, D+1 00:00]: the end-of-hour convention.
    day = (local - pd.Timedelta(seconds=1)).normalize()
    feb28 = day == pd.Timestamp(year, 2, 28, tz="UTC")
    if not feb28.any():
        return frame, text
    copy = frame.loc[feb28].copy()
    copy_text = text.loc[feb28].copy()
    # 1 March onwards already carries its leap-year date: the copy fills the 24 h gap exactly.
    copy.index = copy.index + pd.Timedelta(days=1)
    copy_text.index = copy.index
    issues.append(
        f"{year} is a leap year and the file has no 29 February: "
        "29 February repeats the data of 28 February."
    )
    return pd.concat([frame, copy]).sort_index(), pd.concat([text, copy_text]).sort_index()
