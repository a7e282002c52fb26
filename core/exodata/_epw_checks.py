"""The EPW format: its field table, and the checks of its rows and header values.

Split from :mod:`core.exodata.epw` (which re-exports the public names): every check raises a
:class:`~core.errors.DataError` naming the file, the line, the field (``field 7
(weaTDryBul)``), what was expected and what was found.
"""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata._clean import apply_bounds
from core.variables import lookup

#: Study years accepted (``year=``, or the rows' own years of an actual-year file) [year].
YEAR_RANGE = (1900, 2100)
#: Years a row may carry at all (a TMY row's year only says where the month came from).
ROW_YEAR_RANGE = (1, 9999)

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
_DATE_FIELDS = ("year", "month", "day", "hour", "minute")


def _check_year_argument(year, path_or_buffer) -> int | None:
    if year is None:
        return None
    from core.exodata._source import source_name

    ok = isinstance(year, int | np.integer) and not isinstance(year, bool)
    if isinstance(year, float | np.floating) and math.isfinite(year) and year == int(year):
        year, ok = int(year), True
    if not ok or not YEAR_RANGE[0] <= int(year) <= YEAR_RANGE[1]:
        raise DataError(
            "the study year is out of range",
            file=source_name(path_or_buffer),
            column="year",
            expected=f"an integer year from {YEAR_RANGE[0]} to {YEAR_RANGE[1]}",
            found=repr(year),
        )
    return int(year)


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


def _label(col: int) -> str:
    """``field 7 (weaTDryBul)``: how an error names an EPW field."""
    if col <= len(_DATE_FIELDS):
        label = _DATE_FIELDS[col - 1]
    else:
        label = VARIABLE_MAP.get(col) or _EXTRA_NUMERIC.get(col) or _TEXT_FIELDS.get(col, "")
    return f"field {col} ({label})"


def _to_numbers(raw: pd.DataFrame, name: str) -> dict[int, np.ndarray]:
    """Make every numeric field float in place; return ``{field: blank mask}``.

    Blank data fields are missing values; a blank date field, text or a non-finite number
    (``inf``, ``nan``, ``1e400``) is a :class:`DataError`.
    """
    blanks: dict[int, np.ndarray] = {}
    for col in raw.columns:
        if col in _TEXT_FIELDS:
            continue
        series = raw[col]
        if pd.api.types.is_numeric_dtype(series):
            values = series.to_numpy(dtype=np.float64, copy=True)
            blank = np.zeros(len(values), dtype=bool)
        else:
            texts = series.astype(str).str.strip()
            blank = (texts == "").to_numpy()
            values = pd.to_numeric(texts.where(~blank, "0"), errors="coerce").to_numpy(
                copy=True,
                dtype=np.float64
            )
            if col <= len(_DATE_FIELDS) and blank.any():
                i = int(np.flatnonzero(blank)[0])
                raise DataError(
                    "a date field is empty",
                    file=name,
                    line=HEADER_LINES + i + 1,
                    column=_label(col),
                    expected="an integer",
                    found="an empty field",
                )
        bad = np.flatnonzero(~np.isfinite(values) & ~blank)
        if bad.size:
            i = int(bad[0])
            text = str(series.iloc[i]).strip()
            raise DataError(
                "text in a numeric field" if _is_text(text) else "a number is not finite",
                file=name,
                line=HEADER_LINES + i + 1,
                column=_label(col),
                expected="a finite number",
                found=repr(text[:40]),
            )
        values[blank] = np.nan
        raw[col] = values
        if blank.any():
            blanks[col] = blank
    return blanks


def _is_text(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return True
    return False


def _check_dates(raw: pd.DataFrame, name: str) -> None:
    """Year, month, day, hour and minute are integers; years within :data:`ROW_YEAR_RANGE`."""
    for col, label in enumerate(_DATE_FIELDS, start=1):
        values = raw[col].to_numpy(dtype=np.float64)
        bad = np.flatnonzero(values != np.round(values))
        if col == 1 and not bad.size:
            lo, hi = ROW_YEAR_RANGE
            bad = np.flatnonzero((values < lo) | (values > hi))
        if bad.size:
            i = int(bad[0])
            raise DataError(
                f"the {label} of a data row is not a whole number in range",
                file=name,
                line=HEADER_LINES + i + 1,
                column=_label(col),
                expected="a whole number"
                + (f" from {ROW_YEAR_RANGE[0]} to {ROW_YEAR_RANGE[1]}" if col == 1 else ""),
                found=f"{values[i]:g}",
            )
        raw[col] = values.astype(np.int64)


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


def _apply_bounds(frame: pd.DataFrame, issues: list[str]) -> dict[str, dict[str, int]]:
    """The glossary's physical range on every column, as for CSV columns (clip near, remove
    far); return ``{column: {"clipped": n, "removed": n}}`` for the columns touched."""
    out: dict[str, dict[str, int]] = {}
    for col in frame.columns:
        var = lookup(col)
        values, clipped, removed = apply_bounds(frame[col].to_numpy(dtype=np.float64), var)
        if not clipped and not removed:
            continue
        frame[col] = values
        out[col] = {"clipped": clipped, "removed": removed}
        lo = "-inf" if var.minimum is None else f"{var.minimum:g}"
        hi = "inf" if var.maximum is None else f"{var.maximum:g}"
        parts = [f"{n} {what}" for n, what in ((clipped, "clipped to the range"),
                                                (removed, "far outside it removed")) if n]  # fmt: skip
        issues.append(
            f"{col}: values outside the physical range [{lo}, {hi}] {var.unit}: "
            + " and ".join(parts)
            + "."
        )
    return out
