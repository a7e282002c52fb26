"""Wall time of a 14-day closed loop in January on the sample emulator (aim: under 15 s).

MPC (cost, 24 h horizon, 15-min steps, Kalman filter, soft comfort band) against the PI
thermostat baseline (5-min steps) on the same FMU, period and KPIs; the thermostat's wall time
is the peer measured in the same run. The RC model is first fitted on 1-4 January emulator data
(PRBS heater experiment); that setup time is printed separately.

The plant records at 1-minute resolution (communication step 60 s, finer than the control
step), as the KPIs need. The breakdown splits each loop's wall time into the FMU call (the
sandbox request: worker compute and the socket round trip), the rest of
``FMUSystem.advance`` or ``advance_values`` (wiring, sampling, unit factors, the result
rows), the controller
(MPC solve or thermostat) and the loop's own bookkeeping.

Run: ``python bench/bench_closed_loop.py [--days 14]``. The Chicago TMY3 file is read from
``$MPC_STUDIO_SHARED_DATA`` or ``../shared/data`` beside the repository.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import time
import warnings
from pathlib import Path

import pandas as pd

from core.control import Thermostat, run_baseline, run_closed_loop
from core.exodata import (
    comfort_band,
    comfort_constraints,
    derive_weather,
    office_loads,
    read_epw,
    time_of_use,
)
from core.models import KalmanFilter, estimate, lbnl71t
from core.optimization import Problem
from core.systems import FMUSystem, excitation, sample_fmu_path
from core.systems.sandbox import SandboxWorker

TZ = "America/Chicago"
AREAS = {"wes": 25.0, "hal": 20.0, "eas": 25.0}  # [m2] the emulator's floor areas
Q_MAX = {"wes": 1850.0, "hal": 1070.0, "eas": 1850.0}  # [W] its heater capacities
EPW = "USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.epw"
TRAIN = (pd.Timestamp("2017-01-01 12:00", tz="UTC"), pd.Timestamp("2017-01-04 12:00", tz="UTC"))
START = pd.Timestamp("2017-01-09 06:00", tz="UTC")  # Monday 00:00 local
DISCOMFORT_PRICE = 2e-4  # [$/(K.s)], 0.72 $ per K.h below/above the band (as the test)


def _shared_data() -> Path:
    env = os.environ.get("MPC_STUDIO_SHARED_DATA")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "data"


def setup():
    """Exogenous data, the emulator and the fitted model."""
    weather, meta = read_epw(_shared_data() / EPW, year=2017)
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    weather = weather.loc["2017-01-01":"2017-02-01"]
    ex = weather.join(office_loads(weather.index, AREAS, tz=TZ))
    ex = ex.join(time_of_use(ex.index, 0.12 / 3.6e6, [(18.0, 21.0, 5.0)], TZ))
    fmu = sample_fmu_path()
    grid = pd.date_range(*TRAIN, freq="10min")
    u = excitation(grid, [f"conHea_{z}" for z in AREAS], kind="prbs", seed=0)
    with FMUSystem(fmu, step=600.0) as system:
        meas = system.simulate(TRAIN[0], TRAIN[1], ex, u, step=600.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = estimate(
            lbnl71t(q_max=Q_MAX), meas, ex, TRAIN, [f"TZon_{z}" for z in AREAS], controls=u
        )
    return ex, fmu, fit.model


@contextlib.contextmanager
def timers():
    """Accumulate the wall time of ``FMUSystem.advance`` and of the sandbox requests."""
    acc = {"advance": 0.0, "fmu call": 0.0, "advances": 0}
    advance, values, request = FMUSystem.advance, FMUSystem.advance_values, SandboxWorker.request

    def timer(method):
        def timed(self, *a, **k):
            t0 = time.perf_counter()
            try:
                return method(self, *a, **k)
            finally:
                acc["advance"] += time.perf_counter() - t0
                acc["advances"] += 1

        return timed

    def timed_request(self, *a, **k):
        t0 = time.perf_counter()
        try:
            return request(self, *a, **k)
        finally:
            acc["fmu call"] += time.perf_counter() - t0

    FMUSystem.advance, FMUSystem.advance_values = timer(advance), timer(values)
    SandboxWorker.request = timed_request
    try:
        yield acc
    finally:
        FMUSystem.advance, FMUSystem.advance_values = advance, values
        SandboxWorker.request = request


def breakdown(wall: float, acc: dict, result) -> str:
    """One line: the shares of the FMU call, the advance glue, the controller, the rest."""
    ctrl = float(result.steps["timCon"].sum()) if "timCon" in result.steps else 0.0
    glue = acc["advance"] - acc["fmu call"]
    rest = wall - acc["advance"] - ctrl
    per = acc["advance"] / max(acc["advances"], 1) * 1e3
    parts = [("FMU call", acc["fmu call"]), ("advance glue", glue), ("controller", ctrl),
             ("loop", rest)]  # fmt: skip
    text = ", ".join(f"{k} {v:.1f} s ({v / wall:.0%})" for k, v in parts)
    return f"{text}; {acc['advances']} advances, {per:.2f} ms each"


def run(ex, fmu, model, days: float, horizon: int = 96):
    """The MPC and thermostat runs: (mpc result, thermostat result, band, wall times)."""
    end = START + pd.Timedelta(days=days)
    idx = pd.date_range(START - pd.Timedelta("1D"), end + pd.Timedelta("2D"), freq="15min")
    band = comfort_band(idx, list(AREAS), (295.15, 298.15), (289.15, 303.15), (8.0, 18.0), TZ)
    problem = Problem(
        model, "cost", horizon, 900.0, comfort_constraints(band, soft_weight=DISCOMFORT_PRICE)
    )
    x_init = {f"TZon_{z}": 294.15 for z in AREAS}
    with FMUSystem(fmu, step=60.0) as system, timers() as acc_mpc:
        t0 = time.perf_counter()
        mpc = run_closed_loop(
            system,
            model,
            problem,
            ex,
            START,
            end,
            estimator=KalmanFilter(model, 900.0, q=1e-2),
            x_init=x_init,
        )
        t_mpc = time.perf_counter() - t0
    with FMUSystem(fmu, step=60.0) as system, timers() as acc_base:
        t0 = time.perf_counter()
        base = run_baseline(
            system, Thermostat(band, offset=0.5), ex, START, end, 300.0, x_init=x_init
        )
        t_base = time.perf_counter() - t0
    run.breakdown = {"mpc": breakdown(t_mpc, acc_mpc, mpc),
                     "thermostat": breakdown(t_base, acc_base, base)}  # fmt: skip
    return mpc, base, band, t_mpc, t_base


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--days", type=float, default=14.0)
    ap.add_argument("--horizon", type=int, default=96, help="MPC horizon [15-min steps]")
    args = ap.parse_args()
    t0 = time.perf_counter()
    ex, fmu, model = setup()
    print(f"setup (weather, 3-day emulation, model fit): {time.perf_counter() - t0:.1f} s")
    mpc, base, band, t_mpc, t_base = run(ex, fmu, model, args.days, args.horizon)
    area = sum(AREAS.values())
    km = mpc.kpis(band, ex["price"], area)
    kb = base.kpis(band, ex["price"], area)
    print(
        f"{args.days:g}-day closed loop, horizon {args.horizon}: MPC {t_mpc:.1f} s "
        f"({len(mpc.steps)} steps, "
        f"median solve {mpc.steps['t_wall'].median() * 1e3:.1f} ms), thermostat {t_base:.1f} s; "
        f"ratio MPC / thermostat {t_mpc / t_base:.2f} (aim: MPC under 15 s, the FMU call "
        "the largest share of the plant's time)"
    )
    for name, text in run.breakdown.items():
        print(f"  {name}: {text}")
    for name in km:
        print(f"  {name:13s} MPC {km[name]!s:>24}  thermostat {kb[name]!s:>24}")


if __name__ == "__main__":
    main()
