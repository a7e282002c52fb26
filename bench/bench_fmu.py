"""Benchmark the FMU sandbox against calling fmpy directly in-process, measured in the same run.

    python bench/bench_fmu.py [--repeat 3]

The sample three-zone emulator (co-simulation) with the sample Chicago weather, office loads and
PRBS heater signals, 10-minute outputs, for one week and for one year:

- sandbox: ``FMUSystem(...)`` + ``simulate`` including the worker start, the archive checks and
  the extraction (aim: a week in under a second);
- baseline: ``fmpy.simulate_fmu`` in this process with the same inputs as a structured array
  (fmpy extracts the FMU on each call too).

The ratio sandbox/baseline is the sandbox overhead (aim: under 1.5x for a year). Times are the
best of ``--repeat`` tries (the machine is shared; the best is the least noisy).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
from fmpy import simulate_fmu

from core.exodata import derive_weather, office_loads, read_epw
from core.systems import FMUSystem, excitation, sample_fmu_path

EPW = (
    Path(__file__).resolve().parents[1] / "sample_data" / "weather" / "MPCStudio_Sample_Chicago.epw"
)
ZONES = ("wes", "hal", "eas")
HEATERS = [f"conHea_{z}" for z in ZONES]
STEP = 600.0


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _inputs(days: float):
    weather, meta = read_epw(EPW)
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    start = weather.index[0].ceil("D") - pd.Timedelta(hours=meta["tz_offset_hours"] + 24)
    start = max(start, weather.index[0])
    end = start + pd.Timedelta(days=days)
    end = min(end, weather.index[-1].floor("600s"))
    grid = pd.date_range(start, end, freq=pd.Timedelta(seconds=STEP))
    loads = office_loads(grid, {"wes": 25.0, "hal": 20.0, "eas": 25.0}, tz=meta["tz"])
    controls = excitation(grid, HEATERS, seed=0)
    return weather, loads, controls, start, end


def _fmpy_signals(fmu: Path, weather, loads, controls, start, epoch) -> np.ndarray:
    """The same inputs on the 10-minute grid as fmpy's structured input array."""
    from core.systems import inspect_fmu

    names = inspect_fmu(fmu).inputs
    grid = controls.index
    frame = weather.reindex(weather.index.union(grid)).interpolate(method="time").reindex(grid)
    frame = pd.concat([frame, loads, controls], axis=1)
    t = (grid - epoch).total_seconds().to_numpy()
    dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
    signals = np.zeros(len(t), dtype=dtype)
    signals["time"] = t
    for n in names:
        signals[n] = frame[n].to_numpy()
    return signals


def run(days: float, repeat: int) -> dict:
    fmu = sample_fmu_path()
    weather, loads, controls, start, end = _inputs(days)
    exo = pd.concat([weather, loads], axis=1, sort=True)
    outputs = ["TZon_wes", "TZon_hal", "TZon_eas", "PTot"]

    def sandboxed():
        with FMUSystem(fmu, outputs=outputs) as system:
            return system.simulate(start, end, exo, controls, step=STEP), system.epoch

    t_box, (out, epoch) = _best(sandboxed, repeat)
    signals = _fmpy_signals(fmu, weather, loads, controls, start, epoch)
    t0 = (start - epoch).total_seconds()
    t1 = (end - epoch).total_seconds()

    def direct():
        return simulate_fmu(
            str(fmu),
            start_time=t0,
            stop_time=t1,
            output_interval=STEP,
            fmi_type="CoSimulation",
            input=signals,
            output=outputs,
        )

    t_fmpy, res = _best(direct, repeat)
    n = min(len(res), len(out))
    diff = float(np.max(np.abs(res["TZon_wes"][:n] - out["TZon_wes"].to_numpy()[:n])))
    return {"days": days, "steps": len(out) - 1, "sandbox": t_box, "fmpy": t_fmpy, "diff": diff}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"{'period':>8} {'steps':>7} {'sandbox [s]':>12} {'fmpy [s]':>9} {'ratio':>6}  note")
    for label, days, aim in (("week", 7, "aim: sandbox < 1 s"), ("year", 364, "aim: ratio < 1.5")):
        r = run(days, args.repeat)
        ratio = r["sandbox"] / r["fmpy"]
        print(
            f"{label:>8} {r['steps']:>7d} {r['sandbox']:>12.3f} {r['fmpy']:>9.3f} {ratio:>6.2f}  "
            f"{aim}; same result: max |TZon_wes - fmpy| = {r['diff']:.1e} K"
        )


if __name__ == "__main__":
    main()
