"""Any CSV (or DataFrame) whose columns map to glossary variables, into the data contract.

``read_csv`` finds the delimiter (``,`` ``;`` tab ``|``) and a decimal comma, decodes UTF-8 (with
or without a byte-order mark) or Latin-1, finds the time column, parses and localises the times
(policy in :mod:`core.exodata._timeparse`), cleans the values and fills or reports gaps (policy
in :mod:`core.exodata._clean`), converts to base units, and optionally resamples to a regular
grid. Everything it changed is described in ``metadata["issues"]`` in sentences for the UI.
"""

from __future__ import annotations

import csv
import io
import re
import warnings

import numpy as np
import pandas as pd

from core.errors import DataError, UnitError
from core.exodata import _clean, _timeformat, _timeparse, formats
from core.exodata._source import PathOrBuffer
from core.units import check_quantity, to_base
from core.variables import Variable, lookup

ColumnMap = dict[str, tuple[str, str | None] | str]

_DELIMITERS = (",", ";", "\t", "|")
_BR = re.compile(r"\s*<br\s*/?>\s*$", re.IGNORECASE)
_DECIMAL_COMMA = re.compile(r"^[-+]?(?:\d{1,3}(?:\.\d{3})+|\d+),\d+$")


def read_csv(
    path_or_buffer: PathOrBuffer,
    column_map: ColumnMap,
    time_column: str | tuple[str, str] | None = None,
    time_format: str | None = None,
    tz=None,
    *,
    latitude: float | None = None,
    longitude: float | None = None,
    delimiter: str | None = None,
    decimal: str | None = None,
    replace: dict[str, float | None] | None = None,
    max_gap: str | pd.Timedelta = "2h",
    resample: str | pd.Timedelta | None = None,
    resample_off_grid_only: bool = False,
    raw_columns: tuple[str, ...] = (),
    sheet: str | int | None = None,
) -> tuple[pd.DataFrame, dict]:
    """Read a CSV file into a UTC-indexed DataFrame of glossary variables in base units.

    Parameters
    ----------
    path_or_buffer : path, bytes or file-like
        The CSV (a Streamlit upload works as is).
    column_map : dict
        ``{csv_column: (variable, unit)}``, e.g. ``{"TemperatureF": ("weaTDryBul", "degF")}``;
        a unit of None means the variable's base unit. Unmapped columns are ignored.
    time_column : str or (str, str), optional
        Name of the time column, or ``(date_column, clock_column)`` to combine; default: a
        ``Date`` + ``Time`` pair when the ``Date`` column has no clock time, else the first
        column named like Time, Timestamp, Date...
    time_format : str, optional
        strptime format (``"%m/%d/%Y %I:%M %p"``), ``"epoch_s"``/``"epoch_ms"``, or None to infer.
    tz : str, optional
        Zone of naive time stamps: IANA name, ``"UTC-6"``, ``"UTC"`` or ``"from_geography"``.
    latitude, longitude : float, optional
        [deg] site, for ``tz="from_geography"``.
    delimiter, decimal : str, optional
        Override the detected field delimiter and decimal mark.
    replace : dict, optional
        Extra cell tokens: ``{"Calm": 0, "T": None}`` (None means missing), in source units.
    max_gap : str or Timedelta
        Longest gap that is interpolated (default 2 h); longer gaps stay missing.
    resample : str or Timedelta, optional
        Regular step of the result (``"15min"``, ``"1h"``); None keeps the file's time stamps.
    resample_off_grid_only : bool
        Resample only when the rows are not already every ``resample`` on its whole multiples
        (UTC), so that a study reads its data once whatever their step. The metadata say which
        (``resampled``) and the spacing of the rows read (``source_step_s``, median) [s].
    raw_columns : tuple of str
        Extra columns read as plain numbers under their own name (tokens and gaps handled, no
        unit, no bounds), e.g. rate bounds whose unit the caller converts.
    sheet : str or int, optional
        The sheet of a workbook (name or position; default the first).

    The file may also be a ``.csv.gz``, a ZIP holding one CSV, a workbook (``.xlsx``, ``.xls``,
    ``.ods``) or Parquet, recognised by content (:mod:`core.exodata.formats`); a file over the
    upload limit is refused.

    Returns
    -------
    (DataFrame, dict)
        Metadata: ``file, format, sheet, encoding, delimiter, decimal, time_column,
        time_format`` (the format used, inferred or given), ``tz, rows,
        start, end, step_s, columns`` (per CSV column: variable, unit, missing, clipped,
        removed, filled) ``gaps`` (variable, start, hours), ``duplicates, unsorted, issues``.
    """
    source = formats.open_table(path_or_buffer, sheet=sheet)
    if source.frame is not None:
        table, lines, delim, dec = source.frame, source.lines, None, "."
    else:
        _check_kind(source.text, source.name)
        table, lines, delim, dec = _parse_table(
            source.text, source.name, delimiter, decimal, as_text=False,
            text_columns=_names(time_column),
        )  # fmt: skip
    name = source.name
    meta = {
        "file": name,
        "format": source.format,
        "sheet": source.sheet,
        "encoding": source.encoding,
        "delimiter": delim,
        "decimal": dec,
    }
    df, more = _pipeline(
        table, lines, name, column_map, time_column, time_format, tz, latitude, longitude,
        dec, replace, max_gap, resample, raw_columns, resample_off_grid_only,
    )  # fmt: skip
    more["issues"] = source.notes + more["issues"]
    meta.update(more)
    return df, meta


