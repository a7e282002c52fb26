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
from core.exodata import _clean, _timeparse
from core.exodata._source import PathOrBuffer, read_text
from core.units import check_quantity, to_base
from core.variables import Variable, lookup

ColumnMap = dict[str, tuple[str, str | None] | str]

_DELIMITERS = (",", ";", "\t", "|")
_BR = re.compile(r"\s*<br\s*/?>\s*$", re.IGNORECASE)
_DECIMAL_COMMA = re.compile(r"^-?\d+,\d+$")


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
    raw_columns: tuple[str, ...] = (),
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
    raw_columns : tuple of str
        Extra columns read as plain numbers under their own name (tokens and gaps handled, no
        unit, no bounds), e.g. rate bounds whose unit the caller converts.

    Returns
    -------
    (DataFrame, dict)
        Metadata: ``file, encoding, delimiter, decimal, time_column, time_format, tz, rows,
        start, end, step_s, columns`` (per CSV column: variable, unit, missing, clipped,
        removed, filled) ``gaps`` (variable, start, hours), ``duplicates, unsorted, issues``.
    """
    text, name, encoding = read_text(path_or_buffer)
    _check_kind(text, name)
    table, lines, delim, dec = _parse_table(text, name, delimiter, decimal)
    meta = {"file": name, "encoding": encoding, "delimiter": delim, "decimal": dec}
    df, more = _pipeline(
        table, lines, name, column_map, time_column, time_format, tz, latitude, longitude,
        dec, replace, max_gap, resample, raw_columns,
    )  # fmt: skip
    meta.update(more)
    return df, meta


def peek_csv(path_or_buffer: PathOrBuffer, n: int = 20) -> tuple[list[str], pd.DataFrame]:
    """Column names and the first ``n`` rows (as text) of a CSV, for a mapping table in the UI.

    Uses the same decoding, delimiter and ``<br />`` handling as :func:`read_csv`; pass the
    result to :func:`core.exodata.suggest_mapping`.
    """
    text, name, _ = read_text(path_or_buffer)
    _check_kind(text, name)
    table, _, _, _ = _parse_table(text, name, None, None)
    return list(table.columns), table.head(n).reset_index(drop=True)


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


def _parse_table(text: str, name: str, delimiter: str | None, decimal: str | None):
    numbered = [(i + 1, _BR.sub("", ln)) for i, ln in enumerate(text.splitlines())]
    numbered = [(i, ln) for i, ln in numbered if ln.strip()]
    if len(numbered) < 2:
        raise DataError(
            "the file has no data rows",
            file=name,
            expected="a header line and at least one data row",
            found=f"{len(numbered)} non-empty line(s)",
        )
    sample = [ln for _, ln in numbered[:50]]
    delim = delimiter or _sniff_delimiter(sample, name)
    body = "\n".join(ln for _, ln in numbered)
    try:
        table = pd.read_csv(
            io.StringIO(body),
            sep=delim,
            dtype=str,
            keep_default_na=False,
            skipinitialspace=True,
            engine="c",
        )
    except pd.errors.ParserError as exc:
        m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", str(exc))
        if not m:
            raise DataError("the file cannot be parsed as CSV", file=name, found=str(exc)) from None
        raise DataError(
            "wrong number of fields in a row",
            file=name,
            line=numbered[int(m.group(2)) - 1][0],
            expected=f"{m.group(1)} fields separated by {delim!r}",
            found=f"{m.group(3)} fields",
        ) from None
    if not isinstance(table.index, pd.RangeIndex):  # rows have more fields than the header
        _check_extra_fields(numbered, delim, name)
        with warnings.catch_warnings():  # "loss of data": only empty trailing fields, checked
            warnings.simplefilter("ignore", pd.errors.ParserWarning)
            table = pd.read_csv(
                io.StringIO(body), sep=delim, dtype=str, keep_default_na=False,
                skipinitialspace=True, engine="c", index_col=False,
            )  # fmt: skip
    table.columns = [str(c).strip() for c in table.columns]
    lines = np.array([i for i, _ in numbered[1 : len(table) + 1]])
    dec = decimal or _sniff_decimal(table, delim)
    return table, lines, delim, dec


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


def _sniff_delimiter(sample: list[str], name: str) -> str:
    best, best_score = None, 0
    for d in _DELIMITERS:
        rows = list(csv.reader(sample, delimiter=d))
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


def _sniff_decimal(table: pd.DataFrame, delim: str) -> str:
    if delim == ",":
        return "."
    head = table.head(50)
    for col in head.columns:
        if head[col].astype(str).str.strip().str.match(_DECIMAL_COMMA).any():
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


def _pipeline(
    table, lines, name, column_map, time_column, time_format, tz, latitude, longitude,
    decimal, replace, max_gap, resample, raw_columns=(),
):  # fmt: skip
    issues: list[str] = []
    columns = list(table.columns)
    sample = {c: table[c].head(5).tolist() for c in columns}
    if time_column is None:
        pair = _timeparse.date_and_time_columns(columns, sample)
        time_column = pair if pair else _timeparse.find_time_column(columns, name, sample)
    if isinstance(time_column, tuple | list):  # separate date and time columns
        for col in time_column:
            _require_column(col, columns, name, "the time column")
        date_col, clock_col = time_column
        table = table.copy()
        table["__time__"] = (
            table[date_col].astype(str).str.strip() + " " + table[clock_col].astype(str).str.strip()
        )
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
        times = pd.DatetimeIndex(raw_times)
    else:
        times = _timeparse.parse_times(raw_times, time_format, name, tcol, lines)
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

    gap_limit = pd.Timedelta(max_gap)
    if resample is not None:
        step = pd.Timedelta(resample)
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
        "time_format": time_format,
        "tz": None if zone is None else str(zone),
        "rows": len(table),
        "start": df.index[0],
        "end": df.index[-1],
        "step_s": step_s,
        "columns": col_meta,
        "gaps": gaps,
        "duplicates": n_dup,
        "unsorted": unsorted,
        "issues": issues,
    }
    return df, meta


def _dur(td: pd.Timedelta) -> str:
    hours = td / pd.Timedelta(hours=1)
    if hours >= 1:
        return f"{hours:g} h"
    return f"{td / pd.Timedelta(minutes=1):g} min"
