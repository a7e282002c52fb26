"""Size the sample emulator's cooling heat pumps: the peak sensible cooling that holds 24 degC.

    python sample_data/emulator/size_cooling.py [--start 2023-07-09] [--days 8]

Runs the emulator (co-simulation) through the hottest spell of the sample weather's July with
the office gains of the sample study, each zone held at 24 degC around the clock by an
integral controller acting every 5 minutes on a cooler of ample capacity, and prints the peak and
mean heat removed per zone. EMULATOR.md sizes ``QCooMax_<z>`` as 1.3 times that peak (like the
heaters), rounded up to 10 W.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import pandas as pd

from core.exodata import derive_weather, office_loads, read_epw
from core.scenario import SAMPLE_DATA
from core.systems import FMUSystem, sample_fmu_path

ZONES = ("wes", "hal", "eas")
AREAS = {"wes": 25.0, "hal": 20.0, "eas": 25.0}
SETPOINT = 273.15 + 24.0  # [K]
AMPLE = 10000.0  # [W] cooler capacity during the sizing run
GAIN = 300.0  # [W/K] integral gain per 5-minute step (below the fast air-surface conductance)


def peak_cooling(start: pd.Timestamp, days: float, step: float = 300.0) -> pd.DataFrame:
    """Heat removed per zone [W] (columns ``<z>``) on the 5-minute grid that holds every zone at
    24 degC, and the zone temperatures reached (``T_<z>`` [K])."""
    weather, meta = read_epw(SAMPLE_DATA / "weather" / "MPCStudio_Sample_Chicago.epw")
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    end = start + pd.Timedelta(days=days)
    idx = pd.date_range(start - pd.Timedelta(hours=2), end + pd.Timedelta(hours=2), freq="600s")
    loads = office_loads(idx, AREAS, tz=meta["tz"])
    window = weather.loc[start - pd.Timedelta(hours=2) : end + pd.Timedelta(hours=2)]
    exo = pd.concat([window, loads], axis=1, sort=True)
    params = {f"QCooMax_{z}": AMPLE for z in ZONES}
    outputs = [f"TZon_{z}" for z in ZONES]
    q = dict.fromkeys(ZONES, 0.0)
    rows = []
    fmu = sample_fmu_path(cooling=True)
    with FMUSystem(fmu, parameters=params, outputs=outputs, step=step) as system:
        system.reset(start, x_init={o: SETPOINT for o in outputs})
        t = start
        while t < end:
            ctl = pd.DataFrame({f"conCoo_{z}": [q[z] / AMPLE] for z in ZONES}, index=[t])
            ctl[[f"conHea_{z}" for z in ZONES]] = 0.0
            t = t + pd.Timedelta(seconds=step)
            out = system.advance(t, exo, ctl).iloc[-1]
            rows.append({"time": t, **{z: q[z] for z in ZONES},
                         **{f"T_{z}": out[f"TZon_{z}"] for z in ZONES}})  # fmt: skip
            for z in ZONES:
                q[z] = min(max(q[z] + GAIN * (out[f"TZon_{z}"] - SETPOINT), 0.0), AMPLE)
    return pd.DataFrame(rows).set_index("time")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--start", default="2023-07-09", help="local date the run starts")
    parser.add_argument("--days", type=float, default=8.0)
    args = parser.parse_args()
    start = pd.Timestamp(args.start) + pd.Timedelta(hours=6)  # local standard time -> UTC
    q = peak_cooling(start.tz_localize("UTC"), args.days)
    settled = q.iloc[len(q) // 8 :]  # drop the first day: the envelope starts off its profile
    for z in ZONES:
        peak = float(settled[z].max())
        size = math.ceil(1.3 * peak / 10.0) * 10.0
        dev = float((settled[f"T_{z}"] - SETPOINT).abs().max())
        print(
            f"{z}: peak {peak:7.1f} W, mean {float(np.mean(settled[z])):7.1f} W, "
            f"largest deviation from 24 degC {dev:.2f} K -> QCooMax {size:g} W"
        )


if __name__ == "__main__":
    main()
