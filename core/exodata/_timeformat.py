"""Time formats of a text column: inferred from a sample, checked on the whole column, parsed
vectorised.

:func:`infer_formats` proposes the strptime formats that read every value of a sample (the
first, last and evenly spaced rows); :func:`parse_with` reads a whole column with one format:
fixed-width numeric formats (``%m/%d/%Y %I:%M %p`` with zero-padded fields) by arithmetic on
the bytes of the column, others by ``pandas.to_datetime`` with the format. Rows that do not
follow the format come back as NaT; the caller decides what to do with them.
"""

from __future__ import annotations

import datetime as dt
import re

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc

NAT = np.iinfo(np.int64).min

_DATES = (
    "%Y-%m-%d", "%Y/%m/%d", "%Y.%m.%d", "%m/%d/%Y", "%d/%m/%Y", "%m/%d/%y", "%d/%m/%y",
    "%d.%m.%Y", "%d.%m.%y", "%m-%d-%Y", "%d-%m-%Y", "%Y%m%d", "%d-%b-%Y", "%d %b %Y",
    "%b %d %Y", "%b %d, %Y", "%d-%b-%y",
)  # fmt: skip
_CLOCKS = (
    "%H:%M", "%H:%M:%S", "%H:%M:%S.%f", "%I:%M %p", "%I:%M:%S %p", "%I:%M%p", "%I:%M:%S%p",
    "%H%M", "%H:%M:%S%z", "%H:%M%z", "%H:%M:%S %z", "%H:%M %z",
)  # fmt: skip
#: every strptime format tried, month-first before day-first (the US order breaks a tie).
CANDIDATES = tuple(f"{d}{sep}{c}" for d in _DATES for sep in (" ", "T", ", ") for c in _CLOCKS)
CANDIDATES += _DATES

ISO = re.compile(
    r"^\d{4}-\d{2}-\d{2}(?:[T ]\d{2}(?::\d{2}(?::\d{2}(?:[.,]\d+)?)?)?)?"
    r"\s?(?:Z|[+-]\d{2}(?::?\d{2})?)?$"
)
OFFSET = re.compile(r"(?:Z|[+-]\d{2}:?\d{2}|[+-]\d{2})$")
_UTC_WORD = re.compile(r"\s*(?:UTC|GMT)$", re.IGNORECASE)

_RELATIVE = [f(w) for w in ("now", "today") for f in (str.lower, str.title, str.upper)]
_WIDTH = {"%Y": 4, "%y": 2, "%m": 2, "%d": 2, "%H": 2, "%I": 2, "%M": 2, "%S": 2, "%p": 2}
_NS_MIN_S = -9223372036  # [s] the earliest and latest instants a datetime64[ns] holds
_NS_MAX_S = 9223372035


def sample_positions(n: int, k: int = 60) -> np.ndarray:
    """Positions of a bounded sample: the first and last ``k`` rows and ``4k`` evenly spaced."""
    if n <= 6 * k:
        return np.arange(n)
    spaced = np.linspace(0, n - 1, 4 * k).astype(int)
    return np.unique(np.concatenate([np.arange(k), spaced, np.arange(n - k, n)]))


def strptime_ok(fmt: str, value: str) -> bool:
    try:
        dt.datetime.strptime(value, fmt)
    except ValueError:
        return False
    return True


_RUNS = re.compile(r"\d+|[A-Za-z]+|[+-]")


def shape(value: str) -> str:
    """Runs of digits as ``D``, of letters as ``A``, signs as ``+``; other characters kept."""
    return _RUNS.sub(lambda m: "D" if m[0][0].isdigit() else "A" if m[0][0].isalpha() else "+", value)


_EXAMPLE = dt.datetime(2023, 12, 28, 13, 45, 56, 123456, tzinfo=dt.timezone(dt.timedelta(hours=5)))
_BY_SHAPE: dict[str, list[str]] = {}
for _fmt in CANDIDATES:
    _BY_SHAPE.setdefault(shape(_EXAMPLE.strftime(_fmt)), []).append(_fmt)


def candidates_for(value: str) -> list[str]:
    """The candidate formats whose output has the shape of ``value`` and that read it."""
    return [f for f in _BY_SHAPE.get(shape(value), []) if strptime_ok(f, value)]


def infer_formats(sample: list[str]) -> list[str]:
    """strptime formats that read every value of ``sample``; ``["ISO8601"]`` for ISO stamps.

    An empty list when no single format reads them all. Several formats mean an ambiguity the
    whole column must settle (day-first or month-first when every day is at most 12).
    """
    sample = [s for s in sample if s]
    if not sample:
        return []
    if all(ISO.match(_UTC_WORD.sub("Z", s)) for s in sample):
        return ["ISO8601"]
    fits = candidates_for(sample[0])
    return [f for f in fits if all(strptime_ok(f, s) for s in sample[1:])]


