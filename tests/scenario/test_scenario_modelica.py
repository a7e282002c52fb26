"""A study whose model is a Modelica file runs like a template study: the sample building's
``lbnl71t.mo`` gives the template's fit and KPIs, the JSON round-trips, errors name the page."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from core.errors import ScenarioError
from core.exodata import read_parameters, write_parameters
from core.scenario import SAMPLE_DATA, Scenario, execute, records, resolve_inputs, stages
from core.scenario import inputs as ins

MO = SAMPLE_DATA / "models" / "lbnl71t.mo"
CSV = SAMPLE_DATA / "models" / "lbnl71t_parameters.csv"
HEAT_PUMP = Path(__file__).resolve().parents[1] / "data" / "modelica" / "heat_pump.mo"


def _modelica(data: dict, csv=CSV) -> dict:
    data = dict(data)
    data["sources"] = {**data["sources"], "mo": {"kind": "modelica", "path": str(MO)},
                       "mo_parameters": {"kind": "parameters", "path": str(csv)}}  # fmt: skip
    data["model"] = {"template": "modelica", "source": "mo", "parameters_source": "mo_parameters"}
    return data


def test_the_modelica_study_trains_as_the_template(measured_dict, tmp_path):
    """The measured demo study (cut down) trained with the template and with its .mo: the
    same fitted parameters and validation metrics (the closed loop on the same model is the
    LP of both: its objective is compared in tests/models/test_modelica_lbnl71t.py). The
    zone air capacities and infiltration are free, the rest fixed (a short fit)."""
    table = read_parameters(CSV)
    table["Free"] = table.index.str.match(r"(CAir|RInf)_")
    csv = tmp_path / "params.csv"
    write_parameters(table, csv)
    template = Scenario.from_json(measured_dict)
    template = template.with_changes({"sources.p": {"kind": "parameters", "path": str(csv)},
                                      "model.parameters_source": "p"})  # fmt: skip
    ours = Scenario.from_json(_modelica(measured_dict, csv))
    prep = stages.prepare(template, resolve_inputs(template))
    experiment = stages.emulate(template, prep)
    a = stages.train(template, prep, experiment)
    # the same inputs on the same grid; only the model differs (prepare's build_model)
    mine = dataclasses.replace(prep, model=ins.build_model(ours, resolve_inputs(ours)))
    b = stages.train(ours, mine, experiment)
    assert b.model.path == "lp" and b.model.template == "modelica"
    pa = a.fit.parameters["Value"]
    pb = b.fit.parameters["Value"].loc[pa.index]
    # eig (no node capacitances) vs eigh of the same matrices: rounding through the optimiser
    assert ((pb - pa).abs() <= 1e-6 * pa.abs()).all(), (pb - pa).abs().max()
    ma, mb = a.check.metrics, b.check.metrics.loc[a.check.metrics.index]
    assert mb["RMSE"].to_numpy() == pytest.approx(ma["RMSE"].to_numpy(), rel=1e-6)
    assert records.estimation_stats(b.fit)["path"] == "lp"


def test_the_scenario_round_trips_and_the_sample_loads():
    sample = Scenario.load(SAMPLE_DATA / "modelica_study.json")
    assert sample.model.template == "modelica" and sample.model.source == "model"
    again = Scenario.from_json(sample.to_json())
    assert again.to_json() == sample.to_json()
    changed = sample.with_changes({"model.mapping": {"TZon_wes": "TZon_wes"}})
    assert Scenario.from_json(changed.to_json()).model.mapping == {"TZon_wes": "TZon_wes"}
    model = ins.build_model(sample, resolve_inputs(sample))
    assert model.template == "modelica" and model.zones == ("wes", "hal", "eas")


def test_errors_name_the_page_and_the_line(measured_dict):
    data = _modelica(measured_dict)
    data["model"].pop("source")
    sc = Scenario.from_json(data)
    with pytest.raises(ScenarioError, match=r"Model > Modelica file .*needs a \.mo file"):
        ins.build_model(sc, resolve_inputs(sc))
    sc = Scenario.from_json(_modelica(measured_dict))
    inputs = resolve_inputs(sc)
    inputs["mo"] = inputs["mo"].replace(b"equation\n", b"equation\n  when time > 1 then\n  end when;\n")
    with pytest.raises(ScenarioError, match=r"Model > Modelica file.*lbnl71t\.mo, line 5\d: a 'when'"):
        ins.build_model(sc, inputs)
    bad = dict(data, model={"template": "modelica", "source": "weather"})
    with pytest.raises(ScenarioError, match="must be of kind modelica"):
        Scenario.from_json(bad)


def test_names_outside_the_glossary_are_wired_by_the_mapping(measured_dict):
    from core.scenario import modelica as mo

    text = HEAT_PUMP.read_text().replace("conHea_z1", "yComp").replace("weaTDryBul", "TOut")
    sc = mo.set_modelica(Scenario.from_json(measured_dict), "0" * 64, "hp.mo")
    inputs = {"modelica": text.encode()}
    names = mo.declared_names(text, "hp.mo").set_index("Modelica")
    assert names.loc["yComp", ["Role", "Line"]].tolist() == ["input", 7]
    assert names.loc["TZon_z1", "Role"] == "state" and names.loc["PHea_z1", "Role"] == "output"
    with pytest.raises(ScenarioError, match=r"hp\.mo, line 7: the input 'yComp' is not wired"):
        mo.summary(sc, inputs)
    wired = mo.set_mapping(sc, {"yComp": "conHea_z1", "TOut": " weaTDryBul ", "TZon_z1": ""})
    assert wired.model.mapping == {"yComp": "conHea_z1", "TOut": "weaTDryBul"}
    info = mo.summary(wired, inputs)
    assert info["controls"] == ["conHea_z1"] and info["disturbances"] == ["weaTDryBul"]
    assert info["path"] == "nlp" and "IPOPT" in info["path_note"]
    wiring = info["wiring"].set_index("Modelica")
    assert wiring.at["yComp", "Glossary"] == "conHea_z1" and wiring.at["yComp", "Role"] == "control"


def test_a_nonlinear_modelica_study_runs_through_ipopt(measured_dict, tmp_path):
    """A one-zone building heated by a heat pump whose COP falls as the room warms: its BMS
    export (made here from the .mo itself, with the truth's parameters) trains the nonlinear
    model, then MPC (IPOPT, EKF) and the thermostat run on the fitted model; the record says
    the NLP path."""
    import numpy as np
    import pandas as pd

    from core.models import simulate
    from core.models.modelica_model import modelica_model

    truth = modelica_model(HEAT_PUMP)
    local = pd.date_range("2026-01-05 00:00", "2026-01-06 12:00", freq="10min",
                          tz="America/Chicago")  # fmt: skip
    idx = local.tz_convert("UTC")
    hours = np.arange(len(idx)) / 6.0
    t_out = 268.0 + 4.0 * np.sin(2 * np.pi * hours / 24.0)
    rng = np.random.default_rng(2)
    cmd = np.repeat(rng.choice([0.15, 0.85], len(idx) // 12 + 1), 12)[: len(idx)]
    exo = pd.DataFrame({"weaTDryBul": t_out}, index=idx)
    sim = simulate(truth, exo, pd.DataFrame({"conHea_z1": cmd}, index=idx), 293.0)
    csv = tmp_path / "bms_hp.csv"
    pd.DataFrame({
        "time": local.strftime("%m/%d/%Y %H:%M"),
        "Room [degC]": np.round(sim["TZon_z1"].to_numpy() - 273.15, 3),
        "Compressor %": cmd * 100.0,
        "OA [degC]": np.round(t_out - 273.15, 3),
    }).to_csv(csv, index=False)  # fmt: skip
    table = truth.parameters.copy()
    table.loc[["C_z1", "R_z1", "dTCop"], "Free"] = True
    table.loc[["C_z1", "R_z1", "dTCop"], "Value"] = [3.0e6, 0.015, 40.0]
    table["Minimum"], table["Maximum"] = table["Value"] / 20, table["Value"] * 20
    params = tmp_path / "hp.csv"
    write_parameters(table, params)
    data = dict(measured_dict)
    data["sources"] = {
        "weather": measured_dict["sources"]["weather"],
        "bms": {"kind": "csv", "path": str(csv), "time_column": "time",
                "time_format": "%m/%d/%Y %H:%M", "tz": "America/Chicago",
                "column_map": {"Room [degC]": {"variable": "TZon_z1", "unit": "degC"},
                               "Compressor %": {"variable": "conHea_z1", "unit": "percent"},
                               "OA [degC]": {"variable": "weaTDryBul", "unit": "degC"}}},
        "mo": {"kind": "modelica", "path": str(HEAT_PUMP)},
        "mo_parameters": {"kind": "parameters", "path": str(params)},
    }  # fmt: skip
    data["system"] = {**measured_dict["system"], "zones": ["z1"]}
    data["loads"] = {"kind": "none", "zone_areas": {"z1": 20.0}}
    data["model"] = {"template": "modelica", "source": "mo", "parameters_source": "mo_parameters"}
    data["estimation"] = {"period": {"start": "2026-01-05T00:00", "end": "2026-01-06T00:00"},
                          "outputs": ["TZon_z1"]}  # fmt: skip
    data["validation"] = {"period": {"start": "2026-01-06T00:00", "end": "2026-01-06T06:00"}}
    data["control"] = {**measured_dict["control"], "initial_temperature": 21.5,
                       "period": {"start": "2026-01-06T12:00", "end": "2026-01-06T16:00"}}  # fmt: skip
    sc = Scenario.from_json(data)
    rec = execute(sc, resolve_inputs(sc))
    assert rec.solver_stats["path"] == "nlp" and rec.solver_stats["estimation"]["path"] == "nlp"
    fitted = rec.parameters["Value"]
    # noise-free data from the same equations: the fit finds the truth
    assert fitted["C_z1"] == pytest.approx(2.0e6, rel=0.01)
    assert fitted["R_z1"] == pytest.approx(0.01, rel=0.01)
    assert fitted["dTCop"] == pytest.approx(3.5 / 0.15, rel=0.05)
    assert rec.solver_stats["mpc"]["statuses"] == {"Solve_Succeeded": 8}
    kpis = rec.kpis.set_index(["controller", "kpi"])["value"]
    assert kpis[("mpc", "ener_tot")] > 0 and kpis[("baseline", "ener_tot")] > 0
