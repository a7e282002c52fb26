"""casadi's structure-exploiting QP solver HPIPM against our hot-started HiGHS, on the same LP.

The cost problem of ``bench_mpc.py`` (24 h at 15 min, hard comfort band) for 1, 3 and 30 zones:
our ``Problem`` records the LP it hands HiGHS at each of ``--repeats`` re-solves from
successive starts (costs, column and row bounds); the same LP is then permuted to HPIPM's stage
order (``[x0 u0 x1 u1 ... xN]``, rows ``[gap0 lincon0 gap1 ...]`` with the dynamics rows scaled
so that ``x_k+1`` has coefficient -1) and solved by ``casadi.conic("hpipm")`` with the horizon
structure given (``N``, ``nx``, ``nu``, ``ng``). HPIPM is an interior point method: it cannot
start from the last basis, so every solve is cold. Printed per case and tolerance: median
times, HPIPM's iterations and status, and the largest relative difference of the objective
``c'w`` from HiGHS's (the aim is 1e-6).

Run: ``python bench/bench_hpipm.py [--repeats 10] [--zones 1 3 30] [--tol 1e-6 1e-8]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import bench_mpc as bm  # beside this script (its directory is on the path when run)
import casadi as ca
import numpy as np
import pandas as pd
import scipy.sparse as sp

from core.models import lbnl71t, two_r_two_c
from core.optimization import Problem
from core.optimization.highs import HighsLP


def recorded(model, repeats: int):
    """Our problem, the LPs handed to HiGHS (c, col_lo, col_hi, row_lo, row_hi) and HiGHS's
    hot re-solve times [s]."""
    ex = bm.exogenous(model, days=3.0)
    problem = Problem(model, "cost", bm.N, bm.DT, bm.band(model))
    calls, times = [], []
    call = HighsLP.__call__

    def record(self, *args, shift=None):
        calls.append([np.array(a, dtype=float) for a in args])
        return call(self, *args, shift=shift)

    HighsLP.__call__ = record
    try:
        x0 = dict.fromkeys(model.states, 295.0)
        sol = problem.solve(x0, ex, start=bm.START)
        for k in range(1, repeats + 1):
            x0 = dict(zip(model.states, sol.values("states")[1].tolist(), strict=True))
            sol = problem.solve(x0, ex, start=bm.START + pd.Timedelta(seconds=bm.DT * k))
            times.append(sol.stats["t_wall"])
    finally:
        HighsLP.__call__ = call
    return problem, calls, times


def staged(problem):
    """HPIPM's ordering of the LP: (A, column order, row order, row scale, ng per stage)."""
    comp, N = problem._hard, problem.N
    lp = comp.solver
    a = lp._h.getLp().a_matrix_
    A = sp.csc_matrix((np.array(a.value_), np.array(a.index_), np.array(a.start_)),
                      shape=(lp.m, lp.n)).tocsr()  # fmt: skip
    nx, nu = len(problem.model.states), len(problem.model.controls)
    if lp.n != nx * (N + 1) + nu * N:
        raise SystemExit("the LP has slack columns; HPIPM's stages hold states and controls only")
    cols = []
    for k in range(N + 1):
        cols += range(k * nx, (k + 1) * nx)
        if k < N:
            cols += range(nx * (N + 1) + k * nu, nx * (N + 1) + (k + 1) * nu)
    bands, at = [], 0
    for g in comp.groups:
        if g.kind != "dynamics":
            bands += [(node, at + i) for i, node in enumerate(g.nodes)]
        at += g.expr.n
    rows, scale, ng = [], [], [0] * (N + 1)
    for k in range(N + 1):
        if k < N:
            for i in range(nx):
                r = k * nx + i
                rows.append(r)
                scale.append(-1.0 / A[r, (k + 1) * nx + i])
        for node, r in bands:
            if node == k:
                rows.append(r)
                scale.append(1.0)
                ng[k] += 1
    rows, scale = np.array(rows), np.array(scale)
    A2 = (sp.diags(scale) @ A[rows][:, np.array(cols)]).tocsc()
    return A2, np.array(cols), rows, scale, ng, nx, nu


def hpipm_case(problem, calls, tol: float):
    A2, cols, rows, scale, ng, nx, nu = staged(problem)
    N = problem.N
    opts = {"N": N, "nx": [nx] * (N + 1), "nu": [nu] * N + [0], "ng": ng,
            "hpipm": {"iter_max": 200, "res_g_max": tol, "res_b_max": tol, "res_d_max": tol,
                      "res_m_max": tol},
            "error_on_fail": False}  # fmt: skip
    a = ca.Sparsity(A2.shape[0], A2.shape[1], A2.indptr.tolist(), A2.indices.tolist())
    h = ca.Sparsity(A2.shape[1], A2.shape[1])
    solver = ca.conic("hpipm", "hpipm", {"a": a, "h": h}, opts)
    ref = HighsLP(_matrix(problem))
    times, rel, iters, status = [], [], [], set()
    for c, cl, cu, rl, ru in calls[1:]:
        lo, hi = rl[rows] * scale, ru[rows] * scale
        t0 = time.perf_counter()
        res = solver(h=ca.DM(h), g=c[cols], a=ca.DM(a, A2.data), lba=np.minimum(lo, hi),
                     uba=np.maximum(lo, hi), lbx=cl[cols], ubx=cu[cols])  # fmt: skip
        times.append(time.perf_counter() - t0)
        st = solver.stats()
        iters.append(int(st.get("iter_count", -1)))
        status.add(str(st.get("return_status", "")))
        f = ref(c, cl, cu, rl, ru)["f"]
        rel.append(abs(float(res["cost"]) - f) / max(abs(f), 1e-12))
    return times, iters, status, max(rel)


def _matrix(problem):
    lp = problem._hard.solver
    a = lp._h.getLp().a_matrix_
    return sp.csc_matrix((np.array(a.value_), np.array(a.index_), np.array(a.start_)),
                         shape=(lp.m, lp.n))  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=10)
    ap.add_argument("--zones", type=int, nargs="*", default=[1, 3, 30])
    ap.add_argument("--tol", type=float, nargs="*", default=[1e-6, 1e-8])
    args = ap.parse_args()
    models = {1: two_r_two_c(zone="zon", heater="signal"), 3: lbnl71t()}
    print("re-solves from successive starts; median [min, max] ms")
    for zones in args.zones:
        model = models.get(zones) or bm.many_zones(zones)
        problem, calls, highs_t = recorded(model, args.repeats)
        print(f"{zones:3d} zones  HiGHS hot {bm._fmt(highs_t)}")
        for tol in args.tol:
            t, iters, status, rel = hpipm_case(problem, calls, tol)
            print(f"           HPIPM tol {tol:.0e} {bm._fmt(t)}  iterations "
                  f"{statistics.median(iters):.0f}, status {sorted(status)}, objective off by "
                  f"{rel:.1e} relative; ratio HPIPM / HiGHS "
                  f"{statistics.median(t) / statistics.median(highs_t):.1f}")  # fmt: skip


if __name__ == "__main__":
    main()
