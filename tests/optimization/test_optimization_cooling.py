"""Cooling and heat pumps in the optimal control problem (issue 16).

The analytic case is SimpleRC in reverse: a 1R1C zone under a constant hot outdoor temperature
above its band, cooled by an ideal plant, with a cheap then an expensive price. With the exact
discretisation ``T+ = a T + (1 - a) T_out - b Q`` (``a = exp(-dt / RC)``, ``b = R (1 - a)``)
the optimum is derived by hand: hold the upper bound (``Q_ss = (T_out - T_max) / R``) while
cheap, pre-cool in the last cheap step by ``x`` kelvin (any earlier pre-cooling only adds
gains at the same price), then float with ``Q = 0`` while ``z = T_max - T`` decays as
``z+ = max(a z - g, 0)`` (``g = (1 - a)(T_out - T_max)``) and hold ``T_max`` again. The cost is
then a closed form ``J(x)``; its minimum over ``0 <= x <= T_max - T_min`` is the optimum.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.exodata import Constraint, DemandCharge
from core.models import one_r_one_c, simulate
from core.models.plants import COPCurve, Plant
from core.optimization import Problem

R, C = 0.01, 2.0e6  # [K/W], [J/K]: RC = 5.6 h
DT = 900.0
T_OUT, T_MIN, T_MAX = 308.15, 295.15, 299.15  # 35 degC outside, band 22..26 degC
P_LOW, P_HIGH = 0.10, 0.30  # [$/kWh]
N_LOW, N_HIGH = 8, 16  # 2 h cheap, then 4 h expensive
J_PER_KWH = 3.6e6
START = pd.Timestamp("2026-07-01", tz="UTC")


def _cooled(curve: COPCurve | None = None, r: float = R, c: float = C):
    plant = Plant("ideal") if curve is None else Plant("heat_pump", curve=curve)
    model = one_r_one_c("zon", heater="heat", cooling=plant)
    table = model.parameters.copy()
    table.loc[["R_zon", "C_zon"], "Free"] = False  # known values (outside the fit's bounds)
    table.loc[["R_zon", "C_zon"], "Value"] = [r, c]
    return model.with_table(table)


def _frames(n: int, t_out):
    index = START + pd.to_timedelta(np.arange(n + 1) * DT, unit="s")
    price = np.where(np.arange(n + 1) < N_LOW, P_LOW, P_HIGH) / J_PER_KWH
    exo = pd.DataFrame({"weaTDryBul": t_out}, index=index)
    return exo, pd.Series(price, index=index)


BAND = [Constraint("TZon_zon", "GTE", T_MIN), Constraint("TZon_zon", "LTE", T_MAX)]


def hand_optimum() -> tuple[float, float]:
    """(cost [$], pre-cooling depth x [K]) minimising the closed form J(x)."""
    a = np.exp(-DT / (R * C))
    b = R * (1 - a)
    q_ss = (T_OUT - T_MAX) / R
    g = (1 - a) * (T_OUT - T_MAX)
    dt_h = DT / 3600

    def cost(x: float) -> float:
        cheap = (N_LOW - 1) * q_ss + (q_ss + x / b)  # [W] summed over the cheap steps
        z, q_high = x, 0.0
        for _ in range(N_HIGH):
            z_next = max(a * z - g, 0.0)
            q_high += (z_next - a * z + g) / b  # Q that moves z to z_next
            z = z_next
        return (P_LOW * cheap + P_HIGH * q_high) * dt_h / 1000.0

    xs = np.linspace(0.0, T_MAX - T_MIN, 4001)
    costs = [cost(x) for x in xs]
    i = int(np.argmin(costs))
    return costs[i], float(xs[i])


def test_precooling_matches_the_hand_derived_optimum():
    model = _cooled()
    exo, price = _frames(N_LOW + N_HIGH, T_OUT)
    problem = Problem(model, "cost", N_LOW + N_HIGH, DT, BAND)
    sol = problem.solve({"TZon_zon": T_MAX}, exo, prices={"price": price})
    assert sol.stats["success"]
    cost, depth = hand_optimum()
    assert depth == pytest.approx(T_MAX - T_MIN)  # the hand optimum pre-cools to the bottom
    # 0.5 %: the tolerance; the LP and the closed form share the exact discretisation,
    # so they agree to the solver's tolerance
    assert sol.terms["cost"] == pytest.approx(cost, rel=5e-3)
    t = sol.states["TZon_zon"]
    assert t.iloc[N_LOW] == pytest.approx(T_MIN, abs=1e-3)  # pre-cooled when the price rises
    assert t.iloc[: N_LOW].max() <= T_MAX + 1e-6
    q = sol.controls["QCoo_zon"]
    assert q.iloc[N_LOW : N_LOW + 4].max() == pytest.approx(0.0, abs=1e-3)  # floats after
    assert sol.controls["QHea_zon"].max() == pytest.approx(0.0, abs=1e-6)
    # the plan's electric power is the ideal plant's thermal power
    assert np.allclose(sol.outputs["PCoo_zon"].iloc[:-1], q, atol=1e-6)


def test_a_cop_curve_makes_cooler_hours_cheaper_by_what_the_curve_predicts():
    """One thermal load (a nearly adiabatic zone cooled by 4 K: ``C * 4 K`` whenever it is
    removed), the same price all day, a chiller whose COP falls with the outdoor temperature:
    the optimiser removes it in the cool hours, at ``load / COP_cool``; forced into the hot
    hours it costs ``COP_cool / COP_hot`` times as much."""
    curve = COPCurve((293.15, 313.15), (5.0, 2.0))  # 20 degC: 5, 40 degC: 2
    model = _cooled(curve, r=1e6, c=1e7)
    n = 8
    t_out = np.where(np.arange(n + 1) <= 4, 298.15, 308.15)  # 25 degC, then 35 degC
    exo, _ = _frames(n, t_out)
    price = pd.Series(0.2 / J_PER_KWH, index=exo.index)
    # interval midpoints: 25 degC (COP 4.25) in intervals 0-3, 30 degC in 4, 35 degC (2.75) after
    cop = curve.cop(0.5 * (t_out[:-1] + t_out[1:]))
    assert cop[:4] == pytest.approx([4.25] * 4) and cop[5:] == pytest.approx([2.75] * 3)
    load = 1e7 * 4.0  # [J] to bring the zone from 26 to 22 degC
    band = [Constraint("TZon_zon", "GTE", 290.0), Constraint("TZon_zon", "LTE", 310.0),
            Constraint("TZon_zon", "final", T_MIN)]  # fmt: skip
    free = Problem(model, "cost", n, DT, band).solve({"TZon_zon": T_MAX}, exo, {"price": price})
    hot_only = pd.Series(np.where(np.arange(n + 1) < 5, 0.0, 1e9), index=exo.index)
    forced = Problem(model, "cost", n, DT, [*band, Constraint("QCoo_zon", "LTE", hot_only)])
    late = forced.solve({"TZon_zon": T_MAX}, exo, {"price": price})
    assert free.stats["success"] and late.stats["success"]
    # both remove the same heat (the zone loses 1e-5 W to outside: negligible)
    for sol in (free, late):
        assert sol.controls["QCoo_zon"].sum() * DT == pytest.approx(load, rel=1e-4)
    assert free.controls["QCoo_zon"].iloc[4:].sum() == pytest.approx(0.0, abs=1e-3)
    # the costs the curve predicts, to the solver's tolerance
    assert free.terms["cost"] == pytest.approx(load / 4.25 / J_PER_KWH * 0.2, rel=1e-4)
    assert late.terms["cost"] == pytest.approx(load / 2.75 / J_PER_KWH * 0.2, rel=1e-4)
    assert late.terms["cost"] / free.terms["cost"] == pytest.approx(4.25 / 2.75, rel=1e-4)
    # the model as a plant draws what the plan says (its power output at the same COP)
    controls = free.controls.reindex(exo.index, method="ffill")
    sim = simulate(model, exo, controls, T_MAX)
    assert np.allclose(sim["TZon_zon"], free.states["TZon_zon"], atol=1e-6)


def test_peak_and_demand_problems_count_the_heat_pump_power():
    curve = COPCurve((293.15, 313.15), (5.0, 2.0))
    model = _cooled(curve)
    n = N_LOW + N_HIGH
    exo, price = _frames(n, T_OUT)
    charge = DemandCharge(price=10.0 / 1000, start_hour=0, end_hour=24, tz="UTC", name="d")
    for kind, extra in (("peak", {}), ("cost_demand", {"demand_charges": [charge]})):
        sol = Problem(model, kind, n, DT, BAND, **extra).solve(
            {"TZon_zon": T_MAX}, exo, {"price": price}
        )
        assert sol.stats["success"]
        p = sol.outputs["PCoo_zon"].iloc[:-1].to_numpy()
        q = sol.controls["QCoo_zon"].to_numpy()
        assert np.allclose(p, q / curve.cop(T_OUT), atol=1e-6)
        assert np.allclose(sol.outputs["PTot"].iloc[:-1], p + sol.controls["QHea_zon"], atol=1e-6)
        peak = sol.terms["peak"] if kind == "peak" else sol.terms["demand:d"] / charge.price
        assert peak == pytest.approx(p.max(), rel=1e-6)
        # the steady power to hold the upper bound is the least peak possible
        assert p.max() == pytest.approx((T_OUT - T_MAX) / R / curve.cop(T_OUT), rel=1e-3)


@pytest.mark.parametrize("solver", ["highs_qpsol", "ipopt"])
def test_the_casadi_solvers_take_the_cop_coefficients_as_parameters(solver):
    curve = COPCurve((293.15, 313.15), (5.0, 2.0))
    model = _cooled(curve)
    n = 8
    t_out = np.linspace(300.0, 310.0, n + 1)
    exo, price = _frames(n, t_out)
    kept = Problem(model, "cost", n, DT, BAND)  # HiGHS re-solved with new coefficients
    other = Problem(model, "cost", n, DT, BAND, solver=solver)
    for shift in (0.0, -3.0, 2.0):  # each forecast moves the COP coefficients
        x0, fc = {"TZon_zon": T_MAX}, exo + shift
        fresh = Problem(model, "cost", n, DT, BAND).solve(x0, fc, {"price": price})
        for sol in (kept.solve(x0, fc, {"price": price}), other.solve(x0, fc, {"price": price})):
            assert sol.stats["success"]
            # IPOPT stops at its tolerance 1e-9 on a problem in kW and $: 1e-5 relative
            assert sol.terms["cost"] == pytest.approx(fresh.terms["cost"], rel=1e-5)


def test_a_heat_pump_heats_at_its_own_cop_and_never_heats_and_cools_at_once():
    heat_curve = COPCurve((263.15, 283.15), (2.0, 4.0))
    model = one_r_one_c(
        "zon", heater="signal", q_max=2000.0,
        heating=Plant("heat_pump", 2000.0, curve=heat_curve),
        cooling=Plant("heat_pump", 2000.0, curve=COPCurve((293.15,), (3.0,))),
    )  # fmt: skip
    n = 12
    exo, price = _frames(n, np.full(n + 1, 273.15))  # 0 degC: heating COP 3
    band = [Constraint("TZon_zon", "GTE", 293.15), Constraint("TZon_zon", "LTE", 296.15)]
    x0 = {"TZon_zon": 294.0}
    sol = Problem(model, "cost", n, DT, band).solve(x0, exo, {"price": price})
    assert sol.stats["success"] and not sol.warnings
    u = sol.controls
    assert u["conCoo_zon"].max() == pytest.approx(0.0, abs=1e-9)
    assert np.allclose(sol.outputs["PHea_zon"].iloc[:-1], 2000.0 * u["conHea_zon"] / 3.0)
    # only a negative price makes heating and cooling at once pay: then the plan says so
    paid = Problem(model, "cost", n, DT, band).solve(x0, exo, {"price": -price})
    assert any("heats and cools at once" in w for w in paid.warnings), paid.warnings
    both = (paid.controls["conHea_zon"] > 1e-6) & (paid.controls["conCoo_zon"] > 1e-6)
    assert both.any()
    allowed = Problem(model, "cost", n, DT, band, allow_simultaneous=("zon",))
    assert not allowed.solve(x0, exo, {"price": -price}).warnings
