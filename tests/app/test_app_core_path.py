"""The wizard's jobs and the runner share one code path (core.scenario.stages): the model the
Model page trains is the one ``core.scenario.execute`` fits for the same Scenario."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from app import steps
from core.scenario import SAMPLE_DATA, Scenario, execute, resolve_inputs
from core.store import Store


@pytest.fixture
def short_study(chicago_epw) -> Scenario:
    """The sample study on one training day and six validation hours, a 6 h closed loop."""
    data = json.loads((SAMPLE_DATA / "sample_study.json").read_text())
    data["sources"]["weather"] = {"kind": "epw", "path": str(chicago_epw)}
    data["estimation"]["period"] = {"start": "2026-01-05T00:00", "end": "2026-01-06T00:00"}
    data["validation"]["period"] = {"start": "2026-01-06T00:00", "end": "2026-01-06T06:00"}
    data["control"].update(
        horizon="6h", period={"start": "2026-01-07T14:00", "end": "2026-01-07T20:00"}
    )
    return Scenario.from_json(data)


def test_training_job_fits_what_the_runner_fits(short_study, tmp_path):
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        messages = []
        run_id = steps.train(short_study, store, "p", progress=lambda f, m: messages.append((f, m)))
        trained = store.parameters(run_id)
        metrics = store.metrics(run_id)
        stats = store.run_info(run_id)["solver_stats"]
    assert [f for f, _ in messages] == sorted(f for f, _ in messages)
    assert stats["system"] == {"kind": "fmu"}
    record = execute(short_study, resolve_inputs(short_study))
    # the same experiment, the same estimator, the same start: IPOPT is deterministic, so the
    # fitted values agree to float rounding (1e-9 relative)
    pd.testing.assert_index_equal(trained.index, record.parameters.index)
    np.testing.assert_allclose(
        trained["Value"].to_numpy(float), record.parameters["Value"].to_numpy(float), rtol=1e-9
    )
    ours = metrics.set_index(["output", "metric"])["value"].sort_index()
    theirs = record.metrics.set_index(["output", "metric"])["value"].sort_index()
    np.testing.assert_allclose(ours.to_numpy(), theirs.loc[ours.index].to_numpy(), rtol=1e-9)