def peek_csv(
    path_or_buffer: PathOrBuffer, n: int = 20, *, sheet: str | int | None = None
) -> tuple[list[str], pd.DataFrame]:
    """Column names and the first ``n`` rows (as text) of a table, for a mapping table in the UI.

    Reads only the head of the file (about :data:`core.exodata.formats.HEAD_BYTES` of text, more
    only when ``n`` rows need it; the first rows of a sheet or a Parquet file), with the same
    formats, decoding, delimiter and ``<br />`` handling as :func:`read_csv`; pass the result to
    :func:`core.exodata.suggest_mapping`.
    """
    source = formats.open_table(path_or_buffer, sheet=sheet, head=True)
    if source.frame is not None:
        head = source.frame.head(n)
        text = pd.DataFrame({c: _peek_text(head[c]) for c in head.columns}, dtype=object)
        return list(head.columns), text.reset_index(drop=True)
    _check_kind(source.text, source.name)
    text = source.text
    if source.truncated and text.count("\n") < n + 2:  # long rows: read more of the file
        text = formats.open_table(path_or_buffer, sheet=sheet).text
    table, _, _, _ = _parse_table(text, source.name, None, None, as_text=True, nrows=n)
    return list(table.columns), table.head(n).reset_index(drop=True)


def _peek_text(column: pd.Series) -> list[str]:
    if pd.api.types.is_datetime64_any_dtype(column):
        return ["" if pd.isna(v) else str(v) for v in column]
    if pd.api.types.is_numeric_dtype(column):
        return ["" if pd.isna(v) else f"{v:g}" for v in column]
    return ["" if v is None else str(v) for v in column]


def from_frame(
    frame: pd.DataFrame,
    column_map: ColumnMap,
    time_column: str | None = None,
    time_format: str | None = None,
    tz=None,
    *,
    latitude: float | None = None,
    longitude: float | None = None,
    replace: dict[str, float | None] | None = None,
    max_gap: str | pd.Timedelta = "2h",
    resample: str | pd.Timedelta | None = None,
    raw_columns: tuple[str, ...] = (),
    name: str = "<DataFrame>",
) -> tuple[pd.DataFrame, dict]:
    """The :func:`read_csv` pipeline for a DataFrame (time in a column or the index)."""
    table = frame.copy()
    if time_column is None and isinstance(table.index, pd.DatetimeIndex):
        time_column = "__index__"
        table = table.reset_index(names="__index__")
    table = table.reset_index(drop=True)
    table.columns = [str(c) for c in table.columns]
    lines = np.arange(len(table)) + 1  # "line" = row number for a DataFrame
    df, meta = _pipeline(
        table, lines, name, column_map, time_column, time_format, tz, latitude, longitude,
        ".", replace, max_gap, resample, raw_columns,
    )  # fmt: skip
    meta["file"] = name
    return df, meta


# ---- parsing the text ------------------------------------------------------------------------


