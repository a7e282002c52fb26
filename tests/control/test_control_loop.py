"""The closed loop on the RC model as plant (no FMU): bookkeeping, forecasts, baselines."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control import (
    FixedSchedule,
    ModelSystem,
    Thermostat,
    error_growth,
    forecast,
    run_baseline,
    run_closed_loop,
)
from core.control.forecast import ar1_error
from core.errors import DataError, InfeasibleError, OptimizationError
from core.exodata import Constraint, DemandCharge, comfort_band, comfort_constraints, time_of_use
from core.models import two_r_two_c
from core.optimization import Problem

TZ = "America/Chicago"
START = pd.Timestamp("2017-01-02 06:00", tz="UTC")  # local midnight


def _setup(days=2.0):
    m = two_r_two_c(zone="zon", area=40.0, heater="signal")
    idx = pd.date_range(START, START + pd.Timedelta(days=days + 1.5), freq="15min")
    t = (idx - idx[0]).total_seconds().to_numpy()
    ex = pd.DataFrame(
        {
            "weaTDryBul": 268.15 + 5 * np.sin(2 * np.pi * (t / 86400 - 0.4)),
            "intConGai_zon": 0.0,
            "intRadGai_zon": 0.0,
        },
        index=idx,
    ).join(time_of_use(idx, 0.1 / 3.6e6, [(18, 21, 5.0)], TZ))
    band = comfort_band(idx, ["zon"], (295.15, 298.15), (289.15, 303.15), (8, 18), TZ)
    x0 = {"TZon_zon": 294.0, "TMas_zon": 294.0}
    return m, ex, band, x0


def test_mpc_on_its_own_model_predicts_exactly_and_beats_thermostat():
    m, ex, band, x0 = _setup()
    problem = Problem(m, "cost", 48, 900.0, comfort_constraints(band))
    end = START + pd.Timedelta(days=2)
    seen = []
    # plant sampled at the control step: its zero-order hold then equals the model's, so the
    # one-step predictions must match the plant to solver precision (1e-6 K)
    exact = run_closed_loop(
        ModelSystem(m, x0, output_step=900.0),
        m,
        problem,
        ex,
        START,
        START + pd.Timedelta("6h"),
        estimator="plant",
        x_init=x0,
        progress=lambda f, msg: seen.append(f),
    )
    assert len(exact.controls) == 24 and len(exact.steps) == 24
    assert seen[-1] == pytest.approx(1.0) and np.all(np.diff(seen) > 0)
    assert exact.steps["err:TZon_zon"].abs().max() < 1e-6
    assert (exact.steps["status"] == "Optimal").all()
    frame = exact.to_frame()
    assert {"TZon_zon", "PTot", "conHea_zon", "timCon", "pred:TZon_zon"} <= set(frame.columns)
    # the KPIs integrate temperatures by the trapezoid: sample the plant every minute
    res = run_closed_loop(
        ModelSystem(m, x0, output_step=60.0),
        m,
        problem,
        ex,
        START,
        end,
        estimator="plant",
        x_init=x0,
    )
    base = run_baseline(
        ModelSystem(m, x0, output_step=60.0),
        Thermostat(band, offset=0.3),
        ex,
        START,
        end,
        300.0,
        x_init=x0,
    )
    k_mpc = res.kpis(band, ex["price"], area=40.0)
    k_base = base.kpis(band, ex["price"], area=40.0)
    assert k_mpc["cost_tot"] < k_base["cost_tot"]
    # MPC keeps the hard band at the 15-min nodes; between them the plant may dip by a few mK
    assert k_mpc["tdis_tot"] <= k_base["tdis_tot"] + 0.05
    assert k_mpc["time_rat"] > 0


def test_thermostat_tracks_set_point():
    m, ex, band, x0 = _setup(days=1.0)
    res = run_baseline(
        ModelSystem(m, x0, output_step=300.0),
        Thermostat(band, offset=0.5),
        ex,
        START,
        START + pd.Timedelta(days=1),
        300.0,
        x_init=x0,
    )
    T = res.measurements["TZon_zon"]
    sp = band["TZonMin_zon"].reindex(T.index, method="ffill") + 0.5
    occupied = (sp > 295.0) & (T.index >= START + pd.Timedelta("4h"))
    # the 4 kW heater is large against the ~1 kW loss: the PI loop settles within 0.3 K,
    # except in the first hour after the set point steps up at 08:00 local (14:00 UTC)
    settled = occupied & (T.index.hour >= 15)
    assert settled.sum() >= 30  # 09:00-18:00 local at 5 min: the check covers the day
    assert (T[settled] - sp[settled]).abs().max() < 0.3
    hyst = run_baseline(
        ModelSystem(m, x0, output_step=300.0),
        Thermostat(band, mode="hysteresis", deadband=1.0),
        ex,
        START,
        START + pd.Timedelta(days=1),
        300.0,
        x_init=x0,
    )
    u = hyst.controls["conHea_zon"]
    assert set(np.unique(u)) <= {0.0, 1.0}


def test_fixed_schedule_applies_its_controls():
    m, ex, _, x0 = _setup(days=1.0)
    sched = FixedSchedule.daily(ex.index, ["conHea_zon"], 6.0, 18.0, level=0.4, tz=TZ)
    res = run_baseline(
        ModelSystem(m, x0, output_step=900.0),
        sched,
        ex,
        START,
        START + pd.Timedelta(days=1),
        900.0,
        x_init=x0,
    )
    local_hour = res.controls.index.tz_convert(TZ).hour
    u = res.controls["conHea_zon"].to_numpy()
    np.testing.assert_array_equal(u, np.where((local_hour >= 6) & (local_hour < 18), 0.4, 0.0))
    # the plant's heater power is that signal times its 4 kW capacity
    P = res.measurements["PTot"].iloc[1:].to_numpy()
    np.testing.assert_allclose(P, u * 4000.0, rtol=1e-12)


def test_noisy_forecasts_are_seeded_and_start_exact():
    _, ex, _, _ = _setup(days=1.0)
    cols = ["weaTDryBul"]
    a = forecast(ex, START, 900.0, 96, cols, {"weaTDryBul": 2.0}, np.random.default_rng(3))
    b = forecast(ex, START, 900.0, 96, cols, {"weaTDryBul": 2.0}, np.random.default_rng(3))
    c = forecast(ex, START, 900.0, 96, cols, {"weaTDryBul": 2.0}, np.random.default_rng(4))
    true = forecast(ex, START, 900.0, 96, cols)
    pd.testing.assert_frame_equal(a, b)
    assert not a.equals(c)
    assert a["weaTDryBul"].iloc[0] == true["weaTDryBul"].iloc[0]
    # std at 24 h lead over many draws is the requested 2 K (500 draws: +-6 % at 2 sigma)
    rng = np.random.default_rng(0)
    ends = [
        forecast(ex, START, 900.0, 96, cols, {"weaTDryBul": 2.0}, rng)["weaTDryBul"].iloc[-1]
        for _ in range(500)
    ]
    assert np.std(np.array(ends) - true["weaTDryBul"].iloc[-1]) == pytest.approx(2.0, rel=0.1)
    # AR(1) errors grow with lead time: at 1 h the std is error_growth(1 h) x 2 K (0.61 K for
    # the default 24-h correlation time), computed independently here from the AR(1) variance
    phi2 = np.exp(-2 * 900.0 / 86400.0)
    ratio = np.sqrt((1 - phi2**4) / (1 - phi2**96))
    assert error_growth(3600.0, 900.0) == pytest.approx(ratio, rel=1e-12)
    rng = np.random.default_rng(1)
    paths = np.array([ar1_error(96, 2.0, 900.0, 86400.0, rng) for _ in range(2000)])
    assert np.all(paths[:, 0] == 0.0)  # the present is measured
    # 2000 draws: the sample std is within +-3 % at 2 sigma
    assert np.std(paths[:, 4]) == pytest.approx(2.0 * ratio, rel=0.04)
    assert np.std(paths[:, 96]) == pytest.approx(2.0, rel=0.04)


def test_loop_input_errors():
    m, ex, band, x0 = _setup(days=1.0)
    problem = Problem(m, "cost", 8, 900.0, comfort_constraints(band))
    with pytest.raises(DataError, match="no time zone"):
        run_closed_loop(
            ModelSystem(m, x0),
            m,
            problem,
            ex,
            "2017-01-02",
            "2017-01-03",
            estimator="plant",
            x_init=x0,
        )
    with pytest.raises(DataError, match="comfort band"):
        Thermostat(band.drop(columns="TZonMin_zon"), zones=("zon",))


def test_noisy_forecast_runs_are_reproducible():
    m, ex, band, x0 = _setup(days=1.0)
    problem = Problem(m, "cost", 48, 900.0, comfort_constraints(band))
    end = START + pd.Timedelta("3h")

    def run(seed, noise=3.0):
        return run_closed_loop(
            ModelSystem(m, x0, output_step=900.0),
            m,
            problem,
            ex,
            START,
            end,
            estimator="plant",
            forecast_noise=noise,
            seed=seed,
            x_init=x0,
        )

    a, b, c, exact = run(1), run(1), run(2), run(1, noise=0.0)
    pd.testing.assert_frame_equal(a.steps[["objective"]], b.steps[["objective"]])
    # each step plans with its own noisy outdoor forecast: the planned costs differ by seed
    assert not np.allclose(a.steps["objective"], c.steps["objective"], rtol=1e-6)
    assert not np.allclose(a.steps["objective"], exact.steps["objective"], rtol=1e-6)
    # without noise the plan's first interval predicts the plant exactly (both first-order
    # hold); with noise it also reads the forecast at lead dt, so only the noise-free run is exact
    assert exact.steps["err:TZon_zon"].abs().max() < 1e-6
    assert a.steps["err:TZon_zon"].abs().max() > exact.steps["err:TZon_zon"].abs().max()


def test_demand_charge_running_peak_is_measured_not_predicted():
    """The plant's heater is 25 % larger than the model's: the same signal draws 1.25x the power
    the controller predicts. The running peak must follow the plant's measured power, the mean
    over each completed 15-min step of the 1-min samples, within the charge's window."""
    m, ex, band, x0 = _setup(days=1.0)
    plant = m.with_parameters({"QHeaMax_zon": 5000.0})
    charge = DemandCharge(price=10.0 / 1000.0, start_hour=6.0, end_hour=22.0, tz=TZ, name="day")
    problem = Problem(
        m, "cost_demand", 32, 900.0, comfort_constraints(band, soft_weight=1e-3), [charge]
    )
    end = START + pd.Timedelta("12h")
    res = run_closed_loop(
        ModelSystem(plant, x0, output_step=60.0),
        m,
        problem,
        ex,
        START,
        end,
        estimator="plant",
        x_init=x0,
    )
    u = res.controls["conHea_zon"]
    active = charge.active(u.index).to_numpy()
    assert active.any() and not active.all()
    # independent: the peak known at step k is the largest 5 kW * u_j over active steps j < k
    measured = np.where(active, 5000.0 * u.to_numpy(), 0.0)
    expected = np.maximum.accumulate(np.concatenate([[0.0], measured[:-1]]))
    got = res.steps["peak:day"].reindex(u.index).fillna(0.0).to_numpy()
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-6)
    assert expected[-1] > 1000.0  # the heater ran inside the window: the check is not vacuous
    # the plant's 1-min PTot samples agree (held power, left limits)
    P = res.measurements["PTot"].iloc[1:]
    assert P[charge.active(P.index - pd.Timedelta("1min")).to_numpy()].max() == pytest.approx(
        np.max(measured), rel=1e-9
    )


