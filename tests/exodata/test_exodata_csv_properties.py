"""Property tests (hypothesis) for read_csv and peek_csv.

The property: a result that satisfies the data contract (UTC index, sorted and unique,
glossary columns of floats inside their physical bounds, sentences as issues) or a
``core.errors`` error; never another exception, never a silent wrong value. For generated
well-formed tables the truth is known (the instants and numbers written), and the result must
equal it.

Profiles: quick (CI, the default) and long (``MPC_STUDIO_HYPOTHESIS=long``: 4,000 examples per
test, 12,000 in all); ``MPC_STUDIO_HYPOTHESIS_EXAMPLES=N`` sets the count per test.
"""

from __future__ import annotations

import datetime as dt
import os

import numpy as np
import pandas as pd
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core.errors import MPCStudioError
from core.exodata import peek_csv, read_csv
from core.variables import lookup

LONG = os.environ.get("MPC_STUDIO_HYPOTHESIS", "").lower() == "long"
EXAMPLES = int(os.environ.get("MPC_STUDIO_HYPOTHESIS_EXAMPLES", 4000 if LONG else 60))
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=not LONG,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,
)
MAP = {"T": ("TZon_a", "degC"), "P": ("PTot", "kW")}

FORMATS = [
    "%Y-%m-%d %H:%M",
    "%Y-%m-%dT%H:%M:%S",
    "%m/%d/%Y %I:%M %p",
    "%m/%d/%y %I:%M %p",
    "%d/%m/%Y %H:%M",
    "%d.%m.%Y %H:%M:%S",
    "%Y/%m/%d %H:%M",
]

_CELLS = st.one_of(
    st.sampled_from(["", "N/A", "nan", "inf", "-inf", "-9999", "1e20", "1,5", "1.234,5",
                     "12 apples", "9999-12-31", "24:00", "\"", "''", ";", "\t", "00:15", "AM",
                     "2023-03-12 02:30", "13/13/2013 13:13", "1e-400", "0x1A", "2262-04-12"]),
    st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=12),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**20), 10**20).map(str),
)  # fmt: skip


def _check_contract(df: pd.DataFrame, meta: dict) -> None:
    assert isinstance(df.index, pd.DatetimeIndex) and str(df.index.tz) == "UTC"
    assert df.index.is_monotonic_increasing and df.index.is_unique
    for col in df.columns:
        assert df[col].dtype == float
        var = lookup(col)
        values = df[col].to_numpy()
        finite = values[~np.isnan(values)]
        assert np.isfinite(finite).all()
        if var.minimum is not None:
            assert (finite >= var.minimum).all()
        if var.maximum is not None:
            assert (finite <= var.maximum).all()
    assert all(isinstance(s, str) and s for s in meta["issues"])


@st.composite
def _messy_tables(draw) -> bytes:
    delim = draw(st.sampled_from([",", ";", "\t", "|"]))
    header = draw(st.sampled_from([["Time", "T", "P"], ["Date", "Time", "T"], ["T", "P"],
                                   ["Timestamp", "T", "T"], ["Time", "P"]]))  # fmt: skip
    n = draw(st.integers(0, 8))
    rows = [[draw(_CELLS) for _ in header] for _ in range(n)]
    if draw(st.booleans()):  # mostly good stamps, so the pipeline past the time column runs
        start = draw(st.datetimes(dt.datetime(1990, 1, 1), dt.datetime(2060, 1, 1)))
        fmt = draw(st.sampled_from(FORMATS))
        for k, row in enumerate(rows):
            if draw(st.integers(0, 9)) > 0:
                row[0] = (start + dt.timedelta(minutes=15 * k)).strftime(fmt)
    lines = [delim.join(header)] + [delim.join(r) for r in rows]
    end = draw(st.sampled_from(["\n", "\r\n", "\r", "<br />\n"]))
    return end.join(lines).encode(draw(st.sampled_from(["utf-8", "latin-1", "utf-16"])),
                                   errors="replace")  # fmt: skip


@SETTINGS
@given(data=_messy_tables(), tz=st.sampled_from(["UTC", "America/Chicago", "UTC+05:30", None]),
       resample=st.sampled_from([None, "15min", "1h"]))  # fmt: skip
def test_read_csv_gives_the_contract_or_a_typed_error(data, tz, resample):
    try:
        df, meta = read_csv(data, MAP, tz=tz, resample=resample)
    except MPCStudioError:
        return
    _check_contract(df, meta)


@SETTINGS
@given(data=st.one_of(_messy_tables(), st.binary(max_size=300)))
def test_peek_csv_gives_text_or_a_typed_error(data):
    try:
        columns, sample = peek_csv(data, n=5)
    except MPCStudioError:
        return
    assert list(sample.columns) == columns and len(sample) <= 5
    assert all(isinstance(c, str) for c in columns)


@st.composite
def _good_tables(draw):
    """A well-formed table whose instants and values are known."""
    fmt = draw(st.sampled_from(FORMATS))
    year = 2000 if "%y" in fmt else draw(st.integers(1971, 2200))
    start = draw(st.datetimes(dt.datetime(year, 1, 1), dt.datetime(year, 12, 1)))
    start = start.replace(second=0, microsecond=0)
    step = draw(st.sampled_from([1, 5, 15, 60, 1440]))
    n = draw(st.integers(2, 40))
    times = [start + dt.timedelta(minutes=step * k) for k in range(n)]
    temps = draw(st.lists(st.integers(-400, 600), min_size=n, max_size=n))
    powers = draw(st.lists(st.integers(-10**6, 10**6), min_size=n, max_size=n))
    delim, dec = draw(st.sampled_from([(",", "."), (";", ","), ("\t", "."), (";", ".")]))
    offset = draw(st.sampled_from([None, -6, 5.5]))
    lines = [delim.join(["Time", "T", "P"])]
    for t, temp, power in zip(times, temps, powers, strict=True):
        cells = [t.strftime(fmt), f"{temp / 10:.1f}", f"{power / 1000:.3f}"]
        if dec == ",":
            cells[1:] = [c.replace(".", ",") for c in cells[1:]]
        lines.append(delim.join(cells))
    text = "\n".join(lines) + "\n"
    return text, fmt, times, temps, powers, offset


@SETTINGS
@given(case=_good_tables())
def test_well_formed_tables_read_exactly(case):
    text, fmt, times, temps, powers, offset = case
    if offset is None:
        tz, shift = "UTC", dt.timedelta(0)
    else:
        h, m = int(abs(offset)), round(abs(offset) % 1 * 60)
        tz = f"UTC{'-' if offset < 0 else '+'}{h:02d}:{m:02d}"
        shift = dt.timedelta(hours=offset)
    df, meta = read_csv(text.encode(), MAP, tz=tz)
    _check_contract(df, meta)
    expected = pd.DatetimeIndex([t - shift for t in times]).tz_localize("UTC").as_unit("ns")
    unambiguous = not (meta["time_format"] != fmt and any("could also be read" in s
                                                          for s in meta["issues"]))  # fmt: skip
    if unambiguous:
        pd.testing.assert_index_equal(df.index, expected, check_names=False)
        np.testing.assert_allclose(df["TZon_a"], np.array(temps) / 10 + 273.15, rtol=0, atol=1e-9)
        np.testing.assert_allclose(df["PTot"], np.array(powers, float), rtol=0, atol=1e-6)
    columns, sample = peek_csv(text.encode(), n=3)
    assert columns == ["Time", "T", "P"] and sample["Time"].iloc[0] == times[0].strftime(fmt)
