"""The closed loops record the plant finely, independent of the control step, so the KPIs are
the exact integrals of what the plant did (checked against a 30-second re-record)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control import FixedSchedule, ModelSystem, Thermostat, run_baseline, run_closed_loop
from core.errors import DataError
from core.exodata import comfort_band, comfort_constraints, time_of_use
from core.models import KalmanFilter, two_r_two_c
from core.optimization import Problem
from core.systems import FMUSystem

TZ = "America/Chicago"


def test_record_step_samples_a_coarse_plant_every_minute():
    m = two_r_two_c(zone="zon", area=40.0, heater="signal")
    start = pd.Timestamp("2017-01-02 12:00", tz="UTC")
    idx = pd.date_range(start, start + pd.Timedelta("1D"), freq="15min")
    ex = pd.DataFrame({"weaTDryBul": 270.0, "intConGai_zon": 0.0, "intRadGai_zon": 0.0}, idx)
    band = comfort_band(idx, ["zon"], (295.15, 298.15), (289.15, 303.15), (8, 18), TZ)
    x0 = {"TZon_zon": 294.0, "TMas_zon": 294.0}
    end = start + pd.Timedelta("2h")
    thermostat = Thermostat(band, offset=0.5)
    coarse = ModelSystem(m, x0, output_step=1800.0)
    fine = run_baseline(coarse, thermostat, ex, start, end, 1800.0, x_init=x0, record_step=60.0)
    gaps = np.diff(fine.measurements.index).astype("timedelta64[ms]").astype(float) / 1e3
    assert (gaps == 60.0).all() and fine.record_step == 60.0
    # the same run on a plant that reports every minute by itself: the same record (exact ZOH)
    ref = run_baseline(ModelSystem(m, x0, output_step=60.0), thermostat, ex, start, end, 1800.0,
                       x_init=x0)  # fmt: skip
    cols = ["TZon_zon", "PTot"]
    assert np.allclose(fine.measurements[cols], ref.measurements[cols], rtol=0, atol=1e-9,
                       equal_nan=True)  # fmt: skip
    with pytest.raises(DataError, match="record step must divide"):
        run_baseline(coarse, thermostat, ex, start, end, 1800.0, x_init=x0, record_step=700.0)


def test_sample_kpis_match_a_30_second_rerecord(sample_study):
    """One day of the sample study's control (cost, 30-min steps, x5 tariff 16-20 h, band
    22-25 degC occupied, soft at 3.6 $/K.h) on the emulator recorded every 60 s, against the
    same applied controls replayed on the emulator recorded every 30 s (BOPTEST's sampling)."""
    s = sample_study
    start = pd.Timestamp("2017-01-10 06:00", tz="UTC")  # Tuesday 00:00 local
    end = start + pd.Timedelta("1D")
    idx = pd.date_range(start - pd.Timedelta("1D"), end + pd.Timedelta("2D"), freq="10min")
    band = comfort_band(idx, list(s.zones), (295.15, 298.15), (289.15, 303.15), (8.0, 18.0), s.tz)
    exo = s.exogenous.drop(columns="price").join(
        time_of_use(s.exogenous.index, 0.12 / 3.6e6, [(16.0, 20.0, 5.0)], s.tz)
    )
    problem = Problem(s.model, "cost", 48, 1800.0, comfort_constraints(band, soft_weight=1e-3))
    x_init = {f"TZon_{z}": 296.65 for z in s.zones}
    runs = {}
    with FMUSystem(s.fmu, step=60.0) as system:
        runs["mpc"] = run_closed_loop(system, s.model, problem, exo, start, end,
                                      estimator=KalmanFilter(s.model, 1800.0), x_init=x_init)
        runs["thermostat"] = run_baseline(system, Thermostat(band), exo, start, end, 1800.0,
                                          x_init=x_init)  # fmt: skip
    with FMUSystem(s.fmu, step=30.0) as fine:
        for name, run in runs.items():
            assert run.record_step == 60.0
            replay = run_baseline(fine, FixedSchedule(run.controls), exo, start, end, 1800.0,
                                  x_init=x_init)  # fmt: skip
            assert replay.record_step == 30.0
            got = run.kpis(band, exo["price"], s.area)
            exact = replay.kpis(band, exo["price"], s.area)
            # held power and price: exact on either record (only the emulator's own 30-s vs
            # 60-s input hold separates them, far below 1e-6 for a power set by the controls)
            for kpi in ("ener_tot", "cost_tot", "pele_tot"):
                assert got[kpi] == pytest.approx(exact[kpi], rel=1e-6), (name, kpi)
            # temperatures by the trapezoid at 60 s: within 1 % of the 30-s record (or 0.005
            # K.h/zone for a nearly comfortable run, where 1 % is below what a test can tell)
            assert got["tdis_tot"] == pytest.approx(exact["tdis_tot"], rel=0.01, abs=5e-3), name
            assert got["coverage"] == exact["coverage"] == 1.0
