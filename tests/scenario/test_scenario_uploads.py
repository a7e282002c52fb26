"""Uploaded price series, per-zone set points and uploaded comfort bounds reach the runs; the
training and validation periods need not be back to back."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import ScenarioError
from core.scenario import Scenario, execute, resolve_inputs, stages
from core.scenario import inputs as ins
from core.systems import excitation

TZ = "America/Chicago"
K = 273.15


def _local(text: str) -> pd.Timestamp:
    return pd.Timestamp(text, tz=TZ).tz_convert("UTC")


def _write_csv(path, header: list[str], rows: list[list]) -> str:
    lines = [",".join(header)] + [",".join(str(v) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def _tariff_cents(ts: pd.Timestamp) -> float:
    """The tiny study's tariff by hand: 12 cents/kWh, x5 from 18:00 to 21:00 local."""
    return 60.0 if 18 <= ts.hour < 21 else 12.0


def _with_prices(tiny_scenario: Scenario, tmp_path, start: str, hours: int, factor: float):
    stamps = pd.date_range(start, periods=hours, freq="1h")  # local clock
    rows = [[f"{t:%Y-%m-%d %H:%M}", factor * _tariff_cents(t)] for t in stamps]
    path = _write_csv(tmp_path / "prices.csv", ["Time", "Price (cents/kWh)"], rows)
    return tiny_scenario.with_changes(
        {
            "sources.prices": {
                "kind": "csv",
                "path": path,
                "column_map": {"Price (cents/kWh)": {"variable": "price", "unit": "cents/kWh"}},
            },
            "control.prices.source": "prices",
        }
    )


def test_an_uploaded_price_series_drives_the_cost(tiny_scenario, tmp_path):
    # twice the tariff, hourly, over the closed loop (14:00-20:00) and its 6 h horizon
    scenario = _with_prices(tiny_scenario, tmp_path, "2026-01-07 00:00", 31, 2.0)
    record = execute(scenario, resolve_inputs(scenario))
    exo = record.timeseries["exogenous"]
    # cents/kWh -> $/J by hand: / 100 $/cent / 3.6e6 J/kWh; held over each hour
    want = [2.0 * _tariff_cents(t.tz_convert(TZ)) / 100 / 3.6e6 for t in exo.index]
    np.testing.assert_allclose(exo["price"].to_numpy(), want, rtol=1e-12)
    notes = record.solver_stats["inputs"]["notes"]
    assert notes == [
        "energy price: sources.prices (prices.csv) used from 2026-01-07 00:00 to 2026-01-08 "
        "02:00 (local time), the tariff elsewhere"
    ]
    # the thermostat does not look at prices, so at twice the price it pays exactly twice what
    # the same trajectory costs under the tariff (same samples, same trapezoid rule: 1e-9)
    from core.control import kpis

    kpi = record.kpis.set_index(["controller", "kpi"])["value"]
    base = record.timeseries["baseline"]
    area = sum(scenario.loads.zone_areas.values())
    tariff = exo[["price"]] / 2.0
    band = exo.filter(like="TZonM")
    by_tariff = kpis(base, band, tariff, area)["cost_tot"]
    assert kpi["baseline", "cost_tot"] == pytest.approx(2.0 * by_tariff, rel=1e-9)


def test_a_price_series_that_misses_the_closed_loop_is_refused(tiny_scenario, tmp_path):
    scenario = _with_prices(tiny_scenario, tmp_path, "2026-01-05 00:00", 24, 1.0)
    with pytest.raises(ScenarioError) as err:
        stages.prepare(scenario, resolve_inputs(scenario))
    assert str(err.value) == (
        "control.prices.source: sources.prices (prices.csv) cover 2026-01-05 00:00 to "
        "2026-01-05 23:50 (local time), which misses the closed-loop period (2026-01-07 14:00 "
        "to 2026-01-07 20:00): give values for it, or remove the source"
    )


def _with_bounds(tiny_scenario: Scenario, tmp_path, zone: str = "wes") -> Scenario:
    # wes at least 23 degC (73.4 degF) and at most 26 degC (78.8 degF) from 15:00 to 17:00
    rows = [["2026-01-07 15:00", 73.4, 78.8], ["2026-01-07 16:00", 73.4, 78.8]]
    path = _write_csv(tmp_path / "bounds.csv", ["Time", "min", "max"], rows)
    return tiny_scenario.with_changes(
        {
            "sources.bounds": {
                "kind": "csv",
                "path": path,
                "column_map": {
                    "min": {"variable": f"TZonMin_{zone}", "unit": "degF"},
                    "max": {"variable": f"TZonMax_{zone}", "unit": "degF"},
                },
            },
            "control.comfort.source": "bounds",
            "control.comfort.zones": {"hal": {"occupied": [20.0, 23.0]}},
            "control.comfort.soft_weight": None,
            "control.problem": "energy",
            "control.initial_temperature": 22.0,
        }
    )


