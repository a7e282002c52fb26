"""Time formats inferred from a sample, checked on the whole column, parsed vectorised.

Independent answer: Python's ``datetime.strptime`` on each stamp, with the format written out.
"""

from __future__ import annotations

import datetime as dt

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import _timeformat, read_csv
from core.exodata._timeparse import read_times


def _stamps(fmt: str, start: str, periods: int, freq: str) -> list[str]:
    return [t.strftime(fmt) for t in pd.date_range(start, periods=periods, freq=freq)]


def _expected(stamps: list[str], fmt: str) -> pd.DatetimeIndex:
    return pd.DatetimeIndex([dt.datetime.strptime(s, fmt) for s in stamps]).as_unit("ns")


def _read(stamps: list[str], fmt=None):
    issues: list[str] = []
    lines = np.arange(len(stamps)) + 2
    times, used = read_times(pd.Series(stamps, dtype=object), fmt, "f.csv", "Time", lines, issues)
    return times, used, issues


@pytest.mark.parametrize(
    ("fmt", "start", "freq"),
    [
        ("%m/%d/%Y %I:%M %p", "2023-03-11 22:00", "7min"),  # 12-hour clock, noon and midnight
        ("%m/%d/%y %I:%M %p", "2015-01-01 00:00", "2h"),  # MPCPy's 01/01/15 12:00 AM
        ("%d/%m/%Y %H:%M", "2023-03-01 00:00", "3h"),  # day-first (days past 12 settle it)
        ("%d.%m.%Y %H:%M:%S", "2024-02-27 00:00", "1h"),  # across a leap day
        ("%Y/%m/%d %H:%M", "2023-12-31 20:00", "30min"),  # across new year
        ("%Y%m%d %H%M", "2023-06-01 00:00", "45min"),
        ("%d-%b-%Y %H:%M", "2023-01-30 00:00", "6h"),  # month names (pandas' parser)
    ],
)
def test_inferred_format_matches_strptime(fmt, start, freq):
    stamps = _stamps(fmt, start, 400, freq)
    times, used, issues = _read(stamps)
    assert used == fmt and issues == []
    pd.testing.assert_index_equal(times, _expected(stamps, fmt))


@pytest.mark.parametrize("layout", ["%Y-%m-%d %H:%M", "%Y-%m-%dT%H:%M:%S"])
def test_naive_iso_of_one_layout_is_read_by_bytes_and_other_iso_rows_by_pandas(layout):
    """Naive ISO stamps of one fixed-width layout take the byte parser; rows in another ISO
    layout (seconds, fractions, a date alone) are still read as ISO 8601, exactly."""
    stamps = _stamps(layout, "2023-03-11 22:00", 500, "7min")
    odd = {17: "2023-03-12 01:59:30", 230: "2023-03-12T02:10:00.250", 400: "2023-03-14"}
    for i, text in odd.items():
        stamps[i] = text
    times, used, _ = _read(stamps)
    assert used == "ISO8601"
    want = pd.DatetimeIndex([dt.datetime.fromisoformat(s) for s in stamps]).as_unit("ns")
    pd.testing.assert_index_equal(times, want)
    assert _timeformat._iso_fixed(stamps[:5]) == layout
    assert _timeformat._iso_fixed(["2023-03-12 01:00", "2023-03-12T01:00"]) is None


def test_twelve_hour_clock_without_padding_goes_through_pandas():
    stamps = [t.strftime("%m/%d/%Y %I:%M %p").lstrip("0").replace(" 0", " ") for t in
              pd.date_range("2023-03-12 00:00", periods=50, freq="25min")]  # fmt: skip
    times, used, _ = _read(stamps)
    assert used == "%m/%d/%Y %I:%M %p"
    pd.testing.assert_index_equal(times, _expected(stamps, "%m/%d/%Y %I:%M %p"))


def test_iso_with_offsets_across_dst_is_unambiguous():
    utc = pd.date_range("2023-03-12 06:00", periods=8, freq="30min", tz="UTC")
    local = utc.tz_convert("America/Chicago")  # -06:00 then -05:00
    stamps = [t.isoformat() for t in local]
    assert stamps[0].endswith("-06:00") and stamps[-1].endswith("-05:00")
    times, used, issues = _read(stamps)
    assert used == "ISO8601" and issues == []
    pd.testing.assert_index_equal(times, utc.as_unit("ns"), check_names=False)


