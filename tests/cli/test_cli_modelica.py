"""``mpc-studio train`` on a study whose model is a Modelica file (the sample's demo study cut
to one training day): stored like a template study, its record saying the LP path."""

from __future__ import annotations

import json

from core.cli import main
from core.scenario import SAMPLE_DATA, Scenario
from core.store import TRAINING, Store


def test_train_a_modelica_study_from_the_cli(tmp_path, chicago_epw, capsys):
    scenario = Scenario.load(SAMPLE_DATA / "modelica_study.json").with_changes({
        "name": "modelica train",
        "sources.weather.path": str(chicago_epw),
        "sources.model.path": str(SAMPLE_DATA / "models" / "lbnl71t.mo"),
        "sources.model_parameters.path": str(SAMPLE_DATA / "models" / "lbnl71t_parameters.csv"),
        "estimation.period": {"start": "2026-01-05T00:00", "end": "2026-01-06T00:00"},
        "validation.period": {"start": "2026-01-06T00:00", "end": "2026-01-06T06:00"},
        "control.period": None,
    })  # fmt: skip
    path = scenario.save(tmp_path / "modelica.json")
    db = tmp_path / "s.duckdb"
    assert main(["train", str(path), "--db", str(db), "--quiet", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "succeeded" and out["kind"] == TRAINING, out.get("error")
    rmse = [m["value"] for m in out["metrics"] if m["metric"] == "RMSE"]
    assert len(rmse) == 3 and all(0 < r < 1.0 for r in rmse)  # [K] the emulator's own data
    with Store(db) as store:
        info = store.run_info(out["run_id"])
        table = store.parameters(out["run_id"])
    assert info["solver_stats"]["estimation"]["path"] == "lp"
    stored = Scenario.from_json(info["scenario_json"])
    assert stored.model.template == "modelica" and stored.model.source == "model"
    assert table.at["CAir_wes", "Free"]  # the table of the .mo's parameter CSV