def test_infeasible_step_names_constraint_and_time():
    """A 100 W heater cannot hold a 40 m2 zone at 22 C in -5 C weather (the loss is ~1.6 kW):
    the loop stops at its first step, naming the bound, the control step and when it fails."""
    m, ex, _, _ = _setup(days=1.0)
    weak = m.with_parameters({"QHeaMax_zon": 100.0})
    cons = [Constraint("TZon_zon", "GTE", 295.15), Constraint("TZon_zon", "LTE", 298.15)]
    problem = Problem(weak, "cost", 8, 900.0, cons)
    x_start = {"TZon_zon": 295.5, "TMas_zon": 295.5}
    with pytest.raises(InfeasibleError) as info:
        run_closed_loop(
            ModelSystem(weak, x_start),
            weak,
            problem,
            ex,
            START,
            START + pd.Timedelta("2h"),
            estimator="plant",
            x_init=x_start,
        )
    msg = str(info.value)
    assert f"MPC step at {START}" in msg and "'TZon_zon GTE'" in msg and "cannot hold" in msg
    (where,) = info.value.violations
    assert where["constraint"] == "TZon_zon GTE"
    assert START < where["first"] <= where["last"] <= START + pd.Timedelta("2h")


def test_loop_step_must_match_the_problem_step():
    """The prediction is read one problem step ahead: another loop step would be silently wrong."""
    m, ex, band, x0 = _setup(days=0.5)
    problem = Problem(m, "cost", 8, 900.0, comfort_constraints(band))
    with pytest.raises(OptimizationError, match="built for steps of 900 s"):
        run_closed_loop(
            ModelSystem(m, x0, output_step=900.0),
            m,
            problem,
            ex,
            START,
            START + pd.Timedelta("2h"),
            step=3600.0,
            estimator="plant",
            x_init=x0,
        )


