"""The paper's demonstration on the sample emulator's fitted RC model, 2 January.

Comfort 22-25 degC all day, zone temperature change <= 2 K/h either way, cyclic states (the day
ends where it starts, initial state free), heater signals 0..1. Energy minimisation, then cost
minimisation with electricity five times dearer 18:00-21:00 local time.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.exodata import Constraint
from core.optimization import solve
from core.systems import FMUSystem

DAY = (pd.Timestamp("2017-01-02 06:00", tz="UTC"), pd.Timestamp("2017-01-03 06:00", tz="UTC"))


def _constraints(model, zones):
    out = []
    for z in zones:
        out += [
            Constraint(f"TZon_{z}", "GTE", 295.15),
            Constraint(f"TZon_{z}", "LTE", 298.15),
            Constraint(f"TZon_{z}", "dLTE", 2.0 / 3600.0),
            Constraint(f"TZon_{z}", "dGTE", -2.0 / 3600.0),
        ]
    return out + [Constraint(s, "cyclic") for s in model.states]


def _cost(power: pd.Series, price: pd.Series, dt: float) -> float:
    """[$] of a held power series [W] at the held price [$/J]."""
    p = price.reindex(power.index, method="ffill").to_numpy()
    return float(np.sum(p * power.to_numpy() * dt))


def test_paper_demo_cost_solution_avoids_dear_hours(sample_study):
    s = sample_study
    ex, model = s.exogenous, s.model
    cons = _constraints(model, s.zones)
    energy = solve(model, *DAY, 900.0, ex, cons, "energy")
    cost = solve(model, *DAY, 900.0, ex, cons, "cost")
    for sol in (energy, cost):
        T = sol.states[[f"TZon_{z}" for z in s.zones]]
        assert T.min().min() >= 295.15 - 1e-6 and T.max().max() <= 298.15 + 1e-6
        assert np.abs(np.diff(T.to_numpy(), axis=0)).max() <= 0.5 + 1e-6  # 2 K/h * 15 min
        np.testing.assert_allclose(sol.states.iloc[-1], sol.states.iloc[0], atol=1e-6)
        u = sol.controls.to_numpy()
        assert u.min() >= -1e-9 and u.max() <= 1 + 1e-9
    price = ex["price"]
    P_e = energy.outputs["PTot"].iloc[:-1]
    P_c = cost.outputs["PTot"].iloc[:-1]
    dear = (price.reindex(P_e.index, method="ffill") > 2 * price.min()).to_numpy()
    assert dear.sum() == 12  # 18:00-21:00 local at 15 min
    # heating moves out of the dear hours ...
    assert P_c[dear].sum() < 0.5 * P_e[dear].sum()
    # ... and the day costs less, for a little more energy (preheating loses more heat)
    assert _cost(P_c, price, 900.0) < _cost(P_e, price, 900.0)
    assert cost.objective == pytest.approx(_cost(P_c, price, 900.0), rel=1e-9)
    assert P_c.sum() >= P_e.sum() - 1e-6
    # the same controls on the emulator: the cost solution still costs less there
    emulated = {}
    for name, sol in (("energy", energy), ("cost", cost)):
        T0 = {f"TZon_{z}": float(sol.states[f"TZon_{z}"].iloc[0]) for z in s.zones}
        with FMUSystem(s.fmu, step=60.0) as system:
            system.reset(DAY[0], x_init=T0)
            out = system.advance(DAY[1], ex, sol.controls)
        emulated[name] = _cost(out["PTot"].iloc[1:], price, 60.0)
    assert emulated["cost"] < emulated["energy"]