_BR_ANY = re.compile("<br", re.IGNORECASE)
_BLANK_LINE = re.compile(r"\n[ \t\r]*\n")
_NUMERIC = re.compile(r"^\s*[-+]?[\d.,]*\d[\d.,]*(?:[eE][-+]?\d+)?\s*$")
#: Longest field the csv module reads (its default ``field_size_limit``) [characters].
FIELD_LIMIT = 131_072
#: Most rows a resampled result may have (a year of 10-second steps is 3.2 million).
MAX_ROWS = 20_000_000


def _parse_table(
    text: str,
    name: str,
    delimiter: str | None,
    decimal: str | None,
    *,
    as_text: bool = True,
    nrows: int | None = None,
    text_columns: tuple[str, ...] = (),
):
    """The table of a CSV text, the file line of each row, the delimiter and decimal mark.

    Every column is read as text, or with ``as_text=False`` (what :func:`read_csv` does) the
    columns whose sample rows are all numbers are read as numbers by pandas' parser (fast) and
    the others as text for the token and unit policies.
    """
    body = text.rstrip()
    if _needs_numbering(body):  # number the lines one by one
        numbered = [(i + 1, _BR.sub("", ln)) for i, ln in enumerate(body.splitlines())]
        numbered = [(i, ln) for i, ln in numbered if ln.strip()]
        body = "\n".join(ln for _, ln in numbered)
        first_lines = [i for i, _ in numbered[:51]]
        sample = [ln for _, ln in numbered[:51]]
    else:
        numbered = None
        sample = [ln.rstrip("\r") for ln in body[:400_000].split("\n", 51)[:51]]
        first_lines = list(range(1, len(sample) + 1))
    if len(sample) < 2:
        raise DataError(
            "the file has no data rows",
            file=name,
            expected="a header line and at least one data row",
            found=f"{len(sample)} non-empty line(s)",
        )
    sample = sample[:50]
    delim = delimiter or _sniff_delimiter(sample, name, first_lines)
    rows = _rows(sample, delim, name, first_lines)
    dec = decimal or _sniff_decimal(rows, delim)
    header = rows[0]
    if as_text:
        dtype = str
    else:
        # pandas infers the rest: text stays text, numbers become numbers. Only time columns
        # that look like numbers (epochs, 20230101) are held as text. (A dtype for a text
        # column would only slow the C parser down.)
        numeric = {
            col
            for k, col in enumerate(header)
            if any(len(r) > k and r[k].strip() for r in rows[1:])
            and all(_NUMERIC.match(r[k]) or not r[k].strip() for r in rows[1:] if len(r) > k)
        }
        dtype = {c: str for c in numeric if c in text_columns or _timeparse.is_time_name(c)}
    spaced = any(f"{delim} " in ln for ln in sample)
    options = {
        "sep": delim, "dtype": dtype, "keep_default_na": False, "skipinitialspace": spaced,
        "engine": "c", "decimal": dec, "thousands": "." if dec == "," else None,
        "na_values": None if as_text else [""], "nrows": nrows,
    }  # fmt: skip
    data = body.encode("utf-8")  # the C parser reads bytes faster than a text stream
    try:
        table = pd.read_csv(io.BytesIO(data), encoding="utf-8", **options)
    except pd.errors.ParserError as exc:
        m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", str(exc))
        if not m:
            raise DataError("the file cannot be parsed as CSV", file=name, found=str(exc)[:200]) from None
        line = int(m.group(2))
        raise DataError(
            "wrong number of fields in a row",
            file=name,
            line=numbered[line - 1][0] if numbered else line,
            expected=f"{m.group(1)} fields separated by {delim!r}",
            found=f"{m.group(3)} fields",
        ) from None
    if not isinstance(table.index, pd.RangeIndex):  # rows have more fields than the header
        if numbered is None:
            numbered = list(enumerate(body.split("\n"), 1))
        _check_extra_fields(numbered, delim, name)
        with warnings.catch_warnings():  # "loss of data": only empty trailing fields, checked
            warnings.simplefilter("ignore", pd.errors.ParserWarning)
            table = pd.read_csv(io.BytesIO(data), encoding="utf-8", index_col=False, **options)
    table.columns = [str(c).strip() for c in table.columns]
    if numbered is not None:
        lines = np.array([i for i, _ in numbered[1 : len(table) + 1]])
    else:
        lines = np.arange(2, len(table) + 2)
    return table, lines, delim, dec


