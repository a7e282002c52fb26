"""Cost, demand-charge and peak objectives; building once and re-solving; bad input."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError, OptimizationError
from core.exodata import Constraint, DemandCharge, time_of_use
from core.models import two_r_two_c
from core.optimization import Problem, solve

TZ = "America/Chicago"
BASE = 0.1 / 3.6e6  # 0.10 $/kWh in [$/J]


def _zone_model():
    """A 2R2C zone (air + mass, 40 m2, 4 kW heater 0..1): the mass lets heat be shifted."""
    return two_r_two_c(zone="zon", area=40.0, heater="signal")


def _weather(days=2.0, step=900.0):
    idx = pd.date_range(
        "2017-01-02 06:00",
        periods=int(days * 86400 / step) + 1,
        freq=pd.Timedelta(seconds=step),
        tz="UTC",
    )
    t = (idx - idx[0]).total_seconds().to_numpy()
    return pd.DataFrame(
        {
            "weaTDryBul": 268.15 + 5 * np.sin(2 * np.pi * (t / 86400 - 0.4)),
            "intConGai_zon": 0.0,
            "intRadGai_zon": 0.0,
        },
        index=idx,
    )


def _band():
    return [Constraint("TZon_zon", "GTE", 293.15), Constraint("TZon_zon", "LTE", 298.15)]


def _energy_cost(sol, price: pd.Series) -> float:
    """Independent cost [$]: held price times the held heater power over each interval."""
    p = price.reindex(sol.controls.index, method="ffill").to_numpy()
    P = sol.outputs["PTot"].iloc[:-1].to_numpy()
    return float(np.sum(p * P * 900.0))


def test_cost_minimisation_moves_heat_out_of_dear_hours():
    m = _zone_model()
    ex = _weather(days=1.0)
    price = time_of_use(ex.index, BASE, [(18, 21, 5.0)], TZ)
    ex = ex.join(price)
    args = (m, ex.index[0], ex.index[-1], 900.0, ex, _band())
    x0 = {"TZon_zon": 294.0, "TMas_zon": 294.0}
    e_sol = solve(*args, kind="energy", x0=x0)
    c_sol = solve(*args, kind="cost", x0=x0)
    assert c_sol.terms["cost"] == pytest.approx(_energy_cost(c_sol, price["price"]), rel=1e-9)
    e_cost = _energy_cost(e_sol, price["price"])
    assert c_sol.objective < e_cost * 0.97
    dear = price["price"].reindex(c_sol.controls.index) > 2 * BASE
    heat_dear_c = c_sol.outputs["PTot"].iloc[:-1][dear.to_numpy()].sum()
    heat_dear_e = e_sol.outputs["PTot"].iloc[:-1][dear.to_numpy()].sum()
    assert heat_dear_c < 0.5 * heat_dear_e
    # the energy optimum uses the least energy; the cost optimum pays for shifting
    assert c_sol.terms["cost"] > 0 and e_sol.objective <= _energy_of(c_sol) + 1e-3


def _energy_of(sol) -> float:
    return float(sol.outputs["PTot"].iloc[:-1].sum() * 900.0)


def test_demand_charge_lowers_peak_and_matches_exodata_cost():
    m = _zone_model()
    ex = _weather(days=1.0).join(time_of_use(_weather(days=1.0).index, BASE, [], TZ))
    charge = DemandCharge(price=20.0 / 1000.0, start_hour=0.0, end_hour=24.0, tz=TZ, name="day")
    x0 = {"TZon_zon": 293.15, "TMas_zon": 293.15}
    args = (m, ex.index[0], ex.index[-1], 900.0, ex, _band())
    plain = solve(*args, kind="cost", x0=x0)
    dem = solve(*args, kind="cost_demand", x0=x0, demand_charges=[charge])
    P = dem.outputs["PTot"].iloc[:-1]
    # the peak variable sits on the largest interval power, and exodata prices it the same way
    assert dem.terms["demand:day"] == pytest.approx(charge.cost(P), rel=1e-7)
    assert P.max() < plain.outputs["PTot"].iloc[:-1].max() - 1.0
    # total of energy cost and demand charge is lower than the plain cost optimum's
    assert dem.objective < _energy_cost(plain, ex["price"]) + charge.cost(
        plain.outputs["PTot"].iloc[:-1]
    )
    # a peak already reached this month is free up to its value
    hi = Problem(m, "cost_demand", 96, 900.0, _band(), [charge]).solve(
        x0, ex, peaks={"day": 4000.0}
    )
    assert hi.terms["demand:day"] == pytest.approx(20.0 / 1000.0 * 4000.0, rel=1e-9)
    assert hi.terms["cost"] == pytest.approx(plain.terms["cost"], rel=1e-6)


def test_peak_minimisation_flattens_power():
    m = _zone_model()
    ex = _weather(days=1.0)
    x0 = {"TZon_zon": 293.15, "TMas_zon": 293.15}
    args = (m, ex.index[0], ex.index[-1], 900.0, ex, _band())
    e_sol = solve(*args, kind="energy", x0=x0)
    p_sol = solve(*args, kind="peak", x0=x0)
    P = p_sol.outputs["PTot"].iloc[:-1]
    assert p_sol.objective == pytest.approx(P.max(), rel=1e-7)
    assert P.max() < e_sol.outputs["PTot"].iloc[:-1].max() - 1.0
    # the same LP solved by an interior point method reaches the same peak
    nlp = solve(*args, kind="peak", x0=x0, solver="ipopt")
    assert nlp.objective == pytest.approx(p_sol.objective, rel=1e-5)


def test_build_once_resolve_matches_fresh_problem():
    m = _zone_model()
    ex = _weather(days=2.0)
    problem = Problem(m, "energy", 48, 900.0, _band())
    x0 = {"TZon_zon": 294.0, "TMas_zon": 293.0}
    later = ex.index[0] + pd.Timedelta("6h")
    first = problem.solve(x0, ex)
    second = problem.solve(x0, ex, start=later)
    fresh = Problem(m, "energy", 48, 900.0, _band()).solve(x0, ex, start=later, warm=False)
    assert second.states.index[0] == later
    assert second.objective == pytest.approx(fresh.objective, rel=1e-9)
    assert first.objective != pytest.approx(second.objective, rel=1e-6)


def test_bad_input_is_named():
    m = _zone_model()
    ex = _weather(days=1.0)
    x0 = {"TZon_zon": 294.0, "TMas_zon": 293.0}
    with pytest.raises(OptimizationError, match="TZon_foo"):
        Problem(m, "energy", 4, 900.0, [Constraint("TZon_foo", "GTE", 290.0)])
    with pytest.raises(DataError, match="intConGai_zon"):
        Problem(m, "energy", 4, 900.0).solve(x0, ex.drop(columns="intConGai_zon"))
    with pytest.raises(DataError, match="does not cover the horizon"):
        Problem(m, "energy", 200, 900.0).solve(x0, ex)
    with pytest.raises(DataError, match="no time zone"):
        solve(m, "2017-01-02", "2017-01-02 06:00", 900.0, ex, x0=x0)
    with pytest.raises(OptimizationError, match="price"):
        Problem(m, "cost", 4, 900.0).solve(x0, ex)
    with pytest.raises(OptimizationError, match="TMas_zon"):
        Problem(m, "energy", 4, 900.0).solve({"TZon_zon": 294.0}, ex)
    with pytest.raises(OptimizationError, match="unknown problem kind"):
        Problem(m, "comfort", 4, 900.0)


def test_hot_started_highs_matches_cold_solves():
    """Re-solving in one HiGHS instance (hot start from the last basis) gives the optimum that
    casadi's qpsol plugin finds from scratch, at every step of a receding horizon."""
    m = _zone_model()
    ex = _weather(days=2.0)
    ex = ex.join(time_of_use(ex.index, BASE, [(18, 21, 5.0)], TZ))
    hot = Problem(m, "cost", 96, 900.0, _band())
    cold = Problem(m, "cost", 96, 900.0, _band(), solver="highs_qpsol")
    x0 = {"TZon_zon": 294.0, "TMas_zon": 293.5}
    for k in range(6):
        t = ex.index[0] + pd.Timedelta(hours=2 * k)
        a, b = hot.solve(x0, ex, start=t), cold.solve(x0, ex, start=t)
        # both stop at HiGHS's optimality tolerance (1e-7 on the scaled LP)
        assert a.objective == pytest.approx(b.objective, rel=1e-7)
        np.testing.assert_allclose(a.states["TZon_zon"], b.states["TZon_zon"], atol=1e-5)
        x0 = {s: float(a.states[s].iloc[4]) for s in m.states}