def test_forecaster_gives_forecasts_values_value_for_value():
    """The loop's numpy forecaster against :func:`forecast` (the frame path): exactly equal,
    noise drawn from the same seed included, at starts on and off the data's samples."""
    from core.control.forecast import Forecaster

    _, ex, _, _ = _setup(days=1.0)
    ex = ex.iloc[::2]  # 30-min samples: the 15-min nodes fall on and between them
    cols = ["weaTDryBul", "intConGai_zon", "weaTDryBul"]  # a repeated name is dropped
    fc = Forecaster(ex, cols)
    noise = {"weaTDryBul": 1.5, "intCon*": 30.0}
    for start in (START, START + pd.Timedelta("7min")):
        ref = forecast(ex, start, 900.0, 24, cols, noise, np.random.default_rng(5))
        got = fc(start, 900.0, 24, noise, np.random.default_rng(5))
        assert list(ref.columns) == fc.columns
        np.testing.assert_array_equal(got, ref.to_numpy())
        assert (got[:, 1] >= 0).all()  # gains clipped at 0 after the noise
    # data it cannot read take forecast's path, so the error is forecast's
    holed = ex.copy()
    holed.iloc[3, 0] = np.nan
    with pytest.raises(DataError) as want:
        forecast(holed, START, 900.0, 24, cols)
    with pytest.raises(DataError) as got:
        Forecaster(holed, cols)(START, 900.0, 24)
    assert str(got.value) == str(want.value)


