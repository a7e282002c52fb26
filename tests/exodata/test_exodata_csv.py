"""read_csv / from_frame on small frozen CSV files, with hand-computed answers."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError, UnitError
from core.exodata import from_frame, peek_csv, read_csv, suggest_mapping

DATA = Path(__file__).resolve().parents[1] / "data" / "exodata"
WU_MAP = {
    "TemperatureF": ("weaTDryBul", "degF"),
    "Dew PointF": ("weaTDewPoi", "degF"),
    "Humidity": ("weaRelHum", "percent"),
    "Sea Level PressureIn": ("weaPAtm", "inHg"),
    "WindDirDegrees": ("weaWinDir", "deg"),
    "Wind SpeedMPH": ("weaWinSpe", "mph"),
}
MESSY_MAP = {
    "rh_pct": ("weaRelHum", "percent"),
    "temp_c": ("weaTDryBul", "degC"),
    "power_kw": ("PTot", "kW"),
}


def f_to_k(f):
    return (f - 32) * 5 / 9 + 273.15


def test_weather_underground_custom_export_pdt():
    df, meta = read_csv(DATA / "wu_custom_pdt.csv", WU_MAP)
    # zone from the column name; 23:56 PST = 07:56 UTC, and after the DST start at 02:00,
    # 03:56 PDT = 10:56 UTC: the UTC stamps stay hourly across the change.
    assert meta["tz"] == "America/Los_Angeles"
    assert df.index[0] == pd.Timestamp("2023-03-12 07:56", tz="UTC")
    assert (np.diff(df.index.asi8) == 3600 * 10**9).all()
    assert df["weaTDryBul"].iloc[0] == pytest.approx(f_to_k(48.9), abs=1e-9)
    # '-' at 04:56 is a 1 h gap between good values: linear interpolation of 46.0 and 45.0 F
    assert df["weaTDryBul"].iloc[4] == pytest.approx(f_to_k(45.5), abs=1e-9)
    # 'Calm' is 0 wind; 30.12 inHg = 30.12 * 3386.389 Pa (NIST, 7 digits; pint derives inHg from
    # the density of mercury and agrees to 1e-7, hence rel=1e-6)
    assert df["weaWinSpe"].iloc[2] == 0.0
    assert df["weaPAtm"].iloc[0] == pytest.approx(30.12 * 3386.389, rel=1e-6)
    assert df["weaRelHum"].iloc[0] == pytest.approx(0.83)
    assert df["weaWinDir"].iloc[0] == pytest.approx(np.radians(280))
    assert meta["columns"]["TemperatureF"]["filled"] == 1
    assert any("America/Los_Angeles" in s and "TimePDT" in s for s in meta["issues"])


def test_weather_underground_daily_layout_picks_the_full_date_column():
    df, meta = read_csv(DATA / "wu_daily_2013-07-01.csv", WU_MAP)
    assert meta["time_column"] == "DateUTC"
    assert meta["tz"] == "UTC"
    assert df.index[0] == pd.Timestamp("2013-07-01 07:56", tz="UTC")
    assert len(df) == 10
    # -9999 (WU missing code) at 14:56 UTC, filled from 55.9 F and 60.1 F
    assert df["weaTDryBul"].iloc[7] == pytest.approx(f_to_k(58.0), abs=1e-9)


def test_fall_back_latin1_semicolon_decimal_comma():
    path = DATA / "paris_fallback_latin1.csv"
    mapping = {
        "Température extérieure (°C)": ("weaTDryBul", "degC"),
        "Puissance (kW)": ("PTot", "kW"),
    }
    with pytest.raises(DataError) as err:  # 'Horodatage' is not a recognised time name
        read_csv(path, mapping, tz="Europe/Paris")
    assert "no time column" in str(err.value) and "Horodatage" in err.value.found
    df, meta = read_csv(
        path, mapping, time_column="Horodatage", time_format="%d/%m/%Y %H:%M", tz="Europe/Paris"
    )
    assert (meta["encoding"], meta["delimiter"], meta["decimal"]) == ("latin-1", ";", ",")
    # 01:30 CEST, 02:00 CEST, 02:30 CEST, 02:00 CET, 02:30 CET, 03:00 CET: every 30 min in UTC
    expected = pd.date_range("2024-10-26 23:30", periods=6, freq="30min", tz="UTC").as_unit("ns")
    pd.testing.assert_index_equal(df.index, expected, check_names=False)
    np.testing.assert_allclose(df["weaTDryBul"], 273.15 + np.array([8.5, 8.25, 8, 7.75, 7.5, 7.25]))
    assert df["PTot"].iloc[1] == 11500.0
    assert any("repeated hour" in s for s in meta["issues"])


def test_spring_forward_bom_tab_and_geography():
    path = DATA / "chicago_springforward_bom.tsv"
    mapping = {
        "Zone temperature west [degC]": ("TZon_wes", "degC"),
        "Heater power west [W]": ("PHea_wes", "W"),
    }
    df, meta = read_csv(path, mapping, tz="from_geography", latitude=41.98, longitude=-87.92)
    assert (meta["encoding"], meta["delimiter"], meta["tz"]) == (
        "utf-8-sig",
        "\t",
        "America/Chicago",
    )
    # 02:30 does not exist on 12 March 2023 in Chicago: moved forward to 03:30 CDT = 08:30 UTC
    assert list(df.index.strftime("%H:%M")) == ["07:00", "07:30", "08:30", "09:00", "09:30"]
    assert df["TZon_wes"].iloc[2] == pytest.approx(294.15)
    assert any("skipped" in s for s in meta["issues"])
    same, _ = read_csv(path, mapping, tz="America/Chicago")
    pd.testing.assert_frame_equal(df, same)


def test_messy_file_sorting_duplicates_bounds_gaps():
    df, meta = read_csv(DATA / "messy_utc.csv", MESSY_MAP)
    assert meta["unsorted"] and meta["duplicates"] == 3
    assert len(df) == 13 and df.index.is_monotonic_increasing
    # duplicates averaged: 04:00 power (5+7)/2 kW, 12:00 (6+8+10)/3 kW
    assert df.at[pd.Timestamp("2024-05-01 04:00", tz="UTC"), "PTot"] == 6000.0
    assert df.at[pd.Timestamp("2024-05-01 12:00", tz="UTC"), "PTot"] == 8000.0
    # RH 100.3 % is within 5 % of the range: clipped to 1; averaged with 99.7 %
    assert df.at[pd.Timestamp("2024-05-01 04:00", tz="UTC"), "weaRelHum"] == pytest.approx(0.9985)
    # RH 250 % is far out: missing, then a 1 h gap interpolated between 0.9985 and 0.60
    assert df.at[pd.Timestamp("2024-05-01 05:00", tz="UTC"), "weaRelHum"] == pytest.approx(0.79925)
    # temp: a 1 h gap interpolated (12 degC), a 5 h gap left empty and reported
    assert df.at[pd.Timestamp("2024-05-01 02:00", tz="UTC"), "weaTDryBul"] == pytest.approx(285.15)
    assert df["weaTDryBul"].isna().sum() == 5
    assert meta["gaps"] == [
        {
            "variable": "weaTDryBul",
            "start": pd.Timestamp("2024-05-01 06:00", tz="UTC"),
            "hours": 5.0,
        }
    ]
    issues = " | ".join(meta["issues"])
    assert "3 duplicate timestamps at 2024-05-01 04:00 UTC, 2024-05-01 12:00 UTC" in issues
    assert "A gap of 5 h in 'temp_c' from 2024-05-01 06:00 UTC was left empty." in issues
    assert "not in time order (first at line 5)" in issues
    assert "clipped" in issues and "treated as missing" in issues


def test_messy_file_with_shorter_max_gap_leaves_more_empty():
    df, meta = read_csv(DATA / "messy_utc.csv", MESSY_MAP, max_gap="30min")
    assert np.isnan(df.at[pd.Timestamp("2024-05-01 02:00", tz="UTC"), "weaTDryBul"])
    assert len(meta["gaps"]) == 3  # temp 02:00, temp 06:00-10:00, RH 05:00


def test_resample_mean_for_power_interpolation_for_temperature():
    df, _ = read_csv(DATA / "messy_utc.csv", MESSY_MAP, resample="2h")
    assert df.index[0] == pd.Timestamp("2024-05-01 00:00", tz="UTC")
    assert (np.diff(df.index.asi8) == 2 * 3600 * 10**9).all()
    # power: mean over [t, t + 2 h): (1 + 2)/2 kW, (3 + 4)/2 kW
    assert df["PTot"].iloc[0] == 1500.0 and df["PTot"].iloc[1] == 3500.0
    # temperature: instantaneous, interpolated to the grid instant (02:00 from 01:00 and 03:00)
    assert df["weaTDryBul"].iloc[1] == pytest.approx(285.15)
    fine, _ = read_csv(DATA / "wu_custom_pdt.csv", WU_MAP, resample="30min")
    # 08:00 UTC lies 4/60 h after the 07:56 sample (48.9 F) toward 08:56 (48.0 F)
    t = fine.at[pd.Timestamp("2023-03-12 08:00", tz="UTC"), "weaTDryBul"]
    assert t == pytest.approx(f_to_k(48.9 + (48.0 - 48.9) * 4 / 60), abs=1e-9)
    # wind speed is a rate: the time-weighted mean over [t, t + 30 min), each sample holding
    # until the next. [08:30, 09:00) is 26 min of the 07:56 sample (5.8 mph) and 4 min of the
    # 08:56 sample (4.6 mph); [09:00, 09:30), with no sample of its own, is all 4.6 mph.
    mph = 0.44704
    assert fine.at[pd.Timestamp("2023-03-12 08:30", tz="UTC"), "weaWinSpe"] == pytest.approx(
        (26 * 5.8 + 4 * 4.6) / 30 * mph, abs=1e-12
    )
    assert fine.at[pd.Timestamp("2023-03-12 09:00", tz="UTC"), "weaWinSpe"] == pytest.approx(
        4.6 * mph
    )


def test_resample_off_grid_only_reads_once_with_the_same_result():
    """``resample_off_grid_only``: a file off the grid is resampled exactly as ``resample``
    does; a file already on the grid is kept exactly as read without ``resample``."""
    off, meta = read_csv(DATA / "wu_custom_pdt.csv", WU_MAP, resample="30min",
                         resample_off_grid_only=True)  # fmt: skip
    want, _ = read_csv(DATA / "wu_custom_pdt.csv", WU_MAP, resample="30min")
    pd.testing.assert_frame_equal(off, want)
    assert meta["resampled"] and meta["source_step_s"] == 3600.0 and meta["step_s"] == 1800.0
    hourly = "time,t\n" + "\n".join(f"2024-05-01 {h:02d}:00,{10 + h}" for h in range(6))
    kept, meta = read_csv(io.StringIO(hourly), {"t": ("weaTDryBul", "degC")}, tz="UTC",
                          resample="1h", resample_off_grid_only=True)  # fmt: skip
    plain, _ = read_csv(io.StringIO(hourly), {"t": ("weaTDryBul", "degC")}, tz="UTC")
    pd.testing.assert_frame_equal(kept, plain)
    assert not meta["resampled"] and meta["source_step_s"] == 3600.0
    # on a 1-hour grid but half an hour off its whole multiples: resampled
    shifted = hourly.replace(":00,", ":30,")
    _, meta = read_csv(io.StringIO(shifted), {"t": ("weaTDryBul", "degC")}, tz="UTC",
                       resample="1h", resample_off_grid_only=True)  # fmt: skip
    assert meta["resampled"]


def test_from_frame_with_index_and_numeric_values():
    idx = pd.date_range("2024-01-01", periods=4, freq="15min", tz="America/New_York")
    frame = pd.DataFrame({"T": [68.0, 69.0, np.nan, 71.0], "P": [1.0, 2.0, 3.0, -9999.0]}, idx)
    df, meta = from_frame(frame, {"T": ("TZon_hal", "degF"), "P": ("PHea_hal", "kW")})
    assert df.index[0] == pd.Timestamp("2024-01-01 05:00", tz="UTC")
    assert df["TZon_hal"].iloc[2] == pytest.approx(f_to_k(70.0))
    assert np.isnan(df["PHea_hal"].iloc[3])  # -9999 code at the end: a trailing gap
    assert meta["gaps"][0]["variable"] == "PHea_hal"


def test_buffer_input_and_bytes():
    data = (DATA / "messy_utc.csv").read_bytes()
    a, _ = read_csv(io.BytesIO(data), MESSY_MAP)
    b, meta = read_csv(data, MESSY_MAP)
    pd.testing.assert_frame_equal(a, b)
    assert meta["file"] == "<buffer>"


def test_suggest_mapping_weather_underground():
    table = pd.read_csv(DATA / "wu_daily_2013-07-01.csv", dtype=str, skiprows=1)
    table.columns = [c.replace("<br />", "") for c in table.columns]
    got = suggest_mapping(list(table.columns), table.head(5))
    assert got["TemperatureF"] == ("weaTDryBul", "degF")
    assert got["Dew PointF"] == ("weaTDewPoi", "degF")
    assert got["Humidity"] == ("weaRelHum", "percent")
    assert got["Sea Level PressureIn"] == ("weaPAtm", "inHg")
    assert got["WindDirDegrees"] == ("weaWinDir", "deg")
    assert got["Wind SpeedMPH"] == ("weaWinSpe", "mph")
    assert got["Wind Direction"] == (None, None)  # text: West, WSW, Calm
    assert got["Conditions"] == (None, None)
    assert got["TimePDT"] == (None, None) and got["DateUTC"] == (None, None)


@pytest.mark.parametrize(
    "column, values, expected",
    [
        ("Humidity", [0.4, 0.55, 0.9], ("weaRelHum", "1")),
        ("Humidity", [40, 55, 90], ("weaRelHum", "percent")),
        ("Temperature", [291.0, 295.0], ("weaTDryBul", "K")),
        ("Temperature", [21.0, 24.0], ("weaTDryBul", "degC")),
        ("Temperature", [68.0, 75.0], ("weaTDryBul", "degF")),
        ("T_out [degC]", [1.0], ("weaTDryBul", "degC")),
        ("Pressure", [1013.2, 1009.0], ("weaPAtm", "hPa")),
        ("Pressure", [101325.0], ("weaPAtm", "Pa")),
        ("GHI", [0, 500], ("weaHGloHor", "W/m2")),
        ("Power [kW]", [3.2], ("PTot", "kW")),
        ("TZon_wes", [293.0], ("TZon_wes", "K")),
        ("Comment", ["ok", "fine"], (None, None)),
    ],
)
def test_suggest_mapping_from_values(column, values, expected):
    assert suggest_mapping([column], {column: values})[column] == expected


# ---- errors ----------------------------------------------------------------------------------


def _write(tmp_path, text, name="bad.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_error_unknown_unit_names_column():
    with pytest.raises(UnitError) as err:
        read_csv(DATA / "wu_custom_pdt.csv", {"TemperatureF": ("weaTDryBul", "degX")})
    assert err.value.column == "TemperatureF" and "degX" in str(err.value)


def test_error_unit_of_wrong_quantity():
    with pytest.raises(UnitError) as err:
        read_csv(DATA / "wu_custom_pdt.csv", {"TemperatureF": ("weaTDryBul", "kW")})
    assert err.value.column == "TemperatureF" and "temperature" in str(err.value)


def test_error_unknown_variable_and_missing_column():
    with pytest.raises(DataError) as err:
        read_csv(DATA / "wu_custom_pdt.csv", {"TemperatureF": ("weaTemp", "degF")})
    assert err.value.column == "TemperatureF" and "weaTemp" in str(err.value)
    with pytest.raises(DataError) as err:
        read_csv(DATA / "wu_custom_pdt.csv", {"Temp": ("weaTDryBul", "degF")})
    assert err.value.column == "Temp" and "TemperatureF" in err.value.expected


def test_error_text_in_numeric_column(tmp_path):
    path = _write(tmp_path, "time,temp_c\n2024-01-01 00:00,1.0\n2024-01-01 01:00,warm\n")
    with pytest.raises(DataError) as err:
        read_csv(path, {"temp_c": ("weaTDryBul", "degC")}, tz="UTC")
    assert (err.value.file, err.value.line, err.value.column) == ("bad.csv", 3, "temp_c")
    assert err.value.found == "'warm'"


def test_error_bad_time_stamp(tmp_path):
    path = _write(tmp_path, "time,temp_c\n2024-01-01 00:00,1.0\n\nyesterday,2.0\n")
    with pytest.raises(DataError) as err:
        read_csv(path, {"temp_c": ("weaTDryBul", "degC")}, tz="UTC", time_format="%Y-%m-%d %H:%M")
    assert err.value.line == 4 and err.value.found == "'yesterday'"


def test_error_naive_times_without_zone(tmp_path):
    path = _write(tmp_path, "time,temp_c\n2024-01-01 00:00,1.0\n2024-01-01 01:00,2.0\n")
    with pytest.raises(DataError, match="no time zone"):
        read_csv(path, {"temp_c": ("weaTDryBul", "degC")})
    with pytest.raises(DataError, match="unknown time zone"):
        read_csv(path, {"temp_c": ("weaTDryBul", "degC")}, tz="Chicago")
    df, _ = read_csv(path, {"temp_c": ("weaTDryBul", "degC")}, tz="UTC-6")
    assert df.index[0] == pd.Timestamp("2024-01-01 06:00", tz="UTC")


def test_error_wrong_field_count(tmp_path):
    path = _write(tmp_path, "time,temp_c\n2024-01-01T00:00Z,1.0\n2024-01-01T01:00Z,2.0,3,4\n")
    with pytest.raises(DataError) as err:
        read_csv(path, {"temp_c": ("weaTDryBul", "degC")})
    assert err.value.line == 3 and "4 fields" in err.value.found


def test_error_empty_and_header_only(tmp_path):
    with pytest.raises(DataError, match="empty"):
        read_csv(_write(tmp_path, ""), {"a": ("weaTDryBul", "degC")})
    with pytest.raises(DataError, match="no data rows"):
        read_csv(_write(tmp_path, "time,a\n"), {"a": ("weaTDryBul", "degC")})


def test_error_wrong_kind_of_file(chicago_epw, tmp_path):
    with pytest.raises(DataError, match="EPW"):
        read_csv(chicago_epw, {"a": ("weaTDryBul", "degC")})
    zipped = tmp_path / "model.fmu"
    zipped.write_bytes(b"PK\x03\x04" + b"\x00" * 64)
    with pytest.raises(DataError, match="ZIP"):
        read_csv(zipped, {"a": ("weaTDryBul", "degC")})


def test_error_no_columns_mapped():
    with pytest.raises(DataError, match="no columns"):
        read_csv(DATA / "messy_utc.csv", {})


def test_separate_date_and_time_columns():
    mapping = {"Outdoor Temp (F)": ("weaTDryBul", "degF"), "Meter kW": ("PTot", "kW")}
    df, meta = read_csv(DATA / "date_and_time_columns.csv", mapping, tz="America/New_York")
    # 15 Jan 2024 11:00 PM EST = 16 Jan 04:00 UTC; 12:00 AM is midnight
    expected = pd.date_range("2024-01-16 04:00", periods=3, freq="1h", tz="UTC").as_unit("ns")
    pd.testing.assert_index_equal(df.index, expected)
    assert meta["time_column"] == ("Date", "Time")
    assert any("combined" in s for s in meta["issues"])
    columns, sample = peek_csv(DATA / "date_and_time_columns.csv")
    assert suggest_mapping(columns, sample)["Meter kW"] == ("PTot", "kW")
    assert suggest_mapping(columns, sample)["Outdoor Temp (F)"] == ("weaTDryBul", "degF")


def test_epoch_seconds_and_peek(tmp_path):
    path = tmp_path / "epoch.csv"
    path.write_text("time,T\n1704067200,20\n1704070800,21\n")  # 2024-01-01 00:00 and 01:00 UTC
    df, _ = read_csv(path, {"T": ("TZon_hal", "degC")}, time_format="epoch_s")
    assert df.index[0] == pd.Timestamp("2024-01-01 00:00", tz="UTC")
    assert df.index[1] == pd.Timestamp("2024-01-01 01:00", tz="UTC")
    columns, sample = peek_csv(DATA / "wu_daily_2013-07-01.csv", n=3)
    assert columns[0] == "TimePDT" and columns[-1] == "DateUTC" and len(sample) == 3


def test_stamps_with_their_own_offsets_and_thousands_separators():
    """ISO stamps across the Paris fall-back carry +02:00 then +01:00: UTC is unambiguous."""
    text = (
        b"time,P\n"
        b'2024-10-27T01:30:00+02:00,"1,250.5"\n'
        b"2024-10-27T02:30:00+02:00,900\n"
        b"2024-10-27T02:30:00+01:00,800\n"
    )
    df, meta = read_csv(text, {"P": ("PTot", "W")}, tz="Europe/Paris")
    expected = pd.DatetimeIndex(
        ["2024-10-26 23:30", "2024-10-27 00:30", "2024-10-27 01:30"], tz="UTC"
    ).as_unit("ns")
    pd.testing.assert_index_equal(df.index, expected)
    assert df["PTot"].tolist() == [1250.5, 900.0, 800.0]
    assert meta["issues"] == []
