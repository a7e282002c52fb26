"""Derived weather: solar position, irradiance on tilted surfaces, black-sky temperature.

Solar position and transposition come from pvlib (``solarposition.get_solarposition`` and
``irradiance.get_total_irradiance``), evaluated at the instants of the UTC index; with
:func:`core.exodata.read_epw` the radiation there is already the Modelica Buildings
half-hour-shifted value, so position and radiation refer to the same instant.

Angle conventions (pvlib's): solar azimuth and surface azimuth from north, clockwise (east
``pi/2`` [rad], south ``pi`` [rad]; 180 [deg] for a south facade); tilt 0 is horizontal, 90 [deg]
a vertical wall.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pvlib

from core.errors import DataError

SIGMA = 5.670374419e-8  # Stefan-Boltzmann constant [W/(m2.K4)]
T_ZERO = 273.15  # [K]

#: glossary facade column -> surface azimuth [deg] of a vertical wall facing that way.
FACADES = {"weaHGloNor": 0.0, "weaHGloEas": 90.0, "weaHGloSou": 180.0, "weaHGloWes": 270.0}


def sky_emissivity(T_dry_bulb, T_dew_point, opaque_sky_cover):
    """Clear/cloudy sky emissivity of Modelica Buildings' ``SkyTemperature.BlackBody``.

    ``eps = (0.787 + 0.764 ln(min(TDryBul, TDewPoi) / 273.15))
    * (1 + 0.0224 n - 0.0035 n^2 + 0.00028 n^3)`` with ``n`` the opaque sky cover in tenths.

    Parameters
    ----------
    T_dry_bulb, T_dew_point : array-like
        [K]
    opaque_sky_cover : array-like
        [1] fraction 0..1.
    """
    tdp = np.minimum(np.asarray(T_dry_bulb, float), np.asarray(T_dew_point, float))
    n10 = 10.0 * np.asarray(opaque_sky_cover, float)
    return (0.787 + 0.764 * np.log(tdp / T_ZERO)) * (
        1.0 + 0.0224 * n10 - 0.0035 * n10**2 + 0.00028 * n10**3
    )


def black_sky_temperature(df: pd.DataFrame) -> pd.Series:
    """Black-body sky temperature [K] as Modelica Buildings computes it.

    From horizontal infrared radiation, ``(HHorIR / sigma)^(1/4)``, where ``weaHHorIR`` is known;
    elsewhere from dry bulb, dew point and opaque sky cover, ``TDryBul * eps^(1/4)``
    (:func:`sky_emissivity`).
    """
    out = pd.Series(np.nan, index=df.index, name="weaTBlaSky")
    if "weaHHorIR" in df:
        ir = df["weaHHorIR"].to_numpy(float)
        out[:] = np.where(ir >= 0, (np.clip(ir, 0, None) / SIGMA) ** 0.25, np.nan)
    need = out.isna().to_numpy()
    if need.any() and {"weaTDryBul", "weaTDewPoi", "weaNOpa"} <= set(df.columns):
        eps = sky_emissivity(df["weaTDryBul"], df["weaTDewPoi"], df["weaNOpa"])
        alt = df["weaTDryBul"].to_numpy(float) * np.clip(eps, 0, None) ** 0.25
        out[need] = alt[need]
    return out


def solar_position(
    index: pd.DatetimeIndex, latitude: float, longitude: float, elevation: float = 0.0
) -> pd.DataFrame:
    """Solar zenith, altitude and azimuth [rad] at each instant (pvlib, NREL SPA numpy).

    Parameters
    ----------
    index : DatetimeIndex
        tz-aware instants.
    latitude, longitude : float
        [deg] north and east positive.
    elevation : float
        [m] above sea level.
    """
    _check_index(index)
    pos = pvlib.solarposition.get_solarposition(index, latitude, longitude, altitude=elevation)
    zen = np.radians(pos["zenith"].to_numpy())
    return pd.DataFrame(
        {
            "weaSolZen": zen,
            "weaSolAlt": np.pi / 2 - zen,
            "weaSolAzi": np.radians(pos["azimuth"].to_numpy()),
            "_appZenDeg": pos["apparent_zenith"].to_numpy(),
        },
        index=index,
    )


def _check_index(index) -> None:
    if not isinstance(index, pd.DatetimeIndex) or index.tz is None:
        raise DataError(
            "weather data needs a time index with a time zone",
            expected="a tz-aware (UTC) DatetimeIndex",
            found=type(index).__name__ if not isinstance(index, pd.DatetimeIndex) else "naive",
        )


def _require(df: pd.DataFrame, columns) -> None:
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise DataError(
            "weather data lacks columns needed for irradiance on a surface",
            column=missing[0],
            expected=", ".join(columns),
            found=", ".join(map(str, df.columns)) or "no columns",
        )


def _transpose(
    df: pd.DataFrame,
    pos: pd.DataFrame,
    tilt_deg: float,
    azimuth_deg: float,
    albedo: float,
    model: str,
    dni_extra: np.ndarray,
    airmass: np.ndarray,
) -> np.ndarray:
    zen_deg = np.degrees(pos["weaSolZen"].to_numpy())
    azi_deg = np.degrees(pos["weaSolAzi"].to_numpy())
    ghi = df["weaHGloHor"].to_numpy(float)
    dhi = df["weaHDifHor"].to_numpy(float)
    dni = np.where(zen_deg < 90.0, df["weaHDirNor"].to_numpy(float), 0.0)
    kwargs = dict(
        surface_tilt=tilt_deg,
        surface_azimuth=azimuth_deg,
        solar_zenith=zen_deg,
        solar_azimuth=azi_deg,
        dni=dni,
        ghi=ghi,
        dhi=dhi,
        dni_extra=dni_extra,
        airmass=airmass,
        albedo=albedo,
    )
    iso = np.asarray(
        pvlib.irradiance.get_total_irradiance(**kwargs, model="isotropic")["poa_global"]
    )
    if model == "isotropic":
        return iso
    total = np.asarray(pvlib.irradiance.get_total_irradiance(**kwargs, model=model)["poa_global"])
    # Perez is undefined with the sun below the horizon (no airmass); fall back to isotropic.
    return np.where(np.isnan(total) & ~np.isnan(iso), iso, total)


def _solar_inputs(index, pos):
    dni_extra = np.asarray(pvlib.irradiance.get_extra_radiation(index), float)
    app = pos["_appZenDeg"].to_numpy()
    airmass = np.asarray(pvlib.atmosphere.get_relative_airmass(app), float)
    return dni_extra, airmass


def irradiance_on_surface(
    df: pd.DataFrame,
    latitude: float,
    longitude: float,
    tilt_deg: float,
    azimuth_deg: float,
    albedo: float = 0.2,
    model: str = "perez",
    elevation: float = 0.0,
) -> pd.Series:
    """Total (beam + sky diffuse + ground-reflected) irradiance on a surface [W/m2].

    Parameters
    ----------
    df : DataFrame
        Weather with ``weaHGloHor``, ``weaHDirNor``, ``weaHDifHor`` [W/m2] on a UTC index.
    latitude, longitude : float
        [deg]
    tilt_deg : float
        [deg] 0 horizontal, 90 vertical.
    azimuth_deg : float
        [deg] direction the surface faces, from north clockwise (180 south).
    albedo : float
        [1] ground reflectance.
    model : str
        Sky diffuse model of pvlib: ``"perez"`` (default) or ``"isotropic"``, ``"haydavies"``...
    elevation : float
        [m] site elevation for the solar position.
    """
    _require(df, ("weaHGloHor", "weaHDirNor", "weaHDifHor"))
    pos = solar_position(df.index, latitude, longitude, elevation)
    dni_extra, airmass = _solar_inputs(df.index, pos)
    values = _transpose(df, pos, tilt_deg, azimuth_deg, albedo, model, dni_extra, airmass)
    return pd.Series(values, index=df.index, name="irradiance")


def derive_weather(
    df: pd.DataFrame,
    latitude: float,
    longitude: float,
    elevation: float = 0.0,
    albedo: float = 0.2,
    model: str = "perez",
) -> pd.DataFrame:
    """Add solar position, black-sky temperature and facade irradiance to weather data.

    Adds ``weaSolZen weaSolAlt weaSolAzi`` [rad], ``weaTBlaSky`` [K] when absent
    (:func:`black_sky_temperature`) and ``weaHGloNor weaHGloEas weaHGloSou weaHGloWes`` [W/m2]
    (vertical facades, :func:`irradiance_on_surface`) when the three radiation components are
    present. Returns a new DataFrame; the input is not modified.

    Parameters
    ----------
    df : DataFrame
        Weather on a UTC index in base units.
    latitude, longitude : float
        [deg]
    elevation : float
        [m]
    albedo : float
        [1] ground reflectance for the facades.
    model : str
        Sky diffuse model (see :func:`irradiance_on_surface`).
    """
    out = df.copy()
    pos = solar_position(df.index, latitude, longitude, elevation)
    for col in ("weaSolZen", "weaSolAlt", "weaSolAzi"):
        out[col] = pos[col]
    if "weaTBlaSky" not in out or out["weaTBlaSky"].isna().all():
        out["weaTBlaSky"] = black_sky_temperature(df)
    if {"weaHGloHor", "weaHDirNor", "weaHDifHor"} <= set(df.columns):
        dni_extra, airmass = _solar_inputs(df.index, pos)
        for col, azimuth in FACADES.items():
            out[col] = _transpose(df, pos, 90.0, azimuth, albedo, model, dni_extra, airmass)
    return out
