"""Cell values with units, and time-weighted resampling of rates and amounts."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import (
    peek_csv,
    read_constraints,
    read_csv,
    read_internal_loads,
    read_parameters,
    suggest_mapping,
)


def f_to_k(f):
    return (np.asarray(f, float) - 32.0) * 5.0 / 9.0 + 273.15


def csv(rows: list[str], header: str = "Time,Value") -> io.BytesIO:
    return io.BytesIO(("\n".join([header, *rows]) + "\n").encode("utf-8"))


# ---------------------------------------------------------------------------- units in cells


@pytest.mark.parametrize(
    "cells, variable, unit, expected",
    [
        (["55 °F", "56°F", "57 F", "58"], "weaTDryBul", "degF", f_to_k([55, 56, 57, 58])),
        (["45%", "46 %", "47", "48 percent"], "weaRelHum", "percent", [0.45, 0.46, 0.47, 0.48]),
        (["5 mph", "Calm", "6mph", "7 MPH"], "weaWinSpe", "mph", np.array([5, 0, 6, 7]) * 0.44704),
        # Weather Underground writes "in" for inches of mercury in its pressure cells
        (["29.92 in", "30.01in", "30", "29.5 inHg"], "weaPAtm", "inHg",
         np.array([29.92, 30.01, 30.0, 29.5]) * 3386.389),
        # hPa and mbar are the same unit under two names: a cell in hPa agrees with mbar
        (["1013 hPa", "1012 mbar", "1,011.5 mb", "1010"], "weaPAtm", "mbar",
         np.array([1013, 1012, 1011.5, 1010]) * 100.0),
    ],
)  # fmt: skip
def test_a_unit_in_a_cell_that_agrees_with_the_map_is_stripped(cells, variable, unit, expected):
    times = [f"2023-01-01 0{h}:00" for h in range(len(cells))]
    rows = [f'{t},"{c}"' for t, c in zip(times, cells, strict=True)]
    df, meta = read_csv(csv(rows), {"Value": (variable, unit)}, tz="UTC")
    # inHg is defined at 0 degC: 3386.389 Pa to 7 digits, hence the relative tolerance
    np.testing.assert_allclose(df[variable].to_numpy(), expected, rtol=1e-6)
    assert meta["columns"]["Value"]["missing"] == 0
    with_unit = sum(
        not c.replace(".", "").replace(",", "").isdigit() and c != "Calm" for c in cells
    )
    assert f"{with_unit} cells of 'Value' carried the unit {unit}" in " ".join(meta["issues"])


def test_a_cell_with_another_unit_is_an_error_naming_line_and_column():
    rows = ["2023-01-01 00:00,55 °F", "2023-01-01 01:00,-", "2023-01-01 02:00,13 °C"]
    with pytest.raises(DataError) as info:
        read_csv(csv(rows, "Time,TemperatureF"), {"TemperatureF": ("weaTDryBul", "degF")}, tz="UTC")
    err = info.value
    assert (err.file, err.line, err.column) == ("<buffer>", 4, "TemperatureF")
    assert "degF" in err.expected and err.found == "'13 °C'"


def test_a_word_after_a_number_is_still_text():
    rows = ["2023-01-01 00:00,12 apples", "2023-01-01 01:00,13"]
    with pytest.raises(DataError, match="text in a numeric column") as info:
        read_csv(csv(rows), {"Value": ("weaTDryBul", "degC")}, tz="UTC")
    assert info.value.line == 2 and info.value.found == "'12 apples'"


# ---------------------------------------------------------------------------- resampling


def test_mean_of_a_rate_weights_each_sample_by_the_time_it_held():
    """Three readings of 0 W a minute apart, then 1000 W held for 57 minutes: the hour's mean
    power is (3 * 0 + 57 * 1000) / 60 = 950 W (an equal-weight mean would say 250 W)."""
    rows = [
        "2023-01-01 00:00,0",
        "2023-01-01 00:01,0",
        "2023-01-01 00:02,0",
        "2023-01-01 00:03,1",
        "2023-01-01 01:00,0",
        "2023-01-01 02:00,0",
    ]
    df, _ = read_csv(csv(rows), {"Value": ("PTot", "kW")}, tz="UTC", resample="1h")
    assert df["PTot"].tolist() == pytest.approx([950.0, 0.0, 0.0], abs=1e-9)


def test_time_weighted_mean_and_sum_agree_with_a_fine_grid_average():
    """Irregular power readings and rain amounts against a second method: the held signal on a
    1-second grid, averaged (power) or summed as amount per second (rain) over each 15 min bin.
    The two methods agree to rounding (1e-9 relative) because sample times fall on whole
    seconds and the 1 s grid resolves every hold exactly."""
    rng = np.random.default_rng(3)
    gaps = rng.choice([20, 45, 60, 300, 610, 1400], size=120)
    start = pd.Timestamp("2023-06-01", tz="UTC")
    stamps = (start + pd.to_timedelta(np.cumsum(gaps), unit="s")).as_unit("ns")
    power = rng.uniform(0, 5, size=len(stamps))  # [kW]
    rain = rng.uniform(0, 2, size=len(stamps))  # [mm] per interval
    rows = [
        f"{t:%Y-%m-%d %H:%M:%S},{p:.6f},{r:.6f}"
        for t, p, r in zip(stamps, power, rain, strict=True)
    ]
    cmap = {"P": ("PTot", "kW"), "R": ("weaLiqPre", "mm")}
    df, _ = read_csv(csv(rows, "Time,P,R"), cmap, tz="UTC", resample="15min", max_gap="2h")
    power, rain = np.round(power, 6), np.round(rain, 6)

    # second method: hold each reading until the next one on a 1 s grid
    end = stamps[-1] + pd.Timedelta(seconds=int(np.median(gaps)))
    second = pd.date_range(stamps[0], end, freq="1s", inclusive="left").as_unit("ns")
    pos = np.searchsorted(stamps.asi8, second.asi8, side="right") - 1
    held = np.diff(np.append(stamps.asi8, stamps.asi8[-1] + int(np.median(gaps)) * 10**9)) / 1e9
    p_fine = pd.Series(power[pos] * 1000.0, index=second)
    r_fine = pd.Series(rain[pos] / 1000.0 / held[pos], index=second)  # [m/s]
    bins = second.floor("15min")
    p_ref = p_fine.groupby(bins).mean().reindex(df.index)
    r_ref = r_fine.groupby(bins).sum().reindex(df.index)
    np.testing.assert_allclose(df["PTot"], p_ref, rtol=1e-9)
    np.testing.assert_allclose(df["weaLiqPre"], r_ref, rtol=1e-9, atol=1e-15)
    # an amount spread over finer bins keeps its total
    assert df["weaLiqPre"].sum() == pytest.approx(
        r_fine[(second >= df.index[0]) & (second < df.index[-1] + pd.Timedelta("15min"))].sum()
    )


def test_a_long_gap_is_not_held_over():
    """A reading followed by 5 h without data stands for the typical 1 h step only: the hours
    after it stay empty and are reported as a gap."""
    rows = ["2023-01-01 00:00,1", "2023-01-01 01:00,2", "2023-01-01 02:00,3",
            "2023-01-01 07:00,4", "2023-01-01 08:00,5"]  # fmt: skip
    df, meta = read_csv(csv(rows), {"Value": ("PTot", "kW")}, tz="UTC", resample="1h")
    assert df["PTot"].iloc[:3].tolist() == [1000.0, 2000.0, 3000.0]
    assert df["PTot"].iloc[3:7].isna().all()
    assert df["PTot"].iloc[7:].tolist() == [4000.0, 5000.0]
    assert meta["gaps"] == [
        {"variable": "PTot", "start": pd.Timestamp("2023-01-01 03:00", tz="UTC"), "hours": 4.0}
    ]


# ---------------------------------------------------------------------------- table shape


def test_a_delimiter_at_the_end_of_every_row_does_not_shift_the_columns():
    """Pandas would make the time column an index and read the temperatures as times."""
    rows = ["2023-01-01 00:00,1,", "2023-01-01 01:00,2,"]
    df, _ = read_csv(csv(rows, "Time,T"), {"T": ("weaTDryBul", "degC")}, tz="UTC")
    assert df.index[0] == pd.Timestamp("2023-01-01 00:00", tz="UTC")
    assert df["weaTDryBul"].tolist() == pytest.approx([274.15, 275.15], abs=1e-12)


def test_a_value_beyond_the_header_is_an_error_at_its_line():
    text = "Name,Free,Value,Minimum,Maximum,Covariance,Unit\nR,True,1,0,2,,K/W,oops\n"
    with pytest.raises(DataError, match="wrong number of fields") as info:
        read_parameters(io.StringIO(text))
    assert info.value.line == 2 and info.value.found == "8 fields"


@pytest.mark.parametrize(
    "call, column",
    [
        (lambda src: read_csv(src, {"T": ("weaTDryBul", "degC")}, tz="Mars/Olympus"), "Time"),
        (lambda src: read_internal_loads(src, {"T": ("intFoo_wes", "W")}, tz="UTC"), "T"),
        (lambda src: read_constraints(src, {"T": ("TZon", "GTE", "degC")}, tz="UTC"), "T"),
        (lambda src: read_constraints(src, {"E": ("TZon_wes", "initial", "degC")}, tz="UTC"), "E"),
    ],
)  # fmt: skip
def test_errors_name_the_file_and_the_column(call, column):
    src = io.BytesIO(b"Time,T,E\n2023-01-01 00:00,1,\n2023-01-01 01:00,2,\n")
    src.name = "site.csv"
    with pytest.raises(DataError) as info:
        call(src)
    assert (info.value.file, info.value.column) == ("site.csv", column)
    assert info.value.expected and info.value.found


def test_suggested_mapping_reads_cells_with_units():
    """The wizard's proposal takes the unit written in the cells, and read_csv then accepts
    those cells: the suggestion and the reader agree."""
    text = (
        "Time,Temp,Humidity,Wind,Pressure,WindDir\n"
        "2023-01-01 00:00,55 °F,45%,5 mph,29.92 in,270°\n"
        "2023-01-01 01:00,-,50 %,Calm,30.01 in,180°\n"
        "2023-01-01 02:00,57 °F,55%,7 mph,30.00 in,90°\n"
    )
    columns, sample = peek_csv(io.StringIO(text))
    got = suggest_mapping(columns, sample)
    assert got == {
        "Time": (None, None),
        "Temp": ("weaTDryBul", "degF"),
        "Humidity": ("weaRelHum", "percent"),
        "Wind": ("weaWinSpe", "mph"),
        "Pressure": ("weaPAtm", "inHg"),
        "WindDir": ("weaWinDir", "deg"),
    }
    df, meta = read_csv(io.StringIO(text), {c: v for c, v in got.items() if v[0]}, tz="UTC")
    np.testing.assert_allclose(df["weaTDryBul"], f_to_k([55, 56, 57]))  # 01:00 interpolated
    np.testing.assert_allclose(df["weaWinDir"], np.radians([270, 180, 90]))
    np.testing.assert_allclose(df["weaPAtm"], np.array([29.92, 30.01, 30.0]) * 3386.389, rtol=1e-6)
    assert df["weaWinSpe"].iloc[1] == 0.0 and meta["columns"]["Temp"]["filled"] == 1
