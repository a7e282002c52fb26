"""A nonlinear Modelica model (a room heated by a heat pump whose COP falls as the room warms:
``COP = cop0 (1 - (T - 20 degC) / dTCop)``, 3.5 at 20 degC, 0.15 less per kelvin)
through estimation, state estimation and IPOPT MPC, against independent answers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from core.exodata import Constraint
from core.models import estimate, simulate, validate
from core.models.modelica_model import modelica_model
from core.models.nonlinear import ExtendedKalmanFilter
from core.optimization import solve
from core.optimization.nlp import NLPProblem

MO = Path(__file__).resolve().parents[1] / "data" / "modelica" / "heat_pump.mo"
T_MIN = 294.15


@pytest.fixture(scope="module")
def hp():
    return modelica_model(MO)


def _outdoor(t_s):  # [K] a slow cosine, linear between the hourly samples in the model
    return 273.15 + 5.0 * np.cos(2 * np.pi * t_s / 86400.0)


def _exo(hours: int, step_s: float = 3600.0) -> pd.DataFrame:
    n = int(hours * 3600 / step_s) + 1
    idx = pd.date_range("2026-01-05", periods=n, freq=f"{int(step_s)}s", tz="UTC")
    return pd.DataFrame({"weaTDryBul": _outdoor(np.arange(n) * step_s)}, index=idx)


def _rhs(model, u, t_out):
    p = model.parameters["Value"]

    def f(t, x):
        cop = p["cop0"] * (1.0 - (x[0] - 293.15) / p["dTCop"])
        return [((t_out(t) - x[0]) / p["R_z1"] + cop * p["PMax_z1"] * u) / p["C_z1"]]

    return f


def _hour(model, x0, u, t0, exo):
    """The room temperature one hour after ``t0`` [s] under ``u``, by scipy's DOP853 (tight
    tolerances) with the outdoor temperature linear over the hour as the model sees it."""
    a, b = exo["weaTDryBul"].iloc[int(t0 // 3600)], exo["weaTDryBul"].iloc[int(t0 // 3600) + 1]
    sol = solve_ivp(_rhs(model, u, lambda t: a + (b - a) * t / 3600.0), (0, 3600.0), [x0],
                    method="DOP853", rtol=1e-12, atol=1e-12)  # fmt: skip
    return float(sol.y[0, -1])


def test_the_model_is_detected_nonlinear(hp):
    assert not hp.is_linear and hp.path == "nlp"
    assert hp.outputs == ("TZon_z1", "PHea_z1", "PTot")
    assert hp.control_bounds == {"conHea_z1": (0.0, 1.0)}
    with pytest.raises(Exception, match="nonlinear"):
        hp.linear()


def test_simulation_matches_an_independent_integrator(hp):
    exo = _exo(6)
    u = pd.DataFrame({"conHea_z1": [0.2, 0.9, 0.5, 0.0, 1.0, 0.3, 0.3]}, index=exo.index)
    sim = simulate(hp, exo, u, T_MIN)
    x = T_MIN
    for k in range(6):
        x = _hour(hp, x, u["conHea_z1"].iloc[k], 3600.0 * k, exo)
        # RK4 with h <= 0.2 tau: per sub-step at most (0.2)^5/120 = 2.7e-6 of the distance to
        # equilibrium (~30 K here): 12 sub-steps stay under 1e-3 K
        assert sim["TZon_z1"].iloc[k + 1] == pytest.approx(x, abs=1e-3)


def test_ipopt_mpc_equals_the_hand_derived_optimum(hp):
    """Minimum energy with T >= T_MIN from T_MIN: the COP falls and the losses grow with T, so
    the optimum holds the room on the bound; each hour's signal is then the root of
    T(1 h) = T_MIN (brentq on an independent integrator)."""
    exo = _exo(6)
    start = exo.index[0]
    cons = [Constraint("TZon_z1", "GTE", T_MIN)]
    sol = solve(hp, start, start + pd.Timedelta("4h"), 3600.0, exo, cons, kind="energy",
                x0={"TZon_z1": T_MIN})  # fmt: skip
    assert sol.stats["path"] == "nlp" and sol.stats["success"]
    # 16 RK4 sub-steps an hour (h/tau ~ 0.02): the discretisation error is below 1e-9 K
    sol = NLPProblem(hp, "energy", 4, 3600.0, cons, n_sub=16).solve({"TZon_z1": T_MIN}, exo)
    hand = [brentq(lambda u, k=k: _hour(hp, T_MIN, u, 3600.0 * k, exo) - T_MIN, 0.0, 1.0,
                   xtol=1e-12) for k in range(4)]  # fmt: skip
    pmax = hp.parameters.at["PMax_z1", "Value"]
    np.testing.assert_allclose(sol.controls["conHea_z1"].to_numpy(), hand, atol=1e-4)
    assert sol.objective == pytest.approx(sum(hand) * pmax * 3600.0, rel=2e-4)


def _hour_vec(model, x0, u, k, exo, n=100):
    """:func:`_hour` for arrays of starts and signals at once: plain RK4 with 100 steps of 36 s
    (h/tau ~ 0.004: error ~1e-14 relative), the outdoor temperature linear over the hour."""
    p = {k: float(v) for k, v in model.parameters["Value"].items()}
    cop0, dtc, r, c, q = p["cop0"], p["dTCop"], p["R_z1"], p["C_z1"], p["PMax_z1"] * u
    a, b = float(exo["weaTDryBul"].iloc[k]), float(exo["weaTDryBul"].iloc[k + 1])
    h = 3600.0 / n

    def f(t, x):
        return ((a + (b - a) * t / 3600.0 - x) / r + cop0 * (1.0 - (x - 293.15) / dtc) * q) / c

    x = np.asarray(x0, dtype=float)
    for i in range(n):
        t = i * h
        k1 = f(t, x)
        k2 = f(t + h / 2, x + h / 2 * k1)
        k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_ipopt_mpc_equals_a_brute_force_search(hp):
    """Two hours, a cheap first hour and an upper bound: preheating pays up to the bound.
    Brute force: every first-hour signal on a grid of 2001, the cheapest second-hour signal
    that keeps the room above the bound (bisection); the NLP optimum is no worse than the
    best grid point and within the grid's resolution of it."""
    exo = _exo(3)
    exo["price"] = [1e-7, 5e-7, 5e-7, 5e-7]
    cons = [Constraint("TZon_z1", "GTE", T_MIN), Constraint("TZon_z1", "LTE", T_MIN + 2.0)]
    sol = NLPProblem(hp, "cost", 2, 3600.0, cons, n_sub=16).solve({"TZon_z1": T_MIN}, exo)
    pmax = hp.parameters.at["PMax_z1", "Value"]
    u0 = np.linspace(0.0, 1.0, 2001)
    x1 = _hour_vec(hp, np.full(u0.size, T_MIN), u0, 0, exo)
    ok = (x1 >= T_MIN - 1e-9) & (x1 <= T_MIN + 2.0)
    lo, hi = np.zeros(u0.size), np.ones(u0.size)
    for _ in range(50):  # x2 rises with u1: the least u1 with x2 >= T_MIN
        mid = 0.5 * (lo + hi)
        up = _hour_vec(hp, x1, mid, 1, exo) >= T_MIN
        hi, lo = np.where(up, mid, hi), np.where(up, lo, mid)
    x2 = _hour_vec(hp, x1, hi, 1, exo)
    ok &= x2 <= T_MIN + 2.0
    cost = pmax * 3600.0 * (1e-7 * u0 + 5e-7 * hi)
    best = cost[ok].min()
    assert sol.objective <= best * (1 + 1e-6)
    assert sol.objective >= best * (1 - 1e-3)  # the grid's step in u0 is 5e-4
    assert sol.controls["conHea_z1"].iloc[0] > sol.controls["conHea_z1"].iloc[1]  # preheats
    assert sol.states["TZon_z1"].iloc[1] == pytest.approx(T_MIN + 2.0, abs=1e-5)


