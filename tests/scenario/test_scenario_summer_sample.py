"""The summer sample study (``sample_data/summer_study.json``) end to end as shipped: the cooling
emulator trained, validated and controlled by MPC against the heating/cooling thermostat."""

from __future__ import annotations

import numpy as np
import pytest

from core.scenario import SAMPLE_DATA, Scenario, run
from core.store import Store
from core.store.sample import SUMMER_PROJECT

pytestmark = pytest.mark.slow  # one run of the shipped study, ~30 s (CI runs slow tests)

OFFICES = ["TZon_wes", "TZon_eas"]


@pytest.fixture(scope="module")
def summer_run(tmp_path_factory):
    """(store, run id, scenario) of one run of the summer study from a new store's preload."""
    path = tmp_path_factory.mktemp("summer") / "s.duckdb"
    with Store(path) as store:
        saved = store.scenarios(SUMMER_PROJECT)
        assert saved["name"].tolist() == ["Summer sample study"]
        scenario = store.load_scenario(int(saved["scenario_id"].iloc[0]))
        run_id = run(scenario, store)
        yield store, run_id, scenario


def _kpis(store, run_id) -> dict:
    kpis = store.kpis(run_id)
    return {c: dict(zip(g["kpi"], g["value"], strict=True)) for c, g in kpis.groupby("controller")}


def test_the_stored_summer_study_is_the_shipped_one(summer_run):
    _, _, stored = summer_run
    shipped = Scenario.load(SAMPLE_DATA / "summer_study.json")
    assert stored.sources["emulator"].path == "builtin:sample_fmu_cooling"
    assert stored.sources["weather"].sha256 is not None  # runs from the store alone
    assert stored.control == shipped.control and stored.model == shipped.model


def test_summer_mpc_cools_cheaper_than_the_thermostat_at_equal_comfort(summer_run):
    """Cost plus the on-peak demand charge: the MPC pays less in total and in demand charge,
    with no more discomfort than the thermostat (0.01 K.h/zone of slack over the 3 days: a few
    minutes at a hundredth of a kelvin, below what the KPI's 1-minute record resolves as
    different controllers)."""
    store, run_id, _ = summer_run
    info = store.run_info(run_id)
    assert info["status"] == "succeeded", info["error"]
    k = _kpis(store, run_id)
    assert k["mpc"]["cost_tot"] <= k["baseline"]["cost_tot"], k
    assert k["mpc"]["cost_dem"] < k["baseline"]["cost_dem"], k
    assert k["mpc"]["tdis_tot"] <= k["baseline"]["tdis_tot"] + 0.01, k
    # the fitted model predicts the held-out day to within 1 K RMSE
    metrics = store.metrics(run_id)
    rmse = metrics[metrics["metric"] == "RMSE"].set_index("output")["value"]
    assert (rmse < 1.0).all(), rmse


def test_cooling_shows_in_the_records_and_the_mpc_precools(summer_run):
    """Both controllers cool (PCoo > 0 in the records, PTot = heaters + coolers); before the
    expensive window the MPC cools the offices further than the thermostat: at 12:00 local
    (the x3 tariff and the demand window start) its offices are colder, on average over the
    three weekdays, by more than 1 K (the thermostat holds them near its 25.5 degC set point,
    the MPC brings them toward the 23.5 degC floor of its margin), and from 08:00 to 12:00 they
    fall by 0.2 K more than the thermostat's."""
    store, run_id, scenario = summer_run
    tz = scenario.site.tz
    noon, drop = {}, {}
    for controller in ("mpc", "baseline"):
        frame = store.timeseries(run_id, controller)
        coolers = [c for c in frame.columns if c.startswith("PCoo_")]
        heaters = [c for c in frame.columns if c.startswith("PHea_")]
        assert len(coolers) == 3, frame.columns
        assert frame[coolers].sum().sum() > 0
        both = frame[[*heaters, *coolers, "PTot"]].dropna()
        np.testing.assert_allclose(both["PTot"], both[heaters + coolers].sum(axis=1), rtol=1e-9)
        local = frame[OFFICES].dropna().tz_convert(tz)
        at = {h: local[(local.index.hour == h) & (local.index.minute == 0)] for h in (8, 12)}
        assert len(at[8]) == len(at[12]) == 3
        noon[controller] = float(at[12].mean().mean())
        drop[controller] = float(at[8].mean().mean()) - noon[controller]
    assert noon["mpc"] < noon["baseline"] - 1.0, noon
    # and the MPC's offices fall through the occupied morning, the thermostat's do not
    assert drop["mpc"] > drop["baseline"] + 0.2, drop

