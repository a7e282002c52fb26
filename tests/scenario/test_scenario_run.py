"""``run()`` end to end: the sample study and a small one, through the real modules."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import ScenarioError
from core.scenario import SAMPLE_DATA, Scenario, resolve_inputs, run
from core.store import Store
from core.store.sample import SAMPLE_PROJECT


def _check_record(store: Store, run_id: int, scenario: Scenario) -> dict:
    """Checks every successful run must pass; returns its KPIs as {controller: {kpi: value}}."""
    info = store.run_info(run_id)
    assert info["status"] == "succeeded", info["error"]
    kpis = store.kpis(run_id)
    table = {c: dict(zip(g["kpi"], g["value"], strict=True)) for c, g in kpis.groupby("controller")}
    assert set(table) == {"mpc", "baseline"}
    area = sum(scenario.loads.zone_areas.values())
    c0, c1 = scenario.control.period.bounds(scenario.site.tz)
    for controller in ("mpc", "baseline"):
        frame = store.timeseries(run_id, controller, variables=["PTot"]).dropna()
        assert frame.index[0] == c0 and frame.index[-1] >= c1 - pd.Timedelta(
            seconds=scenario.control.step
        )
        # second computation of the energy KPI from the stored power [W] -> kWh/m2: each
        # sample held over the interval ending at it, so only float rounding separates them
        t = (frame.index - frame.index[0]).total_seconds().to_numpy()
        energy = np.sum(frame["PTot"].to_numpy()[1:] * np.diff(t)) / 3.6e6 / area
        assert table[controller]["ener_tot"] == pytest.approx(energy, rel=1e-9)
    metrics = store.metrics(run_id)
    rmse = metrics[metrics["metric"] == "RMSE"].set_index("output")["value"]
    assert set(rmse.index) == set(scenario.estimation.outputs)
    params = store.parameters(run_id)
    assert params["Value"].notna().all() and len(params) > 5
    stats = info["solver_stats"]
    assert stats["mpc"]["steps"] == round((c1 - c0).total_seconds() / scenario.control.step)
    return table, rmse


def test_tiny_study_runs_and_is_stored(tiny_scenario, tmp_path):
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        messages = []
        run_id = run(tiny_scenario, store, progress=lambda f, m: messages.append((f, m)))
        _, rmse = _check_record(store, run_id, tiny_scenario)
        fractions = [f for f, _ in messages]
        assert fractions == sorted(fractions) and fractions[-1] == 1.0
        assert store.series_names(run_id) == [
            "baseline", "exogenous", "experiment", "mpc", "validation"
        ]  # fmt: skip
        # the stored scenario is the one that ran
        assert Scenario.from_json(store.run_info(run_id)["scenario_json"]).model_dump() == (
            tiny_scenario.model_dump()
        )
        # an RC model fitted to the emulator predicts its zone temperatures on held-out data to
        # within 1 K RMSE (the emulator is itself a lumped model; MPCPy's LBNL71T fit is ~0.5 K)
        assert (rmse < 1.0).all(), rmse


def test_failed_study_is_recorded_with_its_error(tiny_scenario, tmp_path):
    bad = tiny_scenario.with_changes({"model.template": "9R9C"})
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        with pytest.raises(ScenarioError, match=r"Model > Template \(model\.template\): unknown template '9R9C'"):
            run(bad, store)
        runs = store.runs()
        assert runs["status"].tolist() == ["failed"]
        assert "unknown template '9R9C'" in runs["error"].iloc[0]
        assert run(bad, store, raise_on_failure=False) == 2
        typo = tiny_scenario.with_changes({"estimation.excitation.options": {"hodl": 60}})
        with pytest.raises(ScenarioError, match=r"estimation\.excitation\.options: .*'hodl'"):
            run(typo, store)


def test_new_store_holds_the_sample_study(tmp_path):
    with Store(tmp_path / "s.duckdb") as store:
        scenarios = store.scenarios(SAMPLE_PROJECT)
        assert scenarios["name"].tolist() == ["Sample study"]
        stored = store.load_scenario(int(scenarios["scenario_id"].iloc[0]))
        weather = stored.sources["weather"]
        assert weather.path is None and weather.sha256 is not None
        on_disk = Scenario.load(SAMPLE_DATA / "sample_study.json")
        path = on_disk.base_dir / on_disk.sources["weather"].path
        # the stored scenario runs from the store alone: its weather bytes are the file's
        assert resolve_inputs(stored.with_changes({"sources.emulator.path": "builtin:sample_fmu"}),
                              store)["weather"] == path.read_bytes()  # fmt: skip


@pytest.mark.slow
def test_sample_study_runs_as_is(tmp_path):
    scenario = Scenario.load(SAMPLE_DATA / "sample_study.json")
    with Store(tmp_path / "s.duckdb") as store:
        run_id = run(scenario, store)
        table, rmse = _check_record(store, run_id, scenario)
        assert (rmse < 1.0).all(), rmse
        # a cost-optimal MPC under a x5 evening tariff pays less than a thermostat that tracks
        # the lower comfort bound + 0.5 K (it pre-heats before 18:00)
        assert table["mpc"]["cost_tot"] < table["baseline"]["cost_tot"]
        took = store.run_info(run_id)["solver_stats"]["total_s"]
        assert took < 90, f"the sample study took {took:.0f} s (aim: under 60 s)"
