"""First-order hold: disturbances linear between samples, controls held, in the exact
discretisation, checked against an independent ODE solution and the zero-order hold."""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from core.control.plant import ModelSystem
from core.models import KalmanFilter, lbnl71t, one_r_one_c, simulate


def _inputs(model, n: int, step: str, seed: int = 0):
    idx = pd.date_range("2026-01-01", periods=n, freq=step, tz="UTC")
    rng = np.random.default_rng(seed)
    t = (idx - idx[0]).total_seconds().to_numpy()
    ex = pd.DataFrame(index=idx)
    for d in model.disturbances:
        if d == "weaTDryBul":
            ex[d] = 268.0 + 6 * np.sin(2 * np.pi * t / 86400) + rng.normal(0, 1.0, n)
        elif d.startswith("weaHGlo"):
            ex[d] = np.clip(500 * np.sin(2 * np.pi * (t - 21600) / 86400), 0, None)
        else:
            ex[d] = rng.uniform(0, 300, n)
    u = pd.DataFrame(rng.uniform(0, 1, (n, len(model.controls))), index=idx,
                     columns=list(model.controls))
    return ex, u


def _ode_reference(model, ex, u, x0):
    """scipy solve_ivp (Radau, rtol 1e-10) interval by interval, d interpolated linearly."""
    A, B, E, *_ = model.linear()
    t = (ex.index - ex.index[0]).total_seconds().to_numpy()
    D = ex[list(model.disturbances)].to_numpy()
    U = u[list(model.controls)].to_numpy()

    x = np.asarray(x0, float)
    out = [x]
    for k in range(len(t) - 1):
        uk, dk, slope = U[k], D[k], (D[k + 1] - D[k]) / (t[k + 1] - t[k])

        def rhs(s, x, uk=uk, dk=dk, slope=slope, t0=t[k]):
            return A @ x + B @ uk + E @ (dk + (s - t0) * slope)

        sol = solve_ivp(rhs, (t[k], t[k + 1]), x, method="Radau", jac=A, rtol=1e-10, atol=1e-9)
        x = sol.y[:, -1]
        out.append(x)
    return np.array(out)


def test_foh_simulation_matches_an_independent_ode_solution():
    m = lbnl71t()
    ex, u = _inputs(m, 13, "1h")
    x0 = np.full(len(m.states), 291.0)
    out = simulate(m, ex, u, x0=x0)
    ref = _ode_reference(m, ex, u, x0)
    # the discretisation is exact for these inputs; what remains is the ODE solver's tolerance
    # (rtol 1e-10 on ~300 K gives ~3e-8 K per step) and expm's rounding: 1e-6 K is ample
    np.testing.assert_allclose(out[list(m.states)].to_numpy(), ref, atol=1e-6)


def test_foh_reduces_to_zoh_and_matches_the_augmented_matrix():
    m = lbnl71t()
    dt = 3600.0
    Ad, Bd, E0, E1 = m.discretize_foh(dt)
    A, B, E, *_ = m.linear()
    n, nu, nd = A.shape[0], B.shape[1], E.shape[1]
    # second method: the (x, u, d, slope) augmented exponential written out in full
    M = np.zeros((n + nu + 2 * nd,) * 2)
    M[:n, :n], M[:n, n : n + nu], M[:n, n + nu : n + nu + nd] = A * dt, B * dt, E * dt
    M[n + nu : n + nu + nd, n + nu + nd :] = np.eye(nd)
    eM = expm(M)
    np.testing.assert_allclose(Ad, eM[:n, :n], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(Bd, eM[:n, n : n + nu], rtol=1e-9, atol=1e-12)
    G_d, G_s = eM[:n, n + nu : n + nu + nd], eM[:n, n + nu + nd :]
    np.testing.assert_allclose(E1, G_s, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(E0, G_d - G_s, rtol=1e-9, atol=1e-12)
    Adz, _, Edz = m.discretize(dt)
    np.testing.assert_allclose(Edz, E0 + E1, rtol=1e-12)
    np.testing.assert_allclose(Adz, Ad)


def test_fine_grids_unchanged_coarse_foh_equals_fine_interpolated_zoh():
    m = one_r_one_c(heater="heat")
    ex, u = _inputs(m, 25, "1h", seed=3)
    coarse = simulate(m, ex, u, x0=290.0)
    # the same inputs on a 10 s grid (weather interpolated, heat held) with ZOH and FOH
    fine_idx = pd.date_range(ex.index[0], ex.index[-1], freq="10s")
    ex_f = ex.reindex(ex.index.union(fine_idx)).interpolate("time").loc[fine_idx]
    u_f = u.reindex(fine_idx, method="ffill")
    fine = simulate(m, ex_f, u_f, x0=290.0)
    Ad, Bd, Ed = m.discretize(10.0)
    x, X = 290.0, []
    Uf, Df = u_f.to_numpy(), ex_f[list(m.disturbances)].to_numpy()
    for k in range(len(fine_idx)):
        X.append(x)
        if k + 1 < len(fine_idx):
            x = (Ad @ [x] + Bd @ Uf[k] + Ed @ Df[k])[0]
    zoh_fine = pd.Series(X, index=fine_idx).loc[ex.index]
    np.testing.assert_allclose(fine["TZon_zon"].loc[ex.index], coarse["TZon_zon"], atol=1e-8)
    # ZOH error on a 10 s grid is O(dt * slope) ~ 10 s * 2e-4 K/s / 2 = 1e-3 K at most
    np.testing.assert_allclose(zoh_fine, coarse["TZon_zon"], atol=2e-3)


def test_plant_and_kalman_use_the_same_hold():
    m = lbnl71t()
    ex, u = _inputs(m, 7, "1h", seed=5)
    x0 = np.full(len(m.states), 292.0)
    ref = simulate(m, ex, u, x0=x0)
    plant = ModelSystem(m, x0=x0, output_step=1800.0)
    plant.reset(ex.index[0])
    got = plant.advance(ex.index[-1], ex, u)
    np.testing.assert_allclose(
        got.loc[ex.index[1:], list(m.states)].to_numpy(),
        ref.loc[ex.index[1:], list(m.states)].to_numpy(), atol=1e-8)
    kf = KalmanFilter(m, 3600.0, q=0.0, r=1.0, p0=0.0)
    kf.reset(x0)
    D = ex[list(m.disturbances)].to_numpy()
    U = u[list(m.controls)].to_numpy()
    kf.update(np.full(len(kf.outputs), np.nan), U[0], D[0])
    for k in range(1, len(ex)):
        x = kf.update(np.full(len(kf.outputs), np.nan), U[k - 1], D[k - 1], D[k])
    np.testing.assert_allclose(x, ref.iloc[-1][list(m.states)].to_numpy(), atol=1e-8)
