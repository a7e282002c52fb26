"""Every table format goes through one pipeline: the same frame and the same issue sentences.

The reference is the plain CSV of the same table; each other format (gzip, ZIP, workbook,
Parquet) must give the identical frame (values exactly, since each writes the same decimals)
and the identical data issues.
"""

from __future__ import annotations

import datetime as dt
import gzip
import io
import zipfile

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import formats, peek_csv, read_csv
from core.exodata.formats import list_sheets

MAP = {"Temp (F)": ("TZon_a", "degF"), "Heat (kW)": ("PHea_a", "kW")}
TZ = "America/Chicago"


def _table() -> pd.DataFrame:
    """Local clock times across the fall-back hour, a missing value and a -9999 code."""
    times = pd.date_range("2023-11-05 00:00", periods=12, freq="15min")
    utc = pd.date_range("2023-11-05 05:00", periods=12, freq="15min", tz="UTC")
    local = utc.tz_convert(TZ).tz_localize(None)  # 01:00-01:45 twice
    assert len(set(local)) < len(times)
    temp = [68.0, 68.5, np.nan, 69.5, 70.0, -9999.0, 71.0, 71.5, 72.0, 72.5, 73.0, 73.5]
    heat = [1.5, 1.25, 1.0, 0.75, 0.5, 0.25, 0.0, 0.0, 0.5, 1.0, 1.5, 2.0]
    return pd.DataFrame({"Time": local, "Temp (F)": temp, "Heat (kW)": heat})


def _csv_bytes(frame: pd.DataFrame) -> bytes:
    out = frame.copy()
    out["Time"] = out["Time"].dt.strftime("%m/%d/%Y %I:%M %p")
    return out.to_csv(index=False, na_rep="").encode()


def _xlsx(frame: pd.DataFrame, sheet="Data", extra_sheet=True) -> bytes:
    import openpyxl

    book = openpyxl.Workbook()
    ws = book.active
    ws.title = "Notes" if extra_sheet else sheet
    if extra_sheet:
        ws.append(["exported by a BMS"])
        ws = book.create_sheet(sheet)
    ws.append(list(frame.columns))
    for row in frame.itertuples(index=False):
        ws.append([v.to_pydatetime() if isinstance(v, pd.Timestamp) else
                   (None if isinstance(v, float) and np.isnan(v) else v) for v in row])  # fmt: skip
    buf = io.BytesIO()
    book.save(buf)
    return buf.getvalue()


def _zip(members: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return buf.getvalue()


def _parquet(frame: pd.DataFrame) -> bytes:
    buf = io.BytesIO()
    frame.to_parquet(buf, index=False)
    return buf.getvalue()


def _named(data: bytes, name: str) -> io.BytesIO:
    buf = io.BytesIO(data)
    buf.name = name
    return buf


@pytest.fixture(scope="module")
def reference():
    return read_csv(_named(_csv_bytes(_table()), "bms.csv"), MAP, tz=TZ)


@pytest.mark.parametrize(
    ("kind", "make", "sheet"),
    [
        ("csv.gz", lambda f: gzip.compress(_csv_bytes(f)), None),
        ("zip", lambda f: _zip({"export/bms.csv": _csv_bytes(f), "__MACOSX/._bms.csv": b"x"}),
         None),
        ("workbook", lambda f: _xlsx(f), "Data"),
        ("workbook", lambda f: _xlsx(f), 1),
        ("parquet", _parquet, None),
    ],
)
def test_every_format_gives_the_frame_and_sentences_of_the_csv(reference, kind, make, sheet):
    ref, ref_meta = reference
    df, meta = read_csv(_named(make(_table()), f"bms.{kind}"), MAP, tz=TZ, sheet=sheet)
    assert meta["format"] == kind
    pd.testing.assert_frame_equal(df, ref)
    def data(issues):  # without the notes on the container and the format's own ambiguity
        return [s for s in issues if "was read" not in s and "could also be read" not in s]

    data_issues = data(meta["issues"])
    assert data_issues == data(ref_meta["issues"])
    assert any("repeated hour" in s for s in data_issues)
    assert any("interpolated" in s for s in data_issues)
    if kind == "workbook":
        assert meta["sheet"] == "Data" and "The sheet 'Data' was read." in meta["issues"]


def test_workbook_sheets_listed_and_unknown_sheet_refused():
    data = _xlsx(_table())
    assert list_sheets(_named(data, "b.xlsx")) == ["Notes", "Data"]
    assert list_sheets(_named(_csv_bytes(_table()), "b.csv")) == []
    with pytest.raises(DataError, match="no such sheet") as info:
        read_csv(_named(data, "b.xlsx"), MAP, tz=TZ, sheet="Sheet9")
    assert "'Data'" in info.value.expected
    with pytest.raises(DataError, match="no data rows"):  # the first sheet holds a note only
        read_csv(_named(data, "b.xlsx"), MAP, tz=TZ)


def test_workbook_error_names_the_sheet_row():
    frame = _table().astype({"Temp (F)": object})
    frame.loc[3, "Temp (F)"] = "sensor fault"
    with pytest.raises(DataError, match="text in a numeric column") as info:
        read_csv(_named(_xlsx(frame), "b.xlsx"), MAP, tz=TZ, sheet="Data")
    assert (info.value.line, info.value.column) == (5, "Temp (F)")  # header is row 1


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (_zip({"a.csv": b"x", "b.csv": b"y"}), "exactly one CSV"),
        (_zip({"readme.md": b"x"}), "exactly one CSV"),
        (_zip({"modelDescription.xml": b"<x/>", "binaries/a.so": b""}), "an FMU"),
        (gzip.compress(b"Time,T\n2023-01-01,1\n", mtime=0)[:-6], "gzip file is damaged"),
        (b"PK\x03\x04garbage", "ZIP archive is damaged"),
        (b"PAR1garbage", "Parquet file cannot be read"),
        (b"\xd0\xcf\x11\xe0garbage", "workbook cannot be read"),
    ],
)
def test_damaged_or_wrong_archives_are_sentences(data, message):
    with pytest.raises(DataError, match=message) as info:
        read_csv(_named(data, "up.bin"), MAP, tz=TZ)
    assert info.value.file == "up.bin"