def test_percent_z_format_across_dst():
    utc = pd.date_range("2023-11-05 05:00", periods=6, freq="30min", tz="UTC")
    stamps = [t.tz_convert("America/Chicago").strftime("%m/%d/%Y %H:%M %z") for t in utc]
    times, used, _ = _read(stamps)
    assert used == "%m/%d/%Y %H:%M %z"
    pd.testing.assert_index_equal(times, utc.as_unit("ns"), check_names=False)


def test_mixed_rows_are_read_one_by_one_and_reported():
    stamps = _stamps("%m/%d/%Y %I:%M %p", "2023-05-01", 300, "10min")
    stamps[7] = "2023-05-01T01:10:00"  # a row in another format
    times, used, issues = _read(stamps)
    assert used == "%m/%d/%Y %I:%M %p"
    assert times[7] == pd.Timestamp("2023-05-01 01:10")
    assert len(issues) == 1 and "1 time stamps" in issues[0] and "line 9" in issues[0]
    assert (np.diff(times.asi8) > 0).all()


def test_ambiguous_day_and_month_is_settled_by_order_and_reported():
    stamps = _stamps("%d/%m/%Y %H:%M", "2023-01-01", 12 * 24, "1h")  # 1 to 12 January
    times, used, issues = _read(stamps)
    assert used == "%d/%m/%Y %H:%M"
    assert times[-1] == pd.Timestamp("2023-01-12 23:00")
    assert len(issues) == 1 and "%m/%d/%Y %H:%M" in issues[0]


def test_a_row_that_cannot_be_read_names_its_line():
    stamps = _stamps("%m/%d/%Y %I:%M %p", "2023-05-01", 100, "10min")
    stamps[41] = "banana"
    with pytest.raises(DataError, match="cannot be read") as info:
        _read(stamps)
    assert info.value.line == 43 and info.value.found == "'banana'"


def test_fixed_width_parser_rejects_impossible_dates():
    text = pd.Series(["02/29/2023 01:00 AM", "02/28/2023 13:00 AM", "02/28/2023 12:00 AM"])
    seconds = _timeformat._parse_fixed(text, "%m/%d/%Y %I:%M %p")
    assert seconds[0] == _timeformat.NAT and seconds[1] == _timeformat.NAT
    assert seconds[2] == pd.Timestamp("2023-02-28").value // 10**9


def test_read_csv_reports_the_inferred_format(tmp_path):
    path = tmp_path / "mpcpy.csv"
    path.write_text("Time,T\n01/01/15 12:00 AM,20\n01/01/15 12:30 AM,21\n01/01/15 01:00 PM,22\n")
    df, meta = read_csv(path, {"T": ("TZon_a", "degC")}, tz="UTC")
    assert meta["time_format"] == "%m/%d/%y %I:%M %p"
    assert df.index[2] == pd.Timestamp("2015-01-01 13:00", tz="UTC")


def test_many_rows_in_a_second_format_are_parsed_together_and_reported():
    first = _stamps("%m/%d/%Y %I:%M %p", "2023-05-01", 300, "10min")
    second = _stamps("%Y-%m-%d %H:%M", "2023-05-03 02:00", 300, "10min")
    times, used, issues = _read(first + second)
    assert used == "%m/%d/%Y %I:%M %p"
    expected = pd.date_range("2023-05-01", periods=600, freq="10min").as_unit("ns")
    pd.testing.assert_index_equal(times, expected, check_freq=False)
    assert len(issues) == 1 and issues[0].startswith("300 time stamps") and "line 302" in issues[0]


def test_an_unknown_format_is_read_stamp_by_stamp_and_said_to_be_slow():
    stamps = ["Mon 01/02/2023 10:00", "Mon 01/02/2023 11:00", "Mon 01/02/2023 12:30"]
    times, used, issues = _read(stamps)
    assert used is None and times[2] == pd.Timestamp("2023-01-02 12:30")
    assert len(issues) == 1 and "slow" in issues[0]
