"""Benchmark: three-zone RC estimation on three days of 10-minute emulator data.

Ours: ``core.models.estimate`` (single shooting, exact Jacobian from casadi AD of the ZOH
matrices plus a forward sensitivity recursion, projected Levenberg-Marquardt).
Peer, same run, same model, data, parameterisation (log parameters and initial states), bounds
and starting point: ``scipy.optimize.least_squares`` (trust-region reflective) on a
simulation-based residual (exact ZOH simulation with ``scipy.linalg.expm``) and its default
finite-difference Jacobian.

Run: ``.venv/bin/python bench/bench_estimation.py [--chicago PATH_TO_EPW]`` (default: the
Chicago TMY3 file in ``../shared/data`` beside the repository). Prints both times, both RMSEs
and the time ratio.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from core.exodata import derive_weather, office_loads, read_epw
from core.models import estimate, lbnl71t
from core.models._data import grid_for
from core.models.estimation import _x0_guess
from core.models.rcmodel import simulate_arrays
from core.models.templates import SAMPLE_AREAS
from core.systems import FMUSystem, excitation, sample_fmu_path

ZONES = ("wes", "hal", "eas")
OUTPUTS = [f"TZon_{z}" for z in ZONES]
DEFAULT_EPW = (
    Path(__file__).resolve().parents[1].parent
    / "shared"
    / "data"
    / "USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.epw"
)


def emulated_data(epw: Path):
    weather, meta = read_epw(epw, year=2026)
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    start = pd.Timestamp("2026-01-01 07:00", tz="UTC")
    end = pd.Timestamp("2026-01-04 06:00", tz="UTC")
    index = pd.date_range(start, end, freq="600s")
    wx = weather.reindex(weather.index.union(index)).interpolate("time").reindex(index)
    exo = pd.concat([wx, office_loads(index, SAMPLE_AREAS, tz=meta["tz"])], axis=1)
    controls = excitation(index, [f"conHea_{z}" for z in ZONES], kind="prbs", seed=0)
    with FMUSystem(sample_fmu_path()) as system:
        meas = system.simulate(start, end, exo, controls, step=600)
    return meas, exo, controls, (start, end)


def peer(model, meas, exo, controls, period):
    """scipy least_squares with a simulation-based residual and finite differences."""
    grid = grid_for(model, meas, exo, period, OUTPUTS, controls)
    table = model.parameters
    free = [i for i, n in enumerate(table.index) if table.at[n, "Free"]]
    p_ref = model.p[free]
    lo, hi = table["Minimum"].to_numpy()[free], table["Maximum"].to_numpy()[free]
    out_idx = [model.outputs.index(o) for o in OUTPUTS]
    dts = np.full(len(grid.index) - 1, grid.dt)
    nz = len(free)

    def resid(theta):
        p = model.p.copy()
        p[free] = np.clip(p_ref * np.exp(theta[:nz]), lo, hi)
        _, Y = simulate_arrays(model, dts, grid.U, grid.D, theta[nz:], p)
        return ((Y[:, out_idx] - grid.Y) * grid.mask).ravel()

    theta0 = np.concatenate([np.zeros(nz), _x0_guess(model, grid, {})])
    lb = np.concatenate([np.log(lo / p_ref), np.full(len(model.states), 150.0)])
    ub = np.concatenate([np.log(hi / p_ref), np.full(len(model.states), 450.0)])
    t0 = time.perf_counter()
    sol = least_squares(resid, theta0, bounds=(lb, ub), method="trf", x_scale="jac")
    elapsed = time.perf_counter() - t0
    r = sol.fun.reshape(len(grid.index), len(OUTPUTS))
    rmse = np.sqrt(np.mean(r**2, axis=0))
    return elapsed, dict(zip(OUTPUTS, rmse, strict=True)), sol.nfev, sol.status


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--chicago", type=Path, default=DEFAULT_EPW)
    args = ap.parse_args()
    meas, exo, controls, period = emulated_data(args.chicago)
    model = lbnl71t()
    n_free = len(model.free_parameters)
    print(
        f"three-zone lbnl71t: {len(model.states)} states, {n_free} free parameters, "
        f"{len(meas)} samples x {len(OUTPUTS)} outputs (10 min, {period[0]} .. {period[1]})"
    )
    ours = estimate(model, meas, exo, period, OUTPUTS, controls)
    t_peer, rmse_peer, nfev, status = peer(model, meas, exo, controls, period)

    def fmt(d):
        return ", ".join(f"{k} {v:.3f}" for k, v in d.items())

    print(f"ours  core.models.estimate      : {ours.time_s:7.2f} s  RMSE [K] {fmt(ours.rmse)}")
    print(f"      ({ours.iterations} Jacobians, {ours.status})")
    print(f"peer  scipy least_squares (FD) : {t_peer:7.2f} s  RMSE [K] {fmt(rmse_peer)}")
    print(f"      ({nfev} residual evaluations, status {status}, plus FD evaluations)")
    print(f"time ratio peer / ours: {t_peer / ours.time_s:.1f}x")


if __name__ == "__main__":
    main()