def _names(time_column) -> tuple[str, ...]:
    if time_column is None:
        return ()
    return tuple(time_column) if isinstance(time_column, tuple | list) else (time_column,)


def _needs_numbering(body: str) -> bool:
    """Whether the text has ``<br />`` line ends, blank lines or old Mac line ends, so that
    its lines must be numbered one by one (the fast path numbers rows from line 2)."""
    if not body or body[0].isspace() or _BR_ANY.search(body) or _BLANK_LINE.search(body):
        return True
    return "\r" in body and body.count("\r") != body.count("\r\n")


def _rows(sample: list[str], delim: str, name: str, first_lines: list[int]) -> list[list[str]]:
    """The sample lines split into fields (the header first)."""
    try:
        return [[f.strip() for f in r] for r in csv.reader(sample, delimiter=delim)]
    except csv.Error:
        _field_too_long(sample, name, first_lines)
        raise


def _field_too_long(sample: list[str], name: str, first_lines: list[int]) -> None:
    for line, text in zip(first_lines, sample, strict=False):
        if len(text) > FIELD_LIMIT:
            raise DataError(
                "a field is too long",
                file=name,
                line=line,
                expected=f"fields of at most {FIELD_LIMIT:,} characters",
                found=f"a line of {len(text):,} characters",
            )
    raise DataError(
        "the file cannot be parsed as CSV",
        file=name,
        expected="fields separated by a delimiter, with balanced quotes",
        found=repr(sample[0][:60]),
    )


def _check_extra_fields(numbered: list[tuple[int, str]], delim: str, name: str) -> None:
    """Pandas turns the first column into an index when every data row has more fields than
    the header. Empty extra fields (a delimiter at the end of each row) are dropped; a real
    value beyond the header is an error at its line."""
    rows = csv.reader((ln for _, ln in numbered), delimiter=delim)
    n_header = len(next(rows))
    for (line, _), row in zip(numbered[1:], rows, strict=False):
        if len(row) > n_header and any(f.strip() for f in row[n_header:]):
            raise DataError(
                "wrong number of fields in a row",
                file=name,
                line=line,
                expected=f"{n_header} fields separated by {delim!r}, as in the header",
                found=f"{len(row)} fields",
            )


def _check_kind(text: str, name: str) -> None:
    head = text[:2000]
    if head.startswith("PK") or "\x00" in head:
        raise DataError(
            "this is not a text table",
            file=name,
            line=1,
            expected="a CSV text file",
            found="binary content" + (" (a ZIP archive, e.g. an FMU)" if head[:2] == "PK" else ""),
        )
    if head.lstrip().upper().startswith("LOCATION,"):
        raise DataError(
            "this is an EPW weather file, not a CSV table (read it as EPW)",
            file=name,
            line=1,
            expected="a CSV with a header row of column names",
            found=repr(head.splitlines()[0][:60]),
        )


def _sniff_delimiter(sample: list[str], name: str, first_lines: list[int]) -> str:
    best, best_score = None, 0
    for d in _DELIMITERS:
        try:
            rows = list(csv.reader(sample, delimiter=d))
        except csv.Error:
            _field_too_long(sample, name, first_lines)
        width = len(rows[0])
        if width < 2:
            continue
        # a row fits the header with as many fields, or more that are empty (trailing delimiter)
        fits = [len(r) == width or not "".join(r[width:]).strip() for r in rows]
        consistent = sum(fits) / len(rows)
        score = consistent * width
        if consistent > 0.5 and score > best_score:
            best, best_score = d, score
    if best is None:
        raise DataError(
            "cannot tell how the columns are separated",
            file=name,
            line=1,
            expected="a header with fields separated by ',', ';', tab or '|'",
            found=repr(sample[0][:60]),
        )
    return best


def _sniff_decimal(rows: list[list[str]], delim: str) -> str:
    """``,`` when a sample cell is a number with a decimal comma (``12,5``, ``1.234,5``)."""
    if delim == ",":
        return "."
    for row in rows[1:]:
        if any(_DECIMAL_COMMA.match(f) for f in row):
            return ","
    return "."


