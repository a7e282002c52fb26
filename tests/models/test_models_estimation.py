"""Estimation on data simulated by the templates themselves (independent answer: the truth)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError, EstimationError
from core.exodata import read_parameters, write_parameters
from core.models import (
    EstimationWarning,
    envelope,
    estimate,
    lbnl71t,
    simulate,
    two_r_two_c,
)
from core.models._data import grid_for
from core.models._shooting import Shooting
from core.models.rcmodel import simulate_arrays


def _truth_data(model, synth, noise=0.0, seed=0, days=3):
    ex, u = synth(model, days=days, seed=seed)
    x0 = {s: (293.0 if s.startswith("TZon") else 291.0) for s in model.states}
    sim = simulate(model, ex, u, x0)
    outs = [o for o in model.outputs if o.startswith("TZon")]
    meas = sim[outs].copy()
    if noise:
        rng = np.random.default_rng(seed + 100)
        meas += rng.normal(0, noise, meas.shape)
    return ex, u, meas, outs, x0


def _off_by_three(model):
    """Every free parameter 3x too high or 3x too low (alternating)."""
    return model.with_parameters(
        {
            n: model.parameters.at[n, "Value"] * (3.0 if i % 2 else 1.0 / 3.0)
            for i, n in enumerate(model.free_parameters)
        }
    )


@pytest.mark.parametrize(
    "factory", [lambda: two_r_two_c(solar="Sou"), envelope, lambda: lbnl71t(wall_node=False)]
)
def test_noise_free_fit_from_3x_guesses_recovers_parameters_within_1pct(synth, factory):
    truth = factory()
    ex, u, meas, outs, x0 = _truth_data(truth, synth)
    period = (ex.index[0], ex.index[-1])
    with np.errstate(all="ignore"):
        res = estimate(_off_by_three(truth), meas, ex, period, outs, u)
    assert not res.warnings, res.warnings  # the diagnostics call every parameter identifiable
    rel = (res.parameters["Value"] / truth.parameters["Value"] - 1).abs()
    # exact data: only the 1e-12 stopping tolerances and rounding remain, so 1 % (the issue's
    # bar) is a loose ceiling; 1e-4 shows it is far from marginal
    assert rel.max() < 1e-2
    assert rel.max() < 1e-4, rel.sort_values().tail()
    for s, v in x0.items():
        assert res.x0[s] == pytest.approx(v, abs=1e-3)
    assert max(res.rmse.values()) < 1e-4
    assert res.time_s < 30 and res.iterations > 0 and res.status.startswith("converged")


def test_noisy_fit_rmse_equals_noise_and_covariance_covers_truth(synth):
    truth = lbnl71t(wall_node=False)
    sigma = 0.05  # [K]
    ex, u, meas, outs, _ = _truth_data(truth, synth, noise=sigma, seed=3)
    res = estimate(_off_by_three(truth), meas, ex, (ex.index[0], ex.index[-1]), outs, u)
    assert not res.warnings, res.warnings
    rmse = np.sqrt(np.mean(np.square(res.residuals.to_numpy())))
    # expected sigma * sqrt((n - k)/n) = 0.990 sigma (n = 1299 residuals, k = 25 unknowns); its
    # sampling spread is sigma/sqrt(2n) = 2 %, so +-6 % is a 3-sigma band
    assert rmse == pytest.approx(sigma * np.sqrt((1299 - 25) / 1299), rel=0.06)
    free = list(truth.free_parameters)
    est = res.parameters.loc[free, "Value"]
    std = np.sqrt(res.parameters.loc[free, "Covariance"])
    assert np.isfinite(std).all()
    z = ((est - truth.parameters.loc[free, "Value"]) / std).abs()
    # with a correct covariance, |z| > 3.5 has probability 5e-4 per parameter: allow one outlier
    assert (z > 3.5).sum() <= 1, z.sort_values().tail()


def test_exact_jacobian_matches_finite_differences(synth):
    m = lbnl71t()
    ex, u, meas, outs, _ = _truth_data(m, synth, days=1)
    grid = grid_for(m, meas, ex, (ex.index[0], ex.index[-1]), outs, u)
    free = [i for i, n in enumerate(m.parameters.index) if m.parameters.at[n, "Free"]]
    prob = Shooting(m, [grid], free, m.p[free], {})
    theta = np.concatenate([np.full(len(free), 0.1), np.full(len(m.states), 292.0)])
    r, J = prob(theta)
    # second method: the FOH simulation (scipy expm) with central differences, h = 1e-6
    out_idx = [m.outputs.index(o) for o in outs]

    def resid(th):
        p = m.p.copy()
        p[free] = m.p[free] * np.exp(th[: len(free)])
        _, Y = simulate_arrays(
            m, np.full(len(grid.index) - 1, grid.dt), grid.U, grid.D, th[len(free) :], p
        )
        return (Y[:, out_idx] - grid.Y).ravel()

    np.testing.assert_allclose(r, resid(theta), atol=1e-8)
    for j in (0, 3, 7, len(free) + 1):
        e = np.zeros_like(theta)
        e[j] = 1e-6
        fd = (resid(theta + e) - resid(theta - e)) / 2e-6
        # central-difference error ~h^2 * r''' plus roundoff 1e-13/h ~ 1e-7 K per unit step
        np.testing.assert_allclose(J[:, j], fd, atol=1e-5)


def test_unidentifiable_fit_warns_with_the_parameters(synth):
    truth = two_r_two_c()
    idx = pd.date_range("2026-01-01", periods=289, freq="600s", tz="UTC")
    # steady data: constant weather, no gains, constant heater; only the steady state is seen
    ex = pd.DataFrame({"weaTDryBul": 270.0, "intConGai_zon": 0.0, "intRadGai_zon": 0.0}, index=idx)
    u = pd.DataFrame({"conHea_zon": 0.5}, index=idx)
    t_eq = 270.0 + 0.5 * 4000 * truth.parameters.at["RExt_zon", "Value"]
    meas = simulate(truth, ex, u, t_eq)[["TZon_zon"]]
    with pytest.warns(EstimationWarning, match=r"unidentifiable|poorly identifiable|bound"):
        res = estimate(_off_by_three(truth), meas, ex, (idx[0], idx[-1]), ["TZon_zon"], u)
    assert any("CAir_zon" in w or "CMas_zon" in w for w in res.warnings)


def test_wall_node_envelope_is_flagged(synth):
    truth = envelope(wall_node=True)
    ex, u, meas, outs, _ = _truth_data(truth, synth, noise=0.05)
    with pytest.warns(EstimationWarning):  # 100 iterations: it crawls along a flat valley
        res = estimate(truth, meas, ex, (ex.index[0], ex.index[-1]), outs, u, max_iter=100)
    assert any("identifiable" in w or "bound" in w for w in res.warnings), res.warnings


def test_bound_hit_is_reported(synth):
    truth = two_r_two_c()
    ex, u, meas, outs, _ = _truth_data(truth, synth, days=2)
    r_true = truth.parameters.at["RExt_zon", "Value"]
    table = truth.parameters.copy()
    table.loc["RExt_zon", ["Value", "Minimum", "Maximum"]] = [r_true / 2, r_true / 10, r_true * 0.8]
    guess = truth.with_table(table)
    with pytest.warns(EstimationWarning, match="'RExt_zon' hit its upper bound"):
        estimate(guess, meas, ex, (ex.index[0], ex.index[-1]), outs, u)


def test_failed_fit_raises_estimation_error(synth):
    truth = two_r_two_c()
    ex, u, meas, outs, _ = _truth_data(truth, synth, days=1)
    celsius = meas - 273.15  # a unit slip: the fit cannot follow and must say so
    with pytest.raises(EstimationError, match=r"misses TZon_zon by .* expected kelvin"):
        estimate(_off_by_three(truth), celsius, ex, (ex.index[0], ex.index[-1]), outs, u)
    with pytest.warns(EstimationWarning, match="stopped after 2 iterations"):
        estimate(
            _off_by_three(truth),
            meas,
            ex,
            (ex.index[0], ex.index[-1]),
            outs,
            u,
            max_iter=2,
            max_rmse=50,
        )
    fixed = truth.parameters.copy()
    fixed["Free"] = False
    with pytest.raises(EstimationError, match="no free parameter"):
        estimate(truth.with_table(fixed), meas, ex, (ex.index[0], ex.index[-1]), outs, u)
    with pytest.raises(DataError, match="column 'TZon_nope'"):
        estimate(truth, meas, ex, (ex.index[0], ex.index[-1]), ["TZon_nope"], u)


def test_multistart_keeps_the_start_that_predicts_the_held_out_tail_best(synth):
    truth = two_r_two_c(solar="Sou")
    ex, u, meas, outs, _ = _truth_data(truth, synth, noise=0.05, days=2)
    calls = []
    period = (ex.index[0], ex.index[-1])
    res = estimate(
        truth, meas, ex, period, outs, u, n_starts=4,
        progress=lambda f, msg: calls.append((f, msg)),
    )
    assert len(res.starts) == 4 and len(res.holdout) == 4
    # the start kept is the one with the lowest error on the held-out quarter, not on training
    assert res.start == int(np.nanargmin(res.holdout))
    assert any("held-out" in n for n in res.notes)
    assert calls[-1][0] == pytest.approx(1.0) and all(0 <= f <= 1 for f, _ in calls)
    assert "held-out RMSE" in calls[-1][1]
    # refitted on the whole period: the noise level remains (0.05 K, +-20 % for 2 days)
    assert max(res.rmse.values()) == pytest.approx(0.05, rel=0.2)
    plain = estimate(truth, meas, ex, period, outs, u, n_starts=4, holdout=None)
    assert plain.holdout == [] and plain.start == int(np.nanargmin(plain.starts))
    assert plain.objective == pytest.approx(np.nanmin(plain.starts))


def test_parameter_table_roundtrips_through_mpcpy_csv(tmp_path, synth):
    truth = two_r_two_c()
    ex, u, meas, outs, _ = _truth_data(truth, synth, noise=0.05, days=2)
    res = estimate(truth, meas, ex, (ex.index[0], ex.index[-1]), outs, u)
    path = tmp_path / "parameters.csv"
    write_parameters(res.parameters, path)
    header = path.read_text().splitlines()[0]
    assert header.replace(" ", "") == "Name,Free,Value,Minimum,Maximum,Covariance,Unit"
    back = read_parameters(path)
    again = truth.with_table(back)
    np.testing.assert_allclose(again.p, res.model.p, rtol=1e-9)
    free = list(truth.free_parameters)
    np.testing.assert_allclose(
        back.loc[free, "Covariance"], res.parameters.loc[free, "Covariance"], rtol=1e-9
    )


def test_hourly_weather_is_interpolated_and_gaps_are_named(synth):
    truth = two_r_two_c()
    ex, u, meas, outs, _ = _truth_data(truth, synth, days=2)
    hourly = ex.iloc[::6]  # the 10-minute truth sampled hourly, as an EPW would give it
    res = estimate(truth, meas, hourly, (ex.index[0], ex.index[-1]), outs, u)
    # hourly samples turn the office-hour steps of the gains into one-hour ramps and smooth the
    # outdoor random walk: the fit then misses by ~0.07 K; 0.1 K bounds that input error
    assert max(res.rmse.values()) < 0.1
    short = hourly.loc[: ex.index[150]]
    with pytest.raises(DataError, match="does not cover the period"):
        estimate(truth, meas, short, (ex.index[0], ex.index[-1]), outs, u)


@pytest.mark.parametrize("solver", ["trf", "lm"])
def test_long_fits_report_their_iterations(synth, monkeypatch, solver):
    """A fit reports its iterations while it runs (a year of data fits for minutes), with
    fractions that grow within the start's share and end at 1."""
    import core.models.estimation as est

    monkeypatch.setattr(est, "PROGRESS_EVERY", 0.0)  # every iteration, not once a second
    truth = two_r_two_c(solar="Sou")
    ex, u, meas, outs, _ = _truth_data(truth, synth, noise=0.05, days=1)
    calls = []
    res = estimate(_off_by_three(truth), meas, ex, (ex.index[0], ex.index[-1]), outs, u,
                   solver=solver, progress=lambda f, msg: calls.append((f, msg)))  # fmt: skip
    ticks = [(f, m) for f, m in calls if "iteration" in m]
    assert len(ticks) >= 3, calls
    assert ticks[0][1] == "start 1 of 1: iteration 1 (at most 300)"
    fractions = [f for f, _ in ticks]
    assert fractions == sorted(fractions) and fractions[0] > 0 and fractions[-1] <= 1
    assert calls[-1][0] == pytest.approx(1.0)
    assert res.iterations >= len(ticks) - 1
