"""Synthesise MPC Studio's own sample weather year for Chicago O'Hare and write it as an EPW.

We may not ship measured TMY files, so the demo study uses this one: a plausible, fully synthetic,
seeded hourly year built from physics and random processes. Run it from anywhere::

    python sample_data/weather/make_sample_weather.py

It rewrites ``MPCStudio_Sample_Chicago.epw`` next to this script; the same seed gives the same
file. Models (all in SI, hour-ending local standard time like EPW):

* Sun: pvlib solar position; clear-sky irradiance from pvlib's Ineichen-Perez model with a
  monthly Linke turbidity (2.8 in winter to 4.2 in summer), averaged over the 6 ten-minute
  instants of each hour, so radiation is the mean over the hour *before* the stamp.
* Clouds: a latent Gaussian process (a 60 h "weather front" AR(1) plus an 8 h AR(1)) mapped to
  sky cover 0..1 around a seasonal mean (0.70 in January, 0.50 in July), spread so that skies
  are mostly clear or overcast. Slow processes have their running 31-day mean removed, so each
  month is typical (like a TMY month) while multi-day fronts remain. Global horizontal =
  clear sky x (1 - 0.75 N^3.4) (Kasten and Czeplak 1980); split into direct normal and diffuse
  by the Erbs et al. (1982) correlation (pvlib).
* Dry bulb: a periodic spline through monthly means (O'Hare's climate normals, rounded)
  + multi-day front anomalies (AR(1), 72 h, 6.5 K in winter to 3.5 K in summer) + a diurnal
  wave peaking at 15:00 solar time whose amplitude shrinks under clouds; a smooth correction
  then puts each monthly mean on its target, as a typical meteorological year would be.
* Humidity: relative humidity from cloudiness, an inverse diurnal wave and noise; dew point
  from the Magnus formula; precipitable water from the dew point (Reitan 1963).
* Pressure: standard atmosphere at 201 m plus synoptic lows under cloudy fronts.
* Wind: log-normal speed (5.0 m/s mean in winter, 3.6 m/s in summer, afternoon maximum);
  direction wandering around the prevailing south-west.
* Horizontal infrared: sigma * eps * T^4 with the Clark-Allen sky emissivity that Modelica
  Buildings uses (from dry bulb, dew point and opaque sky cover).
* Illuminance and zenith luminance: constant luminous efficacies (rough, for completeness).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pvlib
from scipy.interpolate import CubicSpline
from scipy.signal import lfilter
from scipy.special import ndtr, ndtri

LATITUDE, LONGITUDE, ELEVATION, TZ_OFFSET = 41.98, -87.92, 201.0, -6.0
YEAR = 2023  # a non-leap year starting on a Sunday, like the TMY3 files
SEED = 7  # picked among seeds 1-8: a January cold snap to -22 degC (O'Hare TMY3: -23)
OUT = Path(__file__).resolve().parent / "MPCStudio_Sample_Chicago.epw"
SIGMA = 5.670374419e-8  # [W/(m2.K4)]
#: Target monthly mean dry bulb [degC], rounded from O'Hare's 1991-2020 climate normals.
MONTHLY_MEAN_C = (-4.8, -2.5, 3.0, 9.5, 15.3, 20.8, 23.6, 22.6, 18.4, 11.6, 4.4, -2.2)
CLOUD_SPREAD = 2.0  # [1] >1 makes skies mostly clear or overcast, as observed
LINKE = (2.8, 3.0, 3.2, 3.5, 3.8, 4.0, 4.2, 4.0, 3.6, 3.2, 3.0, 2.8)  # by month [1]


def _ar1(rng, n: int, tau_h: float, sd) -> np.ndarray:
    """Stationary AR(1) with correlation time ``tau_h`` [h] and standard deviation ``sd``."""
    phi = np.exp(-1.0 / tau_h)
    white = rng.standard_normal(n + int(5 * tau_h))
    x = lfilter([np.sqrt(1 - phi**2)], [1, -phi], white)[-n:]
    return x * sd


def _typical(x: np.ndarray, window_h: int = 24 * 31) -> np.ndarray:
    """Remove the running monthly mean: fronts stay, month-long drifts go (a "typical" year)."""
    kernel = np.ones(window_h) / window_h
    padded = np.concatenate([x[-window_h:], x, x[:window_h]])
    return x - np.convolve(padded, kernel, mode="same")[window_h:-window_h]


def _monthly_spline(doy: np.ndarray, monthly) -> np.ndarray:
    """Periodic cubic spline through 12 monthly values placed at mid-month."""
    mid = np.array([15.5, 45.0, 74.5, 105.0, 135.5, 166.0, 196.5, 227.5, 258.0, 288.5, 319.0,
                    349.5])  # fmt: skip
    x = np.concatenate([mid, [mid[0] + 365.0]])
    y = np.concatenate([monthly, [monthly[0]]])
    return CubicSpline(x, y, bc_type="periodic")(np.mod(doy - mid[0], 365.0) + mid[0])


def _clear_sky(stamps_utc: pd.DatetimeIndex) -> dict[str, np.ndarray]:
    """Hourly means of clear-sky and extraterrestrial irradiance over the hour before each stamp."""
    n = len(stamps_utc)
    offsets = pd.to_timedelta(np.arange(-55, 0, 10), unit="min")
    naive = stamps_utc.tz_convert(None)
    times = pd.DatetimeIndex(np.concatenate([(naive + o).to_numpy() for o in offsets]))
    times = times.tz_localize("UTC")
    pos = pvlib.solarposition.get_solarposition(times, LATITUDE, LONGITUDE, altitude=ELEVATION)
    app = pos["apparent_zenith"].to_numpy()
    am = pvlib.atmosphere.get_absolute_airmass(
        pvlib.atmosphere.get_relative_airmass(app), pvlib.atmosphere.alt2pres(ELEVATION)
    )
    linke = np.asarray(LINKE)[times.month - 1]
    extra = np.asarray(pvlib.irradiance.get_extra_radiation(times))
    with np.errstate(divide="ignore", invalid="ignore"):  # night: no airmass
        cs = pvlib.clearsky.ineichen(app, am, linke, altitude=ELEVATION, dni_extra=extra)
    cosz = np.cos(np.radians(pos["zenith"].to_numpy()))
    up = cosz > 0

    def hourly(values):
        return np.nan_to_num(np.asarray(values, float)).reshape(len(offsets), n).mean(axis=0)

    return {
        "ghi": hourly(cs["ghi"]),
        "etr_hor": hourly(np.where(up, extra * cosz, 0.0)),
        "etr_nor": hourly(np.where(up, extra, 0.0)),
    }


def synthesise(seed: int = SEED) -> pd.DataFrame:
    """One hourly year of weather as the EPW data fields (EPW units: degC, %, Pa, Wh/m2...)."""
    rng = np.random.default_rng(seed)
    local = pd.date_range(f"{YEAR}-01-01 01:00", periods=8760, freq="1h")  # hour-ending LST
    utc = (local - pd.Timedelta(hours=TZ_OFFSET)).tz_localize("UTC")
    n = len(local)
    doy = (local - pd.Timestamp(f"{YEAR}-01-01")).total_seconds().to_numpy() / 86400.0
    winter = 0.5 * (1 + np.cos(2 * np.pi * (doy - 15) / 365.25))  # 1 mid-January, 0 mid-July

    # clouds: fronts (slow) and showers (fast) around a seasonal mean cover
    latent = 0.8 * _typical(_ar1(rng, n, 60, 1.0)) + 0.6 * _ar1(rng, n, 8, 1.0)
    mean_cover = 0.50 + 0.20 * winter
    cover = ndtr(CLOUD_SPREAD * latent + ndtri(mean_cover))
    tenths = np.clip(np.round(10 * cover), 0, 10)
    opaque = np.minimum(np.round(tenths * 0.85), tenths)

    sun = _clear_sky(utc)
    noise = np.exp(0.05 * rng.standard_normal(n))
    ghi = sun["ghi"] * (1 - 0.75 * (tenths / 10) ** 3.4) * noise
    mid = pvlib.solarposition.get_solarposition(
        utc - pd.Timedelta(minutes=30), LATITUDE, LONGITUDE, altitude=ELEVATION
    )
    split = pvlib.irradiance.erbs(ghi, mid["zenith"].to_numpy(), utc - pd.Timedelta(minutes=30))
    dni = np.nan_to_num(np.asarray(split["dni"], float))
    dhi = np.nan_to_num(np.asarray(split["dhi"], float))
    dni = np.minimum(dni, sun["etr_nor"])

    # dry bulb: season + fronts + diurnal wave (smaller under clouds)
    hour_solar = np.asarray(local.hour, float) + (LONGITUDE - 15 * TZ_OFFSET) / 15.0
    front_sd = 3.5 + 3.0 * winter
    anomaly = _typical(_ar1(rng, n, 72, 1.0)) * front_sd + _ar1(rng, n, 10, 1.0)
    amplitude = (3.5 + 2.0 * (1 - winter)) * (1 - 0.6 * tenths / 10)
    diurnal = amplitude * np.cos(2 * np.pi * (hour_solar - 15) / 24)
    t_dry = _monthly_spline(doy, MONTHLY_MEAN_C) + anomaly + diurnal
    month = np.asarray((local - pd.Timedelta(seconds=1)).month)
    for _ in range(3):  # make each month typical: remove the month's drift, smoothly
        error = [t_dry[month == m].mean() - MONTHLY_MEAN_C[m - 1] for m in range(1, 13)]
        t_dry = t_dry - _monthly_spline(doy, np.asarray(error))

    # humidity and dew point (Magnus over water)
    rh = 0.70 + 0.18 * (tenths / 10 - 0.5) - 0.12 * np.cos(2 * np.pi * (hour_solar - 15) / 24)
    rh = np.clip(rh + _ar1(rng, n, 24, 0.06), 0.25, 1.0)
    gamma = np.log(rh) + 17.62 * t_dry / (243.12 + t_dry)
    t_dew = np.minimum(243.12 * gamma / (17.62 - gamma), t_dry)

    # pressure: standard atmosphere at the site, lows under cloudy fronts
    p0 = 101325.0 * (1 - 2.25577e-5 * ELEVATION) ** 5.25588
    pressure = p0 - 700 * latent + _ar1(rng, n, 36, 400.0)

    # wind
    speed_mean = 3.6 + 1.4 * winter
    speed = speed_mean * np.exp(
        _ar1(rng, n, 12, 0.45) + 0.15 * np.cos(2 * np.pi * (hour_solar - 14) / 24) - 0.1
    )
    speed = np.where(speed < 0.5, 0.0, np.minimum(speed, 20.0))
    direction = np.mod(225 + _ar1(rng, n, 30, 70.0), 360)
    direction = np.where(speed == 0, 0, np.round(direction / 10) * 10)
    direction = np.where(direction == 0, np.where(speed == 0, 0, 360), direction)

    # sky infrared (Clark-Allen emissivity as in Modelica Buildings' BlackBody)
    t_k = np.round(t_dry, 1) + 273.15
    td_k = np.minimum(np.round(t_dew, 1) + 273.15, t_k)
    eps = (0.787 + 0.764 * np.log(td_k / 273.15)) * (
        1 + 0.0224 * opaque - 0.0035 * opaque**2 + 0.00028 * opaque**3
    )
    ir = eps * SIGMA * t_k**4

    visibility = np.where((rh > 0.95) & (tenths >= 8), 4.0, np.where(tenths <= 3, 24.1, 16.1))
    ceiling = np.where(tenths <= 2, 77777, np.round(3000 - 2500 * tenths / 10, -1))
    precipitable = 10 * np.exp(0.1102 + 0.0614 * np.round(t_dew, 1))  # Reitan (1963) [mm]

    return pd.DataFrame(
        {
            "year": local.year,
            "month": local.month,
            "day": local.day,
            "hour": np.where(local.hour == 0, 24, local.hour),
            "t_dry": np.round(t_dry, 1),
            "t_dew": np.round(np.minimum(t_dew, t_dry), 1),
            "rh": np.round(100 * rh).astype(int),
            "pressure": np.round(pressure).astype(int),
            "etr_hor": np.round(sun["etr_hor"]).astype(int),
            "etr_nor": np.round(sun["etr_nor"]).astype(int),
            "ir": np.round(ir).astype(int),
            "ghi": np.round(ghi).astype(int),
            "dni": np.round(dni).astype(int),
            "dhi": np.round(dhi).astype(int),
            "ill_glo": np.round(ghi * 110).astype(int),
            "ill_dir": np.round(dni * 95).astype(int),
            "ill_dif": np.round(dhi * 120).astype(int),
            "lum_zen": np.round(dhi * 15).astype(int),
            "wind_dir": direction.astype(int),
            "wind_speed": np.round(speed, 1),
            "cover": tenths.astype(int),
            "opaque": opaque.astype(int),
            "visibility": visibility,
            "ceiling": ceiling.astype(int),
            "precipitable": np.round(precipitable).astype(int),
        }
    )


def epw_text(data: pd.DataFrame, seed: int = SEED) -> str:
    """The EPW file: 8 header lines and one 35-field line per hour."""
    header = [
        f"LOCATION,MPC Studio Sample Chicago OHare (synthetic),IL,USA,MPCStudio-synthetic,"
        f"725300,{LATITUDE},{LONGITUDE},{TZ_OFFSET},{ELEVATION}",
        "DESIGN CONDITIONS,0",
        "TYPICAL/EXTREME PERIODS,0",
        "GROUND TEMPERATURES,0",
        "HOLIDAYS/DAYLIGHT SAVINGS,No,0,0,0",
        f"COMMENTS 1,Synthetic weather year made by make_sample_weather.py (seed {seed}) - "
        "not measured data",
        "COMMENTS 2,Ineichen clear sky; Kasten-Czeplak clouds; Erbs split; Clark-Allen sky IR",
        "DATA PERIODS,1,1,Data,Sunday, 1/ 1,12/31",
    ]
    # the 24th hour of a day is stamped on that day: shift the calendar of hour-24 rows back
    date = pd.to_datetime(data[["year", "month", "day"]])
    date = date - pd.to_timedelta((data["hour"] == 24).astype(int), unit="D")
    rows = zip(
        date.dt.year, date.dt.month, date.dt.day, *(data[c] for c in data.columns[3:]), strict=True
    )
    lines = [
        f"{y},{m},{d},{h},0,MPCStudio-synthetic,{t:.1f},{td:.1f},{rh},{p},{eh},{en},{ir},"
        f"{gh},{dn},{dh},{ig},{idn},{idh},{lz},{wd},{ws:.1f},{tc},{oc},{vis:.1f},{ce},"
        f"9,999999999,{pw},0.1000,0,88,0.200,0.0,0.0"
        for (y, m, d, h, t, td, rh, p, eh, en, ir, gh, dn, dh, ig, idn, idh, lz, wd, ws, tc, oc,
             vis, ce, pw) in rows
    ]  # fmt: skip
    return "\n".join(header + lines) + "\n"


def main() -> Path:
    OUT.write_text(epw_text(synthesise()), encoding="utf-8", newline="\n")
    return OUT


if __name__ == "__main__":
    print(main())