def test_files_over_the_upload_limit_are_refused(monkeypatch, tmp_path):
    monkeypatch.setattr(formats, "MAX_UPLOAD_MB", 0.001)
    path = tmp_path / "big.csv"
    path.write_bytes(_csv_bytes(_table()) * 3)
    with pytest.raises(DataError, match="larger than the upload limit") as info:
        read_csv(path, MAP, tz=TZ)
    assert "MB" in info.value.found and info.value.file == "big.csv"
    bomb = gzip.compress(b"Time,T\n" + b"2023-01-01 00:00,1\n" * 2000)  # ~40 kB expanded
    assert len(bomb) < 1000
    with pytest.raises(DataError, match="expands beyond the limit"):
        read_csv(_named(bomb, "bomb.csv.gz"), MAP, tz=TZ)


@pytest.mark.parametrize(
    ("kind", "make"),
    [
        ("csv", _csv_bytes),
        ("csv.gz", lambda f: gzip.compress(_csv_bytes(f))),
        ("zip", lambda f: _zip({"bms.csv": _csv_bytes(f)})),
        ("xlsx", lambda f: _xlsx(f, extra_sheet=False)),
        ("parquet", _parquet),
    ],
)
def test_peek_every_format(kind, make):
    columns, sample = peek_csv(_named(make(_table()), f"bms.{kind}"), n=5)
    assert columns == ["Time", "Temp (F)", "Heat (kW)"]
    assert len(sample) == 5
    assert sample["Temp (F)"].iloc[1] == "68.5" and sample["Temp (F)"].iloc[2] == ""
    stamp = sample["Time"].iloc[0]
    assert stamp in ("11/05/2023 12:00 AM", "2023-11-05 00:00:00")


def test_peek_reads_only_the_head(monkeypatch):
    """A preview of a file far larger than the head reads the head only: a file whose rows
    after the head are broken still previews."""
    head = b"Time,T\n" + b"2023-01-01 00:00,1\n" * 60
    data = head + b"a broken row, with, too, many, fields\n" * 200_000
    assert len(data) > 2 * formats.HEAD_BYTES
    columns, sample = peek_csv(_named(data, "big.csv"), n=3)
    assert columns[0] == "Time" and len(sample) == 3


def test_text_cells_of_a_workbook_keep_their_time_policy():
    """Times written as text in a sheet, with a separate date cell column, still combine."""
    import openpyxl

    book = openpyxl.Workbook()
    ws = book.active
    ws.append(["Date", "Time", "Temp (F)"])
    for h in range(3):
        ws.append([dt.date(2024, 1, 16), dt.time(h, 0), 50 + h])
    buf = io.BytesIO()
    book.save(buf)
    df, meta = read_csv(_named(buf.getvalue(), "d.xlsx"), {"Temp (F)": ("weaTDryBul", "degF")},
                        tz="America/New_York")  # fmt: skip
    assert df.index[0] == pd.Timestamp("2024-01-16 05:00", tz="UTC")
    assert any("combined" in s for s in meta["issues"])
