"""Fourteen January days on the sample emulator: MPC against the thermostat baseline.

Same FMU, period, comfort band and KPIs for both. MPC: cost minimisation (time-of-use price x5
18:00-21:00 local) over a 24 h horizon at 15-min steps on the fitted RC model, Kalman filter,
comfort band as soft bounds priced at 2e-4 $/(K.s) (0.72 $ per K.h). Thermostat: PI on
the lower bound + 0.5 K at the same 15-min steps. The emulator runs with a 60 s communication
step, so the trapezoidal KPIs see each held power at its own price.

Measured on this setup (14-day runs, one per weight): thermostat 33.7 K.h/zone,
0.689 $/m2; MPC at 2e-5 $/(K.s) 17.3 K.h/zone, 0.633 $/m2 (cheap but cold); at 2e-4 2.4 K.h/zone,
0.680 $/m2; at the sample study's 1e-3 (3.6 $/K.h) 2.0 K.h/zone but 0.704 $/m2, dearer than the
thermostat, which saves by being cold every morning. 2e-4 is the weight at which MPC is both
cheaper and far more comfortable, so that is the claim tested here.
"""

from __future__ import annotations

import pandas as pd
import pytest

from core.control import Thermostat, run_baseline, run_closed_loop
from core.exodata import comfort_band, comfort_constraints
from core.models import KalmanFilter
from core.optimization import Problem
from core.systems import FMUSystem

START = pd.Timestamp("2017-01-09 06:00", tz="UTC")  # Monday 00:00 local
END = START + pd.Timedelta(days=14)


@pytest.mark.slow
def test_mpc_cheaper_than_thermostat_at_no_more_discomfort(sample_study):
    s = sample_study
    idx = pd.date_range(START - pd.Timedelta("1D"), END + pd.Timedelta("2D"), freq="15min")
    band = comfort_band(idx, list(s.zones), (295.15, 298.15), (289.15, 303.15), (8.0, 18.0), s.tz)
    problem = Problem(s.model, "cost", 96, 900.0, comfort_constraints(band, soft_weight=2e-4))
    x_init = {f"TZon_{z}": 294.15 for z in s.zones}
    with FMUSystem(s.fmu, step=60.0) as system:
        mpc = run_closed_loop(
            system,
            s.model,
            problem,
            s.exogenous,
            START,
            END,
            estimator=KalmanFilter(s.model, 900.0, q=1e-2),
            x_init=x_init,
        )
    with FMUSystem(s.fmu, step=60.0) as system:
        base = run_baseline(
            system, Thermostat(band, offset=0.5), s.exogenous, START, END, 900.0, x_init=x_init
        )
    km = mpc.kpis(band, s.exogenous["price"], s.area)
    kb = base.kpis(band, s.exogenous["price"], s.area)
    print("MPC", km, "thermostat", kb)
    assert len(mpc.steps) == 14 * 96 and mpc.steps["success"].all()
    assert km["cost_tot"] < kb["cost_tot"]
    # low discomfort, not merely no more than the thermostat's: the residual 2.4 K.h/zone is
    # model mismatch at the band's edge (the optimum rides on the bound); 3 K.h/zone leaves 25 %
    assert km["tdis_tot"] < 3.0 < kb["tdis_tot"] / 10
    # the controller's one-step predictions of the emulator stay within 0.1 K RMS
    err = mpc.steps[[c for c in mpc.steps.columns if c.startswith("err:")]]
    assert float((err**2).mean().mean()) ** 0.5 < 0.1
    assert 0 < km["time_rat"] < 1e-3
