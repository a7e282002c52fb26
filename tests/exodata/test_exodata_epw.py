"""read_epw on the real TMY3 files and on broken variants of them."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import read_epw
from core.exodata.epw import FIELDS
from core.units import convert
from core.variables import lookup


def _raw_rows(path):
    """Data rows of an EPW read with the csv module: a second, independent parser."""
    with open(path, newline="") as fh:
        return list(csv.reader(fh))[8:]


@pytest.fixture(scope="module")
def chicago(chicago_epw):
    return read_epw(chicago_epw)


def test_chicago_shape_index_and_metadata(chicago):
    df, meta = chicago
    assert len(df) == 8761
    assert str(df.index.tz) == "UTC"
    assert (np.diff(df.index.asi8) == 3600 * 10**9).all()
    # hour 1 of 1 January, LST = UTC-6, ends at 01:00 LST = 07:00 UTC (default year 2023, the
    # most recent non-leap year starting on the file's Sunday); 00:00 LST (06:00 UTC) is the
    # last row, 31 December hour 24, put first too (the periodic year, TMY wrap).
    assert df.index[1] == pd.Timestamp("2023-01-01 07:00", tz="UTC")
    assert df.index[0] == pd.Timestamp("2023-01-01 06:00", tz="UTC")
    pd.testing.assert_series_equal(df.iloc[0], df.iloc[-1], check_names=False)
    assert meta["start_wrapped"] is True
    assert df.index[-1] == pd.Timestamp("2024-01-01 06:00", tz="UTC")
    assert pd.Timestamp("2023-01-01").day_name() == "Sunday"
    assert meta["year"] == 2023
    assert meta["city"] == "Chicago Ohare Intl Ap"
    assert (meta["state"], meta["country"], meta["source"], meta["wmo"]) == (
        "IL",
        "USA",
        "TMY3",
        "725300",
    )
    assert (meta["latitude"], meta["longitude"], meta["elevation"]) == (41.98, -87.92, 201.0)
    assert meta["tz_offset_hours"] == -6.0
    assert meta["tz"] == "America/Chicago"
    assert meta["radiation_shift_s"] == -1800.0
    assert len(meta["source_years"]) > 1  # a TMY: months from several years


def test_sf_metadata_and_first_stamp(sf_epw):
    df, meta = read_epw(sf_epw)
    assert len(df) == 8761
    assert meta["tz"] == "America/Los_Angeles"
    assert meta["tz_offset_hours"] == -8.0
    start = pd.Timestamp(f"{meta['year']}-01-01 08:00", tz="UTC")  # 00:00 LST, the wrap
    assert df.index[0] == start


@pytest.mark.parametrize("epw", ["chicago_epw", "sf_epw"])
def test_values_within_glossary_bounds(epw, request):
    df, _ = read_epw(request.getfixturevalue(epw))
    for col in df.columns:
        var = lookup(col)
        values = df[col].dropna()
        if var.minimum is not None:
            assert values.min() >= var.minimum, col
        if var.maximum is not None:
            assert values.max() <= var.maximum, col
    # Climate sanity from ASHRAE design data in the Chicago/SF headers: annual mean dry bulb
    # is 10 degC (Chicago) / 14 degC (SF) within 3 K.
    assert 280 < df["weaTDryBul"].mean() < 290


def test_scalars_match_independent_parse_and_units(chicago_epw, chicago):
    """Every field equals the csv-module value converted by core.units (a second path)."""
    df, _ = read_epw(chicago_epw, shift_radiation=False)
    rows = _raw_rows(chicago_epw)
    units = {
        7: "degC",
        8: "degC",
        9: "percent",
        10: "Pa",
        13: "W/m2",
        14: "W/m2",
        21: "deg",
        22: "m/s",
        25: "km",
        26: "m",
        29: "mm",
        31: "cm",
        34: "mm",
    }
    for field, var, _, _, code in FIELDS:
        unit = units.get(field)
        if unit is None:
            continue
        raw = np.array([float(r[field - 1]) for r in rows])
        if field == 29:  # TMY3 converter's 0.1 mm scale, detected and reported by the reader
            raw = np.where(raw >= code, raw, raw / 10)
        expected = convert(raw, unit, lookup(var).unit)
        expected = np.where(raw >= code, np.nan, expected)
        np.testing.assert_allclose(df[var].to_numpy()[1:], expected, rtol=1e-12, err_msg=var)
    # sky cover: tenths -> fraction
    raw = np.array([float(r[22]) for r in rows])
    np.testing.assert_allclose(df["weaNTot"].to_numpy()[1:], raw / 10)


def test_radiation_shift_on_a_known_noon(chicago_epw, chicago):
    """21 June, 12:00 LST: the shifted value is the mean of the rows stamped 12 and 13."""
    df, _ = chicago
    raw, _ = read_epw(chicago_epw, shift_radiation=False)
    rows = _raw_rows(chicago_epw)
    row12 = next(r for r in rows if r[1:4] == ["6", "21", "12"])
    row13 = next(r for r in rows if r[1:4] == ["6", "21", "13"])
    t = pd.Timestamp("2023-06-21 18:00", tz="UTC")  # 12:00 LST
    assert raw.at[t, "weaHGloHor"] == float(row12[13])
    assert df.at[t, "weaHGloHor"] == 0.5 * (float(row12[13]) + float(row13[13]))
    assert df.at[t, "weaHDirNor"] == 0.5 * (float(row12[14]) + float(row13[14]))
    # temperatures are instantaneous at the stamp: not shifted
    assert df.at[t, "weaTDryBul"] == pytest.approx(float(row12[6]) + 273.15, abs=1e-9)


@pytest.mark.parametrize("shift, expected_offset_h", [(True, 0.0), (False, 0.5)])
def test_radiation_centroid_is_solar_noon(chicago, chicago_epw, shift, expected_offset_h):
    """Independent check of the time convention from the sun itself.

    The daily centroid of global radiation falls at solar noon. Chicago is 2.08 deg east of
    its standard meridian (90 W), so solar noon is 12:00 - 8.3 min LST on annual average (the
    equation of time averages to within 0.1 min over a year). Without the half-hour shift the
    centroid is 30 min late. Tolerance 5 min: hourly sampling of a smooth daily curve is unbiased
    to well under that.
    """
    df = chicago[0] if shift else read_epw(chicago_epw, shift_radiation=False)[0]
    local = df.index.tz_convert("Etc/GMT+6")
    hour = np.asarray(local.hour, float)
    ghi = df["weaHGloHor"].to_numpy()
    frame = pd.DataFrame({"w": ghi * hour, "g": ghi, "d": local.normalize()})
    daily = frame.groupby("d").sum()
    daily = daily[daily["g"] > 0]
    centroid = (daily["w"] / daily["g"]).mean()
    solar_noon = 12.0 - (-87.92 - -90.0) / 15.0
    assert centroid == pytest.approx(solar_noon + expected_offset_h, abs=5 / 60)


def test_missing_codes_become_nan_with_counts(chicago_epw, chicago):
    df, meta = chicago
    rows = _raw_rows(chicago_epw)
    n_lum = sum(float(r[19]) >= 9999 for r in rows)
    n_alb = sum(float(r[32]) >= 999 for r in rows)
    assert n_lum > 0
    rows_of_file = df.iloc[1:]  # without the wrapped 1 January 00:00
    assert meta["missing_counts"]["weaLumZen"] == n_lum == rows_of_file["weaLumZen"].isna().sum()
    assert meta["missing_counts"]["weaAlb"] == n_alb == rows_of_file["weaAlb"].isna().sum()
    assert "weaTDryBul" not in meta["missing_counts"]
    assert any(f"{n_lum} missing values of weaLumZen" in s for s in meta["issues"])


def test_leap_year_fills_29_february(chicago_epw, chicago):
    df, meta = read_epw(chicago_epw, year=2024)
    assert len(df) == 8785
    assert (np.diff(df.index.asi8) == 3600 * 10**9).all()
    assert df.index[0] == pd.Timestamp("2024-01-01 06:00", tz="UTC")
    # 29 Feb 01:00..24:00 LST repeats 28 Feb 01:00..24:00 LST
    feb28 = df.loc["2024-02-28 07:00":"2024-02-29 06:00", "weaTDryBul"].to_numpy()
    feb29 = df.loc["2024-02-29 07:00":"2024-03-01 06:00", "weaTDryBul"].to_numpy()
    np.testing.assert_array_equal(feb28, feb29)
    # 1 March onwards equals the non-leap reading, one day later in day-of-year
    base = chicago[0]
    np.testing.assert_array_equal(
        df.loc["2024-03-01 07:00":, "weaTDryBul"].to_numpy(),
        base.loc["2023-03-01 07:00":, "weaTDryBul"].to_numpy(),
    )
    assert any("leap year" in s for s in meta["issues"])


def test_buffer_and_bytes_inputs(chicago_epw, chicago):
    data = chicago_epw.read_bytes()
    df_b, meta_b = read_epw(io.BytesIO(data))
    df_s, _ = read_epw(io.StringIO(data.decode("latin-1")))
    pd.testing.assert_frame_equal(df_b, chicago[0])
    pd.testing.assert_frame_equal(df_s, chicago[0])
    assert meta_b["file"] == "<buffer>"


# ---- malformed input -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def chicago_lines(chicago_epw):
    return chicago_epw.read_text(encoding="latin-1").splitlines()


def _read(lines, tmp_path, name="bad.epw"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n", encoding="latin-1")
    return read_epw(path)


def test_truncated_file(chicago_lines, tmp_path):
    with pytest.raises(DataError) as err:
        _read(chicago_lines[:5008], tmp_path)
    assert "truncated" in str(err.value)
    assert err.value.file == "bad.epw"
    assert "8760" in str(err.value) and "5000 rows" in str(err.value)


def test_truncated_mid_line(chicago_lines, tmp_path):
    lines = [*chicago_lines[:5008], chicago_lines[5008][:40]]
    with pytest.raises(DataError) as err:
        _read(lines, tmp_path)
    assert err.value.line == 5009
    assert "truncated" in str(err.value)
    assert "35 comma-separated fields" in str(err.value)


def test_wrong_field_count(chicago_lines, tmp_path):
    lines = list(chicago_lines)
    lines[100] = lines[100] + ",7"
    with pytest.raises(DataError) as err:
        _read(lines, tmp_path)
    assert err.value.line == 101
    assert err.value.found == "36 fields"


def test_text_in_numeric_field(chicago_lines, tmp_path):
    lines = list(chicago_lines)
    fields = lines[200].split(",")
    fields[6] = "warm"
    lines[200] = ",".join(fields)
    with pytest.raises(DataError) as err:
        _read(lines, tmp_path)
    assert err.value.line == 201
    assert "weaTDryBul" in err.value.column
    assert err.value.found == "'warm'"


def test_empty_file(tmp_path):
    path = tmp_path / "empty.epw"
    path.write_bytes(b"")
    with pytest.raises(DataError, match="empty"):
        read_epw(path)


def test_wrong_kind_of_file(tmp_path):
    path = tmp_path / "weather.epw"
    path.write_text("Time,TemperatureF\n2024-01-01 00:00,32\n")
    with pytest.raises(DataError) as err:
        read_epw(path)
    assert err.value.line == 1
    assert "not an EPW" in str(err.value)
    # the first line is not quoted: a weather source pointing at another file must not echo it
    assert "Time" not in str(err.value) and "TemperatureF" not in str(err.value)


def test_bad_header_number(chicago_lines, tmp_path):
    lines = list(chicago_lines)
    lines[0] = lines[0].replace("41.98", "north")
    with pytest.raises(DataError) as err:
        _read(lines, tmp_path)
    assert err.value.column == "latitude"
    assert err.value.line == 1


def test_header_only(chicago_lines, tmp_path):
    with pytest.raises(DataError, match="no data rows"):
        _read(chicago_lines[:8], tmp_path)


def test_not_found(tmp_path):
    with pytest.raises(DataError, match="not found"):
        read_epw(tmp_path / "nope.epw")


# ---- other EPW layouts, built from the project's own sample file -----------------------------

SAMPLE = (
    Path(__file__).resolve().parents[2] / "sample_data" / "weather" / "MPCStudio_Sample_Chicago.epw"
)


@pytest.fixture(scope="module")
def sample_lines():
    return SAMPLE.read_text().splitlines()


def _with_year(line: str, year: int) -> str:
    return f"{year}," + line.split(",", 1)[1]


def test_actual_year_file_keeps_its_year(sample_lines, tmp_path):
    lines = sample_lines[:8] + [_with_year(ln, 2019) for ln in sample_lines[8:]]
    df, meta = _read(lines, tmp_path)
    assert meta["year"] == 2019
    assert df.index[0] == pd.Timestamp("2019-01-01 07:00", tz="UTC")


def test_29_february_rows_dropped_or_kept(sample_lines, tmp_path):
    body = sample_lines[8:]
    feb28 = [ln for ln in body if ln.split(",")[1:3] == ["2", "28"]]
    feb29 = [ln.replace(",2,28,", ",2,29,", 1) for ln in feb28]
    at = body.index(feb28[-1]) + 1
    body = body[:at] + feb29 + body[at:]
    body = [_with_year(ln, 1990) if ln.split(",")[1] == "1" else ln for ln in body]  # a TMY
    df, meta = _read(sample_lines[:8] + body, tmp_path)
    assert meta["year"] == 2023 and len(df) == 8761
    assert any("29 February rows were dropped" in s for s in meta["issues"])
    leap, meta = read_epw(tmp_path / "bad.epw", year=2024)
    assert len(leap) == 8785 and not any("repeats" in s for s in meta["issues"])
    assert (np.diff(leap.index.asi8) == 3600 * 10**9).all()


def test_partial_period_and_sub_hourly(sample_lines, tmp_path):
    header = list(sample_lines[:8])
    header[7] = "DATA PERIODS,1,2,Data,Sunday, 1/ 1, 1/ 2"
    rows = []
    for ln in sample_lines[8:56]:  # 1-2 January, hourly, made into half-hourly records
        f = ln.split(",")
        first, second = list(f), list(f)
        first[4], second[4] = "30", "60"
        rows += [",".join(first), ",".join(second)]
    df, meta = _read(header + rows, tmp_path)
    assert meta["records_per_hour"] == 2 and len(df) == 96
    assert df.index[0] == pd.Timestamp("2023-01-01 06:30", tz="UTC")  # 00:30 LST
    assert (np.diff(df.index.asi8) == 1800 * 10**9).all()
    assert meta["radiation_shift_s"] == -900.0
    # partial file: the last radiation value is held, not wrapped to the first
    raw, _ = read_epw(tmp_path / "bad.epw", shift_radiation=False)
    assert df["weaHGloHor"].iloc[-1] == raw["weaHGloHor"].iloc[-1]
