"""Re-solve and build time of the MPC problem (24 h at 15 min) for 1, 3, 30 and 100 zones,
and the single-zone problem against do-mpc configured three ways, in the same run.

Our re-solves read the forecast frame itself; for 1 and 3 zones they are also timed with the
disturbances handed over on the nodes (one slice of a precomputed array per solve, inside the
timing), as the closed loop hands over its forecasts and as the lean do-mpc peer writes its
time-varying parameters.

Peers (all solve the same single-zone cost problem: the same exact first-order-hold matrices,
the same band on nodes 1..N, the same prices; objectives are printed side by side):

- do-mpc "old setup": what this bench did before (a pandas reindex and a Python loop over the
  97 horizon steps inside the time-varying-parameter function, IPOPT, no warm-start options);
- do-mpc "lean": what do-mpc's documentation has a careful user do: the time-varying
  parameters computed once as numpy arrays and written into the template as one vector, no
  per-step storage (``store_full_solution``, ``store_lagr_multiplier``, ``store_solver_stats``
  off), IPOPT warm-started from the last primal-dual solution (``warm_start_init_point``);
- do-mpc "HiGHS": the lean setup with do-mpc's own NLP handed to casadi's HiGHS (``qpsol``),
  the same LP solver we use.

Each peer and ours solve from the same successive start times, interleaved (one solve of each
per round), so all see the same machine load; medians and [min, max] are printed. The aims are
those of issue 15.

The cold first solve of a large LP runs HiGHS's interior point method with crossover; for the
zone counts of ``--first-peer`` it is also timed by the dual simplex (the earlier path), with
both objectives.

Run: ``python bench/bench_mpc.py [--repeats 20] [--skip-100] [--first-peer 30 100]`` (from the
repository root, with the root on ``PYTHONPATH``).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import itertools
import math
import statistics
import time
import warnings

import casadi as ca
import numpy as np
import pandas as pd

from core.exodata import Constraint, time_of_use
from core.models import lbnl71t, multizone, two_r_two_c
from core.optimization import Problem

TZ = "America/Chicago"
N, DT = 96, 900.0
START = pd.Timestamp("2017-01-02 06:00", tz="UTC")


def exogenous(model, days: float = 4.0, start: pd.Timestamp = START) -> pd.DataFrame:
    """Synthetic January for every disturbance of ``model`` (15 min, UTC, from ``start``):
    outdoor air 268.15 +- 5 K, irradiance up to 400 W/m2 by day, 100 W on every other input
    from 14:00 to 23:00 UTC, and a ``price`` [$/J] of 0.12 $/kWh, five times that from 18:00
    to 21:00 Chicago time. The optimisation tests solve on the same data."""
    idx = pd.date_range(start, start + pd.Timedelta(days=days), freq="15min")
    t = (idx - idx[0]).total_seconds().to_numpy()
    cols = {}
    for d in model.disturbances:
        if d == "weaTDryBul":
            cols[d] = 268.15 + 5 * np.sin(2 * np.pi * (t / 86400 - 0.4))
        elif d.startswith("weaHGlo"):
            cols[d] = np.clip(400 * np.sin(2 * np.pi * (t / 86400 - 0.3)), 0, None)
        else:
            cols[d] = 100.0 * ((idx.hour >= 14) & (idx.hour < 23))
    ex = pd.DataFrame(cols, index=idx)
    return ex.join(time_of_use(idx, 0.12 / 3.6e6, [(18, 21, 5.0)], TZ))


def band(model, lo=294.15, hi=297.15) -> list[Constraint]:
    out = []
    for z in model.zones:
        out += [Constraint(f"TZon_{z}", "GTE", lo), Constraint(f"TZon_{z}", "LTE", hi)]
    return out


def many_zones(n: int):
    """A row of ``n`` zones, each next to the one before, facing north or south in turn."""
    zones = [f"z{i:03d}" for i in range(n)]
    ext = {z: ("Sou" if i % 2 else "Nor") for i, z in enumerate(zones)}
    return multizone(zones, exterior=ext, adjacency=list(itertools.pairwise(zones)),
                     name=f"{n} zones")  # fmt: skip


def _stats(times: list[float]) -> tuple[float, float, float]:
    return statistics.median(times), min(times), max(times)


def _fmt(times: list[float], unit: float = 1e3) -> str:
    med, lo, hi = _stats(times)
    return f"{med * unit:8.2f} [{lo * unit:.2f}, {hi * unit:.2f}]"


# ours -------------------------------------------------------------------------------------
def zone_case(model, repeats: int, horizon: int = N, arrays: bool = False) -> dict:
    """Build, first solve and ``repeats`` re-solves from successive starts (x0 from the plan).

    arrays: the disturbances handed over on the nodes (a slice of one array per solve, inside
    the timing, as the closed loop hands its forecasts over and as the lean do-mpc peer writes
    its tvp), the prices as a Series; otherwise the forecast frame itself.
    """
    ex = exogenous(model, days=2.0 + horizon * DT / 86400)
    x0 = dict.fromkeys(model.states, 295.0)
    t0 = time.perf_counter()
    problem = Problem(model, "cost", horizon, DT, band(model))
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    sol = problem.solve(x0, ex, start=START)
    first = time.perf_counter() - t0
    D = ex[list(model.disturbances)].to_numpy(dtype=float)  # ex starts at START, 15-min rows
    prices = {"price": ex["price"]}
    times, solver, iters = [], [], []
    for k in range(1, repeats + 1):
        x0 = {s: float(v) for s, v in zip(model.states, sol.values("states")[1], strict=True)}
        start = START + pd.Timedelta(seconds=k * DT)
        t0 = time.perf_counter()
        if arrays:
            sol = problem.solve(x0, D[k : k + horizon + 1], prices=prices, start=start)
        else:
            sol = problem.solve(x0, ex, start=start)
        times.append(time.perf_counter() - t0)
        solver.append(sol.stats["t_solver"])
        iters.append(sol.stats["iterations"])
    return {
        "states": len(model.states),
        "build": build,
        "first": first,
        "times": times,
        "solver": solver,
        "iters": iters,
    }


def first_solve_peer(model) -> dict:
    """The cold first solve by HiGHS's dual simplex (the path before IPM with crossover) and by
    our default path, interleaved in one process: times, objectives and iterations."""
    from core.optimization import highs

    ex = exogenous(model, days=3.0)
    x0 = dict.fromkeys(model.states, 295.0)
    out = {}
    for name, rows in (("dual simplex", 10**12), ("IPM + crossover", highs.IPM_MIN_ROWS)):
        default, highs.IPM_MIN_ROWS = highs.IPM_MIN_ROWS, rows
        try:
            problem = Problem(model, "cost", N, DT, band(model))
            t0 = time.perf_counter()
            sol = problem.solve(x0, ex, start=START)
            out[name] = (time.perf_counter() - t0, sol.objective, sol.stats["iterations"])
        finally:
            highs.IPM_MIN_ROWS = default
    return out


def growth(xs, ys) -> float:
    """Least-squares slope of log(y) against log(x): y ~ x^b."""
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


# do-mpc -----------------------------------------------------------------------------------
def _arrays(model, ex: pd.DataFrame):
    """Disturbances at the nodes, at the next nodes, and the price [$/kWh] (15-min grid)."""
    D = ex[list(model.disturbances)].to_numpy(dtype=float)
    P = ex["price"].to_numpy(dtype=float) * 3.6e6
    return D, np.vstack([D[1:], D[-1:]]), P


def do_mpc_peer(model, ex: pd.DataFrame, x0: dict, setup: str):
    """The single-zone cost problem in do-mpc; ``setup``: ``old``, ``lean`` or ``highs``.

    Returns ``(step, objective)``: ``step(k)`` times one ``make_step`` from start ``k`` steps
    after START [s]; ``objective(k)`` recomputes the plan's cost [$] from do-mpc's trajectories.
    """
    import do_mpc

    ca.GlobalOptions.setNumpyMode(-1)  # do-mpc mixes numpy and casadi; keep its behaviour
    Ad, Bd, E0, E1 = model.discretize_foh(DT)
    _, _, _, C, Dm, F = model.linear()
    ip = model.outputs.index("PTot")
    nx, nu, nd = Ad.shape[0], Bd.shape[1], E0.shape[1]
    m = do_mpc.model.Model("discrete")
    x = m.set_variable("_x", "x", (nx, 1))
    u = m.set_variable("_u", "u", (nu, 1))
    d = m.set_variable("_tvp", "d", (nd, 1))
    dn = m.set_variable("_tvp", "dn", (nd, 1))  # the disturbance at the next node (FOH)
    price = m.set_variable("_tvp", "price")  # [$/kWh]
    m.set_rhs("x", ca.DM(Ad) @ x + ca.DM(Bd) @ u + ca.DM(E0) @ d + ca.DM(E1) @ dn)
    row = slice(ip, ip + 1)
    power = (ca.DM(C[row]) @ x + ca.DM(Dm[row]) @ u + ca.DM(F[row]) @ d) / 1000.0  # [kW]
    m.set_expression("cost", price * power * DT / 3600.0)
    m.setup()
    mpc = do_mpc.controller.MPC(m)
    mpc.settings.n_horizon = N
    mpc.settings.t_step = DT
    mpc.settings.store_full_solution = False
    opts = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": 0}
    if setup != "old":
        mpc.settings.store_lagr_multiplier = False
        mpc.settings.store_solver_stats = []
        opts["ipopt.warm_start_init_point"] = "yes"
    mpc.settings.nlpsol_opts = opts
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
    D, Dn, P = _arrays(model, ex)

    def tvp_old(t_now):  # the bench's old function: pandas reindex and a loop per call
        t = START + pd.Timedelta(seconds=float(np.asarray(t_now).ravel()[0]))
        idx = pd.date_range(t, periods=N + 2, freq="15min")
        dv = ex[cols].reindex(idx).to_numpy()
        pv = ex["price"].reindex(idx).to_numpy() * 3.6e6
        for k in range(N + 1):
            template["_tvp", k, "d"] = dv[k]
            template["_tvp", k, "dn"] = dv[k + 1]
            template["_tvp", k, "price"] = pv[k]
        return template

    def tvp_lean(t_now):  # numpy slices written as one vector (layout: d, dn, price per step)
        k0 = round(float(np.asarray(t_now).ravel()[0]) / DT)
        block = np.hstack([D[k0 : k0 + N + 1], Dn[k0 : k0 + N + 1], P[k0 : k0 + N + 1, None]])
        template.master = ca.DM(block.ravel())
        return template

    tvp = tvp_old if setup == "old" else tvp_lean
    mpc.set_tvp_fun(tvp)
    mpc.setup()
    if setup == "highs":  # do-mpc's own NLP (it is an LP) to casadi's HiGHS
        mpc.S = ca.qpsol("S", "highs", mpc.nlp, {"highs": {"output_flag": False},
                                                  "error_on_fail": False})  # fmt: skip
    lean = np.asarray(tvp_lean(0.0).master).ravel()
    old = np.asarray(tvp_old(0.0).master).ravel()
    assert np.allclose(lean, old), "the lean tvp must write what the old one writes"
    xv = np.array([x0[s] for s in model.states]).reshape(-1, 1)
    mpc.x0 = xv
    mpc.set_initial_guess()

    def step(k: int) -> float:
        mpc.t0 = k * DT
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):
            mpc.make_step(xv)
        return time.perf_counter() - t0

    def objective(k: int) -> float:
        step(k)
        tv = tvp_lean(k * DT)
        cost = 0.0
        for j in range(N):
            xj = np.asarray(mpc.opt_x_num["_x", j, 0]).ravel()
            uj = np.asarray(mpc.opt_x_num["_u", j, 0]).ravel()
            dj = np.asarray(tv["_tvp", j, "d"]).ravel()
            pj = float(C[ip] @ xj + Dm[ip] @ uj + F[ip] @ dj) / 1000.0
            cost += float(tv["_tvp", j, "price"]) * pj * DT / 3600.0
        return cost

    return step, objective


def peers(repeats: int) -> dict:
    model = two_r_two_c(zone="zon", heater="signal")
    ex = exogenous(model)
    x0 = dict.fromkeys(model.states, 295.0)
    problem = Problem(model, "cost", N, DT, band(model))
    ours0 = problem.solve(x0, ex, start=START)
    setups = ("old", "lean", "highs")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        made = {s: do_mpc_peer(model, ex, x0, s) for s in setups}
    objectives = {s: made[s][1](0) for s in setups}
    times = {s: [] for s in ("ours", *setups)}
    for k in range(1, repeats + 1):  # interleaved: one solve of each per round
        t0 = time.perf_counter()
        sol = problem.solve(x0, ex, start=START + pd.Timedelta(seconds=k * DT))
        # the first move as our closed loop reads it (an array; the frames stay unbuilt), as
        # do-mpc's make_step returns it
        float(sol.values("controls")[0, 0])
        times["ours"].append(time.perf_counter() - t0)
        for s in setups:
            times[s].append(made[s][0](k))
    return {"times": times, "objectives": objectives, "ours": ours0.objective}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--skip-100", action="store_true", help="leave out the 100-zone case")
    ap.add_argument("--first-peer", type=int, nargs="*", default=[30],
                    help="zone counts whose cold first solve is also timed by the dual simplex "
                    "(100 takes about a minute more)")  # fmt: skip
    args = ap.parse_args()
    r = args.repeats
    cases = [
        ("1 zone (2R2C)", 1, two_r_two_c(zone="zon", heater="signal"), r),
        ("  node arrays", "1 arrays", two_r_two_c(zone="zon", heater="signal"), r),
        ("3 zones (lbnl71t)", 3, lbnl71t(), r),
        ("  node arrays", "3 arrays", lbnl71t(), r),
        ("30 zones", 30, many_zones(30), max(5, r // 2)),
    ]
    if not args.skip_100:
        cases.append(("100 zones", 100, many_zones(100), max(3, r // 4)))
    print(f"MPC re-solve, cost problem, {N} steps of {DT:g} s (HiGHS, hot-started, shifted "
          "basis); median [min, max] over re-solves from successive starts")  # fmt: skip
    print(f"{'case':18s} {'states':>6s} {'build s':>8s} {'first s':>8s} "
          f"{'re-solve ms':>26s} {'HiGHS ms':>10s} {'iters':>6s}")  # fmt: skip
    table = {}
    for label, zones, model, reps in cases:
        res = zone_case(model, reps, arrays=isinstance(zones, str))
        table[zones] = res
        print(f"{label:18s} {res['states']:6d} {res['build']:8.3f} {res['first']:8.2f} "
              f"{_fmt(res['times']):>26s} {statistics.median(res['solver']) * 1e3:10.2f} "
              f"{statistics.median(res['iters']):6.0f}")  # fmt: skip
    zs = [z for z in table if isinstance(z, int) and z >= 3]
    if len(zs) >= 2:
        med = [statistics.median(table[z]["times"]) for z in zs]
        builds = [table[z]["build"] for z in zs]
        print(f"growth with zones ({', '.join(map(str, zs))}): re-solve ~ zones^"
              f"{growth(zs, med):.2f}, build ~ zones^{growth(zs, builds):.2f}")  # fmt: skip
    for zones in args.first_peer:
        fp = first_solve_peer(many_zones(zones))
        (ts, fs, its), (ti, fi, iti) = fp["dual simplex"], fp["IPM + crossover"]
        print(f"first solve, {zones} zones: dual simplex {ts:.2f} s ({its} iterations), IPM + "
              f"crossover {ti:.2f} s ({iti}): {ts / ti:.1f}x; objectives {fs:.9f} and {fi:.9f} "
              f"(relative difference {abs(fs - fi) / abs(fs):.1e})")  # fmt: skip
    horizons = (48, 96, 192)
    hres = [zone_case(lbnl71t(), r, horizon=h) for h in horizons]
    hmed = [statistics.median(h["times"]) for h in hres]
    print("growth with horizon (3 zones, N = 48, 96, 192): re-solve ~ N^"
          f"{growth(horizons, hmed):.2f} ({', '.join(f'{t * 1e3:.2f}' for t in hmed)} ms)")

    print()
    pr = peers(r)
    t = pr["times"]
    print(f"1 zone against do-mpc, interleaved, {r} rounds; median [min, max] ms")
    names = {
        "ours": "MPC Studio (HiGHS, hot)",
        "old": "do-mpc old setup (IPOPT)",
        "lean": "do-mpc lean (IPOPT, warm)",
        "highs": "do-mpc + casadi HiGHS",
    }
    for key, name in names.items():
        obj = pr["ours"] if key == "ours" else pr["objectives"][key]
        print(f"  {name:28s} {_fmt(t[key]):>26s}   objective {obj:.6f} $")
    m = {k: statistics.median(v) for k, v in t.items()}
    ratio = {k: m[k] / m["ours"] for k in ("old", "lean", "highs")}
    print(f"  ratio do-mpc old / ours   {ratio['old']:6.1f}x")
    print(f"  ratio do-mpc lean / ours  {ratio['lean']:6.1f}x  (aim >= 7x)")
    print(f"  ratio do-mpc HiGHS / ours {ratio['highs']:6.1f}x  (aim >= 4x)")
    print()
    print("aims (issue 15):")

    def aim(text: str, value: float, limit: float, unit: str, scale: float = 1.0) -> None:
        ok = "met" if value <= limit else "NOT met"
        print(f"  {text:36s} {value * scale:9.3f} {unit} (aim <= {limit * scale:g} {unit}): {ok}")

    aim("1 zone re-solve, forecast frame", statistics.median(table[1]["times"]), 1.5e-3, "ms", 1e3)
    aim("1 zone re-solve, node arrays", statistics.median(table["1 arrays"]["times"]), 1.5e-3,
        "ms", 1e3)  # fmt: skip
    aim("3 zones re-solve, forecast frame", statistics.median(table[3]["times"]), 4e-3, "ms", 1e3)
    aim("3 zones re-solve, node arrays", statistics.median(table["3 arrays"]["times"]), 4e-3,
        "ms", 1e3)  # fmt: skip
    aim("30 zones re-solve", statistics.median(table[30]["times"]), 0.1, "s")
    aim("30 zones build", table[30]["build"], 1.0, "s")
    if 100 in table:
        aim("100 zones re-solve", statistics.median(table[100]["times"]), 1.0, "s")
        aim("100 zones build", table[100]["build"], 5.0, "s")
    for key, limit in (("lean", 7.0), ("highs", 4.0)):
        ok = "met" if ratio[key] >= limit else "NOT met"
        print(f"  {'ratio to do-mpc ' + key:36s} {ratio[key]:9.1f} x  (aim >= {limit:g} x): {ok}")
    if not all(math.isfinite(v) for v in m.values()):
        raise SystemExit("a timing is not finite")


if __name__ == "__main__":
    main()
