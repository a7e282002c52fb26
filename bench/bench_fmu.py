"""Benchmark the FMU sandbox against fmpy called directly in this process, in the same run.

    python bench/bench_fmu.py [--repeat 3] [--days 364] [--me-days 364] [--loop-days 2]

The sample three-zone emulator with the sample Chicago weather, office loads and PRBS heater
signals, 10-minute communication steps. Every case runs ours and the peer in turn
(interleaved repetitions) and prints medians and ranges:

- co-simulation over ``--days``: ``FMUSystem.simulate`` (worker start, archive checks and
  extraction included) against ``fmpy.simulate_fmu(fmi_type="CoSimulation")`` with the same
  inputs (fmpy extracts the FMU on each call too). Aim: ratio <= 1.2.
- model exchange over ``--me-days``: the same, by CVode (rtol 1e-6 both). Inputs are held
  over each step in both (fmpy gets a repeated time stamp at every step, an input event), so
  both restart CVode at every input change and at no other time. Aim: ratio <= 1.5.
- per ``advance`` (the closed loop), co-simulation and model exchange: 15-minute advances
  with a 60 s communication step (1-minute records) over ``--loop-days``, each given the
  exogenous data read once (``FrameArrays``) and the held controls, as the closed loop calls
  it (``advance_values``), against fmpy in the same run: ``simulate_fmu`` over the whole period
  with the same inputs (per 15 minutes simulated), and for co-simulation also ``FMU2Slave``
  stepped in this process by a careful user (inputs interpolated once with numpy,
  ``setReal``/``doStep``/``getReal``).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import pandas as pd
from fmpy import read_model_description, simulate_fmu

from core.exodata import derive_weather, office_loads, read_epw
from core.systems import FMUSystem, excitation, inspect_fmu, sample_fmu_path

EPW = (
    Path(__file__).resolve().parents[1] / "sample_data" / "weather" / "MPCStudio_Sample_Chicago.epw"
)
ZONES = ("wes", "hal", "eas")
HEATERS = [f"conHea_{z}" for z in ZONES]
OUTPUTS = ["TZon_wes", "TZon_hal", "TZon_eas", "PTot"]
STEP = 600.0


def _inputs(days: float):
    weather, meta = read_epw(EPW)
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    start = weather.index[0].ceil("D") - pd.Timedelta(hours=meta["tz_offset_hours"] + 24)
    start = max(start, weather.index[0])
    end = min(start + pd.Timedelta(days=days), weather.index[-1].floor("600s"))
    grid = pd.date_range(start, end, freq=pd.Timedelta(seconds=STEP))
    loads = office_loads(grid, {"wes": 25.0, "hal": 20.0, "eas": 25.0}, tz=meta["tz"])
    controls = excitation(grid, HEATERS, seed=0)
    exo = pd.concat([weather, loads], axis=1, sort=True)
    return exo, controls, start, end


def _fmpy_signals(fmu: Path, exo, controls, epoch, held: bool) -> np.ndarray:
    """The inputs on the 10-minute grid as fmpy's structured array; ``held`` repeats each
    time stamp (the value before and after) so that fmpy holds them as FMUSystem does."""
    names = inspect_fmu(fmu).inputs
    grid = controls.index
    frame = exo.reindex(exo.index.union(grid)).interpolate(method="time").reindex(grid)
    frame = pd.concat([frame, controls], axis=1)
    t = (grid - epoch).total_seconds().to_numpy()
    values = {n: frame[n].to_numpy() for n in names}
    if held:
        t = np.repeat(t, 2)[1:]
        values = {n: np.repeat(v, 2)[:-1] for n, v in values.items()}
    signals = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    signals["time"] = t
    for n, v in values.items():
        signals[n] = v
    return signals


def _interleaved(cases: dict, repeat: int) -> dict:
    """Run each case once per round, in turn; {name: (times, last result, all results)}."""
    times = {k: [] for k in cases}
    returned = {k: [] for k in cases}
    for _ in range(repeat):
        for name, fn in cases.items():
            t0 = time.perf_counter()
            returned[name].append(fn())
            times[name].append(time.perf_counter() - t0)
    return {k: (times[k], returned[k][-1], returned[k]) for k in cases}


def _stats(values: list[float]) -> str:
    return f"{statistics.median(values):8.3f} [{min(values):.3f}-{max(values):.3f}]"


def bulk(interface: str, days: float, repeat: int) -> None:
    fmu = sample_fmu_path()
    exo, controls, start, end = _inputs(days)
    with FMUSystem(fmu, outputs=OUTPUTS, interface=interface) as probe:
        probe.reset(start)
        epoch = probe.epoch
    signals = _fmpy_signals(fmu, exo, controls, epoch, held=interface == "me")
    t0, t1 = (start - epoch).total_seconds(), (end - epoch).total_seconds()
    fmi_type = "ModelExchange" if interface == "me" else "CoSimulation"

    def ours():
        with FMUSystem(fmu, outputs=OUTPUTS, interface=interface, rtol=1e-6) as system:
            return system.simulate(start, end, exo, controls, step=STEP)

    def peer():
        kw = {"relative_tolerance": 1e-6, "record_events": False} if interface == "me" else {}
        return simulate_fmu(str(fmu), start_time=t0, stop_time=t1, output_interval=STEP,
                            fmi_type=fmi_type, input=signals, output=OUTPUTS, **kw)  # fmt: skip

    res = _interleaved({"sandbox": ours, "fmpy": peer}, repeat)
    out, ref = res["sandbox"][1], res["fmpy"][1]
    n = min(len(ref), len(out))
    diff = float(np.max(np.abs(ref["TZon_wes"][:n] - out["TZon_wes"].to_numpy()[:n])))
    ratio = statistics.median(res["sandbox"][0]) / statistics.median(res["fmpy"][0])
    aim = 1.2 if interface == "cs" else 1.5
    print(f"{interface.upper():>4} {days:5g} d {len(out) - 1:7d} steps  sandbox {_stats(res['sandbox'][0])} s"
          f"  fmpy {_stats(res['fmpy'][0])} s  ratio {ratio:5.2f} (aim <= {aim}); "
          f"max |TZon_wes - fmpy| = {diff:.1e} K")  # fmt: skip


def stepping(days: float, repeat: int, interface: str = "cs") -> None:
    """The closed-loop pattern: 15-minute advances at a 60 s communication step.

    Ours: ``FMUSystem.advance_values`` (what the closed loop calls), one advance per 15-minute
    control step, the exogenous data read once (``FrameArrays``, as the loop gives it) and the
    controls as ``{name: value}``.
    Peers in the same run, interleaved: for co-simulation fmpy's ``FMU2Slave`` instantiated
    once and stepped in this process (inputs interpolated once with numpy, then
    ``setReal``/``doStep``/``getReal``); for both interfaces ``fmpy.simulate_fmu`` over the
    whole period with the same inputs and 60 s outputs (one instantiation, one solver: its
    best case, without the controller's round trip), divided by the number of advances.
    """
    from fmpy.fmi2 import FMU2Slave

    from core.systems.archive import safe_extract
    from core.systems.ongrid import FrameArrays
    from core.systems.sandbox import new_scratch

    fmu = sample_fmu_path()
    exo, controls, start, end = _inputs(days)
    advances = pd.date_range(start, end, freq="15min")[:-1]
    ctl = controls.reindex(advances, method="ffill")
    h, per = 60.0, 15
    rtol = {"rtol": 1e-6} if interface == "me" else {}

    def ours():
        """Seconds for the advances after the first (which starts the worker)."""
        with FMUSystem(fmu, step=h, interface=interface, **rtol) as system:
            system.reset(start)
            arrays = FrameArrays(exo)
            for k, t in enumerate(advances):
                if k == 1:
                    t0 = time.perf_counter()
                until = t + pd.Timedelta(minutes=15)
                held = {c: float(ctl.at[t, c]) for c in HEATERS}
                system.advance_values(until, arrays, held)
            return time.perf_counter() - t0

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    names = inspect_fmu(fmu).inputs
    exo_names = [n for n in names if n not in HEATERS]
    unzipped = safe_extract(fmu, new_scratch() / "fmu")

    with FMUSystem(fmu) as probe:
        probe.reset(start)
        epoch = probe.epoch

    def slave():
        # a careful in-process user: inputs interpolated once, then set/step/get per step
        s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="peer")  # fmt: skip
        s.instantiate()
        t = (start - epoch).total_seconds()
        s.setupExperiment(startTime=t)
        s.enterInitializationMode()
        s.exitInitializationMode()
        grid = start + pd.to_timedelta(np.arange(len(advances) * per) * h, unit="s")
        tg = grid.as_unit("ns").asi8.astype(float)
        cols = [exo[n].dropna() for n in exo_names]
        U = np.column_stack(
            [np.interp(tg, c.index.as_unit("ns").asi8.astype(float), c.to_numpy()) for c in cols]
        )
        C = np.repeat(ctl[HEATERS].to_numpy(), per, axis=0)
        in_vr = [vr[n] for n in exo_names + HEATERS]
        out_vr = [vr[n] for n in OUTPUTS]
        rows = []
        for k in range(len(advances)):
            if k == 1:
                t0 = time.perf_counter()
            block = []
            for j in range(per):
                i = k * per + j
                s.setReal(in_vr, [*U[i], *C[i]])
                s.doStep(t, h)
                t += h
                block.append(s.getReal(out_vr))
            rows.append(np.array(block))
        loop = time.perf_counter() - t0
        s.terminate()
        s.freeInstance()
        return loop

    # simulate_fmu's inputs on the 60 s grid, held over each step as FMUSystem holds them
    grid = pd.date_range(advances[0], advances[-1] + pd.Timedelta(minutes=15), freq="60s")
    signals = _fmpy_signals(fmu, exo, ctl.reindex(grid, method="ffill"), epoch, held=True)
    t_start = (advances[0] - epoch).total_seconds()
    t_stop = t_start + len(advances) * per * h
    fmi_type = "ModelExchange" if interface == "me" else "CoSimulation"

    def bulk_peer():
        kw = {"relative_tolerance": 1e-6, "record_events": False} if interface == "me" else {}
        t0 = time.perf_counter()
        simulate_fmu(str(fmu), start_time=t_start, stop_time=t_stop, output_interval=h,
                     fmi_type=fmi_type, input=signals, output=OUTPUTS, **kw)  # fmt: skip
        return (time.perf_counter() - t0) * (len(advances) - 1) / len(advances)

    cases = {"sandbox": ours, "simulate_fmu": bulk_peer}
    if interface == "cs":
        cases["FMU2Slave"] = slave
    res = _interleaved(cases, repeat)
    n = len(advances) - 1
    ms = {k: [v / n * 1e3 for v in res[k][2]] for k in res}  # the loops' own times
    peers = ", ".join(
        f"fmpy {k} {_stats(ms[k])} ms (ratio "
        f"{statistics.median(ms['sandbox']) / statistics.median(ms[k]):.2f})"
        for k in cases
        if k != "sandbox"
    )
    print(f"{interface.upper():>4} advance {days:g} d: {n} advances of 15 min at a 60 s step "
          "(after the first, which starts the worker); per advance sandbox "
          f"{_stats(ms['sandbox'])} ms; {peers}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--days", type=float, default=364, help="co-simulation period [d]")
    parser.add_argument("--me-days", type=float, default=364, help="model-exchange period [d]")
    parser.add_argument("--loop-days", type=float, default=2, help="stepping period [d]")
    args = parser.parse_args()
    print("times: median [min-max] of interleaved repetitions")
    bulk("cs", args.days, args.repeat)
    bulk("me", args.me_days, args.repeat)
    stepping(args.loop_days, args.repeat, "cs")
    stepping(args.loop_days, args.repeat, "me")


if __name__ == "__main__":
    main()
