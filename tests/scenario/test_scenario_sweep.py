"""Sweeps on a two-worker LocalCluster: results come back, failures are recorded, not fatal."""

from __future__ import annotations

import pytest

from core.errors import ScenarioError
from core.store import Store
from core.sweep import parse_vary, run_sweep, variants


def test_parse_vary_and_grid():
    vary = parse_vary(
        ["control.horizon=12h,24h", "control.prices.base=0.1,0.2", "x=[[21,24],[22,25]]"]
    )
    assert vary == {
        "control.horizon": ["12h", "24h"],
        "control.prices.base": [0.1, 0.2],
        "x": [[21, 24], [22, 25]],
    }
    grid = variants(vary)
    assert len(grid) == 8 and grid[0] == {
        "control.horizon": "12h",
        "control.prices.base": 0.1,
        "x": [21, 24],
    }
    for bad in (["control.horizon"], ["=1,2"], ["a=1", "a=2"]):
        with pytest.raises(ScenarioError, match="--vary"):
            parse_vary(bad)


def test_invalid_variants_fail_without_a_cluster(tiny_scenario, tmp_path):
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        result = run_sweep(tiny_scenario, {"control.horizon": ["-1h", "soon"]}, store)
        runs = store.runs(sweep_id=result.sweep_id)
    assert runs["status"].tolist() == ["failed", "failed"]
    assert "control.horizon: a duration must be positive" in runs["error"].iloc[0]
    assert len(result.failed) == 2


@pytest.mark.slow
def test_sweep_on_two_workers(tiny_scenario, tmp_path):
    vary = {"control.prices.base": [0.1, 0.3], "model.template": ["lbnl71t", "9R9C"]}
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        result = run_sweep(tiny_scenario, vary, store, workers=2)
        runs = store.runs(sweep_id=result.sweep_id).set_index("run_id")
        assert len(runs) == 4 and sorted(result.run_ids) == sorted(runs.index)
        failed = runs[runs["status"] == "failed"]
        assert len(failed) == 2 and failed["error"].str.contains("unknown template '9R9C'").all()
        ok = {
            store.run_info(r)["variant"]["control.prices.base"]: store.kpis(r)
            for r in runs.index[runs["status"] == "succeeded"]
        }
    assert set(ok) == {0.1, 0.3}
    cheap, dear = (ok[p].set_index(["controller", "kpi"])["value"] for p in (0.1, 0.3))
    # the thermostat ignores prices: same energy, and the cost scales with the price exactly
    assert dear[("baseline", "ener_tot")] == pytest.approx(
        cheap[("baseline", "ener_tot")], rel=1e-9
    )
    assert dear[("baseline", "cost_tot")] == pytest.approx(
        3 * cheap[("baseline", "cost_tot")], rel=1e-9
    )
    # scaling every price by 3 scales the MPC objective by 3 without moving its optimum, so the
    # MPC's cost triples too (up to the solver's tolerance: 1 %)
    assert dear[("mpc", "cost_tot")] == pytest.approx(3 * cheap[("mpc", "cost_tot")], rel=1e-2)


def test_sweep_on_a_running_scheduler(tiny_scenario, tmp_path):
    """A scheduler address (as for a real cluster): workers that can only see shipped bytes."""
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
            result = run_sweep(
                tiny_scenario, {"model.template": ["9R9C"]}, store, scheduler=address
            )
            info = store.run_info(result.run_ids[0])
    # the variant ran on the worker and failed there on the template name
    assert info["status"] == "failed" and "unknown template '9R9C'" in info["error"]
    assert info["variant"] == {"model.template": "9R9C"} and info["sweep_id"] == result.sweep_id