def test_estimation_recovers_the_parameters_and_the_ekf_tracks(hp):
    truth = hp.with_parameters({"C_z1": 2.0e6, "R_z1": 0.01, "dTCop": 3.5 / 0.15})
    exo = _exo(48, 600.0)
    rng = np.random.default_rng(4)
    u = pd.DataFrame({"conHea_z1": np.repeat(rng.choice([0.1, 0.9], 49), 6)[: len(exo)]},
                     index=exo.index)  # fmt: skip
    u = u.reindex(exo.index).ffill()
    meas = simulate(truth, exo, u, 292.0)
    meas["TZon_z1"] += rng.normal(0, 0.01, len(meas))
    table = hp.parameters.copy()
    table.loc[["C_z1", "R_z1", "dTCop"], "Free"] = True
    table.loc[["C_z1", "R_z1", "dTCop"], "Value"] = [3.0e6, 0.015, 40.0]
    table["Minimum"] = table["Value"] / 20
    table["Maximum"] = table["Value"] * 20
    guess = hp.with_table(table)
    data = pd.concat([exo, u], axis=1)
    period = (exo.index[0], exo.index[-1])
    fit = estimate(guess, meas, data, period, ["TZon_z1"])
    got = fit.parameters["Value"]
    assert fit.status == "converged"
    # 0.01 K noise on 289 samples: the standard errors are well under 1 %
    assert got["C_z1"] == pytest.approx(2.0e6, rel=0.01)
    assert got["R_z1"] == pytest.approx(0.01, rel=0.01)
    assert got["dTCop"] == pytest.approx(3.5 / 0.15, rel=0.05)
    assert fit.rmse["TZon_z1"] < 0.015
    check = validate(fit.model, meas, data, period, ["TZon_z1"], x0=fit.x0)
    assert check.metrics.at["TZon_z1", "RMSE"] < 0.015
    # the EKF started 2 K off converges onto the true temperature
    ekf = ExtendedKalmanFilter(fit.model, 600.0)
    ekf.reset({"TZon_z1": 290.0})
    for k in range(len(exo)):
        x = ekf.update([meas["TZon_z1"].iloc[k]], [u["conHea_z1"].iloc[max(k - 1, 0)]],
                       [exo["weaTDryBul"].iloc[max(k - 1, 0)]], [exo["weaTDryBul"].iloc[k]])  # fmt: skip
    assert x[0] == pytest.approx(meas["TZon_z1"].iloc[-1], abs=0.05)
    again = ekf.with_model(truth)  # adaptive MPC: the same estimate on a re-fitted model
    assert again.x_hat == ekf.x_hat and np.array_equal(again.P, ekf.P)
    assert type(again) is ExtendedKalmanFilter  # still the nonlinear filter


