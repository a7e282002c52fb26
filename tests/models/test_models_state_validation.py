"""Kalman filter and validation metrics against independent answers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.linalg import solve_discrete_are

from core.models import (
    KalmanFilter,
    filter_states,
    lbnl71t,
    simulate,
    two_r_two_c,
    validate,
    verdict,
)
from core.models.validation import _metrics


def test_kalman_gain_converges_to_the_riccati_solution():
    m = two_r_two_c()
    kf = KalmanFilter(m, 600.0, q=1e-4, r=0.05**2)
    kf.reset([293.0, 290.0])
    u, d = np.array([0.5]), np.array([270.0, 0.0, 0.0])
    for _ in range(2000):
        kf.update([293.0], u, d)
    # independent answer: the stationary a priori covariance from scipy's discrete ARE
    P_prior = solve_discrete_are(kf.Ad.T, kf.C.T, kf.Q, kf.R)
    P_post = P_prior - P_prior @ kf.C.T @ np.linalg.solve(
        kf.C @ P_prior @ kf.C.T + kf.R, kf.C @ P_prior
    )
    np.testing.assert_allclose(kf.P, P_post, rtol=1e-6)


def test_kalman_filter_finds_unmeasured_mass_temperatures(synth):
    m = lbnl71t()
    ex, u = synth(m, days=2, seed=5)
    x_true0 = {s: (293.0 if s.startswith("TZon") else 289.0) for s in m.states}
    truth = simulate(m, ex, u, x_true0)
    outs = [f"TZon_{z}" for z in m.zones]
    rng = np.random.default_rng(0)
    y = truth[outs].to_numpy() + rng.normal(0, 0.05, (len(truth), 3))
    kf = KalmanFilter(m, 600.0, q=1e-5, r=0.05**2, p0=9.0)
    kf.reset({s: 293.0 for s in m.states})  # masses start 4 K off
    X = filter_states(kf, y, u[list(m.controls)].to_numpy(), ex[list(m.disturbances)].to_numpy())
    mass = [m.states.index(f"TMas_{z}") for z in m.zones]
    err_start = np.abs(X[0, mass] - truth.iloc[0][[f"TMas_{z}" for z in m.zones]].to_numpy())
    err_end = np.abs(X[-36:, mass] - truth.iloc[-36:][[f"TMas_{z}" for z in m.zones]].to_numpy())
    assert err_start.min() > 3.0
    # after a day and a half the mass estimate is within 0.2 K (the mass is observed through the
    # air; its steady estimation error std from P is ~0.05 K)
    assert err_end.max() < 0.2
    air = [m.states.index(o) for o in outs]
    # filtered air temperatures are better than the raw 0.05 K measurements
    assert np.sqrt(np.mean((X[-144:, air] - truth[outs].to_numpy()[-144:]) ** 2)) < 0.05


def test_metrics_match_hand_computation():
    m = np.array([294.15, 295.15, 296.15, 297.15])  # 21..24 degC, mean 22.5 degC
    s = m - np.array([0.1, -0.1, 0.3, 0.1])
    got = _metrics(m, s, celsius=True)
    e = np.array([0.1, -0.1, 0.3, 0.1])
    assert got["RMSE"] == pytest.approx(np.sqrt(np.mean(e**2)))
    assert got["CVRMSE"] == pytest.approx(np.sqrt(np.sum(e**2) / 3) / 22.5 * 100)
    assert got["NMBE"] == pytest.approx(0.4 / (3 * 22.5) * 100)


def test_validate_a_perfect_model_and_the_verdict(synth):
    truth = lbnl71t()
    ex, u = synth(truth, days=2, seed=7)
    x0 = {s: 292.0 for s in truth.states}
    sim = simulate(truth, ex, u, x0)
    outs = [f"TZon_{z}" for z in truth.zones]
    rng = np.random.default_rng(1)
    meas = sim[outs] + rng.normal(0, 0.05, (len(sim), 3))
    day2 = (ex.index[144], ex.index[-1])
    res = validate(
        truth, meas, ex, day2, outs, x0=sim.iloc[144][list(truth.states)].to_dict(), controls=u
    )
    # the true model: every error is the 0.05 K noise (3-sigma band of the RMSE of 145 samples)
    assert res.metrics["RMSE"].between(0.05 * 0.82, 0.05 * 1.18).all()
    assert res.metrics["RMSE_24h"].between(0.05 * 0.82, 0.05 * 1.18).all()
    assert res.metrics["NMBE"].abs().max() < 0.2
    assert set(res.series) == {"measured", "predicted"}
    v = verdict(res)
    assert v.passed and "ready for MPC" in v.sentence
    # a model 2x off in its envelope resistances fails the 0.5 K criterion and says why
    bad = truth.with_parameters(
        {f"RInf_{z}": truth.parameters.at[f"RInf_{z}", "Value"] * 3 for z in truth.zones}
    )
    rb = validate(
        bad, meas, ex, day2, outs, x0=sim.iloc[144][list(truth.states)].to_dict(), controls=u
    )
    vb = verdict(rb)
    assert not vb.passed and "not good enough" in vb.sentence and "K > 0.5 K" in vb.sentence
    # 24-hour-ahead predictions restart from the filtered state, so they beat the free run
    assert (rb.metrics["RMSE_24h"] < rb.metrics["RMSE"]).all()
    free = validate(truth, meas, ex, day2, outs, controls=u)
    assert free.notes and "initial state" in free.notes[0]


def test_verdict_on_a_metrics_table():
    t = pd.DataFrame(
        {
            "RMSE": [0.3, 0.2],
            "CVRMSE": [1.0, 45.0],
            "NMBE": [0.5, 2.0],
            "RMSE_24h": [0.3, 0.2],
            "n": [10, 10],
        },
        index=["TZon_a", "TZon_b"],
    )
    v = verdict(t)
    assert not v.passed and "TZon_b" in v.sentence and "Guideline 14" in v.sentence
    assert bool(v.table.at["TZon_a", "passed"])
