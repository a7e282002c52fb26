"""Malformed CSV and time inputs (issue 13, CSV part): each gives a sentence, or a right result.

One row per case: the text, the arguments, and either the error (message, line, column or
argument named) or the check of the correct result.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import read_csv

HEAD = "Time,T\n"
ROWS = "2024-01-01 00:00,20\n2024-01-01 01:00,21\n2024-01-01 02:00,22\n"
T = {"T": ("TZon_a", "degC")}
P = {"P": ("PTot", "W")}

ERRORS = [
    # (id, text, column_map, kwargs, message, line, in_sentence)
    ("end-of-validity 9999", HEAD + ROWS + "9999-12-31 00:00,23\n", T, {"tz": "UTC"},
     "outside the years", 5, "9999-12-31"),
    ("year 1000", HEAD + "1000-01-01 00:00,20\n" + ROWS, T, {"tz": "UTC"},
     "outside the years", 2, "1000-01-01"),
    ("9999 with a strptime format", "Time,T\n01/01/2024 00:00,1\n12/31/9999 00:00,2\n", T,
     {"tz": "UTC", "time_format": "%m/%d/%Y %H:%M"}, "outside the years", 3, "9999"),
    ("epoch_s 1e20", "Time,T\n1704067200,1\n1e20,2\n", T, {"time_format": "epoch_s"},
     "outside the years", 3, "1e20"),
    ("epoch_ms inf", "Time,T\n1704067200000,1\ninf,2\n", T, {"time_format": "epoch_ms"},
     "cannot be read", 3, "inf"),
    ("tz UTC+25", HEAD + ROWS, T, {"tz": "UTC+25"}, "argument tz", None, "UTC+25"),
    ("tz UTC-03:75", HEAD + ROWS, T, {"tz": "UTC-03:75"}, "argument tz", None, "UTC-03:75"),
    ("tz long name", HEAD + ROWS, T, {"tz": "A" * 300}, "unknown time zone", None, "AAAA"),
    ("resample 0s", HEAD + ROWS, T, {"tz": "UTC", "resample": "0s"}, "argument resample",
     None, "resample='0s'"),
    ("resample banana", HEAD + ROWS, T, {"tz": "UTC", "resample": "banana"},
     "argument resample", None, "banana"),
    ("resample 1ns", HEAD + ROWS, T, {"tz": "UTC", "resample": "1ns"}, "too many rows", None,
     "1ns"),
    ("max_gap x", HEAD + ROWS, T, {"tz": "UTC", "max_gap": "x"}, "argument max_gap", None,
     "max_gap='x'"),
    ("max_gap negative", HEAD + ROWS, T, {"tz": "UTC", "max_gap": "-1h"}, "argument max_gap",
     None, "-1h"),
    ("field over 131072", HEAD + ROWS + "2024-01-01 03:00," + "9" * 140_000 + "\n", T,
     {"tz": "UTC"}, "field is too long", 5, "140,017"),
    ("clock only", "Time,T\n00:00,1\n00:15,2\n00:30,3\n", T, {"tz": "UTC"},
     "have no date", 2, "00:00"),
    ("clock only 12h", "Time,T\n12:00 AM,1\n12:15 AM,2\n", T, {"tz": "UTC"},
     "have no date", 2, "12:00 AM"),
    ("format without date", HEAD + ROWS, T, {"tz": "UTC", "time_format": "%H:%M"},
     "time_format has no date", None, "%H:%M"),
    ("inf, no upper bound", "Time,P\n2024-01-01 00:00,5\n2024-01-01 01:00,inf\n", P,
     {"tz": "UTC"}, "infinite value", 3, "inf"),
    ("-inf, no lower bound", "Time,P\n2024-01-01 00:00,5\n2024-01-01 01:00,-inf\n", P,
     {"tz": "UTC"}, "infinite value", 3, "-inf"),
    ("inf in a text column", "Time,P\n2024-01-01 00:00,N/A\n2024-01-01 01:00,inf\n", P,
     {"tz": "UTC"}, "infinite value", 3, "inf"),
    ("today is not a time of the file", HEAD + ROWS + "today,23\n", T, {"tz": "UTC"},
     "cannot be read", 5, "today"),
    ("now in ISO stamps", "Time,T\n2024-01-01T00:00,1\nnow,2\n", T, {"tz": "UTC"},
     "cannot be read", 3, "now"),
    ("nan stamp", HEAD + ROWS + "nan,23\n", T, {"tz": "UTC"}, "cannot be read", 5, "nan"),
    ("empty time cell", HEAD + ROWS + ",23\n", T, {"tz": "UTC"}, "time stamp is missing", 5,
     "empty cell"),
    ("naive among offsets", "Time,T\n2024-01-01T00:00+01:00,1\n2024-01-01T01:00,2\n", T,
     {"tz": "UTC"}, "cannot be read", 3, "2024-01-01T01:00"),
]  # fmt: skip


@pytest.mark.parametrize(
    ("text", "column_map", "kwargs", "message", "line", "in_sentence"),
    [case[1:] for case in ERRORS],
    ids=[case[0] for case in ERRORS],
)
def test_bad_input_gives_a_sentence(text, column_map, kwargs, message, line, in_sentence):
    with pytest.raises(DataError, match=message) as info:
        read_csv(text.encode(), column_map, **kwargs)
    assert info.value.line == line
    assert in_sentence in str(info.value)


def test_offsets_changing_across_dst_parse():
    """``%z`` stamps whose offset changes at the fall-back are unambiguous instants."""
    text = (
        "Time,T\n"
        "2023-11-05 01:30:00-0500,20\n"
        "2023-11-05 01:00:00-0600,21\n"  # an hour after the first row
        "2023-11-05 01:30:00-0600,22\n"
    )
    df, meta = read_csv(text.encode(), T)
    expected = pd.DatetimeIndex(
        ["2023-11-05 06:30", "2023-11-05 07:00", "2023-11-05 07:30"], tz="UTC"
    ).as_unit("ns")
    pd.testing.assert_index_equal(df.index, expected)
    assert meta["issues"] == []


def test_inf_in_a_bounded_column_is_far_out_of_range():
    text = "Time,T\n2024-01-01 00:00,20\n2024-01-01 01:00,inf\n2024-01-01 02:00,22\n"
    df, meta = read_csv(text.encode(), T, tz="UTC")
    assert df["TZon_a"].iloc[1] == pytest.approx(273.15 + 21.0)  # removed, then interpolated
    assert meta["columns"]["T"]["removed"] == 1


def test_semicolon_file_with_grouped_decimal_comma():
    text = "Time;P\n2024-01-01 00:00;1.234,5\n2024-01-01 01:00;2.000,25\n2024-01-01 02:00;7,5\n"
    df, meta = read_csv(text.encode(), {"P": ("PTot", "W")}, tz="UTC")
    assert meta["decimal"] == ","
    np.testing.assert_array_equal(df["PTot"].to_numpy(), [1234.5, 2000.25, 7.5])


def test_long_field_after_the_sample_in_an_unmapped_column_is_read():
    rows = "".join(f"2024-01-01 00:{m:02d},{20 + m / 10},x\n" for m in range(60))
    text = "Time,T,note\n" + rows + "2024-01-03 00:00,21," + "n" * 140_000 + "\n"
    df, _ = read_csv(text.encode(), T, tz="UTC")
    assert len(df) == 61
