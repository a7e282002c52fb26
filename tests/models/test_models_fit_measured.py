"""Fits that hold on measured data: hourly samples (first-order hold), gaps, outliers, priors."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from core.models import Link, Network, Node, RCModel, estimate, parameter_table, simulate
from core.models.network import Gain


def _truth_data(model, synth, noise=0.0, seed=0, days=3):
    ex, u = synth(model, days=days, seed=seed)
    x0 = {s: (293.0 if s.startswith("TZon") else 291.0) for s in model.states}
    sim = simulate(model, ex, u, x0)
    outs = [o for o in model.outputs if o.startswith("TZon")]
    meas = sim[outs].copy()
    if noise:
        meas += np.random.default_rng(seed + 100).normal(0, noise, meas.shape)
    return ex, u, meas, outs, x0


def _off_by_three(model):
    return model.with_parameters(
        {
            n: model.parameters.at[n, "Value"] * (3.0 if i % 2 else 1.0 / 3.0)
            for i, n in enumerate(model.free_parameters)
        }
    )


def _simple_rc(c=3e5, r=0.03):
    """MPCPy's SimpleRC: one capacitance, one resistance to ambient, a heat input [W]."""
    net = Network(
        nodes=(Node("TZon_zon", "C"),),
        links=(Link("TZon_zon", "weaTDryBul", "R"),),
        gains=(Gain("TZon_zon", "QHea_zon"),),
        controls=(("QHea_zon", (0.0, 5000.0)),),
    )
    rows = [("C", True, c, 1e4, 1e7, "J/K"), ("R", True, r, 1e-3, 1.0, "K/W")]
    return RCModel(net, parameter_table(rows))


def test_simple_rc_from_hourly_samples_within_1pct():
    C, R = 1e5, 0.01  # [J/K], [K/W]: tau = 1000 s, far below the 1 h step
    days, step = 3, 3600.0
    t = np.arange(days * 24 + 1) * step
    rng = np.random.default_rng(7)
    heat = np.repeat(rng.choice([0.0, 400.0, 800.0, 1200.0], size=days * 8), 3)  # 3-hour steps
    heat = np.append(heat, heat[-1])

    def ambient(s):  # a daily cycle plus a slower swing [K]
        return 278.15 + 5 * np.sin(2 * np.pi * s / 86400) + 2 * np.sin(2 * np.pi * s / 259200)

    # the exact solution of C x' = (Ta(t) - x)/R + q with q held over each hour: the periodic
    # response to each sine of the ambient plus a decaying transient (an independent answer)
    tau = R * C

    def particular(s, q):
        out = 278.15 + R * q
        for amp, period in ((5.0, 86400.0), (2.0, 259200.0)):
            w = 2 * np.pi / period
            out = out + amp * (np.sin(w * s) - w * tau * np.cos(w * s)) / (1 + (w * tau) ** 2)
        return out

    x, truth = 293.15, [293.15]
    for k in range(len(t) - 1):
        x = particular(t[k + 1], heat[k]) + (x - particular(t[k], heat[k])) * np.exp(-step / tau)
        truth.append(x)
    idx = pd.date_range("2026-01-05", periods=len(t), freq="1h", tz="UTC")
    ex = pd.DataFrame({"weaTDryBul": ambient(t)}, index=idx)
    u = pd.DataFrame({"QHea_zon": heat}, index=idx)
    meas = pd.DataFrame({"TZon_zon": truth}, index=idx)
    res = estimate(_simple_rc(), meas, ex, (idx[0], idx[-1]), ["TZon_zon"], u)
    c_hat, r_hat = res.parameters.at["C", "Value"], res.parameters.at["R", "Value"]
    # what remains is the ambient's curvature between the hourly samples (linear interpolation
    # of the 5 K daily sine errs by up to 5 (2 pi/24)^2/8 = 0.04 K): 1 % is the bar
    assert c_hat == pytest.approx(C, rel=0.01)
    assert r_hat == pytest.approx(R, rel=0.01)
    assert res.rmse["TZon_zon"] < 0.05
    # the same data simulated with the ambient held over each hour would miss by far more
    held = simulate(res.model, ex, u, x0=res.x0)
    assert np.sqrt(np.mean((held["TZon_zon"] - meas["TZon_zon"]) ** 2)) < 0.05


