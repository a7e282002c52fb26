"""Rate limits on controls carried across re-solves: the applied sequence keeps them."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control import ModelSystem, run_closed_loop
from core.exodata import Constraint, comfort_band, comfort_constraints, time_of_use
from core.models import two_r_two_c
from core.optimization import Problem

TZ = "America/Chicago"
START = pd.Timestamp("2017-01-02 06:00", tz="UTC")  # local midnight
STEP = 0.1  # largest change of the heater signal per 15-min step [1]


def _case():
    m = two_r_two_c(zone="zon", area=40.0, heater="signal")
    idx = pd.date_range(START, START + pd.Timedelta(days=2), freq="15min")
    t = (idx - idx[0]).total_seconds().to_numpy()
    ex = pd.DataFrame(
        {
            "weaTDryBul": 268.15 + 5 * np.sin(2 * np.pi * (t / 86400 - 0.4)),
            "intConGai_zon": 0.0,
            "intRadGai_zon": 0.0,
        },
        index=idx,
    ).join(time_of_use(idx, 0.1 / 3.6e6, [(6, 21, 3.0)], TZ))
    band = comfort_band(idx, ["zon"], (295.15, 298.15), (289.15, 303.15), (8, 18), TZ)
    # soft band (1e-3 $/(K.s)): the plant and the model need not agree to the last mK
    soft = comfort_constraints(band, soft_weight=1e-3)
    return m, ex, soft, {"TZon_zon": 290.0, "TMas_zon": 290.0}


def _run(m, ex, constraints, x0):
    problem = Problem(m, "cost", 48, 900.0, constraints)
    res = run_closed_loop(
        ModelSystem(m, x0, output_step=900.0),
        m,
        problem,
        ex,
        START,
        START + pd.Timedelta("10h"),
        estimator="plant",
        x_init=x0,
    )
    return res.controls["conHea_zon"].to_numpy()


def test_rate_limit_on_a_control_holds_across_control_steps():
    m, ex, band, x0 = _case()
    free = _run(m, ex, band, x0)
    # without the limit, the cheap-hour preheat switches the heater by more than STEP at once
    assert np.abs(np.diff(free)).max() > 3 * STEP
    ramp = [
        Constraint("conHea_zon", "dLTE", STEP / 900.0),
        Constraint("conHea_zon", "dGTE", -STEP / 900.0),
    ]
    limited = _run(m, ex, [*band, *ramp], x0)
    # every applied change, each one planned by a different solve, keeps the limit
    # (1e-7: HiGHS's feasibility tolerance on a signal of order 1)
    assert np.abs(np.diff(limited)).max() <= STEP + 1e-7
    assert np.abs(np.diff(limited)).max() == pytest.approx(STEP, abs=1e-7)  # and it binds


def test_first_move_binds_against_the_previous_control():
    m, ex, band, x0 = _case()
    ramp = Constraint("conHea_zon", "dLTE", STEP / 900.0)
    problem = Problem(m, "cost", 48, 900.0, [*band, ramp])
    t = START + pd.Timedelta("5h")  # cheap hour before the band rises: heat at once
    free = problem.solve(x0, ex, start=t)
    assert free.controls["conHea_zon"].iloc[0] > 2 * STEP
    held = problem.solve(x0, ex, start=t, previous={"conHea_zon": 0.0})
    assert held.controls["conHea_zon"].iloc[0] <= STEP + 1e-7
    assert held.objective >= free.objective - 1e-9  # a tighter problem costs no less
    with pytest.raises(Exception, match="conHea_foo"):
        problem.solve(x0, ex, start=t, previous={"conHea_foo": 0.0})
