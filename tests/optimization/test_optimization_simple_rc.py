"""MPCPy's SimpleRC case and hand-derived optima of small variants.

The analytic optimum (energy minimisation, 293 <= T <= 298 K, q >= 0, T(0) = 295 K): the zone
coasts (q = 0) until it reaches 293 K, then q(t) = (293 - Ta(t)) / R holds it there. Ambient
never exceeds 288.15 K, so heat is needed all day and that trajectory is optimal.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp

from core.errors import InfeasibleError
from core.exodata import Constraint
from core.optimization import Problem, solve

C, R = 1e5, 0.01  # [J/K], [K/W]
DAY = 86400.0


def _ta(t):
    return 278.15 + 10.0 * np.sin(2 * np.pi * t / DAY)


def analytic_energy() -> float:
    """The SimpleRC optimum [J], computed independently (coast by ODE, then closed form)."""

    def hit(t, T):
        return T[0] - 293.0

    hit.terminal = True
    coast = solve_ivp(
        lambda t, T: (_ta(t) - T) / (R * C), (0, DAY), [295.0], events=hit, rtol=1e-10, atol=1e-10
    )
    t1 = float(coast.t_events[0][0])
    w = 2 * np.pi / DAY
    # integral of (293 - 278.15 - 10 sin(w t)) / R from t1 to DAY
    return ((293.0 - 278.15) * (DAY - t1) + 10.0 / w * (np.cos(w * DAY) - np.cos(w * t1))) / R


BAND = [Constraint("TZon_zon", "GTE", 293.0), Constraint("TZon_zon", "LTE", 298.0)]


@pytest.mark.parametrize("step", [900.0, 300.0])
def test_simple_rc_energy_matches_published_optimum(simple_model, ambient_weather, step):
    ex = ambient_weather(step)
    sol = solve(
        simple_model, ex.index[0], ex.index[-1], step, ex, BAND, "energy", x0={"TZon_zon": 295.0}
    )
    assert sol.stats["success"] and sol.stats["solver"] == "highs"
    # 128.104 MJ is MPCPy's published optimum; the issue asks for 0.5 %.
    assert sol.objective == pytest.approx(128.104e6, rel=5e-3)
    # Against the independent analytic value: the only discretisation error is the coast phase
    # (126 s) resolved on the control grid, at most one step of heat at ~1.5 kW (1.4 MJ at 900 s)
    # times the fraction of the step spent coasting; 0.1 % bounds it at both steps.
    exact = analytic_energy()
    assert exact == pytest.approx(128.104e6, rel=1e-4)
    assert sol.objective == pytest.approx(exact, rel=1e-3)
    # after the coast the zone sits on its lower bound, and the heat balances the loss: an
    # independent ODE over each interval (heat held, ambient linear between the samples, the
    # problem's first-order hold) from 293 K ends at 293 K again
    T = sol.states["TZon_zon"]
    assert T.iloc[2:].min() == pytest.approx(293.0, abs=1e-6)
    q = sol.controls["QHea_zon"].to_numpy()
    ta = ex["weaTDryBul"].to_numpy()
    for k in range(2, len(q), 7):
        slope = (ta[k + 1] - ta[k]) / step

        def rhs(t, y, k=k, slope=slope):
            return [(ta[k] + slope * t - y[0]) / (R * C) + q[k] / C]

        end = solve_ivp(rhs, (0.0, step), [293.0], rtol=1e-11, atol=1e-9).y[0, -1]
        assert end == pytest.approx(293.0, abs=1e-6)  # ODE tolerance on a 293 K state
        # held heat equals the loss at some ambient between the two samples
        lo, hi = sorted(((293.0 - ta[k]) / R, (293.0 - ta[k + 1]) / R))
        assert lo - 1e-6 <= q[k] <= hi + 1e-6


def test_ipopt_agrees_with_highs(simple_model, ambient_weather):
    ex = ambient_weather(900.0)
    kw = dict(x0={"TZon_zon": 295.0})
    lp = solve(simple_model, ex.index[0], ex.index[-1], 900.0, ex, BAND, "energy", **kw)
    nlp = solve(
        simple_model, ex.index[0], ex.index[-1], 900.0, ex, BAND, "energy", solver="ipopt", **kw
    )
    assert nlp.stats["solver"] == "ipopt" and nlp.stats["success"]
    # interior point stops at tol 1e-9 on the scaled problem: 1e-6 relative on the objective
    assert nlp.objective == pytest.approx(lp.objective, rel=1e-6)


def test_soft_bound_weight_is_per_kelvin_second(simple_model, ambient_weather):
    """Holding the zone 1 K lower for 1 s saves 1/R = 100 J; a weight below 100 J/(K.s) makes
    violating cheaper than heating (the zone floats, no heat), a weight above keeps the bound."""
    ex = ambient_weather(900.0)
    start, end = ex.index[0], ex.index[-1]
    hard = solve(simple_model, start, end, 900.0, ex, BAND, "energy", x0={"TZon_zon": 295.0})
    for weight, floats in ((50.0, True), (200.0, False)):
        soft = [Constraint("TZon_zon", "sGTE", 293.0, weight), BAND[1]]
        sol = solve(simple_model, start, end, 900.0, ex, soft, "energy", x0={"TZon_zon": 295.0})
        slack = sol.slack["TZon_zon sGTE"]
        if floats:
            assert sol.terms["energy"] == pytest.approx(0.0, abs=1.0)
            viol = (293.0 - sol.states["TZon_zon"]).clip(lower=0)
            np.testing.assert_allclose(slack.iloc[1:], viol.iloc[1:], atol=1e-6)
            assert sol.terms["penalty"] == pytest.approx(weight * 900.0 * slack.sum(), rel=1e-6)
        else:
            assert slack.max() == pytest.approx(0.0, abs=1e-7)
            assert sol.objective == pytest.approx(hard.objective, rel=1e-9)


def test_rate_limit_gives_ramp_ending_at_band_step(simple_model, ambient_weather):
    """Band rises from 293 K to 296 K at 08:00; with dT/dt <= 1 K/h the cheapest way is to
    heat as late as possible: a 1 K/h ramp from 05:00 to 08:00."""
    step = 900.0
    ex = ambient_weather(step)
    lo = pd.Series(np.where(ex.index.hour < 8, 293.0, 296.0), index=ex.index)
    cons = [
        Constraint("TZon_zon", "GTE", lo),
        Constraint("TZon_zon", "LTE", 298.0),
        Constraint("TZon_zon", "dLTE", 1.0 / 3600.0),
    ]
    sol = solve(
        simple_model, ex.index[0], ex.index[-1], step, ex, cons, "energy", x0={"TZon_zon": 293.0}
    )
    T = sol.states["TZon_zon"]
    assert (T.diff().dropna() <= 0.25 + 1e-7).all()  # 1 K/h over 15 min
    day = ex.index[0]
    ramp = T[day + pd.Timedelta("5h") : day + pd.Timedelta("8h")]
    np.testing.assert_allclose(np.diff(ramp.to_numpy()), 0.25, atol=1e-6)
    assert T[day + pd.Timedelta("5h")] == pytest.approx(293.0, abs=1e-6)
    assert T[day + pd.Timedelta("8h")] == pytest.approx(296.0, abs=1e-6)


def test_final_and_cyclic(simple_model, ambient_weather):
    ex = ambient_weather(900.0)
    start, end = ex.index[0], ex.index[-1]
    fin = solve(
        simple_model,
        start,
        end,
        900.0,
        ex,
        [*BAND, Constraint("TZon_zon", "final", 297.0)],
        "energy",
        x0={"TZon_zon": 295.0},
    )
    assert fin.states["TZon_zon"].iloc[-1] == pytest.approx(297.0, abs=1e-7)
    cyc = solve(
        simple_model, start, end, 900.0, ex, [*BAND, Constraint("TZon_zon", "cyclic")], "energy"
    )  # free initial state, end = start
    T = cyc.states["TZon_zon"]
    assert T.iloc[-1] == pytest.approx(T.iloc[0], abs=1e-7)
    # the free start is chosen on the lower bound: 293 K all day is the periodic optimum
    assert T.max() == pytest.approx(293.0, abs=1e-6)


def test_infeasible_names_constraint_and_hours(simple_model, ambient_weather):
    """A 2 kW heater cannot hold 293 K when (293 - Ta) / R > 2000 W, i.e. Ta < 273.15 K:
    sin(w t) < -1/2, 14:00 to 22:00 UTC (centre 18:00). Preheating to 298 K before can only
    shift the start later, so the violation lies within that window."""
    ex = ambient_weather(900.0)
    cons = [*BAND, Constraint("QHea_zon", "LTE", 2000.0)]
    problem = Problem(simple_model, "energy", 96, 900.0, cons)
    with pytest.raises(InfeasibleError) as info:
        problem.solve({"TZon_zon": 295.0}, ex)
    msg = str(info.value)
    assert "TZon_zon GTE" in msg and "cannot hold" in msg
    (where,) = info.value.violations
    day = ex.index[0]
    assert where["first"] >= day + pd.Timedelta("14h")
    assert where["last"] <= day + pd.Timedelta("22h15min")
    assert where["first"] <= day + pd.Timedelta("18h") <= where["last"]
    # the option to soften: the same problem returns a flagged solution with the slack used
    soft = Problem(
        simple_model, "energy", 96, 900.0, cons, on_infeasible="soften", soften_weight=1e4
    ).solve({"TZon_zon": 295.0}, ex)
    assert soft.softened and soft.warnings and "TZon_zon GTE" in soft.warnings[0]
    assert soft.controls["QHea_zon"].max() <= 2000.0 + 1e-6
    used = soft.slack["TZon_zon GTE"]
    assert used.max() > 0.1
    T = soft.states["TZon_zon"]
    np.testing.assert_allclose((293.0 - T).clip(lower=0).iloc[1:], used.iloc[1:], atol=1e-6)


def test_band_binds_both_ends_of_each_interval(simple_model, ambient_weather):
    """Band 296 K from 08:00 to 18:00, 293 K outside. The node at 18:00 ends the last occupied
    interval, so it must keep 296 K too; with the heat held over each interval the temperature
    is monotone between nodes, so then no instant of 08:00-18:00 is below 296 K. Checked on an
    independent simulation of the optimal controls (scipy ODE, inputs held per interval)."""
    ex = ambient_weather(900.0)
    occupied = (ex.index.hour >= 8) & (ex.index.hour < 18)
    lo = pd.Series(np.where(occupied, 296.0, 293.0), index=ex.index)
    cons = [Constraint("TZon_zon", "GTE", lo), Constraint("TZon_zon", "LTE", 298.0)]
    sol = solve(
        simple_model, ex.index[0], ex.index[-1], 900.0, ex, cons, "energy", x0={"TZon_zon": 293.0}
    )
    T = sol.states["TZon_zon"]
    day = ex.index[0]
    assert T[day + pd.Timedelta("18h")] == pytest.approx(296.0, abs=1e-6)
    assert T[day + pd.Timedelta("18h15min")] < 295.0  # after it, the zone coasts down at once
    q = sol.controls["QHea_zon"].to_numpy()
    ta = ex["weaTDryBul"].to_numpy()  # linear between samples, the problem's convention
    grid = np.arange(len(ta)) * 900.0

    def rhs(t, y):
        k = min(int(t // 900.0), len(q) - 1)
        return [(np.interp(t, grid, ta) - y[0]) / (R * C) + q[k] / C]

    # integrate interval by interval (each held heat step resolved exactly), every minute
    T_fine, y = [], [float(T[day])]
    for k in range(72):  # 00:00 to 18:00
        span = (k * 900.0, (k + 1) * 900.0)
        pts = np.linspace(*span, 16)
        out = solve_ivp(rhs, span, y, t_eval=pts, rtol=1e-10, atol=1e-8)
        if k >= 32:  # from 08:00
            T_fine += list(out.y[0])
        y = [float(out.y[0, -1])]
    # 1e-5 K: the ODE tolerance on a ~300 K state, against the LP's exact discretisation
    assert min(T_fine) >= 296.0 - 1e-5