def test_a_fit_across_a_gap_gives_each_segment_its_own_state(synth):
    from core.models import two_r_two_c

    truth = two_r_two_c(solar="Sou")
    ex, u, meas, outs, x0 = _truth_data(truth, synth, days=3)
    states = simulate(truth, ex, u, x0)
    gap = (ex.index >= ex.index[200]) & (ex.index < ex.index[260])  # 10 hours
    ex_gap, u_gap = ex.loc[~gap], u.loc[~gap]  # inputs unknown in the gap: rows removed
    meas_gap = meas.copy()
    meas_gap.loc[gap] = np.nan  # the logger kept writing rows, without values
    period = (ex.index[0], ex.index[-1])
    res = estimate(_off_by_three(truth), meas_gap, ex_gap, period, outs, u_gap)
    assert len(res.segments) == 2 and res.segments[1][0] == ex.index[260]
    assert any("2 segments" in n for n in res.notes)
    rel = (res.parameters["Value"] / truth.parameters["Value"] - 1).abs()
    assert rel.max() < 1e-3, rel.sort_values().tail()  # exact data: only tolerances remain
    second = res.x0_segments[1]
    for s in truth.states:  # the unmeasured mass too: the model carries it through the data
        assert second[s] == pytest.approx(states.at[ex.index[260], s], abs=1e-3)
    # bridging the gap instead (gap=None) runs the model on inputs interpolated across the
    # missing 10 hours, which are wrong there: the fit is pulled off the truth
    bridged = estimate(_off_by_three(truth), meas_gap, ex_gap, period, outs, u_gap, gap=None)
    rel_b = (bridged.parameters["Value"] / truth.parameters["Value"] - 1).abs()
    assert len(bridged.segments) == 1 and rel_b.max() > 10 * max(rel.max(), 1e-5)


def test_robust_loss_resists_outliers(synth):
    from core.models import two_r_two_c

    truth = two_r_two_c()
    ex, u, meas, outs, _ = _truth_data(truth, synth, noise=0.03, days=3)
    rng = np.random.default_rng(11)
    spikes = rng.choice(len(meas), size=len(meas) // 50, replace=False)  # 2 % bad readings
    bad = meas.copy()
    bad.iloc[spikes, 0] += rng.choice([-1, 1], size=len(spikes)) * 4.0
    period = (ex.index[0], ex.index[-1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = estimate(truth, bad, ex, period, outs, u, max_rmse=5)
        robust = estimate(truth, bad, ex, period, outs, u, loss="soft_l1", loss_scale=0.1)
    free = list(truth.free_parameters)

    def err(res):
        return float(
            (res.parameters.loc[free, "Value"] / truth.parameters.loc[free, "Value"] - 1)
            .abs()
            .max()
        )

    # 4 K spikes on 2 % of samples pull least squares off; soft_l1 (scale 0.1 K) caps each
    # spike's pull, so the robust fit lands several times closer to the truth
    assert err(robust) < 0.5 * err(plain)
    assert err(robust) < 0.05


def test_prior_keeps_unidentifiable_parameters_at_the_template_values():
    from core.models import two_r_two_c

    truth = two_r_two_c()
    idx = pd.date_range("2026-01-01", periods=289, freq="600s", tz="UTC")
    ex = pd.DataFrame({"weaTDryBul": 270.0, "intConGai_zon": 0.0, "intRadGai_zon": 0.0}, index=idx)
    u = pd.DataFrame({"conHea_zon": 0.5}, index=idx)
    r_true = truth.parameters.at["RExt_zon", "Value"]
    t_eq = 270.0 + 0.5 * 4000 * r_true * 1.2  # the envelope is 20 % more resistive
    meas = simulate(truth, ex, u, t_eq)[["TZon_zon"]] + 0.0
    meas["TZon_zon"] = t_eq
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = estimate(truth, meas, ex, (idx[0], idx[-1]), ["TZon_zon"], u, prior=0.5)
    # steady data fix RExt (the steady state); the capacities have only the prior to go by
    assert res.parameters.at["RExt_zon", "Value"] == pytest.approx(1.2 * r_true, rel=0.02)
    for name in ("CAir_zon", "CMas_zon"):
        assert res.parameters.at[name, "Value"] == pytest.approx(
            truth.parameters.at[name, "Value"], rel=0.05
        )