def test_closed_loop_mpc_on_the_nonlinear_plant(hp):
    """Receding-horizon IPOPT MPC with the extended Kalman filter on the heat-pump room as
    the plant (RK4): the room stays on the comfort bound and the loop's power is what the
    plant's COP needs to hold it there (the hand-derived signals of the first hours)."""
    from core.control import run_closed_loop
    from core.control.nonlinear_plant import model_system
    from core.models.nonlinear import kalman_for

    exo = _exo(12)
    start = exo.index[0]
    cons = [Constraint("TZon_z1", "GTE", T_MIN)]
    problem = NLPProblem(hp, "energy", 4, 3600.0, cons, n_sub=16)
    plant = model_system(hp, x0={"TZon_z1": T_MIN}, output_step=600.0)
    res = run_closed_loop(plant, hp, problem, exo, start, start + pd.Timedelta("4h"), 3600.0,
                          kalman_for(hp, 3600.0), x_init={"TZon_z1": T_MIN})  # fmt: skip
    frame = res.to_frame()
    assert frame["TZon_z1"].min() >= T_MIN - 0.01  # the plant (RK4, 10-min output) stays warm
    u = res.controls["conHea_z1"].to_numpy()
    assert len(u) == 4
    hand = [brentq(lambda v, k=k: _hour(hp, T_MIN, v, 3600.0 * k, exo) - T_MIN, 0.0, 1.0,
                   xtol=1e-12) for k in range(4)]  # fmt: skip
    # the plant's RK4 (h ~ 0.2 tau) and the filter's estimate shift the start of each plan
    # by up to ~1e-3 K from the bound: a few 1e-3 of the signal
    np.testing.assert_allclose(u, hand, atol=5e-3)
    assert set(res.steps["status"]) == {"Solve_Succeeded"}


