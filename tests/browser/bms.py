"""BMS exports of made-up buildings for the browser tests: a small RC building simulated on the
real Chicago TMY3 weather under a thermostat, written the way building-automation exports are.

The building is not the sample's: its own zones, names, capacities and periods. Each zone is
one air-and-mass node (capacity ``C`` [J/K]) with a conductance ``UA`` [W/K] to outdoors, a
solar aperture ``A`` [m2] on the global horizontal irradiance, office gains on weekdays and a
heater of ``Q`` [W] under a proportional thermostat; neighbouring zones exchange through ``K``
[W/K]. Explicit Euler at 60 s, sampled at the export's interval.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from core.exodata import read_epw


@dataclass(frozen=True)
class Zone:
    label: str
    """How the BMS names the zone (``North Office``)."""
    C: float
    UA: float
    A: float
    Q: float
    gains: float
    """[W] internal gains on weekday office hours."""


def simulate(zones: list[Zone], epw: Path, start: str, days: int, step_min: int, tz: str,
             coupling: float = 60.0, seed: int = 7) -> tuple[pd.DataFrame, pd.DataFrame]:  # fmt: skip
    """Zone temperatures [degC] and heater powers [W] at ``step_min``, local naive index."""
    weather, _ = read_epw(epw, year=pd.Timestamp(start).year)
    t0 = pd.Timestamp(start).tz_localize(tz).tz_convert("UTC")
    fine = pd.date_range(t0, t0 + pd.Timedelta(days=days), freq="60s", inclusive="left")
    secs = (weather.index - weather.index[0]).total_seconds()
    at = (fine - weather.index[0]).total_seconds()
    t_out = np.interp(at, secs, weather["weaTDryBul"].to_numpy() - 273.15)
    ghi = np.interp(at, secs, weather["weaHGloHor"].to_numpy())
    local = fine.tz_convert(tz)
    office = (local.day_of_week < 5) & (local.hour >= 7) & (local.hour < 18)
    setpoint = np.where(office, 21.0, 16.0)
    rng = np.random.default_rng(seed)
    n = len(zones)
    temp = np.full(n, 19.0)
    temps = np.empty((len(fine), n))
    power = np.empty((len(fine), n))
    for i in range(len(fine)):
        heat = np.clip((setpoint[i] + 0.5 - temp) * 2.0, 0.0, 1.0) * np.array([z.Q for z in zones])
        flux = np.array(
            [z.UA * (t_out[i] - temp[k]) + z.A * ghi[i] + z.gains * office[i]
             for k, z in enumerate(zones)]
        )  # fmt: skip
        if n > 1:
            flux[0] += coupling * (temp[1] - temp[0])
            flux[1] += coupling * (temp[0] - temp[1])
        temps[i], power[i] = temp, heat
        temp = temp + 60.0 * (flux + heat) / np.array([z.C for z in zones])
    frame_t = pd.DataFrame(temps, index=local.tz_localize(None), columns=[z.label for z in zones])
    frame_p = pd.DataFrame(power, index=frame_t.index, columns=frame_t.columns)
    rule = f"{step_min}min"
    out_t = frame_t.resample(rule).first()
    out_p = frame_p.resample(rule).mean()
    out_t = out_t + rng.normal(0.0, 0.05, out_t.shape)  # a sensor's noise [K]
    keep = out_t.index.isin(frame_t.index)  # the hour the clocks skip in spring has no rows
    return out_t[keep], out_p[keep]


def two_zone_export(path: Path, epw: Path) -> Path:
    """Semicolons, decimal comma, 12-hour clock across the March DST change, degF and kW,
    30 min; the BMS's own point names (a status column the mapping must leave out)."""
    zones = [
        Zone("North Office", C=6e6, UA=140.0, A=1.5, Q=5000.0, gains=600.0),
        Zone("South Lab", C=4.5e6, UA=110.0, A=3.0, Q=3500.0, gains=900.0),
    ]
    temps, power = simulate(zones, epw, "2023-03-08 00:00", 7, 30, "America/Chicago")
    table = pd.DataFrame(index=temps.index)
    table["Timestamp"] = temps.index.strftime("%m/%d/%Y %I:%M %p")
    for z in zones:
        table[f"{z.label} Space Temp (°F)"] = (temps[z.label] * 9 / 5 + 32).round(2)
        table[f"{z.label} Htg kW"] = (power[z.label] / 1000.0).round(3)
    table["AHU-1 Fan Status"] = np.where(temps.index.hour.isin(range(6, 20)), "ON", "OFF")
    text = table.to_csv(sep=";", index=False, decimal=",")
    path.write_text(text, encoding="utf-8")
    return path


def one_zone_export(path: Path, epw: Path) -> Path:
    """Commas, ISO stamps, hourly, degC and W: a one-zone building."""
    zones = [Zone("Workshop", C=8e6, UA=180.0, A=2.0, Q=6000.0, gains=700.0)]
    temps, power = simulate(zones, epw, "2023-01-16 00:00", 8, 60, "America/Chicago")
    table = pd.DataFrame(index=temps.index)
    table["Date/Time"] = temps.index.strftime("%Y-%m-%d %H:%M")
    table["Space Temp (degC)"] = temps["Workshop"].round(2)
    table["Heating Power (W)"] = power["Workshop"].round(0)
    path.write_text(table.to_csv(index=False), encoding="utf-8")
    return path
