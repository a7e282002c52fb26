"""Re-solve time of the MPC problem: 24 h horizons at 15-minute steps for 1, 3 and 30 zones.

The single-zone problem is also solved by do-mpc (discrete-time model with the same exact ZOH
matrices, IPOPT) in the same run; the ratio is printed. Aims: >= 4x faster than do-mpc, 3 zones
under 20 ms, 30 zones under 0.3 s (median over re-solves from successive start times).

Run: ``python bench/bench_mpc.py [--repeats 20]``.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time

import casadi as ca
import numpy as np
import pandas as pd

from core.exodata import Constraint, time_of_use
from core.models import lbnl71t, multizone, two_r_two_c
from core.optimization import Problem

TZ = "America/Chicago"
N, DT = 96, 900.0
START = pd.Timestamp("2017-01-02 06:00", tz="UTC")


def exogenous(model, days: float = 4.0) -> pd.DataFrame:
    """Synthetic January weather and gains for every disturbance of ``model`` (15 min)."""
    idx = pd.date_range(START, START + pd.Timedelta(days=days), freq="15min")
    t = (idx - idx[0]).total_seconds().to_numpy()
    ex = pd.DataFrame(index=idx)
    for d in model.disturbances:
        if d == "weaTDryBul":
            ex[d] = 268.15 + 5 * np.sin(2 * np.pi * (t / 86400 - 0.4))
        elif d.startswith("weaHGlo"):
            ex[d] = np.clip(400 * np.sin(2 * np.pi * (t / 86400 - 0.3)), 0, None)
        else:
            ex[d] = 100.0 * ((idx.hour >= 14) & (idx.hour < 23))
    return ex.join(time_of_use(idx, 0.12 / 3.6e6, [(18, 21, 5.0)], TZ))


def band(model, lo=294.15, hi=297.15) -> list[Constraint]:
    out = []
    for z in model.zones:
        out += [Constraint(f"TZon_{z}", "GTE", lo), Constraint(f"TZon_{z}", "LTE", hi)]
    return out


def thirty_zones():
    zones = [f"z{i:02d}" for i in range(30)]
    ext = {z: ("Sou" if i % 2 else "Nor") for i, z in enumerate(zones)}
    adj = list(itertools.pairwise(zones))
    return multizone(zones, exterior=ext, adjacency=adj, name="30 zones")


def time_resolves(problem: Problem, ex: pd.DataFrame, x0: dict, repeats: int) -> list[float]:
    """Wall time of ``problem.solve`` from ``repeats`` successive start times [s]."""
    times = []
    for k in range(repeats + 1):
        t0 = time.perf_counter()
        sol = problem.solve(x0, ex, start=START + pd.Timedelta(seconds=k * DT))
        if k:  # the first solve pays one-off costs
            times.append(time.perf_counter() - t0)
        x0 = {s: float(sol.states[s].iloc[1]) for s in sol.states.columns}
    return times


def do_mpc_single_zone(model, ex: pd.DataFrame, x0: dict):
    """The same single-zone cost problem in do-mpc: a timed ``step(k)`` and the objective [$]."""
    import do_mpc

    ca.GlobalOptions.setNumpyMode(-1)  # do-mpc mixes numpy and casadi; keep its behaviour

    Ad, Bd, Ed = model.discretize(DT)
    _, _, _, C, D, F = model.linear()
    ip = model.outputs.index("PTot")
    nx, nu, nd = Ad.shape[0], Bd.shape[1], Ed.shape[1]
    m = do_mpc.model.Model("discrete")
    x = m.set_variable("_x", "x", (nx, 1))
    u = m.set_variable("_u", "u", (nu, 1))
    d = m.set_variable("_tvp", "d", (nd, 1))
    price = m.set_variable("_tvp", "price")  # [$/kWh]
    m.set_rhs("x", ca.DM(Ad) @ x + ca.DM(Bd) @ u + ca.DM(Ed) @ d)
    row = slice(ip, ip + 1)
    power = (ca.DM(C[row]) @ x + ca.DM(D[row]) @ u + ca.DM(F[row]) @ d) / 1000.0  # [kW]
    m.set_expression("cost", price * power * DT / 3600.0)
    m.setup()
    mpc = do_mpc.controller.MPC(m)
    mpc.settings.n_horizon = N
    mpc.settings.t_step = DT
    mpc.settings.store_full_solution = False
    mpc.settings.nlpsol_opts = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": 0}
    mpc.set_objective(lterm=m.aux["cost"], mterm=ca.DM(0.0))
    mpc.set_rterm(u=0)
    iz = model.states.index(f"TZon_{model.zones[0]}")
    lo = np.full((nx, 1), -np.inf)
    hi = np.full((nx, 1), np.inf)
    lo[iz], hi[iz] = 294.15, 297.15
    mpc.bounds["lower", "_x", "x"] = lo
    mpc.bounds["upper", "_x", "x"] = hi
    mpc.terminal_bounds["lower", "x"] = lo  # our problem bounds the last node too
    mpc.terminal_bounds["upper", "x"] = hi
    mpc.bounds["lower", "_u", "u"] = np.zeros((nu, 1))
    mpc.bounds["upper", "_u", "u"] = np.ones((nu, 1))
    template = mpc.get_tvp_template()
    cols = list(model.disturbances)

    def tvp(t_now):
        t = START + pd.Timedelta(seconds=float(np.asarray(t_now).ravel()[0]))
        idx = pd.date_range(t, periods=N + 1, freq="15min")
        dv = ex[cols].reindex(idx).to_numpy()
        pv = ex["price"].reindex(idx).to_numpy() * 3.6e6
        for k in range(N + 1):
            template["_tvp", k, "d"] = dv[k]
            template["_tvp", k, "price"] = pv[k]
        return template

    mpc.set_tvp_fun(tvp)
    mpc.setup()
    xv = np.array([x0[s] for s in model.states]).reshape(-1, 1)
    mpc.x0 = xv
    mpc.set_initial_guess()

    def step(k: int) -> float:
        """Wall time of one do-mpc solve from start ``k`` steps after START [s]."""
        mpc._t0 = np.array([k * DT])
        t0 = time.perf_counter()
        mpc.make_step(xv)
        return time.perf_counter() - t0

    step(0)  # objective of the first solve, recomputed from do-mpc's trajectories
    tv = tvp(0.0)
    cost = 0.0
    for j in range(N):
        xj = np.asarray(mpc.opt_x_num["_x", j, 0]).ravel()
        uj = np.asarray(mpc.opt_x_num["_u", j, 0]).ravel()
        dj = np.asarray(tv["_tvp", j, "d"]).ravel()
        pj = float(C[ip] @ xj + D[ip] @ uj + F[ip] @ dj) / 1000.0
        cost += float(tv["_tvp", j, "price"]) * pj * DT / 3600.0
    return step, cost


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--skip-30", action="store_true", help="leave out the 30-zone case")
    args = ap.parse_args()
    cases = [
        ("1 zone (2R2C)", two_r_two_c(zone="zon", heater="signal")),
        ("3 zones (lbnl71t)", lbnl71t()),
    ]
    if not args.skip_30:
        cases.append(("30 zones", thirty_zones()))
    results = {}
    for label, model in cases:
        ex = exogenous(model)
        x0 = dict.fromkeys(model.states, 295.0)
        t0 = time.perf_counter()
        problem = Problem(model, "cost", N, DT, band(model))
        build = time.perf_counter() - t0
        times = time_resolves(problem, ex, x0, args.repeats)
        med = statistics.median(times)
        results[label] = (model, ex, x0, problem, med)
        print(
            f"{label:20s} states {len(model.states):3d}  build {build * 1e3:8.1f} ms  "
            f"median re-solve {med * 1e3:8.2f} ms  (HiGHS, {args.repeats} re-solves)"
        )
    model, ex, x0, problem, med = results["1 zone (2R2C)"]
    ours = problem.solve(x0, ex, start=START)
    dm_step, dm_obj = do_mpc_single_zone(model, ex, x0)
    t_ours, t_dm = [], []
    for k in range(1, args.repeats + 1):  # interleaved, so both see the same machine load
        t0 = time.perf_counter()
        problem.solve(x0, ex, start=START + pd.Timedelta(seconds=k * DT))
        t_ours.append(time.perf_counter() - t0)
        t_dm.append(dm_step(k))
    m_ours, m_dm = statistics.median(t_ours), statistics.median(t_dm)
    print(
        f"1 zone, same x0 and starts: do-mpc (IPOPT) {m_dm * 1e3:.2f} ms, ours (HiGHS) "
        f"{m_ours * 1e3:.2f} ms; objective do-mpc {dm_obj:.6f} $ vs ours {ours.objective:.6f} $"
    )
    print(f"ratio do-mpc / MPC Studio (1 zone): {m_dm / m_ours:6.1f}x  (aim >= 4x)")
    print(f"3 zones: {results['3 zones (lbnl71t)'][4] * 1e3:.1f} ms (aim < 20 ms)")
    if "30 zones" in results:
        print(f"30 zones: {results['30 zones'][4]:.3f} s (aim < 0.3 s)")


if __name__ == "__main__":
    main()