# ---- the pipeline ----------------------------------------------------------------------------


def _raw_variable(column: str) -> Variable:
    """A stand-in glossary entry for a column read as a plain number."""
    return Variable(column, "ratio", "1", f"raw column {column}", "raw")


def _require_column(col, columns: list[str], name: str, what: str) -> None:
    """Raise :class:`DataError` (header line, the column, the columns there are) unless
    ``col`` is one of ``columns``."""
    if col not in columns:
        raise DataError(
            f"{what} is not in the file",
            file=name,
            line=1,
            column=str(col),
            expected="one of " + ", ".join(repr(c) for c in columns),
            found="no such column",
        )


def _resolve_map(column_map: ColumnMap, columns: list[str], name: str, raw_columns=()):
    out: list[tuple[str, Variable, str]] = []
    for col in raw_columns:
        _require_column(col, columns, name, "a column")
        out.append((col, _raw_variable(col), "1"))
    lower = {c.lower(): c for c in columns}
    seen: dict[str, str] = {}
    for col, spec in column_map.items():
        actual = col if col in columns else lower.get(str(col).strip().lower())
        if actual is None:
            _require_column(col, columns, name, "a mapped column")
        variable, unit = (spec, None) if isinstance(spec, str) else tuple(spec)
        try:
            var = lookup(variable)
        except DataError as exc:
            raise DataError(
                exc.message, file=name, column=actual, expected=exc.expected, found=exc.found
            ) from None
        unit = var.unit if unit in (None, "") else unit
        try:
            check_quantity(unit, var.quantity, column=actual)
        except UnitError as exc:
            raise UnitError(
                exc.message, file=name, column=actual, expected=exc.expected, found=exc.found
            ) from None
        if var.name in seen:
            raise DataError(
                f"two columns map to {var.name}",
                file=name,
                column=actual,
                expected="one column per variable",
                found=f"'{seen[var.name]}' and '{actual}'",
            )
        seen[var.name] = actual
        out.append((actual, var, unit))
    if not out and not raw_columns:
        raise DataError(
            "no columns are mapped to variables",
            file=name,
            expected="column_map with at least one column",
            found="an empty map",
        )
    return out


def _fmt(ts: pd.Timestamp, tz) -> str:
    local = ts.tz_convert(tz) if tz is not None else ts
    return local.strftime("%Y-%m-%d %H:%M") + (f" {local.strftime('%Z')}" if tz else " UTC")


def _list(stamps, tz, n=3) -> str:
    shown = [_fmt(t, tz) for t in stamps[:n]]
    more = f" and {len(stamps) - n} more" if len(stamps) > n else ""
    return ", ".join(shown) + more


def on_grid(index: pd.DatetimeIndex, step: float) -> bool:
    """True when the stamps are ``step`` [s] apart, with no row missing, on whole multiples of
    ``step`` after the epoch (UTC), so that period bounds fall on samples."""
    seconds = (index - pd.Timestamp(0, tz="UTC")).total_seconds().to_numpy()
    return bool(
        np.allclose(np.diff(seconds), step)
        and np.allclose(np.mod(seconds + 0.5 * step, step), 0.5 * step)
    )


