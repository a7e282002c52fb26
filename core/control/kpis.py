"""Key performance indicators with BOPTEST's definitions.

BOPTEST (``kpis/kpi_calculator.py`` of ibpsa/project1-boptest) integrates the recorded signals with
the trapezoidal rule over their sample times and normalises per zone or per floor area:

- ``tdis_tot`` thermal discomfort [K.h/zone]: for each zone, the integral of the deviation below
  the lower and above the upper comfort bound, summed, divided by the number of zones;
- ``ener_tot`` total energy [kWh/m2]: integral of the electric power, per floor area;
- ``cost_tot`` operational cost [$/m2]: integral of price times power, per floor area;
- ``emis_tot`` emissions [kg/m2]: integral of emission factor times power, per floor area;
- ``pele_tot`` peak electric demand [kW/m2]: the largest 15-minute mean of the total electric
  power (bins aligned on the quarter hour), per floor area;
- ``time_rat_tot`` computation time ratio [1]: mean controller wall time per control step
  divided by the control step.

The trapezoidal rule smears a step change of a held (zero-order hold) power over one sample
interval, so record powers well below the control step (e.g. every minute for 15-min control)
for the KPIs to charge each interval at its own price.

Everything is in base units on the way in (K, W, $/J, kg/J, s); only the returned KPIs are in the
BOPTEST units above.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

from core.errors import DataError
from core.models.series import check_index, hold

KPI_UNITS: dict[str, str] = {
    "tdis_tot": "K.h/zone",
    "ener_tot": "kWh/m2",
    "cost_tot": "$/m2",
    "emis_tot": "kg/m2",
    "pele_tot": "kW/m2",
    "time_rat_tot": "1",
}
"""Unit of each KPI, as BOPTEST reports it."""

_J_PER_KWH = 3.6e6
_ZONE_TEMP = re.compile(r"^TZon_(.+)$")


def _seconds(index: pd.DatetimeIndex) -> np.ndarray:
    """Seconds since the first sample [s]."""
    return (index - index[0]).total_seconds().to_numpy(dtype=float)


def _check_frame(frame: pd.DataFrame) -> None:
    check_index(frame, "KPI input")


def _on_index(values, index: pd.DatetimeIndex, name: str) -> np.ndarray:
    """A scalar, Series or one-column DataFrame held (zero-order) onto ``index``; it must start
    at or before the first sample (nothing is back-filled)."""
    if np.isscalar(values):
        return np.full(len(index), float(values))
    if isinstance(values, pd.DataFrame):
        if name in values.columns:
            values = values[name]
        elif values.shape[1] == 1:
            values = values.iloc[:, 0]
        else:
            raise DataError(
                f"cannot tell which column holds '{name}'",
                column=name,
                expected=f"a column named '{name}'",
                found=f"columns {list(values.columns)}",
            )
    if not isinstance(values, pd.Series):
        raise DataError(
            f"'{name}' must be a number or a time series",
            column=name,
            expected="float, Series or DataFrame",
            found=type(values).__name__,
        )
    return hold(values, index, f"'{name}'")


def electric_power(frame: pd.DataFrame) -> pd.Series:
    """Total electric power [W]: ``PTot`` if recorded, else the sum of the ``PHea_<z>`` columns
    (NaN where a sample has no power)."""
    if "PTot" in frame.columns:
        return frame["PTot"].astype(float)
    cols = [c for c in frame.columns if c.startswith("PHea_")]
    if not cols:
        raise DataError(
            "no electric power in the results",
            expected="a column PTot or PHea_<zone>",
            found=f"columns {list(frame.columns)}",
        )
    return frame[cols].astype(float).sum(axis=1, min_count=len(cols))


def thermal_discomfort(
    frame: pd.DataFrame, comfort_band: pd.DataFrame, zones: list[str] | None = None
) -> dict[str, float]:
    """Thermal discomfort per zone [K.h] (trapezoidal rule, BOPTEST's ``tdis`` per zone).

    frame: ``TZon_<z>`` [K] on a UTC index; comfort_band: ``TZonMin_<z>``, ``TZonMax_<z>`` [K]
    (held onto the frame's time stamps, missing bound = no bound).
    """
    _check_frame(frame)
    if zones is None:
        zones = [m.group(1) for c in frame.columns if (m := _ZONE_TEMP.match(c))]
    out = {}
    for z in zones:
        col = f"TZon_{z}"
        if col not in frame.columns:
            raise DataError(
                f"no temperature for zone '{z}'", column=col, expected=col, found="no such column"
            )
        temp = frame[col].dropna()
        T = temp.to_numpy(dtype=float)
        dev = np.zeros_like(T)
        if f"TZonMin_{z}" in comfort_band.columns:
            lo = _on_index(comfort_band[f"TZonMin_{z}"], temp.index, f"TZonMin_{z}")
            dev += np.clip(lo - T, 0.0, None)
        if f"TZonMax_{z}" in comfort_band.columns:
            hi = _on_index(comfort_band[f"TZonMax_{z}"], temp.index, f"TZonMax_{z}")
            dev += np.clip(T - hi, 0.0, None)
        out[z] = float(np.trapezoid(dev, _seconds(temp.index)) / 3600.0)
    return out


def peak_15min(power: pd.Series) -> float:
    """Largest 15-minute mean of a power series [W] (bins on the quarter hour, like BOPTEST)."""
    return float(power.resample("15min").mean().max())


def kpis(
    frame: pd.DataFrame,
    comfort_band: pd.DataFrame | None = None,
    prices=None,
    area: float = 1.0,
    emission_factor=None,
    step: float | None = None,
    control_times=None,
) -> dict[str, float | None]:
    """BOPTEST's core KPIs of a run.

    frame: recorded results on a UTC index with ``TZon_<z>`` [K] and ``PTot`` or ``PHea_<z>``
    [W]; its column ``timCon`` [s] (controller wall time per control step), if present, feeds the
    time ratio unless ``control_times`` is given.
    comfort_band: ``TZonMin_<z>``, ``TZonMax_<z>`` [K]; prices: ``price`` [$/J] (number, Series
    or DataFrame); area: floor area [m2]; emission_factor: [kg/J] (number, Series or DataFrame
    with ``emiFac``); step: control step [s]; control_times: wall time of each control step [s].
    Returns ``tdis_tot`` [K.h/zone], ``ener_tot`` [kWh/m2], ``cost_tot`` [$/m2], ``emis_tot``
    [kg/m2], ``pele_tot`` [kW/m2], ``time_rat_tot`` [1]; a KPI without its inputs is None.
    """
    _check_frame(frame)
    if not area > 0:
        raise DataError("floor area must be positive", expected="area > 0 [m2]", found=str(area))
    out: dict[str, float | None] = dict.fromkeys(KPI_UNITS)
    zones = [m.group(1) for c in frame.columns if (m := _ZONE_TEMP.match(c))]
    if comfort_band is not None and zones:
        per_zone = thermal_discomfort(frame, comfort_band, zones)
        out["tdis_tot"] = sum(per_zone.values()) / len(zones)
    power_series = electric_power(frame).dropna()  # samples where power was recorded
    index = power_series.index
    t = _seconds(index)
    power = power_series.to_numpy(dtype=float)
    out["ener_tot"] = float(np.trapezoid(power, t) / _J_PER_KWH / area)
    if prices is not None:
        price = _on_index(prices, index, "price")
        out["cost_tot"] = float(np.trapezoid(price * power, t) / area)
    if emission_factor is not None:
        factor = _on_index(emission_factor, index, "emiFac")
        out["emis_tot"] = float(np.trapezoid(factor * power, t) / area)
    out["pele_tot"] = peak_15min(power_series) / 1000.0 / area
    if control_times is None and "timCon" in frame.columns:
        control_times = frame["timCon"].dropna().to_numpy(dtype=float)
    if control_times is not None and step:
        times = np.asarray(control_times, dtype=float)
        if times.size:
            out["time_rat_tot"] = float(np.mean(times) / step)
    return out
