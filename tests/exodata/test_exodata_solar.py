"""Solar position, surface irradiance and sky temperature against independent answers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import (
    black_sky_temperature,
    derive_weather,
    irradiance_on_surface,
    read_epw,
    sky_emissivity,
    solar_position,
)
from core.exodata.solar import SIGMA

LAT, LON, ELEV = 41.98, -87.92, 201.0


@pytest.fixture(scope="module")
def weather(chicago_epw):
    df, _ = read_epw(chicago_epw)
    return df


def test_solstice_noon_altitude_and_time():
    """Textbook: noon altitude at the June solstice is 90 - lat + 23.44 deg.

    Declination on 21 June 2023 is 23.44 deg within 0.01 deg; refraction is excluded (true
    zenith). Tolerance 0.05 deg. Solar noon in UTC is 12:00 + 87.92 deg * 4 min/deg minus the
    equation of time (-1.8 min on 21 June): 17:53.5 UTC; tolerance 1.5 min (the minute grid).
    """
    idx = pd.date_range("2023-06-21 16:00", "2023-06-21 20:00", freq="1min", tz="UTC")
    pos = solar_position(idx, LAT, LON, ELEV)
    alt = np.degrees(pos["weaSolAlt"])
    assert alt.max() == pytest.approx(90 - LAT + 23.44, abs=0.05)
    noon = alt.idxmax()
    expected = pd.Timestamp("2023-06-21 17:53:30", tz="UTC")
    assert abs((noon - expected).total_seconds()) <= 90
    # at solar noon the sun is due south: azimuth pi
    assert pos.at[noon, "weaSolAzi"] == pytest.approx(np.pi, abs=np.radians(0.5))
    assert np.allclose(pos["weaSolZen"] + pos["weaSolAlt"], np.pi / 2)


def test_horizontal_surface_is_beam_plus_diffuse(weather):
    """On a horizontal plane every sky model reduces to DNI cos(z) + DHI (no ground view)."""
    pos = solar_position(weather.index, LAT, LON, ELEV)
    cosz = np.cos(pos["weaSolZen"].to_numpy())
    dni = np.where(cosz > 0, weather["weaHDirNor"], 0)
    expected = dni * np.clip(cosz, 0, None) + weather["weaHDifHor"].to_numpy()
    for model in ("isotropic", "perez"):
        got = irradiance_on_surface(weather, LAT, LON, 0, 180, model=model, elevation=ELEV)
        day = cosz > np.cos(np.radians(85))  # Perez's horizon band is handled separately
        np.testing.assert_allclose(got.to_numpy()[day], expected[day], rtol=1e-6, atol=1e-6)


def test_vertical_south_isotropic_by_hand(weather):
    """Our own isotropic-sky formula (Liu-Jordan) with our own angle of incidence."""
    pos = solar_position(weather.index, LAT, LON, ELEV)
    z = pos["weaSolZen"].to_numpy()
    a = pos["weaSolAzi"].to_numpy()
    tilt, azi = np.radians(90), np.radians(180)
    cos_aoi = np.cos(z) * np.cos(tilt) + np.sin(z) * np.sin(tilt) * np.cos(a - azi)
    dni = np.where(z < np.pi / 2, weather["weaHDirNor"], 0)
    beam = dni * np.clip(cos_aoi, 0, None)
    sky = weather["weaHDifHor"].to_numpy() * (1 + np.cos(tilt)) / 2
    ground = weather["weaHGloHor"].to_numpy() * 0.2 * (1 - np.cos(tilt)) / 2
    got = irradiance_on_surface(weather, LAT, LON, 90, 180, model="isotropic", elevation=ELEV)
    np.testing.assert_allclose(got.to_numpy(), beam + sky + ground, rtol=1e-9, atol=1e-6)


def test_derive_weather_facades(weather):
    out = derive_weather(weather, LAT, LON, ELEV)
    assert set(weather.columns) < set(out.columns)
    assert "weaHGloSou" not in weather  # input untouched
    annual = {c: out[c].sum() / 1000 for c in ("weaHGloSou", "weaHGloEas", "weaHGloWes")}
    annual["weaHGloNor"] = out["weaHGloNor"].sum() / 1000
    # Northern mid-latitude: south > east ~ west > north; east and west within 10 % (the
    # TMY year is not symmetric in cloud cover between mornings and afternoons).
    assert annual["weaHGloSou"] > annual["weaHGloEas"] > annual["weaHGloNor"]
    assert annual["weaHGloEas"] == pytest.approx(annual["weaHGloWes"], rel=0.10)
    # No light on the horizontal, no light on any facade.
    dark = (out["weaHGloHor"] == 0) & (out["weaHDifHor"] == 0)
    assert dark.sum() > 3000
    assert (out.loc[dark, ["weaHGloSou", "weaHGloNor"]].abs() < 1e-9).all().all()
    assert (out[["weaHGloSou", "weaHGloEas", "weaHGloWes", "weaHGloNor"]] >= 0).all().all()
    assert out["weaTBlaSky"].between(200, 320).all()


def test_black_sky_from_ir_inverts_stefan_boltzmann(weather):
    t = black_sky_temperature(weather)
    np.testing.assert_allclose(SIGMA * t**4, weather["weaHHorIR"], rtol=1e-12)


def test_sky_cover_formula_agrees_with_file_ir(weather):
    """Second method: Modelica's emissivity formula from TDryBul, TDewPoi and sky cover.

    TMY3 horizontal IR was itself computed from the same Clark-Allen emissivity, so the two
    sky temperatures agree to the rounding of the file's IR to 1 Wh/m2 (about 0.2 K).
    """
    no_ir = weather.drop(columns="weaHHorIR")
    t_formula = black_sky_temperature(no_ir)
    t_ir = black_sky_temperature(weather)
    assert (t_formula - t_ir).abs().max() < 0.3
    eps = sky_emissivity(weather["weaTDryBul"], weather["weaTDewPoi"], weather["weaNOpa"])
    assert ((eps > 0.5) & (eps < 1.05)).all()


def test_missing_ir_falls_back_to_formula(weather):
    df = weather.iloc[:48].copy()
    df.iloc[5, df.columns.get_loc("weaHHorIR")] = np.nan
    t = black_sky_temperature(df)
    assert t.notna().all()
    # the gap takes the formula's value, every other row the IR value
    formula = black_sky_temperature(df.drop(columns="weaHHorIR"))
    assert t.iloc[5] == pytest.approx(formula.iloc[5], rel=1e-12)
    others = np.arange(48) != 5
    np.testing.assert_allclose(t[others], black_sky_temperature(weather.iloc[:48])[others])
    assert t.iloc[4] == pytest.approx((df["weaHHorIR"].iloc[4] / SIGMA) ** 0.25, rel=1e-12)


def test_errors():
    idx = pd.date_range("2023-01-01", periods=3, freq="1h")
    with pytest.raises(DataError, match="time zone"):
        solar_position(idx, LAT, LON)
    df = pd.DataFrame({"weaHGloHor": [0.0] * 3}, index=idx.tz_localize("UTC"))
    with pytest.raises(DataError) as err:
        irradiance_on_surface(df, LAT, LON, 90, 180)
    assert err.value.column == "weaHDirNor"
