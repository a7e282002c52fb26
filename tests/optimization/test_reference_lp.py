"""The fast numeric LP against an independent reference on the benchmark cases.

The reference is written out here from the model's first-order-hold matrices, one row at a time,
in plain units (states in K, controls in their base units, no scaling, no offsets, no slacks),
and solved by scipy's ``linprog`` (HiGHS) from scratch. The problem's objective must agree
within 1e-6 relative: both are LP optima of the same problem, and HiGHS's optimality tolerance
(1e-7 on the scaled problem) leaves a relative error of order 1e-8 on these costs.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest
import scipy.sparse as sp
from scipy.optimize import linprog

from core.exodata import Constraint
from core.models import lbnl71t, multizone, two_r_two_c
from core.optimization import Problem, highs

N, DT = 96, 900.0
START = pd.Timestamp("2017-01-02 06:00", tz="UTC")
LO, HI = 294.15, 297.15


def _row_of_zones(n):
    zones = [f"z{i:02d}" for i in range(n)]
    ext = {z: ("Sou" if i % 2 else "Nor") for i, z in enumerate(zones)}
    return multizone(zones, exterior=ext, adjacency=list(itertools.pairwise(zones)))


def _band(model):
    return [c for z in model.zones for c in
            (Constraint(f"TZon_{z}", "GTE", LO), Constraint(f"TZon_{z}", "LTE", HI))]  # fmt: skip


def reference_cost(model, ex, start, x0, hold="foh") -> float:
    """The cost optimum [$] of the benchmark problem, written out row by row."""
    if hold == "foh":
        Ad, Bd, E0, E1 = model.discretize_foh(DT)
    else:  # zero-order hold of the disturbances, for comparison only
        Ad, Bd, E0 = model.discretize(DT)
        E1 = np.zeros_like(E0)
    _, _, _, C, Dm, F = model.linear()
    ip = list(model.outputs).index("PTot")
    nx, nu = Bd.shape
    k0 = ex.index.get_loc(start)
    D = ex[list(model.disturbances)].to_numpy()[k0 : k0 + N + 1]
    price = ex["price"].to_numpy()[k0 : k0 + N]  # held over each interval [$/J]
    nX = nx * (N + 1)
    n = nX + nu * N

    def xi(k, i):
        return k * nx + i

    def ui(k, j):
        return nX + k * nu + j

    c = np.zeros(n)
    const = 0.0
    for k in range(N):  # cost = sum price_k (C x_k + D u_k + F d_k) dt
        for i in range(nx):
            c[xi(k, i)] += price[k] * C[ip, i] * DT
        for j in range(nu):
            c[ui(k, j)] += price[k] * Dm[ip, j] * DT
        const += price[k] * float(F[ip] @ D[k]) * DT
    A = sp.lil_matrix((nx * N + nx, n))
    b = np.zeros(nx * N + nx)
    for k in range(N):
        for i in range(nx):
            r = k * nx + i
            A[r, xi(k + 1, i)] = 1.0
            for q in range(nx):
                A[r, xi(k, q)] -= Ad[i, q]
            for j in range(nu):
                A[r, ui(k, j)] -= Bd[i, j]
            b[r] = E0[i] @ D[k] + E1[i] @ D[k + 1]
    for i, s in enumerate(model.states):  # initial state
        A[nx * N + i, xi(0, i)] = 1.0
        b[nx * N + i] = x0[s]
    bounds = [(None, None)] * nX + [model.control_bounds[u] for u in model.controls] * N
    for z in model.zones:
        i = list(model.states).index(f"TZon_{z}")
        for k in range(1, N + 1):
            bounds[xi(k, i)] = (LO, HI)
    # the costs per J are ~1e-8 $: scaled to order 1, or HiGHS's dual tolerance (1e-7,
    # absolute) would stop short of the optimum by ~1e-6 relative
    scale = 1.0 / np.abs(c).max()
    opts = {"primal_feasibility_tolerance": 1e-9, "dual_feasibility_tolerance": 1e-9}
    res = linprog(c * scale, A_eq=A.tocsr(), b_eq=b, bounds=bounds, method="highs", options=opts)
    assert res.status == 0, res.message
    return float(c @ res.x + const)


CASES = {
    "1 zone": lambda: two_r_two_c(zone="zon", heater="signal"),
    "3 zones": lbnl71t,
    "10 zones": lambda: _row_of_zones(10),  # large enough for the IPM first solve
}


# 1e-6 on the benchmark's 1- and 3-zone cases. On 10 zones both solvers stop at vertices whose
# costs differ by 2.3e-6: the simplex's basic solution carries ~6e-9 K of round-off per
# dynamics row (measured), ~1e-7 K after 96 steps, and the heavy zone masses price each
# kelvin-node of the band at ~1 $/K, so 1e-5 bounds what the arithmetic can promise there.
TOL = {"1 zone": 1e-6, "3 zones": 1e-6, "10 zones": 1e-5}


@pytest.mark.parametrize("case", list(CASES))
def test_receding_horizon_objectives_match_the_reference(case, january_exogenous):
    model = CASES[case]()
    ex = january_exogenous(model, START, 3.0)
    problem = Problem(model, "cost", N, DT, _band(model))
    x0 = dict.fromkeys(model.states, 295.0)
    for k in range(4):  # a first solve, then hot-started re-solves one step later each
        start = START + pd.Timedelta(seconds=k * DT)
        sol = problem.solve(x0, ex, start=start)
        ref = reference_cost(model, ex, start, x0)
        assert sol.objective == pytest.approx(ref, rel=TOL[case])
        assert sol.terms["cost"] == pytest.approx(sol.objective, rel=1e-12)
        x0 = {s: float(sol.states[s].iloc[1]) for s in model.states}
        if k == 0:
            first = sol.stats["iterations"]
    if case == "10 zones":  # the first solve ran the IPM with crossover (~20 iterations; the
        assert problem._hard.solver.m >= highs.IPM_MIN_ROWS  # dual simplex takes ~2,500)
        assert first < 100


def test_first_order_hold_matches_an_ode_with_linear_disturbances():
    """``discretize_foh`` against scipy's ODE solver with the inputs of its definition."""
    from scipy.integrate import solve_ivp

    model = lbnl71t()
    A, B, E, *_ = model.linear()
    Ad, Bd, E0, E1 = model.discretize_foh(DT)
    rng = np.random.default_rng(3)
    x, u = 290 + rng.random(A.shape[0]), rng.random(B.shape[1])
    d0, d1 = 270 + 50 * rng.random(E.shape[1]), 270 + 50 * rng.random(E.shape[1])

    def rhs(t, y):
        return A @ y + B @ u + E @ (d0 + (d1 - d0) * t / DT)

    ode = solve_ivp(rhs, (0, DT), x, rtol=1e-11, atol=1e-9, method="LSODA").y[:, -1]
    np.testing.assert_allclose(Ad @ x + Bd @ u + E0 @ d0 + E1 @ d1, ode, atol=1e-6)  # [K]


def test_solution_frames_are_lazy_and_pickle(january_exogenous):
    import pickle

    model = two_r_two_c(zone="zon", heater="signal")
    ex = january_exogenous(model, START, 3.0)
    sol = Problem(model, "cost", 8, DT, _band(model)).solve(dict.fromkeys(model.states, 295.0), ex)
    assert "_frames" not in sol.__dict__  # nothing built by the solve itself
    back = pickle.loads(pickle.dumps(sol))
    assert back.objective == sol.objective and back.terms == sol.terms
    pd.testing.assert_frame_equal(back.states, sol.states)
    pd.testing.assert_frame_equal(back.controls, sol.controls)
    assert back.replace(softened=True).softened and not back.softened