def test_zone_set_points_and_uploaded_bounds_reach_the_optimiser(tiny_scenario, tmp_path):
    scenario = _with_bounds(tiny_scenario, tmp_path)
    prep = stages.prepare(scenario, resolve_inputs(scenario))
    band = prep.band
    at = {h: band.loc[_local(f"2026-01-07 {h}")] for h in ("15:30", "17:00", "20:00")}
    # 73.4 degF = 23 degC, 78.8 degF = 26 degC (by hand); held until 17:00, then set points
    assert at["15:30"]["TZonMin_wes"] == pytest.approx(23.0 + K, abs=1e-9)
    assert at["15:30"]["TZonMax_wes"] == pytest.approx(26.0 + K, abs=1e-9)
    assert at["17:00"]["TZonMin_wes"] == pytest.approx(22.0 + K, abs=1e-9)  # occupied
    assert at["20:00"]["TZonMin_wes"] == pytest.approx(16.0 + K, abs=1e-9)  # unoccupied
    # hal has its own occupied band (20-23 degC); eas keeps the study's (22-25 degC)
    assert at["17:00"]["TZonMin_hal"] == pytest.approx(20.0 + K, abs=1e-9)
    assert at["17:00"]["TZonMax_hal"] == pytest.approx(23.0 + K, abs=1e-9)
    assert at["17:00"]["TZonMin_eas"] == pytest.approx(22.0 + K, abs=1e-9)
    assert at["20:00"]["TZonMin_hal"] == pytest.approx(16.0 + K, abs=1e-9)
    assert prep.notes == [
        "comfort bounds of wes: sources.bounds (bounds.csv) used from 2026-01-07 15:00 to "
        "2026-01-07 16:50 (local time), the set points elsewhere; it has no value for 10 h of "
        "the closed loop and its horizon"
    ]
    # the optimiser gets them: a least-energy plan from 22 degC must have wes at 23 degC or
    # more from 15:00 to 17:00 (hard bounds; 1e-4 K covers the LP's feasibility tolerance),
    # while the same plan without the upload lets wes stay near 22 degC then
    c0, _ = scenario.control.period.bounds(TZ)
    plan = stages.open_loop(scenario, prep, prep.model, c0).to_frame()
    hot = plan.loc[_local("2026-01-07 15:00") : _local("2026-01-07 16:30"), "TZon_wes"]
    assert len(hot) == 4 and hot.min() >= 23.0 + K - 1e-4
    plain = scenario.with_changes({"control.comfort.source": None})
    prep2 = stages.prepare(plain, resolve_inputs(plain))
    plan2 = stages.open_loop(plain, prep2, prep2.model, c0).to_frame()
    assert plan2.loc[_local("2026-01-07 15:00"), "TZon_wes"] < 23.0 + K - 0.2
    low = plan2.loc[_local("2026-01-07 14:30") : _local("2026-01-07 17:30"), "TZon_hal"]
    assert low.min() >= 20.0 + K - 1e-4  # hal's own lower bound holds


def test_uploaded_bounds_of_a_wrong_variable_are_refused(tiny_scenario, tmp_path):
    scenario = _with_bounds(tiny_scenario, tmp_path, zone="nowhere")
    with pytest.raises(ScenarioError, match=r"sources\.bounds\.column_map\.min: maps to "):
        stages.prepare(scenario, resolve_inputs(scenario))
    with pytest.raises(ScenarioError, match=r"control\.comfort\.zones names zone\(s\) attic"):
        tiny_scenario.with_changes({"control.comfort.zones": {"attic": {"occupied": [20, 23]}}})


def test_training_and_validation_need_not_be_back_to_back(tiny_scenario):
    # training on 5 January, validation six hours after it ends
    scenario = tiny_scenario.with_changes(
        {"validation.period": {"start": "2026-01-06T06:00", "end": "2026-01-06T12:00"}}
    )
    prep = stages.prepare(scenario, resolve_inputs(scenario))
    experiment = stages.emulate(scenario, prep)
    u, y = experiment.controls, experiment.measured
    e0, e1 = scenario.estimation.period.bounds(TZ)
    v0, v1 = scenario.validation.period.bounds(TZ)
    # one unbroken signal from the training start to the validation end (no hole to refuse)
    assert u.index[0] == e0 and u.index[-1] == v1
    assert (u.index[1:] - u.index[:-1] == pd.Timedelta("10min")).all() and not u.isna().any().any()
    # each period has exactly the signal it would have alone (the gap only fills between)
    x = scenario.estimation.excitation
    grid = prep.grid
    alone = excitation(grid[(grid >= e0) & (grid <= e1)], list(u.columns), kind=x.kind, seed=x.seed)
    pd.testing.assert_frame_equal(u.loc[e0 : e1 - pd.Timedelta("1s")], alone.iloc[:-1])
    val = excitation(grid[(grid >= v0) & (grid <= v1)], list(u.columns), kind=x.kind, seed=1)
    pd.testing.assert_frame_equal(u.loc[v0:v1], val)
    outputs = list(scenario.estimation.outputs)
    assert not y.loc[e0:v1, outputs].isna().any().any()
    trained = stages.train(scenario, prep, experiment)
    rmse = trained.check.metrics["RMSE"]
    # the same 1 K bar as the back-to-back tiny study (test_scenario_run)
    assert (rmse < 1.0).all(), rmse
    assert ins.comfort_weight(scenario) is not None  # the sample's soft band is untouched