def test_nlp_infeasible_rate_and_peak_problems(hp):
    """The NLP path's other kinds: an unreachable bound is named (and softened on request), a
    rate limit holds between steps and against the previous control, a peak problem levels
    the power."""
    from core.errors import InfeasibleError

    exo = _exo(6)
    x0 = {"TZon_z1": T_MIN}
    hot = [Constraint("TZon_z1", "GTE", T_MIN + 8.0)]  # 8 K in an hour: beyond the heat pump
    with pytest.raises(InfeasibleError, match=r"'TZon_z1 GTE' .*cannot hold"):
        NLPProblem(hp, "energy", 3, 3600.0, hot).solve(x0, exo)
    # softened at 1e6 J per K.s short: a kelvin short costs more than the heat pump's energy
    soft = NLPProblem(hp, "energy", 3, 3600.0, hot, on_infeasible="soften",
                      soften_weight=1e6).solve(x0, exo)  # fmt: skip
    assert soft.softened and soft.slack["TZon_z1 GTE"].iloc[1] > 1.0
    assert soft.controls["conHea_z1"].iloc[0] == pytest.approx(1.0, abs=1e-6)  # full power
    limit = 0.05 / 3600.0  # [1/s]: 0.05 per hour
    cons = [Constraint("TZon_z1", "GTE", T_MIN), Constraint("conHea_z1", "dLTE", limit),
            Constraint("conHea_z1", "dGTE", -limit)]  # fmt: skip
    sol = NLPProblem(hp, "energy", 4, 3600.0, cons).solve(x0, exo, previous={"conHea_z1": 0.6})
    u = sol.controls["conHea_z1"].to_numpy()
    assert np.all(np.abs(np.diff(np.concatenate([[0.6], u]))) <= 0.05 + 1e-7)
    peak = NLPProblem(hp, "peak", 4, 3600.0, [Constraint("TZon_z1", "GTE", T_MIN)]).solve(x0, exo)
    energy = NLPProblem(hp, "energy", 4, 3600.0, [Constraint("TZon_z1", "GTE", T_MIN)]).solve(x0, exo)
    assert peak.stats["success"] and peak.objective <= energy.outputs["PTot"].iloc[:4].max() + 1e-3
    assert peak.objective == pytest.approx(peak.outputs["PTot"].iloc[:4].max(), rel=1e-6)


def test_nlp_cost_with_a_demand_charge(hp):
    """cost_demand: the demand term is the price times the highest power of the window (at
    least the peak already reached this billing period), on top of the energy cost."""
    from core.exodata import DemandCharge

    exo = _exo(6)
    exo["price"] = 2e-7
    charge = DemandCharge(0.01, name="all day")  # [$/W]
    cons = [Constraint("TZon_z1", "GTE", T_MIN)]
    prob = NLPProblem(hp, "cost_demand", 4, 3600.0, cons, demand_charges=[charge])
    sol = prob.solve({"TZon_z1": T_MIN}, exo)
    power = sol.outputs["PTot"].iloc[:4]
    assert sol.terms["demand:all day"] == pytest.approx(0.01 * power.max(), rel=1e-6)
    energy_cost = float((power * 2e-7 * 3600.0).sum())
    assert sol.terms["cost"] == pytest.approx(energy_cost, rel=1e-6)
    assert sol.objective == pytest.approx(sol.terms["cost"] + sol.terms["demand:all day"])
    # a peak already reached this period is paid anyway: the plan is free to use up to it
    high = prob.solve({"TZon_z1": T_MIN}, exo, peaks={"all day": 1400.0})
    assert high.terms["demand:all day"] == pytest.approx(0.01 * 1400.0, rel=1e-6)