def _pipeline(
    table, lines, name, column_map, time_column, time_format, tz, latitude, longitude,
    decimal, replace, max_gap, resample, raw_columns=(), off_grid_only=False,
):  # fmt: skip
    issues: list[str] = []
    gap_limit = _duration(max_gap, "max_gap", zero=True)
    step = None if resample is None else _duration(resample, "resample")
    columns = list(table.columns)
    sample = {c: _sample_text(table[c]) for c in columns}
    if time_column is None:
        pair = _timeparse.date_and_time_columns(columns, sample)
        time_column = pair if pair else _timeparse.find_time_column(columns, name, sample)
    if isinstance(time_column, tuple | list):  # separate date and time columns
        for col in time_column:
            _require_column(col, columns, name, "the time column")
        date_col, clock_col = time_column
        table = table.copy()
        table["__time__"] = _cell_strings(table[date_col]) + " " + _cell_strings(table[clock_col])
        issues.append(
            f"Date and time were combined from the columns '{date_col}' and '{clock_col}'."
        )
        columns = [c for c in columns if c not in (date_col, clock_col)] + ["__time__"]
        tcol = "__time__"
    else:
        tcol = time_column
    _require_column(tcol, columns, name, "the time column")
    try:
        zone = _timeparse.resolve_tz(tz, latitude, longitude)
    except DataError as exc:
        raise DataError(
            exc.message, file=name, column=tcol, expected=exc.expected, found=exc.found
        ) from None
    if zone is None:
        guess = _timeparse.zone_from_column_name(tcol)
        if guess is not None:
            zone = guess
            issues.append(f"Times were read as {guess} from the column name '{tcol}'.")
    mapping = _resolve_map(column_map, [c for c in columns if c != tcol], name, raw_columns)
    raw_times = table[tcol]
    if isinstance(raw_times.dtype, pd.DatetimeTZDtype) or pd.api.types.is_datetime64_any_dtype(
        raw_times
    ):
        times, outside = _timeformat.to_ns(pd.DatetimeIndex(raw_times))
        used_format = None
        if outside.size:
            _timeparse.outside(raw_times.astype(str), int(outside[0]), name, tcol, lines)
        if times.isna().any():
            i = int(np.flatnonzero(times.isna())[0])
            raise DataError(
                "a time stamp is missing", file=name, line=int(lines[i]), column=tcol,
                expected="a date and time", found="an empty cell",
            )  # fmt: skip
    else:
        times, used_format = _timeparse.read_times(
            raw_times, time_format, name, tcol, lines, issues
        )
    utc = _timeparse.to_utc(times, zone, issues, name, tcol)
    display_tz = zone if zone is not None else (times.tz if times.tz is not None else None)

    data: dict[str, np.ndarray] = {}
    col_meta: dict[str, dict] = {}
    for col, var, unit in mapping:
        values, n_tokens, n_units = _clean.to_numbers(
            table[col], decimal, replace, name, col, lines, unit=None if var.kind == "raw" else unit
        )
        values, _ = to_base(values, unit, var.quantity, column=col)
        values = np.asarray(values, dtype=float)
        _clean.check_infinite(values, var, name, col, lines)
        values, clipped, removed = _clean.apply_bounds(values, var)
        data[var.name] = values
        col_meta[col] = {
            "variable": var.name,
            "unit": unit,
            "base_unit": var.unit,
            "missing": int(np.isnan(values).sum()) - removed,
            "tokens": n_tokens,
            "clipped": clipped,
            "removed": removed,
        }
        if n_units:
            issues.append(
                f"{n_units} cells of '{col}' carried the unit {unit} after the number; "
                "it was removed."
            )
        if clipped:
            issues.append(
                f"{clipped} values of '{col}' slightly outside the physical range of "
                f"{var.name} were clipped to it."
            )
        if removed:
            issues.append(
                f"{removed} values of '{col}' far outside the physical range of {var.name} "
                "were treated as missing."
            )
    df = pd.DataFrame(data, index=utc)

    order = np.argsort(df.index.asi8, kind="stable")
    unsorted = bool((np.diff(df.index.asi8) < 0).any())
    if unsorted:
        first_bad = int(np.flatnonzero(np.diff(df.index.asi8) < 0)[0]) + 1
        issues.append(
            f"The rows were not in time order (first at line {int(lines[first_bad])}); "
            "they were sorted."
        )
        df = df.iloc[order]
    dup = df.index.duplicated(keep="first")
    n_dup = int(dup.sum())
    if n_dup:
        stamps = df.index[dup].unique()
        df = df.groupby(level=0, sort=True).mean()
        issues.append(f"{n_dup} duplicate timestamps at {_list(stamps, display_tz)} were averaged.")
    df.index.name = None
    df.index = pd.DatetimeIndex(df.index).as_unit("ns")

    source_step_s = float(np.median(np.diff(df.index.asi8)) / 1e9) if len(df) > 1 else None
    if step is not None and off_grid_only and on_grid(df.index, step.total_seconds()):
        step = None
    if step is not None:
        if (df.index[-1] - df.index[0]) / step > MAX_ROWS:
            raise DataError(
                "the argument resample makes too many rows",
                file=name,
                expected=f"at most {MAX_ROWS:,} steps over {df.index[0]} to {df.index[-1]}",
                found=f"resample={resample!r}",
            )
        grid = pd.date_range(df.index[0].ceil(step), df.index[-1].floor(step), freq=step)
        grid = grid.as_unit("ns")
        if grid.empty:
            raise DataError(
                "the data span less than one resampling step",
                file=name,
                expected=f"data over more than {_dur(step)}",
                found=f"{df.index[0]} to {df.index[-1]}",
            )
        by_var = {var.name: var for _, var, _ in mapping}
        df = pd.DataFrame(
            {
                c: _clean.resample_column(
                    df[c], grid, step, _clean.method_for(by_var[c]), gap_limit
                )
                for c in df.columns
            },
            index=grid,
        )
    elif len(df) > 2:
        spacing = np.diff(df.index.asi8)
        median = float(np.median(spacing))
        for k in np.flatnonzero(spacing > max(2 * median, gap_limit.value)):
            hours = spacing[k] / 3.6e12
            issues.append(
                f"No rows for {hours:.1f} h between {_fmt(df.index[k], display_tz)} and "
                f"{_fmt(df.index[k + 1], display_tz)}."
            )
    gaps: list[dict] = []
    col_of = {m["variable"]: c for c, m in col_meta.items()}
    for c in df.columns:
        filled_series, filled, long_gaps = _clean.fill_gaps(
            df[c], gap_limit, circular=c.startswith("weaWinDir")
        )
        df[c] = filled_series
        col_meta[col_of[c]]["filled"] = filled
        if filled:
            issues.append(
                f"{filled} missing values of '{col_of[c]}' in gaps up to {_dur(gap_limit)} "
                "were interpolated."
            )
        for start, length in long_gaps:
            gaps.append({"variable": c, "start": start, "hours": length / pd.Timedelta(hours=1)})
            issues.append(
                f"A gap of {_dur(length)} in '{col_of[c]}' from {_fmt(start, display_tz)} "
                "was left empty."
            )
    step_s = float(np.median(np.diff(df.index.asi8)) / 1e9) if len(df) > 1 else None
    meta = {
        "time_column": time_column if tcol == "__time__" else tcol,
        "time_format": used_format,
        "tz": None if zone is None else str(zone),
        "rows": len(table),
        "start": df.index[0],
        "end": df.index[-1],
        "step_s": step_s,
        "source_step_s": source_step_s,
        "resampled": step is not None,
        "columns": col_meta,
        "gaps": gaps,
        "duplicates": n_dup,
        "unsorted": unsorted,
        "issues": issues,
    }
    return df, meta


