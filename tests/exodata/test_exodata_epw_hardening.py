"""Malformed EPW files, one case per class found by fuzzing (issue 13), and the 1 January wrap.

Each bad case must give a :class:`core.errors.DataError` that names the file, the line, the
field, what was expected and what was found; the good-but-odd cases (blank trailing fields, a
value far outside the physical range) give a result that keeps the data contract.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import read_epw
from core.exodata.epw import YEAR_RANGE

SAMPLE = (
    Path(__file__).resolve().parents[2] / "sample_data" / "weather" / "MPCStudio_Sample_Chicago.epw"
)


@pytest.fixture(scope="module")
def two_days() -> list[str]:
    """The sample EPW cut to 1-2 January (48 hourly rows), header adjusted."""
    lines = SAMPLE.read_text().splitlines()
    header = list(lines[:8])
    header[7] = "DATA PERIODS,1,1,Data,Sunday, 1/ 1, 1/ 2"
    return header + lines[8:56]


def _set(lines: list[str], row: int, field: int, value: str) -> list[str]:
    """Lines with data row ``row`` (0-based), field ``field`` (1-based) set to ``value``."""
    out = list(lines)
    fields = out[8 + row].split(",")
    fields[field - 1] = value
    out[8 + row] = ",".join(fields)
    return out


def _read(lines: list[str], **kw):
    return read_epw("\n".join(lines).encode("latin-1"), **kw)


# (case id, row, field, value, line in the error, column fragment, found fragment)
BAD_FIELDS = [
    ("text in field 27", 3, 27, "abc", 12, "field 27", "'abc'"),
    ("text in field 35", 4, 35, "x1", 13, "field 35", "'x1'"),
    ("lone quote", 5, 7, '"', 14, "weaTDryBul", "'\"'"),
    ("quote in a number", 5, 9, '"55', 14, "weaRelHum", "'\"55'"),
    ("year inf", 0, 1, "inf", 9, "field 1 (year)", "inf"),
    ("year 1e400", 0, 1, "1e400", 9, "field 1 (year)", "inf"),  # overflows to inf on parsing
    ("month 1.5", 2, 2, "1.5", 11, "field 2 (month)", "1.5"),
    ("hour 3.25", 2, 4, "3.25", 11, "field 4 (hour)", "3.25"),
    ("blank month", 2, 2, "", 11, "field 2 (month)", "empty"),
    ("dry bulb -inf", 7, 7, "-inf", 16, "weaTDryBul", "-inf"),
    ("dry bulb nan", 7, 7, "nan", 16, "weaTDryBul", "nan"),
    ("pressure 1e999", 7, 10, "1e999", 16, "weaPAtm", "inf"),
    ("year 0 in a row", 0, 1, "0", 9, "field 1 (year)", "0"),
]


@pytest.mark.parametrize(
    "row, field, value, line, column, found",
    [c[1:] for c in BAD_FIELDS],
    ids=[c[0] for c in BAD_FIELDS],
)
def test_bad_field_is_a_sentence(two_days, tmp_path, row, field, value, line, column, found):
    path = tmp_path / "bad.epw"
    path.write_text("\n".join(_set(two_days, row, field, value)) + "\n", encoding="latin-1")
    with pytest.raises(DataError) as err:
        read_epw(path)
    e = err.value
    assert e.file == "bad.epw" and e.line == line
    assert column in e.column and found in e.found and e.expected
    assert str(e).startswith("bad.epw, line")


def test_records_per_hour_nan_and_zero(two_days):
    for value in ("nan", "0", "7", "1.5", "inf"):
        lines = list(two_days)
        lines[7] = lines[7].replace("DATA PERIODS,1,1,", f"DATA PERIODS,1,{value},")
        with pytest.raises(DataError) as err:
            _read(lines)
        assert err.value.line == 8 and err.value.column == "records per hour", value


def test_header_numbers_must_be_finite(two_days):
    lines = list(two_days)
    loc = lines[0].split(",")
    loc[9] = "inf"
    lines[0] = ",".join(loc)
    with pytest.raises(DataError) as err:
        _read(lines)
    assert err.value.column == "elevation" and err.value.line == 1


@pytest.mark.parametrize("year", [0, -5, 3000, 1899, 2101, 2024.5, True, "2024", float("inf")])
def test_study_year_out_of_range_is_refused(two_days, year):
    with pytest.raises(DataError) as err:
        _read(two_days, year=year)
    assert err.value.column == "year"
    assert f"{YEAR_RANGE[0]} to {YEAR_RANGE[1]}" in err.value.expected


@pytest.mark.parametrize("year", [YEAR_RANGE[0], 2024, YEAR_RANGE[1], 2030.0])
def test_study_years_in_range_keep_their_year(two_days, year):
    df, meta = _read(two_days, year=year)
    assert meta["year"] == int(year)
    assert df.index[0] == pd.Timestamp(f"{int(year)}-01-01 07:00", tz="UTC")


def test_actual_year_file_with_a_year_out_of_range(two_days):
    lines = two_days[:8] + ["2500," + ln.split(",", 1)[1] for ln in two_days[8:]]
    with pytest.raises(DataError) as err:
        _read(lines)
    assert err.value.line == 9 and "field 1" in err.value.column and err.value.found == "2500"
    # with a study year given, the rows' years are only labels: accepted
    _, meta = _read(lines, year=2024)
    assert meta["year"] == 2024 and meta["source_years"] == [2500]


def test_blank_trailing_fields_are_missing_values(two_days):
    lines = _set(_set(two_days, 3, 27, ""), 3, 35, " ")
    lines = _set(lines, 4, 34, "")
    df, meta = _read(lines)
    assert len(df) == 48
    assert np.isnan(df["weaLiqPre"].iloc[4]) and meta["missing_counts"]["weaLiqPre"] == 1
    assert np.isnan(meta["text_fields"]["present_weather_observation"].iloc[3])


def test_blank_temperature_is_missing_and_counted(two_days):
    df, meta = _read(_set(two_days, 6, 7, ""))
    assert np.isnan(df["weaTDryBul"].iloc[6])
    assert meta["missing_counts"]["weaTDryBul"] == 1
    assert any("1 missing values of weaTDryBul" in s for s in meta["issues"])


@pytest.mark.parametrize(
    "field, value, column",
    [(7, "-999", "weaTDryBul"), (7, "-725.85", "weaTDryBul"), (22, "500", "weaWinSpe"),
     (13, "-500", "weaHHorIR"), (9, "140", "weaRelHum")],
)  # fmt: skip
def test_values_far_outside_the_physical_range_are_removed(two_days, field, value, column):
    """-999 degC is not EPW's missing code (99.9) but is no temperature: left empty, reported,
    never read as -725.85 K (the CSV readers' bounds policy)."""
    df, meta = _read(_set(two_days, 10, field, value))
    assert np.isnan(df[column].iloc[10])
    assert meta["out_of_range"][column] == {"clipped": 0, "removed": 1}
    assert any(s.startswith(f"{column}: values outside the physical range") for s in meta["issues"])
    assert df[column].drop(df.index[10]).notna().all()


def test_values_just_outside_the_range_are_clipped(two_days):
    df, meta = _read(_set(two_days, 10, 9, "101"))  # 101 % relative humidity
    assert df["weaRelHum"].iloc[10] == 1.0
    assert meta["out_of_range"]["weaRelHum"] == {"clipped": 1, "removed": 0}


# ---- 1 January, local midnight (issue 11) ---------------------------------------------------


def test_full_year_tmy_covers_local_midnight_of_1_january(chicago_epw):
    df, meta = read_epw(chicago_epw, year=2026)
    # 00:00 LST = 06:00 UTC is the file's last row (31 December hour 24) by the periodic year
    assert df.index[0] == pd.Timestamp("2026-01-01 06:00", tz="UTC")
    assert df.index[-1] == pd.Timestamp("2027-01-01 06:00", tz="UTC")
    pd.testing.assert_series_equal(df.iloc[0], df.iloc[-1], check_names=False)
    assert meta["start_wrapped"]


def test_study_starting_at_local_midnight_on_1_january(chicago_epw):
    """A study whose training starts at 00:00 local time on 1 January reads its weather."""
    import json

    from core.scenario import SAMPLE_DATA, Scenario
    from core.scenario import inputs as steps

    data = json.loads((SAMPLE_DATA / "sample_study.json").read_text())
    data["sources"]["weather"] = {"kind": "epw", "path": str(chicago_epw)}
    data["site"] = {"tz": "America/Chicago"}
    data["estimation"]["period"] = {"start": "2026-01-01T00:00", "end": "2026-01-02T00:00"}
    data["validation"]["period"] = {"start": "2026-01-02T00:00", "end": "2026-01-02T06:00"}
    data["control"].update(
        horizon="6h", step="30min", period={"start": "2026-01-02T06:00", "end": "2026-01-02T12:00"}
    )
    scenario = Scenario.from_json(data)
    inputs = {"weather": chicago_epw.read_bytes()}
    weather, meta = steps.read_weather(scenario, inputs)
    site = steps.site_of(scenario, meta)
    grid = steps.study_grid(scenario, site["tz"])
    assert grid[0] == pd.Timestamp("2026-01-01 06:00", tz="UTC")  # local midnight (CST)
    exo = steps.exogenous(scenario, weather, site, grid)
    # the dry bulb at local midnight is the file's 31 December hour 24 (its last row)
    last = chicago_epw.read_text(encoding="latin-1").splitlines()[-1].split(",")
    assert last[1:4] == ["12", "31", "24"]
    assert exo["weaTDryBul"].iloc[0] == pytest.approx(float(last[6]) + 273.15, abs=1e-9)
