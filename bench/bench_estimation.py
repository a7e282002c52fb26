"""Benchmark: RC model estimation against two scipy peers, interleaved, medians.

Cases
-----
- ``3 zones``: the ``lbnl71t`` template on three days of 10-minute data from the sample
  emulator (FMU), Chicago TMY3 weather, PRBS heater excitation.
- ``10 zones``: a ten-zone ``multizone`` model (a row of zones, facades alternating south and
  north) on 14 days of 10-minute data simulated by the model itself plus 0.05 K noise, started
  from parameters 1.5x off.

Contestants (same model, data, parameterisation (log parameters and initial states), bounds,
starting point and first-order-hold discretisation):

- ``ours``: ``core.models.estimate`` with ``solver="auto"`` (scipy's TRF with our exact
  Jacobian on the 3-zone case, our Levenberg-Marquardt on the normal equations on the 10-zone
  one) and ``ours trf`` / ``ours lm`` (the other solver forced);
- ``fair peer``: ``scipy.optimize.least_squares`` (TRF, ``x_scale="jac"``) with an exact
  Jacobian written the plain scipy way: the augmented first-order-hold matrix exponential
  (``scipy.linalg.expm_frechet`` per parameter for its derivatives) and a forward sensitivity
  recursion in numpy;
- ``fd peer``: the same ``least_squares`` call on the simulation residual with its default
  finite-difference Jacobian.

All run on one BLAS thread (``threadpoolctl``), as ``estimate`` does itself: the matrices are
small and a shared machine punishes threads. Repetitions are interleaved (ours, peers, ours,
...) and the medians reported, with the ratios peer / ours.

Run: ``.venv/bin/python bench/bench_estimation.py [--reps 3] [--reps-large 1] [--chicago EPW]
[--skip-fd-large]``
(default EPW: the Chicago TMY3 file in ``../shared/data`` beside the repository).
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd
from scipy.linalg import expm, expm_frechet
from scipy.optimize import least_squares
from threadpoolctl import threadpool_limits

from core.exodata import derive_weather, office_loads, read_epw
from core.models import estimate, lbnl71t, multizone, simulate
from core.models._data import grid_for
from core.models.estimation import _x0_guess
from core.models.rcmodel import simulate_arrays
from core.models.templates import SAMPLE_AREAS

DEFAULT_EPW = (
    Path(__file__).resolve().parents[1].parent
    / "shared"
    / "data"
    / "USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.epw"
)


def emulated_case(epw: Path):
    from core.systems import FMUSystem, excitation, sample_fmu_path

    zones = ("wes", "hal", "eas")
    weather, meta = read_epw(epw, year=2026)
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    start = pd.Timestamp("2026-01-01 07:00", tz="UTC")
    end = pd.Timestamp("2026-01-04 06:00", tz="UTC")
    index = pd.date_range(start, end, freq="600s")
    wx = weather.reindex(weather.index.union(index)).interpolate("time").reindex(index)
    exo = pd.concat([wx, office_loads(index, SAMPLE_AREAS, tz=meta["tz"])], axis=1)
    controls = excitation(index, [f"conHea_{z}" for z in zones], kind="prbs", seed=0)
    with FMUSystem(sample_fmu_path()) as system:
        meas = system.simulate(start, end, exo, controls, step=600)
    outputs = [f"TZon_{z}" for z in zones]
    return "3 zones, 3 days, 10 min (emulator)", lbnl71t(), meas, exo, controls, outputs


def ten_zone_case():
    zones = tuple(f"z{i}" for i in range(10))
    truth = multizone(
        zones,
        exterior={z: ("Sou" if i % 2 else "Nor") for i, z in enumerate(zones)},
        adjacency=[(zones[i], zones[i + 1]) for i in range(9)],
    )
    n = 14 * 144 + 1
    idx = pd.date_range("2026-01-05", periods=n, freq="600s", tz="UTC")
    rng = np.random.default_rng(1)
    t = np.arange(n) * 600.0
    hours = (t % 86400) / 3600
    office = ((hours > 8) & (hours < 18)).astype(float)
    exo = pd.DataFrame(index=idx)
    for d in truth.disturbances:
        if d == "weaTDryBul":
            exo[d] = 270 + 6 * np.sin(2 * np.pi * t / 86400) + 0.3 * rng.normal(0, 1, n).cumsum()
        elif d.startswith("weaHGlo"):
            exo[d] = np.clip(500 * np.sin(2 * np.pi * (t - 21600) / 86400), 0, None)
        else:
            exo[d] = 150 * office * rng.uniform(0.5, 1.5)
    controls = pd.DataFrame(index=idx)
    for c in truth.controls:
        v = np.zeros(n)
        k = 0
        while k < n:
            hold = int(rng.integers(6, 24))
            v[k : k + hold] = rng.choice([0.1, 0.9])
            k += hold
        controls[c] = v
    outputs = [f"TZon_{z}" for z in zones]
    sim = simulate(truth, exo, controls, 293.0)
    meas = sim[outputs] + rng.normal(0, 0.05, (n, len(outputs)))
    guess = truth.with_parameters(
        {
            p: truth.parameters.at[p, "Value"] * (1.5 if i % 2 else 1 / 1.5)
            for i, p in enumerate(truth.free_parameters)
        }
    )
    return "10 zones, 14 days, 10 min (synthetic)", guess, meas, exo, controls, outputs


class _Peer:
    """The problem as a scipy user would write it (first-order hold, exact or FD Jacobian)."""

    def __init__(self, model, meas, exo, controls, outputs):
        self.grid = grid_for(model, meas, exo, (meas.index[0], meas.index[-1]), outputs, controls)
        table = model.parameters
        self.model = model
        self.free = [i for i, n in enumerate(table.index) if table.at[n, "Free"]]
        self.nz = len(self.free)
        self.p_ref = model.p[self.free]
        lo, hi = table["Minimum"].to_numpy()[self.free], table["Maximum"].to_numpy()[self.free]
        self.out_idx = [model.outputs.index(o) for o in outputs]
        nx = len(model.states)
        self.theta0 = np.concatenate([np.zeros(self.nz), _x0_guess(model, self.grid, {})])
        self.lb = np.concatenate([np.log(lo / self.p_ref), np.full(nx, 150.0)])
        self.ub = np.concatenate([np.log(hi / self.p_ref), np.full(nx, 450.0)])
        s = model._sym
        zero = [ca.DM.zeros(s["x"].shape), ca.DM.zeros(s["u"].shape), ca.DM.zeros(s["d"].shape)]
        mats = [ca.jacobian(s["xdot"], v) for v in (s["x"], s["u"], s["d"])]
        mats = ca.substitute(mats, [s["x"], s["u"], s["d"]], zero)
        pf = s["p"][self.free]
        self.lin = ca.Function("lin", [s["p"]], mats + [ca.jacobian(ca.vec(m), pf) for m in mats])
        _, _, _, C, Dm, F = model.linear()
        self.C, self.DF = C[self.out_idx], np.hstack([Dm, F])[self.out_idx]

    def p(self, theta):
        p = self.model.p.copy()
        p[self.free] = self.p_ref * np.exp(theta[: self.nz])
        return p

    def resid(self, theta):
        g = self.grid
        _, Y = simulate_arrays(
            self.model, np.full(len(g.index) - 1, g.dt), g.U, g.D, theta[self.nz :],
            self.p(theta),
        )
        return ((Y[:, self.out_idx] - g.Y) * g.mask).ravel()

    def jac(self, theta):
        g, nz = self.grid, self.nz
        p = self.p(theta)
        out = [np.array(m.full()) for m in self.lin(p)]
        A, B, E = out[:3]
        n, nu, nd = A.shape[0], B.shape[1], E.shape[1]
        dts = g.dt
        M = np.zeros((n + nu + 2 * nd,) * 2)
        M[:n, :n], M[:n, n : n + nu], M[:n, n + nu : n + nu + nd] = A * dts, B * dts, E * dts
        M[n + nu : n + nu + nd, n + nu + nd :] = np.eye(nd)
        eM = expm(M)
        Ad = eM[:n, :n]
        G = np.hstack([eM[:n, n : n + nu], eM[:n, n + nu : n + nu + nd] - eM[:n, n + nu + nd :],
                       eM[:n, n + nu + nd :]])
        dG = np.empty((nz, n, n + nu + 2 * nd))
        for j in range(nz):
            dM = np.zeros_like(M)
            for blk, (a, b) in zip(out[3:], ((0, n), (n, n + nu), (n + nu, n + nu + nd)),
                                   strict=True):
                rows, cols = blk.shape[0] // (b - a), b - a
                dM[:n, a:b] = blk[:, j].reshape(cols, rows).T * p[self.free[j]] * dts
            L = expm_frechet(M, dM, compute_expm=False)
            dG[j, :, :n] = L[:n, :n]
            dG[j, :, n : n + nu] = L[:n, n : n + nu]
            dG[j, :, n + nu : n + nu + nd] = L[:n, n + nu : n + nu + nd] - L[:n, n + nu + nd :]
            dG[j, :, n + nu + nd :] = L[:n, n + nu + nd :]
        W = np.hstack([g.U[:-1], g.D[:-1], g.D[1:]])
        N1 = len(g.index)
        X = np.empty((N1, n))
        X[0] = theta[nz:]
        for k in range(N1 - 1):
            X[k + 1] = Ad @ X[k] + G @ W[k]
        S = np.zeros((n, nz + n))
        S[:, nz:] = np.eye(n)
        J = np.empty((N1, len(self.out_idx), nz + n))
        Z = np.hstack([X[:-1], W])
        R = np.einsum("jab,kb->kaj", dG, Z)  # (N, n, nz)
        for k in range(N1):
            J[k] = self.C @ S
            if k + 1 < N1:
                S = Ad @ S
                S[:, :nz] += R[k]
        return (J * g.mask[:, :, None]).reshape(-1, nz + n)

    def solve(self, exact: bool):
        sol = least_squares(
            self.resid, self.theta0, jac=self.jac if exact else "2-point",
            bounds=(self.lb, self.ub), method="trf", x_scale="jac",
            ftol=1e-12, xtol=1e-12, gtol=1e-12, max_nfev=300,
        )
        r = sol.fun.reshape(len(self.grid.index), -1)
        return np.sqrt(np.mean(r**2, axis=0)), sol.nfev, sol.njev


def run_case(name, model, meas, exo, controls, outputs, reps: int, fd: bool):
    print(f"\n== {name}: {len(model.states)} states, {len(model.free_parameters)} free "
          f"parameters, {len(meas)} samples x {len(outputs)} outputs")
    period = (meas.index[0], meas.index[-1])
    times: dict[str, list[float]] = {
        "ours": [], "ours trf": [], "ours lm": [], "fair peer": [], "fd peer": []
    }
    cpu: dict[str, list[float]] = {k: [] for k in times}
    rmse: dict[str, np.ndarray] = {}
    peer = _Peer(model, meas, exo, controls, outputs)
    for rep in range(reps):
        for who in times:
            if who == "fd peer" and not fd:
                continue
            t0, c0 = time.perf_counter(), time.process_time()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                if who.startswith("ours"):
                    solver = {"ours trf": "trf", "ours lm": "lm"}.get(who, "auto")
                    res = estimate(model, meas, exo, period, outputs, controls, solver=solver)
                    e = np.array([res.rmse[o] for o in outputs])
                    info = f"{res.iterations} Jacobians, {res.status}"
                else:
                    e, nfev, njev = peer.solve(exact=who == "fair peer")
                    info = f"{nfev} residuals, {njev} Jacobians"
            times[who].append(time.perf_counter() - t0)
            cpu[who].append(time.process_time() - c0)
            rmse[who] = e
            print(f"  rep {rep + 1} {who:10s} {times[who][-1]:7.2f} s wall "
                  f"{cpu[who][-1]:7.2f} s CPU  ({info})")
    med = {k: float(np.median(v)) for k, v in times.items() if v}
    mcpu = {k: float(np.median(v)) for k, v in cpu.items() if v}
    print(f"  medians over {reps} interleaved repetitions (CPU time: this process alone, the "
          "wall time a machine without other load would show, single-threaded):")
    for k, v in med.items():
        print(f"    {k:10s} {v:7.2f} s wall {mcpu[k]:7.2f} s CPU  mean RMSE "
              f"{np.mean(rmse[k]):.4f} K  ratio {k} / ours {v / med['ours']:.2f} (wall) "
              f"{mcpu[k] / mcpu['ours']:.2f} (CPU)")
    return med


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--chicago", type=Path, default=DEFAULT_EPW)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--reps-large", type=int, default=1,
                    help="repetitions of the 10-zone case (its peers take minutes each)")
    ap.add_argument("--skip-fd-large", action="store_true",
                    help="leave the finite-difference peer out of the 10-zone case")
    args = ap.parse_args()
    with threadpool_limits(limits=1):
        run_case(*emulated_case(args.chicago), reps=args.reps, fd=True)
        run_case(*ten_zone_case(), reps=args.reps_large, fd=not args.skip_fd_large)


if __name__ == "__main__":
    main()