def has_date(fmt: str) -> bool:
    """Whether a strptime format carries a date (a day, or a day of the year)."""
    return fmt in ("ISO8601",) or any(d in fmt for d in ("%d", "%j", "%x", "%c"))


def _tokens(fmt: str) -> list[str] | None:
    """A format as fixed-width tokens (directives and literal characters), or None."""
    out, i = [], 0
    while i < len(fmt):
        if fmt[i] == "%":
            tok = fmt[i : i + 2]
            if tok not in _WIDTH:
                return None
            out.append(tok)
            i += 2
        else:
            if ord(fmt[i]) > 127:
                return None
            out.append(fmt[i])
            i += 1
    return out if "%p" not in out or "%I" in out else None


def _bytes_matrix(text: pd.Series, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows whose byte length is ``width`` (mask) and their bytes as an ``(m, width)`` array."""
    arr = pa.array(text, type=pa.large_string(), from_pandas=True)
    if isinstance(arr, pa.ChunkedArray):
        arr = arr.combine_chunks()
    arr = arr.fill_null("")
    lengths = pc.binary_length(arr).to_numpy(zero_copy_only=False)
    mask = lengths == width
    sub = arr.filter(pa.array(mask)).cast(pa.large_binary())
    if len(sub) == 0:
        return mask, np.zeros((0, width), np.uint8)
    sub = pa.concat_arrays([sub])  # a fresh, unsliced buffer
    offsets = np.frombuffer(sub.buffers()[1], dtype=np.int64)[sub.offset : sub.offset + len(sub) + 1]
    data = np.frombuffer(sub.buffers()[2], dtype=np.uint8)[offsets[0] : offsets[-1]]
    return mask, data.reshape(len(sub), width)


def _parse_fixed(text: pd.Series, fmt: str) -> np.ndarray | None:
    """Seconds since 1970 (int64, NAT where a row does not follow ``fmt``), by arithmetic on the
    bytes; None when ``fmt`` is not a fixed-width numeric format or most rows differ in width."""
    tokens = _tokens(fmt)
    if tokens is None:
        return None
    width = sum(_WIDTH.get(t, 1) for t in tokens)
    mask, b = _bytes_matrix(text, width)
    if mask.sum() < 0.5 * len(mask):
        return None
    ok = np.ones(len(b), dtype=bool)
    fields: dict[str, np.ndarray] = {}
    pos = 0
    for tok in tokens:
        w = _WIDTH.get(tok, 1)
        if tok == "%p":
            first, second = b[:, pos] | 0x20, b[:, pos + 1] | 0x20
            ok &= ((first == ord("a")) | (first == ord("p"))) & (second == ord("m"))
            fields["pm"] = first == ord("p")
        elif tok in _WIDTH:
            value = np.zeros(len(b), dtype=np.int64)
            for k in range(w):
                digit = b[:, pos + k] - np.uint8(48)  # bytes below '0' wrap to large values
                ok &= digit <= 9
                value = value * 10 + digit
            fields[tok] = value
        else:
            ok &= b[:, pos] == ord(tok)
        pos += w
    year = fields.get("%Y")
    if year is None:
        yy = fields.get("%y", np.full(len(b), 0))
        year = np.where(yy < 69, 2000 + yy, 1900 + yy)
    month = fields.get("%m", np.ones(len(b), np.int64))
    day = fields.get("%d", np.ones(len(b), np.int64))
    if "%I" in fields:
        hour = fields["%I"] % 12 + np.where(fields.get("pm", False), 12, 0)
        ok &= (fields["%I"] >= 1) & (fields["%I"] <= 12)
    else:
        hour = fields.get("%H", np.zeros(len(b), np.int64))
    minute = fields.get("%M", np.zeros(len(b), np.int64))
    second = fields.get("%S", np.zeros(len(b), np.int64))
    ok &= (month >= 1) & (month <= 12) & (year >= 1) & (hour <= 23) & (minute <= 59)
    ok &= (second <= 59) & (day >= 1)
    months = np.where(ok, (year - 1970) * 12 + month - 1, 0)
    first = months.astype("datetime64[M]").astype("datetime64[D]").astype(np.int64)
    nxt = (months + 1).astype("datetime64[M]").astype("datetime64[D]").astype(np.int64)
    ok &= day - 1 < nxt - first
    seconds = (first + day - 1) * 86400 + hour * 3600 + minute * 60 + second
    out = np.full(len(text), NAT, dtype=np.int64)
    out[np.flatnonzero(mask)] = np.where(ok, seconds, NAT)
    return out


_ISO_LAYOUT = re.compile(r"^\d{4}-\d{2}-\d{2}([ T])\d{2}:\d{2}(:\d{2})?$")


def _iso_fixed(sample: list[str]) -> str | None:
    """The strptime format of ISO stamps that all share one naive fixed-width layout
    (``2023-03-12 02:15``, ``2023-03-12T02:15:00``), else None."""
    shapes = {(m.group(1), m.group(2) is not None) if m else None
              for m in (_ISO_LAYOUT.match(s) for s in sample if s)}  # fmt: skip
    if len(shapes) != 1 or None in shapes:
        return None
    sep, seconds = shapes.pop()
    return f"%Y-%m-%d{sep}%H:%M" + (":%S" if seconds else "")


def _fixed(text: pd.Series, fmt: str, rest_fmt: str):
    """``(times, out-of-range positions)`` of ``text`` read by byte arithmetic in the
    fixed-width ``fmt``, the rows of another width read by pandas with ``rest_fmt``; None when
    ``fmt`` is not fixed-width or most rows differ in width."""
    seconds = _parse_fixed(text, fmt)
    if seconds is None:
        return None
    bad = np.flatnonzero((seconds != NAT) & ((seconds < _NS_MIN_S) | (seconds > _NS_MAX_S)))
    seconds[bad] = NAT
    ns = np.where(seconds == NAT, NAT, seconds * 1_000_000_000)
    index = pd.DatetimeIndex(ns.view("datetime64[ns]"))
    left = index.isna() & (text != "").to_numpy()
    left[bad] = False
    if left.any():  # rows of another width: the same format, read by pandas
        rest = pd.to_datetime(text[left], format=rest_fmt, errors="coerce")
        more, out = to_ns(pd.DatetimeIndex(rest))
        values = index.asi8.copy()
        values[left] = more.asi8
        index = pd.DatetimeIndex(values.view("datetime64[ns]"))
        bad = np.union1d(bad, np.flatnonzero(left)[out])
    return index, bad


def parse_with(text: pd.Series, fmt: str) -> tuple[pd.DatetimeIndex, np.ndarray]:
    """Parse ``text`` with one format; return the times (naive, or UTC when the stamps carry
    offsets) and the positions that fall outside the years a nanosecond clock holds.

    NaT where a row does not follow the format. ``now`` and ``today``, which pandas reads as
    the current time whatever the format, are not times of a file and come back NaT.
    """
    text = text.mask(text.isin(_RELATIVE), "")
    if fmt == "ISO8601":
        sample = text.iloc[sample_positions(len(text), 20)].tolist()
        if any(_UTC_WORD.search(s) for s in sample):
            text = text.str.replace(_UTC_WORD, "Z", regex=True)
        aware = any(OFFSET.search(s) for s in sample if s)
        fixed = None if aware else _iso_fixed(sample)
        if fixed is not None:  # one naive layout: byte arithmetic, pandas for the other rows
            done = _fixed(text, fixed, "ISO8601")
            if done is not None:
                return done
        parsed = pd.to_datetime(text, format="ISO8601", errors="coerce", utc=aware)
        if aware:  # a stamp without an offset among stamps with one is not a UTC time
            naive = ~text.str.contains(OFFSET, regex=True).to_numpy(dtype=bool)
            parsed = parsed.where(~naive)
        return to_ns(pd.DatetimeIndex(parsed))
    done = _fixed(text, fmt, fmt)
    if done is not None:
        return done
    aware = "%z" in fmt
    parsed = pd.to_datetime(text, format=fmt, errors="coerce", utc=aware)
    return to_ns(pd.DatetimeIndex(parsed))


def to_ns(index: pd.DatetimeIndex) -> tuple[pd.DatetimeIndex, np.ndarray]:
    """``index`` in nanoseconds; times outside its range become NaT, their positions returned."""
    if index.unit == "ns":
        return index, np.array([], dtype=int)
    tz = index.tz
    naive = index.tz_localize(None) if tz is not None else index
    per_s = {"s": 1, "ms": 1_000, "us": 1_000_000}[naive.unit]
    values = naive.asi8.copy()
    nat = values == NAT
    out = np.flatnonzero(~nat & ((values < _NS_MIN_S * per_s) | (values > _NS_MAX_S * per_s)))
    nat[out] = True
    ns = np.where(nat, NAT, values * (1_000_000_000 // per_s))
    result = pd.DatetimeIndex(ns.view("datetime64[ns]"))
    return (result.tz_localize(tz) if tz is not None else result), out


def order_score(index: pd.DatetimeIndex) -> tuple[int, int, float]:
    """How well a reading fits a time series: (unread rows, steps back in time, span [s])."""
    asi8 = index.asi8[~index.isna()]
    back = int((np.diff(asi8) < 0).sum()) if asi8.size > 1 else 0
    span = float(asi8.max() - asi8.min()) / 1e9 if asi8.size else 0.0
    return int(index.isna().sum()), back, span
