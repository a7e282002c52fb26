"""Adaptive MPC: re-estimating the model in the loop pulls wrong parameters toward the plant's."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from core.control import Adaptive, ModelSystem, run_closed_loop
from core.exodata import comfort_band, comfort_constraints, time_of_use
from core.models import two_r_two_c
from core.optimization import Problem

TZ = "America/Chicago"
START = pd.Timestamp("2017-01-02 06:00", tz="UTC")


def test_adaptive_reestimation_reduces_prediction_error():
    plant = two_r_two_c(zone="zon", area=40.0, heater="signal")
    wrong = plant.with_parameters(
        {
            "RExt_zon": plant.parameters.at["RExt_zon", "Value"] * 2.5,
            "CAir_zon": plant.parameters.at["CAir_zon", "Value"] * 0.4,
        }
    )
    idx = pd.date_range(START, START + pd.Timedelta(days=4), freq="15min")
    t = (idx - idx[0]).total_seconds().to_numpy()
    ex = pd.DataFrame(
        {
            "weaTDryBul": 268.15 + 6 * np.sin(2 * np.pi * (t / 86400 - 0.4)),
            "intConGai_zon": 300.0 * (np.sin(2 * np.pi * t / 86400 * 3) > 0),
            "intRadGai_zon": 0.0,
        },
        index=idx,
    ).join(time_of_use(idx, 0.1 / 3.6e6, [(18, 21, 5.0)], TZ))
    band = comfort_band(idx, ["zon"], (295.15, 298.15), (291.15, 303.15), (8, 18), TZ)
    problem = Problem(
        wrong,
        "cost",
        48,
        900.0,
        comfort_constraints(band),
        on_infeasible="soften",
        soften_weight=1e-3,
    )
    x0 = {"TZon_zon": 294.0, "TMas_zon": 294.0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # bound-hit notes of the estimator
        res = run_closed_loop(
            ModelSystem(plant, x0, output_step=900.0),
            wrong,
            problem,
            ex,
            START,
            START + pd.Timedelta(days=3),
            estimator="plant",
            adaptive=Adaptive(every_days=1.0, window_days=1.0),
            x_init=x0,
        )
    hist = res.parameters
    assert len(hist) == 2  # re-fits after day 1 and day 2
    true_r = plant.parameters.at["RExt_zon", "Value"]
    first_r = wrong.parameters.at["RExt_zon", "Value"]
    # the outdoor resistance, 2.5x off at the start, comes within 20 % of the plant's
    assert (
        abs(np.log(hist["RExt_zon"].iloc[-1] / true_r))
        < np.log(1.2)
        < abs(np.log(first_r / true_r))
    )
    err = res.steps["err:TZon_zon"]
    day1 = err[err.index < START + pd.Timedelta(days=1)]
    day3 = err[err.index >= START + pd.Timedelta(days=2)]
    rms = lambda e: float(np.sqrt(np.mean(np.square(e))))  # noqa: E731
    assert rms(day3) < 0.5 * rms(day1)
    assert np.isfinite(hist["rmse_before"]).all() and (hist["rmse_fit"] < hist["rmse_before"]).all()