def _duration(value, argument: str, zero: bool = False) -> pd.Timedelta:
    """A duration argument (``"15min"``, ``"2h"``, a Timedelta), or a sentence naming it."""
    expected = f"a {'non-negative' if zero else 'positive'} duration such as '15min' or '2h'"
    try:
        td = pd.Timedelta(value)
    except (ValueError, TypeError, OverflowError):
        td = None
    if td is None or pd.isna(td) or td < pd.Timedelta(0) or (td == pd.Timedelta(0) and not zero):
        raise DataError(
            f"the argument {argument} is not a usable duration", expected=expected,
            found=f"{argument}={value!r}",
        )  # fmt: skip
    return td


def _sample_text(column: pd.Series) -> list[str]:
    """The first cells of a column as text (a date cell of a workbook as its date)."""
    return _cell_strings(column.head(5)).tolist()


def _cell_strings(column: pd.Series) -> pd.Series:
    """A column as stripped text; datetimes all at midnight as dates (``2024-01-16``)."""
    if pd.api.types.is_datetime64_any_dtype(column):
        stamps = pd.DatetimeIndex(column)
        fmt = "%Y-%m-%d" if (stamps == stamps.normalize()).all() else "%Y-%m-%d %H:%M:%S"
        return pd.Series(stamps.strftime(fmt), index=column.index).fillna("")
    return column.astype(str).str.strip()


def _dur(td: pd.Timedelta) -> str:
    hours = td / pd.Timedelta(hours=1)
    if hours >= 1:
        return f"{hours:g} h"
    return f"{td / pd.Timedelta(minutes=1):g} min"
