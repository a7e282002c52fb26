"""``mpc-studio train``: train and validate only, store a run of kind ``training``."""

from __future__ import annotations

import json

from core.cli import main
from core.scenario import SAMPLE_DATA, Scenario
from core.store import TRAINING, Store


def _training_study(chicago_epw) -> Scenario:
    """The sample study cut to one training day and 6 h of validation, without a control
    period (training needs none)."""
    return Scenario.load(SAMPLE_DATA / "sample_study.json").with_changes(
        {
            "name": "train only",
            "sources.weather.path": str(chicago_epw),
            "estimation.period": {"start": "2026-01-05T00:00", "end": "2026-01-06T00:00"},
            "validation.period": {"start": "2026-01-06T00:00", "end": "2026-01-06T06:00"},
            "control.period": None,
        }
    )


def test_train_stores_a_training_run_with_metrics_and_no_kpis(tmp_path, chicago_epw, capsys):
    path = _training_study(chicago_epw).save(tmp_path / "train.json")
    db = tmp_path / "s.duckdb"
    assert main(["train", str(path), "--db", str(db), "--quiet", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "succeeded" and out["kind"] == TRAINING
    assert out["kpis"] == []
    assert {m["output"] for m in out["metrics"]} == {f"TZon_{z}" for z in ("wes", "hal", "eas")}
    rmse = [m["value"] for m in out["metrics"] if m["metric"] == "RMSE"]
    assert all(0 < r < 1.0 for r in rmse)  # [K] a fit of the emulator's own data
    with Store(db) as store:
        run_id = out["run_id"]
        assert store.runs()["kind"].tolist() == [TRAINING]
        assert {"experiment", "validation"} <= set(store.series_names(run_id))
        assert not store.parameters(run_id).empty


def test_train_without_a_training_period_names_the_field(tmp_path, chicago_epw, capsys):
    scenario = _training_study(chicago_epw).with_changes({"estimation.period": None})
    path = scenario.save(tmp_path / "train.json")
    db = tmp_path / "s.duckdb"
    assert main(["train", str(path), "--db", str(db), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "Model > Periods > Training period (estimation.period): not set" in err
    with Store(db) as store:
        runs = store.runs()
        assert runs[["kind", "status"]].values.tolist() == [[TRAINING, "failed"]]
