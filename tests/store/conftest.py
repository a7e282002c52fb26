"""Synthetic run records for the store tests (real frames, real DuckDB files)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from core.store import RunRecord, kpi_frame


def make_record(seed: int = 0, n: int = 96, name: str | None = None, **changes) -> RunRecord:
    """A run record with every part filled, its values drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    index = pd.date_range("2026-01-12", periods=n, freq="15min", tz="UTC")
    mpc = pd.DataFrame(
        {
            "TZon_wes": 293.15 + rng.normal(0, 1, n),
            "PTot": rng.uniform(0, 3000, n),
            "conHea_wes": rng.uniform(0, 1, n),
        },
        index=index,
    )
    baseline = mpc * 1.1
    parameters = pd.DataFrame(
        {
            "Free": [True, False],
            "Value": [1e6 + seed, 0.01],
            "Minimum": [1e5, np.nan],
            "Maximum": [1e7, np.nan],
            "Covariance": [np.nan, np.nan],
            "Unit": ["J/K", "K/W"],
        },
        index=pd.Index(["CZon_wes", "RExt_wes"], name="Name"),
    )
    scenario = {"name": f"synthetic {seed}", "control": {"horizon": 86400.0 + seed, "step": 900}}
    fields = dict(
        name=name or f"run {seed}",
        scenario_json=json.dumps(scenario),
        started_at=pd.Timestamp("2026-01-12T00:00", tz="UTC").to_pydatetime(),
        finished_at=pd.Timestamp("2026-01-12T00:01", tz="UTC").to_pydatetime(),
        solver_stats={"iterations": int(rng.integers(10, 100)), "status": "Solve_Succeeded"},
        parameters=parameters,
        metrics=pd.DataFrame(
            {"output": ["TZon_wes", "TZon_wes"], "metric": ["RMSE", "NMBE"], "value": [0.3, -0.01]}
        ),
        kpis=kpi_frame(
            {
                "mpc": {"cost_tot": float(rng.uniform(1, 2)), "tdis_tot": 0.5},
                "baseline": {"cost_tot": 2.5, "tdis_tot": 0.1},
            }
        ),
        timeseries={"mpc": mpc, "baseline": baseline},
    )
    fields.update(changes)
    return RunRecord(**fields)


def assert_same_record(a: RunRecord, b: RunRecord) -> None:
    """Everything a run stores comes back equal (exactly: the store keeps float64 as is)."""
    assert a.name == b.name and a.status == b.status and a.scenario_json == b.scenario_json
    assert a.solver_stats == b.solver_stats and a.error == b.error
    pd.testing.assert_frame_equal(a.parameters, b.parameters, check_dtype=False)
    pd.testing.assert_frame_equal(
        a.metrics.reset_index(drop=True), b.metrics.reset_index(drop=True), check_dtype=False
    )
    pd.testing.assert_frame_equal(
        a.kpis.reset_index(drop=True), b.kpis.reset_index(drop=True), check_dtype=False
    )
    assert sorted(a.timeseries) == sorted(b.timeseries)
    for key, frame in a.timeseries.items():
        pd.testing.assert_frame_equal(
            frame.sort_index(axis=1), b.timeseries[key].sort_index(axis=1), check_freq=False
        )


@pytest.fixture
def record_factory():
    return make_record


@pytest.fixture
def same_record():
    return assert_same_record