def test_solution_values_and_forecast_arrays_match_the_frames():
    m, ex, band, x0 = _setup(days=1.0)
    problem = Problem(m, "cost", 24, 900.0, comfort_constraints(band, soft_weight=1e-4))
    sol = problem.solve(x0, ex, start=START)
    for name in ("states", "outputs", "controls"):
        np.testing.assert_array_equal(sol.values(name), getattr(sol, name).to_numpy())
    with pytest.raises(KeyError):
        sol.values("slack")
    # the same problem from the disturbances already on the nodes: the same optimum, exactly
    nodes = pd.date_range(START, periods=25, freq="15min")
    D = ex[list(m.disturbances)].reindex(nodes).to_numpy()
    again = Problem(m, "cost", 24, 900.0, comfort_constraints(band, soft_weight=1e-4))
    arr = again.solve(x0, D, prices={"price": ex["price"]}, start=START)
    assert arr.objective == sol.objective
    np.testing.assert_array_equal(arr.values("controls"), sol.values("controls"))
    with pytest.raises(DataError, match="shape"):
        again.solve(x0, D[:-1], prices={"price": ex["price"]}, start=START)
    with pytest.raises(OptimizationError, match="start"):
        again.solve(x0, D, prices={"price": ex["price"]})


def test_step_rows_are_framed_as_the_series_would_be():
    from core.control.loop import _rows_frame

    t = list(pd.date_range(START, periods=3, freq="15min"))
    same = [{"status": "ok", "success": True, "iterations": k, "x": 0.5 * k} for k in range(3)]
    ragged = [{"a": 1.0}, {"a": 2.0, "b": 3.0}, {"b": 4.0}]
    for rows in (same, ragged):
        want = pd.DataFrame([pd.Series(r, name=n) for r, n in zip(rows, t, strict=True)])
        pd.testing.assert_frame_equal(_rows_frame(rows, t), want)
    assert _rows_frame([], []).empty
