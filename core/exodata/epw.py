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
import datetime as dt
import io
from functools import lru_cache

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata._source import PathOrBuffer, read_text

#: Upper bound of the default study year for multi-year (TMY) files, fixed for reproducibility.
LATEST_DEFAULT_YEAR = 2025

N_FIELDS = 35
HEADER_LINES = 8

# (1-based field, variable, scale, offset, missing code: values >= code are missing)
# base value = raw * scale + offset. Radiation "Wh/m2" per hour is the mean rate [W/m2].
FIELDS: tuple[tuple[int, str, float, float, float | None], ...] = (
    (7, "weaTDryBul", 1.0, 273.15, 99.9),  # degC -> K
    (8, "weaTDewPoi", 1.0, 273.15, 99.9),  # degC -> K
    (9, "weaRelHum", 0.01, 0.0, 999.0),  # percent -> 1
    (10, "weaPAtm", 1.0, 0.0, 999999.0),  # Pa
    (11, "weaHExtHor", 1.0, 0.0, 9999.0),  # extraterrestrial horizontal Wh/m2 -> W/m2
    (12, "weaHExtNor", 1.0, 0.0, 9999.0),  # extraterrestrial direct normal
    (13, "weaHHorIR", 1.0, 0.0, 9999.0),  # horizontal infrared
    (14, "weaHGloHor", 1.0, 0.0, 9999.0),
    (15, "weaHDirNor", 1.0, 0.0, 9999.0),
    (16, "weaHDifHor", 1.0, 0.0, 9999.0),
    (17, "weaIllGloHor", 1.0, 0.0, 999900.0),  # lux
    (18, "weaIllDirNor", 1.0, 0.0, 999900.0),
    (19, "weaIllDifHor", 1.0, 0.0, 999900.0),
    (20, "weaLumZen", 1.0, 0.0, 9999.0),  # cd/m2
    (21, "weaWinDir", np.pi / 180.0, 0.0, 999.0),  # deg -> rad
    (22, "weaWinSpe", 1.0, 0.0, 999.0),  # m/s
    (23, "weaNTot", 0.1, 0.0, 99.0),  # tenths -> 1
    (24, "weaNOpa", 0.1, 0.0, 99.0),
    (25, "weaVis", 1000.0, 0.0, 9999.0),  # km -> m
    (26, "weaCelHei", 1.0, 0.0, 99999.0),  # m
    (29, "weaPreWatCon", 0.001, 0.0, 999.0),  # precipitable water mm -> m
    (30, "weaAerOptDep", 1.0, 0.0, 0.999),  # aerosol optical depth [1] as written
    (31, "weaSnoDep", 0.01, 0.0, 999.0),  # cm -> m
    (32, "weaDaySinSno", 86400.0, 0.0, 99.0),  # days -> s
    (33, "weaAlb", 1.0, 0.0, 999.0),  # [1]
    (34, "weaLiqPre", 0.001, 0.0, 999.0),  # mm -> m
)
#: EPW field (1-based) -> glossary name, the reader's VARIABLE_MAP.
VARIABLE_MAP: dict[int, str] = {f[0]: f[1] for f in FIELDS}
#: Columns that ReaderTMY3 reads half an interval late (interval means).
SHIFTED_RADIATION = ("weaHGloHor", "weaHDirNor", "weaHDifHor")
# Fields kept per row in metadata["text_fields"] rather than as glossary columns.
_TEXT_FIELDS = {6: "flags", 28: "present_weather_codes"}
_EXTRA_NUMERIC = {27: "present_weather_observation", 35: "liquid_precipitation_quantity_h"}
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
        Study year that replaces the years of the rows (see the module docstring).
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
        does not name).
    """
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
    raw = pd.read_csv(
        io.StringIO("\n".join(body)),
        header=None,
        names=[f"f{i}" for i in range(1, N_FIELDS + 1)],
        dtype={f"f{k}": str for k in _TEXT_FIELDS},
        skipinitialspace=True,
        engine="c",
        na_filter=False,
    )
    raw.columns = list(range(1, N_FIELDS + 1))
    _check_numeric(raw, name)
    _check_length(raw, meta, name)
    issues: list[str] = []
    index, keep, study_year, source_years = _build_index(raw, meta, name, year, issues)
    raw = raw.loc[keep].reset_index(drop=True)
    index = index[keep]
    frame, missing = _to_base_units(raw)
    frame.index = index
    extra = {**_TEXT_FIELDS, **_EXTRA_NUMERIC}
    text_fields = pd.DataFrame({v: raw[k].to_numpy() for k, v in extra.items()}, index=index)
    has_feb29 = bool(((raw[2] == 2) & (raw[3] == 29)).any())
    if calendar.isleap(study_year) and not has_feb29:
        frame, text_fields = _fill_leap_day(frame, text_fields, study_year, meta, issues)
    dt_s = 3600.0 / meta["records_per_hour"]
    if shift_radiation:
        full_year = len(frame) * dt_s >= 365 * 86400
        for col in SHIFTED_RADIATION:
            values = frame[col].to_numpy()
            nxt = np.roll(values, -1)
            if not full_year:
                nxt[-1] = values[-1]
            frame[col] = 0.5 * (values + nxt)
    _fix_precipitable_water(frame, issues)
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
        }
    )
    return frame, meta


def _num(value: str, name: str, line: int, column: str, expected: str) -> float:
    try:
        return float(value)
    except ValueError:
        raise DataError(
            "a header value is not a number",
            file=name,
            line=line,
            column=column,
            expected=expected,
            found=repr(value),
        ) from None


def _parse_header(lines: list[str], name: str) -> dict:
    first = lines[0].strip() if lines else ""
    if not first.upper().startswith("LOCATION"):
        raise DataError(
            "this is not an EPW weather file",
            file=name,
            line=1,
            expected="a first line starting with 'LOCATION,'",
            found=repr(first[:60]),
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
    period = [f.strip() for f in lines[7].split(",")]
    if not period[0].upper().startswith("DATA PERIODS") or len(period) < 7:
        raise DataError(
            "the DATA PERIODS header line is missing or incomplete",
            file=name,
            line=8,
            expected="'DATA PERIODS,1,1,Data,Sunday, 1/ 1,12/31'",
            found=repr(lines[7][:60]),
        )
    rph = int(_num(period[2], name, 8, "records per hour", "an integer 1..60"))
    if rph < 1 or 60 % rph:
        raise DataError(
            "invalid records per hour",
            file=name,
            line=8,
            expected="a divisor of 60",
            found=str(rph),
        )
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


def _check_field_counts(body: list[str], name: str) -> None:
    counts = np.fromiter((ln.count(",") for ln in body), dtype=np.int64, count=len(body))
    bad = np.flatnonzero(counts != N_FIELDS - 1)
    if bad.size:
        i = int(bad[0])
        raise DataError(
            "wrong number of fields in a data row"
            + (" (the file looks truncated)" if i == len(body) - 1 else ""),
            file=name,
            line=HEADER_LINES + i + 1,
            expected=f"{N_FIELDS} comma-separated fields",
            found=f"{counts[i] + 1} fields",
        )


def _check_numeric(raw: pd.DataFrame, name: str) -> None:
    for col in raw.columns:
        if col in _TEXT_FIELDS or pd.api.types.is_numeric_dtype(raw[col]):
            continue
        values = pd.to_numeric(raw[col], errors="coerce")
        bad = np.flatnonzero(values.isna().to_numpy())
        i = int(bad[0]) if bad.size else 0
        label = VARIABLE_MAP.get(col) or ("year", "month", "day", "hour", "minute")[col - 1]
        raise DataError(
            "text in a numeric field",
            file=name,
            line=HEADER_LINES + i + 1,
            column=f"field {col} ({label})",
            expected="a number",
            found=repr(str(raw[col].iloc[i])),
        )


def _period_days(meta: dict) -> int | None:
    try:
        m0, d0 = (int(x) for x in meta["period_start"].split("/")[:2])
        m1, d1 = (int(x) for x in meta["period_end"].split("/")[:2])
        start = dt.date(2001, m0, d0)
        end = dt.date(2001 if (m1, d1) >= (m0, d0) else 2002, m1, d1)
    except ValueError:
        return None
    return (end - start).days + 1


def _check_length(raw: pd.DataFrame, meta: dict, name: str) -> None:
    days = _period_days(meta)
    if days is None:
        return
    expected = days * 24 * meta["records_per_hour"]
    feb29 = int(((raw[2] == 2) & (raw[3] == 29)).sum()) // (24 * meta["records_per_hour"])
    if len(raw) < expected:
        raise DataError(
            "the EPW file is truncated",
            file=name,
            line=HEADER_LINES + len(raw),
            expected=f"{expected} data rows for the period {meta['period_start']} to "
            f"{meta['period_end']}",
            found=f"{len(raw)} rows",
        )
    if len(raw) > expected + feb29 * 24 * meta["records_per_hour"]:
        raise DataError(
            "the EPW file has more rows than its DATA PERIODS line announces",
            file=name,
            line=HEADER_LINES + expected + 1,
            expected=f"{expected} data rows",
            found=f"{len(raw)} rows",
        )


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
            found=str(exc),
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


def _to_base_units(raw: pd.DataFrame) -> tuple[pd.DataFrame, dict[str, int]]:
    data: dict[str, np.ndarray] = {}
    missing: dict[str, int] = {}
    for field, var, scale, offset, code in FIELDS:
        values = raw[field].to_numpy(dtype=np.float64)
        if code is not None:
            mask = values >= code - 1e-9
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
