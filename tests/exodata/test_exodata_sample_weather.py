"""The project's synthetic sample weather year: valid EPW, plausible Chicago climate."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from core.exodata import black_sky_temperature, read_epw, solar_position

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "sample_data" / "weather" / "make_sample_weather.py"
SAMPLE = ROOT / "sample_data" / "weather" / "MPCStudio_Sample_Chicago.epw"
LST = "Etc/GMT+6"


def _monthly(df: pd.DataFrame) -> pd.core.groupby.DataFrameGroupBy:
    # an hour-ending stamp belongs to the hour before it: 1 Feb 00:00 LST is January
    local = df.index.tz_convert(LST) - pd.Timedelta(seconds=1)
    return df.groupby(local.month)


@pytest.fixture(scope="module")
def sample():
    return read_epw(SAMPLE)


def test_reads_cleanly(sample):
    df, meta = sample
    assert len(df) == 8760
    assert meta["missing_counts"] == {} and meta["issues"] == []
    assert (meta["latitude"], meta["longitude"], meta["elevation"]) == (41.98, -87.92, 201.0)
    assert meta["tz_offset_hours"] == -6.0 and meta["tz"] == "America/Chicago"
    assert meta["year"] == 2023 and meta["source_years"] == [2023]
    assert df.index[0] == pd.Timestamp("2023-01-01 07:00", tz="UTC")


def test_january_is_cold(sample):
    jan = _monthly(sample[0]).get_group(1)["weaTDryBul"] - 273.15
    assert -6.5 < jan.mean() < -3.5  # O'Hare 1991-2020 normal about -4 to -5 degC
    assert -25 < jan.min() < -18  # a cold snap, as most Chicago Januaries have


def test_monthly_climate_close_to_the_real_tmy(sample, chicago_epw):
    """Independent reference: the measured TMY3 year for the same station.

    Monthly mean dry bulb within 2.5 K (TMY months are single years, themselves a couple of
    kelvin off the normals); annual global radiation within 10 %; monthly relative humidity
    within 0.12; annual mean wind speed within 1 m/s.
    """
    synth, real = sample[0], read_epw(chicago_epw)[0]
    t_s = _monthly(synth)["weaTDryBul"].mean()
    t_r = _monthly(real)["weaTDryBul"].mean()
    assert (t_s - t_r).abs().max() < 2.5
    assert synth["weaHGloHor"].sum() == pytest.approx(real["weaHGloHor"].sum(), rel=0.10)
    rh_s, rh_r = _monthly(synth)["weaRelHum"].mean(), _monthly(real)["weaRelHum"].mean()
    assert (rh_s - rh_r).abs().max() < 0.12
    assert synth["weaWinSpe"].mean() == pytest.approx(real["weaWinSpe"].mean(), abs=1.0)
    assert synth["weaPAtm"].mean() == pytest.approx(real["weaPAtm"].mean(), rel=0.01)


def test_physical_consistency(sample):
    df = read_epw(SAMPLE, shift_radiation=False)[0]
    assert (df["weaTDewPoi"] <= df["weaTDryBul"] + 1e-9).all()
    assert df["weaRelHum"].between(0.2, 1.0).all()
    assert (df["weaHDifHor"] <= df["weaHGloHor"] + 1).all()
    assert (df["weaHDirNor"] <= df["weaHExtNor"] + 1).all()
    assert (df["weaNOpa"] <= df["weaNTot"]).all()
    # closure GHI = DNI cos(z) + DHI with z at mid-hour (the radiation is an hourly mean);
    # Erbs splits GHI exactly, so only the rounding to 1 Wh/m2 remains (tolerance 3 W/m2).
    pos = solar_position(df.index - pd.Timedelta(minutes=30), 41.98, -87.92, 201.0)
    cosz = np.cos(pos["weaSolZen"].to_numpy())
    day = cosz > np.cos(np.radians(80))
    closure = df["weaHDirNor"].to_numpy() * cosz + df["weaHDifHor"].to_numpy()
    assert np.abs(closure - df["weaHGloHor"].to_numpy())[day].max() < 3.0
    # no light at night
    night = cosz < np.cos(np.radians(100))
    assert (df["weaHGloHor"].to_numpy()[night] == 0).all()
    # horizontal IR was made with the Clark-Allen emissivity: the two sky temperatures agree
    # to the rounding of IR to 1 W/m2 (< 0.3 K)
    t_ir = black_sky_temperature(df)
    t_formula = black_sky_temperature(df.drop(columns="weaHHorIR"))
    assert (t_ir - t_formula).abs().max() < 0.3


def test_radiation_centroid_at_solar_noon(sample):
    """The generator's hour-ending convention survives the reader's half-hour shift."""
    df = sample[0]
    local = df.index.tz_convert(LST)
    ghi = df["weaHGloHor"].to_numpy()
    frame = pd.DataFrame({"w": ghi * local.hour, "g": ghi, "d": local.normalize()})
    daily = frame.groupby("d").sum()
    daily = daily[daily["g"] > 0]
    assert (daily["w"] / daily["g"]).mean() == pytest.approx(12 - 2.08 / 15, abs=5 / 60)


def test_script_regenerates_the_checked_in_file():
    spec = importlib.util.spec_from_file_location("make_sample_weather", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    text = module.epw_text(module.synthesise())
    # same seed, same file (a pvlib or numpy upgrade may move a last digit: compare values)
    fresh = read_epw(text.encode())[0]
    stored = read_epw(SAMPLE)[0]
    pd.testing.assert_frame_equal(fresh, stored, atol=1.01, rtol=0)
    assert (fresh - stored).abs().to_numpy().mean() < 0.05
