"""Savings at equal comfort and the spread under forecast errors, on a small case (the 2R2C
model as its own plant, 04:00 to noon with the morning warm-up, 30-min steps)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control import (
    Evaluation,
    ModelSystem,
    Thermostat,
    equal_comfort,
    evaluate,
    run_baseline,
    run_closed_loop,
    seed_runs,
    spread,
    tradeoff_curves,
)
from core.control.tradeoff import curves_from_kpis, frame_of
from core.errors import DataError
from core.exodata import comfort_band, comfort_constraints, time_of_use
from core.models import two_r_two_c
from core.optimization import Problem
from core.store.records import kpi_frame

TZ = "America/Chicago"
START = pd.Timestamp("2017-01-03 10:00", tz="UTC")  # Tuesday 04:00 local
END = START + pd.Timedelta("8h")
STEP = 1800.0  # MPC
THERMOSTAT_STEP = 300.0  # a thermostat acts every few minutes (at 30 min it would oscillate)


@pytest.fixture(scope="module")
def case():
    m = two_r_two_c(zone="zon", area=40.0, heater="signal")
    idx = pd.date_range(START - pd.Timedelta("1h"), END + pd.Timedelta("1D"), freq="15min")
    t = (idx - idx[0]).total_seconds().to_numpy()
    ex = pd.DataFrame(
        {
            "weaTDryBul": 268.15 + 5 * np.sin(2 * np.pi * (t / 86400 - 0.4)),
            "intConGai_zon": 200.0,
            "intRadGai_zon": 0.0,
        },
        index=idx,
    ).join(time_of_use(idx, 0.1 / 3.6e6, [(7, 10, 4.0)], TZ))
    band = comfort_band(idx, ["zon"], (295.15, 298.15), (289.15, 303.15), (8, 18), TZ)
    x0 = {"TZon_zon": 292.0, "TMas_zon": 292.0}
    return m, ex, band, x0


def _mpc(case, weight=2e-4, seed=0, noise=None, hedge=0.0):
    m, ex, band, x0 = case
    problem = Problem(m, "cost", 24, STEP, comfort_constraints(band, soft_weight=weight))
    res = run_closed_loop(ModelSystem(m, x0, output_step=300.0), m, problem, ex, START, END,
                          estimator="plant", x_init=x0, forecast_noise=noise, seed=seed,
                          hedge=hedge)  # fmt: skip
    return res.kpis(band, ex["price"], area=40.0)


def _thermostat(case, offset, optimal_start=True):
    m, ex, band, x0 = case
    control = Thermostat(band, offset=offset, optimal_start=optimal_start)
    res = run_baseline(ModelSystem(m, x0, output_step=300.0), control, ex, START, END,
                       THERMOSTAT_STEP, x_init=x0)  # fmt: skip
    return res.kpis(band, ex["price"], area=40.0)


def test_equal_comfort_reads_the_baseline_curve_by_hand():
    rows = [("baseline", 0.0, {"tdis_tot": 3.0, "cost_tot": 6.0}),
            ("baseline", 1.0, {"tdis_tot": 1.0, "cost_tot": 10.0}),
            ("mpc", 1.0, {"tdis_tot": 2.0, "cost_tot": 7.0})]  # fmt: skip
    curves = frame_of(rows)
    # the baseline at 2 K.h/zone costs 8 (half way from 10 to 6): MPC saves 1/8
    found = equal_comfort(curves, 2.0, 7.0)
    assert found.bound == "exact" and found.baseline_cost == pytest.approx(8.0)
    assert found.saving_pct == pytest.approx(12.5) and "equal comfort" in found.sentence
    # more comfortable than any setting and cheaper than the most comfortable: a lower bound
    below = equal_comfort(curves, 0.5, 9.0)
    assert below.bound == "at least" and below.bound_pct == pytest.approx(10.0)
    assert below.saving is None
    # less comfortable than every setting: no saving is read
    assert equal_comfort(curves, 4.0, 1.0).bound is None
    with pytest.raises(DataError, match="two settings"):
        equal_comfort(frame_of(rows[:1]), 2.0, 7.0)
    # the store's KPI rows round-trip to the same curves
    long = kpi_frame({"mpc@1": rows[2][2], "baseline@0": rows[0][2], "baseline@1": rows[1][2]})
    back = curves_from_kpis(long)
    assert back[["controller", "setting", "tdis_tot", "cost_tot"]].equals(
        curves[["controller", "setting", "tdis_tot", "cost_tot"]]
    )


def test_optimal_start_warms_up_before_the_band_rises(case):
    late = _thermostat(case, 0.5, optimal_start=False)
    early = _thermostat(case, 0.5, optimal_start=True)
    # the band rises from 16 to 22 degC at 08:00: without optimal start the zone is cold for
    # the first occupied hour (1.35 K.h); starting early removes nearly all of it (< 0.1)
    assert late["tdis_tot"] > 1.0 and early["tdis_tot"] < 0.1 * late["tdis_tot"]
    assert early["cost_tot"] > late["cost_tot"]  # warm earlier, for more energy


def test_mpc_saves_at_equal_comfort_on_a_small_case(case):
    curves = tradeoff_curves(
        lambda w: _mpc(case, weight=w), lambda o: _thermostat(case, o), [2e-4, 2e-3], [0.0, 1.0]
    )
    base = curves[curves["controller"] == "baseline"].sort_values("setting")
    # a higher set point: more comfort for more money
    assert base["tdis_tot"].is_monotonic_decreasing and base["cost_tot"].is_monotonic_increasing
    mpc = curves[curves["controller"] == "mpc"].sort_values("setting")
    assert mpc["tdis_tot"].iloc[-1] <= mpc["tdis_tot"].iloc[0] + 1e-9
    point = mpc.iloc[0]
    found = equal_comfort(curves, point["tdis_tot"], point["cost_tot"])
    # MPC pre-heats before the x4 morning tariff: cheaper than a thermostat as comfortable
    assert found.bound in ("exact", "at least")
    assert (found.saving_pct if found.bound == "exact" else found.bound_pct) > 0


def test_seed_distribution_is_deterministic_and_hedging_is_shown(case):
    """12:00-18:00 local before an x5 evening tariff (16-20 h) on a slow zone (air node time
    constant 6 h), which MPC pre-heats by an amount it reads from the forecast: the forecast
    errors (AR(1), 3 K outdoor and 100 W of gains at 24 h) move its decisions."""
    m, ex, band, _ = case
    m = m.with_parameters({"CAir_zon": 1.6e7})
    ex = ex.drop(columns="price").join(time_of_use(ex.index, 0.1 / 3.6e6, [(16, 20, 5.0)], TZ))
    start = pd.Timestamp("2017-01-03 18:00", tz="UTC")
    x0 = {"TZon_zon": 295.5, "TMas_zon": 295.0}
    noise = {"weaTDryBul": 3.0, "intConGai_zon": 100.0}

    def run(seed, hedge):
        problem = Problem(m, "cost", 24, STEP, comfort_constraints(band, soft_weight=2e-4))
        res = run_closed_loop(ModelSystem(m, x0, output_step=300.0), m, problem, ex, start,
                              start + pd.Timedelta("6h"), estimator="plant", x_init=x0,
                              forecast_noise=noise, seed=seed, hedge=hedge)  # fmt: skip
        return res.kpis(band, ex["price"], area=40.0)

    base = 0.02  # [$/m2] a reference cost for the savings column
    seeds = seed_runs(run, base, range(3), hedges=(0.0, 0.5))
    again = seed_runs(run, base, [1], hedges=(0.0,))
    plain = seeds[seeds["hedge"] == 0.0].reset_index(drop=True)
    cols = ["tdis_tot", "cost_tot"]
    # deterministic given the seed: the same numbers to the last bit
    assert np.array_equal(plain[cols].iloc[[1]].to_numpy(), again[cols].to_numpy())
    assert plain["cost_tot"].nunique() == 3  # each seed its own forecasts
    table = spread(seeds)
    vals = plain["saving_pct"].to_numpy()
    assert vals == pytest.approx(100 * (base - plain["cost_tot"].to_numpy()) / base)
    assert table.loc[0.0, "saving_pct_median"] == pytest.approx(np.median(vals))
    assert table.loc[0.0, "saving_pct_p10"] == pytest.approx(np.percentile(vals, 10))
    assert table.loc[0.0, "saving_pct_p90"] == pytest.approx(np.percentile(vals, 90))
    assert table.loc[0.0, "n"] == 3
    # unhedged, the forecast errors leave the zone below the band before 18:00 (0.03-0.04
    # K.h); a 0.5 K margin at 24 h removes that at every seed, for a higher cost
    hedged = seeds[seeds["hedge"] == 0.5]
    assert plain["tdis_tot"].min() > 0.01 and hedged["tdis_tot"].max() < 0.2 * plain[
        "tdis_tot"
    ].min()  # fmt: skip
    assert hedged["cost_tot"].median() > plain["cost_tot"].median()


def test_evaluation_runs_name_their_controllers():
    calls = []

    def run_mpc(weight=None, seed=None, hedge=0.0):
        calls.append((weight, seed, hedge))
        return {"tdis_tot": 1.0, "cost_tot": 1.0}

    out = evaluate(Evaluation(weights=[1.0], offsets=[0.0, 0.5], seeds=2, hedge=0.3), run_mpc,
                   lambda o: {"tdis_tot": o, "cost_tot": 2.0})  # fmt: skip
    assert list(out) == ["mpc@1", "baseline@0", "baseline@0.5", "mpc~s0~h0", "mpc~s1~h0",
                         "mpc~s0~h0.3", "mpc~s1~h0.3"]  # fmt: skip
    assert calls[0] == (1.0, None, 0.0) and calls[-1] == (None, 1, 0.3)
    with pytest.raises(DataError, match="seeds"):
        Evaluation(seeds=-1)
